// Drives an ask/tell optimizer: asks for a batch, evaluates it on the worker pool, tells the
// fitnesses back in ask order. Results are placed by candidate id, never by completion order, so
// the same seed gives the same numbers for any thread count.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "cicada/runtime/json_document.hpp"
#include "cicada/runtime/plugin_registry.hpp"
#include "cicada/runtime/worker_pool.hpp"

namespace cicada::runtime {

struct SearchSpace {
  std::vector<double> lower, upper;
  std::vector<int32_t> is_integer, group_id;
  int n_groups = 1;
};

struct CandidateResult {
  double fitness = 0;
  int32_t status = CICADA_EVAL_COMPLETE;  // COMPLETE | DIVERGED | FAILED
};

// Evaluates one candidate on one worker; throw to abort the whole run (a failed component).
using CandidateEvaluator = std::function<CandidateResult(int worker, const double* x)>;

// The candidates of one batch, a row each, grown on demand and never copied: a batch of 40 at
// dimension 10,000 holds 40 rows, not the most the optimizer may hand out (issue 11: 4096 rows
// cost 683 MB at dimension 20,000). A scorer fills f and st (and captured) of the rows it scores.
struct CandidateBatch {
  int dim = 0;
  std::vector<std::vector<double>> x;
  std::vector<int64_t> ids;
  std::vector<double> f;
  std::vector<int32_t> st;
  std::vector<std::vector<double>> captured;  // DriverOptions::capture's, per row (kept for reuse)
  // Isolated scoring (task.isolate): why row i's worker could not score it, "" when it did. Set
  // by the scorer of every row, so that the reasons of rows scored on other ranks travel too.
  std::vector<std::string> failure;
  // Capture only candidates that beat this (the best of the batches before), and only when set.
  bool capture = false;
  double best_before = 0;
  void EnsureRows(size_t n);
  void EnsureCaptures(size_t n) {
    if (captured.size() < n) captured.resize(n);
  }
};

// Scores rows [begin, end) of a batch: on this process's worker pool (LocalScorer), or spread
// over the processes of a job (distribution.hpp). Throws as the evaluator does.
class BatchScorer {
 public:
  virtual ~BatchScorer() = default;
  virtual void Score(CandidateBatch& b, int begin, int end) = 0;
  virtual int lanes() const { return 1; }  // how many rows it scores at once (its threads)
};

// The worker pool's scorer: each row on some worker, with that worker's evaluator and capture.
class LocalScorer : public BatchScorer {
 public:
  LocalScorer(WorkerPool& pool, CandidateEvaluator evaluate,
              std::function<void(int worker, std::vector<double>& out)> capture = {})
      : pool_(pool), evaluate_(std::move(evaluate)), capture_(std::move(capture)) {}
  void Score(CandidateBatch& b, int begin, int end) override;
  int lanes() const override { return pool_.size(); }

 private:
  WorkerPool& pool_;
  CandidateEvaluator evaluate_;
  std::function<void(int, std::vector<double>&)> capture_;
};

// A batch that improved the best: the evaluations after it, the new best, and what
// DriverOptions::capture took from the worker right after scoring that candidate.
struct Improvement {
  long evaluations = 0;
  double best_fitness = 0;
  std::vector<double> values;
};

struct DriverResult {
  std::vector<double> best_x;
  double best_fitness = 0;
  long evaluations = 0, diverged = 0, failed = 0, batches = 0;
  std::vector<std::pair<long, double>> history;  // (evaluations so far, best so far) per batch
  std::vector<Improvement> improvements;  // per improving batch, only when DriverOptions::capture is set
  double wall_seconds = 0;  // a resumed run: the saved run's wall time included
  int candidate_rows = 0;  // candidate rows the driver allocated: the largest batch (+ 1, see AskBatch)
  Json report;  // the optimizer's own report
};

// A tune between two batches: the driver's bookkeeping so far and the optimizer's saved state
// (optimizer.h 1.1, save_state). What a checkpoint holds, and what a resumed run starts from.
struct TuneState {
  DriverResult progress;
  std::string optimizer_state;
};

struct DriverOptions {
  uint64_t seed = 1;
  int64_t max_evaluations = 0;  // 0 = the optimizer's own stopping rules
  bool progress = true;         // a status line on stderr now and then
  // Optional: called with (evaluations done, max_evaluations, best so far) when a status line is
  // due (whether or not progress prints it) and once at the end (RunOptions::progress).
  std::function<void(long, long, double)> on_progress;
  std::string label = "tune";
  // Checkpointing (optional). resume_from: continue that saved run (its optimizer's load_state;
  // ConfigError if the optimizer refuses the state). save: called between batches with the state
  // so far, when the optimizer can save it, at most every kSaveSeconds and at least 20 times as
  // long apart as a save takes (every batch with save_every_batch, for tests).
  const TuneState* resume_from = nullptr;
  std::function<void(const TuneState&)> save;
  bool save_every_batch = false;
  // Optional (best_signals.csv): called on the evaluating worker right after a candidate is scored
  // and only when it beats the best of the batches before (so at most a few calls per batch);
  // fills `out` from that worker's state. Which capture is kept is decided in ask order, so the
  // kept values do not depend on the thread count.
  std::function<void(int worker, std::vector<double>& out)> capture;
};
inline constexpr double kSaveSeconds = 5.0;

// Does the optimizer implement the optional save_state / load_state pair (optimizer.h 1.1)?
bool OptimizerSavesState(const cicada_optimizer_api* api);

// The first evaluation count of `history` whose best-so-far lies within 0.5 * 10^-decimals of the
// final best (the best-so-far never rises, so it stays there): "converged to the d-th decimal",
// at the resolution of one entry per batch. -1 for an empty history.
long EvaluationsToConverge(const std::vector<std::pair<long, double>>& history, int decimals);

DriverResult RunOptimizer(const OptimizerFactory& factory, const Json& params, const SearchSpace& space,
                          WorkerPool& pool, const CandidateEvaluator& evaluate, const DriverOptions& options);
// The same with any scorer (options.capture is then the scorer's business; the driver only says
// per batch whether to capture). Results are folded in ask order whoever scored them.
DriverResult RunOptimizer(const OptimizerFactory& factory, const Json& params, const SearchSpace& space,
                          BatchScorer& scorer, const DriverOptions& options);

}  // namespace cicada::runtime
