// Summary statistics and t-tests, checked against an independent computation: the two-sided
// p-value integrated numerically from the Student t density (no Boost), and textbook values.
#include <cmath>
#include <vector>

#include <doctest/doctest.h>

#include "cicada/numerics/optimization/statistics.hpp"

using namespace cicada::numerics;

namespace {

// 2 * integral_{|t|}^{inf} f(x; df) dx by composite Simpson after x = |t| + u / (1 - u).
double IndependentP(double t, double df) {
  const double c = std::exp(std::lgamma((df + 1) / 2) - std::lgamma(df / 2)) / std::sqrt(df * M_PI);
  auto pdf = [&](double x) { return c * std::pow(1 + x * x / df, -(df + 1) / 2); };
  auto g = [&](double u) {
    if (u >= 1) return 0.0;
    const double x = std::fabs(t) + u / (1 - u);
    return pdf(x) / ((1 - u) * (1 - u));
  };
  const int n = 200000;  // even
  const double h = 1.0 / n;
  double s = g(0) + g(1);
  for (int i = 1; i < n; ++i) s += g(i * h) * (i % 2 ? 4 : 2);
  return 2 * s * h / 3;
}

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / v.size();
}

double Var(const std::vector<double>& v) {
  double m = Mean(v), s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return s / (v.size() - 1);
}

}  // namespace

TEST_CASE("summary statistics") {
  Summary s = Summarise({3, 1, 4, 1, 5});
  CHECK(s.n == 5);
  CHECK(s.mean == doctest::Approx(2.8));
  CHECK(s.std == doctest::Approx(std::sqrt(3.2)));
  CHECK(s.best == 1);
  CHECK(s.worst == 5);
  CHECK(s.median == 3);
  CHECK(Summarise({1, 2, 3, 4}).median == 2.5);
}

TEST_CASE("t-test p-values match an independent numerical integration") {
  const std::vector<double> a = {8.29, 8.31, 8.35, 8.28, 8.40, 8.33, 8.30, 8.36, 8.29, 8.32};
  const std::vector<double> b = {8.41, 8.38, 8.52, 8.36, 8.47, 8.61, 8.39, 8.44, 8.50, 8.43, 8.45, 8.37};
  // Student: pooled variance, df = na + nb - 2.
  const double na = a.size(), nb = b.size();
  const double pooled = ((na - 1) * Var(a) + (nb - 1) * Var(b)) / (na + nb - 2);
  const double t_student = (Mean(a) - Mean(b)) / std::sqrt(pooled * (1 / na + 1 / nb));
  TTest st = StudentTTest(a, b);
  REQUIRE(st.valid);
  CHECK(st.t == doctest::Approx(t_student).epsilon(1e-12));
  CHECK(st.df == 20);
  CHECK(st.p == doctest::Approx(IndependentP(t_student, 20)).epsilon(1e-6));
  // Welch: Welch–Satterthwaite df.
  const double va = Var(a) / na, vb = Var(b) / nb;
  const double t_welch = (Mean(a) - Mean(b)) / std::sqrt(va + vb);
  const double df_welch = (va + vb) * (va + vb) / (va * va / (na - 1) + vb * vb / (nb - 1));
  TTest w = WelchTTest(a, b);
  REQUIRE(w.valid);
  CHECK(w.t == doctest::Approx(t_welch).epsilon(1e-12));
  CHECK(w.df == doctest::Approx(df_welch).epsilon(1e-12));
  CHECK(w.p == doctest::Approx(IndependentP(t_welch, df_welch)).epsilon(1e-6));
  CHECK(w.p < 0.01);  // these samples differ clearly
}

TEST_CASE("textbook value: t = 2, df = 10 gives p = 0.0734") {
  CHECK(IndependentP(2.0, 10) == doctest::Approx(0.07338803).epsilon(1e-6));
  // Equal-size samples with equal variances make Student and Welch agree.
  std::vector<double> a = {1, 2, 3, 4, 5}, b = {3, 4, 5, 6, 7};
  TTest s = StudentTTest(a, b), w = WelchTTest(a, b);
  CHECK(s.t == doctest::Approx(-2.0));
  CHECK(s.p == doctest::Approx(IndependentP(2.0, 8)).epsilon(1e-6));
  CHECK(w.p == doctest::Approx(s.p).epsilon(1e-12));
}

TEST_CASE("one-sample t-test against a fixed value matches an independent integration") {
  // Twenty fitnesses of a stochastic method against one deterministic baseline value (the
  // thesis's COOP-PSO vs PID test, section 5.2.5).
  const std::vector<double> a = {36.1, 33.9, 38.2, 35.0, 40.3, 36.6, 34.8, 37.9, 32.2, 39.1,
                                 35.5, 36.9, 41.0, 33.1, 37.2, 36.0, 38.8, 34.2, 35.9, 39.4};
  const double mu = 40.86;
  const double n = a.size();
  const double t = (Mean(a) - mu) / std::sqrt(Var(a) / n);
  TTest o = OneSampleTTest(a, mu);
  REQUIRE(o.valid);
  CHECK(o.t == doctest::Approx(t).epsilon(1e-12));
  CHECK(o.df == 19);
  CHECK(o.p == doctest::Approx(IndependentP(t, 19)).epsilon(1e-6));
  CHECK(o.p < 1e-4);  // the mean lies far below the baseline
  // Welch's test against a sample of zero spread is the one-sample test (vb = 0 gives the same
  // standard error and df = n - 1).
  TTest w = WelchTTest(a, {mu, mu, mu});
  CHECK(w.t == doctest::Approx(o.t).epsilon(1e-12));
  CHECK(w.df == doctest::Approx(19).epsilon(1e-12));
  CHECK(w.p == doctest::Approx(o.p).epsilon(1e-10));
  // A value at the sample mean gives t = 0, p = 1; symmetric about the mean.
  CHECK(OneSampleTTest(a, Mean(a)).p == doctest::Approx(1.0));
  CHECK(OneSampleTTest(a, Mean(a) + 1).p == doctest::Approx(OneSampleTTest(a, Mean(a) - 1).p).epsilon(1e-12));
  // Textbook: {1, 2, 3, 4, 5} against 1.5: t = 1.5 / sqrt(2.5 / 5) = 2.1213, df = 4.
  TTest b = OneSampleTTest({1, 2, 3, 4, 5}, 1.5);
  CHECK(b.t == doctest::Approx(1.5 / std::sqrt(0.5)).epsilon(1e-12));
  CHECK(b.p == doctest::Approx(IndependentP(1.5 / std::sqrt(0.5), 4)).epsilon(1e-6));
}

TEST_CASE("degenerate samples give no test") {
  CHECK_FALSE(StudentTTest({1}, {1, 2}).valid);
  CHECK_FALSE(WelchTTest({2, 2, 2}, {2, 2, 2}).valid);
  CHECK_FALSE(OneSampleTTest({3}, 1).valid);
  CHECK_FALSE(OneSampleTTest({2, 2, 2}, 1).valid);
  CHECK_FALSE(OneSampleTTest({1, 2, 3}, NAN).valid);
}
