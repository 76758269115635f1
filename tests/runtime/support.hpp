// Shared helpers for the runtime tests.
#pragma once

#include <cstdio>
#include <dlfcn.h>
#include <sys/wait.h>
#include <unistd.h>
#include <memory>
#include <string>

#include "cicada/runtime/experiment.hpp"
#include "cicada/runtime/graph_builder.hpp"
#include "cicada/runtime/graph_instance.hpp"
#include "cicada/runtime/time_series.hpp"

namespace test {

using namespace cicada::runtime;

// A registry with the built-in plugins and the test plugins.
inline PluginRegistry& Registry() {
  static PluginRegistry* r = [] {
    auto* reg = new PluginRegistry();
    reg->LoadFolder(CICADA_PLUGIN_DIR);
    reg->LoadFolder(CICADA_TEST_PLUGIN_DIR);
    return reg;
  }();
  return *r;
}

// Compiles a config given as JSON text (the document is kept alive with the plan).
struct Compiled {
  std::unique_ptr<JsonDocument> doc;
  Plan plan;
};

inline Compiled Compile(const std::string& json_text) {
  Compiled c;
  c.doc = std::make_unique<JsonDocument>(JsonDocument::Parse(json_text, "test.json"));
  c.plan = GraphBuilder(*c.doc, Registry()).Build();
  return c;
}

// The message of the ConfigError that compiling throws ("" if it compiles).
inline std::string CompileError(const std::string& json_text) {
  try {
    Compile(json_text);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

// One simulation of a config given as JSON text, every signal recorded.
struct Ran {
  Compiled c;
  Outcome outcome;
  std::unique_ptr<TimeSeries> ts;
};

inline Ran Simulate(const std::string& cfg) {
  Ran r;
  r.c = Compile(cfg);
  GraphInstance g(r.c.plan);
  r.ts = std::make_unique<TimeSeries>(r.c.plan, r.c.plan.signal_names);
  r.outcome = g.Run(r.ts.get());
  return r;
}

struct CommandResult {
  int status = -1;
  std::string output;  // stdout and stderr together
};

// Runs the cicada CLI with arguments (a shell fragment), capturing output and exit status; in
// `cwd` when given (model files named relative to the working directory).
inline CommandResult Cli(const std::string& args, const std::string& cwd = "") {
  std::string cmd = (cwd.empty() ? std::string() : "cd '" + cwd + "' && ") + "CICADA_PLUGIN_PATH=" + CICADA_TEST_PLUGIN_DIR +
                    " '" + CICADA_CLI + "' " + args + " 2>&1";
  CommandResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

inline std::string TempDir(const std::string& name) {
  std::string d = std::string("/tmp/cicada-test-") + std::to_string(getpid()) + "-" + name;
  std::string cmd = "rm -rf '" + d + "' && mkdir -p '" + d + "'";
  if (std::system(cmd.c_str()) != 0) return "/tmp";
  return d;
}

inline void WriteFile(const std::string& path, const std::string& content) {
  FILE* f = std::fopen(path.c_str(), "wb");
  std::fwrite(content.data(), 1, content.size(), f);
  std::fclose(f);
}

inline bool Exists(const std::string& path) { return access(path.c_str(), F_OK) == 0; }

}  // namespace test
