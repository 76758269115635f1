// A fixed set of threads that run batches of independent tasks. The calling thread works too (as
// worker 0), so threads = 1 means no extra thread at all. Each task knows its worker id, so it can
// use that worker's own instances.
#pragma once

#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace cicada::runtime {

class WorkerPool {
 public:
  explicit WorkerPool(int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int size() const { return threads_; }
  // Runs task(worker, i) for i in [0, n); returns when all are done. Rethrows the first exception.
  // After a stop request (interrupt.hpp) no further task starts, and Run throws Interrupted.
  void Run(int n, const std::function<void(int worker, int task)>& task);

 private:
  void Loop(int worker);
  void Work(int worker);

  int threads_;
  std::vector<std::thread> pool_;
  std::mutex m_;
  std::condition_variable start_, done_;
  const std::function<void(int, int)>* task_ = nullptr;
  int n_ = 0, next_ = 0, finished_workers_ = 0;
  long generation_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

}  // namespace cicada::runtime
