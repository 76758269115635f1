// Private: the recorded flight of a run (the best candidate's, a tune's start point, a simulate's),
// its files (timeseries.csv, plots) and what metrics.json says of an outcome and an objective.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "cicada/runtime/experiment.hpp"
#include "cicada/runtime/graph_instance.hpp"
#include "cicada/runtime/run_folder.hpp"
#include "cicada/runtime/time_series.hpp"

namespace cicada::runtime {

// metrics.json's "outcome": reason, time reached, and the failing component and message if any.
Json OutcomeJson(const Outcome& o);
// metrics.json's "objective": {"signal"} or {"metric", "reference", "output"}.
Json ObjectiveJson(const ObjectiveSpec& objective);

// One simulation with given tunable values (or the configured ones), recording the logged
// signals and the tracking metrics (the task's pairs, plus the objective's).
struct RecordedRun {
  Outcome outcome;
  std::unique_ptr<TimeSeries> series;
  std::vector<std::unique_ptr<TrackingMetrics>> metrics;
  std::string linear_solver;  // CVODE's: "dense" or "sparse"; "" for other integrators
};
RecordedRun Record(const Experiment& e, const std::vector<double>* tunables);
// timeseries.csv, its plot (titled by e's name and task), and metrics["tracking"]; with `start`
// (a tune's start point flown) start_timeseries.csv too, drawn beside the best in the plot.
void WriteRecorded(RunFolder& folder, const Experiment& e, const RecordedRun& r, Json& metrics,
                   const RecordedRun* start = nullptr);

}  // namespace cicada::runtime
