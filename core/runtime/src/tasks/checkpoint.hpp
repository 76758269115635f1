// Private: checkpoints of long runs, so that `cicada run CONFIG --resume` continues a killed run
// and gives the same tables, bit for bit (docs/experiments.md, "Checkpoint and resume").
//
// A run whose results go to P/N keeps its checkpoint in the sibling folder P/.N.checkpoint/: a
// manifest.json (what the checkpoint belongs to) and one file per entry, each written to a
// temporary file, flushed to disk and renamed, so an entry is whole or absent whatever kills the
// process. A compare task writes one entry per finished (method, run); a tune task one entry,
// replaced between batches, with the optimizer's state. A successful run removes the folder.
//
// Every entry records what it stands for ("stands_for": method, run, seed, and the stream: a
// hash of the checkpoint's identity, which fixes the candidates the run asks for), so that a
// resume never mixes entries of two runs that shared the folder: one that does not match is
// refused, exit 2.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "cicada/runtime/experiment.hpp"
#include "cicada/runtime/optimizer_driver.hpp"

namespace cicada::runtime {

// A double as C99 hex-float text ("0x1.8p+1", "inf", "nan"), which strtod reads back bit for bit.
Json HexDouble(double x);
double FromHexDouble(const Json& j);  // throws std::runtime_error on anything else
Json HexDoubles(const std::vector<double>& v);
std::vector<double> FromHexDoubles(const Json& j);

// A driver's bookkeeping (everything in DriverResult) as JSON with exact doubles, and back.
Json DriverResultJson(const DriverResult& r);
DriverResult DriverResultFromJson(const Json& j);

// What a checkpoint must match to be resumed: the task kind, the resolved config without
// task.threads (the thread count does not change the numbers) and "kind name" -> version of
// every component and optimizer the task uses.
Json CheckpointIdentity(const Experiment& e);

// P/.N.checkpoint for the results folder out_dir, resolved as RunFolder resolves it.
std::string CheckpointFolder(const std::string& out_dir);

class Checkpoint {
 public:
  // With resume, accepts the checkpoint in `folder` if its identity matches (else ConfigError,
  // exit 2, naming the difference) or notes that there is none (the run starts afresh). Without
  // resume, an existing checkpoint is discarded, with a note. Notes go to stderr unless quiet.
  Checkpoint(std::string folder, Json identity, bool resume, bool quiet);

  bool resumed() const { return resumed_; }  // an existing checkpoint was accepted
  bool quiet() const { return quiet_; }
  const std::string& folder() const { return folder_; }

  struct Entry {
    Json meta;
    std::string bytes;  // opaque (an optimizer's state), may be empty
  };
  // The entries of the accepted checkpoint, by name (empty when not resumed); each one's
  // stream is this run's (else the constructor refused the checkpoint).
  const std::map<std::string, Entry>& loaded() const { return loaded_; }
  // The loaded entry `name` (null if absent); ConfigError when it stands for something else than
  // `stands_for` ({"method", "run", "seed"}): another method, run or seed.
  const Entry* Find(const std::string& name, const Json& stands_for) const;
  // Writes (or replaces) an entry atomically, recording what it stands for (the stream added);
  // creates the folder and manifest on first use. Thread-safe. Throws RunError when the disk refuses.
  void Save(const std::string& name, const Json& stands_for, const Json& meta, const std::string& bytes = "");
  const std::string& stream() const { return stream_; }
  // After a successful run: the checkpoint is no longer needed.
  void Remove();

  // Test-only hook (docs/experiments.md): CICADA_TEST_KILL_AFTER=n makes the process raise
  // SIGKILL right after its n-th saved entry; while it is set, a tune saves after every batch.
  static bool TestHookActive();

 private:
  void Accept(const Json& manifest);
  void LoadEntries();

  std::string folder_;
  Json identity_;
  std::string stream_;  // hash of identity_: the same config and components ask for the same candidates
  bool resumed_ = false, quiet_ = false, created_ = false;
  std::map<std::string, Entry> loaded_;
  std::mutex mutex_;
};

// The checkpoint of a tune or compare task run into out_dir (RunOptions::resume decides what
// happens to an existing one); null for the other tasks, which are not checkpointed.
std::unique_ptr<Checkpoint> OpenCheckpoint(const Experiment& e, const std::string& out_dir, const RunOptions& ro);

// What an entry stands for: a tune task's (its optimizer, run 0, the task seed), and run r of
// method k of a compare task (seed DeriveSeed(task seed, r)).
Json TuneStandsFor(const TaskSpec& t);
Json CompareRunStandsFor(const TaskSpec& t, int k, int r);

// The tune task's checkpoint entry: the driver's bookkeeping and the optimizer's state, and (an
// isolated tune) the candidates that failed so far, as FailuresCheckpointJson writes them.
std::optional<TuneState> LoadTuneState(const Checkpoint& c, const TaskSpec& t);
void SaveTuneState(Checkpoint& c, const TaskSpec& t, const TuneState& s, const Json& failures = Json::array());
// The failed candidates the loaded tune entry holds (an empty array when none, or none saved).
Json LoadTuneFailures(const Checkpoint& c, const TaskSpec& t);

}  // namespace cicada::runtime
