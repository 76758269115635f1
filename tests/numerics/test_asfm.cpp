// Adaptive symmetric fuzzy means (section 6.2): structure adaptation, RLS against batch least
// squares, drift tracking, and the numerical guards.
#include <doctest/doctest.h>

#include <Eigen/LU>
#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "cicada/numerics/learning/asfm.hpp"
#include "cicada/numerics/learning/fuzzy_means.hpp"

namespace cn = cicada::numerics;

namespace {

cn::InputScaling Box(int n, double lo, double hi) {
  cn::InputScaling s;
  s.min = Eigen::VectorXd::Constant(n, lo);
  s.max = Eigen::VectorXd::Constant(n, hi);
  return s;
}

Eigen::RowVectorXd Row(std::initializer_list<double> v) {
  Eigen::RowVectorXd r(static_cast<Eigen::Index>(v.size()));
  int i = 0;
  for (double d : v) r[i++] = d;
  return r;
}

double F(double a, double b, double drift) { return std::sin(2 * a + drift) * std::cos(1.5 * b) + drift * a; }

}  // namespace

TEST_CASE("ASFM from empty selects the same centres as one SFM pass when nothing is removed") {
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(0, 1);
  cn::AsfmOptions o;
  o.fuzzy_sets = 9;
  o.n_d = 1 << 30;
  o.n_s = 100;
  cn::AdaptiveSfm a(Box(3, 0, 1), 1, o);
  Eigen::MatrixXd x(800, 3);
  for (int k = 0; k < x.rows(); ++k) {
    for (int i = 0; i < 3; ++i) x(k, i) = u(rng);
    const auto step = a.Update(x.row(k), Row({x(k, 0) + x(k, 1) * x(k, 2)}));
    CHECK_FALSE(step.rejected);
    CHECK_FALSE(step.removed);
  }
  const auto sfm = cn::SelectCentres(x, 9);
  CHECK(a.Model().centres() == sfm);
  CHECK(a.centres() == sfm.rows());
  CHECK(a.samples() == 800);
}

TEST_CASE("RLS (eqs. 153-155) with lambda = 1 reproduces batch least squares") {
  // A fixed structure: a trained model covering the box, a window long enough to keep all data.
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixXd x0(400, 2), y0(400, 1);
  for (int k = 0; k < 400; ++k) {
    x0(k, 0) = u(rng);
    x0(k, 1) = u(rng);
    y0(k, 0) = F(x0(k, 0), x0(k, 1), 0);
  }
  cn::SfmOptions so;
  so.fuzzy_sets = 6;
  const auto model = cn::TrainSfm(x0, y0, so);
  cn::AsfmOptions o;
  o.n_s = 10000;
  o.n_d = 1 << 30;
  o.lambda = 1.0;
  o.ridge_relative = 1e-14;
  cn::AdaptiveSfm a(model, o, x0, y0);
  Eigen::MatrixXd x1(600, 2), y1(600, 1);
  int rls_steps = 0;
  for (int k = 0; k < 600; ++k) {
    x1(k, 0) = u(rng);
    x1(k, 1) = u(rng);
    y1(k, 0) = F(x1(k, 0), x1(k, 1), 0.3);  // a different target: the weights must move
    const auto step = a.Update(x1.row(k), y1.row(k));
    if (!step.added && !step.removed) ++rls_steps;
  }
  REQUIRE(a.structural_changes() == 0);
  CHECK(rls_steps == 600);
  Eigen::MatrixXd xa(1000, 2), ya(1000, 1);
  xa << x0, x1;
  ya << y0, y1;
  const auto sc = model.scaling();
  const Eigen::MatrixXd z = cn::ActivationMatrix(sc.NormaliseRows(xa), model.centres());
  const Eigen::MatrixXd w_batch =
      cn::SolveLeastSquares(z, ya, cn::LeastSquaresSolver::CompleteOrthogonalDecomposition);
  const Eigen::MatrixXd w = a.Model().weights();
  CHECK((w - w_batch).norm() <= 1e-6 * w_batch.norm());
  CHECK((w - model.weights()).norm() > 1e-3 * model.weights().norm());
}

TEST_CASE("a centre unassigned for N_d samples is removed (argmin of the history, ERRATA F3)") {
  cn::AsfmOptions o;
  o.fuzzy_sets = 11;
  o.n_d = 50;
  o.n_s = 30;
  cn::AdaptiveSfm a(Box(2, 0, 1), 1, o);
  // k = 1: a sample at one corner creates the first centre.
  auto st = a.Update(Row({0.0, 0.0}), Row({1.0}));
  CHECK(st.added);
  REQUIRE(a.centres() == 1);
  // Then only samples near the opposite corner: one more centre there, the first one idles.
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(0.97, 1.0);
  int64_t removed_at = -1;
  for (int k = 2; k <= 120; ++k) {
    st = a.Update(Row({u(rng), u(rng)}), Row({2.0}));
    if (k == 2) CHECK(st.added);
    if (st.removed) {
      CHECK(removed_at < 0);
      removed_at = k;
    }
    if (k < 51) CHECK(a.centres() == 2);
  }
  // Last assigned at k = 1, removed at the first k with 1 <= k - N_d.
  CHECK(removed_at == 51);
  CHECK(a.centres() == 1);
  CHECK(a.Model().centres()(0, 0) == doctest::Approx(1.0));
  CHECK(a.Model().centres()(0, 1) == doctest::Approx(1.0));
  CHECK(a.Model().weights().allFinite());
}

TEST_CASE("ASFM tracks a drifting function better than the frozen offline model") {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u(-1, 1);
  // Offline: SFM with model selection on the undrifted plant.
  Eigen::MatrixXd x0(2000, 2), y0(2000, 1);
  for (int k = 0; k < 2000; ++k) {
    x0(k, 0) = u(rng);
    x0(k, 1) = u(rng);
    y0(k, 0) = F(x0(k, 0), x0(k, 1), 0);
  }
  cn::SelectionOptions so;
  so.s_min = 4;
  so.s_max = 16;
  const auto sel = cn::SelectSfmModel(x0, y0, so);
  const cn::RbfNetwork frozen = sel.model;
  cn::AsfmOptions o;
  o.fuzzy_sets = sel.best_s;
  o.n_s = 300;
  o.n_d = 1000;
  o.lambda = 0.98;
  cn::AdaptiveSfm a(frozen, o, x0.bottomRows(300), y0.bottomRows(300));
  // Online: the plant drifts slowly; errors are a priori (prediction before the update).
  double se_frozen = 0, se_asfm = 0;
  int counted = 0;
  const int steps = 6000;
  for (int k = 0; k < steps; ++k) {
    const double drift = 0.6 * k / steps;
    const Eigen::RowVectorXd x = Row({u(rng), u(rng)});
    const Eigen::RowVectorXd y = Row({F(x[0], x[1], drift)});
    const double ef = (y - frozen.Predict(x))[0];
    const auto st = a.Update(x, y);
    if (k >= steps / 2) {
      se_frozen += ef * ef;
      se_asfm += st.error[0] * st.error[0];
      ++counted;
    }
  }
  const double rmse_frozen = std::sqrt(se_frozen / counted), rmse_asfm = std::sqrt(se_asfm / counted);
  MESSAGE("second half a-priori RMSE: frozen " << rmse_frozen << ", ASFM " << rmse_asfm
                                              << ", centres " << a.centres());
  CHECK(rmse_asfm < 0.2 * rmse_frozen);
  CHECK(a.running_rmse()[0] < 0.2 * rmse_frozen);
  CHECK(a.cumulative_rmse()[0] > 0);
}

TEST_CASE("RLS stays numerically sane over 1e5 updates") {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> noise(0, 0.01);
  cn::AsfmOptions o;
  o.fuzzy_sets = 8;
  o.n_s = 50;
  o.n_d = 1000;
  o.lambda = 0.91;  // Table 20
  cn::AdaptiveSfm a(Box(2, 0, 1), 1, o);
  for (int k = 0; k < 100000; ++k) {
    Eigen::RowVectorXd x;
    // Alternate rich excitation with stretches of a constant input (no excitation: with
    // lambda = 0.91, P would grow like 0.91^-500 ~ 1e20 without the trace bound). The stretches
    // are shorter than N_d, so the structure survives them; the run ends excited.
    if (k % 3500 < 3000) x = Row({u(rng), u(rng)});
    else x = Row({0.5, 0.5});
    const auto st = a.Update(x, Row({F(x[0], x[1], 0) + noise(rng)}));
    REQUIRE(st.error.allFinite());
  }
  const Eigen::MatrixXd p = a.p();
  CHECK(p.allFinite());
  CHECK(p == p.transpose());
  CHECK(p.diagonal().minCoeff() > 0);
  CHECK(p.diagonal().sum() <= o.p_trace_max * (1 + 1e-12));
  CHECK(a.Model().weights().allFinite());
  // Still a good model where it was excited (on a fresh excitation phase).
  double se = 0;
  for (int k = 0; k < 500; ++k) {
    const Eigen::RowVectorXd x = Row({u(rng), u(rng)});
    const double e = F(x[0], x[1], 0) - a.Predict(x)[0];
    se += e * e;
  }
  MESSAGE("RMSE after 1e5 updates: " << std::sqrt(se / 500) << ", centres " << a.centres()
                                     << ", P resets " << a.p_resets());
  CHECK(std::sqrt(se / 500) < 0.1);
}

TEST_CASE("ASFM refuses bad samples and bad options") {
  cn::AsfmOptions o;
  cn::AdaptiveSfm a(Box(2, -1, 1), 1, o);
  const auto st = a.Update(Row({std::nan(""), 0.0}), Row({1.0}));
  CHECK(st.rejected);
  CHECK(a.samples() == 0);
  CHECK(a.centres() == 0);
  CHECK_THROWS(a.Update(Row({0.0}), Row({1.0})));
  o.lambda = 1.5;
  CHECK_THROWS(cn::AdaptiveSfm(Box(2, -1, 1), 1, o));
  // Samples outside the box do not duplicate the boundary centre.
  cn::AdaptiveSfm b(Box(1, 0, 1), 1, cn::AsfmOptions{});
  b.Update(Row({5.0}), Row({1.0}));
  b.Update(Row({6.0}), Row({1.0}));
  CHECK(b.centres() == 1);
}

TEST_CASE("after every structural change W and P are the ridge least squares of the window (eqs. 150-152)") {
  // The window's design matrix is kept up to date sample by sample (rows as samples arrive,
  // columns as centres come and go). Check it against a from-scratch solve over the last N_s
  // samples, right after each change, for additions and removals alike.
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(0, 1);
  cn::AsfmOptions o;
  o.fuzzy_sets = 7;
  o.n_d = 60;  // short, so that centres also go
  o.n_s = 40;
  cn::AdaptiveSfm a(Box(2, 0, 1), 1, o);
  std::vector<Eigen::RowVectorXd> xs, ys;
  int added = 0, removed = 0, checked = 0;
  for (int k = 0; k < 1500; ++k) {
    // A wandering operating point: the visited region drifts, so centres are added and dropped.
    const double cx = 0.5 + 0.4 * std::sin(0.004 * k), cy = 0.5 + 0.4 * std::cos(0.0031 * k);
    const Eigen::RowVectorXd x = Row({std::clamp(cx + 0.1 * (u(rng) - 0.5), 0.0, 1.0),
                                      std::clamp(cy + 0.1 * (u(rng) - 0.5), 0.0, 1.0)});
    const Eigen::RowVectorXd y = Row({F(x[0], x[1], 0)});
    xs.push_back(x);
    ys.push_back(y);
    const auto st = a.Update(x, y);
    added += st.added;
    removed += st.removed;
    if (!(st.added || st.removed) || k < o.n_s || checked >= 40) continue;
    ++checked;
    const auto model = a.Model();
    Eigen::MatrixXd wx(o.n_s, 2), wy(o.n_s, 1);
    for (int r = 0; r < o.n_s; ++r) {
      wx.row(r) = xs[xs.size() - o.n_s + r];
      wy.row(r) = ys[ys.size() - o.n_s + r];
    }
    const Eigen::MatrixXd z = cn::ActivationMatrix(model.scaling().NormaliseRows(wx), model.centres());
    const double eps = std::max(o.ridge_absolute, o.ridge_relative * z.colwise().squaredNorm().mean());
    const Eigen::Index l = z.cols();
    Eigen::MatrixXd za(o.n_s + l, l), ya = Eigen::MatrixXd::Zero(o.n_s + l, 1);
    za << z, std::sqrt(eps) * Eigen::MatrixXd::Identity(l, l);
    ya.topRows(o.n_s) = wy;
    const Eigen::MatrixXd w_ref = za.completeOrthogonalDecomposition().solve(ya);
    const Eigen::MatrixXd p_ref = (z.transpose() * z + eps * Eigen::MatrixXd::Identity(l, l)).inverse();
    CAPTURE(k);
    CHECK((model.weights() - w_ref).norm() <= 1e-9 * w_ref.norm());
    CHECK((a.p() - p_ref).norm() <= 1e-8 * p_ref.norm());
  }
  MESSAGE(added << " additions, " << removed << " removals, " << checked << " re-solves checked");
  CHECK(added > 5);
  CHECK(removed > 5);
  CHECK(checked >= 10);
}

// Issue 28, item 2: data in a small patch of a wide universe (as the CSTR's pre-training data in
// the operating box) give a few centres, whose thin-plate sum cannot hold an affine map's slopes;
// with the affine tail the window least squares fits it, and the local gains are right.
TEST_CASE("ASFM affine tail: an affine target is fitted with its gains, and without it the gains are wrong") {
  const auto fit = [](bool tail) {
    cn::AsfmOptions o;
    o.fuzzy_sets = 5, o.n_s = 200, o.lambda = 1.0, o.affine_tail = tail;
    cn::AdaptiveSfm a(Box(2, 0.0, 10.0), 1, o);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(4.0, 5.0);
    for (int k = 0; k < 300; ++k) {
      const double x0 = u(rng), x1 = u(rng);
      a.Update(Row({x0, x1}), Row({1 + 2 * x0 - 3 * x1}));
    }
    return a;
  };
  const auto gains = [](const cn::AdaptiveSfm& a) {
    const double h = 1e-4, x0 = 4.5, x1 = 4.5;
    return std::pair<double, double>{(a.Predict(Row({x0 + h, x1}))[0] - a.Predict(Row({x0 - h, x1}))[0]) / (2 * h),
                                     (a.Predict(Row({x0, x1 + h}))[0] - a.Predict(Row({x0, x1 - h}))[0]) / (2 * h)};
  };
  const cn::AdaptiveSfm with = fit(true), without = fit(false);
  const auto [g0, g1] = gains(with);
  const auto [n0, n1] = gains(without);
  CHECK(with.tail().rows() == 3);
  CHECK(without.tail().rows() == 0);
  CHECK(with.weights().rows() == with.centres());
  CHECK(g0 == doctest::Approx(2.0).epsilon(1e-4));
  CHECK(g1 == doctest::Approx(-3.0).epsilon(1e-4));
  CHECK(std::abs(with.Predict(Row({4.2, 4.9}))[0] - (1 + 8.4 - 14.7)) < 1e-4);
  CHECK(std::abs(n0 - 2.0) + std::abs(n1 + 3.0) > 0.1);
  // The snapshot is the network without its tail.
  CHECK(with.Model().weights().rows() == with.centres());
}
