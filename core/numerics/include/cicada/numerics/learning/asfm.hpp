// Adaptive symmetric fuzzy means (ASFM, thesis section 6.2, eqs. 137-155): an RBF network
// (rbf_network.hpp) whose hidden layer and weights follow a stream of samples.
//
// At sample k (counted from 1), with the input normalised by the fixed scaling of the model:
//  1. a-priori prediction y_hat = z^T W with the current model (its error feeds the statistics);
//  2. nearest selected subspace l0 and its rd (eqs. 143-144); when rd > 1 (or there is no centre)
//     the subspace nearest to x (eq. 145) becomes a new centre with h = k (eqs. 146-147),
//     otherwise h^{l0} = k (eq. 148). Outside the unit box the nearest subspace may already be a
//     centre and still not cover x: it is then assigned, not duplicated;
//  3. removal (eq. 149 with ERRATA F3): l_r = argmin_l h^l, the centre unassigned for longest; it
//     is removed when h^{l_r} <= k - N_d. At most one removal per sample, as printed;
//  4. after a structural change, W = least squares over the moving window of the last N_s samples
//     (eqs. 150-151) and P = (R^T R + eps I)^{-1} (eq. 152), both from one Householder QR of
//     [R Y; sqrt(eps) I 0] (a tiny ridge eps, see AsfmOptions; never an explicit (R^T R)^-1);
//     otherwise RLS with forgetting factor lambda (eqs. 153-155), one P shared by all outputs.
//     The window's design matrix R is kept up to date sample by sample (a sample's row is the z it
//     was predicted with; a new centre gets its column from the stored window inputs, a removed one
//     loses its column), so a re-solve evaluates no activation; its work space is kept.
//
// Numerical guards: P is stored and updated as a symmetric matrix (lower triangle, symmetric rank-1
// update: symmetric by construction); its trace is bounded by p_trace_max (scaled down when
// exceeded, which bounds the growth lambda^-k under poor excitation); a non-positive or non-finite
// RLS denominator re-initialises P from the window; non-finite samples are rejected untouched.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "cicada/numerics/learning/fuzzy_means.hpp"
#include "cicada/numerics/learning/rbf_network.hpp"

namespace cicada::numerics {

// Defaults of Table 16 (NARX application); Table 20 (CSTR) uses N_s = 50, lambda = 0.91, s = 20.
struct AsfmOptions {
  int fuzzy_sets = 14;       // s: fuzzy sets per input (ERRATA F4)
  int64_t n_d = 1000;        // remove a centre unassigned for N_d samples (>= 1)
  int n_s = 200;             // moving window of samples kept for re-solving (>= 1)
  double lambda = 1.0;       // RLS forgetting factor, in (0, 1]
  // eps of P = (R^T R + eps I)^-1: ridge_relative * mean(diag R^T R), at least ridge_absolute.
  double ridge_relative = 1e-9;
  double ridge_absolute = 1e-12;
  double p_trace_max = 1e8;  // bound on trace(P)
  // P when starting from a trained model without window data: p_initial * I.
  double p_initial = 1e4;
  // An affine tail (docs/fuzzy-means.md, "Affine tail"): y = sum_l w_l phi_l(xn) + b_0 + sum_i b_i xn_i,
  // the N + 1 tail weights fitted with the centre weights by the same window least squares and
  // RLS (they are N + 1 more columns of the regressor, [1, xn], never removed). Off: eq. (4).
  bool affine_tail = false;
};

struct AsfmStep {
  Eigen::RowVectorXd prediction;  // a-priori, before this sample changed the model
  Eigen::RowVectorXd error;       // y - prediction
  bool added = false, removed = false;
  bool rejected = false;          // non-finite sample: nothing changed
  double rd = 0;                  // rd of the nearest centre before any addition (inf if none)
};

class AdaptiveSfm {
 public:
  // Empty network over the input box [input_min, input_max] (the universe of discourse).
  AdaptiveSfm(InputScaling scaling, int outputs, AsfmOptions options);
  // Starts from a trained network: its scaling, centres and weights (and its s when it has one,
  // which then overrides options.fuzzy_sets). The centres must be lattice points of that
  // partition (as SFM produces); otherwise std::invalid_argument. Optional window data (rows = samples, the newest
  // last; the last N_s are kept) initialise the window and P = (R^T R + eps I)^-1; the trained
  // weights are kept. Without data P = p_initial * I.
  AdaptiveSfm(const RbfNetwork& model, AsfmOptions options,
              const Eigen::Ref<const Eigen::MatrixXd>& window_x = Eigen::MatrixXd(),
              const Eigen::Ref<const Eigen::MatrixXd>& window_y = Eigen::MatrixXd());

  // One sample (raw units). Throws std::invalid_argument on a width mismatch.
  AsfmStep Update(const Eigen::Ref<const Eigen::RowVectorXd>& x,
                  const Eigen::Ref<const Eigen::RowVectorXd>& y);
  Eigen::RowVectorXd Predict(const Eigen::Ref<const Eigen::RowVectorXd>& x) const;

  int centres() const { return static_cast<int>(centres_.rows()); }
  int inputs() const { return scaling_.dim(); }
  int outputs() const { return static_cast<int>(w_.cols()); }
  int64_t samples() const { return k_; }
  const AsfmOptions& options() const { return options_; }
  // The network as it stands: normalised centres (L x N), weights (L x M), the input scaling. For
  // evaluating without a copy (rbf_evaluate.hpp); Model() makes a copy.
  const Eigen::MatrixXd& centres_normalised() const { return centres_; }
  // Centre weights (L x M) and the affine tail (N + 1 x M: b_0 first, then per input; 0 rows when
  // affine_tail is off). Model() keeps the centres only: a snapshot has no tail.
  Eigen::Block<const Eigen::MatrixXd> weights() const { return w_.bottomRows(centres()); }
  Eigen::Block<const Eigen::MatrixXd> tail() const { return w_.topRows(a_); }
  const InputScaling& scaling() const { return scaling_; }
  // Running a-priori prediction error, per output: RMSE over the samples in the window (the last
  // N_s) and over every sample since the start.
  Eigen::VectorXd running_rmse() const;
  Eigen::VectorXd cumulative_rmse() const;
  int64_t structural_changes() const { return structural_changes_; }
  int64_t p_resets() const { return p_resets_; }
  // Activation history h (eq. 147-148) per centre, and the covariance-like matrix P (full; with the
  // affine tail its first N + 1 rows and columns are the tail's).
  const std::vector<int64_t>& activation_history() const { return h_; }
  Eigen::MatrixXd p() const;
  // Snapshot as a plain network (e.g. to save as JSON).
  RbfNetwork Model() const;

 private:
  void Resolve(bool keep_weights);  // LS over the window (eqs. 150-152)
  void ActivationsNormalised(const Eigen::RowVectorXd& xn, Eigen::VectorXd& z, Eigen::ArrayXd& d2) const;
  // Stores a sample in the window; z = its activations against the current centres.
  void Push(const Eigen::RowVectorXd& xn, const Eigen::RowVectorXd& y, const Eigen::RowVectorXd& e,
            const Eigen::VectorXd& z);
  void AddWindowColumn();        // column of the newest centre, from the stored window inputs
  void RemoveWindowColumn(int l);
  void BoundP();

  InputScaling scaling_;
  AsfmOptions options_;
  CentreGrid grid_;
  bool lattice_centres_ = true;  // every centre is a lattice point of the partition
  Eigen::MatrixXd centres_;      // L x N, normalised; column-major: one input's coordinates contiguous
  int a_ = 0;                    // tail columns: N + 1 with affine_tail, else 0
  Eigen::MatrixXd w_;            // (a_ + L) x M: the tail's rows first, then the centres'
  Eigen::MatrixXd p_;            // L x L, lower triangle authoritative
  std::vector<int64_t> h_;
  int64_t k_ = 0;
  // Ring buffer of the last N_s samples: normalised inputs, outputs, a-priori errors, and the
  // window's design matrix R (N_s x capacity; the first a_ + centres() columns are current: the
  // tail's [1, xn], then one per centre).
  Eigen::MatrixXd win_x_, win_y_, win_e_, win_z_;
  int win_count_ = 0, win_next_ = 0;
  Eigen::MatrixXd qr_work_, rinv_work_;  // work space of Resolve, kept between calls
  Eigen::VectorXd hcoeffs_, qr_temp_;
  Eigen::VectorXd sq_error_sum_;  // since the start
  int64_t structural_changes_ = 0, p_resets_ = 0;
  // Work space of Update.
  Eigen::RowVectorXd xn_;
  Eigen::VectorXd z_, pz_;
  Eigen::ArrayXd d2_;
};

}  // namespace cicada::numerics
