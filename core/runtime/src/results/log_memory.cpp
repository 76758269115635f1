#include "cicada/runtime/log_memory.hpp"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "config/config_access.hpp"

namespace cicada::runtime {

namespace {

// A value costs 8 bytes as a double and at most 20 as CSV text (",%.12g"); the time column too.
constexpr uint64_t kBytesPerValue = 8 + 20;

std::string Megabytes(uint64_t bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.0f MB", static_cast<double>(bytes) / 1e6);
  return text;
}

}  // namespace

uint64_t EstimatedLogBytes(const Plan& plan) {
  uint64_t columns = 1;  // t
  for (const std::string& name : plan.logged) {
    auto it = plan.signals.find(name);
    if (it != plan.signals.end()) columns += static_cast<uint64_t>(it->second.size);
  }
  const long double bytes = (static_cast<long double>(plan.steps) + 1) * columns * kBytesPerValue;
  return bytes >= 1.8e19L ? UINT64_MAX : static_cast<uint64_t>(bytes);
}

uint64_t AvailableMemoryBytes() {
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  uint64_t kb = 0;
  while (meminfo >> key >> kb) {
    if (key == "MemAvailable:") return kb * 1024;
    meminfo.ignore(64, '\n');
  }
  const long pages = sysconf(_SC_AVPHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  return pages > 0 && page > 0 ? static_cast<uint64_t>(pages) * static_cast<uint64_t>(page) : 0;
}

void CheckLogMemory(const JsonDocument& doc, const Plan& plan, std::vector<Diagnostic>& errs) {
  ConfigAccess ca(doc, errs);
  const Json& sim = doc.root().contains("simulation") ? doc.root()["simulation"] : Json::object();
  const int64_t limit_mb = ca.Whole("/simulation", sim, "max_log_mb", 0, INT64_MAX / 1000000, kDefaultMaxLogMb,
                                    " (0 = no limit)");
  if (limit_mb == 0 || plan.logged.empty()) return;
  const uint64_t need = EstimatedLogBytes(plan);
  const uint64_t limit = static_cast<uint64_t>(limit_mb) * 1000000;
  const uint64_t available = AvailableMemoryBytes();
  const std::string what = "the time-series log needs about " + Megabytes(need) + " (" + std::to_string(plan.steps + 1) +
                           " steps x " + std::to_string(need / kBytesPerValue / (plan.steps + 1)) + " columns x " +
                           std::to_string(kBytesPerValue) + " bytes)";
  const std::string ways = ": log fewer signals, use a larger simulation.dt or a shorter t_end";
  if (need > limit)
    errs.push_back(doc.At(doc.root().contains("simulation") ? "/simulation" : "",
                          what + ", above simulation.max_log_mb = " + std::to_string(limit_mb) + ways +
                              ", or raise simulation.max_log_mb (0 = no limit)"));
  else if (available > 0 && need > available)
    errs.push_back(doc.At(doc.root().contains("simulation") ? "/simulation" : "",
                          what + ", but only " + Megabytes(available) + " of memory is available" + ways +
                              " (simulation.max_log_mb = 0 skips this check)"));
}

}  // namespace cicada::runtime
