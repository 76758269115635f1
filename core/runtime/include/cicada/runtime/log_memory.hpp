// The time-series log's memory, bounded before the run. The log keeps every major step of
// every logged signal in memory and then writes it as text, so a long run with a fine dt fails
// late and with the library's words ("std::bad_alloc"). Estimated at validation and refused when
// it exceeds simulation.max_log_mb (default 1024) or the memory available now (docs/experiments.md,
// "Memory").
#pragma once

#include <cstdint>
#include <vector>

#include "cicada/runtime/diagnostics.hpp"
#include "cicada/runtime/json_document.hpp"
#include "cicada/runtime/plan.hpp"

namespace cicada::runtime {

constexpr int64_t kDefaultMaxLogMb = 1024;

// Bytes a TimeSeries of plan.logged over plan.steps holds at its peak: the values and their CSV text.
uint64_t EstimatedLogBytes(const Plan& plan);
// Memory available to this process now (MemAvailable of /proc/meminfo, else sysconf's free pages); 0: unknown.
uint64_t AvailableMemoryBytes();
// Adds a diagnostic at /simulation when the estimate exceeds the limit or the available memory.
void CheckLogMemory(const JsonDocument& doc, const Plan& plan, std::vector<Diagnostic>& errs);

}  // namespace cicada::runtime
