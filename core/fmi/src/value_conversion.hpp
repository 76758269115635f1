#pragma once
// cicada's signals are doubles; an FMU's integer, boolean and float32 variables convert to and
// from them at the boundary: integers round to nearest and saturate at their type's range.
#include <cmath>
#include <limits>
#include <type_traits>

namespace cicada::fmi {

template <typename T>
T FromDouble(double x) {
  if constexpr (std::is_floating_point_v<T>) {
    return static_cast<T>(x);
  } else if constexpr (std::is_same_v<T, bool>) {
    return x != 0.0;
  } else {
    const double r = std::nearbyint(x);
    if (!(r >= static_cast<double>(std::numeric_limits<T>::min()))) return std::numeric_limits<T>::min();
    if (r >= static_cast<double>(std::numeric_limits<T>::max())) return std::numeric_limits<T>::max();
    return static_cast<T>(r);
  }
}

}  // namespace cicada::fmi
