#include "cicada/numerics/io/table.hpp"
#include "cicada/numerics/io/input_path.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace cicada::numerics {

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (quoted) {
      if (ch == '"' && i + 1 < line.size() && line[i + 1] == '"') cur += '"', ++i;
      else if (ch == '"') quoted = false;
      else cur += ch;
    } else if (ch == '"') {
      quoted = true;
    } else if (ch == ',') {
      out.push_back(cur), cur.clear();
    } else if (ch != '\r') {
      cur += ch;
    }
  }
  out.push_back(cur);
  return out;
}

namespace {
std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t"), e = s.find_last_not_of(" \t");
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

std::string Where(const NumericTable& t, int line, size_t col) {
  return t.path + ":" + std::to_string(line) + ": column " + std::to_string(col + 1) + " ('" +
         (col < t.header.size() ? t.header[col] : std::string("?")) + "')";
}
}  // namespace

std::vector<std::string> SplitNameList(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ','))
    if (std::string name = Trim(item); !name.empty()) out.push_back(name);
  return out;
}

TableColumns ReadTableColumns(const std::string& file, const std::string& time_column, const std::string& columns_text,
                              int expected, const std::string& count_parameter) {
  if (file.empty()) throw std::invalid_argument("parameter 'file' is empty: name a CSV file");
  TableColumns r{ReadNumericTable(file), "", SplitNameList(columns_text)};
  if (r.table.header.empty() || r.table.rows.empty()) throw std::invalid_argument(file + ": no data rows");
  r.time = time_column.empty() ? r.table.header.front() : time_column;
  if (r.columns.empty())
    for (auto& h : r.table.header)
      if (h != r.time) r.columns.push_back(h);
  if (static_cast<int>(r.columns.size()) != expected)
    throw std::invalid_argument("parameters 'columns' and '" + count_parameter + "': " +
                                std::to_string(r.columns.size()) + " column(s) chosen from " + file + ", but " +
                                count_parameter + " = " + std::to_string(expected));
  return r;
}

int NumericTable::Find(const std::string& name) const {
  for (size_t c = 0; c < header.size(); ++c)
    if (header[c] == name) return static_cast<int>(c);
  return -1;
}

NumericTable ReadNumericTable(const std::string& path) {
  const std::string why = UnreadableReason(path);
  if (!why.empty()) throw std::invalid_argument(path + ": " + why);
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot read the file");
  NumericTable t;
  t.path = path;
  std::string line;
  int ln = 0;
  while (std::getline(in, line)) {
    ++ln;
    if (Trim(line).empty() || line[0] == '#') continue;
    std::vector<std::string> cells = SplitCsvLine(line);
    for (auto& c : cells) c = Trim(c);
    if (t.header.empty()) {
      t.header = std::move(cells);
      continue;
    }
    if (cells.size() != t.header.size())
      throw std::invalid_argument(path + ":" + std::to_string(ln) + ": expected " + std::to_string(t.header.size()) +
                                  " columns (as the header), found " + std::to_string(cells.size()));
    std::vector<double> row(cells.size());
    for (size_t c = 0; c < cells.size(); ++c) {
      char* end = nullptr;
      errno = 0;
      row[c] = std::strtod(cells[c].c_str(), &end);
      if (cells[c].empty() || *end != '\0' || !std::isfinite(row[c]))
        throw std::invalid_argument(Where(t, ln, c) + ": not a finite number: '" + cells[c] + "'");
    }
    t.rows.push_back(std::move(row));
    t.lines.push_back(ln);
  }
  if (t.header.empty()) throw std::invalid_argument(path + ": empty file, expected a header row");
  return t;
}

TablePlayer::TablePlayer(const NumericTable& table, const std::string& time_column,
                         const std::vector<std::string>& columns, Interpolation mode, bool repeat)
    : columns_(columns.size()), mode_(mode), repeat_(repeat) {
  auto column = [&](const std::string& name) {
    const int c = table.Find(name);
    if (c < 0) {
      std::string have;
      for (auto& h : table.header) have += (have.empty() ? "" : ", ") + h;
      throw std::invalid_argument(table.path + ": no column '" + name + "' (the header has: " + have + ")");
    }
    return static_cast<size_t>(c);
  };
  const size_t tc = column(time_column);
  std::vector<size_t> idx;
  for (auto& name : columns) idx.push_back(column(name));
  const size_t need = repeat ? 2 : 1;
  if (table.rows.size() < need)
    throw std::invalid_argument(table.path + ": " + std::to_string(table.rows.size()) + " data row(s), need at least " +
                                std::to_string(need) + (repeat ? " to repeat the table" : ""));
  for (size_t r = 0; r < table.rows.size(); ++r) {
    const double t = table.rows[r][tc];
    if (r > 0 && !(t > time_.back()))
      throw std::invalid_argument(Where(table, table.lines[r], tc) + ": time " + std::to_string(t) +
                                  " does not increase (previous row has " + std::to_string(time_.back()) + ")");
    time_.push_back(t);
    for (size_t c : idx) values_.push_back(table.rows[r][c]);
  }
  if (repeat) {
    const size_t n = time_.size();
    period_ = time_[n - 1] - time_[0] + (time_[n - 1] - time_[n - 2]);
  }
}

size_t TablePlayer::Locate(double t) const {
  size_t i = hint_ < time_.size() ? hint_ : 0;
  if (time_[i] <= t && (i + 1 == time_.size() || t < time_[i + 1])) return i;
  if (i + 1 < time_.size() && time_[i + 1] <= t && (i + 2 == time_.size() || t < time_[i + 2])) return hint_ = i + 1;
  const auto it = std::upper_bound(time_.begin(), time_.end(), t);
  return hint_ = static_cast<size_t>(it - time_.begin()) - 1;
}

void TablePlayer::Sample(double t, double* y) const {
  const size_t n = time_.size(), m = columns_;
  if (repeat_) t = time_[0] + std::fmod(std::fmod(t - time_[0], period_) + period_, period_);
  if (t <= time_[0] && !repeat_) {
    std::copy(values_.begin(), values_.begin() + m, y);
    return;
  }
  if (t >= time_[n - 1] && !repeat_) {
    std::copy(values_.end() - m, values_.end(), y);
    return;
  }
  const size_t i = t < time_[0] ? 0 : Locate(t);
  const double* a = values_.data() + i * m;
  if (mode_ == Interpolation::kZeroOrderHold) {
    std::copy(a, a + m, y);
    return;
  }
  // The segment after row i: to row i + 1, or (repeating, after the last row) back to row 0.
  const bool wrap = i + 1 == n;
  const double* b = wrap ? values_.data() : a + m;
  const double t1 = wrap ? time_[0] + period_ : time_[i + 1];
  const double w = (t - time_[i]) / (t1 - time_[i]);
  for (size_t c = 0; c < m; ++c) y[c] = a[c] + w * (b[c] - a[c]);
}

}  // namespace cicada::numerics
