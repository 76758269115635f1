// A run never deletes what it did not write: which --out targets are refused, which replaced,
// and the cleanup of staging folders that dead processes left behind.
#include <doctest/doctest.h>

#include <sys/stat.h>

#include "child.hpp"
#include "cicada/runtime/output_target.hpp"
#include "cicada/runtime/run_folder.hpp"
#include "support.hpp"

using namespace test;

namespace {

const std::string kConfig = std::string(CICADA_SOURCE_DIR) + "/configs/quickstart_narx_pid_pso.json";

// A short simulate run of the quickstart graph, written to folder dir as cfg.json.
std::string WriteConfig(const std::string& dir) {
  std::string cfg = ReadText(kConfig);
  const std::string from = "\"kind\": \"tune\"", to = "\"kind\": \"simulate\"";
  cfg.replace(cfg.find(from), from.size(), to);
  WriteFile(dir + "/cfg.json", cfg);
  return dir + "/cfg.json";
}

// The message of the ConfigError that making a run folder at target throws ("" if none).
std::string Refusal(const std::string& target, const std::vector<RunInput>& inputs = {}) {
  try {
    RunFolder f(target, inputs);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

// A pid that no process has any more: a child that has ended and been reaped.
pid_t DeadPid() {
  pid_t p = fork();
  if (p == 0) _exit(0);
  waitpid(p, nullptr, 0);
  return p;
}

}  // namespace

TEST_CASE("run folder: --out . is refused and the current folder keeps every file") {
  const std::string dir = TempDir("rf-dot");
  WriteConfig(dir);
  WriteFile(dir + "/unrelated.txt", "keep me");
  Finished r = RunCli({"run", "cfg.json", "--out", ".", "--quiet"}, dir);
  CHECK(r.status == 2);
  CHECK(r.output.find(dir) != std::string::npos);  // names the folder
  CHECK(r.output.find("current folder") != std::string::npos);
  CHECK(ReadText(dir + "/unrelated.txt") == "keep me");
  CHECK(Exists(dir + "/cfg.json"));
  // ".." (an ancestor) too.
  r = RunCli({"run", "cfg.json", "--out", "..", "--quiet"}, dir);
  CHECK(r.status == 2);
  CHECK(ReadText(dir + "/unrelated.txt") == "keep me");
}

TEST_CASE("run folder: an existing file, a foreign folder and the config's folder are refused") {
  const std::string dir = TempDir("rf-foreign");
  const std::string cfg = WriteConfig(dir);
  WriteFile(dir + "/results", "a file, not a folder");
  Finished r = RunCli({"run", cfg, "--out", dir + "/results", "--quiet"}, "/tmp");
  CHECK(r.status == 2);
  CHECK(r.output.find(dir + "/results") != std::string::npos);
  CHECK(r.output.find("not a folder") != std::string::npos);
  CHECK(ReadText(dir + "/results") == "a file, not a folder");

  REQUIRE(mkdir((dir + "/mine").c_str(), 0755) == 0);
  WriteFile(dir + "/mine/thesis.tex", "months of work");
  r = RunCli({"run", cfg, "--out", dir + "/mine", "--quiet"}, "/tmp");
  CHECK(r.status == 2);
  CHECK(r.output.find("not a cicada run folder") != std::string::npos);
  CHECK(ReadText(dir + "/mine/thesis.tex") == "months of work");

  // The folder that holds the config, given from elsewhere.
  r = RunCli({"run", cfg, "--out", dir, "--quiet"}, "/tmp");
  CHECK(r.status == 2);
  CHECK(r.output.find("cfg.json") != std::string::npos);
  CHECK(Exists(cfg));
}

TEST_CASE("run folder: the home folder and / are refused") {
  const std::string dir = TempDir("rf-home");
  const std::string cfg = WriteConfig(dir);
  const std::string home = dir + "/home";
  REQUIRE(mkdir(home.c_str(), 0755) == 0);
  Finished r = RunCli({"run", cfg, "--out", home, "--quiet"}, "/tmp", {"HOME=" + home});
  CHECK(r.status == 2);
  CHECK(r.output.find("home folder") != std::string::npos);
  CHECK(Exists(home));
  CHECK(Refusal("/").find("root folder") != std::string::npos);
}

TEST_CASE("run folder: an earlier run folder is replaced, and every committed folder has the marker") {
  const std::string dir = TempDir("rf-replace");
  const std::string cfg = WriteConfig(dir);
  Finished r = RunCli({"run", cfg, "--out", dir + "/out", "--quiet"}, dir);
  REQUIRE(r.status == 0);
  CHECK(Exists(dir + "/out/" + kRunFolderMarker));
  WriteFile(dir + "/out/stale.txt", "from the first run");
  r = RunCli({"run", cfg, "--out", dir + "/out", "--quiet"}, dir);
  CHECK(r.status == 0);
  CHECK_FALSE(Exists(dir + "/out/stale.txt"));  // the whole folder is the new run's
  CHECK(Exists(dir + "/out/metrics.json"));
  CHECK(Exists(dir + "/out/" + kRunFolderMarker));
  // An empty folder (made by the user beforehand) is taken too: nothing in it to lose.
  REQUIRE(mkdir((dir + "/empty").c_str(), 0755) == 0);
  CHECK(Refusal(dir + "/empty") == "");
}

TEST_CASE("run folder: an older run folder without the marker is refused with what to do") {
  const std::string dir = TempDir("rf-old");
  REQUIRE(mkdir((dir + "/old").c_str(), 0755) == 0);
  WriteFile(dir + "/old/metrics.json", "{}");
  WriteFile(dir + "/old/config.resolved.json", "{}");
  const std::string m = Refusal(dir + "/old");
  CHECK(m.find("older cicada") != std::string::npos);
  CHECK(m.find("touch " + dir + "/old/" + kRunFolderMarker) != std::string::npos);
  CHECK(Exists(dir + "/old/metrics.json"));
  WriteFile(dir + "/old/" + kRunFolderMarker, "");
  CHECK(Refusal(dir + "/old") == "");
}

TEST_CASE("run folder: staging folders of dead processes are removed, live ones and checkpoints kept") {
  const std::string dir = TempDir("rf-stale");
  const std::string dead = dir + "/.out.partial-" + std::to_string(DeadPid());
  const std::string live = dir + "/.out.partial-" + std::to_string(getppid());
  const std::string other = dir + "/.other.partial-" + std::to_string(DeadPid());
  const std::string checkpoint = dir + "/.out.checkpoint";
  for (const std::string& d : {dead, live, other, checkpoint}) {
    REQUIRE(mkdir(d.c_str(), 0755) == 0);
    WriteFile(d + "/x", "x");
    WriteFile(d + "/" + kRunFolderMarker, "");
  }
  {
    RunFolder f(dir + "/out");
    f.Commit();
  }
  CHECK_FALSE(Exists(dead));
  CHECK(Exists(live + "/x"));
  CHECK(Exists(other + "/x"));  // another target's
  CHECK(Exists(checkpoint + "/x"));
  CHECK(Exists(dir + "/out/" + kRunFolderMarker));
}

TEST_CASE("run folder: a run removes what SIGKILLed runs left, with a note, and keeps a live process's") {
  // As mpirun leaves rank 0's staging folder when it kills it: cicada run, not the in-process
  // RunFolder, so that the test's own pid is another live process to the run.
  const std::string dir = TempDir("rf-killed");
  const std::string cfg = WriteConfig(dir);
  const std::string dead = ".out.partial-" + std::to_string(DeadPid()) + "-1";
  const std::string live = ".out.partial-" + std::to_string(getpid()) + "-1";
  const std::string foreign = ".out.partial-" + std::to_string(DeadPid()) + "-2";  // the user's, by its shape
  for (const std::string& d : {dead, live, foreign}) REQUIRE(mkdir((dir + "/" + d).c_str(), 0755) == 0);
  WriteFile(dir + "/" + dead + "/" + kRunFolderMarker, "");
  WriteFile(dir + "/" + dead + "/timeseries.csv", "t\n0\n");
  WriteFile(dir + "/" + live + "/" + kRunFolderMarker, "");
  WriteFile(dir + "/" + foreign + "/notes.txt", "mine");
  Finished r = RunCli({"run", cfg, "--out", "out", "--quiet"}, dir);
  REQUIRE(r.status == 0);
  CHECK_FALSE(Exists(dir + "/" + dead));
  CHECK(Exists(dir + "/" + live + "/" + kRunFolderMarker));
  CHECK(ReadText(dir + "/" + foreign + "/notes.txt") == "mine");
  CHECK(r.output.find("note: removed what killed runs left beside " + dir + "/out: " + dead + "\n") != std::string::npos);
  CHECK(r.output.find(live) == std::string::npos);
  // Nothing left to remove: no note.
  r = RunCli({"run", cfg, "--out", "out", "--quiet"}, dir);
  REQUIRE(r.status == 0);
  CHECK(r.output.find("removed") == std::string::npos);
}

TEST_CASE("run folder: earlier results a dead commit had moved aside come back") {
  // Killed between moving DIR aside and moving the new results in: DIR is missing, the earlier
  // results wait in .DIR.partial-<pid>.old.
  const std::string dir = TempDir("rf-old-back");
  const std::string aside = dir + "/.out.partial-" + std::to_string(DeadPid()) + ".old";
  REQUIRE(mkdir(aside.c_str(), 0755) == 0);
  WriteFile(aside + "/" + kRunFolderMarker, "");
  WriteFile(aside + "/metrics.json", "earlier");
  RemoveStalePartials(dir + "/out");
  CHECK(ReadText(dir + "/out/metrics.json") == "earlier");
  CHECK_FALSE(Exists(aside));
}

TEST_CASE("simulate-plant --out: a folder, the input table and a non-CSV file are refused") {
  const std::string dir = TempDir("sp-out");
  WriteFile(dir + "/u.csv", "t,u\n0,1\n1,1\n2,1\n");
  WriteFile(dir + "/notes.txt", "keep");
  REQUIRE(mkdir((dir + "/folder").c_str(), 0755) == 0);
  auto sp = [&](const std::string& out) {
    return RunCli({"simulate-plant", "lag1", "--input", "u.csv", "--out", out, "--dt", "0.5"}, dir);
  };
  Finished r = sp("folder");
  CHECK(r.status == 2);
  CHECK(r.output.find(dir + "/folder") != std::string::npos);
  r = sp("u.csv");
  CHECK(r.status == 2);
  CHECK(ReadText(dir + "/u.csv") == "t,u\n0,1\n1,1\n2,1\n");
  r = sp("notes.txt");
  CHECK(r.status == 2);
  CHECK(ReadText(dir + "/notes.txt") == "keep");
  // A CSV is written, and replaced by the next run; no staging file is left beside it.
  REQUIRE(sp("y.csv").status == 0);
  WriteFile(dir + "/y.csv", "old");
  CHECK(sp("y.csv").status == 0);
  CHECK(ReadText(dir + "/y.csv").rfind("t [s]", 0) == 0);
  CHECK(std::system(("ls -a '" + dir + "' | grep -q partial").c_str()) != 0);
}

TEST_CASE("run folder: an earlier run folder is refused when this run reads from it") {
  // A config or a fit's data kept in an earlier run folder (the marker alone would allow it).
  const std::string dir = TempDir("rf-reads");
  REQUIRE(mkdir((dir + "/out").c_str(), 0755) == 0);
  WriteFile(dir + "/out/" + kRunFolderMarker, "");
  const std::string cfg = WriteConfig(dir + "/out");
  Finished r = RunCli({"run", cfg, "--out", dir + "/out", "--quiet"}, dir);
  CHECK(r.status == 2);
  CHECK(r.output.find("it contains " + cfg) != std::string::npos);
  CHECK(Exists(cfg));
  CHECK(Refusal(dir + "/out", {dir + "/out/data.csv"}).find("data.csv, which this run reads") != std::string::npos);
  CHECK(Refusal(dir + "/out", {dir + "/elsewhere.csv"}) == "");
}
