// Speed of the BSM1 plant (issue 14, part 5: "the 14-day dry-weather open-loop simulation
// <= 0.4 s on one core"; bsm2-python, LSODA with 15-min steps, takes 4.0 s here).
//
// Runs configs/bsm1_open_loop_dry.json through the runtime (table_source -> bsm1, CVODE BDF,
// 1344 major steps of 15 min, nothing logged) repeatedly on one thread and prints the median
// wall time, the right-hand-side evaluations per run and the final S_NH of reactor 5 (so that a
// faster setting that changes the answer shows), for CVODE's dense and sparse (KLU, coloured
// Jacobian) linear solvers, runs alternating in one process. Extra arguments are --set overrides, e.g.
//   bench_bsm1 11 simulation.rtol=1e-5 simulation.atol=1e-4
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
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

namespace {
// One linear solver's graph and its per-run figures.
struct Variant {
  std::string solver;
  std::unique_ptr<Experiment> e;
  std::unique_ptr<GraphInstance> g;
  std::vector<double> wall, cpu;
  double snh = 0;
  long rhs = 0;
};

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// One run; the first (warm-up, logged) gives S_NH and is not timed.
bool RunOnce(Variant& v, bool first) {
  TimeSeries ts(v.e->plan, {"plant.sensors"});
  const long before = v.g->rhs_evaluations();
  const auto a = Clock::now();
  const double c0 = ThreadCpu();
  const Outcome o = v.g->Run(first ? &ts : nullptr);
  const double c1 = ThreadCpu();
  const auto b = Clock::now();
  if (o.reason != Outcome::Completed) {
    std::fprintf(stderr, "simulation (%s) did not complete: %s\n", v.solver.c_str(), o.message.c_str());
    return false;
  }
  if (first) v.snh = ts.Column("plant.sensors[0]").back();
  else v.wall.push_back(std::chrono::duration<double>(b - a).count()), v.cpu.push_back(c1 - c0);
  v.rhs = v.g->rhs_evaluations() - before;
  return true;
}
}  // namespace

// The dense and the sparse linear solver in one process, runs alternating, medians reported.
int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::atoi(argv[1]) : 11;
  const std::string root = CICADA_SOURCE_DIR;
  PluginRegistry registry;
  std::vector<Variant> vs(2);
  vs[0].solver = "dense", vs[1].solver = "sparse";
  for (Variant& v : vs) {
    RunOptions ro;
    ro.quiet = true;
    ro.overrides = {"simulation.log=[\"plant.sensors\"]", "simulation.linear_solver=\"" + v.solver + "\"",
                    "components.influent.params.file=\"" + root + "/configs/data/bsm1/dryinfluent.csv\""};
    for (int i = 2; i < argc; ++i) ro.overrides.push_back(argv[i]);
    v.e = std::make_unique<Experiment>(LoadExperiment(root + "/configs/bsm1_open_loop_dry.json", ro, registry));
    v.g = std::make_unique<GraphInstance>(v.e->plan);
  }
  for (int r = 0; r < reps; ++r)
    for (Variant& v : vs)
      if (!RunOnce(v, r == 0)) return 1;
  const Plan& p = vs[0].e->plan;
  std::printf("BSM1 open loop, 14 d dry weather, %ld steps, integrator %s, rtol %g, atol %g, one thread\n", p.steps,
              p.integrator.c_str(), p.rtol, p.atol);
  for (Variant& v : vs) {
    const double med = Median(v.wall), med_cpu = Median(v.cpu);
    std::printf("  %-6s (%s): median of %zu : %8.1f ms wall, %8.1f ms CPU   (target <= 400 ms; bsm2-python 4.0 s)\n",
                v.solver.c_str(), v.g->linear_solver().c_str(), v.wall.size(), med * 1e3, med_cpu * 1e3);
    std::printf("          rhs evaluations per run: %ld   S_NH in reactor 5 at 14 d: %.9g g N/m3\n", v.rhs, v.snh);
  }
  return 0;
}
