// cicada export-fmu CONFIG COMPONENT --out x.fmu [--from RUN_DIR]: one component of an
// experiment as an FMI 2.0 co-simulation FMU (docs/fmi.md, "Export").
#pragma once

#include <string>

#include "cicada/runtime/plugin_registry.hpp"

namespace cicada::host {

struct ExportFmuOptions {
  std::string config, component, out;
  std::string from;  // a run folder whose tuned parameters become the start values, or ""
};

struct ExportedFmu {
  std::string model_identifier, type;
  int inputs = 0, outputs = 0, parameters = 0;
  double step = 0;
  std::string from;  // "tuned.json" or "metrics.json" when --from applied one
};

// Throws ConfigError (exit 2) for bad input: the config, an unknown component ("did you mean"),
// a run folder without tuned parameters for it, what the FMU cannot carry, an --out folder that
// does not exist. Nothing is written unless everything succeeds.
ExportedFmu ExportFmu(const ExportFmuOptions& o, runtime::PluginRegistry& registry);

}  // namespace cicada::host
