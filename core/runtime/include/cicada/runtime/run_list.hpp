// `cicada runs [DIR]`: what the run folders under DIR are — finished, resumable, or left behind by
// a killed run — read from the names the runtime gives them (run_folder, output_target, checkpoint).
#pragma once

#include <string>

#include "cicada/runtime/json_document.hpp"

namespace cicada::runtime {

// One row per run under dir: {name, date, task, result, status}, sorted by name then status.
// status: "complete" (a committed folder with metrics.json), "resumable" (a .NAME.checkpoint),
// "stale partial" (a .NAME.partial-<pid>-<n> whose pid is dead), "running" (its pid is alive).
// A dir that does not exist, or is not a folder: a ConfigError naming it (exit 2).
Json ListRuns(const std::string& dir);
// The rows as a plain-text table, a header line first.
std::string RunTable(const Json& rows);

}  // namespace cicada::runtime
