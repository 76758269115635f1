#include "cicada/numerics/systems/wastewater/bsm1_settler.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace cicada::numerics {

namespace {
void RequirePositive(double v, const char* name) {
  if (!(v > 0.0) || !std::isfinite(v))
    throw std::invalid_argument(std::string("settler parameter '") + name + "' must be finite and > 0, got " +
                                std::to_string(v));
}
}  // namespace

void TakacsSettler::Validate() const {
  RequirePositive(area, "area");
  RequirePositive(height, "height");
  if (feed_layer < 1 || feed_layer > kSettlerLayers)
    throw std::invalid_argument("settler parameter 'feed_layer' must be in 1..10 (counted from the top), got " +
                                std::to_string(feed_layer));
  RequirePositive(v0_max, "v0_max");
  RequirePositive(v0, "v0");
  RequirePositive(r_h, "r_h");
  RequirePositive(r_p, "r_p");
  if (!(f_ns >= 0.0 && f_ns < 1.0))
    throw std::invalid_argument("settler parameter 'f_ns' must be in [0, 1), got " + std::to_string(f_ns));
  RequirePositive(X_t, "X_t");
  if (!(flux_smoothing >= 0.0))
    throw std::invalid_argument("settler parameter 'flux_smoothing' must be >= 0, got " + std::to_string(flux_smoothing));
}

double TakacsSettler::Velocity(double X, double X_feed) const {
  const double d = X - f_ns * X_feed;
  const double v = v0 * (std::exp(-r_h * d) - std::exp(-r_p * d));
  return std::max(0.0, std::min(v0_max, v));
}

double SmoothMin(double a, double b, double eps) {
  if (eps <= 0.0) return std::min(a, b);
  const double d = a - b;
  return 0.5 * (a + b - std::sqrt(d * d + eps * eps));
}

// Bulk transport of a concentration c through the layers, in g/(m3 d) times the layer height:
// up (v_up) above the feed layer m, down (v_dn) below it, the feed entering layer m.
static inline void Bulk(int m, const double* c, double c_feed, double v_in, double v_up, double v_dn, double* out) {
  for (int j = 0; j < m; ++j) out[j] = v_up * (c[j + 1] - c[j]);
  out[m] = v_in * c_feed - (v_up + v_dn) * c[m];
  for (int j = m + 1; j < kSettlerLayers; ++j) out[j] = v_dn * (c[j - 1] - c[j]);
}

void SettlerTssDerivatives(const TakacsSettler& s, const double* tss, double tss_feed, const SettlerFlows& q,
                           double* dtss) {
  const int m = s.feed_layer - 1;
  const double v_in = q.feed / s.area, v_up = q.eff / s.area, v_dn = q.under / s.area;
  double vsx[kSettlerLayers];  // settling flux vs_j X_j of each layer
  for (int j = 0; j < kSettlerLayers; ++j) vsx[j] = s.Velocity(tss[j], tss_feed) * tss[j];
  double bulk[kSettlerLayers];
  Bulk(m, tss, tss_feed, v_in, v_up, v_dn, bulk);
  double from_above = 0.0;  // gravity flux into layer j from layer j - 1
  const double inv_h = kSettlerLayers / s.height;
  for (int j = 0; j < kSettlerLayers; ++j) {
    double down = 0.0;  // gravity flux from layer j to j + 1
    if (j + 1 < kSettlerLayers) {
      const bool clarifying = j < m && tss[j + 1] <= s.X_t;
      down = clarifying ? vsx[j] : SmoothMin(vsx[j], vsx[j + 1], s.flux_smoothing);
    }
    dtss[j] = (bulk[j] + from_above - down) * inv_h;
    from_above = down;
  }
}

void SettlerSolubleDerivatives(const TakacsSettler& s, const double* c, double c_feed, const SettlerFlows& q,
                               double* dc) {
  const int m = s.feed_layer - 1;
  Bulk(m, c, c_feed, q.feed / s.area, q.eff / s.area, q.under / s.area, dc);
  const double inv_h = kSettlerLayers / s.height;
  for (int j = 0; j < kSettlerLayers; ++j) dc[j] *= inv_h;
}

}  // namespace cicada::numerics
