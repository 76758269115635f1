// Stopping on SIGINT, SIGTERM and SIGHUP: the handler only records the signal; the work polls at
// safe points (between optimizer batches, between compare runs, every few milliseconds of a
// simulation's major steps, every derivative evaluation of an integrator) and throws Interrupted,
// so that destructors remove what the run had half written and the host exits 128 + signal. A
// second one of these signals ends the process at once (exit 128 + that signal), after removing
// the staging folders registered with RegisterStopFolder.
#pragma once

#include <chrono>
#include <stdexcept>
#include <string>

namespace cicada::runtime {

// Not a RunError nor a ConfigError: nothing went wrong, the user asked to stop.
class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(int signal);
  int signal() const { return signal_; }
  int exit_code() const { return 128 + signal_; }

 private:
  int signal_;
};

bool StopRequested();         // a stop signal has arrived
int StopSignal();             // which (0: none)
void ThrowIfStopRequested();  // throws Interrupted when one has arrived

// Installs the handlers (the host does this once, first thing).
void InstallStopHandlers();
// What the handler does, callable directly (tests); sig is the signal's number.
void RequestStop(int sig);
// Forgets a request (tests, which go on after an Interrupted).
void ClearStopRequest();

// A folder the handler removes before it ends the process on a second signal (a run's staging
// folder). Returns a slot for ReleaseStopFolder, or -1 when none is free (then the folder stays,
// as before, and the next run into the same target removes it).
int RegisterStopFolder(const std::string& path);
void ReleaseStopFolder(int slot);

// Polls for a stop between chunks of simulation steps, sized by elapsed time: a chunk doubles while
// it takes under a millisecond and shrinks to ~2 ms' worth when it takes over four, so the stop
// flag is read every few milliseconds whatever a step costs, and a fast loop reads the clock once
// per ~10^5 steps.
// The size is kept across runs (one poller per graph instance), so short runs that fit in one
// chunk never read the clock at all.
class StopPoll {
 public:
  long chunk() const { return chunk_; }
  // At the start of a run of `steps` steps: the clock, only if a chunk will end within it.
  void Start(long steps) {
    if (steps > chunk_) last_ = std::chrono::steady_clock::now();
  }
  void Check();  // throws Interrupted; then resizes the chunk

 private:
  long chunk_ = 1;
  std::chrono::steady_clock::time_point last_{};
};

// A child process the handler forwards the stop to (SIGTERM), so that waiting for it ends
// promptly; 0 = none. One at a time (the plots are drawn one after another).
void SetStopChild(int pid);

}  // namespace cicada::runtime
