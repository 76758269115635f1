// A discrete first-order lag, y(k+1) = a y(k) + b u(k), with no feedthrough: the kind of block the
// host advances (ABI 1.2: update and next output in one call). The same class is exported twice:
// as "test_lag" with the full table, and as "test_lag_v11" with its table cut back to the ABI 1.1
// size, as a plugin built before 1.2 would hand it over. Tests run one against the other: the
// host must give the same numbers either way. It can also fail in its update, or output NaN, from
// a given time.
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>

#include <cicada/plugin.hpp>

template <bool kV11>
class Lag : public cicada::Plant {
 public:
  static constexpr const char* kName = kV11 ? "test_lag_v11" : "test_lag";
  static void Declare(cicada::Spec<Lag>& s) {
    s.Summary("y(k+1) = a y(k) + b u(k), no feedthrough (test block)");
    s.Real("a", &Lag::a_, 0.5).Bounds(-10, 10).Tunable("lag");
    s.Real("b", &Lag::b_, 1.0).Bounds(-10, 10);
    s.Real("y0", &Lag::y0_, 0.0);
    s.Real("fail_at", &Lag::fail_at_, -1.0).Doc("update throws at the first t >= fail_at (when >= 0)");
    s.Real("nan_at", &Lag::nan_at_, -1.0).Doc("the output is NaN from t >= nan_at on (when >= 0)");
    s.Real("dt", &Lag::dt_, 1.0).Bounds(1e-6, 1e6);
    s.String("refuse_with", &Lag::refuse_with_, "").Doc("configure fails with this message (when not empty)");
    s.SampleTime("dt");
    s.Input("u");
    s.Output("y").DependsOn({}).SafeRange(-1e3, 1e3);
  }
  void DoConfigure() override {
    if (!refuse_with_.empty()) throw std::runtime_error(refuse_with_);
  }
  void DoInit(double, double*) override { y_ = y0_; }
  void DoOutput(double t, const double*, const double*, double* y) override {
    y[0] = nan_at_ >= 0 && t >= nan_at_ ? std::nan("") : y_;
  }
  void DoUpdate(double t, const double* u) override {
    if (fail_at_ >= 0 && t >= fail_at_) throw std::runtime_error("lag refuses to update");
    y_ = a_ * y_ + b_ * u[0];
  }

 private:
  double a_ = 0.5, b_ = 1, y0_ = 0, fail_at_ = -1, nan_at_ = -1, dt_ = 1;
  double y_ = 0;
  std::string refuse_with_;
};

extern "C" CICADA_EXPORT cicada_status cicada_plugin_entry(const cicada_host_info* host, cicada_plugin_info* info) {
  const cicada_status s = cicada::detail::PluginEntry<Lag<false>, Lag<true>>("test_lag", host, info);
  if (s != CICADA_OK) return s;
  // The 1.1 twin: the same functions, the table ending where 1.1 ended (no `advance`).
  static cicada_block_api v11 = *info->blocks[1];
  v11.struct_size = static_cast<uint32_t>(offsetof(cicada_block_api, advance));
  v11.abi_version = (1u << 16) | 1u;
  v11.advance = nullptr;
  static const cicada_block_api* blocks[2];
  blocks[0] = info->blocks[0];
  blocks[1] = &v11;
  info->blocks = blocks;
  return CICADA_OK;
}
