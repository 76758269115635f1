#include "cicada/runtime/descriptor.hpp"

#include <stdexcept>

namespace cicada::runtime {

namespace {

void ReadSize(const Json& j, int& value, std::string& param) {
  if (j.is_string()) param = j.get<std::string>();
  else if (j.is_number_integer()) value = j.get<int>();
  else throw std::runtime_error("a size must be an integer or a parameter name");
}

PortInfo ReadPort(const Json& j, bool output) {
  PortInfo p;
  p.name = j.at("name").get<std::string>();
  if (j.contains("size")) ReadSize(j.at("size"), p.size, p.size_param);
  p.unit = j.value("unit", "");
  p.elements = j.value("elements", std::vector<std::string>());
  p.element_units = j.value("element_units", std::vector<std::string>());
  if (output && j.contains("depends_on")) p.depends_on = j.at("depends_on").get<std::vector<std::string>>();
  if (output && j.contains("safe_range")) {
    p.has_safe_range = true;
    p.safe_lo = j.at("safe_range").at(0).get<double>();
    p.safe_hi = j.at("safe_range").at(1).get<double>();
  }
  return p;
}

// The ABI 1.5 keys: "shape", "opens", "unavailable_ports", "one_instance_per_process".
void ReadShapeKeys(const Json& j, Descriptor& d) {
  const std::string shape = j.value("shape", "static");
  if (shape != "static" && shape != "configured")
    throw std::runtime_error("\"shape\" must be \"static\" or \"configured\", got \"" + shape + "\"");
  d.shape_configured = shape == "configured";
  d.opens = j.value("opens", std::vector<std::string>());
  for (const std::string& e : d.opens)
    if (e.size() < 2 || e[0] != '.') throw std::runtime_error("\"opens\" lists file extensions such as \".fmu\", got \"" + e + "\"");
  d.unavailable_ports = j.value("unavailable_ports", std::map<std::string, std::string>());
  d.one_instance_per_process = j.value("one_instance_per_process", false);
}

// A parameter's "path" is "file" or "folder", on a string; the `file` of a component that "opens"
// files is a file whether or not its descriptor says so (the one rule for paths, file_parameter.hpp).
void ReadPathKinds(Descriptor& d) {
  for (ParamInfo& p : d.parameters) {
    if (!d.opens.empty() && p.name == "file" && p.path.empty()) p.path = "file";
    if (p.path.empty()) continue;
    if (p.path != "file" && p.path != "folder")
      throw std::runtime_error("parameter '" + p.name + "': \"path\" must be \"file\" or \"folder\", got \"" + p.path + "\"");
    if (p.type != "string") throw std::runtime_error("parameter '" + p.name + "': \"path\" is for string parameters");
  }
}

}  // namespace

Descriptor Descriptor::FromJson(const std::string& text) {
  Json j = Json::parse(text);
  Descriptor d;
  d.raw = j;
  d.kind = j.at("kind").get<std::string>();
  d.name = j.at("name").get<std::string>();
  d.version = j.value("version", "");
  d.summary = j.value("summary", "");
  d.integrator = j.value("integrator", "");
  d.time_unit = j.value("time_unit", "");
  for (auto& p : j.value("inputs", Json::array())) d.inputs.push_back(ReadPort(p, false));
  for (auto& p : j.value("outputs", Json::array())) d.outputs.push_back(ReadPort(p, true));
  for (auto& p : j.value("parameters", Json::array())) {
    ParamInfo q;
    q.name = p.at("name").get<std::string>();
    q.type = p.value("type", "real");
    q.mutability = p.value("mutability", "fixed");
    q.default_value = p.value("default", Json());
    if (p.contains("min") && p["min"].is_number()) q.lo = p["min"].get<double>();
    if (p.contains("max") && p["max"].is_number()) q.hi = p["max"].get<double>();
    q.unit = p.value("unit", "");
    q.group = p.value("group", "");
    q.doc = p.value("doc", "");
    q.opt_in = p.value("opt_in", false);
    if (p.contains("choices")) q.choices = p["choices"].get<std::vector<std::string>>();
    q.path = p.value("path", "");
    if (p.contains("path_words")) q.path_words = p["path_words"].get<std::vector<std::string>>();
    if (p.contains("size")) {
      q.is_vector = true;
      ReadSize(p["size"], q.size, q.size_param);
    }
    d.parameters.push_back(std::move(q));
  }
  for (auto& m : j.value("models", Json::array())) {
    ModelSlotInfo slot;
    slot.name = m.at("name").get<std::string>();
    slot.doc = m.value("doc", "");
    if (m.contains("inputs")) ReadSize(m.at("inputs"), slot.inputs, slot.inputs_param);
    if (m.contains("outputs")) ReadSize(m.at("outputs"), slot.outputs, slot.outputs_param);
    d.model_slots.push_back(std::move(slot));
  }
  if (j.contains("states")) ReadSize(j["states"], d.states, d.states_param);
  if (j.contains("sample_time")) {
    if (j["sample_time"].is_string()) d.sample_time_param = j["sample_time"].get<std::string>();
    else d.sample_time = j["sample_time"].get<double>();
  }
  d.sequential_only = j.value("sequential_only", false);
  d.max_batch = j.value("max_batch", 0);
  ReadShapeKeys(j, d);
  ReadPathKinds(d);
  return d;
}

int Descriptor::ParamIndex(const std::string& n) const {
  for (size_t i = 0; i < parameters.size(); ++i)
    if (parameters[i].name == n) return static_cast<int>(i);
  return -1;
}

std::vector<std::string> Descriptor::ParamNames() const {
  std::vector<std::string> v;
  for (auto& p : parameters) v.push_back(p.name);
  return v;
}

std::vector<std::string> Descriptor::ModelSlotNames() const {
  std::vector<std::string> v;
  for (auto& m : model_slots) v.push_back(m.name);
  return v;
}

}  // namespace cicada::runtime
