// The quick-start closed loop (sine reference, PID, NARX plant, SAE every step) of
// bench_plugin_boundary and bench_host_loop: its experiment graph and tracking pair, and the same
// loop written inline in C++, their baseline, which does the components' arithmetic as the
// plugins do (the sine block's r, rd and rdd; the PID's evaluate-then-commit; the NARX recurrence
// of eq. (176)) and nothing else.
#pragma once

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include "cicada/numerics/control/pid_velocity.hpp"
#include "cicada/runtime/graph_builder.hpp"
#include "cicada/runtime/graph_instance.hpp"
#include "cicada/runtime/loop_kernel.hpp"
#include "cicada/runtime/metrics.hpp"

namespace quickstart {

constexpr long kSteps = 1000000;
constexpr double kKp = 0.5, kKi = 0.2, kKd = 0.1, kN = 1.0, kDt = 1.0;

inline cicada::runtime::Json PidParams() {
  return {{"kp", kKp}, {"ki", kKi}, {"kd", kKd}, {"n", kN}, {"dt", kDt}, {"u_min", -5.0}, {"u_max", 5.0}};
}

// The graph for kSteps steps, nothing logged.
inline cicada::runtime::Plan BuildPlan(const cicada::runtime::PluginRegistry& registry) {
  using cicada::runtime::Json;
  const Json cfg = {{"components",
                     {{"ref", {{"type", "sine"}, {"params", {{"period", 200.0}}}}},
                      {"pid", {{"type", "pid"}, {"params", PidParams()}}},
                      {"plant", {{"type", "narx"}}}}},
                    {"connections", {"ref.r -> pid.r", "plant.y -> pid.y", "pid.u -> plant.u"}},
                    {"simulation", {{"t_end", double(kSteps)}, {"dt", kDt}, {"log", Json::array()}}}};
  cicada::runtime::JsonDocument doc = cicada::runtime::JsonDocument::Parse(cfg.dump(), "bench");
  return cicada::runtime::GraphBuilder(doc, registry).Build();
}

// The objective's pair: ref.r against plant.y.
inline cicada::runtime::TrackingPair Tracking(const cicada::runtime::Plan& plan) {
  cicada::runtime::TrackingPair pair;
  pair.reference = "ref.r";
  pair.output = "plant.y";
  pair.ref_offset = plan.signals.at("ref.r").offset;
  pair.out_offset = plan.signals.at("plant.y").offset;
  return pair;
}

// Gives g the loop kernel for its graph with the tracking pair fused (docs/loop-kernels.md),
// compiled into the temporary folder the first time.
inline void UseLoopKernel(cicada::runtime::GraphInstance& g, const cicada::runtime::TrackingPair& pair) {
  using namespace cicada::runtime;
  TrackingMetrics probe(pair);
  StepObserver::ScalarTracking fused;
  probe.FusedScalarTracking(&fused);
  const std::string dir = (std::filesystem::temp_directory_path() / "cicada-bench-kernels").string();
  g.UseLoopKernel(LoopKernel::Compile(g.LoopKernelFor(&fused), dir));
}

// r(k), u(k) = PID(r - y), y(k+1) by eq. (176), SAE over k = 1..K.
inline double InlineLoop() {
  cicada::numerics::PidVelocity pid(cicada::numerics::PidGains{kKp, kKi, kKd, kN, kDt}, -5.0, 5.0);
  pid.Reset(0.0);
  double y = 0, y1 = 0, y2 = 0, u1 = 0, u2 = 0, u3 = 0, sae = 0;
  volatile double sink = 0;        // keeps the sine block's derivatives alive, as its outputs are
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
    pid.Step(r - y);  // ...and its update, as the plugin does
    u3 = u2; u2 = u1; u1 = u;
    y2 = y1; y1 = y;
    y = 0.72 * y1 + 0.025 * y2 * u1 + 0.01 * u2 * u2 + 0.2 * u3;
  }
  (void)sink;
  return sae;
}

inline double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace quickstart
