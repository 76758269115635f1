// Every tracking metric's value from a known error sequence, worked out by hand (issue 11: an MAE
// divided by n + 1 went unnoticed, since no test checked a value).
#include <cmath>
#include <limits>
#include <vector>

#include <doctest/doctest.h>

#include "cicada/runtime/metrics.hpp"

using namespace cicada::runtime;

namespace {

// A pair whose reference is signal 0 (and on), whose output follows right after it.
TrackingPair Pair(int size) {
  TrackingPair p;
  p.reference = "r.y";
  p.output = "p.y";
  p.size = size;
  p.ref_offset = 0;
  p.out_offset = size;
  return p;
}

// Feeds steps k = 0, 1, ... with reference r_k and output r_k - e_k, so the error r - y is e_k.
void Feed(TrackingMetrics& m, const std::vector<std::vector<double>>& errors) {
  for (size_t k = 0; k < errors.size(); ++k) {
    const int n = static_cast<int>(errors[k].size());
    std::vector<double> s(2 * n);
    for (int i = 0; i < n; ++i) {
      s[i] = 10.0 + k + i;      // the reference: any value
      s[n + i] = s[i] - errors[k][i];
    }
    m.OnStep(static_cast<long>(k), 0.1 * k, s.data());
  }
}

}  // namespace

TEST_CASE("metrics: a scalar error sequence gives the hand-computed sae, ste, mae, rmse, ise") {
  // k = 0 is the initial sample and is not counted (the thesis sums from k = 1): its error 100
  // must show in no metric. Then e = 1, -2, 3, -4.
  TrackingMetrics m(Pair(1));
  Feed(m, {{100}, {1}, {-2}, {3}, {-4}});
  CHECK(m.samples() == 4);
  CHECK(m.sae() == std::vector<double>{10});            // 1 + 2 + 3 + 4
  CHECK(m.ise() == std::vector<double>{30});            // 1 + 4 + 9 + 16
  CHECK(m.ste() == 10);                                 // sum of |e_k|: the norm of a scalar
  CHECK(m.mae() == std::vector<double>{2.5});           // 10 / 4
  CHECK(m.rmse() == std::vector<double>{std::sqrt(7.5)});  // sqrt(30 / 4)
  CHECK(m.sae_total() == 10);
  CHECK(m.Scalar("sae") == 10);
  CHECK(m.Scalar("ste") == 10);
  CHECK(m.Scalar("mae") == 2.5);
  CHECK(m.Scalar("rmse") == std::sqrt(7.5));
  CHECK(m.Scalar("ise") == 30);
  CHECK(std::isnan(m.Scalar("iae")));  // an unknown name has no value

  const Json j = m.ToJson();
  CHECK(j["samples"] == 4);
  CHECK(j["sae"] == Json::array({10.0}));
  CHECK(j["mae"] == Json::array({2.5}));
  CHECK(j["rmse"] == Json::array({std::sqrt(7.5)}));
  CHECK(j["ise"] == Json::array({30.0}));
  CHECK(j["ste"] == 10.0);
  CHECK(j["sae_total"] == 10.0);
  CHECK(j["reference"] == "r.y");
  CHECK(j["output"] == "p.y");
}

TEST_CASE("metrics: a two-axis error sequence gives per-axis values, ste over the norms") {
  // e_1 = (3, 4), e_2 = (0, -1), e_3 = (-6, 8): norms 5, 1, 10.
  TrackingMetrics m(Pair(2));
  Feed(m, {{50, -50}, {3, 4}, {0, -1}, {-6, 8}});
  CHECK(m.samples() == 3);
  CHECK(m.sae() == std::vector<double>{9, 13});
  CHECK(m.ise() == std::vector<double>{45, 81});
  CHECK(m.ste() == 16);
  CHECK(m.sae_total() == 22);
  const std::vector<double> mae = m.mae(), rmse = m.rmse();
  REQUIRE(mae.size() == 2);
  CHECK(mae[0] == 3);
  CHECK(mae[1] == doctest::Approx(13.0 / 3).epsilon(1e-15));
  REQUIRE(rmse.size() == 2);
  CHECK(rmse[0] == doctest::Approx(std::sqrt(15.0)).epsilon(1e-15));
  CHECK(rmse[1] == doctest::Approx(std::sqrt(27.0)).epsilon(1e-15));
  // Scalars: sae and ise summed over the axes, mae and rmse averaged over them.
  CHECK(m.Scalar("sae") == 22);
  CHECK(m.Scalar("ste") == 16);
  CHECK(m.Scalar("ise") == 126);
  CHECK(m.Scalar("mae") == doctest::Approx((3 + 13.0 / 3) / 2).epsilon(1e-15));
  CHECK(m.Scalar("rmse") == doctest::Approx((std::sqrt(15.0) + std::sqrt(27.0)) / 2).epsilon(1e-15));
}

TEST_CASE("metrics: the fused scalar sums give the same values, and Clear forgets them") {
  // The runtime's loop accumulates a lone scalar pair itself, into the observer's members.
  TrackingMetrics m(Pair(1));
  StepObserver::ScalarTracking fused;
  REQUIRE(m.FusedScalarTracking(&fused));
  CHECK(fused.ref == 0);
  CHECK(fused.out == 1);
  for (double e : {1.0, -2.0, 3.0, -4.0}) {
    *fused.sae += std::fabs(e);
    *fused.ise += e * e;
    ++*fused.n;
  }
  CHECK(m.Scalar("mae") == 2.5);
  CHECK(m.Scalar("rmse") == std::sqrt(7.5));
  CHECK(m.Scalar("sae") == 10);
  CHECK(m.Scalar("ste") == 10);
  CHECK(m.Scalar("ise") == 30);
  // A vector pair has no fused form.
  TrackingMetrics v(Pair(2));
  CHECK_FALSE(v.FusedScalarTracking(&fused));

  m.Clear();
  CHECK(m.samples() == 0);
  CHECK(m.Scalar("sae") == 0);
  CHECK(m.Scalar("mae") == 0);  // no samples: 0, not a division by zero
  CHECK(m.Scalar("rmse") == 0);
  Feed(m, {{0}, {-3}});
  CHECK(m.Scalar("mae") == 3);
  CHECK(m.Scalar("ise") == 9);
}

TEST_CASE("metrics: the names the objectives accept") {
  CHECK(TrackingMetrics::MetricNames() == std::vector<std::string>{"sae", "ste", "mae", "rmse", "ise"});
  TrackingMetrics m(Pair(1));
  Feed(m, {{0}, {2}});
  for (const std::string& name : TrackingMetrics::MetricNames()) CHECK(std::isfinite(m.Scalar(name)));
}
