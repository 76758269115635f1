#include "cicada/numerics/learning/rbf_network.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <nlohmann/json.hpp>

namespace cicada::numerics {

double ThinPlateActivation(double mu) { return mu * mu * std::log1p(mu); }

void ThinPlateFromSquaredInto(const Eigen::Ref<const Eigen::ArrayXd>& d2, Eigen::Ref<Eigen::ArrayXd> out) {
  // Vectorised: mu^2 log(1 + mu) with Eigen's packet log. For mu below ~1e-8, log(1 + mu) loses
  // relative accuracy, but phi is then below 1e-24 and the absolute error is below 1e-40.
  if (out.size() != d2.size()) throw std::invalid_argument("ThinPlateFromSquared: size mismatch");
  out = d2 * (d2.sqrt() + 1.0).log();
}

Eigen::ArrayXd ThinPlateFromSquared(const Eigen::Ref<const Eigen::ArrayXd>& d2) {
  Eigen::ArrayXd out(d2.size());
  ThinPlateFromSquaredInto(d2, out);
  return out;
}

InputScaling InputScaling::FromData(const Eigen::Ref<const Eigen::MatrixXd>& x) {
  if (x.rows() == 0 || x.cols() == 0) throw std::invalid_argument("InputScaling: empty data");
  if (!x.allFinite()) throw std::invalid_argument("InputScaling: non-finite input");
  InputScaling s;
  s.min = x.colwise().minCoeff().transpose();
  s.max = x.colwise().maxCoeff().transpose();
  return s;
}

double InputScaling::Scale(int i) const {
  const double d = max[i] - min[i];
  return d > 0 ? d : 1.0;
}

Eigen::RowVectorXd InputScaling::Normalise(const Eigen::Ref<const Eigen::RowVectorXd>& x) const {
  Eigen::RowVectorXd out(x.size());
  for (int i = 0; i < x.size(); ++i) out[i] = (x[i] - min[i]) / Scale(i);
  return out;
}

Eigen::MatrixXd InputScaling::NormaliseRows(const Eigen::Ref<const Eigen::MatrixXd>& x) const {
  if (x.cols() != dim()) throw std::invalid_argument("InputScaling: input width mismatch");
  Eigen::MatrixXd out(x.rows(), x.cols());
  for (int i = 0; i < x.cols(); ++i) out.col(i) = (x.col(i).array() - min[i]) / Scale(i);
  return out;
}

RbfNetwork::RbfNetwork(InputScaling scaling, Matrix centres, Eigen::MatrixXd weights, int s)
    : scaling_(std::move(scaling)), centres_(std::move(centres)), weights_(std::move(weights)),
      s_(s) {
  if (scaling_.min.size() != scaling_.max.size())
    throw std::invalid_argument("RbfNetwork: input_min and input_max differ in length");
  if (centres_.cols() != scaling_.dim() && centres_.rows() > 0)
    throw std::invalid_argument("RbfNetwork: centre width differs from the number of inputs");
  if (centres_.rows() == 0) centres_.resize(0, scaling_.dim());
  if (weights_.rows() != centres_.rows())
    throw std::invalid_argument("RbfNetwork: one weight row per centre expected");
  if (s_ < 0) throw std::invalid_argument("RbfNetwork: negative fuzzy set count");
}

void RbfNetwork::set_weights(Eigen::MatrixXd w) {
  if (w.rows() != weights_.rows() || w.cols() != weights_.cols())
    throw std::invalid_argument("RbfNetwork::set_weights: shape mismatch");
  weights_ = std::move(w);
}

void ActivationMatrixInto(const Eigen::Ref<const Eigen::MatrixXd>& xn, const RbfNetwork::Matrix& centres,
                          Eigen::Ref<Eigen::MatrixXd> z) {
  const Eigen::Index k = xn.rows(), l = centres.rows(), n = centres.cols();
  if (l > 0 && xn.cols() != n) throw std::invalid_argument("ActivationMatrix: width mismatch");
  if (z.rows() != k || z.cols() != l) throw std::invalid_argument("ActivationMatrix: output of the wrong shape");
  // Through an aligned buffer, so that every column is evaluated exactly as ThinPlateFromSquared
  // would (Eigen's packet/scalar split follows the destination's alignment), without allocating.
  Eigen::ArrayXd d2(k), phi(k);
  for (Eigen::Index c = 0; c < l; ++c) {
    // Squared distance summed input by input (the order of ThinPlateActivations below).
    d2.setZero();
    for (Eigen::Index i = 0; i < n; ++i) d2 += (xn.col(i).array() - centres(c, i)).square();
    ThinPlateFromSquaredInto(d2, phi);
    z.col(c) = phi.matrix();
  }
}

Eigen::MatrixXd ActivationMatrix(const Eigen::Ref<const Eigen::MatrixXd>& xn,
                                 const RbfNetwork::Matrix& centres) {
  Eigen::MatrixXd z(xn.rows(), centres.rows());
  ActivationMatrixInto(xn, centres, z);
  return z;
}

Eigen::RowVectorXd RbfNetwork::Activations(const Eigen::Ref<const Eigen::RowVectorXd>& x) const {
  if (x.size() != inputs()) throw std::invalid_argument("RbfNetwork: input width mismatch");
  const Eigen::RowVectorXd xn = scaling_.Normalise(x);
  Eigen::ArrayXd d2 = Eigen::ArrayXd::Zero(centres_.rows());
  for (Eigen::Index i = 0; i < centres_.cols(); ++i)
    d2 += (centres_.col(i).array() - xn[i]).square();
  return ThinPlateFromSquared(d2).transpose();
}

Eigen::RowVectorXd RbfNetwork::Predict(const Eigen::Ref<const Eigen::RowVectorXd>& x) const {
  return Activations(x) * weights_;
}

Eigen::MatrixXd RbfNetwork::PredictBatch(const Eigen::Ref<const Eigen::MatrixXd>& x) const {
  return ActivationMatrix(scaling_.NormaliseRows(x), centres_) * weights_;
}

namespace {

using nlohmann::json;

json VectorToJson(const Eigen::VectorXd& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

template <typename M>
json MatrixToJson(const M& m) {
  json a = json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    json row = json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    a.push_back(std::move(row));
  }
  return a;
}

Eigen::VectorXd VectorFromJson(const json& a, const char* what) {
  if (!a.is_array()) throw std::invalid_argument(std::string("RbfNetwork JSON: ") + what + " is not an array");
  Eigen::VectorXd v(a.size());
  for (size_t i = 0; i < a.size(); ++i) {
    if (!a[i].is_number()) throw std::invalid_argument(std::string("RbfNetwork JSON: ") + what + " holds a non-number");
    v[static_cast<Eigen::Index>(i)] = a[i].get<double>();
  }
  return v;
}

template <typename M>
M MatrixFromJson(const json& a, Eigen::Index cols, const char* what) {
  if (!a.is_array()) throw std::invalid_argument(std::string("RbfNetwork JSON: ") + what + " is not an array");
  // Every row's length is checked before the matrix is allocated: a width the file does not
  // hold ("outputs": 2147483647) is refused, not allocated.
  for (size_t r = 0; r < a.size(); ++r)
    if (!a[r].is_array() || static_cast<Eigen::Index>(a[r].size()) != cols)
      throw std::invalid_argument(std::string("RbfNetwork JSON: ") + what + " row " +
                                  std::to_string(r) + " has the wrong length");
  M m(static_cast<Eigen::Index>(a.size()), cols);
  for (size_t r = 0; r < a.size(); ++r) {
    const json& row = a[r];
    for (Eigen::Index c = 0; c < cols; ++c) {
      if (!row[c].is_number()) throw std::invalid_argument(std::string("RbfNetwork JSON: ") + what + " holds a non-number");
      m(static_cast<Eigen::Index>(r), c) = row[c].get<double>();
    }
  }
  return m;
}

}  // namespace

std::string RbfNetwork::ToJson(int indent) const {
  json j;
  j["format"] = "cicada.rbf";
  j["version"] = 1;
  j["activation"] = "thin_plate_log1p";  // phi(mu) = mu^2 log(1 + mu), mu on normalised inputs
  j["fuzzy_sets"] = s_;
  j["outputs"] = outputs();
  j["input_min"] = VectorToJson(scaling_.min);
  j["input_max"] = VectorToJson(scaling_.max);
  j["centres"] = MatrixToJson(centres_);
  j["weights"] = MatrixToJson(weights_);
  return j.dump(indent);
}

namespace {

[[noreturn]] void Refuse(const std::string& what) { throw std::invalid_argument("RbfNetwork JSON: " + what); }

// Members are type-checked here, not by the library: its type errors carry no key and would
// reach the user as raw library text (and a float out of int's range is undefined behaviour).
const json& Member(const json& j, const char* key) {
  if (!j.contains(key)) Refuse(std::string("missing ") + key);
  return j[key];
}

std::string StringMember(const json& j, const char* key) {
  const json& v = Member(j, key);
  if (!v.is_string()) Refuse(std::string(key) + " must be a string");
  return v.get<std::string>();
}

// A whole number in [lo, hi], 0 <= lo. (The parser stores every non-negative integer as unsigned.)
int IntegerMember(const json& j, const char* key, int lo, int hi) {
  const json& v = Member(j, key);
  if (!v.is_number_unsigned() || v.get<uint64_t>() < static_cast<uint64_t>(lo) || v.get<uint64_t>() > static_cast<uint64_t>(hi))
    Refuse(std::string(key) + " must be a whole number from " + std::to_string(lo) + " to " + std::to_string(hi));
  return static_cast<int>(v.get<uint64_t>());
}

std::string Shown(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.10g", v);
  return text;
}

// The input box the network normalises by: finite, and min < max in every input (an empty or
// inverted box divides by nothing or mirrors the inputs; asfm_model refuses the same).
void CheckInputBox(const InputScaling& s) {
  if (s.min.size() != s.max.size())  // before the loop below reads both at each index
    Refuse("input_min has " + std::to_string(s.min.size()) + " values and input_max " + std::to_string(s.max.size()) +
           "; they must have one per input");
  for (Eigen::Index i = 0; i < s.min.size(); ++i) {
    const std::string at = "[" + std::to_string(i) + "]";
    if (!std::isfinite(s.min[i]) || !std::isfinite(s.max[i]))
      Refuse("input_min" + at + " and input_max" + at + " must be finite (a number past 1.8e308 reads as infinity)");
    if (!(s.min[i] < s.max[i]))
      Refuse("input_min" + at + " = " + Shown(s.min[i]) + " must be below input_max" + at + " = " + Shown(s.max[i]));
  }
}

}  // namespace

RbfNetwork RbfNetwork::FromJson(const std::string& text) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    // The library's text without its "[json.exception.parse_error.101] " tag.
    std::string what = e.what();
    const size_t tag = what.find("] ");
    throw std::invalid_argument("RbfNetwork JSON: " + (tag == std::string::npos ? what : what.substr(tag + 2)));
  }
  if (!j.is_object() || !j.contains("format") || !j["format"].is_string() || j["format"] != "cicada.rbf")
    Refuse("not a cicada.rbf document");
  if (IntegerMember(j, "version", 0, std::numeric_limits<int>::max()) != 1) Refuse("unsupported version");
  if (StringMember(j, "activation") != "thin_plate_log1p") Refuse("unknown activation");
  for (const char* key : {"input_min", "input_max", "centres", "weights", "outputs"}) (void)Member(j, key);
  InputScaling s;
  s.min = VectorFromJson(j["input_min"], "input_min");
  s.max = VectorFromJson(j["input_max"], "input_max");
  CheckInputBox(s);
  const int m = IntegerMember(j, "outputs", 1, std::numeric_limits<int>::max());
  Matrix centres = MatrixFromJson<Matrix>(j["centres"], s.min.size(), "centres");
  // Without a centre nothing in the file bounds the sizes (and no fit writes such a network).
  if (s.min.size() == 0 || centres.rows() == 0) Refuse("a network needs at least one input and one centre");
  Eigen::MatrixXd weights = MatrixFromJson<Eigen::MatrixXd>(j["weights"], m, "weights");
  const int fuzzy_sets = j.contains("fuzzy_sets") ? IntegerMember(j, "fuzzy_sets", 0, std::numeric_limits<int>::max()) : 0;
  return RbfNetwork(std::move(s), std::move(centres), std::move(weights), fuzzy_sets);
}

void RbfNetwork::Save(const std::string& path) const {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("RbfNetwork::Save: cannot open " + path);
  f << ToJson(1) << '\n';
  if (!f) throw std::runtime_error("RbfNetwork::Save: write failed for " + path);
}

RbfNetwork RbfNetwork::Load(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("RbfNetwork::Load: cannot open " + path);
  std::stringstream ss;
  ss << f.rdbuf();
  return FromJson(ss.str());
}

}  // namespace cicada::numerics
