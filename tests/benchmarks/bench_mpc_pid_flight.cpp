// Speed of the MPC-PID quadrotor loop (issue: "one 80 s composite-trajectory MPC-PID flight
// evaluates in <= 40 ms median on one core; a full 400-generation two-swarm tuning run (20,000
// flights) takes <= 10 minutes on this 2-core machine").
//
// Part 1 flies configs/quadrotor_mpc_pid_composite.json (8000 steps of 0.01 s, RK4, controller
// every step) repeatedly on one thread, interleaved with the same flight under the PID cascade
// (the baseline: same plant, trajectory and integrator), and prints medians and their ratio.
// Part 2 runs configs/quadrotor_mpc_pid_spiral_tune_cpso.json (cooperative PSO with the thesis's
// Table 12 settings: 2 swarms x 25 particles x 400 generations = 20,000 flights) on 2 threads.
//
//   bench_mpc_pid_flight [repetitions=21] [tune_generations=400] [out_dir=/tmp/cicada-bench-mpc]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "cicada/runtime/experiment.hpp"
#include "cicada/runtime/graph_instance.hpp"

using namespace cicada::runtime;
using Clock = std::chrono::steady_clock;

namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct Flight {
  Experiment experiment;
  std::unique_ptr<GraphInstance> graph;
  double ste = 0.0;

  double Fly() {  // seconds
    TrackingMetrics m(experiment.task.tracking.at(0));
    const auto a = Clock::now();
    const Outcome o = graph->Run(&m);
    const auto b = Clock::now();
    if (o.reason != Outcome::Completed) {
      std::fprintf(stderr, "flight did not complete: %s\n", o.message.c_str());
      std::exit(1);
    }
    ste = m.ste();
    return std::chrono::duration<double>(b - a).count();
  }
};

Flight Load(const std::string& config, const std::vector<std::string>& overrides, PluginRegistry& reg) {
  RunOptions ro;
  ro.quiet = true;
  ro.overrides = overrides;
  Flight f{LoadExperiment(config, ro, reg), nullptr};
  f.graph = std::make_unique<GraphInstance>(f.experiment.plan);
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::atoi(argv[1]) : 21;
  const int generations = argc > 2 ? std::atoi(argv[2]) : 400;
  const std::string out = argc > 3 ? argv[3] : "/tmp/cicada-bench-mpc";
  const std::string dir = std::string(CICADA_SOURCE_DIR) + "/configs/";

  PluginRegistry registry;
  Flight mpc = Load(dir + "quadrotor_mpc_pid_composite.json", {"simulation.log=[]"}, registry);
  Flight pid = Load(dir + "quadrotor_pid_cascade_composite.json",
                    {"simulation.log=[]", "simulation.integrator=\"rk4\""}, registry);
  std::vector<double> t_mpc, t_pid;
  for (int r = 0; r < reps; ++r) {
    t_mpc.push_back(mpc.Fly());
    t_pid.push_back(pid.Fly());
  }
  const double tm = Median(t_mpc), tp = Median(t_pid);
  std::printf("80 s composite flight, 8000 steps of 0.01 s, RK4, one thread, median of %d:\n", reps);
  std::printf("  MPC-PID     : %7.2f ms  (STE %.6g)  target <= 40 ms\n", tm * 1e3, mpc.ste);
  std::printf("  PID cascade : %7.2f ms  (STE %.6g)  baseline\n", tp * 1e3, pid.ste);
  std::printf("  ratio MPC-PID / PID cascade: %.3f\n", tm / tp);

  if (generations <= 0) return tm <= 0.040 ? 0 : 1;
  RunOptions ro;
  ro.quiet = true;
  ro.threads = 2;
  ro.overrides = {"task.optimizer.params.generations=" + std::to_string(generations),
                  "task.max_evaluations=" + std::to_string(50 * generations)};
  Experiment e = LoadExperiment(dir + "quadrotor_mpc_pid_spiral_tune_cpso.json", ro, registry);
  const auto a = Clock::now();
  Json m = RunExperiment(e, out, ro);
  const double wall = std::chrono::duration<double>(Clock::now() - a).count();
  std::printf("CPSO tuning on the spiral, Table 12 settings, %d generations, 2 threads:\n", generations);
  std::printf("  %ld flights in %.1f s (%.0f flights/s), best fitness %.6g; target <= 600 s for 20,000\n",
              m["evaluations"].get<long>(), wall, m["evaluations"].get<long>() / wall,
              m["best_fitness"].get<double>());
  return tm <= 0.040 && (generations < 400 || wall <= 600.0) ? 0 : 1;
}
