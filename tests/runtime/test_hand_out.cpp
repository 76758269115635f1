// cicada-mpi's hand-out rules on their own (private headers of core/runtime/src/distributed):
// the guided chunk sizes of HandOut::Claim, exact, and Auto's choice between even slices and
// chunks from timings the test supplies (a test cannot time ranks reliably).
#include <utility>
#include <vector>

#include <doctest/doctest.h>

#include "distributed/auto_hand_out.hpp"
#include "distributed/hand_out.hpp"

using namespace cicada::runtime;

namespace {

// Every claim of h, in order.
std::vector<std::pair<int, int>> Claims(HandOut& h) {
  std::vector<std::pair<int, int>> out;
  int first = -1, last = -1;
  while (h.Claim(first, last)) out.emplace_back(first, last);
  return out;
}

// Chunks of the given sizes, one after the other from `begin`.
std::vector<std::pair<int, int>> Chunks(int begin, const std::vector<int>& sizes) {
  std::vector<std::pair<int, int>> out;
  for (int s : sizes) out.emplace_back(begin, begin + s), begin += s;
  return out;
}

}  // namespace

TEST_CASE("hand-out: guided chunks take remaining / (2 takers), rounded up, never under the least") {
  {  // 100 items, 3 takers: ceil(100/6) = 17, ceil(83/6) = 14, ... down to single items
    HandOut h(0, 100, 3, 1, true);
    CHECK(Claims(h) == Chunks(0, {17, 14, 12, 10, 8, 7, 6, 5, 4, 3, 3, 2, 2, 2, 1, 1, 1, 1, 1}));
  }
  {  // at least 4: the same large chunks first, then 4s, the last one short
    HandOut h(0, 100, 3, 4, true);
    CHECK(Claims(h) == Chunks(0, {17, 14, 12, 10, 8, 7, 6, 5, 4, 4, 4, 4, 4, 1}));
  }
  {  // rows [30, 50) of a batch, 2 takers: ceil(20/4) = 5, ceil(15/4) = 4, ceil(11/4) = 3, ...
    HandOut h(30, 50, 2, 1, true);
    CHECK(Claims(h) == Chunks(30, {5, 4, 3, 2, 2, 1, 1, 1, 1}));
  }
  {  // no takers counts as one, no least as one: ceil(7/2) = 4, ceil(3/2) = 2, 1
    HandOut h(0, 7, 0, 0, true);
    CHECK(Claims(h) == Chunks(0, {4, 2, 1}));
  }
  {  // one taker of one item
    HandOut h(5, 6, 1, 1, true);
    CHECK(Claims(h) == Chunks(5, {1}));
  }
}

TEST_CASE("hand-out: unguided chunks (compare jobs) take the least each, the last one short, empty and aborted") {
  HandOut jobs(10, 23, 2, 5, false);
  CHECK(Claims(jobs) == Chunks(10, {5, 5, 3}));
  HandOut one(0, 3, 4, 1, false);
  CHECK(Claims(one) == Chunks(0, {1, 1, 1}));
  HandOut none(4, 4, 2, 1, true);
  int first = -1, last = -1;
  CHECK_FALSE(none.Claim(first, last));
  HandOut stopped(0, 100, 3, 1, true);
  REQUIRE(stopped.Claim(first, last));
  CHECK((first == 0 && last == 17));
  stopped.Abort();
  CHECK_FALSE(stopped.Claim(first, last));
}

namespace {

// Auto fed with fixed times: `even` and `chunks` seconds per row for every batch of that way.
// Returns the ways of `batches` batches (true = chunks).
std::vector<bool> AutoWays(double even, double chunks, int batches, double share = 1.0) {
  AutoHandOut a;
  std::vector<bool> ways;
  for (int i = 0; i < batches; ++i) {
    const bool c = a.ChunksNext(share, 1e-3);
    ways.push_back(c);
    a.Record(c, c ? chunks : even);
  }
  return ways;
}

}  // namespace

TEST_CASE("hand-out auto: two batches evenly, two in chunks, then the faster way, switching only for a 3 % gain") {
  const std::vector<bool> first4 = {false, false, true, true};
  {  // chunks 4 % faster: chunks from then on, evenly again every 16th decided batch (a retry)
    const auto w = AutoWays(1.0, 0.96, 40);
    CHECK(std::vector<bool>(w.begin(), w.begin() + 4) == first4);
    for (int i = 4; i < 40; ++i) {
      INFO("batch " << i);
      const bool retry = (i - 3) % 16 == 0;  // the 16th and 32nd decided batch
      CHECK(w[i] == !retry);
    }
  }
  {  // chunks only 2 % faster: not worth it, even slices kept (chunks tried every 16th)
    const auto w = AutoWays(1.0, 0.98, 40);
    CHECK(std::vector<bool>(w.begin(), w.begin() + 4) == first4);
    for (int i = 4; i < 40; ++i) {
      INFO("batch " << i);
      CHECK(w[i] == ((i - 3) % 16 == 0));
    }
  }
  {  // exactly 3 % faster is not more than 3 %: kept
    const auto w = AutoWays(1.0, (1 - 0.03) * 1.0, 8);
    CHECK(w == std::vector<bool>{false, false, true, true, false, false, false, false});
  }
  {  // even slices faster: back to them at once
    const auto w = AutoWays(0.5, 1.0, 8);
    CHECK(w == std::vector<bool>{false, false, true, true, false, false, false, false});
  }
  {  // a share under the short-share limit (or not yet timed) always goes out evenly
    CHECK(AutoWays(1.0, 0.1, 8, 0.5e-3) == std::vector<bool>(8, false));
    CHECK(AutoWays(1.0, 0.1, 8, -1) == std::vector<bool>(8, false));
  }
}

TEST_CASE("hand-out auto: once in chunks, it goes back only when even slices are more than 3 % faster") {
  // Chunks win at first (0.5 against 1.0 per row); then every chunked batch takes `later`, so
  // the average of chunks rises by 0.3 of the difference per batch: 0.5 + 0.3 (later - 0.5), ...
  auto run = [](double later) {
    AutoHandOut a;
    std::vector<bool> ways;
    for (int i = 0; i < 12; ++i) {
      const bool c = a.ChunksNext(1.0, 1e-3);
      ways.push_back(c);
      a.Record(c, c ? (i < 4 ? 0.5 : later) : 1.0);
    }
    return std::make_pair(ways, a.seconds_per_row(true));
  };
  {  // chunks drift up to 1.02 per row: within 3 % of even's 1.0, so chunks are kept
    const auto [ways, avg] = run(1.02);
    for (int i = 2; i < 12; ++i) CHECK(ways[i]);
    CHECK(avg > 0.98);
    CHECK(avg < 1.0 / 0.97);
  }
  {  // chunks become 1.1 per row. Their average before batches 5, 6, ...: 0.68, 0.806, 0.894, 0.956,
     // 0.999, 1.0294 (even faster, but by 2.9 %: kept), 1.0506 (by 4.8 %: back to even at batch 11)
    const auto [ways, avg] = run(1.1);
    CHECK(ways == std::vector<bool>{false, false, true, true, true, true, true, true, true, true, true, false});
    CHECK(avg == doctest::Approx(0.5 + (1.1 - 0.5) * (1 - 0.7 * 0.7 * 0.7 * 0.7 * 0.7 * 0.7 * 0.7)));
  }
}
