#include "cicada/numerics/optimization/cpso.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>

#include "cicada/numerics/optimization/seed.hpp"

namespace cicada::numerics {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("cpso: " + what);
}

}  // namespace

Partition Partition::FromGroupIds(const std::vector<int>& group_id) {
  std::map<int, std::vector<int>> by_id;
  for (size_t j = 0; j < group_id.size(); ++j) by_id[group_id[j]].push_back(static_cast<int>(j));
  Partition p;
  for (auto& [id, dims] : by_id) p.groups.push_back(std::move(dims));
  return p;
}

Partition Partition::RandomLike(const Partition& like, uint64_t seed) {
  std::vector<int> dims;
  for (const auto& g : like.groups) dims.insert(dims.end(), g.begin(), g.end());
  std::sort(dims.begin(), dims.end());
  // Fisher-Yates with the raw generator output: std::shuffle's algorithm is left open by the
  // standard, and the partition must be the same on every platform.
  std::mt19937_64 rng(seed);
  for (size_t i = dims.size(); i > 1; --i) std::swap(dims[i - 1], dims[rng() % i]);
  Partition p;
  size_t next = 0;
  for (const auto& g : like.groups) {
    std::vector<int> group(dims.begin() + next, dims.begin() + next + g.size());
    std::sort(group.begin(), group.end());
    next += g.size();
    p.groups.push_back(std::move(group));
  }
  return p;
}

void Partition::Validate(int dim) const {
  Require(!groups.empty(), "the partition has no groups");
  std::vector<int> seen(dim, 0);
  for (size_t k = 0; k < groups.size(); ++k) {
    Require(!groups[k].empty(), "group " + std::to_string(k) + " is empty");
    for (int j : groups[k]) {
      Require(j >= 0 && j < dim, "group " + std::to_string(k) + " names dimension " +
                                     std::to_string(j) + ", outside 0.." + std::to_string(dim - 1));
      Require(++seen[j] == 1, "dimension " + std::to_string(j) + " is in more than one group");
    }
  }
  for (int j = 0; j < dim; ++j)
    Require(seen[j] == 1, "dimension " + std::to_string(j) + " is in no group");
}

std::vector<int> Partition::GroupIds(int dim) const {
  std::vector<int> id(dim, -1);
  for (size_t k = 0; k < groups.size(); ++k)
    for (int j : groups[k]) id[j] = static_cast<int>(k);
  return id;
}

CooperativeSwarm::CooperativeSwarm(SearchBox box, Partition partition, CpsoOptions options,
                                   uint64_t seed)
    : options_(std::move(options)), partition_(std::move(partition)) {
  const int n = static_cast<int>(box.lower.size());
  Require(n >= 1, "the search box has no dimensions");
  Require(box.upper.size() == n, "lower and upper bounds differ in length");
  Require(box.is_integer.empty() || box.is_integer.size() == static_cast<size_t>(n),
          "is_integer must be empty or have one flag per dimension");
  partition_.Validate(n);
  Require(options_.generations >= 1, "generations must be at least 1");
  Require(options_.stall_generations >= 0, "stall_generations must be >= 0");
  Require(std::isfinite(options_.function_tolerance) && options_.function_tolerance >= 0,
          "function_tolerance must be >= 0");
  Require(std::isfinite(options_.epsilon) && options_.epsilon >= 0, "epsilon must be >= 0");
  Require(options_.max_evaluations >= 0, "max_evaluations must be >= 0");
  const int k_swarms = static_cast<int>(partition_.groups.size());
  const bool coop = options_.mode == CpsoMode::Cooperative;
  if (!coop)
    Require(options_.max_evaluations == 0 || options_.max_evaluations >= k_swarms + 1,
            "decentralised PSO needs a budget of at least one evaluation per group plus one");

  lower_ = box.lower;
  upper_ = box.upper;
  is_integer_ = box.is_integer.empty() ? std::vector<bool>(n, false) : box.is_integer;

  // The run length the inertia schedules scale to (cooperative: Algorithm 1's iterations).
  const int64_t total_size = static_cast<int64_t>(k_swarms) * options_.swarm.swarm_size;
  int horizon = options_.generations;
  if (coop && options_.max_evaluations > 0 && total_size > 0)
    horizon = static_cast<int>(std::min<int64_t>(
        horizon, (options_.max_evaluations + total_size - 1) / total_size));

  const int64_t usable = options_.max_evaluations > 0 ? options_.max_evaluations - 1 : 0;
  swarms_.reserve(k_swarms);
  for (int k = 0; k < k_swarms; ++k) {
    const auto& dims = partition_.groups[k];
    const int m = static_cast<int>(dims.size());
    SearchBox sub{Eigen::VectorXd(m), Eigen::VectorXd(m), std::vector<bool>(m)};
    for (int a = 0; a < m; ++a) {
      sub.lower[a] = box.lower[dims[a]];
      sub.upper[a] = box.upper[dims[a]];
      sub.is_integer[a] = is_integer_[dims[a]];
    }
    PsoOptions o = options_.swarm;
    o.max_generations = options_.generations;
    if (coop) {
      // The driver applies stall and budget to the whole; a swarm only counts its generations.
      o.stall_generations = 0;
      o.max_evaluations = 0;
      o.schedule_generations = horizon;
    } else {
      o.stall_generations = options_.stall_generations;
      o.function_tolerance = options_.function_tolerance;
      o.max_evaluations =
          options_.max_evaluations > 0 ? usable / k_swarms + (k < usable % k_swarms ? 1 : 0) : 0;
      o.schedule_generations = 0;  // derived from its own generations and budget share
    }
    swarms_.emplace_back(std::move(sub), std::move(o), DeriveSeed(seed, static_cast<uint64_t>(k)));
  }
  // ParticleSwarm has rounded the integer bounds inwards; use the same box here.
  for (int j = 0; j < n; ++j)
    if (is_integer_[j]) {
      lower_[j] = std::ceil(lower_[j]);
      upper_[j] = std::floor(upper_[j]);
    }

  context_.resize(n);
  if (coop) {
    // Before any evaluation a swarm's "global best" is its first particle (random).
    for (int k = 0; k < k_swarms; ++k) {
      const auto& dims = partition_.groups[k];
      for (size_t a = 0; a < dims.size(); ++a) context_[dims[a]] = swarms_[k].best_position()[a];
    }
  } else {
    // The reference point the other groups are held at: the middle of the box.
    for (int j = 0; j < n; ++j) {
      context_[j] = 0.5 * (lower_[j] + upper_[j]);
      if (is_integer_[j]) context_[j] = std::clamp(std::round(context_[j]), lower_[j], upper_[j]);
    }
  }
  best_x_ = context_;
  best_f_ = kInf;
  iteration_start_best_ = kInf;
  changes_.assign(k_swarms, 0);
  seen_changes_.assign(k_swarms, 0);
  resets_.assign(k_swarms, 0);
  int max_size = 0;
  for (const auto& s : swarms_) max_size = std::max(max_size, s.size());
  candidates_.resize(std::max(1, max_size), n);
  current_ = 0;
  StartTurn();
}

int64_t CooperativeSwarm::Remaining() const {
  if (options_.max_evaluations == 0) return std::numeric_limits<int64_t>::max();
  return options_.max_evaluations - evaluations_;
}

int CooperativeSwarm::batch_size() const { return done() ? 0 : batch_; }

int CooperativeSwarm::resets() const {
  int r = 0;
  for (int x : resets_) r += x;
  return r;
}

void CooperativeSwarm::StartTurn() {
  ParticleSwarm& swarm = swarms_[current_];
  if (options_.mode == CpsoMode::Cooperative) {
    // Algorithm 1, lines 5-7: the stagnation reset, before the swarm's generation.
    int64_t others = 0;
    for (int j = 0; j < n_swarms(); ++j)
      if (j != current_) others += changes_[j];
    if (options_.epsilon > 0 && swarm.generation() >= 1 && others > seen_changes_[current_] &&
        swarm.Spread() < options_.epsilon) {
      swarm.Scatter();
      ++resets_[current_];
    }
    seen_changes_[current_] = others;
    // The swarm's global best is the context's part, whose fitness is the context's (see
    // ParticleSwarm::RebaseBest); only a particle that beats it replaces it.
    swarm.RebaseBest(best_f_);
    const int64_t remaining = Remaining();
    if (remaining < swarm.batch_size()) swarm.LimitEvaluations(swarm.evaluations() + remaining);
  }
  FillCandidates();
}

void CooperativeSwarm::FillCandidates() {
  const ParticleSwarm& swarm = swarms_[current_];
  const auto& dims = partition_.groups[current_];
  batch_ = swarm.batch_size();
  for (int i = 0; i < batch_; ++i) {
    candidates_.row(i) = context_.transpose();
    for (size_t a = 0; a < dims.size(); ++a) candidates_(i, dims[a]) = swarm.positions()(i, a);
  }
}

void CooperativeSwarm::Tell(const Eigen::Ref<const Eigen::VectorXd>& fitness) {
  if (done()) throw std::logic_error("cpso: Tell after the run has stopped");
  if (fitness.size() != batch_)
    throw std::invalid_argument("cpso: Tell expects " + std::to_string(batch_) +
                                " fitness values, got " + std::to_string(fitness.size()));
  evaluations_ += batch_;

  if (joined_pending_) {  // decentralised: the joined vector has been evaluated
    best_f_ = std::isfinite(fitness[0]) ? fitness[0] : kInf;
    history_.push_back({n_swarms(), evaluations_, best_f_});
    stop_ = options_.max_evaluations > 0 && evaluations_ >= options_.max_evaluations
                ? StopReason::Budget
                : StopReason::Generations;
    batch_ = 0;
    return;
  }

  ParticleSwarm& swarm = swarms_[current_];
  swarm.Tell(fitness);
  const auto& dims = partition_.groups[current_];

  if (options_.mode == CpsoMode::Decentralised) {
    if (!swarm.done()) {
      FillCandidates();
      return;
    }
    history_.push_back({current_, evaluations_, swarm.best_fitness()});
    for (size_t a = 0; a < dims.size(); ++a) best_x_[dims[a]] = swarm.best_position()[a];
    if (++current_ < n_swarms()) {
      FillCandidates();
      return;
    }
    FinishDecentralised();
    return;
  }

  // Cooperative: the context takes the swarm's global best if it improved (eq. 19).
  if (swarm.best_fitness() < best_f_) {
    best_f_ = swarm.best_fitness();
    for (size_t a = 0; a < dims.size(); ++a) context_[dims[a]] = swarm.best_position()[a];
    best_x_ = context_;
    ++changes_[current_];
  }
  const bool iteration_complete = current_ == n_swarms() - 1;
  if (iteration_complete) {
    history_.push_back({iteration_, evaluations_, best_f_});
    ++iteration_;
  }
  if (Remaining() == 0) {
    if (!iteration_complete) history_.push_back({iteration_, evaluations_, best_f_});
    stop_ = StopReason::Budget;
    batch_ = 0;
    return;
  }
  if (iteration_complete) {
    EndIteration();
    if (done()) {
      batch_ = 0;
      return;
    }
    current_ = 0;
  } else {
    ++current_;
  }
  StartTurn();
}

void CooperativeSwarm::EndIteration() {
  if (iteration_ >= options_.generations) {
    stop_ = StopReason::Generations;
    return;
  }
  const double previous = iteration_start_best_;
  iteration_start_best_ = best_f_;
  if (options_.stall_generations == 0 || iteration_ < 2) return;
  stalled_ = SignificantImprovement(previous, best_f_, options_.function_tolerance) ? 0 : stalled_ + 1;
  if (stalled_ >= options_.stall_generations) stop_ = StopReason::Stall;
}

void CooperativeSwarm::FinishDecentralised() {
  // The groups' bests, joined, are evaluated once: that is dPSO's answer.
  joined_pending_ = true;
  candidates_.row(0) = best_x_.transpose();
  batch_ = 1;
}

}  // namespace cicada::numerics
