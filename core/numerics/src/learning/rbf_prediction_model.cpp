#include "cicada/numerics/learning/rbf_prediction_model.hpp"

#include "cicada/numerics/learning/rbf_evaluate.hpp"

namespace cicada::numerics {

// The evaluation is RbfEvaluate's (shared with the model services), so the NMPC and the services
// differentiate the network with one formula; work space is sized here, not per call.
void RbfPredictionModel::Assign(RbfNetwork network) {
  net_ = std::move(network);
  work_.assign(RbfEvaluateWork(net_.inputs(), net_.centres_count()), 0.0);
}

bool RbfPredictionModel::Predict(const double* x, double* y) { return Evaluate(x, y, nullptr); }
bool RbfPredictionModel::Jacobian(const double* x, double* y, double* dydx) { return Evaluate(x, y, dydx); }

bool RbfPredictionModel::Evaluate(const double* x, double* y, double* dydx) {
  RbfEvaluate(net_.scaling(), net_.centres(), net_.weights(), x, y, dydx, work_.data());
  return true;
}

}  // namespace cicada::numerics
