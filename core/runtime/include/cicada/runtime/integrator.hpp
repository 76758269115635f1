// Integrators for the graph's continuous state: CVODE (BDF, stiff), ARKODE (explicit RK) and a
// fixed-step RK4 fast path. One integrator advances the whole continuous state between major
// steps, with the discrete outputs held (zero-order hold).
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace cicada::runtime {

// Right-hand side: 0 = ok, > 0 = recoverable (step rejected, retry smaller), < 0 = fatal.
using RhsFn = int (*)(void* ctx, double t, const double* x, double* xdot);

// The events of the graph's blocks (ABI 1.6) as an integrator sees them: one vector of indicators
// over the whole state, one event handler, the earliest time event. Each hook returns 0, or < 0
// for a failure (the integrator stops; the graph keeps what failed).
struct EventHooks {
  void* ctx = nullptr;
  int n_indicators = 0;       // root functions
  bool step_hooks = false;    // some block wants completed_step after every integrator step
  // z = the indicators at (t, x).
  int (*indicators)(void* ctx, double t, const double* x, double* z) = nullptr;
  // An event at t (kind: CICADA_EVENT_* bits; roots: +1 / -1 / 0 per indicator). x may be
  // overwritten with a reinitialised state; then *changed = true.
  int (*event)(void* ctx, double t, double* x, int kind, const int* roots, bool* changed) = nullptr;
  // The earliest time event of any block, +inf for none (asked after Start and after every event).
  int (*next_time)(void* ctx, double* t) = nullptr;
  // After a completed integrator step: *enter = true asks for a step event at t.
  int (*completed_step)(void* ctx, double t, const double* x, bool* enter) = nullptr;
};

struct IntegratorOptions {
  double rtol = 1e-6, atol = 1e-8;
  double max_step = 0;  // 0 = no limit (adaptive) / one RK4 step per major step
  long max_internal_steps = 100000;
  int max_order = 0;  // CVODE: BDF order limit 1..5, 0 = its own (5); the others ignore it
  // CVODE only: with a pattern (compressed columns of d(xdot)/dx over the whole state), a sparse
  // LU (KLU) with a Jacobian by coloured difference quotients; without one, dense LU.
  std::vector<int> jacobian_col_ptr, jacobian_rows;
  // Null: no block has events, and the integrators run exactly as without them.
  const EventHooks* events = nullptr;
};

// Counters of the last run (since the last Start, over its restarts), as CVODE reports them; zero
// for the others.
struct IntegratorStatistics {
  long steps = 0, rhs = 0, jacobians = 0, setups = 0, newton_iterations = 0, convergence_failures = 0,
       error_test_failures = 0;
};

class Integrator {
 public:
  virtual ~Integrator() = default;
  // Starts a run at t0 from x0.
  virtual void Start(double t0, const double* x0) = 0;
  // Restarts within a run at a discontinuity of the inputs: t0 and the state there. The run's
  // statistics go on counting.
  virtual void Restart(double t0, const double* x0) { Start(t0, x0); }
  // Integrates from the current time to t1 and writes the state at t1 into x.
  // Returns 0, or < 0 with message() saying why (> 0 codes are never returned).
  virtual int Advance(double t1, double* x) = 0;
  virtual const std::string& message() const = 0;
  virtual IntegratorStatistics statistics() const { return {}; }
};

// The most integrator steps a run may need at its max_step, (t_end - t0) / max_step: past this a
// run cannot finish in any reasonable time (10^9 steps at >= 4 derivative evaluations each is
// hours even for the cheapest plant), so validation refuses it (docs/experiments.md).
constexpr double kMaxIntegratorSteps = 1e9;
// "" when max_step (0: no limit) is possible over [t0, t_end], else why not, naming the count.
std::string MaxStepRefusal(double t0, double t_end, double max_step);

// name: "cvode" | "arkode" | "rk4". Throws std::invalid_argument for another name.
std::unique_ptr<Integrator> MakeIntegrator(const std::string& name, int n, RhsFn rhs, void* ctx,
                                           const IntegratorOptions& options, double major_step);

}  // namespace cicada::runtime
