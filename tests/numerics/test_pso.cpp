// The PSO kernel driven ask/tell, as the plugins drive it.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <stdexcept>
#include <vector>

#include "cicada/numerics/optimization/pso.hpp"

using cicada::numerics::CoefficientDraw;
using cicada::numerics::InertiaSchedule;
using cicada::numerics::ParticleSwarm;
using cicada::numerics::PsoOptions;
using cicada::numerics::SearchBox;
using cicada::numerics::StopReason;
using cicada::numerics::SwarmProgress;
using Objective = std::function<double(const Eigen::VectorXd&)>;

namespace {

const double kPi = std::acos(-1.0);

double Sphere(const Eigen::VectorXd& x) { return x.squaredNorm(); }

double Rosenbrock(const Eigen::VectorXd& x) {
  double f = 0;
  for (Eigen::Index j = 0; j + 1 < x.size(); ++j)
    f += 100 * std::pow(x[j + 1] - x[j] * x[j], 2) + std::pow(1 - x[j], 2);
  return f;
}

double Rastrigin(const Eigen::VectorXd& x) {
  double f = 10.0 * static_cast<double>(x.size());
  for (Eigen::Index j = 0; j < x.size(); ++j) f += x[j] * x[j] - 10 * std::cos(2 * kPi * x[j]);
  return f;
}

SearchBox Box(int n, double lo, double hi) {
  return {Eigen::VectorXd::Constant(n, lo), Eigen::VectorXd::Constant(n, hi), {}};
}

// Drives the swarm to its end. Every candidate handed out goes through `check` first.
int64_t Run(ParticleSwarm& swarm, const Objective& f,
            const std::function<void(const Eigen::VectorXd&)>& check = nullptr) {
  int64_t calls = 0;
  while (!swarm.done()) {
    const int k = swarm.batch_size();
    REQUIRE(k > 0);
    Eigen::VectorXd fit(k);
    for (int i = 0; i < k; ++i) {
      Eigen::VectorXd x = swarm.positions().row(i).transpose();
      if (check) check(x);
      fit[i] = f(x);
      ++calls;
    }
    swarm.Tell(fit);
  }
  CHECK(swarm.batch_size() == 0);
  return calls;
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

TEST_CASE("pso: 5-D sphere converges below 1e-6") {
  ParticleSwarm swarm(Box(5, -5.12, 5.12), PsoOptions{}, 1);
  const int64_t calls = Run(swarm, Sphere);
  CHECK(swarm.stop_reason() == StopReason::Generations);
  CHECK(calls == 40 * 100);
  CHECK(swarm.evaluations() == calls);
  CHECK(swarm.best_fitness() < 1e-6);
  CHECK(swarm.best_position().cwiseAbs().maxCoeff() < 1e-3);
  CHECK(swarm.best_fitness() == Sphere(swarm.best_position()));
}

TEST_CASE("pso: 2-D Rosenbrock converges below 1e-3") {
  PsoOptions o;
  o.max_generations = 200;
  ParticleSwarm swarm(Box(2, -5, 10), o, 7);
  Run(swarm, Rosenbrock);
  CHECK(swarm.best_fitness() < 1e-3);
  CHECK(swarm.best_position()[0] == doctest::Approx(1.0).epsilon(0.05));
  CHECK(swarm.best_position()[1] == doctest::Approx(1.0).epsilon(0.1));
}

TEST_CASE("pso: 2-D Rastrigin finds the global minimum for most seeds") {
  // 2-D Rastrigin has local minima near every integer point; the next-best ones are at f ~ 0.995.
  int global = 0;
  double worst = 0;
  const int seeds = 20;
  for (int seed = 0; seed < seeds; ++seed) {
    ParticleSwarm swarm(Box(2, -5.12, 5.12), PsoOptions{}, seed);
    Run(swarm, Rastrigin);
    if (swarm.best_fitness() < 1e-6) ++global;
    worst = std::max(worst, swarm.best_fitness());
  }
  CHECK(global >= 18);  // 99 of seeds 0..99 when measured
  CHECK(worst < 2.1);  // a miss still ends in one of the innermost local minima
}

TEST_CASE("pso: the history records every generation") {
  PsoOptions o;
  o.swarm_size = 10;
  o.max_generations = 25;
  ParticleSwarm swarm(Box(3, -1, 1), o, 3);
  Run(swarm, Sphere);
  const auto& h = swarm.history();
  REQUIRE(h.size() == 25);
  CHECK(swarm.generation() == 25);
  for (size_t g = 0; g < h.size(); ++g) {
    CHECK(h[g].generation == static_cast<int>(g));
    CHECK(h[g].evaluations == static_cast<int64_t>(10 * (g + 1)));
    if (g > 0) CHECK(h[g].best <= h[g - 1].best);  // the global best never gets worse
  }
  CHECK(h.back().best == swarm.best_fitness());
}

TEST_CASE("pso: same seed gives a bit-identical run, another seed a different one") {
  auto run = [](uint64_t seed, CoefficientDraw draw) {
    PsoOptions o;
    o.coefficients = draw;
    o.max_generations = 30;
    auto swarm = std::make_unique<ParticleSwarm>(Box(4, -3, 3), o, seed);
    Run(*swarm, Rastrigin);
    return swarm;
  };
  for (CoefficientDraw draw : {CoefficientDraw::PerDimension, CoefficientDraw::PerParticle}) {
    auto a = run(42, draw), b = run(42, draw), c = run(43, draw);
    CHECK(SameBits(a->best_fitness(), b->best_fitness()));
    for (int j = 0; j < 4; ++j) CHECK(SameBits(a->best_position()[j], b->best_position()[j]));
    REQUIRE(a->history().size() == b->history().size());
    for (size_t g = 0; g < a->history().size(); ++g)
      CHECK(SameBits(a->history()[g].best, b->history()[g].best));
    CHECK(a->best_position() != c->best_position());
    CHECK(a->best_fitness() != c->best_fitness());
  }
}

TEST_CASE("pso: per-particle coefficients are a different search that still converges") {
  PsoOptions o;
  o.coefficients = CoefficientDraw::PerParticle;
  ParticleSwarm per_particle(Box(5, -5.12, 5.12), o, 1);
  ParticleSwarm per_dimension(Box(5, -5.12, 5.12), PsoOptions{}, 1);
  Run(per_particle, Sphere);
  Run(per_dimension, Sphere);
  CHECK(per_particle.best_fitness() < 1e-3);
  CHECK(per_particle.best_fitness() != per_dimension.best_fitness());
}

TEST_CASE("pso: candidates stay inside the bounds, and walls stop the particles") {
  // The minimum of this tilted plane is the lower corner, so the swarm presses on the walls.
  SearchBox box{Eigen::Vector3d(-1, 2, -10), Eigen::Vector3d(1, 3, -9), {}};
  PsoOptions o;
  // Big steps, so that many moves overshoot; short of the whole range, so that a particle cannot
  // jump from one wall exactly onto the other.
  o.vmax_fraction = 0.9;
  ParticleSwarm swarm(box, o, 5);
  int64_t outside = 0, on_wall = 0, moving_on_wall = 0;
  while (!swarm.done()) {
    const auto& x = swarm.positions();
    Eigen::VectorXd f(swarm.batch_size());
    for (int i = 0; i < swarm.batch_size(); ++i) f[i] = x.row(i).sum();
    swarm.Tell(f);
    for (int i = 0; i < swarm.size(); ++i)
      for (int j = 0; j < 3; ++j) {
        outside += x(i, j) < box.lower[j] || x(i, j) > box.upper[j];
        // A draw landing exactly on a bound has probability zero: a particle there was clamped.
        if (x(i, j) == box.lower[j] || x(i, j) == box.upper[j]) {
          ++on_wall;
          moving_on_wall += swarm.velocities()(i, j) != 0.0;
        }
      }
  }
  CHECK(outside == 0);
  CHECK(on_wall > 0);
  CHECK(moving_on_wall == 0);
  for (int j = 0; j < 3; ++j) CHECK(swarm.best_position()[j] == box.lower[j]);
  const Eigen::RowVector3d vmax = 0.9 * (box.upper - box.lower).transpose();
  for (int i = 0; i < swarm.size(); ++i)
    CHECK((swarm.velocities().row(i).cwiseAbs().array() <= vmax.array()).all());
}

TEST_CASE("pso: integer dimensions only ever hold whole numbers inside the bounds") {
  // Dimension 0 real, 1 and 2 integer with fractional bounds: allowed values are -3..4 and 0..5.
  SearchBox box{Eigen::Vector3d(-2, -3.7, 0.0), Eigen::Vector3d(2, 4.2, 5.0), {false, true, true}};
  ParticleSwarm swarm(box, PsoOptions{}, 11);
  int64_t bad = 0;
  bool saw_fraction_in_real_dim = false;
  // Minimum at (0.5, 2.3, 4.6): the best whole numbers are 2 and 5.
  auto f = [](const Eigen::VectorXd& x) {
    return std::pow(x[0] - 0.5, 2) + std::pow(x[1] - 2.3, 2) + std::pow(x[2] - 4.6, 2);
  };
  Run(swarm, f, [&](const Eigen::VectorXd& x) {
    bad += x[1] != std::round(x[1]) || x[2] != std::round(x[2]);
    bad += x[1] < -3 || x[1] > 4 || x[2] < 0 || x[2] > 5;
    saw_fraction_in_real_dim = saw_fraction_in_real_dim || x[0] != std::round(x[0]);
  });
  CHECK(bad == 0);
  CHECK(saw_fraction_in_real_dim);
  CHECK(swarm.best_position()[0] == doctest::Approx(0.5).epsilon(1e-4));
  CHECK(swarm.best_position()[1] == 2.0);
  CHECK(swarm.best_position()[2] == 5.0);
}

TEST_CASE("pso: the evaluation budget is met exactly, cutting the last generation short") {
  PsoOptions o;
  o.swarm_size = 30;
  o.max_evaluations = 1000;  // 33 full generations and one of 10
  ParticleSwarm swarm(Box(3, -1, 1), o, 2);
  std::vector<int> batches;
  while (!swarm.done()) {
    batches.push_back(swarm.batch_size());
    Eigen::VectorXd f(swarm.batch_size());
    for (int i = 0; i < swarm.batch_size(); ++i) f[i] = Sphere(swarm.positions().row(i).transpose());
    swarm.Tell(f);
  }
  CHECK(swarm.stop_reason() == StopReason::Budget);
  CHECK(swarm.evaluations() == 1000);
  REQUIRE(batches.size() == 34);
  CHECK(batches.back() == 10);
  CHECK(swarm.history().back().evaluations == 1000);
}

TEST_CASE("pso: a flat objective stops on stall") {
  PsoOptions o;
  o.stall_generations = 5;
  o.function_tolerance = 1e-6;
  ParticleSwarm swarm(Box(2, -1, 1), o, 4);
  Run(swarm, [](const Eigen::VectorXd&) { return 3.0; });
  CHECK(swarm.stop_reason() == StopReason::Stall);
  CHECK(swarm.generation() == 6);  // the first generation sets the best; five more change nothing

  // A steadily improving objective must not stall: each generation is a fresh improvement.
  PsoOptions o2 = o;
  o2.max_generations = 30;
  ParticleSwarm improving(Box(2, -1, 1), o2, 4);
  double drift = 0;
  Run(improving, [&](const Eigen::VectorXd& x) { return x.squaredNorm() - (drift += 1.0); });
  CHECK(improving.stop_reason() == StopReason::Generations);
}

TEST_CASE("pso: non-finite fitness counts as worst") {
  ParticleSwarm swarm(Box(2, -5, 5), PsoOptions{}, 9);
  Run(swarm, [](const Eigen::VectorXd& x) {
    if (x[0] < 0) return std::numeric_limits<double>::quiet_NaN();
    if (x[1] < 0) return -std::numeric_limits<double>::infinity();
    return std::pow(x[0] - 1, 2) + std::pow(x[1] - 1, 2);
  });
  CHECK(std::isfinite(swarm.best_fitness()));
  CHECK(swarm.best_fitness() < 1e-6);
  CHECK(swarm.best_position()[0] >= 0);
  CHECK(swarm.best_position()[1] >= 0);
}

TEST_CASE("pso: the inertia schedule sees the progress and sets w") {
  // Records what it was asked, and returns w = 0: with c1 = c2 = 0 every particle then stops dead.
  struct Recorder final : InertiaSchedule {
    std::vector<SwarmProgress>* seen;
    explicit Recorder(std::vector<SwarmProgress>* s) : seen(s) {}
    double Weight(const SwarmProgress& p) const override {
      seen->push_back(p);
      return 0.0;
    }
  };
  std::vector<SwarmProgress> seen;
  PsoOptions o;
  o.swarm_size = 8;
  o.max_generations = 6;
  o.c1 = o.c2 = 0;
  o.inertia = std::make_shared<Recorder>(&seen);
  ParticleSwarm swarm(Box(2, -1, 1), o, 8);
  const ParticleSwarm::Matrix start = swarm.positions();
  Run(swarm, Sphere);
  REQUIRE(seen.size() == 5);  // one move between each pair of the six generations
  for (size_t g = 0; g < seen.size(); ++g) {
    CHECK(seen[g].generation == static_cast<int>(g + 1));
    CHECK(seen[g].evaluations == static_cast<int64_t>(8 * (g + 1)));
    CHECK(seen[g].max_generations == 6);
  }
  CHECK(seen[0].success_rate == 1.0);  // the first generation improves every +inf personal best
  CHECK(seen[1].success_rate == 0.0);  // nobody moved, so nobody improved
  CHECK(swarm.positions() == start);
  CHECK(swarm.velocities().isZero());
}

TEST_CASE("pso: Scatter re-spreads a collapsed swarm and keeps the global best") {
  PsoOptions o;
  o.max_generations = 0;  // driven from outside, as cooperative PSO does
  ParticleSwarm swarm(Box(2, -5, 5), o, 6);
  for (int g = 0; g < 100; ++g) {
    Eigen::VectorXd f(swarm.batch_size());
    for (int i = 0; i < swarm.batch_size(); ++i) f[i] = Sphere(swarm.positions().row(i).transpose());
    swarm.Tell(f);
  }
  CHECK_FALSE(swarm.done());
  const double collapsed = swarm.Spread();
  const double best = swarm.best_fitness();
  const Eigen::VectorXd best_x = swarm.best_position();
  CHECK(collapsed < 0.1);  // from about 1 at the start
  swarm.Scatter();
  CHECK(swarm.Spread() > 0.5);
  CHECK(swarm.best_fitness() == best);
  CHECK(swarm.best_position() == best_x);
  CHECK(swarm.personal_best_fitness().array().isInf().all());
  // The next tell may not lose the kept best, even though every particle is now far from it.
  Eigen::VectorXd f(swarm.batch_size());
  for (int i = 0; i < swarm.batch_size(); ++i) f[i] = Sphere(swarm.positions().row(i).transpose());
  swarm.Tell(f);
  CHECK(swarm.best_fitness() == best);
}

TEST_CASE("pso: misuse is refused") {
  PsoOptions o;
  CHECK_THROWS_AS(ParticleSwarm(Box(0, 0, 1), o, 0), std::invalid_argument);
  SearchBox unbounded = Box(2, 0, 1);
  unbounded.upper[1] = std::numeric_limits<double>::infinity();
  CHECK_THROWS_AS(ParticleSwarm(unbounded, o, 0), std::invalid_argument);
  CHECK_THROWS_AS(ParticleSwarm(Box(2, 1, 0), o, 0), std::invalid_argument);
  SearchBox no_whole{Eigen::VectorXd::Constant(1, 0.2), Eigen::VectorXd::Constant(1, 0.8), {true}};
  CHECK_THROWS_AS(ParticleSwarm(no_whole, o, 0), std::invalid_argument);
  PsoOptions bad = o;
  bad.swarm_size = 0;
  CHECK_THROWS_AS(ParticleSwarm(Box(2, 0, 1), bad, 0), std::invalid_argument);
  bad = o;
  bad.vmax_fraction = 0;
  CHECK_THROWS_AS(ParticleSwarm(Box(2, 0, 1), bad, 0), std::invalid_argument);
  bad = o;
  bad.inertia = nullptr;
  CHECK_THROWS_AS(ParticleSwarm(Box(2, 0, 1), bad, 0), std::invalid_argument);

  o.max_generations = 1;
  ParticleSwarm swarm(Box(2, 0, 1), o, 0);
  CHECK_THROWS_AS(swarm.Tell(Eigen::VectorXd::Zero(3)), std::invalid_argument);
  swarm.Tell(Eigen::VectorXd::Zero(40));
  CHECK(swarm.done());
  CHECK_THROWS_AS(swarm.Tell(Eigen::VectorXd::Zero(0)), std::logic_error);
  CHECK_THROWS_AS(swarm.Scatter(), std::logic_error);
}

// ------------------------------------------------ one rule each: clamp, walls, ties (issue 11)

TEST_CASE("pso: every velocity is clamped to its own dimension's vmax, and the clamp is reached") {
  // Ranges 10 and 2, vmax 0.5 and 0.1; w = 1 and c1 = c2 = 4 make the raw velocities grow far
  // past vmax, so the clamp acts on most moves.
  SearchBox box{Eigen::Vector2d(0, -1), Eigen::Vector2d(10, 1), {}};
  PsoOptions o;
  o.swarm_size = 20;
  o.max_generations = 30;
  o.vmax_fraction = 0.05;
  o.inertia = std::make_shared<cicada::numerics::ConstantInertia>(1.0);
  o.c1 = o.c2 = 4.0;
  ParticleSwarm swarm(box, o, 9);
  const Eigen::Vector2d vmax(0.5, 0.1);
  // Initial velocities: uniform in [-vmax, vmax] per dimension.
  for (int j = 0; j < 2; ++j) {
    const double top = swarm.velocities().col(j).cwiseAbs().maxCoeff();
    CHECK(top <= vmax[j]);
    CHECK(top > 0.5 * vmax[j]);
  }
  int64_t over = 0, moved_by_other = 0, at_clamp[2] = {0, 0};
  while (true) {
    const ParticleSwarm::Matrix before = swarm.positions();
    Eigen::VectorXd f(swarm.batch_size());
    for (int i = 0; i < swarm.batch_size(); ++i)
      f[i] = std::pow(before(i, 0) - 7, 2) + std::pow(before(i, 1) - 0.3, 2);
    swarm.Tell(f);
    if (swarm.done()) break;
    for (int i = 0; i < swarm.size(); ++i)
      for (int j = 0; j < 2; ++j) {
        const double v = swarm.velocities()(i, j), x = swarm.positions()(i, j);
        over += std::abs(v) > vmax[j];
        at_clamp[j] += std::abs(v) == vmax[j];
        // Off the walls, the particle moved by exactly its (clamped) velocity (eq. 14).
        if (x != box.lower[j] && x != box.upper[j]) moved_by_other += x != before(i, j) + v;
      }
  }
  CHECK(over == 0);
  CHECK(moved_by_other == 0);
  CHECK(at_clamp[0] > 0);  // the clamp is vmax itself, not some smaller bound
  CHECK(at_clamp[1] > 0);
}

TEST_CASE("pso: a particle leaving the box stops on the wall with zero velocity (absorbing, not reflecting)") {
  // The minimum of x0 + x1 is the lower corner: the swarm keeps running into the lower walls.
  const SearchBox box = Box(2, 0, 1);
  PsoOptions o;
  o.swarm_size = 15;
  o.max_generations = 40;
  o.vmax_fraction = 0.5;
  ParticleSwarm swarm(box, o, 21);
  int64_t outside = 0, on_wall = 0, wall_with_speed = 0, inside_not_moved_by_v = 0;
  while (true) {
    const ParticleSwarm::Matrix before = swarm.positions();
    Eigen::VectorXd f(swarm.batch_size());
    for (int i = 0; i < swarm.batch_size(); ++i) f[i] = before.row(i).sum();
    swarm.Tell(f);
    if (swarm.done()) break;
    for (int i = 0; i < swarm.size(); ++i)
      for (int j = 0; j < 2; ++j) {
        const double x = swarm.positions()(i, j), v = swarm.velocities()(i, j);
        outside += x < 0 || x > 1;
        if (x == 0 || x == 1) {
          ++on_wall;
          wall_with_speed += v != 0;
        } else {
          // A reflected particle would be inside, but not where its velocity took it.
          inside_not_moved_by_v += x != before(i, j) + v;
        }
      }
  }
  CHECK(outside == 0);
  CHECK(on_wall > 0);
  CHECK(wall_with_speed == 0);
  CHECK(inside_not_moved_by_v == 0);
  CHECK(swarm.best_position() == Eigen::Vector2d(0, 0));
}

TEST_CASE("pso: equal fitnesses keep the first particle as the global best and the old personal bests") {
  PsoOptions o;
  o.swarm_size = 6;
  o.max_generations = 5;
  ParticleSwarm swarm(Box(3, -1, 1), o, 4);
  // Generation 0: particles 1, 3 and 4 tie for the best; particle 1 is the first of them.
  const ParticleSwarm::Matrix first = swarm.positions();
  Eigen::VectorXd f(6);
  f << 3, 1, 2, 1, 1, 5;
  swarm.Tell(f);
  CHECK(swarm.best_fitness() == 1);
  CHECK(swarm.best_position() == first.row(1).transpose());
  // Later generations: every particle ties with its own personal best and with the global best,
  // so nothing is replaced (eq. 15 and 16 are strict).
  const ParticleSwarm::Matrix pbest = swarm.personal_best_positions();
  while (!swarm.done()) swarm.Tell(f);
  CHECK(swarm.personal_best_positions() == pbest);
  CHECK(swarm.personal_best_fitness() == f);
  CHECK(swarm.best_position() == first.row(1).transpose());
}
