#include "cicada/runtime/time_left.hpp"

#include <cstdio>

namespace cicada::runtime {

std::string TimeLeftText(double done, double total, double seconds) {
  if (!(done > 0) || !(total > done) || !(seconds > 0)) return "";
  const double left = (total - done) * seconds / done;
  char buf[48];
  if (left < 60)
    std::snprintf(buf, sizeof buf, ", ~%.1f s left", left);
  else if (left < 3600)
    std::snprintf(buf, sizeof buf, ", ~%.1f min left", left / 60);
  else
    std::snprintf(buf, sizeof buf, ", ~%.1f h left", left / 3600);
  return buf;
}

}  // namespace cicada::runtime
