// Plugin discovery, loading and every refusal.
#include <doctest/doctest.h>

#include "child.hpp"
#include "support.hpp"

using namespace test;

TEST_CASE("the built-in folder provides the first plugins with descriptors") {
  PluginRegistry& r = Registry();
  for (const char* n : {"narx", "pid", "sine", "lag1", "oscillator"}) {
    const BlockFactory* f = r.FindBlock(n);
    REQUIRE_MESSAGE(f, n);
    CHECK(f->api->struct_size >= sizeof(cicada_block_api));
    CHECK(f->descriptor.name == n);
  }
  CHECK(r.FindBlock("narx")->descriptor.kind == "plant");
  CHECK(r.FindBlock("pid")->descriptor.kind == "controller");
  CHECK(r.FindBlock("sine")->descriptor.kind == "trajectory");
  REQUIRE(r.FindOptimizer("pso"));
  REQUIRE(r.FindOptimizer("nlopt"));
  CHECK(r.FindOptimizer("nlopt")->descriptor.sequential_only);
  const Descriptor& pid = r.FindBlock("pid")->descriptor;
  int kp = pid.ParamIndex("kp");
  REQUIRE(kp >= 0);
  CHECK(pid.parameters[kp].mutability == "tunable");
  CHECK(pid.parameters[kp].group == "pid");
}

TEST_CASE("a missing plugin file is refused with its name") {
  PluginRegistry r;
  try {
    r.LoadLibrary("/nonexistent/cicada_nothing.so");
    FAIL("no error");
  } catch (const ConfigError& e) {
    CHECK(std::string(e.what()).find("/nonexistent/cicada_nothing.so") != std::string::npos);
    CHECK(std::string(e.what()).find("not found") != std::string::npos);
  }
}

TEST_CASE("a library without the entry symbol is refused") {
  PluginRegistry r;
  std::string path = std::string(CICADA_TEST_PLUGIN_DIR) + "/refused/cicada_test_no_entry.so";
  try {
    r.LoadLibrary(path);
    FAIL("no error");
  } catch (const ConfigError& e) {
    std::string m = e.what();
    CHECK(m.find(path) != std::string::npos);
    CHECK(m.find("cicada_plugin_entry") != std::string::npos);
  }
}

TEST_CASE("an ABI major-version mismatch is refused naming both versions") {
  PluginRegistry r;
  std::string path = std::string(CICADA_TEST_PLUGIN_DIR) + "/refused/cicada_test_bad_abi.so";
  try {
    r.LoadLibrary(path);
    FAIL("no error");
  } catch (const ConfigError& e) {
    std::string m = e.what();
    CHECK(m.find(path) != std::string::npos);
    CHECK(m.find("2.0") != std::string::npos);
    CHECK(m.find("host " + std::to_string(CICADA_ABI_MAJOR) + "." + std::to_string(CICADA_ABI_MINOR)) != std::string::npos);
  }
}

TEST_CASE("the SDK's entry refuses a host that speaks another major version") {
  // Call the entry of a real plugin directly with a host from the future.
  PluginRegistry probe;
  std::string path = std::string(CICADA_PLUGIN_DIR) + "/cicada_narx.so";
  void* lib = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  REQUIRE(lib);
  auto entry = reinterpret_cast<cicada_plugin_entry_fn>(dlsym(lib, CICADA_PLUGIN_ENTRY_SYMBOL));
  REQUIRE(static_cast<bool>(entry));
  cicada_host_info host{sizeof(cicada_host_info), 3u << 16, 3u << 16, 0, nullptr, nullptr};
  cicada_plugin_info info{};
  info.struct_size = sizeof info;
  CHECK(entry(&host, &info) == CICADA_FATAL);
  REQUIRE(info.message);
  CHECK(std::string(info.message).find(std::to_string(CICADA_ABI_MAJOR) + "." + std::to_string(CICADA_ABI_MINOR)) != std::string::npos);
  CHECK(std::string(info.message).find("3.0") != std::string::npos);
  dlclose(lib);
}

TEST_CASE("a component name provided twice is refused") {
  PluginRegistry r;
  r.LoadFolder(CICADA_PLUGIN_DIR);
  // Same file twice is a no-op; a copy under another name clashes.
  r.LoadLibrary(std::string(CICADA_PLUGIN_DIR) + "/cicada_narx.so");
  std::string copy = TempDir("dup") + "/cicada_narx_copy.so";
  std::string cmd = std::string("cp '") + CICADA_PLUGIN_DIR + "/cicada_narx.so' '" + copy + "'";
  REQUIRE(std::system(cmd.c_str()) == 0);
  try {
    r.LoadLibrary(copy);
    FAIL("no error");
  } catch (const ConfigError& e) {
    CHECK(std::string(e.what()).find("already provided") != std::string::npos);
  }
}

namespace {

// A plugin folder with an empty .so, a shared library without the entry symbol, and a good one.
std::string FolderWithBadLibraries() {
  const std::string dir = TempDir("bad-libs");
  WriteFile(dir + "/cicada_empty.so", "");
  const std::string cp = std::string("cp '") + CICADA_TEST_PLUGIN_DIR + "/refused/cicada_test_no_entry.so' '" + dir +
                         "/cicada_no_entry.so' && cp '" + CICADA_TEST_PLUGIN_DIR + "/cicada_test_probe.so' '" + dir + "/'";
  REQUIRE(std::system(cp.c_str()) == 0);
  return dir;
}

}  // namespace

TEST_CASE("a bad library in a plugin folder is skipped with its reason, and the others load") {
  const std::string dir = FolderWithBadLibraries();
  PluginRegistry r;
  CHECK_NOTHROW(r.LoadFolder(dir));
  REQUIRE(r.skipped().size() == 2);
  CHECK(r.skipped()[0].find(dir + "/cicada_empty.so") != std::string::npos);
  CHECK(r.skipped()[0].find("file too short") != std::string::npos);  // the loader's reason, without Boost's wrapping
  CHECK(r.skipped()[0].find("boost") == std::string::npos);
  CHECK(r.skipped()[1].find(dir + "/cicada_no_entry.so") != std::string::npos);
  CHECK(r.skipped()[1].find("cicada_plugin_entry") != std::string::npos);
  CHECK(r.FindBlock("test_gain"));
  CHECK(r.SkippedNote().find("skipped") != std::string::npos);
  // Named directly, a bad library is still refused.
  CHECK_THROWS_AS(r.LoadLibrary(dir + "/cicada_empty.so"), ConfigError);
}

TEST_CASE("cli: a bad library in the plugin path does not stop plugins, describe or a run that does not need it") {
  const std::string dir = FolderWithBadLibraries();
  const std::vector<std::string> env = {"CICADA_PLUGIN_PATH=" + dir};
  Finished r = RunCli({"plugins"}, dir, env);
  CHECK(r.status == 0);
  CHECK(r.output.find("warning: skipping " + dir + "/cicada_empty.so") != std::string::npos);
  CHECK(r.output.find("test_gain") != std::string::npos);
  CHECK(RunCli({"describe", "lag1"}, dir, env).status == 0);
  r = RunCli({"validate", std::string(CICADA_SOURCE_DIR) + "/configs/quickstart_narx_pid_pso.json"}, dir, env);
  CHECK(r.status == 0);
  // A component that is nowhere: the error says a library was skipped, on the same line.
  r = RunCli({"describe", "no_such_block"}, dir, env);
  CHECK(r.status == 2);
  CHECK(r.output.find("unknown component 'no_such_block'") != std::string::npos);
  CHECK(r.output.find("2 plugin libraries that may provide it were skipped") != std::string::npos);
  WriteFile(dir + "/cfg.json", "{\"components\": {\"p\": {\"type\": \"no_such_plant\"}}, \"simulation\": {\"t_end\": 1, \"dt\": 1}}");
  r = RunCli({"validate", dir + "/cfg.json"}, dir, env);
  CHECK(r.status == 2);
  CHECK(r.output.find("unknown component type 'no_such_plant'") != std::string::npos);
  CHECK(r.output.find("were skipped") != std::string::npos);
}
