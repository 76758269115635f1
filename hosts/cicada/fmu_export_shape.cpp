#include "fmu_export_shape.hpp"

#include <algorithm>

#include "cicada/runtime/diagnostics.hpp"

namespace cicada::host {

using runtime::ConfigError;
using runtime::Descriptor;
using runtime::ParamInfo;
using runtime::PlannedBlock;

namespace {

std::string Who(const PlannedBlock& b) { return "component '" + b.name + "' (" + b.descriptor->name + ")"; }

// What the FMU cannot carry, refused by name before anything is written (a file first: that is
// the reason that names a parameter, the most specific one).
void RefuseWhatCannotBeCarried(const PlannedBlock& b) {
  const Descriptor& d = *b.descriptor;
  if (d.shape_configured || !d.opens.empty())
    throw ConfigError(Who(b) + " is shaped by the file it opens; export-fmu exports components written for cicada");
  for (const ParamInfo& p : d.parameters) {
    if (p.type != "string" || !p.choices.empty()) continue;
    const auto v = b.params.find(p.name);
    if (v != b.params.end() && v->is_string() && !v->get<std::string>().empty())
      throw ConfigError(Who(b) + ": parameter '" + p.name + "' = \"" + v->get<std::string>() +
                        "\" is a file or free text; export-fmu cannot carry it into the FMU (only numeric "
                        "parameters and strings chosen from a list)");
  }
  if (b.continuous || b.nx > 0)
    throw ConfigError(Who(b) + " is continuous (it has no sample time); export-fmu exports discrete components, "
                      "whose FMU steps by their sample time");
  if (!b.models.empty())
    throw ConfigError(Who(b) + " takes the model '" + b.models.front().slot + "'; export-fmu cannot carry model slots");
  if (b.factory->library.empty() || b.factory->library[0] == '<')
    throw ConfigError(Who(b) + " is built into the host, not a plugin library an FMU could carry");
}

// One port of size n is n scalar variables.
void AddPorts(const std::vector<runtime::PortInfo>& ports, const std::vector<int>& sizes, std::vector<ExportedPort>& out,
              std::vector<int>* first_of = nullptr) {
  for (size_t i = 0; i < ports.size(); ++i) {
    const int n = i < sizes.size() ? sizes[i] : ports[i].size;
    if (first_of) first_of->push_back(static_cast<int>(out.size()));
    for (int e = 0; e < n; ++e)
      out.push_back({n == 1 ? ports[i].name : ports[i].name + "[" + std::to_string(e + 1) + "]", ports[i].unit, {}});
  }
}

// Outputs read the inputs their port's depends_on names; without one, the kind's default
// (graph_builder: every input, except for plants and trajectories).
void AddDependencies(const PlannedBlock& b, FmuExportShape& s, const std::vector<int>& input_first) {
  const Descriptor& d = *b.descriptor;
  size_t k = 0;
  for (size_t i = 0; i < d.outputs.size(); ++i) {
    std::vector<int> deps;
    for (size_t j = 0; j < d.inputs.size(); ++j) {
      const auto& names = d.outputs[i].depends_on;
      const bool reads = names ? std::find(names->begin(), names->end(), d.inputs[j].name) != names->end()
                               : d.kind != "plant" && d.kind != "trajectory";
      const int n = j < b.input_sizes.size() ? b.input_sizes[j] : d.inputs[j].size;
      if (reads)
        for (int e = 0; e < n; ++e) deps.push_back(input_first[j] + e);
    }
    const int n = i < b.output_sizes.size() ? b.output_sizes[i] : d.outputs[i].size;
    for (int e = 0; e < n; ++e) s.outputs[k++].depends_on = deps;
  }
}

void AddParameter(const ParamInfo& p, const runtime::Json& value, int element, FmuExportShape& s) {
  const double v = value.is_boolean() ? (value.get<bool>() ? 1.0 : 0.0) : value.get<double>();
  s.manifest.parameters.push_back({p.name, p.type, element, v, p.type == "boolean" ? 0.0 : p.lo, p.type == "boolean" ? 1.0 : p.hi});
  s.parameter_units.push_back(p.unit);
  s.parameter_docs.push_back(p.doc);
}

// Numeric fixed and tunable parameters, but not the one that sets the sample time: the FMU's
// step is fixed when it is written.
void AddParameters(const PlannedBlock& b, FmuExportShape& s) {
  for (const ParamInfo& p : b.descriptor->parameters) {
    if (!p.numeric() || (p.mutability != "fixed" && p.mutability != "tunable")) continue;
    if (p.name == b.descriptor->sample_time_param) continue;
    const runtime::Json& value = b.params.at(p.name);
    if (value.is_array()) {
      for (size_t e = 0; e < value.size(); ++e) AddParameter(p, value[e], static_cast<int>(e), s);
    } else if (value.is_number() || value.is_boolean()) {
      AddParameter(p, value, -1, s);
    }
  }
}

}  // namespace

FmuExportShape ExportShape(const runtime::Plan& plan, const PlannedBlock& b) {
  RefuseWhatCannotBeCarried(b);
  FmuExportShape s;
  s.component = b.name;
  s.type = b.descriptor->name;
  s.library = b.factory->library;
  s.start_time = plan.t0;
  s.stop_time = plan.t_end;
  std::vector<int> input_first;
  AddPorts(b.descriptor->inputs, b.input_sizes, s.inputs, &input_first);
  AddPorts(b.descriptor->outputs, b.output_sizes, s.outputs);
  AddDependencies(b, s, input_first);
  AddParameters(b, s);
  s.manifest.component = b.descriptor->name;
  s.manifest.sample_time = b.sample_time;
  s.manifest.nu = b.nu;
  s.manifest.ny = b.ny;
  s.manifest.params = nlohmann::json::parse(b.params.dump());  // ordered_json to the manifest's json
  return s;
}

}  // namespace cicada::host
