#include "tasks/tuned_config.hpp"

#include <cmath>

#include <boost/filesystem.hpp>

namespace cicada::runtime {

namespace fs = boost::filesystem;

namespace {

// The keys of a runnable experiment (graph_builder's top-level keys, less what a tune adds).
const std::vector<std::string> kExperimentKeys = {"name", "description", "plugin_paths", "components", "connections",
                                                  "simulation"};

const ParamInfo* FindParam(const Descriptor& d, const std::string& name) {
  const int i = d.ParamIndex(name);
  return i < 0 ? nullptr : &d.parameters[static_cast<size_t>(i)];
}

// A tunable value as its parameter's type takes it: a whole number for an integer, true/false for
// a boolean, the double itself (printed to round trip exactly) for a real.
Json TypedValue(const ParamInfo& p, double v) {
  if (p.type == "boolean") return v != 0.0;
  if (p.type == "integer") return static_cast<int64_t>(std::llround(v));
  return v;
}

// Writes x into params: a tunable is "block.param" or "block.param[e]" (an element of a vector).
void WriteTunables(Json& components, const Plan& plan, const std::vector<double>& x) {
  for (size_t i = 0; i < plan.tunables.size() && i < x.size(); ++i) {
    const Tunable& t = plan.tunables[i];
    const PlannedBlock& b = plan.blocks[static_cast<size_t>(t.block)];
    std::string name = t.name.substr(b.name.size() + 1);
    long element = -1;
    if (const size_t open = name.find('['); open != std::string::npos) {
      element = std::stol(name.substr(open + 1));
      name = name.substr(0, open);
    }
    const ParamInfo* p = FindParam(b.factory->descriptor, name);
    if (!p) continue;  // cannot happen: the tunable was made from this descriptor
    Json& value = components[b.name]["params"][name];
    if (element >= 0) value[static_cast<size_t>(element)] = TypedValue(*p, x[i]);
    else value = TypedValue(*p, x[i]);
  }
}

// A string parameter naming a file that exists as given (relative to where the tune ran, as the
// components open it) becomes that file's absolute path.
void AbsoluteFileParams(Json& params, const Descriptor& d) {
  for (const ParamInfo& p : d.parameters) {
    if (p.type != "string" || !p.choices.empty() || !params.contains(p.name) || !params[p.name].is_string()) continue;
    const fs::path v(params[p.name].get<std::string>());
    boost::system::error_code ec;
    if (!v.empty() && v.is_relative() && fs::exists(v, ec)) params[p.name] = fs::absolute(v).lexically_normal().string();
  }
}

void AbsolutePaths(Json& config, const Plan& plan, const fs::path& config_folder) {
  for (const PlannedBlock& b : plan.blocks) {
    if (!b.factory) continue;
    AbsoluteFileParams(config["components"][b.name]["params"], b.factory->descriptor);
    for (const PlannedModel& m : b.models)
      if (m.factory) AbsoluteFileParams(config["components"][b.name]["models"][m.slot]["params"], m.factory->descriptor);
  }
  if (config.contains("plugin_paths") && config["plugin_paths"].is_array())
    for (Json& p : config["plugin_paths"])
      if (p.is_string() && fs::path(p.get<std::string>()).is_relative())  // relative to the config's folder
        p = fs::absolute(config_folder / p.get<std::string>()).lexically_normal().string();
}

// The simulate task: the tuning objective (so the run reports the fitness), tracking, penalty.
Json SimulateTask(const Json& tuned_task) {
  Json task = {{"kind", "simulate"}};
  for (const char* k : {"objective", "tracking", "divergence_penalty"})
    if (tuned_task.contains(k)) task[k] = tuned_task[k];
  return task;
}

}  // namespace

Json TunedConfig(const Experiment& e, const Plan& plan, const std::vector<double>& x, const std::string& name,
                 const Json& provenance) {
  Json out = Json::object();
  for (const std::string& k : kExperimentKeys)
    if (plan.resolved.contains(k)) out[k] = plan.resolved[k];
  out["name"] = name;
  WriteTunables(out["components"], plan, x);
  AbsolutePaths(out, plan, fs::absolute(fs::path(e.doc.file()).parent_path()));
  out["task"] = SimulateTask(e.plan.resolved.value("task", Json::object()));
  out["provenance"] = provenance;
  return out;
}

}  // namespace cicada::runtime
