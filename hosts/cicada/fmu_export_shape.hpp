// What an exported FMU shows of one component of an experiment: its ports as Real inputs and
// outputs (a port of size n as name[1] .. name[n]), its numeric fixed and tunable parameters
// as FMI parameters with start, min and max, and its sample time (docs/fmi.md, "Export").
#pragma once

#include <string>
#include <vector>

#include "cicada/runtime/plan.hpp"
#include "component_manifest.hpp"

namespace cicada::host {

struct ExportedPort {
  std::string name, unit;
  std::vector<int> depends_on;  // outputs: indices of the inputs it reads directly
};

struct FmuExportShape {
  std::string component;  // the instance name in the config
  std::string type;       // its component type
  std::string library;    // the plugin library it comes from
  double start_time = 0, stop_time = 0;
  std::vector<ExportedPort> inputs, outputs;
  std::vector<std::string> parameter_units, parameter_docs;  // by manifest parameter
  fmi_export::ComponentManifest manifest;                    // guid and library name left to the writer
};

// The shape of block b of `plan`; throws ConfigError naming the component and what an FMU
// cannot carry (a continuous block, model slots, a file or other free-text parameter, a
// component that is itself shaped by a file).
FmuExportShape ExportShape(const runtime::Plan& plan, const runtime::PlannedBlock& b);

}  // namespace cicada::host
