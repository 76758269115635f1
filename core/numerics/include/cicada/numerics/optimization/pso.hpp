// Particle swarm optimisation (thesis section 2.3, eqs. 13-16) as an ask/tell kernel.
//
// A ParticleSwarm searches a box of its own dimensions and never sees the objective: the caller
// evaluates the candidates it hands out and tells the fitnesses back, one generation at a time.
// The box may be the whole problem (the "pso" plugin) or one variable group of it (cooperative
// PSO, section 2.4: one swarm per group, evaluated inside a context vector the caller builds).
//
//   ParticleSwarm swarm(box, options, seed);
//   while (!swarm.done()) {
//     Eigen::VectorXd f(swarm.batch_size());
//     for (int i = 0; i < swarm.batch_size(); ++i) f[i] = objective(swarm.positions().row(i));
//     swarm.Tell(f);
//   }
//
// Same box, options and seed give bit-identical runs on every platform: the generator is
// std::mt19937_64 and the uniform doubles are built from its raw 64-bit output.
#pragma once

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cicada/numerics/io/state_io.hpp"

namespace cicada::numerics {

// The dimensions a swarm searches. Bounds must be finite. On integer dimensions the swarm only
// proposes whole numbers, inside [ceil(lower), floor(upper)].
struct SearchBox {
  Eigen::VectorXd lower, upper;
  std::vector<bool> is_integer;  // empty = all real

  // From the plain arrays an optimizer plugin receives (is_integer: nonzero = integer).
  static SearchBox FromArrays(const std::vector<double>& lower, const std::vector<double>& upper,
                              const std::vector<int>& is_integer);
};

// What an inertia schedule may look at when it sets w for the next move.
struct SwarmProgress {
  int generation = 0;           // generations evaluated so far (>= 1 when asked)
  int max_generations = 0;      // 0 = no limit
  int64_t evaluations = 0;
  int64_t max_evaluations = 0;  // 0 = no budget
  double best = 0;              // best fitness so far
  double success_rate = 0;      // share of the last generation that improved its personal best
  // Added with the schedules below.
  bool improved = false;  // the last generation strictly lowered the global best
  // Generations the run is planned to last, the initial one included: PsoOptions::
  // schedule_generations if set, else max_generations and the budget (ceil(max_evaluations /
  // swarm_size)), the smaller of the two; 0 = unknown (no limit of either kind).
  int horizon = 0;
};

// The inertia weight w of eq. 13 as a strategy. Most schedules are stateless (everything they
// need is in SwarmProgress) and may be shared between swarms. A schedule with memory (adaptive)
// overrides Clone and Observe: every swarm then works on its own copy, cloned at construction,
// and calls Observe with the outcome of each generation after the initial one, before Weight.
class InertiaSchedule {
 public:
  virtual ~InertiaSchedule() = default;
  virtual double Weight(const SwarmProgress& progress) const = 0;
  // A copy with the current state; nullptr (the default) = stateless, share me.
  virtual std::unique_ptr<InertiaSchedule> Clone() const { return nullptr; }
  virtual void Observe(const SwarmProgress&) {}
  // A stateful schedule's memory, for checkpoints (kernel_state.cpp).
  virtual void SaveState(StateWriter&) const {}
  virtual void LoadState(StateReader&) {}
};

class ConstantInertia final : public InertiaSchedule {
 public:
  explicit ConstantInertia(double w) : w_(w) {}
  double Weight(const SwarmProgress&) const override { return w_; }

 private:
  double w_;
};

// Where the run stands for the decreasing schedules: t = (generation - 1) / (horizon - 2), so that
// the first move (after the initial generation) uses w_start and the last move of a run of
// `horizon` generations uses w_end; clamped to [0, 1]; 0 when the horizon is unknown or < 3.
double RunFraction(const SwarmProgress& progress);

// Shi and Eberhart's linearly decreasing inertia: w = w_start + (w_end - w_start) t.
class LinearInertia final : public InertiaSchedule {
 public:
  LinearInertia(double w_start, double w_end) : start_(w_start), end_(w_end) {}
  double Weight(const SwarmProgress& p) const override;

 private:
  double start_, end_;
};

// Exponential (geometric) decrease from w_start to w_end: w = w_start (w_end / w_start)^t, i.e.
// w = w_start exp(-k t) with k = ln(w_start / w_end). Both weights must be > 0. Table 3: [1, 0.75].
class ExponentialInertia final : public InertiaSchedule {
 public:
  ExponentialInertia(double w_start, double w_end);
  double Weight(const SwarmProgress& p) const override;

 private:
  double start_, end_;
};

// MATLAB particleswarm's adaptive inertia (Table 3: InertiaRange [0.1, 1.1]). W starts at w_max
// and a counter c at 0. After each generation (the initial one excepted): if the global best
// improved, c = max(0, c - 1), then W = 2 W if c < 2, W = W / 2 if c > 5, and W is clamped to
// [w_min, w_max]; otherwise c = c + 1 and W is kept. Stateful: one copy per swarm.
class AdaptiveInertia final : public InertiaSchedule {
 public:
  AdaptiveInertia(double w_min, double w_max);
  double Weight(const SwarmProgress&) const override { return w_; }
  std::unique_ptr<InertiaSchedule> Clone() const override {
    return std::make_unique<AdaptiveInertia>(*this);
  }
  void Observe(const SwarmProgress& p) override;
  int counter() const { return counter_; }
  void SaveState(StateWriter& w) const override;
  void LoadState(StateReader& r) override;

 private:
  double min_, max_, w_;
  int counter_ = 0;
};

// A schedule by name, as the optimizer plugins declare it: "constant" (w), "linear" and
// "exponential" (from w_max down to w_min over the run), "adaptive" (MATLAB's rule in
// [w_min, w_max], starting at w_max). Throws std::invalid_argument on an unknown name or a range
// the schedule cannot use (w_min > w_max; w_min <= 0 for exponential and adaptive).
std::shared_ptr<const InertiaSchedule> MakeInertia(const std::string& kind, double w, double w_min,
                                                   double w_max);

// How the random factors r1, r2 of eq. 13 are drawn at each move.
enum class CoefficientDraw {
  PerDimension,  // fresh r1, r2 for every particle and dimension (the common form)
  PerParticle,   // one r1, r2 per particle for all its dimensions (r_{1,i} as printed)
};

struct PsoOptions {
  int swarm_size = 40;
  // Clerc's constriction values expressed as inertia and acceleration coefficients.
  std::shared_ptr<const InertiaSchedule> inertia = std::make_shared<ConstantInertia>(0.7298);
  double c1 = 1.49618;  // cognitive: towards the particle's own best
  double c2 = 1.49618;  // social: towards the swarm's best
  // |v_j| <= vmax_fraction * (upper_j - lower_j); initial velocities are uniform in that range.
  double vmax_fraction = 0.2;
  CoefficientDraw coefficients = CoefficientDraw::PerDimension;
  // Stopping rules; whichever fires first ends the run.
  int max_generations = 100;  // generations evaluated, the initial one included; 0 = no limit
  // Stop after this many consecutive generations whose best improved by no more than
  // function_tolerance * max(1, |previous best|); 0 = off.
  int stall_generations = 0;
  double function_tolerance = 1e-6;
  // Total evaluations; the last generation is cut short to hit it exactly. 0 = no budget.
  int64_t max_evaluations = 0;
  // The run length, in generations, that the inertia schedule scales to (SwarmProgress::horizon);
  // 0 = derived from max_generations and max_evaluations. Cooperative PSO, which drives its
  // swarms from outside, sets it.
  int schedule_generations = 0;
};

enum class StopReason { None, Generations, Stall, Budget };
const char* ToString(StopReason r);

// The stall rule every population optimizer here shares: did the best improve from `previous`
// by more than `tolerance`, relative to |previous| when that is large and absolute near zero (as
// MATLAB's particleswarm)? From +inf, any finite best counts.
bool SignificantImprovement(double previous, double best, double tolerance);

struct GenerationRecord {
  int generation;       // 0 = the initial random swarm
  int64_t evaluations;  // cumulative, this generation included
  double best;          // best fitness after this generation
};

class ParticleSwarm {
 public:
  // One particle per row, so a particle's coordinates are contiguous.
  using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  // Draws the initial swarm: positions uniform in the box, velocities uniform in [-vmax, vmax].
  // Throws std::invalid_argument on an empty or unbounded box or on options out of range.
  ParticleSwarm(SearchBox box, PsoOptions options, uint64_t seed);

  int dim() const { return static_cast<int>(lower_.size()); }
  int size() const { return static_cast<int>(x_.rows()); }
  const PsoOptions& options() const { return options_; }

  // [ask] The candidates awaiting evaluation are the first batch_size() rows of positions():
  // the whole swarm, or fewer when the budget cuts the last generation short. 0 once done.
  int batch_size() const;
  const Matrix& positions() const { return x_; }

  // [tell] Fitnesses (minimised) of the batch, row by row; exactly batch_size() values. Non-finite
  // values count as +inf. Updates personal and global bests (eqs. 15-16), records the generation,
  // checks the stopping rules and, unless one fired, moves every particle (eqs. 13-14).
  void Tell(const Eigen::Ref<const Eigen::VectorXd>& fitness);

  bool done() const { return stop_ != StopReason::None; }
  StopReason stop_reason() const { return stop_; }

  // The global best (eq. 16). Before the first tell: the first particle, with fitness +inf.
  const Eigen::VectorXd& best_position() const { return gbest_x_; }
  double best_fitness() const { return gbest_f_; }
  const Matrix& personal_best_positions() const { return pbest_x_; }
  const Eigen::VectorXd& personal_best_fitness() const { return pbest_f_; }
  const Matrix& velocities() const { return v_; }

  int generation() const { return generation_; }  // generations evaluated so far
  int64_t evaluations() const { return evaluations_; }
  const std::vector<GenerationRecord>& history() const { return history_; }

  // The largest extent of the current positions along any dimension, as a fraction of that
  // dimension's range (0 = collapsed to a point). Cooperative PSO uses it to detect stagnation.
  double Spread() const;

  // Cooperative PSO's resetting mechanism: new random positions and velocities for every
  // particle, personal bests forgotten, the global best kept. Not allowed once done().
  void Scatter();

  // Cooperative PSO: the context the swarm is evaluated in has changed, and the fitness of its
  // global best in the new context is `fitness` (the context vector's own fitness). From now on
  // only a particle that beats it becomes the global best. Personal bests keep their values.
  void RebaseBest(double fitness);

  // Cooperative PSO: lowers the budget (this swarm's evaluations) to `max_evaluations`, which must
  // exceed evaluations(), so that the next batch is cut short. Not allowed once done().
  void LimitEvaluations(int64_t max_evaluations);

  // The inertia weight the next move will use (given the state after the last tell).
  double NextWeight() const;

  // Checkpoints (kernel_state.cpp): the whole run state, the generator's included, and back into
  // a swarm constructed with the same box, options and seed, which then continues bit for bit as
  // the saved one would have. LoadState throws std::invalid_argument on a state made for another
  // problem and may leave the swarm partly loaded: load into a copy when that matters.
  void SaveState(StateWriter& w) const;
  void LoadState(StateReader& r);

 private:
  // Deep-copies a stateful inertia schedule, so that a copied swarm owns its own state.
  struct OwnedSchedule {
    std::unique_ptr<InertiaSchedule> p;
    OwnedSchedule() = default;
    OwnedSchedule(const OwnedSchedule& o) : p(o.p ? o.p->Clone() : nullptr) {}
    OwnedSchedule& operator=(const OwnedSchedule& o) {
      if (this != &o) p = o.p ? o.p->Clone() : nullptr;
      return *this;
    }
    OwnedSchedule(OwnedSchedule&&) = default;
    OwnedSchedule& operator=(OwnedSchedule&&) = default;
  };
  const InertiaSchedule& schedule() const { return own_inertia_.p ? *own_inertia_.p : *options_.inertia; }
  SwarmProgress Progress() const;

  double Uniform();  // [0, 1) from the generator's raw output
  double UniformIn(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  void DrawParticle(int i);
  void Move();
  void PlaceInBox(int i, int j);
  void CheckStop(double previous_best);

  PsoOptions options_;
  Eigen::VectorXd lower_, upper_, vmax_;
  std::vector<bool> is_integer_;
  std::mt19937_64 rng_;
  OwnedSchedule own_inertia_;  // set when options_.inertia is stateful
  bool improved_ = false;

  Matrix x_, v_, pbest_x_;
  Eigen::VectorXd pbest_f_, gbest_x_;
  double gbest_f_;
  double success_rate_ = 0;

  int generation_ = 0;
  int64_t evaluations_ = 0;
  int stalled_ = 0;
  StopReason stop_ = StopReason::None;
  std::vector<GenerationRecord> history_;
};

}  // namespace cicada::numerics
