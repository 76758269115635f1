// Private: pieces the tasks share (recording a run, writing it, evaluating a candidate).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cicada/runtime/experiment.hpp"
#include "cicada/runtime/graph_instance.hpp"
#include "cicada/runtime/optimizer_driver.hpp"
#include "cicada/runtime/run_folder.hpp"
#include "cicada/runtime/time_series.hpp"

namespace cicada::runtime {

Json OutcomeJson(const Outcome& o);

// The worker threads for `requested` (named `source` in the message): < 1 = every core; more than
// the hardware has = the hardware's count, with a one-line warning on stderr (threads beyond the
// cores only contend: 10000 on 2 cores ran 25 times longer than 2).
int WorkerThreads(int64_t requested, const std::string& source);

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

// A cooperative optimizer's per-swarm histories (report["swarms"][q]["history"][g]["best"]): the
// mean over `reports` of each swarm's best per generation, written as <stem>.csv and plotted as
// <stem>.png (the thesis's Fig. 28), each swarm labelled by its group's name. Returns false (and
// writes nothing) when the reports carry no swarm histories.
bool WriteSwarmHistories(RunFolder& folder, const std::vector<const Json*>& reports,
                         const std::vector<std::string>& group_names, const std::string& stem);

// Tunable name -> value (x[i] for tunables[i]), in tunable order; by group: group name -> such an
// object, groups in order of first appearance. Linear in the tunables (ordered_json's operator[]
// searches the keys, so inserting one by one is quadratic: 3.4 s of CPU at 40,000 tunables).
Json TunableValues(const Plan& plan, const std::vector<double>& x);
Json TunableValuesByGroup(const Plan& plan, const std::vector<double>& x);

// metrics.json's "objective": {"signal"} or {"metric", "reference", "output"}.
Json ObjectiveJson(const ObjectiveSpec& objective);

// The search space of the plan's tunables.
SearchSpace MakeSearchSpace(const Plan& plan);
// Simulates one candidate on a graph and returns its (penalised) fitness; throws RunError when a
// component fails.
CandidateResult EvaluateCandidate(const Experiment& e, GraphInstance& g, const double* x);
// The same for any graph instance and objective (resolved on that instance's plan): x = nullptr
// keeps the tunables as they are (a fresh instance: the configured values); `extra`, if given,
// sees every step too (tracking metrics of the same flight).
struct Evaluated {
  CandidateResult candidate;
  Outcome outcome;
};
Evaluated EvaluateOn(const ObjectiveSpec& objective, double divergence_penalty, GraphInstance& g, const double* x,
                     StepObserver* extra = nullptr);

// simulation.loop for a tuning run: the loop kernel for the plan (g an instance of it) with the
// objective's tracking pair fused, compiled or found in LoopKernel::DefaultDir(); null for the
// generic loop. "kernel" throws RunError when the graph or objective does not qualify or the
// compiler fails; "auto" then says why on stderr (unless quiet) and returns null.
std::shared_ptr<const LoopKernel> MakeLoopKernel(const Plan& plan, const ObjectiveSpec& objective, const GraphInstance& g,
                                                 bool quiet);
// The same, given to every instance; null when they run the generic loop.
std::shared_ptr<const LoopKernel> AttachLoopKernel(const Plan& plan, const ObjectiveSpec& objective,
                             const std::vector<std::unique_ptr<GraphInstance>>& graphs, bool quiet);

class Checkpoint;  // checkpoint.hpp
Json RunTune(const Experiment& e, RunFolder& folder, const RunOptions& ro, Checkpoint& checkpoint);
Json RunCompare(const Experiment& e, RunFolder& folder, const RunOptions& ro, Checkpoint& checkpoint);
// A rank other than 0 of a distributed run: the task's workers, serving until rank 0 stops them.
class Distribution;
void ServeTune(const Experiment& e, Distribution& d);
void ServeCompare(const Experiment& e, Distribution& d);
FitSpec ParseFit(const JsonDocument& doc, const RunOptions& ro);
Json RunFit(const Experiment& e, RunFolder& folder, const RunOptions& ro);

}  // namespace cicada::runtime
