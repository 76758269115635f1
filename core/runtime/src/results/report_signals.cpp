// The logged signals of a run as charts, grouped as timeseries.png's panels: each tracking pair
// together, then each other signal (all its elements) alone. Unlike the PNG, every signal gets
// its panel (no limit of six): a page scrolls.
#include <algorithm>
#include <map>

#include "results/report_sections.hpp"

namespace cicada::runtime {

namespace {

// Columns per panel (indices into the table, 1-based as in the CSV after t).
std::vector<std::vector<size_t>> Panels(const TextTable& t, const Json& metrics) {
  std::vector<std::vector<size_t>> panels;
  std::vector<bool> used(t.header.size(), false);
  for (const Json& p : metrics.value("tracking", Json::array())) {
    std::vector<size_t> panel;
    for (const char* k : {"reference", "output"}) {
      const std::string name = p.value(k, "");
      for (size_t c = 1; c < t.header.size(); ++c)
        if (!used[c] && SignalOf(t.header[c]) == name) panel.push_back(c), used[c] = true;
    }
    if (!panel.empty()) panels.push_back(panel);
  }
  std::map<std::string, size_t> panel_of;
  for (size_t c = 1; c < t.header.size(); ++c) {
    if (used[c]) continue;
    const std::string s = SignalOf(t.header[c]);
    auto it = panel_of.find(s);
    if (it == panel_of.end()) it = panel_of.emplace(s, panels.size()).first, panels.emplace_back();
    panels[it->second].push_back(c);
  }
  return panels;
}

}  // namespace

void AddSignals(ReportPage& page, const ReportFolder& folder, const Json& metrics, const std::string& file) {
  if (!folder.Has(file)) return;
  const TextTable t = folder.Csv(file);
  if (t.header.size() < 2) return;
  page.Heading("Logged signals (" + file + ")");
  page.Html("<p class=\"meta\">Drag to zoom, double-click to reset. Long series are thinned for drawing (each "
            "interval keeps its minimum and maximum); the CSV holds every sample.</p>\n");
  for (const auto& panel : Panels(t, metrics)) {
    std::vector<size_t> cols = {0};
    cols.insert(cols.end(), panel.begin(), panel.end());
    const TextTable sub = t.Columns(cols);
    std::string title, unit = UnitOf(sub.header[1]);
    for (size_t k = 1; k < sub.header.size(); ++k) {
      const std::string s = SignalOf(sub.header[k]);
      if (title.find(s) == std::string::npos) title += (title.empty() ? "" : ", ") + s;
      if (UnitOf(sub.header[k]) != unit) unit.clear();
    }
    // 600 intervals for one column, fewer per column for wide panels: a page stays a few MB.
    const size_t intervals = std::clamp<size_t>(600 / panel.size(), 20, 600);
    ReportChart c = ColumnsChart(sub, title, intervals);
    c.ylabel = unit.empty() ? "" : "[" + unit + "]";
    page.Chart(std::move(c));
  }
}

}  // namespace cicada::runtime
