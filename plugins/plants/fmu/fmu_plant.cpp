#include "fmu_plant.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace cicada::fmu_plant {

namespace {


std::string number_text(double x) {
  char s[32];
  std::snprintf(s, sizeof s, "%.9g", x);
  return s;
}

// A JSON value for an FMU parameter of this type, as a double; throws naming the parameter.
double value_of(const cf::Variable& v, const nlohmann::json& j) {
  const std::string where = "parameter '" + v.name + "'";
  if (v.type == cf::VariableType::boolean) {
    if (j.is_boolean()) return j.get<bool>() ? 1.0 : 0.0;
    if (j.is_number()) return j.get<double>() != 0.0 ? 1.0 : 0.0;
    throw std::invalid_argument(where + " must be true or false");
  }
  if (!j.is_number()) throw std::invalid_argument(where + " must be a number");
  return j.get<double>();
}

}  // namespace

void FmuPlant::configure(const nlohmann::json& params) {
  if (!params.is_object()) throw std::invalid_argument("the parameters must be a JSON object");
  FmuSettings settings = read_settings(params);
  cf::Fmu fmu = cf::Fmu::Open(settings.file);
  FmuShape shape = shape_of(fmu, settings);
  const cf::ModelDescription& md = fmu.description();
  std::vector<double> values;
  for (std::size_t i : shape.parameters) values.push_back(*cf::NumericStart(md.variables[i]));
  const auto& statics = static_parameter_names();
  for (auto it = params.begin(); it != params.end(); ++it) {
    if (std::find(statics.begin(), statics.end(), it.key()) != statics.end()) continue;
    const auto p = std::find_if(shape.parameters.begin(), shape.parameters.end(),
                                [&](std::size_t i) { return md.variables[i].name == it.key(); });
    if (p == shape.parameters.end())
      throw std::invalid_argument("unknown parameter '" + it.key() + "': " + fmu.name() +
                                  " has no numeric fixed or tunable parameter of that name");
    values[static_cast<std::size_t>(p - shape.parameters.begin())] = value_of(md.variables[*p], it.value());
  }
  descriptor_ = descriptor_of(fmu, shape, settings).dump();
  instance_.reset(), me_ = nullptr, cs_ = nullptr;  // a new configuration instantiates anew
  fmu_ = std::move(fmu), settings_ = std::move(settings), shape_ = std::move(shape), values_ = std::move(values);
  output_vrs_.clear();
  outputs_float64_ = true;
  for (std::size_t i : shape_.outputs) {
    output_vrs_.push_back(md.variables[i].value_reference);
    outputs_float64_ = outputs_float64_ && md.variables[i].type == cf::VariableType::float64;
  }
  sent_u_.assign(shape_.inputs.size(), 0.0);
  sent_x_.assign(shape_.states, 0.0);
  all_inputs_.clear(), feedthrough_inputs_.clear();
  for (std::size_t k = 0; k < shape_.inputs.size(); ++k) {
    all_inputs_.push_back(k);
    if (shape_.feedthrough[k]) feedthrough_inputs_.push_back(k);
  }
}

void FmuPlant::set_parameter(int32_t slot, double value) {
  const auto& statics = static_parameter_names();
  const int32_t n_static = static_cast<int32_t>(statics.size());
  if (slot >= 0 && slot < n_static)
    throw std::invalid_argument("parameter '" + statics[static_cast<std::size_t>(slot)] +
                                "' is structural, not tunable: only configure sets it");
  if (slot < 0 || slot - n_static >= static_cast<int32_t>(values_.size()))
    throw std::invalid_argument("parameter slot " + std::to_string(slot) + " out of range");
  const cf::Variable& v = fmu_->description().variables[shape_.parameters[static_cast<std::size_t>(slot - n_static)]];
  if (!is_tunable(v)) throw std::invalid_argument("parameter '" + v.name + "' is fixed, not tunable: only configure sets it");
  values_[static_cast<std::size_t>(slot - n_static)] = value;
}

cicada_status FmuPlant::fail(cicada_status s) {
  error_ = instance_->last_error();
  if (s < 0 && s != CICADA_DISCARD) broken_ = true;
  return s == CICADA_FATAL ? CICADA_ERROR : s;
}

// Reset (fmi2Reset / fmi3Reset) rather than a new instance: both start from the declared starts,
// and reset is the cheaper (docs/fmi.md, the measurements). After an Error or Fatal the FMU may
// only be freed, so a broken instance is instantiated anew.
cicada_status FmuPlant::start(double t0) {
  if (instance_ && !broken_) {
    const cicada_status s = instance_->Reset();
    if (s < 0) return fail(s);
  } else {
    instance_.reset(), me_ = nullptr, cs_ = nullptr;
    if (model_exchange()) instance_ = std::make_unique<cf::ModelExchange>(*fmu_, "fmu");
    else instance_ = std::make_unique<cf::CoSimulation>(*fmu_, "fmu");
    me_ = dynamic_cast<cf::ModelExchange*>(instance_.get());
    cs_ = dynamic_cast<cf::CoSimulation*>(instance_.get());
    broken_ = false;
  }
  t_known_ = x_known_ = false;
  u_known_.assign(shape_.inputs.size(), 0);
  cicada_status worst = CICADA_OK;
  auto keep = [&](cicada_status s) {  // failures stop the sequence; a warning keeps its text
    if (s == CICADA_OK) return true;
    worst = fail(s);
    return s > 0;
  };
  const cf::ModelDescription& md = fmu_->description();
  for (std::size_t k = 0; k < values_.size(); ++k)
    if (!keep(instance_->SetValue(md.variables[shape_.parameters[k]], values_[k]))) return worst;
  cf::Experiment e;
  e.start_time = t0;
  if (keep(instance_->EnterInitializationMode(e))) keep(instance_->ExitInitializationMode());
  return worst;
}

cicada_status FmuPlant::finish_model_exchange_init(double* x0) {
  cf::EventUpdate event;
  cicada_status s = me_->UpdateDiscreteStates(event);
  if (s < 0) return fail(s);
  if (event.terminate_requested) {
    broken_ = true;
    error_ = fmu_->name() + " asked to terminate during its initialisation (fmi2NewDiscreteStates / "
             "fmi3UpdateDiscreteStates)";
    return CICADA_ERROR;
  }
  next_time_ = event.next_event_time ? *event.next_event_time : HUGE_VAL;
  if ((s = me_->EnterContinuousTimeMode()) < 0) return fail(s);
  if ((s = me_->GetContinuousStates(x0)) < 0) return fail(s);
  return CICADA_OK;
}

cicada_status FmuPlant::init(double t0, double* x0) {
  const cicada_status s = start(t0);
  if (s < 0 || !model_exchange()) return s;
  const cicada_status e = finish_model_exchange_init(x0);
  return e != CICADA_OK ? e : s;
}

cicada_status FmuPlant::send_changed_time_and_states(double t, const double* x) {
  cicada_status s = CICADA_OK;
  if (!t_known_ || !same_bits(t, sent_t_)) {
    t_known_ = false;
    if ((s = me_->SetTime(t)) < 0) return fail(s);
    sent_t_ = t, t_known_ = true;
  }
  if (shape_.states && (!x_known_ || !same_bits(x, sent_x_.data(), shape_.states))) {
    x_known_ = false;
    if ((s = me_->SetContinuousStates(x)) < 0) return fail(s);
    std::copy(x, x + shape_.states, sent_x_.begin());
    x_known_ = true;
  }
  return CICADA_OK;
}

// Inputs the FMU already holds (bit for bit) are not sent again. output() sends only the inputs
// some output reads directly (feedthrough_inputs_): the others may hold garbage there (block.h).
cicada_status FmuPlant::send_changed_inputs(const double* u, const std::vector<std::size_t>& which) {
  for (std::size_t k : which) {
    if (u_known_[k] && same_bits(u[k], sent_u_[k])) continue;
    u_known_[k] = 0;
    const cicada_status s = instance_->SetValue(fmu_->description().variables[shape_.inputs[k]], u[k]);
    if (s < 0) return fail(s);
    sent_u_[k] = u[k], u_known_[k] = 1;
  }
  return CICADA_OK;
}

cicada_status FmuPlant::output(double t, const double* x, const double* u, double* y) {
  cicada_status s = model_exchange() ? send_time_and_states(t, x) : CICADA_OK;
  if (s == CICADA_OK) s = send_inputs(u, feedthrough_inputs_);
  if (s != CICADA_OK) return s;
  if (outputs_float64_) {
    s = instance_->GetFloat64(output_vrs_, y);
    return s == CICADA_OK ? s : fail(s);
  }
  const cf::ModelDescription& md = fmu_->description();
  for (std::size_t k = 0; k < shape_.outputs.size(); ++k)
    if ((s = instance_->GetValue(md.variables[shape_.outputs[k]], y[k])) < 0) return fail(s);
  return CICADA_OK;
}

cicada_status FmuPlant::derivatives(double t, const double* x, const double* u, double* xdot) {
  cicada_status s = send_time_and_states(t, x);
  if (s == CICADA_OK) s = send_inputs(u, all_inputs_);
  if (s != CICADA_OK) return s;
  s = me_->GetDerivatives(xdot);
  return s == CICADA_OK ? s : fail(s);
}

cicada_status FmuPlant::update(double t, const double* u) {
  if (!cs_) {
    error_ = "update: " + fmu_->name() + " runs as model exchange, a continuous block";
    return CICADA_ERROR;
  }
  if (std::fabs(t - cs_->time()) > 1e-6 * shape_.step) {
    error_ = "update at t = " + number_text(t) + ", but " + fmu_->name() + " is at t = " + number_text(cs_->time()) +
             " (co-simulation steps by " + number_text(shape_.step) + " from the initial time)";
    return CICADA_ERROR;
  }
  cicada_status s = send_inputs(u, all_inputs_);
  if (s != CICADA_OK) return s;
  bool stop = false;
  s = cs_->DoStep(shape_.step, &stop);
  if (s < 0 || s == CICADA_WARNING) return fail(s);
  if (stop) {
    broken_ = true;
    error_ = fmu_->name() + " asked to terminate the simulation at t = " + number_text(cs_->time());
    return CICADA_ERROR;
  }
  return CICADA_OK;
}

cicada_status FmuPlant::indicators(double t, const double* x, const double* u, double* z) {
  cicada_status s = send_time_and_states(t, x);
  if (s == CICADA_OK) s = send_inputs(u, all_inputs_);
  if (s != CICADA_OK) return s;
  s = me_->GetEventIndicators(z);
  return s == CICADA_OK ? s : fail(s);
}

// An event of the graph at t (its own state event, its time event, a step event it asked for, or
// another block's): event mode, the event iteration (fmi2NewDiscreteStates /
// fmi3UpdateDiscreteStates until no new iteration is needed), back to continuous time, and the
// reinitialised state when valuesOfContinuousStatesChanged.
cicada_status FmuPlant::event(double t, double* x, const double* u, bool* states_changed) {
  *states_changed = false;
  cicada_status s = send_time_and_states(t, x);
  if (s == CICADA_OK) s = send_inputs(u, all_inputs_);
  if (s != CICADA_OK) return s;
  if ((s = me_->EnterEventMode()) < 0) return fail(s);
  cf::EventUpdate update;
  if ((s = me_->UpdateDiscreteStates(update)) < 0) return fail(s);
  return finish_event(update, t, x, states_changed);
}

cicada_status FmuPlant::finish_event(const cf::EventUpdate& update, double t, double* x, bool* states_changed) {
  if (update.terminate_requested) {
    broken_ = true;
    error_ = fmu_->name() + " asked to terminate the simulation at an event at t = " + number_text(t);
    return CICADA_ERROR;
  }
  next_time_ = update.next_event_time ? *update.next_event_time : HUGE_VAL;
  cicada_status s = me_->EnterContinuousTimeMode();
  if (s < 0) return fail(s);
  if (update.states_changed && shape_.states) {
    if ((s = me_->GetContinuousStates(x)) < 0) return fail(s);
    std::copy(x, x + shape_.states, sent_x_.begin());  // the FMU holds them
    x_known_ = true;
    *states_changed = true;
  }
  return CICADA_OK;
}

cicada_status FmuPlant::completed_step(double t, const double* x, const double* u, bool* enter_event) {
  *enter_event = false;
  cicada_status s = send_time_and_states(t, x);
  if (s == CICADA_OK) s = send_inputs(u, all_inputs_);
  if (s != CICADA_OK) return s;
  bool terminate = false;
  if ((s = me_->CompletedIntegratorStep(*enter_event, terminate)) < 0) return fail(s);
  if (terminate) {
    broken_ = true;
    error_ = fmu_->name() + " asked to terminate the simulation at t = " + number_text(t) +
             " (completedIntegratorStep)";
    return CICADA_ERROR;
  }
  return CICADA_OK;
}

}  // namespace cicada::fmu_plant
