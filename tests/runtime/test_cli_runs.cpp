// `cicada runs [DIR]`: every kind of run folder the runtime leaves is listed with its status.
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>

#include <doctest/doctest.h>

#include "support.hpp"

using namespace test;

namespace {

// The pid of a child that has exited and been reaped: a pid known to be dead.
long DeadPid() {
  const pid_t child = fork();
  if (child == 0) _exit(0);
  int status = 0;
  waitpid(child, &status, 0);
  return child;
}

const char* kLoop =
    "{\"components\": {\"ref\": {\"type\": \"sine\"}, \"pid\": {\"type\": \"pid\", \"params\": {\"dt\": 1.0}},"
    " \"plant\": {\"type\": \"narx\"}},"
    " \"connections\": [\"ref.r -> pid.r\", \"plant.y -> pid.y\", \"pid.u -> plant.u\"],"
    " \"simulation\": {\"t_end\": 5, \"dt\": 1}}\n";

}  // namespace

TEST_CASE("cli: runs lists complete, resumable and stale partial folders, --json the same rows") {
  const std::string dir = TempDir("runs_list");
  WriteFile(dir + "/loop.json", kLoop);
  CommandResult r = Cli("run '" + dir + "/loop.json' --out '" + dir + "/runs/sim' --quiet");
  REQUIRE_MESSAGE(r.status == 0, r.output);
  std::filesystem::create_directories(dir + "/runs/.tune.checkpoint");
  std::filesystem::create_directories(dir + "/runs/.killed.partial-" + std::to_string(DeadPid()) + "-1");
  std::filesystem::create_directories(dir + "/runs/not_a_run");  // no metrics.json: not listed

  CommandResult j = Cli("runs '" + dir + "/runs' --json");
  REQUIRE_MESSAGE(j.status == 0, j.output);
  Json rows = Json::parse(j.output);
  REQUIRE(rows.size() == 3);
  CHECK(rows[0]["name"] == "killed");
  CHECK(rows[0]["status"] == "stale partial");
  CHECK(rows[1]["name"] == "sim");
  CHECK(rows[1]["status"] == "complete");
  CHECK(rows[1]["task"] == "simulate");
  CHECK(rows[1]["result"] == "completed");
  CHECK(rows[1]["date"].get<std::string>().size() == 16);  // YYYY-MM-DD HH:MM
  CHECK(rows[2]["name"] == "tune");
  CHECK(rows[2]["status"] == "resumable");

  CommandResult t = Cli("runs", dir);  // the default folder: runs/ in the working directory
  CHECK_MESSAGE(t.status == 0, t.output);
  CHECK(t.output.rfind("name ", 0) == 0);
  CHECK(t.output.find("sim ") != std::string::npos);
  CHECK(t.output.find("stale partial") != std::string::npos);
  CHECK(t.output.find("not_a_run") == std::string::npos);
}

TEST_CASE("cli: runs of a folder that does not exist names it and exits 2") {
  const std::string missing = TempDir("runs_missing") + "/nowhere";
  CommandResult r = Cli("runs '" + missing + "'");
  CHECK(r.status == 2);
  CHECK(r.output.find(missing) != std::string::npos);
  CHECK(r.output.find("no such folder") != std::string::npos);
}
