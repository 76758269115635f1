// SIGINT, SIGTERM and SIGHUP: the run stops at its next safe point, removes its staging folder,
// leaves earlier results alone and exits 128 + signal; gnuplot is a child that signals reach.
// The CLI runs as a child process; each test waits for a condition (a folder, a file) with a
// bounded timeout, never for a fixed time.
#include <doctest/doctest.h>

#include <sys/stat.h>

#include <algorithm>
#include <fstream>

#include "child.hpp"
#include "cicada/runtime/interrupt.hpp"
#include "cicada/runtime/output_target.hpp"
#include "cicada/runtime/worker_pool.hpp"
#include "support.hpp"

using namespace test;

namespace {

const std::string kConfig = std::string(CICADA_SOURCE_DIR) + "/configs/quickstart_narx_pid_pso.json";

// An earlier run folder at dir/out whose content the test checks afterwards.
void EarlierResults(const std::string& dir) {
  REQUIRE(mkdir((dir + "/out").c_str(), 0755) == 0);
  WriteFile(dir + "/out/" + kRunFolderMarker, "");
  WriteFile(dir + "/out/metrics.json", "earlier");
}

bool AnyPartial(const std::string& dir) {
  return std::system(("ls -a '" + dir + "' | grep -q 'partial'").c_str()) == 0;
}

// A tune that would run for hours, on the generic loop (no kernel compile to wait for).
std::vector<std::string> LongTune(const std::string& out) {
  return {"run", kConfig, "--out", out, "--quiet", "--threads", "2", "--set", "simulation.loop=generic",
          "--set", "task.max_evaluations=1000000000", "--set", "task.optimizer.params.generations=100000000"};
}

// A gnuplot stand-in, first in PATH: writes its pid to dir/gnuplot.pid, then runs `body`.
std::string FakeGnuplot(const std::string& dir, const std::string& body) {
  const std::string bin = dir + "/bin";
  REQUIRE(mkdir(bin.c_str(), 0755) == 0);
  WriteFile(bin + "/gnuplot", "#!/bin/sh\n" + body + "\n");
  REQUIRE(chmod((bin + "/gnuplot").c_str(), 0755) == 0);
  return "PATH=" + bin + ":" + (std::getenv("PATH") ? std::getenv("PATH") : "/usr/bin:/bin");
}

std::vector<std::string> ShortSimulate(const std::string& dir, const std::string& out) {
  std::string cfg = ReadText(kConfig);
  const std::string from = "\"kind\": \"tune\"";
  cfg.replace(cfg.find(from), from.size(), "\"kind\": \"simulate\"");
  WriteFile(dir + "/cfg.json", cfg);
  return {"run", dir + "/cfg.json", "--out", out, "--quiet", "--plots", "png"};  // png: gnuplot runs
}

long ReadPid(const std::string& file) {
  std::string s = ReadText(file);
  return s.empty() || s.back() != '\n' ? 0 : std::stol(s);
}

// Forgets a stop request made in-process, however the test ends (later tests run in this process).
struct ClearStop {
  ~ClearStop() { ClearStopRequest(); }
};

// Kills the gnuplot stand-in whose pid is in `file` when the test ends, whatever happened.
struct GnuplotGuard {
  std::string file;
  ~GnuplotGuard() {
    if (long pid = ReadPid(file)) ::kill(static_cast<pid_t>(pid), SIGKILL);
  }
};

}  // namespace

TEST_CASE("signals: SIGTERM, SIGINT and SIGHUP stop a tune with 143, 130 and 129 and leave nothing") {
  for (int sig : {SIGTERM, SIGINT, SIGHUP}) {
    CAPTURE(sig);
    const std::string dir = TempDir("sig-" + std::to_string(sig));
    EarlierResults(dir);
    Child c = StartCli(LongTune(dir + "/out"), dir, dir + "/log");
    REQUIRE(c.pid > 0);
    ChildGuard guard{c};
    const std::string staging = dir + "/.out.partial-" + std::to_string(c.pid) + "-1";  // the process's first run
    REQUIRE(WaitFor([&] { return Exists(staging); }));  // the run has started
    ::kill(c.pid, sig);
    WaitChild(c, 30);
    REQUIRE(c.exited);
    CHECK(c.exit_code() == 128 + sig);
    CHECK_FALSE(Exists(staging));
    CHECK_FALSE(AnyPartial(dir));
    CHECK(ReadText(dir + "/out/metrics.json") == "earlier");
    CHECK(ReadText(dir + "/log").find("interrupted by") != std::string::npos);
  }
}

TEST_CASE("signals: SIGINT during gnuplot stops the run promptly") {
  // system() ignored SIGINT while gnuplot ran, so the run waited for it (here: 100 s).
  const std::string dir = TempDir("sig-gnuplot");
  EarlierResults(dir);
  const std::string path = FakeGnuplot(dir, "echo $$ > '" + dir + "/gnuplot.pid'; exec sleep 100");
  GnuplotGuard gnuplot{dir + "/gnuplot.pid"};
  Child c = StartCli(ShortSimulate(dir, dir + "/out"), dir, dir + "/log", {path});
  REQUIRE(c.pid > 0);
  ChildGuard guard{c};
  REQUIRE(WaitFor([&] { return ReadPid(dir + "/gnuplot.pid") > 0; }));
  ::kill(c.pid, SIGINT);
  WaitChild(c, 30);
  CHECK(c.exited);
  CHECK(c.exit_code() == 130);
  CHECK_FALSE(AnyPartial(dir));
  CHECK(ReadText(dir + "/out/metrics.json") == "earlier");
}

TEST_CASE("signals: a second SIGINT ends at once and removes the staging folder") {
  // This gnuplot notes the SIGTERM cicada forwards on the first SIGINT, and goes on: the first
  // SIGINT alone would wait for it for ever.
  const std::string dir = TempDir("sig-twice");
  EarlierResults(dir);
  const std::string path = FakeGnuplot(dir, "trap 'touch \"" + dir + "/got-term\"' TERM\necho $$ > '" + dir +
                                                "/gnuplot.pid'\nwhile :; do sleep 0.1; done");
  GnuplotGuard gnuplot{dir + "/gnuplot.pid"};
  Child c = StartCli(ShortSimulate(dir, dir + "/out"), dir, dir + "/log", {path});
  REQUIRE(c.pid > 0);
  ChildGuard guard{c};
  REQUIRE(WaitFor([&] { return ReadPid(dir + "/gnuplot.pid") > 0; }));
  ::kill(c.pid, SIGINT);
  REQUIRE(WaitFor([&] { return Exists(dir + "/got-term"); }));  // the first one was handled
  ::kill(c.pid, SIGINT);
  WaitChild(c, 30);
  CHECK(c.exited);
  CHECK(c.exit_code() == 130);
  CHECK(ReadText(dir + "/out/metrics.json") == "earlier");
  const std::string left = dir + "/.out.partial-" + std::to_string(c.pid) + "-1";
  CHECK_FALSE(Exists(left));  // the handler removed it before it ended the process
  CHECK_FALSE(AnyPartial(dir));
  // The next run (without gnuplot this time) replaces the earlier results as usual.
  Finished r = RunCli(ShortSimulate(dir, dir + "/out"), dir, {"PATH=/nonexistent"});
  CHECK(r.status == 0);
  CHECK(ReadText(dir + "/out/metrics.json") != "earlier");
}

TEST_CASE("signals: a missing or failing gnuplot is a warning, not a failure") {
  const std::string dir = TempDir("sig-no-gnuplot");
  Finished r = RunCli(ShortSimulate(dir, dir + "/out"), dir, {"PATH=/nonexistent"});
  CHECK(r.status == 0);
  CHECK(r.output.find("warning: gnuplot not found") != std::string::npos);
  CHECK(Exists(dir + "/out/timeseries.gp"));
  CHECK_FALSE(Exists(dir + "/out/timeseries.png"));

  const std::string path = FakeGnuplot(dir, "exit 3");
  r = RunCli(ShortSimulate(dir, dir + "/out2"), dir, {path});
  CHECK(r.status == 0);
  CHECK(r.output.find("gnuplot failed on timeseries.gp (exit code 3)") != std::string::npos);
}

TEST_CASE("signals: with --plots html (the default) no gnuplot process starts") {
  const std::string dir = TempDir("sig-html-only");
  const std::string path = FakeGnuplot(dir, "touch '" + dir + "/gnuplot-ran'");
  std::vector<std::string> args = ShortSimulate(dir, dir + "/out");
  args.resize(args.size() - 2);  // without ShortSimulate's --plots png
  Finished r = RunCli(args, dir, {path});
  CHECK(r.status == 0);
  CHECK(Exists(dir + "/out/report.html"));
  CHECK_FALSE(Exists(dir + "/gnuplot-ran"));
  r = RunCli(ShortSimulate(dir, dir + "/out2"), dir, {path});  // the stand-in does run when asked for
  CHECK(r.status == 0);
  CHECK(Exists(dir + "/gnuplot-ran"));
}

TEST_CASE("signals: after a stop request the worker pool hands out no more work") {
  for (int threads : {1, 2}) {
    CAPTURE(threads);
    WorkerPool pool(threads);
    ClearStop clear;
    std::atomic<int> ran{0};
    try {
      pool.Run(1000, [&](int, int i) {
        ++ran;
        if (i == 0) RequestStop(SIGTERM);
      });
      FAIL("no Interrupted");
    } catch (const Interrupted& e) {
      CHECK(e.signal() == SIGTERM);
      CHECK(e.exit_code() == 143);
    }
    CHECK(ran.load() <= threads);  // the tasks already started, no others
  }
}

TEST_CASE("signals: a long simulation notices a stop request within its step loop") {
  const std::string cfg =
      "{\"components\": {\"a\": {\"type\": \"sine\", \"params\": {\"period\": 40}},"
      " \"pid\": {\"type\": \"pid\", \"params\": {\"kp\": 0.5, \"ki\": 0.2, \"kd\": 0.1, \"n\": 1, \"dt\": 0.5}},"
      " \"plant\": {\"type\": \"narx\", \"params\": {\"dt\": 0.5}}},"
      " \"connections\": [\"a.r -> pid.r\", \"plant.y -> pid.y\", \"pid.u -> plant.u\"],"
      " \"simulation\": {\"t_end\": 5000, \"dt\": 0.5}}";
  {
    ClearStop clear;
    RequestStop(SIGINT);
    CHECK_THROWS_AS(Simulate(cfg), Interrupted);
  }
  CHECK(Simulate(cfg).outcome.reason == Outcome::Completed);
}

TEST_CASE("signals: SIGINT during a loop kernel's first compile stops the run and leaves no library") {
  // The compiler ran through system(), which ignored SIGINT until it ended (here: 100 s).
  const std::string dir = TempDir("sig-kernel-compile");
  const std::string cc = dir + "/slow-cxx";
  WriteFile(cc, "#!/bin/sh\necho $$ > '" + dir + "/cxx.pid'\nexec sleep 100\n");
  REQUIRE(chmod(cc.c_str(), 0755) == 0);
  GnuplotGuard compiler{dir + "/cxx.pid"};  // kills the stand-in whatever happens
  std::vector<std::string> args = LongTune(dir + "/out");
  std::replace(args.begin(), args.end(), std::string("simulation.loop=generic"), std::string("simulation.loop=kernel"));
  Child c = StartCli(args, dir, dir + "/log", {"CICADA_CXX=" + cc, "CICADA_KERNEL_DIR=" + dir + "/kernels"});
  REQUIRE(c.pid > 0);
  ChildGuard guard{c};
  REQUIRE(WaitFor([&] { return ReadPid(dir + "/cxx.pid") > 0; }));
  ::kill(c.pid, SIGINT);
  WaitChild(c, 30);
  REQUIRE(c.exited);
  CHECK(c.exit_code() == 130);
  CHECK_FALSE(AnyPartial(dir));
  CHECK_FALSE(AnyPartial(dir + "/kernels"));
  CHECK(std::system(("ls '" + dir + "/kernels' | grep -q '\\.so$'").c_str()) != 0);
}
