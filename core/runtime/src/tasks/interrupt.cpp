#include "cicada/runtime/interrupt.hpp"

#include <atomic>
#include <cstring>
#include <string>

#include <signal.h>
#include <unistd.h>

namespace cicada::runtime {

namespace {

// Touched from the signal handler: lock-free atomics only.
std::atomic<int> g_signal{0};
std::atomic<int> g_child{0};
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs a lock-free flag");

void OnSignal(int sig) {
  // A second SIGINT: the user insists. Whatever is half written stays; the next run removes a
  // stale staging folder (its pid is dead then).
  if (sig == SIGINT && g_signal.load() != 0) _exit(128 + SIGINT);
  RequestStop(sig);
}

std::string SignalName(int sig) {
  switch (sig) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    case SIGHUP: return "SIGHUP";
    default: return "signal " + std::to_string(sig);
  }
}

}  // namespace

Interrupted::Interrupted(int signal) : std::runtime_error("interrupted by " + SignalName(signal)), signal_(signal) {}

bool StopRequested() { return g_signal.load(std::memory_order_relaxed) != 0; }

int StopSignal() { return g_signal.load(); }

void ThrowIfStopRequested() {
  if (const int sig = g_signal.load(std::memory_order_relaxed)) throw Interrupted(sig);
}

void RequestStop(int sig) {
  int none = 0;
  g_signal.compare_exchange_strong(none, sig);  // the first signal decides the exit code
  if (const int child = g_child.load()) ::kill(-child, SIGTERM);  // its process group: a shell's children too
}

void ClearStopRequest() { g_signal.store(0); }

void SetStopChild(int pid) { g_child.store(pid); }

void InstallStopHandlers() {
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_handler = &OnSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;  // blocking calls go on; the polls notice the flag
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &sa, nullptr);
}

}  // namespace cicada::runtime
