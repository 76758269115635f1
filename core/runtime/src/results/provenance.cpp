#include "cicada/runtime/provenance.hpp"

#include <map>
#include <set>

#include "build_provenance.hpp"  // generated at build time (core/runtime/build_provenance.cmake)
#include "cicada/digest/sha256.hpp"

namespace cicada::runtime {

namespace {

// One library's record in the making: its origin and the components used from it.
struct UsedLibrary {
  LibraryOrigin origin;
  std::set<std::pair<std::string, std::string>> components;  // (name, version)
};
using UsedLibraries = std::map<std::string, UsedLibrary>;  // by file: sorted, each once

template <class Factory>
void Use(const Factory* f, UsedLibraries& out) {
  if (!f || f->library.empty() || f->library.front() == '<') return;  // "<built-in>": the host's own
  UsedLibrary& u = out[f->library];
  u.origin = f->origin;
  u.components.insert({f->descriptor.name, f->descriptor.version});
}

void UsePlan(const Plan* p, UsedLibraries& out) {
  if (!p) return;
  for (const PlannedBlock& b : p->blocks) {
    Use(b.factory, out);
    for (const PlannedModel& m : b.models) Use(m.factory, out);
  }
}

UsedLibraries LibrariesOf(const Experiment& e) {
  UsedLibraries out;
  UsePlan(&e.plan, out);
  const TaskSpec& t = e.task;
  Use(t.optimizer, out);
  for (const MethodSpec& m : t.methods) Use(m.optimizer, out), UsePlan(m.graph.plan.get(), out);
  for (const BaselineSpec& b : t.baselines) UsePlan(b.graph.plan.get(), out);
  for (const EvaluationSpec& ev : t.also_evaluate) {
    for (const FlightGraph& g : ev.graphs) UsePlan(g.plan.get(), out);
    for (const BaselineSpec& b : ev.baselines) UsePlan(b.graph.plan.get(), out);
  }
  return out;
}

Json LibraryJson(const std::string& file, const UsedLibrary& u) {
  Json components = Json::array();
  for (const auto& [name, version] : u.components) components.push_back({{"name", name}, {"version", version}});
  Json j = {{"library", file}, {"plugin", u.origin.plugin}, {"abi", u.origin.abi}, {"components", components}};
  try {
    j["sha256"] = digest::sha256_of_file(file);
  } catch (const digest::DigestError& err) {
    j["sha256"] = nullptr;
    j["sha256_error"] = err.what();
  }
  return j;
}

}  // namespace

Json BuildProvenance() {
  return {{"cicada_version", CICADA_VERSION_TEXT}, {"build_commit", CICADA_BUILD_COMMIT},
          {"compiler", {{"id", CICADA_COMPILER_ID}, {"version", CICADA_COMPILER_VERSION}}}};
}

Json RunProvenance(const Experiment& e) {
  Json p = BuildProvenance();
  Json plugins = Json::array();
  for (const auto& [file, used] : LibrariesOf(e)) plugins.push_back(LibraryJson(file, used));
  p["plugins"] = plugins;
  return p;
}

std::string ProvenanceMarkdown(const Json& p) {
  const Json& c = p["compiler"];
  std::string md = "Provenance: cicada " + p["cicada_version"].get<std::string>() + ", build " +
                   p["build_commit"].get<std::string>() + ", compiler " + c["id"].get<std::string>() + " " +
                   c["version"].get<std::string>() + "; plugin libraries used:\n\n";
  for (const Json& l : p["plugins"]) {
    std::string names;
    for (const Json& comp : l["components"])
      names += (names.empty() ? "" : ", ") + comp["name"].get<std::string>() + " " + comp["version"].get<std::string>();
    const std::string sha = l["sha256"].is_string() ? l["sha256"].get<std::string>() : "unreadable";
    md += "- `" + l["library"].get<std::string>() + "` (plugin " + l["plugin"].get<std::string>() + ", ABI " +
          l["abi"].get<std::string>() + "; " + names + "): SHA-256 " + sha + "\n";
  }
  return md;
}

}  // namespace cicada::runtime
