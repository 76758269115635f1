// Issue 22, class 11: one mistake, one message, in plain words. A folder given where a file is
// expected says "is a folder"; a plugin's message is cut to a sane length, marked as cut, and its
// control bytes are escaped before they reach the terminal.
#include <doctest/doctest.h>

#include "child.hpp"
#include "cicada/runtime/message_text.hpp"
#include "support.hpp"

using namespace test;

namespace {

std::string Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return std::to_string(n);
}

}  // namespace

TEST_CASE("one message: a mistake that used to cascade gives one line") {
  const std::string dir = TempDir("cascades");
  WriteFile(dir + "/d.csv", "t,a,b\n0,1,2\n1,2,3\n");
  Json nmpc = Json::parse(ReadText(std::string(CICADA_SOURCE_DIR) + "/configs/nmpc_narx_offline.json"));
  nmpc["components"]["ctrl"]["models"]["m0"]["type"] = "rbf_modle";
  Json lag = Json::parse(R"({"components": {"s": {"type": "step"}, "lag1": {"type": "test_lag"}},
     "connections": ["s.r -> lag1.u"], "simulation": {"t_end": 2, "dt": 1},
     "task": {"kind": "compare", "objective": {"signal": "lag1.y"}, "max_evaluations": 4, "runs": 2,
       "tunables": {"exclude": ["lag1.a"]},
       "methods": [{"name": "a", "optimizer": {"type": "pso"}, "components": {"lag1": {"type": "test_lag", "params": {"a": 0.3}}}},
                   {"name": "b", "optimizer": {"type": "pso"}}]}})");
  struct Case {
    const char* name;
    std::string config;
    const char* says;
  };
  const Case cases[] = {
      // Was also: unknown signal 'ctrl.m0.rmse', unknown signal 'ctrl.m0.centres' (the logged slot signals).
      {"model_slot", nmpc.dump(1), "unknown model type 'rbf_modle' for slot 'm0' of component 'ctrl'"},
      // Was also: input plant.u is not connected.
      {"table_source", R"({"components": {"src": {"type": "table_source", "params": {"file": ")" + dir +
                           R"(/d.csv", "columns": "a,b", "n_columns": 2}}, "plant": {"type": "test_lag"}},
         "connections": ["src.y -> plant.u"], "simulation": {"t_end": 1, "dt": 1}})",
       "size mismatch: src.y has 2 element(s), plant.u takes 1"},
      // Was also: "method 'a': nothing to tune ..." at the same place (its graph only overrides lag1).
      {"lag1_without_tunables", lag.dump(1), "nothing to tune: no component declares a tunable parameter"},
  };
  for (const Case& c : cases) {
    INFO(c.name);
    const std::string path = dir + "/" + c.name + ".json";
    WriteFile(path, c.config);
    const CommandResult r = Cli("validate '" + path + "'", CICADA_SOURCE_DIR);
    INFO(r.output);
    CHECK(r.status == 2);
    CHECK(r.output.find(c.says) != std::string::npos);
    CHECK(Count(r.output, "\n") == "1");
  }
}

TEST_CASE("one message: a folder given as a file says it is a folder, whichever reader takes it") {
  const std::string dir = TempDir("folder-as-file");
  const std::string folder = dir + "/data";
  REQUIRE(std::system(("mkdir -p '" + folder + "'").c_str()) == 0);
  struct Case {
    const char* name;
    std::string config;
    const char* says;
  };
  const std::string sim = R"("simulation": {"t_end": 1, "dt": 1})";
  const Case cases[] = {
      {"rbf_model", R"({"components": {"s": {"type": "step"}, "m": {"type": "rbf_model", "params": {"file": ")" + folder +
                        R"("}}}, "connections": ["s.r -> m.x"], )" + sim + "}",
       ": is a folder, not a file"},
      {"data_fit", R"({"components": {"s": {"type": "step"}, "f": {"type": "data_fit", "params": {"file": ")" + folder +
                       R"("}}}, "connections": ["s.r -> f.y"], )" + sim + "}",
       ": is a folder, not a file"},
      {"table_source", R"({"components": {"t": {"type": "table_source", "params": {"file": ")" + folder + R"("}}}, )" +
                           sim + "}",
       ": is a folder, not a file"},
      {"fit", R"({"task": {"kind": "fit", "data": ")" + folder + R"(", "inputs": ["a"], "outputs": ["y"]}})",
       ": is a folder, not a file"},
  };
  for (const Case& c : cases) {
    INFO(c.name);
    const std::string path = dir + "/" + c.name + ".json";
    WriteFile(path, c.config);
    const CommandResult r = Cli("validate '" + path + "'");
    INFO(r.output);
    CHECK(r.status == 2);
    CHECK(r.output.find(c.says) != std::string::npos);
    for (const char* wrong : {"no such", "empty file", "malformed", "cannot read"}) CHECK(r.output.find(wrong) == std::string::npos);
  }
  // The config itself (Python's cicada.run takes any path; it said "malformed JSON").
  RunOptions ro;
  std::string m;
  try {
    LoadExperiment(folder, ro, Registry());
  } catch (const ConfigError& e) {
    m = e.what();
  }
  CHECK(m == folder + ": is a folder, not a file");
}

TEST_CASE("one message: a plugin's message is cut to a sane length and its control bytes are escaped") {
  const std::string dir = TempDir("plugin-message");
  struct Case {
    const char* name;
    std::string refuse_with;  // JSON string content
    const char* says;
  };
  const Case cases[] = {
      {"long", std::string(5000, 'x'), " ... [cut: 3000 more characters]"},
      {"terminal", "\\u001b[2J\\rcleared\\nsecond line\\u0007", "\\x1b[2J\\rcleared\\nsecond line\\x07"},
      {"plain", "a refusal in plain words", "a refusal in plain words"},
  };
  for (const Case& c : cases) {
    INFO(c.name);
    const std::string path = dir + "/" + c.name + ".json";
    WriteFile(path, R"({"components": {"s": {"type": "step"}, "p": {"type": "test_lag", "params": {"refuse_with": ")" +
                        c.refuse_with + R"("}}}, "connections": ["s.r -> p.u"], "simulation": {"t_end": 1, "dt": 1}})");
    const CommandResult r = Cli("validate '" + path + "'");
    INFO(r.output);
    CHECK(r.status == 2);
    CHECK(r.output.find(c.says) != std::string::npos);
    CHECK(r.output.size() < kMessageLimit + 400);
    for (char ch : r.output) CHECK_MESSAGE((static_cast<unsigned char>(ch) >= 0x20 || ch == '\n'), "raw control byte");
    CHECK(Count(r.output, "\n") == "1");  // one mistake, one line
  }
  CHECK(PluginMessage(std::string(kMessageLimit, 'y').c_str()) == std::string(kMessageLimit, 'y'));
  CHECK(TerminalText("a\tb\nc\x1b") == "a\tb\nc\\x1b");
}

TEST_CASE("one message: a 10 MB plugin message is cut where the run takes it, so the outcome holds 2000 characters") {
  // The cut applied when printing (TerminalText) left the run holding the whole text: per failed
  // step in rhs_message_, per candidate in its outcome and the failed-candidate list.
  const int kBytes = 10'000'000;
  const std::string pad = ", \"message_bytes\": " + std::to_string(kBytes);
  struct Case {
    const char* path;  // where graph_instance takes the message
    std::string config;
    Outcome::Reason reason;
    const char* says;
    size_t text;  // the plugin's text before the padding
  };
  const Case cases[] = {
      {"an output op's error in the loop",
       R"({"components": {"f": {"type": "test_faulty", "params": {"mode": "error", "at": 0.5)" + pad +
           R"(}}}, "simulation": {"t_end": 1, "dt": 0.5}})",
       Outcome::Failed, "sensor exploded", 15},
      {"an error inside the integrator's right-hand side",
       R"({"components": {"f": {"type": "test_faulty", "params": {"mode": "error", "at": 0.5)" + pad +
           R"(}}, "p": {"type": "test_nan_plant", "params": {"states": 1}}}, "connections": ["f.y -> p.u"],
           "simulation": {"t_end": 1, "dt": 0.5}})",
       Outcome::Failed, "sensor exploded", 15},
      {"a discard at init",
       R"({"components": {"f": {"type": "test_faulty", "params": {"mode": "reject", "level": 1)" + pad +
           R"(}}}, "simulation": {"t_end": 1, "dt": 0.5}})",
       Outcome::Diverged, "level > 0 is not allowed", 24},
  };
  for (const Case& c : cases) {
    INFO(c.path);
    Ran r = Simulate(c.config);
    CHECK(r.outcome.reason == c.reason);
    CHECK(r.outcome.message.find(c.says) != std::string::npos);
    CHECK(r.outcome.message.size() < kMessageLimit + 200);
    const std::string more = "[cut: " + std::to_string(c.text + kBytes - kMessageLimit) + " more characters]";
    CHECK(r.outcome.message.find(more) != std::string::npos);
  }
}
