#include "cicada/numerics/optimization/genetic_algorithm.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

namespace cicada::numerics {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kIntegerExtraBits = 4;   // integer codes: ceil(log2 n) + 4 bits
constexpr double kMaxIntegerCount = 0x1.0p52;  // whole numbers per integer variable

__extension__ typedef unsigned __int128 U128;

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("ga: " + what);
}

uint64_t LowMask(int b) { return b >= 64 ? ~uint64_t{0} : (uint64_t{1} << b) - 1; }

void Validate(const SearchBox& box, const GaOptions& o) {
  const auto n = box.lower.size();
  Require(n >= 1, "the search box has no dimensions");
  Require(box.upper.size() == n, "lower and upper bounds differ in length");
  Require(box.is_integer.empty() || box.is_integer.size() == static_cast<size_t>(n),
          "is_integer must be empty or have one flag per dimension");
  for (Eigen::Index j = 0; j < n; ++j) {
    const std::string dim = "dimension " + std::to_string(j);
    Require(std::isfinite(box.lower[j]) && std::isfinite(box.upper[j]),
            dim + " is unbounded; binary encoding needs finite bounds");
    Require(box.lower[j] <= box.upper[j], dim + ": lower bound above upper bound");
    if (!box.is_integer.empty() && box.is_integer[j]) {
      const double lo = std::ceil(box.lower[j]), hi = std::floor(box.upper[j]);
      Require(lo <= hi, dim + " is integer but its bounds contain no whole number");
      Require(hi - lo + 1 <= kMaxIntegerCount, dim + " is integer with more than 2^52 values");
    }
  }
  Require(o.population_size >= 2, "population_size must be at least 2");
  Require(o.elite_count >= -1 && o.elite_count < o.population_size,
          "elite_count must be -1 (automatic) or in [0, population_size)");
  Require(o.crossover_fraction >= 0 && o.crossover_fraction <= 1,
          "crossover_fraction must be in [0, 1]");
  Require(o.bits_per_variable >= 1 && o.bits_per_variable <= 52,
          "bits_per_variable must be in [1, 52]");
  Require(o.tournament_size >= 1, "tournament_size must be at least 1");
  Require(std::isfinite(o.mutation_scale) && o.mutation_scale >= 0, "mutation_scale must be >= 0");
  Require(o.mutation_shrink >= 0 && o.mutation_shrink <= 1, "mutation_shrink must be in [0, 1]");
  Require(o.max_generations >= 0, "max_generations must be >= 0");
  Require(o.stall_generations >= 0, "stall_generations must be >= 0");
  Require(std::isfinite(o.function_tolerance) && o.function_tolerance >= 0,
          "function_tolerance must be >= 0");
  Require(o.max_evaluations >= 0, "max_evaluations must be >= 0");
}

}  // namespace

GeneticAlgorithm::GeneticAlgorithm(SearchBox box, GaOptions options, uint64_t seed)
    : options_(std::move(options)), rng_(seed) {
  Validate(box, options_);
  const int n = static_cast<int>(box.lower.size());
  const int P = options_.population_size;
  lower_ = box.lower;
  upper_ = box.upper;
  is_integer_ = box.is_integer.empty() ? std::vector<bool>(n, false) : box.is_integer;
  bits_.assign(n, 0);
  n_int_.assign(n, 0);
  for (int j = 0; j < n; ++j) {
    if (is_integer_[j]) {
      lower_[j] = std::ceil(lower_[j]);
      upper_[j] = std::floor(upper_[j]);
      const auto count = static_cast<uint64_t>(upper_[j] - lower_[j]) + 1;
      n_int_[j] = count;
      int b = 0;
      while ((uint64_t{1} << b) < count) ++b;  // ceil(log2 count)
      bits_[j] = count == 1 ? 0 : b + kIntegerExtraBits;
    } else {
      bits_[j] = lower_[j] == upper_[j] ? 0 : options_.bits_per_variable;
    }
  }
  elite_ = options_.elite_count >= 0 ? options_.elite_count
                                     : static_cast<int>(std::ceil(0.05 * P));
  if (elite_ >= P) elite_ = P - 1;

  if (options_.max_generations > 0) {
    planned_ = options_.max_generations;
  } else if (options_.max_evaluations > 0) {
    const int64_t after_first = std::max<int64_t>(0, options_.max_evaluations - P);
    const int64_t per = P - elite_;
    planned_ = static_cast<int>(std::min<int64_t>(std::numeric_limits<int>::max(),
                                                  1 + (after_first + per - 1) / per));
  }

  cand_codes_.resize(static_cast<size_t>(P) * n);
  cand_x_.resize(P, n);
  for (int i = 0; i < P; ++i) {
    for (int j = 0; j < n; ++j) cand_codes_[static_cast<size_t>(i) * n + j] = RandomCode(j);
    DecodeRow(cand_codes_, cand_x_, i);
  }
  pop_x_.resize(0, n);
  pop_f_.resize(0);
  best_x_ = cand_x_.row(0).transpose();
  best_f_ = kInf;
}

double GeneticAlgorithm::Uniform() {
  // The top 53 bits as a fraction: exact and platform-independent.
  return static_cast<double>(rng_() >> 11) * 0x1.0p-53;
}

double GeneticAlgorithm::Normal() {
  const double u1 = 1.0 - Uniform();  // (0, 1]: the log is finite
  const double u2 = Uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
}

int GeneticAlgorithm::Index(int n) {
  return std::min(n - 1, static_cast<int>(Uniform() * n));
}

uint64_t GeneticAlgorithm::RandomCode(int j) {
  const int b = bits_[j];
  return b == 0 ? 0 : rng_() & LowMask(b);
}

int GeneticAlgorithm::chromosome_bits() const {
  return std::accumulate(bits_.begin(), bits_.end(), 0);
}

double GeneticAlgorithm::Decode(int j, uint64_t code) const {
  const int b = bits_[j];
  if (b == 0) return lower_[j];
  code &= LowMask(b);
  if (is_integer_[j]) {
    const uint64_t m = static_cast<uint64_t>((static_cast<U128>(code) * n_int_[j]) >> b);
    return lower_[j] + static_cast<double>(m);
  }
  const double t = static_cast<double>(code) / static_cast<double>(LowMask(b));
  return std::clamp(lower_[j] + t * (upper_[j] - lower_[j]), lower_[j], upper_[j]);
}

uint64_t GeneticAlgorithm::Encode(int j, double x) const {
  const int b = bits_[j];
  if (b == 0) return 0;
  if (!(x >= lower_[j])) x = lower_[j];  // NaN goes to the lower bound
  if (x > upper_[j]) x = upper_[j];
  if (is_integer_[j]) {
    // The smallest code that decodes to round(x): ceil(m 2^b / n).
    const auto m = static_cast<uint64_t>(std::round(x) - lower_[j]);
    const U128 n = n_int_[j];
    return static_cast<uint64_t>(((static_cast<U128>(m) << b) + n - 1) / n);
  }
  const double t = (x - lower_[j]) / (upper_[j] - lower_[j]);
  const double top = static_cast<double>(LowMask(b));
  return static_cast<uint64_t>(std::clamp(std::round(t * top), 0.0, top));
}

void GeneticAlgorithm::DecodeRow(const std::vector<uint64_t>& codes, Matrix& x, int row) const {
  const size_t base = static_cast<size_t>(row) * dim();
  for (int j = 0; j < dim(); ++j) x(row, j) = Decode(j, codes[base + j]);
}

int GeneticAlgorithm::batch_size() const {
  if (done()) return 0;
  const int full = generation_ == 0 ? options_.population_size : options_.population_size - elite_;
  if (options_.max_evaluations == 0) return full;
  return static_cast<int>(std::min<int64_t>(full, options_.max_evaluations - evaluations_));
}

void GeneticAlgorithm::Tell(const Eigen::Ref<const Eigen::VectorXd>& fitness) {
  if (done()) throw std::logic_error("ga: Tell after the run has stopped");
  const int k = batch_size();
  if (fitness.size() != k)
    throw std::invalid_argument("ga: Tell expects " + std::to_string(k) + " fitness values, got " +
                                std::to_string(fitness.size()));
  const int n = dim();
  const double previous_best = best_f_;

  // New population: the elite carried over (none in generation 0), then the evaluated children.
  const int E = generation_ == 0 ? 0 : elite_;
  std::vector<uint64_t> codes(static_cast<size_t>(E + k) * n);
  Matrix x(E + k, n);
  Eigen::VectorXd f(E + k);
  for (int e = 0; e < E; ++e) {
    const int r = elite_rows_[e];
    std::copy_n(pop_codes_.begin() + static_cast<std::ptrdiff_t>(r) * n, n,
                codes.begin() + static_cast<std::ptrdiff_t>(e) * n);
    x.row(e) = pop_x_.row(r);
    f[e] = pop_f_[r];
  }
  for (int i = 0; i < k; ++i) {
    std::copy_n(cand_codes_.begin() + static_cast<std::ptrdiff_t>(i) * n, n,
                codes.begin() + static_cast<std::ptrdiff_t>(E + i) * n);
    x.row(E + i) = cand_x_.row(i);
    f[E + i] = std::isfinite(fitness[i]) ? fitness[i] : kInf;
    if (f[E + i] < best_f_) {
      best_f_ = f[E + i];
      best_x_ = cand_x_.row(i).transpose();
    }
  }
  pop_codes_ = std::move(codes);
  pop_x_ = std::move(x);
  pop_f_ = std::move(f);

  double sum = 0;
  int finite = 0;
  for (Eigen::Index i = 0; i < pop_f_.size(); ++i)
    if (std::isfinite(pop_f_[i])) {
      sum += pop_f_[i];
      ++finite;
    }
  evaluations_ += k;
  history_.push_back({generation_, evaluations_, best_f_, finite ? sum / finite : kInf,
                      generation_ == 0 ? 0.0 : sigma_scale_});
  ++generation_;
  CheckStop(previous_best);
  if (!done()) Breed();
}

void GeneticAlgorithm::CheckStop(double previous_best) {
  if (options_.max_evaluations > 0 && evaluations_ >= options_.max_evaluations) {
    stop_ = StopReason::Budget;
    return;
  }
  if (options_.max_generations > 0 && generation_ >= options_.max_generations) {
    stop_ = StopReason::Generations;
    return;
  }
  if (options_.stall_generations == 0 || generation_ < 2) return;
  stalled_ = SignificantImprovement(previous_best, best_f_, options_.function_tolerance) ? 0 : stalled_ + 1;
  if (stalled_ >= options_.stall_generations) stop_ = StopReason::Stall;
}

std::vector<int> GeneticAlgorithm::SelectParents(const std::vector<int>& order, int count) {
  const int P = static_cast<int>(order.size());
  std::vector<int> parents;
  parents.reserve(count);
  if (count == 0) return parents;
  if (options_.selection == GaSelection::Tournament) {
    // order[r] is the row of rank r, so the best of the drawn ranks is the smallest.
    for (int c = 0; c < count; ++c) {
      int best = Index(P);
      for (int t = 1; t < options_.tournament_size; ++t) best = std::min(best, Index(P));
      parents.push_back(order[best]);
    }
  } else {
    // Rank scaling: expectation of rank r (1-based) proportional to 1/sqrt(r). Then one spin of
    // `count` evenly spaced pointers over the expectations laid end to end.
    std::vector<double> cumulative(P);
    double total = 0;
    for (int r = 0; r < P; ++r) cumulative[r] = total += 1.0 / std::sqrt(r + 1.0);
    const double step = total / count;
    double pointer = Uniform() * step;
    int r = 0;
    for (int c = 0; c < count; ++c) {
      while (r < P - 1 && cumulative[r] <= pointer) ++r;
      parents.push_back(order[r]);
      pointer += step;
    }
  }
  // Shuffle (Fisher-Yates), so crossover pairs are not neighbours in rank.
  for (int i = count - 1; i > 0; --i) std::swap(parents[i], parents[Index(i + 1)]);
  return parents;
}

void GeneticAlgorithm::Breed() {
  const int n = dim();
  const int P = static_cast<int>(pop_f_.size());
  std::vector<int> order(P);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return pop_f_[a] < pop_f_[b]; });
  elite_rows_.assign(order.begin(), order.begin() + std::min(elite_, P));

  const int kids = options_.population_size - elite_;
  const int n_cross = static_cast<int>(std::lround(options_.crossover_fraction * kids));
  const int n_mut = kids - n_cross;
  const std::vector<int> parents = SelectParents(order, 2 * n_cross + n_mut);

  sigma_scale_ = options_.mutation_scale;
  if (planned_ > 0)
    sigma_scale_ *= std::max(0.0, 1.0 - options_.mutation_shrink * generation_ / planned_);

  cand_codes_.assign(static_cast<size_t>(kids) * n, 0);
  cand_x_.resize(kids, n);
  auto code = [&](const std::vector<uint64_t>& c, int row, int j) -> uint64_t {
    return c[static_cast<size_t>(row) * n + j];
  };
  for (int c = 0; c < n_cross; ++c) {
    const int a = parents[2 * c], b = parents[2 * c + 1];
    for (int j = 0; j < n; ++j) {
      if (bits_[j] == 0) continue;
      // Scattered crossover on the bit string: a random mask picks each bit's parent.
      const uint64_t mask = rng_() & LowMask(bits_[j]);
      cand_codes_[static_cast<size_t>(c) * n + j] =
          (code(pop_codes_, a, j) & mask) | (code(pop_codes_, b, j) & ~mask & LowMask(bits_[j]));
    }
  }
  for (int m = 0; m < n_mut; ++m) {
    const int a = parents[2 * n_cross + m];
    const int row = n_cross + m;
    for (int j = 0; j < n; ++j) {
      if (bits_[j] == 0) continue;
      // Gaussian mutation in the decoded space, then back onto the grid.
      const double sigma = sigma_scale_ * (upper_[j] - lower_[j]);
      const double x = Decode(j, code(pop_codes_, a, j)) + sigma * Normal();
      cand_codes_[static_cast<size_t>(row) * n + j] = Encode(j, x);
    }
  }
  for (int i = 0; i < kids; ++i) DecodeRow(cand_codes_, cand_x_, i);
}

}  // namespace cicada::numerics
