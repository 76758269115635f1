// Speed of the BSM1 plant (issue 14, part 5: "the 14-day dry-weather open-loop simulation
// <= 0.4 s on one core"; bsm2-python, LSODA with 15-min steps, takes 4.0 s here).
//
// Runs configs/bsm1_open_loop_dry.json through the runtime (table_source -> bsm1, CVODE BDF,
// 1344 major steps of 15 min, nothing logged) repeatedly on one thread and prints the median
// wall time, the right-hand-side evaluations per run and the final S_NH of reactor 5 (so that a
// faster setting that changes the answer shows). Extra arguments are --set overrides, e.g.
//   bench_bsm1 11 simulation.rtol=1e-5 simulation.atol=1e-4
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <time.h>

#include "cicada/runtime/experiment.hpp"
#include "cicada/runtime/graph_instance.hpp"
#include "cicada/runtime/time_series.hpp"

using namespace cicada::runtime;
using Clock = std::chrono::steady_clock;

// CPU time of this thread [s]: on a shared machine the wall time also counts other processes.
static double ThreadCpu() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::atoi(argv[1]) : 11;
  const std::string root = CICADA_SOURCE_DIR;
  RunOptions ro;
  ro.quiet = true;
  ro.overrides = {"simulation.log=[\"plant.sensors\"]",
                  "components.influent.params.file=\"" + root + "/configs/data/bsm1/dryinfluent.csv\""};
  for (int i = 2; i < argc; ++i) ro.overrides.push_back(argv[i]);
  PluginRegistry registry;
  Experiment e = LoadExperiment(root + "/configs/bsm1_open_loop_dry.json", ro, registry);
  GraphInstance g(e.plan);
  std::vector<double> times, cpu;
  double snh = 0;
  long rhs = 0;
  for (int r = 0; r < reps; ++r) {
    TimeSeries ts(e.plan, {"plant.sensors"});
    const long before = g.rhs_evaluations();
    const auto a = Clock::now();
    const double c0 = ThreadCpu();
    const Outcome o = g.Run(r == 0 ? &ts : nullptr);
    const double c1 = ThreadCpu();
    const auto b = Clock::now();
    if (o.reason != Outcome::Completed) {
      std::fprintf(stderr, "simulation did not complete: %s\n", o.message.c_str());
      return 1;
    }
    if (r == 0) snh = ts.Column("plant.sensors[0]").back();
    else times.push_back(std::chrono::duration<double>(b - a).count()), cpu.push_back(c1 - c0);
    rhs = g.rhs_evaluations() - before;
  }
  std::sort(times.begin(), times.end());
  std::sort(cpu.begin(), cpu.end());
  const double med = times.empty() ? 0 : times[times.size() / 2];
  const double med_cpu = cpu.empty() ? 0 : cpu[cpu.size() / 2];
  std::printf("BSM1 open loop, 14 d dry weather, %ld steps, integrator %s, rtol %g, atol %g, one thread\n",
              e.plan.steps, e.plan.integrator.c_str(), e.plan.rtol, e.plan.atol);
  std::printf("  median of %zu : %8.1f ms wall, %8.1f ms CPU   (target <= 400 ms; bsm2-python 4.0 s)\n",
              times.size(), med * 1e3, med_cpu * 1e3);
  std::printf("  rhs evaluations per run: %ld   (%.2f us each, all included)\n", rhs, med * 1e6 / std::max(rhs, 1L));
  std::printf("  S_NH in reactor 5 at 14 d: %.9g g N/m3\n", snh);
  return 0;
}
