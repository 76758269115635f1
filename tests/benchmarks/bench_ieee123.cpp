// One ORPF fitness evaluation on the IEEE 123 feeder (thesis 2.4.1): set the 40 tunables (q, apc
// of 20 PVs), one sweep power flow, the objective. Measured three ways, in one process, on one
// core: the numeric kernel alone (cicada::numerics::OrpfProblem::Evaluate), the same through the
// runtime and the plugin's C ABI (GraphInstance::SetTunables + Run with a final-value observer,
// what the tune task does per candidate), and the sweep alone at the flat, PV-less operating
// point (what the objective adds). Random candidates (fixed seed), scenario 1, VDM. Prints the
// median time per evaluation over repetitions of 2000 evaluations and the spread (min, max) of
// the repetition medians. Usage: bench_ieee123 [repetitions = 15]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <vector>

#include "cicada/numerics/systems/grid/orpf.hpp"
#include "cicada/runtime/graph_builder.hpp"
#include "cicada/runtime/graph_instance.hpp"

using namespace cicada::runtime;
namespace num = cicada::numerics;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int kEvals = 2000;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

class LastValue : public StepObserver {
 public:
  explicit LastValue(int offset) : offset_(offset) {}
  void OnStep(long, double, const double* s) override { value = s[offset_]; }
  double value = 0;

 private:
  int offset_;
};

void Report(const char* what, const std::vector<double>& per_eval) {
  const auto mm = std::minmax_element(per_eval.begin(), per_eval.end());
  std::printf("  %-34s median %7.2f us/eval   (repetitions: min %7.2f, max %7.2f)\n", what, Median(per_eval) * 1e6,
              *mm.first * 1e6, *mm.second * 1e6);
}

}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::max(1, std::atoi(argv[1])) : 15;
  PluginRegistry registry;
  registry.LoadFolder(CICADA_PLUGIN_DIR);
  const Json cfg = {{"components", {{"grid", {{"type", "ieee123_orpf"}, {"params", {{"scenario", 1}}}}}}},
                    {"simulation", {{"t_end", 1.0}, {"dt", 1.0}, {"log", Json::array()}}}};
  const JsonDocument doc = JsonDocument::Parse(cfg.dump(), "bench_ieee123");
  const Plan plan = GraphBuilder(doc, registry).Build();
  GraphInstance g(plan);
  if (plan.tunables.size() != 40) {
    std::fprintf(stderr, "expected 40 tunables, the plan has %zu\n", plan.tunables.size());
    return 1;
  }
  LastValue f(plan.signals.at("grid.f").offset);

  const std::string data = std::string(CICADA_PLUGIN_DIR) + "/../../../share/cicada/ieee123";
  auto feeder = std::make_shared<num::feeder::FeederData>(num::feeder::LoadFeeder(data));
  num::OrpfProblem problem(feeder, num::ScenarioSettings(*feeder, 1, num::OrpfObjective::Vdm));
  num::RadialPowerFlow sweep(num::BuildRadialNetwork(*feeder));
  std::vector<num::Complex> s0(feeder->buses.size()), y0(feeder->buses.size());
  for (size_t i = 0; i < s0.size(); ++i) s0[i] = feeder->buses[i].load;

  // The candidates: tunables in plan order (q[0..19], apc[0..19]).
  std::mt19937_64 rng(7);
  std::vector<double> x(static_cast<size_t>(kEvals) * 40);
  for (int e = 0; e < kEvals; ++e)
    for (int i = 0; i < 40; ++i) {
      const auto& t = plan.tunables[i];
      x[e * 40 + i] = std::uniform_real_distribution<double>(t.lo, t.hi)(rng);
    }

  std::vector<double> t_kernel, t_runtime, t_flow;
  double sum_kernel = 0, sum_runtime = 0;
  long sweeps = 0;
  for (int r = 0; r < reps; ++r) {
    auto a = Clock::now();
    sum_kernel = 0;
    for (int e = 0; e < kEvals; ++e) {
      const auto& ev = problem.Evaluate(&x[e * 40], &x[e * 40 + 20]);
      sum_kernel += ev.fitness;
      sweeps += ev.iterations;
    }
    auto b = Clock::now();
    sum_runtime = 0;
    for (int e = 0; e < kEvals; ++e) {
      g.SetTunables(&x[e * 40]);
      if (g.Run(&f).reason != Outcome::Completed) return std::fprintf(stderr, "a run did not complete\n"), 1;
      sum_runtime += f.value;
    }
    auto c = Clock::now();
    for (int e = 0; e < kEvals; ++e) sweep.Solve(1.0, s0, y0);
    auto d = Clock::now();
    t_kernel.push_back(std::chrono::duration<double>(b - a).count() / kEvals);
    t_runtime.push_back(std::chrono::duration<double>(c - b).count() / kEvals);
    t_flow.push_back(std::chrono::duration<double>(d - c).count() / kEvals);
  }
  std::printf("IEEE 123 ORPF, one fitness evaluation (40 tunables, sweep, VDM + penalty), %d repetitions x %d:\n",
              reps, kEvals);
  Report("kernel (OrpfProblem::Evaluate)", t_kernel);
  Report("through runtime + plugin ABI", t_runtime);
  Report("sweep alone, no PVs, flat start", t_flow);
  std::printf("  mean sweeps per evaluation %.2f; target <= 100 us per evaluation through the runtime\n",
              double(sweeps) / (double(reps) * kEvals));
  std::printf("  (issue 13: pandapower's Newton-Raphson took about 5-9 ms per power flow on this network)\n");
  if (std::fabs(sum_kernel - sum_runtime) > 1e-9 * std::fabs(sum_kernel)) {
    std::printf("  MISMATCH: kernel sum %.12g, runtime sum %.12g\n", sum_kernel, sum_runtime);
    return 1;
  }
  return 0;
}
