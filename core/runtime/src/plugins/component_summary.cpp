#include "cicada/runtime/component_summary.hpp"

#include "cicada/runtime/configured_shape.hpp"
#include "cicada/runtime/diagnostics.hpp"

namespace cicada::runtime {

Json ComponentSummary(const Descriptor& d, const std::string& library) {
  Json params = Json::array();
  for (auto& p : d.parameters) {
    Json j = {{"name", p.name}, {"type", p.type}, {"mutability", p.mutability}, {"default", p.default_value}};
    if (!p.group.empty()) j["group"] = p.group;
    params.push_back(j);
  }
  return Json{{"name", d.name}, {"kind", d.kind}, {"version", d.version}, {"summary", d.summary},
              {"library", library}, {"parameters", params}};
}

Json ComponentList(const PluginRegistry& registry) {
  Json all = Json::array();
  for (auto& b : registry.blocks()) all.push_back(ComponentSummary(b.descriptor, b.library));
  for (auto& o : registry.optimizers()) all.push_back(ComponentSummary(o.descriptor, o.library));
  return all;
}

Descriptor DescribeComponent(const PluginRegistry& registry, const std::string& name) {
  if (auto* b = registry.FindBlock(name)) return b->descriptor;
  if (auto* o = registry.FindOptimizer(name)) return o->descriptor;
  if (const BlockFactory* opener = OpenerOf(registry, name)) return DescribeFile(registry, *opener, name);
  std::vector<std::string> all = registry.BlockNames();
  for (auto& n : registry.OptimizerNames()) all.push_back(n);
  throw ConfigError("unknown component '" + name + "'" + NearestHint(name, all) + registry.SkippedNote());
}

}  // namespace cicada::runtime
