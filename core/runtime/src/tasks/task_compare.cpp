// The compare task: K optimizers x R runs of the same tuning problem at one equal evaluation
// budget, with the statistics the thesis reports (Tables 4-6, 13-15).
//
// Run r of every method gets the seed DeriveSeed(task seed, r), so the methods meet the same
// sequence of seeds. Runs are spread over the worker pool; each run is sequential on its worker
// with that worker's own graph, so the numbers do not depend on the thread count. Each finished
// run is checkpointed, and `--resume` runs only the missing ones (checkpoint.hpp).
#include <algorithm>
#include <chrono>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>
#include <mutex>

#include <unistd.h>

#include "cicada/numerics/optimization/seed.hpp"
#include "cicada/numerics/optimization/statistics.hpp"
#include "cicada/runtime/distribution.hpp"
#include "cicada/runtime/method_files.hpp"
#include "tasks/best_signals.hpp"
#include "tasks/checkpoint.hpp"
#include "tasks/isolated_workers.hpp"
#include "cicada/runtime/plots.hpp"
#include "cicada/runtime/provenance.hpp"
#include "cicada/runtime/time_left.hpp"
#include "tasks/candidate_evaluation.hpp"
#include "tasks/loop_kernel_choice.hpp"
#include "tasks/recorded_run.hpp"
#include "tasks/search_space.hpp"
#include "tasks/swarm_histories.hpp"
#include "tasks/tasks.hpp"
#include "tasks/tuned_config.hpp"

namespace cicada::runtime {

namespace {

// One flight of fixed parameters: its fitness by the compare objective and its tracking metrics.
struct Flight {
  bool flown = false;
  double fitness = NAN;
  bool diverged = false;
  Json outcome, tracking = Json::array();
  std::vector<double> sae;  // of the first tracking pair
  double ste = NAN;
};

// x = nullptr flies the instance's configured parameters (a baseline).
Flight Fly(const FlightGraph& fg, GraphInstance& g, const double* x, double penalty) {
  std::vector<std::unique_ptr<TrackingMetrics>> tm;
  ObserverList obs;
  for (auto& p : fg.tracking) {
    tm.push_back(std::make_unique<TrackingMetrics>(p));
    obs.Add(tm.back().get());
  }
  Evaluated ev = EvaluateOn(fg.objective, penalty, g, x, tm.empty() ? nullptr : &obs);
  Flight f;
  f.flown = true;
  f.fitness = ev.candidate.fitness;
  f.diverged = ev.outcome.reason == Outcome::Diverged;
  f.outcome = OutcomeJson(ev.outcome);
  for (auto& m : tm) f.tracking.push_back(m->ToJson());
  if (!tm.empty()) f.sae = tm.front()->sae(), f.ste = tm.front()->ste();
  return f;
}

struct RunRecord {
  uint64_t seed = 0;
  DriverResult result;
  long evals_to_threshold = -1;  // -1: never reached
  long evals_to_converge = -1;   // with converged_decimals (from the history, so not checkpointed)
  Flight best;                   // the run's best, re-flown on the method's graph
  std::vector<Flight> also;      // the run's best on each also_evaluate graph
  std::vector<CandidateFailure> failures;  // task.isolate: candidates whose worker crashed or hung
};

// Best-so-far at an evaluation count, from a run's (evaluations, best) history.
double BestAt(const std::vector<std::pair<long, double>>& h, long evals) {
  double v = h.empty() ? NAN : h.front().second;
  for (auto& p : h) {
    if (p.first > evals) break;
    v = p.second;
  }
  return v;
}

std::string Num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string PValue(const numerics::TTest& t) {
  if (!t.valid) return "n/a";
  char b[32];
  std::snprintf(b, sizeof b, t.p < 1e-4 ? "%.2e" : "%.4f", t.p);
  return b;
}

Json TestJson(const numerics::TTest& t) { return {{"t", t.t}, {"df", t.df}, {"p", t.valid ? Json(t.p) : Json()}}; }

// One row of a comparison table: a method's R flights (fitness = each run's final best, or its
// re-evaluation) or a baseline's single flight.
struct Row {
  std::string name, optimizer;
  bool baseline = false;
  std::vector<double> fitness;
  std::vector<const Flight*> flights;  // tracking metrics (and divergence) per value
  long reached = 0;                    // runs that reached the threshold (main table)
  double mean_evals = NAN;
  std::vector<double> converge;        // per run, evaluations to converge (main table, converged_decimals)
  std::vector<double> evaluations;     // per run, the evaluations its optimizer used (none for a baseline)
};

// A fixed-parameter baseline's row: its one flight, compared by a one-sample test.
Row BaselineRow(const std::string& name, const Flight& flight) {
  Row row;
  row.name = name;
  row.optimizer = "baseline";
  row.baseline = true;
  row.fitness = {flight.fitness};
  row.flights = {&flight};
  return row;
}

struct TrackingSummary {
  long completed = 0;  // flights that completed: the metrics cover the whole horizon
  std::vector<numerics::Summary> sae;
  numerics::Summary ste;
};

TrackingSummary SummariseTracking(const Row& row, int size) {
  TrackingSummary ts;
  std::vector<std::vector<double>> sae(size);
  std::vector<double> ste;
  for (const Flight* f : row.flights) {
    if (!f->flown || f->diverged || static_cast<int>(f->sae.size()) != size) continue;
    ++ts.completed;
    for (int i = 0; i < size; ++i) sae[i].push_back(f->sae[i]);
    ste.push_back(f->ste);
  }
  for (auto& v : sae) ts.sae.push_back(numerics::Summarise(v));
  ts.ste = numerics::Summarise(ste);
  return ts;
}

struct Table {
  std::string md, csv;
  std::vector<Json> rows;  // per row, the statistics for metrics.json
};

// Which optional columns a table has.
struct Columns {
  const TrackingPair* pair = nullptr;  // SAE[i], STE of the first tracking pair
  bool threshold = false;              // reached, mean evaluations to the threshold
  std::optional<int> converged;        // evaluations to converge to this decimal
  bool diverged = false;               // any best flight diverged
  int runs = 0;
};

// One table row in the making: its markdown and CSV text and its metrics.json statistics.
struct RowText {
  std::string md, csv;
  Json j = Json::object();
};

void AddHeader(Table& tb, const Columns& c) {
  const int n = c.pair ? c.pair->size : 0;
  tb.csv = "method,optimizer,runs,mean,std,best,worst,median,reached_threshold,mean_evaluations_to_threshold,p_student,"
           "p_welch,p_one_sample,diverged";
  if (c.converged) tb.csv += ",mean_evaluations_to_converge,std_evaluations_to_converge";
  for (int i = 0; i < n; ++i) tb.csv += ",sae" + std::to_string(i) + "_mean,sae" + std::to_string(i) + "_std";
  if (c.pair) tb.csv += ",ste_mean,ste_std";
  tb.csv += ",evaluations_mean,evaluations_min,evaluations_max\n";
  tb.md = "| Method | Mean | Std | Best | Worst |" + std::string(c.threshold ? " Reached | Mean evals to threshold |" : "") +
          " p (Student) | p (Welch) |";
  std::string rule = "|---|---|---|---|---|" + std::string(c.threshold ? "---|---|" : "") + "---|---|";
  if (c.converged) tb.md += " Evals to 10^-" + std::to_string(*c.converged) + " |", rule += "---|";
  for (int i = 0; i < n; ++i) tb.md += " SAE[" + std::to_string(i) + "] |", rule += "---|";
  if (c.pair) tb.md += " STE |", rule += "---|";
  if (c.diverged) tb.md += " Diverged |", rule += "---|";
  tb.md += " Evaluations used |", rule += "---|";
  tb.md += "\n" + rule + "\n";
}

// A baseline's cells up to the p-values: its one value and the one-sample test.
void BaselineCells(const Row& row, const std::vector<double>& reference, const Columns& c, RowText& x) {
  const double v = row.fitness.front();
  const numerics::TTest o = numerics::OneSampleTTest(reference, v);
  x.j["fitness"] = v;
  x.j["best"] = v;
  x.j["one_sample"] = TestJson(o);
  x.md += " - | - | " + Num(v) + " | - |" + (c.threshold ? std::string(" - | - |") : "") + " " + PValue(o) +
          " (one-sample) | - |";
  x.csv += ",," + Num(v) + ",,,,,,," + (o.valid ? Num(o.p) : "");
}

// A method's cells up to the p-values: the summary of its values and the two-sample tests
// against the reference (none for the reference itself).
void MethodCells(const Row& row, const std::vector<double>& reference, bool is_ref, const Columns& c, RowText& x) {
  const numerics::Summary s = numerics::Summarise(row.fitness);
  numerics::TTest st, wt;
  if (!is_ref) st = numerics::StudentTTest(row.fitness, reference), wt = numerics::WelchTTest(row.fitness, reference);
  x.j = {{"mean", s.mean}, {"std", s.std}, {"best", s.best}, {"worst", s.worst}, {"median", s.median}};
  if (!is_ref) x.j["student"] = TestJson(st), x.j["welch"] = TestJson(wt);
  const std::string ps = is_ref ? "(reference)" : PValue(st), pw = is_ref ? "(reference)" : PValue(wt);
  x.md += " " + Num(s.mean) + " | " + Num(s.std) + " | " + Num(s.best) + " | " + Num(s.worst) + " |" +
          (c.threshold ? " " + std::to_string(row.reached) + "/" + std::to_string(c.runs) + " | " +
                             (row.reached ? Num(row.mean_evals) : "-") + " |"
                       : "") +
          " " + ps + " | " + pw + " |";
  x.csv += Num(s.mean) + "," + Num(s.std) + "," + Num(s.best) + "," + Num(s.worst) + "," + Num(s.median) + "," +
           (c.threshold ? std::to_string(row.reached) : "") + "," + (row.reached ? Num(row.mean_evals) : "") + "," +
           (is_ref || !st.valid ? "" : Num(st.p)) + "," + (is_ref || !wt.valid ? "" : Num(wt.p)) + ",";
}

// Evaluations to converge: mean ± std over a method's runs ("-" for a baseline, which has none).
void ConvergeCells(const Row& row, RowText& x) {
  if (row.converge.empty()) {
    x.md += " - |";
    x.csv += ",,";
    return;
  }
  const numerics::Summary s = numerics::Summarise(row.converge);
  const bool spread = row.converge.size() > 1;
  x.md += " " + Num(s.mean) + (spread ? " ± " + Num(s.std) : "") + " |";
  x.csv += "," + Num(s.mean) + "," + (spread ? Num(s.std) : "");
  x.j["mean_evaluations_to_converge"] = s.mean;
  x.j["std_evaluations_to_converge"] = spread ? Json(s.std) : Json();
}

// The evaluations each run's optimizer used: mean (min–max) over the runs, so that a method that
// stopped early (a stall rule, or task.budgets "own_rules") shows it; "-" for a baseline.
void EvaluationsCells(const Row& row, RowText& x) {
  if (row.evaluations.empty()) {
    x.md += " - |";
    x.csv += ",,,";
    return;
  }
  const numerics::Summary s = numerics::Summarise(row.evaluations);  // best = min, worst = max
  x.md += " " + Num(s.mean) + " (" + Num(s.best) + "–" + Num(s.worst) + ") |";
  x.csv += "," + Num(s.mean) + "," + Num(s.best) + "," + Num(s.worst);
  x.j["evaluations_used"] = {{"mean", s.mean}, {"min", s.best}, {"max", s.worst}};
}

// Mean ± std of the first tracking pair's SAE per element and STE over the completed flights.
void TrackingCells(const Row& row, const TrackingPair& pair, RowText& x) {
  const int n = pair.size;
  const TrackingSummary ts = SummariseTracking(row, n);
  auto cell = [&](const numerics::Summary& v) {
    if (ts.completed == 0) return std::string("-");
    return row.baseline || ts.completed < 2 ? Num(v.mean) : Num(v.mean) + " ± " + Num(v.std);
  };
  auto csv_cells = [&](const numerics::Summary& v) {
    if (ts.completed == 0) return std::string(",,");
    return "," + Num(v.mean) + "," + (row.baseline || ts.completed < 2 ? "" : Num(v.std));
  };
  Json sm = Json::array(), ss = Json::array();
  for (int i = 0; i < n; ++i) {
    x.md += " " + cell(ts.sae[i]) + " |";
    x.csv += csv_cells(ts.sae[i]);
    sm.push_back(ts.completed ? Json(ts.sae[i].mean) : Json());
    ss.push_back(ts.completed > 1 ? Json(ts.sae[i].std) : Json());
  }
  x.md += " " + cell(ts.ste) + " |";
  x.csv += csv_cells(ts.ste);
  x.j["tracking_summary"] = {{"reference", pair.reference}, {"output", pair.output}, {"completed", ts.completed},
                             {"sae_mean", sm}, {"sae_std", ss},
                             {"ste_mean", ts.completed ? Json(ts.ste.mean) : Json()},
                             {"ste_std", ts.completed > 1 ? Json(ts.ste.std) : Json()}};
}

// The comparison table: mean, std, best, worst, p-values against the reference row (two-sample
// for methods, one-sample for baselines), and the optional columns.
Table MakeTable(const std::vector<Row>& rows, int ref, Columns c) {
  Table tb;
  for (auto& row : rows)
    for (const Flight* f : row.flights) c.diverged = c.diverged || (f->flown && f->diverged);
  AddHeader(tb, c);
  const std::vector<double>& reference = rows[ref].fitness;
  for (size_t k = 0; k < rows.size(); ++k) {
    const Row& row = rows[k];
    RowText x;
    x.md = "| " + row.name + " |";
    x.csv = row.name + "," + row.optimizer + "," + std::to_string(row.fitness.size()) + ",";
    if (row.baseline) BaselineCells(row, reference, c, x);
    else MethodCells(row, reference, static_cast<int>(k) == ref, c, x);
    long diverged = 0;
    for (const Flight* f : row.flights) diverged += f->flown && f->diverged;
    x.j["diverged"] = diverged;
    x.csv += "," + std::to_string(diverged);
    if (c.converged) ConvergeCells(row, x);
    if (c.pair) TrackingCells(row, *c.pair, x);
    if (c.diverged) x.md += " " + std::to_string(diverged) + "/" + std::to_string(row.flights.size()) + " |";
    EvaluationsCells(row, x);
    tb.md += x.md + "\n";
    tb.csv += x.csv + "\n";
    tb.rows.push_back(x.j);
  }
  return tb;
}

Json BaselineJson(const BaselineSpec& b, const Flight& f, const Json& stats) {
  Json j = {{"name", b.name}, {"config", b.config}, {"fitness", f.fitness}, {"outcome", f.outcome}, {"tracking", f.tracking}};
  for (auto it = stats.begin(); it != stats.end(); ++it)
    if (!j.contains(it.key())) j[it.key()] = it.value();
  return j;
}

// --- Checkpoint entries: one finished (method, run), every double exact (hex floats). The JSON
// the flights carry (outcome, tracking) goes into metrics.json only, which prints a non-finite
// number as null either way.

Json FlightJson(const Flight& f) {
  return {{"flown", f.flown}, {"fitness", HexDouble(f.fitness)}, {"diverged", f.diverged}, {"outcome", f.outcome},
          {"tracking", f.tracking}, {"sae", HexDoubles(f.sae)}, {"ste", HexDouble(f.ste)}};
}

Flight FlightFromJson(const Json& j) {
  Flight f;
  f.flown = j.at("flown").get<bool>();
  f.fitness = FromHexDouble(j.at("fitness"));
  f.diverged = j.at("diverged").get<bool>();
  f.outcome = j.at("outcome");
  f.tracking = j.at("tracking");
  f.sae = FromHexDoubles(j.at("sae"));
  f.ste = FromHexDouble(j.at("ste"));
  return f;
}

Json RecordJson(const RunRecord& r) {
  Json also = Json::array();
  for (const Flight& f : r.also) also.push_back(FlightJson(f));
  Json j = {{"seed", r.seed}, {"result", DriverResultJson(r.result)}, {"evals_to_threshold", r.evals_to_threshold},
            {"best", FlightJson(r.best)}, {"also", also}};
  if (!r.failures.empty()) j["failures"] = FailuresCheckpointJson(r.failures);  // a resume lost them without it
  return j;
}

RunRecord RecordFromJson(const Json& j) {
  RunRecord r;
  r.seed = j.at("seed").get<uint64_t>();
  r.result = DriverResultFromJson(j.at("result"));
  r.evals_to_threshold = j.at("evals_to_threshold").get<long>();
  r.best = FlightFromJson(j.at("best"));
  for (const auto& f : j.at("also")) r.also.push_back(FlightFromJson(f));
  if (j.contains("failures")) r.failures = FailuresFromCheckpointJson(j.at("failures"));
  return r;
}

std::string EntryName(int k, int r) { return "run-" + std::to_string(k) + "-" + std::to_string(r); }

// The runs a resumed compare finds in its checkpoint; true where runs[j] is one of them.
std::vector<bool> LoadRecordedRuns(const Checkpoint& checkpoint, const TaskSpec& t, std::vector<RunRecord>& runs) {
  const int K = static_cast<int>(t.methods.size()), R = t.runs;
  std::vector<bool> done(static_cast<size_t>(K) * R, false);
  for (int j = 0; j < K * R; ++j) {
    const Checkpoint::Entry* e = checkpoint.Find(EntryName(j / R, j % R), CompareRunStandsFor(t, j / R, j % R));
    if (!e) continue;
    try {
      runs[j] = RecordFromJson(e->meta);
    } catch (const std::exception&) {
      throw ConfigError({Diagnostic{checkpoint.folder(), 0, 0, "cannot resume: the entry of run " + std::to_string(j % R + 1) +
                                                                   " of method " + std::to_string(j / R + 1) +
                                                                   " is damaged; run without --resume to start again"}});
    }
    done[j] = true;
  }
  return done;
}

// --- Running the K x R tunes.

// Per worker, one instance of each graph it flies, made on first use: graph k < K is method k's,
// graph K + q K + k method k's on also_evaluate entry q. simulation.loop: each method's tuning
// flights run on its graph's loop kernel, made up front.
class CompareGraphs {
 public:
  CompareGraphs(const TaskSpec& t, int workers, bool quiet) : K_(static_cast<int>(t.methods.size())) {
    graphs_.resize(workers);
    for (auto& g : graphs_) g.resize(static_cast<size_t>(K_) * (1 + t.also_evaluate.size()));
    kernels_.resize(K_);
    for (int k = 0; k < K_; ++k) {
      const Plan& p = *t.methods[k].graph.plan;
      if (p.loop == "generic") continue;
      graphs_[0][k] = std::make_unique<GraphInstance>(p);
      kernels_[k] = MakeLoopKernel(p, t.methods[k].graph.objective, *graphs_[0][k], quiet);
      if (kernels_[k]) graphs_[0][k]->UseLoopKernel(kernels_[k]);
    }
  }
  GraphInstance& Method(int worker, int k, const Plan& p) { return Get(worker, k, p); }
  GraphInstance& Also(int worker, int q, int k, const Plan& p) { return Get(worker, K_ + q * K_ + k, p); }
  const std::shared_ptr<const LoopKernel>& kernel(int k) const { return kernels_[k]; }

 private:
  GraphInstance& Get(int worker, int id, const Plan& p) {
    auto& slot = graphs_[worker][id];
    if (!slot) {
      slot = std::make_unique<GraphInstance>(p);
      if (id < K_ && kernels_[id]) slot->UseLoopKernel(kernels_[id]);
    }
    return *slot;
  }

  int K_;
  std::vector<std::vector<std::unique_ptr<GraphInstance>>> graphs_;
  std::vector<std::shared_ptr<const LoopKernel>> kernels_;
};

// task.isolate: one child process per worker, scoring the tuning flights of any method k (the
// child's own copy of the worker's graphs); the bests are flown again in the parent.
struct Isolation {
  std::vector<std::unique_ptr<IsolatedWorker>> workers;
  std::string name;
  bool quiet = false;
};

std::unique_ptr<Isolation> Isolate(const TaskSpec& t, CompareGraphs& graphs, int workers, const std::string& name,
                                   bool quiet) {
  if (!t.isolate) return nullptr;
  auto iso = std::make_unique<Isolation>();
  iso->name = name;
  iso->quiet = quiet;
  iso->workers = StartIsolatedWorkers(
      workers,
      [&t, &graphs](int w, int k, const double* x, bool capture, double best_before, std::vector<double>& out) {
        const MethodSpec& m = t.methods[k];
        GraphInstance& g = graphs.Method(w, k, *m.graph.plan);
        const CandidateResult c = EvaluateOn(m.graph.objective, t.divergence_penalty, g, x).candidate;
        if (capture && t.best_signals && c.status != CICADA_EVAL_FAILED && c.fitness < best_before)
          BestSignals(*m.graph.plan).Take(g, out);
        return c;
      },
      t.evaluation_timeout_s);
  return iso;
}

// Run r of method k, sequential on its worker: the tune, then its best flown once more for its
// tracking metrics and on every also_evaluate graph.
RunRecord RunOne(const TaskSpec& t, const SearchSpace& space, int k, int r, CompareGraphs& graphs, int worker,
                 Isolation* iso) {
  const MethodSpec& m = t.methods[k];
  RunRecord rec;
  rec.seed = numerics::DeriveSeed(t.seed, static_cast<uint64_t>(r));
  WorkerPool sequential(1);
  GraphInstance& g = graphs.Method(worker, k, *m.graph.plan);
  CandidateEvaluator evaluate = [&](int, const double* x) {
    return EvaluateOn(m.graph.objective, t.divergence_penalty, g, x).candidate;
  };
  DriverOptions d;
  d.seed = rec.seed;
  d.max_evaluations = t.max_evaluations;
  d.progress = false;
  const BestSignals signals(*m.graph.plan);
  if (t.best_signals) d.capture = [&](int, std::vector<double>& out) { signals.Take(g, out); };
  if (iso) {
    IsolatedScorer scorer(sequential, {iso->workers[static_cast<size_t>(worker)].get()}, k,
                          iso->name + ": " + m.name + " run " + std::to_string(r + 1), iso->quiet);
    FailureRecord recorded(scorer);
    rec.result = RunOptimizer(*m.optimizer, m.params, space, recorded, d);
    rec.failures = recorded.Failures();
  } else {
    rec.result = RunOptimizer(*m.optimizer, m.params, space, sequential, evaluate, d);
  }
  if (t.threshold)
    for (auto& h : rec.result.history)
      if (h.second <= *t.threshold) {
        rec.evals_to_threshold = h.first;
        break;
      }
  if (rec.result.best_x.size() == m.graph.plan->tunables.size()) {
    const double* x = rec.result.best_x.data();
    rec.best = Fly(m.graph, g, x, t.divergence_penalty);
    for (size_t q = 0; q < t.also_evaluate.size(); ++q) {
      const FlightGraph& fg = t.also_evaluate[q].graphs[k];
      rec.also.push_back(Fly(fg, graphs.Also(worker, static_cast<int>(q), k, *fg.plan), x, t.divergence_penalty));
    }
  }
  return rec;
}

// "[name] i of n runs done" on stderr, at most every 2 s and once at the end; and the same for
// RunOptions::progress, with the evaluations of the finished runs.
class RunProgress {
 public:
  using Callback = std::function<void(long, long, double)>;
  RunProgress(std::string name, int total, int finished, long evaluations, long budget, bool quiet, Callback callback)
      : name_(std::move(name)), total_(total), finished_(finished), resumed_(finished), evaluations_(evaluations),
        budget_(budget), quiet_(quiet), callback_(std::move(callback)), start_(std::chrono::steady_clock::now()),
        last_(start_) {}
  void Tick(long evaluations) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++finished_;
    evaluations_ += evaluations;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ <= std::chrono::seconds(2) && finished_ != total_) return;
    last_ = now;
    if (callback_) callback_(evaluations_, budget_, std::numeric_limits<double>::quiet_NaN());
    if (quiet_) return;
    const double t = std::chrono::duration<double>(now - start_).count();
    std::fprintf(stderr, "[%s] %d of %d runs done, %.1f s%s\n", name_.c_str(), finished_, total_, t,
                 TimeLeftText(finished_ - resumed_, total_ - resumed_, t).c_str());
  }

 private:
  std::string name_;
  int total_, finished_, resumed_;  // resumed_: those the checkpoint held, not timed here
  long evaluations_, budget_;
  bool quiet_;
  Callback callback_;
  std::chrono::steady_clock::time_point start_, last_;
  std::mutex mutex_;
};

// The search spaces of the methods.
std::vector<SearchSpace> MethodSpaces(const TaskSpec& t) {
  std::vector<SearchSpace> spaces;
  for (auto& m : t.methods) spaces.push_back(MakeSearchSpace(*m.graph.plan));
  return spaces;
}

// The (method, run) pairs j = k R + r named in `jobs`, spread over the pool; run_one(worker, j).
void RunOnPool(WorkerPool& pool, const std::vector<int>& jobs, const std::function<void(int, int)>& run_one) {
  pool.Run(static_cast<int>(jobs.size()), [&](int worker, int i) { run_one(worker, jobs[i]); });
}

// Every (method, run), spread over the pool (and the ranks of a distributed run); each finished
// one is checkpointed, and a resumed compare runs only those its checkpoint lacks.
std::vector<RunRecord> RunAll(const TaskSpec& t, const std::string& name, WorkerPool& pool, CompareGraphs& graphs,
                              Checkpoint& checkpoint, const RunOptions& ro, Isolation* iso) {
  const bool quiet = ro.quiet;
  Distribution* const dist = ro.distribution;
  const int K = static_cast<int>(t.methods.size()), R = t.runs;
  const std::vector<SearchSpace> spaces = MethodSpaces(t);
  std::vector<RunRecord> runs(static_cast<size_t>(K) * R);
  const std::vector<bool> recorded = LoadRecordedRuns(checkpoint, t, runs);
  const int n_recorded = static_cast<int>(std::count(recorded.begin(), recorded.end(), true));
  if (checkpoint.resumed() && !quiet)
    std::fprintf(stderr, "note: resuming: %d of %d runs from %s\n", n_recorded, K * R, checkpoint.folder().c_str());
  long recorded_evaluations = 0;
  for (int j = 0; j < K * R; ++j)
    if (recorded[j]) recorded_evaluations += runs[j].result.evaluations;
  RunProgress progress(name, K * R, n_recorded, recorded_evaluations, static_cast<long>(K) * R * t.max_evaluations,
                       quiet, ro.progress);
  std::vector<int> todo;
  for (int j = 0; j < K * R; ++j)
    if (!recorded[j]) todo.push_back(j);
  auto run_one = [&](int worker, int j) {
    runs[j] = RunOne(t, spaces[j / R], j / R, j % R, graphs, worker, iso);
    checkpoint.Save(EntryName(j / R, j % R), CompareRunStandsFor(t, j / R, j % R), RecordJson(runs[j]));
    progress.Tick(runs[j].result.evaluations);
  };
  if (!dist) {
    RunOnPool(pool, todo, run_one);
  } else {  // records travel as the checkpoint's entries: every double exact
    dist->RunJobs(todo, pool.size(), [&](const std::vector<int>& mine) { RunOnPool(pool, mine, run_one); },
                  [&](int j, const Json& record) {
                    runs[j] = RecordFromJson(record);
                    checkpoint.Save(EntryName(j / R, j % R), CompareRunStandsFor(t, j / R, j % R), record);
                    progress.Tick(runs[j].result.evaluations);
                  });
  }
  for (auto& r : runs) {
    if (r.also.size() != t.also_evaluate.size()) r.also.resize(t.also_evaluate.size());  // a run with no best flies nothing
    if (t.converged_decimals) r.evals_to_converge = EvaluationsToConverge(r.result.history, *t.converged_decimals);
  }
  return runs;
}

// --- The tables and metrics.json.

// Each fixed-parameter graph flown once.
std::vector<Flight> FlyBaselines(const std::vector<BaselineSpec>& bs, double penalty) {
  std::vector<Flight> out;
  for (auto& b : bs) {
    GraphInstance g(*b.graph.plan);
    out.push_back(Fly(b.graph, g, nullptr, penalty));
  }
  return out;
}

// The main table's method rows: each run's final best fitness.
std::vector<Row> MethodRows(const TaskSpec& t, const std::vector<RunRecord>& runs) {
  const int K = static_cast<int>(t.methods.size()), R = t.runs;
  std::vector<Row> rows;
  for (int k = 0; k < K; ++k) {
    Row row;
    row.name = t.methods[k].name;
    row.optimizer = t.methods[k].optimizer->descriptor.name;
    double evals_sum = 0;
    for (int r = 0; r < R; ++r) {
      const RunRecord& rec = runs[k * R + r];
      row.fitness.push_back(rec.result.best_fitness);
      row.flights.push_back(&rec.best);
      if (rec.evals_to_threshold >= 0) ++row.reached, evals_sum += rec.evals_to_threshold;
      if (t.converged_decimals) row.converge.push_back(static_cast<double>(rec.evals_to_converge));
      row.evaluations.push_back(static_cast<double>(rec.result.evaluations));
    }
    row.mean_evals = row.reached ? evals_sum / row.reached : NAN;
    rows.push_back(row);
  }
  return rows;
}

Json RunJson(const TaskSpec& t, const MethodSpec& m, const RunRecord& rec) {
  Json pr = {{"seed", rec.seed}, {"best_fitness", rec.result.best_fitness},
             {"evaluations", rec.result.evaluations}, {"diverged", rec.result.diverged},
             {"wall_time_s", rec.result.wall_seconds}};
  pr["all_diverged"] = rec.result.diverged > 0 && rec.result.diverged + rec.result.failed == rec.result.evaluations;
  if (!rec.failures.empty()) {  // only then: a run where nothing crashed has the in-process record
    pr["failed"] = rec.result.failed;
    pr["failed_candidates"] = FailuresJson(rec.failures, *m.graph.plan);
  }
  if (t.threshold) pr["evaluations_to_threshold"] = rec.evals_to_threshold >= 0 ? Json(rec.evals_to_threshold) : Json();
  if (t.converged_decimals) pr["evaluations_to_converge"] = rec.evals_to_converge;
  pr["best_parameters"] = TunableValues(*m.graph.plan, rec.result.best_x);
  if (rec.best.flown) {
    pr["best_run"] = rec.best.outcome;
    pr["best_run"]["fitness"] = rec.best.fitness;
    pr["tracking"] = rec.best.tracking;
  }
  return pr;
}

// metrics.json's entry for method k (and its loop kernel's source, written beside it).
Json MethodJson(const TaskSpec& t, int k, int ref, const std::vector<RunRecord>& runs, const Table& main, const Row& row,
                const CompareGraphs& graphs, RunFolder& folder) {
  const MethodSpec& m = t.methods[k];
  const int R = t.runs;
  long diverged = 0;
  Json per_run = Json::array();
  for (int r = 0; r < R; ++r) {
    diverged += runs[k * R + r].result.diverged;
    per_run.push_back(RunJson(t, m, runs[k * R + r]));
  }
  const Json& st = main.rows[k];
  Json mj = {{"name", m.name}, {"optimizer", m.optimizer->descriptor.name}, {"params", m.params},
             {"mean", st["mean"]}, {"std", st["std"]}, {"best", st["best"]}, {"worst", st["worst"]},
             {"median", st["median"]}, {"diverged_evaluations", diverged}, {"best_runs_diverged", st["diverged"]}};
  if (!m.components.empty()) mj["components"] = m.components;
  mj["loop"] = graphs.kernel(k) ? "kernel" : "generic";
  if (graphs.kernel(k)) {  // what ran, in the open: the generated loop's source
    const std::string file = "loop_kernel_" + std::to_string(k + 1) + ".cpp";
    folder.Write(file, graphs.kernel(k)->source());
    mj["loop_kernel"] = file;
  }
  if (!m.components.empty() || m.own_tunables) {
    Json names = Json::array();
    for (auto& tu : m.graph.plan->tunables) names.push_back(tu.name);
    mj["tunables"] = names;
  }
  if (t.threshold) {
    mj["reached_threshold"] = row.reached;
    mj["mean_evaluations_to_threshold"] = row.reached ? Json(row.mean_evals) : Json();
  }
  if (t.converged_decimals) {
    mj["mean_evaluations_to_converge"] = st["mean_evaluations_to_converge"];
    mj["std_evaluations_to_converge"] = st["std_evaluations_to_converge"];
  }
  if (k != ref) mj["student"] = st["student"], mj["welch"] = st["welch"];
  mj["evaluations_used"] = st["evaluations_used"];
  if (st.contains("tracking_summary")) mj["tracking_summary"] = st["tracking_summary"];
  mj["runs"] = per_run;
  return mj;
}

// convergence.csv (and its plot): mean best-so-far over runs on a grid of 100 evaluation counts;
// convergence_range.csv: the min and max over runs there (the band in report.html).
void WriteConvergence(RunFolder& folder, const TaskSpec& t, const std::vector<RunRecord>& runs) {
  const int K = static_cast<int>(t.methods.size()), R = t.runs, G = 100;
  std::string conv = "evaluations", range = "evaluations";  // range: report.html's band
  std::vector<std::string> titles;
  for (auto& m : t.methods) conv += "," + m.name, range += "," + m.name + " min," + m.name + " max", titles.push_back(m.name);
  conv += "\n", range += "\n";
  for (int g = 1; g <= G; ++g) {
    long evals = static_cast<long>(std::llround(double(t.max_evaluations) * g / G));
    conv += std::to_string(evals), range += std::to_string(evals);
    for (int k = 0; k < K; ++k) {
      double sum = 0, lo = INFINITY, hi = -INFINITY;
      int n = 0;
      for (int r = 0; r < R; ++r) {
        double v = BestAt(runs[k * R + r].result.history, evals);
        if (std::isfinite(v)) sum += v, ++n, lo = std::min(lo, v), hi = std::max(hi, v);
      }
      conv += "," + (n ? Num(sum / n) : std::string(""));
      range += n ? "," + Num(lo) + "," + Num(hi) : std::string(",,");
    }
    conv += "\n", range += "\n";
  }
  folder.Write("convergence.csv", conv);
  folder.Write("convergence_range.csv", range);
  PlotColumns(folder, "convergence.csv", titles, "evaluations", "mean best fitness over runs", "convergence.png");
}

// Cooperative optimizers report each swarm's history: the mean over runs of every swarm's best
// per generation, one file and plot per such method (as the thesis's Fig. 28).
Json WriteSwarmFiles(RunFolder& folder, const TaskSpec& t, const std::vector<RunRecord>& runs) {
  const int R = t.runs;
  Json files = Json::array();
  for (size_t k = 0; k < t.methods.size(); ++k) {
    const std::string slug = MethodSlug(t.methods[k].name);
    std::vector<const Json*> reports;
    for (int r = 0; r < R; ++r) reports.push_back(&runs[k * R + r].result.report);
    if (!WriteSwarmHistories(folder, reports, t.methods[k].graph.plan->group_names, "swarms_" + slug)) continue;
    files.push_back("swarms_" + slug + ".csv");
  }
  return files;
}

// best_signals_<slug>.csv per method: the improvements of its best run (the lowest final best; the
// first such run on ties), as a tune with that run's seed writes best_signals.csv. Returns, per
// method, {"file", "run" (0-based), "seed"}.
// Method k's best run: the lowest final best; the first such run on ties.
int BestRun(const TaskSpec& t, const std::vector<RunRecord>& runs, size_t k) {
  const int R = t.runs;
  int best = 0;
  for (int r = 1; r < R; ++r)
    if (runs[k * R + r].result.best_fitness < runs[k * R + best].result.best_fitness) best = r;
  return best;
}

Json WriteBestSignals(RunFolder& folder, const TaskSpec& t, const std::vector<RunRecord>& runs) {
  const int R = t.runs;
  Json out = Json::array();
  for (size_t k = 0; k < t.methods.size(); ++k) {
    const int best = BestRun(t, runs, k);
    const RunRecord& rec = runs[k * R + best];
    const std::string file = "best_signals_" + MethodSlug(t.methods[k].name) + ".csv";
    folder.Write(file, BestSignals(*t.methods[k].graph.plan).ToCsv(rec.result.improvements));
    out.push_back({{"file", file}, {"run", best}, {"seed", rec.seed}});
  }
  return out;
}

// timeseries_<slug>.csv per method: the logged signals of its best run (BestRun), flown once more
// on a fresh instance of the method's graph, for report.html's overlay of the methods.
void WriteBestTimeSeries(RunFolder& folder, const TaskSpec& t, const std::vector<RunRecord>& runs) {
  for (size_t k = 0; k < t.methods.size(); ++k) {
    const Plan& plan = *t.methods[k].graph.plan;
    const RunRecord& rec = runs[k * t.runs + BestRun(t, runs, k)];
    if (plan.logged.empty() || rec.result.best_x.size() != plan.tunables.size()) continue;
    GraphInstance g(plan);
    g.SetTunables(rec.result.best_x.data());
    TimeSeries series(plan, plan.logged);
    const Outcome o = g.Run(&series);
    if (o.reason == Outcome::Failed) throw RunError(t.methods[k].name + ": its best run, flown again: " + o.message);
    folder.Write(MethodTimeSeriesFile(t.methods[k].name), series.ToCsv());
  }
}

// tuned-<slug>.json per method: its best run's parameters as an experiment to fly on the
// method's own graph (tuned_config.hpp). Returns the file names, per method.
std::vector<std::string> WriteTunedConfigs(RunFolder& folder, const Experiment& e, const std::vector<RunRecord>& runs,
                                           const Json& provenance) {
  const TaskSpec& t = e.task;
  std::vector<std::string> files;
  for (size_t k = 0; k < t.methods.size(); ++k) {
    const RunRecord& rec = runs[k * t.runs + BestRun(t, runs, k)];
    const std::string slug = MethodSlug(t.methods[k].name), file = "tuned-" + slug + ".json";
    const Json config = TunedConfig(e, *t.methods[k].graph.plan, rec.result.best_x,
                                    e.plan.name + "_" + slug + "_tuned", provenance);
    folder.Write(file, config.dump(2) + "\n");
    files.push_back(file);
  }
  return files;
}

// The prose around the tables: what the objective is, which tests, and the stamp (date, host,
// threads, wall time: the only part of comparison*.md that differs between identical runs).
struct TableText {
  std::string objective, tests, columns, stamp;
  std::string foot;  // provenance: the build and the plugin libraries (provenance.hpp)
};

TableText DescribeTables(const TaskSpec& t, const TrackingPair* pair, int ranks, int threads, double wall) {
  TableText x;
  x.objective = t.objective.metric == "signal" ? "final value of " + t.objective.signal
                                               : t.objective.metric + " of " + t.objective.pair.reference + " - " +
                                                     t.objective.pair.output;
  bool any_baseline = !t.baselines.empty();
  for (auto& ev : t.also_evaluate) any_baseline = any_baseline || !ev.baselines.empty();
  x.tests = "p-values: two-sided two-sample t-tests (Student, Welch) of each method's values against " + t.reference +
            "'s" +
            std::string(any_baseline ? "; for a baseline (a fixed-parameter graph flown once) the one-sample t-test of " +
                                           t.reference + "'s values against its fitness"
                                     : "") +
            ".";
  x.columns = pair ? " SAE[i] and STE: mean ± std over the runs of the first tracking pair (" + pair->reference + " - " +
                         pair->output + ") when each run's best is flown once more, completed flights only."
                   : "";
  if (t.converged_decimals) {
    const std::string d = std::to_string(*t.converged_decimals);
    x.columns += " Evals to 10^-" + d + ": mean ± std over the runs of the first evaluation count whose best-so-far "
                 "lies within 0.5 x 10^-" + d + " of the run's final best (converged to the " + d +
                 ". decimal), counted at the end of each batch the optimizer was asked for.";
  }
  char host[256] = "unknown";
  gethostname(host, sizeof host - 1);
  std::time_t now = std::time(nullptr);
  char date[64];
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  const std::string workers = ranks > 1 ? std::to_string(ranks) + " ranks x " + std::to_string(threads) + " thread(s)"
                                          : std::to_string(threads) + " thread(s)";
  x.stamp = std::string("Produced by `") + (ranks > 1 ? "cicada-mpi run" : "cicada run") + "` on " + date + ", host " +
            host + ", " + workers + ", " + Num(wall) + " s.\n\n";
  return x;
}

// What the budget was: equal (checked before running), or each method's own rules.
std::string BudgetText(const TaskSpec& t) {
  const std::string n = std::to_string(t.max_evaluations);
  if (!t.own_rule_budgets) return "Budget: " + n + " evaluations per run for every method.";
  return "Budgets: each method's own rules (task.budgets \"own_rules\"), at most " + n +
         " evaluations per run: the methods' budgets may differ (see Evaluations used).";
}

// comparison.md and comparison.csv.
void WriteMainTable(RunFolder& folder, const std::string& name, const TaskSpec& t, const TableText& x, const Table& main) {
  const int K = static_cast<int>(t.methods.size());
  std::string header = "# " + name + ": " + std::to_string(K) + " methods x " + std::to_string(t.runs) + " runs\n\n" +
                       "Objective: " + x.objective + " (minimised). " + BudgetText(t) + " Master seed " + std::to_string(t.seed) +
                       "; run r uses DeriveSeed(seed, r) for every method. Values: each run's final best fitness. " +
                       x.tests + x.columns + "\n\n" + x.stamp;
  folder.Write("comparison.md", header + main.md + "\n" + x.foot);
  folder.Write("comparison.csv", main.csv);
}

// metrics.json's methods of re-evaluation entry q: each method's statistics and its runs' flights.
Json AlsoMethodsJson(const TaskSpec& t, int q, const Table& tb, const std::vector<RunRecord>& runs) {
  const int K = static_cast<int>(t.methods.size()), R = t.runs;
  Json em = Json::array();
  for (int k = 0; k < K; ++k) {
    Json mj = {{"name", t.methods[k].name}, {"optimizer", t.methods[k].optimizer->descriptor.name}};
    for (auto it = tb.rows[k].begin(); it != tb.rows[k].end(); ++it) mj[it.key()] = it.value();
    Json per_run = Json::array();
    for (int r = 0; r < R; ++r) {
      const RunRecord& rec = runs[k * R + r];
      const Flight& f = rec.also[q];
      Json pr = {{"seed", rec.seed}, {"fitness", f.flown ? Json(f.fitness) : Json()}};
      if (f.flown) pr["outcome"] = f.outcome, pr["tracking"] = f.tracking;
      per_run.push_back(pr);
    }
    mj["runs"] = per_run;
    em.push_back(mj);
  }
  return em;
}

// Re-evaluation entry q: every run's best flown on its graph, one table (comparison_<slug>).
Json AlsoEvaluate(RunFolder& folder, const std::string& name, const TaskSpec& t, int q, int ref, const TrackingPair* pair,
                  const TableText& x, const std::vector<RunRecord>& runs) {
  const int K = static_cast<int>(t.methods.size()), R = t.runs;
  const EvaluationSpec& ev = t.also_evaluate[q];
  const std::vector<Flight> bflights = FlyBaselines(ev.baselines, t.divergence_penalty);
  std::vector<Row> erows;
  for (int k = 0; k < K; ++k) {
    Row row;
    row.name = t.methods[k].name;
    row.optimizer = t.methods[k].optimizer->descriptor.name;
    for (int r = 0; r < R; ++r) {
      const Flight& f = runs[k * R + r].also[q];
      if (f.flown) row.fitness.push_back(f.fitness);
      row.flights.push_back(&f);
      row.evaluations.push_back(static_cast<double>(runs[k * R + r].result.evaluations));
    }
    erows.push_back(row);
  }
  for (size_t b = 0; b < ev.baselines.size(); ++b) erows.push_back(BaselineRow(ev.baselines[b].name, bflights[b]));
  Columns columns;
  columns.pair = pair;
  columns.runs = R;
  const Table tb = MakeTable(erows, ref, columns);
  const std::string file = "comparison_" + ev.slug;
  std::string eh = "# " + name + ", re-evaluated: " + ev.name + "\n\n" +
                   "Each run's best parameters (from the main comparison) flown once on the base graph with each "
                   "method's own overrides, then " + ev.components.dump() + "; fitness: " + x.objective +
                   " (minimised), a diverged flight gets the divergence penalty (" + Num(t.divergence_penalty) +
                   " x (2 - fraction of the horizon flown)) and is counted. " + x.tests +
                   (pair ? " SAE[i] and STE: mean ± std over the completed flights of the first tracking pair." : "") +
                   "\n\n" + x.stamp;
  folder.Write(file + ".md", eh + tb.md + "\n" + x.foot);
  folder.Write(file + ".csv", tb.csv);
  Json ej = {{"name", ev.name}, {"components", ev.components}, {"table", file + ".md"}};
  ej["methods"] = AlsoMethodsJson(t, q, tb, runs);
  Json eb = Json::array();
  for (size_t b = 0; b < ev.baselines.size(); ++b) eb.push_back(BaselineJson(ev.baselines[b], bflights[b], tb.rows[K + b]));
  ej["baselines"] = eb;
  return ej;
}

// The main table: every method's runs, then the baselines.
Table MainTable(const TaskSpec& t, const std::vector<Row>& rows, int ref, const TrackingPair* pair) {
  Columns columns;
  columns.pair = pair;
  columns.threshold = t.threshold.has_value();
  columns.converged = t.converged_decimals;
  columns.runs = t.runs;
  return MakeTable(rows, ref, columns);
}

// metrics.json's top level around the methods' and baselines' entries.
Json CompareJson(const TaskSpec& t, const TableText& text, int ranks, int threads, double wall) {
  Json out;
  out["task"] = "compare";
  out["objective"] = text.objective;
  out["budget"] = t.max_evaluations;
  if (t.own_rule_budgets) out["budgets"] = "own_rules";
  out["runs"] = t.runs;
  out["reference"] = t.reference;
  if (t.threshold) out["threshold"] = *t.threshold;
  if (t.converged_decimals) out["converged_decimals"] = *t.converged_decimals;
  out["seed"] = t.seed;
  out["ranks"] = ranks;
  out["threads"] = threads;
  out["wall_time_s"] = wall;
  return out;
}

int ReferenceIndex(const TaskSpec& t) {
  for (size_t k = 0; k < t.methods.size(); ++k)
    if (t.methods[k].name == t.reference) return static_cast<int>(k);
  return 0;
}

}  // namespace

void ServeCompare(const Experiment& e, Distribution& d) {
  const TaskSpec& t = e.task;
  WorkerPool pool(t.threads);
  CompareGraphs graphs(t, pool.size(), true);
  const std::unique_ptr<Isolation> iso = Isolate(t, graphs, pool.size(), e.plan.name, true);
  const std::vector<SearchSpace> spaces = MethodSpaces(t);
  d.Serve(nullptr, [&](const std::vector<int>& jobs) {
    std::vector<RunRecord> records(jobs.size());
    pool.Run(static_cast<int>(jobs.size()), [&](int worker, int i) {
      const int k = jobs[i] / t.runs, r = jobs[i] % t.runs;
      records[i] = RunOne(t, spaces[k], k, r, graphs, worker, iso.get());
    });
    Json out = Json::array();
    for (const RunRecord& rec : records) out.push_back(RecordJson(rec));
    return out;
  });
}

Json RunCompare(const Experiment& e, RunFolder& folder, const RunOptions& ro, Checkpoint& checkpoint) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto seconds = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  const TaskSpec& t = e.task;
  const std::string& name = e.plan.name;
  const int K = static_cast<int>(t.methods.size()), E = static_cast<int>(t.also_evaluate.size());

  WorkerPool pool(t.threads);
  CompareGraphs graphs(t, pool.size(), ro.quiet);
  const std::unique_ptr<Isolation> iso = Isolate(t, graphs, pool.size(), name, ro.quiet);
  const std::vector<RunRecord> runs = RunAll(t, name, pool, graphs, checkpoint, ro, iso.get());
  const int ranks = ro.distribution ? ro.distribution->size() : 1;
  const std::vector<Flight> baseline_flights = FlyBaselines(t.baselines, t.divergence_penalty);

  const int ref = ReferenceIndex(t);
  // The first tracking pair gives the table's SAE / STE columns (its size is the same on every graph).
  const TrackingPair* pair = t.tracking.empty() ? nullptr : &t.tracking.front();
  std::vector<Row> rows = MethodRows(t, runs);
  for (size_t b = 0; b < t.baselines.size(); ++b) rows.push_back(BaselineRow(t.baselines[b].name, baseline_flights[b]));
  const Table main = MainTable(t, rows, ref, pair);
  Json methods = Json::array();
  for (int k = 0; k < K; ++k) methods.push_back(MethodJson(t, k, ref, runs, main, rows[k], graphs, folder));
  if (t.best_signals) {
    const Json files = WriteBestSignals(folder, t, runs);
    for (int k = 0; k < K; ++k) methods[k]["best_signals"] = files[k];
  }
  Json baselines = Json::array();
  for (size_t b = 0; b < t.baselines.size(); ++b)
    baselines.push_back(BaselineJson(t.baselines[b], baseline_flights[b], main.rows[K + b]));

  WriteConvergence(folder, t, runs);
  WriteBestTimeSeries(folder, t, runs);
  const Json swarm_files = WriteSwarmFiles(folder, t, runs);
  const Json provenance = RunProvenance(e);
  const std::vector<std::string> tuned = WriteTunedConfigs(folder, e, runs, provenance);
  for (int k = 0; k < K; ++k) methods[k]["tuned_config"] = tuned[k];
  TableText text = DescribeTables(t, pair, ranks, pool.size(), seconds());
  text.foot = ProvenanceMarkdown(provenance);
  WriteMainTable(folder, name, t, text, main);
  Json also = Json::array();
  for (int q = 0; q < E; ++q) also.push_back(AlsoEvaluate(folder, name, t, q, ref, pair, text, runs));

  Json out = CompareJson(t, text, ranks, pool.size(), seconds());
  out["methods"] = methods;
  if (!t.baselines.empty()) out["baselines"] = baselines;
  if (E) out["also_evaluate"] = also;
  if (!swarm_files.empty()) out["swarm_histories"] = swarm_files;
  return out;
}

}  // namespace cicada::runtime
