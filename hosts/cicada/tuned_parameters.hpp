// The tuned parameters of one component in a run folder, as --set overrides of the config:
// from tuned.json (the tuned experiment, docs/results.md) when the folder has one, else from
// metrics.json's best_parameters_flat.
#pragma once

#include <string>
#include <vector>

namespace cicada::host {

struct TunedParameters {
  std::string source;                  // "tuned.json" or "metrics.json"
  std::vector<std::string> overrides;  // "components.C.params.kp=1.25"
};

// Throws ConfigError naming the folder when it holds neither file, or nothing for `component`.
TunedParameters TunedParametersOf(const std::string& run_dir, const std::string& component);

}  // namespace cicada::host
