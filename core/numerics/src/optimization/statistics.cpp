#include "cicada/numerics/optimization/statistics.hpp"

#include <algorithm>
#include <cmath>

#include <boost/math/distributions/students_t.hpp>

namespace cicada::numerics {

Summary Summarise(const std::vector<double>& x) {
  Summary s;
  s.n = static_cast<long>(x.size());
  if (x.empty()) return s;
  double sum = 0;
  for (double v : x) sum += v;
  s.mean = sum / s.n;
  double ss = 0;
  for (double v : x) ss += (v - s.mean) * (v - s.mean);
  s.std = s.n > 1 ? std::sqrt(ss / (s.n - 1)) : 0.0;
  std::vector<double> sorted = x;
  std::sort(sorted.begin(), sorted.end());
  s.best = sorted.front();
  s.worst = sorted.back();
  s.median = s.n % 2 ? sorted[s.n / 2] : 0.5 * (sorted[s.n / 2 - 1] + sorted[s.n / 2]);
  return s;
}

namespace {

double TwoSidedP(double t, double df) {
  boost::math::students_t dist(df);
  return 2.0 * boost::math::cdf(boost::math::complement(dist, std::fabs(t)));
}

}  // namespace

TTest StudentTTest(const std::vector<double>& a, const std::vector<double>& b) {
  TTest r;
  Summary sa = Summarise(a), sb = Summarise(b);
  if (sa.n < 2 || sb.n < 2) return r;
  r.df = static_cast<double>(sa.n + sb.n - 2);
  const double pooled = ((sa.n - 1) * sa.std * sa.std + (sb.n - 1) * sb.std * sb.std) / r.df;
  const double se = std::sqrt(pooled * (1.0 / sa.n + 1.0 / sb.n));
  if (!(se > 0)) return r;
  r.t = (sa.mean - sb.mean) / se;
  r.p = TwoSidedP(r.t, r.df);
  r.valid = true;
  return r;
}

TTest WelchTTest(const std::vector<double>& a, const std::vector<double>& b) {
  TTest r;
  Summary sa = Summarise(a), sb = Summarise(b);
  if (sa.n < 2 || sb.n < 2) return r;
  const double va = sa.std * sa.std / sa.n, vb = sb.std * sb.std / sb.n;
  const double se = std::sqrt(va + vb);
  if (!(se > 0)) return r;
  r.t = (sa.mean - sb.mean) / se;
  r.df = (va + vb) * (va + vb) / (va * va / (sa.n - 1) + vb * vb / (sb.n - 1));
  r.p = TwoSidedP(r.t, r.df);
  r.valid = true;
  return r;
}

TTest OneSampleTTest(const std::vector<double>& a, double mu) {
  TTest r;
  Summary sa = Summarise(a);
  if (sa.n < 2 || !std::isfinite(mu)) return r;
  const double se = sa.std / std::sqrt(static_cast<double>(sa.n));
  if (!(se > 0)) return r;
  r.t = (sa.mean - mu) / se;
  r.df = static_cast<double>(sa.n - 1);
  r.p = TwoSidedP(r.t, r.df);
  r.valid = true;
  return r;
}

}  // namespace cicada::numerics
