// The worker pool on its own: every task of a batch runs once, on a worker the pool owns, and its
// writes are visible to the caller when Run returns. Under TSan (.ci/sanitize tsan) a task run
// twice, or a result read before its writer finished, is also reported as a data race.
#include <doctest/doctest.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "cicada/runtime/worker_pool.hpp"

using cicada::runtime::WorkerPool;

TEST_CASE("worker pool: every task of every batch runs exactly once, on one of the pool's workers") {
  for (int threads : {1, 2, 4}) {
    WorkerPool pool(threads);
    CHECK(pool.size() == threads);
    for (int n : {0, 1, 3, 100, 7}) {  // batches of several sizes, one after another
      std::vector<int> runs(n, 0), worker_of(n, -1);
      pool.Run(n, [&](int worker, int i) {
        ++runs[i];  // one writer per element: no lock needed, and none taken
        worker_of[i] = worker;
      });
      for (int i = 0; i < n; ++i) {
        CHECK(runs[i] == 1);
        CHECK(worker_of[i] >= 0);
        CHECK(worker_of[i] < threads);
      }
    }
  }
}

TEST_CASE("worker pool: one thread (or fewer) runs every task on the caller, as worker 0") {
  for (int threads : {1, 0, -3}) {
    WorkerPool pool(threads);
    CHECK(pool.size() == 1);
    const std::thread::id caller = std::this_thread::get_id();
    int on_caller = 0;
    pool.Run(5, [&](int worker, int) { on_caller += worker == 0 && std::this_thread::get_id() == caller; });
    CHECK(on_caller == 5);
  }
}

TEST_CASE("worker pool: a task's exception reaches the caller, and the pool runs the next batch") {
  WorkerPool pool(2);
  CHECK_THROWS_WITH_AS(pool.Run(50, [](int, int i) { if (i == 7) throw std::runtime_error("task 7 failed"); }),
                       "task 7 failed", std::runtime_error);
  std::vector<int> runs(20, 0);
  pool.Run(20, [&](int, int i) { ++runs[i]; });
  CHECK(runs == std::vector<int>(20, 1));
}

TEST_CASE("worker pool: with two threads, two tasks of a batch run at the same time") {
  // Tasks 0 and 1 each wait for the other: both workers must be inside a task together. This is
  // also what lets TSan see the pool's own bookkeeping from two threads in every run.
  WorkerPool pool(2);
  std::mutex m;
  std::condition_variable cv;
  int arrived = 0;
  bool both = true;
  pool.Run(2, [&](int, int) {
    std::unique_lock<std::mutex> lock(m);
    ++arrived;
    cv.notify_all();
    // A generous bound rather than a hang if the pool ran tasks one at a time.
    if (!cv.wait_for(lock, std::chrono::seconds(60), [&] { return arrived == 2; })) both = false;
  });
  CHECK(both);
}
