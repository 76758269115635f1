// The optimizer driver alone, with a scripted optimizer and evaluators the tests control: the
// candidate buffer is sized by the batch, fitnesses reach their own ids whatever the completion
// order (forced, not timed), ties go to the first candidate asked.
#include <algorithm>
#include <condition_variable>
#include <cstring>
#include <map>
#include <mutex>
#include <vector>

#include <doctest/doctest.h>

#include "cicada/numerics/optimization/pso.hpp"
#include "cicada/runtime/optimizer_driver.hpp"
#include "support.hpp"

using namespace test;

namespace {

// An ask/tell optimizer that hands out fixed batches (rows of x given by the test), in as many
// pieces as the host asks for, records every tell, and is done once the last batch is told.
struct Script {
  std::vector<std::vector<std::vector<double>>> batches;  // batch -> row -> x
  size_t batch = 0, handed = 0, told = 0;
  int64_t first_id = 0;
  std::map<int64_t, std::vector<double>> asked;  // id -> x
  std::map<int64_t, double> told_f;              // id -> f
};
Script* g_script = nullptr;  // one scripted optimizer at a time

Script& S(cicada_optimizer o) { return *reinterpret_cast<Script*>(o); }

cicada_status Ask(cicada_optimizer o, int32_t max_n, double* x, int64_t* ids, int32_t* n_out) {
  Script& s = S(o);
  *n_out = 0;
  if (s.batch >= s.batches.size()) return CICADA_OK;
  const auto& rows = s.batches[s.batch];
  const int k = std::min<int>(max_n, static_cast<int>(rows.size() - s.handed));
  for (int r = 0; r < k; ++r) {
    const auto& row = rows[s.handed + r];
    std::memcpy(x + static_cast<size_t>(r) * row.size(), row.data(), sizeof(double) * row.size());
    ids[r] = s.first_id + static_cast<int64_t>(s.handed) + r;
    s.asked[ids[r]] = row;
  }
  s.handed += k;
  *n_out = k;
  return CICADA_OK;
}

cicada_status Tell(cicada_optimizer o, int32_t n, const int64_t* ids, const double* f, const int32_t*) {
  Script& s = S(o);
  for (int k = 0; k < n; ++k) s.told_f[ids[k]] = f[k];
  s.told += n;
  if (s.told == s.batches[s.batch].size()) {
    s.first_id += static_cast<int64_t>(s.told);
    ++s.batch;
    s.handed = s.told = 0;
  }
  return CICADA_OK;
}

const cicada_optimizer_api* ScriptedApi() {
  static cicada_optimizer_api api = [] {
    cicada_optimizer_api a{};
    a.struct_size = sizeof a;
    a.abi_version = CICADA_ABI_VERSION;
    a.name = "scripted";
    a.kind = CICADA_KIND_OPTIMIZER;
    a.describe = [] { return "{}"; };
    a.create = [](const cicada_host_info*, void*, cicada_optimizer* out) -> cicada_status {
      *out = reinterpret_cast<cicada_optimizer>(g_script);
      return CICADA_OK;
    };
    a.destroy = [](cicada_optimizer) {};
    a.last_error = [](cicada_optimizer) { return ""; };
    a.configure = [](cicada_optimizer, const char*) -> cicada_status { return CICADA_OK; };
    a.init = [](cicada_optimizer, const cicada_problem*) -> cicada_status { return CICADA_OK; };
    a.ask = Ask;
    a.tell = Tell;
    a.is_done = [](cicada_optimizer o) -> int32_t { return S(o).batch >= S(o).batches.size() ? 1 : 0; };
    a.recommend = [](cicada_optimizer, double*, double*) -> cicada_status { return CICADA_ERROR; };
    a.report = [](cicada_optimizer) { return "{}"; };
    a.reset = [](cicada_optimizer) -> cicada_status { return CICADA_OK; };
    return a;
  }();
  return &api;
}

OptimizerFactory Scripted() {
  OptimizerFactory f;
  f.api = ScriptedApi();
  f.descriptor.kind = "optimizer";
  f.descriptor.name = "scripted";
  return f;
}

SearchSpace Box(int dim, double lo, double hi) {
  SearchSpace s;
  s.lower.assign(dim, lo);
  s.upper.assign(dim, hi);
  s.is_integer.assign(dim, 0);
  s.group_id.assign(dim, 0);
  return s;
}

DriverOptions Quiet(uint64_t seed = 1) {
  DriverOptions o;
  o.seed = seed;
  o.progress = false;
  return o;
}

// One-element rows 0, 1, ..., n-1 (the row's value names it).
std::vector<std::vector<double>> Rows(int first, int n) {
  std::vector<std::vector<double>> rows;
  for (int i = 0; i < n; ++i) rows.push_back({static_cast<double>(first + i)});
  return rows;
}

}  // namespace

TEST_CASE("driver: the candidate buffer holds the largest batch asked, not the most allowed") {
  // pso declares no max_batch (the driver may ask up to 4096 at once); a swarm of 10 at dimension
  // 50 must cost 10 rows, and one more for the ask that finds the generation handed out. Issue 11:
  // 4096 rows x 20,000 dimensions were 683 MB.
  const OptimizerFactory* pso = Registry().FindOptimizer("pso");
  REQUIRE(pso);
  REQUIRE(pso->descriptor.max_batch == 0);
  WorkerPool pool(1);
  auto sphere = [](int, const double* x) {
    CandidateResult c;
    for (int j = 0; j < 50; ++j) c.fitness += x[j] * x[j];
    return c;
  };
  DriverResult r = RunOptimizer(*pso, Json{{"swarm_size", 10}, {"generations", 3}}, Box(50, -5, 5), pool, sphere, Quiet());
  CHECK(r.evaluations == 30);
  CHECK(r.batches == 3);
  CHECK(r.candidate_rows == 10 + 1);

  // Batches of varying size: room for the largest (+ 1), each batch evaluated whole and in order.
  Script s;
  s.batches = {Rows(0, 3), Rows(3, 7), Rows(10, 2)};
  g_script = &s;
  auto value = [](int, const double* x) { return CandidateResult{x[0] + 0.5, CICADA_EVAL_COMPLETE}; };
  DriverResult q = RunOptimizer(Scripted(), Json::object(), Box(1, 0, 100), pool, value, Quiet());
  CHECK(q.candidate_rows == 7 + 1);
  CHECK(q.batches == 3);
  CHECK(q.evaluations == 12);
  REQUIRE(s.told_f.size() == 12);
  for (auto& [id, f] : s.told_f) CHECK(f == s.asked[id][0] + 0.5);
}

TEST_CASE("driver: asking in pieces changes nothing: the pso plugin matches the kernel bit for bit") {
  // The plugin's defaults are the kernel's (w 0.7298, c1 = c2 = 1.49618, clamp 0.2, r per
  // dimension); the driver's best is the kernel's global best.
  const OptimizerFactory* pso = Registry().FindOptimizer("pso");
  REQUIRE(pso);
  const int dim = 4;
  auto f = [](const double* x) {
    double s = 0;
    for (int j = 0; j < dim; ++j) s += (j + 1) * (x[j] - 0.3) * (x[j] - 0.3);
    return s;
  };
  WorkerPool pool(2);
  DriverResult r = RunOptimizer(*pso, Json{{"swarm_size", 12}, {"generations", 20}}, Box(dim, -2, 2), pool,
                                [&](int, const double* x) { return CandidateResult{f(x), CICADA_EVAL_COMPLETE}; },
                                Quiet(77));
  cicada::numerics::PsoOptions o;
  o.swarm_size = 12;
  o.max_generations = 20;
  cicada::numerics::ParticleSwarm swarm({Eigen::VectorXd::Constant(dim, -2), Eigen::VectorXd::Constant(dim, 2), {}},
                                        o, 77);
  while (!swarm.done()) {
    Eigen::VectorXd fit(swarm.batch_size());
    for (int i = 0; i < swarm.batch_size(); ++i) fit[i] = f(swarm.positions().row(i).data());
    swarm.Tell(fit);
  }
  CHECK(r.evaluations == 240);
  CHECK(r.best_fitness == swarm.best_fitness());
  for (int j = 0; j < dim; ++j) CHECK(r.best_x[j] == swarm.best_position()[j]);
}

TEST_CASE("driver: each fitness reaches its own id when candidates finish in reverse ask order") {
  // Candidate i may finish only after candidate i + 1 has: the reverse of ask order, forced by a
  // condition variable, not by sleeps. One thread per candidate, so every wait can be met.
  WorkerPool pool(4);
  const int n = pool.size();
  REQUIRE(n >= 2);
  Script s;
  s.batches = {Rows(0, n)};
  g_script = &s;
  std::mutex m;
  std::condition_variable cv;
  std::vector<bool> finished(n, false);
  std::vector<int> completion;
  auto evaluate = [&](int, const double* x) {
    const int i = static_cast<int>(x[0]);
    std::unique_lock<std::mutex> lock(m);
    cv.wait(lock, [&] { return i == n - 1 || finished[i + 1]; });
    finished[i] = true;
    completion.push_back(i);
    cv.notify_all();
    return CandidateResult{10.0 * (i + 1), CICADA_EVAL_COMPLETE};
  };
  DriverResult r = RunOptimizer(Scripted(), Json::object(), Box(1, 0, 100), pool, evaluate, Quiet());
  std::vector<int> reverse;
  for (int i = n - 1; i >= 0; --i) reverse.push_back(i);
  CHECK(completion == reverse);
  REQUIRE(s.told_f.size() == static_cast<size_t>(n));
  for (auto& [id, f] : s.told_f) CHECK(f == 10.0 * (s.asked[id][0] + 1));
  // The best is candidate 0 (fitness 10), which finished last.
  CHECK(r.best_fitness == 10.0);
  CHECK(r.best_x == std::vector<double>{0.0});
}

TEST_CASE("driver: equal fitnesses: the best is the first candidate asked, within and across batches") {
  Script s;
  s.batches = {Rows(0, 4), Rows(4, 2)};
  g_script = &s;
  const std::map<int, double> fitness = {{0, 7}, {1, 5}, {2, 5}, {3, 6}, {4, 5}, {5, 9}};
  auto evaluate = [&](int, const double* x) {
    return CandidateResult{fitness.at(static_cast<int>(x[0])), CICADA_EVAL_COMPLETE};
  };
  for (int threads : {1, 2}) {
    Script fresh = s;
    g_script = &fresh;
    WorkerPool pool(threads);
    DriverResult r = RunOptimizer(Scripted(), Json::object(), Box(1, 0, 100), pool, evaluate, Quiet());
    CHECK(r.best_fitness == 5);
    CHECK(r.best_x == std::vector<double>{1.0});  // not 2 (its tie in the batch), nor 4 (the next batch's)
    REQUIRE(r.history.size() == 2);
    CHECK(r.history[0] == std::pair<long, double>{4, 5.0});
    CHECK(r.history[1] == std::pair<long, double>{6, 5.0});
  }
}

TEST_CASE("driver: the budget caps an optimizer that would hand out more, mid-batch and at a batch's end") {
  // The scripted optimizer knows nothing of max_evaluations: it hands out 3 batches of 4 whatever
  // the host's budget, so only the driver's cap stops it.
  WorkerPool pool(1);
  for (const int budget : {6, 8, 1}) {
    INFO("max_evaluations = " << budget);
    Script s;
    s.batches = {Rows(0, 4), Rows(4, 4), Rows(8, 4)};
    g_script = &s;
    std::vector<double> evaluated;
    auto value = [&](int, const double* x) {
      evaluated.push_back(x[0]);
      return CandidateResult{10 - x[0], CICADA_EVAL_COMPLETE};
    };
    DriverOptions o = Quiet();
    o.max_evaluations = budget;
    const DriverResult r = RunOptimizer(Scripted(), Json::object(), Box(1, 0, 100), pool, value, o);
    CHECK(r.evaluations == budget);
    REQUIRE(evaluated.size() == static_cast<size_t>(budget));
    for (int i = 0; i < budget; ++i) CHECK(evaluated[i] == i);  // the first `budget` asked, in order
    CHECK(s.asked.size() == static_cast<size_t>(budget));      // nothing asked past the budget
    CHECK(s.told_f.size() == static_cast<size_t>(budget));
    CHECK(r.best_fitness == 10 - (budget - 1));
    REQUIRE(!r.history.empty());
    CHECK(r.history.back().first == budget);
    CHECK(r.batches == (budget + 3) / 4);
  }
}

TEST_CASE("driver: evaluations to converge: a best exactly half a unit of the decimal away counts as converged") {
  // Binary-exact values, so that the edge is met exactly: within 0.5 * 10^-d of the final best.
  const std::vector<std::pair<long, double>> h = {{10, 2.0}, {20, 1.5}, {30, 1.0625}, {40, 1.0}};
  CHECK(EvaluationsToConverge(h, 0) == 20);  // 1.5 - 1.0 = 0.5: at the edge, converged
  CHECK(EvaluationsToConverge(h, 1) == 40);  // 1.0625 - 1.0 = 0.0625 > 0.05: only the final batch
  const std::vector<std::pair<long, double>> q = {{5, 1.25}, {10, 1.0}};
  CHECK(EvaluationsToConverge(q, 0) == 5);   // 0.25 < 0.5
  CHECK(EvaluationsToConverge({}, 2) == -1);
}
