// Standard particle swarm optimisation (thesis section 2.3, eqs. 13-16): a thin ask/tell adapter
// over cicada::numerics::ParticleSwarm, one swarm over every variable (group ids are ignored).
//
// The inertia weight follows a schedule (constant, linear, exponential, MATLAB-style adaptive).
// Ask hands out the current generation, all of it or in pieces as the host asks; the swarm moves
// only once every candidate of the generation has been told.
#include <algorithm>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <cicada/numerics/optimization/pso.hpp>
#include <cicada/batch_ledger.hpp>
#include <cicada/plugin.hpp>

#include "../kernel_state.hpp"

namespace {

using cicada::numerics::CoefficientDraw;
using cicada::numerics::ParticleSwarm;

class ParticleSwarmOptimizer : public cicada::Optimizer {
 public:
  static constexpr const char* kName = "pso";

  static void Declare(cicada::Spec<ParticleSwarmOptimizer>& s) {
    using T = ParticleSwarmOptimizer;
    s.Summary("Standard particle swarm optimisation, thesis eqs. (13)-(16)");
    s.Version("1.1.0");  // 1.1: save_state / load_state
    s.Integer("swarm_size", &T::swarm_size_, 40).Bounds(1, 1000000).Doc("particles per generation");
    s.Integer("generations", &T::generations_, 100)
        .Bounds(1, 1000000000)
        .Doc("generations evaluated, the initial random one included: at most swarm_size * "
             "generations evaluations");
    s.Real("w", &T::w_, 0.7298).Bounds(-1, 1).Doc("inertia weight of the constant schedule");
    s.String("inertia", &T::inertia_, "constant")
        .Choices({"constant", "linear", "exponential", "adaptive"})
        .Doc("inertia schedule: constant (w); linear or exponential decrease from w_max to "
             "w_min over the run (w = w_max (w_min/w_max)^t for exponential, t from 0 at the "
             "first move to 1 at the last); adaptive = MATLAB particleswarm's rule in [w_min, "
             "w_max], starting at w_max (docs/cpso.md)");
    s.Real("w_min", &T::w_min_, 0.1)
        .Bounds(0, 2)
        .Doc("lower end of the inertia range (linear, exponential: the final w; adaptive: the "
             "floor). Table 3: 0.75 exponential (CPSO), 0.1 adaptive (PSO, dPSO)");
    s.Real("w_max", &T::w_max_, 1.1)
        .Bounds(0, 2)
        .Doc("upper end of the inertia range (linear, exponential: the first w; adaptive: the "
             "start and ceiling). Table 3: 1.0 exponential, 1.1 adaptive");
    s.Real("c1", &T::c1_, 1.49618).Bounds(0, 4).Doc("cognitive coefficient: pull to the personal best");
    s.Real("c2", &T::c2_, 1.49618).Bounds(0, 4).Doc("social coefficient: pull to the global best");
    s.Real("vmax_fraction", &T::vmax_fraction_, 0.2)
        .Bounds(1e-6, 1)
        .Doc("velocity clamp per dimension, as a fraction of that dimension's range");
    s.String("coefficients", &T::coefficients_, "per_dimension")
        .Choices({"per_dimension", "per_particle"})
        .Doc("draw r1, r2 for every dimension, or once per particle (r_{1,i} of eq. 13)");
    s.Integer("stall_generations", &T::stall_generations_, 0)
        .Bounds(0, 1000000000)
        .Doc("stop after this many generations without a relative improvement of the best above "
             "function_tolerance; 0 = off");
    s.Real("function_tolerance", &T::function_tolerance_, 1e-6)
        .Bounds(0, 1)
        .Doc("improvement that resets the stall count, relative to max(1, |best|)");
  }

  void DoConfigure() override {
    cicada::numerics::MakeInertia(inertia_, w_, w_min_, w_max_);  // refuses a bad range now
  }

  void DoInit(const cicada::Problem& p) override {
    auto box = cicada::numerics::SearchBox::FromArrays(p.lower, p.upper, p.is_integer);

    cicada::numerics::PsoOptions o;
    o.swarm_size = swarm_size_;
    o.inertia = cicada::numerics::MakeInertia(inertia_, w_, w_min_, w_max_);
    o.c1 = c1_;
    o.c2 = c2_;
    o.vmax_fraction = vmax_fraction_;
    o.coefficients = coefficients_ == "per_particle" ? CoefficientDraw::PerParticle
                                                     : CoefficientDraw::PerDimension;
    o.max_generations = generations_;
    o.stall_generations = stall_generations_;
    o.function_tolerance = function_tolerance_;
    o.max_evaluations = p.max_evaluations > 0 ? p.max_evaluations : 0;  // the task's budget

    swarm_.emplace(std::move(box), std::move(o), p.seed);
    ledger_.Reset();
    StartGeneration();
  }

  int DoAsk(int max_n, double* x, int64_t* ids) override {
    if (!swarm_ || swarm_->done()) return 0;
    return ledger_.Ask(max_n, swarm_->dim(), x, ids, [&](int row) { return swarm_->positions().row(row).data(); });
  }

  void DoTell(int n, const int64_t* ids, const double* f, const int32_t* eval_status) override {
    if (n <= 0) return;
    if (!swarm_ || swarm_->done()) throw std::logic_error("tell: the swarm has stopped");
    if (!ledger_.Tell(n, ids, f, eval_status)) return;
    swarm_->Tell(Eigen::Map<const Eigen::VectorXd>(ledger_.fitness().data(), ledger_.size()));
    StartGeneration();
  }

  bool DoIsDone() override { return !swarm_ || swarm_->done(); }

  void DoRecommend(double* x, double* f) override {
    if (!swarm_) throw std::logic_error("recommend: not initialised");
    if (x) std::memcpy(x, swarm_->best_position().data(), sizeof(double) * swarm_->dim());
    if (f) *f = swarm_->best_fitness();
  }

  // Unbounded values (+inf before the first tell) are written as null, since JSON has no inf.
  std::string DoReport() override {
    nlohmann::json history = nlohmann::json::array();
    if (swarm_)
      for (const auto& g : swarm_->history())
        history.push_back({{"generation", g.generation}, {"evaluations", g.evaluations}, {"best", g.best}});
    nlohmann::json r = {{"history", history}};
    if (swarm_) {
      r["evaluations"] = swarm_->evaluations();
      r["best"] = swarm_->best_fitness();
      r["stop_reason"] = cicada::numerics::ToString(swarm_->stop_reason());
    }
    return r.dump();
  }

  // Checkpoint and resume (optimizer.h 1.1): the ledger and the kernel, generator included.
  std::string DoSaveState() override { return cicada_plugins::SaveKernelState("cicada-pso-state 1", ledger_, swarm_); }
  void DoLoadState(const std::string& s) override { cicada_plugins::LoadKernelState("cicada-pso-state 1", s, ledger_, swarm_); }

  void DoReset() override {
    swarm_.reset();
    ledger_.Reset();
  }

 private:
  void StartGeneration() { ledger_.Start(swarm_->batch_size()); }

  // Parameters.
  int swarm_size_ = 40, generations_ = 100, stall_generations_ = 0;
  double w_ = 0.7298, c1_ = 1.49618, c2_ = 1.49618, vmax_fraction_ = 0.2, function_tolerance_ = 1e-6;
  double w_min_ = 0.1, w_max_ = 1.1;
  std::string coefficients_ = "per_dimension", inertia_ = "constant";

  // Run state; the ledger numbers the candidates and collects their fitnesses.
  std::optional<ParticleSwarm> swarm_;
  cicada::BatchLedger ledger_;
};

}  // namespace

CICADA_PLUGIN("pso", ParticleSwarmOptimizer)
