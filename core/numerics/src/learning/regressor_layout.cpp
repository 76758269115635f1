#include "cicada/numerics/learning/regressor_layout.hpp"

#include <algorithm>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace cicada::numerics {
namespace {

std::string Slot(int m) { return "prediction model " + std::to_string(m); }

std::string Predicts(const ModelSlot& s) {
  std::string t;
  for (int j : s.predicts) t += (t.empty() ? "y" : ", y") + std::to_string(j);
  return t;
}

void CheckSlot(int m, const ModelSlot& s, int nu, int ny) {
  if (s.predicts.empty()) throw std::invalid_argument(Slot(m) + ": predicts no output");
  if (s.regressor.empty()) throw std::invalid_argument(Slot(m) + ": its regressor is empty");
  for (int j : s.predicts)
    if (j < 0 || j >= ny)
      throw std::invalid_argument(Slot(m) + ": predicts y" + std::to_string(j) + ", but the plant has " +
                                  std::to_string(ny) + " outputs");
  for (size_t e = 0; e < s.regressor.size(); ++e) {
    const RegressorEntry& r = s.regressor[e];
    const int n = r.signal == Signal::Input ? nu : ny;
    const char* what = r.signal == Signal::Input ? "u" : "y";
    const std::string at = Slot(m) + ", regressor entry " + std::to_string(e);
    if (r.index < 0 || r.index >= n)
      throw std::invalid_argument(at + ": " + what + std::to_string(r.index) + " does not exist (the plant has " +
                                  std::to_string(n) + (r.signal == Signal::Input ? " inputs)" : " outputs)"));
    if (r.lag < 1 || r.lag > RegressorLayout::kMaxLag)
      throw std::invalid_argument(at + ": lag " + std::to_string(r.lag) + " is outside [1, " +
                                  std::to_string(RegressorLayout::kMaxLag) + "]");
  }
}

[[noreturn]] void Bad(const std::string& pointer, const std::string& what) {
  throw std::invalid_argument("regressor layout " + pointer + ": " + what);
}

int IntAt(const nlohmann::json& j, const char* key, const std::string& ptr, int lo, int hi) {
  if (!j.is_object() || !j.contains(key)) Bad(ptr, std::string("missing key \"") + key + "\"");
  const auto& v = j.at(key);
  if (!v.is_number_integer() || v.get<long long>() < lo || v.get<long long>() > hi)
    Bad(ptr + "/" + key, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v.get<int>();
}

RegressorEntry EntryFromJson(const nlohmann::json& j, const std::string& ptr) {
  RegressorEntry e;
  if (!j.is_object() || !j.contains("signal")) Bad(ptr, "missing key \"signal\"");
  const auto& s = j.at("signal");
  if (s == "u") e.signal = Signal::Input;
  else if (s == "y") e.signal = Signal::Output;
  else Bad(ptr + "/signal", "must be \"u\" (an input) or \"y\" (an output)");
  e.index = IntAt(j, "index", ptr, 0, 1 << 20);
  e.lag = IntAt(j, "lag", ptr, 1, RegressorLayout::kMaxLag);
  for (auto it = j.begin(); it != j.end(); ++it)
    if (it.key() != "signal" && it.key() != "index" && it.key() != "lag") Bad(ptr + "/" + it.key(), "unknown key");
  return e;
}

}  // namespace

RegressorLayout::RegressorLayout(int inputs, int outputs, std::vector<ModelSlot> models)
    : inputs_(inputs), outputs_(outputs), models_(std::move(models)) {
  if (inputs_ < 1 || outputs_ < 1) throw std::invalid_argument("regressor layout: needs at least one input and one output");
  if (models_.empty()) throw std::invalid_argument("regressor layout: no prediction model");
  std::vector<int> owner(outputs_, -1);
  for (int m = 0; m < static_cast<int>(models_.size()); ++m) {
    CheckSlot(m, models_[m], inputs_, outputs_);
    for (int j : models_[m].predicts) {
      if (owner[j] >= 0)
        throw std::invalid_argument("regressor layout: y" + std::to_string(j) + " is predicted by both " + Slot(owner[j]) +
                                    " and " + Slot(m));
      owner[j] = m;
    }
    for (const RegressorEntry& e : models_[m].regressor) {
      int& deepest = e.signal == Signal::Input ? max_input_lag_ : max_output_lag_;
      deepest = std::max(deepest, e.lag);
    }
  }
  for (int j = 0; j < outputs_; ++j)
    if (owner[j] < 0) throw std::invalid_argument("regressor layout: no prediction model predicts y" + std::to_string(j));
}

RegressorLayout RegressorLayout::FromJson(const std::string& text) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    Bad("", "not valid JSON (at byte " + std::to_string(e.byte) + ")");
  }
  const int nu = IntAt(j, "inputs", "", 1, 1 << 20), ny = IntAt(j, "outputs", "", 1, 1 << 20);
  if (!j.contains("models") || !j.at("models").is_array()) Bad("/models", "must be an array of models");
  std::vector<ModelSlot> slots;
  for (size_t m = 0; m < j.at("models").size(); ++m) {
    const auto& jm = j.at("models")[m];
    const std::string ptr = "/models/" + std::to_string(m);
    if (!jm.is_object() || !jm.contains("predicts") || !jm.at("predicts").is_array())
      Bad(ptr + "/predicts", "must be an array of output indices");
    if (!jm.contains("regressor") || !jm.at("regressor").is_array())
      Bad(ptr + "/regressor", "must be an array of entries");
    ModelSlot s;
    for (size_t o = 0; o < jm.at("predicts").size(); ++o) {
      const auto& v = jm.at("predicts")[o];
      if (!v.is_number_integer() || v.get<long long>() < 0 || v.get<long long>() >= ny)
        Bad(ptr + "/predicts/" + std::to_string(o), "must be an output index in [0, " + std::to_string(ny - 1) + "]");
      s.predicts.push_back(v.get<int>());
    }
    for (size_t e = 0; e < jm.at("regressor").size(); ++e)
      s.regressor.push_back(EntryFromJson(jm.at("regressor")[e], ptr + "/regressor/" + std::to_string(e)));
    slots.push_back(std::move(s));
  }
  for (auto it = j.begin(); it != j.end(); ++it)
    if (it.key() != "inputs" && it.key() != "outputs" && it.key() != "models") Bad("/" + it.key(), "unknown key");
  return RegressorLayout(nu, ny, std::move(slots));
}

void RegressorLayout::CheckModel(int m, int model_inputs, int model_outputs, const std::string& name) const {
  const ModelSlot& s = models_.at(m);
  const std::string who = (name.empty() ? "" : name + ": ") + Slot(m) + " (predicts " + Predicts(s) + ")";
  if (model_inputs != static_cast<int>(s.regressor.size()))
    throw std::invalid_argument(who + " has " + std::to_string(model_inputs) + " inputs; its regressor in the layout has " +
                                std::to_string(s.regressor.size()) + " entries");
  if (model_outputs != static_cast<int>(s.predicts.size()))
    throw std::invalid_argument(who + " has " + std::to_string(model_outputs) + " outputs; the layout has it predict " +
                                std::to_string(s.predicts.size()));
}

}  // namespace cicada::numerics
