#include "cicada/runtime/run_list.hpp"

#include <signal.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cicada/runtime/diagnostics.hpp"

namespace cicada::runtime {
namespace {

namespace fs = std::filesystem;


bool AllDigits(const std::string& s) {
  return !s.empty() && s.size() <= 10 && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// Same test as the runtime's stale-staging sweep: only a pid that no longer exists is dead.
bool ProcessGone(long pid) { return pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH; }

std::string UtcDate(fs::file_time_type t) {
  const auto sys = std::chrono::system_clock::now() + (t - fs::file_time_type::clock::now());
  const std::time_t tt = std::chrono::system_clock::to_time_t(sys);
  std::tm tm{};
  gmtime_r(&tt, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M", &tm);
  return buf;
}

std::string ModifiedDate(const fs::path& p) {
  std::error_code ec;
  const auto t = fs::last_write_time(p, ec);
  return ec ? "-" : UtcDate(t);
}

// metrics.json of a committed folder, or null when it is missing or unreadable.
Json ReadMetrics(const fs::path& folder) {
  std::ifstream in(folder / "metrics.json");
  if (!in) return nullptr;
  std::stringstream ss;
  ss << in.rdbuf();
  Json m = Json::parse(ss.str(), nullptr, false);
  return m.is_object() ? m : Json(nullptr);
}

// The best fitness of a tune or fit, else the outcome of a simulate, else "-".
std::string ResultText(const Json& m) {
  if (m.contains("best_fitness") && m["best_fitness"].is_number()) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", m["best_fitness"].get<double>());
    return buf;
  }
  if (m.contains("outcome") && m["outcome"].is_object() && m["outcome"].contains("reason") &&
      m["outcome"]["reason"].is_string())
    return m["outcome"]["reason"].get<std::string>();
  return "-";
}

Json Row(const std::string& name, const std::string& date, const std::string& task, const std::string& result,
         const std::string& status) {
  return Json{{"name", name}, {"date", date}, {"task", task}, {"result", result}, {"status", status}};
}

Json CompleteRow(const fs::path& p) {
  const Json m = ReadMetrics(p);
  if (m.is_null()) return nullptr;
  const std::string task = m.contains("task") && m["task"].is_string() ? m["task"].get<std::string>() : "-";
  return Row(p.filename().string(), ModifiedDate(p / "metrics.json"), task, ResultText(m), "complete");
}

// ".NAME.checkpoint" or ".NAME.partial-<pid>-<n>[.old]": the row it stands for, or null.
Json HiddenRow(const fs::path& p) {
  const std::string n = p.filename().string();
  const std::string ck = ".checkpoint";
  if (n.size() > ck.size() + 1 && n.compare(n.size() - ck.size(), ck.size(), ck) == 0)
    return Row(n.substr(1, n.size() - ck.size() - 1), ModifiedDate(p), "-", "-", "resumable");
  const size_t at = n.rfind(".partial-");
  if (at == std::string::npos || at == 0) return nullptr;
  std::string rest = n.substr(at + 9);
  if (rest.size() > 4 && rest.compare(rest.size() - 4, 4, ".old") == 0) rest.resize(rest.size() - 4);
  const size_t dash = rest.find('-');
  const std::string pid = rest.substr(0, dash), seq = dash == std::string::npos ? "0" : rest.substr(dash + 1);
  if (!AllDigits(pid) || !AllDigits(seq)) return nullptr;
  const std::string status = ProcessGone(std::stol(pid)) ? "stale partial" : "running";
  return Row(n.substr(1, at - 1), ModifiedDate(p), "-", "-", status);
}

}  // namespace

Json ListRuns(const std::string& dir) {
  std::error_code ec;
  const fs::file_status st = fs::status(dir, ec);
  if (!fs::exists(st)) throw ConfigError({Diagnostic{dir, 0, 0, "no such folder (cicada runs [DIR]; the default is runs/)"}});
  if (!fs::is_directory(st)) throw ConfigError({Diagnostic{dir, 0, 0, "not a folder"}});
  Json rows = Json::array();
  fs::directory_iterator it(dir, ec), end;
  if (ec) throw ConfigError({Diagnostic{dir, 0, 0, "cannot read the folder"}});
  for (; !ec && it != end; it.increment(ec)) {
    const fs::path& p = it->path();
    std::error_code kind_ec;  // apart from ec, which ends the loop
    Json row = p.filename().string()[0] == '.' ? HiddenRow(p) : fs::is_directory(p, kind_ec) ? CompleteRow(p) : Json();
    if (!row.is_null()) rows.push_back(std::move(row));
  }
  std::sort(rows.begin(), rows.end(), [](const Json& a, const Json& b) {
    return std::tie(a["name"].get_ref<const std::string&>(), a["status"].get_ref<const std::string&>()) <
           std::tie(b["name"].get_ref<const std::string&>(), b["status"].get_ref<const std::string&>());
  });
  return rows;
}

std::string RunTable(const Json& rows) {
  const char* keys[] = {"name", "date", "task", "result", "status"};
  size_t width[5] = {4, 4, 4, 6, 6};
  for (const Json& r : rows)
    for (int k = 0; k < 5; ++k) width[k] = std::max(width[k], r[keys[k]].get_ref<const std::string&>().size());
  auto line = [&](auto cell) {
    std::string s;
    for (int k = 0; k < 5; ++k) {
      const std::string c = cell(k);
      s += k == 4 ? c : c + std::string(width[k] - c.size() + 2, ' ');
    }
    return s + "\n";
  };
  std::string out = line([&](int k) { return std::string(keys[k]); });
  for (const Json& r : rows) out += line([&](int k) { return r[keys[k]].get<std::string>(); });
  return out;
}

}  // namespace cicada::runtime
