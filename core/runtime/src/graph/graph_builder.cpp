#include "cicada/runtime/graph_builder.hpp"
#include "cicada/runtime/message_text.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include <boost/algorithm/string/join.hpp>
#include <boost/filesystem.hpp>
#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/strong_components.hpp>
#include <boost/graph/topological_sort.hpp>

#include "cicada/runtime/configured_shape.hpp"
#include "cicada/runtime/file_parameter.hpp"
#include "cicada/runtime/integrator.hpp"
#include "cicada/runtime/whole_number.hpp"
#include "config/config_access.hpp"
#include "graph/model_service.hpp"

namespace cicada::runtime {

namespace {

const std::vector<std::string> kTopKeys = {"name", "description", "plugin_paths", "components",
                                           "connections", "simulation", "task",
                                           "provenance"};  // a run folder's record (provenance.hpp): not read
const std::vector<std::string> kComponentKeys = {"type", "params", "models", "doc"};
const std::vector<std::string> kModelKeys = {"type", "params", "doc"};
const std::vector<std::string> kSimulationKeys = {"t0", "t_end", "dt", "integrator", "loop", "rtol",
                                                  "atol", "max_step", "max_order", "log", "linear_solver",
                                                  "max_log_mb"};
const std::vector<std::string> kTaskKeys = {"kind", "objective", "optimizer", "tunables", "seed",
                                            "threads", "max_evaluations", "divergence_penalty",
                                            "tracking", "methods", "runs", "reference", "threshold",
                                            "converged_decimals", "best_signals", "isolate",
                                            "evaluation_timeout_s"};
const std::vector<std::string> kTunableKeys = {"only", "exclude", "groups", "bounds"};

std::string Trim(const std::string& s) {
  size_t a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

// Splits "block.port" at the first dot.
bool SplitEndpoint(const std::string& s, std::string& block, std::string& port) {
  auto dot = s.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == s.size()) return false;
  block = s.substr(0, dot);
  port = s.substr(dot + 1);
  return true;
}

bool DefaultFeedthrough(const std::string& kind) { return kind != "plant" && kind != "trajectory"; }

}  // namespace

GraphBuilder::GraphBuilder(const JsonDocument& doc, const PluginRegistry& registry, BuildOptions options)
    : doc_(doc), registry_(registry), options_(options) {}

void GraphBuilder::Error(const std::string& pointer, const std::string& message) {
  errors_.push_back(doc_.At(pointer, message));
}

namespace {

// Where a parameter's errors go: the document names file:line:col for a JSON pointer.
struct ParamErrors {
  const JsonDocument& doc;
  std::vector<Diagnostic>& errors;
  void operator()(const std::string& at, const std::string& m) { errors.push_back(doc.At(at, m)); }
};

// A vector parameter: a number broadcast to n elements, or an array of n numbers within bounds.
void ResolveVector(ParamErrors& Error, const std::string& pp, const ParamInfo& p, const Json& v, Json& out) {
  int n = p.size;
  if (!p.size_param.empty()) {
    if (!out.contains(p.size_param) || !out[p.size_param].is_number_integer()) return;  // reported already
    n = out[p.size_param].get<int>();
  }
  Json arr = Json::array();
  if (v.is_number()) for (int i = 0; i < n; ++i) arr.push_back(v);
  else if (v.is_array()) arr = v;
  if (!v.is_number() && !(v.is_array() && static_cast<int>(v.size()) == n)) {
    Error(pp, "parameter '" + p.name + "' must be a number or an array of " + std::to_string(n) + " numbers");
    return;
  }
  for (size_t i = 0; i < arr.size(); ++i) {
    if (!arr[i].is_number()) {
      Error(pp, "parameter '" + p.name + "' must hold numbers, got " + arr[i].dump());
      return;
    }
    if (!(arr[i].get<double>() >= p.lo && arr[i].get<double>() <= p.hi)) {
      Error(pp, "parameter '" + p.name + "'[" + std::to_string(i) + "] = " + arr[i].dump() +
                    " is outside its bounds [" + Json(p.lo).dump() + ", " + Json(p.hi).dump() + "]");
      return;
    }
  }
  out[p.name] = arr;
}

// A real or integer scalar: a number, whole for an integer, within bounds.
bool NumberValid(ParamErrors& Error, const std::string& pp, const ParamInfo& p, const Json& v) {
  if (!v.is_number()) {
    Error(pp, "parameter '" + p.name + "' must be " + (p.type == "real" ? "a number" : "an integer") +
                  ", got " + v.dump());
    return false;
  }
  double x = v.get<double>();
  if (p.type == "integer" && ReadWhole(v, INT64_MIN, INT64_MAX).verdict == WholeNumber::Verdict::kNotWhole) {
    Error(pp, "parameter '" + p.name + "' must be a whole number, got " + v.dump());
    return false;
  }
  if (!(x >= p.lo && x <= p.hi) ||
      (p.type == "integer" && ReadWhole(v, INT64_MIN, INT64_MAX).verdict != WholeNumber::Verdict::kWhole)) {
    Error(pp, "parameter '" + p.name + "' = " + v.dump() + " is outside its bounds [" +
                  Json(p.lo).dump() + ", " + Json(p.hi).dump() + "]");
    return false;
  }
  return true;
}

// An integer parameter's value as an integer: 2.0 and 2e0 are 2 to every reader after this one
// (size parameters, plugins, config.resolved.json).
Json Normalised(const ParamInfo& p, const Json& v) {
  if (p.type != "integer" || !v.is_number_float()) return v;
  return Json(ReadWhole(v, INT64_MIN, INT64_MAX).value);
}

// A scalar parameter of any type; ptr is the "params" object's pointer, pp the parameter's.
bool ScalarValid(ParamErrors& Error, const std::string& ptr, const std::string& pp, const ParamInfo& p,
                 const Json& v) {
  if (v.is_null()) {
    Error(ptr, "missing parameter '" + p.name + "' (" + p.type + ", no default)");
    return false;
  }
  if (p.type == "real" || p.type == "integer") return NumberValid(Error, pp, p, v);
  if (p.type == "boolean" && !v.is_boolean()) {
    Error(pp, "parameter '" + p.name + "' must be true or false, got " + v.dump());
    return false;
  }
  if (p.type != "string") return true;
  if (!v.is_string()) {
    Error(pp, "parameter '" + p.name + "' must be a string, got " + v.dump());
    return false;
  }
  if (!p.choices.empty() &&
      std::find(p.choices.begin(), p.choices.end(), v.get<std::string>()) == p.choices.end()) {
    Error(pp, "parameter '" + p.name + "' = " + v.dump() + " is not one of its choices" +
                  NearestHint(v.get<std::string>(), p.choices));
    return false;
  }
  return true;
}

}  // namespace

Json ResolveParameters(const JsonDocument& doc, const std::string& ptr, const Descriptor& d, const Json& given,
                       std::vector<Diagnostic>& errors) {
  ParamErrors Error{doc, errors};
  Json out = Json::object();
  if (!given.is_null() && !given.is_object()) {
    Error(ptr, "\"params\" must be an object");
    return out;
  }
  if (given.is_object()) {
    for (auto it = given.begin(); it != given.end(); ++it)
      if (d.ParamIndex(it.key()) < 0)
        Error(PointerJoin(ptr, it.key()), "unknown parameter '" + it.key() + "' of component type '" +
                                              d.name + "'" + NearestHint(it.key(), d.ParamNames()));
  }
  for (int pass = 0; pass < 2; ++pass)  // scalars first: they size the vectors
    for (auto& p : d.parameters) {
      if (p.is_vector != (pass == 1)) continue;
      const std::string pp = PointerJoin(ptr, p.name);
      Json v = p.default_value;
      if (given.is_object() && given.contains(p.name)) v = given.at(p.name);
      if (p.is_vector)
        ResolveVector(Error, pp, p, v, out);
      else if (ScalarValid(Error, ptr, pp, p, v))
        out[p.name] = Normalised(p, v);
    }
  return out;
}

Json GraphBuilder::ResolveParams(const std::string& ptr, const Descriptor& d, const Json& given, const std::string& who) {
  const size_t before = errors_.size();
  Json params = ResolveParameters(doc_, ptr, d, given, errors_);
  if (errors_.size() == before) ResolvePathParameters(doc_, ptr, who.empty() ? "" : who + ": ", d, params, errors_);
  return params;
}

// A component whose own definition failed (unknown type, bad parameter) stays in the plan as a
// placeholder without a factory: it was reported once, and whatever names it later (connections,
// logged signals, tunables) is not reported again, so one typo gives one error.
static void AddPlaceholder(Plan& plan, const std::string& name) {
  PlannedBlock b;
  b.name = name;
  b.factory = nullptr;
  plan.blocks.push_back(std::move(b));
}

static bool Failed(const Plan& plan, const std::string& block) {
  for (const PlannedBlock& b : plan.blocks)
    if (b.name == block) return b.factory == nullptr;
  return false;
}

// "ctrl.m0.rmse" when ctrl declares slot m0 but holds no model for it: the model was refused (every
// declared slot is filled otherwise), and its signals are not reported again as unknown.
static bool FailedSlot(const Plan& plan, const std::string& signal) {
  const size_t dot = signal.find('.'), second = signal.find('.', dot + 1);
  if (dot == std::string::npos || second == std::string::npos) return false;
  const std::string block = signal.substr(0, dot), slot = signal.substr(dot + 1, second - dot - 1);
  for (const PlannedBlock& b : plan.blocks) {
    if (b.name != block || !b.factory) continue;
    const auto& slots = b.descriptor->model_slots;
    const bool declared = std::any_of(slots.begin(), slots.end(), [&](const ModelSlotInfo& s) { return s.name == slot; });
    const bool held = std::any_of(b.models.begin(), b.models.end(), [&](const PlannedModel& m) { return m.slot == slot; });
    return declared && !held;
  }
  return false;
}

// "plant.y", "plant.c_out[2]" -> "plant".
static std::string BlockOf(const std::string& dotted) { return dotted.substr(0, dotted.find('.')); }

// Why signal "block.port" is unknown: the reason its component gives for a name that is not a port
// (ABI 1.5 "unavailable_ports"), else the nearest signal's name.
static std::string UnavailableOrHint(const Plan& plan, const std::string& signal) {
  const std::string block = BlockOf(signal), port = signal.substr(std::min(signal.size(), block.size() + 1));
  for (const PlannedBlock& b : plan.blocks) {
    if (b.name != block || !b.descriptor) continue;
    auto it = b.descriptor->unavailable_ports.find(port);
    if (it != b.descriptor->unavailable_ports.end()) return ": '" + port + "' is " + it->second;
  }
  return NearestHint(signal, plan.signal_names);
}

// The shape of component `name` of type f: f's static descriptor, or for a shape-configured type
// its configured descriptor (ABI 1.5: the static parameters resolved, unknown keys left for later,
// the file resolved against the config's folder and written back into `given`, then the probe).
// Null when reported.
std::shared_ptr<const Descriptor> GraphBuilder::ComponentShape(const std::string& cptr, const std::string& name,
                                                               const BlockFactory& f, Json& given) {
  if (!f.descriptor.shape_configured) return StaticShape(f);
  const std::string pptr = PointerJoin(cptr, "params");
  Json static_given = given;
  if (given.is_object())
    for (auto it = given.begin(); it != given.end(); ++it)
      if (f.descriptor.ParamIndex(it.key()) < 0) static_given.erase(it.key());
  const size_t before = errors_.size();
  const std::string who = "component '" + name + "' (" + f.descriptor.name + ")";
  Json static_params = ResolveParams(pptr, f.descriptor, static_given, who);
  if (errors_.size() != before) return nullptr;
  if (!f.descriptor.opens.empty() && static_params.contains("file") && static_params["file"].is_string()) {
    std::string why;
    const std::string file = ResolveOpenedFile(static_params["file"].get<std::string>(), ConfigFolder(doc_), why);
    if (file.empty()) {
      Error(given.is_object() && given.contains("file") ? PointerJoin(pptr, "file") : pptr, who + ": " + why);
      return nullptr;
    }
    static_params["file"] = file;
    if (given.is_null()) given = Json::object();
    if (given.is_object()) given["file"] = file;
  }
  try {
    return registry_.ConfiguredShape(f, static_params);
  } catch (const std::exception& e) {
    Error(cptr, who + " " + e.what());
    return nullptr;
  }
}

void GraphBuilder::BuildComponents(Plan& plan) {
  const Json& root = doc_.root();
  if (!root.contains("components") || !root["components"].is_object() || root["components"].empty()) {
    Error(root.contains("components") ? "/components" : "",
          "the config needs a non-empty \"components\" object: component name -> {\"type\": ..., \"params\": {...}}" +
              (root.contains("components") && !root["components"].is_object() ? ", got " + Quoted(root["components"])
                                                                                : std::string()));
    return;
  }
  for (auto it = root["components"].begin(); it != root["components"].end(); ++it) {
    const std::string cptr = PointerJoin("/components", it.key());
    const Json& c = it.value();
    const BlockFactory* f = ComponentFactory(cptr, it.key(), c, plan);
    if (!f) continue;
    PlannedBlock b;
    b.name = it.key();
    b.factory = f;
    size_t before = errors_.size();
    Json given = c.value("params", Json());
    b.descriptor = ComponentShape(cptr, b.name, *f, given);
    if (b.descriptor)
      b.params = ResolveParams(PointerJoin(cptr, "params"), *b.descriptor, given,
                               "component '" + b.name + "' (" + f->descriptor.name + ")");
    if (errors_.size() != before || !b.descriptor) {
      AddPlaceholder(plan, b.name);
      continue;
    }
    SizeBlock(cptr, b);
    BuildModels(cptr, c, b);
    plan.blocks.push_back(std::move(b));
  }
}

// The factory of component `name`, or null with the error (and a placeholder, except for a bad
// name): a name with a dot, no "type", or an unknown type. Also reports unknown keys.
const BlockFactory* GraphBuilder::ComponentFactory(const std::string& cptr, const std::string& name, const Json& c,
                                                   Plan& plan) {
  if (name.find('.') != std::string::npos) {
    Error(cptr, "component name '" + name + "' must not contain '.'");
    return nullptr;
  }
  if (!c.is_object() || !c.contains("type") || !c["type"].is_string()) {
    Error(cptr, "component '" + name + "' needs a \"type\" string");
    AddPlaceholder(plan, name);
    return nullptr;
  }
  for (auto k = c.begin(); k != c.end(); ++k)
    if (std::find(kComponentKeys.begin(), kComponentKeys.end(), k.key()) == kComponentKeys.end())
      Error(PointerJoin(cptr, k.key()), "unknown key '" + k.key() + "' in component '" + name +
                                            "'" + NearestHint(k.key(), kComponentKeys));
  ConfigAccess(doc_, errors_).String(cptr, c, "doc", "");
  const std::string type = c["type"].get<std::string>();
  const BlockFactory* f = registry_.FindBlock(type);
  if (!f) {
    std::string hint = NearestHint(type, registry_.BlockNames());
    if (registry_.FindOptimizer(type)) hint = " ('" + type + "' is an optimizer: put it under task.optimizer)";
    Error(PointerJoin(cptr, "type"), "unknown component type '" + type + "'" + hint + registry_.SkippedNote());
    AddPlaceholder(plan, name);
  }
  return f;
}

// Port sizes, state count and sample time from the descriptor and the resolved parameters.
void GraphBuilder::SizeBlock(const std::string& cptr, PlannedBlock& b) {
  const Descriptor& d = *b.descriptor;
  const std::string& type = d.name;
  auto size_of = [&](int value, const std::string& param) -> int {
    if (param.empty()) return value;
    if (!b.params.contains(param) || !b.params[param].is_number_integer()) {
      Error(cptr, "descriptor of '" + type + "' sizes a port by '" + param + "', not an integer parameter");
      return 0;
    }
    return b.params[param].get<int>();
  };
  for (auto& p : d.inputs) b.input_sizes.push_back(size_of(p.size, p.size_param));
  for (auto& p : d.outputs) b.output_sizes.push_back(size_of(p.size, p.size_param));
  for (int s : b.input_sizes) b.nu += s;
  for (int s : b.output_sizes) b.ny += s;
  b.nx = size_of(d.states, d.states_param);
  b.sample_time = d.sample_time;
  if (!d.sample_time_param.empty()) {
    if (!b.params.contains(d.sample_time_param) || !b.params[d.sample_time_param].is_number())
      Error(cptr, "descriptor of '" + type + "' takes its sample time from '" + d.sample_time_param +
                      "', not a real parameter");
    else
      b.sample_time = b.params[d.sample_time_param].get<double>();
  }
  b.continuous = b.sample_time <= 0.0;
  if (!b.continuous && b.nx > 0)
    Error(cptr, "component type '" + type + "' is discrete (sample time " + Json(b.sample_time).dump() +
                    " s) yet declares continuous states; a block is one or the other");
}

// The factory of a slot's model type, or null with the error: unknown, not a model, no service
// (a 1.3 plugin), or with continuous states.
const BlockFactory* GraphBuilder::ModelType(const std::string& tptr, const std::string& type, const std::string& for_slot,
                                            const std::vector<std::string>& model_types) {
  const BlockFactory* f = registry_.FindBlock(type);
  if (!f) {
    Error(tptr, "unknown model type '" + type + "' for " + for_slot + NearestHint(type, model_types) + registry_.SkippedNote());
    return nullptr;
  }
  if (f->descriptor.kind != "model") {
    Error(tptr, "'" + type + "' is a " + f->descriptor.kind + ", not a model: " + for_slot + " needs a model service" +
                    NearestHint(type, model_types));
    return nullptr;
  }
  if (!OffersModelService(f->api)) {
    Error(tptr, "model type '" + type + "' (" + f->library + ") offers no model service (no ABI 1.4 predict), so it "
                    "cannot fill " + for_slot);
    return nullptr;
  }
  if (f->descriptor.shape_configured) {
    Error(tptr, "model type '" + type + "' takes its shape from its configuration (ABI 1.5), which a model slot "
                    "does not support yet");
    return nullptr;
  }
  if (f->descriptor.states != 0 || !f->descriptor.states_param.empty()) {
    Error(tptr, "model type '" + type + "' declares continuous states; a model service has none");
    return nullptr;
  }
  return f;
}

// The models a block predicts with (ABI 1.4, docs/model-services.md): one entry per declared slot,
// each a model-service type with its parameters. Sizes the model reports are checked at
// validation (configure_check.cpp), where the model is configured.
void GraphBuilder::BuildModels(const std::string& cptr, const Json& c, PlannedBlock& b) {
  const Descriptor& d = *b.descriptor;
  const std::string who = "component '" + b.name + "' (" + d.name + ")";
  const Json models = c.value("models", Json::object());
  const std::string mptr = PointerJoin(cptr, "models");
  if (!models.is_object()) {
    Error(mptr, "\"models\" must be an object: slot name -> {\"type\": ..., \"params\": {...}}");
    return;
  }
  if (d.model_slots.empty() && !models.empty()) {
    Error(mptr, who + " declares no model slots, so it takes no \"models\"");
    return;
  }
  const std::vector<std::string> slots = d.ModelSlotNames();
  for (auto it = models.begin(); it != models.end(); ++it)
    if (std::find(slots.begin(), slots.end(), it.key()) == slots.end())
      Error(PointerJoin(mptr, it.key()), "unknown model slot '" + it.key() + "' of " + who +
                                             NearestHint(it.key(), slots));
  std::vector<std::string> model_types;
  for (auto& f : registry_.blocks())
    if (f.descriptor.kind == "model" && OffersModelService(f.api)) model_types.push_back(f.descriptor.name);
  for (const ModelSlotInfo& slot : d.model_slots) {
    if (!models.contains(slot.name)) {
      Error(models.empty() ? cptr : mptr, who + " needs a model for its slot '" + slot.name + "': give \"models\": {\"" +
                                              slot.name + "\": {\"type\": ..., \"params\": {...}}}" +
                                              (model_types.empty() ? std::string()
                                                                   : " (model types: " + boost::algorithm::join(model_types, ", ") + ")"));
      continue;
    }
    BuildModel(cptr, PointerJoin(mptr, slot.name), who, slot, models.at(slot.name), model_types, b);
  }
}

// One slot's model, m the slot's entry at sptr; appended to b.models when it resolves.
void GraphBuilder::BuildModel(const std::string& cptr, const std::string& sptr, const std::string& who,
                              const ModelSlotInfo& slot, const Json& m, const std::vector<std::string>& model_types,
                              PlannedBlock& b) {
  if (!m.is_object() || !m.contains("type") || !m["type"].is_string()) {
    Error(sptr, "model slot '" + slot.name + "' of " + who + " needs a \"type\" string");
    return;
  }
  for (auto k = m.begin(); k != m.end(); ++k)
    if (std::find(kModelKeys.begin(), kModelKeys.end(), k.key()) == kModelKeys.end())
      Error(PointerJoin(sptr, k.key()), "unknown key '" + k.key() + "' in model slot '" + slot.name + "' of " + who +
                                            NearestHint(k.key(), kModelKeys));
  ConfigAccess(doc_, errors_).String(sptr, m, "doc", "");
  const BlockFactory* f = ModelType(PointerJoin(sptr, "type"), m["type"].get<std::string>(),
                                    "slot '" + slot.name + "' of " + who, model_types);
  if (!f) return;
  PlannedModel pm;
  pm.slot = slot.name;
  pm.log_name = b.name + "." + slot.name;
  pm.factory = f;
  const size_t before = errors_.size();
  pm.params = ResolveParams(PointerJoin(sptr, "params"), f->descriptor, m.value("params", Json()),
                            who + ", model slot '" + slot.name + "' (" + f->descriptor.name + ")");
  if (errors_.size() != before) return;
  auto width = [&](int value, const std::string& param) -> int {
    if (param.empty()) return value;
    if (!b.params.contains(param) || !b.params[param].is_number_integer()) {
      Error(cptr, "descriptor of '" + b.descriptor->name + "' sizes model slot '" + slot.name + "' by '" +
                      param + "', not an integer parameter");
      return 0;
    }
    return b.params[param].get<int>();
  };
  pm.n_inputs = width(slot.inputs, slot.inputs_param);
  pm.n_outputs = width(slot.outputs, slot.outputs_param);
  b.models.push_back(std::move(pm));
}

// Signals: every output port of every block, then each model slot's state (written by the host at
// every learn, model_service.cpp); then the continuous states.
static void LayOutSignals(Plan& plan) {
  int off = 0;
  for (auto& b : plan.blocks) {
    b.y_offset = off;
    if (!b.factory) continue;
    const auto& outs = b.descriptor->outputs;
    int o = off;
    for (size_t i = 0; i < outs.size(); ++i) {
      std::string n = b.name + "." + outs[i].name;
      SignalRef ref{o, b.output_sizes[i], outs[i].unit, {}, {}};
      if (outs[i].elements.size() == static_cast<size_t>(ref.size))
        ref.elements = outs[i].elements, ref.element_units = outs[i].element_units;
      plan.signals[n] = std::move(ref);
      plan.signal_names.push_back(n);
      if (outs[i].has_safe_range)
        b.ranges.push_back(SafeRangeCheck{o, b.output_sizes[i], outs[i].safe_lo, outs[i].safe_hi, n});
      o += b.output_sizes[i];
    }
    off += b.ny;
  }
  plan.n_block_signals = off;
  for (auto& b : plan.blocks)
    for (auto& m : b.models) {
      m.centres_signal = off++;
      m.rmse_signal = off++;
      for (const char* what : {"centres", "rmse"}) {
        const std::string n = b.name + "." + m.slot + "." + what;
        plan.signals[n] = SignalRef{m.centres_signal + (what[0] == 'r'), 1, "", {}, {}};
        plan.signal_names.push_back(n);
      }
    }
  plan.n_signals = off;
  int xo = 0;
  for (auto& b : plan.blocks) b.x_offset = xo, xo += b.nx;
  plan.n_states = xo;
}

// Time in the graph is one number for every block, so the blocks that declare a unit for it must
// agree: a plant in days with a controller in seconds would be wrong by a factor, silently.
void GraphBuilder::BuildTimeUnit(Plan& plan) {
  std::string first;  // the block that set plan.time_unit
  for (const PlannedBlock& b : plan.blocks) {
    if (!b.factory || b.descriptor->time_unit.empty()) continue;
    if (first.empty()) {
      first = b.name, plan.time_unit = b.descriptor->time_unit;
    } else if (b.descriptor->time_unit != plan.time_unit) {
      Error(PointerJoin("/components", b.name), "component '" + b.name + "' counts time in " +
                                                    b.descriptor->time_unit + ", but '" + first + "' in " +
                                                    plan.time_unit + ": one graph has one time unit");
    }
  }
}

static int BlockIndex(const Plan& plan, const std::string& name) {
  for (size_t i = 0; i < plan.blocks.size(); ++i)
    if (plan.blocks[i].name == name) return static_cast<int>(i);
  return -1;
}

void GraphBuilder::BuildConnections(Plan& plan) {
  LayOutSignals(plan);
  Json conns = doc_.root().value("connections", Json::array());
  if (!conns.is_array()) {
    Error("/connections", "\"connections\" must be an array of \"a.out -> b.in\" strings");
    return;
  }
  std::map<std::pair<int, int>, std::string> connected;  // (block, input port) -> source
  std::map<int, std::vector<std::string>> misnamed;
  for (size_t ci = 0; ci < conns.size(); ++ci) {
    const std::string ptr = "/connections/" + std::to_string(ci);
    std::string from_s, to_s;
    if (ReadConnection(ptr, conns[ci], from_s, to_s)) Connect(plan, ptr, from_s, to_s, connected, misnamed);
  }
  for (auto& [bi, names] : misnamed) ExcuseMisnamedInputs(plan.blocks[bi], bi, names, connected);
  for (size_t bi = 0; bi < plan.blocks.size(); ++bi) {
    auto& b = plan.blocks[bi];
    if (!b.factory) continue;
    const auto& ins = b.descriptor->inputs;
    for (size_t i = 0; i < ins.size(); ++i)
      if (!connected.count({(int)bi, (int)i}) && !options_.external_inputs)
        Error(PointerJoin("/components", b.name), "input " + b.name + "." + ins[i].name + " is not connected");
  }
}

// A connection to an input the block does not have ("ctrl.rr") was meant for one it has: that
// error stands for the unconnected input nearest in name, which is not reported again (one
// mistake, one error). Each misnamed connection excuses one input.
void GraphBuilder::ExcuseMisnamedInputs(const PlannedBlock& b, int bi, const std::vector<std::string>& names,
                                        std::map<std::pair<int, int>, std::string>& connected) {
  const auto& ins = b.descriptor->inputs;
  for (const std::string& name : names) {
    int nearest = -1;
    size_t best = SIZE_MAX;
    for (size_t i = 0; i < ins.size(); ++i) {
      const size_t d = EditDistance(name, ins[i].name);
      if (!connected.count({bi, (int)i}) && d < best) best = d, nearest = (int)i;
    }
    if (nearest >= 0) connected[{bi, nearest}] = b.name + "." + name;
  }
}

// The two ends of a connection entry, "a.out -> b.in" or {"from", "to"}; false (reported) if neither.
bool GraphBuilder::ReadConnection(const std::string& ptr, const Json& entry, std::string& from_s, std::string& to_s) {
  if (entry.is_string()) {
    std::string s = entry.get<std::string>();
    auto arrow = s.find("->");
    if (arrow == std::string::npos) {
      Error(ptr, "a connection reads \"block.output -> block.input\", got \"" + s + "\"");
      return false;
    }
    from_s = Trim(s.substr(0, arrow));
    to_s = Trim(s.substr(arrow + 2));
    return true;
  }
  if (entry.is_object() && entry.contains("from") && entry.contains("to")) {
    ConfigAccess ca(doc_, errors_);
    const size_t before = errors_.size();
    from_s = ca.String(ptr, entry, "from", "");
    to_s = ca.String(ptr, entry, "to", "");
    return errors_.size() == before;
  }
  Error(ptr, "a connection is a string \"a.out -> b.in\" or an object {\"from\", \"to\"}");
  return false;
}

// One connection from_s -> to_s: both ends known, the ports exist, the sizes agree and the input is
// free; then the copy into the input. `connected` records every input so connected.
void GraphBuilder::Connect(Plan& plan, const std::string& ptr, const std::string& from_s, const std::string& to_s,
                           std::map<std::pair<int, int>, std::string>& connected,
                           std::map<int, std::vector<std::string>>& misnamed) {
  std::string fb, fp, tb, tp;
  if (!SplitEndpoint(from_s, fb, fp)) { Error(ptr, "'" + from_s + "' is not of the form block.port"); return; }
  if (!SplitEndpoint(to_s, tb, tp)) { Error(ptr, "'" + to_s + "' is not of the form block.port"); return; }
  std::vector<std::string> block_names;
  for (auto& b : plan.blocks) block_names.push_back(b.name);
  int fi = BlockIndex(plan, fb), ti = BlockIndex(plan, tb);
  if (fi < 0) Error(ptr, "unknown component '" + fb + "'" + NearestHint(fb, block_names));
  if (ti < 0) Error(ptr, "unknown component '" + tb + "'" + NearestHint(tb, block_names));
  if (ti < 0) return;
  if (fi < 0 || !plan.blocks[fi].factory || !plan.blocks[ti].factory) {
    // An end that failed was reported: count a healthy input as connected (not "not connected").
    if (const Descriptor* d = plan.blocks[ti].factory ? plan.blocks[ti].descriptor.get() : nullptr)
      for (size_t i = 0; i < d->inputs.size(); ++i)
        if (d->inputs[i].name == tp) connected[{ti, (int)i}] = from_s;
    return;
  }
  PlannedBlock& from = plan.blocks[fi];
  PlannedBlock& to = plan.blocks[ti];
  const int op = PortIndex(ptr, from, fb, fp, true);
  const int ip = PortIndex(ptr, to, tb, tp, false);
  // A connection refused for its source or its size was meant for this input: reported once, so the
  // input does not get "is not connected" as well.
  if (op < 0 || ip < 0) {
    if (ip >= 0) connected.emplace(std::make_pair(ti, ip), from_s);
    else misnamed[ti].push_back(tp);
    return;
  }
  if (from.output_sizes[op] != to.input_sizes[ip]) {
    Error(ptr, "size mismatch: " + from_s + " has " + std::to_string(from.output_sizes[op]) +
                   " element(s), " + to_s + " takes " + std::to_string(to.input_sizes[ip]));
    connected.emplace(std::make_pair(ti, ip), from_s);
    return;
  }
  auto key = std::make_pair(ti, ip);
  if (connected.count(key)) {
    Error(ptr, "input " + to_s + " is already connected from " + connected[key]);
    return;
  }
  connected[key] = from_s;
  int dst = 0;
  for (int i = 0; i < ip; ++i) dst += to.input_sizes[i];
  int src = from.y_offset;
  for (int i = 0; i < op; ++i) src += from.output_sizes[i];
  to.inputs.push_back(InputCopy{src, dst, to.input_sizes[ip], fi, true});
}

// The index of block b's output (or input) port named `port`, or -1 reported with the nearest
// name, or with a note when the port exists on the other side.
int GraphBuilder::PortIndex(const std::string& ptr, const PlannedBlock& b, const std::string& block,
                            const std::string& port, bool output) {
  const Descriptor& d = *b.descriptor;
  const auto& ports = output ? d.outputs : d.inputs;
  const auto& others = output ? d.inputs : d.outputs;
  int index = -1;
  std::vector<std::string> names;
  for (size_t i = 0; i < ports.size(); ++i) {
    names.push_back(ports[i].name);
    if (ports[i].name == port) index = (int)i;
  }
  if (index >= 0) return index;
  bool other_side = false;
  for (auto& p : others) other_side = other_side || p.name == port;
  const std::string side = output ? "output" : "input", other = output ? "input" : "output";
  const auto unavailable = d.unavailable_ports.find(port);
  Error(ptr, "component '" + block + "' (" + d.name + ") has no " + side + " '" + port + "'" +
                 (unavailable != d.unavailable_ports.end() ? ": '" + port + "' is " + unavailable->second
                  : other_side ? std::string(" ('" + port + "' is an " + other + ")")
                               : NearestHint(port, names)));
  return -1;
}

void GraphBuilder::BuildOrder(Plan& plan) {
  // Edge a -> b when an output of b reads (feedthrough) an input of b that a drives.
  using G = boost::adjacency_list<boost::vecS, boost::vecS, boost::directedS>;
  const int n = static_cast<int>(plan.blocks.size());
  G g(n);
  for (int bi = 0; bi < n; ++bi) {
    auto& b = plan.blocks[bi];
    if (!b.factory) return;
    const auto& d = *b.descriptor;
    std::set<std::string> read;
    for (auto& o : d.outputs) {
      if (o.depends_on) read.insert(o.depends_on->begin(), o.depends_on->end());
      else if (DefaultFeedthrough(d.kind)) for (auto& in : d.inputs) read.insert(in.name);
    }
    b.feedthrough = !read.empty();
    // Map each input copy back to its port; feedthrough inputs order their source first.
    for (auto& c : b.inputs) {
      int port = 0, acc = 0;
      for (size_t i = 0; i < b.input_sizes.size(); ++i) {
        if (acc == c.dst) { port = (int)i; break; }
        acc += b.input_sizes[i];
      }
      c.feedthrough = read.count(d.inputs[port].name) > 0;
      if (c.feedthrough) boost::add_edge(c.src_block, bi, g);
    }
  }
  std::vector<int> comp(n);
  int ncomp = boost::strong_components(g, comp.data());
  std::vector<std::vector<int>> members(ncomp);
  for (int i = 0; i < n; ++i) members[comp[i]].push_back(i);
  bool loop = false;
  for (int i = 0; i < n; ++i) {
    bool self = boost::edge(i, i, g).second;
    if (members[comp[i]].size() > 1 || self) {
      if (members[comp[i]].front() != i) continue;  // report each loop once
      std::string names;
      for (int m : members[comp[i]]) names += (names.empty() ? "" : " -> ") + plan.blocks[m].name;
      Error("/connections", "algebraic loop through " + names + " -> " + plan.blocks[members[comp[i]].front()].name +
                                ": every output on the loop reads its input directly (break it with a block "
                                "whose output depends only on its state)");
      loop = true;
    }
  }
  if (loop) return;
  std::vector<G::vertex_descriptor> topo;
  boost::topological_sort(g, std::back_inserter(topo));
  plan.order.assign(topo.rbegin(), topo.rend());
  for (int i : plan.order)
    if (plan.blocks[i].continuous) plan.continuous_order.push_back(i);
}

void GraphBuilder::BuildSimulation(Plan& plan) {
  const Json& root = doc_.root();
  Json sim = root.value("simulation", Json::object());
  if (!sim.is_object()) { Error("/simulation", "\"simulation\" must be an object"); return; }
  for (auto k = sim.begin(); k != sim.end(); ++k)
    if (std::find(kSimulationKeys.begin(), kSimulationKeys.end(), k.key()) == kSimulationKeys.end())
      Error(PointerJoin("/simulation", k.key()), "unknown key '" + k.key() + "' in simulation" +
                                                     NearestHint(k.key(), kSimulationKeys));
  SimulationTimes(plan, sim);
  SampleGrid(plan);
  SimulationSolvers(plan, sim);
  LoggedSignals(plan, sim);
}

// simulation.<key>: a number, or def when absent (reported if required) or not a number.
double GraphBuilder::SimulationNumber(const Json& sim, const char* key, double def, bool required) {
  if (!sim.contains(key)) {
    if (required) Error("/simulation", std::string("simulation needs \"") + key + "\"");
    return def;
  }
  if (!sim[key].is_number()) {
    Error(PointerJoin("/simulation", key), std::string("simulation.") + key + " must be a number");
    return def;
  }
  return sim[key].get<double>();
}

// t0, t_end, dt (a whole number of steps), the tolerances, max_step and max_order.
void GraphBuilder::SimulationTimes(Plan& plan, const Json& sim) {
  plan.t0 = SimulationNumber(sim, "t0", 0.0, false);
  plan.t_end = SimulationNumber(sim, "t_end", 1.0, true);
  plan.dt = SimulationNumber(sim, "dt", 1.0, true);
  plan.rtol = SimulationNumber(sim, "rtol", 1e-6, false);
  plan.atol = SimulationNumber(sim, "atol", 1e-8, false);
  plan.max_step = SimulationNumber(sim, "max_step", 0.0, false);
  if (plan.rtol < 0) Error("/simulation/rtol", "simulation.rtol must not be negative");
  if (plan.atol < 0) Error("/simulation/atol", "simulation.atol must not be negative");
  if (plan.max_step < 0) Error("/simulation/max_step", "simulation.max_step must not be negative (0 = no limit)");
  const double max_order = SimulationNumber(sim, "max_order", 0.0, false);
  if (!(max_order >= 0 && max_order <= 5 && max_order == std::floor(max_order)))
    Error("/simulation/max_order", "simulation.max_order must be a whole number 1..5 (0 = CVODE's own, 5)");
  else
    plan.max_order = static_cast<int>(max_order);
  if (!(plan.dt > 0)) Error("/simulation/dt", "simulation.dt must be positive");
  if (!(plan.t_end > plan.t0)) Error("/simulation/t_end", "simulation.t_end must be after t0");
  if (plan.dt > 0 && plan.t_end > plan.t0) {
    double steps = (plan.t_end - plan.t0) / plan.dt;
    plan.steps = std::lround(steps);
    if (std::fabs(steps - plan.steps) > 1e-9 * std::max(1.0, steps))
      Error("/simulation/t_end", "t_end - t0 must be a whole number of dt steps");
  }
  // A max_step no run could finish with (it ignored signals for as long as it ran).
  const std::string too_fine = MaxStepRefusal(plan.t0, plan.t_end, plan.max_step);
  if (!too_fine.empty()) Error("/simulation/max_step", too_fine);
}

// Discrete blocks run on the major-step grid: each period a whole multiple of dt.
void GraphBuilder::SampleGrid(Plan& plan) {
  for (auto& b : plan.blocks) {
    if (!b.factory || b.continuous || !(plan.dt > 0)) continue;
    double ratio = b.sample_time / plan.dt;
    long m = std::lround(ratio);
    if (m < 1 || std::fabs(ratio - m) > 1e-9 * std::max(1.0, ratio))
      Error(PointerJoin("/components", b.name),
            "component '" + b.name + "' samples every " + Json(b.sample_time).dump() +
                " s, which is not a whole multiple of simulation.dt = " + Json(plan.dt).dump());
    else
      b.period_steps = static_cast<int>(m);
  }
}

// The integrator, CVODE's linear solver and the major-step loop.
void GraphBuilder::SimulationSolvers(Plan& plan, const Json& sim) {
  // The integrator: asked for, or the stiffest any continuous block prefers.
  std::string integ = ConfigAccess(doc_, errors_).String("/simulation", sim, "integrator", "auto");
  const std::vector<std::string> known = {"auto", "cvode", "arkode", "rk4"};
  if (std::find(known.begin(), known.end(), integ) == known.end()) {
    Error("/simulation/integrator", "unknown integrator '" + integ + "'" + NearestHint(integ, known));
    integ = "auto";
  }
  if (integ == "auto") {
    integ = "rk4";
    for (auto& b : plan.blocks) {
      if (!b.factory || b.nx == 0) continue;
      const std::string& pref = b.descriptor->integrator;
      if (pref == "cvode") integ = "cvode";
      else if (pref == "arkode" && integ == "rk4") integ = "arkode";
    }
  }
  plan.integrator = integ;
  // CVODE's linear solver: sparse (KLU, coloured Jacobian) when every stateful block gives its
  // Jacobian pattern, decided when the graph is instantiated; dense or sparse when asked.
  const std::vector<std::string> solvers = {"auto", "dense", "sparse"};
  const Json ls = sim.value("linear_solver", Json("auto"));
  const std::string ls_name = ls.is_string() ? ls.get<std::string>() : ls.dump();
  if (std::find(solvers.begin(), solvers.end(), ls_name) == solvers.end())
    Error("/simulation/linear_solver",
          "unknown linear_solver '" + ls_name + "'" + NearestHint(ls_name, solvers));
  else
    plan.linear_solver = ls_name;
  // The major-step loop: the generic one, or the loop kernel generated for this graph.
  const std::vector<std::string> loops = {"generic", "kernel", "auto"};
  if (sim.contains("loop")) {
    const std::string loop = sim["loop"].is_string() ? sim["loop"].get<std::string>() : "";
    if (std::find(loops.begin(), loops.end(), loop) == loops.end())
      Error("/simulation/loop", "simulation.loop must be \"generic\", \"kernel\" or \"auto\"" +
                                    (loop.empty() ? std::string() : NearestHint(loop, loops)));
    else plan.loop = loop;
  }
}

// simulation.log: the signals to record, all by default.
void GraphBuilder::LoggedSignals(Plan& plan, const Json& sim) {
  if (sim.contains("log")) {
    if (!sim["log"].is_array()) Error("/simulation/log", "simulation.log must be an array of \"block.port\"");
    else
      for (size_t i = 0; i < sim["log"].size(); ++i) {
        if (!sim["log"][i].is_string()) {
          ConfigAccess(doc_, errors_).Wrong("/simulation/log/" + std::to_string(i), "a signal name \"block.port\"",
                                            sim["log"][i]);
          continue;
        }
        std::string s = sim["log"][i].get<std::string>();
        if (!plan.signals.count(s) && (Failed(plan, BlockOf(s)) || FailedSlot(plan, s)))
          continue;  // reported with the component or its model
        if (!plan.signals.count(s))
          Error("/simulation/log/" + std::to_string(i), "unknown signal '" + s + "'" + UnavailableOrHint(plan, s));
        else plan.logged.push_back(s);
      }
  } else {
    plan.logged = plan.signal_names;
  }
}

Json GraphBuilder::ElementGroups(const PlannedBlock& b) {
  // Groups that depend on the configuration come from a configured instance (ABI 1.1).
  const cicada_block_api* api = b.factory->api;
  if (!CICADA_HAS_FIELD(api, cicada_block_api, tunable_groups) || !api->tunable_groups) return Json::object();
  cicada_block h = nullptr;
  Json groups = Json::object();
  void* log_ctx = const_cast<char*>(b.name.c_str());
  if (api->create(PluginRegistry::HostInfo(), log_ctx, &h) < 0 || !h) return groups;
  std::string params = b.params.dump();
  if (api->configure(h, params.c_str()) < 0) {
    Error(PointerJoin("/components", b.name), "component '" + b.name + "' refused its parameters: " + PluginMessage(api->last_error(h)));
  } else if (const char* g = api->tunable_groups(h)) {
    try {
      groups = Json::parse(g);
    } catch (...) {
      Error(PointerJoin("/components", b.name), "component '" + b.name + "' returned malformed tunable groups");
    }
  }
  api->destroy(h);
  return groups.is_object() ? groups : Json::object();
}

// Every tunable element of the graph before the task's selection, in graph order then
// declaration order; names[i] is all[i].name, params every "block.param", tunable or not.
struct GraphBuilder::TunableCandidates {
  std::vector<Tunable> all;
  std::vector<std::string> names, params;
};

void GraphBuilder::BuildTunables(Plan& plan) {
  const Json& root = doc_.root();
  Json task = root.value("task", Json::object());
  Json spec = task.is_object() ? task.value("tunables", Json::object()) : Json::object();
  const std::string tptr = "/task/tunables";
  if (!spec.is_object()) { Error(tptr, "task.tunables must be an object"); return; }
  for (auto k = spec.begin(); k != spec.end(); ++k)
    if (std::find(kTunableKeys.begin(), kTunableKeys.end(), k.key()) == kTunableKeys.end())
      Error(PointerJoin(tptr, k.key()), "unknown key '" + k.key() + "' in task.tunables" + NearestHint(k.key(), kTunableKeys));
  TunableCandidates c;
  for (size_t bi = 0; bi < plan.blocks.size(); ++bi)
    if (plan.blocks[bi].factory) CollectTunables(plan.blocks[bi], static_cast<int>(bi), c);
  const std::vector<bool> keep = SelectTunables(plan, c, spec);
  RegroupTunables(plan, c, spec);
  const std::vector<std::string> bounds_at = NarrowBounds(plan, c, spec);
  // Only a tuning task searches the space; a simulation has no use for the bounds.
  std::vector<Diagnostic> ignored;  // task.kind's type is ParseTask's to report
  const std::string kind = ConfigAccess(doc_, ignored).String("/task", task, "kind", "simulate");
  AdmitTunables(plan, c, keep, bounds_at, kind == "tune" || kind == "compare");
}

// Block b's tunable elements, each with its set_parameters slot, bounds, group and initial value.
void GraphBuilder::CollectTunables(PlannedBlock& b, int bi, TunableCandidates& c) {
  const auto& ps = b.descriptor->parameters;
  // Per-element groups matter only for tunable vectors; ask the component only then, so
  // validation creates no instance of any other block.
  bool tunable_vector = false;
  for (auto& p : ps) tunable_vector = tunable_vector || (p.is_vector && p.mutability == "tunable");
  Json element_groups = tunable_vector ? ElementGroups(b) : Json::object();
  int slot = 0;  // set_parameters indexes slots: one per scalar, one per vector element
  for (size_t pi = 0; pi < ps.size(); ++pi) {
    const int n = ps[pi].is_vector && b.params.contains(ps[pi].name) ? (int)b.params[ps[pi].name].size() : 1;
    c.params.push_back(b.name + "." + ps[pi].name);
    for (int e = 0; e < n; ++e, ++slot) {
      if (ps[pi].mutability != "tunable" || !ps[pi].numeric()) continue;
      Tunable t;
      t.name = b.name + "." + ps[pi].name + (ps[pi].is_vector ? "[" + std::to_string(e) + "]" : "");
      t.block = bi;
      t.param = slot;
      t.lo = ps[pi].lo;
      t.hi = ps[pi].hi;
      t.integer = ps[pi].type != "real";
      t.group_name = ps[pi].group.empty() ? b.name : ps[pi].group;
      if (element_groups.contains(ps[pi].name) && element_groups[ps[pi].name].is_array() &&
          e < (int)element_groups[ps[pi].name].size() && element_groups[ps[pi].name][e].is_string())
        t.group_name = element_groups[ps[pi].name][e].get<std::string>();
      const Json& v = b.params[ps[pi].name];
      t.initial = ps[pi].is_vector ? v[e].get<double>() : v.get<double>();
      t.opt_in = ps[pi].opt_in;
      c.all.push_back(t);
      c.names.push_back(t.name);
    }
  }
}

// The index of the tunable named n, or -1 reported (not tunable, or unknown with a hint).
int GraphBuilder::TunableIndex(const Plan& plan, const TunableCandidates& c, const std::string& ptr,
                               const std::string& n) {
  auto it = std::find(c.names.begin(), c.names.end(), n);
  if (it != c.names.end()) return (int)(it - c.names.begin());
  if (Failed(plan, BlockOf(n))) return -1;  // reported with the component
  if (std::find(c.params.begin(), c.params.end(), n) != c.params.end())
    Error(ptr, "parameter '" + n + "' is not tunable (only parameters declared tunable may be tuned)");
  else
    Error(ptr, "unknown tunable '" + n + "'" + NearestHint(n, c.names));
  return -1;
}

// task.tunables.only and .exclude: which tunables stay (all, without "only").
namespace {
bool NamedIn(const Json& spec, const char* key, const std::string& name) {
  return spec.contains(key) && spec[key].is_object() && spec[key].contains(name);
}
}  // namespace

std::vector<bool> GraphBuilder::SelectTunables(const Plan& plan, const TunableCandidates& c, const Json& spec) {
  const std::string tptr = "/task/tunables";
  ConfigAccess ca(doc_, errors_);
  // The names listed under key, each checked; -1 for those that name no tunable.
  auto listed = [&](const char* key) {
    std::vector<int> ks;
    const Json& list = ca.Array(tptr, spec, key);
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string ip = PointerJoin(tptr, key) + "/" + std::to_string(i);
      if (!list[i].is_string()) ca.Wrong(ip, "a tunable's name", list[i]);
      else ks.push_back(TunableIndex(plan, c, ip, list[i].get<std::string>()));
    }
    return ks;
  };
  std::vector<bool> keep(c.all.size(), !spec.contains("only"));
  // Without "only", an opt-in tunable is searched when bounds or groups name it.
  for (size_t k = 0; k < keep.size(); ++k)
    if (keep[k] && c.all[k].opt_in) keep[k] = NamedIn(spec, "bounds", c.all[k].name) || NamedIn(spec, "groups", c.all[k].name);
  for (int k : listed("only"))
    if (k >= 0) keep[k] = true;
  for (int k : listed("exclude"))
    if (k >= 0) keep[k] = false;
  return keep;
}

// task.tunables.groups: a tunable's group by name, overriding the declared one.
void GraphBuilder::RegroupTunables(const Plan& plan, TunableCandidates& c, const Json& spec) {
  const std::string tptr = "/task/tunables";
  ConfigAccess ca(doc_, errors_);
  const Json& groups = ca.Object(tptr, spec, "groups");
  for (auto it = groups.begin(); it != groups.end(); ++it) {
    const std::string gp = PointerJoin(tptr + "/groups", it.key());
    int k = TunableIndex(plan, c, gp, it.key());
    if (k < 0) continue;
    if (!it.value().is_string()) ca.Wrong(gp, "a group name", it.value());
    else c.all[k].group_name = it.value().get<std::string>();
  }
}

// task.tunables.bounds: [lower, upper] within the declared bounds. Returns, per tunable, where its
// bounds were given (for later errors).
std::vector<std::string> GraphBuilder::NarrowBounds(const Plan& plan, TunableCandidates& c, const Json& spec) {
  const std::string tptr = "/task/tunables";
  std::vector<std::string> bounds_at(c.all.size(), tptr);
  const Json& bounds = ConfigAccess(doc_, errors_).Object(tptr, spec, "bounds");
  for (auto it = bounds.begin(); it != bounds.end(); ++it) {
    const std::string bp = PointerJoin(tptr + "/bounds", it.key());
    int k = TunableIndex(plan, c, bp, it.key());
    if (k < 0) continue;
    const Json& v = it.value();
    if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number()) {
      Error(bp, "bounds are [lower, upper]");
      continue;
    }
    double lo = v[0].get<double>(), hi = v[1].get<double>();
    if (!(lo <= hi) || lo < c.all[k].lo || hi > c.all[k].hi) {
      Error(bp, "bounds for '" + it.key() + "' must lie within the declared [" + Json(c.all[k].lo).dump() +
                    ", " + Json(c.all[k].hi).dump() + "] with lower <= upper");
      continue;
    }
    c.all[k].lo = lo;
    c.all[k].hi = hi;
    bounds_at[k] = bp;
  }
  return bounds_at;
}

// The kept tunables into the plan, with their group ids; a searched space (tune, compare) needs
// finite bounds, and whole numbers within them for integer tunables.
void GraphBuilder::AdmitTunables(Plan& plan, const TunableCandidates& c, const std::vector<bool>& keep,
                                 const std::vector<std::string>& bounds_at, bool searched) {
  for (size_t i = 0; i < c.all.size(); ++i) {
    if (!keep[i]) continue;
    Tunable t = c.all[i];
    if (!std::isfinite(t.lo) || !std::isfinite(t.hi)) {
      if (searched) Error("/task/tunables", "tunable '" + t.name + "' has unbounded limits; give task.tunables.bounds for it");
      continue;
    }
    if (searched && t.integer && std::ceil(t.lo) > std::floor(t.hi)) {
      Error(bounds_at[i], "tunable '" + t.name + "' takes whole numbers, but its bounds [" + Json(t.lo).dump() +
                              ", " + Json(t.hi).dump() + "] hold none");
      continue;
    }
    auto g = std::find(plan.group_names.begin(), plan.group_names.end(), t.group_name);
    t.group = (int)(g - plan.group_names.begin());
    if (g == plan.group_names.end()) plan.group_names.push_back(t.group_name);
    plan.tunables.push_back(t);
  }
}

Plan GraphBuilder::Build() {
  Plan plan;
  const Json& root = doc_.root();
  if (!root.is_object()) throw ConfigError({doc_.At("", "the config must be a JSON object")});
  for (auto k = root.begin(); k != root.end(); ++k)
    if (std::find(kTopKeys.begin(), kTopKeys.end(), k.key()) == kTopKeys.end())
      Error(PointerJoin("", k.key()), "unknown top-level key '" + k.key() + "'" + NearestHint(k.key(), kTopKeys));
  if (root.contains("task")) {
    if (!root["task"].is_object()) Error("/task", "\"task\" must be an object");
    else
      for (auto k = root["task"].begin(); k != root["task"].end(); ++k)
        if (std::find(kTaskKeys.begin(), kTaskKeys.end(), k.key()) == kTaskKeys.end())
          Error(PointerJoin("/task", k.key()), "unknown key '" + k.key() + "' in task" + NearestHint(k.key(), kTaskKeys));
  }
  ConfigAccess ca(doc_, errors_);
  plan.name = ca.String("", root, "name", boost::filesystem::path(doc_.file()).stem().string());
  ca.String("", root, "description", "");
  BuildComponents(plan);
  BuildTimeUnit(plan);
  BuildConnections(plan);
  if (errors_.empty()) BuildOrder(plan);
  BuildSimulation(plan);
  BuildTunables(plan);
  if (!errors_.empty()) throw ConfigError(errors_);

  // The resolved config: what ran, with every default written out.
  plan.resolved = root;
  for (auto& b : plan.blocks) {
    plan.resolved["components"][b.name]["params"] = b.params;
    for (auto& m : b.models) plan.resolved["components"][b.name]["models"][m.slot]["params"] = m.params;
  }
  Json& sim = plan.resolved["simulation"];
  sim["t0"] = plan.t0; sim["t_end"] = plan.t_end; sim["dt"] = plan.dt;
  sim["integrator"] = plan.integrator; sim["linear_solver"] = plan.linear_solver; sim["loop"] = plan.loop; sim["rtol"] = plan.rtol; sim["atol"] = plan.atol;
  sim["max_step"] = plan.max_step; sim["max_order"] = plan.max_order; sim["log"] = plan.logged;
  Json order = Json::array();
  for (int i : plan.order) order.push_back(plan.blocks[i].name);
  plan.resolved["evaluation_order"] = order;
  Json tun = Json::array();
  for (auto& t : plan.tunables)
    tun.push_back({{"name", t.name}, {"group", t.group_name}, {"lower", t.lo}, {"upper", t.hi},
                   {"integer", t.integer}, {"initial", t.initial}});
  plan.resolved["tunables_resolved"] = tun;
  return plan;
}

void LoadPluginsFor(const JsonDocument& doc, PluginRegistry& registry) {
  std::vector<std::string> paths;
  const Json& root = doc.root();
  if (root.is_object() && root.contains("plugin_paths")) {
    const Json& pp = root["plugin_paths"];
    if (!pp.is_array()) throw ConfigError({doc.At("/plugin_paths", "plugin_paths must be an array of paths")});
    boost::filesystem::path base = boost::filesystem::path(doc.file()).parent_path();
    for (size_t i = 0; i < pp.size(); ++i) {
      if (!pp[i].is_string()) throw ConfigError({doc.At("/plugin_paths/" + std::to_string(i), "a plugin path must be a string")});
      boost::filesystem::path p(pp[i].get<std::string>());
      if (p.is_relative()) p = boost::filesystem::absolute(base / p).lexically_normal();
      if (!boost::filesystem::exists(p))
        throw ConfigError({doc.At("/plugin_paths/" + std::to_string(i), "plugin path '" + p.string() + "' does not exist")});
      paths.push_back(p.string());
    }
  }
  registry.LoadDefault(paths);
}

static size_t ParseIndex(const std::string& key, const std::string& path) {
  if (key.empty() || key.find_first_not_of("0123456789") != std::string::npos)
    throw ConfigError("--set: '" + key + "' in '" + path + "' indexes an array, so it must be a number");
  if (key.size() > 9) throw ConfigError("--set: index " + key + " out of range in '" + path + "'");
  return std::stoul(key);  // digits only, fewer than ten: cannot throw
}

void ApplyOverride(Json& root, const std::string& assignment) {
  auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("--set expects path=value (e.g. components.pid.params.kp=0.5), got '" + assignment + "'");
  std::string path = assignment.substr(0, eq), value = assignment.substr(eq + 1);
  // JSON, held to the config's rules (no duplicate keys, the depth limit); else a bare word: a string.
  const Json v = Json::accept(value) ? JsonDocument::Parse(value, "--set " + path).root() : Json(value);
  Json* node = &root;
  size_t start = 0;
  while (true) {
    size_t dot = path.find('.', start);
    std::string key = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (key.empty()) throw ConfigError("--set: empty key in '" + path + "'");
    if (dot == std::string::npos) {
      if (node->is_array()) {
        size_t idx = ParseIndex(key, path);
        if (idx >= node->size()) throw ConfigError("--set: index " + key + " out of range in '" + path + "'");
        (*node)[idx] = v;
      } else if (node->is_object() || node->is_null()) {
        (*node)[key] = v;
      } else {
        throw ConfigError("--set: '" + path + "' sets a key in a " + std::string(node->type_name()) + ", not an object");
      }
      return;
    }
    if (node->is_array()) {
      size_t idx = ParseIndex(key, path);
      if (idx >= node->size()) throw ConfigError("--set: index " + key + " out of range in '" + path + "'");
      node = &(*node)[idx];
    } else if (node->is_object() || node->is_null()) {
      node = &(*node)[key];
    } else {
      throw ConfigError("--set: '" + path + "' goes into a " + std::string(node->type_name()) + ", not an object");
    }
    start = dot + 1;
  }
}

}  // namespace cicada::runtime
