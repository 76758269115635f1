// Private: rank 0's own share of a dynamically handed-out batch or job list (distribution.hpp)
// runs on this one long-lived thread, so that rank 0's main thread stays free to answer the
// other ranks the moment they finish a chunk. Only the main thread calls MPI (FUNNELED).
#pragma once

#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <utility>

namespace cicada::runtime {

class LocalLane {
 public:
  LocalLane();
  ~LocalLane();
  LocalLane(const LocalLane&) = delete;
  LocalLane& operator=(const LocalLane&) = delete;

  // Runs `work` on the lane (one at a time: the previous one must have been waited for).
  void Start(std::function<void()> work);
  bool Finished();  // without blocking
  // Blocks until the work is finished; rethrows what it threw.
  void Wait();

 private:
  void Loop();

  std::mutex m_;
  std::condition_variable wake_, done_;
  std::function<void()> work_;
  bool busy_ = false, quit_ = false;
  std::exception_ptr error_;
  std::thread thread_;  // last: started once the members above exist
};

}  // namespace cicada::runtime
