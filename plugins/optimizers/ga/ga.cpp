// Genetic algorithm (the thesis's GA baseline, Tables 13-15: binary encoding, scattered crossover,
// Gaussian mutation, elitism): a thin ask/tell adapter over cicada::numerics::GeneticAlgorithm,
// one population over every variable (group ids are ignored). docs/genetic-algorithm.md explains
// each choice.
//
// Ask hands out the current batch of children, all of it or in pieces as the host asks; the next
// generation is bred only once every child of the batch has been told. Elites are not
// re-evaluated, so after the initial generation a batch holds population_size - elite children.
#include <algorithm>
#include <cstring>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <cicada/numerics/optimization/genetic_algorithm.hpp>
#include <cicada/batch_ledger.hpp>
#include <cicada/plugin.hpp>

#include "../kernel_state.hpp"

namespace {

using cicada::numerics::GaSelection;
using cicada::numerics::GeneticAlgorithm;

class GeneticAlgorithmOptimizer : public cicada::Optimizer {
 public:
  static constexpr const char* kName = "ga";

  static void Declare(cicada::Spec<GeneticAlgorithmOptimizer>& s) {
    using T = GeneticAlgorithmOptimizer;
    s.Summary("Genetic algorithm: binary encoding, scattered crossover, Gaussian mutation, elitism "
              "(the thesis's GA baseline, Tables 13-15)");
    s.Version("1.1.0");  // 1.1: save_state / load_state
    s.Integer("population_size", &T::population_size_, 50)
        .Bounds(2, 1000000)
        .Doc("individuals per generation (P)");
    s.Integer("generations", &T::generations_, 100)
        .Bounds(1, 1000000000)
        .Doc("generations evaluated, the initial random one included: at most P + (generations - 1) "
             "* (P - elite_count) evaluations");
    s.Integer("elite_count", &T::elite_count_, -1)
        .Bounds(-1, 999999)
        .Doc("best individuals carried over unchanged (and not re-evaluated); -1 = ceil(0.05 P), "
             "MATLAB's default; must be below population_size");
    s.Real("crossover_fraction", &T::crossover_fraction_, 0.8)
        .Bounds(0, 1)
        .Doc("share of the non-elite children made by scattered crossover; the rest by mutation");
    s.Integer("bits_per_variable", &T::bits_per_variable_, 20)
        .Bounds(1, 52)
        .Doc("binary code length of each real variable: grid step (upper - lower) / (2^bits - 1); "
             "integer variables use ceil(log2 n) + 4 bits and are exact");
    s.String("selection", &T::selection_, "stochastic_uniform")
        .Choices({"stochastic_uniform", "tournament"})
        .Doc("parent selection: stochastic uniform sampling of rank-scaled expectations (MATLAB's "
             "default) or tournaments");
    s.Integer("tournament_size", &T::tournament_size_, 4)
        .Bounds(1, 1000000)
        .Doc("individuals per tournament (selection = tournament only)");
    s.Real("mutation_scale", &T::mutation_scale_, 1.0)
        .Bounds(0, 100)
        .Doc("Gaussian mutation's initial standard deviation, as a fraction of each variable's range");
    s.Real("mutation_shrink", &T::mutation_shrink_, 1.0)
        .Bounds(0, 1)
        .Doc("how far the standard deviation shrinks, linearly, by the last planned generation");
    s.Integer("stall_generations", &T::stall_generations_, 0)
        .Bounds(0, 1000000000)
        .Doc("stop after this many generations without a relative improvement of the best above "
             "function_tolerance; 0 = off");
    s.Real("function_tolerance", &T::function_tolerance_, 1e-6)
        .Bounds(0, 1)
        .Doc("improvement that resets the stall count, relative to max(1, |best|)");
  }

  void DoConfigure() override {
    if (elite_count_ >= population_size_)
      throw std::invalid_argument("parameter 'elite_count' = " + std::to_string(elite_count_) +
                                  " must be below population_size = " +
                                  std::to_string(population_size_));
  }

  void DoInit(const cicada::Problem& p) override {
    auto box = cicada::numerics::SearchBox::FromArrays(p.lower, p.upper, p.is_integer);

    cicada::numerics::GaOptions o;
    o.population_size = population_size_;
    o.elite_count = elite_count_;
    o.crossover_fraction = crossover_fraction_;
    o.bits_per_variable = bits_per_variable_;
    o.selection = selection_ == "tournament" ? GaSelection::Tournament : GaSelection::StochasticUniform;
    o.tournament_size = tournament_size_;
    o.mutation_scale = mutation_scale_;
    o.mutation_shrink = mutation_shrink_;
    o.max_generations = generations_;
    o.stall_generations = stall_generations_;
    o.function_tolerance = function_tolerance_;
    o.max_evaluations = p.max_evaluations > 0 ? p.max_evaluations : 0;  // the task's budget

    ga_.emplace(std::move(box), std::move(o), p.seed);
    ledger_.Reset();
    StartBatch();
  }

  int DoAsk(int max_n, double* x, int64_t* ids) override {
    if (!ga_ || ga_->done()) return 0;
    return ledger_.Ask(max_n, ga_->dim(), x, ids, [&](int row) { return ga_->candidates().row(row).data(); });
  }

  void DoTell(int n, const int64_t* ids, const double* f, const int32_t* eval_status) override {
    if (n <= 0) return;
    if (!ga_ || ga_->done()) throw std::logic_error("tell: the run has stopped");
    if (!ledger_.Tell(n, ids, f, eval_status)) return;
    ga_->Tell(Eigen::Map<const Eigen::VectorXd>(ledger_.fitness().data(), ledger_.size()));
    StartBatch();
  }

  bool DoIsDone() override { return !ga_ || ga_->done(); }

  void DoRecommend(double* x, double* f) override {
    if (!ga_) throw std::logic_error("recommend: not initialised");
    if (x) std::memcpy(x, ga_->best_position().data(), sizeof(double) * ga_->dim());
    if (f) *f = ga_->best_fitness();
  }

  // Unbounded values (+inf before the first tell, a mean with no finite fitness) become null.
  std::string DoReport() override {
    nlohmann::json history = nlohmann::json::array();
    if (ga_)
      for (const auto& g : ga_->history())
        history.push_back({{"generation", g.generation},
                           {"evaluations", g.evaluations},
                           {"best", g.best},
                           {"mean", g.mean},
                           {"mutation_scale", g.sigma_scale}});
    nlohmann::json r = {{"history", history}};
    if (ga_) {
      r["evaluations"] = ga_->evaluations();
      r["best"] = ga_->best_fitness();
      r["stop_reason"] = cicada::numerics::ToString(ga_->stop_reason());
      r["elite_count"] = ga_->elite_count();
      r["chromosome_bits"] = ga_->chromosome_bits();
    }
    return r.dump();
  }

  // Checkpoint and resume (optimizer.h 1.1): the ledger and the kernel, generator included.
  std::string DoSaveState() override { return cicada_plugins::SaveKernelState("cicada-ga-state 1", ledger_, ga_); }
  void DoLoadState(const std::string& s) override { cicada_plugins::LoadKernelState("cicada-ga-state 1", s, ledger_, ga_); }

  void DoReset() override {
    ga_.reset();
    ledger_.Reset();
  }

 private:
  void StartBatch() { ledger_.Start(ga_->batch_size()); }

  // Parameters.
  int population_size_ = 50, generations_ = 100, elite_count_ = -1, bits_per_variable_ = 20;
  int tournament_size_ = 4, stall_generations_ = 0;
  double crossover_fraction_ = 0.8, mutation_scale_ = 1.0, mutation_shrink_ = 1.0;
  double function_tolerance_ = 1e-6;
  std::string selection_ = "stochastic_uniform";

  // Run state; the ledger numbers the candidates and collects their fitnesses.
  std::optional<GeneticAlgorithm> ga_;
  cicada::BatchLedger ledger_;
};

}  // namespace

CICADA_PLUGIN("ga", GeneticAlgorithmOptimizer)
