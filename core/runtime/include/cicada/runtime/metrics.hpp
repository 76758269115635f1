// Tracking metrics over the major steps k = 1..K (the initial sample at t0 is excluded, as the
// thesis sums from k = 1): per axis SAE = sum |e|, MAE = SAE / K, RMSE = sqrt(sum e^2 / K),
// ISE = sum e^2, and STE (also SED) = sum_k ||e_k||_2, eqs. (103) and (131), with e = r - y.
#pragma once

#include <string>
#include <vector>

#include "cicada/runtime/graph_instance.hpp"
#include "cicada/runtime/json_document.hpp"

namespace cicada::runtime {

struct TrackingPair {
  std::string reference, output;  // "block.port" names of equal size
  int ref_offset = 0, out_offset = 0, size = 1;
};

// Resolves the pair against a plan; throws ConfigError naming the pointer on unknown signals.
TrackingPair ResolveTracking(const Plan& plan, const JsonDocument& doc, const std::string& pointer,
                             const Json& spec);

class TrackingMetrics : public StepObserver {
 public:
  explicit TrackingMetrics(TrackingPair pair);
  void OnStep(long k, double t, const double* s) override;
  // The scalar case lets the runtime accumulate inside its loop (the same arithmetic as OnStep).
  bool FusedScalarTracking(ScalarTracking* fused) override;
  void Clear();

  long samples() const { return n_; }
  std::vector<double> sae() const;
  std::vector<double> mae() const;
  std::vector<double> rmse() const;
  std::vector<double> ise() const;
  double ste() const;
  double sae_total() const;
  // A scalar by name: sae (summed over axes), ste, mae and rmse (averaged over axes), ise (summed).
  double Scalar(const std::string& metric) const;
  Json ToJson() const;
  const TrackingPair& pair() const { return pair_; }

  static const std::vector<std::string>& MetricNames();

 private:
  TrackingPair pair_;
  long n_ = 0;
  std::vector<double> sae_, ise_;  // per axis, for vector pairs
  double sae1_ = 0, ise1_ = 0;     // the scalar case, kept in registers' reach
  double ste_ = 0;
};

// Several observers as one.
class ObserverList : public StepObserver {
 public:
  void Add(StepObserver* o) { list_.push_back(o); }
  void OnStep(long k, double t, const double* s) override {
    for (auto* o : list_) o->OnStep(k, t, s);
  }

 private:
  std::vector<StepObserver*> list_;
};

}  // namespace cicada::runtime
