// Instance: every FMI call is bracketed the same way: mark the log, call, check the status; on
// anything but OK the error text gets the FMU's name, the function, the time and its messages.
#include "cicada/fmi/instance.hpp"

#include <cstdio>

#include "backend.hpp"
#include "cicada/fmi/fmu_error.hpp"

namespace cicada::fmi {
namespace {

std::unique_ptr<Backend> make_backend(const Fmu& fmu, Interface i, const std::string& name, InstanceLog* log) {
  fmu.info(i);  // throws if the FMU lacks the interface
  return fmu.description().version == FmiVersion::fmi2 ? make_fmi2_backend(fmu, i, name, log)
                                                       : make_fmi3_backend(fmu, i, name, log);
}

cicada_status to_cicada(int fmi_status) {
  switch (fmi_status) {
    case 0: return CICADA_OK;
    case 1: return CICADA_WARNING;
    case 2: return CICADA_DISCARD;
    case 4: return CICADA_FATAL;
    default: return CICADA_ERROR;  // Error, and Pending (cicada never asks for asynchronous steps)
  }
}

const char* fmi_status_name(int s) {
  static const char* names[] = {"OK", "Warning", "Discard", "Error", "Fatal", "Pending"};
  return s >= 0 && s <= 5 ? names[s] : "an unknown status";
}

}  // namespace

Instance::Instance(const Fmu& fmu, Interface i, const std::string& instance_name)
    : fmu_(fmu), log_(std::make_unique<InstanceLog>()),
      backend_(make_backend(fmu, i, instance_name, log_.get())) {}

Instance::~Instance() = default;

cicada_status Instance::failure(int fmi_status, const char* function) {
  const cicada_status s = to_cicada(fmi_status);
  char when[64];
  std::snprintf(when, sizeof when, " at t = %.9g", time_);
  const std::string said = log_->since_mark();
  error_ = fmu_.name() + ": " + function + when + " returned " + fmi_status_name(fmi_status) +
           (said.empty() ? " (the FMU logged nothing)" : ": " + said);
  return s;
}

#define CICADA_FMI_GUARDED(expr)         \
  do {                                   \
    log_->mark();                        \
    const Call c_ = (expr);              \
    return check(c_.status, c_.function); \
  } while (0)

cicada_status Instance::set_value(const Variable& v, double x) { CICADA_FMI_GUARDED(backend_->set_value(v, x)); }
cicada_status Instance::get_value(const Variable& v, double& x) { CICADA_FMI_GUARDED(backend_->get_value(v, x)); }
cicada_status Instance::set_string(const Variable& v, const std::string& s) {
  CICADA_FMI_GUARDED(backend_->set_string(v, s.c_str()));
}
cicada_status Instance::get_string(const Variable& v, std::string& s) { CICADA_FMI_GUARDED(backend_->get_string(v, s)); }
cicada_status Instance::set_float64(const std::vector<std::uint32_t>& vrs, const double* x) {
  CICADA_FMI_GUARDED(backend_->set_float64(vrs.data(), vrs.size(), x));
}
cicada_status Instance::get_float64(const std::vector<std::uint32_t>& vrs, double* x) {
  CICADA_FMI_GUARDED(backend_->get_float64(vrs.data(), vrs.size(), x));
}
cicada_status Instance::enter_initialization_mode(const Experiment& e) {
  time_ = e.start_time;
  CICADA_FMI_GUARDED(backend_->enter_initialization_mode(e));
}
cicada_status Instance::exit_initialization_mode() { CICADA_FMI_GUARDED(backend_->exit_initialization_mode()); }
cicada_status Instance::terminate() { CICADA_FMI_GUARDED(backend_->terminate()); }
cicada_status Instance::reset() { CICADA_FMI_GUARDED(backend_->reset()); }

CoSimulation::CoSimulation(const Fmu& fmu, const std::string& instance_name)
    : Instance(fmu, Interface::co_simulation, instance_name) {}

cicada_status CoSimulation::do_step(double h, bool* terminate_requested) {
  bool stop = false;
  log_->mark();
  const Call c = backend_->do_step(time_, h, stop);
  const cicada_status s = check(c.status, c.function);
  if (s >= 0) time_ += h;
  if (terminate_requested) *terminate_requested = stop;
  return s;
}

}  // namespace cicada::fmi
