// Cooperative particle swarm optimisation (thesis section 2.4, Algorithm 1, eqs. 17-19): a thin
// ask/tell adapter over cicada::numerics::CooperativeSwarm, one swarm per variable group.
//
// The groups are the ones the host hands over (cicada_problem.group_id: the groups the plugins
// declared, or the config's regrouping), or, with partition = "random", a seeded random partition
// with the same group sizes (RPCPSO, the control of Table 4). mode = "decentralised" runs dPSO.
//
// One batch is one generation of one swarm (the swarms take turns, as Algorithm 1 evaluates
// them); ask hands it out whole or in pieces, and the next batch is formed only once every
// candidate of this one has been told. Defaults are Table 12's. See docs/cpso.md.
#include <algorithm>
#include <cstring>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <cicada/numerics/optimization/cpso.hpp>
#include <cicada/numerics/optimization/seed.hpp>
#include <cicada/batch_ledger.hpp>
#include <cicada/plugin.hpp>

#include "../kernel_state.hpp"

namespace {

using cicada::numerics::CooperativeSwarm;
using cicada::numerics::CpsoMode;
using cicada::numerics::Partition;

class CooperativePso : public cicada::Optimizer {
 public:
  static constexpr const char* kName = "cpso";

  static void Declare(cicada::Spec<CooperativePso>& s) {
    using T = CooperativePso;
    s.Summary("Cooperative PSO, one swarm per variable group: thesis section 2.4, Algorithm 1");
    s.Version("1.1.0");  // 1.1: save_state / load_state
    s.Integer("swarm_size", &T::swarm_size_, 25).Bounds(1, 1000000).Doc("particles per swarm (Table 12: 25)");
    s.Integer("generations", &T::generations_, 400)
        .Bounds(1, 1000000000)
        .Doc("cooperative: iterations of Algorithm 1, the initial one included (each evaluates "
             "every swarm once: at most generations * swarm_size * swarms evaluations); "
             "decentralised: generations of each group's own run (Table 12: 400)");
    s.Real("w", &T::w_, 0.5).Bounds(-1, 1).Doc("inertia weight of the constant schedule (Table 12: 0.5)");
    s.String("inertia", &T::inertia_, "constant")
        .Choices({"constant", "linear", "exponential", "adaptive"})
        .Doc("inertia schedule, as in the pso plugin: constant (w); linear or exponential from "
             "w_max down to w_min over the run; adaptive = MATLAB particleswarm's rule in "
             "[w_min, w_max], one state per swarm. Table 3 uses exponential [1, 0.75]");
    s.Real("w_min", &T::w_min_, 0.75).Bounds(0, 2).Doc("lower end of the inertia range (Table 3: 0.75)");
    s.Real("w_max", &T::w_max_, 1.0).Bounds(0, 2).Doc("upper end of the inertia range (Table 3: 1)");
    s.Real("c1", &T::c1_, 1.65).Bounds(0, 4).Doc("cognitive (nostalgia) coefficient (Table 12: 1.65)");
    s.Real("c2", &T::c2_, 1.65).Bounds(0, 4).Doc("social (envy) coefficient (Table 12: 1.65)");
    s.Real("vmax_fraction", &T::vmax_fraction_, 0.2)
        .Bounds(1e-6, 1)
        .Doc("v_max^k per dimension of each swarm, as a fraction of that dimension's range "
             "(Table 12: 0.2)");
    s.Real("epsilon", &T::epsilon_, 0.2)
        .Bounds(0, 1)
        .Doc("convergence constant of the stagnation reset: a swarm whose particles span less "
             "than epsilon of the range in every one of its dimensions is re-initialised when "
             "another swarm's global best has changed since its last turn; 0 = no reset "
             "(Table 12: 0.2)");
    s.String("partition", &T::partition_, "groups")
        .Choices({"groups", "random"})
        .Doc("one swarm per group the host hands over, or a seeded random partition with the "
             "same group sizes (RPCPSO)");
    s.String("mode", &T::mode_, "cooperative")
        .Choices({"cooperative", "decentralised"})
        .Doc("cooperative (Algorithm 1) or decentralised (dPSO: the groups one after another, the "
             "others held at the middle of the box, no exchange; the joined bests are evaluated "
             "once at the end and are the result)");
    s.String("coefficients", &T::coefficients_, "per_dimension")
        .Choices({"per_dimension", "per_particle"})
        .Doc("draw r1, r2 for every dimension, or once per particle (r_{1,i} of eq. 17)");
    s.Integer("stall_generations", &T::stall_generations_, 0)
        .Bounds(0, 1000000000)
        .Doc("stop after this many iterations without a relative improvement of the best above "
             "function_tolerance (decentralised: per group run); 0 = off (Table 3: 40)");
    s.Real("function_tolerance", &T::function_tolerance_, 1e-6)
        .Bounds(0, 1)
        .Doc("improvement that resets the stall count, relative to max(1, |best|)");
  }

  void DoConfigure() override {
    cicada::numerics::MakeInertia(inertia_, w_, w_min_, w_max_);  // refuses a bad range now
  }

  void DoInit(const cicada::Problem& p) override {
    auto box = cicada::numerics::SearchBox::FromArrays(p.lower, p.upper, p.is_integer);

    const Partition declared = Partition::FromGroupIds(p.group_id);
    group_ids_.clear();
    for (const auto& g : declared.groups) group_ids_.push_back(p.group_id[g.front()]);
    Partition partition = declared;
    if (partition_ == "random")
      partition = Partition::RandomLike(declared, cicada::numerics::DeriveSeed(p.seed, kPartitionStream));

    cicada::numerics::CpsoOptions o;
    o.swarm.swarm_size = swarm_size_;
    o.swarm.inertia = cicada::numerics::MakeInertia(inertia_, w_, w_min_, w_max_);
    o.swarm.c1 = c1_;
    o.swarm.c2 = c2_;
    o.swarm.vmax_fraction = vmax_fraction_;
    o.swarm.coefficients = coefficients_ == "per_particle"
                               ? cicada::numerics::CoefficientDraw::PerParticle
                               : cicada::numerics::CoefficientDraw::PerDimension;
    o.mode = mode_ == "decentralised" ? CpsoMode::Decentralised : CpsoMode::Cooperative;
    o.generations = generations_;
    o.stall_generations = stall_generations_;
    o.function_tolerance = function_tolerance_;
    o.max_evaluations = p.max_evaluations > 0 ? p.max_evaluations : 0;
    o.epsilon = epsilon_;

    cpso_.emplace(std::move(box), std::move(partition), std::move(o), p.seed);
    ledger_.Reset();
    StartBatch();
  }

  int DoAsk(int max_n, double* x, int64_t* ids) override {
    if (!cpso_ || cpso_->done()) return 0;
    return ledger_.Ask(max_n, cpso_->dim(), x, ids, [&](int row) { return cpso_->candidates().row(row).data(); });
  }

  void DoTell(int n, const int64_t* ids, const double* f, const int32_t* eval_status) override {
    if (n <= 0) return;
    if (!cpso_ || cpso_->done()) throw std::logic_error("tell: the run has stopped");
    if (!ledger_.Tell(n, ids, f, eval_status)) return;
    cpso_->Tell(Eigen::Map<const Eigen::VectorXd>(ledger_.fitness().data(), ledger_.size()));
    StartBatch();
  }

  bool DoIsDone() override { return !cpso_ || cpso_->done(); }

  void DoRecommend(double* x, double* f) override {
    if (!cpso_) throw std::logic_error("recommend: not initialised");
    if (x) std::memcpy(x, cpso_->best_position().data(), sizeof(double) * cpso_->dim());
    if (f) *f = cpso_->best_fitness();
  }

  // {"swarms": [{"swarm", "group", "dims", "size", "resets", "history": [{generation,
  // evaluations (the swarm's own), best}]}], "resets", "history": [global], ...}. Unbounded
  // values (+inf before the first tell) are written as null.
  std::string DoReport() override {
    using nlohmann::json;
    auto records = [](const std::vector<cicada::numerics::GenerationRecord>& h) {
      json a = json::array();
      for (const auto& g : h)
        a.push_back({{"generation", g.generation}, {"evaluations", g.evaluations}, {"best", g.best}});
      return a;
    };
    if (!cpso_) return json({{"history", json::array()}, {"swarms", json::array()}}).dump();
    json swarms = json::array();
    for (int k = 0; k < cpso_->n_swarms(); ++k) {
      const auto& s = cpso_->swarm(k);
      swarms.push_back({{"swarm", k},
                        {"group", group_ids_[k]},
                        {"dims", cpso_->partition().groups[k]},
                        {"size", s.size()},
                        {"resets", cpso_->resets_per_swarm()[k]},
                        {"evaluations", s.evaluations()},
                        {"history", records(s.history())}});
    }
    return json({{"mode", mode_},
                 {"partition", partition_},
                 {"swarms", swarms},
                 {"resets", cpso_->resets()},
                 {"history", records(cpso_->history())},
                 {"evaluations", cpso_->evaluations()},
                 {"best", cpso_->best_fitness()},
                 {"stop_reason", cicada::numerics::ToString(cpso_->stop_reason())}})
        .dump();
  }

  // Checkpoint and resume (optimizer.h 1.1): the ledger and the kernel, generator included.
  std::string DoSaveState() override { return cicada_plugins::SaveKernelState("cicada-cpso-state 1", ledger_, cpso_); }
  void DoLoadState(const std::string& s) override { cicada_plugins::LoadKernelState("cicada-cpso-state 1", s, ledger_, cpso_); }

  void DoReset() override {
    cpso_.reset();
    ledger_.Reset();
  }

 private:
  static constexpr uint64_t kPartitionStream = 0x7061727469746e6full;  // "partition"

  void StartBatch() { ledger_.Start(cpso_->batch_size()); }

  // Parameters (Table 12 defaults).
  int swarm_size_ = 25, generations_ = 400, stall_generations_ = 0;
  double w_ = 0.5, w_min_ = 0.75, w_max_ = 1.0, c1_ = 1.65, c2_ = 1.65, vmax_fraction_ = 0.2,
         epsilon_ = 0.2, function_tolerance_ = 1e-6;
  std::string inertia_ = "constant", partition_ = "groups", mode_ = "cooperative",
              coefficients_ = "per_dimension";

  // Run state; the ledger numbers the candidates and collects their fitnesses.
  std::optional<CooperativeSwarm> cpso_;
  std::vector<int> group_ids_;  // the host's group id behind each swarm slot
  cicada::BatchLedger ledger_;
};

}  // namespace

CICADA_PLUGIN("cpso", CooperativePso)
