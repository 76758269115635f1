// The benchmark objectives: known minima and values, and the grouped function's structure.
#include <doctest/doctest.h>

#include <cmath>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include <Eigen/LU>

#include "cicada/numerics/optimization/test_functions.hpp"

using cicada::numerics::Ackley;
using cicada::numerics::Elliptic;
using cicada::numerics::EvaluateBase;
using cicada::numerics::GroupBase;
using cicada::numerics::GroupBaseFromString;
using cicada::numerics::GroupedFunction;
using cicada::numerics::GroupedFunctionOptions;
using cicada::numerics::Griewank;
using cicada::numerics::Rastrigin;
using cicada::numerics::Rosenbrock;
using cicada::numerics::Sphere;

namespace {

const GroupBase kAllBases[] = {GroupBase::Sphere,     GroupBase::Elliptic, GroupBase::Rastrigin,
                               GroupBase::Rosenbrock, GroupBase::Ackley,   GroupBase::Griewank};

GroupedFunctionOptions Grouped(std::vector<int> sizes, GroupBase base, uint64_t seed = 1) {
  GroupedFunctionOptions o;
  o.group_sizes = std::move(sizes);
  o.base = base;
  o.seed = seed;
  return o;
}

}  // namespace

TEST_CASE("test functions: the global minima are 0 at the known points") {
  for (int n : {1, 2, 5, 30}) {
    CAPTURE(n);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n), one = Eigen::VectorXd::Ones(n);
    CHECK(Sphere(zero) == 0);
    CHECK(Rastrigin(zero) == 0);
    CHECK(std::abs(Ackley(zero)) < 1e-14);
    CHECK(Griewank(zero) == 0);
    CHECK(Elliptic(zero) == 0);
    CHECK(Rosenbrock(one) == 0);
    for (GroupBase b : kAllBases) CHECK(std::abs(EvaluateBase(b, zero)) < 1e-14);
    // And positive nearby.
    const Eigen::VectorXd near = Eigen::VectorXd::Constant(n, 0.01);
    CHECK(Sphere(near) > 0);
    CHECK(Rastrigin(near) > 0);
    CHECK(Ackley(near) > 0);
    CHECK(Griewank(near) > 0);
    CHECK(Elliptic(near) > 0);
    if (n >= 2) CHECK(Rosenbrock(one + near) > 0);  // 1-D Rosenbrock is the empty sum
  }
}

TEST_CASE("test functions: standard values") {
  CHECK(Sphere(Eigen::Vector2d(1, 2)) == 5);
  CHECK(Rosenbrock(Eigen::Vector2d(0, 0)) == 1);
  CHECK(Rosenbrock(Eigen::Vector3d(-1, 1, 1)) == doctest::Approx(4));
  CHECK(Rastrigin(Eigen::Vector2d(1, 1)) == doctest::Approx(2));
  CHECK(Rastrigin(Eigen::Vector2d(0.5, 0)) == doctest::Approx(20.25));
  // Ackley at (1, ..., 1) does not depend on n: 20 + e - 20 exp(-0.2) - e.
  for (int n : {1, 3, 10})
    CHECK(Ackley(Eigen::VectorXd::Ones(n)) == doctest::Approx(20 - 20 * std::exp(-0.2)).epsilon(1e-12));
  CHECK(Griewank(Eigen::VectorXd::Ones(1)) == doctest::Approx(1 + 1.0 / 4000 - std::cos(1.0)));
  CHECK(Griewank(Eigen::Vector2d(0, std::acos(-1.0) * std::sqrt(2.0))) ==
        doctest::Approx(1 + 2 * std::acos(-1.0) * std::acos(-1.0) / 4000 + 1));
  CHECK(Elliptic(Eigen::Vector3d(1, 1, 1)) == doctest::Approx(1 + 1e3 + 1e6));
  CHECK(Elliptic(Eigen::VectorXd::Ones(1)) == 1);
}

TEST_CASE("test functions: base names round-trip") {
  for (GroupBase b : kAllBases) CHECK(GroupBaseFromString(cicada::numerics::ToString(b)) == b);
  CHECK_THROWS_AS(GroupBaseFromString("schwefel"), std::invalid_argument);
}

TEST_CASE("grouped function: the groups it declares cover every variable once") {
  const GroupedFunction f(Grouped({3, 5, 1, 7}, GroupBase::Elliptic, 4));
  CHECK(f.dim() == 16);
  CHECK(f.n_groups() == 4);
  REQUIRE(f.group_ids().size() == 16);
  const int sizes[] = {3, 5, 1, 7};
  std::set<int> seen;
  for (int g = 0; g < 4; ++g) {
    CHECK(static_cast<int>(f.members(g).size()) == sizes[g]);
    for (int i : f.members(g)) {
      CHECK(f.group_ids()[i] == g);
      CHECK(seen.insert(i).second);
    }
  }
  CHECK(seen.size() == 16);
  // permute = true assigns variables to groups at random; without it the groups are blocks.
  GroupedFunctionOptions blocks = Grouped({3, 5, 1, 7}, GroupBase::Elliptic, 4);
  blocks.permute = false;
  const GroupedFunction b(blocks);
  const std::vector<int> contiguous = {0, 0, 0, 1, 1, 1, 1, 1, 2, 3, 3, 3, 3, 3, 3, 3};
  CHECK(b.group_ids() == contiguous);
  CHECK(f.group_ids() != contiguous);
  CHECK(b.shift() == f.shift());  // the shift does not depend on the grouping
}

TEST_CASE("grouped function: the minimum 0 is at the shift, for every base") {
  for (GroupBase base : kAllBases) {
    CAPTURE(cicada::numerics::ToString(base));
    const GroupedFunction f(Grouped({4, 2, 6}, base, 7));
    CHECK(std::abs(f(f.shift())) < 1e-12);
    CHECK(f.shift().cwiseAbs().maxCoeff() <= 80);
    CHECK(f.shift().cwiseAbs().maxCoeff() > 10);  // really shifted
    CHECK(f(Eigen::VectorXd::Zero(12)) > 1);
    // Moving any single variable away from the shift raises f.
    for (int i = 0; i < 12; ++i) {
      Eigen::VectorXd x = f.shift();
      x[i] += 0.05;
      CHECK(f(x) > 0);
    }
  }
}

TEST_CASE("grouped function: the rotations are orthogonal, and differ between groups and seeds") {
  const GroupedFunction f(Grouped({5, 8, 1}, GroupBase::Rastrigin, 3));
  for (int g = 0; g < 3; ++g) {
    const Eigen::MatrixXd& r = f.rotation(g);
    REQUIRE(r.rows() == static_cast<Eigen::Index>(f.members(g).size()));
    REQUIRE(r.cols() == r.rows());
    const Eigen::MatrixXd eye = Eigen::MatrixXd::Identity(r.rows(), r.cols());
    CHECK((r.transpose() * r - eye).cwiseAbs().maxCoeff() < 1e-12);
    CHECK((r * r.transpose() - eye).cwiseAbs().maxCoeff() < 1e-12);
    CHECK(std::abs(std::abs(r.determinant()) - 1) < 1e-12);
    if (r.rows() > 1) CHECK((r - eye).cwiseAbs().maxCoeff() > 0.1);  // not the identity
  }
  const GroupedFunction same(Grouped({5, 8, 1}, GroupBase::Rastrigin, 3));
  const GroupedFunction other(Grouped({5, 8, 1}, GroupBase::Rastrigin, 4));
  CHECK(same.rotation(1) == f.rotation(1));
  CHECK(same.shift() == f.shift());
  CHECK(same.group_ids() == f.group_ids());
  CHECK(other.rotation(1) != f.rotation(1));
  CHECK(other.shift() != f.shift());
}

TEST_CASE("grouped function: separable exactly along the declared groups") {
  // f(x + a + b) - f(x + a) - f(x + b) + f(x) vanishes when a and b move different groups, and
  // not, in general, when they move two variables of one rotated group.
  const GroupedFunction f(Grouped({3, 4}, GroupBase::Elliptic, 9));
  const Eigen::VectorXd x = f.shift() + Eigen::VectorXd::LinSpaced(7, -1, 1);
  auto interaction = [&](int i, int j) {
    Eigen::VectorXd a = Eigen::VectorXd::Zero(7), b = Eigen::VectorXd::Zero(7);
    a[i] = 0.7;
    b[j] = -0.4;
    return f(x + a + b) - f(x + a) - f(x + b) + f(x);
  };
  const auto& g0 = f.members(0);
  const auto& g1 = f.members(1);
  const double scale = std::abs(f(x));
  for (int i : g0)
    for (int j : g1) CHECK(std::abs(interaction(i, j)) < 1e-9 * scale);
  CHECK(std::abs(interaction(g1[0], g1[1])) > 1e-3);
  CHECK(std::abs(interaction(g0[0], g0[2])) > 1e-3);
}

TEST_CASE("grouped function: without rotation and permutation it is the shifted base") {
  GroupedFunctionOptions o = Grouped({2, 3}, GroupBase::Rastrigin, 5);
  o.rotate = false;
  o.permute = false;
  o.shift_bound = 2;
  const GroupedFunction f(o);
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(5, -1.5, 2.5);
  const Eigen::VectorXd z = x - f.shift();
  CHECK(f(x) == doctest::Approx(Rastrigin(z.head(2)) + Rastrigin(z.tail(3))).epsilon(1e-12));
  CHECK(f.shift().cwiseAbs().maxCoeff() <= 2);
  o.base = GroupBase::Rosenbrock;  // its minimum moved to the shift: z + 1
  const GroupedFunction r(o);
  const Eigen::VectorXd z1 = (x - r.shift()).array() + 1;
  CHECK(r(x) == doctest::Approx(Rosenbrock(z1.head(2)) + Rosenbrock(z1.tail(3))).epsilon(1e-12));
}

TEST_CASE("grouped function: pure and reentrant") {
  const GroupedFunction f(Grouped({10, 10, 10}, GroupBase::Ackley, 2));
  const Eigen::VectorXd x = f.shift() + Eigen::VectorXd::Constant(30, 0.3);
  const double serial = f(x);
  std::vector<double> results(4);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      double v = 0;
      for (int k = 0; k < 200; ++k) v = f(x);
      results[t] = v;
    });
  for (auto& th : threads) th.join();
  for (double v : results) CHECK(v == serial);
  CHECK(f(x) == serial);
}

TEST_CASE("grouped function: misuse is refused") {
  CHECK_THROWS_AS(GroupedFunction(Grouped({}, GroupBase::Sphere)), std::invalid_argument);
  CHECK_THROWS_AS(GroupedFunction(Grouped({3, 0}, GroupBase::Sphere)), std::invalid_argument);
  GroupedFunctionOptions o = Grouped({2}, GroupBase::Sphere);
  o.shift_bound = -1;
  CHECK_THROWS_AS(GroupedFunction{o}, std::invalid_argument);
  const GroupedFunction f(Grouped({2, 2}, GroupBase::Sphere));
  CHECK_THROWS_AS(f(Eigen::VectorXd::Zero(3)), std::invalid_argument);
}
