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
  virtual Call set_value(const Variable& v, double value) = 0;
  virtual Call get_value(const Variable& v, double& value) = 0;
  virtual Call set_string(const Variable& v, const char* value) = 0;
  virtual Call get_string(const Variable& v, std::string& value) = 0;
  virtual Call set_float64(const std::uint32_t* vrs, std::size_t n, const double* values) = 0;
  virtual Call get_float64(const std::uint32_t* vrs, std::size_t n, double* values) = 0;
  virtual Call enter_initialization_mode(const Experiment& e) = 0;
  virtual Call exit_initialization_mode() = 0;
  virtual Call terminate() = 0;
  virtual Call reset() = 0;
  virtual Call do_step(double t, double h, bool& terminate_requested) = 0;
  virtual Call set_time(double t) = 0;
  virtual Call set_continuous_states(const double* x, std::size_t n) = 0;
  virtual Call get_continuous_states(double* x, std::size_t n) = 0;
  virtual Call get_derivatives(double* dx, std::size_t n) = 0;
  virtual Call get_event_indicators(double* z, std::size_t n) = 0;
  virtual Call get_nominal_states(double* nominal, std::size_t n) = 0;
  virtual Call enter_event_mode() = 0;
  // One round; `more` says whether the FMU needs another.
  virtual Call update_discrete_states(EventUpdate& update, bool& more) = 0;
  virtual Call enter_continuous_time_mode() = 0;
  virtual Call completed_integrator_step(bool& enter_event_mode, bool& terminate_requested) = 0;
};

// Instantiate; throw FmuError naming the FMU if a function is missing or the FMU returns no
// instance (with its log messages, e.g. a GUID mismatch). `log` receives the FMU's messages.
std::unique_ptr<Backend> make_fmi2_backend(const Fmu& fmu, Interface i, const std::string& name,
                                           InstanceLog* log);
std::unique_ptr<Backend> make_fmi3_backend(const Fmu& fmu, Interface i, const std::string& name,
                                           InstanceLog* log);

// The file: URI (FMI 2) or path (FMI 3) of the unpacked resources/ folder, with a trailing slash.
std::string resources_path(const Fmu& fmu);
std::string file_uri(const std::string& path);

}  // namespace cicada::fmi
