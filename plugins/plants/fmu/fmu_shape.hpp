#pragma once
// How an FMU's variables become a cicada block: which interface, which variables are ports and
// parameters, which inputs each output reads directly, what is refused (docs/fmi.md, "the fmu
// component"). Decided from the model description alone, so the same settings always give the
// same shape (block.h's rule for configured_descriptor).
#include <nlohmann/json.hpp>

#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "cicada/fmi/fmu.hpp"
#include "fmu_settings.hpp"

namespace cicada::fmu_plant {

namespace cf = cicada::fmi;

struct FmuShape {
  cf::Interface interface = cf::Interface::co_simulation;
  double step = 0.0;        // co-simulation communication step
  std::size_t states = 0;   // model exchange: the FMU's continuous states
  std::size_t event_indicators = 0;      // model exchange: its numberOfEventIndicators
  bool needs_completed_step = false;     // model exchange: call completedIntegratorStep
  bool once_per_process = false;
  std::vector<std::size_t> inputs, outputs, parameters;  // indices into the description's variables
  std::vector<std::vector<std::size_t>> output_reads;    // per output: positions in `inputs` it reads directly
  std::vector<bool> feedthrough;                         // per input: some output reads it directly
  std::map<std::string, std::string> unavailable;        // String, Binary, Clock inputs and outputs
};

// Throws std::invalid_argument naming the FMU: a missing interface, clocks, no step for co-simulation, an FMU parameter named like a static one.
FmuShape shape_of(const cf::Fmu& fmu, const FmuSettings& settings);

// The configured descriptor (block.h 1.5), in describe()'s JSON form.
nlohmann::json descriptor_of(const cf::Fmu& fmu, const FmuShape& shape, const FmuSettings& settings);

// A numeric variable is a real signal (floats, integers, booleans, enumerations).
bool is_numeric(cf::VariableType t);
// Whether an FMU parameter is cicada-tunable (set between runs by slot) or fixed (by configure).
bool is_tunable(const cf::Variable& v);

}  // namespace cicada::fmu_plant
