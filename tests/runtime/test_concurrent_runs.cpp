// Concurrent runs cannot mix (docs/experiments.md, "Results" and "Checkpoint and resume"):
// a run owns its target through a lock, in any process or thread; staging names are unique per
// run; and --resume refuses checkpoint entries that stand for another run.
#include <doctest/doctest.h>

#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "child.hpp"
#include "cicada/runtime/output_target.hpp"
#include "cicada/runtime/run_folder.hpp"
#include "cicada/runtime/target_lock.hpp"
#include "support.hpp"

using namespace test;

namespace {

bool Has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::string RefusalOf(const std::string& target) {
  try {
    RunFolder f(target);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

// A child process that holds target's lock until Release(); the test's "other run".
struct LockHolder {
  pid_t pid = -1;
  int release_fd = -1;
  explicit LockHolder(const std::string& target) {
    int ready[2], release[2];
    REQUIRE(pipe(ready) == 0);
    REQUIRE(pipe(release) == 0);
    pid = fork();
    if (pid == 0) {
      ::close(ready[0]);
      ::close(release[1]);
      {
        TargetLock lock(target);
        char c = 1;
        if (::write(ready[1], &c, 1) != 1) _exit(3);
        while (::read(release[0], &c, 1) > 0) {
        }
      }
      _exit(0);
    }
    ::close(ready[1]);
    ::close(release[0]);
    release_fd = release[1];
    char c = 0;
    REQUIRE(::read(ready[0], &c, 1) == 1);  // the lock is held
    ::close(ready[0]);
  }
  void Release() {
    if (pid <= 0) return;
    ::close(release_fd);
    ::waitpid(pid, nullptr, 0);
    pid = -1;
  }
  ~LockHolder() { Release(); }
};

// A pid that no process has any more.
pid_t DeadPid() {
  pid_t p = fork();
  if (p == 0) _exit(0);
  waitpid(p, nullptr, 0);
  return p;
}

std::string QuickSimulate(const std::string& dir) {
  std::string cfg = ReadText(std::string(CICADA_SOURCE_DIR) + "/configs/quickstart_narx_pid_pso.json");
  const std::string from = "\"kind\": \"tune\"", to = "\"kind\": \"simulate\"";
  cfg.replace(cfg.find(from), from.size(), to);
  WriteFile(dir + "/cfg.json", cfg);
  return dir + "/cfg.json";
}

}  // namespace

TEST_CASE("concurrent runs: a target another run owns is refused naming its pid") {
  const std::string pid = std::to_string(::getpid());
  struct Case {
    const char* what;
    std::string second;  // how the second run names the target (relative to dir)
  };
  const std::vector<Case> cases = {
      {"the same path", "out"},
      {"another spelling of it", "./sub/../out/"},
      {"a symbolic link to it", "link"},
  };
  for (const Case& c : cases) {
    CAPTURE(std::string(c.what));
    const std::string dir = TempDir("lock-same");
    REQUIRE(mkdir((dir + "/sub").c_str(), 0755) == 0);
    REQUIRE(mkdir((dir + "/out").c_str(), 0755) == 0);
    REQUIRE(::symlink("out", (dir + "/link").c_str()) == 0);
    RunFolder first(dir + "/out");
    first.Write("a.txt", "first");
    const std::string m = RefusalOf(dir + "/" + c.second);
    CHECK(Has(m, "another run in this process (pid " + pid + ") is writing there now"));
    CHECK(Has(m, dir + "/.out.lock"));
    CHECK(ReadText(first.PathOf("a.txt")) == "first");  // the owner's staging is untouched
    first.Commit();
  }
}

TEST_CASE("concurrent runs: a run into a target another process owns is refused and its checkpoint kept") {
  const std::string dir = TempDir("lock-process");
  const std::string cfg = QuickSimulate(dir);
  REQUIRE(mkdir((dir + "/.out.checkpoint").c_str(), 0755) == 0);
  WriteFile(dir + "/.out.checkpoint/manifest.json", "the other run's");
  LockHolder other(dir + "/out");
  const std::string tune = std::string(CICADA_SOURCE_DIR) + "/configs/quickstart_narx_pid_pso.json";
  struct Case {
    const char* what;
    std::vector<std::string> args;
  };
  const std::vector<Case> cases = {
      {"a simulate", {"run", cfg, "--out", dir + "/out", "--quiet"}},
      {"a tune (which would discard the checkpoint)", {"run", tune, "--out", dir + "/out", "--set", "task.max_evaluations=30"}},
      {"a tune with --resume", {"run", tune, "--out", dir + "/out", "--resume", "--set", "task.max_evaluations=30"}},
  };
  for (const Case& c : cases) {
    CAPTURE(std::string(c.what));
    const Finished r = RunCli(c.args, dir);
    CHECK(r.status == 2);
    CHECK(Has(r.output, "refusing to write results to " + dir + "/out: another run (pid " + std::to_string(other.pid) +
                            ") is writing there now"));
    CHECK(ReadText(dir + "/.out.checkpoint/manifest.json") == "the other run's");
    CHECK_FALSE(Exists(dir + "/out"));
  }
  other.Release();  // the kernel lets go of a lock whose process ended
  const Finished after = RunCli({"run", cfg, "--out", dir + "/out", "--quiet"}, dir);
  CHECK(after.status == 0);
  CHECK(Exists(dir + "/out/metrics.json"));
  CHECK_FALSE(Exists(dir + "/.out.lock"));
}

TEST_CASE("concurrent runs threads: of several threads making one run folder one owns it and the others are refused") {
  const std::string dir = TempDir("lock-threads");
  constexpr int kThreads = 4;
  std::mutex m;
  std::condition_variable cv;
  int attempted = 0;
  std::vector<std::string> refusals(kThreads);
  std::vector<int> owner;
  std::vector<std::thread> threads;
  for (int i = 0; i < kThreads; ++i)
    threads.emplace_back([&, i] {
      std::unique_ptr<RunFolder> f;
      try {
        f = std::make_unique<RunFolder>(dir + "/out");
      } catch (const ConfigError& e) {
        refusals[i] = e.what();
      }
      std::unique_lock<std::mutex> lock(m);
      if (f) owner.push_back(i);
      ++attempted;
      cv.notify_all();
      cv.wait(lock, [&] { return attempted == kThreads; });  // the owner holds on until every thread tried
      lock.unlock();
      if (f) {
        f->Write("who.txt", std::to_string(i));
        f->Commit();
      }
    });
  for (auto& t : threads) t.join();
  REQUIRE(owner.size() == 1);
  for (int i = 0; i < kThreads; ++i) {
    CAPTURE(i);
    if (i == owner[0]) continue;
    CHECK(Has(refusals[i], "another run in this process (pid " + std::to_string(::getpid()) + ")"));
  }
  CHECK(ReadText(dir + "/out/who.txt") == std::to_string(owner[0]));
  CHECK(std::system(("ls -a '" + dir + "' | grep -q -e partial -e lock").c_str()) != 0);
}

TEST_CASE("concurrent runs: staging names are unique per run and stale ones of either form are cleaned") {
  const std::string dir = TempDir("staging-names");
  const std::string target = dir + "/out";
  const std::string mine = ".out.partial-" + std::to_string(::getpid()) + "-";
  const std::string a = StagingPath(target), b = StagingPath(target);
  CHECK(a != b);
  for (const std::string& s : {a, b}) CHECK(s.rfind(dir + "/" + mine, 0) == 0);

  const std::string dead = std::to_string(DeadPid()), live = std::to_string(::getppid());
  // What each entry is on disk: a folder with the marker, an empty folder, a staging file, a
  // folder of someone else's (no marker), a link to a folder with the marker.
  enum class Made { kStaged, kEmpty, kFile, kForeign, kLink };
  struct Case {
    const char* what;
    std::string name;
    Made made;
    bool removed;
  };
  const std::vector<Case> cases = {
      {"a dead run's, numbered", ".out.partial-" + dead + "-3", Made::kStaged, true},
      {"a dead run's, of an older cicada", ".out.partial-" + dead, Made::kStaged, true},
      {"a live process's, numbered", ".out.partial-" + live + "-2", Made::kStaged, false},
      {"not a staging name", ".out.partial-" + dead + "-x", Made::kStaged, false},
      {"another target's", ".other.partial-" + dead + "-1", Made::kStaged, false},
      {"a dead run's, killed before its marker (empty)", ".out.partial-" + dead + "-5", Made::kEmpty, true},
      {"a dead run's staging file", ".out.partial-" + dead + "-6", Made::kFile, true},
      {"a folder of the user's with a staging name (no marker)", ".out.partial-" + dead + "-7", Made::kForeign, false},
      {"a link with a staging name", ".out.partial-" + dead + "-8", Made::kLink, false},
  };
  for (const Case& c : cases) {
    const std::string p = dir + "/" + c.name;
    if (c.made == Made::kFile) {
      WriteFile(p, "a csv being written");
    } else if (c.made == Made::kLink) {
      REQUIRE(mkdir((dir + "/linked").c_str(), 0755) == 0);
      WriteFile(dir + "/linked/" + kRunFolderMarker, "");
      REQUIRE(symlink((dir + "/linked").c_str(), p.c_str()) == 0);
    } else {
      REQUIRE(mkdir(p.c_str(), 0755) == 0);
      if (c.made == Made::kStaged) WriteFile(p + "/" + kRunFolderMarker, "x");
      if (c.made == Made::kForeign) WriteFile(p + "/thesis.tex", "x");
    }
  }
  const std::string aside = dir + "/.out.partial-" + dead + "-4.old";  // earlier results, moved aside
  REQUIRE(mkdir(aside.c_str(), 0755) == 0);
  WriteFile(aside + "/metrics.json", "earlier");
  WriteFile(aside + "/" + kRunFolderMarker, "");  // a committed folder's, as every one has
  RemoveStalePartials(target);
  for (const Case& c : cases) {
    CAPTURE(std::string(c.what));
    CHECK(Exists(dir + "/" + c.name) == !c.removed);
  }
  CHECK(Exists(dir + "/linked/" + kRunFolderMarker));  // what a link points to is not touched
  CHECK(ReadText(target + "/metrics.json") == "earlier");  // back where they were
}

// --- Checkpoints: every entry says what it stands for.

namespace {

const std::string kCompare = std::string(CICADA_SOURCE_DIR) + "/configs/compare_narx_pid_pso_vs_nlopt.json";
const std::vector<std::string> kCompareSmall = {
    "--set", "task.runs=3", "--set", "task.max_evaluations=120", "--set", "task.methods.0.optimizer.params.generations=6",
    "--set", "task.methods.1.optimizer.params.max_evaluations=120", "--set",
    "task.methods.2.optimizer.params.max_evaluations=120", "--threads", "1", "--quiet"};

std::string TuneConfig(const std::string& dir) {
  const std::string path = dir + "/tune.json";
  WriteFile(path, R"({
  "name": "mixed_tune",
  "components": { "f": { "type": "grouped_function", "params": { "dim": 8, "group_size": 4, "base": "elliptic", "seed": 3 } } },
  "simulation": { "t_end": 1.0, "dt": 1.0, "log": ["f.f"] },
  "task": { "kind": "tune", "objective": { "signal": "f.f" },
            "optimizer": { "type": "pso", "params": { "swarm_size": 10, "generations": 30 } },
            "max_evaluations": 150, "seed": 5 }
})");
  return path;
}

// The CLI killed (SIGKILL, by the test hook) right after its n-th checkpoint entry.
void KilledAfter(int n, std::vector<std::string> args, const std::string& dir) {
  const Finished r = RunCli(args, dir, {"CICADA_TEST_KILL_AFTER=" + std::to_string(n)});
  REQUIRE(r.status == -1);
}

std::vector<std::string> With(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

void Copy(const std::string& from, const std::string& to) { WriteFile(to, ReadText(from)); }

}  // namespace

TEST_CASE("concurrent runs: --resume refuses checkpoint entries that stand for another run") {
  struct Case {
    const char* what;
    bool tune;
    // Makes dir/.out.checkpoint hold what two runs sharing the folder would leave.
    std::function<void(const std::string& dir, const std::vector<std::string>& run)> mix;
    std::vector<std::string> says;
  };
  const std::vector<Case> cases = {
      {"a compare entry of a run with another seed", false,
       [](const std::string& dir, const std::vector<std::string>& run) {
         KilledAfter(2, With(run, {"--seed", "9"}), dir);
         REQUIRE(std::rename((dir + "/.out.checkpoint").c_str(), (dir + "/.nine").c_str()) == 0);
         KilledAfter(1, run, dir);
         Copy(dir + "/.nine/run-0-1.entry", dir + "/.out.checkpoint/run-0-1.entry");
       },
       {"run-0-1.entry", "written by another run into the same folder"}},
      {"a compare entry filed under another run's name", false,
       [](const std::string& dir, const std::vector<std::string>& run) {
         KilledAfter(1, run, dir);
         Copy(dir + "/.out.checkpoint/run-0-0.entry", dir + "/.out.checkpoint/run-0-2.entry");
       },
       {"run-0-2.entry", "stands for method 'PSO', run 0", "run-0-2 is method 'PSO', run 2"}},
      {"a tune entry of a run with another seed", true,
       [](const std::string& dir, const std::vector<std::string>& run) {
         KilledAfter(3, With(run, {"--seed", "6"}), dir);
         REQUIRE(std::rename((dir + "/.out.checkpoint").c_str(), (dir + "/.six").c_str()) == 0);
         KilledAfter(3, run, dir);
         Copy(dir + "/.six/tune.entry", dir + "/.out.checkpoint/tune.entry");
       },
       {"tune.entry", "written by another run into the same folder"}},
  };
  for (const Case& c : cases) {
    CAPTURE(std::string(c.what));
    const std::string dir = TempDir("mixed-checkpoint");
    const std::vector<std::string> run =
        c.tune ? std::vector<std::string>{"run", TuneConfig(dir), "--out", dir + "/out", "--quiet"}
               : With({"run", kCompare, "--out", dir + "/out"}, kCompareSmall);
    c.mix(dir, run);
    const Finished r = RunCli(With(run, {"--resume"}), dir);
    CHECK(r.status == 2);
    CHECK(Has(r.output, "cannot resume"));
    for (const std::string& s : c.says) CHECK_MESSAGE(Has(r.output, s), s);
    CHECK_FALSE(Exists(dir + "/out"));
    CHECK(Exists(dir + "/.out.checkpoint/manifest.json"));  // a refusal keeps the checkpoint
  }
}
