#include "cicada/runtime/run_folder.hpp"

#include <fstream>

#include <unistd.h>

#include <boost/filesystem.hpp>

#include "cicada/runtime/diagnostics.hpp"
#include "cicada/runtime/interrupt.hpp"
#include "cicada/runtime/output_target.hpp"

namespace cicada::runtime {

namespace fs = boost::filesystem;

RunFolder::RunFolder(const std::string& target, const std::vector<std::string>& inputs)
    : target_(ResolveTarget(target)), inputs_(inputs) {
  CheckRunFolderTarget(target_, inputs_);
  fs::path t(target_);
  fs::path parent = t.parent_path();
  boost::system::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw RunError("cannot create folder " + parent.string() + ": " + ec.message());
  RemoveStalePartials(target_);
  staging_ = (parent / ("." + t.filename().string() + ".partial-" + std::to_string(::getpid()))).string();
  fs::create_directory(staging_, ec);
  if (ec) throw RunError("cannot create folder " + staging_ + ": " + ec.message());
  stop_slot_ = RegisterStopFolder(staging_);  // a second signal removes it before it ends the process
  Write(kRunFolderMarker, "This folder was written by cicada; a later run with the same --out may replace it.\n");
}

RunFolder::~RunFolder() {
  if (!committed_) {
    boost::system::error_code ec;
    fs::remove_all(staging_, ec);
  }
  ReleaseStopFolder(stop_slot_);
}

std::string RunFolder::PathOf(const std::string& name) const { return (fs::path(staging_) / name).string(); }

void RunFolder::Write(const std::string& name, const std::string& content) {
  std::ofstream out(PathOf(name), std::ios::binary);
  out << content;
  out.close();
  if (!out) throw RunError("cannot write " + (fs::path(target_) / name).string());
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
    if (ec) throw RunError("cannot replace " + target_ + ": " + ec.message());
  }
  fs::rename(staging_, target_, ec);
  if (ec) {
    if (!old.empty()) fs::rename(old, target_, ec);
    throw RunError("cannot move results into " + target_);
  }
  committed_ = true;
  ReleaseStopFolder(stop_slot_);
  stop_slot_ = -1;
  if (!old.empty()) fs::remove_all(old, ec);
}

}  // namespace cicada::runtime
