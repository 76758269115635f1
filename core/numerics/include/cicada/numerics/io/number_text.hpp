// A number in a message as a user wrote it (%g with the given significant digits), not
// std::to_string's fixed six decimals: "0.1", "182.685", "1e-09".
#pragma once

#include <cstdio>
#include <string>

namespace cicada::numerics {

inline std::string NumberText(double v, int digits = 10) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

}  // namespace cicada::numerics
