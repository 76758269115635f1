// The fmu plugin running: co-simulation of the Reference FMUs reproduces their reference results,
// model exchange gives Dahlquist's derivatives, parameters reach the FMU, init twice repeats the
// run, and the FMU's Discard and Error come back as DISCARD and ERROR with its own words.
#include <cmath>

#include "fmu_plugin_fixtures.hpp"

using namespace fmu_plugin_test;

namespace {

bool close(double a, double b) { return std::fabs(a - b) <= 1e-9 * std::max(1.0, std::fabs(b)); }

// Steps a Reference FMU through the plugin at its default step; compares every output the CSV has.
std::size_t reproduce_reference(int version, const std::string& model) {
  const std::string file = reference(version, model);
  if (file.empty()) return 0;
  const fmi_test::cf::Fmu fmu = fmi_test::cf::Fmu::Open(file, fmi_test::options());
  const fmi_test::Table ref =
      fmi_test::read_csv(fmi_test::read_text(fmu.folder() / "extra/org.fmi-standard.fmi-ls-ref" / (model + "_out.csv")));
  const std::vector<double>& time = ref.column("time");
  Block b(fmu_api());
  b.configure_ok({{"file", file}, {"interface", "co_simulation"}});
  const json d = b.descriptor();
  const double h = d.at("sample_time").get<double>();
  std::vector<int> compared;  // output positions with a CSV column
  for (std::size_t k = 0; k < d.at("outputs").size(); ++k)
    if (std::find(ref.names.begin(), ref.names.end(), d["outputs"][k]["name"]) != ref.names.end())
      compared.push_back(static_cast<int>(k));
  REQUIRE(!compared.empty());
  std::vector<double> x, y, u(static_cast<std::size_t>(b.nu), 0.0);
  REQUIRE(b.init(time[0], x) == CICADA_OK);
  for (std::size_t row = 0; row < time.size(); ++row) {
    const double t = time[0] + h * static_cast<double>(row);
    REQUIRE(close(t, time[row]));
    REQUIRE_MESSAGE(b.output(t, x, u, y) == CICADA_OK, b.error());
    for (int k : compared) {
      const std::string name = d["outputs"][static_cast<std::size_t>(k)]["name"];
      const double expected = ref.column(name)[row];
      if (!close(y[static_cast<std::size_t>(k)], expected))
        FAIL_CHECK(model << " FMI " << version << ": " << name << " at t = " << t << ": " << y[k] << " vs " << expected);
    }
    REQUIRE_MESSAGE(b.update(t, u) == CICADA_OK, b.error());
  }
  return time.size();
}

}  // namespace

TEST_CASE("co-simulation of Reference FMUs through the plugin reproduces their reference results to 1e-9") {
  for (int version : {2, 3})
    for (const char* model : {"Dahlquist", "VanDerPol", "BouncingBall"}) {
      CAPTURE(version);
      CAPTURE(model);
      const std::size_t rows = reproduce_reference(version, model);
      if (rows == 0) { MESSAGE("skipped: ../shared/fmus is absent"); return; }
      CHECK(rows > 10);
    }
}

TEST_CASE("model exchange of Dahlquist: x0 from the FMU, x' = -k x, and k set by set_parameters reaches the FMU") {
  for (int version : {2, 3}) {
    CAPTURE(version);
    const std::string file = reference(version, "Dahlquist");
    if (file.empty()) { MESSAGE("skipped: ../shared/fmus is absent"); return; }
    Block b(fmu_api());
    b.configure_ok({{"file", file}});
    REQUIRE(b.nx == 1);
    std::vector<double> x0, dx, y;
    REQUIRE(b.init(0.0, x0) == CICADA_OK);
    CHECK(x0[0] == 1.0);
    REQUIRE(b.derivatives(0.3, {0.5}, {}, dx) == CICADA_OK);
    CHECK(dx[0] == -0.5);  // k = 1
    REQUIRE(b.output(0.3, {0.25}, {}, y) == CICADA_OK);
    CHECK(y[0] == 0.25);   // the output x is the state the plugin set
    REQUIRE(b.derivatives(0.3, {0.25}, {}, dx) == CICADA_OK);
    CHECK(dx[0] == -0.25);
    REQUIRE(b.api->reset(b.b) == CICADA_OK);
    REQUIRE(b.set(slot_of(b.descriptor(), "k"), 3.0) == CICADA_OK);
    REQUIRE(b.init(0.0, x0) == CICADA_OK);
    REQUIRE(b.derivatives(0.0, {0.5}, {}, dx) == CICADA_OK);
    CHECK(dx[0] == -1.5);
  }
}

TEST_CASE("set_parameters refuses the structural slots and slots out of range") {
  Block b(fmu_api());
  b.configure_ok({{"file", test_fmu("cstr")}});
  CHECK(b.set(0, 1.0) == CICADA_ERROR);
  CHECK(b.error() == "parameter 'file' is structural, not tunable: only configure sets it");
  CHECK(b.set(99, 1.0) == CICADA_ERROR);
  CHECK(b.error() == "parameter slot 99 out of range");
  CHECK(b.set(slot_of(b.descriptor(), "steady_start"), 0.0) == CICADA_ERROR);
  CHECK(b.error() == "parameter 'steady_start' is fixed, not tunable: only configure sets it");
  std::vector<double> x0;
  CHECK(b.init(0.0, x0) == CICADA_OK);  // a refused set_parameters leaves it configured
}

TEST_CASE("a parameter set by set_parameters changes the co-simulated outputs, and init twice repeats the run") {
  Block b(fmu_api());
  b.configure_ok({{"file", test_fmu("first_order")}, {"interface", "co_simulation"}, {"step", 0.05}});
  const json d = b.descriptor();
  auto run = [&] {
    std::vector<double> x, y, ys;
    REQUIRE(b.init(0.0, x) == CICADA_OK);
    for (int i = 0; i < 40; ++i) {
      REQUIRE(b.output(0.05 * i, x, {0.5}, y) == CICADA_OK);
      ys.push_back(y[0]);
      REQUIRE_MESSAGE(b.update(0.05 * i, {0.5}) == CICADA_OK, b.error());
    }
    REQUIRE(b.api->reset(b.b) == CICADA_OK);
    return ys;
  };
  const std::vector<double> first = run();
  CHECK(first.at(39) == doctest::Approx(0.5 + 0.5 * std::exp(-1.0 * 0.05 * 39)).epsilon(1e-12));
  CHECK(run() == first);  // bit for bit: the reset FMU starts where a new one does
  REQUIRE(b.set(slot_of(d, "k"), 4.0) == CICADA_OK);
  REQUIRE(b.set(slot_of(d, "x0"), 2.0) == CICADA_OK);
  const std::vector<double> changed = run();
  CHECK(changed.at(0) == 2.0);
  CHECK(changed.at(39) == doctest::Approx(0.125 + (2.0 - 0.125) * std::exp(-4.0 * 0.05 * 39)).epsilon(1e-12));
  REQUIRE(b.set(slot_of(d, "k"), 1.0) == CICADA_OK);
  REQUIRE(b.set(slot_of(d, "x0"), 1.0) == CICADA_OK);
  CHECK(run() == first);
}

TEST_CASE("the FMU's Error is ERROR naming the FMU, the function, the time and its log, and reset recovers") {
  Block b(fmu_api());
  b.configure_ok({{"file", test_fmu("first_order")}, {"interface", "co_simulation"}, {"step", 0.1}, {"fail_at", 0.25}});
  std::vector<double> x;
  REQUIRE(b.init(0.0, x) == CICADA_OK);
  REQUIRE(b.update(0.0, {0.0}) == CICADA_OK);
  REQUIRE(b.update(0.1, {0.0}) == CICADA_OK);
  CHECK(b.update(0.2, {0.0}) == CICADA_ERROR);
  CHECK(b.error() == "first_order.fmu: fmi2DoStep at t = 0.2 returned Error: Error [logStatusError]: the test asked "
                     "me to fail here (t = 0.2)");
  CHECK(b.update(0.2, {0.0}) == CICADA_ERROR);  // unusable until reset
  CHECK(contains(b.error(), "call order"));
  REQUIRE(b.api->reset(b.b) == CICADA_OK);
  REQUIRE_MESSAGE(b.init(0.0, x) == CICADA_OK, b.error());  // a new instance: the failed one may only be freed
  CHECK(b.update(0.0, {0.0}) == CICADA_OK);
  CHECK(b.update(0.3, {0.0}) == CICADA_ERROR);  // not where the FMU is
  CHECK(b.error() == "update at t = 0.3, but first_order.fmu is at t = 0.1 (co-simulation steps by 0.1 from the initial time)");
}

TEST_CASE("an Error at initialisation (first_order's k < 0) is ERROR with the FMU's message") {
  Block b(fmu_api());
  b.configure_ok({{"file", test_fmu("first_order")}, {"interface", "co_simulation"}, {"k", -1.0}});
  std::vector<double> x;
  CHECK(b.init(0.0, x) == CICADA_ERROR);
  CHECK(b.error() == "first_order.fmu: fmi2ExitInitializationMode at t = 0 returned Error: Error [logStatusError]: "
                     "k must not be negative (t = 0)");
}

TEST_CASE("the FMU's Discard is DISCARD (a diverged run) with its message, and the instance goes on") {
  Block b(fmu_api());
  b.configure_ok({{"file", test_fmu("cstr")}});
  std::vector<double> x0, dx;
  REQUIRE(b.init(0.0, x0) == CICADA_OK);
  CHECK(b.derivatives(1.5, {0.1, -5.0}, {218.0}, dx) == CICADA_DISCARD);
  CHECK(b.error() == "cstr.fmu: fmi2GetDerivatives at t = 1.5 returned Discard: Discard [logStatusDiscard]: reactor "
                     "temperature T is not positive: -5 (t = 1.5)");
  CHECK(b.derivatives(1.5, {0.1, 360.0}, {218.0}, dx) == CICADA_OK);

  Block cs(fmu_api());
  cs.configure_ok({{"file", test_fmu("cstr")}, {"interface", "co_simulation"}});
  REQUIRE(cs.init(0.0, x0) == CICADA_OK);
  CHECK(cs.update(0.0, {-1.0}) == CICADA_DISCARD);  // Tj <= 0
  CHECK(contains(cs.error(), "fmi2DoStep at t = 0 returned Discard"));
  CHECK(contains(cs.error(), "jacket temperature Tj is not positive: -1"));
}

TEST_CASE("co-simulation output sends the inputs an output reads directly first (Feedthrough, FMI 2 and 3)") {
  for (int version : {2, 3}) {
    CAPTURE(version);
    const std::string file = reference(version, "Feedthrough");
    if (file.empty()) { MESSAGE("skipped: ../shared/fmus is absent"); return; }
    Block b(fmu_api());
    b.configure_ok({{"file", file}, {"interface", "co_simulation"}, {"step", 0.1}});
    const json d = b.descriptor();
    std::size_t in = 0, out = 0;
    for (std::size_t k = 0; k < d["inputs"].size(); ++k) if (d["inputs"][k]["name"] == "Float64_continuous_input") in = k;
    for (std::size_t k = 0; k < d["outputs"].size(); ++k) if (d["outputs"][k]["name"] == "Float64_continuous_output") out = k;
    std::vector<double> x, y, u(static_cast<std::size_t>(b.nu), 1.0);  // 1: a legal Enumeration_input
    REQUIRE(b.init(0.0, x) == CICADA_OK);
    u[in] = 1.25;
    REQUIRE_MESSAGE(b.output(0.0, x, u, y) == CICADA_OK, b.error());
    CHECK(y[out] == 1.25);  // before any step: the output reads the input directly
    u[in] = -3.0;
    REQUIRE_MESSAGE(b.output(0.0, x, u, y) == CICADA_OK, b.error());
    CHECK(y[out] == -3.0);
  }
}

TEST_CASE("model exchange events through the table: indicators, the event iteration's reinit, no time event") {
  // first_order resets x to x0 in fmi2NewDiscreteStates when x <= x_low; its indicator is x - x_low.
  Block b(fmu_api());
  b.configure_ok({{"file", test_fmu("first_order")}, {"interface", "model_exchange"}, {"x_low", 0.5}, {"x0", 1.0}});
  std::vector<double> x, u(static_cast<std::size_t>(b.nu), 0.0);
  REQUIRE(b.init(0.0, x) == CICADA_OK);
  REQUIRE(x.size() == 1);
  CHECK(x[0] == 1.0);
  double t_next = 0;
  REQUIRE(b.api->time_event(b.b, &t_next) == CICADA_OK);
  CHECK(std::isinf(t_next));
  double z = 0;
  x[0] = 0.6;
  REQUIRE(b.api->event_indicators(b.b, 0.1, x.data(), 1, u.data(), b.nu, &z, 1) == CICADA_OK);
  CHECK(z == doctest::Approx(0.1));
  int32_t changed = -1, enter = -1;
  const int32_t fell = -1, none = 0;
  REQUIRE(b.api->event(b.b, 0.1, x.data(), 1, u.data(), b.nu, CICADA_EVENT_STEP, &none, 1, &changed) == CICADA_OK);
  CHECK(changed == 0);  // above x_low: nothing to reset
  CHECK(x[0] == 0.6);
  x[0] = 0.5 - 1e-12;
  REQUIRE(b.api->event_indicators(b.b, 0.2, x.data(), 1, u.data(), b.nu, &z, 1) == CICADA_OK);
  CHECK(z < 0);
  REQUIRE(b.api->event(b.b, 0.2, x.data(), 1, u.data(), b.nu, CICADA_EVENT_STATE, &fell, 1, &changed) == CICADA_OK);
  CHECK(changed == 1);
  CHECK(x[0] == 1.0);  // reinitialised, read back from the FMU
  std::vector<double> dx;
  REQUIRE(b.derivatives(0.2, x, u, dx) == CICADA_OK);
  CHECK(dx[0] == doctest::Approx(-1.0));  // -k x + u at the reinitialised state
  REQUIRE(b.api->completed_step(b.b, 0.25, x.data(), 1, u.data(), b.nu, &enter) == CICADA_OK);
  CHECK(enter == 0);
  CHECK(b.api->event_indicators(b.b, 0.3, x.data(), 1, u.data(), b.nu, &z, 2) == CICADA_ERROR);  // nz is 1
}
