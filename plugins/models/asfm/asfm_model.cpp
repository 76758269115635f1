// The adaptive symmetric fuzzy means model (thesis section 6.2) as a discrete block: at each
// sample it predicts y from x (a priori), then learns from the measured target. It is also a
// model service (ABI 1.4, docs/model-services.md): an online model with an analytic Jacobian,
// whose learn() is one ASFM update per sample.
#include <cicada/plugin.hpp>

#include "cicada/numerics/learning/asfm.hpp"
#include "cicada/numerics/learning/rbf_evaluate.hpp"
#include "cicada/numerics/io/table.hpp"
#include "common/clip_to_box.hpp"
#include "common/model_file.hpp"

class AsfmModel : public cicada::Model {
 public:
  static constexpr const char* kName = "asfm_model";
  static void Declare(cicada::Spec<AsfmModel>& s) {
    s.Summary("Online RBF model by adaptive SFM: predicts, then adds/removes centres and updates weights");
    s.Integer("inputs", &AsfmModel::inputs_, 1).Bounds(1, 1000).Structural();
    s.Integer("outputs", &AsfmModel::outputs_, 1).Bounds(1, 1000).Structural();
    s.RealVector("input_min", &AsfmModel::input_min_, "inputs", -1.0).Doc("lower corner of the input universe");
    s.RealVector("input_max", &AsfmModel::input_max_, "inputs", 1.0).Doc("upper corner of the input universe");
    s.Integer("fuzzy_sets", &AsfmModel::s_, 14).Bounds(2, 1000).Doc("s, fuzzy sets per input (Table 16)");
    s.Integer("n_d", &AsfmModel::n_d_, 1000).Bounds(1, 1000000000).Doc("remove a centre unassigned this many samples");
    s.Integer("n_s", &AsfmModel::n_s_, 200).Bounds(1, 1000000).Doc("moving window of samples for re-solving");
    s.Real("lambda", &AsfmModel::lambda_, 1.0).Bounds(1e-6, 1.0).Doc("RLS forgetting factor");
    s.String("initial_model", &AsfmModel::initial_, "").File()
        .Doc("optional model.json to start from (fit task output; relative to the config's folder)");
    s.String("initial_data", &AsfmModel::initial_data_, "").File()
        .Doc("optional CSV of samples (relative to the config's folder) (a header, then inputs + outputs numbers a row, x first): with initial_model "
             "they fill the moving window (the model's weights kept), without it the model learns them in order at init");
    s.Real("dt", &AsfmModel::dt_, 1.0).Bounds(1e-9, 1e9).Unit("s").Doc("sample period");
    s.SampleTime("dt");
    s.Boolean("clip_inputs", &AsfmModel::clip_, false)
        .Doc("as a model service: evaluate at the regressor clipped to the network's input box (Jacobian 0 in "
             "the clipped inputs), so chained predictions cannot run away from the data (docs/nmpc.md)");
    s.Boolean("affine_tail", &AsfmModel::tail_, false)
        .Doc("add an affine part b_0 + b^T xn to the network, fitted with its weights (docs/fuzzy-means.md, "
             "\"Affine tail\"); off = eq. (4)");
    s.Input("x", "inputs").Doc("regressor x(k)");
    s.Input("target", "outputs").Doc("measured y(k) the model learns from after predicting it");
    s.Output("prediction", "outputs").DependsOn({"x"}).Doc("a-priori prediction of y(k)");
    s.Output("centres").DependsOn({}).Doc("number of centres");
    s.Output("rmse", "outputs").DependsOn({}).Doc("running a-priori RMSE over the window");
  }
  void DoConfigure() override {
    for (int i = 0; i < inputs_; ++i)
      if (!(input_min_[i] < input_max_[i])) throw std::invalid_argument("input_min must be below input_max");
    if (!initial_.empty()) initial_model_ = cicada_models::LoadModelFile("initial_model", initial_, inputs_, outputs_);
    data_x_.resize(0, inputs_), data_y_.resize(0, outputs_);
    if (!initial_data_.empty()) LoadInitialData();
    xn_.assign(cicada::numerics::RbfEvaluateWork(inputs_, 256), 0.0);  // grows if the network does
    xc_.assign(inputs_, 0.0), clipped_.assign(inputs_, 0);
  }
  void DoInit(double, double*) override {
    cicada::numerics::AsfmOptions o;
    o.fuzzy_sets = s_;
    o.n_d = n_d_;
    o.n_s = n_s_;
    o.lambda = lambda_;
    o.affine_tail = tail_;
    if (!initial_.empty()) {
      model_ = std::make_unique<cicada::numerics::AdaptiveSfm>(initial_model_, o, data_x_, data_y_);
    } else {
      cicada::numerics::InputScaling sc;
      sc.min = Eigen::Map<const Eigen::VectorXd>(input_min_.data(), inputs_);
      sc.max = Eigen::Map<const Eigen::VectorXd>(input_max_.data(), inputs_);
      model_ = std::make_unique<cicada::numerics::AdaptiveSfm>(sc, outputs_, o);
      for (Eigen::Index r = 0; r < data_x_.rows(); ++r) model_->Update(data_x_.row(r), data_y_.row(r));
    }
  }
  void DoReset() override { model_.reset(); }
  void DoOutput(double, const double*, const double* u, double* y) override {
    Eigen::Map<const Eigen::RowVectorXd> x(u, inputs_);
    Eigen::Map<Eigen::RowVectorXd>(y, outputs_) = model_->Predict(x);
    y[outputs_] = model_->centres();
    // No sample yet: no error to report (0, not the 0/0 of an empty window).
    Eigen::VectorXd r = model_->samples() > 0 ? model_->running_rmse() : Eigen::VectorXd::Zero(outputs_);
    for (int i = 0; i < outputs_; ++i) y[outputs_ + 1 + i] = r.size() > i ? r[i] : 0.0;
  }
  void DoUpdate(double, const double* u) override {
    model_->Update(Eigen::Map<const Eigen::RowVectorXd>(u, inputs_), Eigen::Map<const Eigen::RowVectorXd>(u + inputs_, outputs_));
  }

  // The model service. Predict and Jacobian evaluate the current network without allocating.
  void DoModelSizes(int& n_inputs, int& n_outputs) const { n_inputs = inputs_, n_outputs = outputs_; }
  void DoPredict(int n, const double* x, double* y) const { DoJacobian(n, x, y, nullptr); }
  void DoJacobian(int n, const double* x, double* y, double* dydx) const {
    const size_t need = cicada::numerics::RbfEvaluateWork(inputs_, model_->centres());
    if (xn_.size() < need) xn_.resize(2 * need);  // only when the network outgrew every size before
    for (int p = 0; p < n; ++p) {
      const double* xp = x + p * inputs_;
      if (clip_) cicada_models::ClipToBox(model_->scaling(), inputs_, xp, xc_.data(), clipped_), xp = xc_.data();
      double* jp = dydx ? dydx + p * outputs_ * inputs_ : nullptr;
      cicada::numerics::RbfEvaluate(model_->scaling(), model_->centres_normalised(), model_->weights(), xp, y + p * outputs_, jp, xn_.data());
      if (tail_) AddTail(xn_.data(), y + p * outputs_, jp);
      if (clip_ && jp) cicada_models::ZeroClippedColumns(outputs_, inputs_, clipped_, jp);
    }
  }
  void DoLearn(int n, const double* x, const double* y) {
    for (int p = 0; p < n; ++p)
      model_->Update(Eigen::Map<const Eigen::RowVectorXd>(x + p * inputs_, inputs_),
                     Eigen::Map<const Eigen::RowVectorXd>(y + p * outputs_, outputs_));
  }
  int DoModelSize() const { return model_->centres(); }

  // The affine tail at xn (RbfEvaluate leaves the normalised input at the start of its work space).
  void AddTail(const double* xn, double* y, double* jac) const {
    const auto b = model_->tail();
    const auto& sc = model_->scaling();
    for (int o = 0; o < outputs_; ++o) {
      double v = b(0, o);
      for (int i = 0; i < inputs_; ++i) v += b(1 + i, o) * xn[i];
      y[o] += v;
      if (jac)
        for (int i = 0; i < inputs_; ++i) jac[o * inputs_ + i] += b(1 + i, o) / sc.Scale(i);
    }
  }

 private:
  // initial_data: every row inputs_ + outputs_ numbers, x first (the header names are free).
  void LoadInitialData() {
    cicada::numerics::NumericTable t;
    try {
      t = cicada::numerics::ReadNumericTable(initial_data_);
    } catch (const std::exception& e) {
      throw std::invalid_argument("parameter 'initial_data': " + std::string(e.what()));
    }
    if (static_cast<int>(t.header.size()) != inputs_ + outputs_)
      throw std::invalid_argument("parameter 'initial_data' = '" + initial_data_ + "' has " +
                                  std::to_string(t.header.size()) + " columns; inputs + outputs = " +
                                  std::to_string(inputs_ + outputs_) + " expected (x first, then y)");
    data_x_.resize(t.rows.size(), inputs_), data_y_.resize(t.rows.size(), outputs_);
    for (size_t r = 0; r < t.rows.size(); ++r)
      for (int c = 0; c < inputs_ + outputs_; ++c)
        (c < inputs_ ? data_x_(r, c) : data_y_(r, c - inputs_)) = t.rows[r][c];
  }

  std::string initial_data_;
  Eigen::MatrixXd data_x_, data_y_;
  mutable std::vector<double> xc_;   // the clipped regressor (clip_inputs)
  mutable std::vector<char> clipped_;
  bool clip_ = false, tail_ = false;
  mutable std::vector<double> xn_;  // work space of the service calls (RbfEvaluateWork; one instance, one thread)
  int inputs_ = 1, outputs_ = 1, s_ = 14, n_d_ = 1000, n_s_ = 200;
  double lambda_ = 1.0, dt_ = 1.0;
  std::vector<double> input_min_, input_max_;
  std::string initial_;
  cicada::numerics::RbfNetwork initial_model_;
  std::unique_ptr<cicada::numerics::AdaptiveSfm> model_;
};

CICADA_PLUGIN("asfm_model", AsfmModel)
