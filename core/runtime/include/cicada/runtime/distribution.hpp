// Evaluation spread over the processes of one job (the cicada-mpi host: MPI ranks), with the
// same numbers as one process. The runtime knows only this seam and a Transport that moves
// bytes; the MPI calls live in the host (hosts/cicada-mpi), so cicada_runtime and the plain
// cicada command never depend on MPI.
//
// Protocol (docs/mpi.md): every rank loads the same experiment and builds its own graphs. At
// start-up each rank sends rank 0 its host name and its components' fingerprints (or why it
// could not load the experiment); rank 0 refuses any difference. A tune: rank 0 runs the
// optimizer and hands each ask/tell batch's rows out to the ranks; each rank scores what it
// gets on its own worker pool and answers with fitness, status and captured values, or with an
// error. A batch goes out in one message per rank (an even slice each), or in chunks to
// whichever rank is idle (hand_out.hpp), rank 0 scoring its own on a second thread, so that
// ranks of unequal speed, or candidates of unequal cost, finish together; rank 0 times both
// ways and keeps the faster (cheap batches always go out evenly). Rank 0 folds the batch in ask
// order, whoever scored which row. A compare: the (method, run) pairs go out in chunks, a rank's
// threads' worth at a time to whichever rank is idle. Rank 0 alone prints progress and writes
// results.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "cicada/runtime/json_document.hpp"
#include "cicada/runtime/optimizer_driver.hpp"
#include "cicada/runtime/plugin_registry.hpp"

namespace cicada::runtime {

struct Experiment;
class AutoHandOut;
class HandOut;
class LocalLane;
class MessageReader;

// Byte messages between the ranks of a job, in order per (sender, receiver) pair.
class Transport {
 public:
  virtual ~Transport() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  virtual std::string host() const = 0;  // this process's host name
  virtual void Send(int to, const std::string& bytes) = 0;
  virtual std::string Receive(int from) = 0;  // blocks until rank `from`'s next message is there
  // Without blocking: is a message from some rank waiting to be received? Which (`from`)?
  virtual bool Poll(int& from) = 0;
  // How many CPUs this process may run on (its affinity: mpirun binds ranks); 0 = unknown.
  virtual int cpus() const { return 0; }
};

// How a tune's batches go out: Auto times both ways and keeps the faster, switching only for a
// clear (3 %) gain, and always evenly while a rank's even share takes under kDynamicShareSeconds;
// Static and Dynamic force one way (tests, and CICADA_MPI_HAND_OUT for diagnosis: docs/mpi.md).
// Compare jobs always go out dynamically.
enum class HandOutMode { Auto, Static, Dynamic };
inline constexpr double kDynamicShareSeconds = 1e-3;

// What each rank loaded: component name -> {kind, version, library file name, content hash}.
Json ComponentFingerprints(const PluginRegistry& registry);

class Distribution {
 public:
  explicit Distribution(Transport& t);
  ~Distribution();
  Distribution(const Distribution&) = delete;
  Distribution& operator=(const Distribution&) = delete;
  int rank() const { return t_.rank(); }
  int size() const { return t_.size(); }
  bool root() const { return t_.rank() == 0; }
  void SetHandOut(HandOutMode m) { mode_ = m; }

  // Every rank, once, before any work: `fingerprints` of this rank's components, or `load_error`
  // (non-empty) when it could not load the experiment. Returns "" when every rank may go on,
  // else the refusal naming the rank, its host and the component (the same text on every rank).
  std::string StartUp(const Json& fingerprints, const std::string& load_error);

  // Rank 0: scores rows [begin, end) across the ranks, its own share on `local`. After a failure
  // nothing more is handed out, and every answer still due is awaited before RunError is thrown,
  // naming the rank and host.
  void ScoreBatch(CandidateBatch& b, int begin, int end, BatchScorer& local);
  // Rank 0: runs `jobs` across the ranks, `per_claim` at a time (a rank's threads) to whichever
  // rank is idle; `run_here` runs rank 0's (on rank 0's second thread); each other rank's
  // records arrive, on the calling thread, through `accept(job, record)` as they come.
  void RunJobs(const std::vector<int>& jobs, int per_claim,
               const std::function<void(const std::vector<int>&)>& run_here,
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
  // Rank 0, after StartUp: "" or why `threads` threads per rank will share CPUs on some rank
  // (it is bound to fewer: mpirun binds each of 2 ranks to one core unless told otherwise).
  std::string CrowdedRanks(int threads) const;

 private:
  // Rank 0: the next message of rank r; a stop while waiting (Interrupted) names r on stderr.
  std::string Await(int r);
  bool ChunksNext(int rows);  // how the next batch goes out
  void ScoreEvenly(CandidateBatch& b, int begin, int end, BatchScorer& local);
  void ScoreInChunks(CandidateBatch& b, int begin, int end, BatchScorer& local);
  // Rank 0: hands out h's chunks until all are answered: to the other ranks as request(first,
  // last), whose answer goes to answer(reader, first, last), and to rank 0's lane as
  // here(first, last), looking for answers every `nap` seconds. Throws the first failure once
  // nothing is due any more.
  void Spread(HandOut& h, double nap, const std::function<std::string(int, int)>& request,
              const std::function<void(MessageReader&, int, int)>& answer, const std::function<void(int, int)>& here);
  [[noreturn]] void StopSpreading(HandOut& h, const std::vector<std::pair<int, int>>& due);

  Transport& t_;
  std::vector<std::string> hosts_;  // per rank, after StartUp
  std::vector<int> cpus_;           // per rank, after StartUp (0 = unknown)
  bool stopped_ = false;
  HandOutMode mode_ = HandOutMode::Auto;
  double seconds_per_row_ = -1;  // rank 0's scoring time per row of its last share; < 0 unknown
  std::unique_ptr<AutoHandOut> auto_;  // Auto's timings of both ways and its choice
  std::unique_ptr<LocalLane> lane_;  // rank 0's second thread, made on first need
};

// A BatchScorer that hands every batch to Distribution::ScoreBatch (rank 0 of a tune).
class DistributedScorer : public BatchScorer {
 public:
  DistributedScorer(Distribution& d, BatchScorer& local) : d_(d), local_(local) {}
  void Score(CandidateBatch& b, int begin, int end) override { d_.ScoreBatch(b, begin, end, local_); }
  int lanes() const override { return local_.lanes(); }

 private:
  Distribution& d_;
  BatchScorer& local_;
};

// A rank other than 0: builds the task's graphs as rank 0 does and serves until stopped.
void ServeExperiment(const Experiment& e, Distribution& d);

}  // namespace cicada::runtime
