// A broken plugin library is skipped at load, naming its file and the fault, and never stops a
// command that does not need it (issue 22, class 4). One library per fault: tests/plugins/broken/.
#include <doctest/doctest.h>

#include "child.hpp"
#include "support.hpp"

using namespace test;

namespace {

struct FaultCase {
  const char* library;  // in tests/plugins/broken/
  const char* fault;    // what the one-line warning must say
};

// bad_descriptor.c's faults in order (BAD_DESCRIPTOR = 1 ... 16), then the SDK's throwing Declare().
const FaultCase kFaults[] = {
    {"cicada_test_bad_descriptor_1.so", "1 block(s) announced, but the block list is NULL"},
    {"cicada_test_bad_descriptor_2.so", "block table 0: is NULL"},
    {"cicada_test_bad_descriptor_3.so", "block table 0: the table has an empty type name"},
    {"cicada_test_bad_descriptor_4.so", "component 'broken': a parameter has an empty name"},
    {"cicada_test_bad_descriptor_5.so", "component 'broken': parameter 'k' is declared twice"},
    {"cicada_test_bad_descriptor_6.so", "component 'broken': output 'y' is declared twice"},
    {"cicada_test_bad_descriptor_7.so", "component 'broken': parameter 'k': default 5 is outside [0, 1]"},
    {"cicada_test_bad_descriptor_8.so", "component 'broken': parameter 'k': min 2 is above max 1"},
    {"cicada_test_bad_descriptor_9.so", "the plugin chose 1.7, newer than the host's 1.6"},
    {"cicada_test_bad_descriptor_10.so", "component 'broken': describe() returned NULL"},
    {"cicada_test_bad_descriptor_11.so", "component 'broken': its descriptor is not valid"},
    {"cicada_test_bad_descriptor_12.so", "component 'broken': an entry the host calls (describe, create"},
    {"cicada_test_bad_descriptor_13.so", "negative component count (-1 blocks, 0 optimizers)"},
    {"cicada_test_bad_descriptor_14.so",
     "component 'broken' says \"shape\": \"configured\" but its table has no configured_descriptor (ABI 1.5)"},
    {"cicada_test_bad_descriptor_15.so", "\"shape\" must be \"static\" or \"configured\", got \"dynamic\""},
    {"cicada_test_bad_descriptor_16.so", "component 'broken': port 'y': 2 element names for 3 elements"},
    {"cicada_test_throwing_declare.so", "a component's Declare() failed: parameter 'k' declared twice"},
};

std::string Broken(const char* library) { return std::string(CICADA_TEST_PLUGIN_DIR) + "/broken/" + library; }

}  // namespace

TEST_CASE("every fault of a plugin's tables or descriptor is refused at load, naming the file and the fault") {
  for (const FaultCase& c : kFaults) {
    CAPTURE(c.library);
    PluginRegistry r;
    std::string message;
    try {
      r.LoadLibrary(Broken(c.library));
    } catch (const ConfigError& e) {
      message = e.what();
    }
    CHECK(message.find(Broken(c.library)) != std::string::npos);
    CHECK_MESSAGE(message.find(c.fault) != std::string::npos, message);
    CHECK(message.find('\n') == std::string::npos);  // one line
    CHECK(r.blocks().empty());                       // nothing of it kept
  }
}

TEST_CASE("in a folder, each broken library is skipped with its fault, and the good one loads") {
  const std::string dir = TempDir("broken-folder");
  std::string cp = "cp '" + std::string(CICADA_TEST_PLUGIN_DIR) + "/cicada_test_probe.so'";
  for (const FaultCase& c : kFaults) cp += " '" + Broken(c.library) + "'";
  REQUIRE(std::system((cp + " '" + dir + "/'").c_str()) == 0);
  PluginRegistry r;
  CHECK_NOTHROW(r.LoadFolder(dir));
  CHECK(r.FindBlock("test_gain"));
  CHECK_FALSE(r.FindBlock("broken"));
  REQUIRE(r.skipped().size() == std::size(kFaults));
  for (const FaultCase& c : kFaults) {
    bool named = false;
    for (const std::string& s : r.skipped()) named |= s.find(dir + "/" + c.library) != std::string::npos && s.find(c.fault) != std::string::npos;
    CHECK_MESSAGE(named, c.library);
  }
}

TEST_CASE("the shipped and test plugins pass the loader's checks") {
  CHECK(Registry().skipped().empty());
  CHECK(Registry().FindBlock("pid"));
  CHECK(Registry().FindBlock("test_crash"));
}

TEST_CASE("cli: broken libraries in the plugin path leave plugins and an unrelated run working") {
  const std::string dir = TempDir("broken-cli");
  const std::vector<std::string> env = {std::string("CICADA_PLUGIN_PATH=") + CICADA_TEST_PLUGIN_DIR + "/broken"};
  Finished f = RunCli({"plugins"}, dir, env);
  CHECK(f.status == 0);
  CHECK(f.output.find("pid") != std::string::npos);
  for (const FaultCase& c : kFaults) {
    CAPTURE(c.library);
    CHECK(f.output.find("warning: skipping " + Broken(c.library)) != std::string::npos);
  }
  f = RunCli({"run", std::string(CICADA_SOURCE_DIR) + "/configs/quickstart_narx_pid_pso.json", "--set",
              "task.max_evaluations=30", "--quiet", "--out", dir + "/out"},
             dir, env);
  CHECK_MESSAGE(f.status == 0, f.output);
  CHECK(Exists(dir + "/out/metrics.json"));
}

TEST_CASE("cli: a config that names a component of a skipped library says why it is missing") {
  const std::string dir = TempDir("broken-named");
  const std::string lib = Broken("cicada_test_bad_descriptor_5.so");
  WriteFile(dir + "/cfg.json", "{\"components\": {\"p\": {\"type\": \"broken\"}}, \"simulation\": {\"t_end\": 1, \"dt\": 1}}");
  Finished f = RunCli({"run", dir + "/cfg.json", "--out", dir + "/out"}, dir, {"CICADA_PLUGIN_PATH=" + lib});
  CHECK(f.status == 2);
  CHECK(f.output.find("unknown component type 'broken'") != std::string::npos);
  CHECK(f.output.find("a plugin library that may provide it was skipped: " + lib) != std::string::npos);
  CHECK(f.output.find("parameter 'k' is declared twice") != std::string::npos);
  CHECK_FALSE(Exists(dir + "/out"));
}
