#include "results/report_folder.hpp"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cicada/runtime/diagnostics.hpp"
#include "results/report_page.hpp"

namespace cicada::runtime {

namespace fs = std::filesystem;

namespace {

std::vector<std::string> CsvCells(const std::string& line) {
  std::vector<std::string> cells(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (c == '"' && quoted && i + 1 < line.size() && line[i + 1] == '"') cells.back() += '"', ++i;
    else if (c == '"') quoted = !quoted;
    else if (c == ',' && !quoted) cells.emplace_back();
    else if (c != '\r') cells.back() += c;
  }
  return cells;
}

}  // namespace

std::vector<double> TextTable::Numbers(size_t c) const {
  std::vector<double> v;
  v.reserve(rows.size());
  for (const auto& r : rows) {
    const char* s = c < r.size() ? r[c].c_str() : "";
    char* end = nullptr;
    const double x = std::strtod(s, &end);
    v.push_back(end != s && *end == '\0' ? x : NAN);
  }
  return v;
}

TextTable TextTable::Columns(const std::vector<size_t>& cols) const {
  TextTable t;
  for (size_t c : cols) t.header.push_back(c < header.size() ? header[c] : "");
  t.rows.reserve(rows.size());
  for (const auto& r : rows) {
    std::vector<std::string> row;
    row.reserve(cols.size());
    for (size_t c : cols) row.push_back(c < r.size() ? r[c] : "");
    t.rows.push_back(std::move(row));
  }
  return t;
}

bool ReportFolder::Has(const std::string& name) const {
  std::error_code ec;
  return fs::is_regular_file(fs::path(path_) / name, ec);
}

std::string ReportFolder::Text(const std::string& name) const {
  const std::string file = (fs::path(path_) / name).string();
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError({Diagnostic{file, 0, 0, "cannot read it (a report is made from a run folder's files)"}});
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Json ReportFolder::JsonFile(const std::string& name) const {
  if (!Has(name)) return nullptr;
  Json j = Json::parse(Text(name), nullptr, false);
  if (j.is_discarded())
    throw ConfigError({Diagnostic{(fs::path(path_) / name).string(), 0, 0, "not valid JSON"}});
  return j;
}

TextTable ReportFolder::Csv(const std::string& name) const {
  TextTable t;
  std::istringstream in(Text(name));
  std::string line;
  if (std::getline(in, line)) t.header = CsvCells(line);
  while (std::getline(in, line))
    if (!line.empty()) t.rows.push_back(CsvCells(line));
  return t;
}

std::string ReportFolder::ModifiedDate(const std::string& name) const {
  std::error_code ec;
  const auto t = fs::last_write_time(fs::path(path_) / name, ec);
  if (ec) return "-";
  const auto sys = std::chrono::system_clock::now() + (t - fs::file_time_type::clock::now());
  const std::time_t tt = std::chrono::system_clock::to_time_t(sys);
  std::tm tm{};
  gmtime_r(&tt, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", &tm);
  return buf;
}

double Rounded(double v) { return std::isfinite(v) ? std::strtod(NumberText(v).c_str(), nullptr) : v; }

}  // namespace cicada::runtime
