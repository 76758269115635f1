#pragma once
// What the FMI tests share: where the FMUs are, a scratch folder per test process (its own FMU
// cache inside), archives written with libzip, and the reference results read from CSV.
#include <unistd.h>
#include <zip.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cicada/fmi/fmu.hpp"

namespace fmi_test {

namespace fs = std::filesystem;
namespace cf = cicada::fmi;

// This process's own folder, removed when it exits.
inline fs::path scratch() {
  struct Folder {
    fs::path path;
    Folder() {
      fs::create_directories(CICADA_FMI_TEST_SCRATCH);
      std::string pattern = std::string(CICADA_FMI_TEST_SCRATCH) + "/run-XXXXXX";
      path = mkdtemp(pattern.data());
    }
    ~Folder() {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  };
  static const Folder folder;
  return folder.path;
}

inline cf::OpenOptions options() {
  cf::OpenOptions o;
  o.cache_root = fs::path(CICADA_FMI_TEST_SCRATCH) / "cache";  // shared by the test processes, as a user's is
  return o;
}

inline fs::path test_fmu(const std::string& name) { return fs::path(CICADA_TEST_FMU_DIR) / (name + ".fmu"); }

// A Reference FMU, or an empty path (and a message) when ../shared/fmus is absent.
inline fs::path reference_fmu(int fmi_version, const std::string& model) {
  const fs::path p = fs::path(CICADA_REFERENCE_FMU_DIR) / ("fmi" + std::to_string(fmi_version)) / (model + ".fmu");
  if (!fs::exists(p)) return {};
  return p;
}

struct Entry {
  std::string name;
  std::string content;
  bool symlink = false;
};

// Writes a zip archive with these entries (a symlink entry's content is its target).
inline fs::path make_zip(const std::string& file_name, const std::vector<Entry>& entries) {
  const fs::path p = scratch() / file_name;
  fs::remove(p);
  int err = 0;
  zip_t* z = zip_open(p.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &err);
  if (!z) throw std::runtime_error("test: zip_open failed");
  for (const Entry& e : entries) {
    zip_source_t* src = zip_source_buffer(z, e.content.data(), e.content.size(), 0);
    const zip_int64_t i = zip_file_add(z, e.name.c_str(), src, ZIP_FL_OVERWRITE | ZIP_FL_ENC_UTF_8);
    if (i < 0) throw std::runtime_error("test: zip_file_add failed for " + e.name);
    if (e.symlink) zip_file_set_external_attributes(z, static_cast<zip_uint64_t>(i), 0, ZIP_OPSYS_UNIX, (0120777u) << 16);
  }
  if (zip_close(z) != 0) throw std::runtime_error("test: zip_close failed");
  return p;
}

// The entries of an existing archive, with some replaced or added (by name).
inline std::vector<Entry> entries_of(const fs::path& archive, const std::map<std::string, std::string>& replace = {}) {
  int err = 0;
  zip_t* z = zip_open(archive.c_str(), ZIP_RDONLY, &err);
  if (!z) throw std::runtime_error("test: cannot open " + archive.string());
  std::vector<Entry> out;
  std::map<std::string, std::string> left = replace;
  for (zip_int64_t i = 0; i < zip_get_num_entries(z, 0); ++i) {
    const std::string name = zip_get_name(z, static_cast<zip_uint64_t>(i), 0);
    zip_stat_t st;
    zip_stat_index(z, static_cast<zip_uint64_t>(i), 0, &st);
    std::string content(st.size, '\0');
    zip_file_t* f = zip_fopen_index(z, static_cast<zip_uint64_t>(i), 0);
    if (st.size) zip_fread(f, content.data(), st.size);
    zip_fclose(f);
    if (auto it = left.find(name); it != left.end()) { content = it->second; left.erase(it); }
    out.push_back({name, content});
  }
  zip_discard(z);
  for (auto& [name, content] : left) out.push_back({name, content});
  return out;
}

inline std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A CSV with a header row: column name -> values (numbers; true/false as 1/0; others NaN).
struct Table {
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;
  const std::vector<double>& column(const std::string& name) const {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) return columns[i];
    throw std::runtime_error("test: no column " + name);
  }
};

inline Table read_csv(const std::string& text) {
  Table t;
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  std::istringstream header(line);
  for (std::string cell; std::getline(header, cell, ',');) t.names.push_back(cell);
  t.columns.resize(t.names.size());
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::istringstream row(line);
    std::size_t i = 0;
    for (std::string cell; std::getline(row, cell, ',') && i < t.names.size(); ++i) {
      char* end = nullptr;
      double v = std::strtod(cell.c_str(), &end);
      if (cell == "true") v = 1;
      else if (cell == "false") v = 0;
      else if (end == cell.c_str() || *end) v = std::nan("");
      t.columns[i].push_back(v);
    }
  }
  return t;
}

}  // namespace fmi_test
