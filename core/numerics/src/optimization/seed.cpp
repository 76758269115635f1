#include "cicada/numerics/optimization/seed.hpp"

namespace cicada::numerics {

uint64_t Mix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

uint64_t DeriveSeed(uint64_t master, uint64_t id) { return Mix64(Mix64(master) ^ Mix64(~id)); }

}  // namespace cicada::numerics
