// What the plugin boundary costs: the quick-start closed loop (sine reference, PID, NARX plant,
// SAE accumulated every step) for 10^6 steps, once through the runtime and the plugins, once
// written inline in C++ doing the same component arithmetic (the sine block's r, rd and rdd; the
// PID's evaluate-then-commit; the NARX recurrence). The difference is what the runtime adds:
// C calls, input copies, divergence checks, the observer. The loop through plugins runs twice:
// with the runtime's generic loop, and with the loop kernel generated and compiled for this graph
// (docs/loop-kernels.md; the same calls, checks and sums, the same SAE to the last bit). Prints
// medians of 7 runs (or of the count given as the first argument) and the ratios.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "cicada/runtime/graph_builder.hpp"
#include "cicada/runtime/graph_instance.hpp"
#include "cicada/runtime/metrics.hpp"
#include "quickstart_loop.hpp"

using namespace cicada::runtime;
using Clock = std::chrono::steady_clock;

namespace {

using quickstart::InlineLoop;
using quickstart::kSteps;

}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::max(1, std::atoi(argv[1])) : 7;
  PluginRegistry registry;
  registry.LoadFolder(CICADA_PLUGIN_DIR);
  const Plan plan = quickstart::BuildPlan(registry);
  const TrackingPair pair = quickstart::Tracking(plan);
  GraphInstance g(plan);
  // The same graph with its loop kernel (compiled once, then found in the folder).
  GraphInstance gk(plan);
  quickstart::UseLoopKernel(gk, pair);

  // Per repetition: the loop through plugins with the SAE objective, the same loop without any
  // observer (what the objective costs), then the inline loop. The machine's speed drifts between
  // invocations (shared host), so the ratio of each repetition to its own inline run is reported
  // too.
  std::vector<double> t_plugin, t_bare, t_kernel, t_inline, paired, paired_kernel;
  double sae_plugin = 0, sae_kernel = 0, sae_inline = 0;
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
    TrackingMetrics mk(pair);
    a = Clock::now();
    Outcome ok = gk.Run(&mk);
    b = Clock::now();
    if (ok.reason != Outcome::Completed) {
      std::fprintf(stderr, "loop kernel did not complete: %s\n", ok.message.c_str());
      return 1;
    }
    sae_kernel = mk.sae_total();
    t_kernel.push_back(seconds(a, b));
    a = Clock::now();
    sae_inline = InlineLoop();
    b = Clock::now();
    t_inline.push_back(seconds(a, b));
    paired.push_back(t_plugin.back() / t_inline.back());
    paired_kernel.push_back(t_kernel.back() / t_inline.back());
  }
  const double tp = quickstart::Median(t_plugin), tb = quickstart::Median(t_bare), ti = quickstart::Median(t_inline);
  const double tk = quickstart::Median(t_kernel);
  std::printf("closed loop, %ld steps (sine -> PID -> NARX, SAE every step), median of %d:\n", kSteps, reps);
  std::printf("  through plugins : %8.2f ms  (%6.1f ns/step)  SAE %.12g\n", tp * 1e3, tp / kSteps * 1e9, sae_plugin);
  std::printf("  (no observer)   : %8.2f ms  (%6.1f ns/step)\n", tb * 1e3, tb / kSteps * 1e9);
  std::printf("  loop kernel     : %8.2f ms  (%6.1f ns/step)  SAE %.12g\n", tk * 1e3, tk / kSteps * 1e9, sae_kernel);
  std::printf("  inline C++      : %8.2f ms  (%6.1f ns/step)  SAE %.12g\n", ti * 1e3, ti / kSteps * 1e9, sae_inline);
  std::printf("  ratio plugins/inline, generic loop: %.3f; median of the per-repetition ratios %.3f\n", tp / ti,
              quickstart::Median(paired));
  std::printf("  ratio plugins/inline, loop kernel : %.3f (target <= 1.5); median of the per-repetition ratios %.3f\n",
              tk / ti, quickstart::Median(paired_kernel));
  if (std::fabs(sae_plugin - sae_inline) > 1e-9 * std::fabs(sae_inline)) {
    std::printf("  MISMATCH: the plugin and inline loops compute different SAE\n");
    return 1;
  }
  if (sae_kernel != sae_plugin) {
    std::printf("  MISMATCH: the loop kernel's SAE differs from the generic loop's\n");
    return 1;
  }
  return 0;
}
