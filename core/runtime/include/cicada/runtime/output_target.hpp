// Where a run may write: the rule that a run never deletes what it did not write
// (docs/experiments.md, "Results"). A results folder or output file is made beside its target,
// in a hidden sibling `.<name>.partial-<pid>`, and renamed over it at the end; these functions
// decide beforehand whether the target may be replaced at all.
#pragma once

#include <string>
#include <vector>

namespace cicada::runtime {

// The file every committed run folder holds; only a folder with it is replaced by a later run.
inline constexpr const char* kRunFolderMarker = ".cicada-run";

// The absolute, normalised path of an --out argument ("runs/x/" and "runs/x/." are "runs/x").
std::string ResolveTarget(const std::string& path);

// Throws ConfigError naming the target unless it may become (or be replaced by) a run folder:
// it is absent, an empty folder, or a folder with the marker; and it is not "/", the home
// folder, the current folder or one of its ancestors, nor a folder holding one of `inputs`.
void CheckRunFolderTarget(const std::string& target, const std::vector<std::string>& inputs);

// Throws ConfigError naming the target unless an output file may be written there: it is not
// a folder or a special file, not one of `inputs`, and an existing file is replaced only when
// its name ends in `.csv` (what simulate-plant writes).
void CheckOutputFileTarget(const std::string& target, const std::vector<std::string>& inputs);

// Removes the staging leftovers `.<name>.partial-<pid>` beside target whose process no longer
// exists (killed hard, or by a second Ctrl-C). A `.partial-<pid>.old` (an earlier result moved
// aside during a commit that never finished) goes back to target if target is missing.
void RemoveStalePartials(const std::string& target);

// Writes content to target completely or not at all: into a staging file beside it, renamed
// over it. Throws RunError naming target.
void WriteFileAtomically(const std::string& target, const std::string& content);

}  // namespace cicada::runtime
