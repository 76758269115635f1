// The regressor layout of the nmpc controller as one readable string (docs/nmpc.md, "The plugin"):
// models separated by ';', each "<outputs it predicts> <- <regressor entries>", an entry being
// y<j>@<lag> or u<i>@<lag>. NARX, eq. (178): "y0 <- y0@1 y0@2 u0@1 u0@2 u0@3"; CSTR, eqs.
// (182)-(183), u0 = Tj, y0 = cA, y1 = T: "y0 <- u0@1 y0@1 y1@1; y1 <- u0@1 y0@1 y1@1".
#pragma once

#include <string>

#include "cicada/numerics/learning/regressor_layout.hpp"

namespace cicada::nmpc_plugin {

// Throws std::invalid_argument naming the model (0-based) and the token that is wrong, and the
// checks of RegressorLayout (indices in range, every output predicted once).
numerics::RegressorLayout ParseLayout(const std::string& text, int inputs, int outputs);

}  // namespace cicada::nmpc_plugin
