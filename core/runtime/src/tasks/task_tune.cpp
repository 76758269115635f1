#include <cstdio>
#include <optional>

#include "cicada/runtime/distribution.hpp"
#include "tasks/best_signals.hpp"
#include "tasks/checkpoint.hpp"
#include "tasks/isolated_workers.hpp"
#include "cicada/runtime/plots.hpp"
#include "tasks/candidate_evaluation.hpp"
#include "tasks/loop_kernel_choice.hpp"
#include "tasks/recorded_run.hpp"
#include "tasks/search_space.hpp"
#include "tasks/swarm_histories.hpp"
#include "tasks/tasks.hpp"
#include "tasks/tuned_config.hpp"
#include "cicada/runtime/provenance.hpp"

namespace cicada::runtime {

namespace {

// Checkpointing through the optimizer's saved state, when it can save one; one that cannot
// (nlopt) is never checkpointed, and a resumed run says that it starts again.
std::optional<TuneState> SetUpCheckpoint(const TaskSpec& t, Checkpoint& checkpoint, const RunOptions& ro,
                                         DriverOptions& dopt, FailureRecord* isolated) {
  const cicada_optimizer_api* api = t.optimizer->api;
  if (!OptimizerSavesState(api)) {
    if (ro.resume && !ro.quiet)
      std::fprintf(stderr, "note: optimizer '%s' cannot save its state: the tune starts again from the beginning\n",
                   api->name);
    return std::nullopt;
  }
  // Saved between batches, so the failures are those of the batches the state has seen.
  dopt.save = [&checkpoint, &t, isolated](const TuneState& s) {
    SaveTuneState(checkpoint, t, s, isolated ? FailuresCheckpointJson(isolated->Failures()) : Json::array());
  };
  dopt.save_every_batch = Checkpoint::TestHookActive();
  std::optional<TuneState> saved = LoadTuneState(checkpoint, t);
  if (saved && isolated) {
    try {
      isolated->Restore(FailuresFromCheckpointJson(LoadTuneFailures(checkpoint, t)));
    } catch (const std::exception&) {
      throw ConfigError({Diagnostic{checkpoint.folder(), 0, 0, "cannot resume: the tune checkpoint's failed candidates "
                                                               "are damaged; run without --resume to start again"}});
    }
  }
  if (saved && !ro.quiet)
    std::fprintf(stderr, "note: resuming the tune after %ld evaluations (%ld batches) from %s\n",
                 saved->progress.evaluations, saved->progress.batches, checkpoint.folder().c_str());
  return saved;
}

// metrics.json's account of the search (the best, the counts, the optimizer's report).
Json TuneMetrics(const Experiment& e, const DriverResult& r, int ranks, int threads, bool kernel) {
  const TaskSpec& t = e.task;
  Json m;
  m["task"] = "tune";
  m["optimizer"] = t.optimizer->descriptor.name;
  m["objective"] = ObjectiveJson(t.objective);
  m["best_fitness"] = r.best_fitness;
  m["best_parameters"] = TunableValuesByGroup(e.plan, r.best_x);
  m["best_parameters_flat"] = TunableValues(e.plan, r.best_x);
  m["evaluations"] = r.evaluations;
  m["diverged"] = r.diverged;
  m["failed"] = r.failed;
  m["batches"] = r.batches;
  m["seed"] = t.seed;
  m["ranks"] = ranks;
  m["threads"] = threads;
  m["loop"] = kernel ? "kernel" : "generic";
  m["wall_time_s"] = r.wall_seconds;
  m["evaluations_per_second"] = r.wall_seconds > 0 ? r.evaluations / r.wall_seconds : 0.0;
  m["optimizer_report"] = r.report;
  if (t.converged_decimals) {
    m["converged_decimals"] = *t.converged_decimals;
    m["evaluations_to_converge"] = EvaluationsToConverge(r.history, *t.converged_decimals);
  }
  return m;
}

// The start point: the components' own values of the tunables, flown once when every one lies in
// its bounds, so the tuned result can be judged against where the search began. Returns the start
// point when it was flown (empty when some value lies outside its bounds).
std::vector<double> RecordStart(const Experiment& e, GraphInstance& g, Json& m) {
  std::vector<double> x;
  Json outside = Json::array();
  for (const Tunable& t : e.plan.tunables) {
    if (t.initial < t.lo || t.initial > t.hi) outside.push_back(t.name);
    x.push_back(t.initial);
  }
  m["start_parameters"] = TunableValues(e.plan, x);
  if (!outside.empty()) {
    m["start_fitness"] = nullptr;
    m["start_outside_bounds"] = outside;
    return {};
  }
  m["start_fitness"] = EvaluateCandidate(e, g, x.data()).fitness;
  return x;
}

// Best parameters within 0.1 % of their range from a bound: named in metrics.json and a warning,
// since the optimum may lie beyond the search space.
void RecordAtBound(const Experiment& e, const std::vector<double>& best, Json& m) {
  Json at = Json::array();
  std::string names;
  for (size_t i = 0; i < e.plan.tunables.size() && i < best.size(); ++i) {
    const Tunable& t = e.plan.tunables[i];
    const double margin = 1e-3 * (t.hi - t.lo);
    const bool low = best[i] - t.lo <= margin, high = t.hi - best[i] <= margin;
    if (!low && !high) continue;
    at.push_back({{"name", t.name}, {"value", best[i]}, {"bound", low ? "lower" : "upper"}, {"limit", low ? t.lo : t.hi}});
    names += (names.empty() ? "" : ", ") + t.name + (low ? " (lower)" : " (upper)");
  }
  m["at_bound"] = at;
  if (!at.empty())
    std::fprintf(stderr, "warning: %s: best parameter(s) within 0.1 %% of a bound: %s; the search space may be too small\n",
                 e.plan.name.c_str(), names.c_str());
}

// history.csv (best-so-far per batch) and its plot, the swarms of a cooperative optimizer, and
// best_signals.csv when asked for.
void WriteSearch(RunFolder& folder, const Experiment& e, const DriverResult& r, const BestSignals& signals, Json& m) {
  std::string hist = "evaluations,best_fitness\n";
  char buf[64];
  for (auto& h : r.history) {
    std::snprintf(buf, sizeof buf, "%ld,%.17g\n", h.first, h.second);
    hist += buf;
  }
  folder.Write("history.csv", hist);
  PlotConvergence(folder, "history.csv", "convergence.png");
  // A cooperative optimizer's swarms, each swarm's best per generation (as the thesis's Fig. 28).
  if (WriteSwarmHistories(folder, {&r.report}, e.plan.group_names, "swarms")) m["swarms_file"] = "swarms.csv";
  if (e.task.best_signals) {
    folder.Write("best_signals.csv", signals.ToCsv(r.improvements));
    m["best_signals_file"] = "best_signals.csv";
  }
}

// A tune's workers on this process: one graph per thread, each with its own instances (created
// here, used by one thread each), the loop kernel they share, and the scorer over them. Every
// rank of a distributed tune builds the same.
struct TuneWorkers {
  WorkerPool pool;
  std::vector<std::unique_ptr<GraphInstance>> graphs;
  std::shared_ptr<const LoopKernel> kernel;
  BestSignals signals;
  LocalScorer scorer;

  // task.isolate: each worker's evaluations in a child process of its own (isolated_workers.hpp),
  // forked once the graphs exist, so a child starts with its worker's instances.
  std::vector<std::unique_ptr<IsolatedWorker>> isolated;
  std::unique_ptr<IsolatedScorer> isolated_scorer;

  TuneWorkers(const Experiment& e, bool quiet)
      : pool(e.task.optimizer->descriptor.sequential_only ? 1 : e.task.threads), signals(e.plan),
        scorer(pool, [this, &e](int worker, const double* x) { return EvaluateCandidate(e, *graphs[worker], x); },
               Capture(e)) {
    for (int w = 0; w < pool.size(); ++w) graphs.push_back(std::make_unique<GraphInstance>(e.plan));
    kernel = AttachLoopKernel(e.plan, e.task.objective, graphs, quiet);
    if (e.task.isolate) Isolate(e, quiet);
  }
  std::function<void(int, std::vector<double>&)> Capture(const Experiment& e) {
    if (!e.task.best_signals) return {};
    return [this](int worker, std::vector<double>& out) { signals.Take(*graphs[worker], out); };
  }
  // The in-process scorer's evaluation and capture, run in the children.
  void Isolate(const Experiment& e, bool quiet) {
    isolated = StartIsolatedWorkers(
        pool.size(),
        [this, &e](int w, int, const double* x, bool capture, double best_before, std::vector<double>& out) {
          const CandidateResult c = EvaluateCandidate(e, *graphs[w], x);
          if (capture && e.task.best_signals && c.status != CICADA_EVAL_FAILED && c.fitness < best_before)
            signals.Take(*graphs[w], out);
          return c;
        },
        e.task.evaluation_timeout_s);
    std::vector<IsolatedWorker*> lanes;
    for (auto& w : isolated) lanes.push_back(w.get());
    isolated_scorer = std::make_unique<IsolatedScorer>(pool, lanes, 0, e.plan.name, quiet);
  }
  BatchScorer& Scorer() { return isolated_scorer ? static_cast<BatchScorer&>(*isolated_scorer) : scorer; }
};

}  // namespace

void ServeTune(const Experiment& e, Distribution& d) {
  TuneWorkers workers(e, true);
  d.Serve(&workers.Scorer(), {});
}

Json RunTune(const Experiment& e, RunFolder& folder, const RunOptions& ro, Checkpoint& checkpoint) {
  const Plan& plan = e.plan;
  const TaskSpec& t = e.task;
  SearchSpace space = MakeSearchSpace(plan);
  TuneWorkers workers(e, ro.quiet);
  const std::shared_ptr<const LoopKernel>& kernel = workers.kernel;

  std::optional<DistributedScorer> spread;
  if (ro.distribution) spread.emplace(*ro.distribution, workers.Scorer());
  BatchScorer& scored = spread ? static_cast<BatchScorer&>(*spread) : workers.Scorer();
  // Isolated: the failures of every row, whichever rank scored it (their reasons travel).
  std::optional<FailureRecord> recorded;
  if (workers.isolated_scorer) recorded.emplace(scored);
  BatchScorer& scorer = recorded ? static_cast<BatchScorer&>(*recorded) : scored;

  DriverOptions dopt;
  dopt.seed = t.seed;
  dopt.max_evaluations = t.max_evaluations;
  dopt.progress = !ro.quiet;
  dopt.on_progress = ro.progress;
  dopt.label = plan.name;
  const std::optional<TuneState> saved = SetUpCheckpoint(t, checkpoint, ro, dopt, recorded ? &*recorded : nullptr);
  dopt.resume_from = saved ? &*saved : nullptr;
  dopt.capture = workers.Capture(e);  // the scorer's (on every rank); the driver keeps what it took
  DriverResult r = RunOptimizer(*t.optimizer, t.optimizer_params, space, scorer, dopt);
  const BestSignals& signals = workers.signals;
  const int threads = workers.pool.size();

  Json m = TuneMetrics(e, r, ro.distribution ? ro.distribution->size() : 1, threads, kernel != nullptr);
  if (recorded) {  // only when one failed: a run where none did has in-process metrics
    const std::vector<CandidateFailure> failures = recorded->Failures();
    if (!failures.empty()) m["failed_candidates"] = FailuresJson(failures, plan);
  }
  if (kernel) {  // what ran, in the open: the generated loop's source
    folder.Write("loop_kernel.cpp", kernel->source());
    m["loop_kernel"] = "loop_kernel.cpp";
  }
  WriteSearch(folder, e, r, signals, m);
  // The best candidate as an experiment to fly (tuned_config.hpp).
  folder.Write("tuned.json", TunedConfig(e, plan, r.best_x, plan.name + "_tuned", RunProvenance(e)).dump(2) + "\n");
  m["tuned_config"] = "tuned.json";

  const std::vector<double> start_x = RecordStart(e, *workers.graphs.front(), m);
  RecordAtBound(e, r.best_x, m);

  // Fly the best candidate once more and record it.
  RecordedRun best = Record(e, &r.best_x);
  m["best_run"] = OutcomeJson(best.outcome);
  // No candidate completed: the best fitness is a penalty, not a tuned result. Say so, and why.
  m["all_diverged"] = r.diverged > 0 && r.diverged + r.failed == r.evaluations;
  if (m["all_diverged"].get<bool>())
    std::fprintf(stderr, "warning: %s: all %ld candidates diverged; the best fitness %.6g is the divergence penalty (best: %s)\n",
                 plan.name.c_str(), r.evaluations, r.best_fitness, best.outcome.message.c_str());
  // The start point's flight beside the best's, in the plot (none without a start fitness).
  std::optional<RecordedRun> start;
  if (!start_x.empty() && !plan.tunables.empty()) start.emplace(Record(e, &start_x));
  WriteRecorded(folder, e, best, m, start ? &*start : nullptr);
  return m;
}

}  // namespace cicada::runtime
