#include "cicada/numerics/learning/asfm.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include <Eigen/QR>

namespace cicada::numerics {

namespace {

void CheckOptions(const AsfmOptions& o) {
  if (o.fuzzy_sets < 2) throw std::invalid_argument("AdaptiveSfm: need s >= 2");
  if (o.n_d < 1) throw std::invalid_argument("AdaptiveSfm: need N_d >= 1");
  if (o.n_s < 1) throw std::invalid_argument("AdaptiveSfm: need N_s >= 1");
  if (!(o.lambda > 0 && o.lambda <= 1)) throw std::invalid_argument("AdaptiveSfm: lambda must lie in (0, 1]");
  if (!(o.p_trace_max > 0) || !(o.p_initial > 0) || !(o.ridge_absolute > 0) || !(o.ridge_relative >= 0))
    throw std::invalid_argument("AdaptiveSfm: guard parameters must be positive");
}

AsfmOptions WithS(AsfmOptions o, int s) {
  if (s > 0) o.fuzzy_sets = s;
  return o;
}

// x = r^-1 for an upper triangular r, by the 2 x 2 block formula
// [A B; 0 C]^-1 = [A^-1, -A^-1 B C^-1; 0, C^-1], recursively: about n^3 / 3 flops, against n^3 for
// a triangular solve with the identity as right-hand side (which ignores that the inverse is
// triangular too); 2.5x faster at n = 108. The strictly lower part of x is set to zero.
void InvertUpperTriangular(const Eigen::Ref<const Eigen::MatrixXd>& r, Eigen::Ref<Eigen::MatrixXd> x) {
  const Eigen::Index n = r.rows();
  if (n <= 16) {
    x.setIdentity();
    r.triangularView<Eigen::Upper>().solveInPlace(x);
    return;
  }
  const Eigen::Index h = n / 2;
  x.bottomLeftCorner(n - h, h).setZero();
  InvertUpperTriangular(r.topLeftCorner(h, h), x.topLeftCorner(h, h));
  InvertUpperTriangular(r.bottomRightCorner(n - h, n - h), x.bottomRightCorner(n - h, n - h));
  const Eigen::MatrixXd bc = r.topRightCorner(h, n - h) * x.bottomRightCorner(n - h, n - h).triangularView<Eigen::Upper>();
  x.topRightCorner(h, n - h).noalias() = -(x.topLeftCorner(h, h).triangularView<Eigen::Upper>() * bc);
}

// The lower triangle of p = x x^T for an upper triangular x, by the same block split:
// [A B; 0 C] [A B; 0 C]^T = [A A^T + B B^T, B C^T; C B^T, C C^T]. About n^3 / 3 flops, against
// n^3 for a symmetric rank-n update that ignores the zeros of x (1.6x faster at n = 108). Together
// with InvertUpperTriangular this is LAPACK's dpotri. The strictly upper part of p is not touched.
void LowerOfUpperTimesTranspose(const Eigen::Ref<const Eigen::MatrixXd>& x, Eigen::Ref<Eigen::MatrixXd> p) {
  const Eigen::Index n = x.rows();
  if (n <= 16) {
    const Eigen::MatrixXd full = x.triangularView<Eigen::Upper>() * x.transpose();
    p.triangularView<Eigen::Lower>() = full;
    return;
  }
  const Eigen::Index h = n / 2;
  LowerOfUpperTimesTranspose(x.topLeftCorner(h, h), p.topLeftCorner(h, h));
  p.topLeftCorner(h, h).selfadjointView<Eigen::Lower>().rankUpdate(x.topRightCorner(h, n - h));
  p.bottomLeftCorner(n - h, h).noalias() =
      x.bottomRightCorner(n - h, n - h).triangularView<Eigen::Upper>() * x.topRightCorner(h, n - h).transpose();
  LowerOfUpperTimesTranspose(x.bottomRightCorner(n - h, n - h), p.bottomRightCorner(n - h, n - h));
}

}  // namespace

AdaptiveSfm::AdaptiveSfm(InputScaling scaling, int outputs, AsfmOptions options)
    : scaling_(std::move(scaling)), options_(options),
      grid_((CheckOptions(options), scaling_.dim()), options.fuzzy_sets) {
  if (outputs < 1) throw std::invalid_argument("AdaptiveSfm: need at least one output");
  if (scaling_.min.size() != scaling_.max.size() || scaling_.dim() < 1)
    throw std::invalid_argument("AdaptiveSfm: bad input scaling");
  centres_.resize(0, scaling_.dim());
  a_ = options_.affine_tail ? scaling_.dim() + 1 : 0;
  w_ = Eigen::MatrixXd::Zero(a_, outputs);
  p_ = options_.p_initial * Eigen::MatrixXd::Identity(a_, a_);
  win_x_.resize(options_.n_s, scaling_.dim());
  win_y_.resize(options_.n_s, outputs);
  win_e_.resize(options_.n_s, outputs);
  win_z_.resize(options_.n_s, a_ + 16);
  sq_error_sum_ = Eigen::VectorXd::Zero(outputs);
}

AdaptiveSfm::AdaptiveSfm(const RbfNetwork& model, AsfmOptions options,
                         const Eigen::Ref<const Eigen::MatrixXd>& window_x,
                         const Eigen::Ref<const Eigen::MatrixXd>& window_y)
    : AdaptiveSfm(model.scaling(), model.outputs(), WithS(options, model.fuzzy_sets())) {
  const int n = inputs(), s = options_.fuzzy_sets;
  std::vector<int> j(n);
  for (int l = 0; l < model.centres_count(); ++l) {
    for (int i = 0; i < n; ++i) {
      const double u = model.centres()(l, i) * (s - 1);
      j[i] = static_cast<int>(std::lround(u));
      if (std::abs(u - j[i]) > 1e-9 || j[i] < 0 || j[i] > s - 1)
        throw std::invalid_argument("AdaptiveSfm: the model's centres are not on the fuzzy lattice of s");
    }
    if (grid_.Find(j.data()) >= 0) throw std::invalid_argument("AdaptiveSfm: duplicate centre");
    grid_.Add(j.data());
  }
  centres_ = grid_.Centres();
  if (win_z_.cols() < a_ + centres()) win_z_.resize(options_.n_s, a_ + centres());
  w_.resize(a_ + centres(), outputs());
  w_.topRows(a_).setZero();
  w_.bottomRows(centres()) = model.weights();
  h_.assign(static_cast<size_t>(centres()), 0);  // "assigned at time 0": removable after N_d samples
  if (window_x.rows() > 0) {
    if (window_x.rows() != window_y.rows() || window_x.cols() != n || window_y.cols() != outputs())
      throw std::invalid_argument("AdaptiveSfm: window data of the wrong shape");
    if (!window_x.allFinite() || !window_y.allFinite())
      throw std::invalid_argument("AdaptiveSfm: non-finite window data");
    const Eigen::Index first = std::max<Eigen::Index>(0, window_x.rows() - options_.n_s);
    for (Eigen::Index r = first; r < window_x.rows(); ++r) {
      const Eigen::RowVectorXd xn = scaling_.Normalise(window_x.row(r));
      Eigen::VectorXd z;
      ActivationsNormalised(xn, z, d2_);
      const Eigen::RowVectorXd e = window_y.row(r) - z.transpose() * w_;
      Push(xn, window_y.row(r), e, z);
    }
    Resolve(/*keep_weights=*/true);
  } else {
    p_ = options_.p_initial * Eigen::MatrixXd::Identity(a_ + centres(), a_ + centres());
  }
}

void AdaptiveSfm::ActivationsNormalised(const Eigen::RowVectorXd& xn, Eigen::VectorXd& z,
                                        Eigen::ArrayXd& d2) const {
  d2.setZero(centres_.rows());
  for (Eigen::Index i = 0; i < centres_.cols(); ++i) d2 += (centres_.col(i).array() - xn[i]).square();
  z.resize(a_ + d2.size());
  if (a_ > 0) z[0] = 1.0, z.segment(1, a_ - 1) = xn.transpose();
  ThinPlateFromSquaredInto(d2, z.tail(d2.size()).array());
}

void AdaptiveSfm::Push(const Eigen::RowVectorXd& xn, const Eigen::RowVectorXd& y,
                       const Eigen::RowVectorXd& e, const Eigen::VectorXd& z) {
  win_x_.row(win_next_) = xn;
  win_y_.row(win_next_) = y;
  win_e_.row(win_next_) = e;
  win_z_.row(win_next_).head(a_ + centres()) = z.transpose();
  win_next_ = (win_next_ + 1) % options_.n_s;
  win_count_ = std::min(win_count_ + 1, options_.n_s);
}

void AdaptiveSfm::AddWindowColumn() {
  const Eigen::Index l = centres() - 1;  // the newest centre, already in centres_
  if (win_z_.cols() <= a_ + l) win_z_.conservativeResize(Eigen::NoChange, std::max<Eigen::Index>(16, 2 * win_z_.cols()));
  Eigen::ArrayXd d2 = Eigen::ArrayXd::Zero(win_count_);
  for (Eigen::Index i = 0; i < centres_.cols(); ++i)
    d2 += (win_x_.col(i).head(win_count_).array() - centres_(l, i)).square();
  win_z_.col(a_ + l).head(win_count_) = ThinPlateFromSquared(d2).matrix();
}

void AdaptiveSfm::RemoveWindowColumn(int l) {
  // Called after centres_ lost row l: columns l+1 .. centres() move down by one.
  for (Eigen::Index c = a_ + l; c < a_ + centres(); ++c) win_z_.col(c).head(win_count_) = win_z_.col(c + 1).head(win_count_);
}

void AdaptiveSfm::BoundP() {
  const double tr = p_.diagonal().sum();
  if (!(tr <= options_.p_trace_max)) {
    if (std::isfinite(tr) && tr > 0)
      p_.triangularView<Eigen::Lower>() *= options_.p_trace_max / tr;
    else
      Resolve(/*keep_weights=*/true);
  }
}

void AdaptiveSfm::Resolve(bool keep_weights) {
  const Eigen::Index l = a_ + centres(), m = outputs(), n = win_count_;
  if (l == 0) {
    w_.resize(0, m);
    p_.resize(0, 0);
    return;
  }
  // R is the window's design matrix, kept up to date by Push and the column updates (rows in ring
  // slot order: least squares does not depend on it). One Householder QR of [R Y; sqrt(eps) I 0]
  // gives both the weights (least squares over the window with a ridge of relative size
  // ridge_relative, negligible for a well-posed window and a safeguard for a rank-deficient one,
  // e.g. fewer samples than centres) and P = (R^T R + eps I)^-1 = Rf^-1 Rf^-T from its triangular
  // factor Rf. All work space is kept between calls.
  const auto r = win_z_.topLeftCorner(n, l);
  const double mean_diag = r.colwise().squaredNorm().mean();
  const double eps = std::max(options_.ridge_absolute, options_.ridge_relative * mean_diag);
  if (qr_work_.size() < (n + l) * (l + m)) qr_work_.resize((n + l) * (l + m), 1);
  Eigen::Map<Eigen::MatrixXd> a(qr_work_.data(), n + l, l + m);
  a.topLeftCorner(n, l) = r;
  a.topRightCorner(n, m) = win_y_.topRows(n);
  a.bottomRows(l).setZero();
  a.bottomLeftCorner(l, l).diagonal().setConstant(std::sqrt(eps));
  // Eigen's blocked Householder QR, the routine behind Eigen::HouseholderQR, called directly for
  // its block size: HouseholderQR fixes 48, which for a (N_s + L) x L matrix with L ~ 100 leaves
  // most of the work in the unblocked panels; 16 measured 15 % faster per re-solve (and the QR is
  // 80 % of a re-solve). Same arithmetic, a different blocking: the factor agrees to rounding.
  hcoeffs_.resize(std::min(n + l, l + m));
  qr_temp_.resize(l + m);
  Eigen::internal::householder_qr_inplace_blocked<Eigen::Map<Eigen::MatrixXd>, Eigen::VectorXd>::run(
      a, hcoeffs_, 16, qr_temp_.data());
  const auto rf = a.topLeftCorner(l, l).triangularView<Eigen::Upper>();
  if (!keep_weights || w_.rows() != l) w_ = rf.solve(a.topRightCorner(l, m));
  if (rinv_work_.size() < l * l) rinv_work_.resize(l * l, 1);
  Eigen::Map<Eigen::MatrixXd> rinv(rinv_work_.data(), l, l);
  InvertUpperTriangular(a.topLeftCorner(l, l), rinv);
  // Only the lower triangle of P is kept (and used).
  p_.resize(l, l);
  p_.triangularView<Eigen::StrictlyUpper>().setZero();
  LowerOfUpperTimesTranspose(rinv, p_);
  const double tr = p_.diagonal().sum();
  if (tr > options_.p_trace_max) p_.triangularView<Eigen::Lower>() *= options_.p_trace_max / tr;
}

AsfmStep AdaptiveSfm::Update(const Eigen::Ref<const Eigen::RowVectorXd>& x,
                             const Eigen::Ref<const Eigen::RowVectorXd>& y) {
  if (x.size() != inputs() || y.size() != outputs())
    throw std::invalid_argument("AdaptiveSfm::Update: sample of the wrong width");
  AsfmStep step;
  if (!x.allFinite() || !y.allFinite()) {
    step.rejected = true;
    step.prediction = Eigen::RowVectorXd::Constant(outputs(), std::numeric_limits<double>::quiet_NaN());
    step.error = step.prediction;
    return step;
  }
  ++k_;
  xn_.resize(inputs());
  for (int i = 0; i < inputs(); ++i) xn_[i] = (x[i] - scaling_.min[i]) / scaling_.Scale(i);  // as Normalise
  const Eigen::RowVectorXd& xn = xn_;
  ActivationsNormalised(xn, z_, d2_);
  step.prediction = z_.transpose() * w_;
  step.error = y - step.prediction;
  Push(xn, y, step.error, z_);
  sq_error_sum_ += step.error.transpose().array().square().matrix();

  // Structure: add (eqs. 143-148).
  const auto [l0, rd] = grid_.FindNearest(xn.data());
  step.rd = rd;
  if (l0 < 0 || rd > 1) {
    std::vector<int> j(inputs());
    grid_.NearestCell(xn.data(), j.data());
    const int existing = grid_.Find(j.data());
    if (existing >= 0) {
      h_[existing] = k_;  // outside the box: the boundary subspace is already a centre
    } else {
      grid_.Add(j.data());
      centres_.conservativeResize(centres_.rows() + 1, Eigen::NoChange);
      for (int i = 0; i < inputs(); ++i) centres_(centres_.rows() - 1, i) = j[i] * grid_.partition().width();
      h_.push_back(k_);
      AddWindowColumn();
      step.added = true;
    }
  } else {
    h_[l0] = k_;
  }
  // Removal (eq. 149, argmin per ERRATA F3).
  if (!h_.empty()) {
    const auto it = std::min_element(h_.begin(), h_.end());
    if (*it <= k_ - options_.n_d) {
      const int lr = static_cast<int>(it - h_.begin());
      grid_.Remove(lr);
      h_.erase(it);
      const Eigen::Index rows = centres_.rows();
      if (lr < rows - 1)
        centres_.middleRows(lr, rows - 1 - lr) = centres_.bottomRows(rows - 1 - lr).eval();
      centres_.conservativeResize(rows - 1, Eigen::NoChange);
      RemoveWindowColumn(lr);
      step.removed = true;
    }
  }
  if (step.added || step.removed) {
    ++structural_changes_;
    Resolve(/*keep_weights=*/false);
    return step;
  }

  // RLS with exponential forgetting (eqs. 153-155), P symmetric (lower triangle).
  pz_.noalias() = p_.selfadjointView<Eigen::Lower>() * z_;
  const double denom = options_.lambda + z_.dot(pz_);
  if (!(denom > 0) || !std::isfinite(denom)) {
    ++p_resets_;
    Resolve(/*keep_weights=*/false);
    return step;
  }
  w_.noalias() += (pz_ / denom) * step.error;
  p_.selfadjointView<Eigen::Lower>().rankUpdate(pz_, -1.0 / denom);
  if (options_.lambda != 1.0) p_.triangularView<Eigen::Lower>() *= 1.0 / options_.lambda;
  BoundP();
  if (!w_.allFinite()) {
    ++p_resets_;
    Resolve(/*keep_weights=*/false);
  }
  return step;
}

Eigen::RowVectorXd AdaptiveSfm::Predict(const Eigen::Ref<const Eigen::RowVectorXd>& x) const {
  if (x.size() != inputs()) throw std::invalid_argument("AdaptiveSfm::Predict: wrong input width");
  Eigen::VectorXd z;
  Eigen::ArrayXd d2;
  ActivationsNormalised(scaling_.Normalise(x), z, d2);
  return z.transpose() * w_;
}

Eigen::VectorXd AdaptiveSfm::running_rmse() const {
  if (win_count_ == 0) return Eigen::VectorXd::Constant(outputs(), std::numeric_limits<double>::quiet_NaN());
  return (win_e_.topRows(win_count_).colwise().squaredNorm().transpose() / win_count_).cwiseSqrt();
}

Eigen::VectorXd AdaptiveSfm::cumulative_rmse() const {
  if (k_ == 0) return Eigen::VectorXd::Constant(outputs(), std::numeric_limits<double>::quiet_NaN());
  return (sq_error_sum_ / static_cast<double>(k_)).cwiseSqrt();
}

Eigen::MatrixXd AdaptiveSfm::p() const {
  Eigen::MatrixXd full = p_.selfadjointView<Eigen::Lower>();
  return full;
}

RbfNetwork AdaptiveSfm::Model() const {
  return RbfNetwork(scaling_, centres_, weights(), options_.fuzzy_sets);
}

}  // namespace cicada::numerics
