#include "graph/model_service.hpp"

#include "cicada/runtime/message_text.hpp"

#include <cmath>
#include <stdexcept>

#include "cicada/runtime/plugin_registry.hpp"

namespace cicada::runtime {

bool OffersModelService(const cicada_block_api* api) {
  return api && CICADA_HAS_FIELD(api, cicada_block_api, model_size) && api->model_sizes && api->predict;
}

namespace {
ModelService* Self(cicada_model m) { return reinterpret_cast<ModelService*>(m); }
bool HasLearn(const cicada_block_api* a) { return CICADA_HAS_FIELD(a, cicada_block_api, learn) && a->learn; }
bool HasJacobian(const cicada_block_api* a) { return CICADA_HAS_FIELD(a, cicada_block_api, jacobian) && a->jacobian; }
}  // namespace

ModelService::ModelService(const PlannedModel& m) : plan_(m), api_(m.factory->api) {
  const std::string who = "model '" + m.log_name + "' (" + api_->name + ")";
  if (!OffersModelService(api_)) throw std::runtime_error(who + " offers no model service (no ABI 1.4 predict)");
  void* log_ctx = const_cast<char*>(m.log_name.c_str());  // the plan outlives this object
  if (api_->create(PluginRegistry::HostInfo(), log_ctx, &handle_) < 0 || !handle_)
    throw std::runtime_error(who + ": create failed");
  const std::string params = m.params.dump();
  int32_t ni = 0, no = 0;
  if (api_->configure(handle_, params.c_str()) < 0) {
    const std::string why = PluginMessage(api_->last_error(handle_));
    api_->destroy(handle_);
    throw std::runtime_error(who + " refuses its parameters: " + why);
  }
  if (api_->model_sizes(handle_, &ni, &no) < 0) {
    const std::string why = PluginMessage(api_->last_error(handle_));
    api_->destroy(handle_);
    throw std::runtime_error(who + ": model_sizes failed: " + why);
  }
  n_in_ = ni, n_out_ = no;
  can_learn_ = HasLearn(api_);
  has_jacobian_ = HasJacobian(api_);
  prior_.assign(static_cast<size_t>(std::max(no, 0)), 0.0);
  table_.struct_size = sizeof(cicada_model_api);
  table_.abi_version = CICADA_ABI_VERSION;
  table_.predict = &ModelService::Predict;
  table_.jacobian = has_jacobian_ ? &ModelService::Jacobian : nullptr;
  table_.learn = &ModelService::Learn;
  table_.size = &ModelService::Size;
  table_.last_error = &ModelService::LastError;
}

ModelService::~ModelService() {
  if (handle_) api_->destroy(handle_);
}

cicada_model_ref ModelService::Ref() const {
  cicada_model_ref r{};
  r.struct_size = sizeof(cicada_model_ref);
  r.abi_version = CICADA_ABI_VERSION;
  r.slot = plan_.slot.c_str();
  r.n_inputs = n_in_;
  r.n_outputs = n_out_;
  r.can_learn = can_learn_;
  r.has_jacobian = has_jacobian_;
  r.api = &table_;
  r.model = reinterpret_cast<cicada_model>(const_cast<ModelService*>(this));
  return r;
}

cicada_status ModelService::Reset() {
  error_.clear();
  return api_->reset(handle_);
}

cicada_status ModelService::Init(double t0) {
  error_.clear();
  sse_ = 0, count_ = 0;
  const cicada_status s = api_->init(handle_, t0, nullptr, 0);
  if (s >= 0) Publish();
  return s;
}

std::string ModelService::message() const { return error_.empty() ? PluginMessage(api_->last_error(handle_)) : error_; }

cicada_status ModelService::Fail(std::string message) {
  error_ = std::move(message);
  return CICADA_ERROR;
}

void ModelService::Publish() {
  if (centres_) *centres_ = api_->model_size(handle_);
  // No sample yet: 0, not the 0/0 of an empty sum (as the asfm_model block reports).
  if (rmse_) *rmse_ = count_ > 0 ? std::sqrt(sse_ / count_) : 0.0;
}

cicada_status ModelService::Predict(cicada_model m, int32_t n, const double* x, int32_t nx, double* y, int32_t ny) {
  ModelService* s = Self(m);
  s->error_.clear();
  return s->api_->predict(s->handle_, n, x, nx, y, ny);
}

cicada_status ModelService::Jacobian(cicada_model m, int32_t n, const double* x, int32_t nx, double* y, int32_t ny,
                                     double* dydx, int32_t nj) {
  ModelService* s = Self(m);
  s->error_.clear();
  return s->api_->jacobian(s->handle_, n, x, nx, y, ny, dydx, nj);
}

// The a-priori error first (the model's prediction before it learns), then the model learns.
cicada_status ModelService::Learn(cicada_model m, int32_t n, const double* x, int32_t nx, const double* y, int32_t ny) {
  ModelService* s = Self(m);
  s->error_.clear();
  if (n < 0 || int64_t{n} * s->n_out_ != ny || int64_t{n} * s->n_in_ != nx)
    return s->Fail("learn: " + std::to_string(n) + " samples need " + std::to_string(int64_t{n} * s->n_in_) +
                   " inputs and " + std::to_string(int64_t{n} * s->n_out_) + " outputs, got " + std::to_string(nx) +
                   " and " + std::to_string(ny));
  if (s->prior_.size() < static_cast<size_t>(ny)) s->prior_.resize(ny);  // only for a larger batch than before
  cicada_status st = s->api_->predict(s->handle_, n, x, nx, s->prior_.data(), ny);
  if (st < 0) return st;
  for (int32_t i = 0; i < ny; ++i) {
    const double e = y[i] - s->prior_[i];
    if (std::isfinite(e)) s->sse_ += e * e, ++s->count_;
  }
  if (s->can_learn_) st = s->api_->learn(s->handle_, n, x, nx, y, ny);
  if (st >= 0) s->Publish();
  return st;
}

int32_t ModelService::Size(cicada_model m) {
  ModelService* s = Self(m);
  return s->api_->model_size(s->handle_);
}

const char* ModelService::LastError(cicada_model m) {
  ModelService* s = Self(m);
  return s->error_.empty() ? s->api_->last_error(s->handle_) : s->error_.c_str();
}

}  // namespace cicada::runtime
