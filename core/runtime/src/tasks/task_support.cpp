#include "tasks/task_support.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <thread>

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

int WorkerThreads(int64_t requested, const std::string& source) {
  const int64_t cores = std::thread::hardware_concurrency();  // 0: unknown
  if (requested < 1) return static_cast<int>(std::max<int64_t>(1, cores));
  if (cores > 0 && requested > cores) {
    std::fprintf(stderr, "warning: %s = %lld, but this machine runs %lld threads at once: using %lld\n", source.c_str(),
                 static_cast<long long>(requested), static_cast<long long>(cores), static_cast<long long>(cores));
    return static_cast<int>(cores);
  }
  return static_cast<int>(requested);
}

Json OutcomeJson(const Outcome& o) {
  Json j = {{"reason", Outcome::Name(o.reason)}, {"t_reached", o.t_reached}};
  if (!o.component.empty()) j["component"] = o.component;
  if (!o.message.empty()) j["message"] = o.message;
  return j;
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

bool WriteSwarmHistories(RunFolder& folder, const std::vector<const Json*>& reports,
                         const std::vector<std::string>& group_names, const std::string& stem) {
  if (reports.empty()) return false;
  const Json& first = *reports[0];
  if (!first.contains("swarms") || !first["swarms"].is_array() || first["swarms"].empty()) return false;
  const size_t S = first["swarms"].size();
  size_t G = SIZE_MAX;
  for (const Json* r : reports) {
    const Json& sw = (*r)["swarms"];
    for (size_t q = 0; q < S && q < sw.size(); ++q) G = std::min(G, sw[q]["history"].size());
  }
  if (G == SIZE_MAX || G == 0) return false;
  std::string csv = "generation";
  std::vector<std::string> names;
  for (size_t q = 0; q < S; ++q) {
    const Json& g = first["swarms"][q].contains("group") ? first["swarms"][q]["group"] : Json();
    std::string label = std::to_string(q);
    if (g.is_number_integer() && g.get<long>() >= 0 && g.get<size_t>() < group_names.size())
      label = group_names[g.get<size_t>()];
    else if (!g.is_null())
      label = g.dump();
    names.push_back("swarm " + std::to_string(q) + " (" + label + ")");
    csv += ",swarm" + std::to_string(q);
  }
  csv += "\n";
  char buf[32];
  for (size_t g = 0; g < G; ++g) {
    csv += std::to_string(g);
    for (size_t q = 0; q < S; ++q) {
      double sum = 0;
      int n = 0;
      for (const Json* r : reports) {
        const Json& h = (*r)["swarms"][q]["history"][g]["best"];
        if (h.is_number()) sum += h.get<double>(), ++n;
      }
      std::snprintf(buf, sizeof buf, "%.12g", n ? sum / n : 0.0);
      csv += "," + (n ? std::string(buf) : std::string(""));
    }
    csv += "\n";
  }
  folder.Write(stem + ".csv", csv);
  PlotColumns(folder, stem + ".csv", names, "generation",
              reports.size() == 1 ? "swarm best fitness" : "mean best fitness over runs", stem + ".png");
  return true;
}

namespace {
// Appends without the key search of Json::operator[]: only for keys known to be unique (tunable
// names are, the graph builder makes them from unique component names).
void AppendUnique(Json::object_t& obj, const std::string& key, Json value) {
  obj.Json::object_t::Container::emplace_back(key, std::move(value));
}
}  // namespace

Json TunableValues(const Plan& plan, const std::vector<double>& x) {
  Json::object_t obj;
  for (size_t i = 0; i < plan.tunables.size() && i < x.size(); ++i) AppendUnique(obj, plan.tunables[i].name, x[i]);
  return Json(std::move(obj));
}

Json TunableValuesByGroup(const Plan& plan, const std::vector<double>& x) {
  std::vector<Json::object_t> groups(plan.group_names.size());  // Tunable::group indexes group_names
  std::vector<int> first_seen;
  for (size_t i = 0; i < plan.tunables.size() && i < x.size(); ++i) {
    const Tunable& tu = plan.tunables[i];
    if (groups[tu.group].empty()) first_seen.push_back(tu.group);
    AppendUnique(groups[tu.group], tu.name, x[i]);
  }
  Json::object_t obj;
  for (int g : first_seen) AppendUnique(obj, plan.group_names[g], Json(std::move(groups[g])));
  return Json(std::move(obj));
}

SearchSpace MakeSearchSpace(const Plan& plan) {
  SearchSpace space;
  for (auto& tu : plan.tunables) {
    space.lower.push_back(tu.lo);
    space.upper.push_back(tu.hi);
    space.is_integer.push_back(tu.integer ? 1 : 0);
    space.group_id.push_back(tu.group);
  }
  space.n_groups = static_cast<int>(plan.group_names.size());
  return space;
}

namespace {
// Keeps the final value of an objective signal.
class FinalValue : public StepObserver {
 public:
  FinalValue(int offset, int size) : offset_(offset), size_(size) {}
  void OnStep(long, double, const double* s) override {
    value_ = 0;
    for (int i = 0; i < size_; ++i) value_ += s[offset_ + i];
  }
  double value() const { return value_; }

 private:
  int offset_, size_;
  double value_ = NAN;
};
}  // namespace

Evaluated EvaluateOn(const ObjectiveSpec& objective, double divergence_penalty, GraphInstance& g, const double* x,
                     StepObserver* extra) {
  if (x) g.SetTunables(x);
  double fitness;
  Evaluated ev;
  ObserverList both;
  auto run = [&](StepObserver* own) {
    if (!extra) return g.Run(own);
    both.Add(own);
    both.Add(extra);
    return g.Run(&both);
  };
  if (objective.metric == "signal") {
    FinalValue fv(objective.signal_offset, objective.signal_size);
    ev.outcome = run(&fv);
    fitness = fv.value();
  } else {
    TrackingMetrics m(objective.pair);
    ev.outcome = run(&m);
    fitness = m.Scalar(objective.metric);
  }
  if (ev.outcome.reason == Outcome::Failed) throw RunError(ev.outcome.message);
  CandidateResult& c = ev.candidate;
  c.fitness = PenalisedFitness(ev.outcome, fitness, g.plan(), divergence_penalty);
  c.status = ev.outcome.reason == Outcome::Diverged ? CICADA_EVAL_DIVERGED : CICADA_EVAL_COMPLETE;
  if (!std::isfinite(c.fitness)) c.status = CICADA_EVAL_FAILED;
  return ev;
}

std::shared_ptr<const LoopKernel> MakeLoopKernel(const Plan& plan, const ObjectiveSpec& objective, const GraphInstance& g,
                                                 bool quiet) {
  if (plan.loop == "generic") return nullptr;
  auto decline = [&](const std::string& why) -> std::shared_ptr<const LoopKernel> {
    if (plan.loop == "kernel") throw RunError("simulation.loop = \"kernel\": " + why);
    if (!quiet) std::fprintf(stderr, "%s: generic loop (no loop kernel: %s)\n", plan.name.c_str(), why.c_str());
    return nullptr;
  };
  // The kernel accumulates the objective's tracking sums itself: a scalar pair is needed.
  if (objective.metric == "signal") return decline("the objective reads a signal's final value, not a tracking pair");
  TrackingMetrics probe(objective.pair);
  StepObserver::ScalarTracking fused;
  if (!probe.FusedScalarTracking(&fused)) return decline("the objective's tracking pair is not scalar");
  const LoopKernelSpec spec = g.LoopKernelFor(&fused);
  if (spec.source.empty()) return decline(spec.why);
  try {
    return LoopKernel::Compile(spec, LoopKernel::DefaultDir());
  } catch (const RunError& err) {
    if (plan.loop == "kernel") throw;
    return decline(err.what());
  }
}

std::shared_ptr<const LoopKernel> AttachLoopKernel(const Plan& plan, const ObjectiveSpec& objective,
                                                   const std::vector<std::unique_ptr<GraphInstance>>& graphs,
                                                   bool quiet) {
  if (graphs.empty()) return nullptr;
  std::shared_ptr<const LoopKernel> kernel = MakeLoopKernel(plan, objective, *graphs[0], quiet);
  if (kernel)
    for (auto& g : graphs) g->UseLoopKernel(kernel);
  return kernel;
}

Json ObjectiveJson(const ObjectiveSpec& o) {
  if (o.metric == "signal") return Json{{"signal", o.signal}};
  return Json{{"metric", o.metric}, {"reference", o.pair.reference}, {"output", o.pair.output}};
}

CandidateResult EvaluateCandidate(const Experiment& e, GraphInstance& g, const double* x) {
  return EvaluateOn(e.task.objective, e.task.divergence_penalty, g, x).candidate;
}

}  // namespace cicada::runtime
