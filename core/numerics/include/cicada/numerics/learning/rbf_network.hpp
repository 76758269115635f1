// Radial basis function network of thesis section 2.2.1 (eqs. 1-4), the model that symmetric
// fuzzy means (fuzzy_means.hpp) trains offline and ASFM (asfm.hpp) adapts online.
//
//   y_hat_j(x) = sum_l w_{l,j} phi(mu_l(x)),   phi(mu) = mu^2 log(mu + 1)        (eqs. 1, 4)
//   mu_l(x)    = || xn - c_l ||_2,             xn_i = (x_i - min_i) / (max_i - min_i)  (eq. 2)
//
// Reading of the thesis (docs/fuzzy-means.md): mu is the plain Euclidean distance of eq. (2)
// (component index restored, ERRATA F1) between the *normalised* input and the centre. The
// "modified thin plate spline" of eq. (1) has no width parameter: the fuzzy-set width only
// decides where centres go (eq. 12), never the activation. Centres live in the normalised unit
// box [0, 1]^N, where the fuzzy partition of eq. (6) is defined. Inputs outside the training
// range normalise outside [0, 1] and are extrapolated, not clamped.
//
// There is no bias term (eq. 4 has none). One weight column per output.
#pragma once

#include <string>

#include <Eigen/Core>

namespace cicada::numerics {

// phi(mu) = mu^2 log(1 + mu) (eq. 1), computed with log1p. phi(0) = 0, phi >= 0, increasing.
double ThinPlateActivation(double mu);
// The same on a vector of squared distances mu^2 (vectorised; equal to ThinPlateActivation up to
// rounding in the last bits). Every activation of RbfNetwork, ASFM and SFM goes through it.
Eigen::ArrayXd ThinPlateFromSquared(const Eigen::Ref<const Eigen::ArrayXd>& d2);
// The same into caller-owned storage of d2's size, without temporaries. For an output that starts
// on a 16-byte boundary (any Eigen-allocated vector) the values are bit-identical to the above.
void ThinPlateFromSquaredInto(const Eigen::Ref<const Eigen::ArrayXd>& d2, Eigen::Ref<Eigen::ArrayXd> out);

// Min/max scaling of each input to [0, 1] (the universe of discourse of eq. 6). An input whose
// range is empty (max == min) maps to 0 for every value equal to min (scale 1).
struct InputScaling {
  Eigen::VectorXd min, max;

  static InputScaling FromData(const Eigen::Ref<const Eigen::MatrixXd>& x);  // rows = samples
  int dim() const { return static_cast<int>(min.size()); }
  // Row vector in, row vector out.
  Eigen::RowVectorXd Normalise(const Eigen::Ref<const Eigen::RowVectorXd>& x) const;
  Eigen::MatrixXd NormaliseRows(const Eigen::Ref<const Eigen::MatrixXd>& x) const;
  double Scale(int i) const;  // max_i - min_i, or 1 when that is not positive
};

class RbfNetwork {
 public:
  // Row-major so that a centre (a row) is contiguous.
  using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  RbfNetwork() = default;
  // centres: L x N in normalised coordinates; weights: L x M. s = number of fuzzy sets per input
  // the centres were selected with (0 = unknown / not from a fuzzy partition). Throws
  // std::invalid_argument on inconsistent sizes.
  RbfNetwork(InputScaling scaling, Matrix centres, Eigen::MatrixXd weights, int s = 0);

  int inputs() const { return scaling_.dim(); }
  int outputs() const { return static_cast<int>(weights_.cols()); }
  int centres_count() const { return static_cast<int>(centres_.rows()); }
  int fuzzy_sets() const { return s_; }
  const InputScaling& scaling() const { return scaling_; }
  const Matrix& centres() const { return centres_; }
  const Eigen::MatrixXd& weights() const { return weights_; }
  void set_weights(Eigen::MatrixXd w);  // same shape as weights()

  // Hidden-layer responses z (eq. 3) of one raw (unnormalised) input.
  Eigen::RowVectorXd Activations(const Eigen::Ref<const Eigen::RowVectorXd>& x) const;
  // Predicted outputs (M) of one raw input.
  Eigen::RowVectorXd Predict(const Eigen::Ref<const Eigen::RowVectorXd>& x) const;
  // K raw inputs (rows) -> K x M predictions.
  Eigen::MatrixXd PredictBatch(const Eigen::Ref<const Eigen::MatrixXd>& x) const;

  // Serialisation: {"format":"cicada.rbf","version":1,"activation":"thin_plate_log1p",
  // "fuzzy_sets":s,"input_min":[..],"input_max":[..],"centres":[[..],..],"weights":[[..],..]}.
  // Doubles are written in shortest round-trip form, so Load(Save(m)) predicts bit-identically.
  std::string ToJson(int indent = -1) const;
  static RbfNetwork FromJson(const std::string& text);  // throws std::invalid_argument
  void Save(const std::string& path) const;              // throws std::runtime_error on I/O
  static RbfNetwork Load(const std::string& path);

 private:
  InputScaling scaling_;
  Matrix centres_;            // L x N, normalised
  Eigen::MatrixXd weights_;   // L x M
  int s_ = 0;
};

// Z (K x L): activations of K already-normalised inputs (rows of xn) against the centres.
Eigen::MatrixXd ActivationMatrix(const Eigen::Ref<const Eigen::MatrixXd>& xn,
                                 const RbfNetwork::Matrix& centres);
// The same into caller-owned storage of K x L (no allocation of Z; bit-identical values), so that
// a caller building many design matrices can reuse one buffer. Throws std::invalid_argument on a
// shape mismatch.
void ActivationMatrixInto(const Eigen::Ref<const Eigen::MatrixXd>& xn, const RbfNetwork::Matrix& centres,
                          Eigen::Ref<Eigen::MatrixXd> z);

}  // namespace cicada::numerics
