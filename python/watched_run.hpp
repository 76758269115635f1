// A run on a thread of its own, watched from the caller's thread: between waits of 50 ms the caller
// takes the GIL, hands the latest progress to the Python callback and looks for Ctrl-C
// (PyErr_CheckSignals, where Python's own SIGINT handler leaves it). Python code runs on the
// caller's thread only; the run's threads never touch the interpreter. A KeyboardInterrupt, or an
// exception from the callback, asks the run to stop at its next safe point (RequestStop, as the
// CLI's signal handler does), waits for it to end, and is raised then.
#pragma once

#include <functional>

#include <pybind11/pybind11.h>

namespace cicada::python {

// What the run reports: (evaluations done, budget, best so far), RunOptions::progress's arguments.
using ProgressFn = std::function<void(long, long, double)>;

// Runs work(report) on a new thread; `callback` (None: no callback) gets the reports. Returns when
// the work has ended; rethrows its exception, or the Python one that stopped it.
void RunWatched(const std::function<void(const ProgressFn& report)>& work, const pybind11::object& callback);

}  // namespace cicada::python
