// The CSTR FMU (tests/fmus/cstr) through the fmu plugin against the native cstr plugin, both
// through their C tables: the same equations, so the same numbers to rounding.
#include <cmath>
#include <random>

#include "fmu_plugin_fixtures.hpp"

using namespace fmu_plugin_test;

namespace {

bool close(double a, double b, double rel) { return std::fabs(a - b) <= rel * std::max(std::fabs(a), std::fabs(b)); }

struct Pair {
  Block fmu{fmu_api()}, native{cstr_api()};
  std::vector<double> x_fmu, x_native;
  Pair(const json& physical, const json& fmu_extra, const json& native_extra) {
    json a = physical, b = physical;
    a.update(fmu_extra);
    a["file"] = test_fmu("cstr");
    b.update(native_extra);
    fmu.configure_ok(a);
    REQUIRE_MESSAGE(native.configure(b) == CICADA_OK, native.error());
    native.nx = 2, native.nu = 1, native.ny = 4;  // cA, T, y[2]
    REQUIRE_MESSAGE(fmu.init(0.0, x_fmu) == CICADA_OK, fmu.error());
    REQUIRE_MESSAGE(native.init(0.0, x_native) == CICADA_OK, native.error());
  }
};

// Derivatives and outputs at many states and jacket temperatures across the reactor's range.
void compare_at_many_points(Pair& p) {
  std::mt19937_64 rng(24);
  std::uniform_real_distribution<double> cA(0.0, 1.0), T(260.0, 480.0), Tj(150.0, 420.0), t(0.0, 100.0);
  int n = 0;
  for (int i = 0; i < 500; ++i) {
    const std::vector<double> x = {cA(rng), T(rng)}, u = {Tj(rng)};
    const double at = t(rng);
    std::vector<double> df, dn, yf, yn;
    REQUIRE_MESSAGE(p.fmu.derivatives(at, x, u, df) == CICADA_OK, p.fmu.error());
    REQUIRE(p.native.derivatives(at, x, u, dn) == CICADA_OK);
    REQUIRE(p.fmu.output(at, x, u, yf) == CICADA_OK);
    REQUIRE(p.native.output(at, x, u, yn) == CICADA_OK);
    for (int k = 0; k < 2; ++k) {
      if (!close(df[k], dn[k], 1e-12)) FAIL_CHECK("xdot[" << k << "] at " << x[0] << ", " << x[1] << ": " << df[k] << " vs " << dn[k]);
      CHECK(yf[k] == yn[k]);
    }
    ++n;
  }
  CHECK(n == 500);
}

}  // namespace

TEST_CASE("the CSTR FMU's derivatives and outputs equal the native cstr plugin's to 1e-12 relative") {
  Pair p(json::object(), json::object(), json::object());
  CHECK(close(p.x_fmu[0], p.x_native[0], 1e-12));  // the steady start at cA0 = 0.1
  CHECK(close(p.x_fmu[1], p.x_native[1], 1e-12));
  compare_at_many_points(p);
}

TEST_CASE("the CSTR FMU with other parameters and a given start still equals the native plugin") {
  const json physical = {{"F", 25.0}, {"UA", 18000.0}, {"cA0", 0.3}, {"T0", 350.0}, {"k0", 5e11}};
  Pair p(physical, {{"steady_start", false}}, {{"initial", "given"}});
  CHECK(p.x_fmu == std::vector<double>{0.3, 350.0});
  CHECK(p.x_native == p.x_fmu);
  compare_at_many_points(p);
}
