// A component's descriptor in C++ form: what the host knows about a component before it creates
// one. Parsed from the JSON the plugin's describe() returns.
#pragma once

#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "cicada/runtime/json_document.hpp"

namespace cicada::runtime {

struct PortInfo {
  std::string name;
  int size = 1;               // when size_param is empty
  std::string size_param;     // an integer structural parameter giving the size
  std::string unit;
  std::optional<std::vector<std::string>> depends_on;  // outputs: feedthrough inputs
  bool has_safe_range = false;
  double safe_lo = 0, safe_hi = 0;
  // Optional names and units of a vector port's elements (descriptor keys "elements" and
  // "element_units", which hosts before them ignore); empty when not declared.
  std::vector<std::string> elements, element_units;
};

struct ParamInfo {
  std::string name;
  std::string type;        // real | integer | boolean | string
  std::string mutability;  // structural | fixed | tunable | online
  Json default_value;
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  std::string unit, group, doc;
  std::vector<std::string> choices;
  // A tunable searched only when the config names it (task.tunables only, bounds or groups):
  // a file-shaped component's parameters (an FMU's physics) are not the controller's to tune.
  bool opt_in = false;
  // A string naming a file or folder ("file" | "folder", "" = not a path), resolved by the host
  // against the config's folder (file_parameter.hpp); path_words are values that are not paths.
  std::string path;
  std::vector<std::string> path_words;
  bool is_vector = false;  // a real vector: `size` elements (or the size parameter's value)
  int size = 1;
  std::string size_param;
  bool numeric() const { return type == "real" || type == "integer" || type == "boolean"; }
};

// A model slot a block declares (ABI 1.4): the model it predicts with, named in the config.
struct ModelSlotInfo {
  std::string name, doc;
  int inputs = 1, outputs = 1;             // when the *_param is empty
  std::string inputs_param, outputs_param; // integer parameters giving the widths
};

struct Descriptor {
  std::string kind, name, version, summary, integrator;
  std::string time_unit;  // "time_unit": the unit of t and of the sample time; "" = not declared (s)
  std::vector<PortInfo> inputs, outputs;
  std::vector<ParamInfo> parameters;
  std::vector<ModelSlotInfo> model_slots;
  int states = 0;
  std::string states_param;
  double sample_time = 0.0;  // 0 = continuous
  std::string sample_time_param;
  bool sequential_only = false;
  int max_batch = 0;
  // ABI 1.5 (docs/writing-a-plugin.md, "Components shaped by their configuration"). In a static
  // descriptor: "shape": "configured" (the shape is configured_descriptor's) and "opens", the
  // file extensions its parameter `file` opens. In a configured one: names that are not ports,
  // with the reason, and whether only one instance may live in a process.
  bool shape_configured = false;
  std::vector<std::string> opens;  // ".fmu", with the dot
  std::map<std::string, std::string> unavailable_ports;
  bool one_instance_per_process = false;
  Json raw;

  static Descriptor FromJson(const std::string& json_text);  // throws std::runtime_error
  int ParamIndex(const std::string& name) const;             // -1 if unknown
  std::vector<std::string> ParamNames() const;
  std::vector<std::string> ModelSlotNames() const;
};

}  // namespace cicada::runtime
