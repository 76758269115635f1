#include "cicada/runtime/run_folder.hpp"

#include <cerrno>

#include <sys/stat.h>

#include <boost/filesystem.hpp>

#include "cicada/runtime/diagnostics.hpp"
#include "cicada/runtime/file_writing.hpp"
#include "cicada/runtime/interrupt.hpp"
#include "cicada/runtime/output_target.hpp"

namespace cicada::runtime {

namespace fs = boost::filesystem;

namespace {

// The parent folder of target, made if missing; the lock file lives there.
const std::string& WithParent(const std::string& target) {
  const fs::path parent = fs::path(target).parent_path();
  boost::system::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw RunError("cannot create folder " + parent.string() + ": " + FileErrorText(ec.value()));
  return target;
}

// target, after the checks that need no lock: refused before the parent folder is made.
const std::string& Checked(const std::string& target, const std::vector<RunInput>& inputs) {
  CheckRunFolderTarget(target, inputs);
  return target;
}

}  // namespace

RunFolder::RunFolder(const std::string& target, const std::vector<RunInput>& inputs)
    : target_(ResolveTarget(target)), inputs_(inputs), lock_(WithParent(Checked(target_, inputs_))) {
  CheckRunFolderTarget(target_, inputs_);  // again, now that no other run can change it
  RemoveStalePartials(target_);
  staging_ = StagingPath(target_);
  if (::mkdir(staging_.c_str(), 0755) != 0)
    throw RunError("cannot create folder " + staging_ + ": " + FileErrorText(errno));
  made_ = true;
  stop_slot_ = RegisterStopFolder(staging_);  // a second signal removes it before it ends the process
  try {
    Write(kRunFolderMarker, "This folder was written by cicada; a later run with the same --out may replace it.\n");
  } catch (...) {  // no destructor runs for an object that was never made
    boost::system::error_code ec;
    ReleaseStopFolder(stop_slot_);
    fs::remove_all(staging_, ec);
    throw;
  }
}

RunFolder::~RunFolder() {
  if (made_ && !committed_) {
    boost::system::error_code ec;
    fs::remove_all(staging_, ec);
  }
  ReleaseStopFolder(stop_slot_);
}

std::string RunFolder::PathOf(const std::string& name) const { return (fs::path(staging_) / name).string(); }

void RunFolder::Write(const std::string& name, const std::string& content) {
  WriteNewFile(PathOf(name), content);  // a full disk names the staging file and ENOSPC
}

void RunFolder::Commit() {
  ThrowIfStopRequested();
  CheckRunFolderTarget(target_, inputs_);  // again: something may have appeared there meanwhile
  boost::system::error_code ec;
  fs::path old;
  if (fs::exists(target_)) {
    old = fs::path(staging_ + ".old");
    fs::remove_all(old, ec);
    fs::rename(target_, old, ec);
    if (ec) throw RunError("cannot replace " + target_ + ": " + FileErrorText(ec.value()));
  }
  fs::rename(staging_, target_, ec);
  if (ec) {
    const int err = ec.value();
    if (!old.empty()) fs::rename(old, target_, ec);
    throw RunError("cannot move results into " + target_ + ": " + FileErrorText(err));
  }
  committed_ = true;
  ReleaseStopFolder(stop_slot_);
  stop_slot_ = -1;
  if (!old.empty()) fs::remove_all(old, ec);
}

}  // namespace cicada::runtime
