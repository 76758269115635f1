#include "cicada/runtime/experiment.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <set>
#include <thread>

#include <boost/filesystem.hpp>

#include "tasks/checkpoint.hpp"
#include "config/config_access.hpp"
#include "cicada/runtime/file_parameter.hpp"
#include "cicada/runtime/log_memory.hpp"
#include "plugins/configure_check.hpp"
#include "tasks/candidate_evaluation.hpp"
#include "tasks/recorded_run.hpp"
#include "tasks/search_space.hpp"
#include "tasks/tasks.hpp"
#include "tasks/worker_threads.hpp"
#include "cicada/runtime/graph_instance.hpp"
#include "cicada/runtime/optimizer_driver.hpp"
#include "cicada/runtime/own_rule_budget.hpp"
#include "cicada/runtime/plots.hpp"
#include "cicada/runtime/provenance.hpp"
#include "cicada/runtime/run_folder.hpp"
#include "cicada/runtime/run_inputs.hpp"
#include "cicada/runtime/time_series.hpp"
#include "cicada/runtime/whole_number.hpp"

namespace cicada::runtime {

namespace {

// Task keys the compare task reads itself; the graph builder sees the config without them.
const std::vector<std::string> kCompareOnlyKeys = {"baselines", "also_evaluate", "budgets"};
const std::vector<std::string> kBudgetRules = {"equal", "own_rules"};
// The largest task.threads and task.max_evaluations taken (docs/experiments.md, "Numbers").
constexpr int64_t kMaxThreads = 1 << 20;
constexpr int64_t kMaxEvaluations = 1000000000000;
const std::vector<std::string> kMethodKeys = {"name", "optimizer", "components", "tunables"};
const std::vector<std::string> kOverrideKeys = {"type", "params"};
const std::vector<std::string> kBaselineKeys = {"name", "config"};
const std::vector<std::string> kEvaluationKeys = {"name", "components", "baselines"};

// Removes the compare-only keys from root.task and returns them.
Json StripCompareOnly(Json& root) {
  Json out = Json::object();
  if (!root.is_object() || !root.contains("task") || !root["task"].is_object()) return out;
  for (auto& k : kCompareOnlyKeys)
    if (root["task"].contains(k)) out[k] = root["task"][k], root["task"].erase(k);
  return out;
}

std::string Slug(const std::string& name) {
  std::string slug;
  for (char c : name) slug += std::isalnum(static_cast<unsigned char>(c)) ? static_cast<char>(std::tolower(c)) : '_';
  return slug;
}

// Diagnostics about a derived graph, prefixed with whose graph it is; `at`, if given, replaces
// their location.
void AppendPrefixed(std::vector<Diagnostic>& out, const std::vector<Diagnostic>& in, const std::string& who,
                    const Diagnostic* at = nullptr) {
  for (Diagnostic d : in) {
    if (at) d.file = at->file, d.line = at->line, d.column = at->column;
    d.message = who + ": " + d.message;
    out.push_back(d);
  }
}

struct OverrideLayer {
  std::string ptr;         // where the "components" object is in the document
  const Json* components;  // component name -> {"type": ..., "params": {...}}
};

// The base graph of `doc` with component overrides applied layer by layer (a "type" replaces the
// component's type and keeps only the base parameters the new type declares; "params" merge over
// the base ones) and, if given, another task.tunables. Every error goes to errs, located where it
// is written and prefixed with `who`; returns null after errors.
std::shared_ptr<const Plan> DerivedPlan(const JsonDocument& doc, const PluginRegistry& registry,
                                        const std::vector<OverrideLayer>& layers, const Json* tunables,
                                        const std::string& tunables_ptr, const std::string& who,
                                        std::vector<Diagnostic>& errs) {
  const size_t before = errs.size();
  Json root = doc.root();
  StripCompareOnly(root);
  Json& comps = root["components"];
  std::vector<std::string> names;
  for (auto it = comps.begin(); it != comps.end(); ++it) names.push_back(it.key());
  std::map<std::string, std::string> touched;  // component -> the last override that changed it
  for (const OverrideLayer& layer : layers) {
    if (!layer.components->is_object()) {
      errs.push_back(doc.At(layer.ptr, who + ": \"components\" must be an object: component name -> "
                                            "{\"type\": ..., \"params\": {...}}"));
      continue;
    }
    for (auto it = layer.components->begin(); it != layer.components->end(); ++it) {
      const std::string& name = it.key();
      const std::string cptr = PointerJoin(layer.ptr, name);
      const Json& o = it.value();
      if (!comps.contains(name)) {
        errs.push_back(doc.At(cptr, who + ": unknown component '" + name +
                                        "' (an override changes a component of the base graph)" +
                                        NearestHint(name, names)));
        continue;
      }
      if (!o.is_object()) {
        errs.push_back(doc.At(cptr, who + ": the override of '" + name + "' must be {\"type\": ..., \"params\": {...}}"));
        continue;
      }
      bool ok = true;
      for (auto k = o.begin(); k != o.end(); ++k)
        if (std::find(kOverrideKeys.begin(), kOverrideKeys.end(), k.key()) == kOverrideKeys.end()) {
          errs.push_back(doc.At(PointerJoin(cptr, k.key()), who + ": unknown key '" + k.key() + "' in the override of '" +
                                                                name + "'" + NearestHint(k.key(), kOverrideKeys)));
          ok = false;
        }
      if (o.contains("type") && !o["type"].is_string())
        errs.push_back(doc.At(PointerJoin(cptr, "type"), who + ": \"type\" must be a string")), ok = false;
      if (o.contains("params") && !o["params"].is_object())
        errs.push_back(doc.At(PointerJoin(cptr, "params"), who + ": \"params\" must be an object")), ok = false;
      if (!ok) continue;
      Json& c = comps[name];
      if (o.contains("type")) {
        const std::string type = o["type"].get<std::string>();
        const BlockFactory* f = registry.FindBlock(type);
        if (!f) {
          std::string hint = NearestHint(type, registry.BlockNames());
          if (registry.FindOptimizer(type)) hint = " ('" + type + "' is an optimizer, not a component)";
          errs.push_back(doc.At(PointerJoin(cptr, "type"), who + ": unknown component type '" + type + "'" + hint + registry.SkippedNote()));
          continue;
        }
        if (type != c.value("type", "")) {
          Json kept = Json::object();
          if (c.contains("params") && c["params"].is_object())
            for (auto p = c["params"].begin(); p != c["params"].end(); ++p)
              if (f->descriptor.ParamIndex(p.key()) >= 0) kept[p.key()] = p.value();
          c["type"] = type;
          c["params"] = kept;
        }
      }
      if (o.contains("params")) {
        if (!c.contains("params") || !c["params"].is_object()) c["params"] = Json::object();
        for (auto p = o["params"].begin(); p != o["params"].end(); ++p) c["params"][p.key()] = p.value();
      }
      touched[name] = cptr;
    }
  }
  if (errs.size() != before) return nullptr;
  // The changed components' parameters, checked against their (new) types where the override is.
  for (auto& [name, cptr] : touched) {
    const Json& c = comps[name];
    const BlockFactory* f = registry.FindBlock(c.value("type", ""));
    if (!f || f->descriptor.shape_configured) continue;  // a configured shape's are checked by the build
    std::vector<Diagnostic> pe;
    ResolveParameters(doc, PointerJoin(cptr, "params"), f->descriptor, c.value("params", Json()), pe);
    AppendPrefixed(errs, pe, who);
  }
  if (errs.size() != before) return nullptr;
  if (tunables) root["task"]["tunables"] = *tunables;
  auto build = [&](const Json& r) {
    JsonDocument d = doc;  // same file and positions, another root
    d.root() = r;
    return GraphBuilder(d, registry).Build();
  };
  if (tunables) {
    // The structure alone first, so that what remains is about the tunables, located in the override.
    Json structure = root;
    structure["task"]["kind"] = "simulate";
    structure["task"].erase("tunables");
    try {
      build(structure);
    } catch (const ConfigError& e) {
      AppendPrefixed(errs, e.diagnostics(), who);
      return nullptr;
    }
  }
  try {
    return std::make_shared<const Plan>(build(root));
  } catch (const ConfigError& e) {
    const Diagnostic at = doc.At(tunables_ptr, "");
    AppendPrefixed(errs, e.diagnostics(), who, tunables ? &at : nullptr);
    return nullptr;
  }
}

// The task's objective and tracking pairs resolved on a flight graph's own plan.
void ResolveFlight(FlightGraph& fg, const TaskSpec& t, const JsonDocument& doc, const std::string& at,
                   const std::string& who, std::vector<Diagnostic>& errs) {
  const Plan& plan = *fg.plan;
  std::vector<Diagnostic> pe;
  fg.objective = t.objective;
  const std::string optr = at.empty() ? "/task/objective" : at;
  if (t.objective.metric == "signal") {
    auto it = plan.signals.find(t.objective.signal);
    if (it == plan.signals.end())
      pe.push_back(doc.At(at.empty() ? optr + "/signal" : at, "unknown signal '" + t.objective.signal + "'" +
                                                                 NearestHint(t.objective.signal, plan.signal_names)));
    else
      fg.objective.signal_offset = it->second.offset, fg.objective.signal_size = it->second.size;
  } else {
    try {
      fg.objective.pair = ResolveTracking(plan, doc, optr, Json{{"reference", t.objective.pair.reference},
                                                                {"output", t.objective.pair.output}});
    } catch (const ConfigError& e) {
      pe.insert(pe.end(), e.diagnostics().begin(), e.diagnostics().end());
    }
  }
  fg.tracking.clear();
  for (size_t i = 0; i < t.tracking.size(); ++i) {
    try {
      fg.tracking.push_back(ResolveTracking(plan, doc, at.empty() ? "/task/tracking/" + std::to_string(i) : at,
                                            Json{{"reference", t.tracking[i].reference}, {"output", t.tracking[i].output}}));
    } catch (const ConfigError& e) {
      pe.insert(pe.end(), e.diagnostics().begin(), e.diagnostics().end());
    }
  }
  // The objective's pair is often a tracking pair too: say each missing signal once.
  std::vector<Diagnostic> unique;
  for (auto& d : pe)
    if (std::none_of(unique.begin(), unique.end(), [&](const Diagnostic& u) { return u.ToString() == d.ToString(); }))
      unique.push_back(d);
  AppendPrefixed(errs, unique, who);
}

// A baseline entry {"name": ..., "config": "file.json"}: that experiment's graph (its task is not
// run), checked to fly the same horizon and to have the compare task's signals.
bool LoadBaseline(const JsonDocument& doc, PluginRegistry& registry, const Plan& base, const TaskSpec& t,
                  const std::string& ptr, const Json& spec, BaselineSpec& out, std::vector<Diagnostic>& errs) {
  namespace fs = boost::filesystem;
  if (!spec.is_object() || !spec.contains("config") || !spec["config"].is_string()) {
    errs.push_back(doc.At(ptr, "a baseline is {\"name\": ..., \"config\": \"experiment.json\"} (the path relative "
                               "to this file)"));
    return false;
  }
  bool ok = true;
  for (auto k = spec.begin(); k != spec.end(); ++k)
    if (std::find(kBaselineKeys.begin(), kBaselineKeys.end(), k.key()) == kBaselineKeys.end())
      errs.push_back(doc.At(PointerJoin(ptr, k.key()), "unknown key '" + k.key() + "' in a baseline" +
                                                          NearestHint(k.key(), kBaselineKeys))), ok = false;
  if (spec.contains("name") && (!spec["name"].is_string() || spec["name"].get<std::string>().empty()))
    errs.push_back(doc.At(PointerJoin(ptr, "name"), "a baseline's name must be a non-empty string")), ok = false;
  if (!ok) return false;
  out.config = spec["config"].get<std::string>();
  std::string why;
  fs::path path = ResolvePath(out.config, "file", ConfigFolder(doc), "config", why);
  out.name = spec.value("name", fs::path(out.config).stem().string());
  const std::string cptr = PointerJoin(ptr, "config");
  const std::string who = "baseline '" + out.name + "' (" + out.config + ")";
  if (path.empty()) {
    errs.push_back(doc.At(cptr, who + ": cannot read '" + why.substr(why.find("no file ") + 8) + "'"));
    return false;
  }
  try {
    JsonDocument bdoc = JsonDocument::Load(path.string());
    LoadPluginsFor(bdoc, registry);
    StripCompareOnly(bdoc.root());
    out.graph.plan = std::make_shared<const Plan>(GraphBuilder(bdoc, registry).Build());
    std::set<std::string> seen;
    std::vector<Diagnostic> refused;
    CheckBlocksConfigure(bdoc, *out.graph.plan, "", seen, refused);
    if (!refused.empty()) throw ConfigError(refused);
  } catch (const ConfigError& e) {
    AppendPrefixed(errs, e.diagnostics(), who);
    return false;
  }
  const Plan& bp = *out.graph.plan;
  if (bp.t0 != base.t0 || bp.t_end != base.t_end || bp.dt != base.dt) {
    auto g = [](double v) {
      char b[32];
      std::snprintf(b, sizeof b, "%g", v);
      return std::string(b);
    };
    errs.push_back(doc.At(cptr, who + ": simulates [" + g(bp.t0) + ", " + g(bp.t_end) + "] s at dt " + g(bp.dt) +
                                    " s, this experiment [" + g(base.t0) + ", " + g(base.t_end) + "] s at dt " +
                                    g(base.dt) + " s: the metrics sum over the steps, so they would not compare"));
    return false;
  }
  const size_t before = errs.size();
  ResolveFlight(out.graph, t, doc, cptr, who + " needs the signals of the compare task's objective and tracking", errs);
  return errs.size() == before;
}

// The graphs a compare task flies beyond the base one: each method's (its component overrides and
// tunables), the baselines', and those of every also_evaluate entry (per method).
void ParseCompareGraphs(const JsonDocument& doc, const Plan& plan, PluginRegistry& registry, TaskSpec& t,
                        std::vector<Diagnostic>& errs) {
  const Json& task = doc.root()["task"];
  const int K = static_cast<int>(t.methods.size());
  bool base_reported = false;  // "nothing to tune" in the base graph, said once
  auto names_of = [](const Plan& p) {
    std::vector<std::string> n;
    for (auto& tu : p.tunables) n.push_back(tu.name);
    return n;
  };
  auto joined = [](const std::vector<std::string>& v) {
    std::string s;
    for (auto& x : v) s += (s.empty() ? "" : ", ") + x;
    return s.empty() ? std::string("none") : s;
  };
  for (int k = 0; k < K; ++k) {
    MethodSpec& m = t.methods[k];
    const std::string mp = "/task/methods/" + std::to_string(k);
    const std::string who = "method '" + m.name + "'";
    if (m.components.empty() && !m.own_tunables) {
      m.graph.plan = std::make_shared<const Plan>(plan);
    } else {
      std::vector<OverrideLayer> layers;
      if (!m.components.empty() || !m.components.is_object()) layers.push_back({mp + "/components", &m.components});
      m.graph.plan = DerivedPlan(doc, registry, layers, m.own_tunables ? &task["methods"][k]["tunables"] : nullptr,
                                 mp + "/tunables", who, errs);
      if (!m.graph.plan) continue;
    }
    // A method with only component overrides, whose top-level tunables spec leaves the base graph
    // nothing either, has the base's cause: said once, not once more per method.
    const bool own = m.own_tunables || (!m.components.empty() && !plan.tunables.empty());
    if (m.graph.plan->tunables.empty() && (own || !base_reported)) {
      errs.push_back(doc.At(m.own_tunables ? mp + "/tunables" : "/task",
                            (own ? who + ": " : std::string()) +
                                "nothing to tune: no component declares a tunable parameter (or the tunables spec "
                                "excluded them all)"));
      base_reported = base_reported || !own;
    }
    ResolveFlight(m.graph, t, doc, "", who, errs);
  }
  std::vector<std::string> row_names;
  for (auto& m : t.methods) row_names.push_back(m.name);
  auto parse_baselines = [&](const std::string& ptr, const Json& list, std::vector<BaselineSpec>& out) {
    if (!list.is_array()) {
      errs.push_back(doc.At(ptr, "baselines must be an array of {\"name\": ..., \"config\": \"experiment.json\"}"));
      return;
    }
    std::vector<std::string> names = row_names;
    for (size_t i = 0; i < list.size(); ++i) {
      BaselineSpec b;
      const std::string bp = ptr + "/" + std::to_string(i);
      if (!LoadBaseline(doc, registry, plan, t, bp, list[i], b, errs)) continue;
      if (std::find(names.begin(), names.end(), b.name) != names.end()) {
        errs.push_back(doc.At(bp, "a method or baseline is already called '" + b.name + "'"));
        continue;
      }
      names.push_back(b.name);
      out.push_back(std::move(b));
    }
  };
  if (task.contains("baselines")) parse_baselines("/task/baselines", task["baselines"], t.baselines);
  if (task.contains("also_evaluate")) {
    const Json& list = task["also_evaluate"];
    if (!list.is_array()) {
      errs.push_back(doc.At("/task/also_evaluate", "task.also_evaluate must be an array of {\"name\": ..., "
                                                   "\"components\": {...}, \"baselines\": [...]}"));
      return;
    }
    for (size_t j = 0; j < list.size(); ++j) {
      const std::string ep = "/task/also_evaluate/" + std::to_string(j);
      const Json& entry = list[j];
      if (!entry.is_object() || !entry.contains("name") || !entry["name"].is_string() ||
          entry["name"].get<std::string>().empty()) {
        errs.push_back(doc.At(ep, "an also_evaluate entry is {\"name\": ..., \"components\": {\"<component>\": "
                                  "{\"type\": ..., \"params\": {...}}}, \"baselines\": [...]}"));
        continue;
      }
      bool ok = true;
      for (auto k = entry.begin(); k != entry.end(); ++k)
        if (std::find(kEvaluationKeys.begin(), kEvaluationKeys.end(), k.key()) == kEvaluationKeys.end())
          errs.push_back(doc.At(PointerJoin(ep, k.key()), "unknown key '" + k.key() + "' in an also_evaluate entry" +
                                                             NearestHint(k.key(), kEvaluationKeys))), ok = false;
      EvaluationSpec ev;
      ev.name = entry["name"].get<std::string>();
      ev.slug = Slug(ev.name);
      for (auto& other : t.also_evaluate)
        if (other.slug == ev.slug)
          errs.push_back(doc.At(PointerJoin(ep, "name"), "also_evaluate '" + ev.name + "' would write the same "
                                                         "comparison_" + ev.slug + ".md as '" + other.name + "'")), ok = false;
      if (entry.contains("components")) ev.components = entry["components"];
      if (!ok) continue;
      // The same mistake in the entry shows in every method's graph: report it once.
      std::set<std::string> seen;
      for (int k = 0; k < K; ++k) {
        const MethodSpec& m = t.methods[k];
        const std::string mp = "/task/methods/" + std::to_string(k);
        const std::string who = "also_evaluate '" + ev.name + "', method '" + m.name + "'";
        if (!m.graph.plan) continue;  // reported above
        std::vector<Diagnostic> le;
        FlightGraph fg;
        std::vector<OverrideLayer> layers;
        if (!m.components.empty() || !m.components.is_object()) layers.push_back({mp + "/components", &m.components});
        layers.push_back({ep + "/components", &ev.components});
        fg.plan = DerivedPlan(doc, registry, layers, m.own_tunables ? &task["methods"][k]["tunables"] : nullptr,
                              mp + "/tunables", who, le);
        if (fg.plan && names_of(*fg.plan) != names_of(*m.graph.plan))
          le.push_back(doc.At(ep + "/components", who + ": the graph's tunables (" + joined(names_of(*fg.plan)) +
                                                    ") are not the ones the method tuned (" +
                                                    joined(names_of(*m.graph.plan)) + ")"));
        else if (fg.plan)
          ResolveFlight(fg, t, doc, "", who, le);
        for (auto& d : le)
          if (seen.insert(d.ToString().substr(0, d.ToString().size() - d.message.size()) + d.message.substr(who.size())).second)
            errs.push_back(d);
        if (le.empty()) ev.graphs.push_back(std::move(fg));
      }
      if (entry.contains("baselines")) parse_baselines(ep + "/baselines", entry["baselines"], ev.baselines);
      t.also_evaluate.push_back(std::move(ev));
    }
  }
}

// task.seed, task.threads, the budget and the penalty, with --seed and --threads over them.
void ParseRunKeys(const JsonDocument& doc, const Json& task, const RunOptions& ro, TaskSpec& t,
                  std::vector<Diagnostic>& errs) {
  ConfigAccess ca(doc, errs);
  t.seed = ca.UnsignedWhole("/task", task, "seed", t.seed);
  t.threads = static_cast<int>(ca.Whole("/task", task, "threads", 0, kMaxThreads, t.threads, " (0 = every core)"));
  t.max_evaluations = ca.Whole("/task", task, "max_evaluations", 0, kMaxEvaluations, 0,
                               " (0 = the optimizer's own stopping rules)");
  t.divergence_penalty = ca.Number("/task", task, "divergence_penalty", 1e6);
  if (t.divergence_penalty < 0)
    errs.push_back(doc.At("/task/divergence_penalty", "task.divergence_penalty must not be negative: a diverged "
                                                      "candidate must rank below a complete one"));
  if (ro.seed) t.seed = *ro.seed;
  const bool from_cli = ro.threads.has_value();
  if (from_cli) t.threads = *ro.threads;
  t.threads = WorkerThreads(t.threads, from_cli ? "--threads" : "task.threads");
}

// task.tracking: the pairs whose metrics are reported.
void ParseTracking(const JsonDocument& doc, const Plan& plan, const Json& task, TaskSpec& t,
                   std::vector<Diagnostic>& errs) {
  const Json* tr = ConfigAccess::Find(task, "tracking");
  if (!tr) return;
  if (!tr->is_array()) {
    errs.push_back(doc.At("/task/tracking", "task.tracking must be an array of {reference, output}"));
    return;
  }
  for (size_t i = 0; i < tr->size(); ++i) {
    try {
      t.tracking.push_back(ResolveTracking(plan, doc, "/task/tracking/" + std::to_string(i), (*tr)[i]));
    } catch (const ConfigError& e) {
      errs.insert(errs.end(), e.diagnostics().begin(), e.diagnostics().end());
    }
  }
}

// task.objective of a tune or compare task: a tracking metric or a signal's final value.
void ParseObjective(const JsonDocument& doc, const Plan& plan, const Json& task, TaskSpec& t,
                    std::vector<Diagnostic>& errs) {
  const Json* ob = ConfigAccess::Find(task, "objective");
  if (!ob || !ob->is_object()) {
    errs.push_back(doc.At(ob ? "/task/objective" : "/task",
                          "a " + t.kind + " task needs an \"objective\": {\"metric\": \"sae\", \"reference\": ..., "
                                          "\"output\": ...} or {\"signal\": \"block.port\"}"));
    return;
  }
  ConfigAccess ca(doc, errs);
  if (ob->contains("signal")) {
    t.objective.metric = "signal";
    if (!(*ob)["signal"].is_string()) {
      ca.Wrong("/task/objective/signal", "a signal name \"block.port\"", (*ob)["signal"]);
      return;
    }
    t.objective.signal = (*ob)["signal"].get<std::string>();
    auto it = plan.signals.find(t.objective.signal);
    if (it == plan.signals.end())
      errs.push_back(doc.At("/task/objective/signal", "unknown signal '" + t.objective.signal + "'" +
                                                          NearestHint(t.objective.signal, plan.signal_names)));
    else
      t.objective.signal_offset = it->second.offset, t.objective.signal_size = it->second.size;
    return;
  }
  const size_t before = errs.size();
  t.objective.metric = ca.String("/task/objective", *ob, "metric", "sae");
  const auto& names = TrackingMetrics::MetricNames();
  if (errs.size() == before && std::find(names.begin(), names.end(), t.objective.metric) == names.end())
    errs.push_back(doc.At("/task/objective/metric", "unknown metric '" + t.objective.metric + "'" +
                                                        NearestHint(t.objective.metric, names)));
  try {
    t.objective.pair = ResolveTracking(plan, doc, "/task/objective", *ob);
  } catch (const ConfigError& e) {
    errs.insert(errs.end(), e.diagnostics().begin(), e.diagnostics().end());
  }
}

// An optimizer {"type": ..., "params": {...}} at ptr: its parameters checked against its
// descriptor, then by the optimizer itself.
void ParseOptimizer(const JsonDocument& doc, const PluginRegistry& registry, const std::string& ptr, const Json& oj,
                    const OptimizerFactory*& factory, Json& params, std::vector<Diagnostic>& errs) {
  if (oj.is_object() && oj.contains("type") && !oj["type"].is_string()) {
    ConfigAccess(doc, errs).Wrong(ptr + "/type", "an optimizer's name", oj["type"]);
    return;
  }
  if (!oj.is_object() || !oj.contains("type")) {
    errs.push_back(doc.At(ptr, "an optimizer is {\"type\": ..., \"params\": {...}}" +
                                   NearestHint("", registry.OptimizerNames())));
    return;
  }
  std::string type = oj["type"].get<std::string>();
  factory = registry.FindOptimizer(type);
  if (!factory) {
    std::string hint = NearestHint(type, registry.OptimizerNames());
    if (registry.FindBlock(type)) hint = " ('" + type + "' is a block, not an optimizer)";
    errs.push_back(doc.At(ptr + "/type", "unknown optimizer '" + type + "'" + hint + registry.SkippedNote()));
    return;
  }
  for (auto k = oj.begin(); k != oj.end(); ++k)
    if (k.key() != "type" && k.key() != "params")
      errs.push_back(doc.At(PointerJoin(ptr, k.key()), "unknown key '" + k.key() + "' in an optimizer (expected type, params)"));
  const size_t before = errs.size();
  params = ResolveParameters(doc, ptr + "/params", factory->descriptor, oj.value("params", Json()), errs);
  if (errs.size() == before) CheckOptimizerConfigure(doc, ptr + "/params", *factory, params, errs);
}

// An optimizer's own cap on evaluations (an integer parameter named max_evaluations, as nlopt
// declares) below the task's budget would end the run early without a word, and a compare task
// would give that method less than the others: refuse it, naming both numbers.
void CheckOwnBudget(const JsonDocument& doc, const std::string& params_ptr, const std::string& who, const Json& params,
                    int64_t budget, std::vector<Diagnostic>& errs) {
  const Json* own = params.is_object() ? ConfigAccess::Find(params, "max_evaluations") : nullptr;
  if (budget <= 0 || !own) return;
  const WholeNumber w = ReadWhole(*own, 0, INT64_MAX);  // the descriptor's bounds checked it already
  if (w.verdict != WholeNumber::Verdict::kWhole || w.value >= budget) return;
  std::string key = params_ptr.substr(1);
  std::replace(key.begin(), key.end(), '/', '.');
  errs.push_back(doc.At("/task/max_evaluations",
                        "task.max_evaluations is " + std::to_string(budget) + ", but " + who + " stops after its own " +
                            "max_evaluations " + std::to_string(w.value) + ": set " + key + ".max_evaluations to " +
                            std::to_string(budget) + " (or lower the task's budget)"));
}

// task.methods of a compare task: each a named optimizer, with component overrides and tunables.
void ParseMethods(const JsonDocument& doc, const PluginRegistry& registry, const Json& task, TaskSpec& t,
                  std::vector<Diagnostic>& errs) {
  const Json* methods = ConfigAccess::Find(task, "methods");
  if (!methods || !methods->is_array() || methods->empty()) {
    errs.push_back(doc.At(methods ? "/task/methods" : "/task",
                          "a compare task needs \"methods\": [{\"name\": ..., \"optimizer\": {...}}, ...]"));
    return;
  }
  ConfigAccess ca(doc, errs);
  for (size_t i = 0; i < methods->size(); ++i) {
    const std::string mp = "/task/methods/" + std::to_string(i);
    const Json& mj = (*methods)[i];
    MethodSpec m;
    if (!mj.is_object() || !mj.contains("optimizer")) {
      errs.push_back(doc.At(mp, "a method is {\"name\": ..., \"optimizer\": {\"type\": ..., \"params\": {...}}}"));
      continue;
    }
    for (auto k = mj.begin(); k != mj.end(); ++k)
      if (std::find(kMethodKeys.begin(), kMethodKeys.end(), k.key()) == kMethodKeys.end())
        errs.push_back(doc.At(PointerJoin(mp, k.key()), "unknown key '" + k.key() + "' in a method" +
                                                           NearestHint(k.key(), kMethodKeys)));
    ParseOptimizer(doc, registry, mp + "/optimizer", mj["optimizer"], m.optimizer, m.params, errs);
    std::vector<Diagnostic> ignored;  // a wrong optimizer type is reported above
    const std::string type = ConfigAccess(doc, ignored).String(mp + "/optimizer", mj["optimizer"], "type", "");
    m.name = ca.String(mp, mj, "name", type.empty() ? "method " + std::to_string(i + 1) : type);
    if (m.optimizer)
      CheckOwnBudget(doc, mp + "/optimizer/params", "method '" + m.name + "' (optimizer '" + type + "')", m.params,
                     t.max_evaluations, errs);
    if (mj.contains("components")) {
      if (mj["components"].is_object()) m.components = mj["components"];
      else ca.Wrong(mp + "/components", "an object: component name -> {\"type\": ..., \"params\": {...}}", mj["components"]);
    }
    m.own_tunables = mj.contains("tunables");
    for (auto& other : t.methods)
      if (other.name == m.name) errs.push_back(doc.At(mp, "two methods are called '" + m.name + "'"));
    t.methods.push_back(m);
  }
}

// What a compare task adds: methods, runs, the reference method, the threshold; the budget is required.
void ParseCompareKeys(const JsonDocument& doc, const PluginRegistry& registry, const Json& task, TaskSpec& t,
                      std::vector<Diagnostic>& errs) {
  ParseMethods(doc, registry, task, t, errs);
  ConfigAccess ca(doc, errs);
  t.runs = static_cast<int>(ca.Whole("/task", task, "runs", 2, 1000000, t.runs));
  if (t.max_evaluations <= 0)
    errs.push_back(doc.At("/task", "a compare task needs task.max_evaluations > 0: every method gets that same budget"));
  const size_t before = errs.size();
  t.reference = ca.String("/task", task, "reference", t.methods.empty() ? std::string() : t.methods.front().name);
  bool found = false;
  std::vector<std::string> names;
  for (auto& m : t.methods) found = found || m.name == t.reference, names.push_back(m.name);
  if (!found && !t.methods.empty() && errs.size() == before)
    errs.push_back(doc.At("/task/reference", "unknown reference method '" + t.reference + "'" + NearestHint(t.reference, names)));
  if (task.contains("threshold")) t.threshold = ca.Number("/task", task, "threshold", 0.0);
  const std::string rule = ca.String("/task", task, "budgets", "equal");
  if (std::find(kBudgetRules.begin(), kBudgetRules.end(), rule) == kBudgetRules.end())
    errs.push_back(doc.At("/task/budgets", "task.budgets is \"equal\" (every method runs task.max_evaluations) or "
                                           "\"own_rules\" (each method may stop by its optimizer's own rule), not '" +
                                               rule + "'" + NearestHint(rule, kBudgetRules)));
  t.own_rule_budgets = rule == "own_rules";
}

// Equal budgets: a method whose optimizer would stop by its own rule (generations) before
// task.max_evaluations is refused, as a tune notes it after running (own_rule_budget.hpp), unless
// task.budgets is "own_rules". A stall rule depends on the fitness and stays allowed.
void CheckEqualBudgets(const JsonDocument& doc, const TaskSpec& t, bool quiet, std::vector<Diagnostic>& errs) {
  if (t.own_rule_budgets) return;
  if (t.max_evaluations > kOwnRuleDryRunLimit) {
    if (!quiet)
      std::fprintf(stderr, "note: task.max_evaluations %lld is above %ld: the methods' own stopping rules are not checked "
                           "against it (see the Evaluations used column)\n",
                   static_cast<long long>(t.max_evaluations), kOwnRuleDryRunLimit);
    return;
  }
  for (size_t i = 0; i < t.methods.size(); ++i) {
    const MethodSpec& m = t.methods[i];
    const std::optional<OwnRuleStop> stop =
        OwnRuleStopBeforeRunning(*m.optimizer, m.params, MakeSearchSpace(*m.graph.plan), static_cast<long>(t.max_evaluations));
    if (!stop || stop->stall()) continue;
    const std::string key = "task.methods." + std::to_string(i) + ".optimizer.params";
    errs.push_back(doc.At("/task/methods/" + std::to_string(i) + "/optimizer",
                          "method '" + m.name + "' (optimizer '" + m.optimizer->descriptor.name + "') stops by its own rule" +
                              stop->reason_in_brackets() + " after " + std::to_string(stop->ran) +
                              " evaluations, but task.max_evaluations is " + std::to_string(stop->budget) +
                              ": the methods would not get equal budgets. Raise " + key +
                              " (generations or the swarm or population size) to reach " + std::to_string(stop->budget) +
                              ", or set task.budgets to \"own_rules\" to compare each method at its own stopping rule"));
  }
}

// What tune and compare share about their results: converged_decimals and best_signals.
void ParseResultKeys(const JsonDocument& doc, const Json& task, TaskSpec& t, std::vector<Diagnostic>& errs) {
  if (ConfigAccess::Find(task, "converged_decimals")) {
    const int64_t d = ConfigAccess(doc, errs).Whole("/task", task, "converged_decimals", 0, 15, -1,
                                                    " (the decimal the best must settle to)");
    if (d >= 0) t.converged_decimals = static_cast<int>(d);
  }
  t.best_signals = ConfigAccess(doc, errs).Boolean("/task", task, "best_signals", false);
}

// task.isolate (or --isolate) and task.evaluation_timeout_s, which only an isolated evaluation
// can honour: a thread stuck in plugin code cannot be stopped safely, a child process can.
void ParseIsolationKeys(const JsonDocument& doc, const Json& task, const RunOptions& ro, TaskSpec& t,
                        std::vector<Diagnostic>& errs) {
  ConfigAccess ca(doc, errs);
  t.isolate = ca.Boolean("/task", task, "isolate", false) || ro.isolate;
  if (!task.contains("evaluation_timeout_s")) return;
  t.evaluation_timeout_s = ca.Number("/task", task, "evaluation_timeout_s", 0.0);
  if (!(t.evaluation_timeout_s > 0) || !std::isfinite(t.evaluation_timeout_s))
    errs.push_back(doc.At("/task/evaluation_timeout_s", "task.evaluation_timeout_s must be a positive number of seconds"));
  else if (!t.isolate)
    errs.push_back(doc.At("/task/evaluation_timeout_s", "task.evaluation_timeout_s limits isolated evaluations only: "
                                                        "set task.isolate to true (or run with --isolate)"));
}

}  // namespace

const std::vector<std::string>& TaskKinds() {
  static const std::vector<std::string> kinds = {"simulate", "tune", "compare", "fit"};
  return kinds;
}

namespace {

// The first component of every graph the task flies that may live only once in a process (ABI 1.5
// "one_instance_per_process": an FMU that says canBeInstantiatedOnlyOncePerProcess), as
// "component 'x' (type)", or "".
std::string OncePerProcessComponent(const Plan& plan, const TaskSpec& t) {
  std::vector<const Plan*> plans = {&plan};
  for (const MethodSpec& m : t.methods) plans.push_back(m.graph.plan.get());
  for (const BaselineSpec& b : t.baselines) plans.push_back(b.graph.plan.get());
  for (const EvaluationSpec& v : t.also_evaluate) {
    for (const FlightGraph& g : v.graphs) plans.push_back(g.plan.get());
    for (const BaselineSpec& b : v.baselines) plans.push_back(b.graph.plan.get());
  }
  for (const Plan* p : plans) {
    if (!p) continue;  // a method without overrides flies the base graph
    for (const PlannedBlock& b : p->blocks)
      if (b.descriptor && b.descriptor->one_instance_per_process)
        return "component '" + b.name + "' (" + b.descriptor->name + ")";
  }
  return "";
}

TaskSpec ParseTask(const JsonDocument& doc, const Plan& plan, PluginRegistry& registry, const RunOptions& ro) {
  std::vector<Diagnostic> errs;
  TaskSpec t;
  const Json task = doc.root().value("task", Json::object());  // an object: the graph builder checked it
  t.kind = ConfigAccess(doc, errs).String("/task", task, "kind", "simulate");
  if (errs.empty() && t.kind != "simulate" && t.kind != "tune" && t.kind != "compare")
    errs.push_back(doc.At("/task/kind", "unknown task kind '" + t.kind + "'" + NearestHint(t.kind, TaskKinds())));
  if (!errs.empty()) throw ConfigError(errs);
  ParseRunKeys(doc, task, ro, t, errs);
  const size_t errors_before_signals = errs.size();
  ParseTracking(doc, plan, task, t, errs);
  if (t.kind == "tune" || t.kind == "compare") {
    ParseObjective(doc, plan, task, t, errs);
    ParseResultKeys(doc, task, t, errs);
    ParseIsolationKeys(doc, task, ro, t, errs);
    // The graphs of a compare task re-resolve the objective and tracking: only once those are valid.
    const bool signals_ok = errs.size() == errors_before_signals;
    if (t.kind == "tune") {
      if (!task.contains("optimizer"))
        errs.push_back(doc.At("/task", "a tune task needs an \"optimizer\": {\"type\": ..., \"params\": {...}}" +
                                           NearestHint("", registry.OptimizerNames())));
      else
      {
        ParseOptimizer(doc, registry, "/task/optimizer", task["optimizer"], t.optimizer, t.optimizer_params, errs);
        if (t.optimizer)
          CheckOwnBudget(doc, "/task/optimizer/params", "optimizer '" + t.optimizer->descriptor.name + "'",
                         t.optimizer_params, t.max_evaluations, errs);
      }
      if (plan.tunables.empty())
        errs.push_back(doc.At("/task", "nothing to tune: no component declares a tunable parameter (or task.tunables "
                                       "excluded them all)"));
    } else {
      ParseCompareKeys(doc, registry, task, t, errs);
    }
    // (Each method's graph is looked up by its index in task.methods: only when every method parsed.)
    const bool methods_ok = t.kind == "compare" && task.contains("methods") && task["methods"].is_array() &&
                            t.methods.size() == task["methods"].size();
    if (signals_ok && methods_ok) ParseCompareGraphs(doc, plan, registry, t, errs);
    if (signals_ok && methods_ok && errs.empty()) CheckEqualBudgets(doc, t, ro.quiet, errs);
    // One instance per worker thread would be two in this process: one thread (each MPI rank is a process).
    const std::string once = t.threads > 1 ? OncePerProcessComponent(plan, t) : "";
    if (!once.empty()) {
      if (!ro.quiet)
        std::fprintf(stderr, "note: %s can be instantiated only once per process: running with one thread instead of %d\n",
                     once.c_str(), t.threads);
      t.threads = 1;
    }
    if (t.optimizer && t.optimizer->descriptor.sequential_only && t.threads > 1 && !ro.quiet)
      std::fprintf(stderr, "note: optimizer '%s' is sequential: candidates are evaluated one at a time\n",
                   t.optimizer->descriptor.name.c_str());
  }
  // A simulate with an objective (tuned.json) reports the fitness of its configured parameters.
  if (t.kind == "simulate" && task.contains("objective")) ParseObjective(doc, plan, task, t, errs);
  if (t.kind != "compare" && t.kind != "tune")
    for (const char* k : {"converged_decimals", "best_signals", "isolate", "evaluation_timeout_s"})
      if (task.contains(k))
        errs.push_back(doc.At(PointerJoin("/task", k), "task." + std::string(k) + " belongs to a tune or compare task"));
  if (t.kind != "compare")
    for (auto& k : kCompareOnlyKeys)
      if (task.contains(k)) errs.push_back(doc.At(PointerJoin("/task", k), "task." + k + " belongs to a compare task"));
  if (!errs.empty()) throw ConfigError(errs);
  return t;
}

}  // namespace

double PenalisedFitness(const Outcome& o, double fitness, const Plan& plan, double penalty) {
  if (o.reason != Outcome::Diverged) return fitness;
  double span = plan.t_end - plan.t0;
  double frac = span > 0 ? std::clamp((o.t_reached - plan.t0) / span, 0.0, 1.0) : 0.0;
  return penalty * (2.0 - frac);
}

namespace {

// The plugins' own checks of every graph the task flies (the baselines' are made where they load).
void CheckConfigures(const Experiment& e, std::vector<Diagnostic>& errs) {
  std::set<std::string> seen;
  CheckBlocksConfigure(e.doc, e.plan, "", seen, errs);
  for (const MethodSpec& m : e.task.methods)
    if (m.graph.plan) CheckBlocksConfigure(e.doc, *m.graph.plan, "method '" + m.name + "'", seen, errs);
  for (const EvaluationSpec& ev : e.task.also_evaluate)
    for (const FlightGraph& g : ev.graphs) CheckBlocksConfigure(e.doc, *g.plan, "also_evaluate '" + ev.name + "'", seen, errs);
}

void LoadInto(Experiment& e, const std::string& path, const RunOptions& ro, PluginRegistry& registry) {
  for (auto& s : ro.overrides) ApplyOverride(e.doc.root(), s);
  const Json& root = e.doc.root();
  std::vector<Diagnostic> errs;
  const Json* task = ConfigAccess::Find(root, "task");
  const Json* kind = task ? ConfigAccess::Find(*task, "kind") : nullptr;
  if (kind && kind->is_string() && kind->get<std::string>() == "fit") {
    e.task.kind = "fit";
    e.fit = ParseFit(e.doc, ro);
    e.plan.name = ConfigAccess(e.doc, errs).String("", root, "name", boost::filesystem::path(path).stem().string());
    if (!errs.empty()) throw ConfigError(errs);
    e.plan.resolved = root;
    return;
  }
  LoadPluginsFor(e.doc, registry);
  JsonDocument graph_doc = e.doc;  // the graph builder checks every task key but the compare-only ones
  const Json compare_only = StripCompareOnly(graph_doc.root());
  e.plan = GraphBuilder(graph_doc, registry).Build();
  for (auto it = compare_only.begin(); it != compare_only.end(); ++it) e.plan.resolved["task"][it.key()] = it.value();
  e.task = ParseTask(e.doc, e.plan, registry, ro);
  CheckLogMemory(e.doc, e.plan, errs);
  CheckConfigures(e, errs);
  if (!errs.empty()) throw ConfigError(errs);
}

}  // namespace

Experiment LoadExperiment(const std::string& path, const RunOptions& ro, PluginRegistry& registry) {
  return LoadExperiment(JsonDocument::Load(path), ro, registry);
}

Experiment LoadExperiment(JsonDocument doc, const RunOptions& ro, PluginRegistry& registry) {
  const std::string path = doc.file();
  Experiment e{std::move(doc), Plan{}, TaskSpec{}, FitSpec{}};
  try {
    LoadInto(e, path, ro, registry);
  } catch (const nlohmann::json::exception&) {
    // Every value is read through a type check; this is the net under a check still missing.
    throw ConfigError({Diagnostic{e.doc.file(), 0, 0, "a value has the wrong type (no check names it yet: please "
                                                      "report this config)"}});
  }
  if (e.task.kind == "fit") return e;
  Json& task = e.plan.resolved["task"];
  task["kind"] = e.task.kind;
  task["seed"] = e.task.seed;
  task["threads"] = e.task.threads;
  if (e.task.kind == "compare")
    for (size_t i = 0; i < e.task.methods.size(); ++i) {
      task["methods"][i]["name"] = e.task.methods[i].name;
      task["methods"][i]["optimizer"]["params"] = e.task.methods[i].params;
    }
  if (e.task.kind == "compare") {
    task["runs"] = e.task.runs;
    task["reference"] = e.task.reference;
    task["max_evaluations"] = e.task.max_evaluations;
    task["divergence_penalty"] = e.task.divergence_penalty;
    auto tunables_of = [](const Plan& p) {
      Json tun = Json::array();
      for (auto& t : p.tunables)
        tun.push_back({{"name", t.name}, {"group", t.group_name}, {"lower", t.lo}, {"upper", t.hi},
                       {"integer", t.integer}, {"initial", t.initial}});
      return tun;
    };
    // A method with its own graph gets its own resolved tunables (the top-level list is the base graph's).
    for (size_t i = 0; i < e.task.methods.size(); ++i) {
      const MethodSpec& m = e.task.methods[i];
      if (!m.components.empty() || m.own_tunables) task["methods"][i]["tunables_resolved"] = tunables_of(*m.graph.plan);
    }
    auto names = [&](const char* key, const std::vector<BaselineSpec>& bs, Json& at) {
      for (size_t i = 0; i < bs.size(); ++i) at[key][i]["name"] = bs[i].name;
    };
    names("baselines", e.task.baselines, task);
    for (size_t j = 0; j < e.task.also_evaluate.size(); ++j) names("baselines", e.task.also_evaluate[j].baselines, task["also_evaluate"][j]);
  }
  if (e.task.kind == "tune") {
    task["optimizer"]["params"] = e.task.optimizer_params;
    task["max_evaluations"] = e.task.max_evaluations;
    task["divergence_penalty"] = e.task.divergence_penalty;
  }
  return e;
}

StagedRun StageExperiment(const Experiment& e, const std::string& out_dir, const RunOptions& ro) {
  auto start = std::chrono::steady_clock::now();
  // The folder first: it locks the target, so that no other run's checkpoint is opened or
  // discarded meanwhile; never inside a folder holding something the run reads.
  auto staged = std::make_unique<RunFolder>(out_dir, InputsOf(e));
  RunFolder& folder = *staged;
  folder.set_png_plots(ro.plots.png);
  std::unique_ptr<Checkpoint> checkpoint = OpenCheckpoint(e, folder.target(), ro);
  Json m;
  if (e.task.kind == "fit") {
    m = RunFit(e, folder, ro);
  } else if (e.task.kind == "tune") {
    m = RunTune(e, folder, ro, *checkpoint);
  } else if (e.task.kind == "compare") {
    m = RunCompare(e, folder, ro, *checkpoint);
  } else {
    RecordedRun r = Record(e, nullptr);
    m["task"] = "simulate";
    m["outcome"] = OutcomeJson(r.outcome);
    if (!e.task.objective.metric.empty()) {  // a tuned.json: the fitness the tune gave these parameters
      GraphInstance g(e.plan);
      m["objective"] = ObjectiveJson(e.task.objective);
      m["fitness"] = EvaluateCandidate(e, g, nullptr).fitness;
    }
    if (!r.linear_solver.empty()) m["linear_solver"] = r.linear_solver;
    WriteRecorded(folder, e, r, m);
  }
  m["total_wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const Json provenance = RunProvenance(e);  // what produced the run (provenance.hpp)
  m["provenance"] = provenance;
  Json resolved = e.plan.resolved;
  resolved["provenance"] = provenance;
  folder.Write("config.resolved.json", resolved.dump(2) + "\n");
  folder.Write("metrics.json", m.dump(2) + "\n");
  // Last, from the files just written: `cicada report` on the folder makes the same page.
  if (ro.plots.html) folder.Write("report.html", ReportHtml(folder.staging()));
  return StagedRun(std::move(checkpoint), std::move(staged), std::move(m));
}

StagedRun::StagedRun(std::unique_ptr<Checkpoint> checkpoint, std::unique_ptr<RunFolder> folder, Json metrics)
    : folder_(std::move(folder)), checkpoint_(std::move(checkpoint)), metrics_(std::move(metrics)) {}
StagedRun::StagedRun(StagedRun&&) noexcept = default;
StagedRun::~StagedRun() = default;

const std::string& StagedRun::target() const { return folder_->target(); }

void StagedRun::Commit() {
  folder_->Commit();
  if (checkpoint_) checkpoint_->Remove();
}

Json RunExperiment(const Experiment& e, const std::string& out_dir, const RunOptions& ro) {
  StagedRun staged = StageExperiment(e, out_dir, ro);
  staged.Commit();
  return staged.metrics();
}

}  // namespace cicada::runtime
