// Fuzzy means timings (a plain harness; prints figures, asserts nothing):
//  (a) SFM with the full model-selection search s = 4..50 (50/25/25 split) on 10,000 two-input
//      samples, for two data sets: "trajectory" (quadrotor-like (x, xdot) pairs along a flight,
//      the kind of data of section 5.1.3.2) and "uniform" (samples filling the whole input square,
//      the worst case: the centre count grows like s^2). 1 and 2 threads (the fit task's default
//      is 1, task.threads or --threads raise it).
//  (b) ASFM update time per sample on the NARX system of eq. (176) with the 5 inputs of eq. (178),
//      Table 16 parameters (N_d = 1000, N_s = 200, lambda = 1) and s = 11 so that about 100
//      centres are active. Besides the mean over all steps: the median RLS-only step and the mean
//      step that carries a structural change (and so the window re-solve).
// Wall and CPU (all threads of the process) times; medians of several runs.
//   usage: bench_fuzzy_means [runs=5] [asfm_fuzzy_sets=11] [all|sfm|asfm]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <random>
#include <string>
#include <vector>

#include "cicada/numerics/learning/asfm.hpp"
#include "cicada/numerics/learning/fuzzy_means.hpp"

namespace cn = cicada::numerics;
using Clock = std::chrono::steady_clock;

namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

double CpuSeconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

void TrajectoryData(Eigen::MatrixXd& x, Eigen::MatrixXd& y) {
  // Spiral flight (eq. 100) sampled at 0.1 s, a slowly breathing radius (+-10 %) and 5 mm / 5 mm/s
  // tracking noise, so the samples lie on a thin annulus; target: a drag-like
  // uncertainty h(x, xdot) = -0.096 xdot |xdot| + 0.05 sin(3 x) (smooth, nonlinear).
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0, 0.005);
  const int k = 10000;
  x.resize(k, 2);
  y.resize(k, 1);
  for (int i = 0; i < k; ++i) {
    const double t = 0.1 * i;
    const double a = 0.5 * std::cos(0.5 * t) * (1 + 0.1 * std::sin(0.013 * t)) + g(rng);
    const double b = -0.25 * std::sin(0.5 * t) * (1 + 0.1 * std::sin(0.013 * t)) + g(rng);
    x(i, 0) = a;
    x(i, 1) = b;
    y(i, 0) = -0.096 * b * std::abs(b) + 0.05 * std::sin(3 * a);
  }
}

void UniformData(Eigen::MatrixXd& x, Eigen::MatrixXd& y) {
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(-1, 1);
  const int k = 10000;
  x.resize(k, 2);
  y.resize(k, 1);
  for (int i = 0; i < k; ++i) {
    x(i, 0) = u(rng);
    x(i, 1) = u(rng);
    y(i, 0) = std::sin(2 * x(i, 0)) * std::cos(1.5 * x(i, 1)) + 0.3 * x(i, 0) * x(i, 1);
  }
}

void BenchSfm(const char* name, const Eigen::MatrixXd& x, const Eigen::MatrixXd& y, int threads,
              int runs) {
  cn::SelectionOptions o;
  o.s_min = 4;
  o.s_max = 50;
  o.threads = threads;
  std::vector<double> wall, cpu;
  cn::SelectionResult r;
  for (int i = 0; i < runs; ++i) {
    const double c0 = CpuSeconds();
    const auto t0 = Clock::now();
    r = cn::SelectSfmModel(x, y, o);
    wall.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    cpu.push_back(CpuSeconds() - c0);
  }
  long total_centres = 0;
  for (const auto& p : r.curve) total_centres += p.centres;
  std::printf(
      "(a) SFM %-10s K=%ld s=4..50 threads=%d: median wall %.3f s (min %.3f), median CPU %.3f s; "
      "best s=%d, %d centres (max %d, sum over s %ld), test RMSE %.3g, MAE %.3g\n",
      name, static_cast<long>(x.rows()), threads, Median(wall), *std::min_element(wall.begin(), wall.end()),
      Median(cpu), r.best_s, r.model.centres_count(), r.curve.back().centres, total_centres,
      r.test.rmse[0], r.test.mae[0]);
}

void BenchAsfm(int runs, int fuzzy_sets) {
  // NARX plant of eq. (176) driven by a random staircase input.
  const int n = 40000;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> uu(n), yy(n, 0.0);
  double level = 0;
  for (int k = 0; k < n; ++k) {
    if (k % 5 == 0) level = u(rng);
    uu[k] = level;
  }
  for (int k = 3; k < n; ++k)
    yy[k] = 0.72 * yy[k - 1] + 0.025 * yy[k - 2] * uu[k - 1] + 0.01 * uu[k - 2] * uu[k - 2] +
            0.2 * uu[k - 3];
  Eigen::MatrixXd x(n - 3, 5), y(n - 3, 1);
  for (int k = 3; k < n; ++k) {
    x.row(k - 3) << yy[k - 1], yy[k - 2], uu[k - 1], uu[k - 2], uu[k - 3];
    y(k - 3, 0) = yy[k];
  }
  cn::InputScaling box = cn::InputScaling::FromData(x);
  cn::AsfmOptions o;  // Table 16: N_d = 1000, N_s = 200, lambda = 1
  o.fuzzy_sets = fuzzy_sets;
  const int warm = 10000;
  std::vector<double> per_sample, per_sample_cpu, rls_only, structural;
  int centres = 0;
  long changes = 0;
  for (int r = 0; r < runs; ++r) {
    cn::AdaptiveSfm a(box, 1, o);
    for (int k = 0; k < warm; ++k) a.Update(x.row(k), y.row(k));
    const long changes0 = a.structural_changes();
    std::vector<double> step_us;
    double structural_us = 0;
    step_us.reserve(x.rows() - warm);
    const double c0 = CpuSeconds();
    const auto t0 = Clock::now();
    for (Eigen::Index k = warm; k < x.rows(); ++k) {
      const auto s0 = Clock::now();
      const auto st = a.Update(x.row(k), y.row(k));
      const double us = std::chrono::duration<double, std::micro>(Clock::now() - s0).count();
      if (!st.added && !st.removed) step_us.push_back(us);
      else structural_us += us;
    }
    per_sample.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count() /
                         static_cast<double>(x.rows() - warm));
    per_sample_cpu.push_back(1e6 * (CpuSeconds() - c0) / static_cast<double>(x.rows() - warm));
    rls_only.push_back(Median(step_us));
    structural.push_back(structural_us / std::max<long>(1, a.structural_changes() - changes0));
    centres = a.centres();
    changes = a.structural_changes() - changes0;
  }
  std::printf(
      "(b) ASFM 5 inputs, s=%d, N_d=%ld, N_s=%d, lambda=%g: %d centres at the end, %ld structural "
      "changes in %ld timed samples; median over runs of the mean update %.2f us/sample (all "
      "steps; CPU %.2f us), median RLS-only step %.2f us, mean step with a structural change "
      "(window re-solve) %.0f us\n",
      o.fuzzy_sets, static_cast<long>(o.n_d), o.n_s, o.lambda, centres, changes,
      static_cast<long>(x.rows() - warm), Median(per_sample), Median(per_sample_cpu), Median(rls_only),
      Median(structural));
}

}  // namespace

int main(int argc, char** argv) {
  const int runs = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
  const std::string parts = argc > 3 ? argv[3] : "all";
  if (parts == "all" || parts == "sfm") {
    Eigen::MatrixXd x, y;
    TrajectoryData(x, y);
    BenchSfm("trajectory", x, y, 1, runs);
    BenchSfm("trajectory", x, y, 2, runs);
    UniformData(x, y);
    BenchSfm("uniform", x, y, 2, std::min(runs, 3));
    BenchSfm("uniform", x, y, 1, std::min(runs, 2));  // the fit task's default thread count
  }
  if (parts == "all" || parts == "asfm") BenchAsfm(runs, argc > 2 ? std::atoi(argv[2]) : 11);
  return 0;
}
