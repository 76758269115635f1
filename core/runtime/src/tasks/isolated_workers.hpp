// Private: evaluation workers in child processes (task.isolate / `cicada run --isolate`,
// docs/experiments.md "Plugins that crash or hang"). Each worker of the pool owns one child,
// forked from the loaded process (the plan, the plugins and the worker's graph instances are
// already there), that scores one candidate per request over a socket. A child that dies (a
// segfault, an abort) or overruns task.evaluation_timeout_s costs that candidate only: it is
// told to the optimizer as FAILED, recorded with the reason, and a new child takes the place.
// A plugin error the child reports (RunError) ends the run as it does in-process, and a fitness
// travels as its eight bytes, so a run where nothing crashes gives the in-process numbers.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "cicada/runtime/optimizer_driver.hpp"

namespace cicada::runtime {

// What a child does for one candidate: score x on graph `graph` (the task's numbering: 0 for a
// tune, method k for a compare) with worker `worker`'s instances, and when `capture` is set and
// the candidate beats `best_before`, fill `captured` (best_signals.csv). Runs in the child only.
using ChildEvaluation = std::function<CandidateResult(int worker, int graph, const double* x, bool capture,
                                                      double best_before, std::vector<double>& captured)>;

// One worker's child process.
class IsolatedWorker {
 public:
  // Starts the child. timeout_s > 0: the most one evaluation may take (0: no limit).
  IsolatedWorker(int worker, ChildEvaluation evaluate, double timeout_s);
  ~IsolatedWorker();  // kills the child
  IsolatedWorker(const IsolatedWorker&) = delete;
  IsolatedWorker& operator=(const IsolatedWorker&) = delete;

  // Scores x (dim values) in the child. When the child dies or overruns the limit: FAILED, `why`
  // says how ("killed by signal 11 (SIGSEGV)", "timeout after 0.5 s"), and a new child is
  // started. Rethrows a plugin error as RunError; throws Interrupted on a stop request.
  CandidateResult Evaluate(int graph, const double* x, int dim, bool capture, double best_before,
                           std::vector<double>& captured, std::string& why);
  int restarts() const { return restarts_; }

 private:
  void Start();
  std::string Reap(bool kill_first);  // ends the child; what ended it
  bool Receive(void* buf, size_t n, double deadline, std::string& why);
  [[noreturn]] void Serve(int fd);

  int worker_;
  ChildEvaluation evaluate_;
  double timeout_s_;
  pid_t pid_ = -1;
  int fd_ = -1;
  int restarts_ = 0;
};

// A candidate an isolated worker could not score.
struct CandidateFailure {
  int64_t candidate = 0;  // the optimizer's id
  std::vector<double> x;
  std::string reason;
};

// The rows of a batch on isolated workers: pool worker w sends its rows to lanes[w].
class IsolatedScorer : public BatchScorer {
 public:
  IsolatedScorer(WorkerPool& pool, std::vector<IsolatedWorker*> lanes, int graph, std::string label, bool quiet)
      : pool_(pool), lanes_(std::move(lanes)), graph_(graph), label_(std::move(label)), quiet_(quiet) {}
  // Sets b.failure for each row: why it failed, or "".
  void Score(CandidateBatch& b, int begin, int end) override;
  int lanes() const override { return pool_.size(); }

 private:
  WorkerPool& pool_;
  std::vector<IsolatedWorker*> lanes_;
  int graph_;
  std::string label_;
  bool quiet_;
};

// The failed candidates of a run, taken from the batches' failure reasons after the scorer it
// wraps (isolated workers, or a distributed scorer over them on every rank) has scored them.
class FailureRecord : public BatchScorer {
 public:
  explicit FailureRecord(BatchScorer& scorer) : scorer_(scorer) {}
  void Score(CandidateBatch& b, int begin, int end) override;
  int lanes() const override { return scorer_.lanes(); }
  // The failures so far, by candidate id (so their order does not depend on timing).
  std::vector<CandidateFailure> Failures() const;
  // A resumed run's failures from before the kill (its checkpoint), counted as this run's.
  void Restore(std::vector<CandidateFailure> earlier);

 private:
  BatchScorer& scorer_;
  std::vector<CandidateFailure> failures_;  // only the driver's thread scores through it
};

// One worker per pool thread, each running `evaluate` in its child.
std::vector<std::unique_ptr<IsolatedWorker>> StartIsolatedWorkers(int n, const ChildEvaluation& evaluate,
                                                                  double timeout_s);

struct Plan;
// metrics.json's "failed_candidates": each one's id, parameters by name and reason.
Json FailuresJson(const std::vector<CandidateFailure>& failures, const Plan& plan);
// The same in a checkpoint entry, the parameters as exact doubles (hex floats), and back; the
// reader throws std::exception on a damaged entry.
Json FailuresCheckpointJson(const std::vector<CandidateFailure>& failures);
std::vector<CandidateFailure> FailuresFromCheckpointJson(const Json& j);

}  // namespace cicada::runtime
