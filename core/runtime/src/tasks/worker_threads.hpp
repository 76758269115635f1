// Private: how many worker threads a run's `threads` setting asks for on this machine.
#pragma once

#include <cstdint>
#include <string>

namespace cicada::runtime {

// The worker threads for `requested` (named `source` in the message): < 1 = every core; more than
// the hardware has = the hardware's count, with a one-line warning on stderr (threads beyond the
// cores only contend: 10000 on 2 cores ran 25 times longer than 2).
int WorkerThreads(int64_t requested, const std::string& source);

}  // namespace cicada::runtime
