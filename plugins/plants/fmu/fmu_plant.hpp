#pragma once
// One fmu plant instance: the opened FMU, its shape, the parameter values, and the FMI instance
// that runs an evaluation. Every running call returns the FMU's status mapped to cicada's (Discard
// -> DISCARD, Error and Fatal -> ERROR) with error() naming the FMU, the function, the time and
// the FMU's own log. Exceptions (bad parameters, an FMU that will not instantiate) are the C
// table's to catch.
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cicada/abi.h"
#include "cicada/fmi/instance.hpp"
#include "fmu_shape.hpp"

namespace cicada::fmu_plant {

class FmuPlant {
 public:
  // Opens the FMU (core/fmi's cache), decides the shape, checks and keeps the values. `params`
  // holds the static parameters and any of the FMU's (absent ones take the FMU's start).
  void configure(const nlohmann::json& params);
  const std::string& descriptor() const { return descriptor_; }
  int states() const { return static_cast<int>(shape_.states); }
  int inputs() const { return static_cast<int>(shape_.inputs.size()); }
  int outputs() const { return static_cast<int>(shape_.outputs.size()); }
  bool model_exchange() const { return shape_.interface == cf::Interface::model_exchange; }

  // A tunable slot: the descriptor's parameters in order (the four static ones are not tunable).
  void set_parameter(int32_t slot, double value);

  cicada_status init(double t0, double* x0);
  cicada_status output(double t, const double* x, const double* u, double* y);
  cicada_status derivatives(double t, const double* x, const double* u, double* xdot);
  cicada_status update(double t, const double* u);

  // Events (ABI 1.6), model exchange: indicators, the event iteration, completedIntegratorStep.
  int event_indicators() const { return static_cast<int>(shape_.event_indicators); }
  bool needs_completed_step() const { return shape_.needs_completed_step; }
  cicada_status indicators(double t, const double* x, const double* u, double* z);
  cicada_status event(double t, double* x, const double* u, bool* states_changed);
  double next_time_event() const { return next_time_; }
  cicada_status completed_step(double t, const double* x, const double* u, bool* enter_event);

  const std::string& error() const { return error_; }

 private:
  cicada_status start(double t0);  // a new evaluation: reset or instantiate, parameters, initialisation
  cicada_status finish_model_exchange_init(double* x0);
  cicada_status finish_event(const cf::EventUpdate& update, double t, double* x, bool* states_changed);
  // What the FMU must hold before a call at (t, x, u): compared here, inline (in a right-hand side
  // derivatives follows output at the same point, and sends nothing), sent out of line.
  cicada_status send_inputs(const double* u, const std::vector<std::size_t>& which) {
    for (std::size_t k : which)
      if (!u_known_[k] || !same_bits(u[k], sent_u_[k])) return send_changed_inputs(u, which);
    return CICADA_OK;
  }
  cicada_status send_time_and_states(double t, const double* x) {
    if (t_known_ && x_known_ && same_bits(t, sent_t_) && same_bits(x, sent_x_.data(), shape_.states)) return CICADA_OK;
    return send_changed_time_and_states(t, x);
  }
  cicada_status send_changed_inputs(const double* u, const std::vector<std::size_t>& which);
  cicada_status send_changed_time_and_states(double t, const double* x);
  static bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
  // n doubles equal bit for bit: a loop, not a call to memcmp, for the few states of a plant.
  static bool same_bits(const double* a, const double* b, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i)
      if (!same_bits(a[i], b[i])) return false;
    return true;
  }
  cicada_status fail(cicada_status s);  // keeps the instance's last_error()
  cf::Instance& instance() { return *instance_; }

  std::optional<cf::Fmu> fmu_;
  FmuSettings settings_;
  FmuShape shape_;
  std::string descriptor_;
  std::vector<double> values_;  // per FMU parameter (shape_.parameters)
  std::unique_ptr<cf::Instance> instance_;
  cf::ModelExchange* me_ = nullptr;  // instance_ as model exchange, or null
  cf::CoSimulation* cs_ = nullptr;   // instance_ as co-simulation, or null
  // What the FMU last received, so that output then derivatives at the same (t, x, u) send it once.
  std::vector<double> sent_u_, sent_x_;
  std::vector<unsigned char> u_known_;  // not vector<bool>: a byte test per input on the hot path
  std::vector<std::size_t> all_inputs_, feedthrough_inputs_;  // indices into shape_.inputs
  double sent_t_ = 0.0;
  bool t_known_ = false, x_known_ = false;
  double next_time_ = HUGE_VAL;  // model exchange: the FMU's next time event (nextEventTime)
  bool broken_ = false;  // the last evaluation ended in Error or Fatal: instantiate anew
  std::vector<std::uint32_t> output_vrs_;  // every output a float64: one GetFloat64 call
  bool outputs_float64_ = false;
  std::string error_;
};

}  // namespace cicada::fmu_plant
