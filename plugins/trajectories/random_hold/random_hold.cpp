// Held uniform random signal for identification data (thesis 6.3.4: "random u in [-1, 1]",
// "changing Tj within [164, 350] every 0.5 seconds"): r(t) = low + (high - low) U_i on the i-th
// hold interval [t0 + i hold, t0 + (i + 1) hold), U_i uniform in [0, 1).
//
// U_i is a pure function of (seed, i): the top 53 bits of cicada::numerics::DeriveSeed(seed, i),
// the same on every platform and after a reset. The block is discrete with sample time 'hold', so
// the host holds the value between hits and restarts its integrator at each jump (a continuous
// block's jump would be integrated across).
#include <cicada/plugin.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "cicada/numerics/optimization/seed.hpp"

class RandomHold : public cicada::Trajectory {
 public:
  static constexpr const char* kName = "random_hold";

  static void Declare(cicada::Spec<RandomHold>& s) {
    s.Summary("Piecewise-constant uniform random signal: a new value in [low, high] every 'hold' seconds");
    s.Output("r").Doc("the held random value, in the units of low and high");
    s.Real("low", &RandomHold::low_, -1.0).Doc("lower end of the uniform distribution");
    s.Real("high", &RandomHold::high_, 1.0).Doc("upper end of the uniform distribution (>= low)");
    s.Real("hold", &RandomHold::hold_, 1.0).Bounds(1e-9, 1e9).Unit("s")
        .Doc("interval between new values, counted from the start time t0; the block's sample time (a "
             "whole multiple of simulation.dt)");
    s.Integer("seed", &RandomHold::seed_, 1).Bounds(0, 2147483647)
        .Doc("seed of the sequence: value i comes from cicada::numerics::DeriveSeed(seed, i)");
    s.SampleTime("hold");
  }

  void DoConfigure() override {
    if (!(low_ <= high_)) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "parameter 'low' (%.10g) exceeds 'high' (%.10g)", low_, high_);
      throw std::invalid_argument(buf);
    }
  }

  void DoInit(double t0, double*) override { t0_ = t0; }

  void DoOutput(double t, const double*, const double*, double* out) override {
    // Called at the hits t0 + i hold only (rounded: the grid times carry rounding).
    const long long i = std::max(0LL, std::llround((t - t0_) / hold_));
    const uint64_t bits = cicada::numerics::DeriveSeed(static_cast<uint64_t>(seed_), static_cast<uint64_t>(i));
    out[0] = low_ + (high_ - low_) * (static_cast<double>(bits >> 11) * 0x1.0p-53);
  }

 private:
  double low_, high_, hold_;
  int seed_ = 1;
  double t0_ = 0.0;
};

CICADA_PLUGIN("random_hold", RandomHold)
