// modelDescription.xml with pugixml. FMI 2 and 3 say the same things in different shapes: 2 wraps
// each variable in <ScalarVariable> with a typed child, 3 names the element by its type; 2 counts
// event indicators in an attribute, 3 lists them in <ModelStructure>.
#include "cicada/fmi/model_description.hpp"

#include <pugixml.hpp>

#include <cerrno>
#include <cstdlib>
#include <map>
#include <sstream>

#include "cicada/fmi/fmu_error.hpp"

namespace cicada::fmi {
namespace {

struct TypeDefaults {
  std::string unit;
  std::optional<double> min, max;
};
using TypeTable = std::map<std::string, TypeDefaults>;

struct Context {
  const std::string& where;
  FmiVersion version;
};

std::string Position(std::string_view xml, std::ptrdiff_t offset) {
  std::size_t line = 1, col = 1;
  for (std::ptrdiff_t i = 0; i < offset && static_cast<std::size_t>(i) < xml.size(); ++i) {
    if (xml[static_cast<std::size_t>(i)] == '\n') { ++line; col = 1; } else { ++col; }
  }
  return std::to_string(line) + ":" + std::to_string(col);
}

std::optional<double> Number(const pugi::xml_node& n, const char* attr, const std::string& what,
                             const Context& c) {
  const pugi::xml_attribute a = n.attribute(attr);
  if (!a) return std::nullopt;
  const char* text = a.value();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || errno == ERANGE)
    throw FmuError(c.where + ": " + what + ": " + attr + " \"" + text + "\" is not a number");
  return v;
}

bool Flag(const pugi::xml_node& n, const char* attr) { return n.attribute(attr).as_bool(false); }

std::optional<InterfaceInfo> ReadInterface(const pugi::xml_node& root, const char* element,
                                            const Context& c) {
  const pugi::xml_node n = root.child(element);
  if (!n) return std::nullopt;
  InterfaceInfo info;
  info.model_identifier = n.attribute("modelIdentifier").value();
  if (info.model_identifier.empty())
    throw FmuError(c.where + ": <" + element + "> has no modelIdentifier");
  info.can_be_instantiated_only_once_per_process = Flag(n, "canBeInstantiatedOnlyOncePerProcess");
  info.can_handle_variable_step_size = Flag(n, "canHandleVariableCommunicationStepSize");
  info.needs_execution_tool = Flag(n, "needsExecutionTool");
  // FMI 2 says who does not need it (default: needed), FMI 3 who does (default: not needed).
  info.needs_completed_integrator_step = c.version == FmiVersion::fmi2
                                             ? !Flag(n, "completedIntegratorStepNotNeeded")
                                             : Flag(n, "needsCompletedIntegratorStep");
  return info;
}

DefaultExperiment ReadExperiment(const pugi::xml_node& root, const Context& c) {
  const pugi::xml_node n = root.child("DefaultExperiment");
  DefaultExperiment e;
  const std::string what = "<DefaultExperiment>";
  e.start_time = Number(n, "startTime", what, c);
  e.stop_time = Number(n, "stopTime", what, c);
  e.tolerance = Number(n, "tolerance", what, c);
  e.step_size = Number(n, "stepSize", what, c);
  return e;
}

// FMI 2: <SimpleType name><Real unit min max/></SimpleType>; FMI 3: <Float64Type name unit .../>.
TypeTable ReadTypes(const pugi::xml_node& root, const Context& c) {
  TypeTable table;
  for (const pugi::xml_node& t : root.child("TypeDefinitions").children()) {
    const pugi::xml_node attrs = c.version == FmiVersion::fmi2 ? t.first_child() : t;
    const std::string name = t.attribute("name").value();
    const std::string what = "type '" + name + "'";
    table[name] = TypeDefaults{attrs.attribute("unit").value(), Number(attrs, "min", what, c),
                               Number(attrs, "max", what, c)};
  }
  return table;
}

std::optional<VariableType> TypeOf(std::string_view element, FmiVersion version) {
  static const std::map<std::string_view, VariableType> fmi2 = {
      {"Real", VariableType::float64}, {"Integer", VariableType::int32},
      {"Boolean", VariableType::boolean}, {"String", VariableType::string},
      {"Enumeration", VariableType::enumeration}};
  static const std::map<std::string_view, VariableType> fmi3 = {
      {"Float64", VariableType::float64}, {"Float32", VariableType::float32},
      {"Int8", VariableType::int8},       {"UInt8", VariableType::uint8},
      {"Int16", VariableType::int16},     {"UInt16", VariableType::uint16},
      {"Int32", VariableType::int32},     {"UInt32", VariableType::uint32},
      {"Int64", VariableType::int64},     {"UInt64", VariableType::uint64},
      {"Boolean", VariableType::boolean}, {"String", VariableType::string},
      {"Binary", VariableType::binary},   {"Enumeration", VariableType::enumeration},
      {"Clock", VariableType::clock}};
  const auto& table = version == FmiVersion::fmi2 ? fmi2 : fmi3;
  const auto it = table.find(element);
  if (it == table.end()) return std::nullopt;
  return it->second;
}

Causality CausalityOf(const std::string& text, const std::string& what, const Context& c) {
  static const std::map<std::string, Causality> table = {
      {"parameter", Causality::parameter}, {"calculatedParameter", Causality::calculated_parameter},
      {"structuralParameter", Causality::structural_parameter}, {"input", Causality::input},
      {"output", Causality::output}, {"local", Causality::local},
      {"independent", Causality::independent}};
  if (text.empty()) return Causality::local;
  const auto it = table.find(text);
  if (it == table.end()) throw FmuError(c.where + ": " + what + ": unknown causality \"" + text + "\"");
  return it->second;
}

Variability VariabilityOf(const std::string& text, VariableType type, const std::string& what,
                           const Context& c) {
  static const std::map<std::string, Variability> table = {
      {"constant", Variability::constant}, {"fixed", Variability::fixed},
      {"tunable", Variability::tunable}, {"discrete", Variability::discrete},
      {"continuous", Variability::continuous}};
  if (text.empty())
    return type == VariableType::float64 || type == VariableType::float32 ? Variability::continuous
                                                                          : Variability::discrete;
  const auto it = table.find(text);
  if (it == table.end()) throw FmuError(c.where + ": " + what + ": unknown variability \"" + text + "\"");
  return it->second;
}

std::uint32_t value_reference(const pugi::xml_node& n, const std::string& what, const Context& c) {
  const char* text = n.attribute("valueReference").value();
  char* end = nullptr;
  errno = 0;
  const unsigned long v = std::strtoul(text, &end, 10);
  if (!*text || *end != '\0' || errno == ERANGE || v > 0xFFFFFFFFul)
    throw FmuError(c.where + ": " + what + ": valueReference \"" + text + "\" is not an unsigned integer");
  return static_cast<std::uint32_t>(v);
}

// `outer` holds name, causality, ...; `typed` holds start, min, max, unit (the same node in FMI 3).
Variable ReadVariable(const pugi::xml_node& outer, const pugi::xml_node& typed, VariableType type,
                       const TypeTable& types, const Context& c) {
  Variable v;
  v.name = outer.attribute("name").value();
  if (v.name.empty()) throw FmuError(c.where + ": a variable without a name");
  const std::string what = "variable '" + v.name + "'";
  v.value_reference = value_reference(outer, what, c);
  v.type = type;
  v.causality = CausalityOf(outer.attribute("causality").value(), what, c);
  v.variability = VariabilityOf(outer.attribute("variability").value(), type, what, c);
  v.description = outer.attribute("description").value();
  v.declared_type = typed.attribute("declaredType").value();
  if (const pugi::xml_attribute s = typed.attribute("start")) v.start = s.value();
  else if (const pugi::xml_node s3 = typed.child("Start")) v.start = s3.attribute("value").value();
  v.is_array = static_cast<bool>(typed.child("Dimension"));
  const auto declared = types.find(v.declared_type);
  if (declared != types.end()) {
    v.unit = declared->second.unit;
    v.min = declared->second.min;
    v.max = declared->second.max;
  }
  if (const char* u = typed.attribute("unit").value(); *u) v.unit = u;
  if (auto m = Number(typed, "min", what, c)) v.min = m;
  if (auto m = Number(typed, "max", what, c)) v.max = m;
  return v;
}

std::vector<Variable> ReadVariables(const pugi::xml_node& root, const TypeTable& types,
                                     const Context& c) {
  std::vector<Variable> out;
  for (const pugi::xml_node& n : root.child("ModelVariables").children()) {
    if (n.type() != pugi::node_element) continue;
    const pugi::xml_node typed = c.version == FmiVersion::fmi2 ? n.first_child() : n;
    const auto type = TypeOf(typed.name(), c.version);
    if (!type)
      throw FmuError(c.where + ": variable '" + n.attribute("name").value() + "': unknown type <" +
                     typed.name() + ">");
    out.push_back(ReadVariable(n, typed, *type, types, c));
  }
  return out;
}

std::size_t CountChildren(const pugi::xml_node& n, const char* name) {
  std::size_t k = 0;
  for (const pugi::xml_node& x : n.children(name)) { (void)x; ++k; }
  return k;
}

// FMI 2 names variables by their 1-based position in <ModelVariables>, FMI 3 by value reference.
std::size_t VariableAt(const std::string& text, const std::vector<Variable>& vars, const std::string& what,
                        const Context& c) {
  char* end = nullptr;
  errno = 0;
  const unsigned long long n = std::strtoull(text.c_str(), &end, 10);
  const bool number = !text.empty() && *end == '\0' && errno != ERANGE;
  if (number && c.version == FmiVersion::fmi2 && n >= 1 && n <= vars.size()) return static_cast<std::size_t>(n - 1);
  if (number && c.version == FmiVersion::fmi3)
    for (std::size_t i = 0; i < vars.size(); ++i)
      if (vars[i].value_reference == n) return i;
  throw FmuError(c.where + ": <ModelStructure> " + what + " \"" + text + "\" names no variable" +
                 (c.version == FmiVersion::fmi2 ? " (FMI 2: a 1-based index into <ModelVariables>)"
                                                : " (FMI 3: a value reference)"));
}

std::vector<OutputStructure> ReadOutputs(const pugi::xml_node& structure, const std::vector<Variable>& vars,
                                          const Context& c) {
  const bool v2 = c.version == FmiVersion::fmi2;
  const pugi::xml_node list = v2 ? structure.child("Outputs") : structure;
  const char* element = v2 ? "Unknown" : "Output";
  const char* key = v2 ? "index" : "valueReference";
  std::vector<OutputStructure> out;
  for (const pugi::xml_node& n : list.children(element)) {
    OutputStructure o;
    o.variable = VariableAt(n.attribute(key).value(), vars, std::string("output ") + key, c);
    if (const pugi::xml_attribute d = n.attribute("dependencies")) {
      o.dependencies.emplace();
      std::istringstream words(d.value());
      for (std::string w; words >> w;)
        o.dependencies->push_back(VariableAt(w, vars, "dependency of '" + vars[o.variable].name + "'", c));
    }
    out.push_back(std::move(o));
  }
  return out;
}

FmiVersion VersionOf(const std::string& text, const std::string& where) {
  if (text == "2.0") return FmiVersion::fmi2;
  if (text.size() >= 2 && text.compare(0, 2, "3.") == 0) return FmiVersion::fmi3;
  throw FmuError(where + ": fmiVersion \"" + text + "\" is not supported (cicada imports FMI 2.0 and 3.x)");
}

}  // namespace

ModelDescription ParseModelDescription(std::string_view xml, const std::string& where) {
  pugi::xml_document doc;
  const pugi::xml_parse_result r = doc.load_buffer(xml.data(), xml.size());
  if (!r) throw FmuError(where + ":" + Position(xml, r.offset) + ": malformed XML (" + r.description() + ")");
  const pugi::xml_node root = doc.child("fmiModelDescription");
  if (!root) throw FmuError(where + ": no <fmiModelDescription> element");
  ModelDescription md;
  md.fmi_version = root.attribute("fmiVersion").value();
  md.version = VersionOf(md.fmi_version, where);
  const Context c{where, md.version};
  md.model_name = root.attribute("modelName").value();
  md.token = root.attribute(md.version == FmiVersion::fmi2 ? "guid" : "instantiationToken").value();
  if (md.token.empty())
    throw FmuError(where + ": no " + (md.version == FmiVersion::fmi2 ? "guid" : "instantiationToken"));
  md.description = root.attribute("description").value();
  md.generation_tool = root.attribute("generationTool").value();
  md.model_exchange = ReadInterface(root, "ModelExchange", c);
  md.co_simulation = ReadInterface(root, "CoSimulation", c);
  if (!md.model_exchange && !md.co_simulation)
    throw FmuError(where + ": declares neither <ModelExchange> nor <CoSimulation> (the interfaces cicada imports)");
  md.default_experiment = ReadExperiment(root, c);
  md.variables = ReadVariables(root, ReadTypes(root, c), c);
  for (const pugi::xml_node& u : root.child("UnitDefinitions").children("Unit"))
    md.unit_names.emplace_back(u.attribute("name").value());
  const pugi::xml_node structure = root.child("ModelStructure");
  if (md.version == FmiVersion::fmi2) {
    md.number_of_continuous_states = CountChildren(structure.child("Derivatives"), "Unknown");
    md.number_of_event_indicators = root.attribute("numberOfEventIndicators").as_ullong(0);
  } else {
    md.number_of_continuous_states = CountChildren(structure, "ContinuousStateDerivative");
    md.number_of_event_indicators = CountChildren(structure, "EventIndicator");
  }
  md.outputs = ReadOutputs(structure, md.variables, c);
  return md;
}

const Variable* ModelDescription::Find(std::string_view name) const {
  for (const Variable& v : variables)
    if (v.name == name) return &v;
  return nullptr;
}

std::optional<double> NumericStart(const Variable& v) {
  if (!v.start || v.type == VariableType::string || v.type == VariableType::binary) return std::nullopt;
  if (*v.start == "true") return 1.0;
  if (*v.start == "false") return 0.0;
  char* end = nullptr;
  const double x = std::strtod(v.start->c_str(), &end);
  if (end == v.start->c_str() || *end != '\0') return std::nullopt;
  return x;
}

const char* TypeName(VariableType t) {
  static const char* names[] = {"Float64", "Float32", "Int8",   "UInt8",   "Int16",
                                "UInt16",  "Int32",   "UInt32", "Int64",   "UInt64",
                                "Boolean", "String",  "Enumeration", "Binary", "Clock"};
  return names[static_cast<int>(t)];
}

const char* CausalityName(Causality c) {
  static const char* names[] = {"parameter", "calculatedParameter", "structuralParameter",
                                "input", "output", "local", "independent"};
  return names[static_cast<int>(c)];
}

}  // namespace cicada::fmi
