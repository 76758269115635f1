// One instance of an exported FMU: the component's plugin library, loaded from the FMU's
// resources/, driven through the same C ABI the cicada host uses (create, configure with the
// parameters, init at the start time, output, and update at each sample hit inside doStep).
#pragma once

#include <initializer_list>
#include <string>
#include <vector>

#include <cicada/block.h>

#include "component_manifest.hpp"
#include "fmi2_export_types.h"

namespace cicada::fmi_export {

// A number as messages print it: %.17g, so the value an importer sent is shown exactly.
std::string Number(double v);

class ExportedComponent {
 public:
  // nullptr (with the reason logged through `callbacks`) when the resources or the GUID are wrong.
  static ExportedComponent* Create(fmi2String instance_name, fmi2String guid, fmi2String resource_location,
                                   const fmi2CallbackFunctions* callbacks, bool logging_on);
  ~ExportedComponent();
  ExportedComponent(const ExportedComponent&) = delete;
  ExportedComponent& operator=(const ExportedComponent&) = delete;

  void SetLogging(bool on) { logging_on_ = on; }
  fmi2Status SetupExperiment(double start_time);
  fmi2Status EnterInitialization();
  fmi2Status ExitInitialization();
  fmi2Status Terminate();
  fmi2Status Reset();
  fmi2Status Get(const fmi2ValueReference vr[], size_t n, double out[], const char* type);
  fmi2Status Set(const fmi2ValueReference vr[], size_t n, const double in[], const char* type);
  fmi2Status DoStep(double t, double h);
  double time() const { return time_; }
  bool terminated() const { return state_ == State::terminated; }
  // Logs an error and returns fmi2Error (or the given status): for calls the FMU does not support.
  fmi2Status Refuse(const std::string& why, fmi2Status status = fmi2Error);

 private:
  enum class State { instantiated, initialization, stepping, terminated, failed };
  ExportedComponent(const fmi2CallbackFunctions* callbacks, std::string name, bool logging_on);
  bool Load(const std::string& resources);  // the manifest and the plugin library
  static void HostLog(void* ctx, int32_t level, const char* message);
  void Log(fmi2Status status, const char* category, const std::string& message);
  fmi2Status Fail(cicada_status s, const char* call);  // the block's status as the FMU's, logged
  fmi2Status StartBlock();                             // create, configure, init at time_
  void DropBlock();
  fmi2Status RefreshOutputs();
  std::string ConfiguredParams() const;
  bool In(std::initializer_list<State> states, const char* call);

  const fmi2CallbackFunctions* callbacks_;
  std::string name_;
  bool logging_on_;
  ComponentManifest manifest_;
  void* library_ = nullptr;
  const cicada_block_api* api_ = nullptr;
  cicada_host_info host_{};
  cicada_block block_ = nullptr;
  State state_ = State::instantiated;
  double start_time_ = 0, time_ = 0;
  std::vector<double> u_, y_, values_;  // inputs, outputs, parameters (by manifest order)
  bool y_current_ = false;
};

}  // namespace cicada::fmi_export
