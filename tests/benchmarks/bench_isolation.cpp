// The isolation mode's cost per evaluation (task.isolate, docs/experiments.md): the quick-start
// PSO tuning run in-process and isolated (each worker's evaluations in a child process), one
// after the other in this process, alternating, several rounds; prints the median wall time per
// evaluation of each, the ratio isolated / in-process, the overhead per evaluation in µs, and
// whether the best fitness is bit-identical. Two horizons: a short flight (the overhead shows)
// and the bench_tune_threads flight (~0.5 ms, a realistic evaluation).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "cicada/runtime/experiment.hpp"

using namespace cicada::runtime;

namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// One tune; returns the driver's wall time per evaluation [s] and the best fitness.
std::pair<double, double> Tune(PluginRegistry& registry, RunOptions ro, bool isolate, const std::string& out) {
  ro.isolate = isolate;
  const std::string config = std::string(CICADA_SOURCE_DIR) + "/configs/quickstart_narx_pid_pso.json";
  Experiment e = LoadExperiment(config, ro, registry);
  const Json m = RunExperiment(e, out, ro);
  return {m["wall_time_s"].get<double>() / m["evaluations"].get<double>(), m["best_fitness"].get<double>()};
}

bool Measure(PluginRegistry& registry, const char* label, const std::string& t_end, int threads, int rounds) {
  RunOptions ro;
  ro.quiet = true;
  ro.threads = threads;
  ro.overrides = {"simulation.t_end=" + t_end, "simulation.log=[]", "task.optimizer.params.swarm_size=40",
                  "task.optimizer.params.generations=25", "task.max_evaluations=1000"};
  std::vector<double> in, iso;
  bool identical = true;
  for (int r = 0; r < rounds; ++r) {
    const auto a = Tune(registry, ro, false, "/tmp/cicada-bench-isolation-in");
    const auto b = Tune(registry, ro, true, "/tmp/cicada-bench-isolation-iso");
    in.push_back(a.first), iso.push_back(b.first);
    identical = identical && std::memcmp(&a.second, &b.second, sizeof(double)) == 0;
  }
  const double mi = Median(in), ms = Median(iso);
  std::printf("%-34s threads %d: in-process %8.2f us/evaluation, isolated %8.2f us/evaluation, ratio %.3f, "
              "overhead %+.2f us/evaluation (medians of %d, alternating); best bit-identical: %s\n",
              label, threads, mi * 1e6, ms * 1e6, ms / mi, (ms - mi) * 1e6, rounds, identical ? "yes" : "NO");
  return identical;
}

// What a worker executable would pay at least per start, instead of a fork: loading and
// checking the experiment again (the plugins are already loaded here, so it is a lower bound).
void MeasureLoad(PluginRegistry& registry) {
  RunOptions ro;
  ro.quiet = true;
  const std::string config = std::string(CICADA_SOURCE_DIR) + "/configs/quickstart_narx_pid_pso.json";
  std::vector<double> t;
  for (int r = 0; r < 7; ++r) {
    const auto start = std::chrono::steady_clock::now();
    Experiment e = LoadExperiment(config, ro, registry);
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::printf("loading the quick start again (a worker executable's least start-up cost): %.2f ms (median of 7)\n",
              Median(t) * 1e3);
}

}  // namespace

int main() {
  PluginRegistry registry;
  MeasureLoad(registry);
  bool ok = true;
  ok &= Measure(registry, "short flight (40 steps)", "40", 1, 7);
  ok &= Measure(registry, "long flight (4000 steps)", "4000", 1, 5);
  ok &= Measure(registry, "long flight (4000 steps)", "4000", 2, 5);
  return ok ? 0 : 1;
}
