// cicada's PSO side by side with pagmo2's pso_gen (Debian package libpagmo-dev; only this
// benchmark uses it, and it is built only when CMake finds pagmo).
//
// 1. Quality: sphere, rosenbrock, rastrigin, ackley, griewank at dim 10 on the bounds the
//    test_functions plugin declares; 20 runs each with distinct seeds. cicada runs a compare task
//    (one method, "pso") through the runtime, generated in-process into a temporary config file;
//    pagmo runs pso_gen variant 1 (canonical inertia weight, r1 and r2 drawn per dimension), gbest
//    topology, on a user-defined problem calling the same cicada::numerics functions. Settings
//    map one to one: swarm_size = population size, w = omega, c1 = eta1, c2 = eta2,
//    vmax_fraction = max_vel. The budget is pagmo's fevals counted by its problem (initial
//    population + every generation), and cicada's max_evaluations is set to that count.
// 2. Framework time per evaluation on sphere (the cheapest function): a large fixed number of
//    evaluations, single thread in both, median of several repetitions, nothing subtracted.
//    cicada: the tune loop (ask, per-candidate graph reset/set/init/run, tell), as measured by the
//    driver (metrics wall_time_s); pagmo: population construction + pso_gen::evolve.
//
// 3. Optional (4th argument blocks = B > 1): the whole 20-run comparison of part 1 repeated over B
//    independent seed blocks (block 0 = the seeds of part 1; block b: pagmo seeds 1000 + 17 (r + 20 b),
//    cicada master seed 11 + b), then per function: in how many blocks cicada's 20-run mean was <=
//    pagmo's (and a two-sided sign test on that count), pooled mean +- std, medians, median of
//    log10(best) and Welch p over all 20 B runs. If the two are the same algorithm (they differ only
//    in their random number generators and the tie rule of the best updates, docs/performance.md),
//    the block verdicts split about evenly and the pooled figures agree.
//
// Prints honest verdicts: where cicada is worse on the mean, or slower than 1.2x pagmo, it says so.
// Exit code: 0 when cicada is not worse on the mean (block 0 when B = 1, the pooled mean when B > 1)
// on any function and the time ratio is within 1.2; 1 otherwise.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include <pagmo/algorithm.hpp>
#include <pagmo/config.hpp>
#include <pagmo/algorithms/pso_gen.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/types.hpp>

#include "cicada/numerics/optimization/statistics.hpp"
#include "cicada/numerics/optimization/test_functions.hpp"
#include "cicada/runtime/experiment.hpp"

using namespace cicada::runtime;
namespace num = cicada::numerics;

namespace {

constexpr int kDim = 10;
constexpr int kSwarm = 40;
constexpr unsigned kPagmoGenerations = 249;  // + the initial population = 250 generations
constexpr int kRuns = 20;
constexpr double kW = 0.7298, kC = 1.49618, kVmax = 0.2;

struct Function {
  const char* name;
  double bound;  // the plugin's bounds: [-bound, bound]^dim
  double (*f)(const num::VectorRef&);
};

const Function kFunctions[] = {{"sphere", 5.12, num::Sphere},
                               {"rosenbrock", 2.048, num::Rosenbrock},
                               {"rastrigin", 5.12, num::Rastrigin},
                               {"ackley", 32.768, num::Ackley},
                               {"griewank", 600.0, num::Griewank}};

// pagmo user-defined problem over the same function implementation cicada's plugin calls.
struct PagmoProblem {
  const Function* fn = nullptr;
  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    return {fn->f(Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size())))};
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    return {pagmo::vector_double(kDim, -fn->bound), pagmo::vector_double(kDim, fn->bound)};
  }
  std::string get_name() const { return fn->name; }
};

pagmo::algorithm MakePso(unsigned generations, unsigned seed) {
  // variant 1 = canonical inertia weight, per-dimension r1, r2; neighb_type 1 = gbest.
  return pagmo::algorithm{pagmo::pso_gen(generations, kW, kC, kC, kVmax, 1u, 1u, 4u, false, seed)};
}

struct PagmoRun {
  double best;
  unsigned long long fevals;
  double seconds;
};

PagmoRun RunPagmo(const Function& fn, unsigned generations, unsigned seed) {
  const auto t0 = std::chrono::steady_clock::now();
  pagmo::population pop{pagmo::problem{PagmoProblem{&fn}}, static_cast<pagmo::population::size_type>(kSwarm), seed};
  pagmo::algorithm algo = MakePso(generations, seed + 7919u);
  pop = algo.evolve(pop);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return {pop.champion_f()[0], pop.get_problem().get_fevals(), s};
}

std::string Config(const std::string& fn, const std::string& kind, long budget, int generations, int runs,
                   unsigned long seed) {
  std::string opt = "{\"type\": \"pso\", \"params\": {\"swarm_size\": " + std::to_string(kSwarm) +
                    ", \"generations\": " + std::to_string(generations) + ", \"w\": 0.7298, \"c1\": 1.49618, "
                    "\"c2\": 1.49618, \"vmax_fraction\": 0.2, \"coefficients\": \"per_dimension\"}}";
  std::string task = "\"kind\": \"" + kind + "\", \"objective\": {\"signal\": \"f.f\"}, ";
  if (kind == "compare")
    task += "\"methods\": [{\"name\": \"PSO\", \"optimizer\": " + opt + "}], \"runs\": " + std::to_string(runs) + ", ";
  else
    task += "\"optimizer\": " + opt + ", ";
  task += "\"max_evaluations\": " + std::to_string(budget) + ", \"threads\": 1, \"seed\": " + std::to_string(seed);
  return "{\"name\": \"bench_pagmo_" + fn + "\", \"components\": {\"f\": {\"type\": \"" + fn +
         "\", \"params\": {\"dim\": " + std::to_string(kDim) + "}}}, \"simulation\": {\"t_end\": 1.0, \"dt\": 1.0, "
         "\"log\": [\"f.f\"]}, \"task\": {" + task + "}}\n";
}

std::string WriteTemp(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name + ".json";
  std::ofstream(path) << text;
  return path;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double MedianLog10(const std::vector<double>& v) {
  std::vector<double> l;
  for (double x : v) l.push_back(std::log10(x));  // -inf for an exact 0
  return Median(l);
}

// Two-sided sign test: P(a split at least as uneven as k of n under p = 1/2).
double SignTestP(int k, int n) {
  auto tail = [&](int lo, int hi) {
    double s = 0;
    for (int i = lo; i <= hi; ++i) s += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) -
                                                 n * std::log(2.0));
    return s;
  };
  return std::min(1.0, 2 * std::min(tail(0, k), tail(k, n)));
}

// One 20-run comparison on one function: pagmo's and cicada's best fitness per run.
struct Block {
  std::vector<double> cicada, pagmo;
  unsigned long long budget = 0;
  long max_evals_used = 0;
};

Block RunBlock(const Function& fn, int block, const std::string& tmp, const RunOptions& ro, PluginRegistry& registry) {
  Block bk;
  for (int r = 0; r < kRuns; ++r) {
    PagmoRun p = RunPagmo(fn, kPagmoGenerations, 1000u + 17u * static_cast<unsigned>(r + kRuns * block));
    bk.pagmo.push_back(p.best);
    if (r == 0) bk.budget = p.fevals;
    else if (p.fevals != bk.budget) std::printf("  note: pagmo run %d used %llu fevals\n", r, p.fevals);
  }
  // cicada: generations include the initial one, so swarm * generations >= budget; the budget caps it.
  const int gens = static_cast<int>((bk.budget + kSwarm - 1) / kSwarm);
  const std::string tag = std::string(fn.name) + (block ? "_b" + std::to_string(block) : std::string());
  const std::string path = WriteTemp(tmp, "compare_" + tag,
                                     Config(fn.name, "compare", static_cast<long>(bk.budget), gens, kRuns,
                                            11ul + static_cast<unsigned long>(block)));
  Experiment e = LoadExperiment(path, ro, registry);
  Json m = RunExperiment(e, tmp + "/out_compare_" + tag, ro);
  for (auto& pr : m["methods"][0]["runs"]) {
    bk.cicada.push_back(pr["best_fitness"].get<double>());
    bk.max_evals_used = std::max(bk.max_evals_used, pr["evaluations"].get<long>());
  }
  return bk;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string tmp = argc > 1 ? argv[1] : "/tmp/cicada-bench-pagmo";
  const long timing_evals = argc > 2 ? std::stol(argv[2]) : 200000;
  const int reps = argc > 3 ? std::stoi(argv[3]) : 5;
  const int blocks = argc > 4 ? std::max(1, std::stoi(argv[4])) : 1;
  std::system(("mkdir -p " + tmp).c_str());
  PluginRegistry registry;
  RunOptions ro;
  ro.quiet = true;
  ro.threads = 1;

  // ---- 1. quality at equal budgets ----
  std::printf("cicada pso vs pagmo pso_gen (pagmo %s), dim %d, swarm %d, w %.4f, c1 = c2 = %.5f, vmax %.1f of range,"
              " %d runs each\n", PAGMO_VERSION, kDim, kSwarm, kW, kC, kVmax, kRuns);
  std::printf("%-11s %-25s %-25s %8s %9s  %s\n", "function", "cicada mean +- std", "pagmo mean +- std", "budget",
              "p(Welch)", "verdict");
  int worse = 0;
  std::vector<Block> first;  // block 0 per function, reused by part 3
  for (const Function& fn : kFunctions) {
    first.push_back(RunBlock(fn, 0, tmp, ro, registry));
    const Block& bk = first.back();
    const std::vector<double>& cc = bk.cicada;
    const std::vector<double>& pg = bk.pagmo;
    const unsigned long long budget = bk.budget;
    const num::Summary sc = num::Summarise(cc), sp = num::Summarise(pg);
    const num::TTest t = num::WelchTTest(cc, pg);
    const bool not_worse = sc.mean <= sp.mean;
    if (!not_worse) ++worse;
    char a[64], b[64];
    std::snprintf(a, sizeof a, "%.3e +- %.2e", sc.mean, sc.std);
    std::snprintf(b, sizeof b, "%.3e +- %.2e", sp.mean, sp.std);
    std::printf("%-11s %-25s %-25s %8llu %9.3g  %s%s\n", fn.name, a, b, budget, t.valid ? t.p : 1.0,
                not_worse ? "cicada not worse" : "CICADA WORSE",
                !not_worse ? (t.valid && t.p < 0.05 ? " (significant)" : " (not significant at 5%)") : "");
    if (bk.max_evals_used != static_cast<long>(budget))
      std::printf("  note: cicada used %ld evaluations per run, budget %llu\n", bk.max_evals_used, budget);
    std::fflush(stdout);
  }

  // ---- 2. framework time per evaluation on sphere ----
  const Function& sphere = kFunctions[0];
  const int gens = static_cast<int>((timing_evals + kSwarm - 1) / kSwarm);
  const long evals = static_cast<long>(gens) * kSwarm;
  const std::string tune_path = WriteTemp(tmp, "tune_sphere", Config("sphere", "tune", evals, gens, 0, 5));
  Experiment te = LoadExperiment(tune_path, ro, registry);
  std::vector<double> cus, cus_total, pus;
  for (int i = 0; i < reps; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    Json m = RunExperiment(te, tmp + "/out_tune_sphere", ro);
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double n = m["evaluations"].get<double>();
    cus.push_back(1e6 * m["wall_time_s"].get<double>() / n);
    cus_total.push_back(1e6 * total / n);
    PagmoRun p = RunPagmo(sphere, static_cast<unsigned>(gens - 1), 42u + static_cast<unsigned>(i));
    pus.push_back(1e6 * p.seconds / static_cast<double>(p.fevals));
  }
  const double c = Median(cus), ct = Median(cus_total), p = Median(pus);
  std::printf("\nframework time per evaluation, sphere dim %d, %ld evaluations per repetition, median of %d, 1 thread:\n",
              kDim, evals, reps);
  std::printf("  cicada tune loop        %8.3f us/evaluation\n", c);
  std::printf("  cicada RunExperiment    %8.3f us/evaluation (whole task: load-free run + result files)\n", ct);
  std::printf("  pagmo pso_gen evolve    %8.3f us/evaluation\n", p);
  const double ratio = c / p;
  std::printf("  ratio cicada/pagmo      %8.3f (target <= 1.2): %s\n", ratio,
              ratio <= 1.2 ? "within target" : "CICADA SLOWER THAN TARGET");
  std::fflush(stdout);

  // ---- 3. (optional) the same comparison over independent seed blocks ----
  int worse_pooled = 0;
  if (blocks > 1) {
    std::printf("\n%d seed blocks of %d runs each (block 0 = the first table), %d runs per method and function:\n",
                blocks, kRuns, kRuns * blocks);
    std::printf("%-11s %-9s %-7s %-25s %-25s %-21s %-15s %9s  %s\n", "function", "blocks", "sign p",
                "cicada pooled mean +- std", "pagmo pooled mean +- std", "median cicada/pagmo",
                "med log10 c/p", "p(Welch)", "pooled verdict");
    for (size_t k = 0; k < std::size(kFunctions); ++k) {
      const Function& fn = kFunctions[k];
      std::vector<double> cc = first[k].cicada, pg = first[k].pagmo;
      int not_worse_blocks = 0;
      std::string ratios;
      auto count = [&](const Block& bk) {
        const double mc = num::Summarise(bk.cicada).mean, mp = num::Summarise(bk.pagmo).mean;
        not_worse_blocks += mc <= mp;
        char r[32];
        std::snprintf(r, sizeof r, " %.3g", mc / mp);
        ratios += r;
      };
      count(first[k]);
      for (int b = 1; b < blocks; ++b) {
        const Block bk = RunBlock(fn, b, tmp, ro, registry);
        if (bk.max_evals_used != static_cast<long>(bk.budget))
          std::printf("  note: block %d: cicada used %ld evaluations per run, budget %llu\n", b, bk.max_evals_used,
                      bk.budget);
        cc.insert(cc.end(), bk.cicada.begin(), bk.cicada.end());
        pg.insert(pg.end(), bk.pagmo.begin(), bk.pagmo.end());
        count(bk);
      }
      const num::Summary sc = num::Summarise(cc), sp = num::Summarise(pg);
      const num::TTest t = num::WelchTTest(cc, pg);
      const bool not_worse = sc.mean <= sp.mean;
      if (!not_worse) ++worse_pooled;
      char nb[16], a[64], b[64], md[64], ml[64];
      std::snprintf(nb, sizeof nb, "%d/%d", not_worse_blocks, blocks);
      std::snprintf(a, sizeof a, "%.3e +- %.2e", sc.mean, sc.std);
      std::snprintf(b, sizeof b, "%.3e +- %.2e", sp.mean, sp.std);
      std::snprintf(md, sizeof md, "%.3e %.3e", Median(cc), Median(pg));
      std::snprintf(ml, sizeof ml, "%.2f %.2f", MedianLog10(cc), MedianLog10(pg));
      std::printf("%-11s %-9s %-7.3g %-25s %-25s %-21s %-15s %9.3g  %s%s\n", fn.name, nb,
                  SignTestP(not_worse_blocks, blocks), a, b, md, ml, t.valid ? t.p : 1.0,
                  not_worse ? "cicada not worse" : "CICADA WORSE",
                  !not_worse ? (t.valid && t.p < 0.05 ? " (significant)" : " (not significant at 5%)") : "");
      std::printf("            20-run means cicada/pagmo per block:%s\n", ratios.c_str());
      std::fflush(stdout);
    }
  }

  std::printf("\nquality: %s; time: %s\n", worse ? "cicada worse on the mean for some functions" : "cicada not worse on any function",
              ratio <= 1.2 ? "within 1.2x" : "NOT within 1.2x");
  if (blocks > 1)
    std::printf("quality over %d seed blocks (pooled means, %d runs): %s\n", blocks, kRuns * blocks,
                worse_pooled ? "cicada worse on the pooled mean for some functions"
                             : "cicada not worse on any function");
  return ((blocks > 1 ? worse_pooled : worse) == 0 && ratio <= 1.2) ? 0 : 1;
}
