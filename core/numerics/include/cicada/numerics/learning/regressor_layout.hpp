// The regressor layout of an NMPC's prediction models, as data (thesis eqs. 158, 178, 182-183).
//
// The plant has inputs u_0..u_{nu-1} and outputs y_0..y_{ny-1}. Each prediction model predicts
// one or more outputs at time t from a regressor: an ordered list of entries "input u_i at lag l"
// (u_i(t - l)) or "output y_j at lag l" (y_j(t - l)), l >= 1. Every output is predicted by exactly
// one model, so over the horizon the models are chained: one model's prediction at t feeds
// another's regressor at t + l. Examples (docs/nmpc.md gives their JSON):
//   NARX, eq. (178): one model predicts y0 from y0@1, y0@2, u0@1, u0@2, u0@3.
//   CSTR, eqs. (182)-(183): u0 = Tj, y0 = cA, y1 = T; model 0 predicts y0, model 1 predicts y1,
//   both from u0@1, y0@1, y1@1.
#pragma once

#include <string>
#include <vector>

namespace cicada::numerics {

enum class Signal { Input, Output };

struct RegressorEntry {
  Signal signal = Signal::Output;
  int index = 0;  // u_index or y_index
  int lag = 1;    // >= 1
};

struct ModelSlot {
  std::vector<int> predicts;             // output indices, in the order of the model's outputs
  std::vector<RegressorEntry> regressor; // in the order of the model's inputs
};

class RegressorLayout {
 public:
  static constexpr int kMaxLag = 1000;

  RegressorLayout() = default;
  // Throws std::invalid_argument naming the model and entry: sizes < 1, an index out of range, a
  // lag outside [1, kMaxLag], an empty regressor, an output predicted by no model or by two.
  RegressorLayout(int inputs, int outputs, std::vector<ModelSlot> models);

  // {"inputs": nu, "outputs": ny, "models": [{"predicts": [0], "regressor":
  //   [{"signal": "y", "index": 0, "lag": 1}, {"signal": "u", "index": 0, "lag": 1}, ...]}, ...]}
  // Errors (std::invalid_argument) name the JSON pointer of the offending value, e.g.
  // "/models/1/regressor/0/lag: must be an integer in [1, 1000]".
  static RegressorLayout FromJson(const std::string& text);

  int inputs() const { return inputs_; }
  int outputs() const { return outputs_; }
  int models() const { return static_cast<int>(models_.size()); }
  const ModelSlot& model(int m) const { return models_[m]; }
  int max_input_lag() const { return max_input_lag_; }    // 0 when no regressor uses an input
  int max_output_lag() const { return max_output_lag_; }  // 0 when no regressor uses an output

  // Throws std::invalid_argument when a model with model_inputs inputs and model_outputs outputs
  // does not fit slot m ("prediction model 1 (predicts y1) has 2 inputs; its regressor in the
  // layout has 3 entries"). `name` prefixes the message when not empty.
  void CheckModel(int m, int model_inputs, int model_outputs, const std::string& name = "") const;

 private:
  int inputs_ = 0, outputs_ = 0;
  std::vector<ModelSlot> models_;
  int max_input_lag_ = 0, max_output_lag_ = 0;
};

}  // namespace cicada::numerics
