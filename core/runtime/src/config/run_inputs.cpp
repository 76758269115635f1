#include "cicada/runtime/run_inputs.hpp"

#include <boost/filesystem.hpp>

namespace cicada::runtime {

namespace fs = boost::filesystem;

namespace {

bool Names(const std::string& path) {
  boost::system::error_code ec;
  return !path.empty() && fs::exists(fs::symlink_status(path, ec));
}

// The string parameters of one component (or model) whose values name existing paths.
void AddParams(std::vector<RunInput>& out, const Descriptor& d, const Json& params, const std::string& who) {
  for (const ParamInfo& p : d.parameters) {
    if (p.type != "string" || !p.choices.empty() || !params.contains(p.name) || !params[p.name].is_string()) continue;
    const std::string v = params[p.name].get<std::string>();
    if (Names(v)) out.emplace_back(v, who + ", parameter '" + p.name + "'");
  }
}

void AddPlan(std::vector<RunInput>& out, const Plan& plan, const std::string& graph) {
  for (const PlannedBlock& b : plan.blocks) {
    if (!b.factory) continue;
    const std::string who = "component '" + b.name + "' (" + b.factory->descriptor.name + ")" + graph;
    AddParams(out, *b.descriptor, b.params, who);  // its shape's parameters: a configured one's file too
    for (const PlannedModel& m : b.models)
      if (m.factory)
        AddParams(out, m.factory->descriptor, m.params,
                  "component '" + b.name + "' (" + b.factory->descriptor.name + ")" + graph + ", model '" + m.slot + "' (" + m.factory->descriptor.name + ")");
  }
}

void AddBaseline(std::vector<RunInput>& out, const BaselineSpec& b, const fs::path& base) {
  fs::path config(b.config);
  if (config.is_relative()) config = base / config;
  out.emplace_back(config.string(), "the config of baseline '" + b.name + "'");
  if (b.graph.plan) AddPlan(out, *b.graph.plan, " of baseline '" + b.name + "'");
}

}  // namespace

std::vector<RunInput> InputsOf(const Experiment& e) {
  std::vector<RunInput> out;
  out.emplace_back(e.doc.file(), "the config");
  if (!e.fit.data.empty()) out.emplace_back(e.fit.data, "task.data");
  const fs::path base = fs::path(e.doc.file()).parent_path();
  const Json& root = e.doc.root();
  if (root.is_object() && root.contains("plugin_paths") && root["plugin_paths"].is_array())
    for (const Json& p : root["plugin_paths"])
      if (p.is_string()) {
        fs::path path(p.get<std::string>());
        out.emplace_back((path.is_relative() ? base / path : path).string(), "plugin_paths");
      }
  AddPlan(out, e.plan, "");
  const TaskSpec& t = e.task;
  for (const MethodSpec& m : t.methods)
    if (m.graph.plan) AddPlan(out, *m.graph.plan, " of method '" + m.name + "'");
  for (const BaselineSpec& b : t.baselines) AddBaseline(out, b, base);
  for (const EvaluationSpec& v : t.also_evaluate) {
    for (size_t i = 0; i < v.graphs.size(); ++i)
      if (v.graphs[i].plan) AddPlan(out, *v.graphs[i].plan, " of also_evaluate '" + v.name + "'");
    for (const BaselineSpec& b : v.baselines) AddBaseline(out, b, base);
  }
  return out;
}

}  // namespace cicada::runtime
