#include "tasks/recorded_run.hpp"

#include "cicada/runtime/plots.hpp"

namespace cicada::runtime {

namespace {
// Time series plot panels: each tracking pair together, then each remaining logged signal alone
// (at most 6 panels, so the picture stays readable).
std::vector<std::vector<int>> Panels(const TimeSeries& ts, const std::vector<TrackingPair>& pairs) {
  std::vector<std::vector<int>> panels;
  std::vector<bool> used(ts.columns().size(), false);

  for (auto& p : pairs) {
    std::vector<int> panel;
    for (auto& n : {p.reference, p.output})
      for (size_t c = 0; c < ts.columns().size(); ++c)
        if (ts.columns()[c] == n || ts.columns()[c].rfind(n + "[", 0) == 0) panel.push_back((int)c + 2), used[c] = true;
    if (!panel.empty()) panels.push_back(panel);
  }
  for (size_t c = 0; c < ts.columns().size() && panels.size() < 6; ++c)
    if (!used[c]) panels.push_back({(int)c + 2});
  return panels;
}

TimeSeriesPlot PlotOf(const Experiment& e, const TimeSeries& ts, const std::vector<TrackingPair>& pairs) {
  TimeSeriesPlot p;
  p.csv = "timeseries.csv";
  p.title = e.plan.name + " (" + e.task.kind + ")";
  p.time_unit = ts.time_unit();
  p.labels = {"t"};
  p.labels.insert(p.labels.end(), ts.labels().begin(), ts.labels().end());
  p.units = {ts.time_unit()};
  p.units.insert(p.units.end(), ts.units().begin(), ts.units().end());
  p.panels = Panels(ts, pairs);
  return p;
}

}  // namespace

Json OutcomeJson(const Outcome& o) {
  Json j = {{"reason", Outcome::Name(o.reason)}, {"t_reached", o.t_reached}};
  if (!o.component.empty()) j["component"] = o.component;
  if (!o.message.empty()) j["message"] = o.message;
  return j;
}

Json ObjectiveJson(const ObjectiveSpec& o) {
  if (o.metric == "signal") return Json{{"signal", o.signal}};
  return Json{{"metric", o.metric}, {"reference", o.pair.reference}, {"output", o.pair.output}};
}

RecordedRun Record(const Experiment& e, const std::vector<double>* tunables) {
  RecordedRun r;
  GraphInstance g(e.plan);
  r.linear_solver = g.linear_solver();
  if (tunables) g.SetTunables(tunables->data());
  r.series = std::make_unique<TimeSeries>(e.plan, e.plan.logged);
  ObserverList obs;
  obs.Add(r.series.get());
  std::vector<TrackingPair> pairs = e.task.tracking;
  // A tune's (or a tuned.json simulate's) objective pair is reported as well.
  const bool has_pair = !e.task.objective.metric.empty() && e.task.objective.metric != "signal";
  if ((e.task.kind == "tune" || e.task.kind == "simulate") && has_pair) {
    bool have = false;
    for (auto& p : pairs) have = have || (p.reference == e.task.objective.pair.reference && p.output == e.task.objective.pair.output);
    if (!have) pairs.push_back(e.task.objective.pair);
  }
  for (auto& p : pairs) {
    r.metrics.push_back(std::make_unique<TrackingMetrics>(p));
    obs.Add(r.metrics.back().get());
  }
  r.outcome = g.Run(&obs);
  if (r.outcome.reason == Outcome::Failed) throw RunError(r.outcome.message);
  return r;
}

void WriteRecorded(RunFolder& folder, const Experiment& e, const RecordedRun& r, Json& metrics,
                   const RecordedRun* start) {
  folder.Write("timeseries.csv", r.series->ToCsv());
  Json tr = Json::array();
  std::vector<TrackingPair> pairs;
  for (auto& m : r.metrics) tr.push_back(m->ToJson()), pairs.push_back(m->pair());
  metrics["tracking"] = tr;
  TimeSeriesPlot plot = PlotOf(e, *r.series, pairs);
  if (start) {
    folder.Write("start_timeseries.csv", start->series->ToCsv());
    metrics["start_timeseries_file"] = "start_timeseries.csv";
    plot.start_csv = "start_timeseries.csv";
  }
  PlotTimeSeries(folder, plot, "timeseries.png");
  // A 3-D path and the per-axis error for every three-element tracking pair that was logged (a
  // flight against its reference): flight.png and error.png, flight_2.png and error_2.png, ...
  int n3 = 0;
  const auto& cols = r.series->columns();
  auto column_of = [&](const std::string& name) {
    for (size_t c = 0; c < cols.size(); ++c)
      if (cols[c] == name) return static_cast<int>(c) + 2;  // CSV column: 1 is t
    return -1;
  };
  for (auto& p : pairs) {
    if (p.size != 3) continue;
    int rc = column_of(p.reference + "[0]"), yc = column_of(p.output + "[0]");
    if (rc < 0 || yc < 0) continue;
    ++n3;
    const std::string suffix = n3 == 1 ? "" : "_" + std::to_string(n3);
    PlotPath3d(folder, "timeseries.csv", {rc, rc + 1, rc + 2}, {yc, yc + 1, yc + 2}, p.reference, p.output,
               "flight" + suffix + ".png");
    std::vector<std::string> titles;
    for (int i = 0; i < 3; ++i)
      titles.push_back(p.reference + "[" + std::to_string(i) + "] - " + p.output + "[" + std::to_string(i) + "]");
    PlotTrackingError(folder, "timeseries.csv", {rc, rc + 1, rc + 2}, {yc, yc + 1, yc + 2}, titles,
                      r.series->time_unit(), "error" + suffix + ".png");
  }
}

}  // namespace cicada::runtime
