// Seed derivation: every random stream in cicada comes from (master seed, stream id), so results
// never depend on thread count or completion order.
#pragma once

#include <cstdint>

namespace cicada::numerics {

// SplitMix64 finaliser (Steele, Lea, Flood 2014): a bijective 64-bit mix with good avalanche.
uint64_t Mix64(uint64_t x);

// Seed of stream `id` under `master`; distinct ids give statistically independent seeds.
uint64_t DeriveSeed(uint64_t master, uint64_t id);

}  // namespace cicada::numerics
