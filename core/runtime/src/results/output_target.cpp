#include "cicada/runtime/output_target.hpp"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>

#include <signal.h>
#include <unistd.h>

#include <boost/filesystem.hpp>

#include "cicada/runtime/diagnostics.hpp"
#include "cicada/runtime/file_writing.hpp"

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

std::string Reader(const RunInput& in) { return in.reader.empty() ? "" : " (" + in.reader + ")"; }

bool IsEmptyFolder(const fs::path& p) {
  boost::system::error_code ec;
  return fs::is_empty(p, ec) && !ec;
}

// ".NAME.partial-<pid>-<n>.old" beside the target, the longest sibling a run makes: a Linux pid
// has at most 7 digits (PID_MAX_LIMIT 2^22), n at most 6 (a million runs in one process).
constexpr size_t kStagingExtra = 1 + 9 + 7 + 1 + 6 + 4;

// The nearest folder of p (itself or an ancestor) that exists: where the missing ones get made.
fs::path NearestExisting(fs::path p) {
  boost::system::error_code ec;
  while (!p.empty() && !fs::exists(fs::symlink_status(p, ec)) && p != p.root_path()) p = p.parent_path();
  return p;
}

// Refuses, up front, a name the file system cannot hold once the staging suffix is added, and a
// parent folder this process cannot write in (a rename there is how the results arrive).
void CheckRoomAndAccess(const std::string& target) {
  const fs::path t(target);
  const fs::path base = NearestExisting(t.parent_path());
  long name_max = ::pathconf(base.c_str(), _PC_NAME_MAX);
  if (name_max <= 0) name_max = 255;
  const size_t name = t.filename().string().size();
  if (name + kStagingExtra > static_cast<size_t>(name_max))
    Refuse(target, "its name is " + std::to_string(name) + " characters long; with the " + std::to_string(kStagingExtra) +
                       " characters its staging name adds (.NAME.partial-PID-N.old) it would pass the file system's limit of " +
                       std::to_string(name_max) + "; give --out a name of at most " +
                       std::to_string(name_max - static_cast<long>(kStagingExtra)) + " characters");
  if (target.size() + kStagingExtra + 1 + 255 > PATH_MAX)
    Refuse(target, "the path is " + std::to_string(target.size()) +
                       " characters long; with its staging name and the files in it, it would pass the system's limit of " +
                       std::to_string(PATH_MAX) + " characters");
  boost::system::error_code ec;
  if (!fs::is_directory(base, ec)) Refuse(target, base.string() + " is not a folder");
  if (::access(base.c_str(), W_OK | X_OK) != 0)
    Refuse(target, "cannot write in " + base.string() + ": " + FileErrorText(errno));
}

bool AllDigits(const std::string& s, size_t most) {
  return !s.empty() && s.size() <= most && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

bool ProcessGone(long pid) { return pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH; }

// Is p shaped as something a run stages: a staging file (WriteFileAtomically), or a real folder
// that is empty (killed between its mkdir and the marker) or holds the marker? A link, or a folder
// of the user's that merely has such a name, is not ours to remove.
bool LooksStaged(const fs::path& p) {
  boost::system::error_code ec;
  const fs::file_status st = fs::symlink_status(p, ec);
  if (ec || fs::is_symlink(st)) return false;
  if (fs::is_regular_file(st)) return true;
  return fs::is_directory(st) && (IsEmptyFolder(p) || fs::is_regular_file(fs::symlink_status(p / kRunFolderMarker, ec)));
}

}  // namespace

std::string ResolveTarget(const std::string& path) {
  fs::path t = fs::absolute(path).lexically_normal();
  while (!t.empty() && (t.filename() == "." || t.filename().empty()) && t != t.root_path()) t = t.parent_path();
  boost::system::error_code ec;
  if (!fs::is_symlink(fs::symlink_status(t, ec))) return t.string();
  // The link is the user's: results go where it points, and the link stays as it is.
  const fs::path to = fs::canonical(t, ec);
  if (ec) {
    const fs::path says = fs::read_symlink(t, ec);
    Refuse(t.string(), "it is a symbolic link to " + says.string() +
                           ", which does not exist (or is a loop of links); create what it points to, or give --out a real path");
  }
  return to.string();
}

void CheckRunFolderTarget(const std::string& target, const std::vector<RunInput>& inputs) {
  const fs::path t = Real(target);
  if (t == t.root_path()) Refuse(target, "it is the root folder");
  if (const char* home = std::getenv("HOME"))
    if (*home && t == Real(home)) Refuse(target, "it is your home folder; give --out a folder of its own");
  boost::system::error_code ec;
  const fs::path cwd = fs::current_path(ec);
  if (!ec && IsWithin(Real(cwd), t))
    Refuse(target, "it is the current folder or one that contains it; give --out a folder of its own");
  for (const RunInput& in : inputs)
    if (!in.path.empty() && IsWithin(Real(fs::absolute(in.path)), t))
      Refuse(target, "it contains " + in.path + ", which this run reads" + Reader(in) + "; give --out another folder");
  CheckRoomAndAccess(target);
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

void CheckOutputFileTarget(const std::string& target, const std::vector<RunInput>& inputs) {
  const fs::path t = Real(target);
  for (const RunInput& in : inputs)
    if (!in.path.empty() && Real(fs::absolute(in.path)) == t)
      Refuse(target, "it is " + in.path + ", which this run reads" + Reader(in));
  CheckRoomAndAccess(target);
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
    const std::string pid_text = rest.substr(0, rest.find('-'));  // <pid>, or <pid>-<n>
    const std::string run = rest.size() > pid_text.size() ? rest.substr(pid_text.size() + 1) : "0";
    if (!AllDigits(pid_text, 9) || !AllDigits(run, 10)) continue;
    const long pid = std::stol(pid_text);
    // This process's own are stale too (the caller holds the target's lock, so none is in use): a
    // pid reused after a kill, as in containers, would otherwise collide with the next staging name.
    if (pid != ::getpid() && !ProcessGone(pid)) continue;  // a live run (or not ours to judge)
    if (!LooksStaged(it->path())) continue;
    stale.push_back(it->path());
  }
  std::sort(stale.begin(), stale.end());  // ".old" after its staging folder
  std::string removed, restored;
  for (const fs::path& p : stale) {
    boost::system::error_code e2;
    if (p.extension() == ".old" && !fs::exists(fs::symlink_status(t, e2))) {
      fs::rename(p, t, e2);  // earlier results back
      if (!e2) restored = p.filename().string();
    } else {
      fs::remove_all(p, e2);
      if (!e2) removed += (removed.empty() ? "" : ", ") + p.filename().string();
    }
  }
  // One line, so that what vanished from beside the target is never a mystery.
  std::string note;
  if (!removed.empty()) note = "removed what killed runs left beside " + target + ": " + removed;
  if (!restored.empty())
    note += (note.empty() ? "" : "; ") + std::string("moved the earlier results back from ") + restored +
            " (a replacement that never finished)";
  if (!note.empty()) std::fprintf(stderr, "note: %s\n", note.c_str());
}

std::string StagingPath(const std::string& target) {
  static std::atomic<unsigned long> runs{0};  // per process: threads with one target never share a name
  const fs::path t(target);
  return (t.parent_path() / ("." + t.filename().string() + ".partial-" + std::to_string(::getpid()) + "-" +
                             std::to_string(++runs)))
      .string();
}

void WriteFileAtomically(const std::string& target, const std::string& content) {
  const std::string tmp = StagingPath(target);
  WriteNewFile(tmp, content);  // names tmp and the reason on failure, and removes it
  if (std::rename(tmp.c_str(), target.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw RunError("cannot move " + tmp + " to " + target + ": " + FileErrorText(err));
  }
}

}  // namespace cicada::runtime
