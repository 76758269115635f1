#include "tasks/isolated_workers.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <thread>

#include <poll.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cicada/runtime/diagnostics.hpp"
#include "cicada/runtime/interrupt.hpp"
#include "tasks/checkpoint.hpp"
#include "tasks/search_space.hpp"

namespace cicada::runtime {

namespace {

struct Request {
  int32_t graph, dim, capture, reserved;
  double best_before;
};

struct Reply {
  int32_t kind;  // kResult, or kError: a plugin error whose message follows
  int32_t status;
  double fitness;
  int64_t n;  // captured doubles, or message bytes, that follow
};
constexpr int32_t kResult = 0, kError = 1;

// The parent's ends of every live worker's socket: a new child closes those of the others, so
// that each child's socket sees the parent's end alone.
std::mutex parent_ends_mutex;
std::vector<int> parent_ends;

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

bool ReadAll(int fd, void* buf, size_t n) {
  char* p = static_cast<char*>(buf);
  while (n > 0) {
    const ssize_t got = ::read(fd, p, n);
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) return false;
    p += got, n -= static_cast<size_t>(got);
  }
  return true;
}

// MSG_NOSIGNAL: a dead child is a failed write, not a SIGPIPE that ends the parent.
bool WriteAll(int fd, const void* buf, size_t n) {
  const char* p = static_cast<const char*>(buf);
  while (n > 0) {
    const ssize_t put = ::send(fd, p, n, MSG_NOSIGNAL);
    if (put < 0 && errno == EINTR) continue;
    if (put <= 0) return false;
    p += put, n -= static_cast<size_t>(put);
  }
  return true;
}

std::string SignalName(int sig) {
  const char* abbrev = sigabbrev_np(sig);
  return "signal " + std::to_string(sig) + (abbrev ? " (SIG" + std::string(abbrev) + ")" : "");
}

std::string Seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", s);
  return buf;
}

}  // namespace

IsolatedWorker::IsolatedWorker(int worker, ChildEvaluation evaluate, double timeout_s)
    : worker_(worker), evaluate_(std::move(evaluate)), timeout_s_(timeout_s) {
  Start();
}

IsolatedWorker::~IsolatedWorker() {
  if (pid_ > 0) Reap(true);
}

void IsolatedWorker::Start() {
  int sv[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM, 0, sv) != 0)
    throw RunError(std::string("cannot start an isolated worker: socketpair: ") + std::strerror(errno));
  std::fflush(nullptr);  // nothing buffered twice
  const pid_t parent = ::getpid();
  // Held across the fork, so that the child finds the list whole; the child never locks it.
  std::lock_guard<std::mutex> lock(parent_ends_mutex);
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(sv[0]), ::close(sv[1]);
    throw RunError(std::string("cannot start an isolated worker: fork: ") + std::strerror(errno));
  }
  if (pid == 0) {
    ::close(sv[0]);
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // never outlive the run
    if (::getppid() != parent) ::_exit(0);
    Serve(sv[1]);
  }
  ::close(sv[1]);
  pid_ = pid;
  fd_ = sv[0];
  parent_ends.push_back(fd_);
}

// The child: one request at a time until the parent closes its end. Stops are the parent's
// business (it kills the child), so the stop signals are ignored here; _exit skips the atexit
// handlers and destructors, which belong to the parent.
void IsolatedWorker::Serve(int fd) {
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, SIG_IGN);
  // A crash kills the child with its signal, whatever handler the host installed (a test
  // framework's, Python's faulthandler): the parent names the signal.
  for (int sig : {SIGSEGV, SIGABRT, SIGBUS, SIGFPE, SIGILL}) std::signal(sig, SIG_DFL);
  for (int other : parent_ends) ::close(other);  // as it was at the fork (see Start)
  Request q{};
  std::vector<double> x, captured;
  while (ReadAll(fd, &q, sizeof q)) {
    x.resize(static_cast<size_t>(q.dim));
    if (!ReadAll(fd, x.data(), x.size() * sizeof(double))) break;
    Reply r{};
    std::string message;
    try {
      captured.clear();
      const CandidateResult c = evaluate_(worker_, q.graph, x.data(), q.capture != 0, q.best_before, captured);
      r = Reply{kResult, c.status, c.fitness, static_cast<int64_t>(captured.size())};
    } catch (const std::exception& e) {
      message = e.what();
      r = Reply{kError, 0, 0, static_cast<int64_t>(message.size())};
    } catch (...) {
      message = "an evaluation failed";
      r = Reply{kError, 0, 0, static_cast<int64_t>(message.size())};
    }
    std::fflush(stderr);
    const bool sent = WriteAll(fd, &r, sizeof r) &&
                      (r.kind == kResult ? WriteAll(fd, captured.data(), captured.size() * sizeof(double))
                                         : WriteAll(fd, message.data(), message.size()));
    if (!sent) break;
  }
  ::_exit(0);
}

std::string IsolatedWorker::Reap(bool kill_first) {
  {
    std::lock_guard<std::mutex> lock(parent_ends_mutex);
    parent_ends.erase(std::remove(parent_ends.begin(), parent_ends.end(), fd_), parent_ends.end());
  }
  ::close(fd_);
  fd_ = -1;
  int status = 0;
  pid_t done = 0;
  // A child whose socket closed is ending: wait a little for its own status before a kill.
  for (int i = 0; !kill_first && i < 2000 && (done = ::waitpid(pid_, &status, WNOHANG)) == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  if (done == 0) {
    ::kill(pid_, SIGKILL);
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
  }
  pid_ = -1;
  if (WIFSIGNALED(status)) return "the worker was killed by " + SignalName(WTERMSIG(status));
  if (WIFEXITED(status)) return "the worker exited with status " + std::to_string(WEXITSTATUS(status));
  return "the worker ended";
}

// Reads n bytes of the reply, waking every 100 ms for a stop request and ending at `deadline`
// (0: none). False when the child is gone or late; `why` then says which.
bool IsolatedWorker::Receive(void* buf, size_t n, double deadline, std::string& why) {
  char* p = static_cast<char*>(buf);
  while (n > 0) {
    int wait_ms = 100;
    if (deadline > 0) {
      const double left = deadline - Now();
      if (left <= 0) {
        Reap(true);
        why = "timeout after " + Seconds(timeout_s_) + " s";
        return false;
      }
      wait_ms = std::min(wait_ms, static_cast<int>(std::ceil(left * 1000)));
    }
    pollfd pf{fd_, POLLIN, 0};
    const int ready = ::poll(&pf, 1, wait_ms);
    if (StopRequested()) {
      Reap(true);
      ThrowIfStopRequested();
    }
    if (ready <= 0) continue;  // a timeout slice or EINTR
    const ssize_t got = ::read(fd_, p, n);
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) {
      why = Reap(false);
      return false;
    }
    p += got, n -= static_cast<size_t>(got);
  }
  return true;
}

CandidateResult IsolatedWorker::Evaluate(int graph, const double* x, int dim, bool capture, double best_before,
                                         std::vector<double>& captured, std::string& why) {
  why.clear();
  if (pid_ < 0) Start(), ++restarts_;
  const double deadline = timeout_s_ > 0 ? Now() + timeout_s_ : 0;
  const Request q{graph, dim, capture ? 1 : 0, 0, best_before};
  Reply r{};
  const bool sent = WriteAll(fd_, &q, sizeof q) && WriteAll(fd_, x, static_cast<size_t>(dim) * sizeof(double));
  if (!sent) why = Reap(false);
  if (sent && Receive(&r, sizeof r, deadline, why)) {
    if (r.kind == kError) {
      std::string message(static_cast<size_t>(r.n), '\0');
      if (Receive(message.data(), message.size(), deadline, why)) throw RunError(message);
    } else {
      std::vector<double> values(static_cast<size_t>(r.n));
      if (Receive(values.data(), values.size() * sizeof(double), deadline, why)) {
        if (r.n > 0) captured = std::move(values);
        return CandidateResult{r.fitness, r.status};
      }
    }
  }
  return CandidateResult{std::nan(""), CICADA_EVAL_FAILED};  // the next Evaluate starts a new child
}

void IsolatedScorer::Score(CandidateBatch& b, int begin, int end) {
  pool_.Run(end - begin, [&](int worker, int j) {
    const int i = begin + j;
    std::string why;
    std::vector<double> none;
    // The row's own length, not b.dim: a batch that came from rank 0 has none (it was 0, and the
    // children of cicada-mpi's other ranks scored every row at parameters they never received).
    const int dim = static_cast<int>(b.x[i].size());
    const CandidateResult c = lanes_[static_cast<size_t>(worker)]->Evaluate(
        graph_, b.x[i].data(), dim, b.capture, b.best_before, b.capture ? b.captured[i] : none, why);
    b.f[i] = c.fitness;
    b.st[i] = c.status;
    if (!why.empty() && !quiet_)
      std::fprintf(stderr, "warning: [%s] candidate %lld failed: %s; a new worker takes its place\n", label_.c_str(),
                   static_cast<long long>(b.ids[i]), why.c_str());
    b.failure[i] = std::move(why);
  });
}

void FailureRecord::Score(CandidateBatch& b, int begin, int end) {
  for (int i = begin; i < end; ++i) b.failure[i].clear();  // a scorer that sets none leaves none
  scorer_.Score(b, begin, end);
  for (int i = begin; i < end; ++i)
    if (!b.failure[i].empty()) failures_.push_back({b.ids[i], b.x[i], b.failure[i]});
}

std::vector<CandidateFailure> FailureRecord::Failures() const {
  std::vector<CandidateFailure> v = failures_;
  std::stable_sort(v.begin(), v.end(), [](const auto& a, const auto& c) { return a.candidate < c.candidate; });
  return v;
}

void FailureRecord::Restore(std::vector<CandidateFailure> earlier) {
  failures_.insert(failures_.begin(), earlier.begin(), earlier.end());
}

std::vector<std::unique_ptr<IsolatedWorker>> StartIsolatedWorkers(int n, const ChildEvaluation& evaluate,
                                                                  double timeout_s) {
  std::vector<std::unique_ptr<IsolatedWorker>> v;
  for (int w = 0; w < n; ++w) v.push_back(std::make_unique<IsolatedWorker>(w, evaluate, timeout_s));
  return v;
}

Json FailuresJson(const std::vector<CandidateFailure>& failures, const Plan& plan) {
  Json all = Json::array();
  for (const CandidateFailure& f : failures)
    all.push_back({{"candidate", f.candidate}, {"parameters", TunableValues(plan, f.x)}, {"reason", f.reason}});
  return all;
}

Json FailuresCheckpointJson(const std::vector<CandidateFailure>& failures) {
  Json all = Json::array();
  for (const CandidateFailure& f : failures)
    all.push_back({{"candidate", f.candidate}, {"x", HexDoubles(f.x)}, {"reason", f.reason}});
  return all;
}

std::vector<CandidateFailure> FailuresFromCheckpointJson(const Json& j) {
  std::vector<CandidateFailure> all;
  for (const Json& f : j)
    all.push_back({f.at("candidate").get<int64_t>(), FromHexDoubles(f.at("x")), f.at("reason").get<std::string>()});
  return all;
}

}  // namespace cicada::runtime
