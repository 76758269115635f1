// Checkpoint and resume (docs/experiments.md): a run killed with SIGKILL mid-way (the test-only
// hook CICADA_TEST_KILL_AFTER=n raises it right after the n-th checkpoint entry, so the kill
// point is deterministic) and resumed with --resume gives the tables of an uninterrupted run,
// byte for byte; a checkpoint from another config or another component version is refused.
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <doctest/doctest.h>

#include "support.hpp"

using namespace test;

namespace {

std::string Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// comparison.md without its stamp line (date, host, threads, wall time).
std::string WithoutStamp(const std::string& md) {
  std::stringstream in(md);
  std::string line, out;
  while (std::getline(in, line))
    if (line.rfind("Produced by `cicada run`", 0) != 0) out += line + "\n";
  return out;
}

// The CLI with CICADA_TEST_KILL_AFTER=kill_after (0: unset).
CommandResult CliKilledAfter(int kill_after, const std::string& args) {
  if (kill_after > 0) setenv("CICADA_TEST_KILL_AFTER", std::to_string(kill_after).c_str(), 1);
  CommandResult r = Cli(args);
  unsetenv("CICADA_TEST_KILL_AFTER");
  return r;
}

// Killed by the signal: no exit status, or the shell's 128 + 9 when it did not exec the CLI.
bool Killed(const CommandResult& r) { return r.status == -1 || r.status == 137; }

int EntriesIn(const std::string& folder) {
  std::string cmd = "ls '" + folder + "' | grep -c '\\.entry$'";
  FILE* p = popen(cmd.c_str(), "r");
  int n = 0;
  if (p && std::fscanf(p, "%d", &n) != 1) n = 0;
  if (p) pclose(p);
  return n;
}

const std::string kCompare = std::string(CICADA_SOURCE_DIR) + "/configs/compare_narx_pid_pso_vs_nlopt.json";
const std::string kCompareSmall =
    " --set task.runs=3 --set task.max_evaluations=120 --set task.methods.0.optimizer.params.generations=6"
    " --set task.methods.1.optimizer.params.max_evaluations=120 --set task.methods.2.optimizer.params.max_evaluations=120";

// A quick tune without a plant: 8 variables in two groups (a CPSO has two swarms).
std::string TuneConfig(const std::string& dir, const std::string& optimizer) {
  const std::string path = dir + "/tune.json";
  WriteFile(path, R"({
  "name": "resume_tune",
  "components": { "f": { "type": "grouped_function", "params": { "dim": 8, "group_size": 4, "base": "elliptic", "seed": 3 } } },
  "simulation": { "t_end": 1.0, "dt": 1.0, "log": ["f.f"] },
  "task": { "kind": "tune", "objective": { "signal": "f.f" }, "optimizer": )" + optimizer + R"(,
            "max_evaluations": 150, "seed": 5, "best_signals": true }
})");
  return path;
}

}  // namespace

TEST_CASE("resume: a compare run killed mid-way gives the uninterrupted run's tables, byte for byte") {
  const std::string dir = TempDir("resume-cmp");
  const CommandResult full = Cli("run '" + kCompare + "' --out '" + dir + "/full' --quiet" + kCompareSmall);
  REQUIRE(full.status == 0);
  CHECK_FALSE(Exists(dir + "/.full.checkpoint"));  // a successful run leaves no checkpoint

  const CommandResult killed = CliKilledAfter(4, "run '" + kCompare + "' --out '" + dir + "/cut' --quiet" + kCompareSmall);
  CHECK(Killed(killed));
  CHECK_FALSE(Exists(dir + "/cut"));
  REQUIRE(Exists(dir + "/.cut.checkpoint/manifest.json"));
  CHECK(EntriesIn(dir + "/.cut.checkpoint") == 4);

  // Resumed on two threads: the thread count does not change the numbers, so it may differ.
  const CommandResult resumed = Cli("run '" + kCompare + "' --out '" + dir + "/cut' --resume --threads 2" + kCompareSmall);
  INFO(resumed.output);
  REQUIRE(resumed.status == 0);
  CHECK(resumed.output.find("resuming: 4 of 9 runs") != std::string::npos);
  CHECK(Read(dir + "/cut/comparison.csv") == Read(dir + "/full/comparison.csv"));
  CHECK(Read(dir + "/cut/convergence.csv") == Read(dir + "/full/convergence.csv"));
  CHECK(WithoutStamp(Read(dir + "/cut/comparison.md")) == WithoutStamp(Read(dir + "/full/comparison.md")));
  CHECK(Read(dir + "/full/comparison.csv").size() > 100);
  CHECK_FALSE(Exists(dir + "/.cut.checkpoint"));
}

TEST_CASE("resume: a tune killed mid-way resumes from the optimizer's state, bit for bit (pso, cpso, ga)") {
  const std::vector<std::pair<std::string, std::string>> optimizers = {
      {"pso", R"({ "type": "pso", "params": { "swarm_size": 10, "generations": 30, "inertia": "adaptive" } })"},
      {"cpso", R"({ "type": "cpso", "params": { "swarm_size": 5, "generations": 30, "epsilon": 0.5 } })"},
      {"ga", R"({ "type": "ga", "params": { "population_size": 10, "generations": 30 } })"}};
  for (const auto& [name, optimizer] : optimizers) {
    INFO(name);
    const std::string dir = TempDir("resume-tune-" + name);
    const std::string cfg = TuneConfig(dir, optimizer);
    REQUIRE(Cli("run '" + cfg + "' --out '" + dir + "/full' --quiet").status == 0);
    CHECK(Killed(CliKilledAfter(6, "run '" + cfg + "' --out '" + dir + "/cut' --quiet")));
    REQUIRE(Exists(dir + "/.cut.checkpoint/tune.entry"));
    const CommandResult resumed = Cli("run '" + cfg + "' --out '" + dir + "/cut' --resume");
    INFO(resumed.output);
    REQUIRE(resumed.status == 0);
    CHECK(resumed.output.find("resuming the tune after") != std::string::npos);
    CHECK(Read(dir + "/cut/history.csv") == Read(dir + "/full/history.csv"));
    CHECK(Read(dir + "/cut/best_signals.csv") == Read(dir + "/full/best_signals.csv"));  // the saved rows too
    CHECK(Read(dir + "/full/best_signals.csv").find("\n", 30) != std::string::npos);
    const Json a = Json::parse(Read(dir + "/full/metrics.json")), b = Json::parse(Read(dir + "/cut/metrics.json"));
    CHECK(a["best_fitness"].get<double>() == b["best_fitness"].get<double>());  // bit-identical
    CHECK(a["best_parameters_flat"] == b["best_parameters_flat"]);
    CHECK(a["evaluations"] == b["evaluations"]);
    CHECK(a["optimizer_report"] == b["optimizer_report"]);
    CHECK_FALSE(Exists(dir + "/.cut.checkpoint"));
  }
}

TEST_CASE("resume: a checkpoint from another config or another component version is refused") {
  const std::string dir = TempDir("resume-refuse");
  const std::string cfg = TuneConfig(dir, R"({ "type": "pso", "params": { "swarm_size": 10, "generations": 30 } })");
  REQUIRE(Killed(CliKilledAfter(3, "run '" + cfg + "' --out '" + dir + "/out' --quiet")));
  const std::string ckpt = dir + "/.out.checkpoint";
  REQUIRE(Exists(ckpt + "/manifest.json"));

  const CommandResult other_config = Cli("run '" + cfg + "' --out '" + dir + "/out' --resume --set task.max_evaluations=140");
  CHECK(other_config.status == 2);
  CHECK(other_config.output.find("made from another config: /task/max_evaluations (was 150, now 140)") != std::string::npos);
  CHECK(Exists(ckpt + "/tune.entry"));  // a refusal keeps the checkpoint
  CHECK_FALSE(Exists(dir + "/out"));

  // Another plugin version: as if pso had been upgraded since the checkpoint was written.
  Json manifest = Json::parse(Read(ckpt + "/manifest.json"));
  REQUIRE(manifest["identity"]["components"].contains("optimizer pso"));
  const std::string now = manifest["identity"]["components"]["optimizer pso"].get<std::string>();
  manifest["identity"]["components"]["optimizer pso"] = "0.9.0";
  WriteFile(ckpt + "/manifest.json", manifest.dump());
  const CommandResult other_version = Cli("run '" + cfg + "' --out '" + dir + "/out' --resume");
  CHECK(other_version.status == 2);
  CHECK(other_version.output.find("other component versions: optimizer pso \"0.9.0\" then, \"" + now + "\" now") !=
        std::string::npos);
  CHECK_FALSE(Exists(dir + "/out"));

  // Without --resume the stale checkpoint is discarded, with a note, and the run starts afresh.
  const CommandResult fresh = Cli("run '" + cfg + "' --out '" + dir + "/out'");
  CHECK(fresh.status == 0);
  CHECK(fresh.output.find("discarding the checkpoint") != std::string::npos);
  CHECK_FALSE(Exists(ckpt));
}

TEST_CASE("resume: --resume without a checkpoint starts afresh, an optimizer that cannot save says it restarts") {
  const std::string dir = TempDir("resume-none");
  const std::string cfg = TuneConfig(dir, R"({ "type": "pso", "params": { "swarm_size": 10, "generations": 5 } })");
  const CommandResult none = Cli("run '" + cfg + "' --out '" + dir + "/out' --resume");
  CHECK(none.status == 0);
  CHECK(none.output.find("no checkpoint in") != std::string::npos);
  const std::string nlopt = TuneConfig(dir, R"({ "type": "nlopt", "params": { "algorithm": "LN_SBPLX", "max_evaluations": 150 } })");
  const CommandResult restarts = Cli("run '" + nlopt + "' --out '" + dir + "/nl' --resume");
  CHECK(restarts.status == 0);
  CHECK(restarts.output.find("optimizer 'nlopt' cannot save its state: the tune starts again") != std::string::npos);
  CHECK_FALSE(Exists(dir + "/.nl.checkpoint"));
}
