// Experiments: a config file, compiled into a Plan plus a task, run into a results folder.
//
// Tasks:
//   simulate  one closed-loop run: timeseries.csv, metrics.json (outcome, tracking metrics)
//   tune      an ask/tell optimizer over the graph's tunables; the fitness is a tracking metric
//             or the final value of an objective block's signal: metrics.json (best fitness,
//             best parameters by group, evaluations, wall time), history.csv, and the best
//             candidate's timeseries.csv
//   fit       an RBF network by symmetric fuzzy means from a CSV: model.json, selection.csv,
//             predictions.csv (measured and predicted per sample and split)
//   compare   K methods x R runs of the tune task at one equal evaluation budget: mean, std,
//             best, evaluations to a threshold, Student and Welch p-values against a reference
//             method; a method may change components and tunables of the graph; each run's best
//             is re-flown for its tracking metrics; fixed-parameter baselines (one-sample
//             p-values) and re-evaluation of the bests on other graphs (also_evaluate);
//             comparison.md / .csv, comparison_<name>.md / .csv, convergence.csv / .png,
//             timeseries_<method>.csv (each method's best run, for report.html)
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cicada/numerics/learning/fuzzy_means.hpp"
#include "cicada/runtime/graph_builder.hpp"
#include "cicada/runtime/metrics.hpp"
#include "cicada/runtime/report.hpp"

namespace cicada::runtime {

struct ObjectiveSpec {
  std::string metric;     // sae | ste | mae | rmse | ise, over `pair`; or "signal"
  TrackingPair pair;
  std::string signal;     // metric == "signal": final value of this signal (summed over elements)
  int signal_offset = 0, signal_size = 1;
};

// A graph a compare task flies, with the task's objective and tracking pairs resolved on it
// (signal offsets differ between graphs that differ in components).
struct FlightGraph {
  std::shared_ptr<const Plan> plan;
  ObjectiveSpec objective;
  std::vector<TrackingPair> tracking;
};

struct MethodSpec {  // one contestant of a compare task
  std::string name;
  const OptimizerFactory* optimizer = nullptr;
  Json params;
  Json components = Json::object();  // per-method component overrides, as given
  bool own_tunables = false;         // "tunables" given: replaces task.tunables for this method
  FlightGraph graph;                 // the base graph with this method's overrides
};

// A fixed-parameter experiment from another config file, flown once (compare baselines).
struct BaselineSpec {
  std::string name;
  std::string config;  // the path as given; relative to the compare config's folder
  FlightGraph graph;
};

// Re-evaluation of every run's best on the base graph with further component overrides.
struct EvaluationSpec {
  std::string name, slug;               // slug: comparison_<slug>.md
  Json components = Json::object();
  std::vector<FlightGraph> graphs;      // one per method: method overrides, then these
  std::vector<BaselineSpec> baselines;
};

struct TaskSpec {
  std::string kind = "simulate";
  std::vector<TrackingPair> tracking;  // reported metrics
  ObjectiveSpec objective;
  const OptimizerFactory* optimizer = nullptr;
  Json optimizer_params;
  uint64_t seed = 1;
  int threads = 1;
  int64_t max_evaluations = 0;
  double divergence_penalty = 1e6;
  // tune and compare: evaluations to converge to this decimal (EvaluationsToConverge), and
  // best_signals.csv (the logged signals of the best at each batch that improved it)
  std::optional<int> converged_decimals;
  bool best_signals = false;
  // tune and compare: evaluations in child processes (task.isolate or --isolate), each limited
  // to evaluation_timeout_s there (0: no limit); docs/experiments.md
  bool isolate = false;
  double evaluation_timeout_s = 0;
  // compare
  std::vector<MethodSpec> methods;
  int runs = 20;
  std::string reference;            // the method the t-tests compare against
  std::optional<double> threshold;  // report evaluations needed to reach this fitness
  // task.budgets: "equal" (the default: a method whose optimizer would stop by its own rule
  // before max_evaluations is refused) or "own_rules" (allowed, and the tables say so).
  bool own_rule_budgets = false;
  std::vector<BaselineSpec> baselines;
  std::vector<EvaluationSpec> also_evaluate;
};

// The fit task: data and the SFM model-selection options (no graph).
struct FitSpec {
  std::string data;  // CSV path
  std::vector<int> input_columns, output_columns;
  std::vector<std::string> input_names, output_names;
  Eigen::MatrixXd x, y;
  numerics::SelectionOptions options;
};

struct Experiment {
  JsonDocument doc;
  Plan plan;  // empty for a fit task
  TaskSpec task;
  FitSpec fit;
};

class Distribution;  // distribution.hpp

struct RunOptions {
  std::vector<std::string> overrides;  // --set path=value
  std::optional<int> threads;
  std::optional<uint64_t> seed;
  bool quiet = false;
  // --plots: report.html (html, the default) and/or gnuplot's PNGs with their .gp scripts (png).
  PlotSelection plots;
  // --resume: a tune or compare task continues from the checkpoint a killed run left beside its
  // results folder (docs/experiments.md, "Checkpoint and resume"); without one it starts afresh.
  bool resume = false;
  // --isolate: as task.isolate = true (evaluations in child processes).
  bool isolate = false;
  // Optional (the Python module's progress=): called from the thread that runs the task, at the
  // rate of the CLI's progress lines (every 2 s) and once at the end, quiet or not, with
  // (evaluations done, budget, best so far). A tune: its evaluations, max_evaluations (0 = the
  // optimizer's own rules) and best fitness; a compare: the evaluations of its finished runs,
  // K x R x max_evaluations and NaN (its methods have no common best). Never called by simulate/fit.
  std::function<void(long, long, double)> progress;
  // A distributed run (cicada-mpi): the ranks to spread tune batches and compare runs over;
  // null = this process alone (distribution.hpp).
  Distribution* distribution = nullptr;
};

// Every task.kind there is: simulate, tune, compare, fit (for messages and `run --help`).
const std::vector<std::string>& TaskKinds();

// Loads plugins, compiles and checks everything; throws ConfigError listing every problem.
// The registry must outlive the returned Experiment.
Experiment LoadExperiment(const std::string& config_path, const RunOptions& options, PluginRegistry& registry);
// The same for a config already parsed (the Python module's dict): relative paths in it are read
// against the folder of doc.file(), the working directory when that name has none.
Experiment LoadExperiment(JsonDocument doc, const RunOptions& options, PluginRegistry& registry);

// Runs the task into out_dir (created or replaced only when everything succeeded) and returns
// metrics.json's content. A tune or compare task checkpoints its progress beside out_dir and
// removes the checkpoint once the results are in place.
Json RunExperiment(const Experiment& e, const std::string& out_dir, const RunOptions& options);

// RunExperiment in two steps, for a host that ends every plugin's code before the results are put
// in place (the cicada CLI unloads the plugin libraries in between, so that a library that
// crashes at unload, or a heap a plugin corrupted, never leaves a folder that says "completed").
// Until the StagedRun is destroyed it holds the lock on out_dir, so a host may read the committed
// folder back without another run replacing it in between (the Python module does).
class Checkpoint;
class RunFolder;
class StagedRun {
 public:
  StagedRun(std::unique_ptr<Checkpoint> checkpoint, std::unique_ptr<RunFolder> folder, Json metrics);
  StagedRun(StagedRun&&) noexcept;
  ~StagedRun();  // not committed: the staged files are removed (a checkpoint stays, for --resume)
  const Json& metrics() const { return metrics_; }
  const std::string& target() const;  // the folder the results go to (symbolic links resolved)
  void Commit();  // the results into out_dir, then the checkpoint removed; throws RunError, Interrupted

 private:
  std::unique_ptr<RunFolder> folder_;  // first: its lock on the target outlives the checkpoint
  std::unique_ptr<Checkpoint> checkpoint_;
  Json metrics_;
};
StagedRun StageExperiment(const Experiment& e, const std::string& out_dir, const RunOptions& options);

// Fitness of one finished run. Diverged runs get penalty * (2 - fraction of the horizon reached),
// so a run that survives longer ranks better, and every diverged run ranks below every complete
// one whose fitness is under the penalty.
double PenalisedFitness(const Outcome& o, double fitness, const Plan& plan, double penalty);

}  // namespace cicada::runtime
