// Private: the host side of a model slot (ABI 1.4, cicada/model.h, docs/model-services.md). One
// ModelService owns one model instance for one slot of one block in one graph instance; the block
// calls it through the cicada_model_api this file provides, which forwards to the model's block
// table and records, at every learn(), the a-priori error into a running RMSE and the model's size,
// written to the slot's two signals for the time series.
#pragma once

#include <string>
#include <vector>

#include <cicada/block.h>

#include "cicada/runtime/plan.hpp"

namespace cicada::runtime {

// Does this table offer a model service (predict with model_sizes)?
bool OffersModelService(const cicada_block_api* api);

class ModelService {
 public:
  // Creates and configures the model (throws std::runtime_error with the model's own message).
  explicit ModelService(const PlannedModel& m);
  ~ModelService();
  ModelService(const ModelService&) = delete;
  ModelService& operator=(const ModelService&) = delete;

  // The model's widths from model_sizes (after configure).
  int inputs() const { return n_in_; }
  int outputs() const { return n_out_; }
  // Where the slot's centres and RMSE go (null: not recorded).
  void SetSignals(double* centres, double* rmse) { centres_ = centres, rmse_ = rmse; }
  // The ref a block's bind_models gets; valid while this object lives.
  cicada_model_ref Ref() const;

  // Lifecycle with the graph: reset (RUNNING or CONFIGURED -> CONFIGURED) and init (-> RUNNING);
  // both clear the recorded error. Return the model's status; message() says why.
  cicada_status Reset();
  cicada_status Init(double t0);
  std::string message() const;

  const cicada_block_api* api() const { return api_; }
  const std::string& name() const { return plan_.log_name; }  // "block.slot"

 private:
  static cicada_status Predict(cicada_model m, int32_t n, const double* x, int32_t nx, double* y, int32_t ny);
  static cicada_status Jacobian(cicada_model m, int32_t n, const double* x, int32_t nx, double* y, int32_t ny,
                                double* dydx, int32_t nj);
  static cicada_status Learn(cicada_model m, int32_t n, const double* x, int32_t nx, const double* y, int32_t ny);
  static int32_t Size(cicada_model m);
  static const char* LastError(cicada_model m);
  cicada_status Fail(std::string message);
  void Publish();  // the size and RMSE into the signals

  const PlannedModel& plan_;
  const cicada_block_api* api_ = nullptr;
  cicada_block handle_ = nullptr;
  int n_in_ = 0, n_out_ = 0;
  bool can_learn_ = false, has_jacobian_ = false;
  double* centres_ = nullptr;
  double* rmse_ = nullptr;
  double sse_ = 0;   // sum of squared a-priori errors since init
  long count_ = 0;   // number of finite error elements in it
  std::vector<double> prior_;  // a-priori predictions of a learn batch
  std::string error_;          // the host's own refusals; else the model's last_error
  cicada_model_api table_{};
};

}  // namespace cicada::runtime
