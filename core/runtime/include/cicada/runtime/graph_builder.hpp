// Compiles an experiment config into a Plan. Single use: Build() gathers every error it can find
// (unknown names with hints, types, bounds, sizes, unconnected inputs, algebraic loops) and throws
// one ConfigError with all of them; it never returns a half-built plan.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "cicada/runtime/json_document.hpp"
#include "cicada/runtime/plan.hpp"
#include "cicada/runtime/plugin_registry.hpp"

namespace cicada::runtime {

struct BuildOptions {
  // Unconnected inputs become external inputs fed by the caller (simulate-plant), instead of an
  // error.
  bool external_inputs = false;
};

class GraphBuilder {
 public:
  GraphBuilder(const JsonDocument& doc, const PluginRegistry& registry, BuildOptions options = {});
  Plan Build();

 private:
  void Error(const std::string& pointer, const std::string& message);
  void BuildComponents(Plan& plan);
  const BlockFactory* ComponentFactory(const std::string& cptr, const std::string& name, const Json& c,
                                       Plan& plan);          // null: reported
  std::shared_ptr<const Descriptor> ComponentShape(const std::string& cptr, const std::string& name,
                                                   const BlockFactory& f, Json& given);  // null: reported
  void SizeBlock(const std::string& cptr, PlannedBlock& b);  // ports, states, sample time
  void BuildModels(const std::string& cptr, const Json& c, PlannedBlock& b);  // the "models" entry
  void BuildModel(const std::string& cptr, const std::string& sptr, const std::string& who, const ModelSlotInfo& slot,
                  const Json& m, const std::vector<std::string>& model_types, PlannedBlock& b);  // one slot
  const BlockFactory* ModelType(const std::string& tptr, const std::string& type, const std::string& for_slot,
                                const std::vector<std::string>& model_types);
  void BuildConnections(Plan& plan);
  void BuildTimeUnit(Plan& plan);  // the components' declared time unit (one for all of them)
  bool ReadConnection(const std::string& ptr, const Json& entry, std::string& from_s, std::string& to_s);
  void ExcuseMisnamedInputs(const PlannedBlock& b, int bi, const std::vector<std::string>& names,
                            std::map<std::pair<int, int>, std::string>& connected);
  // `misnamed`: block -> the input names its connections gave that it does not have.
  void Connect(Plan& plan, const std::string& ptr, const std::string& from_s, const std::string& to_s,
               std::map<std::pair<int, int>, std::string>& connected,
               std::map<int, std::vector<std::string>>& misnamed);
  int PortIndex(const std::string& ptr, const PlannedBlock& b, const std::string& block, const std::string& port,
                bool output);
  void BuildOrder(Plan& plan);
  void BuildSimulation(Plan& plan);
  double SimulationNumber(const Json& sim, const char* key, double def, bool required);
  void SimulationTimes(Plan& plan, const Json& sim);
  void SampleGrid(Plan& plan);
  void SimulationSolvers(Plan& plan, const Json& sim);
  void LoggedSignals(Plan& plan, const Json& sim);
  void BuildTunables(Plan& plan);
  struct TunableCandidates;  // every tunable element before the task's selection
  void CollectTunables(PlannedBlock& b, int block, TunableCandidates& c);
  int TunableIndex(const Plan& plan, const TunableCandidates& c, const std::string& ptr, const std::string& name);
  std::vector<bool> SelectTunables(const Plan& plan, const TunableCandidates& c, const Json& spec);
  void RegroupTunables(const Plan& plan, TunableCandidates& c, const Json& spec);
  std::vector<std::string> NarrowBounds(const Plan& plan, TunableCandidates& c, const Json& spec);
  void AdmitTunables(Plan& plan, const TunableCandidates& c, const std::vector<bool>& keep,
                     const std::vector<std::string>& bounds_at, bool searched);
  Json ElementGroups(const PlannedBlock& b);
  // Resolved and checked parameters, path parameters made absolute (file_parameter.hpp); `who`
  // ("component 'ref' (table_source)") heads a missing file's error.
  Json ResolveParams(const std::string& ptr, const Descriptor& d, const Json& given, const std::string& who = "");

  const JsonDocument& doc_;
  const PluginRegistry& registry_;
  BuildOptions options_;
  std::vector<Diagnostic> errors_;
};

// Checks given parameter values against a descriptor (unknown names with hints, types, bounds,
// choices) and returns every declared parameter with its value; problems go to `errors`.
Json ResolveParameters(const JsonDocument& doc, const std::string& pointer, const Descriptor& d,
                       const Json& given, std::vector<Diagnostic>& errors);

// Loads the plugins a config names (plugin_paths, relative to the config file) plus the default
// search path.
void LoadPluginsFor(const JsonDocument& doc, PluginRegistry& registry);

// Applies "--set a.b.c=value" overrides; value is parsed as JSON, or taken as a string.
void ApplyOverride(Json& root, const std::string& assignment);

}  // namespace cicada::runtime
