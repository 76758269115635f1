// A trained RBF network (the model.json a fit task writes) as a block: y = f_RBF(x). It is also a
// model service (ABI 1.4, docs/model-services.md): an offline model with an analytic Jacobian.
#include <cicada/plugin.hpp>

#include "cicada/numerics/learning/rbf_evaluate.hpp"
#include "cicada/numerics/learning/rbf_network.hpp"
#include "common/clip_to_box.hpp"
#include "common/model_file.hpp"

class RbfModel : public cicada::Model {
 public:
  static constexpr const char* kName = "rbf_model";
  static void Declare(cicada::Spec<RbfModel>& s) {
    s.Summary("Trained RBF network loaded from a model file (fit task output): y = f(x)");
    s.String("file", &RbfModel::file_, "").File().Doc("model.json written by a fit task (relative to the config's folder)");
    s.Integer("inputs", &RbfModel::inputs_, 1).Bounds(1, 1000).Structural().Doc("must match the file");
    s.Integer("outputs", &RbfModel::outputs_, 1).Bounds(1, 1000).Structural().Doc("must match the file");
    s.Boolean("clip_inputs", &RbfModel::clip_, false)
        .Doc("as a model service: evaluate at the regressor clipped to the network's input box (Jacobian 0 in "
             "the clipped inputs), so chained predictions cannot run away from the data (docs/nmpc.md)");
    s.Input("x", "inputs").Doc("network inputs, in the units of the training data");
    s.Output("y", "outputs").DependsOn({"x"}).Doc("network prediction");
  }
  void DoConfigure() override {
    net_ = cicada_models::LoadModelFile("file", file_, inputs_, outputs_);
    xn_.assign(cicada::numerics::RbfEvaluateWork(inputs_, net_.centres_count()), 0.0);
    xc_.assign(inputs_, 0.0), clipped_.assign(inputs_, 0);
  }
  void DoOutput(double, const double*, const double* u, double* y) override {
    Eigen::Map<const Eigen::RowVectorXd> x(u, inputs_);
    Eigen::Map<Eigen::RowVectorXd>(y, outputs_) = net_.Predict(x);
  }

  // The model service: predicts and differentiates without allocating; learns nothing.
  void DoModelSizes(int& n_inputs, int& n_outputs) const { n_inputs = inputs_, n_outputs = outputs_; }
  void DoPredict(int n, const double* x, double* y) const { DoJacobian(n, x, y, nullptr); }
  void DoJacobian(int n, const double* x, double* y, double* dydx) const {
    for (int p = 0; p < n; ++p) {
      const double* xp = x + p * inputs_;
      if (clip_) cicada_models::ClipToBox(net_.scaling(), inputs_, xp, xc_.data(), clipped_), xp = xc_.data();
      double* jp = dydx ? dydx + p * outputs_ * inputs_ : nullptr;
      cicada::numerics::RbfEvaluate(net_.scaling(), net_.centres(), net_.weights(), xp, y + p * outputs_, jp, xn_.data());
      if (clip_ && jp) cicada_models::ZeroClippedColumns(outputs_, inputs_, clipped_, jp);
    }
  }
  int DoModelSize() const { return net_.centres_count(); }

 private:
  mutable std::vector<double> xc_;   // the clipped regressor (clip_inputs)
  mutable std::vector<char> clipped_;
  bool clip_ = false;
  mutable std::vector<double> xn_;  // work space of the service calls (one instance, one thread)
  std::string file_;
  int inputs_ = 1, outputs_ = 1;
  cicada::numerics::RbfNetwork net_;
};

CICADA_PLUGIN("rbf_model", RbfModel)
