// The simulator's fast paths give the numbers of the general ones, bit for bit: the tracking
// objective accumulated inside the loop (GraphInstance with a lone TrackingMetrics) against
// TrackingMetrics::OnStep, and a block reading its inputs in place in the signal vector against
// the same block with its inputs copied; and a block advanced in one call (ABI 1.2) against the
// same block through update and output (its table cut back to 1.1).
#include <cstring>

#include <doctest/doctest.h>

#include "cicada/runtime/metrics.hpp"
#include "support.hpp"

using namespace test;

namespace {

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// The quick-start loop; pid_dt and dt set the sample periods (whole multiples of dt).
std::string NarxPid(double dt, double pid_dt, double narx_dt, double t_end) {
  return "{\"components\": {\"ref\": {\"type\": \"sine\", \"params\": {\"period\": 50}},"
         " \"pid\": {\"type\": \"pid\", \"params\": {\"kp\": 0.5, \"ki\": 0.2, \"kd\": 0.1, \"n\": 1, \"dt\": " +
         std::to_string(pid_dt) + ", \"u_min\": -5, \"u_max\": 5}},"
         " \"plant\": {\"type\": \"narx\", \"params\": {\"dt\": " + std::to_string(narx_dt) + "}}},"
         " \"connections\": [\"ref.r -> pid.r\", \"plant.y -> pid.y\", \"pid.u -> plant.u\"],"
         " \"simulation\": {\"t_end\": " + std::to_string(t_end) + ", \"dt\": " + std::to_string(dt) + "}}";
}

TrackingPair Pair(const Plan& plan, const std::string& ref, const std::string& out) {
  TrackingPair p;
  p.reference = ref;
  p.output = out;
  p.ref_offset = plan.signals.at(ref).offset;
  p.out_offset = plan.signals.at(out).offset;
  p.size = plan.signals.at(ref).size;
  return p;
}

// Runs once with the metrics as the lone observer (the fused path) and once inside an
// ObserverList (OnStep per step); both must agree exactly, outcome included.
void CheckFusedMatchesOnStep(const std::string& cfg, const std::string& ref, const std::string& out,
                             Outcome::Reason expected) {
  Compiled c = Compile(cfg);
  GraphInstance g(c.plan);
  const TrackingPair p = Pair(c.plan, ref, out);
  TrackingMetrics fused(p), stepped(p);
  StepObserver::ScalarTracking probe;
  REQUIRE(fused.FusedScalarTracking(&probe));
  ObserverList list;
  list.Add(&stepped);
  const Outcome a = g.Run(&fused);
  const Outcome b = g.Run(&list);
  CHECK(a.reason == expected);
  CHECK(a.reason == b.reason);
  CHECK(SameBits(a.t_reached, b.t_reached));
  CHECK(a.component == b.component);
  CHECK(a.message == b.message);
  CHECK(fused.samples() == stepped.samples());
  CHECK(fused.samples() > 0);
  for (const std::string& m : TrackingMetrics::MetricNames()) {
    CAPTURE(m);
    CHECK(SameBits(fused.Scalar(m), stepped.Scalar(m)));
  }
}

}  // namespace

TEST_CASE("fast path: the tracking sums accumulated in the loop equal TrackingMetrics::OnStep's, bit for bit") {
  SUBCASE("every block at every step") { CheckFusedMatchesOnStep(NarxPid(1, 1, 1, 500), "ref.r", "plant.y", Outcome::Completed); }
  SUBCASE("multi-rate") { CheckFusedMatchesOnStep(NarxPid(0.5, 1.5, 1, 300), "ref.r", "plant.y", Outcome::Completed); }
  SUBCASE("a run that diverges keeps the sums up to the step before") {
    CheckFusedMatchesOnStep("{\"components\": {\"s\": {\"type\": \"step\", \"params\": {\"initial\": 1, \"final\": 2, \"t_step\": 0.2}},"
                            " \"f\": {\"type\": \"test_faulty\", \"params\": {\"mode\": \"nan\", \"at\": 0.5}}},"
                            " \"simulation\": {\"t_end\": 1, \"dt\": 0.1}}",
                            "s.r", "f.y", Outcome::Diverged);
  }
}

TEST_CASE("fast path: only scalar pairs are fused, vector pairs keep OnStep (and their norm per step)") {
  TrackingPair p;
  p.size = 3;
  TrackingMetrics m(p);
  StepObserver::ScalarTracking probe;
  CHECK_FALSE(m.FusedScalarTracking(&probe));
}

TEST_CASE("fast path: a block reading its inputs in place computes what it computes from copies") {
  // pid.r and pid.y come from ref.r and ref.rd, adjacent in the signal vector and in port order:
  // the PID reads them where they are. With the second input from a twin reference, they are
  // copied. The two loops must agree exactly.
  auto cfg = [](bool twin) {
    return std::string("{\"components\": {\"a\": {\"type\": \"sine\", \"params\": {\"period\": 40}},") +
           (twin ? " \"b\": {\"type\": \"sine\", \"params\": {\"period\": 40}}," : "") +
           " \"pid\": {\"type\": \"pid\", \"params\": {\"kp\": 0.5, \"ki\": 0.2, \"kd\": 0.1, \"n\": 1, \"dt\": 0.5}},"
           " \"plant\": {\"type\": \"narx\", \"params\": {\"dt\": 0.5}}},"
           " \"connections\": [\"a.r -> pid.r\", \"" + (twin ? "b" : "a") + ".rd -> pid.y\", \"pid.u -> plant.u\"],"
           " \"simulation\": {\"t_end\": 100, \"dt\": 0.5}}";
  };
  Ran in_place = Simulate(cfg(false)), copied = Simulate(cfg(true));
  REQUIRE(in_place.outcome.reason == Outcome::Completed);
  REQUIRE(copied.outcome.reason == Outcome::Completed);
  const auto u1 = in_place.ts->Column("pid.u"), u2 = copied.ts->Column("pid.u");
  const auto y1 = in_place.ts->Column("plant.y"), y2 = copied.ts->Column("plant.y");
  REQUIRE(u1.size() == 201);
  REQUIRE(u1.size() == u2.size());
  bool same = true;
  for (size_t k = 0; k < u1.size(); ++k) same = same && SameBits(u1[k], u2[k]) && SameBits(y1[k], y2[k]);
  CHECK(same);
  CHECK(u1.back() != 0.0);
}

namespace {

// Every logged signal of a run, bit for bit, and the outcome.
void CheckSameRun(const std::string& advanced, const std::string& stepped) {
  Ran a = Simulate(advanced), b = Simulate(stepped);
  CHECK(a.outcome.reason == b.outcome.reason);
  CHECK(SameBits(a.outcome.t_reached, b.outcome.t_reached));
  CHECK(a.outcome.message == b.outcome.message);
  REQUIRE(a.c.plan.signal_names.size() == b.c.plan.signal_names.size());
  bool same = true;
  size_t rows = 0;
  for (const std::string& name : a.c.plan.signal_names) {
    const auto x = a.ts->Column(name), y = b.ts->Column(name);
    same = same && x.size() == y.size();
    for (size_t k = 0; same && k < x.size(); ++k) same = SameBits(x[k], y[k]);
    rows = x.size();
  }
  CHECK(same);
  CHECK(rows > 1);
}

// The quick-start loop with a lag as the plant, plus extra components and wires. Every "LAG" in
// the extra components' text is the lag's type too: test_lag (advanced, ABI 1.2) or test_lag_v11
// (output + update, a 1.1 table).
std::string LagLoop(const std::string& lag, const std::string& lag_params, std::string extra_components,
                    const std::string& extra_connections, const std::string& simulation) {
  for (size_t at; (at = extra_components.find("LAG")) != std::string::npos;) extra_components.replace(at, 3, lag);
  return "{\"components\": {\"ref\": {\"type\": \"sine\", \"params\": {\"period\": 30}},"
         " \"pid\": {\"type\": \"pid\", \"params\": {\"kp\": 0.4, \"ki\": 0.1, \"kd\": 0.05, \"n\": 1, \"dt\": 1, \"u_min\": -5, \"u_max\": 5}},"
         " \"plant\": {\"type\": \"" + lag + "\", \"params\": {" + lag_params + "}}" + extra_components + "},"
         " \"connections\": [\"ref.r -> pid.r\", \"plant.y -> pid.y\", \"pid.u -> plant.u\"" + extra_connections + "],"
         " \"simulation\": " + simulation + "}";
}

// The same loop with the 1.2 lags and with their 1.1 twins: every signal and the outcome agree.
void CheckAdvanceMatchesV11(const std::string& lag_params, const std::string& extra_components = "",
                            const std::string& extra_connections = "",
                            const std::string& simulation = "{\"t_end\": 200, \"dt\": 1}") {
  CheckSameRun(LagLoop("test_lag", lag_params, extra_components, extra_connections, simulation),
               LagLoop("test_lag_v11", lag_params, extra_components, extra_connections, simulation));
}

}  // namespace

TEST_CASE("advance (ABI 1.2): a plant updated and read out in one call gives the numbers of update + output") {
  SUBCASE("every step") { CheckAdvanceMatchesV11("\"a\": 0.8"); }
  SUBCASE("lags reading another lag's output are not advanced before they have read it") {
    // One named to come before the plant in the evaluation order, one after.
    CheckAdvanceMatchesV11("\"a\": 0.8",
                           ", \"a_follower\": {\"type\": \"LAG\", \"params\": {\"a\": 0.3}}"
                           ", \"z_follower\": {\"type\": \"LAG\", \"params\": {\"a\": 0.6}}",
                           ", \"plant.y -> a_follower.u\", \"plant.y -> z_follower.u\"");
  }
  SUBCASE("two lags driving each other: whichever advances second must not see the other's next output") {
    CheckAdvanceMatchesV11("\"a\": 0.8",
                           ", \"x\": {\"type\": \"LAG\", \"params\": {\"a\": 0.5, \"y0\": 1}}"
                           ", \"w\": {\"type\": \"LAG\", \"params\": {\"a\": 0.4, \"b\": 0.7}}",
                           ", \"x.y -> w.u\", \"w.y -> x.u\"");
  }
  SUBCASE("a continuous plant integrates the lag's output held over the step, not the next one") {
    CheckAdvanceMatchesV11("\"a\": 0.8", ", \"filter\": {\"type\": \"lag1\", \"params\": {\"tau\": 3}}",
                           ", \"plant.y -> filter.u\"", "{\"t_end\": 100, \"dt\": 1, \"integrator\": \"rk4\"}");
  }
  SUBCASE("multi-rate: a lag slower than the major step keeps update + output") {
    CheckAdvanceMatchesV11("\"a\": 0.8, \"dt\": 1", "", "", "{\"t_end\": 200, \"dt\": 0.5}");
  }
  SUBCASE("a lag that leaves its safe range diverges at the same step, named the same way") {
    Ran r = Simulate(LagLoop("test_lag", "\"a\": 3, \"y0\": 1", "", "", "{\"t_end\": 200, \"dt\": 1}"));
    CHECK(r.outcome.reason == Outcome::Diverged);
    CHECK(r.outcome.component == "plant");
    CheckAdvanceMatchesV11("\"a\": 3, \"y0\": 1");
  }
  SUBCASE("an update that fails fails at the same time with the same message") {
    Ran r = Simulate(LagLoop("test_lag", "\"a\": 0.8, \"fail_at\": 17", "", "", "{\"t_end\": 200, \"dt\": 1}"));
    CHECK(r.outcome.reason == Outcome::Failed);
    CHECK(r.outcome.message.find("lag refuses to update") != std::string::npos);
    CheckAdvanceMatchesV11("\"a\": 0.8, \"fail_at\": 17");
  }
}
