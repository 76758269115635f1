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
  const double tp = quickstart::Median(t_plugin), tb = quickstart::Median(t_bare), ti = quickstart::Median(t_inline);
  std::printf("closed loop, %ld steps (sine -> PID -> NARX, SAE every step), median of %d:\n", kSteps, reps);
  std::printf("  through plugins : %8.2f ms  (%6.1f ns/step)  SAE %.12g\n", tp * 1e3, tp / kSteps * 1e9, sae_plugin);
  std::printf("  (no observer)   : %8.2f ms  (%6.1f ns/step)\n", tb * 1e3, tb / kSteps * 1e9);
  std::printf("  inline C++      : %8.2f ms  (%6.1f ns/step)  SAE %.12g\n", ti * 1e3, ti / kSteps * 1e9, sae_inline);
  std::printf("  ratio plugins/inline: %.3f (target <= 1.5); median of the per-repetition ratios %.3f\n", tp / ti,
              quickstart::Median(paired));
  if (std::fabs(sae_plugin - sae_inline) > 1e-9 * std::fabs(sae_inline)) {
    std::printf("  MISMATCH: the two loops compute different SAE\n");
    return 1;
  }
  return 0;
}
