// The protocol of a distributed run (distribution.hpp): start-up check, batches, job lists, stop.
#include "cicada/runtime/distribution.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <thread>
#include <utility>

#include "cicada/runtime/interrupt.hpp"
#include "distributed/auto_hand_out.hpp"
#include "distributed/hand_out.hpp"
#include "distributed/local_lane.hpp"
#include "distributed/message.hpp"

namespace cicada::runtime {

namespace {

// After a stop while a rank's answer is due: a stop from outside (Ctrl-C, scancel) and mpirun's
// SIGTERM after a rank died look alike here; mpirun names a dead rank itself.
constexpr const char* kStopNote =
    "stopped, nothing written (mpirun names any rank that ended early; without such a line the job was "
    "stopped from outside)";

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Test hooks (tests/scripts/test_mpi.py): the rank named by CICADA_TEST_KILL_RANK kills itself
// (SIGKILL) at its first request, the one named by CICADA_TEST_FAIL_RANK fails it, so that the
// fault tests need no timing.
void TestHooksAtWork(int rank) {
  auto named = [rank](const char* var) {
    const char* v = std::getenv(var);
    return v && *v && std::atoi(v) == rank;
  };
  if (named("CICADA_TEST_KILL_RANK")) std::raise(SIGKILL);
  if (named("CICADA_TEST_FAIL_RANK")) throw RunError("evaluation failed (test hook CICADA_TEST_FAIL_RANK)");
}

std::string ErrorMessage(const std::string& text) {
  MessageWriter w(MessageKind::Error);
  w.PutText(text);
  return w.bytes();
}

// The first line of a (multi-line) load error, for the one-line refusal.
std::string FirstLine(const std::string& s) { return s.substr(0, s.find('\n')); }

// The first difference between rank 0's components and another rank's, or "".
std::string CompareFingerprints(const Json& mine, const Json& theirs, const std::string& who) {
  for (auto it = mine.begin(); it != mine.end(); ++it) {
    const Json& a = it.value();
    const std::string lib0 = a["library"].get<std::string>(), v0 = a["version"].get<std::string>();
    if (!theirs.contains(it.key()))
      return who + " lacks component '" + it.key() + "' (rank 0 loaded version " + v0 + " from " + lib0 +
             "); install the same plugins on every node (CICADA_PLUGIN_PATH, docs/mpi.md)";
    const Json& b = theirs[it.key()];
    if (a == b) continue;
    return "component '" + it.key() + "' differs: rank 0 loaded version " + v0 + " from " + lib0 + " (hash " +
           a["hash"].get<std::string>() + "), " + who + " version " + b["version"].get<std::string>() + " from " +
           b["library"].get<std::string>() + " (hash " + b["hash"].get<std::string>() +
           "); every rank must load the same build of every plugin";
  }
  return "";
}

}  // namespace

Distribution::Distribution(Transport& t) : t_(t), auto_(std::make_unique<AutoHandOut>()) {}
Distribution::~Distribution() = default;

std::string Distribution::Name(int r) const {
  const std::string host = r < static_cast<int>(hosts_.size()) ? hosts_[r] : "?";
  return "rank " + std::to_string(r) + " (host " + host + ")";
}

std::string Distribution::CrowdedRanks(int threads) const {
  for (int r = 0; r < static_cast<int>(cpus_.size()); ++r)
    if (cpus_[r] > 0 && cpus_[r] < threads)
      return Name(r) + " may run on " + std::to_string(cpus_[r]) + " CPU(s) but has " + std::to_string(threads) +
             " threads, which will share them: bind each rank to as many cores as --threads (mpirun --map-by slot:PE=" +
             std::to_string(threads) + ", or --bind-to none; Slurm: --cpus-per-task=" + std::to_string(threads) +
             "; docs/mpi.md)";
  return "";
}

std::string Distribution::StartUp(const Json& fingerprints, const std::string& load_error) {
  if (!root()) {
    MessageWriter w(MessageKind::Hello);
    w.PutText(t_.host());
    w.Put<int32_t>(t_.cpus());
    w.PutText(load_error);
    w.PutText(fingerprints.dump());
    t_.Send(0, w.bytes());
    const std::string bytes = t_.Receive(0);
    MessageReader v(bytes);
    return v.GetText();
  }
  hosts_.assign(static_cast<size_t>(size()), "?");
  hosts_[0] = t_.host();
  cpus_.assign(static_cast<size_t>(size()), 0);
  cpus_[0] = t_.cpus();
  std::string verdict = load_error.empty() ? "" : "rank 0 could not load the experiment";
  for (int r = 1; r < size(); ++r) {
    const std::string bytes = t_.Receive(r);
    MessageReader h(bytes);
    hosts_[r] = h.GetText();
    cpus_[r] = h.Get<int32_t>();
    const std::string error = h.GetText();
    const Json theirs = Json::parse(h.GetText());
    if (!verdict.empty()) continue;
    if (!error.empty()) verdict = Name(r) + " could not load the experiment: " + FirstLine(error);
    else verdict = CompareFingerprints(fingerprints, theirs, Name(r));
  }
  MessageWriter w(MessageKind::Verdict);
  w.PutText(verdict);
  for (int r = 1; r < size(); ++r) t_.Send(r, w.bytes());
  stopped_ = !verdict.empty();  // the others end after a refusal, without serving
  return verdict;
}

std::string Distribution::Await(int r) {
  try {
    return t_.Receive(r);
  } catch (const Interrupted& e) {  // mpirun's SIGTERM after a rank died, or the user's signal
    // Rank 0 cannot tell a signal from the user from mpirun's after a death, so it claims neither.
    std::fprintf(stderr, "error: %s while waiting for %s; %s\n", e.what(), Name(r).c_str(), kStopNote);
    throw;
  }
}

void Distribution::Stop() {
  if (!root() || stopped_) return;
  stopped_ = true;
  const std::string stop = MessageWriter(MessageKind::Stop).bytes();
  for (int r = 1; r < size(); ++r) t_.Send(r, stop);
}

// Auto: the rule of auto_hand_out.hpp, on rank 0's estimate of one rank's even share.
bool Distribution::ChunksNext(int n) {
  if (mode_ != HandOutMode::Auto) return mode_ == HandOutMode::Dynamic;
  if (seconds_per_row_ < 0) return false;
  return auto_->ChunksNext(seconds_per_row_ * n / size(), kDynamicShareSeconds);
}

void Distribution::ScoreBatch(CandidateBatch& b, int begin, int end, BatchScorer& local) {
  const int n = end - begin;
  if (n <= 0) return;
  const bool chunks = ChunksNext(n);
  const auto start = Clock::now();
  if (chunks) ScoreInChunks(b, begin, end, local);
  else ScoreEvenly(b, begin, end, local);
  auto_->Record(chunks, Since(start) / n);
}

namespace {

// A Batch request: rows [first, last) of b.
std::string BatchRequest(const CandidateBatch& b, int first, int last) {
  MessageWriter w(MessageKind::Batch);
  w.Put<int32_t>(last - first);
  w.Put<uint8_t>(b.capture);
  w.Put<double>(b.best_before);
  for (int i = first; i < last; ++i) w.PutDoubles(b.x[i].data(), b.x[i].size());
  return w.bytes();
}

// A Scores answer into rows [first, last) of b.
void ReadScores(MessageReader& m, CandidateBatch& b, int first, int last) {
  std::vector<double> values;
  for (int i = first; i < last; ++i) {
    b.f[i] = m.Get<double>();
    b.st[i] = m.Get<int32_t>();
    m.GetDoubles(values);
    if (!values.empty() && b.capture) b.captured[i].swap(values);
    b.failure[i] = m.GetText();  // an isolated worker's reason, for rank 0's record
  }
}

}  // namespace

// One message per rank, an even contiguous slice each (rank 0 keeps the first): the fewest
// messages, and no second thread.
void Distribution::ScoreEvenly(CandidateBatch& b, int begin, int end, BatchScorer& local) {
  const int n = end - begin, R = size();
  auto lo = [&](int r) { return begin + static_cast<int>(static_cast<int64_t>(n) * r / R); };
  for (int r = 1; r < R; ++r)
    if (lo(r + 1) > lo(r)) t_.Send(r, BatchRequest(b, lo(r), lo(r + 1)));  // an empty slice is neither sent nor answered
  std::exception_ptr local_error;
  const auto start = Clock::now();
  try {
    local.Score(b, lo(0), lo(1));
    if (lo(1) > lo(0)) seconds_per_row_ = Since(start) / (lo(1) - lo(0));
  } catch (...) {
    local_error = std::current_exception();
  }
  std::string remote_error;  // every answer is read before throwing, so no rank is left mid-send
  for (int r = 1; r < R; ++r) {
    if (lo(r + 1) == lo(r)) continue;
    const std::string bytes = Await(r);
    MessageReader m(bytes);
    if (m.kind() == MessageKind::Error) {
      if (remote_error.empty()) remote_error = Name(r) + ": " + m.GetText();
      continue;
    }
    ReadScores(m, b, lo(r), lo(r + 1));
  }
  if (local_error) std::rethrow_exception(local_error);
  if (!remote_error.empty()) throw RunError(remote_error);
}

// Chunks to whoever is idle. The smallest chunk is a rank's threads' worth of rows, and at least
// a quarter of a millisecond of work, so that messages stay a small part of it.
void Distribution::ScoreInChunks(CandidateBatch& b, int begin, int end, BatchScorer& local) {
  int least = local.lanes();
  if (seconds_per_row_ > 0) least = std::max(least, static_cast<int>(std::ceil(2.5e-4 / seconds_per_row_)));
  HandOut h(begin, end, size(), least, true);
  double seconds = 0;
  int rows = 0;
  // Rank 0's main thread looks for answers this often: a twentieth of a row, so that a rank waits
  // for its next chunk about 2.5 % of a row, and the looking costs little of the cores.
  const double nap = seconds_per_row_ > 0 ? std::clamp(0.05 * seconds_per_row_, 2e-5, 1e-3) : 5e-5;
  Spread(h, nap, [&](int first, int last) { return BatchRequest(b, first, last); },
         [&](MessageReader& m, int first, int last) { ReadScores(m, b, first, last); },
         [&](int first, int last) {
           const auto start = Clock::now();
           local.Score(b, first, last);
           seconds += Since(start);
           rows += last - first;
         });
  if (rows > 0) seconds_per_row_ = seconds / rows;
}

void Distribution::RunJobs(const std::vector<int>& jobs, int per_claim,
                           const std::function<void(const std::vector<int>&)>& run_here,
                           const std::function<void(int job, const Json& record)>& accept) {
  auto list = [&](int first, int last) { return std::vector<int>(jobs.begin() + first, jobs.begin() + last); };
  HandOut h(0, static_cast<int>(jobs.size()), size(), per_claim, false);
  Spread(h, 1e-3, [&](int first, int last) {
           MessageWriter w(MessageKind::Jobs);
           w.Put<uint64_t>(static_cast<uint64_t>(last - first));
           for (int i = first; i < last; ++i) w.Put<int32_t>(jobs[i]);
           return w.bytes();
         },
         [&](MessageReader& m, int first, int last) {  // into the checkpoint too, for --resume
           const Json records = Json::parse(m.GetText());
           for (int i = first; i < last; ++i) accept(jobs[i], records.at(i - first));
         },
         [&](int first, int last) { run_here(list(first, last)); });
}

void Distribution::Spread(HandOut& h, double nap, const std::function<std::string(int, int)>& request,
                          const std::function<void(MessageReader&, int, int)>& answer,
                          const std::function<void(int, int)>& here) {
  const int R = size();
  std::vector<std::pair<int, int>> due(static_cast<size_t>(R), {0, 0});  // per rank: its chunk out
  int outstanding = 0;
  auto give = [&](int r) {
    int first, last;
    if (!h.Claim(first, last)) return;
    t_.Send(r, request(first, last));
    due[r] = {first, last};
    ++outstanding;
  };
  for (int r = 1; r < R; ++r) give(r);
  if (!lane_) lane_ = std::make_unique<LocalLane>();
  lane_->Start([&] {
    try {
      int first, last;
      while (h.Claim(first, last)) here(first, last);
    } catch (...) {
      h.Abort();  // the batch fails: hand out no more
      throw;
    }
  });
  std::string remote_error;
  std::exception_ptr answer_error;
  while (outstanding > 0 || !lane_->Finished()) {
    int r = 0;
    if (outstanding > 0 && t_.Poll(r)) {
      const std::string bytes = t_.Receive(r);
      MessageReader m(bytes);
      --outstanding;
      const std::pair<int, int> chunk = std::exchange(due[r], {0, 0});
      if (m.kind() == MessageKind::Error) {
        if (remote_error.empty()) remote_error = Name(r) + ": " + m.GetText();
        h.Abort();
        continue;
      }
      try {
        answer(m, chunk.first, chunk.second);
      } catch (...) {
        if (!answer_error) answer_error = std::current_exception();
        h.Abort();
        continue;
      }
      give(r);
      continue;
    }
    if (StopRequested()) StopSpreading(h, due);
    std::this_thread::sleep_for(std::chrono::duration<double>(nap));
  }
  lane_->Wait();  // rethrows rank 0's own failure first
  if (answer_error) std::rethrow_exception(answer_error);
  if (!remote_error.empty()) throw RunError(remote_error);
}

// A stop (mpirun's SIGTERM after a rank died, or the user's signal) while chunks are out: hand out
// no more, let rank 0's lane finish what it holds (it references the batch), name a rank still
// awaited, and throw Interrupted without waiting for the others (one may be dead).
void Distribution::StopSpreading(HandOut& h, const std::vector<std::pair<int, int>>& due) {
  h.Abort();
  try {
    lane_->Wait();
  } catch (...) {  // Interrupted, most likely: the stop is what is reported
  }
  for (int r = 1; r < size(); ++r)
    if (due[r].second > due[r].first) {
      std::fprintf(stderr, "error: %s while waiting for %s; %s\n", Interrupted(StopSignal()).what(), Name(r).c_str(),
                   kStopNote);
      break;
    }
  throw Interrupted(StopSignal());
}

namespace {

// A rank's answer to a batch: its slice scored on `scorer`, or what failed.
std::string ScoreSlice(MessageReader& m, CandidateBatch& b, BatchScorer& scorer) {
  const int n = m.Get<int32_t>();
  b.capture = m.Get<uint8_t>() != 0;
  b.best_before = m.Get<double>();
  b.EnsureRows(static_cast<size_t>(n));
  if (b.capture) b.EnsureCaptures(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) m.GetDoubles(b.x[i]);
  scorer.Score(b, 0, n);
  MessageWriter w(MessageKind::Scores);
  for (int i = 0; i < n; ++i) {
    w.Put<double>(b.f[i]);
    w.Put<int32_t>(b.st[i]);
    // Only the captures the driver keeps (as LocalScorer takes them), so stale rows never travel.
    const bool kept = b.capture && b.st[i] != CICADA_EVAL_FAILED && b.f[i] < b.best_before;
    w.PutDoubles(kept ? b.captured[i].data() : nullptr, kept ? b.captured[i].size() : 0);
    w.PutText(b.failure[i]);
  }
  return w.bytes();
}

std::string RunJobList(MessageReader& m, const std::function<Json(const std::vector<int>&)>& jobs) {
  std::vector<int> list(m.Get<uint64_t>());
  for (int& j : list) j = m.Get<int32_t>();
  if (!jobs) throw RunError("distributed run: this task has no jobs to run");
  MessageWriter w(MessageKind::Records);
  w.PutText(jobs(list).dump());
  return w.bytes();
}

}  // namespace

void Distribution::Serve(BatchScorer* scorer, const std::function<Json(const std::vector<int>&)>& jobs) {
  CandidateBatch b;
  std::string failure;
  while (true) {
    const std::string bytes = t_.Receive(0);
    MessageReader m(bytes);
    if (m.kind() == MessageKind::Stop) return;
    std::string reply;
    try {
      if (!failure.empty()) throw RunError(failure);
      TestHooksAtWork(rank());
      if (m.kind() == MessageKind::Batch && scorer) reply = ScoreSlice(m, b, *scorer);
      else if (m.kind() == MessageKind::Jobs) reply = RunJobList(m, jobs);
      else throw RunError("distributed run: an unexpected request arrived");
    } catch (const std::exception& e) {
      failure = e.what();
      reply = ErrorMessage(failure);
    }
    t_.Send(0, reply);
  }
}

void Distribution::ServeFailed(const std::string& error) {
  while (true) {
    const std::string bytes = t_.Receive(0);
    if (MessageReader(bytes).kind() == MessageKind::Stop) return;
    t_.Send(0, ErrorMessage(error));
  }
}

}  // namespace cicada::runtime
