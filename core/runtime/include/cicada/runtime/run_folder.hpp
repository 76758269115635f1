// A results folder that appears complete or not at all: files are written into a hidden sibling
// folder (`.<name>.partial-<pid>-<n>`, unique per run), which replaces the target only on
// Commit(). Without Commit() (an error, an exception, an interrupt), the destructor removes it
// and any earlier results stay as they were. While it exists, it holds the target's lock
// (target_lock.hpp): a second RunFolder for the same target, in any process or thread, is refused.
//
// A run never deletes what it did not write: the target must be absent, an empty folder, or an
// earlier run folder (it holds the marker kRunFolderMarker, which every committed folder gets);
// "/", the home folder, the current folder and its ancestors, and a folder holding one of the
// run's inputs are refused (output_target.hpp). A target that is a symbolic link is written
// where the link points; the link stays.
#pragma once

#include <string>
#include <vector>

#include "cicada/runtime/output_target.hpp"
#include "cicada/runtime/target_lock.hpp"

namespace cicada::runtime {

class RunFolder {
 public:
  // inputs: files the run reads (the config, the files components read: run_inputs.hpp), which
  // the target must not contain. Throws ConfigError naming the target when it may not be
  // replaced or another run holds it, RunError if it cannot be created.
  explicit RunFolder(const std::string& target, const std::vector<RunInput>& inputs = {});
  ~RunFolder();
  RunFolder(const RunFolder&) = delete;
  RunFolder& operator=(const RunFolder&) = delete;

  void Write(const std::string& name, const std::string& content);  // throws RunError
  std::string PathOf(const std::string& name) const;
  const std::string& staging() const { return staging_; }
  const std::string& target() const { return target_; }
  void Commit();  // throws RunError, Interrupted (a stop requested before the rename)
  // Whether the plots write gnuplot scripts and PNGs here (--plots png or all; plots.hpp).
  bool png_plots() const { return png_plots_; }
  void set_png_plots(bool on) { png_plots_ = on; }

 private:
  std::string target_;  // resolved: where a symbolic link points
  std::vector<RunInput> inputs_;
  TargetLock lock_;     // after target_ and inputs_: made from them
  std::string staging_;
  bool made_ = false, committed_ = false;
  bool png_plots_ = true;
  int stop_slot_ = -1;  // RegisterStopFolder's slot for the staging folder
};

}  // namespace cicada::runtime
