// The protocol of a distributed run (distribution.hpp): start-up check, batches, job lists, stop.
#include "cicada/runtime/distribution.hpp"

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "cicada/runtime/interrupt.hpp"
#include "distributed/message.hpp"

namespace cicada::runtime {

namespace {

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

std::string Distribution::Name(int r) const {
  const std::string host = r < static_cast<int>(hosts_.size()) ? hosts_[r] : "?";
  return "rank " + std::to_string(r) + " (host " + host + ")";
}

std::string Distribution::StartUp(const Json& fingerprints, const std::string& load_error) {
  if (!root()) {
    MessageWriter w(MessageKind::Hello);
    w.PutText(t_.host());
    w.PutText(load_error);
    w.PutText(fingerprints.dump());
    t_.Send(0, w.bytes());
    const std::string bytes = t_.Receive(0);
    MessageReader v(bytes);
    return v.GetText();
  }
  hosts_.assign(static_cast<size_t>(size()), "?");
  hosts_[0] = t_.host();
  std::string verdict = load_error.empty() ? "" : "rank 0 could not load the experiment";
  for (int r = 1; r < size(); ++r) {
    const std::string bytes = t_.Receive(r);
    MessageReader h(bytes);
    hosts_[r] = h.GetText();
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
    std::fprintf(stderr, "error: stopped while waiting for %s (%s); a rank that died is named by mpirun\n",
                 Name(r).c_str(), e.what());
    throw;
  }
}

void Distribution::Stop() {
  if (!root() || stopped_) return;
  stopped_ = true;
  const std::string stop = MessageWriter(MessageKind::Stop).bytes();
  for (int r = 1; r < size(); ++r) t_.Send(r, stop);
}

void Distribution::ScoreBatch(CandidateBatch& b, int begin, int end, BatchScorer& local) {
  const int n = end - begin, R = size();
  auto lo = [&](int r) { return begin + static_cast<int>(static_cast<int64_t>(n) * r / R); };
  for (int r = 1; r < R; ++r) {
    if (lo(r + 1) == lo(r)) continue;  // an empty slice is neither sent nor answered
    MessageWriter w(MessageKind::Batch);
    w.Put<int32_t>(lo(r + 1) - lo(r));
    w.Put<uint8_t>(b.capture);
    w.Put<double>(b.best_before);
    for (int i = lo(r); i < lo(r + 1); ++i) w.PutDoubles(b.x[i].data(), b.x[i].size());
    t_.Send(r, w.bytes());
  }
  std::exception_ptr local_error;
  try {
    local.Score(b, lo(0), lo(1));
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
    std::vector<double> values;
    for (int i = lo(r); i < lo(r + 1); ++i) {
      b.f[i] = m.Get<double>();
      b.st[i] = m.Get<int32_t>();
      m.GetDoubles(values);
      if (!values.empty() && b.capture) b.captured[i].swap(values);
    }
  }
  if (local_error) std::rethrow_exception(local_error);
  if (!remote_error.empty()) throw RunError(remote_error);
}

void Distribution::RunJobs(const std::vector<int>& jobs, const std::function<void(const std::vector<int>&)>& run_here,
                           const std::function<void(int job, const Json& record)>& accept) {
  const int R = size();
  std::vector<std::vector<int>> lists(static_cast<size_t>(R));
  for (size_t i = 0; i < jobs.size(); ++i) lists[i % R].push_back(jobs[i]);
  for (int r = 1; r < R; ++r) {
    if (lists[r].empty()) continue;
    MessageWriter w(MessageKind::Jobs);
    w.Put<uint64_t>(lists[r].size());
    for (int j : lists[r]) w.Put<int32_t>(j);
    t_.Send(r, w.bytes());
  }
  std::exception_ptr error;
  try {
    run_here(lists[0]);
  } catch (...) {
    error = std::current_exception();
  }
  for (int r = 1; r < R; ++r) {  // every answer is read before throwing
    if (lists[r].empty()) continue;
    const std::string bytes = Await(r);
    MessageReader m(bytes);
    const std::string text = m.GetText();
    if (m.kind() == MessageKind::Error) {
      if (!error) error = std::make_exception_ptr(RunError(Name(r) + ": " + text));
      continue;
    }
    try {  // after a failure elsewhere too: the records go into the checkpoint, for --resume
      const Json records = Json::parse(text);
      for (size_t i = 0; i < lists[r].size(); ++i) accept(lists[r][i], records.at(i));
    } catch (...) {
      if (!error) error = std::current_exception();
    }
  }
  if (error) std::rethrow_exception(error);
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
