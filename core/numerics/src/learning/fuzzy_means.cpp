#include "cicada/numerics/learning/fuzzy_means.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>

#include <Eigen/Cholesky>
#include <Eigen/QR>

namespace cicada::numerics {

// ---------------------------------------------------------------------------------------------
// Partition and distances

double FuzzyPartition::Membership(int j, double xn) const {
  const double d = std::abs(xn - centre(j)) / width();
  return d <= 1 ? 1 - d : 0;
}

int FuzzyPartition::Nearest(double xn) const {
  // ceil(u - 1/2) is the nearest integer with ties to the lower set (the first argmax of eq. 8).
  const double u = xn * (s - 1);
  if (!(u > 0)) return 0;  // also NaN
  if (u >= s - 1) return s - 1;
  return static_cast<int>(std::ceil(u - 0.5));
}

double RelativeDistance(const Eigen::Ref<const Eigen::RowVectorXd>& centre,
                        const Eigen::Ref<const Eigen::RowVectorXd>& xn, int s) {
  const double da = 1.0 / (s - 1);
  return (centre - xn).norm() / (da * std::sqrt(static_cast<double>(xn.size())));
}

// ---------------------------------------------------------------------------------------------
// CentreGrid

CentreGrid::CentreGrid(int inputs, int s) : n_(inputs) {
  if (inputs < 1) throw std::invalid_argument("CentreGrid: need at least one input");
  if (s < 2) throw std::invalid_argument("CentreGrid: need s >= 2 fuzzy sets per input");
  partition_.s = s;
  // Pack when s^N < 2^63.
  packable_ = inputs * std::log2(static_cast<double>(s)) < 62.5;
  if (packable_) {
    powers_.resize(inputs);
    uint64_t p = 1;
    for (int i = 0; i < inputs; ++i) {
      powers_[i] = p;
      p *= static_cast<uint64_t>(s);
    }
  }
}

uint64_t CentreGrid::Key(const int* j) const {
  uint64_t k = 0;
  for (int i = 0; i < n_; ++i) k += static_cast<uint64_t>(j[i]) * powers_[i];
  return k;
}

void CentreGrid::NearestCell(const double* xn, int* j) const {
  for (int i = 0; i < n_; ++i) j[i] = partition_.Nearest(xn[i]);
}

int CentreGrid::Find(const int* j) const {
  if (packable_) {
    const auto it = slot_.find(Key(j));
    return it == slot_.end() ? -1 : it->second;
  }
  for (int l = 0; l < size(); ++l)
    if (std::equal(j, j + n_, indices_.begin() + static_cast<long>(l) * n_)) return l;
  return -1;
}

int CentreGrid::Add(const int* j) {
  for (int i = 0; i < n_; ++i)
    if (j[i] < 0 || j[i] >= partition_.s) throw std::invalid_argument("CentreGrid::Add: index out of range");
  const int l = size();
  indices_.insert(indices_.end(), j, j + n_);
  if (packable_) slot_.emplace(Key(j), l);
  return l;
}

void CentreGrid::Remove(int l) {
  if (l < 0 || l >= size()) throw std::out_of_range("CentreGrid::Remove: no such slot");
  indices_.erase(indices_.begin() + static_cast<long>(l) * n_,
                 indices_.begin() + static_cast<long>(l + 1) * n_);
  if (packable_) {
    slot_.clear();
    for (int m = 0; m < size(); ++m) slot_.emplace(Key(&indices_[static_cast<size_t>(m) * n_]), m);
  }
}

double CentreGrid::Rd2Grid(const double* u, const int* j) const {
  double d2 = 0;
  for (int i = 0; i < n_; ++i) {
    const double d = j[i] - u[i];
    d2 += d * d;
  }
  return d2;
}

int CentreGrid::ScanCovering(const double* u) const {
  const double limit = n_;  // rd <= 1  <=>  sum (j_i - u_i)^2 <= N in grid units
  for (int l = 0; l < size(); ++l)
    if (Rd2Grid(u, &indices_[static_cast<size_t>(l) * n_]) <= limit) return l;
  return -1;
}

template <typename Visit>
bool CentreGrid::VisitBall(const double* u, double radius2, Visit&& visit) const {
  // Depth-first over the inputs with the partial squared distance as a bound.
  std::vector<int> j(n_);
  const int top = partition_.s - 1;
  struct Rec {
    const CentreGrid* self;
    const double* u;
    double r2;
    int top;
    std::vector<int>& j;
    Visit& visit;
    bool Go(int i, double acc) {
      if (i == self->n_) return visit(j.data());
      const double reach = std::sqrt(std::max(0.0, r2 - acc));
      const int lo = std::max(0, static_cast<int>(std::ceil(u[i] - reach)));
      const int hi = std::min(top, static_cast<int>(std::floor(u[i] + reach)));
      for (int v = lo; v <= hi; ++v) {
        const double d = v - u[i];
        const double a = acc + d * d;
        if (a > r2) continue;
        j[i] = v;
        if (!Go(i + 1, a)) return false;
      }
      return true;
    }
  } rec{this, u, radius2, top, j, visit};
  return rec.Go(0, 0.0);
}

int CentreGrid::FindCovering(const double* xn) const {
  if (size() == 0) return -1;
  const int s1 = partition_.s - 1;
  double u[64];
  std::vector<double> u_heap;
  double* up = u;
  if (n_ > 64) {
    u_heap.resize(n_);
    up = u_heap.data();
  }
  for (int i = 0; i < n_; ++i) up[i] = xn[i] * s1;
  if (!packable_) return ScanCovering(up);

  // Fast path: the nearest lattice point is selected and covers xn (always, inside the box).
  int jn[64];
  std::vector<int> jn_heap;
  int* jp = jn;
  if (n_ > 64) {
    jn_heap.resize(n_);
    jp = jn_heap.data();
  }
  NearestCell(xn, jp);
  const int near = Find(jp);
  if (near >= 0 && Rd2Grid(up, jp) <= n_) return near;

  // Otherwise: look up every lattice point of the ball rd <= 1 when there are fewer candidate
  // cells than selected centres, else scan the centres.
  const double reach = std::sqrt(static_cast<double>(n_));
  double cells = 1;
  for (int i = 0; i < n_; ++i) {
    const int lo = std::max(0, static_cast<int>(std::ceil(up[i] - reach)));
    const int hi = std::min(s1, static_cast<int>(std::floor(up[i] + reach)));
    cells *= std::max(0, hi - lo + 1);
  }
  if (cells >= size()) return ScanCovering(up);
  int found = -1;
  VisitBall(up, static_cast<double>(n_), [&](const int* j) {
    const int l = Find(j);
    if (l >= 0) {
      found = l;
      return false;
    }
    return true;
  });
  return found;
}

std::pair<int, double> CentreGrid::FindNearest(const double* xn) const {
  if (size() == 0) return {-1, std::numeric_limits<double>::infinity()};
  const int s1 = partition_.s - 1;
  double u_stack[64];
  int j_stack[64];
  std::vector<double> u_heap;
  std::vector<int> j_heap;
  double* u = u_stack;
  int* j = j_stack;
  if (n_ > 64) {
    u_heap.resize(n_);
    j_heap.resize(n_);
    u = u_heap.data();
    j = j_heap.data();
  }
  for (int i = 0; i < n_; ++i) u[i] = xn[i] * s1;
  NearestCell(xn, j);
  // The lattice is separable, so the clamped rounding is the nearest lattice point of the box;
  // if it is selected, it is the nearest selected one.
  int best = Find(j);
  double best2;
  if (best >= 0) {
    best2 = Rd2Grid(u, j);
  } else {
    best2 = std::numeric_limits<double>::infinity();
    for (int l = 0; l < size(); ++l) {
      const double d2 = Rd2Grid(u, &indices_[static_cast<size_t>(l) * n_]);
      if (d2 < best2) {
        best2 = d2;
        best = l;
      }
    }
  }
  return {best, std::sqrt(best2 / n_)};
}

RbfNetwork::Matrix CentreGrid::Centres() const {
  RbfNetwork::Matrix c(size(), n_);
  const double da = partition_.width();
  for (int l = 0; l < size(); ++l)
    for (int i = 0; i < n_; ++i) c(l, i) = indices_[static_cast<size_t>(l) * n_ + i] * da;
  return c;
}

RbfNetwork::Matrix SelectCentres(const Eigen::Ref<const Eigen::MatrixXd>& xn, int s) {
  if (xn.rows() == 0) throw std::invalid_argument("SelectCentres: no samples");
  const int n = static_cast<int>(xn.cols());
  CentreGrid grid(n, s);
  const RbfNetwork::Matrix x = xn;  // row-major: one sample contiguous
  std::vector<int> j(n);
  for (Eigen::Index k = 0; k < x.rows(); ++k) {
    const double* xk = x.row(k).data();
    if (grid.FindCovering(xk) >= 0) continue;
    grid.NearestCell(xk, j.data());
    // Outside [0, 1]^N the nearest subspace may be selected and still not cover xk: keep one copy.
    if (grid.Find(j.data()) < 0) grid.Add(j.data());
  }
  return grid.Centres();
}

// ---------------------------------------------------------------------------------------------
// Least squares and training

namespace {

// Tall-skinny QR (Demmel et al. 2012, flat tree of height one): Householder QR of row blocks of
// [Z Y] small enough to stay in cache, then Householder QR of the stacked triangular factors.
// Q is never formed; the last columns carry Q^T Y along. Backward stable like one big Householder
// QR. Returns false when the triangular factor looks rank deficient (its diagonal spans more than
// 1e10).
bool TallSkinnyQrSolve(const Eigen::Ref<const Eigen::MatrixXd>& z,
                       const Eigen::Ref<const Eigen::MatrixXd>& y, Eigen::MatrixXd& w) {
  const Eigen::Index l = z.cols(), m = y.cols(), k = z.rows();
  const Eigen::Index chunk = std::max<Eigen::Index>(512, 4 * l);
  const Eigen::Index blocks = (k + chunk - 1) / chunk;
  Eigen::MatrixXd stack(blocks * l, l + m);
  Eigen::Index rows = 0;
  Eigen::MatrixXd blk;
  for (Eigen::Index b = 0; b < blocks; ++b) {
    const Eigen::Index r0 = b * chunk, nr = std::min(chunk, k - r0);
    blk.resize(nr, l + m);
    blk << z.middleRows(r0, nr), y.middleRows(r0, nr);
    Eigen::HouseholderQR<Eigen::Ref<Eigen::MatrixXd>> qr(blk);
    const Eigen::Index top = std::min(nr, l);
    stack.middleRows(rows, top) = blk.topRows(top).triangularView<Eigen::Upper>();
    rows += top;
  }
  Eigen::MatrixXd s = stack.topRows(rows);
  if (rows < l) return false;
  Eigen::HouseholderQR<Eigen::Ref<Eigen::MatrixXd>> qr(s);
  const Eigen::VectorXd d = s.topLeftCorner(l, l).diagonal().cwiseAbs();
  if (!d.allFinite() || !(d.minCoeff() > 1e-10 * d.maxCoeff())) return false;
  w = s.topLeftCorner(l, l).triangularView<Eigen::Upper>().solve(s.topRightCorner(l, m));
  return w.allFinite();
}

// Least squares through the normal equations, refined to the accuracy of a QR solution.
//
// G = Z^T Z comes from one symmetric rank-K update (K L^2 flops, against 2 K L^2 for Householder
// QR) and is factorised by Cholesky, G = C C^T. The first solution W = G^-1 Z^T Y carries an error
// of order cond(Z)^2 u; fixed-precision iterative refinement, W += G^-1 Z^T (Y - Z W), shrinks it
// by a factor of about cond(Z)^2 u per step until it reaches the rounding floor of the residual
// computation, which is the accuracy of a backward-stable QR solution (Bjorck, Numerical Methods
// for Least Squares Problems, 1996, sect. 2.9). The loop stops when a correction is no longer at
// most half the previous one. The result is accepted only if, at that point, the last correction is
// below 256 u span ||W|| (span = max/min of diag C, a lower bound of cond(Z); the floor observed on
// SFM design matrices is 10-20 u span), which rules out a slowly converging refinement. Returns
// false (the caller then uses a QR) when Cholesky fails, the diagonal spans more than 1e10 (as for
// the QR), or the refinement does not settle within 30 steps.
//
// `gram` is caller-owned scratch of at least L * L doubles.
bool RefinedNormalEquationsSolve(const Eigen::Ref<const Eigen::MatrixXd>& z,
                                 const Eigen::Ref<const Eigen::MatrixXd>& y, Eigen::MatrixXd& w,
                                 Eigen::MatrixXd& gram) {
  const Eigen::Index k = z.rows(), l = z.cols(), m = y.cols();
  if (gram.size() < l * l) gram.resize(l * l, 1);
  Eigen::Map<Eigen::MatrixXd> g(gram.data(), l, l);
  g.triangularView<Eigen::Lower>().setZero();
  g.selfadjointView<Eigen::Lower>().rankUpdate(z.transpose());
  Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Lower> llt(g);  // in place: g's lower triangle becomes C
  if (llt.info() != Eigen::Success) return false;
  const Eigen::VectorXd d = g.diagonal();
  if (!d.allFinite() || !(d.minCoeff() > 1e-10 * d.maxCoeff())) return false;
  const double u = std::numeric_limits<double>::epsilon() / 2;
  const double floor = 256 * u * (d.maxCoeff() / d.minCoeff());
  w.noalias() = z.transpose() * y;
  llt.solveInPlace(w);
  // One pass over Z per step: r = Y - Z W and Z^T r block by block, so that a block of rows is read
  // from memory once and from cache the second time (Z is up to 28 MB here).
  const Eigen::Index rows_per_block = 128;
  Eigen::MatrixXd r(std::min(k, rows_per_block), m), step(l, m);
  double previous = std::numeric_limits<double>::infinity();
  for (int it = 0; it < 30; ++it) {
    step.setZero();
    for (Eigen::Index r0 = 0; r0 < k; r0 += rows_per_block) {
      const Eigen::Index nr = std::min(rows_per_block, k - r0);
      const auto zb = z.middleRows(r0, nr);
      auto rb = r.topRows(nr);
      rb = y.middleRows(r0, nr);
      rb.noalias() -= zb * w;
      step.noalias() += zb.transpose() * rb;
    }
    llt.solveInPlace(step);
    w += step;
    const double sn = step.norm(), wn = w.norm();
    if (!std::isfinite(sn) || !std::isfinite(wn)) return false;
    if (sn <= u * wn) return true;
    if (sn > 0.5 * previous) return sn <= floor * wn;  // no longer contracting: at the rounding floor
    previous = sn;
  }
  return false;
}

Eigen::MatrixXd SolveLeastSquaresWith(const Eigen::Ref<const Eigen::MatrixXd>& z,
                                      const Eigen::Ref<const Eigen::MatrixXd>& y, LeastSquaresSolver solver,
                                      Eigen::MatrixXd& gram) {
  if (z.rows() != y.rows()) throw std::invalid_argument("SolveLeastSquares: row count mismatch");
  if (z.cols() == 0) return Eigen::MatrixXd(0, y.cols());
  switch (solver) {
    case LeastSquaresSolver::Auto:
    case LeastSquaresSolver::TallSkinnyQr: {
      if (z.rows() >= z.cols()) {
        Eigen::MatrixXd w;
        if (solver == LeastSquaresSolver::Auto && RefinedNormalEquationsSolve(z, y, w, gram)) return w;
        if (TallSkinnyQrSolve(z, y, w)) return w;
      }
      return z.completeOrthogonalDecomposition().solve(y);
    }
    case LeastSquaresSolver::ColPivHouseholderQr:
      return z.colPivHouseholderQr().solve(y);
    case LeastSquaresSolver::CompleteOrthogonalDecomposition:
      return z.completeOrthogonalDecomposition().solve(y);
    case LeastSquaresSolver::HouseholderQr:
      return z.householderQr().solve(y);
  }
  throw std::invalid_argument("SolveLeastSquares: unknown solver");
}

}  // namespace

Eigen::MatrixXd SolveLeastSquares(const Eigen::Ref<const Eigen::MatrixXd>& z,
                                  const Eigen::Ref<const Eigen::MatrixXd>& y,
                                  LeastSquaresSolver solver) {
  Eigen::MatrixXd gram;
  return SolveLeastSquaresWith(z, y, solver, gram);
}

namespace {

void CheckData(const Eigen::Ref<const Eigen::MatrixXd>& x, const Eigen::Ref<const Eigen::MatrixXd>& y,
               const char* who) {
  if (x.rows() == 0 || x.cols() == 0 || y.cols() == 0)
    throw std::invalid_argument(std::string(who) + ": empty data");
  if (x.rows() != y.rows())
    throw std::invalid_argument(std::string(who) + ": inputs and outputs differ in sample count");
  if (!x.allFinite() || !y.allFinite())
    throw std::invalid_argument(std::string(who) + ": non-finite data");
}

Eigen::MatrixXd Rows(const Eigen::Ref<const Eigen::MatrixXd>& m, const std::vector<int>& idx) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(idx.size()), m.cols());
  for (size_t r = 0; r < idx.size(); ++r) out.row(static_cast<Eigen::Index>(r)) = m.row(idx[r]);
  return out;
}

// Scratch memory of one training thread, reused from one candidate s to the next: the design
// matrix (then the validation activations) and the Gram matrix. Allocating them afresh for every s
// made the kernel fault in about 0.5 GB of new pages per search (perf: some 10 % of the time in the
// page-fault path on the 2-core VM).
struct Scratch {
  Eigen::MatrixXd z, gram;
  Eigen::Map<Eigen::MatrixXd> Matrix(Eigen::Index rows, Eigen::Index cols) {
    if (z.size() < rows * cols) z.resize(rows * cols, 1);
    return Eigen::Map<Eigen::MatrixXd>(z.data(), rows, cols);
  }
};

RbfNetwork TrainNormalised(const Eigen::MatrixXd& xn, const Eigen::Ref<const Eigen::MatrixXd>& y,
                           const InputScaling& scaling, int s, LeastSquaresSolver solver,
                           Scratch& scratch) {
  RbfNetwork::Matrix centres = SelectCentres(xn, s);
  Eigen::Map<Eigen::MatrixXd> z = scratch.Matrix(xn.rows(), centres.rows());
  ActivationMatrixInto(xn, centres, z);
  Eigen::MatrixXd w = SolveLeastSquaresWith(z, y, solver, scratch.gram);
  return RbfNetwork(scaling, std::move(centres), std::move(w), s);
}

}  // namespace

RbfNetwork TrainSfm(const Eigen::Ref<const Eigen::MatrixXd>& x,
                    const Eigen::Ref<const Eigen::MatrixXd>& y, const InputScaling& scaling,
                    const SfmOptions& options) {
  CheckData(x, y, "TrainSfm");
  if (options.fuzzy_sets < 2) throw std::invalid_argument("TrainSfm: need s >= 2");
  Scratch scratch;
  return TrainNormalised(scaling.NormaliseRows(x), y, scaling, options.fuzzy_sets, options.solver, scratch);
}

RbfNetwork TrainSfm(const Eigen::Ref<const Eigen::MatrixXd>& x,
                    const Eigen::Ref<const Eigen::MatrixXd>& y, const SfmOptions& options) {
  CheckData(x, y, "TrainSfm");
  return TrainSfm(x, y, InputScaling::FromData(x), options);
}

ErrorStats ComputeErrors(const Eigen::Ref<const Eigen::MatrixXd>& prediction,
                         const Eigen::Ref<const Eigen::MatrixXd>& target) {
  if (prediction.rows() != target.rows() || prediction.cols() != target.cols())
    throw std::invalid_argument("ComputeErrors: shape mismatch");
  ErrorStats e;
  e.samples = static_cast<int>(target.rows());
  const Eigen::Index m = target.cols();
  e.mae = Eigen::VectorXd::Constant(m, std::numeric_limits<double>::quiet_NaN());
  e.rmse = e.mae;
  if (target.rows() == 0) return e;
  const Eigen::ArrayXXd d = (prediction - target).array();
  const double k = static_cast<double>(target.rows());
  e.mae = d.abs().colwise().sum().transpose() / k;
  e.rmse = (d.square().colwise().sum().transpose() / k).sqrt();
  return e;
}

// ---------------------------------------------------------------------------------------------
// Split and model selection

namespace {

// Uniform integer in [0, n) from raw 64-bit draws by rejection: identical on every platform
// (std::uniform_int_distribution and std::shuffle are implementation-defined).
uint64_t Bounded(std::mt19937_64& rng, uint64_t n) {
  const uint64_t limit = std::numeric_limits<uint64_t>::max() - std::numeric_limits<uint64_t>::max() % n;
  uint64_t v;
  do v = rng();
  while (v >= limit);
  return v % n;
}

}  // namespace

DataSplit SplitData(int n, double train_fraction, double validation_fraction, SplitMode mode,
                    uint64_t seed) {
  if (!(train_fraction > 0) || !(validation_fraction > 0) ||
      train_fraction + validation_fraction > 1 + 1e-12)
    throw std::invalid_argument("SplitData: fractions must be positive and sum to at most 1");
  const int n_train = static_cast<int>(std::floor(n * train_fraction));
  const int n_val = std::min(n - n_train, static_cast<int>(std::floor(n * validation_fraction)));
  if (n_train < 1 || n_val < 1)
    throw std::invalid_argument("SplitData: too few samples for a training and a validation block");
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  if (mode == SplitMode::Shuffled) {
    std::mt19937_64 rng(seed);
    for (int i = n - 1; i > 0; --i)
      std::swap(order[i], order[static_cast<int>(Bounded(rng, static_cast<uint64_t>(i) + 1))]);
  }
  DataSplit s;
  s.train.assign(order.begin(), order.begin() + n_train);
  s.validation.assign(order.begin() + n_train, order.begin() + n_train + n_val);
  s.test.assign(order.begin() + n_train + n_val, order.end());
  // Data order inside each block: the SFM pass then sees the samples as they were recorded.
  std::sort(s.train.begin(), s.train.end());
  std::sort(s.validation.begin(), s.validation.end());
  std::sort(s.test.begin(), s.test.end());
  return s;
}

SelectionResult SelectSfmModel(const Eigen::Ref<const Eigen::MatrixXd>& x,
                               const Eigen::Ref<const Eigen::MatrixXd>& y,
                               const SelectionOptions& options) {
  CheckData(x, y, "SelectSfmModel");
  if (options.s_min < 2 || options.s_max < options.s_min)
    throw std::invalid_argument("SelectSfmModel: need 2 <= s_min <= s_max");
  SelectionResult result;
  result.split = SplitData(static_cast<int>(x.rows()), options.train_fraction,
                           options.validation_fraction, options.split, options.seed);
  const Eigen::MatrixXd x_train = Rows(x, result.split.train), y_train = Rows(y, result.split.train);
  const Eigen::MatrixXd x_val = Rows(x, result.split.validation),
                        y_val = Rows(y, result.split.validation);
  const InputScaling scaling =
      options.scaling_from_all_samples ? InputScaling::FromData(x) : InputScaling::FromData(x_train);
  const Eigen::MatrixXd xn_train = scaling.NormaliseRows(x_train);
  const Eigen::MatrixXd xn_val = scaling.NormaliseRows(x_val);

  // Scale of each output for the multi-output criterion.
  Eigen::VectorXd range = (y_train.colwise().maxCoeff() - y_train.colwise().minCoeff()).transpose();
  for (Eigen::Index j = 0; j < range.size(); ++j)
    if (!(range[j] > 0)) range[j] = 1;

  const int count = options.s_max - options.s_min + 1;
  result.curve.resize(count);
  std::vector<RbfNetwork> models(count);
  auto evaluate = [&](int idx, Scratch& scratch) {
    SelectionPoint& p = result.curve[idx];
    p.s = options.s_min + idx;
    try {
      models[idx] = TrainNormalised(xn_train, y_train, scaling, p.s, options.solver, scratch);
      p.centres = models[idx].centres_count();
      Eigen::Map<Eigen::MatrixXd> zv = scratch.Matrix(xn_val.rows(), p.centres);
      ActivationMatrixInto(xn_val, models[idx].centres(), zv);
      const Eigen::MatrixXd pred = zv * models[idx].weights();
      const ErrorStats e = ComputeErrors(pred, y_val);
      p.validation_rmse = e.rmse;
      p.validation_mae = e.mae;
      const Eigen::VectorXd& metric = options.metric == SelectionMetric::Rmse ? e.rmse : e.mae;
      p.criterion = (metric.array() / range.array()).mean();
      if (!std::isfinite(p.criterion)) p.criterion = std::numeric_limits<double>::infinity();
    } catch (const std::exception&) {
      p.criterion = std::numeric_limits<double>::infinity();
    }
  };
  // Largest s first (they cost the most: the work grows like K L^2), handed out one at a time, so
  // that the threads finish together; each result is placed by s, so the outcome does not depend on
  // the thread count or on which thread took which s.
  const int threads = std::max(1, std::min(options.threads, count));
  std::atomic<int> next{count - 1};
  auto work = [&] {
    Scratch scratch;
    for (int i = next--; i >= 0; i = next--) evaluate(i, scratch);
  };
  if (threads == 1) {
    work();
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(work);
    for (auto& th : pool) th.join();
  }

  int best = -1;
  for (int i = 0; i < count; ++i)
    if (best < 0 || result.curve[i].criterion < result.curve[best].criterion) best = i;
  if (!std::isfinite(result.curve[best].criterion))
    throw std::runtime_error("SelectSfmModel: no candidate s produced a finite validation error");
  result.best_s = result.curve[best].s;
  result.model = std::move(models[best]);
  result.validation = ComputeErrors(result.model.PredictBatch(x_val), y_val);
  const Eigen::MatrixXd x_test = Rows(x, result.split.test), y_test = Rows(y, result.split.test);
  result.test = x_test.rows() > 0
                    ? ComputeErrors(result.model.PredictBatch(x_test), y_test)
                    : ComputeErrors(Eigen::MatrixXd(0, y.cols()), Eigen::MatrixXd(0, y.cols()));
  return result;
}

}  // namespace cicada::numerics
