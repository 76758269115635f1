// Output targets (docs/experiments.md, "Results"), one table per class of issue 22:
//   inputs   a target that holds a file some component reads is refused, naming who reads it;
//   links    a symbolic link is followed and kept; a dangling one or an unwritable parent is
//            refused up front;
//   room     a name too long once the staging suffix is added is refused up front; a full disk
//            names the reason and the staging path.
#include <doctest/doctest.h>

#include <sys/stat.h>
#include <unistd.h>

#include "child.hpp"
#include "cicada/runtime/output_target.hpp"
#include "cicada/runtime/run_folder.hpp"
#include "support.hpp"

using namespace test;

namespace {

const std::string kSource = CICADA_SOURCE_DIR;

bool Has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// An earlier run folder at dir/out (the marker in it), which a run may replace.
std::string EarlierRunFolder(const std::string& dir) {
  const std::string out = dir + "/out";
  REQUIRE(mkdir(out.c_str(), 0755) == 0);
  WriteFile(out + "/" + kRunFolderMarker, "");
  WriteFile(out + "/metrics.json", "earlier");
  return out;
}

// A one-second simulate of the quickstart graph, written to dir/cfg.json.
std::string ShortSimulate(const std::string& dir) {
  std::string cfg = ReadText(kSource + "/configs/quickstart_narx_pid_pso.json");
  const std::string from = "\"kind\": \"tune\"", to = "\"kind\": \"simulate\"";
  cfg.replace(cfg.find(from), from.size(), to);
  WriteFile(dir + "/cfg.json", cfg);
  return dir + "/cfg.json";
}

bool IsLink(const std::string& p) {
  struct stat st {};
  return ::lstat(p.c_str(), &st) == 0 && S_ISLNK(st.st_mode);
}

// Any staging leftover (".partial-") or lock file in dir.
bool AnyLeftover(const std::string& dir) {
  return std::system(("ls -a '" + dir + "' 2>/dev/null | grep -q -e '\\.partial-' -e '\\.lock$'").c_str()) == 0;
}

// Runs a shell command; its exit status (-1: killed), its output in `output`.
int Shell(const std::string& command, std::string& output) {
  const std::string log = "/tmp/cicada-test-" + std::to_string(::getpid()) + "-shell.log";
  const int st = std::system((command + " >'" + log + "' 2>&1").c_str());
  output = ReadText(log);
  std::remove(log.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

// Runs a shell script in a private mount namespace (unshare -m), so a small or read-only tmpfs
// it mounts vanishes with it. -1 when this system does not allow that (no privilege).
int InOwnMounts(const std::string& script, std::string& output) {
  if (std::system("unshare -m true >/dev/null 2>&1") != 0) return -1;
  return Shell("unshare -m sh -c '" + script + "'", output);
}

// The CLI as a shell word, with the test plugins.
std::string CliCommand() { return std::string("CICADA_PLUGIN_PATH=") + CICADA_TEST_PLUGIN_DIR + " " + CICADA_CLI; }

}  // namespace

// --- Class 1: a run never deletes an input it reads.

TEST_CASE("output target: a folder holding a file a component reads is refused naming the component") {
  struct Case {
    const char* what;
    std::string config;       // shipped, run from the repository root
    std::string key;          // the file parameter, for --set
    std::string file;         // its shipped value: copied into the target, then named there
    std::vector<std::string> names;  // in the refusal, besides the file
    std::vector<std::string> shorter;  // --set values that keep today's (unrefused) run short
  };
  const std::vector<Case> cases = {
      {"rbf_model.file in an NMPC's model slot (the issue's reproduction)", "configs/nmpc_cstr_offline.json",
       "components.ctrl.models.m0.params.file", "configs/models/nmpc/cstr_ca.json",
       {"component 'ctrl'", "model 'm0' (rbf_model)", "parameter 'file'"}, {"simulation.t_end=2"}},
      {"an ASFM's initial_model", "configs/nmpc_cstr_asfm.json", "components.ctrl.models.m1.params.initial_model",
       "configs/models/nmpc/cstr_t.json", {"component 'ctrl'", "model 'm1' (asfm_model)", "parameter 'initial_model'"},
       {"simulation.t_end=2"}},
      {"an ASFM's initial_data", "configs/nmpc_cstr_asfm.json", "components.ctrl.models.m0.params.initial_data",
       "configs/models/nmpc/cstr_pretrain_ca.csv", {"model 'm0' (asfm_model)", "parameter 'initial_data'"},
       {"simulation.t_end=2"}},
      {"a table_source file", "configs/bsm1_open_loop_dry.json", "components.influent.params.file",
       "configs/data/bsm1/dryinfluent.csv", {"component 'influent' (table_source)", "parameter 'file'"},
       {"simulation.t_end=0.5"}},  // 48 steps of dt = 1/96 d
      {"a data_fit file", "configs/bsm1_identify_reduced.json", "components.fit.params.file",
       "configs/data/bsm1/identify_reduced_data.csv", {"component 'fit' (data_fit)", "parameter 'file'"},
       {"task.max_evaluations=2"}},
      {"a controller's own model file", "configs/quadrotor_rbf_backstepping_complex.json",
       "components.controller.params.model_h_x", "configs/models/rbf_backstepping/h_x.json",
       {"component 'controller' (rbf_backstepping)", "parameter 'model_h_x'"}, {"simulation.t_end=0.1"}},
  };
  for (const Case& c : cases) {
    CAPTURE(std::string(c.what));
    const std::string dir = TempDir("inputs");
    const std::string out = EarlierRunFolder(dir);
    const std::string name = c.file.substr(c.file.rfind('/') + 1);
    const std::string copy = out + "/" + name;
    WriteFile(copy, ReadText(kSource + "/" + c.file));
    std::vector<std::string> args = {"run", c.config, "--set", c.key + "=" + copy, "--out", out, "--quiet"};
    for (const std::string& s : c.shorter) args.insert(args.end(), {"--set", s});
    const Finished r = RunCli(args, kSource);
    CHECK(r.status == 2);
    CHECK(Has(r.output, "refusing to write results to " + out + ": it contains " + copy + ", which this run reads"));
    for (const std::string& n : c.names) CHECK_MESSAGE(Has(r.output, n), n);
    CHECK(ReadText(copy) == ReadText(kSource + "/" + c.file));  // the input is still there, whole
    CHECK(ReadText(out + "/metrics.json") == "earlier");
  }
}

// --- Class 2: symbolic links are the user's; an unwritable target is refused up front.

TEST_CASE("output target: a symbolic link is followed and kept and a dangling one is refused") {
  struct Case {
    const char* what;
    std::string link_to;   // "" = --out is no link
    bool make_target;      // an earlier run folder where the link points
    int status;
    std::string says;      // in the output
  };
  const std::vector<Case> cases = {
      {"a link to an earlier run folder", "real", true, 0, ""},
      {"a link to a folder that does not exist yet", "missing", false, 2, "symbolic link to"},
      {"a link to itself (a loop)", "out", false, 2, "symbolic link to"},
      {"a relative link into a sub-folder", "sub/real", true, 0, ""},
  };
  for (const Case& c : cases) {
    CAPTURE(std::string(c.what));
    const std::string dir = TempDir("links");
    const std::string cfg = ShortSimulate(dir);
    const std::string pointed = dir + "/" + c.link_to;
    if (c.make_target) {
      REQUIRE(std::system(("mkdir -p '" + pointed + "'").c_str()) == 0);
      WriteFile(pointed + "/" + kRunFolderMarker, "");
      WriteFile(pointed + "/metrics.json", "earlier");
    }
    REQUIRE(::symlink(c.link_to.c_str(), (dir + "/out").c_str()) == 0);
    const Finished r = RunCli({"run", cfg, "--out", dir + "/out", "--quiet"}, dir);
    CHECK(r.status == c.status);
    CHECK(IsLink(dir + "/out"));  // never replaced
    if (c.status == 0) {
      CHECK(Has(ReadText(pointed + "/metrics.json"), "\"task\": \"simulate\""));  // the results are where it points
      CHECK(Exists(pointed + "/" + kRunFolderMarker));
    } else {
      CHECK(Has(r.output, c.says));
      CHECK(Has(r.output, dir + "/out"));
      CHECK_FALSE(Has(r.output, "completed"));  // refused before the run, not after it
    }
    CHECK_FALSE(AnyLeftover(dir));
  }
}

TEST_CASE("output target: simulate-plant's --out follows a link to a file and keeps it and refuses a dangling one") {
  const std::string dir = TempDir("links-file");
  WriteFile(dir + "/u.csv", "t,u\n0,1\n1,1\n2,1\n");
  REQUIRE(mkdir((dir + "/data").c_str(), 0755) == 0);
  WriteFile(dir + "/data/y.csv", "old");
  REQUIRE(::symlink("data/y.csv", (dir + "/y.csv").c_str()) == 0);
  REQUIRE(::symlink("data/none.csv", (dir + "/dangling.csv").c_str()) == 0);
  auto sp = [&](const std::string& out) {
    return RunCli({"simulate-plant", "lag1", "--input", "u.csv", "--out", out, "--dt", "0.5"}, dir);
  };
  const Finished ok = sp("y.csv");
  CHECK(ok.status == 0);
  CHECK(IsLink(dir + "/y.csv"));
  CHECK(ReadText(dir + "/data/y.csv").rfind("t [s]", 0) == 0);  // written where the link points
  const Finished dangling = sp("dangling.csv");
  CHECK(dangling.status == 2);
  CHECK(Has(dangling.output, "symbolic link to data/none.csv, which does not exist"));
  CHECK(IsLink(dir + "/dangling.csv"));
  CHECK_FALSE(Exists(dir + "/data/none.csv"));
  CHECK_FALSE(AnyLeftover(dir));
  CHECK_FALSE(AnyLeftover(dir + "/data"));
}

TEST_CASE("output target: a target whose parent cannot be written is refused before the run") {
  // As root, permissions do not stop a write: a read-only tmpfs in a private mount namespace does.
  const std::string dir = TempDir("unwritable");
  const std::string cfg = ShortSimulate(dir);
  WriteFile(dir + "/u.csv", "t,u\n0,1\n1,1\n");
  const std::string ro = dir + "/ro";
  REQUIRE(mkdir(ro.c_str(), 0555) == 0);
  const std::vector<std::pair<const char*, std::string>> cases = {
      {"a run folder", CliCommand() + " run " + cfg + " --out " + ro + "/out --quiet"},
      {"a run folder in a folder still to be made", CliCommand() + " run " + cfg + " --out " + ro + "/a/b/out --quiet"},
      {"simulate-plant's file", CliCommand() + " simulate-plant lag1 --input " + dir + "/u.csv --out " + ro + "/y.csv --dt 0.5"},
  };
  for (const auto& [what, command] : cases) {
    CAPTURE(std::string(what));
    std::string output;
    const int status = ::geteuid() != 0 ? Shell(command, output)
                                        : InOwnMounts("mount -t tmpfs -o ro,size=64k tmpfs " + ro + " && " + command, output);
    if (status < 0) {
      MESSAGE("skipped: no private mount namespace for a read-only file system here");
      return;
    }
    CHECK(status == 2);
    CHECK(Has(output, "cannot write in " + ro));
    CHECK_FALSE(Has(output, "completed"));
  }
  CHECK_FALSE(Exists(ro + "/out"));
}

// --- Class 11 (output targets): names too long, a full disk.

TEST_CASE("output target: a name too long once the staging suffix is added is refused up front") {
  const std::string dir = TempDir("long-name");
  const std::string cfg = ShortSimulate(dir);
  WriteFile(dir + "/u.csv", "t,u\n0,1\n1,1\n");
  struct Case {
    const char* what;
    size_t length;
    bool simulate_plant;
    int status;
  };
  const std::vector<Case> cases = {
      {"255 characters: the file system's limit itself", 255, false, 2},
      {"230: room for the name, not for its staging name", 230, false, 2},
      {"227: room for both", 227, false, 0},
      {"simulate-plant, 250", 250, true, 2},
      {"simulate-plant, 227", 227, true, 0},
  };
  for (const Case& c : cases) {
    CAPTURE(std::string(c.what));
    const std::string name = c.simulate_plant ? std::string(c.length - 4, 'x') + ".csv" : std::string(c.length, 'x');
    const std::string out = dir + "/sub/" + name;  // simulate-plant makes no folders: sub exists for it
    if (c.simulate_plant) REQUIRE(mkdir((dir + "/sub").c_str(), 0755) == 0);
    const Finished r = c.simulate_plant
                           ? RunCli({"simulate-plant", "lag1", "--input", "u.csv", "--out", out, "--dt", "0.5"}, dir)
                           : RunCli({"run", cfg, "--out", out, "--quiet"}, dir);
    CHECK(r.status == c.status);
    if (c.status == 2) {
      CHECK(Has(r.output, "characters long"));
      CHECK(Has(r.output, "give --out a name of at most 227 characters"));
      CHECK(Exists(dir + "/sub") == c.simulate_plant);  // refused before anything was made
      CHECK_FALSE(Exists(out));
    } else {
      CHECK(Exists(out));
    }
    CHECK_FALSE(AnyLeftover(dir + "/sub"));
    REQUIRE(std::system(("rm -rf '" + dir + "/sub'").c_str()) == 0);
  }
}

TEST_CASE("output target: a full disk names ENOSPC and the staging path and leaves nothing") {
  const std::string dir = TempDir("disk-full");
  const std::string cfg = ShortSimulate(dir);
  WriteFile(dir + "/u.csv", "t,u\n0,1\n1,1\n2,1\n3,1\n");
  const std::string full = dir + "/full";
  REQUIRE(mkdir(full.c_str(), 0755) == 0);
  // 16 KiB: the lock file, the folder and its marker fit, the 400-row time series does not.
  const std::string mount = "mount -t tmpfs -o size=16k tmpfs " + full + " && ";
  struct Case {
    const char* what;
    std::string command, staging;
  };
  const std::vector<Case> cases = {
      {"a run folder", CliCommand() + " run " + cfg + " --out " + full + "/out --quiet", full + "/.out.partial-"},
      {"simulate-plant's file",
       CliCommand() + " simulate-plant lag1 --input " + dir + "/u.csv --out " + full + "/y.csv --dt 0.0001",
       full + "/.y.csv.partial-"},
  };
  for (const Case& c : cases) {
    CAPTURE(std::string(c.what));
    std::string output;
    const int status = InOwnMounts(mount + c.command + "; s=$?; echo LEFT:; ls -a " + full + "; exit $s", output);
    if (status < 0) {
      MESSAGE("skipped: no private mount namespace for a small file system here");
      return;
    }
    CHECK(status == 1);
    CHECK(Has(output, "the disk is full (ENOSPC)"));
    CHECK(Has(output, "cannot write " + c.staging));
    const std::string left = output.substr(output.find("LEFT:"));  // what the full disk holds after the run
    CHECK_FALSE(Has(left, "partial"));
    CHECK_FALSE(Has(left, ".lock"));
  }
}
