#include "fmu_model_description.hpp"

#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

namespace cicada::host {

namespace {

std::string Xml(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\n': out += "&#10;"; break;
      default: out += c;
    }
  }
  return out;
}

// Every double as it round-trips (17 significant digits).
std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string Attribute(const char* name, const std::string& value) {
  return value.empty() ? "" : std::string(" ") + name + "=\"" + Xml(value) + "\"";
}

void Units(std::ostringstream& x, const FmuExportShape& s) {
  std::set<std::string> units;
  for (const auto& p : s.inputs) units.insert(p.unit);
  for (const auto& p : s.outputs) units.insert(p.unit);
  for (const auto& u : s.parameter_units) units.insert(u);
  units.erase("");
  if (units.empty()) return;
  x << "  <UnitDefinitions>\n";
  for (const auto& u : units) x << "    <Unit name=\"" << Xml(u) << "\"/>\n";
  x << "  </UnitDefinitions>\n";
}

void Ports(std::ostringstream& x, const FmuExportShape& s) {
  unsigned vr = 0;
  for (const auto& p : s.inputs)
    x << "    <ScalarVariable name=\"" << Xml(p.name) << "\" valueReference=\"" << vr++
      << "\" causality=\"input\" variability=\"continuous\">\n      <Real start=\"0\"" << Attribute("unit", p.unit)
      << "/>\n    </ScalarVariable>\n";
  for (const auto& p : s.outputs)
    x << "    <ScalarVariable name=\"" << Xml(p.name) << "\" valueReference=\"" << vr++
      << "\" causality=\"output\" variability=\"discrete\" initial=\"calculated\">\n      <Real"
      << Attribute("unit", p.unit) << "/>\n    </ScalarVariable>\n";
}

void Parameters(std::ostringstream& x, const FmuExportShape& s) {
  const auto& ps = s.manifest.parameters;
  for (size_t i = 0; i < ps.size(); ++i) {
    const auto& p = ps[i];
    const std::string name = p.element < 0 ? p.name : p.name + "[" + std::to_string(p.element + 1) + "]";
    x << "    <ScalarVariable name=\"" << Xml(name) << "\" valueReference=\"" << s.manifest.ParameterVr(i)
      << "\" causality=\"parameter\" variability=\"fixed\" initial=\"exact\"" << Attribute("description", s.parameter_docs[i])
      << ">\n      ";
    if (p.type == "boolean") {
      x << "<Boolean start=\"" << (p.start != 0.0 ? "true" : "false") << "\"/>";
    } else {
      const bool integer = p.type == "integer";
      x << (integer ? "<Integer" : "<Real") << " start=\""
        << (integer ? std::to_string(std::llround(p.start)) : Number(p.start)) << "\"";
      if (std::isfinite(p.lo)) x << " min=\"" << (integer ? std::to_string(std::llround(std::ceil(p.lo))) : Number(p.lo)) << "\"";
      if (std::isfinite(p.hi)) x << " max=\"" << (integer ? std::to_string(std::llround(std::floor(p.hi))) : Number(p.hi)) << "\"";
      if (!integer) x << Attribute("unit", s.parameter_units[i]);
      x << "/>";
    }
    x << "\n    </ScalarVariable>\n";
  }
}

// Outputs and their direct dependencies (1-based indices into ModelVariables; inputs come first).
void Structure(std::ostringstream& x, const FmuExportShape& s) {
  x << "  <ModelStructure>\n    <Outputs>\n";
  for (size_t k = 0; k < s.outputs.size(); ++k) {
    std::string deps, kinds;
    for (int d : s.outputs[k].depends_on) {
      deps += (deps.empty() ? "" : " ") + std::to_string(d + 1);
      kinds += (kinds.empty() ? "" : " ") + std::string("dependent");
    }
    x << "      <Unknown index=\"" << s.inputs.size() + k + 1 << "\" dependencies=\"" << deps
      << "\" dependenciesKind=\"" << kinds << "\"/>\n";
  }
  x << "    </Outputs>\n    <InitialUnknowns>\n";
  for (size_t k = 0; k < s.outputs.size(); ++k) x << "      <Unknown index=\"" << s.inputs.size() + k + 1 << "\"/>\n";
  x << "    </InitialUnknowns>\n  </ModelStructure>\n";
}

}  // namespace

std::string ModelDescriptionXml(const FmuExportShape& s, const std::string& model_identifier,
                                const std::string& generation_tool) {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"" << Xml(s.component) << "\" guid=\"" << Xml(s.manifest.guid)
    << "\" description=\"" << Xml("the cicada component " + s.component + " (" + s.type + ")")
    << "\" generationTool=\"" << Xml(generation_tool) << "\" variableNamingConvention=\"flat\""
    << " numberOfEventIndicators=\"0\">\n"
    << "  <CoSimulation modelIdentifier=\"" << Xml(model_identifier)
    << "\" canHandleVariableCommunicationStepSize=\"false\" canInterpolateInputs=\"false\""
    << " canBeInstantiatedOnlyOncePerProcess=\"false\" canNotUseMemoryManagementFunctions=\"true\""
    << " canGetAndSetFMUstate=\"false\" canSerializeFMUstate=\"false\" providesDirectionalDerivative=\"false\"/>\n";
  Units(x, s);
  x << "  <LogCategories>\n    <Category name=\"logStatusWarning\"/>\n    <Category name=\"logStatusDiscard\"/>\n"
    << "    <Category name=\"logStatusError\"/>\n    <Category name=\"logCicada\"/>\n  </LogCategories>\n"
    << "  <DefaultExperiment startTime=\"" << Number(s.start_time) << "\" stopTime=\"" << Number(s.stop_time)
    << "\" stepSize=\"" << Number(s.manifest.sample_time) << "\"/>\n  <ModelVariables>\n";
  Ports(x, s);
  Parameters(x, s);
  x << "  </ModelVariables>\n";
  Structure(x, s);
  x << "</fmiModelDescription>\n";
  return x.str();
}

}  // namespace cicada::host
