// A tune's part of the report: best fitness against evaluations (and per swarm for a
// cooperative optimizer), the start point against the best, the best parameters in their bounds.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "results/report_sections.hpp"

namespace cicada::runtime {

namespace {

// swarms.csv's "swarm<q>" columns by the name of the group each swarm searches: the swarm's group
// id (metrics.json's optimizer_report) indexes the groups in order of first appearance among the
// resolved tunables, as the graph builder numbers them. A random partition mixes the groups.
std::vector<std::string> SwarmLabels(const TextTable& swarms, const Json& m, const Json& config) {
  std::vector<std::string> groups;
  for (const Json& tu : config.is_object() ? config.value("tunables_resolved", Json::array()) : Json::array()) {
    const std::string g = tu.value("group", "");
    if (std::find(groups.begin(), groups.end(), g) == groups.end()) groups.push_back(g);
  }
  const Json report = m.value("optimizer_report", Json::object());
  const Json list = report.is_object() ? report.value("swarms", Json::array()) : Json::array();
  const bool random = report.is_object() && report.value("partition", Json()) == "random";
  std::vector<std::string> labels = {swarms.header.empty() ? "generation" : swarms.header[0]};
  for (size_t c = 1; c < swarms.header.size(); ++c) {
    const std::string q = swarms.header[c].rfind("swarm", 0) == 0 ? swarms.header[c].substr(5) : "";
    std::string label = "swarm " + q;
    const size_t i = q.empty() ? SIZE_MAX : std::strtoul(q.c_str(), nullptr, 10);
    const Json g = list.is_array() && i < list.size() && list[i].is_object() ? list[i].value("group", Json()) : Json();
    if (!random && g.is_number_unsigned() && g.get<size_t>() < groups.size()) label = groups[g.get<size_t>()];
    if (random) label += " (random partition)";
    if (std::find(labels.begin(), labels.end(), label) != labels.end()) label += " (swarm " + q + ")";
    labels.push_back(label);
  }
  return labels;
}

void AddConvergence(ReportPage& page, const ReportFolder& folder, const Json& m, const Json& config) {
  if (!folder.Has("history.csv")) return;
  ReportChart c = ColumnsChart(folder.Csv("history.csv"), "Best fitness against evaluations", 600);
  c.steps = true;
  c.ylabel = "best fitness";
  // The start point's fitness as a line to beat, where the tune recorded it.
  if (m.contains("start_fitness") && m["start_fitness"].is_number()) {
    c.labels.push_back("start point");
    for (Json& r : c.rows) r.push_back(Rounded(m["start_fitness"].get<double>()));
  }
  c.log_y = LogAxisSuits(c.rows);
  page.Heading("Convergence");
  if (m.contains("start_fitness") && m["start_fitness"].is_number() && m.contains("best_fitness") && m["best_fitness"].is_number())
    page.Html("<p>Start point fitness " + NumberText(m["start_fitness"].get<double>()) + ", best " +
              NumberText(m["best_fitness"].get<double>()) + ".</p>\n");
  else if (m.contains("start_outside_bounds"))
    page.Html("<p class=\"meta\">The start point lies outside the bounds: not evaluated.</p>\n");
  page.Chart(std::move(c));
  if (folder.Has("swarms.csv")) {
    const TextTable swarms = folder.Csv("swarms.csv");
    ReportChart s = ColumnsChart(swarms, "Best fitness of each swarm (its group) against generations", 600);
    s.labels = SwarmLabels(swarms, m, config);
    s.ylabel = "swarm best fitness";
    s.log_y = LogAxisSuits(s.rows);
    page.Chart(std::move(s));
  }
}

// Where value sits in [lower, upper], as a bar with a marker; red at a bound (metrics' at_bound).
std::string PositionBar(double value, double lower, double upper) {
  double f = upper > lower ? (value - lower) / (upper - lower) : 0.5;
  f = std::fmin(1.0, std::fmax(0.0, f));
  return "<div class=\"bar\"><span style=\"left:calc(" + NumberText(100 * f) + "% - 1px)\"></span></div>";
}

void AddParameters(ReportPage& page, const Json& m, const Json& config) {
  const Json best = m.value("best_parameters_flat", Json::object());
  if (!best.is_object() || best.empty()) return;
  Json at_bound = Json::object();
  for (const Json& a : m.value("at_bound", Json::array())) at_bound[a.value("name", "")] = a.value("bound", "");
  page.Heading("Best parameters");
  std::string t = "<table><tr><th>parameter</th><th>group</th><th>lower</th><th>best</th><th>upper</th><th>position</th>"
                  "<th>start</th><th></th></tr>\n";
  const Json start = m.value("start_parameters", Json::object());
  for (const Json& tu : config.is_object() ? config.value("tunables_resolved", Json::array()) : Json::array()) {
    const std::string name = tu.value("name", "");
    if (!best.contains(name) || !best[name].is_number()) continue;
    const double v = best[name].get<double>(), lo = tu.value("lower", 0.0), hi = tu.value("upper", 0.0);
    const std::string bound = at_bound.contains(name) ? at_bound[name].get<std::string>() : "";
    t += "<tr><td>" + HtmlEscaped(name) + "</td><td>" + HtmlEscaped(tu.value("group", "")) + "</td><td class=\"num\">" +
         NumberText(lo) + "</td><td class=\"num\">" + NumberText(v) + "</td><td class=\"num\">" + NumberText(hi) +
         "</td><td>" + PositionBar(v, lo, hi) + "</td><td class=\"num\">" +
         (start.contains(name) && start[name].is_number() ? NumberText(start[name].get<double>()) : "") + "</td><td" +
         (bound.empty() ? ">" : " class=\"atbound\">at " + HtmlEscaped(bound) + " bound") + "</td></tr>\n";
  }
  page.Html(t + "</table>\n");
  if (!at_bound.empty())
    page.Html("<p class=\"atbound\">A best parameter within 0.1 % of a bound: the search space may be too small.</p>\n");
}

}  // namespace

void AddTune(ReportPage& page, const ReportFolder& folder, const Json& m, const Json& config) {
  AddConvergence(page, folder, m, config);
  AddParameters(page, m, config);
}

}  // namespace cicada::runtime
