#pragma once
// What modelDescription.xml says, for FMI 2.0 and 3.0 alike: the interfaces, the variables with
// their types, causalities, start values, bounds and units, and the sizes model exchange needs.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace cicada::fmi {

enum class FmiVersion { fmi2, fmi3 };

// FMI 2 Real is float64, Integer is int32; Enumeration is an int32 (FMI 2) or int64 (FMI 3).
enum class VariableType {
  float64, float32, int8, uint8, int16, uint16, int32, uint32, int64, uint64,
  boolean, string, enumeration, binary, clock
};
enum class Causality {
  parameter, calculated_parameter, structural_parameter, input, output, local, independent
};
enum class Variability { constant, fixed, tunable, discrete, continuous };

struct Variable {
  std::string name;
  std::uint32_t value_reference = 0;
  VariableType type = VariableType::float64;
  Causality causality = Causality::local;
  Variability variability = Variability::continuous;
  std::optional<std::string> start;  // as written (numbers, true/false, or a string)
  std::optional<double> min, max;    // from the variable, else from its declared type
  std::string unit;                  // likewise
  std::string declared_type;
  std::string description;
  bool is_array = false;             // an FMI 3 variable with <Dimension>: not a scalar
};

struct InterfaceInfo {
  std::string model_identifier;  // the binary's file name without .so
  bool can_be_instantiated_only_once_per_process = false;
  bool can_handle_variable_step_size = false;  // co-simulation only
  bool needs_execution_tool = false;
  bool needs_completed_integrator_step = false;  // model exchange: call CompletedIntegratorStep
};

// One output of <ModelStructure> (FMI 2 <Outputs><Unknown index dependencies>, FMI 3 <Output
// valueReference dependencies>), as indices into ModelDescription::variables.
struct OutputStructure {
  std::size_t variable = 0;
  // The variables it depends on directly; nullopt when the attribute is absent, which the
  // standard reads as "depends on every variable it may depend on" (every input, for an importer).
  std::optional<std::vector<std::size_t>> dependencies;
};

struct DefaultExperiment {
  std::optional<double> start_time, stop_time, tolerance, step_size;
};

struct ModelDescription {
  FmiVersion version = FmiVersion::fmi2;
  std::string fmi_version;  // as written: "2.0", "3.0" ...
  std::string model_name;
  std::string token;        // FMI 2 guid, FMI 3 instantiationToken
  std::string description;
  std::string generation_tool;
  std::optional<InterfaceInfo> model_exchange, co_simulation;
  DefaultExperiment default_experiment;
  std::size_t number_of_event_indicators = 0;
  std::size_t number_of_continuous_states = 0;
  std::vector<Variable> variables;
  std::vector<OutputStructure> outputs;  // <ModelStructure>'s outputs, in its order
  std::vector<std::string> unit_names;   // <UnitDefinitions>

  const Variable* Find(std::string_view name) const;
};

// `where` names the file in messages, e.g. "tank.fmu: modelDescription.xml". Throws FmuError:
// malformed XML (with line:col), an fmiVersion other than 2.0 or 3.x, no interface, a variable
// without name, value reference or type, a <ModelStructure> output or dependency that names no
// variable.
ModelDescription ParseModelDescription(std::string_view xml, const std::string& where);

// The numeric value of a start text (true/false as 1/0); nullopt for none or a string.
std::optional<double> NumericStart(const Variable& v);

const char* TypeName(VariableType t);
const char* CausalityName(Causality c);

}  // namespace cicada::fmi
