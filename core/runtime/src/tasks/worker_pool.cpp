#include "cicada/runtime/worker_pool.hpp"

#include "cicada/runtime/interrupt.hpp"

namespace cicada::runtime {

WorkerPool::WorkerPool(int threads) : threads_(threads < 1 ? 1 : threads) {
  for (int w = 1; w < threads_; ++w) pool_.emplace_back([this, w] { Loop(w); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard<std::mutex> lock(m_);
    stop_ = true;
  }
  start_.notify_all();
  for (auto& t : pool_) t.join();
}

void WorkerPool::Work(int worker) {
  while (true) {
    int i;
    {
      std::lock_guard<std::mutex> lock(m_);
      if (next_ >= n_ || error_ || StopRequested()) return;  // a stop: hand out no more work
      i = next_++;
    }
    try {
      (*task_)(worker, i);
    } catch (...) {
      std::lock_guard<std::mutex> lock(m_);
      if (!error_) error_ = std::current_exception();
    }
  }
}

void WorkerPool::Loop(int worker) {
  long seen = 0;
  while (true) {
    {
      std::unique_lock<std::mutex> lock(m_);
      start_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
    }
    Work(worker);
    {
      std::lock_guard<std::mutex> lock(m_);
      ++finished_workers_;
    }
    done_.notify_one();
  }
}

void WorkerPool::Run(int n, const std::function<void(int, int)>& task) {
  {
    std::lock_guard<std::mutex> lock(m_);
    task_ = &task;
    n_ = n;
    next_ = 0;
    finished_workers_ = 0;
    error_ = nullptr;
    ++generation_;
  }
  start_.notify_all();
  Work(0);
  std::exception_ptr err;
  {
    std::unique_lock<std::mutex> lock(m_);
    done_.wait(lock, [&] { return finished_workers_ == threads_ - 1; });
    err = error_;
    task_ = nullptr;
  }
  ThrowIfStopRequested();  // before err: a task may have failed only because of the stop
  if (err) std::rethrow_exception(err);
}

}  // namespace cicada::runtime
