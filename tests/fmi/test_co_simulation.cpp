// Co-simulation: the Reference FMUs reproduce their own results, the test FMU its analytic
// solution; failures name the FMU, the function, the time and the FMU's message.
#include <doctest/doctest.h>

#include <cmath>

#include "cicada/fmi/instance.hpp"
#include "fmu_fixtures.hpp"

using namespace fmi_test;

namespace {

bool close(double a, double b) { return std::fabs(a - b) <= 1e-9 * std::max(1.0, std::fabs(b)); }

// Steps the FMU at the reference's own step and compares every numeric column (String and
// Binary columns are not compared: cicada's signals are numbers). Returns the rows compared.
std::size_t reproduce_reference(int version, const std::string& model) {
  const fs::path path = reference_fmu(version, model);
  if (path.empty()) { MESSAGE("skipped: ../shared/fmus is absent"); return 0; }
  const cf::Fmu fmu = cf::Fmu::Open(path, options());
  const Table ref = read_csv(read_text(fmu.folder() / "extra/org.fmi-standard.fmi-ls-ref" / (model + "_out.csv")));
  const std::vector<double>& time = ref.column("time");
  const cf::DefaultExperiment& de = fmu.description().default_experiment;
  const double h = de.step_size.value_or(time.at(1) - time.at(0));
  cf::CoSimulation cs(fmu, model);
  REQUIRE(cs.EnterInitializationMode({de.start_time.value_or(0.0), de.stop_time, std::nullopt}) == CICADA_OK);
  REQUIRE(cs.ExitInitializationMode() == CICADA_OK);
  std::vector<const cf::Variable*> vars;
  for (const std::string& name : ref.names) {
    const cf::Variable* v = fmu.description().Find(name);
    if (v && v->type != cf::VariableType::string && v->type != cf::VariableType::binary) vars.push_back(v);
  }
  REQUIRE(!vars.empty());
  for (std::size_t row = 0; row < time.size(); ++row) {
    if (row > 0) REQUIRE_MESSAGE(cs.DoStep(h) == CICADA_OK, cs.last_error());
    REQUIRE(close(cs.time(), time[row]));
    for (const cf::Variable* v : vars) {
      double x = 0;
      REQUIRE(cs.GetValue(*v, x) == CICADA_OK);
      const double expected = ref.column(v->name)[row];
      if (!close(x, expected)) FAIL_CHECK(model << " FMI " << version << ": " << v->name << " at t = " << time[row] << ": " << x << " vs " << expected);
    }
  }
  CHECK(cs.Terminate() == CICADA_OK);
  return time.size();
}

}  // namespace

TEST_CASE("co-simulation of each Reference FMU reproduces its reference result to 1e-9") {
  for (int version : {2, 3}) {
    for (const char* model : {"Dahlquist", "VanDerPol", "BouncingBall", "Feedthrough"}) {
      CAPTURE(version);
      CAPTURE(model);
      const std::size_t rows = reproduce_reference(version, model);
      if (rows) CHECK(rows > 10);
    }
  }
}

TEST_CASE("the test FMU in co-simulation follows x' = -k x + u exactly, and resets to the same run") {
  const cf::Fmu fmu = cf::Fmu::Open(test_fmu("first_order"), options());
  const cf::ModelDescription& md = fmu.description();
  cf::CoSimulation cs(fmu, "first_order");
  std::vector<double> first;
  for (int run = 0; run < 2; ++run) {
    if (run == 1) REQUIRE(cs.Reset() == CICADA_OK);
    REQUIRE(cs.SetValue(*md.Find("k"), 2.0) == CICADA_OK);
    REQUIRE(cs.SetValue(*md.Find("x0"), 3.0) == CICADA_OK);
    REQUIRE(cs.EnterInitializationMode({}) == CICADA_OK);
    REQUIRE(cs.ExitInitializationMode() == CICADA_OK);
    REQUIRE(cs.SetFloat64({md.Find("u")->value_reference}, std::vector<double>{0.5}.data()) == CICADA_OK);
    for (int i = 1; i <= 50; ++i) {
      REQUIRE(cs.DoStep(0.02) == CICADA_OK);
      double y = 0;
      REQUIRE(cs.GetValue(*md.Find("y"), y) == CICADA_OK);
      const double t = 0.02 * i;
      CHECK(y == doctest::Approx(0.25 + (3.0 - 0.25) * std::exp(-2.0 * t)).epsilon(1e-12));
      if (run == 0) first.push_back(y);
      else CHECK(y == first[static_cast<std::size_t>(i - 1)]);
    }
  }
}

TEST_CASE("a step the FMU fails returns ERROR naming the FMU, the function, the time and its message") {
  const cf::Fmu fmu = cf::Fmu::Open(test_fmu("first_order"), options());
  cf::CoSimulation cs(fmu, "failing");
  REQUIRE(cs.SetValue(*fmu.description().Find("fail_at"), 0.3) == CICADA_OK);
  REQUIRE(cs.EnterInitializationMode({}) == CICADA_OK);
  REQUIRE(cs.ExitInitializationMode() == CICADA_OK);
  REQUIRE(cs.DoStep(0.1) == CICADA_OK);
  REQUIRE(cs.DoStep(0.1) == CICADA_OK);
  CHECK(cs.last_error().empty());
  CHECK(cs.DoStep(0.1) == CICADA_ERROR);
  CHECK(cs.time() == doctest::Approx(0.2));  // not advanced by the failed step
  const std::string& e = cs.last_error();
  CHECK(e.find("first_order.fmu: fmi2DoStep at t = 0.2 returned Error: Error [logStatusError]: the test asked me to fail here") != std::string::npos);
  CHECK(cs.log().messages().size() == 1);
}

TEST_CASE("values convert to and from the FMU's numeric types (FMI 3 Feedthrough)") {
  const fs::path path = reference_fmu(3, "Feedthrough");
  if (path.empty()) { MESSAGE("skipped: ../shared/fmus is absent"); return; }
  const cf::Fmu fmu = cf::Fmu::Open(path, options());
  const cf::ModelDescription& md = fmu.description();
  cf::CoSimulation cs(fmu, "feedthrough");
  REQUIRE(cs.EnterInitializationMode({}) == CICADA_OK);
  REQUIRE(cs.ExitInitializationMode() == CICADA_OK);
  const std::vector<std::pair<std::string, double>> in = {
      {"Float64_continuous_input", 1.25}, {"Float32_continuous_input", 0.5}, {"Int8_input", -7.4},
      {"UInt8_input", 300.0}, {"Int32_input", 123456.6}, {"Boolean_input", 1.0}, {"Enumeration_input", 2.0}};
  const std::vector<double> expected = {1.25, 0.5, -7.0, 255.0, 123457.0, 1.0, 2.0};  // rounded, saturated
  for (const auto& [name, value] : in) REQUIRE(cs.SetValue(*md.Find(name), value) == CICADA_OK);
  REQUIRE(cs.SetString(*md.Find("String_input"), "hello") == CICADA_OK);
  REQUIRE(cs.DoStep(0.1) == CICADA_OK);
  for (std::size_t i = 0; i < in.size(); ++i) {
    std::string out_name = in[i].first;
    out_name.replace(out_name.find("input"), 5, "output");
    double x = -1;
    REQUIRE(cs.GetValue(*md.Find(out_name), x) == CICADA_OK);
    CHECK_MESSAGE(x == expected[i], out_name);
  }
  std::string s;
  REQUIRE(cs.GetString(*md.Find("String_output"), s) == CICADA_OK);
  CHECK(s == "hello");
}
