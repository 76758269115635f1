// The run of an exported component: the FMI 2.0 co-simulation states mapped onto the block's
// lifecycle (block.h). The block is created, configured and inited when it is first needed
// (an output read in initialisation mode, or exitInitializationMode), with the parameter values
// the importer set; a parameter set after that in initialisation mode starts it again.
#include <algorithm>
#include <cmath>

#include "exported_component.hpp"

namespace cicada::fmi_export {


// Every declared parameter as the export wrote it, with the FMI parameters' current values.
std::string ExportedComponent::ConfiguredParams() const {
  nlohmann::json params = manifest_.params;
  for (size_t i = 0; i < manifest_.parameters.size(); ++i) {
    const ExportedParameter& p = manifest_.parameters[i];
    const double v = values_[i];
    nlohmann::json value = p.type == "boolean" ? nlohmann::json(v != 0.0)
                           : p.type == "integer" ? nlohmann::json(static_cast<int64_t>(std::llround(v)))
                                                 : nlohmann::json(v);
    if (p.element >= 0) params[p.name][static_cast<size_t>(p.element)] = value;
    else params[p.name] = value;
  }
  return params.dump();
}

fmi2Status ExportedComponent::StartBlock() {
  if (block_) return fmi2OK;
  cicada_block b = nullptr;
  if (api_->create(&host_, this, &b) != CICADA_OK || !b) {
    state_ = State::failed;
    return Refuse("create of " + manifest_.component + " failed");
  }
  block_ = b;
  const std::string params = ConfiguredParams();
  cicada_status s = api_->configure(block_, params.c_str());
  if (s < 0) return Fail(s == CICADA_DISCARD ? CICADA_ERROR : s, "configure");
  s = api_->init(block_, start_time_, nullptr, 0);
  y_current_ = false;
  const fmi2Status status = Fail(s, "init");
  if (s == CICADA_DISCARD) DropBlock();  // infeasible parameters: the importer may set others
  return status;
}

void ExportedComponent::DropBlock() {
  if (block_) api_->destroy(block_);
  block_ = nullptr;
  y_current_ = false;
}

fmi2Status ExportedComponent::RefreshOutputs() {
  if (y_current_) return fmi2OK;
  if (!block_) {
    const fmi2Status s = StartBlock();
    if (s != fmi2OK && s != fmi2Warning) return s;
  }
  const cicada_status s = api_->output(block_, time_, nullptr, 0, u_.data(), manifest_.nu, y_.data(), manifest_.ny);
  if (s >= 0) y_current_ = true;
  return Fail(s, "output");
}

fmi2Status ExportedComponent::SetupExperiment(double start_time) {
  if (!In({State::instantiated}, "fmi2SetupExperiment")) return fmi2Error;
  start_time_ = time_ = start_time;
  return fmi2OK;
}

fmi2Status ExportedComponent::EnterInitialization() {
  if (!In({State::instantiated}, "fmi2EnterInitializationMode")) return fmi2Error;
  state_ = State::initialization;
  return fmi2OK;
}

fmi2Status ExportedComponent::ExitInitialization() {
  if (!In({State::initialization}, "fmi2ExitInitializationMode")) return fmi2Error;
  const fmi2Status s = StartBlock();
  if (s == fmi2OK || s == fmi2Warning) state_ = State::stepping;
  return s;
}

fmi2Status ExportedComponent::Terminate() {
  if (!In({State::stepping, State::initialization}, "fmi2Terminate")) return fmi2Error;
  state_ = State::terminated;
  return fmi2OK;
}

// Back to just instantiated: the block gone, the parameters and inputs at their starts.
fmi2Status ExportedComponent::Reset() {
  DropBlock();
  for (size_t i = 0; i < values_.size(); ++i) values_[i] = manifest_.parameters[i].start;
  std::fill(u_.begin(), u_.end(), 0.0);
  start_time_ = time_ = 0;
  state_ = State::instantiated;
  return fmi2OK;
}

// One update per sample hit in [t, t + h): h must be a whole number of sample times, since the
// component only changes at its hits and its outputs are held between them.
fmi2Status ExportedComponent::DoStep(double t, double h) {
  if (!In({State::stepping}, "fmi2DoStep")) return fmi2Error;
  const double ts = manifest_.sample_time;
  const double hits = std::round(h / ts);
  if (!(hits >= 1) || std::fabs(hits * ts - h) > 1e-9 * h)
    return Refuse("fmi2DoStep: the communication step " + Number(h) + " is not a whole number of the component's sample time " + Number(ts));
  if (std::fabs(t - time_) > 1e-9 * std::max(1.0, std::fabs(t)))
    return Refuse("fmi2DoStep from t = " + Number(t) + ", but the FMU is at t = " + Number(time_) + " (no rollback)");
  for (long k = 0; k < static_cast<long>(hits); ++k) {
    time_ = t + static_cast<double>(k) * ts;
    const cicada_status s = api_->update(block_, time_, u_.data(), manifest_.nu);
    if (s < 0) return Fail(s, "update");
  }
  time_ = t + h;
  y_current_ = false;
  return fmi2OK;
}

}  // namespace cicada::fmi_export
