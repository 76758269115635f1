#include "cicada/runtime/metrics.hpp"

#include <cmath>

namespace cicada::runtime {

TrackingPair ResolveTracking(const Plan& plan, const JsonDocument& doc, const std::string& ptr, const Json& spec) {
  std::vector<Diagnostic> errs;
  TrackingPair p;
  if (!spec.is_object() || !spec.contains("reference") || !spec.contains("output") ||
      !spec["reference"].is_string() || !spec["output"].is_string())
    throw ConfigError({doc.At(ptr, "a tracking pair needs \"reference\" and \"output\" signal names")});
  p.reference = spec["reference"].get<std::string>();
  p.output = spec["output"].get<std::string>();
  auto r = plan.signals.find(p.reference), y = plan.signals.find(p.output);
  if (r == plan.signals.end())
    errs.push_back(doc.At(PointerJoin(ptr, "reference"), "unknown signal '" + p.reference + "'" +
                                                             NearestHint(p.reference, plan.signal_names)));
  if (y == plan.signals.end())
    errs.push_back(doc.At(PointerJoin(ptr, "output"), "unknown signal '" + p.output + "'" +
                                                          NearestHint(p.output, plan.signal_names)));
  if (errs.empty() && r->second.size != y->second.size)
    errs.push_back(doc.At(ptr, "size mismatch: " + p.reference + " has " + std::to_string(r->second.size) +
                                   " element(s), " + p.output + " has " + std::to_string(y->second.size)));
  if (!errs.empty()) throw ConfigError(errs);
  p.ref_offset = r->second.offset;
  p.out_offset = y->second.offset;
  p.size = r->second.size;
  return p;
}

TrackingMetrics::TrackingMetrics(TrackingPair pair) : pair_(std::move(pair)) { Clear(); }

void TrackingMetrics::Clear() {
  n_ = 0;
  ste_ = sae1_ = ise1_ = 0;
  sae_.assign(pair_.size, 0.0);
  ise_.assign(pair_.size, 0.0);
}

void TrackingMetrics::OnStep(long k, double, const double* s) {
  if (k == 0) return;
  if (pair_.size == 1) {  // the common scalar case: ||e|| = |e|, no square root
    const double e = s[pair_.ref_offset] - s[pair_.out_offset], a = std::fabs(e);
    sae1_ += a;
    ise1_ += e * e;
    ++n_;
    return;
  }
  double sq = 0;
  for (int i = 0; i < pair_.size; ++i) {
    double e = s[pair_.ref_offset + i] - s[pair_.out_offset + i];
    sae_[i] += std::fabs(e);
    ise_[i] += e * e;
    sq += e * e;
  }
  ste_ += std::sqrt(sq);
  ++n_;
}

bool TrackingMetrics::FusedScalarTracking(ScalarTracking* fused) {
  if (pair_.size != 1) return false;
  fused->ref = pair_.ref_offset;
  fused->out = pair_.out_offset;
  fused->sae = &sae1_;
  fused->ise = &ise1_;
  fused->n = &n_;
  return true;
}

std::vector<double> TrackingMetrics::sae() const { return pair_.size == 1 ? std::vector<double>{sae1_} : sae_; }
std::vector<double> TrackingMetrics::ise() const { return pair_.size == 1 ? std::vector<double>{ise1_} : ise_; }
double TrackingMetrics::ste() const { return pair_.size == 1 ? sae1_ : ste_; }

std::vector<double> TrackingMetrics::mae() const {
  std::vector<double> v = sae();
  for (double& x : v) x = n_ ? x / n_ : 0.0;
  return v;
}

std::vector<double> TrackingMetrics::rmse() const {
  std::vector<double> v = ise();
  for (double& x : v) x = n_ ? std::sqrt(x / n_) : 0.0;
  return v;
}

double TrackingMetrics::sae_total() const {
  double s = 0;
  for (double v : sae()) s += v;
  return s;
}

const std::vector<std::string>& TrackingMetrics::MetricNames() {
  static const std::vector<std::string> names = {"sae", "ste", "mae", "rmse", "ise"};
  return names;
}

double TrackingMetrics::Scalar(const std::string& m) const {
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? 0.0 : s / v.size();
  };
  if (m == "sae") return sae_total();
  if (m == "ste") return ste();
  if (m == "mae") return mean(mae());
  if (m == "rmse") return mean(rmse());
  if (m == "ise") {
    double s = 0;
    for (double v : ise()) s += v;
    return s;
  }
  return NAN;
}

Json TrackingMetrics::ToJson() const {
  return Json{{"reference", pair_.reference}, {"output", pair_.output}, {"samples", n_},
              {"sae", sae()},        {"mae", mae()},        {"rmse", rmse()},
              {"ise", ise()},        {"ste", ste()},        {"sae_total", sae_total()}};
}

}  // namespace cicada::runtime
