#include "fmu_shape.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cicada::fmu_plant {

bool is_numeric(cf::VariableType t) {
  return t != cf::VariableType::string && t != cf::VariableType::binary && t != cf::VariableType::clock;
}

// A boolean is a switch, not an interval an optimizer searches: it is set by configure only.
bool is_tunable(const cf::Variable& v) { return v.type != cf::VariableType::boolean; }

namespace {

// auto: model exchange when the FMU has it (events included, ABI 1.6).
bool auto_picks_model_exchange(const cf::Fmu& fmu) { return fmu.Has(cf::Interface::model_exchange); }

cf::Interface choose_interface(const cf::Fmu& fmu, const std::string& wanted) {
  if (wanted == "model_exchange" || (wanted == "auto" && auto_picks_model_exchange(fmu))) {
    if (!fmu.Has(cf::Interface::model_exchange))
      throw std::invalid_argument(fmu.name() + " has no model exchange interface (it has co-simulation): use "
                                  "\"interface\": \"co_simulation\"");
    return cf::Interface::model_exchange;
  }
  if (!fmu.Has(cf::Interface::co_simulation))
    throw std::invalid_argument(fmu.name() + " has no co-simulation interface (it has model exchange): use "
                                "\"interface\": \"model_exchange\"");
  return cf::Interface::co_simulation;
}

void refuse_unsupported(const cf::Fmu& fmu) {
  const cf::ModelDescription& md = fmu.description();
  for (const cf::Variable& v : md.variables)
    if (v.type == cf::VariableType::clock)
      throw std::invalid_argument(fmu.name() + " declares the clock '" + v.name +
                                  "'; FMI 3 clocks and scheduled execution are not supported");
}

double step_of(const cf::Fmu& fmu, const FmuSettings& settings) {
  if (settings.step > 0.0) return settings.step;
  const auto& d = fmu.description().default_experiment.step_size;
  if (d && *d > 0.0 && std::isfinite(*d)) return *d;
  throw std::invalid_argument("parameter 'step' is 0 and " + fmu.name() +
                              " gives no DefaultExperiment stepSize: co-simulation needs \"step\" > 0");
}

const char* kind_of_unavailable(cf::VariableType t) {
  return t == cf::VariableType::string ? "a String" : t == cf::VariableType::binary ? "a Binary" : "a Clock";
}

// Which input ports each output reads directly: <ModelStructure>'s dependencies that are ports;
// an absent attribute (or an output it does not list) reads every input.
void read_dependencies(const cf::ModelDescription& md, FmuShape& s) {
  s.feedthrough.assign(s.inputs.size(), false);
  for (std::size_t out : s.outputs) {
    const auto listed = std::find_if(md.outputs.begin(), md.outputs.end(),
                                     [&](const cf::OutputStructure& o) { return o.variable == out; });
    std::vector<std::size_t> reads;
    for (std::size_t k = 0; k < s.inputs.size(); ++k) {
      const bool all = listed == md.outputs.end() || !listed->dependencies;
      const bool named = !all && std::count(listed->dependencies->begin(), listed->dependencies->end(), s.inputs[k]);
      if (all || named) reads.push_back(k), s.feedthrough[k] = true;
    }
    s.output_reads.push_back(std::move(reads));
  }
}

}  // namespace

FmuShape shape_of(const cf::Fmu& fmu, const FmuSettings& settings) {
  const cf::ModelDescription& md = fmu.description();
  FmuShape s;
  s.interface = choose_interface(fmu, settings.interface);
  refuse_unsupported(fmu);
  if (s.interface == cf::Interface::model_exchange) {
    s.states = md.number_of_continuous_states;
    s.event_indicators = md.number_of_event_indicators;
    s.needs_completed_step = fmu.Info(s.interface).needs_completed_integrator_step;
  }
  else s.step = step_of(fmu, settings);
  s.once_per_process = fmu.Info(s.interface).can_be_instantiated_only_once_per_process;
  const auto& statics = static_parameter_names();
  for (std::size_t i = 0; i < md.variables.size(); ++i) {
    const cf::Variable& v = md.variables[i];
    if (v.is_array) continue;  // FMI 3 arrays: not scalars (docs/fmi.md)
    const bool port = v.causality == cf::Causality::input || v.causality == cf::Causality::output;
    if (port && !is_numeric(v.type)) {
      s.unavailable[v.name] = std::string(kind_of_unavailable(v.type)) + " variable of " + fmu.name() +
                              " (cicada signals are real)";
    } else if (v.causality == cf::Causality::input) {
      s.inputs.push_back(i);
    } else if (v.causality == cf::Causality::output) {
      s.outputs.push_back(i);
    } else if (v.causality == cf::Causality::parameter && is_numeric(v.type) && cf::NumericStart(v) &&
               (v.variability == cf::Variability::fixed || v.variability == cf::Variability::tunable)) {
      if (std::find(statics.begin(), statics.end(), v.name) != statics.end())
        throw std::invalid_argument(fmu.name() + " has a parameter named '" + v.name +
                                    "', which is one of the fmu component's own (file, interface, step, group)");
      s.parameters.push_back(i);
    }
  }
  read_dependencies(md, s);
  return s;
}

namespace {

using nlohmann::json;

const char* parameter_type(cf::VariableType t) {
  if (t == cf::VariableType::float64 || t == cf::VariableType::float32) return "real";
  return t == cf::VariableType::boolean ? "boolean" : "integer";
}

json bound(const std::optional<double>& b) { return b && std::isfinite(*b) ? json(*b) : json(nullptr); }

json parameter_json(const cf::Variable& v, const FmuSettings& settings) {
  const double start = *cf::NumericStart(v);
  const std::string type = parameter_type(v.type);
  json def = type == "real" ? json(start) : type == "boolean" ? json(start != 0.0) : json(std::llround(start));
  json p = {{"name", v.name}, {"type", type}, {"default", def}, {"unit", v.unit},
            {"mutability", is_tunable(v) ? "tunable" : "fixed"}, {"doc", v.description},
            {"opt_in", true}};  // the plant's physics: tuned only when task.tunables names it
  if (type != "boolean") p["min"] = bound(v.min), p["max"] = bound(v.max);
  if (!settings.group.empty()) p["group"] = settings.group;
  return p;
}

}  // namespace

json descriptor_of(const cf::Fmu& fmu, const FmuShape& shape, const FmuSettings& settings) {
  const cf::ModelDescription& md = fmu.description();
  const bool me = shape.interface == cf::Interface::model_exchange;
  json ins = json::array(), outs = json::array(), ps = static_parameters_json();
  for (std::size_t i : shape.inputs) {
    const cf::Variable& v = md.variables[i];
    ins.push_back({{"name", v.name}, {"size", 1}, {"unit", v.unit}, {"doc", v.description}});
  }
  for (std::size_t k = 0; k < shape.outputs.size(); ++k) {
    const cf::Variable& v = md.variables[shape.outputs[k]];
    json reads = json::array();
    for (std::size_t r : shape.output_reads[k]) reads.push_back(md.variables[shape.inputs[r]].name);
    outs.push_back({{"name", v.name}, {"size", 1}, {"unit", v.unit}, {"doc", v.description}, {"depends_on", reads}});
  }
  for (std::size_t i : shape.parameters) ps.push_back(parameter_json(md.variables[i], settings));
  json d = {{"kind", "plant"}, {"name", "fmu"}, {"version", "1.0.0"},
            {"summary", md.model_name + " from " + fmu.name() + " (FMI " + md.fmi_version + ", " +
                            cf::InterfaceName(shape.interface) + ")"},
            {"inputs", ins}, {"outputs", outs}, {"parameters", ps},
            {"states", me ? static_cast<int>(shape.states) : 0}, {"sample_time", me ? 0.0 : shape.step},
            {"sequential_only", false}, {"max_batch", 0},
            {"one_instance_per_process", shape.once_per_process},
            {"unavailable_ports", json(shape.unavailable)},
            {"fmu", {{"file", fmu.name()}, {"fmi_version", md.fmi_version}, {"model_name", md.model_name},
                     {"interface", me ? "model_exchange" : "co_simulation"},
                     {"model_exchange", fmu.Has(cf::Interface::model_exchange)},
                     {"co_simulation", fmu.Has(cf::Interface::co_simulation)}}}};
  return d;
}

}  // namespace cicada::fmu_plant
