// The fmu plugin's descriptors: the static one, and what configure makes of first_order and of the
// Reference FMUs (ports, units, depends_on, parameters with bounds, unavailable ports); refusals.
#include "fmu_plugin_fixtures.hpp"

using namespace fmu_plugin_test;

TEST_CASE("the static descriptor: a configured shape that opens .fmu files, four structural parameters") {
  const json d = json::parse(fmu_api()->describe());
  CHECK(d.at("shape") == "configured");
  CHECK(d.at("opens") == json::array({".fmu"}));
  CHECK(d.at("kind") == "plant");
  std::vector<std::string> names;
  for (const json& p : d.at("parameters")) {
    names.push_back(p.at("name"));
    CHECK(p.at("mutability") == "structural");
  }
  CHECK(names == std::vector<std::string>{"file", "interface", "step", "group"});
  CHECK(d.at("parameters")[1].at("choices") == json::array({"auto", "model_exchange", "co_simulation"}));
}

TEST_CASE("first_order in co-simulation: ports, depends_on, FMU parameters with bounds, step from DefaultExperiment") {
  Block b(fmu_api());
  b.configure_ok({{"file", test_fmu("first_order")}, {"interface", "co_simulation"}, {"group", "plant_fmu"}});
  const json d = b.descriptor();
  CHECK(d.at("states") == 0);
  CHECK(d.at("sample_time").get<double>() == 0.01);
  CHECK(d.at("inputs").size() == 1);
  CHECK(port(d, "inputs", "u").at("size") == 1);
  CHECK(port(d, "outputs", "y").at("depends_on") == json::array({"u"}));  // no dependencies attribute: every input
  CHECK(port(d, "outputs", "resets").at("depends_on") == json::array({"u"}));  // an Integer output: a real signal
  const json& k = d.at("parameters").at(static_cast<std::size_t>(slot_of(d, "k")));
  CHECK(slot_of(d, "k") == 4);  // after file, interface, step, group
  CHECK(k.at("type") == "real");
  CHECK(k.at("default").get<double>() == 1.0);
  CHECK(k.at("min").get<double>() == 0.0);    // from its declared type
  CHECK(k.at("max").get<double>() == 100.0);  // its own
  CHECK(k.at("unit") == "1/s");
  CHECK(k.at("mutability") == "tunable");
  CHECK(k.at("group") == "plant_fmu");
  CHECK(d.at("parameters").at(static_cast<std::size_t>(slot_of(d, "x0"))).at("max").is_null());
  CHECK(d.at("one_instance_per_process") == false);
  CHECK(d.at("fmu").at("interface") == "co_simulation");
  CHECK(d.at("unavailable_ports").empty());
}

TEST_CASE("the CSTR FMU in model exchange: two states, no feedthrough, units of its ports") {
  Block b(fmu_api());
  b.configure_ok({{"file", test_fmu("cstr")}});
  const json d = b.descriptor();
  CHECK(d.at("fmu").at("interface") == "model_exchange");  // auto: model exchange when the FMU has it
  CHECK(d.at("states") == 2);
  CHECK(d.at("sample_time").get<double>() == 0.0);
  CHECK(port(d, "inputs", "Tj").at("unit") == "K");
  CHECK(port(d, "outputs", "cA").at("unit") == "mol/l");
  CHECK(port(d, "outputs", "T").at("depends_on") == json::array());  // dependencies="": reads no input directly
  const json& steady = d.at("parameters").at(static_cast<std::size_t>(slot_of(d, "steady_start")));
  CHECK(steady.at("type") == "boolean");
  CHECK(steady.at("default") == true);
  CHECK(steady.at("mutability") == "fixed");  // a switch: configure's, not the optimizer's
  CHECK_FALSE(steady.contains("group"));  // "": the host's default group
}

TEST_CASE("Feedthrough (FMI 2 and 3): every numeric type is a port, String and Binary ones are unavailable") {
  for (int version : {2, 3}) {
    CAPTURE(version);
    const std::string file = reference(version, "Feedthrough");
    if (file.empty()) { MESSAGE("skipped: ../shared/fmus is absent"); return; }
    Block b(fmu_api());
    b.configure_ok({{"file", file}, {"interface", "co_simulation"}, {"step", 0.1}});
    const json d = b.descriptor();
    CHECK(port(d, "outputs", "Float64_continuous_output").at("depends_on") == json::array({"Float64_continuous_input"}));
    CHECK(port(d, "outputs", "Int32_output").at("depends_on") == json::array({"Int32_input"}));
    CHECK(port(d, "inputs", "Boolean_input").at("size") == 1);
    CHECK(port(d, "inputs", "Enumeration_input").at("size") == 1);
    const json& gone = d.at("unavailable_ports");
    CHECK(gone.at("String_input") == "a String variable of Feedthrough.fmu (cicada signals are real)");
    CHECK(gone.contains("String_output"));
    if (version == 3) {
      CHECK(port(d, "inputs", "UInt64_input").at("size") == 1);
      CHECK(gone.at("Binary_input") == "a Binary variable of Feedthrough.fmu (cicada signals are real)");
      CHECK_THROWS(port(d, "inputs", "Binary_input"));
    }
    CHECK_NOTHROW(slot_of(d, "Float64_fixed_parameter"));
    CHECK_NOTHROW(slot_of(d, "Float64_tunable_parameter"));
    CHECK(d.at("sample_time").get<double>() == 0.1);
  }
}

TEST_CASE("refused at configure, by name: a bad interface, no step, unknown parameters, and the events reported") {
  Block b(fmu_api());
  CHECK(b.configure({{"file", test_fmu("cstr")}, {"interface", "sideways"}}) == CICADA_ERROR);
  CHECK(b.error() == "parameter 'interface' = \"sideways\" is not one of auto, model_exchange, co_simulation");
  CHECK(b.configure({{"interface", "auto"}}) == CICADA_ERROR);
  CHECK(contains(b.error(), "parameter 'file' is required"));
  {  // auto picks model exchange for an FMU with events (ABI 1.6), which reports them per instance
    Block a(fmu_api());
    REQUIRE(a.configure({{"file", test_fmu("first_order")}}) == CICADA_OK);
    CHECK(a.descriptor()["fmu"]["interface"] == "model_exchange");
    int32_t nz = -1, uses = -1;
    REQUIRE(a.api->event_sizes(a.b, &nz, &uses) == CICADA_OK);
    CHECK(nz == 1);
    CHECK(uses == (CICADA_EVENT_TIME | CICADA_EVENT_STEP));  // FMI 2 without completedIntegratorStepNotNeeded
    Block c(fmu_api());
    REQUIRE(c.configure({{"file", test_fmu("cstr")}}) == CICADA_OK);
    REQUIRE(c.api->event_sizes(c.b, &nz, &uses) == CICADA_OK);
    CHECK(nz == 0);
    CHECK(uses == CICADA_EVENT_TIME);  // it says completedIntegratorStepNotNeeded
    REQUIRE(c.configure({{"file", test_fmu("cstr")}, {"interface", "co_simulation"}}) == CICADA_ERROR);  // call order
    Block cs(fmu_api());
    REQUIRE(cs.configure({{"file", test_fmu("first_order")}, {"interface", "co_simulation"}}) == CICADA_OK);
    REQUIRE(cs.api->event_sizes(cs.b, &nz, &uses) == CICADA_OK);
    CHECK((nz == 0 && uses == 0));  // co-simulation handles its events itself
  }
  CHECK(b.configure({{"file", test_fmu("cstr")}, {"Fj", 2.0}}) == CICADA_ERROR);
  CHECK(b.error() == "unknown parameter 'Fj': cstr.fmu has no numeric fixed or tunable parameter of that name");
  CHECK(b.configure({{"file", test_fmu("cstr")}, {"F", "fast"}}) == CICADA_ERROR);
  CHECK(b.error() == "parameter 'F' must be a number");
  const std::string ft = reference(3, "Feedthrough");
  if (!ft.empty()) {
    CHECK(b.configure({{"file", ft}, {"interface", "co_simulation"}}) == CICADA_ERROR);
    CHECK(b.error() == "parameter 'step' is 0 and Feedthrough.fmu gives no DefaultExperiment stepSize: "
                       "co-simulation needs \"step\" > 0");
  }
  CHECK(b.configure({{"file", "/nonexistent/tank.fmu"}}) == CICADA_ERROR);
  CHECK(contains(b.error(), "tank.fmu"));
  CHECK(b.descriptor().is_null());  // still CREATED: no configured descriptor
  b.configure_ok({{"file", test_fmu("cstr")}});  // and configurable again
}

TEST_CASE("FMU names with dots, brackets and parentheses are kept as port names") {
  const path src = fmi_test::test_fmu("first_order");
  std::string xml;
  for (const auto& e : fmi_test::entries_of(src))
    if (e.name == "modelDescription.xml") xml = e.content;
  const auto rename = [&](const std::string& from, const std::string& to) {
    xml.replace(xml.find("name=\"" + from + "\""), from.size() + 7, "name=\"" + to + "\"");
  };
  rename("u", "inlet.u[1]");
  rename("y", "tank.der(h)");
  const path renamed = fmi_test::make_zip("renamed.fmu", fmi_test::entries_of(src, {{"modelDescription.xml", xml}}));
  Block b(fmu_api());
  b.configure_ok({{"file", renamed.string()}, {"interface", "co_simulation"}});
  const json d = b.descriptor();
  CHECK(port(d, "inputs", "inlet.u[1]").at("size") == 1);
  CHECK(port(d, "outputs", "tank.der(h)").at("depends_on") == json::array({"inlet.u[1]"}));
  std::vector<double> x, y;
  REQUIRE(b.init(0.0, x) == CICADA_OK);
  REQUIRE(b.update(0.0, {2.0}) == CICADA_OK);
  REQUIRE(b.output(0.01, x, {2.0}, y) == CICADA_OK);
  CHECK(y[0] == doctest::Approx(2.0 + (1.0 - 2.0) * std::exp(-0.01)).epsilon(1e-12));
}

namespace {
// An archive like `src` whose modelDescription.xml has `from` replaced by `to` (once).
path edited_fmu(const path& src, const std::string& name, const std::string& from, const std::string& to) {
  std::string xml;
  for (const auto& e : fmi_test::entries_of(src))
    if (e.name == "modelDescription.xml") xml = e.content;
  REQUIRE(xml.find(from) != std::string::npos);
  xml.replace(xml.find(from), from.size(), to);
  return fmi_test::make_zip(name, fmi_test::entries_of(src, {{"modelDescription.xml", xml}}));
}
}  // namespace

TEST_CASE("canBeInstantiatedOnlyOncePerProcess of the chosen interface is one_instance_per_process") {
  const path once = edited_fmu(fmi_test::test_fmu("first_order"), "once.fmu", "<CoSimulation modelIdentifier=\"first_order\"",
                               "<CoSimulation modelIdentifier=\"first_order\" canBeInstantiatedOnlyOncePerProcess=\"true\"");
  Block cs(fmu_api());
  cs.configure_ok({{"file", once.string()}, {"interface", "co_simulation"}});
  CHECK(cs.descriptor().at("one_instance_per_process") == true);
  Block b(fmu_api());
  b.configure_ok({{"file", test_fmu("first_order")}, {"interface", "co_simulation"}});
  CHECK(b.descriptor().at("one_instance_per_process") == false);
}

TEST_CASE("an FMI 3 clock is refused by name") {
  const std::string ft = reference(3, "Feedthrough");
  if (ft.empty()) { MESSAGE("skipped: ../shared/fmus is absent"); return; }
  const path clocked = edited_fmu(ft, "clocked.fmu", "<ModelVariables>",
                                  "<ModelVariables><Clock name=\"tick\" valueReference=\"900\" causality=\"input\"/>");
  Block b(fmu_api());
  CHECK(b.configure({{"file", clocked.string()}, {"interface", "co_simulation"}, {"step", 0.1}}) == CICADA_ERROR);
  CHECK(b.error() == "clocked.fmu declares the clock 'tick'; FMI 3 clocks and scheduled execution are not supported");
}
