// Tuning speed-up with threads: the quick-start PSO tuning with a longer horizon (so each
// evaluation is a real simulation, 4000 steps), run with 1 and with 2 worker threads in the same
// process, `repeats` times, alternately (1 then 2, then 2 then 1, ...): one 0.15 s tune is too short
// to measure scaling on a shared machine, so the figures are medians over the repeats. Prints each
// repeat, the medians, the speed-up of the medians and the median of the per-repeat speed-ups, and
// whether every best fitness is bit-identical.
//   bench_tune_threads [out=/tmp/cicada-bench-threads] [repeats=5]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "cicada/runtime/experiment.hpp"

using namespace cicada::runtime;

namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  PluginRegistry registry;
  RunOptions ro;
  ro.quiet = true;
  // 4000 steps per flight, 40 particles x 25 generations = 1000 evaluations.
  ro.overrides = {"simulation.t_end=4000", "simulation.log=[]", "task.optimizer.params.swarm_size=40",
                  "task.optimizer.params.generations=25", "task.max_evaluations=1000"};
  const std::string config = std::string(CICADA_SOURCE_DIR) + "/configs/quickstart_narx_pid_pso.json";
  const std::string out = argc > 1 ? argv[1] : "/tmp/cicada-bench-threads";
  const int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 5;
  std::vector<double> wall[2], rate[2], speedup;
  double best0 = 0;
  bool identical = true;
  for (int r = 0; r < repeats; ++r) {
    double w[2] = {0, 0};
    for (int j = 0; j < 2; ++j) {
      const int i = r % 2 ? 1 - j : j;  // alternate which thread count goes first
      ro.threads = i + 1;
      Experiment e = LoadExperiment(config, ro, registry);
      Json m = RunExperiment(e, out + "-" + std::to_string(i + 1), ro);
      w[i] = m["wall_time_s"].get<double>();
      const double best = m["best_fitness"].get<double>();
      if (r == 0 && j == 0) best0 = best;
      identical = identical && std::memcmp(&best, &best0, sizeof best) == 0;
      wall[i].push_back(w[i]);
      rate[i].push_back(m["evaluations_per_second"].get<double>());
      std::printf("repeat %d, threads %d: %ld evaluations in %.3f s (%.0f evaluations/s), best fitness %.17g\n", r + 1,
                  i + 1, m["evaluations"].get<long>(), w[i], rate[i].back(), best);
    }
    speedup.push_back(w[0] / w[1]);
  }
  for (int i = 0; i < 2; ++i)
    std::printf("threads %d: median %.3f s (%.0f evaluations/s; range %.0f-%.0f) over %d repeats\n", i + 1,
                Median(wall[i]), Median(rate[i]), *std::min_element(rate[i].begin(), rate[i].end()),
                *std::max_element(rate[i].begin(), rate[i].end()), repeats);
  std::printf("speed-up 2 threads / 1 thread: %.3f of the medians, %.3f median per repeat (range %.3f-%.3f; target >= 1.8); "
              "best fitness bit-identical: %s\n",
              Median(wall[0]) / Median(wall[1]), Median(speedup), *std::min_element(speedup.begin(), speedup.end()),
              *std::max_element(speedup.begin(), speedup.end()), identical ? "yes" : "NO");
  return identical ? 0 : 1;
}
