// RBF network (eqs. 1-4), symmetric fuzzy means (eqs. 6-12), least squares and model selection,
// checked against brute-force references written from the equations.
#include <doctest/doctest.h>

#include <Eigen/Cholesky>
#include <Eigen/QR>

#include <cmath>
#include <cstdio>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "cicada/numerics/learning/fuzzy_means.hpp"
#include "cicada/numerics/learning/rbf_network.hpp"

namespace cn = cicada::numerics;

namespace {

double Smooth(double a, double b) { return std::sin(2 * a) * std::cos(1.5 * b) + 0.3 * a * b; }

void UniformData(int k, int n, uint64_t seed, Eigen::MatrixXd& x, Eigen::MatrixXd& y) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  x.resize(k, n);
  y.resize(k, 1);
  for (int r = 0; r < k; ++r) {
    for (int i = 0; i < n; ++i) x(r, i) = u(rng);
    y(r, 0) = Smooth(x(r, 0), n > 1 ? x(r, 1) : 0.0);
  }
}

// The one-pass selection exactly as written: scan all selected subspaces with eq. (12), evaluated
// in grid units (rd^2 = sum (j_i - xn_i (s-1))^2 / N), so that samples exactly at rd = 1 (the
// extremes of the normalised range) count as covered without rounding noise.
std::vector<std::vector<int>> NaiveSfm(const Eigen::MatrixXd& xn, int s) {
  const int n = static_cast<int>(xn.cols());
  const double da = 1.0 / (s - 1);
  std::vector<std::vector<int>> sel;
  for (int k = 0; k < xn.rows(); ++k) {
    bool covered = false;
    for (const auto& j : sel) {
      double d2 = 0;
      for (int i = 0; i < n; ++i) d2 += (j[i] - xn(k, i) * (s - 1)) * (j[i] - xn(k, i) * (s - 1));
      if (d2 <= n) {
        covered = true;
        break;
      }
    }
    if (covered) continue;
    std::vector<int> j(n);
    for (int i = 0; i < n; ++i) {
      // argmax of eq. (8), first maximum
      int best = 0;
      double bm = -1;
      for (int c = 0; c < s; ++c) {
        const double m = std::max(0.0, 1 - std::abs(xn(k, i) - c * da) / da);
        if (m > bm) {
          bm = m;
          best = c;
        }
      }
      j[i] = best;
    }
    sel.push_back(j);
  }
  return sel;
}

}  // namespace

TEST_CASE("thin plate activation of eq. (1)") {
  CHECK(cn::ThinPlateActivation(0.0) == 0.0);
  CHECK(cn::ThinPlateActivation(1.0) == doctest::Approx(std::log(2.0)));
  CHECK(cn::ThinPlateActivation(2.0) == doctest::Approx(4 * std::log(3.0)));
  Eigen::ArrayXd mu(6);
  mu << 0, 1e-9, 0.1, 0.5, 1.3, 2.7;
  const Eigen::ArrayXd v = cn::ThinPlateFromSquared(mu.square());
  for (int i = 0; i < mu.size(); ++i)
    CHECK(v[i] == doctest::Approx(cn::ThinPlateActivation(mu[i])).epsilon(1e-14));
}

TEST_CASE("fuzzy partition: memberships of eq. (8) and the nearest set") {
  cn::FuzzyPartition p{5};  // centres 0, .25, .5, .75, 1
  CHECK(p.width() == doctest::Approx(0.25));
  CHECK(p.Membership(1, 0.25) == doctest::Approx(1));
  CHECK(p.Membership(1, 0.375) == doctest::Approx(0.5));
  CHECK(p.Membership(1, 0.6) == 0);
  CHECK(p.Nearest(0.0) == 0);
  CHECK(p.Nearest(0.12) == 0);
  CHECK(p.Nearest(0.125) == 0);  // tie: the first maximum
  CHECK(p.Nearest(0.13) == 1);
  CHECK(p.Nearest(1.0) == 4);
  CHECK(p.Nearest(-3.0) == 0);
  CHECK(p.Nearest(7.0) == 4);
}

TEST_CASE("SFM selection equals the plain scan and covers every training sample") {
  for (int n : {1, 2, 3, 5}) {
    Eigen::MatrixXd x, y;
    UniformData(1500, n, 11 + n, x, y);
    const Eigen::MatrixXd xn = cn::InputScaling::FromData(x).NormaliseRows(x);
    for (int s : {2, 4, 9, 23}) {
      CAPTURE(n);
      CAPTURE(s);
      const auto c = cn::SelectCentres(xn, s);
      const auto ref = NaiveSfm(xn, s);
      REQUIRE(c.rows() == static_cast<Eigen::Index>(ref.size()));
      const double da = 1.0 / (s - 1);
      std::set<std::vector<int>> unique;
      for (int l = 0; l < c.rows(); ++l) {
        std::vector<int> j(n);
        for (int i = 0; i < n; ++i) {
          j[i] = static_cast<int>(std::lround(c(l, i) / da));
          CHECK(c(l, i) == doctest::Approx(ref[l][i] * da));
        }
        unique.insert(j);
      }
      CHECK(unique.size() == ref.size());
      int uncovered = 0;
      for (int k = 0; k < xn.rows(); ++k) {
        double best = 1e300;
        for (int l = 0; l < c.rows(); ++l) best = std::min(best, cn::RelativeDistance(c.row(l), xn.row(k), s));
        if (best > 1 + 1e-12) ++uncovered;
      }
      CHECK(uncovered == 0);
    }
  }
}

TEST_CASE("SFM is deterministic: one pass, same data, same centres and weights") {
  Eigen::MatrixXd x, y;
  UniformData(1200, 2, 5, x, y);
  cn::SfmOptions o;
  o.fuzzy_sets = 12;
  const auto a = cn::TrainSfm(x, y, o);
  const auto b = cn::TrainSfm(x, y, o);
  CHECK(a.centres() == b.centres());
  CHECK(a.weights() == b.weights());
  CHECK(a.fuzzy_sets() == 12);
}

TEST_CASE("model selection fits a smooth 2-D function (50/25/25 split)") {
  Eigen::MatrixXd x, y;
  UniformData(3000, 2, 2024, x, y);
  cn::SelectionOptions o;
  o.s_min = 4;
  o.s_max = 30;
  const auto r = cn::SelectSfmModel(x, y, o);
  CHECK(r.split.train.size() == 1500);
  CHECK(r.split.validation.size() == 750);
  CHECK(r.split.test.size() == 750);
  REQUIRE(r.curve.size() == 27);
  for (size_t i = 0; i < r.curve.size(); ++i) CHECK(r.curve[i].s == 4 + static_cast<int>(i));
  // The chosen s has the minimum validation RMSE of the curve.
  double best = 1e300;
  for (const auto& p : r.curve) best = std::min(best, p.validation_rmse[0]);
  CHECK(r.curve[r.best_s - 4].validation_rmse[0] == best);
  CHECK(r.model.centres_count() == r.curve[r.best_s - 4].centres);
  // The target spans about [-1.3, 1.3]; a good RBF fit is two to three decades better.
  MESSAGE("best s = " << r.best_s << ", centres = " << r.model.centres_count()
                      << ", test RMSE = " << r.test.rmse[0] << ", test MAE = " << r.test.mae[0]);
  CHECK(r.best_s > 8);
  CHECK(r.test.rmse[0] < 5e-3);
  CHECK(r.test.mae[0] < r.test.rmse[0] + 1e-15);
  // s = 4 underfits clearly.
  CHECK(r.curve.front().validation_rmse[0] > 10 * r.validation.rmse[0]);
  // Threads change nothing.
  o.threads = 2;
  const auto r2 = cn::SelectSfmModel(x, y, o);
  CHECK(r2.best_s == r.best_s);
  CHECK(r2.model.weights() == r.model.weights());
  for (size_t i = 0; i < r.curve.size(); ++i) CHECK(r2.curve[i].criterion == r.curve[i].criterion);
}

TEST_CASE("several outputs share the centres and solve column by column") {
  Eigen::MatrixXd x, y1;
  UniformData(1000, 2, 9, x, y1);
  Eigen::MatrixXd y(x.rows(), 2);
  y.col(0) = y1.col(0);
  y.col(1) = (x.col(0).array() * 3).cos() + x.col(1).array().square();
  cn::SfmOptions o;
  o.fuzzy_sets = 14;
  const auto both = cn::TrainSfm(x, y, o);
  const auto first = cn::TrainSfm(x, y.col(0), o);
  REQUIRE(both.outputs() == 2);
  CHECK(both.centres() == first.centres());
  CHECK((both.weights().col(0) - first.weights().col(0)).norm() <=
        1e-9 * first.weights().col(0).norm());
  const Eigen::MatrixXd pred = both.PredictBatch(x);
  const auto e = cn::ComputeErrors(pred, y);
  CHECK(e.rmse[0] < 0.02);
  CHECK(e.rmse[1] < 0.02);
  // Single-sample prediction agrees with the batch.
  for (int k = 0; k < 20; ++k)
    CHECK((both.Predict(x.row(k)) - pred.row(k)).norm() <= 1e-12 * (1 + pred.row(k).norm()));
}

TEST_CASE("least squares solvers agree, and rank deficiency is survived") {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g;
  Eigen::MatrixXd z(60, 8), y(60, 2);
  for (int r = 0; r < 60; ++r) {
    for (int c = 0; c < 8; ++c) z(r, c) = g(rng);
    y(r, 0) = g(rng);
    y(r, 1) = g(rng);
  }
  const auto ref = cn::SolveLeastSquares(z, y, cn::LeastSquaresSolver::CompleteOrthogonalDecomposition);
  for (auto s : {cn::LeastSquaresSolver::Auto, cn::LeastSquaresSolver::ColPivHouseholderQr,
                 cn::LeastSquaresSolver::HouseholderQr})
    CHECK((cn::SolveLeastSquares(z, y, s) - ref).norm() < 1e-10);
  // Normal equations hold: Z^T (Z W - Y) = 0.
  CHECK((z.transpose() * (z * ref - y)).norm() < 1e-10);
  // Duplicate column: Auto falls back to the minimum-norm solution.
  z.col(7) = z.col(3);
  const auto w = cn::SolveLeastSquares(z, y, cn::LeastSquaresSolver::Auto);
  CHECK(w.allFinite());
  CHECK(std::abs(w(7, 0) - w(3, 0)) < 1e-8);
  CHECK((z.transpose() * (z * w - y)).norm() < 1e-9);
}

TEST_CASE("Auto least squares (refined normal equations) agrees with Householder QR to rounding") {
  // An SFM design matrix of the ill-conditioned kind the model search meets at large s.
  Eigen::MatrixXd x, y;
  UniformData(3000, 2, 31, x, y);
  const Eigen::MatrixXd xn = cn::InputScaling::FromData(x).NormaliseRows(x);
  for (int s : {8, 20, 36}) {
    CAPTURE(s);
    const Eigen::MatrixXd z = cn::ActivationMatrix(xn, cn::SelectCentres(xn, s));
    const auto hh = cn::SolveLeastSquares(z, y, cn::LeastSquaresSolver::HouseholderQr);
    const auto ts = cn::SolveLeastSquares(z, y, cn::LeastSquaresSolver::TallSkinnyQr);
    const auto au = cn::SolveLeastSquares(z, y, cn::LeastSquaresSolver::Auto);
    const double qr_spread = (ts - hh).norm() / hh.norm();  // how much two QRs differ
    MESSAGE("s = " << s << ", L = " << z.cols() << ": |auto - hh| / |hh| = " << (au - hh).norm() / hh.norm()
                   << ", |tsqr - hh| / |hh| = " << qr_spread);
    CHECK((au - hh).norm() <= std::max(1e-12, 20 * qr_spread) * hh.norm());
    CHECK((z * au - y).norm() == doctest::Approx((z * hh - y).norm()).epsilon(1e-12));
  }
}

TEST_CASE("Auto least squares falls back to a QR when the normal equations are too ill-conditioned") {
  // Z = U diag(1 .. 1e-8) V^T with random orthonormal U, V: cond(Z) = 1e8, so cond(Z)^2 u > 1 and
  // the refinement of the normal equations diverges (a mere column scaling would not do: Cholesky
  // is blind to it). The answer must be the QR's all the same.
  std::mt19937_64 rng(12);
  std::normal_distribution<double> g;
  Eigen::MatrixXd a(300, 17), b(17, 17), y(300, 1);
  for (int r = 0; r < 300; ++r) {
    for (int c = 0; c < 17; ++c) a(r, c) = g(rng);
    y(r, 0) = g(rng);
  }
  for (int r = 0; r < 17; ++r)
    for (int c = 0; c < 17; ++c) b(r, c) = g(rng);
  const Eigen::MatrixXd u = Eigen::HouseholderQR<Eigen::MatrixXd>(a).householderQ() * Eigen::MatrixXd::Identity(300, 17);
  const Eigen::MatrixXd v = Eigen::HouseholderQR<Eigen::MatrixXd>(b).householderQ();
  Eigen::VectorXd sv(17);
  for (int c = 0; c < 17; ++c) sv[c] = std::pow(10.0, -0.5 * c);
  const Eigen::MatrixXd z = u * sv.asDiagonal() * v.transpose();
  const auto hh = cn::SolveLeastSquares(z, y, cn::LeastSquaresSolver::HouseholderQr);
  const auto au = cn::SolveLeastSquares(z, y, cn::LeastSquaresSolver::Auto);
  // Forward error of a backward-stable solution: about cond(Z) u = 1e-8 relative.
  CHECK((au - hh).norm() <= 1e-6 * hh.norm());
  // The refined normal equations would be off by O(1) here.
  Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(17, 17);
  gram.selfadjointView<Eigen::Lower>().rankUpdate(z.transpose());
  const Eigen::MatrixXd ne = gram.selfadjointView<Eigen::Lower>().llt().solve(z.transpose() * y);
  CHECK((ne - hh).norm() > 1e-3 * hh.norm());
}

TEST_CASE("deterministic train / validation / test split") {
  const auto a = cn::SplitData(103, 0.5, 0.25, cn::SplitMode::Shuffled, 42);
  const auto b = cn::SplitData(103, 0.5, 0.25, cn::SplitMode::Shuffled, 42);
  const auto c = cn::SplitData(103, 0.5, 0.25, cn::SplitMode::Shuffled, 43);
  CHECK(a.train == b.train);
  CHECK(a.test == b.test);
  CHECK(a.train != c.train);
  CHECK(a.train.size() == 51);
  CHECK(a.validation.size() == 25);
  CHECK(a.test.size() == 27);
  std::set<int> all(a.train.begin(), a.train.end());
  all.insert(a.validation.begin(), a.validation.end());
  all.insert(a.test.begin(), a.test.end());
  CHECK(all.size() == 103);
  const auto d = cn::SplitData(8, 0.5, 0.25, cn::SplitMode::Contiguous, 0);
  CHECK(d.train == std::vector<int>{0, 1, 2, 3});
  CHECK(d.validation == std::vector<int>{4, 5});
  CHECK(d.test == std::vector<int>{6, 7});
  CHECK_THROWS_AS(cn::SplitData(3, 0.2, 0.2, cn::SplitMode::Contiguous, 0), std::invalid_argument);
}

TEST_CASE("JSON round trip predicts identically") {
  Eigen::MatrixXd x, y;
  UniformData(800, 2, 77, x, y);
  cn::SfmOptions o;
  o.fuzzy_sets = 17;
  const auto m = cn::TrainSfm(x, y, o);
  const auto back = cn::RbfNetwork::FromJson(m.ToJson());
  CHECK(back.fuzzy_sets() == 17);
  CHECK(back.scaling().min == m.scaling().min);
  CHECK(back.scaling().max == m.scaling().max);
  CHECK(back.centres() == m.centres());
  CHECK(back.weights() == m.weights());
  CHECK(back.PredictBatch(x) == m.PredictBatch(x));
  CHECK(back.Predict(x.row(3)) == m.Predict(x.row(3)));
  const std::string path = "/tmp/cicada_test_rbf_roundtrip.json";
  m.Save(path);
  const auto loaded = cn::RbfNetwork::Load(path);
  std::remove(path.c_str());
  CHECK(loaded.PredictBatch(x) == m.PredictBatch(x));
  CHECK_THROWS_AS(cn::RbfNetwork::FromJson("{\"format\":\"other\"}"), std::invalid_argument);
  CHECK_THROWS_AS(cn::RbfNetwork::FromJson("not json"), std::invalid_argument);
}

TEST_CASE("bad inputs are refused") {
  Eigen::MatrixXd x(4, 2), y(3, 1);
  x.setRandom();
  y.setRandom();
  cn::SfmOptions o;
  CHECK_THROWS_AS(cn::TrainSfm(x, y, o), std::invalid_argument);
  Eigen::MatrixXd y4(4, 1);
  y4.setRandom();
  y4(2, 0) = std::nan("");
  CHECK_THROWS_AS(cn::TrainSfm(x, y4, o), std::invalid_argument);
  o.fuzzy_sets = 1;
  y4(2, 0) = 0;
  CHECK_THROWS_AS(cn::TrainSfm(x, y4, o), std::invalid_argument);
}
