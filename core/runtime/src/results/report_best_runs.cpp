// A compare's best runs overlaid: each method's timeseries_<method>.csv (its best run's logged
// signals), one panel per signal as a simulate's page groups them (the objective's pair and each
// tracking pair together, then every other signal alone), each method's columns in it as "<method>: <column>". A column
// with the same cells in every method's file (the reference they all track) is drawn once.
#include <algorithm>
#include <cmath>
#include <map>

#include "cicada/runtime/method_files.hpp"
#include "cicada/runtime/report.hpp"
#include "results/report_sections.hpp"

namespace cicada::runtime {

namespace {

struct MethodSeries {
  std::string method;
  TextTable table;
};

// One drawn series: column `column` of method `method`'s table.
struct Series {
  size_t method, column;
  std::string label;
};

// The panels, as lists of signal names: the objective's pair (config.resolved.json's
// task.objective) and the tracking pairs of the first method's runs, then every other signal in
// order of first appearance over the methods' files.
std::vector<std::vector<std::string>> PanelSignals(const std::vector<MethodSeries>& ms, const Json& methods,
                                                   const Json& config) {
  std::vector<std::vector<std::string>> panels;
  std::vector<std::string> placed;
  Json pairs = Json::array();
  const Json task = config.is_object() ? config.value("task", Json::object()) : Json::object();
  if (task.is_object() && task.contains("objective")) pairs.push_back(task["objective"]);
  const Json runs = methods[0].value("runs", Json::array());
  if (runs.is_array() && !runs.empty() && runs[0].is_object())
    for (const Json& p : runs[0].value("tracking", Json::array())) pairs.push_back(p);
  for (const Json& p : pairs) {
    std::vector<std::string> panel;
    for (const char* k : {"reference", "output"}) {
      const std::string s = p.is_object() && p.contains(k) && p[k].is_string() ? p[k].get<std::string>() : "";
      if (!s.empty() && std::find(placed.begin(), placed.end(), s) == placed.end()) panel.push_back(s), placed.push_back(s);
    }
    if (!panel.empty()) panels.push_back(panel);
  }
  for (const MethodSeries& m : ms)
    for (size_t c = 1; c < m.table.header.size(); ++c) {
      const std::string s = SignalOf(m.table.header[c]);
      if (std::find(placed.begin(), placed.end(), s) == placed.end()) panels.push_back({s}), placed.push_back(s);
    }
  return panels;
}

bool SameCells(const TextTable& a, size_t ca, const TextTable& b, size_t cb) {
  if (a.rows.size() != b.rows.size()) return false;
  for (size_t r = 0; r < a.rows.size(); ++r) {
    const std::string* x = ca < a.rows[r].size() ? &a.rows[r][ca] : nullptr;
    const std::string* y = cb < b.rows[r].size() ? &b.rows[r][cb] : nullptr;
    if (!x || !y || *x != *y || a.rows[r][0] != b.rows[r][0]) return false;
  }
  return true;
}

// The series of one panel: per column header (in the first file that has it), each method's
// column, or one unprefixed series when every method's file holds the same cells.
std::vector<Series> PanelSeries(const std::vector<MethodSeries>& ms, const std::vector<std::string>& signals) {
  std::vector<std::string> headers;
  for (const MethodSeries& m : ms)
    for (size_t c = 1; c < m.table.header.size(); ++c)
      if (std::find(signals.begin(), signals.end(), SignalOf(m.table.header[c])) != signals.end() &&
          std::find(headers.begin(), headers.end(), m.table.header[c]) == headers.end())
        headers.push_back(m.table.header[c]);
  std::vector<Series> out;
  for (const std::string& h : headers) {
    std::vector<Series> each;
    for (size_t k = 0; k < ms.size(); ++k) {
      const auto& hd = ms[k].table.header;
      const auto it = std::find(hd.begin() + 1, hd.end(), h);
      if (it != hd.end()) each.push_back({k, size_t(it - hd.begin()), ms[k].method + ": " + LegendLabel(h)});
    }
    bool shared = each.size() == ms.size() && ms.size() > 1;
    for (size_t i = 1; shared && i < each.size(); ++i)
      shared = SameCells(ms[each[0].method].table, each[0].column, ms[each[i].method].table, each[i].column);
    if (shared) out.push_back({each[0].method, each[0].column, LegendLabel(h)});
    else out.insert(out.end(), each.begin(), each.end());
  }
  return out;
}

// The panel's chart: each method's series thinned on its own rows, merged on t (a row where a
// method kept no sample has a gap there, which the chart bridges).
ReportChart PanelChart(const std::vector<MethodSeries>& ms, const std::vector<Series>& series, const std::string& title) {
  ReportChart c;
  c.title = title;
  c.xlabel = LegendLabel(ms[series[0].method].table.header[0]);
  c.labels = {c.xlabel};
  std::string unit = UnitOf(ms[series[0].method].table.header[series[0].column]);
  for (const Series& s : series) {
    c.labels.push_back(s.label);
    if (UnitOf(ms[s.method].table.header[s.column]) != unit) unit.clear();
  }
  c.ylabel = unit.empty() ? "" : "[" + unit + "]";
  const size_t intervals = std::clamp<size_t>(600 / series.size(), 20, 600);
  std::map<double, Json> rows;  // by t
  for (size_t k = 0; k < ms.size(); ++k) {
    std::vector<size_t> mine;
    std::vector<std::vector<double>> ys;
    for (size_t i = 0; i < series.size(); ++i)
      if (series[i].method == k) mine.push_back(i), ys.push_back(ms[k].table.Numbers(series[i].column));
    if (mine.empty()) continue;
    const std::vector<double> t = ms[k].table.Numbers(0);
    for (size_t r : ThinnedRows(ys, t.size(), intervals)) {
      if (std::isnan(t[r])) continue;
      Json& row = rows[t[r]];
      if (row.is_null()) row = Json::array({Rounded(t[r])}), row.get_ref<Json::array_t&>().resize(series.size() + 1);
      for (size_t j = 0; j < mine.size(); ++j)
        if (std::isfinite(ys[j][r])) row[mine[j] + 1] = Rounded(ys[j][r]);
    }
  }
  for (auto& [t, row] : rows) c.rows.push_back(std::move(row));
  return c;
}

}  // namespace

void AddBestRunsOverlay(ReportPage& page, const ReportFolder& folder, const Json& m, const Json& config) {
  const Json methods = m.value("methods", Json::array());
  if (!methods.is_array()) return;
  std::vector<MethodSeries> ms;
  for (const Json& method : methods) {
    if (!method.is_object() || !method.contains("name") || !method["name"].is_string()) continue;
    const std::string name = method["name"].get<std::string>(), file = MethodTimeSeriesFile(name);
    if (!folder.Has(file)) continue;
    TextTable t = folder.Csv(file);
    if (t.header.size() > 1) ms.push_back({name, std::move(t)});
  }
  if (ms.empty()) return;
  page.Heading("Best run of each method (timeseries_<method>.csv)");
  page.Html("<p class=\"meta\">Each method's best run (its lowest final best fitness) flown once more; a signal "
            "that is the same for every method is drawn once. Drag to zoom, double-click to reset.</p>\n");
  for (const auto& signals : PanelSignals(ms, methods, config)) {
    const std::vector<Series> series = PanelSeries(ms, signals);
    if (series.empty()) continue;
    std::string title;
    for (const std::string& s : signals) title += (title.empty() ? "" : ", ") + s;
    page.Chart(PanelChart(ms, series, title));
  }
}

}  // namespace cicada::runtime
