// Where a run may write: the rule that a run never deletes what it did not write
// (docs/experiments.md, "Results"). A results folder or output file is made beside its target,
// in a hidden sibling `.<name>.partial-<pid>-<n>` (n counts the runs of this process), and
// renamed over it at the end; these functions decide beforehand whether the target may be
// replaced at all.
#pragma once

#include <string>
#include <vector>

namespace cicada::runtime {

// The file every committed run folder holds; only a folder with it is replaced by a later run.
inline constexpr const char* kRunFolderMarker = ".cicada-run";

// A file or folder a run reads, and where the run takes it from ("component 'ctrl' (nmpc2),
// model 'm0' (rbf_model), parameter 'file'"; may be empty), for the refusal's message.
struct RunInput {
  std::string path, reader;
  RunInput(std::string p, std::string r = "") : path(std::move(p)), reader(std::move(r)) {}  // NOLINT: a path is an input
};

// The absolute, normalised path of an --out argument ("runs/x/" and "runs/x/." are "runs/x").
// A symbolic link is the user's: the path it points to is returned (the link itself is never
// replaced); a link that points nowhere (or in a loop) is refused with a ConfigError.
std::string ResolveTarget(const std::string& path);

// Throws ConfigError naming the target unless it may become (or be replaced by) a run folder:
// it is absent, an empty folder, or a folder with the marker; and it is not "/", the home
// folder, the current folder or one of its ancestors, nor a folder holding one of `inputs`;
// its name leaves room for the staging name, and its parent folder can be written to.
void CheckRunFolderTarget(const std::string& target, const std::vector<RunInput>& inputs);

// Throws ConfigError naming the target unless an output file may be written there: it is not
// a folder or a special file, not one of `inputs`, and an existing file is replaced only when
// its name ends in `.csv` (what simulate-plant writes); its name and parent as above.
void CheckOutputFileTarget(const std::string& target, const std::vector<RunInput>& inputs);

// A fresh staging name beside target, `.<name>.partial-<pid>-<n>`, unique within this process
// (n counts up) and between processes (the pid).
std::string StagingPath(const std::string& target);

// Removes the staging leftovers `.<name>.partial-<pid>[-<n>]` beside target whose process no
// longer exists (killed hard, or by a second Ctrl-C), and those of this process (the caller holds
// the target's lock, so none of them is in use). A `.partial-<pid>[-<n>].old` (an earlier result
// moved aside during a commit that never finished) goes back to target if target is missing.
void RemoveStalePartials(const std::string& target);

// Writes content to target completely or not at all: into a staging file beside it, renamed
// over it. Throws RunError naming the staging file and the reason (the disk full, ...).
void WriteFileAtomically(const std::string& target, const std::string& content);

}  // namespace cicada::runtime
