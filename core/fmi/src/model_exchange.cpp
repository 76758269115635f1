// ModelExchange: the importer owns time and the integrator; this class only forwards, checks
// and loops the discrete-state update to a fixed point.
#include "backend.hpp"
#include "cicada/fmi/instance.hpp"

namespace cicada::fmi {

ModelExchange::ModelExchange(const Fmu& fmu, const std::string& instance_name)
    : Instance(fmu, Interface::model_exchange, instance_name),
      n_states_(fmu.description().number_of_continuous_states),
      n_indicators_(fmu.description().number_of_event_indicators) {}

#define CICADA_FMI_GUARDED(expr)          \
  do {                                    \
    log_->Mark();                         \
    const Call c_ = (expr);               \
    return Check(c_.status, c_.function); \
  } while (0)

cicada_status ModelExchange::SetTime(double t) {
  time_ = t;
  CICADA_FMI_GUARDED(backend_->SetTime(t));
}
cicada_status ModelExchange::SetContinuousStates(const double* x) {
  CICADA_FMI_GUARDED(backend_->SetContinuousStates(x, n_states_));
}
cicada_status ModelExchange::GetContinuousStates(double* x) {
  CICADA_FMI_GUARDED(backend_->GetContinuousStates(x, n_states_));
}
cicada_status ModelExchange::GetDerivatives(double* dx) { CICADA_FMI_GUARDED(backend_->GetDerivatives(dx, n_states_)); }
cicada_status ModelExchange::GetEventIndicators(double* z) {
  CICADA_FMI_GUARDED(backend_->GetEventIndicators(z, n_indicators_));
}
cicada_status ModelExchange::GetNominalStates(double* nominal) {
  CICADA_FMI_GUARDED(backend_->GetNominalStates(nominal, n_states_));
}
cicada_status ModelExchange::EnterEventMode() { CICADA_FMI_GUARDED(backend_->EnterEventMode()); }
cicada_status ModelExchange::EnterContinuousTimeMode() { CICADA_FMI_GUARDED(backend_->EnterContinuousTimeMode()); }
cicada_status ModelExchange::CompletedIntegratorStep(bool& EnterEventMode, bool& terminate_requested) {
  CICADA_FMI_GUARDED(backend_->CompletedIntegratorStep(EnterEventMode, terminate_requested));
}

cicada_status ModelExchange::UpdateDiscreteStates(EventUpdate& update, int max_iterations) {
  update = EventUpdate{};
  cicada_status worst = CICADA_OK;
  for (int k = 0; k < max_iterations; ++k) {
    bool more = false;
    log_->Mark();
    const Call c = backend_->UpdateDiscreteStates(update, more);
    const cicada_status s = Check(c.status, c.function);
    if (s < 0) return s;
    if (s == CICADA_WARNING) worst = s;
    if (!more || update.terminate_requested) return worst;
  }
  error_ = fmu_.name() + ": the discrete states did not settle in " + std::to_string(max_iterations) +
           " event iterations at t = " + std::to_string(time_);
  return CICADA_ERROR;
}

}  // namespace cicada::fmi
