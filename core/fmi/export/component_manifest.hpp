// resources/cicada_component.json: what `cicada export-fmu` tells the FMU binary about the one
// component it carries (docs/fmi.md, "Export"). Value references: inputs are 0 .. nu-1 (the
// block's u, ports concatenated), outputs nu .. nu+ny-1 (its y), then one per parameter.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace cicada::fmi_export {

struct ExportedParameter {
  std::string name;
  std::string type;  // real | integer | boolean
  int element = -1;  // an element of a vector parameter, or -1 for a scalar
  double start = 0;
  double lo = 0, hi = 0;  // bounds, inclusive (infinite when unbounded)
};

struct ComponentManifest {
  std::string library;    // the plugin library's file name, in resources/
  std::string component;  // the block type it provides
  std::string guid;       // must match fmi2Instantiate's
  double sample_time = 0;
  int nu = 0, ny = 0;
  nlohmann::json params;  // every declared parameter with its value, as the host sends at configure
  std::vector<ExportedParameter> parameters;

  nlohmann::json ToJson() const;
  static ComponentManifest FromJson(const nlohmann::json& j);  // throws nlohmann::json::exception
  unsigned ParameterVr(std::size_t i) const { return static_cast<unsigned>(nu + ny) + static_cast<unsigned>(i); }
};

inline constexpr const char* kManifestName = "cicada_component.json";

}  // namespace cicada::fmi_export
