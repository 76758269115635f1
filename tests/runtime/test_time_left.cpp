// The time-left estimate of the tune and compare progress lines: a pure function of counts and
// seconds, so it is tested on numbers, never on a clock.
#include <doctest/doctest.h>

#include "cicada/runtime/time_left.hpp"

using cicada::runtime::TimeLeftText;

TEST_CASE("time left: the rate so far times the work left, in s, min or h") {
  CHECK(TimeLeftText(600, 1800, 2.1) == ", ~4.2 s left");
  CHECK(TimeLeftText(1, 4, 10) == ", ~30.0 s left");
  CHECK(TimeLeftText(1, 10, 10) == ", ~1.5 min left");   // 90 s
  CHECK(TimeLeftText(1, 100, 100) == ", ~2.8 h left");   // 9900 s
  CHECK(TimeLeftText(3, 10, 59.0 * 3 / 7) == ", ~59.0 s left");
}

TEST_CASE("time left: no estimate before any work, without a total, at the end, or at zero time") {
  CHECK(TimeLeftText(0, 1800, 2.0).empty());
  CHECK(TimeLeftText(600, 0, 2.0).empty());
  CHECK(TimeLeftText(1800, 1800, 2.0).empty());
  CHECK(TimeLeftText(600, 1800, 0.0).empty());
}
