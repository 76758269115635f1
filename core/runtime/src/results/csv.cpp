#include "cicada/runtime/csv.hpp"
#include "cicada/numerics/io/input_path.hpp"

#include <cstdlib>
#include <fstream>

#include "cicada/numerics/io/table.hpp"
#include "cicada/runtime/diagnostics.hpp"

namespace cicada::runtime {

std::vector<double> CsvTable::Column(size_t c) const {
  std::vector<double> v;
  for (auto& r : rows) v.push_back(r.at(c));
  return v;
}

CsvTable ReadCsv(const std::string& path) {
  const std::string why = numerics::UnreadableReason(path);
  if (!why.empty()) throw ConfigError({Diagnostic{path, 0, 0, why}});
  std::ifstream in(path);
  if (!in) throw ConfigError({Diagnostic{path, 0, 0, "cannot read the file"}});
  CsvTable t;
  std::string line;
  int ln = 0;
  while (std::getline(in, line)) {
    ++ln;
    if (line.empty() || line[0] == '#') continue;
    auto cells = numerics::SplitCsvLine(line);
    if (t.header.empty()) {
      t.header = cells;
      continue;
    }
    if (cells.size() != t.header.size())
      throw ConfigError({Diagnostic{path, ln, 1, "expected " + std::to_string(t.header.size()) + " columns, found " +
                                                     std::to_string(cells.size())}});
    std::vector<double> row;
    int col = 1;
    for (auto& c : cells) {
      char* end = nullptr;
      double v = std::strtod(c.c_str(), &end);
      if (c.empty() || (end && *end != '\0' && *end != ' '))
        throw ConfigError({Diagnostic{path, ln, col, "not a number: '" + c + "'"}});
      row.push_back(v);
      col += static_cast<int>(c.size()) + 1;
    }
    t.rows.push_back(std::move(row));
  }
  if (t.header.empty()) throw ConfigError({Diagnostic{path, 0, 0, "empty file: expected a header row"}});
  return t;
}

}  // namespace cicada::runtime
