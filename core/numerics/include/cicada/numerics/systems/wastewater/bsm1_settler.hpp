// The BSM1 secondary clarifier: Takacs et al. (1991) double-exponential settling velocity in a
// one-dimensional settler of 10 layers, non-reactive. Only the total suspended solids (TSS) settle;
// the solubles are carried by the bulk flow through the same layers (up above the feed layer, down
// below it). Layers are numbered from the top (layer 1 = effluent, layer 10 = underflow), as the
// IWA MATLAB toolbox, bsm2-python and EXPOsan count them. docs/bsm1.md gives the equations.
#pragma once

namespace cicada::numerics {

constexpr int kSettlerLayers = 10;

struct TakacsSettler {
  double area = 1500.0;      // surface area [m2]
  double height = 4.0;       // depth [m]
  int feed_layer = 5;        // layer the feed enters, 1..10 from the top
  double v0_max = 250.0;     // maximum practical settling velocity v0' [m/d]
  double v0 = 474.0;         // maximum Vesilind settling velocity [m/d]
  double r_h = 0.000576;     // hindered-zone settling parameter [m3/g SS]
  double r_p = 0.00286;      // flocculant-zone settling parameter [m3/g SS]
  double f_ns = 0.00228;     // non-settleable fraction of the feed TSS [-]
  double X_t = 3000.0;       // threshold concentration of the clarification rule [g SS/m3]
  // Width of the smoothed minimum of two layers' fluxes [g SS/(m2 d)]; 0 = the exact minimum of
  // BSM1. The exact minimum makes the thickening zone's steady state a sliding mode (the layers
  // below the feed are equal, right on the kink), where CVODE's Newton iteration fails step after
  // step; docs/bsm1.md gives the figures.
  double flux_smoothing = 0.0;

  // Throws std::invalid_argument naming the parameter (area, height, feed_layer, ...).
  void Validate() const;
  double LayerVolume() const { return area * height / kSettlerLayers; }
  // Settling velocity [m/d] of a layer at TSS X when the feed carries X_feed.
  double Velocity(double X, double X_feed) const;
};

// min(a, b), or with width eps > 0 the smooth (a + b - sqrt((a - b)^2 + eps^2)) / 2, which is
// below min(a, b) by at most eps / 2.
double SmoothMin(double a, double b, double eps);

// Flows through the settler [m3/d]: feed, effluent (up, out of layer 1), underflow (down, out
// of layer 10). q_feed = q_eff + q_under.
struct SettlerFlows {
  double feed, eff, under;
};

// d(TSS_j)/dt of the 10 layers [g SS/(m3 d)]: bulk transport plus the gravity flux between
// layers (the minimum of the two layers' fluxes at and below the feed layer; above it the upper
// layer's flux, unless the lower layer exceeds X_t).
void SettlerTssDerivatives(const TakacsSettler& s, const double* tss, double tss_feed, const SettlerFlows& q,
                           double* dtss);

// d(S_j)/dt of one soluble carried through the 10 layers (bulk transport only).
void SettlerSolubleDerivatives(const TakacsSettler& s, const double* c, double c_feed, const SettlerFlows& q,
                               double* dc);

}  // namespace cicada::numerics
