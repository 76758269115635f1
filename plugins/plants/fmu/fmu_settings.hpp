#pragma once
// The fmu plant's own parameters (the static descriptor's): which FMU, which interface, the
// co-simulation step and the group of its tunable parameters.
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace cicada::fmu_plant {

struct FmuSettings {
  std::string file;              // resolved by the host against the config's folder
  std::string interface = "auto";  // auto | model_exchange | co_simulation
  double step = 0.0;             // co-simulation; 0: the FMU's DefaultExperiment stepSize
  std::string group;             // "": the host's default (the component name)
};

// The names of the static parameters, in descriptor order (slots 0..3, never tunable).
const std::vector<std::string>& static_parameter_names();
// The static descriptor's "parameters" array.
nlohmann::json static_parameters_json();
// The static descriptor, as describe() returns it.
const char* static_descriptor();
// The static keys of `params` (others are left to the caller). Throws std::invalid_argument
// naming the parameter: file missing or empty, an interface not among the choices, step < 0.
FmuSettings read_settings(const nlohmann::json& params);

}  // namespace cicada::fmu_plant
