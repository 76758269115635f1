#include "cicada/numerics/learning/signal_history.hpp"

#include <algorithm>

namespace cicada::numerics {

SignalHistory::SignalHistory(const RegressorLayout& layout)
    : nu_(layout.inputs()),
      ny_(layout.outputs()),
      u_depth_(std::max(1, layout.max_input_lag())),
      y_depth_(layout.max_output_lag() + 1),
      u_(static_cast<size_t>(u_depth_ * nu_), 0.0),
      y_(static_cast<size_t>(y_depth_ * ny_), 0.0) {}

void SignalHistory::Fill(const double* y0, const double* u0) {
  for (int a = 0; a < y_depth_; ++a) std::copy(y0, y0 + ny_, y_.begin() + a * ny_);
  for (int a = 0; a < u_depth_; ++a) std::copy(u0, u0 + nu_, u_.begin() + a * nu_);
  y_next_ = u_next_ = 0;
}

void SignalHistory::PushOutput(const double* y) {
  std::copy(y, y + ny_, y_.begin() + y_next_ * ny_);
  y_next_ = (y_next_ + 1) % y_depth_;
}

void SignalHistory::PushInput(const double* u) {
  std::copy(u, u + nu_, u_.begin() + u_next_ * nu_);
  u_next_ = (u_next_ + 1) % u_depth_;
}

void SignalHistory::ReplaceNewestInput(const double* u) {
  std::copy(u, u + nu_, u_.begin() + Slot(u_next_, 0, u_depth_) * nu_);
}

void SignalHistory::TargetRegressor(const RegressorLayout& layout, int m, double* x) const {
  const auto& reg = layout.model(m).regressor;
  for (size_t e = 0; e < reg.size(); ++e)
    x[e] = reg[e].signal == Signal::Output ? output(reg[e].index, reg[e].lag) : input(reg[e].index, reg[e].lag - 1);
}

}  // namespace cicada::numerics
