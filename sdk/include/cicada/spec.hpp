// cicada/spec.hpp — a component's declarations (ports, state, parameters, sample time), turned
// into the JSON descriptor the host reads. Part of the header-only C++ layer of the SDK.
//
// A component class declares itself once, in a static function:
//
//   static void Declare(cicada::Spec<Pid>& s) {
//     s.Summary("Discrete PID in velocity form");
//     s.Input("r"); s.Input("y"); s.Output("u").DependsOn({"r", "y"});
//     s.Real("kp", &Pid::kp_, 1.0).Bounds(0, 100).Tunable("pid");
//     s.SampleTime("dt");
//   }
//
// A block that predicts with models (ABI 1.4, cicada/model.h) declares a slot per model; the
// experiment names the model type for each slot, and the host binds it (Block::BoundModel):
//
//     s.ModelSlot("ca").Inputs("n_regressors").Outputs(1).Doc("one-step model of cA");
//
// Parameters are bound to data members, so the SDK sets them and the class only reads them.
#pragma once

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace cicada {

// [mutability] Who may change a parameter, and when (FMI's variability, for tuning).
enum class Mutability {
  Structural,  // fixes sizes; set before anything is created
  Fixed,       // set once per experiment
  Tunable,     // set between runs: the only class optimizers touch
  Online,      // changed by the component itself (adaptive laws); reported, never set
};
// [mutability]

enum class ParamType { Real, Integer, Boolean, String };

inline const char* ToString(Mutability m) {
  switch (m) {
    case Mutability::Structural: return "structural";
    case Mutability::Fixed: return "fixed";
    case Mutability::Tunable: return "tunable";
    case Mutability::Online: return "online";
  }
  return "fixed";
}

inline const char* ToString(ParamType t) {
  switch (t) {
    case ParamType::Real: return "real";
    case ParamType::Integer: return "integer";
    case ParamType::Boolean: return "boolean";
    case ParamType::String: return "string";
  }
  return "real";
}

// A size is either a number or the name of an integer structural parameter.
struct Size {
  Size(int n) : value(n) {}  // NOLINT: implicit on purpose, Input("u", 3)
  Size(const char* name) : param(name) {}  // NOLINT
  int value = 1;
  std::string param;
  nlohmann::json ToJson() const { return param.empty() ? nlohmann::json(value) : nlohmann::json(param); }
};

template <class T>
class Spec {
 public:
  struct Port {
    std::string name;
    Size size{1};
    std::string unit;
    bool has_depends = false;
    std::vector<std::string> depends_on;
    bool has_range = false;
    double lo = 0, hi = 0;
    std::string doc;
    std::vector<std::string> elements, element_units;  // optional, one per element
  };

  // A model the block predicts with (ABI 1.4): its widths, each a number or an integer
  // structural parameter's name, checked against the bound model's model_sizes before anything
  // runs.
  struct ModelSlotDecl {
    std::string name;
    Size inputs{1}, outputs{1};
    std::string doc;
  };

  struct Param {
    std::string name;
    ParamType type = ParamType::Real;
    nlohmann::json default_value;
    double lo = -std::numeric_limits<double>::infinity();
    double hi = std::numeric_limits<double>::infinity();
    std::string unit, group, doc;
    std::vector<std::string> choices;
    // A string naming a file or folder ("file" | "folder"; "" = not a path): the host resolves a
    // relative value against the config's folder and refuses a missing one, before the plugin
    // sees it. path_words are values that are not paths (rbf_backstepping's "none").
    std::string path_kind;
    std::vector<std::string> path_words;
    Mutability mutability = Mutability::Fixed;
    double T::*real = nullptr;
    // Vector parameters (real only): `size` elements, each a tunable slot of its own.
    bool is_vector = false;
    Size size{1};
    std::vector<double> T::*real_vector = nullptr;
    int T::*integer = nullptr;
    bool T::*boolean = nullptr;
    std::string T::*text = nullptr;
  };

  // Chainable handles; they index into the spec, so they stay valid as it grows.
  class PortRef {
   public:
    PortRef(std::vector<Port>* v, size_t i) : v_(v), i_(i) {}
    PortRef& Unit(std::string u) { p().unit = std::move(u); return *this; }
    PortRef& Doc(std::string d) { p().doc = std::move(d); return *this; }
    // Which inputs this output reads directly (feedthrough); the builder orders blocks by it.
    // Without DependsOn the host assumes the conservative default for the kind: plants and
    // trajectories read no input directly, every other kind reads all of its inputs.
    PortRef& DependsOn(std::initializer_list<const char*> inputs) {
      p().has_depends = true;
      p().depends_on.assign(inputs.begin(), inputs.end());
      return *this;
    }
    // Leaving [lo, hi] ends the simulation as "diverged".
    PortRef& SafeRange(double lo, double hi) {
      p().has_range = true; p().lo = lo; p().hi = hi; return *this;
    }
    // Names of a vector port's elements, in order (one per element of a numeric size), so that
    // the CSV headers and plots read "plant.effluent[S_NH]" instead of "plant.effluent[9]". A
    // descriptor key ("elements") that hosts before it ignore: no ABI version change.
    PortRef& Elements(std::vector<std::string> names) { p().elements = std::move(names); return *this; }
    // Each element's unit where they differ (one per element; "element_units"), else Unit() holds.
    PortRef& ElementUnits(std::vector<std::string> units) { p().element_units = std::move(units); return *this; }
   private:
    Port& p() { return (*v_)[i_]; }
    std::vector<Port>* v_;
    size_t i_;
  };

  class ParamRef {
   public:
    ParamRef(std::vector<Param>* v, size_t i) : v_(v), i_(i) {}
    ParamRef& Bounds(double lo, double hi) { p().lo = lo; p().hi = hi; return *this; }
    ParamRef& Unit(std::string u) { p().unit = std::move(u); return *this; }
    ParamRef& Doc(std::string d) { p().doc = std::move(d); return *this; }
    ParamRef& Choices(std::initializer_list<const char*> c) { p().choices.assign(c.begin(), c.end()); return *this; }
    // The value names a file (a folder): the host hands the plugin an absolute path, a relative one
    // taken from the config's folder, and refuses a missing one naming the path it tried.
    ParamRef& File(std::initializer_list<const char*> words = {}) { return Path("file", words); }
    ParamRef& Folder(std::initializer_list<const char*> words = {}) { return Path("folder", words); }
    ParamRef& Tunable(std::string group) {
      p().mutability = Mutability::Tunable; p().group = std::move(group); return *this;
    }
    ParamRef& Structural() { p().mutability = Mutability::Structural; return *this; }
    ParamRef& Online() { p().mutability = Mutability::Online; return *this; }
   private:
    ParamRef& Path(const char* kind, std::initializer_list<const char*> words) {
      p().path_kind = kind; p().path_words.assign(words.begin(), words.end()); return *this;
    }
    Param& p() { return (*v_)[i_]; }
    std::vector<Param>* v_;
    size_t i_;
  };

  class ModelSlotRef {
   public:
    ModelSlotRef(std::vector<ModelSlotDecl>* v, size_t i) : v_(v), i_(i) {}
    ModelSlotRef& Inputs(Size n) { (*v_)[i_].inputs = n; return *this; }
    ModelSlotRef& Outputs(Size n) { (*v_)[i_].outputs = n; return *this; }
    ModelSlotRef& Doc(std::string d) { (*v_)[i_].doc = std::move(d); return *this; }
   private:
    std::vector<ModelSlotDecl>* v_;
    size_t i_;
  };

  void Summary(std::string s) { summary_ = std::move(s); }
  // The unit of the block's time (and so of its sample time and t in the outputs), "s" unless
  // declared: BSM1 runs in days ("d"). A descriptor key ("time_unit") older hosts ignore.
  void TimeUnit(std::string u) { time_unit_ = std::move(u); }
  void Version(std::string v) { version_ = std::move(v); }

  PortRef Input(std::string name, Size size = 1, std::string unit = "") {
    Port p; p.name = std::move(name); p.size = size; p.unit = std::move(unit);
    inputs_.push_back(std::move(p));
    return PortRef(&inputs_, inputs_.size() - 1);
  }
  PortRef Output(std::string name, Size size = 1, std::string unit = "") {
    Port p; p.name = std::move(name); p.size = size; p.unit = std::move(unit);
    outputs_.push_back(std::move(p));
    return PortRef(&outputs_, outputs_.size() - 1);
  }

  // A named model slot (ABI 1.4); 1 input and 1 output unless said otherwise.
  ModelSlotRef ModelSlot(std::string name) {
    for (auto& m : slots_)
      if (m.name == name) throw std::logic_error("model slot '" + name + "' declared twice");
    ModelSlotDecl m; m.name = std::move(name);
    slots_.push_back(std::move(m));
    return ModelSlotRef(&slots_, slots_.size() - 1);
  }

  ParamRef Real(std::string name, double T::*m, double def) {
    Param p; p.name = std::move(name); p.type = ParamType::Real; p.default_value = def; p.real = m;
    return Add(std::move(p));
  }
  // A real vector of `size` elements (a number or an integer structural parameter's name). A config
  // gives an array of that length, or one number for every element. When tunable, each element
  // is a tunable of its own, named "block.name[i]".
  ParamRef RealVector(std::string name, std::vector<double> T::*m, Size size, double def) {
    Param p; p.name = std::move(name); p.type = ParamType::Real; p.default_value = def;
    p.is_vector = true; p.size = size; p.real_vector = m;
    return Add(std::move(p));
  }
  ParamRef Integer(std::string name, int T::*m, int def) {
    Param p; p.name = std::move(name); p.type = ParamType::Integer; p.default_value = def; p.integer = m;
    return Add(std::move(p));
  }
  ParamRef Boolean(std::string name, bool T::*m, bool def) {
    Param p; p.name = std::move(name); p.type = ParamType::Boolean; p.default_value = def; p.boolean = m;
    p.lo = 0; p.hi = 1;
    return Add(std::move(p));
  }
  ParamRef String(std::string name, std::string T::*m, std::string def) {
    Param p; p.name = std::move(name); p.type = ParamType::String; p.default_value = std::move(def); p.text = m;
    return Add(std::move(p));
  }

  // Number of continuous states: a number or an integer structural parameter's name.
  void States(Size n) { states_ = n; }
  // 0 = continuous (evaluated whenever the host needs it); > 0 = discrete period [s];
  // or the name of a real parameter holding the period.
  void SampleTime(double ts) { sample_time_ = ts; sample_param_.clear(); }
  void SampleTime(const char* param) { sample_param_ = param; }
  // Preferred integrator for a continuous block: "cvode" (stiff), "arkode" (explicit RK), "rk4".
  void Integrator(std::string name) { integrator_ = std::move(name); }
  // Optimizers: whether the host may ask for more than one candidate at a time.
  void SequentialOnly() { sequential_only_ = true; max_batch_ = 1; }
  void MaxBatch(int n) { max_batch_ = n; }

  const std::vector<Param>& parameters() const { return params_; }
  const std::vector<Port>& inputs() const { return inputs_; }
  const std::vector<Port>& outputs() const { return outputs_; }
  const Size& states() const { return states_; }
  const std::vector<ModelSlotDecl>& model_slots() const { return slots_; }

  nlohmann::json ToJson(const char* kind, const char* name) const {
    using nlohmann::json;
    json d;
    d["kind"] = kind;
    d["name"] = name;
    d["version"] = version_;
    d["summary"] = summary_;
    json ins = json::array();
    auto port = [](const Port& p) {
      json o = {{"name", p.name}, {"size", p.size.ToJson()}, {"unit", p.unit}, {"doc", p.doc}};
      if (!p.elements.empty()) o["elements"] = p.elements;
      if (!p.element_units.empty()) o["element_units"] = p.element_units;
      return o;
    };
    for (auto& p : inputs_) ins.push_back(port(p));
    json outs = json::array();
    for (auto& p : outputs_) {
      json o = port(p);
      if (p.has_depends) o["depends_on"] = p.depends_on;
      if (p.has_range) o["safe_range"] = {p.lo, p.hi};
      outs.push_back(o);
    }
    json ps = json::array();
    for (auto& p : params_) {
      json j = {{"name", p.name}, {"type", ToString(p.type)}, {"default", p.default_value},
                {"unit", p.unit}, {"mutability", ToString(p.mutability)}, {"doc", p.doc}};
      if (p.type != ParamType::String) {
        // JSON has no infinity: unbounded sides are null.
        j["min"] = std::isfinite(p.lo) ? json(p.lo) : json(nullptr);
        j["max"] = std::isfinite(p.hi) ? json(p.hi) : json(nullptr);
      }
      if (!p.group.empty()) j["group"] = p.group;
      if (p.is_vector) j["size"] = p.size.ToJson();
      if (!p.choices.empty()) j["choices"] = p.choices;
      if (!p.path_kind.empty()) j["path"] = p.path_kind;
      if (!p.path_words.empty()) j["path_words"] = p.path_words;
      ps.push_back(j);
    }
    d["inputs"] = ins;
    d["outputs"] = outs;
    d["parameters"] = ps;
    d["states"] = states_.ToJson();
    if (!slots_.empty()) {
      json ms = json::array();
      for (auto& m : slots_)
        ms.push_back({{"name", m.name}, {"inputs", m.inputs.ToJson()}, {"outputs", m.outputs.ToJson()}, {"doc", m.doc}});
      d["models"] = ms;
    }
    if (sample_param_.empty()) d["sample_time"] = sample_time_; else d["sample_time"] = sample_param_;
    if (!integrator_.empty()) d["integrator"] = integrator_;
    if (!time_unit_.empty()) d["time_unit"] = time_unit_;
    d["sequential_only"] = sequential_only_;
    d["max_batch"] = max_batch_;
    return d;
  }

 private:
  ParamRef Add(Param p) {
    for (auto& q : params_)
      if (q.name == p.name) throw std::logic_error("parameter '" + p.name + "' declared twice");
    params_.push_back(std::move(p));
    return ParamRef(&params_, params_.size() - 1);
  }

  std::string summary_, version_ = "1.0.0", integrator_, sample_param_, time_unit_;
  std::vector<Port> inputs_, outputs_;
  std::vector<Param> params_;
  std::vector<ModelSlotDecl> slots_;
  Size states_{0};
  double sample_time_ = 0.0;
  bool sequential_only_ = false;
  int max_batch_ = 0;  // 0 = any
};

}  // namespace cicada
