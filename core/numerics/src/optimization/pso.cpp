#include "cicada/numerics/optimization/pso.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace cicada::numerics {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("pso: " + what);
}

bool IsFiniteNonNegative(double x) { return std::isfinite(x) && x >= 0; }

void Validate(const SearchBox& box, const PsoOptions& o) {
  const auto n = box.lower.size();
  Require(n >= 1, "the search box has no dimensions");
  Require(box.upper.size() == n, "lower and upper bounds differ in length");
  Require(box.is_integer.empty() || box.is_integer.size() == static_cast<size_t>(n),
          "is_integer must be empty or have one flag per dimension");
  for (Eigen::Index j = 0; j < n; ++j) {
    const std::string dim = "dimension " + std::to_string(j);
    Require(std::isfinite(box.lower[j]) && std::isfinite(box.upper[j]),
            dim + " is unbounded; a swarm needs finite bounds");
    Require(box.lower[j] <= box.upper[j], dim + ": lower bound above upper bound");
    if (!box.is_integer.empty() && box.is_integer[j])
      Require(std::ceil(box.lower[j]) <= std::floor(box.upper[j]),
              dim + " is integer but its bounds contain no whole number");
  }
  Require(o.swarm_size >= 1, "swarm_size must be at least 1");
  Require(o.inertia != nullptr, "no inertia schedule");
  Require(IsFiniteNonNegative(o.c1) && IsFiniteNonNegative(o.c2), "c1 and c2 must be >= 0");
  Require(std::isfinite(o.vmax_fraction) && o.vmax_fraction > 0, "vmax_fraction must be > 0");
  Require(o.max_generations >= 0, "max_generations must be >= 0");
  Require(o.stall_generations >= 0, "stall_generations must be >= 0");
  Require(IsFiniteNonNegative(o.function_tolerance), "function_tolerance must be >= 0");
  Require(o.max_evaluations >= 0, "max_evaluations must be >= 0");
  Require(o.schedule_generations >= 0, "schedule_generations must be >= 0");
}

}  // namespace

double RunFraction(const SwarmProgress& p) {
  if (p.horizon < 3) return 0.0;
  const double t = static_cast<double>(p.generation - 1) / (p.horizon - 2);
  return std::clamp(t, 0.0, 1.0);
}

double LinearInertia::Weight(const SwarmProgress& p) const {
  return start_ + (end_ - start_) * RunFraction(p);
}

ExponentialInertia::ExponentialInertia(double w_start, double w_end) : start_(w_start), end_(w_end) {
  Require(std::isfinite(w_start) && std::isfinite(w_end) && w_start > 0 && w_end > 0,
          "the exponential inertia needs w_start > 0 and w_end > 0");
}

double ExponentialInertia::Weight(const SwarmProgress& p) const {
  return start_ * std::pow(end_ / start_, RunFraction(p));
}

AdaptiveInertia::AdaptiveInertia(double w_min, double w_max) : min_(w_min), max_(w_max), w_(w_max) {
  Require(std::isfinite(w_min) && std::isfinite(w_max) && w_min > 0 && w_min <= w_max,
          "the adaptive inertia needs 0 < w_min <= w_max");
}

void AdaptiveInertia::Observe(const SwarmProgress& p) {
  if (p.improved) {
    counter_ = std::max(0, counter_ - 1);
    if (counter_ < 2) w_ *= 2;
    else if (counter_ > 5) w_ /= 2;
    w_ = std::clamp(w_, min_, max_);
  } else {
    ++counter_;
  }
}

std::shared_ptr<const InertiaSchedule> MakeInertia(const std::string& kind, double w, double w_min,
                                                   double w_max) {
  if (kind == "constant") return std::make_shared<ConstantInertia>(w);
  Require(w_min <= w_max, "inertia: w_min must not exceed w_max");
  if (kind == "linear") return std::make_shared<LinearInertia>(w_max, w_min);
  if (kind == "exponential") return std::make_shared<ExponentialInertia>(w_max, w_min);
  if (kind == "adaptive") return std::make_shared<AdaptiveInertia>(w_min, w_max);
  throw std::invalid_argument("pso: unknown inertia schedule '" + kind +
                              "' (constant, linear, exponential or adaptive)");
}

const char* ToString(StopReason r) {
  switch (r) {
    case StopReason::None: return "none";
    case StopReason::Generations: return "generations";
    case StopReason::Stall: return "stall";
    case StopReason::Budget: return "budget";
  }
  return "none";
}

ParticleSwarm::ParticleSwarm(SearchBox box, PsoOptions options, uint64_t seed)
    : options_(std::move(options)), rng_(seed) {
  Validate(box, options_);
  const int n = static_cast<int>(box.lower.size());
  lower_ = box.lower;
  upper_ = box.upper;
  is_integer_ = box.is_integer.empty() ? std::vector<bool>(n, false) : box.is_integer;
  for (int j = 0; j < n; ++j) {
    if (!is_integer_[j]) continue;
    lower_[j] = std::ceil(lower_[j]);
    upper_[j] = std::floor(upper_[j]);
  }
  vmax_ = options_.vmax_fraction * (upper_ - lower_);
  own_inertia_.p = options_.inertia->Clone();

  const int s = options_.swarm_size;
  x_.resize(s, n);
  v_.resize(s, n);
  for (int i = 0; i < s; ++i) DrawParticle(i);
  pbest_x_ = x_;
  pbest_f_ = Eigen::VectorXd::Constant(s, kInf);
  gbest_x_ = x_.row(0).transpose();
  gbest_f_ = kInf;
}

double ParticleSwarm::Uniform() {
  // The top 53 bits as a fraction: exact, and the same on every platform (unlike
  // std::uniform_real_distribution, whose algorithm the standard leaves open).
  return static_cast<double>(rng_() >> 11) * 0x1.0p-53;
}

void ParticleSwarm::DrawParticle(int i) {
  for (int j = 0; j < dim(); ++j) {
    if (is_integer_[j]) {
      // Widen by half a step so that every whole number in the box is equally likely.
      x_(i, j) = std::clamp(std::round(UniformIn(lower_[j] - 0.5, upper_[j] + 0.5)), lower_[j],
                            upper_[j]);
    } else {
      x_(i, j) = UniformIn(lower_[j], upper_[j]);
    }
  }
  for (int j = 0; j < dim(); ++j) v_(i, j) = UniformIn(-vmax_[j], vmax_[j]);
}

int ParticleSwarm::batch_size() const {
  if (done()) return 0;
  if (options_.max_evaluations == 0) return size();
  return static_cast<int>(std::min<int64_t>(size(), options_.max_evaluations - evaluations_));
}

void ParticleSwarm::Tell(const Eigen::Ref<const Eigen::VectorXd>& fitness) {
  if (done()) throw std::logic_error("pso: Tell after the swarm has stopped");
  const int k = batch_size();
  if (fitness.size() != k)
    throw std::invalid_argument("pso: Tell expects " + std::to_string(k) + " fitness values, got " +
                                std::to_string(fitness.size()));
  const double previous_best = gbest_f_;
  int improved = 0;
  for (int i = 0; i < k; ++i) {
    const double f = std::isfinite(fitness[i]) ? fitness[i] : kInf;
    if (f < pbest_f_[i]) {  // eq. 15
      pbest_f_[i] = f;
      pbest_x_.row(i) = x_.row(i);
      ++improved;
    }
    // Eq. 16. Personal bests only improve, so tracking the minimum as they change is the same
    // argmin; it also keeps the global best across Scatter(), which forgets personal bests.
    if (pbest_f_[i] < gbest_f_) {
      gbest_f_ = pbest_f_[i];
      gbest_x_ = pbest_x_.row(i).transpose();
    }
  }
  success_rate_ = static_cast<double>(improved) / k;
  improved_ = gbest_f_ < previous_best;
  evaluations_ += k;
  history_.push_back({generation_, evaluations_, gbest_f_});
  ++generation_;
  CheckStop(previous_best);
  if (done()) return;
  // The initial generation only sets the bests; MATLAB's rule adapts after each later one.
  if (own_inertia_.p && generation_ >= 2) own_inertia_.p->Observe(Progress());
  Move();
}

bool SignificantImprovement(double previous, double best, double tolerance) {
  if (std::isinf(previous)) return std::isfinite(best);
  return previous - best > tolerance * std::max(1.0, std::abs(previous));
}

SearchBox SearchBox::FromArrays(const std::vector<double>& lower, const std::vector<double>& upper,
                                const std::vector<int>& is_integer) {
  SearchBox box;
  box.lower = Eigen::Map<const Eigen::VectorXd>(lower.data(), static_cast<Eigen::Index>(lower.size()));
  box.upper = Eigen::Map<const Eigen::VectorXd>(upper.data(), static_cast<Eigen::Index>(upper.size()));
  box.is_integer.assign(is_integer.begin(), is_integer.end());
  return box;
}

void ParticleSwarm::CheckStop(double previous_best) {
  if (options_.max_evaluations > 0 && evaluations_ >= options_.max_evaluations) {
    stop_ = StopReason::Budget;
    return;
  }
  if (options_.max_generations > 0 && generation_ >= options_.max_generations) {
    stop_ = StopReason::Generations;
    return;
  }
  if (options_.stall_generations == 0 || generation_ < 2) return;
  stalled_ = SignificantImprovement(previous_best, gbest_f_, options_.function_tolerance) ? 0 : stalled_ + 1;
  if (stalled_ >= options_.stall_generations) stop_ = StopReason::Stall;
}

SwarmProgress ParticleSwarm::Progress() const {
  SwarmProgress progress;
  progress.generation = generation_;
  progress.max_generations = options_.max_generations;
  progress.evaluations = evaluations_;
  progress.max_evaluations = options_.max_evaluations;
  progress.best = gbest_f_;
  progress.success_rate = success_rate_;
  progress.improved = improved_;
  int horizon = options_.schedule_generations;
  if (horizon == 0) {
    horizon = options_.max_generations;
    if (options_.max_evaluations > 0) {
      const int64_t by_budget = (options_.max_evaluations + size() - 1) / size();
      if (horizon == 0 || by_budget < horizon) horizon = static_cast<int>(by_budget);
    }
  }
  progress.horizon = horizon;
  return progress;
}

double ParticleSwarm::NextWeight() const { return schedule().Weight(Progress()); }

void ParticleSwarm::Move() {
  const double w = NextWeight();
  const double c1 = options_.c1, c2 = options_.c2;
  const bool per_particle = options_.coefficients == CoefficientDraw::PerParticle;

  for (int i = 0; i < size(); ++i) {
    double r1 = 0, r2 = 0;
    if (per_particle) {
      r1 = Uniform();
      r2 = Uniform();
    }
    for (int j = 0; j < dim(); ++j) {
      if (!per_particle) {
        r1 = Uniform();
        r2 = Uniform();
      }
      // Eq. 13, then the velocity clamp.
      double v = w * v_(i, j) + c1 * r1 * (pbest_x_(i, j) - x_(i, j)) +
                 c2 * r2 * (gbest_x_[j] - x_(i, j));
      v_(i, j) = std::clamp(v, -vmax_[j], vmax_[j]);
      x_(i, j) += v_(i, j);  // eq. 14
      PlaceInBox(i, j);
    }
  }
}

void ParticleSwarm::PlaceInBox(int i, int j) {
  double& x = x_(i, j);
  if (is_integer_[j]) x = std::round(x);
  // A particle that hits a wall stops there in that dimension, instead of pushing on.
  if (x < lower_[j]) {
    x = lower_[j];
    v_(i, j) = 0;
  } else if (x > upper_[j]) {
    x = upper_[j];
    v_(i, j) = 0;
  }
}

double ParticleSwarm::Spread() const {
  double spread = 0;
  for (int j = 0; j < dim(); ++j) {
    const double range = upper_[j] - lower_[j];
    if (range <= 0) continue;
    spread = std::max(spread, (x_.col(j).maxCoeff() - x_.col(j).minCoeff()) / range);
  }
  return spread;
}

void ParticleSwarm::Scatter() {
  if (done()) throw std::logic_error("pso: Scatter after the swarm has stopped");
  for (int i = 0; i < size(); ++i) DrawParticle(i);
  pbest_x_ = x_;
  pbest_f_.setConstant(kInf);
}

void ParticleSwarm::RebaseBest(double fitness) {
  gbest_f_ = std::isnan(fitness) ? kInf : fitness;
}

void ParticleSwarm::LimitEvaluations(int64_t max_evaluations) {
  if (done()) throw std::logic_error("pso: LimitEvaluations after the swarm has stopped");
  if (max_evaluations <= evaluations_)
    throw std::invalid_argument("pso: LimitEvaluations below the evaluations already made");
  options_.max_evaluations = max_evaluations;
}

}  // namespace cicada::numerics
