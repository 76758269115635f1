#pragma once
// The calls of one FMI version, one instance: each returns the FMU's raw status (0 OK .. 4 Fatal,
// 5 Pending) and the name of the FMI function that gave it, for Instance to check and report.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "cicada/fmi/fmu.hpp"
#include "cicada/fmi/instance.hpp"

namespace cicada::fmi {

struct Call {
  int status;
  const char* function;
};

class Backend {
 public:
  virtual ~Backend() = default;
  virtual Call SetValue(const Variable& v, double value) = 0;
  virtual Call GetValue(const Variable& v, double& value) = 0;
  virtual Call SetString(const Variable& v, const char* value) = 0;
  virtual Call GetString(const Variable& v, std::string& value) = 0;
  virtual Call SetFloat64(const std::uint32_t* vrs, std::size_t n, const double* values) = 0;
  virtual Call GetFloat64(const std::uint32_t* vrs, std::size_t n, double* values) = 0;
  virtual Call EnterInitializationMode(const Experiment& e) = 0;
  virtual Call ExitInitializationMode() = 0;
  virtual Call Terminate() = 0;
  virtual Call Reset() = 0;
  virtual Call DoStep(double t, double h, bool& terminate_requested) = 0;
  virtual Call SetTime(double t) = 0;
  virtual Call SetContinuousStates(const double* x, std::size_t n) = 0;
  virtual Call GetContinuousStates(double* x, std::size_t n) = 0;
  virtual Call GetDerivatives(double* dx, std::size_t n) = 0;
  virtual Call GetEventIndicators(double* z, std::size_t n) = 0;
  virtual Call GetNominalStates(double* nominal, std::size_t n) = 0;
  virtual Call EnterEventMode() = 0;
  // One round; `more` says whether the FMU needs another.
  virtual Call UpdateDiscreteStates(EventUpdate& update, bool& more) = 0;
  virtual Call EnterContinuousTimeMode() = 0;
  virtual Call CompletedIntegratorStep(bool& EnterEventMode, bool& terminate_requested) = 0;
};

// Instantiate; throw FmuError naming the FMU if a function is missing or the FMU returns no
// instance (with its log messages, e.g. a GUID mismatch). `log` receives the FMU's messages.
std::unique_ptr<Backend> MakeFmi2Backend(const Fmu& fmu, Interface i, const std::string& name,
                                           InstanceLog* log);
std::unique_ptr<Backend> MakeFmi3Backend(const Fmu& fmu, Interface i, const std::string& name,
                                           InstanceLog* log);

// The file: URI (FMI 2) or path (FMI 3) of the unpacked resources/ folder, with a trailing slash.
std::string ResourcesPath(const Fmu& fmu);
std::string FileUri(const std::string& path);

}  // namespace cicada::fmi
