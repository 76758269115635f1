#include "distributed/local_lane.hpp"

namespace cicada::runtime {

LocalLane::LocalLane() : thread_([this] { Loop(); }) {}

LocalLane::~LocalLane() {
  {
    std::lock_guard<std::mutex> lock(m_);
    quit_ = true;
  }
  wake_.notify_one();
  thread_.join();
}

void LocalLane::Start(std::function<void()> work) {
  {
    std::lock_guard<std::mutex> lock(m_);
    work_ = std::move(work);
    error_ = nullptr;
    busy_ = true;
  }
  wake_.notify_one();
}

bool LocalLane::Finished() {
  std::lock_guard<std::mutex> lock(m_);
  return !busy_;
}

void LocalLane::Wait() {
  std::unique_lock<std::mutex> lock(m_);
  done_.wait(lock, [&] { return !busy_; });
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

void LocalLane::Loop() {
  std::unique_lock<std::mutex> lock(m_);
  while (true) {
    wake_.wait(lock, [&] { return quit_ || busy_; });
    if (quit_) return;
    std::function<void()> work = std::move(work_);
    lock.unlock();
    std::exception_ptr error;
    try {
      work();
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    error_ = error;
    busy_ = false;
    done_.notify_all();
  }
}

}  // namespace cicada::runtime
