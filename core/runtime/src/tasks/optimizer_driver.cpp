#include "cicada/runtime/optimizer_driver.hpp"
#include "cicada/runtime/message_text.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "cicada/runtime/diagnostics.hpp"
#include "cicada/runtime/interrupt.hpp"
#include "cicada/runtime/time_left.hpp"

namespace cicada::runtime {

namespace {

// Owns an optimizer instance; destroys it on every path.
struct OptimizerHandle {
  const cicada_optimizer_api* api;
  cicada_optimizer h = nullptr;
  explicit OptimizerHandle(const cicada_optimizer_api* a) : api(a) {}
  ~OptimizerHandle() {
    if (h) api->destroy(h);
  }
  std::string Error(const char* what) const {
    return std::string("optimizer '") + api->name + "': " + what + ": " + PluginMessage(api->last_error(h));
  }
};

// Asks for up to `want` candidates one at a time, until the optimizer has no more for now. It
// hands out the same candidates in the same order as to one ask of `want` (ask writes "up to
// max_n"; the ledger of pso, cpso and ga hands a batch out over any number of asks), so results
// do not change, and the buffer grows to the largest batch, plus the row of the last ask, which
// finds nothing (none when the batch fills `want`).
int32_t AskBatch(const OptimizerHandle& o, int32_t want, CandidateBatch& b) {
  int32_t n = 0;
  while (n < want) {
    b.EnsureRows(static_cast<size_t>(n) + 1);
    int32_t got = 0;
    if (o.api->ask(o.h, 1, b.x[n].data(), &b.ids[n], &got) < 0) throw RunError(o.Error("ask failed"));
    if (got != 0 && got != 1) throw RunError(o.Error("ask returned more candidates than asked for"));
    if (got == 0) break;
    ++n;
  }
  return n;
}

using Clock = std::chrono::steady_clock;
const Clock::duration kSaveInterval = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(kSaveSeconds));

// Replaces the fresh optimizer's run state and the bookkeeping with a saved run's.
void Resume(const OptimizerHandle& o, const TuneState& saved, DriverResult& r) {
  if (!OptimizerSavesState(o.api))
    throw ConfigError(std::string("cannot resume: optimizer '") + o.api->name + "' cannot load a saved state");
  const auto* bytes = reinterpret_cast<const uint8_t*>(saved.optimizer_state.data());
  if (o.api->load_state(o.h, bytes, static_cast<int64_t>(saved.optimizer_state.size())) < 0)
    throw ConfigError(std::string("cannot resume: optimizer '") + o.api->name + "' refused the saved state: " +
                      o.api->last_error(o.h) + "; run without --resume to start again");
  r = saved.progress;
}

// Saves the optimizer's state with the bookkeeping between batches, when due: every batch in
// tests, else at most every kSaveSeconds and never more often than 20 times a save's own
// duration, so that checkpoints cost at most about 5% of the run.
class StateSaver {
 public:
  StateSaver(const OptimizerHandle& o, const DriverOptions& opt)
      : o_(o), opt_(opt), active_(opt.save && OptimizerSavesState(o.api)), last_(Clock::now()) {}

  void AfterBatch(const DriverResult& r, double wall_seconds) {
    const auto now = Clock::now();
    if (!active_ || (!opt_.save_every_batch && now - last_ < interval_)) return;
    TuneState s{r, ""};
    s.progress.wall_seconds = wall_seconds;
    if (!Take(s.optimizer_state)) return;  // candidates outstanding: at the next batch
    opt_.save(s);
    last_ = Clock::now();
    interval_ = std::max<Clock::duration>(kSaveInterval, 20 * (last_ - now));
  }

 private:
  // The optimizer's state into `out`; false when it cannot be saved now (DISCARD).
  bool Take(std::string& out) {
    for (int attempt = 0; attempt < 3; ++attempt) {
      int64_t len = 0;
      const cicada_status st = o_.api->save_state(o_.h, buf_.data(), static_cast<int64_t>(buf_.size()), &len);
      if (st == CICADA_OK && len <= static_cast<int64_t>(buf_.size())) {
        out.assign(reinterpret_cast<const char*>(buf_.data()), static_cast<size_t>(len));
        return true;
      }
      if (st < 0 && st != CICADA_DISCARD) throw RunError(o_.Error("save_state failed"));
      if (len <= static_cast<int64_t>(buf_.size())) return false;  // outstanding candidates
      buf_.resize(static_cast<size_t>(len + len / 4));               // room for a growing history
    }
    return false;
  }

  const OptimizerHandle& o_;
  const DriverOptions& opt_;
  const bool active_;
  Clock::time_point last_;
  Clock::duration interval_ = kSaveInterval;
  std::vector<uint8_t> buf_;
};

}  // namespace

bool OptimizerSavesState(const cicada_optimizer_api* api) {
  return api && CICADA_HAS_FIELD(api, cicada_optimizer_api, load_state) && api->save_state && api->load_state;
}

long EvaluationsToConverge(const std::vector<std::pair<long, double>>& history, int decimals) {
  if (history.empty()) return -1;
  const double final_best = history.back().second, tolerance = 0.5 * std::pow(10.0, -decimals);
  for (const auto& [evaluations, best] : history)
    if (best - final_best <= tolerance) return evaluations;
  return history.back().first;  // not reached: only when the final best is not finite
}

namespace {

// Creates, configures and initialises the optimizer on the search space.
void StartOptimizer(OptimizerHandle& o, const Json& params, const SearchSpace& space, const DriverOptions& opt) {
  static char log_name[] = "optimizer";
  if (o.api->create(PluginRegistry::HostInfo(), log_name, &o.h) < 0 || !o.h)
    throw RunError(std::string("optimizer '") + o.api->name + "': create failed");
  std::string pj = params.dump();
  if (o.api->configure(o.h, pj.c_str()) < 0) throw RunError(o.Error("configure failed"));
  cicada_problem prob{};
  prob.struct_size = sizeof prob;
  prob.abi_version = CICADA_ABI_VERSION;
  prob.dim = static_cast<int>(space.lower.size());
  prob.n_groups = space.n_groups;
  prob.lower = space.lower.data();
  prob.upper = space.upper.data();
  prob.is_integer = space.is_integer.data();
  prob.group_id = space.group_id.data();
  prob.seed = opt.seed;
  prob.max_evaluations = opt.max_evaluations;
  if (o.api->init(o.h, &prob) < 0) throw RunError(o.Error("init failed"));
}

// Scores the batch's n candidates and folds them into r in ask order (so the best, and the
// capture kept with it, never depend on timing or on who scored which row).
void EvaluateBatch(int n, CandidateBatch& buf, BatchScorer& scorer, const DriverOptions& opt, DriverResult& r) {
  buf.capture = static_cast<bool>(opt.capture);
  buf.best_before = r.best_fitness;
  if (buf.capture) buf.EnsureCaptures(static_cast<size_t>(n));
  scorer.Score(buf, 0, n);
  int improved = -1;
  for (int i = 0; i < n; ++i) {
    if (std::isnan(buf.f[i])) buf.st[i] = CICADA_EVAL_FAILED;
    if (buf.st[i] == CICADA_EVAL_DIVERGED) ++r.diverged;
    if (buf.st[i] == CICADA_EVAL_FAILED) ++r.failed;
    // Ask order decides ties, so the best point never depends on timing.
    if (buf.st[i] != CICADA_EVAL_FAILED && buf.f[i] < r.best_fitness) {
      r.best_fitness = buf.f[i];
      r.best_x = buf.x[i];
      improved = i;
    }
  }
  r.evaluations += n;
  ++r.batches;
  if (opt.capture && improved >= 0) r.improvements.push_back({r.evaluations, r.best_fitness, buf.captured[improved]});
}

// The optimizer's own recommendation (its report; the host's best is authoritative: it saw every fitness).
// The CLI's status line: "[name] 120 evaluations of 400, best 0.0123, 3.1 s, about 7 s left".
void PrintProgress(const DriverOptions& opt, const DriverResult& r, long evaluations_before, double wall_before,
                   double t) {
  const std::string left = TimeLeftText(double(r.evaluations - evaluations_before),
                                        double(opt.max_evaluations - evaluations_before), t - wall_before);
  std::fprintf(stderr, "[%s] %ld evaluations%s, best %.6g, %.1f s%s\n", opt.label.c_str(), r.evaluations,
               opt.max_evaluations > 0 ? (" of " + std::to_string(opt.max_evaluations)).c_str() : "", r.best_fitness,
               t, opt.max_evaluations > 0 ? left.c_str() : "");
}

Json Report(const OptimizerHandle& o) {
  const char* rep = o.api->report(o.h);
  try {
    return Json::parse(rep ? rep : "{}");
  } catch (...) {
    return Json{{"unparsed", rep ? rep : ""}};
  }
}

}  // namespace

void CandidateBatch::EnsureRows(size_t n) {
  while (x.size() < n) {
    x.emplace_back(static_cast<size_t>(dim));
    ids.push_back(0);
    f.push_back(0);
    st.push_back(0);
    failure.emplace_back();
  }
}

void LocalScorer::Score(CandidateBatch& b, int begin, int end) {
  pool_.Run(end - begin, [&](int worker, int j) {
    const int i = begin + j;
    CandidateResult c = evaluate_(worker, b.x[i].data());
    b.f[i] = c.fitness;
    b.st[i] = c.status;
    if (b.capture && capture_ && c.status != CICADA_EVAL_FAILED && c.fitness < b.best_before)
      capture_(worker, b.captured[i]);
  });
}

DriverResult RunOptimizer(const OptimizerFactory& factory, const Json& params, const SearchSpace& space,
                          WorkerPool& pool, const CandidateEvaluator& evaluate, const DriverOptions& opt) {
  LocalScorer scorer(pool, evaluate, opt.capture);
  return RunOptimizer(factory, params, space, scorer, opt);
}

DriverResult RunOptimizer(const OptimizerFactory& factory, const Json& params, const SearchSpace& space,
                          BatchScorer& scorer, const DriverOptions& opt) {
  const auto start = Clock::now();
  OptimizerHandle o(factory.api);
  StartOptimizer(o, params, space, opt);
  const Descriptor& d = factory.descriptor;
  const int batch = d.sequential_only ? 1 : (d.max_batch > 0 ? d.max_batch : 4096);  // most per ask
  CandidateBatch buf;
  buf.dim = static_cast<int>(space.lower.size());

  DriverResult r;
  r.best_fitness = std::numeric_limits<double>::infinity();
  if (opt.resume_from) Resume(o, *opt.resume_from, r);
  const double wall_before = r.wall_seconds;  // the saved run's
  const long evaluations_before = r.evaluations;  // the estimate of the time left counts this session's only
  auto elapsed = [&] { return wall_before + std::chrono::duration<double>(Clock::now() - start).count(); };
  StateSaver saver(o, opt);
  auto last_print = start;
  while (!o.api->is_done(o.h)) {
    ThrowIfStopRequested();  // between batches: a signal ends the run here (interrupt.hpp)
    int32_t want = batch;
    if (opt.max_evaluations > 0) {
      int64_t left = opt.max_evaluations - r.evaluations;
      if (left <= 0) break;
      if (left < want) want = static_cast<int32_t>(left);
    }
    const int32_t n = AskBatch(o, want, buf);
    if (n <= 0) break;  // nothing outstanding (we always tell a whole batch): done
    EvaluateBatch(n, buf, scorer, opt, r);
    if (o.api->tell(o.h, n, buf.ids.data(), buf.f.data(), buf.st.data()) < 0) throw RunError(o.Error("tell failed"));
    r.history.emplace_back(r.evaluations, r.best_fitness);
    saver.AfterBatch(r, elapsed());
    auto now = Clock::now();
    if ((opt.progress || opt.on_progress) && now - last_print > std::chrono::seconds(2)) {
      last_print = now;
      if (opt.on_progress) opt.on_progress(r.evaluations, opt.max_evaluations, r.best_fitness);
      if (opt.progress) PrintProgress(opt, r, evaluations_before, wall_before, elapsed());
    }
  }
  if (opt.on_progress) opt.on_progress(r.evaluations, opt.max_evaluations, r.best_fitness);
  r.report = Report(o);
  r.wall_seconds = elapsed();
  r.candidate_rows = static_cast<int>(buf.x.size());
  if (r.best_x.empty()) throw RunError("no candidate produced a fitness (every evaluation failed)");
  return r;
}

}  // namespace cicada::runtime
