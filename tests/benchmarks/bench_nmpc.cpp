// NMPC step timings (a plain harness; prints figures, asserts nothing), docs/nmpc.md:
//  (a) the CSTR ASFM-NMPC step of issue 12: Hp = 14, Hu = 3, two chained ASFM models (eqs.
//      182-183; Table 20: s = 20, N_d = 1000, N_s = 50, lambda = 0.91) pre-trained on 50 samples of
//      random Tj in [164, 350] K from the lower steady state, then the closed loop from cA = 0.1 to
//      the set point 0.4 for 100 s (200 samples). A step = both ASFM updates + their snapshots into
//      the prediction models + the SLSQP solve (the plant integration is not counted). Once with
//      analytic gradients (model Jacobians), once with forward differences of the cost, both with
//      nonfinite_trial = backtrack; then once with the default (fail the solve).
//  (b) the same first solve (identical problem, from the same warm start) repeated, analytic
//      against finite-difference gradient: the ratio on one problem.
//  (c) the true-model NMPC (Table 21), scaled and in raw units: step time and MAE.
// One thread throughout.   usage: bench_nmpc [repeats=5]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <random>
#include <vector>

#include "cicada/numerics/learning/asfm.hpp"
#include "cicada/numerics/systems/cstr/cstr.hpp"
#include "cicada/numerics/systems/cstr/cstr_steady_state.hpp"
#include "cicada/numerics/control/nmpc.hpp"
#include "cicada/numerics/learning/rbf_evaluate.hpp"
#include "cicada/numerics/learning/rbf_prediction_model.hpp"

namespace cn = cicada::numerics;
using Clock = std::chrono::steady_clock;

namespace {

constexpr double kTs = 0.5;
const cn::CstrParameters kPlant;

// CPU time of this thread: immune to the other processes sharing the cores, unlike wall time.
double ThreadCpuSeconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

cn::RegressorLayout Layout() {
  using E = cn::RegressorEntry;
  const std::vector<E> reg{E{cn::Signal::Input, 0, 1}, E{cn::Signal::Output, 0, 1}, E{cn::Signal::Output, 1, 1}};
  return cn::RegressorLayout(1, 2, {{{0}, reg}, {{1}, reg}});
}

cn::NmpcSettings Table21(bool scaled, cn::GradientMode g, cn::NonFiniteTrial nf = cn::NonFiniteTrial::Backtrack) {
  cn::NmpcSettings s;
  s.hp = 14, s.hu = 3, s.mu = {5.5}, s.rho = {0.1}, s.du_min = {-10}, s.du_max = {10};
  s.u_min = {164}, s.u_max = {350};
  s.output_weight = {1.0, 0.0};
  if (scaled) s.output_scale = {{0.0, 1.0}, {250.0, 200.0}}, s.input_scale = {{164.0, 186.0}};
  s.gradient = g;
  s.nonfinite_trial = nf;
  return s;
}

class TrueModel : public cn::PredictionModel {
 public:
  explicit TrueModel(int out) : out_(out) {}
  int inputs() const override { return 3; }
  int outputs() const override { return 1; }
  bool Predict(const double* x, double* y) override { return Eval(x, y, nullptr); }
  bool HasJacobian() const override { return true; }
  bool Jacobian(const double* x, double* y, double* d) override { return Eval(x, y, d); }

 private:
  bool Eval(const double* x, double* y, double* d) {
    try {
      cn::CstrJacobian s;
      y[0] = cn::CstrStep(kPlant, {x[1], x[2]}, x[0], kTs, d ? &s : nullptr)[out_];
      if (d) d[0] = s[out_][2], d[1] = s[out_][0], d[2] = s[out_][1];
      return true;
    } catch (...) {
      return false;
    }
  }
  int out_;
};

// An ASFM evaluated in place, with its affine tail (what asfm_model's service does; issue 28).
class AsfmInPlace final : public cn::PredictionModel {
 public:
  const cn::AdaptiveSfm* net = nullptr;
  int inputs() const override { return 3; }
  int outputs() const override { return 1; }
  bool Predict(const double* x, double* y) override { return Jacobian(x, y, nullptr); }
  bool HasJacobian() const override { return true; }
  bool Jacobian(const double* x, double* y, double* d) override {
    work_.resize(cn::RbfEvaluateWork(3, net->centres()));
    cn::RbfEvaluate(net->scaling(), net->centres_normalised(), net->weights(), x, y, d, work_.data());
    const auto b = net->tail();
    if (b.rows() == 0) return true;
    y[0] += b(0, 0);
    for (int i = 0; i < 3; ++i) {
      y[0] += b(1 + i, 0) * work_[i];
      if (d) d[i] += b(1 + i, 0) / net->scaling().Scale(i);
    }
    return true;
  }

 private:
  std::vector<double> work_;
};

struct Asfms {
  std::vector<cn::AdaptiveSfm> nets;
  cn::RbfPredictionModel models[2];
  AsfmInPlace in_place[2];
};

bool g_issue28 = false;  // the issue 28 options: affine tail, offset-free, the ramp, models evaluated in place

// Two empty ASFM networks over the box Tj [164, 350], cA [0, 1], T [250, 450], fed 50 samples of
// random Tj from the lower steady state (all with cA < 0.2, as the thesis states).
Asfms Pretrained(const cn::CstrSteadyState& lower) {
  cn::InputScaling box;
  box.min = Eigen::Vector3d(164, 0, 250);
  box.max = Eigen::Vector3d(350, 1, 450);
  cn::AsfmOptions o;
  o.fuzzy_sets = 20, o.n_d = 1000, o.n_s = 50, o.lambda = 0.91;
  o.affine_tail = g_issue28;
  Asfms a;
  a.nets.emplace_back(box, 1, o);
  a.nets.emplace_back(box, 1, o);
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> tj(164, 350);
  cn::CstrState x{lower.cA, lower.T};
  for (int k = 0; k < 50; ++k) {
    const double u = tj(rng);
    const cn::CstrState next = cn::CstrStep(kPlant, x, u, kTs);
    const Eigen::RowVector3d reg(u, x[0], x[1]);
    a.nets[0].Update(reg, Eigen::RowVectorXd::Constant(1, next[0]));
    a.nets[1].Update(reg, Eigen::RowVectorXd::Constant(1, next[1]));
    x = next;
  }
  for (int m = 0; m < 2; ++m) a.models[m].Assign(a.nets[m].Model());
  return a;
}

// Issue 28, item 2: the pre-trained networks' local gain dT+/dcA and their one-step and 14-step
// prediction errors at the start (cA = 0.1) and the set point (cA = 0.4), Tj held at the state's
// own value, against the true map. With and without the affine tail (g_issue28).
void LocalGains(const cn::CstrSteadyState& lower) {
  const cn::CstrSteadyState target = cn::CstrSteadyStateAtConcentration(kPlant, 0.4);
  for (bool tail : {false, true}) {
    g_issue28 = tail;
    Asfms a = Pretrained(lower);
    for (int m = 0; m < 2; ++m) a.in_place[m].net = &a.nets[m];
    for (const cn::CstrSteadyState* s : {&lower, &target}) {
      double x[3] = {s->Tj, s->cA, s->T}, y[1], d[3];
      a.in_place[1].Jacobian(x, y, d);
      cn::CstrJacobian sens;
      cn::CstrStep(kPlant, {s->cA, s->T}, s->Tj, kTs, &sens);
      // One step and 14 chained steps from the state perturbed by +0.02 mol/l, Tj held.
      cn::CstrState truth{s->cA + 0.02, s->T};
      double ca = truth[0], temp = truth[1], e1 = 0;
      for (int i = 1; i <= 14; ++i) {
        truth = cn::CstrStep(kPlant, truth, s->Tj, kTs);
        double r[3] = {s->Tj, ca, temp}, c_next, t_next;
        a.in_place[0].Predict(r, &c_next);
        a.in_place[1].Predict(r, &t_next);
        ca = c_next, temp = t_next;
        if (i == 1) e1 = std::abs(ca - truth[0]);
      }
      std::printf("(e) %s, cA = %.1f: dT+/dcA %.1f (truth %.1f); cA error after 1 step %.4f, after 14 steps %.4f "
                  "mol/l\n", tail ? "affine tail" : "no tail    ", s->cA, d[1], sens[1][0], e1, std::abs(ca - truth[0]));
    }
  }
  g_issue28 = false;
}

struct LoopFigures {
  double cpu_mean_us = 0, mean_us = 0, median_us = 0, max_us = 0, mae = 0, evals_per_solve = 0;
  long failures = 0, rejected = 0, not_converged = 0, model_failures = 0, solver_failures = 0;
  int centres[2] = {0, 0};
};

// The closed loop for 200 samples; `asfm` null: the true model predicts.
LoopFigures ClosedLoop(const cn::CstrSteadyState& lower, bool use_asfm, bool scaled, cn::GradientMode g,
                       cn::NonFiniteTrial nf = cn::NonFiniteTrial::Backtrack) {
  Asfms a;
  TrueModel t0(0), t1(1);
  cn::NmpcSettings st = Table21(scaled, g, nf);
  st.offset_free = g_issue28;
  if (g_issue28) st.reference_rate = {0.003, 0.0};  // nmpc_cstr_asfm_gradual.json's ramp
  cn::Nmpc c(Layout(), st);
  if (use_asfm) a = Pretrained(lower);
  if (use_asfm && g_issue28) {
    for (int m = 0; m < 2; ++m) a.in_place[m].net = &a.nets[m];
    c.SetModels({&a.in_place[0], &a.in_place[1]});
  } else if (use_asfm) {
    c.SetModels({&a.models[0], &a.models[1]});
  } else {
    c.SetModels({&t0, &t1});
  }
  cn::CstrState x{lower.cA, lower.T};
  double tj = lower.Tj;
  c.Reset(x.data(), &tj);
  std::vector<double> ref(28, 0.0), step_us, cpu_us;
  for (int i = 0; i < 14; ++i) ref[2 * i] = 0.4;
  double abs_sum = 0;
  for (int k = 1; k <= 200; ++k) {
    x = cn::CstrStep(kPlant, x, tj, kTs);
    abs_sum += std::abs(0.4 - x[0]);
    const auto s0 = Clock::now();
    const double c0 = ThreadCpuSeconds();
    c.Observe(x.data());
    if (use_asfm)
      for (int m = 0; m < 2; ++m) {
        Eigen::RowVector3d reg;
        c.TargetRegressor(m, reg.data());
        a.nets[m].Update(reg, Eigen::RowVectorXd::Constant(1, x[m]));
        if (!g_issue28) a.models[m].Assign(a.nets[m].Model());
      }
    c.Solve(ref.data(), &tj);
    step_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - s0).count());
    cpu_us.push_back(1e6 * (ThreadCpuSeconds() - c0));
  }
  LoopFigures f;
  for (double v : step_us) f.mean_us += v / step_us.size();
  for (double v : cpu_us) f.cpu_mean_us += v / cpu_us.size();
  f.median_us = Median(step_us);
  f.max_us = *std::max_element(step_us.begin(), step_us.end());
  f.mae = abs_sum / 200;
  f.failures = static_cast<long>(c.counters().failures);
  f.rejected = static_cast<long>(c.counters().nonfinite_evaluations);
  f.not_converged = static_cast<long>(c.counters().not_converged);
  f.model_failures = static_cast<long>(c.counters().model_failures);
  f.solver_failures = static_cast<long>(c.counters().solver_failures);
  f.evals_per_solve = static_cast<double>(c.counters().evaluations) / c.counters().solves;
  if (use_asfm) f.centres[0] = a.nets[0].centres(), f.centres[1] = a.nets[1].centres();
  return f;
}

void PrintLoop(const char* name, const std::vector<LoopFigures>& runs) {
  std::vector<double> cpu, mean, median;
  for (const auto& r : runs) cpu.push_back(r.cpu_mean_us), mean.push_back(r.mean_us), median.push_back(r.median_us);
  const LoopFigures& l = runs.back();
  std::printf("%s\n    step mean CPU %.1f us (median of %zu runs; min %.1f), wall %.1f us; median step wall %.1f us, "
              "max %.1f us; %.1f evaluations/solve, %ld failed solves (%ld budget, %ld model, %ld solver), %ld rejected "
              "trial points; MAE %.4f; centres at the end %d + %d\n",
              name, Median(cpu), cpu.size(), *std::min_element(cpu.begin(), cpu.end()), Median(mean), Median(median),
              l.max_us, l.evals_per_solve, l.failures, l.not_converged, l.model_failures, l.solver_failures, l.rejected, l.mae, l.centres[0], l.centres[1]);
}

// (b): the first solve of the ASFM loop, the same problem every time.
double FirstSolveUs(const cn::CstrSteadyState& lower, cn::GradientMode g, int repeats, double* evals) {
  Asfms a = Pretrained(lower);
  std::vector<double> ref(28, 0.0), t;
  for (int i = 0; i < 14; ++i) ref[2 * i] = 0.4;
  for (int r = 0; r < repeats; ++r) {
    cn::Nmpc c(Layout(), Table21(true, g));
    c.SetModels({&a.models[0], &a.models[1]});
    const double y0[2] = {lower.cA, lower.T};
    c.Reset(y0, &lower.Tj);
    c.Observe(y0);
    double u;
    const double c0 = ThreadCpuSeconds();
    c.Solve(ref.data(), &u);
    t.push_back(1e6 * (ThreadCpuSeconds() - c0));
    *evals = static_cast<double>(c.counters().evaluations);
  }
  return Median(t);
}

}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
  const cn::CstrSteadyState lower = cn::CstrSteadyStateAtConcentration(kPlant, 0.1);
  std::vector<LoopFigures> an, fd;
  for (int r = 0; r < repeats; ++r) {
    an.push_back(ClosedLoop(lower, true, true, cn::GradientMode::ModelJacobians));
    fd.push_back(ClosedLoop(lower, true, true, cn::GradientMode::FiniteDifferenceCost));
  }
  PrintLoop("(a) ASFM-NMPC, analytic gradient, nonfinite_trial = backtrack", an);
  PrintLoop("(a) ASFM-NMPC, finite-difference gradient, nonfinite_trial = backtrack", fd);
  const auto cpu = [](const std::vector<LoopFigures>& runs) {
    std::vector<double> v;
    for (const auto& r : runs) v.push_back(r.cpu_mean_us);
    return Median(v);
  };
  std::printf("(a) ratio of mean step CPU times, finite-difference / analytic: %.2f\n", cpu(fd) / cpu(an));
  PrintLoop("(a) ASFM-NMPC, analytic gradient, nonfinite_trial = fail (the default)",
            {ClosedLoop(lower, true, true, cn::GradientMode::ModelJacobians, cn::NonFiniteTrial::FailSolve)});
  double ea = 0, ef = 0;
  const double ta = FirstSolveUs(lower, cn::GradientMode::ModelJacobians, 20 * repeats, &ea);
  const double tf = FirstSolveUs(lower, cn::GradientMode::FiniteDifferenceCost, 20 * repeats, &ef);
  std::printf("(b) one solve, same problem (CPU): analytic %.1f us (%g evaluations), finite-difference %.1f us (%g "
              "evaluations), ratio %.2f\n", ta, ea, tf, ef, tf / ta);
  g_issue28 = true;
  std::vector<LoopFigures> opt;
  for (int r = 0; r < repeats; ++r) opt.push_back(ClosedLoop(lower, true, true, cn::GradientMode::ModelJacobians));
  PrintLoop("(d) ASFM-NMPC with the issue 28 options (affine tail, offset_free, reference_rate 0.003), analytic gradient, backtrack", opt);
  g_issue28 = false;
  LocalGains(lower);
  PrintLoop("(c) true-model NMPC, scaled (docs/nmpc.md)", {ClosedLoop(lower, false, true, cn::GradientMode::ModelJacobians)});
  PrintLoop("(c) true-model NMPC, raw units", {ClosedLoop(lower, false, false, cn::GradientMode::ModelJacobians)});
  return 0;
}
