#include "watched_run.hpp"

#include <chrono>
#include <condition_variable>
#include <csignal>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>

#include "cicada/runtime/interrupt.hpp"

namespace py = pybind11;

namespace cicada::python {

namespace {

struct Report {
  long done = 0, budget = 0;
  double best = 0;
};

// Shared by the run's thread (writes) and the caller's (reads); only the latest report is kept, so
// a slow callback skips reports instead of queueing them.
struct Mailbox {
  std::mutex mutex;
  std::condition_variable changed;
  std::optional<Report> report;
  bool finished = false;
};

}  // namespace

void RunWatched(const std::function<void(const ProgressFn& report)>& work, const py::object& callback) {
  Mailbox box;
  std::exception_ptr error;
  const ProgressFn post = [&box](long done, long budget, double best) {
    std::lock_guard<std::mutex> lock(box.mutex);
    box.report = Report{done, budget, best};
    box.changed.notify_all();
  };
  std::thread runner([&] {
    try {
      work(post);
    } catch (...) {
      error = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(box.mutex);
    box.finished = true;
    box.changed.notify_all();
  });

  std::optional<py::error_already_set> stopped_by;  // KeyboardInterrupt, or the callback's exception
  for (bool finished = false; !finished;) {
    std::optional<Report> report;
    {
      py::gil_scoped_release nogil;
      std::unique_lock<std::mutex> lock(box.mutex);
      box.changed.wait_for(lock, std::chrono::milliseconds(50), [&] { return box.finished || box.report; });
      report.swap(box.report);
      finished = box.finished;
    }
    if (stopped_by) continue;  // stopping: only wait for the run to end
    if (report && !callback.is_none()) {
      try {
        callback(report->done, report->budget, report->best);
      } catch (py::error_already_set& e) {
        stopped_by.emplace(std::move(e));
      }
    }
    if (!stopped_by && PyErr_CheckSignals() != 0) stopped_by.emplace();  // fetches the KeyboardInterrupt
    if (stopped_by) runtime::RequestStop(SIGINT);
  }
  {
    py::gil_scoped_release nogil;
    runner.join();
  }
  if (stopped_by) {
    runtime::ClearStopRequest();  // the next run starts afresh
    throw std::move(*stopped_by);
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace cicada::python
