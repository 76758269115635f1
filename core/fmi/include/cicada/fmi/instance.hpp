#pragma once
// One FMU instance, FMI 2 or 3, through one interface. Every call returns a cicada status (the
// FMI statuses, same names: OK, WARNING, DISCARD, ERROR, FATAL); after anything but OK,
// last_error() names the FMU, the FMI function, the time and the FMU's own log messages.
// Construction instantiates and throws FmuError if the FMU refuses (e.g. a GUID mismatch).
// Not thread-safe: one instance per thread.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cicada/abi.h"
#include "cicada/fmi/fmu.hpp"
#include "cicada/fmi/instance_log.hpp"

namespace cicada::fmi {

class Backend;  // the version-specific calls (fmi2_backend.cpp, fmi3_backend.cpp)

struct Experiment {
  double start_time = 0.0;
  std::optional<double> stop_time;
  std::optional<double> tolerance;
};

class Instance {
 public:
  virtual ~Instance();
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;

  // Any numeric variable (float, integer, boolean, enumeration), converted to and from double;
  // set before initialisation for parameters and start values, afterwards for inputs.
  cicada_status SetValue(const Variable& v, double value);
  cicada_status GetValue(const Variable& v, double& value);
  cicada_status SetString(const Variable& v, const std::string& value);
  cicada_status GetString(const Variable& v, std::string& value);
  // The fast path for many float64 (FMI 2 Real) variables at once.
  cicada_status SetFloat64(const std::vector<std::uint32_t>& vrs, const double* values);
  cicada_status GetFloat64(const std::vector<std::uint32_t>& vrs, double* values);

  cicada_status EnterInitializationMode(const Experiment& e);
  cicada_status ExitInitializationMode();
  cicada_status Terminate();
  // Back to the instantiated state, start values as declared: set them again, then initialise.
  cicada_status Reset();

  const std::string& last_error() const { return error_; }
  const InstanceLog& log() const { return *log_; }
  double time() const { return time_; }
  const Fmu& fmu() const { return fmu_; }

 protected:
  Instance(const Fmu& fmu, Interface i, const std::string& instance_name);
  // Records a failure of `function` unless `status` is OK; returns the cicada status. Inline:
  // OK costs one compare on the hot path (a right-hand side makes three or four FMI calls).
  cicada_status Check(int fmi_status, const char* function) {
    return __builtin_expect(fmi_status == 0, 1) ? CICADA_OK : Failure(fmi_status, function);
  }
  cicada_status Failure(int fmi_status, const char* function);  // not OK: the status, the text
  std::string FunctionName(const char* suffix) const;  // "fmi2" / "fmi3" + suffix

  Fmu fmu_;
  std::unique_ptr<InstanceLog> log_;  // its address is the FMU's instance environment
  std::unique_ptr<Backend> backend_;
  double time_ = 0.0;
  std::string error_;
};

class CoSimulation : public Instance {
 public:
  CoSimulation(const Fmu& fmu, const std::string& instance_name);
  // One communication step from time() to time() + h; time() advances on OK or WARNING.
  // terminate_requested: the FMU asked to stop the simulation.
  cicada_status DoStep(double h, bool* terminate_requested = nullptr);
};

// What an event iteration ended with.
struct EventUpdate {
  bool terminate_requested = false;
  bool nominals_changed = false;
  bool states_changed = false;        // the integrator must restart from GetContinuousStates
  std::optional<double> next_event_time;
};

class ModelExchange : public Instance {
 public:
  ModelExchange(const Fmu& fmu, const std::string& instance_name);
  std::size_t number_of_states() const { return n_states_; }
  std::size_t number_of_event_indicators() const { return n_indicators_; }

  cicada_status SetTime(double t);
  cicada_status SetContinuousStates(const double* x);  // number_of_states() values
  cicada_status GetContinuousStates(double* x);
  cicada_status GetDerivatives(double* dx);
  cicada_status GetEventIndicators(double* z);
  cicada_status GetNominalStates(double* nominal);

  cicada_status EnterEventMode();
  // Calls new/update discrete states until the FMU needs no more (at most max_iterations);
  // the flags of all rounds are or-ed.
  cicada_status UpdateDiscreteStates(EventUpdate& update, int max_iterations = 1000);
  cicada_status EnterContinuousTimeMode();
  cicada_status CompletedIntegratorStep(bool& EnterEventMode, bool& terminate_requested);

 private:
  std::size_t n_states_, n_indicators_;
};

}  // namespace cicada::fmi
