// Instance: every FMI call is bracketed the same way: mark the log, call, check the status; on
// anything but OK the error text gets the FMU's name, the function, the time and its messages.
#include "cicada/fmi/instance.hpp"

#include <cstdio>

#include "backend.hpp"
#include "cicada/fmi/fmu_error.hpp"

namespace cicada::fmi {
namespace {

std::unique_ptr<Backend> MakeBackend(const Fmu& fmu, Interface i, const std::string& name, InstanceLog* log) {
  fmu.Info(i);  // throws if the FMU lacks the interface
  return fmu.description().version == FmiVersion::fmi2 ? MakeFmi2Backend(fmu, i, name, log)
                                                       : MakeFmi3Backend(fmu, i, name, log);
}

cicada_status ToCicada(int fmi_status) {
  switch (fmi_status) {
    case 0: return CICADA_OK;
    case 1: return CICADA_WARNING;
    case 2: return CICADA_DISCARD;
    case 4: return CICADA_FATAL;
    default: return CICADA_ERROR;  // Error, and Pending (cicada never asks for asynchronous steps)
  }
}

const char* FmiStatusName(int s) {
  static const char* names[] = {"OK", "Warning", "Discard", "Error", "Fatal", "Pending"};
  return s >= 0 && s <= 5 ? names[s] : "an unknown status";
}

}  // namespace

Instance::Instance(const Fmu& fmu, Interface i, const std::string& instance_name)
    : fmu_(fmu), log_(std::make_unique<InstanceLog>()),
      backend_(MakeBackend(fmu, i, instance_name, log_.get())) {}

Instance::~Instance() = default;

cicada_status Instance::Failure(int fmi_status, const char* function) {
  const cicada_status s = ToCicada(fmi_status);
  char when[64];
  std::snprintf(when, sizeof when, " at t = %.9g", time_);
  const std::string said = log_->SinceMark();
  error_ = fmu_.name() + ": " + function + when + " returned " + FmiStatusName(fmi_status) +
           (said.empty() ? " (the FMU logged nothing)" : ": " + said);
  return s;
}

#define CICADA_FMI_GUARDED(expr)         \
  do {                                   \
    log_->Mark();                        \
    const Call c_ = (expr);              \
    return Check(c_.status, c_.function); \
  } while (0)

cicada_status Instance::SetValue(const Variable& v, double x) { CICADA_FMI_GUARDED(backend_->SetValue(v, x)); }
cicada_status Instance::GetValue(const Variable& v, double& x) { CICADA_FMI_GUARDED(backend_->GetValue(v, x)); }
cicada_status Instance::SetString(const Variable& v, const std::string& s) {
  CICADA_FMI_GUARDED(backend_->SetString(v, s.c_str()));
}
cicada_status Instance::GetString(const Variable& v, std::string& s) { CICADA_FMI_GUARDED(backend_->GetString(v, s)); }
cicada_status Instance::SetFloat64(const std::vector<std::uint32_t>& vrs, const double* x) {
  CICADA_FMI_GUARDED(backend_->SetFloat64(vrs.data(), vrs.size(), x));
}
cicada_status Instance::GetFloat64(const std::vector<std::uint32_t>& vrs, double* x) {
  CICADA_FMI_GUARDED(backend_->GetFloat64(vrs.data(), vrs.size(), x));
}
cicada_status Instance::EnterInitializationMode(const Experiment& e) {
  time_ = e.start_time;
  CICADA_FMI_GUARDED(backend_->EnterInitializationMode(e));
}
cicada_status Instance::ExitInitializationMode() { CICADA_FMI_GUARDED(backend_->ExitInitializationMode()); }
cicada_status Instance::Terminate() { CICADA_FMI_GUARDED(backend_->Terminate()); }
cicada_status Instance::Reset() { CICADA_FMI_GUARDED(backend_->Reset()); }

CoSimulation::CoSimulation(const Fmu& fmu, const std::string& instance_name)
    : Instance(fmu, Interface::co_simulation, instance_name) {}

cicada_status CoSimulation::DoStep(double h, bool* terminate_requested) {
  bool stop = false;
  log_->Mark();
  const Call c = backend_->DoStep(time_, h, stop);
  const cicada_status s = Check(c.status, c.function);
  if (s >= 0) time_ += h;
  if (terminate_requested) *terminate_requested = stop;
  return s;
}

}  // namespace cicada::fmi
