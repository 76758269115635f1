// The configs and files of the tests of shape-configured components (ABI 1.5): the `shaped` test
// plugin (tests/plugins/shaped) reads its ports, states and parameters from a .shape file.
#pragma once

#include <string>

#include "support.hpp"

namespace test {

inline const std::string kShapedPlugins = std::string(CICADA_TEST_PLUGIN_DIR) + "/shaped";

// The built-in plugins and the shaped one, apart from Registry() so that its probes are counted
// here alone.
inline PluginRegistry& ShapedRegistry() {
  static PluginRegistry* r = [] {
    auto* reg = new PluginRegistry();
    reg->LoadFolder(CICADA_PLUGIN_DIR);
    reg->LoadFolder(kShapedPlugins);
    return reg;
  }();
  return *r;
}

// One input u [K], one output y reading no input, one state, k in [0, 5] with default 2, and a
// variable that is not a port.
inline const std::string kTankShape =
    R"json({"inputs": [{"name": "u", "unit": "K"}], "outputs": [{"name": "y", "unit": "K", "depends_on": []}],
        "states": 1, "parameters": [{"name": "k", "default": 2, "lo": 0, "hi": 5, "unit": "1/s"}],
        "unavailable": {"label": "a String variable of tank.shape (cicada signals are real)"}})json";

// A step of 1 at t = 0 into the shaped plant; params is the plant's "params" object, task the
// "task" object (a simulation when empty).
inline std::string ShapedConfig(const std::string& params, const std::string& task = R"({"kind": "simulate"})",
                                const std::string& connections = R"("source.r -> plant.u")",
                                const std::string& extra_simulation = "") {
  return R"({"name": "shaped", "plugin_paths": [")" + kShapedPlugins + R"("],
    "components": {
      "source": {"type": "step", "params": {"initial": 1, "final": 1, "t_step": 0}},
      "target": {"type": "step", "params": {"initial": 0.5, "final": 0.5, "t_step": 0}},
      "plant": {"type": "shaped", "params": )" + params + R"(}},
    "connections": [)" + connections + R"(],
    "simulation": {"t_end": 4, "dt": 0.1, "integrator": "rk4")" + extra_simulation + R"(},
    "task": )" + task + "}";
}

// A CPSO tune of k so that y settles at the target 0.5 (k = 2).
inline const std::string kShapedTune = R"({"kind": "tune", "seed": 3, "max_evaluations": 60,
    "objective": {"metric": "sae", "reference": "target.r", "output": "plant.y"},
    "optimizer": {"type": "cpso", "params": {"swarm_size": 6, "generations": 10}}})";

// A folder holding tank.shape (the given text) and config.json (the given config text).
inline std::string ShapedFolder(const std::string& name, const std::string& config, const std::string& shape = kTankShape) {
  const std::string dir = TempDir(name);
  WriteFile(dir + "/tank.shape", shape);
  WriteFile(dir + "/config.json", config);
  return dir;
}

// The CLI with the shaped plugin on CICADA_PLUGIN_PATH (for commands without a config), in cwd.
inline CommandResult ShapedCli(const std::string& args, const std::string& cwd) {
  const std::string cmd = "cd '" + cwd + "' && CICADA_PLUGIN_PATH=" + kShapedPlugins + " '" + CICADA_CLI + "' " + args + " 2>&1";
  CommandResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

}  // namespace test
