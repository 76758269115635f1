#include "fmu_settings.hpp"

#include <cmath>
#include <stdexcept>

namespace cicada::fmu_plant {

const std::vector<std::string>& static_parameter_names() {
  static const std::vector<std::string> names = {"file", "interface", "step", "group"};
  return names;
}

nlohmann::json static_parameters_json() {
  using nlohmann::json;
  auto text = [](const char* name, const char* def, const char* doc) {
    return json{{"name", name}, {"type", "string"}, {"default", def}, {"unit", ""},
                {"mutability", "structural"}, {"doc", doc}};
  };
  json iface = text("interface", "auto",
                    "auto: model exchange when the FMU has it (co-simulation when it has events and both), else co-simulation; or model_exchange, co_simulation");
  iface["choices"] = {"auto", "model_exchange", "co_simulation"};
  json step = {{"name", "step"}, {"type", "real"}, {"default", 0.0}, {"unit", "s"}, {"mutability", "structural"},
               {"min", 0.0}, {"max", nullptr},
               {"doc", "co-simulation communication step; 0: the FMU's DefaultExperiment stepSize"}};
  return json::array({text("file", "", "the FMU archive (a path relative to the config's folder)"), iface, step,
                      text("group", "", "the CPSO group of the FMU's tunable parameters; \"\": the component name")});
}

const char* static_descriptor() {
  static const std::string d = [] {
    nlohmann::json j = {{"kind", "plant"}, {"name", "fmu"}, {"version", "1.0.0"},
                        {"summary", "An FMU (FMI 2.0 or 3.0, model exchange or co-simulation) as a plant: ports, "
                                    "parameters and states from its modelDescription.xml"},
                        {"shape", "configured"}, {"opens", {".fmu"}},
                        {"inputs", nlohmann::json::array()}, {"outputs", nlohmann::json::array()},
                        {"parameters", static_parameters_json()}, {"states", 0}, {"sample_time", 0.0},
                        {"sequential_only", false}, {"max_batch", 0}};
    return j.dump();
  }();
  return d.c_str();
}

namespace {
std::string text_of(const nlohmann::json& params, const char* name, const std::string& fallback) {
  if (!params.contains(name)) return fallback;
  if (!params[name].is_string()) throw std::invalid_argument(std::string("parameter '") + name + "' must be a string");
  return params[name].get<std::string>();
}
}  // namespace

FmuSettings read_settings(const nlohmann::json& params) {
  FmuSettings s;
  s.file = text_of(params, "file", "");
  if (s.file.empty()) throw std::invalid_argument("parameter 'file' is required: the path of the .fmu archive");
  s.interface = text_of(params, "interface", "auto");
  if (s.interface != "auto" && s.interface != "model_exchange" && s.interface != "co_simulation")
    throw std::invalid_argument("parameter 'interface' = \"" + s.interface +
                                "\" is not one of auto, model_exchange, co_simulation");
  if (params.contains("step")) {
    if (!params["step"].is_number()) throw std::invalid_argument("parameter 'step' must be a number");
    s.step = params["step"].get<double>();
    if (!(s.step >= 0.0 && std::isfinite(s.step)))
      throw std::invalid_argument("parameter 'step' = " + params["step"].dump() + " must be finite and >= 0");
  }
  s.group = text_of(params, "group", "");
  return s;
}

}  // namespace cicada::fmu_plant
