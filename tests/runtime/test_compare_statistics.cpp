// The compare task's statistics checked against the runs themselves: the threshold reached at a
// best fitness exactly equal to it, the std of evaluations to converge over 2 runs, and
// convergence.csv's values from each run's history (a tune of the run's seed writes it).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

#include <doctest/doctest.h>

#include "cicada/numerics/optimization/seed.hpp"
#include "support.hpp"

using namespace test;

namespace {

std::string Slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::vector<std::vector<std::string>> CsvRows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::stringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    std::vector<std::string> cells;
    std::stringstream cs(line);
    std::string cell;
    while (std::getline(cs, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.push_back("");
    rows.push_back(cells);
  }
  return rows;
}

using History = std::vector<std::pair<long, double>>;  // (evaluations, best so far) per batch

History ReadHistory(const std::string& csv) {
  History h;
  const auto rows = CsvRows(csv);
  for (size_t r = 1; r < rows.size(); ++r) h.emplace_back(std::stol(rows[r][0]), std::stod(rows[r][1]));
  return h;
}

std::string Text6(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

const uint64_t kSeed = 5;
const int kBudget = 30;  // 6 generations of 5

// The lag loop tuned by PSO; `task_extra` ends the task object.
std::string LagLoop(const std::string& task) {
  return R"({
  "components": {
    "plant": { "type": "lag1", "params": { "tau": 0.5, "gain": 1.5 } },
    "ref": { "type": "step", "params": { "t_step": 0.0 } },
    "ctrl": { "type": "pid", "params": { "kp": 1.0, "ki": 0.0, "dt": 0.1 } }
  },
  "connections": ["ref.r -> ctrl.r", "plant.y -> ctrl.y", "ctrl.u -> plant.u"],
  "simulation": { "t_end": 2.0, "dt": 0.1 },
  "task": )" + task + "\n}\n";
}

const char* kCommon = R"("objective": { "metric": "sae", "reference": "ref.r", "output": "plant.y" },
    "tunables": { "only": ["ctrl.kp", "ctrl.ki"], "bounds": { "ctrl.kp": [0, 5], "ctrl.ki": [0, 3] } },
    "max_evaluations": 30, "converged_decimals": 4)";
const char* kPso = R"({ "type": "pso", "params": { "swarm_size": 5, "generations": 6 } })";

Json Run(const std::string& dir, const std::string& text) {
  WriteFile(dir + "/cfg.json", text);
  RunOptions ro;
  ro.quiet = true;
  Experiment e = LoadExperiment(dir + "/cfg.json", ro, Registry());
  return RunExperiment(e, dir + "/out", ro);
}

// Compare run r, as a tune of its own with the run's seed: its history.
History TuneHistory(int r) {
  const std::string dir = TempDir("cmpstat-tune" + std::to_string(r));
  const uint64_t seed = cicada::numerics::DeriveSeed(kSeed, static_cast<uint64_t>(r));
  Run(dir, LagLoop(std::string(R"({ "kind": "tune", "optimizer": )") + kPso + ", " + kCommon + R"(, "seed": )" +
                   std::to_string(seed) + " }"));
  return ReadHistory(Slurp(dir + "/out/history.csv"));
}

// Independently of the runtime: the first evaluation count whose best is within half a unit of
// the 4th decimal of the final best; the first whose best is at or below `threshold` (-1: none).
long ConvergedAt(const History& h) {
  for (auto& [e, b] : h)
    if (b - h.back().second <= 0.5e-4) return e;
  return -1;
}
long ReachedAt(const History& h, double threshold) {
  for (auto& [e, b] : h)
    if (b <= threshold) return e;
  return -1;
}
// The best so far after `evals` evaluations (before the first batch is told: its best).
double BestAfter(const History& h, long evals) {
  double v = h.front().second;
  for (auto& [e, b] : h)
    if (e <= evals) v = b;
  return v;
}

}  // namespace

TEST_CASE("compare statistics: a best exactly at the threshold reaches it, std over 2 runs, convergence.csv from the histories") {
  const History h0 = TuneHistory(0), h1 = TuneHistory(1);
  REQUIRE(h0.size() == 6);
  REQUIRE(h1.size() == 6);
  // The threshold is run 0's final best, to the last bit: reached (<=), at the batch that found it.
  const double threshold = h0.back().second;
  const std::string dir = TempDir("cmpstat");
  const std::string task = std::string(R"({ "kind": "compare", "runs": 2, "seed": 5, )") + kCommon +
                           R"(, "threshold": )" + Json(threshold).dump() + R"(,
    "methods": [ { "name": "PSO", "optimizer": )" + kPso + " } ] }";
  const Json a = Run(dir, LagLoop(task));
  REQUIRE(a["methods"].size() == 1);
  const Json& m = a["methods"][0];
  REQUIRE(m["runs"].size() == 2);
  const History* h[2] = {&h0, &h1};
  long reached = 0, reached_sum = 0;
  for (int r = 0; r < 2; ++r) {
    INFO("run " << r);
    const Json& run = m["runs"][r];
    CHECK(run["best_fitness"].get<double>() == h[r]->back().second);  // the compare's run is the tune
    const long at = ReachedAt(*h[r], threshold);
    if (at >= 0) ++reached, reached_sum += at;
    CHECK(run["evaluations_to_threshold"] == (at >= 0 ? Json(at) : Json()));
    CHECK(run["evaluations_to_converge"] == ConvergedAt(*h[r]));
  }
  CHECK(ReachedAt(h0, threshold) >= 0);  // run 0 reaches it at its own best
  CHECK(m["reached_threshold"] == reached);
  CHECK(m["mean_evaluations_to_threshold"].get<double>() == doctest::Approx(double(reached_sum) / reached));

  // Evaluations to converge: the mean and the sample std (n - 1) of the two runs.
  const double c0 = static_cast<double>(ConvergedAt(h0)), c1 = static_cast<double>(ConvergedAt(h1));
  MESSAGE("evaluations to converge: " << c0 << ", " << c1 << "; threshold " << threshold << " reached by " << reached);
  CHECK(m["mean_evaluations_to_converge"].get<double>() == doctest::Approx((c0 + c1) / 2));
  REQUIRE(m["std_evaluations_to_converge"].is_number());
  CHECK(m["std_evaluations_to_converge"].get<double>() == doctest::Approx(std::fabs(c0 - c1) / std::sqrt(2.0)));
  const auto csv = CsvRows(Slurp(dir + "/out/comparison.csv"));
  REQUIRE(csv.size() == 2);
  size_t std_col = 0;
  for (size_t c = 0; c < csv[0].size(); ++c)
    if (csv[0][c] == "std_evaluations_to_converge") std_col = c;
  REQUIRE(std_col > 0);
  CHECK(csv[1][std_col] == Text6(std::fabs(c0 - c1) / std::sqrt(2.0)));

  // convergence.csv: 100 evaluation counts up to the budget, each the mean over the runs of the
  // best so far after that many evaluations.
  const auto conv = CsvRows(Slurp(dir + "/out/convergence.csv"));
  REQUIRE(conv.size() == 101);
  CHECK(conv[0] == std::vector<std::string>{"evaluations", "PSO"});
  for (int g = 1; g <= 100; ++g) {
    const long evals = std::lround(kBudget * g / 100.0);
    INFO("row " << g << ", " << evals << " evaluations");
    REQUIRE(conv[g].size() == 2);
    CHECK(conv[g][0] == std::to_string(evals));
    CHECK(conv[g][1] == Text6((BestAfter(h0, evals) + BestAfter(h1, evals)) / 2));
  }
  // The two runs differ, so the mean is not either run's alone.
  CHECK(h0.back().second != h1.back().second);
}
