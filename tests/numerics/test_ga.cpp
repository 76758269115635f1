// The genetic algorithm kernel driven ask/tell, as the ga plugin drives it.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>
#include <vector>

#include "cicada/numerics/optimization/genetic_algorithm.hpp"
#include "cicada/numerics/optimization/test_functions.hpp"

using cicada::numerics::GaOptions;
using cicada::numerics::GaSelection;
using cicada::numerics::GeneticAlgorithm;
using cicada::numerics::SearchBox;
using cicada::numerics::StopReason;

namespace {

using GaObjective = std::function<double(const Eigen::VectorXd&)>;

double GaSphere(const Eigen::VectorXd& x) { return cicada::numerics::Sphere(x); }
double GaRastrigin(const Eigen::VectorXd& x) { return cicada::numerics::Rastrigin(x); }

SearchBox GaBox(int n, double lo, double hi) {
  return {Eigen::VectorXd::Constant(n, lo), Eigen::VectorXd::Constant(n, hi), {}};
}

// Drives the GA to its end; every candidate handed out goes through `check` first. Returns the
// number of objective calls.
int64_t GaRun(GeneticAlgorithm& ga, const GaObjective& f,
              const std::function<void(const Eigen::VectorXd&)>& check = nullptr) {
  int64_t calls = 0;
  while (!ga.done()) {
    const int k = ga.batch_size();
    REQUIRE(k > 0);
    Eigen::VectorXd fit(k);
    for (int i = 0; i < k; ++i) {
      Eigen::VectorXd x = ga.candidates().row(i).transpose();
      if (check) check(x);
      fit[i] = f(x);
      ++calls;
    }
    ga.Tell(fit);
  }
  CHECK(ga.batch_size() == 0);
  return calls;
}

bool GaSameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Best of n uniform random points (a GA's initial population is uniform on the grid): the
// baseline a GA with the same budget must beat.
double RandomSearch(int dim, double lo, double hi, int64_t n, uint64_t seed, const GaObjective& f) {
  GaOptions o;
  o.population_size = static_cast<int>(n);
  o.elite_count = 0;
  o.max_generations = 1;
  GeneticAlgorithm ga(GaBox(dim, lo, hi), o, seed);
  GaRun(ga, f);
  return ga.best_fitness();
}

}  // namespace

TEST_CASE("ga: defaults follow MATLAB's ga") {
  const GaOptions o;
  GeneticAlgorithm ga(GaBox(3, -1, 1), o, 1);
  CHECK(ga.population_size() == 50);
  CHECK(ga.elite_count() == 3);  // ceil(0.05 * 50)
  CHECK(o.crossover_fraction == 0.8);
  CHECK(o.selection == GaSelection::StochasticUniform);
  CHECK(o.mutation_scale == 1.0);
  CHECK(o.mutation_shrink == 1.0);
  CHECK(ga.bits(0) == 20);
  CHECK(ga.chromosome_bits() == 60);
  CHECK(ga.batch_size() == 50);
  CHECK(ga.planned_generations() == 100);
}

TEST_CASE("ga: 10-D sphere improves by orders of magnitude on every seed") {
  // A uniform random point of [-5.12, 5.12]^10 has f ~ 87 on average; the best of the same
  // budget of random points ~ 15.
  double worst = 0, sum = 0;
  const int seeds = 8;
  for (int seed = 0; seed < seeds; ++seed) {
    GeneticAlgorithm ga(GaBox(10, -5.12, 5.12), GaOptions{}, seed);
    const int64_t calls = GaRun(ga, GaSphere);
    CHECK(calls == 50 + 99 * 47);
    CHECK(ga.stop_reason() == StopReason::Generations);
    CHECK(ga.best_fitness() == GaSphere(ga.best_position()));
    CHECK(ga.best_fitness() < RandomSearch(10, -5.12, 5.12, calls, seed, GaSphere) / 50);
    worst = std::max(worst, ga.best_fitness());
    sum += ga.best_fitness();
  }
  CHECK(worst < 0.5);         // measured: worst 0.40, mean 0.061 over seeds 0..39
  CHECK(sum / seeds < 0.15);  // measured: 0.048 over seeds 0..7
}

TEST_CASE("ga: longer runs keep improving on the sphere") {
  double worst = 0;
  for (int seed = 0; seed < 4; ++seed) {
    GaOptions o;
    o.max_generations = 200;
    GeneticAlgorithm ga(GaBox(10, -5.12, 5.12), o, seed);
    GaRun(ga, GaSphere);
    worst = std::max(worst, ga.best_fitness());
  }
  CHECK(worst < 0.03);  // measured: worst 0.0083 over seeds 0..19
}

TEST_CASE("ga: 5-D Rastrigin beats random search of the same budget on every seed") {
  // Random points of [-5.12, 5.12]^5 average f ~ 95; the best of 4703 of them ~ 20.
  double worst = 0, sum = 0;
  const int seeds = 8;
  for (int seed = 0; seed < seeds; ++seed) {
    GeneticAlgorithm ga(GaBox(5, -5.12, 5.12), GaOptions{}, seed);
    const int64_t calls = GaRun(ga, GaRastrigin);
    const double random = RandomSearch(5, -5.12, 5.12, calls, seed, GaRastrigin);
    CHECK(ga.best_fitness() < random / 2);
    worst = std::max(worst, ga.best_fitness());
    sum += ga.best_fitness();
  }
  CHECK(worst < 12);         // measured: worst 9.97, mean 3.96 over seeds 0..39
  CHECK(sum / seeds < 6.0);  // measured: 3.91 over seeds 0..7
}

TEST_CASE("ga: tournament selection is another search that also improves") {
  GaOptions o;
  o.selection = GaSelection::Tournament;
  GeneticAlgorithm t(GaBox(10, -5.12, 5.12), o, 2);
  GeneticAlgorithm s(GaBox(10, -5.12, 5.12), GaOptions{}, 2);
  GaRun(t, GaSphere);
  GaRun(s, GaSphere);
  CHECK(t.best_fitness() < 5);  // measured 1.84 (mean 1.77 over seeds 0..39)
  CHECK(t.best_fitness() != s.best_fitness());
}

TEST_CASE("ga: the history records every generation, and elitism never loses the best") {
  GaOptions o;
  o.population_size = 12;
  o.elite_count = 2;
  o.max_generations = 30;
  GeneticAlgorithm ga(GaBox(4, -3, 3), o, 5);
  int told = 0;
  while (!ga.done()) {
    // The rows of the current population that must survive: its 2 best.
    std::vector<std::pair<double, Eigen::VectorXd>> elite;
    if (ga.generation() > 0) {
      std::vector<int> order(ga.population_fitness().size());
      for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
      std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
        return ga.population_fitness()[a] < ga.population_fitness()[b];
      });
      for (int e = 0; e < 2; ++e)
        elite.emplace_back(ga.population_fitness()[order[e]], ga.population().row(order[e]).transpose());
    }
    const double best_before = ga.best_fitness();
    Eigen::VectorXd f(ga.batch_size());
    CHECK(f.size() == (ga.generation() == 0 ? 12 : 10));
    for (int i = 0; i < f.size(); ++i) f[i] = GaRastrigin(ga.candidates().row(i).transpose());
    ga.Tell(f);
    ++told;
    CHECK(ga.best_fitness() <= best_before);
    CHECK(ga.population_fitness().minCoeff() == ga.best_fitness());  // the best is in the population
    CHECK(ga.population().rows() == 12);
    for (size_t e = 0; e < elite.size(); ++e) {  // rows 0, 1: the elite, carried over unchanged
      CHECK(ga.population_fitness()[static_cast<Eigen::Index>(e)] == elite[e].first);
      CHECK(ga.population().row(static_cast<Eigen::Index>(e)).transpose() == elite[e].second);
    }
  }
  const auto& h = ga.history();
  REQUIRE(h.size() == 30);
  CHECK(told == 30);
  for (size_t g = 0; g < h.size(); ++g) {
    CHECK(h[g].generation == static_cast<int>(g));
    CHECK(h[g].evaluations == static_cast<int64_t>(12 + 10 * g));
    CHECK(h[g].mean >= h[g].best);
    if (g > 0) CHECK(h[g].best <= h[g - 1].best);
  }
  CHECK(h.back().best == ga.best_fitness());
  CHECK(ga.evaluations() == 12 + 29 * 10);
}

TEST_CASE("ga: the mutation's sigma shrinks linearly over the planned generations") {
  GaOptions o;
  o.max_generations = 20;
  o.mutation_scale = 0.5;
  o.mutation_shrink = 0.75;
  GeneticAlgorithm ga(GaBox(2, -1, 1), o, 9);
  GaRun(ga, GaSphere);
  const auto& h = ga.history();
  REQUIRE(h.size() == 20);
  CHECK(h[0].sigma_scale == 0);  // the initial population is not bred
  for (int g = 1; g < 20; ++g)
    CHECK(h[g].sigma_scale == doctest::Approx(0.5 * (1 - 0.75 * g / 20.0)));

  // With only a budget, the plan is the generations it allows: 50 + 6 * 47 = 332 <= 333.
  GaOptions b;
  b.max_generations = 0;
  b.max_evaluations = 333;
  CHECK(GeneticAlgorithm(GaBox(2, -1, 1), b, 1).planned_generations() == 8);
  b.max_evaluations = 0;  // no plan: sigma stays at scale
  b.stall_generations = 3;
  CHECK(GeneticAlgorithm(GaBox(2, -1, 1), b, 1).planned_generations() == 0);
}

TEST_CASE("ga: same seed gives a bit-identical run, another seed a different one") {
  auto run = [](uint64_t seed, GaSelection sel) {
    GaOptions o;
    o.selection = sel;
    o.max_generations = 30;
    SearchBox box = GaBox(4, -3, 3);
    box.is_integer = {false, true, false, false};
    auto ga = std::make_unique<GeneticAlgorithm>(box, o, seed);
    GaRun(*ga, GaRastrigin);
    return ga;
  };
  for (GaSelection sel : {GaSelection::StochasticUniform, GaSelection::Tournament}) {
    auto a = run(42, sel), b = run(42, sel), c = run(43, sel);
    CHECK(GaSameBits(a->best_fitness(), b->best_fitness()));
    for (int j = 0; j < 4; ++j) CHECK(GaSameBits(a->best_position()[j], b->best_position()[j]));
    REQUIRE(a->history().size() == b->history().size());
    for (size_t g = 0; g < a->history().size(); ++g) {
      CHECK(GaSameBits(a->history()[g].best, b->history()[g].best));
      CHECK(GaSameBits(a->history()[g].mean, b->history()[g].mean));
    }
    CHECK(a->population() == b->population());
    CHECK(a->best_position() != c->best_position());
  }
}

TEST_CASE("ga: real codes decode onto a grid that holds both bounds") {
  GaOptions o;
  o.bits_per_variable = 8;
  SearchBox box{Eigen::Vector3d(-1.3, 2.0, 0.1), Eigen::Vector3d(0.7, 2.0, 0.1 + 1e-9), {}};
  GeneticAlgorithm ga(box, o, 1);
  CHECK(ga.bits(0) == 8);
  CHECK(ga.bits(1) == 0);  // a fixed variable needs no bits
  CHECK(ga.bits(2) == 8);
  CHECK(ga.Decode(0, 0) == -1.3);
  CHECK(ga.Decode(0, 255) == 0.7);
  CHECK(ga.Decode(1, 0) == 2.0);
  for (uint64_t k = 0; k < 256; ++k) {
    const double x = ga.Decode(0, k);
    CHECK(x == doctest::Approx(-1.3 + 2.0 * static_cast<double>(k) / 255).epsilon(1e-12));
    CHECK(ga.Encode(0, x) == k);
  }
  CHECK(ga.Encode(0, -5) == 0);     // clamped
  CHECK(ga.Encode(0, 5) == 255);
  CHECK(ga.Encode(0, -1.3 + 2.0 / 255 * 0.49) == 0);  // nearest grid point
  CHECK(ga.Encode(0, -1.3 + 2.0 / 255 * 0.51) == 1);
}

TEST_CASE("ga: integer variables are exact: every whole number, and nothing else") {
  SearchBox box{Eigen::Vector3d(-2.5, 0, 7), Eigen::Vector3d(4.2, 1, 7), {true, true, true}};
  GeneticAlgorithm ga(box, GaOptions{}, 1);
  // -2..4: 7 values, ceil(log2 7) + 4 = 7 bits; 0..1: 1 + 4 bits; {7}: none.
  CHECK(ga.bits(0) == 7);
  CHECK(ga.bits(1) == 5);
  CHECK(ga.bits(2) == 0);
  std::map<double, int> codes_per_value;
  for (uint64_t k = 0; k < 128; ++k) ++codes_per_value[ga.Decode(0, k)];
  REQUIRE(codes_per_value.size() == 7);
  CHECK(codes_per_value.begin()->first == -2);
  CHECK(codes_per_value.rbegin()->first == 4);
  for (const auto& [v, count] : codes_per_value) {
    CHECK(v == std::round(v));
    CHECK((count == 18 || count == 19));  // 128 / 7: within 1/16 of uniform
    CHECK(ga.Decode(0, ga.Encode(0, v)) == v);
  }
  CHECK(ga.Decode(0, ga.Encode(0, 1.4)) == 1);  // nearest whole number
  CHECK(ga.Decode(0, ga.Encode(0, 9)) == 4);    // clamped
  CHECK(ga.Decode(2, 0) == 7);
}

TEST_CASE("ga: candidates stay inside the bounds, integers are whole numbers") {
  // The optimum of this shifted sphere lies outside the box, so the search presses on the walls.
  SearchBox box{Eigen::Vector4d(-1, 2, -10, -3.5), Eigen::Vector4d(1, 3, -9, 3.5),
                {false, false, true, true}};
  GaOptions o;
  o.mutation_scale = 3;  // wild mutations: most of them would leave the box before clamping
  o.max_generations = 40;
  GeneticAlgorithm ga(box, o, 11);
  int64_t outside = 0, fractional = 0;
  int64_t lower_hits = 0;
  GaRun(ga, [](const Eigen::VectorXd& x) { return (x - Eigen::Vector4d(-5, 0, -20, 0.3)).squaredNorm(); },
        [&](const Eigen::VectorXd& x) {
          for (int j = 0; j < 4; ++j) {
            outside += x[j] < box.lower[j] || x[j] > box.upper[j];
            if (box.is_integer[j]) fractional += x[j] != std::round(x[j]);
          }
          lower_hits += x[0] == -1;
        });
  CHECK(outside == 0);
  CHECK(fractional == 0);
  CHECK(lower_hits > 0);  // the bounds themselves are reachable
  CHECK(ga.best_position()[0] == -1);
  CHECK(ga.best_position()[1] == 2);
  CHECK(ga.best_position()[2] == -10);
  CHECK(ga.best_position()[3] == 0);
}

TEST_CASE("ga: the evaluation budget is met exactly, cutting the last generation short") {
  for (int64_t budget : {1, 37, 50, 51, 333, 2000}) {
    GaOptions o;
    o.max_generations = 0;
    o.max_evaluations = budget;
    GeneticAlgorithm ga(GaBox(3, -1, 1), o, 3);
    const int64_t calls = GaRun(ga, GaSphere);
    CAPTURE(budget);
    CHECK(calls == budget);
    CHECK(ga.evaluations() == budget);
    CHECK(ga.stop_reason() == StopReason::Budget);
    CHECK(ga.history().back().evaluations == budget);
  }
  // The budget wins over a generation limit it cuts short, and vice versa.
  GaOptions o;
  o.max_generations = 3;  // 50 + 2 * 47 = 144 < 1000
  o.max_evaluations = 1000;
  GeneticAlgorithm ga(GaBox(3, -1, 1), o, 3);
  CHECK(GaRun(ga, GaSphere) == 144);
  CHECK(ga.stop_reason() == StopReason::Generations);
}

TEST_CASE("ga: a flat objective stops on stall") {
  GaOptions o;
  o.max_generations = 0;
  o.stall_generations = 5;
  GeneticAlgorithm ga(GaBox(3, -1, 1), o, 4);
  GaRun(ga, [](const Eigen::VectorXd&) { return 1.0; });
  CHECK(ga.stop_reason() == StopReason::Stall);
  CHECK(ga.generation() == 6);  // the initial generation, then 5 without improvement
}

TEST_CASE("ga: non-finite fitness counts as worst") {
  GaOptions o;
  o.max_generations = 60;
  GeneticAlgorithm ga(GaBox(2, -2, 2), o, 8);
  // Everything right of x0 = 0.5 "fails": the optimum at x0 = 1.5 is out of reach.
  GaRun(ga, [](const Eigen::VectorXd& x) {
    return x[0] > 0.5 ? std::numeric_limits<double>::quiet_NaN()
                      : std::pow(x[0] - 1.5, 2) + x[1] * x[1];
  });
  CHECK(ga.best_position()[0] <= 0.5);
  CHECK(std::isfinite(ga.best_fitness()));
  CHECK(ga.best_fitness() < 1.2);  // the constrained optimum is 1.0, at (0.5, 0)
}

TEST_CASE("ga: scattered crossover only recombines the parents' bits") {
  // No mutation children: every bit of a child's code comes from one of the population's codes,
  // so a bit that is 0 (1) in every individual of the population stays 0 (1).
  GaOptions o;
  o.crossover_fraction = 1;
  o.population_size = 20;
  o.bits_per_variable = 12;
  o.max_generations = 5;
  GeneticAlgorithm ga(GaBox(3, 0, 1), o, 21);
  int checked = 0;
  while (!ga.done()) {
    if (ga.generation() > 0) {
      for (int j = 0; j < 3; ++j) {
        uint64_t any = 0, all = 0xFFF;
        for (Eigen::Index i = 0; i < ga.population().rows(); ++i) {
          const uint64_t c = ga.Encode(j, ga.population()(i, j));
          any |= c;
          all &= c;
        }
        for (int i = 0; i < ga.batch_size(); ++i) {
          const uint64_t c = ga.Encode(j, ga.candidates()(i, j));
          CHECK((c & ~any) == 0);
          CHECK((~c & all & 0xFFF) == 0);
          ++checked;
        }
      }
    }
    Eigen::VectorXd f(ga.batch_size());
    for (int i = 0; i < f.size(); ++i) f[i] = GaSphere(ga.candidates().row(i).transpose());
    ga.Tell(f);
  }
  CHECK(checked == 4 * 19 * 3);
}

TEST_CASE("ga: misuse is refused") {
  GaOptions o;
  CHECK_THROWS_AS(GeneticAlgorithm(GaBox(0, 0, 1), o, 0), std::invalid_argument);
  SearchBox unbounded = GaBox(2, 0, 1);
  unbounded.upper[1] = std::numeric_limits<double>::infinity();
  CHECK_THROWS_AS(GeneticAlgorithm(unbounded, o, 0), std::invalid_argument);
  CHECK_THROWS_AS(GeneticAlgorithm(GaBox(2, 1, 0), o, 0), std::invalid_argument);
  SearchBox no_whole{Eigen::VectorXd::Constant(1, 0.2), Eigen::VectorXd::Constant(1, 0.8), {true}};
  CHECK_THROWS_AS(GeneticAlgorithm(no_whole, o, 0), std::invalid_argument);
  auto refused = [](auto change) {
    GaOptions bad;
    change(bad);
    CHECK_THROWS_AS(GeneticAlgorithm(GaBox(2, 0, 1), bad, 0), std::invalid_argument);
  };
  refused([](GaOptions& b) { b.population_size = 1; });
  refused([](GaOptions& b) { b.elite_count = 50; });
  refused([](GaOptions& b) { b.elite_count = -2; });
  refused([](GaOptions& b) { b.crossover_fraction = 1.5; });
  refused([](GaOptions& b) { b.bits_per_variable = 0; });
  refused([](GaOptions& b) { b.bits_per_variable = 53; });
  refused([](GaOptions& b) { b.mutation_shrink = 2; });
  refused([](GaOptions& b) { b.mutation_scale = -1; });
  refused([](GaOptions& b) { b.tournament_size = 0; });

  o.max_generations = 1;
  GeneticAlgorithm ga(GaBox(2, 0, 1), o, 0);
  CHECK_THROWS_AS(ga.Tell(Eigen::VectorXd::Zero(3)), std::invalid_argument);
  ga.Tell(Eigen::VectorXd::Zero(50));
  CHECK(ga.done());
  CHECK_THROWS_AS(ga.Tell(Eigen::VectorXd::Zero(0)), std::logic_error);
}

TEST_CASE("ga: equal fitnesses keep the first candidate of the tie as the best") {
  GaOptions o;
  o.population_size = 8;
  o.max_generations = 6;
  GeneticAlgorithm ga(GaBox(3, -1, 1), o, 12);
  // Generation 0: candidates 2, 5 and 6 tie for the best; 2 is the first asked.
  const Eigen::VectorXd first = ga.candidates().row(2).transpose();
  Eigen::VectorXd f(8);
  f << 4, 3, 1, 2, 3, 1, 1, 9;
  ga.Tell(f);
  CHECK(ga.best_fitness() == 1);
  CHECK(ga.best_position() == first);
  // Every later child ties with the best: it stays.
  while (!ga.done()) ga.Tell(Eigen::VectorXd::Constant(ga.batch_size(), 1.0));
  CHECK(ga.best_fitness() == 1);
  CHECK(ga.best_position() == first);
}
