// Cooperative particle swarm optimisation (thesis section 2.4, Algorithm 1, eqs. 17-19) as an
// ask/tell driver over one ParticleSwarm per variable group.
//
// Every candidate is a full-dimension vector: the context vector (the global bests of all swarms,
// eq. 19) with one swarm's particle substituted in that swarm's dimensions. The driver never sees
// the objective; the caller evaluates the batch and tells the fitnesses back.
//
//   CooperativeSwarm cpso(box, Partition::FromGroupIds(group_id), options, seed);
//   while (!cpso.done()) {
//     Eigen::VectorXd f(cpso.batch_size());
//     for (int i = 0; i < cpso.batch_size(); ++i) f[i] = objective(cpso.candidates().row(i));
//     cpso.Tell(f);
//   }
//
// Evaluation schedule (docs/cpso.md): one batch is one generation of one swarm, the swarms taking
// turns in group order, exactly as Algorithm 1 evaluates them; within a batch the context is
// fixed, so its candidates may be evaluated in parallel. After each batch the context takes the
// swarm's new global best, so the next swarm already sees it (Gauss-Seidel, as in Algorithm 1).
//
// Decentralised mode (dPSO, section 2.4.1.3): the groups are optimised one after another, each by
// a full PSO run of its own, with every other group held at a fixed reference point (the middle
// of the box) and no exchange; at the end the groups' bests are joined and that joined vector is
// evaluated once (one last batch of one candidate), and it is the result.
//
// Same box, partition, options and seed give bit-identical runs.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "cicada/numerics/optimization/pso.hpp"

namespace cicada::numerics {

// Which dimensions each swarm searches: groups[k] lists swarm k's dimensions (ascending). Every
// dimension belongs to exactly one group; no group is empty.
struct Partition {
  std::vector<std::vector<int>> groups;

  // One group per distinct id, in ascending id order; ids with no dimension are skipped.
  static Partition FromGroupIds(const std::vector<int>& group_id);
  // The control of Table 4 (RPCPSO): the same number of groups with the same sizes, but the
  // dimensions dealt out by a seeded random permutation.
  static Partition RandomLike(const Partition& like, uint64_t seed);
  // Throws std::invalid_argument unless the groups cover 0..dim-1 exactly once.
  void Validate(int dim) const;
  std::vector<int> GroupIds(int dim) const;  // the inverse: group index of every dimension
};

enum class CpsoMode {
  Cooperative,    // Algorithm 1
  Decentralised,  // dPSO: the groups one after another, no exchange
};

struct CpsoOptions {
  // Per-swarm settings: swarm_size (s, per swarm), inertia, c1, c2, vmax_fraction (v_max^k as a
  // fraction of each of the swarm's ranges), coefficients. Its stopping fields are ignored: the
  // driver's own, below, apply.
  PsoOptions swarm;
  CpsoMode mode = CpsoMode::Cooperative;
  // Cooperative: iterations of Algorithm 1, the initial one (line 2) included, so at most
  // generations * (sum of swarm sizes) evaluations. Decentralised: generations of each group's run.
  int generations = 400;
  // Cooperative: stop after this many iterations whose context fitness improved by no more than
  // function_tolerance * max(1, |previous|); decentralised: the same rule per group run. 0 = off.
  int stall_generations = 0;
  double function_tolerance = 1e-6;
  // Total evaluations, met exactly (the last batch is cut short). 0 = no budget. Decentralised:
  // one evaluation is kept for the joined vector and the rest is shared equally by the groups.
  int64_t max_evaluations = 0;
  // Stagnation reset (cooperative only): before its turn, a swarm whose particles all lie within
  // epsilon of each other (ParticleSwarm::Spread(): the largest extent along any of its
  // dimensions, as a fraction of that dimension's range) is scattered anew when the global best of
  // at least one other swarm has changed since its previous turn. epsilon = 0 turns it off.
  double epsilon = 0.2;
};

class CooperativeSwarm {
 public:
  using Matrix = ParticleSwarm::Matrix;

  // Throws std::invalid_argument on a bad box, partition or options.
  CooperativeSwarm(SearchBox box, Partition partition, CpsoOptions options, uint64_t seed);

  int dim() const { return static_cast<int>(lower_.size()); }
  int n_swarms() const { return static_cast<int>(swarms_.size()); }
  const CpsoOptions& options() const { return options_; }
  const Partition& partition() const { return partition_; }

  // [ask] The first batch_size() rows of candidates() await evaluation (full dimension). 0 once
  // done. current_swarm() is the swarm they belong to.
  int batch_size() const;
  const Matrix& candidates() const { return candidates_; }
  int current_swarm() const { return current_; }

  // [tell] Exactly batch_size() fitnesses (minimised; non-finite counts as +inf).
  void Tell(const Eigen::Ref<const Eigen::VectorXd>& fitness);

  bool done() const { return stop_ != StopReason::None; }
  StopReason stop_reason() const { return stop_; }

  // Cooperative: the context vector and its fitness (the best evaluated so far). Decentralised:
  // the joined vector of the groups' bests, and its fitness once evaluated (+inf before).
  const Eigen::VectorXd& best_position() const { return best_x_; }
  double best_fitness() const { return best_f_; }
  const Eigen::VectorXd& context() const { return context_; }

  const ParticleSwarm& swarm(int k) const { return swarms_[k]; }  // its history() is per swarm
  int64_t evaluations() const { return evaluations_; }
  int iteration() const { return iteration_; }  // cooperative: iterations completed
  int resets() const;                           // stagnation resets, all swarms
  const std::vector<int>& resets_per_swarm() const { return resets_; }
  // Cooperative: one record per completed iteration (and one for a last, cut-short iteration).
  // Decentralised: one per group run (best = that run's best, under the reference context) and
  // one for the joined vector.
  const std::vector<GenerationRecord>& history() const { return history_; }

  // Checkpoints, as ParticleSwarm's (kernel_state.cpp): every swarm's state and the driver's.
  void SaveState(StateWriter& w) const;
  void LoadState(StateReader& r);

 private:
  void StartTurn();
  void FillCandidates();
  void EndIteration();
  void FinishDecentralised();
  int64_t Remaining() const;

  CpsoOptions options_;
  Partition partition_;
  Eigen::VectorXd lower_, upper_;
  std::vector<bool> is_integer_;
  std::vector<ParticleSwarm> swarms_;

  Matrix candidates_;
  int batch_ = 0;
  int current_ = 0;
  Eigen::VectorXd context_, best_x_;
  double best_f_;
  bool joined_pending_ = false;  // decentralised: the joined vector is the current batch

  int64_t evaluations_ = 0;
  int iteration_ = 0;
  double iteration_start_best_;
  int stalled_ = 0;
  StopReason stop_ = StopReason::None;
  std::vector<GenerationRecord> history_;

  // Stagnation reset bookkeeping: how often each swarm's global best position has changed, and
  // the total of the others' counts at each swarm's previous turn.
  std::vector<int64_t> changes_, seen_changes_;
  std::vector<int> resets_;
};

}  // namespace cicada::numerics
