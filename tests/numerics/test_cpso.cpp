// The cooperative PSO driver (thesis section 2.4, Algorithm 1) and the inertia schedules, driven
// ask/tell as the cpso plugin drives them.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <numeric>
#include <random>
#include <stdexcept>
#include <vector>

#include <Eigen/Core>

#include "cicada/numerics/optimization/cpso.hpp"
#include "cicada/numerics/optimization/pso.hpp"

using cicada::numerics::AdaptiveInertia;
using cicada::numerics::CooperativeSwarm;
using cicada::numerics::CpsoMode;
using cicada::numerics::CpsoOptions;
using cicada::numerics::ExponentialInertia;
using cicada::numerics::InertiaSchedule;
using cicada::numerics::LinearInertia;
using cicada::numerics::ParticleSwarm;
using cicada::numerics::Partition;
using cicada::numerics::PsoOptions;
using cicada::numerics::SearchBox;
using cicada::numerics::StopReason;
using cicada::numerics::SwarmProgress;

namespace {

using Objective = std::function<double(const Eigen::VectorXd&)>;

SearchBox Box(int n, double lo, double hi) {
  return {Eigen::VectorXd::Constant(n, lo), Eigen::VectorXd::Constant(n, hi), {}};
}

// A partially separable test function: kGroups groups of kGroupDim variables, the groups
// interleaved (variable j belongs to group j % kGroups, so the structure is not "contiguous
// blocks"). Within a group, a rotated ill-conditioned ellipsoid (condition 1e4) plus a Rosenbrock
// chain, both about a shifted optimum; no term couples two groups. Minimum 0.
constexpr int kGroups = 4;
constexpr int kGroupDim = 5;
constexpr int kDim = kGroups * kGroupDim;

struct Grouped {
  std::vector<Eigen::MatrixXd> rotation;
  Eigen::VectorXd shift;
  std::vector<int> group_id;

  Grouped() : shift(kDim), group_id(kDim) {
    std::mt19937_64 rng(2024);
    std::normal_distribution<double> normal;  // only to build the fixed test function
    for (int g = 0; g < kGroups; ++g) {
      Eigen::MatrixXd a(kGroupDim, kGroupDim);
      for (int i = 0; i < kGroupDim; ++i)
        for (int j = 0; j < kGroupDim; ++j) a(i, j) = normal(rng);
      // Gram-Schmidt: the columns of a, made orthonormal, form the rotation.
      for (int c = 0; c < kGroupDim; ++c) {
        for (int b = 0; b < c; ++b) a.col(c) -= a.col(b).dot(a.col(c)) * a.col(b);
        a.col(c).normalize();
      }
      rotation.push_back(a);
    }
    for (int j = 0; j < kDim; ++j) {
      group_id[j] = j % kGroups;
      shift[j] = 0.7 * std::sin(1.3 * j + 0.4);
    }
  }

  double operator()(const Eigen::VectorXd& x) const {
    double f = 0;
    for (int g = 0; g < kGroups; ++g) {
      Eigen::VectorXd z(kGroupDim);
      for (int i = 0; i < kGroupDim; ++i) z[i] = x[g + kGroups * i] - shift[g + kGroups * i];
      const Eigen::VectorXd y = rotation[g] * z;
      for (int i = 0; i < kGroupDim; ++i) f += std::pow(1e4, double(i) / (kGroupDim - 1)) * y[i] * y[i];
      for (int i = 0; i + 1 < kGroupDim; ++i)
        f += 10 * std::pow((z[i + 1] + 1) - (z[i] + 1) * (z[i] + 1), 2) + z[i] * z[i];
    }
    return f;
  }
};

int64_t Run(CooperativeSwarm& cpso, const Objective& f,
            const std::function<void(const CooperativeSwarm&)>& before_tell = nullptr) {
  int64_t calls = 0;
  while (!cpso.done()) {
    const int k = cpso.batch_size();
    REQUIRE(k > 0);
    if (before_tell) before_tell(cpso);
    Eigen::VectorXd fit(k);
    for (int i = 0; i < k; ++i) {
      fit[i] = f(cpso.candidates().row(i).transpose());
      ++calls;
    }
    cpso.Tell(fit);
  }
  CHECK(cpso.batch_size() == 0);
  return calls;
}

double RunPso(const Objective& f, const SearchBox& box, PsoOptions o, uint64_t seed) {
  ParticleSwarm swarm(box, std::move(o), seed);
  while (!swarm.done()) {
    Eigen::VectorXd fit(swarm.batch_size());
    for (int i = 0; i < swarm.batch_size(); ++i) fit[i] = f(swarm.positions().row(i).transpose());
    swarm.Tell(fit);
  }
  return swarm.best_fitness();
}

CpsoOptions TestOptions() {
  CpsoOptions o;
  o.swarm.swarm_size = 20;
  o.swarm.inertia = std::make_shared<cicada::numerics::ConstantInertia>(0.7298);
  o.swarm.c1 = o.swarm.c2 = 1.49618;
  o.generations = 1000000;
  return o;
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

// ------------------------------------------------------------------------------ the comparison

TEST_CASE("cpso: true groups beat plain PSO and a random partition at an equal budget") {
  const Grouped f;
  const SearchBox box = Box(kDim, -3, 3);
  const int64_t budget = 24000;
  const int seeds = 10;
  double cpso_sum = 0, random_sum = 0, pso_sum = 0;
  int cpso_wins = 0;
  for (int seed = 0; seed < seeds; ++seed) {
    CpsoOptions o = TestOptions();
    o.max_evaluations = budget;
    const Partition truth = Partition::FromGroupIds(f.group_id);
    CooperativeSwarm cpso(box, truth, o, seed);
    CHECK(Run(cpso, std::cref(f)) == budget);
    CooperativeSwarm random(box, Partition::RandomLike(truth, 1000 + seed), o, seed);
    CHECK(Run(random, std::cref(f)) == budget);

    // PSO with the same evaluations per generation as one CPSO iteration (Table 3's rule).
    PsoOptions p;
    p.swarm_size = kGroups * o.swarm.swarm_size;
    p.max_generations = 0;
    p.max_evaluations = budget;
    const double pso = RunPso(f, box, p, seed);

    cpso_sum += cpso.best_fitness();
    random_sum += random.best_fitness();
    pso_sum += pso;
    cpso_wins += cpso.best_fitness() < pso;
  }
  const double cpso_mean = cpso_sum / seeds, random_mean = random_sum / seeds,
               pso_mean = pso_sum / seeds;
  MESSAGE("mean best over ", seeds, " seeds at ", budget, " evaluations: CPSO (true groups) ",
          cpso_mean, ", RPCPSO (random partition) ", random_mean, ", PSO ", pso_mean);
  CHECK(cpso_mean < pso_mean);
  CHECK(cpso_mean < random_mean);
  CHECK(cpso_wins >= 8);
}

// ---------------------------------------------------------------------------------- mechanics

TEST_CASE("cpso: partitions from group ids, and random ones with the same sizes") {
  const Partition p = Partition::FromGroupIds({2, 0, 2, 5, 0, 2});
  REQUIRE(p.groups.size() == 3);  // ids 0, 2, 5 in ascending order; ids 1, 3, 4 unused
  CHECK(p.groups[0] == std::vector<int>{1, 4});
  CHECK(p.groups[1] == std::vector<int>{0, 2, 5});
  CHECK(p.groups[2] == std::vector<int>{3});
  const Partition r = Partition::RandomLike(p, 7);
  REQUIRE(r.groups.size() == 3);
  for (size_t k = 0; k < 3; ++k) CHECK(r.groups[k].size() == p.groups[k].size());
  r.Validate(6);
  CHECK(Partition::RandomLike(p, 7).groups == r.groups);
  bool differs = false;
  for (uint64_t s = 0; s < 10; ++s) differs = differs || Partition::RandomLike(p, s).groups != p.groups;
  CHECK(differs);
  CHECK(r.GroupIds(6).size() == 6);

  Partition overlapping{{{0, 1}, {1, 2}}};
  CHECK_THROWS_AS(overlapping.Validate(3), std::invalid_argument);
  Partition missing{{{0}, {2}}};
  CHECK_THROWS_AS(missing.Validate(3), std::invalid_argument);
}

TEST_CASE("cpso: candidates are the context with one swarm's particle substituted (eq. 19)") {
  const SearchBox box = Box(6, -2, 2);
  CpsoOptions o = TestOptions();
  o.swarm.swarm_size = 5;
  o.generations = 6;
  const Partition p{{{0, 3}, {1, 4, 5}, {2}}};
  CooperativeSwarm cpso(box, p, o, 3);
  int turn = 0;
  int64_t bad = 0;
  Run(cpso, [](const Eigen::VectorXd& x) { return x.squaredNorm(); },
      [&](const CooperativeSwarm& c) {
        CHECK(c.current_swarm() == turn % 3);  // swarm by swarm, in group order
        const auto& dims = p.groups[c.current_swarm()];
        for (int i = 0; i < c.batch_size(); ++i)
          for (int j = 0; j < 6; ++j) {
            const bool own = std::find(dims.begin(), dims.end(), j) != dims.end();
            if (own) {
              const int a = static_cast<int>(std::find(dims.begin(), dims.end(), j) - dims.begin());
              bad += c.candidates()(i, j) != c.swarm(c.current_swarm()).positions()(i, a);
            } else {
              bad += c.candidates()(i, j) != c.context()[j];
            }
          }
        ++turn;
      });
  CHECK(bad == 0);
  CHECK(turn == 6 * 3);
  CHECK(cpso.stop_reason() == StopReason::Generations);
  CHECK(cpso.evaluations() == 6 * 3 * 5);
  REQUIRE(cpso.history().size() == 6);
  for (size_t g = 0; g < 6; ++g) {
    CHECK(cpso.history()[g].generation == static_cast<int>(g));
    CHECK(cpso.history()[g].evaluations == static_cast<int64_t>(15 * (g + 1)));
    if (g > 0) CHECK(cpso.history()[g].best <= cpso.history()[g - 1].best);
  }
  // The context is the best full vector evaluated, and every swarm's history ends at its fitness.
  CHECK(cpso.best_fitness() == cpso.best_position().squaredNorm());
  CHECK(cpso.best_position() == cpso.context());
  for (int k = 0; k < 3; ++k) {
    REQUIRE(cpso.swarm(k).history().size() == 6);
    CHECK(cpso.swarm(k).history().back().best >= cpso.best_fitness());
  }
  CHECK(cpso.swarm(2).history().back().best == cpso.best_fitness());  // the last to move
}

TEST_CASE("cpso: the budget is met exactly, cutting the last batch short") {
  const Grouped f;
  CpsoOptions o = TestOptions();
  o.max_evaluations = 1234;  // 15 iterations of 80, then 20 + 14
  CooperativeSwarm cpso(Box(kDim, -3, 3), Partition::FromGroupIds(f.group_id), o, 1);
  std::vector<int> batches;
  Run(cpso, std::cref(f), [&](const CooperativeSwarm& c) { batches.push_back(c.batch_size()); });
  CHECK(cpso.evaluations() == 1234);
  CHECK(cpso.stop_reason() == StopReason::Budget);
  CHECK(batches.back() == 14);
  CHECK(cpso.history().back().evaluations == 1234);
  CHECK(cpso.history().size() == 16);  // 15 full iterations and the cut one
  CHECK(cpso.swarm(1).stop_reason() == StopReason::Budget);
}

TEST_CASE("cpso: same seed, same bits, another seed, another run") {
  const Grouped f;
  auto run = [&](uint64_t seed, CpsoMode mode) {
    CpsoOptions o = TestOptions();
    o.mode = mode;
    o.max_evaluations = 3001;
    o.swarm.inertia = std::make_shared<AdaptiveInertia>(0.1, 1.1);
    auto c = std::make_unique<CooperativeSwarm>(Box(kDim, -3, 3),
                                                Partition::FromGroupIds(f.group_id), o, seed);
    Run(*c, std::cref(f));
    return c;
  };
  for (CpsoMode mode : {CpsoMode::Cooperative, CpsoMode::Decentralised}) {
    auto a = run(9, mode), b = run(9, mode), c = run(10, mode);
    CHECK(SameBits(a->best_fitness(), b->best_fitness()));
    for (int j = 0; j < kDim; ++j) CHECK(SameBits(a->best_position()[j], b->best_position()[j]));
    REQUIRE(a->history().size() == b->history().size());
    for (size_t g = 0; g < a->history().size(); ++g)
      CHECK(SameBits(a->history()[g].best, b->history()[g].best));
    CHECK(a->resets() == b->resets());
    CHECK(a->best_fitness() != c->best_fitness());
  }
}

TEST_CASE("cpso: the stagnation reset scatters a converged swarm when another's best moves") {
  // Both swarms close in on their optima; the global best of each keeps changing by tiny steps
  // for many generations after its particles have gathered, so each converged swarm sees the
  // other's best move and must be reset, again and again.
  const SearchBox box = Box(2, -10, 10);
  auto f = [](const Eigen::VectorXd& x) { return 100 * x[0] * x[0] + std::pow(x[1] - 3.3, 2); };
  CpsoOptions o = TestOptions();
  o.swarm.swarm_size = 10;
  o.generations = 200;
  o.epsilon = 0.05;
  const Partition p{{{0}, {1}}};
  CooperativeSwarm cpso(box, p, o, 4);
  Run(cpso, f);
  MESSAGE("resets per swarm: ", cpso.resets_per_swarm()[0], ", ", cpso.resets_per_swarm()[1]);
  CHECK(cpso.resets_per_swarm()[0] > 0);
  CHECK(cpso.resets() == cpso.resets_per_swarm()[0] + cpso.resets_per_swarm()[1]);
  // The kept global best survives every reset: the context keeps improving monotonically.
  for (size_t g = 1; g < cpso.history().size(); ++g)
    CHECK(cpso.history()[g].best <= cpso.history()[g - 1].best);
  CHECK(std::abs(cpso.best_position()[0]) < 1e-3);
  CHECK(std::abs(cpso.best_position()[1] - 3.3) < 1e-3);

  // No reset with epsilon = 0, nor in a single-swarm run (no other swarm to move).
  o.epsilon = 0;
  CooperativeSwarm off(box, p, o, 4);
  Run(off, f);
  CHECK(off.resets() == 0);
  o.epsilon = 0.05;
  CooperativeSwarm alone(box, Partition{{{0, 1}}}, o, 4);
  Run(alone, f);
  CHECK(alone.resets() == 0);
}

TEST_CASE("cpso: decentralised PSO runs the groups one after another, without exchange") {
  const SearchBox box = Box(4, -4, 4);
  // Group 0 = {0, 1}, group 1 = {2, 3}; the optimum of each group depends on the other's values,
  // so the joined answer of dPSO is not the joint optimum.
  auto f = [](const Eigen::VectorXd& x) {
    return std::pow(x[0] - 1, 2) + std::pow(x[1] + 1, 2) + std::pow(x[2] - x[0], 2) +
           std::pow(x[3] - 2, 2) + 0.5 * x[1] * x[3];
  };
  CpsoOptions o = TestOptions();
  o.mode = CpsoMode::Decentralised;
  o.swarm.swarm_size = 10;
  o.generations = 30;
  const Partition p{{{0, 1}, {2, 3}}};
  CooperativeSwarm d(box, p, o, 2);
  std::vector<int> order;
  int64_t context_changed = 0;
  Run(d, f, [&](const CooperativeSwarm& c) {
    order.push_back(c.batch_size() == 1 ? -1 : c.current_swarm());
    if (c.batch_size() == 1) return;  // the joined vector
    const auto& other = p.groups[1 - c.current_swarm()];
    for (int i = 0; i < c.batch_size(); ++i)
      for (int j : other) context_changed += c.candidates()(i, j) != 0.0;  // the middle of the box
  });
  // 30 generations of swarm 0, then 30 of swarm 1, then the joined vector, once.
  REQUIRE(order.size() == 61);
  for (int g = 0; g < 30; ++g) CHECK(order[g] == 0);
  for (int g = 30; g < 60; ++g) CHECK(order[g] == 1);
  CHECK(order[60] == -1);
  CHECK(context_changed == 0);
  CHECK(d.evaluations() == 2 * 30 * 10 + 1);
  REQUIRE(d.history().size() == 3);
  CHECK(d.history()[2].best == d.best_fitness());
  CHECK(d.best_fitness() == f(d.best_position()));
  CHECK(d.swarm(0).history().size() == 30);
  CHECK(d.swarm(1).history().size() == 30);
  // Group 0 was solved with x2 = x3 = 0: x0 = 1/2 (the (x2-x0)^2 term pulls it to 0), x1 = -1.
  CHECK(d.best_position()[0] == doctest::Approx(0.5).epsilon(0.02));
  CHECK(d.best_position()[1] == doctest::Approx(-1.0).epsilon(0.02));

  // Cooperative on the same budget finds the joint optimum, which is better.
  o.mode = CpsoMode::Cooperative;
  CooperativeSwarm c(box, p, o, 2);
  Run(c, f);
  CHECK(c.best_fitness() < d.best_fitness() - 0.1);

  // With a budget, one evaluation is kept for the joined vector and the rest shared.
  o.mode = CpsoMode::Decentralised;
  o.max_evaluations = 301;
  CooperativeSwarm b(box, p, o, 2);
  Run(b, f);
  CHECK(b.evaluations() == 301);
  CHECK(b.swarm(0).evaluations() == 150);
  CHECK(b.swarm(1).evaluations() == 150);
  CHECK(b.stop_reason() == StopReason::Budget);
}

TEST_CASE("cpso: integer dimensions stay whole numbers in every candidate") {
  SearchBox box = Box(4, -3.5, 3.5);
  box.is_integer = {false, true, false, true};
  CpsoOptions o = TestOptions();
  o.generations = 40;
  CooperativeSwarm cpso(box, Partition::FromGroupIds({0, 0, 1, 1}), o, 5);
  int64_t bad = 0;
  Run(cpso, [](const Eigen::VectorXd& x) { return (x.array() - 1.2).square().sum(); },
      [&](const CooperativeSwarm& c) {
        for (int i = 0; i < c.batch_size(); ++i)
          for (int j : {1, 3}) {
            const double v = c.candidates()(i, j);
            bad += v != std::round(v) || v < -3 || v > 3;
          }
      });
  CHECK(bad == 0);
  CHECK(cpso.best_position()[1] == 1.0);
  CHECK(cpso.best_position()[0] == doctest::Approx(1.2).epsilon(1e-3));
}

TEST_CASE("cpso: stops on stall of the context fitness") {
  CpsoOptions o = TestOptions();
  o.stall_generations = 5;
  CooperativeSwarm cpso(Box(4, -1, 1), Partition::FromGroupIds({0, 1, 0, 1}), o, 1);
  Run(cpso, [](const Eigen::VectorXd&) { return 2.0; });
  CHECK(cpso.stop_reason() == StopReason::Stall);
  CHECK(cpso.iteration() == 6);
}

TEST_CASE("cpso: misuse is refused") {
  CpsoOptions o = TestOptions();
  CHECK_THROWS_AS(CooperativeSwarm(Box(3, 0, 1), Partition{{{0, 1}}}, o, 0), std::invalid_argument);
  o.epsilon = -1;
  CHECK_THROWS_AS(CooperativeSwarm(Box(2, 0, 1), Partition{{{0}, {1}}}, o, 0), std::invalid_argument);
  o = TestOptions();
  o.mode = CpsoMode::Decentralised;
  o.max_evaluations = 2;  // two groups need at least 3
  CHECK_THROWS_AS(CooperativeSwarm(Box(2, 0, 1), Partition{{{0}, {1}}}, o, 0), std::invalid_argument);
  o = TestOptions();
  o.generations = 1;
  CooperativeSwarm c(Box(2, 0, 1), Partition{{{0}, {1}}}, o, 0);
  CHECK_THROWS_AS(c.Tell(Eigen::VectorXd::Zero(3)), std::invalid_argument);
  Run(c, [](const Eigen::VectorXd& x) { return x.sum(); });
  CHECK_THROWS_AS(c.Tell(Eigen::VectorXd::Zero(20)), std::logic_error);
}

// ---------------------------------------------------------------------------- inertia schedules

TEST_CASE("pso inertia: linear and exponential run from w_start to w_end over the horizon") {
  SwarmProgress p;
  p.horizon = 11;  // moves after generations 1..10
  const LinearInertia lin(0.9, 0.4);
  const ExponentialInertia exp_(1.0, 0.75);
  p.generation = 1;
  CHECK(lin.Weight(p) == doctest::Approx(0.9));
  CHECK(exp_.Weight(p) == doctest::Approx(1.0));
  p.generation = 10;
  CHECK(lin.Weight(p) == doctest::Approx(0.4));
  CHECK(exp_.Weight(p) == doctest::Approx(0.75));
  p.generation = 4;
  CHECK(lin.Weight(p) == doctest::Approx(0.9 - 0.5 / 3));
  CHECK(exp_.Weight(p) == doctest::Approx(std::pow(0.75, 1.0 / 3)));
  p.horizon = 0;  // unknown length: the start value throughout
  CHECK(lin.Weight(p) == doctest::Approx(0.9));
  CHECK_THROWS_AS(ExponentialInertia(1.0, 0.0), std::invalid_argument);

  // In a swarm: the horizon comes from the generations, or from the budget when it is shorter.
  struct Probe final : InertiaSchedule {
    std::vector<SwarmProgress>* seen;
    explicit Probe(std::vector<SwarmProgress>* s) : seen(s) {}
    double Weight(const SwarmProgress& q) const override {
      seen->push_back(q);
      return 0.5;
    }
  };
  std::vector<SwarmProgress> seen;
  PsoOptions o;
  o.swarm_size = 10;
  o.max_generations = 50;
  o.max_evaluations = 205;  // 21 generations, the last one of 5
  o.inertia = std::make_shared<Probe>(&seen);
  ParticleSwarm swarm(Box(2, -1, 1), o, 1);
  while (!swarm.done()) swarm.Tell(Eigen::VectorXd::Ones(swarm.batch_size()));
  REQUIRE(!seen.empty());
  CHECK(seen.front().horizon == 21);
}

TEST_CASE("pso inertia: the adaptive rule follows MATLAB's particleswarm") {
  AdaptiveInertia a(0.1, 1.1);
  SwarmProgress p;
  CHECK(a.Weight(p) == 1.1);  // starts at the top of the range
  p.improved = false;
  for (int i = 0; i < 7; ++i) a.Observe(p);  // c = 7
  CHECK(a.counter() == 7);
  CHECK(a.Weight(p) == 1.1);  // no improvement: W kept
  p.improved = true;
  a.Observe(p);  // c = 6 > 5: halve
  CHECK(a.counter() == 6);
  CHECK(a.Weight(p) == doctest::Approx(0.55));
  a.Observe(p);  // c = 5: kept
  CHECK(a.Weight(p) == doctest::Approx(0.55));
  for (int i = 0; i < 3; ++i) a.Observe(p);  // c = 4, 3, 2: kept
  CHECK(a.counter() == 2);
  CHECK(a.Weight(p) == doctest::Approx(0.55));
  a.Observe(p);  // c = 1 < 2: double
  CHECK(a.Weight(p) == doctest::Approx(1.1));
  a.Observe(p);  // c = 0: double, clamped to 1.1
  CHECK(a.Weight(p) == doctest::Approx(1.1));
  p.improved = false;
  for (int i = 0; i < 20; ++i) a.Observe(p);
  p.improved = true;
  for (int i = 0; i < 5; ++i) a.Observe(p);  // c = 19..15: halve five times, clamped at 0.1
  CHECK(a.Weight(p) == doctest::Approx(0.1));

  // Each swarm adapts its own copy: the schedule handed in is never changed, and two swarms
  // sharing it give the same run as one alone.
  auto schedule = std::make_shared<AdaptiveInertia>(0.1, 1.1);
  PsoOptions o;
  o.inertia = schedule;
  o.max_generations = 40;
  auto run = [&] {
    ParticleSwarm s(Box(3, -2, 2), o, 6);
    while (!s.done()) {
      Eigen::VectorXd fit(s.batch_size());
      for (int i = 0; i < s.batch_size(); ++i) fit[i] = s.positions().row(i).squaredNorm();
      s.Tell(fit);
    }
    return s.best_fitness();
  };
  const double first = run();
  CHECK(SameBits(run(), first));
  CHECK(schedule->counter() == 0);
  CHECK(schedule->Weight(SwarmProgress{}) == 1.1);
  CHECK(first < 1e-4);
}

TEST_CASE("pso inertia: a copied swarm owns its own adaptive state") {
  PsoOptions o;
  o.inertia = std::make_shared<AdaptiveInertia>(0.1, 1.1);
  o.max_generations = 0;
  ParticleSwarm a(Box(2, -1, 1), o, 3);
  auto tell_flat = [](ParticleSwarm& s) { s.Tell(Eigen::VectorXd::Ones(s.batch_size())); };
  for (int g = 0; g < 3; ++g) tell_flat(a);
  ParticleSwarm b = a;
  for (int g = 0; g < 20; ++g) tell_flat(b);  // b stalls: its counter grows; a's must not
  CHECK(a.NextWeight() == b.NextWeight());     // neither improved, so W stays 1.1 in both
  Eigen::VectorXd better = Eigen::VectorXd::Zero(a.batch_size());
  a.Tell(better);  // a improves with c = 2 -> 1 < 2: W doubles, clamped at 1.1
  b.Tell(better);  // b improves with c = 22 -> 21 > 5: W halves
  CHECK(a.NextWeight() == doctest::Approx(1.1));
  CHECK(b.NextWeight() == doctest::Approx(0.55));
}

// ------------------------------------------------------- the stagnation rule, turn by turn

TEST_CASE("cpso: the stagnation reset fires exactly when its rule says, turn by turn") {
  // Algorithm 1, lines 5-7: before its turn, swarm k is scattered iff it has had a turn before,
  // the global best of another swarm has changed since k's previous turn, and Spread() <
  // epsilon (strictly). The fitnesses are scripted: in each turn a coin says whether the swarm
  // improves the context (its first candidate beats it by 1) or not (all lose by 1), so changes
  // happen in some turns and not in others. One-dimensional integer swarms on 0..4 have
  // spreads in steps of 1/4, so epsilon = 1/2 is met exactly, and the strict test is tried.
  const SearchBox box{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(4, 4, 4), {true, true, true}};
  const Partition p{{{0}, {1}, {2}}};
  CpsoOptions o = TestOptions();
  o.swarm.swarm_size = 3;
  o.generations = 60;
  o.epsilon = 0.5;
  int64_t resets = 0, others_moved_spread_equal = 0, others_moved_spread_above = 0,
          others_still_collapsed = 0, first_turn_collapsed = 0, mispredicted = 0;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    CooperativeSwarm cpso(box, p, o, seed);
    std::mt19937_64 coin(seed);
    std::vector<int64_t> changes(3, 0), seen(3, 0);  // the rule's bookkeeping, kept by the test
    while (!cpso.done()) {
      const int cur = cpso.current_swarm(), next = (cur + 1) % 3;
      // Swarm `next` does not move before its turn: its state now is what the rule will see.
      const double spread = cpso.swarm(next).Spread();
      const int generation = cpso.swarm(next).generation();
      const int resets_before = cpso.resets_per_swarm()[next];
      const double before = cpso.best_fitness();
      const bool improve = std::isinf(before) || coin() % 2 == 0;
      Eigen::VectorXd f = Eigen::VectorXd::Constant(cpso.batch_size(), std::isinf(before) ? 100 : before + 1);
      if (improve) f[0] = std::isinf(before) ? 100 : before - 1;
      cpso.Tell(f);
      if (cpso.best_fitness() < before) ++changes[cur];
      if (cpso.done()) break;
      REQUIRE(cpso.current_swarm() == next);
      int64_t others = 0;
      for (int j = 0; j < 3; ++j)
        if (j != next) others += changes[j];
      const bool moved = others > seen[next];
      const bool expect = generation >= 1 && moved && spread < o.epsilon;
      seen[next] = others;
      const bool reset = cpso.resets_per_swarm()[next] == resets_before + 1;
      mispredicted += reset != expect || cpso.resets_per_swarm()[next] > resets_before + 1;
      resets += reset;
      // The cases the rule must tell apart all occur.
      if (generation >= 1 && moved && spread == o.epsilon) ++others_moved_spread_equal;
      if (generation >= 1 && moved && spread > o.epsilon) ++others_moved_spread_above;
      if (generation >= 1 && !moved && spread < o.epsilon) ++others_still_collapsed;
      if (generation == 0 && moved && spread < o.epsilon) ++first_turn_collapsed;
    }
  }
  MESSAGE("resets ", resets, "; no reset: spread = epsilon ", others_moved_spread_equal, ", above ",
          others_moved_spread_above, ", nothing moved ", others_still_collapsed, ", first turn ",
          first_turn_collapsed);
  CHECK(mispredicted == 0);
  CHECK(resets > 0);
  CHECK(others_moved_spread_equal > 0);
  CHECK(others_moved_spread_above > 0);
  CHECK(others_still_collapsed > 0);
  CHECK(first_turn_collapsed > 0);
}

TEST_CASE("cpso: equal fitnesses leave the context, its fitness and the change count alone") {
  // Every candidate scores the same: the first batch sets the context to swarm 0's first
  // particle (the first of the tie), and no later tie may replace it. A tie counted as a change
  // would also scatter converged swarms (epsilon > any spread), which must not happen either.
  const SearchBox box = Box(4, -1, 1);
  CpsoOptions o = TestOptions();
  o.swarm.swarm_size = 4;
  o.generations = 10;
  o.epsilon = 2.0;  // the spread is at most 1: only "another swarm's best changed" decides
  CooperativeSwarm cpso(box, Partition{{{0, 1}, {2, 3}}}, o, 8);
  const Eigen::VectorXd first = cpso.candidates().row(0).transpose();
  while (!cpso.done()) cpso.Tell(Eigen::VectorXd::Constant(cpso.batch_size(), 2.5));
  CHECK(cpso.best_fitness() == 2.5);
  CHECK(cpso.best_position() == first);
  CHECK(cpso.context() == first);
  // Swarm 0's first turn changed the context (from +inf), before swarm 1's first turn, which
  // takes it as seen; no change after it: no reset at all.
  CHECK(cpso.resets() == 0);
}
