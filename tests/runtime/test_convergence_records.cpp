// What tune and compare record about a run's convergence: evaluations to converge to the d-th
// decimal (task.converged_decimals) and best_signals.csv (task.best_signals), both the same for
// 1 and 2 threads, and a compare's equal to the tune of the same seed.
#include <cmath>
#include <fstream>
#include <sstream>

#include <doctest/doctest.h>

#include "cicada/numerics/optimization/seed.hpp"
#include "cicada/runtime/optimizer_driver.hpp"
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
    rows.push_back(cells);
  }
  return rows;
}

size_t Column(const std::vector<std::string>& header, const std::string& name) {
  for (size_t c = 0; c < header.size(); ++c)
    if (header[c] == name) return c;
  FAIL("no column " << name);
  return 0;
}

// The ORPF tune (scenario 1, PSO, 90 per batch) at a small budget, recording both.
Json TuneOrpf(int threads, const std::string& dir) {
  RunOptions ro;
  ro.quiet = true;
  ro.threads = threads;
  ro.overrides = {"task.max_evaluations=1800", "task.best_signals=true", "task.converged_decimals=2"};
  Experiment e = LoadExperiment(std::string(CICADA_SOURCE_DIR) + "/configs/ieee123_vdm_tune_pso.json", ro, Registry());
  return RunExperiment(e, dir, ro);
}

// Computed here from history.csv, independently of the runtime's EvaluationsToConverge.
long ConvergedAt(const std::string& history_csv, int decimals) {
  const auto rows = CsvRows(history_csv);
  const double final_best = std::stod(rows.back()[1]), tol = 0.5 * std::pow(10.0, -decimals);
  for (size_t r = 1; r < rows.size(); ++r)
    if (std::stod(rows[r][1]) - final_best <= tol) return std::stol(rows[r][0]);
  return -2;
}

}  // namespace

TEST_CASE("EvaluationsToConverge: the first batch whose best lies within half a unit of the d-th decimal") {
  const std::vector<std::pair<long, double>> h = {{30, 1.0}, {60, 0.2}, {90, 0.16}, {120, 0.149}, {150, 0.1}};
  CHECK(EvaluationsToConverge(h, 1) == 120);  // 0.049 <= 0.05; 0.06 is not
  CHECK(EvaluationsToConverge(h, 3) == 150);
  CHECK(EvaluationsToConverge(h, 0) == 60);   // 1.0 - 0.1 > 0.5, 0.2 - 0.1 <= 0.5
  CHECK(EvaluationsToConverge({}, 1) == -1);
}

TEST_CASE("tune: best_signals.csv holds the best's logged signals per improving batch, the same for 1 and 2 threads") {
  const std::string d1 = TempDir("bs-tune1"), d2 = TempDir("bs-tune2");
  const Json a = TuneOrpf(1, d1 + "/out"), b = TuneOrpf(2, d2 + "/out");
  REQUIRE(b["threads"] == 2);
  const std::string csv = Slurp(d1 + "/out/best_signals.csv");
  CHECK(csv == Slurp(d2 + "/out/best_signals.csv"));  // placed by ask order, not by completion
  CHECK(a["best_signals_file"] == "best_signals.csv");

  // One row per batch that lowered the best, at that batch's history entry.
  const auto rows = CsvRows(csv);
  const auto hist = CsvRows(Slurp(d1 + "/out/history.csv"));
  std::vector<std::vector<std::string>> drops;
  for (size_t r = 1; r < hist.size(); ++r)
    if (r == 1 || std::stod(hist[r][1]) < std::stod(hist[r - 1][1])) drops.push_back(hist[r]);
  REQUIRE(rows.size() == drops.size() + 1);
  CHECK(drops.size() < hist.size() - 1);  // some batches did not improve, and have no row
  const auto& header = rows[0];
  CHECK(header[0] == "evaluations");
  CHECK(header[1] == "best_fitness");
  const size_t f = Column(header, "grid.f"), vdm = Column(header, "grid.vdm"), v0 = Column(header, "grid.v[0]");
  CHECK(header.size() == 2 + 6 + 4 + 4 + 130);  // f, vdm, rplm, violation, v_min, v_max, 2 x 4 zones, v[130]
  for (size_t r = 1; r < rows.size(); ++r) {
    CHECK(rows[r][0] == drops[r - 1][0]);
    CHECK(rows[r][1] == drops[r - 1][1]);
    CHECK(rows[r][f] == rows[r][1]);  // the objective is grid.f's final value: the candidate's own signals
    double zones = 0;
    for (int z = 0; z < 4; ++z) zones += std::stod(rows[r][Column(header, "grid.vdm_zone[" + std::to_string(z) + "]")]);
    CHECK(zones == doctest::Approx(std::stod(rows[r][vdm])).epsilon(1e-12));
  }
  CHECK(std::stod(rows.back()[1]) == a["best_fitness"].get<double>());
  // The last row is the best candidate: its voltages are those of the best's recorded flight.
  const auto ts = CsvRows(Slurp(d1 + "/out/timeseries.csv"));
  const size_t ts_v0 = Column(ts[0], "grid.v[0] [pu]");
  CHECK(std::stod(rows.back()[v0]) == doctest::Approx(std::stod(ts.back()[ts_v0])).epsilon(1e-11));

  CHECK(a["converged_decimals"] == 2);
  CHECK(a["evaluations_to_converge"].get<long>() == ConvergedAt(Slurp(d1 + "/out/history.csv"), 2));
  CHECK(a["evaluations_to_converge"] == b["evaluations_to_converge"]);
}

TEST_CASE("tune: without task.best_signals no best_signals.csv, and no convergence record without the key") {
  const std::string dir = TempDir("bs-off");
  RunOptions ro;
  ro.quiet = true;
  ro.overrides = {"task.optimizer.params.generations=3", "task.max_evaluations=60"};
  Experiment e = LoadExperiment(std::string(CICADA_SOURCE_DIR) + "/configs/quickstart_narx_pid_pso.json", ro, Registry());
  const Json m = RunExperiment(e, dir + "/out", ro);
  CHECK_FALSE(Exists(dir + "/out/best_signals.csv"));
  CHECK_FALSE(m.contains("evaluations_to_converge"));
  CHECK_FALSE(m.contains("best_signals_file"));
}

namespace {

const std::string kCompare = std::string(CICADA_SOURCE_DIR) + "/configs/ieee123_vdm_compare_reduced.json";

Json CompareOrpf(int threads, const std::string& dir) {
  RunOptions ro;
  ro.quiet = true;
  ro.threads = threads;
  ro.overrides = {"task.runs=3", "task.max_evaluations=720", "task.best_signals=true", "task.converged_decimals=1"};
  Experiment e = LoadExperiment(kCompare, ro, Registry());
  return RunExperiment(e, dir, ro);
}

// Method k's run with `seed`, as a tune of its own.
Json TuneLikeCompareRun(int k, uint64_t seed, const std::string& dir) {
  Json c = Json::parse(Slurp(kCompare));
  Json task = {{"kind", "tune"}, {"objective", c["task"]["objective"]}, {"optimizer", c["task"]["methods"][k]["optimizer"]},
               {"max_evaluations", 720}, {"seed", seed}, {"best_signals", true}, {"converged_decimals", 1}};
  c["task"] = task;
  WriteFile(dir + "/tune.json", c.dump(1));
  RunOptions ro;
  ro.quiet = true;
  Experiment e = LoadExperiment(dir + "/tune.json", ro, Registry());
  return RunExperiment(e, dir + "/out", ro);
}

}  // namespace

TEST_CASE("compare: evaluations to converge per run and per method, and best_signals of each method's best run") {
  const std::string d1 = TempDir("bs-cmp1"), d2 = TempDir("bs-cmp2");
  const Json a = CompareOrpf(1, d1 + "/out"), b = CompareOrpf(2, d2 + "/out");
  REQUIRE(b["threads"] == 2);
  CHECK(a["converged_decimals"] == 1);
  REQUIRE(a["methods"].size() == 4);
  for (size_t k = 0; k < 4; ++k) {
    const Json& m = a["methods"][k];
    INFO(m["name"].get<std::string>());
    double sum = 0;
    int best = 0;
    for (size_t r = 0; r < 3; ++r) {
      sum += m["runs"][r]["evaluations_to_converge"].get<long>();
      if (m["runs"][r]["best_fitness"].get<double>() < m["runs"][best]["best_fitness"].get<double>()) best = static_cast<int>(r);
      CHECK(m["runs"][r]["evaluations_to_converge"] == b["methods"][k]["runs"][r]["evaluations_to_converge"]);
    }
    CHECK(m["mean_evaluations_to_converge"].get<double>() == doctest::Approx(sum / 3));
    CHECK(m["std_evaluations_to_converge"].is_number());
    const std::string file = m["best_signals"]["file"].get<std::string>();
    CHECK(m["best_signals"]["run"] == best);
    CHECK(Slurp(d1 + "/out/" + file) == Slurp(d2 + "/out/" + file));
    // The compare's run is the tune of the same seed: the same convergence point, the same file.
    const uint64_t seed = cicada::numerics::DeriveSeed(11, static_cast<uint64_t>(best));
    CHECK(m["best_signals"]["seed"] == seed);
    const std::string td = TempDir("bs-cmp-tune" + std::to_string(k));
    const Json tune = TuneLikeCompareRun(static_cast<int>(k), seed, td);
    CHECK(tune["best_fitness"].get<double>() == m["runs"][best]["best_fitness"].get<double>());
    CHECK(tune["evaluations_to_converge"] == m["runs"][best]["evaluations_to_converge"]);
    CHECK(Slurp(td + "/out/best_signals.csv") == Slurp(d1 + "/out/" + file));
    CHECK(CsvRows(Slurp(d1 + "/out/" + file)).size() > 1);
  }
  CHECK(Slurp(d1 + "/out/comparison.md").find("| Evals to 10^-1 |") != std::string::npos);
  const std::string csv = Slurp(d1 + "/out/comparison.csv");
  CHECK(csv.find(",diverged,mean_evaluations_to_converge,std_evaluations_to_converge,evaluations_mean,evaluations_min,evaluations_max\n") != std::string::npos);
  CHECK(csv == Slurp(d2 + "/out/comparison.csv"));
}

TEST_CASE("converged_decimals and best_signals: a bad value is an error naming the key") {
  auto error = [](const std::vector<std::string>& overrides, const std::string& config = "ieee123_vdm_tune_pso.json") {
    RunOptions ro;
    ro.quiet = true;
    ro.overrides = overrides;
    try {
      LoadExperiment(std::string(CICADA_SOURCE_DIR) + "/configs/" + config, ro, Registry());
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  for (const std::string v : {"2.5", "\"1\""}) {
    INFO(v);
    const std::string m = error({"task.converged_decimals=" + v});
    CHECK(m.find("task.converged_decimals must be a whole number from 0 to 15") != std::string::npos);
  }
  for (const std::string v : {"-1", "16"}) {  // whole, but outside the range: said so (issue 22)
    INFO(v);
    const std::string m = error({"task.converged_decimals=" + v});
    CHECK(m.find("task.converged_decimals = " + v + " is out of range: it must be from 0 to 15") != std::string::npos);
  }
  CHECK(error({"task.converged_decimals=15"}).empty());
  CHECK(error({"task.converged_decimals=3"}, "ieee123_rplm_compare_reduced.json").empty());
  CHECK(error({"task.converged_decimals=99"}, "ieee123_rplm_compare_reduced.json").find("task.converged_decimals") !=
        std::string::npos);
  CHECK(error({"task.best_signals=1"}).find("best_signals") != std::string::npos);
  const std::string sim = error({"task.kind=\"simulate\"", "task.converged_decimals=1"}, "ieee123_vdm_unity_pf.json");
  CHECK(sim.find("task.converged_decimals belongs to a tune or compare task") != std::string::npos);
}
