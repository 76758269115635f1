// Evaluation spread over the processes of one job (the cicada-mpi host: MPI ranks), with the
// same numbers as one process. The runtime knows only this seam and a Transport that moves
// bytes; the MPI calls live in the host (hosts/cicada-mpi), so cicada_runtime and the plain
// cicada command never depend on MPI.
//
// Protocol (docs/mpi.md): every rank loads the same experiment and builds its own graphs. At
// start-up each rank sends rank 0 its host name and its components' fingerprints (or why it
// could not load the experiment); rank 0 refuses any difference. A tune: rank 0 runs the
// optimizer, and sends each ask/tell batch's rows to the ranks in one message per rank (a
// contiguous slice each, rank 0 keeps the first); each rank scores its slice on its own worker
// pool and answers with fitness, status and captured values, or with an error. Rank 0 folds the
// batch in ask order. A compare: rank 0 deals the (method, run) pairs round robin and collects
// the records. Rank 0 alone prints progress and writes results.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "cicada/runtime/json_document.hpp"
#include "cicada/runtime/optimizer_driver.hpp"
#include "cicada/runtime/plugin_registry.hpp"

namespace cicada::runtime {

struct Experiment;

// Byte messages between the ranks of a job, in order per (sender, receiver) pair.
class Transport {
 public:
  virtual ~Transport() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  virtual std::string host() const = 0;  // this process's host name
  virtual void Send(int to, const std::string& bytes) = 0;
  virtual std::string Receive(int from) = 0;
};

// What each rank loaded: component name -> {kind, version, library file name, content hash}.
Json ComponentFingerprints(const PluginRegistry& registry);

class Distribution {
 public:
  explicit Distribution(Transport& t) : t_(t) {}
  Distribution(const Distribution&) = delete;
  Distribution& operator=(const Distribution&) = delete;
  int rank() const { return t_.rank(); }
  int size() const { return t_.size(); }
  bool root() const { return t_.rank() == 0; }

  // Every rank, once, before any work: `fingerprints` of this rank's components, or `load_error`
  // (non-empty) when it could not load the experiment. Returns "" when every rank may go on,
  // else the refusal naming the rank, its host and the component (the same text on every rank).
  std::string StartUp(const Json& fingerprints, const std::string& load_error);

  // Rank 0: scores rows [begin, end) across the ranks, its own slice on `local`. Every rank's
  // answer is awaited before an error is thrown: RunError naming the rank and host.
  void ScoreBatch(CandidateBatch& b, int begin, int end, BatchScorer& local);
  // Rank 0: runs `jobs` across the ranks (round robin); `run_here` runs rank 0's share; each other
  // rank's records arrive through `accept(job, record)` in job order per rank.
  void RunJobs(const std::vector<int>& jobs, const std::function<void(const std::vector<int>&)>& run_here,
               const std::function<void(int job, const Json& record)>& accept);
  // Rank 0: ends every other rank's Serve (idempotent; also after a failure).
  void Stop();

  // Other ranks: answer rank 0's requests until it stops: batches (on `scorer`; null: the task
  // has none) and job lists (`jobs` returns one record per job, in order). A failure is sent to
  // rank 0 as an error, and later requests get the same error.
  void Serve(BatchScorer* scorer, const std::function<Json(const std::vector<int>&)>& jobs);
  // Other ranks whose set-up failed: answer every request with `error` until stopped.
  void ServeFailed(const std::string& error);

  std::string Name(int rank) const;  // "rank 2 (host node07)"

 private:
  // Rank 0: the next message of rank r; a stop while waiting (Interrupted) names r on stderr.
  std::string Await(int r);

  Transport& t_;
  std::vector<std::string> hosts_;  // per rank, after StartUp
  bool stopped_ = false;
};

// A BatchScorer that hands every batch to Distribution::ScoreBatch (rank 0 of a tune).
class DistributedScorer : public BatchScorer {
 public:
  DistributedScorer(Distribution& d, BatchScorer& local) : d_(d), local_(local) {}
  void Score(CandidateBatch& b, int begin, int end) override { d_.ScoreBatch(b, begin, end, local_); }

 private:
  Distribution& d_;
  BatchScorer& local_;
};

// A rank other than 0: builds the task's graphs as rank 0 does and serves until stopped.
void ServeExperiment(const Experiment& e, Distribution& d);

}  // namespace cicada::runtime
