// The `clip_inputs` option of the RBF model services (docs/model-services.md): a regressor
// outside the network's input box is moved onto the box before the network is evaluated, and
// the Jacobian's columns of the clipped inputs are zero (the clipped map is flat there). Why: the
// thin-plate activation grows without bound away from the data, and an NMPC that chains a
// network's predictions over its horizon feeds that growth back until it overflows
// (docs/nmpc.md, "Clipped regressors").
#pragma once

#include <algorithm>
#include <vector>

#include "cicada/numerics/learning/rbf_network.hpp"

namespace cicada_models {

// x (n values) clipped into `box` written to xc; clipped[i] says which were moved.
inline void ClipToBox(const cicada::numerics::InputScaling& box, int n, const double* x, double* xc,
                      std::vector<char>& clipped) {
  for (int i = 0; i < n; ++i) {
    xc[i] = std::clamp(x[i], box.min[i], box.max[i]);
    clipped[i] = xc[i] != x[i];
  }
}

// Zero the columns of dydx (m x n, row-major) of the clipped inputs.
inline void ZeroClippedColumns(int m, int n, const std::vector<char>& clipped, double* dydx) {
  for (int i = 0; i < n; ++i)
    if (clipped[i])
      for (int j = 0; j < m; ++j) dydx[j * n + i] = 0.0;
}

}  // namespace cicada_models
