// A results folder that appears complete or not at all: files are written into a hidden sibling
// folder, which replaces the target only on Commit(). Without Commit() (an error, an exception,
// an interrupt), the destructor removes it and any earlier results stay as they were.
//
// A run never deletes what it did not write: the target must be absent, an empty folder, or an
// earlier run folder (it holds the marker kRunFolderMarker, which every committed folder gets);
// "/", the home folder, the current folder and its ancestors, and a folder holding one of the
// run's inputs are refused (output_target.hpp).
#pragma once

#include <string>
#include <vector>

namespace cicada::runtime {

class RunFolder {
 public:
  // inputs: files the run reads (the config), which the target must not contain. Throws
  // ConfigError naming the target when it may not be replaced, RunError if it cannot be created.
  explicit RunFolder(const std::string& target, const std::vector<std::string>& inputs = {});
  ~RunFolder();
  RunFolder(const RunFolder&) = delete;
  RunFolder& operator=(const RunFolder&) = delete;

  void Write(const std::string& name, const std::string& content);  // throws RunError
  std::string PathOf(const std::string& name) const;
  const std::string& staging() const { return staging_; }
  const std::string& target() const { return target_; }
  void Commit();  // throws RunError, Interrupted (a stop requested before the rename)

 private:
  std::string target_, staging_;
  std::vector<std::string> inputs_;
  bool committed_ = false;
  int stop_slot_ = -1;  // RegisterStopFolder's slot for the staging folder
};

}  // namespace cicada::runtime
