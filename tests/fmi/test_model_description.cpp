// modelDescription.xml: what is read from the Reference FMUs and the test FMU, and what is refused.
#include <doctest/doctest.h>

#include <algorithm>

#include "cicada/fmi/fmu_error.hpp"
#include "cicada/fmi/model_description.hpp"
#include "fmu_fixtures.hpp"

using namespace fmi_test;

namespace {

std::string refusal(const std::string& xml) {
  try {
    cf::ParseModelDescription(xml, "bad.fmu: modelDescription.xml");
  } catch (const cf::FmuError& e) {
    return e.what();
  }
  return "(accepted)";
}

}  // namespace

TEST_CASE("the test FMU's description: interfaces, sizes, variables, units through declaredType") {
  const cf::Fmu fmu = cf::Fmu::Open(test_fmu("first_order"), options());
  const cf::ModelDescription& md = fmu.description();
  CHECK(md.version == cf::FmiVersion::fmi2);
  CHECK(md.token == "{c1cada00-f1a5-4f0e-8d2b-000000000001}");
  REQUIRE(md.model_exchange);
  REQUIRE(md.co_simulation);
  CHECK(md.co_simulation->model_identifier == "first_order");
  CHECK(md.co_simulation->can_handle_variable_step_size);
  CHECK(md.number_of_continuous_states == 1);
  CHECK(md.number_of_event_indicators == 1);
  CHECK(md.default_experiment.step_size == doctest::Approx(0.01));
  CHECK(md.default_experiment.stop_time == doctest::Approx(5));
  const cf::Variable* k = md.Find("k");
  REQUIRE(k);
  CHECK(k->causality == cf::Causality::parameter);
  CHECK(k->variability == cf::Variability::fixed);
  CHECK(k->unit == "1/s");                  // from its declared type
  CHECK(k->min == doctest::Approx(0));      // likewise
  CHECK(k->max == doctest::Approx(100));    // its own
  CHECK(cf::NumericStart(*k) == doctest::Approx(1));
  CHECK(k->description == "rate");
  const cf::Variable* resets = md.Find("resets");
  REQUIRE(resets);
  CHECK(resets->type == cf::VariableType::int32);
  CHECK(resets->variability == cf::Variability::discrete);
  CHECK(md.Find("u")->causality == cf::Causality::input);
  CHECK(md.Find("nope") == nullptr);
  CHECK(md.unit_names == std::vector<std::string>{"1/s"});
}

TEST_CASE("FMI 3 descriptions: types by element, unit from the Float64Type, event indicators listed") {
  const fs::path bb = reference_fmu(3, "BouncingBall");
  if (bb.empty()) { MESSAGE("skipped: ../shared/fmus is absent"); return; }
  const cf::Fmu fmu = cf::Fmu::Open(bb, options());
  const cf::ModelDescription& md = fmu.description();
  CHECK(md.version == cf::FmiVersion::fmi3);
  CHECK(md.fmi_version == "3.0");
  CHECK(md.token == "{1AE5E10D-9521-4DE3-80B9-D0EAAA7D5AF1}");
  CHECK(md.number_of_continuous_states == 2);
  CHECK(md.number_of_event_indicators == 1);
  const cf::Variable* g = md.Find("g");
  REQUIRE(g);
  CHECK(g->unit == "m/s2");
  CHECK(cf::NumericStart(*g) == doctest::Approx(-9.81));
  const cf::Variable* e = md.Find("e");
  CHECK(e->variability == cf::Variability::tunable);
  CHECK(e->min == doctest::Approx(0.5));
  CHECK(e->max == doctest::Approx(1));

  const cf::Fmu feedthrough = cf::Fmu::Open(reference_fmu(3, "Feedthrough"), options());
  const cf::ModelDescription& ft = feedthrough.description();
  CHECK(ft.Find("Float32_continuous_input")->type == cf::VariableType::float32);
  CHECK(ft.Find("UInt16_output")->type == cf::VariableType::uint16);
  CHECK(ft.Find("Boolean_input")->type == cf::VariableType::boolean);
  CHECK(ft.Find("Enumeration_input")->type == cf::VariableType::enumeration);
  CHECK(ft.Find("Int8_input")->variability == cf::Variability::discrete);  // the default for non-floats
  const cf::Variable* s = ft.Find("String_input");
  CHECK(s->type == cf::VariableType::string);
  CHECK(s->start == std::optional<std::string>("Set me!"));  // FMI 3 <Start value=...>
  CHECK_FALSE(cf::NumericStart(*s));
}

TEST_CASE("FMI 2 Reference FMUs: units through SimpleType, the state count from <Derivatives>") {
  const fs::path bb = reference_fmu(2, "BouncingBall");
  if (bb.empty()) { MESSAGE("skipped: ../shared/fmus is absent"); return; }
  const cf::Fmu fmu = cf::Fmu::Open(bb, options());
  const cf::ModelDescription& md = fmu.description();
  CHECK(md.number_of_continuous_states == 2);
  CHECK(md.number_of_event_indicators == 1);
  CHECK(md.Find("h")->unit == "m");
  CHECK(md.Find("v")->unit == "m/s");
  CHECK(md.Find("e")->unit.empty());
}

TEST_CASE("malformed XML is refused with line:col") {
  const std::string xml =
      "<?xml version=\"1.0\"?>\n<fmiModelDescription fmiVersion=\"2.0\" guid=\"x\">\n"
      "  <CoSimulation modelIdentifier=\"m\">\n</fmiModelDescription>\n";
  const std::string e = refusal(xml);
  CHECK(e.find("bad.fmu: modelDescription.xml:4:3: malformed XML") != std::string::npos);
}

TEST_CASE("an fmiVersion other than 2.0 or 3.x is refused by name") {
  const std::string e = refusal("<fmiModelDescription fmiVersion=\"1.0\" guid=\"x\"><CoSimulation modelIdentifier=\"m\"/></fmiModelDescription>");
  CHECK(e.find("bad.fmu: modelDescription.xml: fmiVersion \"1.0\" is not supported") != std::string::npos);
  CHECK(refusal("<fmiModelDescription guid=\"x\"/>").find("fmiVersion \"\" is not supported") != std::string::npos);
}

TEST_CASE("descriptions without an interface, a token, or with a bad variable are refused by name") {
  CHECK(refusal("<fmiModelDescription fmiVersion=\"2.0\" guid=\"x\"/>").find("neither <ModelExchange> nor <CoSimulation>") != std::string::npos);
  CHECK(refusal("<fmiModelDescription fmiVersion=\"3.0\"><CoSimulation modelIdentifier=\"m\"/></fmiModelDescription>").find("no instantiationToken") != std::string::npos);
  const std::string head = "<fmiModelDescription fmiVersion=\"3.0\" instantiationToken=\"t\"><CoSimulation modelIdentifier=\"m\"/><ModelVariables>";
  CHECK(refusal(head + "<Float64 name=\"a\" valueReference=\"x1\"/></ModelVariables></fmiModelDescription>").find("variable 'a': valueReference \"x1\"") != std::string::npos);
  CHECK(refusal(head + "<Float64 name=\"a\" valueReference=\"1\" min=\"low\"/></ModelVariables></fmiModelDescription>").find("variable 'a': min \"low\" is not a number") != std::string::npos);
  CHECK(refusal(head + "<Float64 name=\"a\" valueReference=\"1\" causality=\"sideways\"/></ModelVariables></fmiModelDescription>").find("variable 'a': unknown causality \"sideways\"") != std::string::npos);
  CHECK(refusal(head + "<Quaternion name=\"q\" valueReference=\"1\"/></ModelVariables></fmiModelDescription>").find("variable 'q': unknown type <Quaternion>") != std::string::npos);
}

namespace {
// The names of an output's dependencies, "(all)" when the attribute is absent.
std::string dependency_names(const cf::ModelDescription& md, const cf::OutputStructure& o) {
  if (!o.dependencies) return "(all)";
  std::string s;
  for (std::size_t i : *o.dependencies) s += (s.empty() ? "" : " ") + md.variables[i].name;
  return s;
}
}  // namespace

TEST_CASE("<ModelStructure> outputs: FMI 2 by 1-based index, absent dependencies mean every input") {
  const cf::Fmu fmu = cf::Fmu::Open(test_fmu("first_order"), options());
  const cf::ModelDescription& md = fmu.description();
  REQUIRE(md.outputs.size() == 2);
  CHECK(md.variables[md.outputs[0].variable].name == "y");
  CHECK(md.variables[md.outputs[1].variable].name == "resets");
  CHECK(dependency_names(md, md.outputs[0]) == "(all)");

  const std::string head = "<fmiModelDescription fmiVersion=\"2.0\" guid=\"g\"><CoSimulation modelIdentifier=\"m\"/><ModelVariables>"
                           "<ScalarVariable name=\"u\" valueReference=\"0\" causality=\"input\"><Real start=\"0\"/></ScalarVariable>"
                           "<ScalarVariable name=\"y\" valueReference=\"1\" causality=\"output\"><Real/></ScalarVariable>"
                           "</ModelVariables><ModelStructure><Outputs>";
  const cf::ModelDescription none = cf::ParseModelDescription(
      head + "<Unknown index=\"2\" dependencies=\"\"/></Outputs></ModelStructure></fmiModelDescription>", "t");
  CHECK(dependency_names(none, none.outputs.at(0)) == "");  // present and empty: no direct feedthrough
  const cf::ModelDescription one = cf::ParseModelDescription(
      head + "<Unknown index=\"2\" dependencies=\"1\"/></Outputs></ModelStructure></fmiModelDescription>", "t");
  CHECK(dependency_names(one, one.outputs.at(0)) == "u");
  CHECK(refusal(head + "<Unknown index=\"3\"/></Outputs></ModelStructure></fmiModelDescription>")
            .find("bad.fmu: modelDescription.xml: <ModelStructure> output index \"3\" names no variable") != std::string::npos);
  CHECK(refusal(head + "<Unknown index=\"2\" dependencies=\"1 9\"/></Outputs></ModelStructure></fmiModelDescription>")
            .find("dependency of 'y' \"9\" names no variable") != std::string::npos);
}

TEST_CASE("<ModelStructure> outputs: FMI 3 by value reference (Feedthrough and BouncingBall)") {
  const fs::path ftp = reference_fmu(3, "Feedthrough");
  if (ftp.empty()) { MESSAGE("skipped: ../shared/fmus is absent"); return; }
  const cf::Fmu ft = cf::Fmu::Open(ftp, options());
  const cf::ModelDescription& md = ft.description();
  REQUIRE(md.outputs.size() == 16);
  CHECK(md.variables[md.outputs[2].variable].name == "Float64_continuous_output");
  CHECK(dependency_names(md, md.outputs[2]) == "Float64_continuous_input");
  const cf::Fmu bb = cf::Fmu::Open(reference_fmu(3, "BouncingBall"), options());
  const cf::ModelDescription& b = bb.description();
  REQUIRE(b.outputs.size() == 2);
  CHECK(b.variables[b.outputs[0].variable].name == "h");
  const fs::path ft2 = reference_fmu(2, "Feedthrough");
  const cf::Fmu f2 = cf::Fmu::Open(ft2, options());
  const cf::ModelDescription& m2 = f2.description();
  const auto real_out = std::find_if(m2.outputs.begin(), m2.outputs.end(), [&](const cf::OutputStructure& o) {
    return m2.variables[o.variable].name == "Float64_continuous_output";
  });
  REQUIRE(real_out != m2.outputs.end());
  CHECK(dependency_names(m2, *real_out) == "Float64_continuous_input");
}
