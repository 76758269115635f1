#include "tuned_parameters.hpp"

#include <filesystem>

#include "cicada/runtime/diagnostics.hpp"
#include "cicada/runtime/json_document.hpp"

namespace cicada::host {

namespace fs = std::filesystem;
using runtime::ConfigError;
using runtime::Json;

namespace {

// JSON numbers print to round trip exactly, so the start values are the tuned doubles.
std::string Override(const std::string& component, const std::string& path, const Json& value) {
  return "components." + component + ".params." + path + "=" + value.dump();
}

TunedParameters FromTunedConfig(const std::string& file, const std::string& component) {
  const Json root = runtime::JsonDocument::Load(file).root();
  if (!root.contains("components") || !root["components"].contains(component) ||
      !root["components"][component].contains("params"))
    throw ConfigError(file + ": the tuned experiment has no component '" + component + "'");
  TunedParameters t{"tuned.json", {}};
  for (auto& [name, value] : root["components"][component]["params"].items()) t.overrides.push_back(Override(component, name, value));
  return t;
}

// "C.kp" and "C.w[2]" (an element of a vector) of best_parameters_flat.
TunedParameters FromMetrics(const std::string& file, const std::string& component) {
  const Json root = runtime::JsonDocument::Load(file).root();
  if (!root.contains("best_parameters_flat") || !root["best_parameters_flat"].is_object())
    throw ConfigError(file + ": no best_parameters_flat (was the run a tune?)");
  TunedParameters t{"metrics.json", {}};
  const std::string prefix = component + ".";
  for (auto& [name, value] : root["best_parameters_flat"].items()) {
    if (name.rfind(prefix, 0) != 0) continue;
    std::string path = name.substr(prefix.size());
    if (const size_t open = path.find('['); open != std::string::npos)
      path = path.substr(0, open) + "." + path.substr(open + 1, path.find(']') - open - 1);
    t.overrides.push_back(Override(component, path, value));
  }
  if (t.overrides.empty()) throw ConfigError(file + ": the run tuned no parameter of '" + component + "'");
  return t;
}

}  // namespace

TunedParameters TunedParametersOf(const std::string& run_dir, const std::string& component) {
  const fs::path dir(run_dir);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw ConfigError("--from " + run_dir + ": not a folder");
  if (fs::exists(dir / "tuned.json", ec)) return FromTunedConfig((dir / "tuned.json").string(), component);
  if (fs::exists(dir / "metrics.json", ec)) return FromMetrics((dir / "metrics.json").string(), component);
  throw ConfigError("--from " + run_dir + ": the folder holds neither tuned.json nor metrics.json");
}

}  // namespace cicada::host
