#include "cicada/runtime/output_target.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <fstream>

#include <signal.h>
#include <unistd.h>

#include <boost/filesystem.hpp>

#include "cicada/runtime/diagnostics.hpp"

namespace cicada::runtime {

namespace fs = boost::filesystem;

namespace {

// Symbolic links resolved as far as the path exists, so that "is inside" compares real folders.
fs::path Real(const fs::path& p) {
  boost::system::error_code ec;
  fs::path r = fs::weakly_canonical(p, ec);
  return ec ? p : r;
}

// Is p the folder dir or inside it (whole components compared)?
bool IsWithin(const fs::path& p, const fs::path& dir) {
  auto pi = p.begin();
  for (auto di = dir.begin(); di != dir.end(); ++di, ++pi)
    if (pi == p.end() || *pi != *di) return false;
  return true;
}

[[noreturn]] void Refuse(const std::string& target, const std::string& why) {
  throw ConfigError("refusing to write results to " + target + ": " + why);
}

bool IsEmptyFolder(const fs::path& p) {
  boost::system::error_code ec;
  return fs::is_empty(p, ec) && !ec;
}

bool ProcessGone(long pid) { return pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH; }

}  // namespace

std::string ResolveTarget(const std::string& path) {
  fs::path t = fs::absolute(path).lexically_normal();
  while (!t.empty() && (t.filename() == "." || t.filename().empty()) && t != t.root_path()) t = t.parent_path();
  return t.string();
}

void CheckRunFolderTarget(const std::string& target, const std::vector<std::string>& inputs) {
  const fs::path t = Real(target);
  if (t == t.root_path()) Refuse(target, "it is the root folder");
  if (const char* home = std::getenv("HOME"))
    if (*home && t == Real(home)) Refuse(target, "it is your home folder; give --out a folder of its own");
  boost::system::error_code ec;
  const fs::path cwd = fs::current_path(ec);
  if (!ec && IsWithin(Real(cwd), t))
    Refuse(target, "it is the current folder or one that contains it; give --out a folder of its own");
  for (const std::string& in : inputs)
    if (!in.empty() && IsWithin(Real(fs::absolute(in)), t))
      Refuse(target, "it contains " + in + ", which this run reads");
  const fs::file_status st = fs::status(t, ec);
  if (!fs::exists(st)) return;
  if (!fs::is_directory(st)) Refuse(target, "it exists and is not a folder");
  if (fs::exists(t / kRunFolderMarker) || IsEmptyFolder(t)) return;
  if (fs::exists(t / "metrics.json") && fs::exists(t / "config.resolved.json"))
    Refuse(target, std::string("it looks like the results of an older cicada, without the marker file ") +
                       kRunFolderMarker + "; to let this run replace it, create the marker (touch " +
                       (t / kRunFolderMarker).string() + "), or choose another --out");
  Refuse(target, std::string("it exists and is not a cicada run folder (no ") + kRunFolderMarker +
                     " in it); choose another --out, or remove it yourself");
}

void CheckOutputFileTarget(const std::string& target, const std::vector<std::string>& inputs) {
  const fs::path t = Real(target);
  for (const std::string& in : inputs)
    if (!in.empty() && Real(fs::absolute(in)) == t) Refuse(target, "it is " + in + ", which this run reads");
  boost::system::error_code ec;
  const fs::file_status st = fs::status(t, ec);
  if (!fs::exists(st)) return;
  if (fs::is_directory(st)) Refuse(target, "it is a folder; give --out a file name");
  if (!fs::is_regular_file(st)) Refuse(target, "it exists and is not a regular file");
  if (t.extension() != ".csv") Refuse(target, "it exists and is not a .csv file; choose another --out");
}

void RemoveStalePartials(const std::string& target) {
  const fs::path t(target), parent = t.parent_path();
  const std::string prefix = "." + t.filename().string() + ".partial-";
  boost::system::error_code ec;
  fs::directory_iterator it(parent, ec), end;
  std::vector<fs::path> stale;
  for (; !ec && it != end; it.increment(ec)) {
    const std::string n = it->path().filename().string();
    if (n.compare(0, prefix.size(), prefix) != 0) continue;
    std::string rest = n.substr(prefix.size());
    const bool old = rest.size() > 4 && rest.compare(rest.size() - 4, 4, ".old") == 0;
    if (old) rest.resize(rest.size() - 4);
    if (rest.empty() || !std::all_of(rest.begin(), rest.end(), ::isdigit) || rest.size() > 9) continue;
    const long pid = std::stol(rest);
    if (pid != ::getpid() && !ProcessGone(pid)) continue;  // a live run (or not ours to judge)
    stale.push_back(it->path());
  }
  std::sort(stale.begin(), stale.end());  // ".old" after its staging folder
  for (const fs::path& p : stale) {
    boost::system::error_code e2;
    if (p.extension() == ".old" && !fs::exists(fs::symlink_status(t, e2))) fs::rename(p, t, e2);  // earlier results back
    else fs::remove_all(p, e2);
  }
}

void WriteFileAtomically(const std::string& target, const std::string& content) {
  const fs::path t(target);
  const fs::path tmp = t.parent_path() / ("." + t.filename().string() + ".partial-" + std::to_string(::getpid()));
  boost::system::error_code ec;
  {
    std::ofstream out(tmp.string(), std::ios::binary);
    out << content;
    out.close();
    if (!out) {
      fs::remove(tmp, ec);
      throw RunError("cannot write " + target);
    }
  }
  fs::rename(tmp, t, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw RunError("cannot write " + target + ": " + ec.message());
  }
}

}  // namespace cicada::runtime
