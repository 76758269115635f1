// The isolation mode (task.isolate, --isolate): a plugin that crashes or hangs during an
// evaluation costs that candidate, not the run, and a run where nothing crashes gives the
// in-process results; and in-process, a crash after the results were staged leaves no folder
// that says "completed" (issue 22, class 5). The crashing block is tests/plugins/crash.
#include <algorithm>
#include <cmath>
#include <set>

#include <boost/filesystem.hpp>
#include <doctest/doctest.h>

#include "child.hpp"
#include "support.hpp"

using namespace test;
namespace fs = boost::filesystem;

namespace {

const std::string kQuickstart = std::string(CICADA_SOURCE_DIR) + "/configs/quickstart_narx_pid_pso.json";

// metrics.json without the fields that time the run.
Json Untimed(Json j) {
  if (j.is_object()) {
    Json out = Json::object();
    for (auto& [k, v] : j.items())
      if (k.find("wall_time_s") == std::string::npos && k.find("per_second") == std::string::npos) out[k] = Untimed(v);
    return out;
  }
  if (j.is_array())
    for (auto& v : j) v = Untimed(v);
  return j;
}

// Every file of two run folders alike, metrics.json apart from its timing fields; `skip`: files
// whose text holds a wall time (comparison tables), and plots (report.html shows wall times too).
void CheckSameFolders(const std::string& a, const std::string& b, const std::set<std::string>& skip = {}) {
  std::set<std::string> names_a, names_b;
  for (auto& e : fs::directory_iterator(a)) names_a.insert(e.path().filename().string());
  for (auto& e : fs::directory_iterator(b)) names_b.insert(e.path().filename().string());
  CHECK(names_a == names_b);
  for (const std::string& n : names_a) {
    CAPTURE(n);
    if (skip.count(n) || fs::path(n).extension() == ".png" || n == "report.html") continue;  // it shows wall times
    const std::string ta = ReadText(a + "/" + n), tb = ReadText(b + "/" + n);
    if (n == "metrics.json")
      CHECK(Untimed(Json::parse(ta)).dump() == Untimed(Json::parse(tb)).dump());
    else
      CHECK(ta == tb);
  }
}

// A tune of test_crash's level in [-1, 1] that misbehaves (mode) when level > above.
std::string CrashTune(const std::string& mode, double above, const std::string& extra_task = "") {
  return "{\"components\": {\"f\": {\"type\": \"test_crash\", \"params\": {\"mode\": \"" + mode +
         "\", \"above\": " + std::to_string(above) + "}}},"
         " \"simulation\": {\"t_end\": 1, \"dt\": 0.5},"
         " \"task\": {\"kind\": \"tune\", \"objective\": {\"signal\": \"f.y\"}, \"seed\": 3,"
         "  \"optimizer\": {\"type\": \"pso\", \"params\": {\"swarm_size\": 8, \"generations\": 3}},"
         "  \"tunables\": {\"bounds\": {\"f.level\": [-1, 1]}}" + extra_task + "}}";
}

Json RunConfig(const std::string& dir, const std::string& cfg, bool isolate, int threads = 2) {
  WriteFile(dir + "/cfg.json", cfg);
  RunOptions ro;
  ro.quiet = true;
  ro.isolate = isolate;
  ro.threads = threads;
  Experiment e = LoadExperiment(dir + "/cfg.json", ro, Registry());
  return RunExperiment(e, dir + "/out", ro);
}

// Each failed candidate: the reason given, and a level above the threshold (only those misbehave).
void CheckFailures(const Json& m, const std::string& reason, double above) {
  REQUIRE(m.contains("failed_candidates"));
  const Json& f = m["failed_candidates"];
  CHECK(m["failed"].get<long>() == static_cast<long>(f.size()));
  CHECK(f.size() > 0);
  for (const Json& c : f) {
    CHECK(c["reason"].get<std::string>() == reason);
    CHECK(c["parameters"]["f.level"].get<double>() > above);
  }
  // The tune went on: every other candidate was scored, and the best is one that did not crash.
  CHECK(m["evaluations"].get<long>() == 24);
  CHECK(m["best_parameters_flat"]["f.level"].get<double>() <= above);
  CHECK(std::isfinite(m["best_fitness"].get<double>()));
}

}  // namespace

TEST_CASE("isolation: a tune gives the in-process results, file for file") {
  const std::string a = TempDir("iso-same-a"), b = TempDir("iso-same-b");
  RunOptions ro;
  ro.quiet = true;
  ro.threads = 2;
  ro.overrides = {"task.max_evaluations=90", "task.best_signals=true"};
  Experiment e = LoadExperiment(kQuickstart, ro, Registry());
  const Json in_process = RunExperiment(e, a + "/out", ro);
  ro.isolate = true;
  Experiment ei = LoadExperiment(kQuickstart, ro, Registry());
  REQUIRE(ei.task.isolate);
  const Json isolated = RunExperiment(ei, b + "/out", ro);
  CHECK(isolated["best_fitness"].get<double>() == in_process["best_fitness"].get<double>());
  CHECK_FALSE(isolated.contains("failed_candidates"));
  REQUIRE(Exists(b + "/out/best_signals.csv"));
  CheckSameFolders(a + "/out", b + "/out");
}

TEST_CASE("isolation: a compare gives the in-process results") {
  const std::string a = TempDir("iso-cmp-a"), b = TempDir("iso-cmp-b");
  RunOptions ro;
  ro.quiet = true;
  ro.threads = 2;
  ro.overrides = {"task.runs=2", "task.max_evaluations=60", "task.methods.0.optimizer.params.generations=3",
                  "task.methods.1.optimizer.params.max_evaluations=60", "task.methods.2.optimizer.params.max_evaluations=60"};
  const std::string cfg = std::string(CICADA_SOURCE_DIR) + "/configs/compare_narx_pid_pso_vs_nlopt.json";
  Experiment e = LoadExperiment(cfg, ro, Registry());
  RunExperiment(e, a + "/out", ro);
  ro.isolate = true;
  Experiment ei = LoadExperiment(cfg, ro, Registry());
  RunExperiment(ei, b + "/out", ro);
  CheckSameFolders(a + "/out", b + "/out", {"comparison.md"});
}

TEST_CASE("isolation: a segfault or an abort in an evaluation is a failed candidate, named with its signal") {
  struct Case {
    const char* mode;
    const char* reason;
  };
  for (const Case& c : {Case{"segfault", "the worker was killed by signal 11 (SIGSEGV)"},
                        Case{"abort", "the worker was killed by signal 6 (SIGABRT)"}}) {
    CAPTURE(c.mode);
    const std::string dir = TempDir(std::string("iso-") + c.mode);
    const Json m = RunConfig(dir, CrashTune(c.mode, 0.3), true);
    CheckFailures(m, c.reason, 0.3);
    // The same candidates crash whatever the thread count: the record does not depend on timing.
    const Json one = RunConfig(TempDir(std::string("iso-1-") + c.mode), CrashTune(c.mode, 0.3), true, 1);
    CHECK(one["failed_candidates"] == m["failed_candidates"]);
    CHECK(Json::parse(ReadText(dir + "/out/metrics.json"))["failed_candidates"] == m["failed_candidates"]);
  }
}

TEST_CASE("isolation: in a compare, a crashing candidate is recorded in its run, and the runs go on") {
  const std::string dir = TempDir("iso-cmp-crash");
  const std::string cfg =
      "{\"components\": {\"f\": {\"type\": \"test_crash\", \"params\": {\"mode\": \"segfault\", \"above\": 0.3}}},"
      " \"simulation\": {\"t_end\": 1, \"dt\": 0.5},"
      " \"task\": {\"kind\": \"compare\", \"objective\": {\"signal\": \"f.y\"}, \"seed\": 3, \"runs\": 2,"
      "  \"max_evaluations\": 24, \"isolate\": true,"
      "  \"methods\": [{\"name\": \"A\", \"optimizer\": {\"type\": \"pso\", \"params\": {\"swarm_size\": 8, \"generations\": 3}}},"
      "              {\"name\": \"B\", \"optimizer\": {\"type\": \"pso\", \"params\": {\"swarm_size\": 6, \"generations\": 4}}}],"
      "  \"tunables\": {\"bounds\": {\"f.level\": [-1, 1]}}}}";
  const Json m = RunConfig(dir, cfg, false);
  long failed = 0;
  for (const Json& method : m["methods"])
    for (const Json& run : method["runs"]) {
      CHECK(run["evaluations"].get<long>() == 24);
      if (!run.contains("failed_candidates")) continue;
      CHECK(run["failed"].get<long>() == static_cast<long>(run["failed_candidates"].size()));
      for (const Json& c : run["failed_candidates"]) {
        CHECK(c["reason"].get<std::string>() == "the worker was killed by signal 11 (SIGSEGV)");
        CHECK(c["parameters"]["f.level"].get<double>() > 0.3);
      }
      failed += run["failed"].get<long>();
    }
  CHECK(failed > 0);
}

TEST_CASE("isolation: a hung evaluation is killed at task.evaluation_timeout_s and counted as failed") {
  const std::string dir = TempDir("iso-hang");
  // The hang is infinite: the outcome does not depend on the machine's speed, only the run's length.
  const Json m = RunConfig(dir, CrashTune("hang", 0.3, ", \"evaluation_timeout_s\": 0.5"), true);
  CheckFailures(m, "timeout after 0.5 s", 0.3);
}

TEST_CASE("isolation: task.evaluation_timeout_s without isolation is refused, and must be positive") {
  const std::string dir = TempDir("iso-refused");
  auto error = [&](const std::string& cfg) {
    WriteFile(dir + "/cfg.json", cfg);
    RunOptions ro;
    ro.quiet = true;
    try {
      LoadExperiment(dir + "/cfg.json", ro, Registry());
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK(error(CrashTune("none", 0, ", \"evaluation_timeout_s\": 0.5"))
            .find("task.evaluation_timeout_s limits isolated evaluations only") != std::string::npos);
  CHECK(error(CrashTune("none", 0, ", \"isolate\": true, \"evaluation_timeout_s\": 0"))
            .find("must be a positive number of seconds") != std::string::npos);
  CHECK(error(CrashTune("none", 0, ", \"isolate\": true, \"evaluation_timeout_s\": 0.5")).empty());
}

TEST_CASE("cli: --isolate: a crashing candidate is reported and the tune completes") {
  const std::string dir = TempDir("iso-cli");
  WriteFile(dir + "/cfg.json", CrashTune("segfault", 0.3));
  Finished f = RunCli({"run", dir + "/cfg.json", "--isolate", "--threads", "2", "--out", dir + "/out"}, dir);
  CHECK_MESSAGE(f.status == 0, f.output);
  CHECK(f.output.find("failed: the worker was killed by signal 11 (SIGSEGV); a new worker takes its place") !=
        std::string::npos);
  CHECK(Exists(dir + "/out/metrics.json"));
  // Without isolation the same crash ends the process, and leaves nothing behind.
  f = RunCli({"run", dir + "/cfg.json", "--threads", "2", "--out", dir + "/out2"}, dir);
  CHECK(f.status != 0);
  CHECK_FALSE(Exists(dir + "/out2"));
}

TEST_CASE("cli: a plugin that aborts after the results were staged leaves no completed folder") {
  // abort_at_unload: the library's static destructor aborts (after every instance is gone);
  // abort_in_destroy: an instance's destructor does.
  for (const char* mode : {"abort_at_unload", "abort_in_destroy"}) {
    CAPTURE(mode);
    const std::string dir = TempDir(std::string("commit-") + mode);
    WriteFile(dir + "/cfg.json", "{\"components\": {\"f\": {\"type\": \"test_crash\", \"params\": {\"mode\": \"" +
                                     std::string(mode) + "\"}}}, \"simulation\": {\"t_end\": 1, \"dt\": 0.5}}");
    Finished f = RunCli({"run", dir + "/cfg.json", "--out", dir + "/out"}, dir);
    CHECK(f.status != 0);
    CHECK(f.output.find("results in") == std::string::npos);
    CHECK_FALSE(Exists(dir + "/out"));
  }
}

TEST_CASE("isolation: --resume keeps the failed candidates of the batches before the kill (tune and compare)") {
  // CICADA_TEST_KILL_AFTER=n: SIGKILL right after the n-th checkpoint entry (test_resume.cpp's
  // pattern). The failed count came back from the driver's state, the list did not.
  const std::string compare =
      "{\"components\": {\"f\": {\"type\": \"test_crash\", \"params\": {\"mode\": \"segfault\", \"above\": 0.3}}},"
      " \"simulation\": {\"t_end\": 1, \"dt\": 0.5},"
      " \"task\": {\"kind\": \"compare\", \"objective\": {\"signal\": \"f.y\"}, \"seed\": 3, \"runs\": 3,"
      "  \"max_evaluations\": 24,"
      "  \"methods\": [{\"name\": \"A\", \"optimizer\": {\"type\": \"pso\", \"params\": {\"swarm_size\": 8, \"generations\": 3}}}],"
      "  \"tunables\": {\"bounds\": {\"f.level\": [-1, 1]}}}}";
  struct Case {
    const char* task;
    std::string config;
    int kill_after;
  };
  for (const Case& c : {Case{"tune", CrashTune("segfault", 0.3), 2}, Case{"compare", compare, 2}}) {
    CAPTURE(c.task);
    const std::string dir = TempDir(std::string("iso-resume-") + c.task);
    WriteFile(dir + "/cfg.json", c.config);
    const std::vector<std::string> run = {"run", "cfg.json", "--isolate", "--threads", "2", "--quiet", "--out"};
    auto with = [&](std::vector<std::string> a, std::vector<std::string> more) {
      a.insert(a.end(), more.begin(), more.end());
      return a;
    };
    Finished f = RunCli(with(run, {"full"}), dir);
    REQUIRE_MESSAGE(f.status == 0, f.output);
    f = RunCli(with(run, {"cut"}), dir, {"CICADA_TEST_KILL_AFTER=" + std::to_string(c.kill_after)});
    CHECK(f.status == -1);  // killed
    REQUIRE(Exists(dir + "/.cut.checkpoint/manifest.json"));
    f = RunCli(with(run, {"cut", "--resume"}), dir);
    REQUIRE_MESSAGE(f.status == 0, f.output);
    const Json full = Json::parse(ReadText(dir + "/full/metrics.json")), cut = Json::parse(ReadText(dir + "/cut/metrics.json"));
    if (std::string(c.task) == "tune") {
      REQUIRE(full.contains("failed_candidates"));
      CHECK(full["failed"].get<long>() > 0);
      CHECK(cut["failed"] == full["failed"]);
      CHECK(cut["failed_candidates"] == full["failed_candidates"]);
    } else {
      long failed = 0;
      for (size_t r = 0; r < full["methods"][0]["runs"].size(); ++r) {
        const Json& a = full["methods"][0]["runs"][r];
        const Json& b = cut["methods"][0]["runs"][r];
        CAPTURE(r);
        CHECK(b["failed"] == a["failed"]);
        CHECK(b.contains("failed_candidates") == a.contains("failed_candidates"));
        if (a.contains("failed_candidates")) CHECK(b["failed_candidates"] == a["failed_candidates"]);
        failed += a["failed"].get<long>();
      }
      CHECK(failed > 0);
    }
  }
}
