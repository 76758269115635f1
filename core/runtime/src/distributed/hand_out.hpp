// Private: which items (rows of a batch, or jobs of a compare) go out next in a distributed run
// (distribution.hpp). Whoever is idle claims the next chunk: rank 0's own lane, or rank 0's main
// thread for a rank that has just answered. Slow ranks thus take fewer items, fast ones more,
// and every item is still placed by its index, so the numbers never depend on who took what.
//
// Chunk sizes follow guided self-scheduling (Polychronopoulos and Kuck 1987): a claim takes
// about remaining / (2 takers), never less than `least`, so the first chunks are large (few
// messages) and the last ones small (the ranks finish together).
#pragma once

#include <algorithm>
#include <mutex>

namespace cicada::runtime {

class HandOut {
 public:
  // Items [begin, end) among `takers` takers; each claim takes at least `least` items (the last
  // may be short). guided = false: every claim takes `least` (a compare's long jobs).
  HandOut(int begin, int end, int takers, int least, bool guided)
      : next_(begin), end_(end), takers_(std::max(1, takers)), least_(std::max(1, least)), guided_(guided) {}

  // The next chunk [first, last); false when every item is out or after Abort. Thread-safe.
  bool Claim(int& first, int& last) {
    std::lock_guard<std::mutex> lock(m_);
    const int left = end_ - next_;
    if (left <= 0) return false;
    int take = least_;
    if (guided_) take = std::max(take, (left + 2 * takers_ - 1) / (2 * takers_));
    first = next_;
    last = next_ + std::min(take, left);
    next_ = last;
    return true;
  }
  // Hand out nothing more (a failure or a stop: the batch ends with what is already out).
  void Abort() {
    std::lock_guard<std::mutex> lock(m_);
    next_ = end_;
  }

 private:
  std::mutex m_;
  int next_, end_;
  const int takers_, least_;
  const bool guided_;
};

}  // namespace cicada::runtime
