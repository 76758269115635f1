// A fit's part of the report: the s search (selection.csv: the validation criterion and errors
// against s, and the centres it costs), and per output the chosen model's prediction against the
// measured value on the validation split (predictions.csv), beside the line where they are equal.
#include <algorithm>
#include <cmath>
#include <numeric>

#include "cicada/runtime/report.hpp"
#include "results/report_sections.hpp"

namespace cicada::runtime {

namespace {

// selection.csv: the criterion and validation errors against s, then the centres (another scale)
// in a chart of their own.
void AddSelection(ReportPage& page, const TextTable& sel) {
  std::vector<size_t> errors, centres;
  for (size_t c = 0; c < sel.header.size(); ++c) (c > 0 && sel.header[c] == "centres" ? centres : errors).push_back(c);
  ReportChart e = ColumnsChart(sel.Columns(errors), "Validation criterion and errors against s", 600);
  e.xlabel = "s (fuzzy sets per input)";
  e.log_y = LogAxisSuits(e.rows);
  // One s (a fixed s_range) is one point per series, which a line alone does not show.
  if (sel.rows.size() == 1) e.points.assign(e.labels.begin() + 1, e.labels.end());
  page.Chart(std::move(e));
  if (centres.empty()) return;
  centres.insert(centres.begin(), 0);
  ReportChart c = ColumnsChart(sel.Columns(centres), "Centres against s", 600);
  c.xlabel = "s (fuzzy sets per input)";
  if (sel.rows.size() == 1) c.points.assign(c.labels.begin() + 1, c.labels.end());
  page.Chart(std::move(c));
}

// Output `name`: its validation rows as (measured, predicted) points sorted by the measured
// value, thinned as any series (each interval's extremes kept), with the line predicted = measured.
ReportChart PredictedAgainstMeasured(const TextTable& t, const std::string& name, size_t measured, size_t predicted) {
  ReportChart c;
  c.title = name + ": predicted against measured (validation split)";
  c.xlabel = "measured " + name;
  c.ylabel = "predicted " + name;
  c.labels = {c.xlabel, "predicted (validation)", "predicted = measured"};
  c.points = {"predicted (validation)"};
  const std::vector<double> m = t.Numbers(measured), p = t.Numbers(predicted);
  std::vector<size_t> rows;
  for (size_t r = 0; r < t.rows.size(); ++r)
    if (!t.rows[r].empty() && t.rows[r].size() > 1 && t.rows[r][1] == "validation" && std::isfinite(m[r])) rows.push_back(r);
  std::stable_sort(rows.begin(), rows.end(), [&](size_t a, size_t b) { return m[a] < m[b]; });
  std::vector<std::vector<double>> ys(1);
  for (size_t r : rows) ys[0].push_back(p[r]);
  for (size_t i : ThinnedRows(ys, rows.size(), 600)) {
    const size_t r = rows[i];
    c.rows.push_back(Json::array({Rounded(m[r]), std::isfinite(p[r]) ? Json(Rounded(p[r])) : Json(), Rounded(m[r])}));
  }
  return c;
}

}  // namespace

void AddFit(ReportPage& page, const ReportFolder& folder, const Json& m) {
  if (folder.Has("selection.csv")) {
    page.Heading("Model selection (s search)");
    page.Html("<p>Best s = " + HtmlEscaped(m.value("best_s", Json()).dump()) + ", " +
              HtmlEscaped(m.value("centres", Json()).dump()) + " centres (selection.csv).</p>\n");
    AddSelection(page, folder.Csv("selection.csv"));
  }
  if (!folder.Has("predictions.csv")) return;
  const TextTable t = folder.Csv("predictions.csv");
  page.Heading("Predicted against measured (predictions.csv)");
  page.Html("<p class=\"meta\">The chosen model on the validation split; a point on the line is predicted "
            "exactly.</p>\n");
  // Columns: sample, split, then per output "<name>" and "predicted <name>".
  for (size_t c = 2; c + 1 < t.header.size(); c += 2)
    if (t.header[c + 1] == "predicted " + t.header[c])
      page.Chart(PredictedAgainstMeasured(t, LegendLabel(t.header[c]), c, c + 1));
}

}  // namespace cicada::runtime
