// A compare's part of the report: the table with its p-values (comparison.csv's own cells), every
// run's final best fitness per method (a strip plot), each method's mean best-so-far against
// evaluations, with the min-max band over runs where convergence_range.csv has it, and the
// methods' best runs overlaid (report_best_runs.cpp).
#include <algorithm>
#include <cmath>

#include "results/report_sections.hpp"

namespace cicada::runtime {

namespace {

ReportChart FinalFitnessStrip(const Json& methods) {
  ReportChart c;
  c.title = "Final best fitness of every run";
  c.xlabel = "method";
  c.ylabel = "best fitness";
  c.labels = {"method"};
  const size_t K = methods.size();
  for (size_t k = 0; k < K; ++k) {
    const std::string name = methods[k].value("name", "method " + std::to_string(k));
    c.labels.push_back(name), c.categories.push_back(name);
    const Json runs = methods[k].value("runs", Json::array());
    for (size_t r = 0; r < runs.size(); ++r) {
      const Json& f = runs[r].contains("best_fitness") ? runs[r]["best_fitness"] : Json();
      if (!f.is_number() || !std::isfinite(f.get<double>())) continue;
      // Spread a method's runs sideways (a fixed pattern, not random) so that equal values show.
      const double jitter = runs.size() > 1 ? 0.3 * (double(r) / double(runs.size() - 1) - 0.5) : 0.0;
      Json row = Json::array({Rounded(double(k) + jitter)});
      for (size_t j = 0; j < K; ++j) row.push_back(j == k ? Json(Rounded(f.get<double>())) : Json());
      c.rows.push_back(std::move(row));
    }
  }
  std::sort(c.rows.begin(), c.rows.end(), [](const Json& a, const Json& b) { return a[0].get<double>() < b[0].get<double>(); });
  c.log_y = LogAxisSuits(c.rows);
  return c;
}

// convergence.csv's means with convergence_range.csv's min and max as [low, mean, high].
ReportChart ConvergenceBands(const TextTable& mean, const TextTable& range) {
  ReportChart c;
  c.title = "Mean best-so-far over runs (band: min to max)";
  c.labels = mean.header;
  c.xlabel = "evaluations";
  c.ylabel = "best fitness";
  c.bands = true;
  const size_t K = mean.header.size() - 1;
  std::vector<std::vector<double>> m, lo, hi;
  for (size_t k = 1; k <= K; ++k) m.push_back(mean.Numbers(k)), lo.push_back(range.Numbers(2 * k - 1)), hi.push_back(range.Numbers(2 * k));
  const std::vector<double> x = mean.Numbers(0);
  for (size_t r = 0; r < x.size(); ++r) {
    Json row = Json::array({x[r]});
    for (size_t k = 0; k < K; ++k) {
      const bool ok = r < lo[k].size() && std::isfinite(m[k][r]) && std::isfinite(lo[k][r]) && std::isfinite(hi[k][r]);
      row.push_back(ok ? Json::array({Rounded(lo[k][r]), Rounded(m[k][r]), Rounded(hi[k][r])}) : Json());
    }
    c.rows.push_back(std::move(row));
  }
  return c;
}

}  // namespace

void AddCompare(ReportPage& page, const ReportFolder& folder, const Json& m, const Json& config) {
  if (folder.Has("comparison.csv")) {
    page.Heading("Comparison");
    page.Html("<p class=\"meta\">comparison.csv; p-values of Student's and Welch's t-tests against the reference method" +
              (m.contains("reference") ? " (" + HtmlEscaped(m["reference"].dump()) + ")" : std::string()) + ".</p>\n");
    page.Html(HtmlTable(folder.Csv("comparison.csv")));
  }
  const Json methods = m.value("methods", Json::array());
  if (methods.is_array() && !methods.empty()) page.Chart(FinalFitnessStrip(methods));
  if (folder.Has("convergence.csv")) {
    const TextTable mean = folder.Csv("convergence.csv");
    if (folder.Has("convergence_range.csv") && mean.header.size() > 1) {
      const TextTable range = folder.Csv("convergence_range.csv");
      ReportChart c = ConvergenceBands(mean, range);
      c.log_y = LogAxisSuits(c.rows);
      page.Chart(std::move(c));
    } else {
      ReportChart c = ColumnsChart(mean, "Mean best-so-far over runs", 600);
      c.ylabel = "mean best fitness";
      c.log_y = LogAxisSuits(c.rows);
      page.Chart(std::move(c));
    }
  }
  AddBestRunsOverlay(page, folder, m, config);
}

}  // namespace cicada::runtime
