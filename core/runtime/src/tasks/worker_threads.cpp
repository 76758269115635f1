#include "tasks/worker_threads.hpp"

#include <algorithm>
#include <cstdio>
#include <thread>

namespace cicada::runtime {

int WorkerThreads(int64_t requested, const std::string& source) {
  const int64_t cores = std::thread::hardware_concurrency();  // 0: unknown
  if (requested < 1) return static_cast<int>(std::max<int64_t>(1, cores));
  if (cores > 0 && requested > cores) {
    std::fprintf(stderr, "warning: %s = %lld, but this machine runs %lld threads at once: using %lld\n", source.c_str(),
                 static_cast<long long>(requested), static_cast<long long>(cores), static_cast<long long>(cores));
    return static_cast<int>(cores);
  }
  return static_cast<int>(requested);
}

}  // namespace cicada::runtime
