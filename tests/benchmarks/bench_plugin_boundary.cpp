// What the plugin boundary costs: the quick-start closed loop (sine reference, PID, NARX plant,
// SAE accumulated every step) for 10^6 steps, once through the runtime and the plugins, once
// written inline in C++ doing the same component arithmetic (the sine block's r, rd and rdd; the
// PID's evaluate-then-commit; the NARX recurrence). The difference is what the runtime adds:
// C calls, input copies, divergence checks, the observer. Prints medians of 7 runs (or of the
// count given as the first argument) and the ratio.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "cicada/numerics/pid_velocity.hpp"
#include "cicada/runtime/graph_builder.hpp"
#include "cicada/runtime/graph_instance.hpp"
#include "cicada/runtime/metrics.hpp"

using namespace cicada::runtime;
using Clock = std::chrono::steady_clock;

namespace {

constexpr long kSteps = 1000000;
constexpr double kKp = 0.5, kKi = 0.2, kKd = 0.1, kN = 1.0, kDt = 1.0;

// The same loop, inline: r(k), u(k) = PID(r - y), y(k+1) by eq. (176), SAE over k = 1..K.
double InlineLoop() {
  cicada::numerics::PidVelocity pid(cicada::numerics::PidGains{kKp, kKi, kKd, kN, kDt}, -5.0, 5.0);
  pid.Reset(0.0);
  double y = 0, y1 = 0, y2 = 0, u1 = 0, u2 = 0, u3 = 0, sae = 0;
  volatile double sink = 0;  // keeps the sine block's derivatives alive, as its outputs are
  volatile double period = 200.0;  // a parameter, not a compile-time constant
  const double w = 2.0 * M_PI / period;
  for (long k = 0; k <= kSteps; ++k) {
    const double t = k * kDt;
    const double angle = w * t;
    const double r = std::sin(angle), rd = w * std::cos(angle), rdd = -w * w * r;
    sink = rd + rdd;
    const double u = pid.Evaluate(r - y).saturated;  // the controller's output...
    if (k > 0) sae += std::fabs(r - y);
    if (k == kSteps) break;
    pid.Step(r - y);                                  // ...and its update, as the plugin does
    u3 = u2; u2 = u1; u1 = u;
    y2 = y1; y1 = y;
    y = 0.72 * y1 + 0.025 * y2 * u1 + 0.01 * u2 * u2 + 0.2 * u3;
  }
  (void)sink;
  return sae;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::max(1, std::atoi(argv[1])) : 7;
  PluginRegistry registry;
  registry.LoadFolder(CICADA_PLUGIN_DIR);
  Json cfg = {
      {"components",
       {{"ref", {{"type", "sine"}, {"params", {{"period", 200.0}}}}},
        {"pid", {{"type", "pid"}, {"params", {{"kp", kKp}, {"ki", kKi}, {"kd", kKd}, {"n", kN}, {"dt", kDt}, {"u_min", -5.0}, {"u_max", 5.0}}}}},
        {"plant", {{"type", "narx"}}}}},
      {"connections", {"ref.r -> pid.r", "plant.y -> pid.y", "pid.u -> plant.u"}},
      {"simulation", {{"t_end", double(kSteps)}, {"dt", kDt}, {"log", Json::array()}}}};
  JsonDocument doc = JsonDocument::Parse(cfg.dump(), "bench");
  Plan plan = GraphBuilder(doc, registry).Build();
  TrackingPair pair;
  pair.reference = "ref.r";
  pair.output = "plant.y";
  pair.ref_offset = plan.signals.at("ref.r").offset;
  pair.out_offset = plan.signals.at("plant.y").offset;
  GraphInstance g(plan);

  // Per repetition: the loop through plugins with the SAE objective, the same loop without any
  // observer (what the objective costs), then the inline loop. The machine's speed drifts between
  // invocations (shared host), so the ratio of each repetition to its own inline run is reported
  // too.
  std::vector<double> t_plugin, t_bare, t_inline, paired;
  double sae_plugin = 0, sae_inline = 0;
  auto seconds = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
  for (int rep = 0; rep < reps; ++rep) {
    TrackingMetrics m(pair);
    auto a = Clock::now();
    Outcome o = g.Run(&m);
    auto b = Clock::now();
    Outcome bare = g.Run(nullptr);
    auto c = Clock::now();
    if (o.reason != Outcome::Completed || bare.reason != Outcome::Completed) {
      std::fprintf(stderr, "plugin loop did not complete: %s\n", (o.reason != Outcome::Completed ? o : bare).message.c_str());
      return 1;
    }
    sae_plugin = m.sae_total();
    t_plugin.push_back(seconds(a, b));
    t_bare.push_back(seconds(b, c));
    a = Clock::now();
    sae_inline = InlineLoop();
    b = Clock::now();
    t_inline.push_back(seconds(a, b));
    paired.push_back(t_plugin.back() / t_inline.back());
  }
  const double tp = Median(t_plugin), tb = Median(t_bare), ti = Median(t_inline);
  std::printf("closed loop, %ld steps (sine -> PID -> NARX, SAE every step), median of %d:\n", kSteps, reps);
  std::printf("  through plugins : %8.2f ms  (%6.1f ns/step)  SAE %.12g\n", tp * 1e3, tp / kSteps * 1e9, sae_plugin);
  std::printf("  (no observer)   : %8.2f ms  (%6.1f ns/step)\n", tb * 1e3, tb / kSteps * 1e9);
  std::printf("  inline C++      : %8.2f ms  (%6.1f ns/step)  SAE %.12g\n", ti * 1e3, ti / kSteps * 1e9, sae_inline);
  std::printf("  ratio plugins/inline: %.3f (target <= 1.5); median of the per-repetition ratios %.3f\n", tp / ti,
              Median(paired));
  if (std::fabs(sae_plugin - sae_inline) > 1e-9 * std::fabs(sae_inline)) {
    std::printf("  MISMATCH: the two loops compute different SAE\n");
    return 1;
  }
  return 0;
}
