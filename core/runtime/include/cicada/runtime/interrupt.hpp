// Stopping on SIGINT, SIGTERM and SIGHUP: the handler only records the signal; the work polls at
// safe points (between optimizer batches, between compare runs, every few thousand simulation
// steps) and throws Interrupted, so that destructors remove what the run had half written and
// the host exits 128 + signal. A second SIGINT ends the process at once (exit 130).
#pragma once

#include <stdexcept>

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

// A child process the handler forwards the stop to (SIGTERM), so that waiting for it ends
// promptly; 0 = none. One at a time (the plots are drawn one after another).
void SetStopChild(int pid);

}  // namespace cicada::runtime
