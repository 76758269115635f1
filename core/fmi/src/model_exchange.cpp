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
    log_->mark();                         \
    const Call c_ = (expr);               \
    return check(c_.status, c_.function); \
  } while (0)

cicada_status ModelExchange::set_time(double t) {
  time_ = t;
  CICADA_FMI_GUARDED(backend_->set_time(t));
}
cicada_status ModelExchange::set_continuous_states(const double* x) {
  CICADA_FMI_GUARDED(backend_->set_continuous_states(x, n_states_));
}
cicada_status ModelExchange::get_continuous_states(double* x) {
  CICADA_FMI_GUARDED(backend_->get_continuous_states(x, n_states_));
}
cicada_status ModelExchange::get_derivatives(double* dx) { CICADA_FMI_GUARDED(backend_->get_derivatives(dx, n_states_)); }
cicada_status ModelExchange::get_event_indicators(double* z) {
  CICADA_FMI_GUARDED(backend_->get_event_indicators(z, n_indicators_));
}
cicada_status ModelExchange::get_nominal_states(double* nominal) {
  CICADA_FMI_GUARDED(backend_->get_nominal_states(nominal, n_states_));
}
cicada_status ModelExchange::enter_event_mode() { CICADA_FMI_GUARDED(backend_->enter_event_mode()); }
cicada_status ModelExchange::enter_continuous_time_mode() { CICADA_FMI_GUARDED(backend_->enter_continuous_time_mode()); }
cicada_status ModelExchange::completed_integrator_step(bool& enter_event_mode, bool& terminate_requested) {
  CICADA_FMI_GUARDED(backend_->completed_integrator_step(enter_event_mode, terminate_requested));
}

cicada_status ModelExchange::update_discrete_states(EventUpdate& update, int max_iterations) {
  update = EventUpdate{};
  cicada_status worst = CICADA_OK;
  for (int k = 0; k < max_iterations; ++k) {
    bool more = false;
    log_->mark();
    const Call c = backend_->update_discrete_states(update, more);
    const cicada_status s = check(c.status, c.function);
    if (s < 0) return s;
    if (s == CICADA_WARNING) worst = s;
    if (!more || update.terminate_requested) return worst;
  }
  error_ = fmu_.name() + ": the discrete states did not settle in " + std::to_string(max_iterations) +
           " event iterations at t = " + std::to_string(time_);
  return CICADA_ERROR;
}

}  // namespace cicada::fmi
