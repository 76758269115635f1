// Symmetric fuzzy means (SFM, thesis section 2.2.2, eqs. 6-12): centre selection for the RBF
// network of rbf_network.hpp in one deterministic pass, least-squares weights, and model selection
// by exhaustive search of the number of fuzzy sets s on a validation split (section 5.1.3.2).
//
// The partition (eqs. 6-8): every normalised input xn_i in [0, 1] carries s triangular fuzzy sets
// with centres a_j = j * da, j = 0..s-1, and the common half-width da = 1 / (s - 1), so that
// neighbouring sets cross at membership 1/2. s is the number of sets *per input* (ERRATA F4):
// there are s^N subspaces (eq. 9), each a lattice point a = da * (j_1, ..., j_N).
//
// Distance of eq. (12): rd(a, x) = ||a - xn|| / (da sqrt(N)). A sample x is *covered* by a selected
// subspace a when rd(a, x) <= 1 (the hypersphere membership of eq. 11 is then >= 0).
//
// Selection, one pass in data order: for each training sample, if no subspace selected so far
// covers it, select the subspace nearest to it (eq. 137/145: per input the fuzzy set of maximum
// membership, i.e. j_i = round(xn_i / da)), which always covers it (rd <= 1/2 inside [0, 1]^N).
// The selected subspaces' centres become the RBF centres, in selection order. The coverage test is
// answered from a hash of the selected index tuples (CentreGrid below), so a pass costs about
// O(K * min(L, cells within rd <= 1)) instead of O(K * L); the answer, and therefore the centres,
// are exactly those of the plain scan.
#pragma once

#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "cicada/numerics/learning/rbf_network.hpp"

namespace cicada::numerics {

// The symmetric partition of eqs. (6)-(8) on [0, 1]^N.
struct FuzzyPartition {
  int s = 2;  // fuzzy sets per input, >= 2
  double width() const { return 1.0 / (s - 1); }          // da
  double centre(int j) const { return j * width(); }      // a_j
  // Membership of eq. (8) of xn in set j.
  double Membership(int j, double xn) const;
  // argmax_j of eq. (8) (the nearest set centre), clamped to [0, s-1] for xn outside [0, 1].
  int Nearest(double xn) const;
};

// rd of eq. (12) between a lattice centre c (normalised coordinates) and a normalised input.
double RelativeDistance(const Eigen::Ref<const Eigen::RowVectorXd>& centre,
                        const Eigen::Ref<const Eigen::RowVectorXd>& xn, int s);

// The selected subspaces of one partition, with fast "is x covered?" and "which selected subspace
// is nearest?" queries. Index tuples are packed into one 64-bit key (j_1 + s j_2 + s^2 j_3 ...);
// when s^N does not fit in 63 bits every query falls back to a scan of the centres.
class CentreGrid {
 public:
  CentreGrid(int inputs, int s);

  int inputs() const { return n_; }
  int s() const { return partition_.s; }
  int size() const { return static_cast<int>(indices_.size()) / n_; }
  const FuzzyPartition& partition() const { return partition_; }

  // Index tuple of the subspace nearest to xn (eq. 137).
  void NearestCell(const double* xn, int* j) const;
  // Slot of the selected subspace with this index tuple, or -1.
  int Find(const int* j) const;
  // Appends the subspace j (must not be selected yet); returns its slot.
  int Add(const int* j);
  // Removes slot l; slots above l move down by one (the order of the centres is kept).
  void Remove(int l);

  // Slot of some selected subspace that covers xn (rd <= 1), or -1 when none does.
  int FindCovering(const double* xn) const;
  // Slot of the selected subspace of minimum rd (eq. 143-144) and that rd; (-1, inf) when empty.
  std::pair<int, double> FindNearest(const double* xn) const;

  // Centres in normalised coordinates, one row per slot.
  RbfNetwork::Matrix Centres() const;
  const std::vector<int>& index_tuple_storage() const { return indices_; }  // size() * inputs()

 private:
  uint64_t Key(const int* j) const;
  double Rd2Grid(const double* u, const int* j) const;  // sum (j_i - u_i)^2, grid units
  int ScanCovering(const double* u) const;
  template <typename Visit>
  bool VisitBall(const double* u, double radius2, Visit&& visit) const;  // false = stopped early

  int n_;
  FuzzyPartition partition_;
  bool packable_;
  std::vector<uint64_t> powers_;
  std::vector<int> indices_;                // size() * n_ index tuples, slot order
  std::unordered_map<uint64_t, int> slot_;  // key -> slot (packable only)
};

// One SFM pass over normalised training inputs (rows, expected in [0, 1]^N). Returns the centres
// (normalised coordinates) in selection order.
RbfNetwork::Matrix SelectCentres(const Eigen::Ref<const Eigen::MatrixXd>& xn, int s);

enum class LeastSquaresSolver {
  // The default. When Z has at least as many rows as columns: the normal equations by Cholesky
  // (Z^T Z from one symmetric rank-K update, half the flops of a QR), followed by iterative
  // refinement r = Y - Z W, W += (Z^T Z)^-1 Z^T r until the corrections stop shrinking. Accepted
  // when the Cholesky factor's diagonal spans less than 1e10 (as for TallSkinnyQr) and the
  // refinement contracted down to the rounding floor of a QR solution (a last correction below
  // 256 u span ||W||, u the unit round-off); the weights then agree with a Householder QR's to
  // rounding (the QR variants differ from each other by as much). Otherwise TallSkinnyQr.
  Auto,
  // Tall-skinny Householder QR (row blocks of max(512, 4L) rows, then the stacked factors;
  // backward stable), accepted when Z has at least as many rows as columns and the triangular
  // factor's diagonal spans less than 1e10 (min |r_ii| > 1e-10 max |r_ii|); otherwise the
  // complete orthogonal decomposition. The default before 2026-12-16.
  TallSkinnyQr,
  ColPivHouseholderQr,          // rank-revealing QR (Eigen::ColPivHouseholderQR): basic solution
  CompleteOrthogonalDecomposition,  // minimum-norm solution when Z is rank deficient
  HouseholderQr,                // blocked QR without pivoting: fastest, assumes full column rank
};

// argmin_W ||Z W - Y||_F, never through (Z^T Z)^-1 (eq. 5 is the normal-equations form).
Eigen::MatrixXd SolveLeastSquares(const Eigen::Ref<const Eigen::MatrixXd>& z,
                                  const Eigen::Ref<const Eigen::MatrixXd>& y,
                                  LeastSquaresSolver solver);

struct SfmOptions {
  int fuzzy_sets = 10;  // s, >= 2
  LeastSquaresSolver solver = LeastSquaresSolver::Auto;
};

// Trains a network on (x, y) (rows = samples): centres by SelectCentres on x normalised with
// `scaling`, weights by least squares. Throws std::invalid_argument on bad sizes or non-finite data.
RbfNetwork TrainSfm(const Eigen::Ref<const Eigen::MatrixXd>& x,
                    const Eigen::Ref<const Eigen::MatrixXd>& y, const InputScaling& scaling,
                    const SfmOptions& options);
// Same, with the scaling taken from x's per-input min/max.
RbfNetwork TrainSfm(const Eigen::Ref<const Eigen::MatrixXd>& x,
                    const Eigen::Ref<const Eigen::MatrixXd>& y, const SfmOptions& options);

// Per-output errors of predictions against targets (MAE with 1/K, ERRATA F2).
struct ErrorStats {
  Eigen::VectorXd mae, rmse;
  int samples = 0;
};
ErrorStats ComputeErrors(const Eigen::Ref<const Eigen::MatrixXd>& prediction,
                         const Eigen::Ref<const Eigen::MatrixXd>& target);

// How the samples are split into train / validation / test.
enum class SplitMode {
  Contiguous,  // first block train, next validation, last test (data order kept)
  Shuffled,    // a seeded Fisher-Yates permutation (std::mt19937_64, portable bounded draws),
               // then blocks; each block is sorted back into data order
};

struct DataSplit {
  std::vector<int> train, validation, test;  // sample indices
};
// Sizes: train = floor(n * train_fraction), validation = floor(n * validation_fraction), test =
// the rest. Throws std::invalid_argument unless train and validation are non-empty.
DataSplit SplitData(int n, double train_fraction, double validation_fraction, SplitMode mode,
                    uint64_t seed);

enum class SelectionMetric { Rmse, Mae };

struct SelectionOptions {
  int s_min = 4, s_max = 50;  // exhaustive search range (section 5.1.3.2)
  double train_fraction = 0.5, validation_fraction = 0.25;  // test = the rest (0.25)
  SplitMode split = SplitMode::Shuffled;
  uint64_t seed = 0;
  SelectionMetric metric = SelectionMetric::Rmse;
  LeastSquaresSolver solver = LeastSquaresSolver::Auto;
  // Candidates s are trained on this many threads (interleaved, results placed by s, so the
  // outcome does not depend on it). 1 = the calling thread only.
  int threads = 1;
  // Scaling from the training block (default) or from all samples.
  bool scaling_from_all_samples = false;
};

struct SelectionPoint {
  int s = 0;
  int centres = 0;
  // The score that is minimised: mean over outputs of (validation metric / training-target range);
  // for one output it ranks exactly like the validation RMSE (or MAE). +inf if training failed.
  double criterion = 0;
  Eigen::VectorXd validation_rmse, validation_mae;  // per output, in output units
};

struct SelectionResult {
  RbfNetwork model;  // the network of best_s, trained on the training block
  int best_s = 0;    // smallest s among those of minimum criterion
  std::vector<SelectionPoint> curve;  // one point per s, ascending
  ErrorStats validation, test;        // of `model`; test is empty when the test block is
  DataSplit split;
};

// The full procedure of section 5.1.3.2: split, train every s in [s_min, s_max] on the training
// block, pick the best on the validation block, report its test errors.
SelectionResult SelectSfmModel(const Eigen::Ref<const Eigen::MatrixXd>& x,
                               const Eigen::Ref<const Eigen::MatrixXd>& y,
                               const SelectionOptions& options);

}  // namespace cicada::numerics
