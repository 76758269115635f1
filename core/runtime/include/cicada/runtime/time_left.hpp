// The estimate of the time left that tune and compare progress lines end with (stderr only).
#pragma once

#include <string>

namespace cicada::runtime {

// ", ~4.2 s left" for `done` of `total` units of work finished in `seconds`, at the rate so far;
// minutes from 60 s, hours from 60 min. Empty when nothing is done yet, the total is unknown
// (<= 0) or reached, or no time has passed: no estimate rather than a wrong one.
std::string TimeLeftText(double done, double total, double seconds);

}  // namespace cicada::runtime
