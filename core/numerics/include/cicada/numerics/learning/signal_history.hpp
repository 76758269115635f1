// The past plant signals an NMPC needs at sample k: measured outputs y(k), y(k-1), ... and applied
// inputs u(k-1), u(k-2), ..., as deep as the regressor layout's largest lags (plus one sample, so
// that the regressor of the newest measurement, the one a learning model trains on, can be built).
#pragma once

#include <vector>

#include "cicada/numerics/learning/regressor_layout.hpp"

namespace cicada::numerics {

class SignalHistory {
 public:
  SignalHistory() = default;
  explicit SignalHistory(const RegressorLayout& layout);

  // Every past output = y0 (ny values) and every past input = u0 (nu values): a plant at rest.
  void Fill(const double* y0, const double* u0);
  void PushOutput(const double* y);  // y(k), the newest measurement
  void PushInput(const double* u);   // u(k), the input just applied
  void ReplaceNewestInput(const double* u);  // the u(k) just pushed was in fact u (nu values)

  // y_j(k - age) for age in [0, output_depth()); u_i(k - 1 - age) for age in [0, input_depth())
  // (between PushOutput(y(k)) and PushInput(u(k))).
  double output(int j, int age) const { return y_[Slot(y_next_, age, y_depth_) * ny_ + j]; }
  double input(int i, int age) const { return u_[Slot(u_next_, age, u_depth_) * nu_ + i]; }
  int output_depth() const { return y_depth_; }
  int input_depth() const { return u_depth_; }

  // The regressor whose target is the newest output y(k): entries y_j@l -> y_j(k - l) and
  // u_i@l -> u_i(k - l), in the order of slot m of the layout; x has room for its entries. Call it
  // after PushOutput(y(k)) and before PushInput(u(k)).
  void TargetRegressor(const RegressorLayout& layout, int m, double* x) const;

 private:
  static int Slot(int next, int age, int depth) { return (next - 1 - age + 2 * depth) % depth; }
  int nu_ = 0, ny_ = 0, u_depth_ = 1, y_depth_ = 1;
  std::vector<double> u_, y_;  // rings, newest at next - 1
  int u_next_ = 0, y_next_ = 0;
};

}  // namespace cicada::numerics
