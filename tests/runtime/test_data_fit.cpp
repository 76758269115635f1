// The data_fit objective block (thesis eq. 23): exact zero at the generating parameters, a tune
// recovering a parameter, the normalisation variants on a hand-computed case, time matching, and
// bad data files refused with file, row and column.
#include <cstdio>
#include <fstream>
#include <iterator>
#include <doctest/doctest.h>

#include <fcntl.h>
#include <sys/inotify.h>
#include <unistd.h>

#include "child.hpp"
#include "support.hpp"

using namespace test;

namespace {

const std::string kHand = std::string(CICADA_SOURCE_DIR) + "/tests/data/data_fit/hand.csv";
const std::string kZeros = std::string(CICADA_SOURCE_DIR) + "/tests/data/data_fit/zeros.csv";

// test_lag y(k+1) = a y(k) + b u(k) driven by a sine, and (when data is given) data_fit on y.
std::string LagConfig(double a, const std::string& data, const std::string& task = "") {
  std::string c = R"({"components": {"u": {"type": "sine", "params": {"amplitude": 1, "period": 13}},
     "plant": {"type": "test_lag", "params": {"a": )" + std::to_string(a) + "}}";
  if (!data.empty())
    c += R"(, "fit": {"type": "data_fit", "params": {"file": ")" + data + R"(", "columns": "y", "sample_time": 1}})";
  c += R"(}, "connections": ["u.r -> plant.u")";
  if (!data.empty()) c += R"(, "plant.y -> fit.y")";
  c += R"(], "simulation": {"t_end": 40, "dt": 1})";
  if (!task.empty()) c += ", \"task\": " + task;
  return c + "}";
}

// Simulates the lag with parameter a and writes t, y at full precision: noise-free data.
std::string GenerateData(const std::string& dir, double a) {
  Ran r = Simulate(LagConfig(a, ""));
  REQUIRE(r.outcome.reason == Outcome::Completed);
  const auto t = r.ts->Column("t"), y = r.ts->Column("plant.y");
  std::string csv = "t,y\n";
  char line[128];
  for (size_t k = 0; k < t.size(); ++k) {
    std::snprintf(line, sizeof line, "%.17g,%.17g\n", t[k], y[k]);
    csv += line;
  }
  const std::string path = dir + "/data.csv";
  WriteFile(path, csv);
  return path;
}

// J and matched at the end of a simulation of the hand case: zeros against hand.csv.
std::pair<double, double> HandCase(const std::string& norm_params, double dt) {
  const std::string cfg = R"({"components": {"sim": {"type": "table_source", "params": {"file": ")" + kZeros +
                          R"(", "n_columns": 2, "interpolation": "zoh"}},
     "fit": {"type": "data_fit", "params": {"file": ")" + kHand + R"(", "n_signals": 2, "sample_time": )" +
                          std::to_string(dt) + ", " + norm_params + R"(}}},
     "connections": ["sim.y -> fit.y"], "simulation": {"t_end": 2, "dt": )" + std::to_string(dt) + "}}";
  Ran r = Simulate(cfg);
  REQUIRE(r.outcome.reason == Outcome::Completed);
  return {r.ts->Column("fit.J").back(), r.ts->Column("fit.matched").back()};
}

}  // namespace

TEST_CASE("data_fit: the fit is exactly 0 at the parameters that generated noise-free data") {
  const std::string data = GenerateData(TempDir("fit_zero"), 0.8);
  Ran at = Simulate(LagConfig(0.8, data));
  REQUIRE(at.outcome.reason == Outcome::Completed);
  CHECK(at.ts->Column("fit.J").back() == 0.0);
  CHECK(at.ts->Column("fit.matched").back() == 41.0);  // t = 0 ... 40
  Ran off = Simulate(LagConfig(0.7, data));
  CHECK(off.ts->Column("fit.J").back() > 1e-4);
}

TEST_CASE("data_fit: PSO on the fit recovers the lag's parameter from its data") {
  const std::string dir = TempDir("fit_tune");
  const std::string data = GenerateData(dir, 0.8);
  WriteFile(dir + "/cfg.json",
            LagConfig(0.3, data,
                      R"({"kind": "tune", "objective": {"signal": "fit.J"}, "tunables": {"bounds": {"plant.a": [0, 0.99]}},
                          "optimizer": {"type": "pso", "params": {"swarm_size": 10, "generations": 40}}})"));
  RunOptions ro;
  ro.quiet = true;
  Experiment e = LoadExperiment(dir + "/cfg.json", ro, Registry());
  Json m = RunExperiment(e, dir + "/out", ro);
  CHECK(std::fabs(m["best_parameters_flat"]["plant.a"].get<double>() - 0.8) < 1e-4);
  CHECK(m["best_fitness"].get<double>() < 1e-8);
}

TEST_CASE("data_fit: normalisation variants give the hand-computed values (docs/data-fit.md)") {
  // Errors at t = 0, 1, 2: a = 1, 3, 5 and b = 10, 30, 20 (the row at 1.25 is never reached).
  // Sums of squares 35 and 1400 over 3 rows x 2 signals.
  auto none = HandCase(R"("normalisation": "none")", 1.0);
  CHECK(none.first == doctest::Approx(1435.0 / 6).epsilon(1e-14));
  CHECK(none.second == 3.0);
  CHECK(HandCase(R"("normalisation": "weights", "weights": [2, 0.5])", 1.0).first ==
        doctest::Approx((2 * 35 + 0.5 * 1400) / 6.0).epsilon(1e-14));
  // Range over all rows, including the one at 1.25: a 1..100, b 10..100.
  CHECK(HandCase(R"("normalisation": "range")", 1.0).first ==
        doctest::Approx((35 / (99.0 * 99) + 1400 / (90.0 * 90)) / 6).epsilon(1e-12));
  // Population variance over all 4 rows: a mean 27.25, b mean 40.
  const double va = ((1 - 27.25) * (1 - 27.25) + (3 - 27.25) * (3 - 27.25) + (100 - 27.25) * (100 - 27.25) +
                     (5 - 27.25) * (5 - 27.25)) / 4;
  const double vb = (900.0 + 100 + 3600 + 400) / 4;
  CHECK(HandCase(R"("normalisation": "variance")", 1.0).first ==
        doctest::Approx((35 / va + 1400 / vb) / 6).epsilon(1e-12));
}

TEST_CASE("data_fit: only major steps at a data time stamp count") {
  // dt = 0.5 visits 0, 0.5, ..., 2: the same three rows match, the steps between them add nothing.
  auto half = HandCase(R"("normalisation": "none")", 0.5);
  CHECK(half.first == doctest::Approx(1435.0 / 6).epsilon(1e-14));
  CHECK(half.second == 3.0);
  // dt = 0.25 reaches t = 1.25 too: four rows.
  auto quarter = HandCase(R"("normalisation": "none")", 0.25);
  CHECK(quarter.second == 4.0);
  CHECK(quarter.first == doctest::Approx((1435.0 + 100 * 100 * 2) / 8).epsilon(1e-14));
}

TEST_CASE("data_fit: a bad data file is refused naming file, row and column") {
  const std::string dir = TempDir("fit_bad");
  auto error = [&](const std::string& text, const std::string& extra) {
    const std::string path = dir + "/bad.csv";
    WriteFile(path, text);
    const std::string cfg = R"({"components": {"sim": {"type": "table_source", "params": {"file": ")" + kZeros +
                            R"(", "columns": "a", "interpolation": "zoh"}},
       "fit": {"type": "data_fit", "params": {"file": ")" + path + R"(", "columns": "a")" + extra + R"(}}},
       "connections": ["sim.y -> fit.y"], "simulation": {"t_end": 1, "dt": 1}})";
    try {
      Simulate(cfg);
    } catch (const std::exception& e) {
      std::string m = e.what();
      const auto p = m.find(path);
      return p == std::string::npos ? m : m.replace(p, path.size(), "FILE");
    }
    return std::string();
  };
  CHECK(error("t,b\n0,1\n1,2\n", "").find("FILE: no column 'a' (the header has: t, b)") != std::string::npos);
  CHECK(error("t,a\n0,1\n0,2\n", "").find("FILE:3: column 1 ('t'): time 0.000000 does not increase") != std::string::npos);
  CHECK(error("t,a\n0,1\n1,2x\n", "").find("FILE:3: column 2 ('a'): not a finite number: '2x'") != std::string::npos);
  CHECK(error("t,a\n0,1\n1,1\n", R"(, "normalisation": "variance")").find("column 'a' of FILE is constant") !=
        std::string::npos);
  CHECK(error("t,a\n0,1\n1,2\n", "").empty());
}

TEST_CASE("data_fit: the reduced BSM1 identification config fits its committed data at the nominal parameters") {
  std::string cfg;
  {
    std::ifstream in(std::string(CICADA_SOURCE_DIR) + "/configs/bsm1_identify_reduced.json");
    cfg.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  // Paths are relative to the config's folder (configs/); 0.125 d (12 steps, 13 rows) at the nominal values.
  for (const std::string rel : {"data/bsm1/dryinfluent.csv", "data/bsm1/identify_reduced_data.csv"})
    cfg.replace(cfg.find("\"" + rel), rel.size() + 1, "\"" + std::string(CICADA_SOURCE_DIR) + "/configs/" + rel);
  Compiled c = Compile(cfg);
  CHECK(c.plan.tunables.size() == 4);
  CHECK(c.plan.group_names.size() == 2);  // heterotrophic, autotrophic: two CPSO swarms
  cfg.replace(cfg.find("\"t_end\": 1"), 10, "\"t_end\": 0.125");
  Ran r = Simulate(cfg);
  REQUIRE(r.outcome.reason == Outcome::Completed);
  CHECK(r.ts->Column("fit.matched").back() == 13.0);
  CHECK(r.ts->Column("fit.J").back() < 1e-8);
}

namespace {

// How many times the processes of a cicada run open `file` for reading: inotify's IN_OPEN events
// on it, counted after the run has ended (the kernel queues them; no timing involved). The closes
// are watched too: the kernel merges an event into an identical one still unread, so opens alone
// would count as one however many there were.
int OpensDuringRun(const std::string& file, const std::vector<std::string>& args, const std::string& cwd) {
  const int fd = inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
  REQUIRE(fd >= 0);
  REQUIRE(inotify_add_watch(fd, file.c_str(), IN_OPEN | IN_CLOSE_NOWRITE) >= 0);
  const Finished r = RunCli(args, cwd);
  CHECK_MESSAGE(r.status == 0, r.output);
  int opens = 0;
  alignas(inotify_event) char buf[4096];
  for (ssize_t n; (n = read(fd, buf, sizeof buf)) > 0;)
    for (char* p = buf; p < buf + n; p += sizeof(inotify_event) + reinterpret_cast<inotify_event*>(p)->len)
      opens += (reinterpret_cast<inotify_event*>(p)->mask & IN_OPEN) != 0;
  close(fd);
  return opens;
}

}  // namespace

TEST_CASE("data_fit: a tune opens its data file as often with 2 workers as with 1, once per run and not per worker") {
  // Issue 22, class 9: a 200 MB file with 2 threads took 1.2 GB when every worker parsed its own
  // copy. The workers' instances share one parse (shared_fit_data.hpp), so the file is opened
  // the same number of times whatever the thread count: twice, the validation's configure check
  // (its instance is gone before the run's) and the run's shared parse. Parsing per instance,
  // 1 thread gives 3 opens and 2 threads 4.
  const std::string dir = TempDir("fit_once");
  const std::string data = GenerateData(dir, 0.8);
  WriteFile(dir + "/cfg.json",
            LagConfig(0.3, data,
                      R"({"kind": "tune", "objective": {"signal": "fit.J"}, "tunables": {"bounds": {"plant.a": [0, 0.99]}},
                          "optimizer": {"type": "pso", "params": {"swarm_size": 6, "generations": 3}}})"));
  auto opens = [&](const char* threads) {
    return OpensDuringRun(data, {"run", "cfg.json", "--out", std::string("out") + threads, "--threads", threads, "--quiet"},
                          dir);
  };
  const int one = opens("1"), two = opens("2");
  CHECK(one >= 1);
  CHECK(two == one);
}
