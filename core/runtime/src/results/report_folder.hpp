// A run folder's files as the report reads them: text, JSON, CSV cells kept as written (so
// that a table shows the file's own numbers), all read from the folder alone.
#pragma once

#include <string>
#include <vector>

#include "cicada/runtime/json_document.hpp"

namespace cicada::runtime {

struct TextTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  // Column c as numbers; an empty or non-numeric cell is NaN.
  std::vector<double> Numbers(size_t c) const;
  // The table of columns `cols` (in that order); a missing cell is empty.
  TextTable Columns(const std::vector<size_t>& cols) const;
};

class ReportFolder {
 public:
  explicit ReportFolder(std::string path) : path_(std::move(path)) {}
  const std::string& path() const { return path_; }
  bool Has(const std::string& name) const;
  std::string Text(const std::string& name) const;  // throws ConfigError naming the file
  Json JsonFile(const std::string& name) const;     // null when absent; ConfigError when not JSON
  TextTable Csv(const std::string& name) const;     // comma-separated, "quoted" cells allowed
  std::string ModifiedDate(const std::string& name) const;  // UTC, "YYYY-MM-DD HH:MM"

 private:
  std::string path_;
};

// A number kept to 6 significant digits (what a chart needs; the page stays small).
double Rounded(double v);

}  // namespace cicada::runtime
