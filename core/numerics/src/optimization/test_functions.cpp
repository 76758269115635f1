#include "cicada/numerics/optimization/test_functions.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>
#include <utility>

#include <Eigen/QR>

namespace cicada::numerics {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kE = 2.71828182845904523536;

// Deterministic draws from raw generator bits (std:: distributions are implementation-defined).
struct Draw {
  explicit Draw(uint64_t seed) : rng(seed) {}
  double Uniform() { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }
  double Normal() {
    const double u1 = 1.0 - Uniform(), u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  }
  int Index(int n) { return std::min(n - 1, static_cast<int>(Uniform() * n)); }
  std::mt19937_64 rng;
};

}  // namespace

double Sphere(const VectorRef& x) { return x.squaredNorm(); }

double Rosenbrock(const VectorRef& x) {
  double f = 0;
  for (Eigen::Index i = 0; i + 1 < x.size(); ++i) {
    const double a = x[i + 1] - x[i] * x[i], b = 1 - x[i];
    f += 100 * a * a + b * b;
  }
  return f;
}

double Rastrigin(const VectorRef& x) {
  double f = 10.0 * static_cast<double>(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) f += x[i] * x[i] - 10 * std::cos(2 * kPi * x[i]);
  return f;
}

double Ackley(const VectorRef& x) {
  const double n = static_cast<double>(x.size());
  if (n == 0) return 0;
  double sq = 0, cs = 0;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    sq += x[i] * x[i];
    cs += std::cos(2 * kPi * x[i]);
  }
  // The last two terms cancel exactly at 0; max(0, .) removes a rounding residue of -4e-16.
  return std::max(0.0, -20 * std::exp(-0.2 * std::sqrt(sq / n)) - std::exp(cs / n) + 20 + kE);
}

double Griewank(const VectorRef& x) {
  double sum = 0, prod = 1;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    sum += x[i] * x[i];
    prod *= std::cos(x[i] / std::sqrt(static_cast<double>(i + 1)));
  }
  return 1 + sum / 4000 - prod;
}

double Elliptic(const VectorRef& x) {
  const Eigen::Index n = x.size();
  double f = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double w = n == 1 ? 1.0 : std::pow(1e6, static_cast<double>(i) / static_cast<double>(n - 1));
    f += w * x[i] * x[i];
  }
  return f;
}

const char* ToString(GroupBase b) {
  switch (b) {
    case GroupBase::Sphere: return "sphere";
    case GroupBase::Elliptic: return "elliptic";
    case GroupBase::Rastrigin: return "rastrigin";
    case GroupBase::Rosenbrock: return "rosenbrock";
    case GroupBase::Ackley: return "ackley";
    case GroupBase::Griewank: return "griewank";
  }
  return "elliptic";
}

GroupBase GroupBaseFromString(const std::string& name) {
  for (GroupBase b : {GroupBase::Sphere, GroupBase::Elliptic, GroupBase::Rastrigin,
                      GroupBase::Rosenbrock, GroupBase::Ackley, GroupBase::Griewank})
    if (name == ToString(b)) return b;
  throw std::invalid_argument("unknown base function '" + name +
                              "' (sphere, elliptic, rastrigin, rosenbrock, ackley, griewank)");
}

double EvaluateBase(GroupBase base, const VectorRef& z) {
  switch (base) {
    case GroupBase::Sphere: return Sphere(z);
    case GroupBase::Elliptic: return Elliptic(z);
    case GroupBase::Rastrigin: return Rastrigin(z);
    case GroupBase::Rosenbrock: {
      const Eigen::VectorXd z1 = z.array() + 1.0;  // minimum moved from 1 to 0 (CEC: z = x - o + 1)
      return Rosenbrock(z1);
    }
    case GroupBase::Ackley: return Ackley(z);
    case GroupBase::Griewank: return Griewank(z);
  }
  return Elliptic(z);
}

GroupedFunction::GroupedFunction(GroupedFunctionOptions options) : options_(std::move(options)) {
  const auto& sizes = options_.group_sizes;
  if (sizes.empty()) throw std::invalid_argument("grouped function: no groups");
  int D = 0;
  for (int s : sizes) {
    if (s < 1) throw std::invalid_argument("grouped function: every group needs at least 1 variable");
    D += s;
  }
  if (!(std::isfinite(options_.shift_bound) && options_.shift_bound >= 0))
    throw std::invalid_argument("grouped function: shift_bound must be finite and >= 0");

  // Independent streams for the permutation, the shift and the rotations, so that turning
  // permutation or rotation off leaves the shift the same.
  Draw perm_draw(options_.seed ^ 0x9E3779B97F4A7C15ULL);
  Draw shift_draw(options_.seed ^ 0xD1B54A32D192ED03ULL);
  Draw rot_draw(options_.seed ^ 0x8CB92BA72F3D8DD7ULL);

  std::vector<int> perm(D);
  std::iota(perm.begin(), perm.end(), 0);
  if (options_.permute)
    for (int i = D - 1; i > 0; --i) std::swap(perm[i], perm[perm_draw.Index(i + 1)]);

  group_id_.assign(D, 0);
  members_.resize(sizes.size());
  int next = 0;
  for (size_t g = 0; g < sizes.size(); ++g) {
    for (int k = 0; k < sizes[g]; ++k) members_[g].push_back(perm[next++]);
    std::sort(members_[g].begin(), members_[g].end());
    for (int i : members_[g]) group_id_[i] = static_cast<int>(g);
  }

  shift_.resize(D);
  for (int i = 0; i < D; ++i)
    shift_[i] = options_.shift_bound * (2 * shift_draw.Uniform() - 1);

  rotation_.resize(sizes.size());
  for (size_t g = 0; g < sizes.size(); ++g) {
    const int n = sizes[g];
    if (!options_.rotate) {
      rotation_[g] = Eigen::MatrixXd::Identity(n, n);
      continue;
    }
    Eigen::MatrixXd a(n, n);
    for (int c = 0; c < n; ++c)
      for (int r = 0; r < n; ++r) a(r, c) = rot_draw.Normal();
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(a);
    Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(n, n);
    const Eigen::MatrixXd r = qr.matrixQR().triangularView<Eigen::Upper>();
    for (int c = 0; c < n; ++c)
      if (r(c, c) < 0) q.col(c) = -q.col(c);
    rotation_[g] = std::move(q);
  }
}

double GroupedFunction::operator()(const VectorRef& x) const {
  if (x.size() != dim())
    throw std::invalid_argument("grouped function: expected " + std::to_string(dim()) +
                                " variables, got " + std::to_string(x.size()));
  double f = 0;
  for (size_t g = 0; g < members_.size(); ++g) {
    const auto& m = members_[g];
    Eigen::VectorXd d(static_cast<Eigen::Index>(m.size()));
    for (size_t k = 0; k < m.size(); ++k) d[static_cast<Eigen::Index>(k)] = x[m[k]] - shift_[m[k]];
    const Eigen::VectorXd z = rotation_[g] * d;
    f += EvaluateBase(options_.base, z);
  }
  return f;
}

}  // namespace cicada::numerics
