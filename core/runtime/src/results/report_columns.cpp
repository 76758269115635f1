// A CSV file as the report shows it: its columns as a chart (thinned), or its cells as a table.
#include <cmath>
#include <cstdlib>

#include "cicada/runtime/report.hpp"
#include "results/report_sections.hpp"

namespace cicada::runtime {

namespace {
bool LooksNumeric(const std::string& s) {
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return !s.empty() && end && *end == '\0';
}
}  // namespace

std::string SignalOf(const std::string& header) { return header.substr(0, header.find_first_of(" [(")); }

std::string UnitOf(const std::string& header) {
  const size_t open = header.rfind(" [");
  if (open == std::string::npos || header.back() != ']') return "";
  return header.substr(open + 2, header.size() - open - 3);
}

std::string LegendLabel(const std::string& header) {
  const bool unitless = header.size() > 3 && header.compare(header.size() - 3, 3, " []") == 0;
  return unitless ? header.substr(0, header.size() - 3) : header;
}

ReportChart ColumnsChart(const TextTable& table, const std::string& title, size_t intervals) {
  ReportChart c;
  c.title = title;
  for (const auto& h : table.header) c.labels.push_back(LegendLabel(h));
  if (!table.header.empty()) c.xlabel = c.labels[0];
  const std::vector<double> x = table.Numbers(0);
  std::vector<std::vector<double>> ys;
  for (size_t k = 1; k < table.header.size(); ++k) ys.push_back(table.Numbers(k));
  for (size_t r : ThinnedRows(ys, x.size(), intervals)) {
    if (std::isnan(x[r])) continue;
    Json row = Json::array({Rounded(x[r])});
    for (const auto& y : ys) row.push_back(std::isfinite(y[r]) ? Json(Rounded(y[r])) : Json());
    c.rows.push_back(std::move(row));
  }
  return c;
}

std::string HtmlTable(const TextTable& table) {
  std::string h = "<div style=\"overflow-x:auto\"><table>\n<tr>";
  for (const auto& cell : table.header) h += "<th>" + HtmlEscaped(cell) + "</th>";
  h += "</tr>\n";
  for (const auto& r : table.rows) {
    h += "<tr>";
    for (const auto& cell : r)
      h += (LooksNumeric(cell) ? "<td class=\"num\">" : "<td>") + HtmlEscaped(cell) + "</td>";
    h += "</tr>\n";
  }
  return h + "</table></div>\n";
}

}  // namespace cicada::runtime
