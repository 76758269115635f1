// Strict input: every malformed config, duplicate key, too-deep nesting, out-of-range number or
// wrongly typed value is a ConfigError (exit 2) that names its key and line, never raw library
// text; and `validate` refuses what `run` would refuse before simulating.
#include <fstream>
#include <sstream>
#include <thread>

#include <doctest/doctest.h>

#include "support.hpp"

using namespace test;

namespace {

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string SourceConfig(const std::string& name) { return std::string(CICADA_SOURCE_DIR) + "/configs/" + name; }

// Text a user must never see: the JSON library's and the standard library's own words.
bool HasLibraryText(const std::string& s) {
  for (const char* raw : {"[json.exception", "json.exception", "stoul", "stod", "stoi", "type must be string",
                          "type must be number", "cannot use", "basic_string"})
    if (s.find(raw) != std::string::npos) return true;
  return false;
}

// The ConfigError LoadExperiment throws for this file ("" when it loads).
struct Refusal {
  bool refused = false;
  std::vector<Diagnostic> diagnostics;
  std::string text;
};
Refusal Load(const std::string& path, RunOptions ro = {}) {
  Refusal r;
  ro.quiet = true;
  try {
    LoadExperiment(path, ro, Registry());
  } catch (const ConfigError& e) {
    r.refused = true;
    r.diagnostics = e.diagnostics();
    r.text = e.what();
  }
  return r;
}

const char* kTune = R"({
  "name": "t",
  "components": {
    "reference": { "type": "sine", "params": { "amplitude": 1.0, "period": 20.0 } },
    "controller": { "type": "pid", "params": { "kp": 0.5, "ki": 0.2, "dt": 1.0 } },
    "plant": { "type": "narx", "params": { "dt": 1.0 } }
  },
  "connections": ["reference.r -> controller.r", "plant.y -> controller.y", "controller.u -> plant.u"],
  "simulation": { "t_end": 20.0, "dt": 1.0 },
  "task": {
    "kind": "tune",
    "objective": { "metric": "sae", "reference": "reference.r", "output": "plant.y" },
    "optimizer": { "type": "pso", "params": { "swarm_size": 4, "generations": 2 } },
    "tunables": { "bounds": { "controller.kp": [0.0, 5.0], "controller.ki": [0.0, 3.0],
                              "controller.kd": [0.0, 2.0], "controller.n": [0.1, 1.9] } },
    "max_evaluations": 8,
    "seed": 1
  }
})";

// A base config with one value replaced (or added) at a JSON pointer, written out indented.
std::string Mutated(const Json& base, const std::string& pointer, const std::string& value_json,
                    const std::string& path) {
  Json j = base;
  j[Json::json_pointer(pointer)] = Json::parse(value_json);
  WriteFile(path, j.dump(2) + "\n");
  return path;
}

struct Case {
  const char* base;     // "tune", "compare" or "fit"
  const char* pointer;  // where the wrong value goes
  const char* value;    // as JSON
  const char* key;      // what the message must name
};

const Case kCases[] = {
    {"tune", "/name", "3", "name"},
    {"tune", "/description", "4", "description"},
    {"tune", "/plugin_paths", "\"x\"", "plugin_paths"},
    {"tune", "/components", "[]", "components"},
    {"tune", "/components/plant/type", "3", "type"},
    {"tune", "/components/plant/params", "3", "params"},
    {"tune", "/components/plant/doc", "3", "components.plant.doc"},
    {"tune", "/connections", "{}", "connections"},
    {"tune", "/connections/0", R"({"from": 3, "to": "controller.r"})", "connections[0].from"},
    {"tune", "/connections/0", R"({"from": "reference.r", "to": []})", "connections[0].to"},
    {"tune", "/simulation", "[]", "simulation"},
    {"tune", "/simulation/t_end", "\"x\"", "simulation.t_end"},
    {"tune", "/simulation/integrator", "3", "simulation.integrator"},
    {"tune", "/simulation/log", "[3]", "simulation.log[0]"},
    {"tune", "/simulation/max_step", "{}", "simulation.max_step"},
    {"tune", "/task/kind", "3", "task.kind"},
    {"tune", "/task/kind", "[]", "task.kind"},
    {"tune", "/task/objective/metric", "3", "task.objective.metric"},
    {"tune", "/task/objective", R"({"signal": 3})", "task.objective.signal"},
    {"tune", "/task/optimizer/type", "3", "task.optimizer.type"},
    {"tune", "/task/optimizer/params", "[]", "params"},
    {"tune", "/task/tunables/only", "\"controller.kp\"", "task.tunables.only"},
    {"tune", "/task/tunables/exclude", "[3]", "task.tunables.exclude[0]"},
    {"tune", "/task/tunables/groups", R"({"controller.kp": 3})", "task.tunables.groups.controller.kp"},
    {"tune", "/task/tunables/groups", "[]", "task.tunables.groups"},
    {"tune", "/task/tunables/bounds", "3", "task.tunables.bounds"},
    {"tune", "/task/max_evaluations", "\"x\"", "task.max_evaluations"},
    {"tune", "/task/divergence_penalty", "[]", "task.divergence_penalty"},
    {"tune", "/task/seed", "\"x\"", "task.seed"},
    {"tune", "/task/threads", "1.5", "task.threads"},
    {"tune", "/task/tracking", "{}", "task.tracking"},
    {"compare", "/task/methods/0/name", "3", "task.methods[0].name"},
    {"compare", "/task/methods/0/optimizer", "3", "optimizer"},
    {"compare", "/task/methods/0/components", "[]", "task.methods[0].components"},
    {"compare", "/task/methods/0/tunables", R"({"only": 3})", "task.tunables.only"},
    {"compare", "/task/runs", "\"x\"", "task.runs"},
    {"compare", "/task/reference", "3", "task.reference"},
    {"compare", "/task/threshold", "\"x\"", "task.threshold"},
    {"compare", "/task/baselines", "3", "baselines"},
    {"fit", "/task/split", "3", "task.split"},
    {"fit", "/task/split/train", "\"x\"", "task.split.train"},
    {"fit", "/task/split/mode", "3", "task.split.mode"},
    {"fit", "/task/split/seed", "\"x\"", "task.split.seed"},
    {"fit", "/task/metric", "3", "task.metric"},
    {"fit", "/task/threads", "\"x\"", "task.threads"},
    {"fit", "/task/inputs", "[3]", "task.inputs[0]"},
    {"fit", "/name", "3", "name"},
};

}  // namespace

TEST_CASE("config errors: every wrongly typed value names its key and line, in no library's words") {
  const std::string dir = TempDir("typed");
  std::map<std::string, Json> bases;
  bases["tune"] = Json::parse(kTune);
  bases["compare"] = Json::parse(Read(SourceConfig("compare_narx_pid_pso_vs_nlopt.json")));
  WriteFile(dir + "/d.csv", [] {
    std::string csv = "a,b,y\n";
    for (int i = 0; i < 40; ++i) csv += std::to_string(i) + "," + std::to_string(i % 7) + "," + std::to_string(2 * i) + "\n";
    return csv;
  }());
  bases["fit"] = Json::parse(R"({"name": "f", "task": {"kind": "fit", "data": "d.csv", "inputs": ["a", "b"],
      "outputs": ["y"], "s_range": [4, 6], "split": {"train": 0.5, "validation": 0.25, "seed": 1}}})");
  // The bases themselves load.
  for (auto& [name, base] : bases) {
    WriteFile(dir + "/" + name + ".json", base.dump(2));
    Refusal r = Load(dir + "/" + name + ".json");
    REQUIRE_MESSAGE(!r.refused, name << ": " << r.text);
  }
  int n = 0;
  for (const Case& c : kCases) {
    const std::string path = Mutated(bases[c.base], c.pointer, c.value, dir + "/case" + std::to_string(++n) + ".json");
    INFO(c.base << " " << c.pointer << " = " << c.value);
    Refusal r = Load(path);
    INFO(r.text);
    REQUIRE(r.refused);
    CHECK_FALSE(HasLibraryText(r.text));
    // Some diagnostic names the key, at a line of the file.
    bool named = false;
    for (const Diagnostic& d : r.diagnostics) named = named || (d.message.find(c.key) != std::string::npos && d.line > 0);
    CHECK(named);
  }
  CHECK(n >= 30);
}

TEST_CASE("config errors: a wrongly typed value exits 2 from validate and run, naming key and line") {
  const std::string dir = TempDir("typedcli");
  const Json base = Json::parse(kTune);
  for (auto [pointer, value, key] : {std::tuple{"/task/kind", "3", "task.kind"},
                                     std::tuple{"/simulation/integrator", "3", "simulation.integrator"},
                                     std::tuple{"/task/tunables/bounds", "3", "task.tunables.bounds"}}) {
    const std::string path = Mutated(base, pointer, value, dir + "/c.json");
    for (const std::string cmd : {"validate", "run"}) {
      CommandResult r = Cli(cmd + " '" + path + "'" + (cmd == "run" ? " --quiet --out '" + dir + "/out'" : ""));
      INFO(cmd << " " << pointer << ": " << r.output);
      CHECK(r.status == 2);
      CHECK(r.output.find(std::string("c.json:")) != std::string::npos);
      CHECK(r.output.find(key) != std::string::npos);
      CHECK_FALSE(HasLibraryText(r.output));
      CHECK_FALSE(Exists(dir + "/out"));
    }
  }
}

TEST_CASE("config errors: --set mistakes are config errors, not library ones") {
  const std::string dir = TempDir("set");
  WriteFile(dir + "/t.json", kTune);
  for (auto [set, says] : {std::pair{"simulation.integrator=3", "simulation.integrator"},
                           std::pair{"name.x=1", "'name.x'"},
                           std::pair{"connections.99999999999999999999=1", "out of range"},
                           std::pair{"connections.first=1", "must be a number"},
                           std::pair{R"(task.tunables.bounds={"controller.kp": [0, 1], "controller.kp": [0, 2]})",
                                     "duplicate key 'controller.kp'"}}) {
    RunOptions ro;
    ro.overrides = {set};
    Refusal r = Load(dir + "/t.json", ro);
    INFO(set << ": " << r.text);
    CHECK(r.refused);
    CHECK(r.text.find(says) != std::string::npos);
    CHECK_FALSE(HasLibraryText(r.text));
  }
}

TEST_CASE("json: a key given twice in one object is refused with both positions") {
  // A duplicated component name silently turned the NARX plant into lag1.
  const std::string text =
      "{\n"
      "  \"components\": {\n"
      "    \"plant\": {\"type\": \"narx\"},\n"
      "    \"plant\": {\"type\": \"lag1\", \"params\": {\"tau\": 1, \"tau\": 2}}\n"
      "  }\n"
      "}\n";
  try {
    JsonDocument::Parse(text, "dup.json");
    FAIL("accepted");
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    INFO(what);
    REQUIRE(e.diagnostics().size() == 2);
    CHECK(what.find("dup.json:4:5: duplicate key 'plant' in components (first at dup.json:3:5)") != std::string::npos);
    CHECK(what.find("dup.json:4:52: duplicate key 'tau' in components.plant.params (first at dup.json:4:42)") !=
          std::string::npos);
  }
  // The same key in different objects is no duplicate.
  CHECK_NOTHROW(JsonDocument::Parse(R"({"a": {"x": 1}, "b": {"x": 2}, "x": [{"x": 1}, {"x": 2}]})", "ok.json"));
}

TEST_CASE("json: a duplicated component exits 2 from validate and run") {
  const std::string dir = TempDir("dupcli");
  std::string cfg = kTune;
  cfg.replace(cfg.find("\"plant\": { \"type\": \"narx\""), 0, "\"plant\": { \"type\": \"lag1\" },\n    ");
  WriteFile(dir + "/d.json", cfg);
  for (const std::string cmd : {"validate", "run"}) {
    CommandResult r = Cli(cmd + " '" + dir + "/d.json'" + (cmd == "run" ? " --quiet --out '" + dir + "/out'" : ""));
    INFO(r.output);
    CHECK(r.status == 2);
    CHECK(r.output.find("d.json:7:5: duplicate key 'plant' in components (first at " + dir + "/d.json:6:5)") !=
          std::string::npos);
  }
  CHECK_FALSE(Exists(dir + "/out"));
}

TEST_CASE("json: nesting beyond the depth limit is refused at the bracket, 100k levels included") {
  // 100k nested '[' crashed the recursive scanner (after 54 s); now one pass stops at level 257.
  try {
    JsonDocument::Parse(std::string(100000, '['), "deep.json");
    FAIL("accepted");
  } catch (const ConfigError& e) {
    REQUIRE(e.diagnostics().size() == 1);
    const Diagnostic& d = e.diagnostics()[0];
    CHECK(d.line == 1);
    CHECK(d.column == JsonDocument::kMaxDepth + 1);
    CHECK(d.message.find("deeper than 256 levels") != std::string::npos);
  }
  // Objects count as levels too, and the position follows the lines.
  std::string objects;
  for (int i = 0; i < 300; ++i) objects += "{\"k\":\n";
  try {
    JsonDocument::Parse(objects, "deep_objects.json");
    FAIL("accepted");
  } catch (const ConfigError& e) {
    CHECK(e.diagnostics()[0].line == JsonDocument::kMaxDepth + 1);
    CHECK(e.diagnostics()[0].column == 1);
  }
  // The limit itself is allowed.
  const int n = JsonDocument::kMaxDepth;
  JsonDocument ok = JsonDocument::Parse(std::string(n, '[') + "7" + std::string(n, ']'), "ok.json");
  std::string pointer;
  for (int i = 0; i < n; ++i) pointer += "/0";
  CHECK(ok.root()[Json::json_pointer(pointer)] == 7);
  CHECK(ok.At(pointer, "").column == n + 1);
}

TEST_CASE("json: a number beyond a double's range gives file:line:col") {
  for (const char* number : {"1e999", "-1e999", "2e308"}) {
    try {
      JsonDocument::Parse(std::string("{\n  \"simulation\": {\"t_end\": ") + number + "}\n}", "big.json");
      FAIL("accepted");
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      INFO(what);
      CHECK(what.find(std::string("big.json:2:27: number ") + number + " is out of range") != std::string::npos);
      CHECK_FALSE(HasLibraryText(what));
    }
  }
  const std::string dir = TempDir("bignum");
  WriteFile(dir + "/b.json", std::string(kTune).replace(std::string(kTune).find("20.0, \"dt\""), 4, "1e999"));
  CommandResult r = Cli("validate '" + dir + "/b.json'");
  CHECK(r.status == 2);  // was 1, with the library's message
  CHECK(r.output.find("b.json:9:") != std::string::npos);
}

TEST_CASE("json: positions are found for keys with escapes, in arrays and after a byte order mark") {
  const std::string text = "\xEF\xBB\xBF{\n  \"a/b\": {\"q\\\"x\": [1,\n    {\"deep\": true}]},\n  \"t~\": 5\n}";
  JsonDocument d = JsonDocument::Parse(text, "p.json");
  CHECK(d.root()["a/b"]["q\"x"][1]["deep"] == true);
  auto at = [&](const std::string& p) {
    Diagnostic g = d.At(p, "");
    return std::to_string(g.line) + ":" + std::to_string(g.column);
  };
  CHECK(at("") == "1:1");
  CHECK(at("/a~1b") == "2:10");
  CHECK(at("/a~1b/q\"x/0") == "2:20");
  CHECK(at("/a~1b/q\"x/1/deep") == "3:14");
  CHECK(at("/t~0") == "4:9");
  CHECK(at("/a~1b/q\"x/7") == "2:19");  // no such element: its array
  CHECK(at("/nothing/here") == "1:1");
}

// ---- validate refuses what run would refuse before simulating ----

namespace {

// validate and run of the same config: both exit 2 with a message holding every `says`, and run
// writes nothing.
void BothRefuse(const std::string& dir, const std::string& config, const std::vector<std::string>& says) {
  for (const std::string cmd : {"validate", "run"}) {
    const std::string args = cmd + " '" + config + "'" + (cmd == "run" ? " --quiet --out '" + dir + "/out'" : "");
    CommandResult r = Cli(args);
    INFO(args << "\n" << r.output);
    CHECK(r.status == 2);
    for (auto& s : says) CHECK(r.output.find(s) != std::string::npos);
    CHECK_FALSE(HasLibraryText(r.output));
  }
  CHECK_FALSE(Exists(dir + "/out"));
}

const char* kRbfModel = R"({"format": "cicada.rbf", "version": 1, "activation": "thin_plate_log1p", "fuzzy_sets": 4,
  "outputs": 1, "input_min": [0, 0], "input_max": [1, 1], "centres": [[0.5, 0.5]], "weights": [[1.0]]})";

}  // namespace

TEST_CASE("validate: --seed -1 is refused as task.seed -1 is, instead of wrapping to 2^64 - 1") {
  const std::string dir = TempDir("seed");
  WriteFile(dir + "/t.json", kTune);
  CommandResult r = Cli("run '" + dir + "/t.json' --seed -1 --quiet --out '" + dir + "/out'");
  INFO(r.output);
  CHECK(r.status == 2);
  CHECK(r.output.find("--seed") != std::string::npos);
  CHECK(r.output.find("--seed = -1 is out of range: it must be from 0 to 18446744073709551615") != std::string::npos);
  CHECK_FALSE(Exists(dir + "/out"));
  WriteFile(dir + "/s.json", std::string(kTune).replace(std::string(kTune).find("\"seed\": 1"), 9, "\"seed\": -1"));
  BothRefuse(dir, dir + "/s.json", {"task.seed = -1 is out of range: it must be from 0 to 18446744073709551615"});
  // The largest seed still runs.
  r = Cli("run '" + dir + "/t.json' --seed 18446744073709551615 --quiet --out '" + dir + "/big'");
  CHECK_MESSAGE(r.status == 0, r.output);
  CHECK(Json::parse(Read(dir + "/big/config.resolved.json"))["task"]["seed"] == 18446744073709551615ull);
}

TEST_CASE("validate: a negative budget, penalty or max_step is refused by validate and run") {
  const std::string dir = TempDir("negative");
  const Json base = Json::parse(kTune);
  BothRefuse(dir, Mutated(base, "/task/max_evaluations", "-5", dir + "/m.json"), {"m.json:", "task.max_evaluations = -5 is out of range: it must be from 0"});
  BothRefuse(dir, Mutated(base, "/task/divergence_penalty", "-1", dir + "/p.json"), {"p.json:", "task.divergence_penalty must not be negative"});
  BothRefuse(dir, Mutated(base, "/simulation/max_step", "-0.1", dir + "/s.json"), {"s.json:", "simulation.max_step must not be negative"});
}

TEST_CASE("validate: integer tunable bounds that hold no whole number name the tunable") {
  const std::string dir = TempDir("intbounds");
  Json cfg = Json::parse(Read(SourceConfig("quadrotor_mpc_pid_spiral_tune_cpso.json")));
  cfg["task"]["tunables"]["bounds"]["ctrl.Np"] = Json::array({2.2, 2.8});
  WriteFile(dir + "/i.json", cfg.dump(2));
  // Was: validate ok, then run exit 1 "dimension 11 is integer but its bounds contain no whole number".
  BothRefuse(dir, dir + "/i.json", {"i.json:", "tunable 'ctrl.Np' takes whole numbers, but its bounds [2.2, 2.8] hold none"});
}

TEST_CASE("validate: model files that are missing, broken, mis-sized or never named are refused, naming the component") {
  const std::string dir = TempDir("modelfiles");
  auto config = [&](const std::string& name, const std::string& type, const std::string& params) {
    WriteFile(dir + "/" + name,
              "{\"components\": {\"s\": {\"type\": \"step\"},\n  \"m\": {\"type\": \"" + type + "\", \"params\": {" + params +
                  "}}},\n \"connections\": [\"s.r -> m.x\"" + (type == "asfm_model" ? ", \"s.r -> m.target\"" : "") +
                  "], \"simulation\": {\"t_end\": 1, \"dt\": 1}}");
    return dir + "/" + name;
  };
  WriteFile(dir + "/two_inputs.json", kRbfModel);
  WriteFile(dir + "/broken.json", std::string(kRbfModel).substr(0, 40));
  WriteFile(dir + "/typed.json", Json::parse(kRbfModel).dump().replace(Json::parse(kRbfModel).dump().find("\"outputs\":1"), 11, "\"outputs\":\"x\""));
  const std::string m = "component 'm' (rbf_model) refuses its parameters: parameter 'file'";
  BothRefuse(dir, config("unnamed.json", "rbf_model", ""), {"unnamed.json:2:", m + " is empty: name a model.json"});
  BothRefuse(dir, config("missing.json", "rbf_model", "\"file\": \"" + dir + "/none.json\""),
             {"missing.json:2:", "component 'm' (rbf_model): parameter 'file': no file " + dir + "/none.json"});
  BothRefuse(dir, config("broken_cfg.json", "rbf_model", "\"file\": \"" + dir + "/broken.json\""),
             {"broken_cfg.json:2:", m, "broken.json", "not a valid RBF model"});
  BothRefuse(dir, config("typed_cfg.json", "rbf_model", "\"file\": \"" + dir + "/typed.json\""),
             {m, "typed.json", "outputs must be a whole number"});
  BothRefuse(dir, config("sized.json", "rbf_model", "\"file\": \"" + dir + "/two_inputs.json\""),
             {m, "two_inputs.json", "the network has 2 inputs and 1 outputs; the parameters inputs and outputs say 1 and 1"});
  // ASFM's optional initial model: its size was never checked; the run failed inside the numerics.
  BothRefuse(dir, config("asfm.json", "asfm_model", "\"initial_model\": \"" + dir + "/two_inputs.json\""),
             {"component 'm' (asfm_model) refuses its parameters: parameter 'initial_model'", "the network has 2 inputs"});
}

TEST_CASE("validate: an optimizer's own parameter checks are made by validate") {
  const std::string dir = TempDir("optcheck");
  Json cfg = Json::parse(kTune);
  cfg["task"]["optimizer"] = Json::parse(R"({"type": "ga", "params": {"population_size": 10, "elite_count": 10}})");
  WriteFile(dir + "/g.json", cfg.dump(2));
  BothRefuse(dir, dir + "/g.json", {"g.json:", "optimizer 'ga' refuses its parameters", "elite_count"});
}

TEST_CASE("validate: --threads and task.threads beyond the hardware are capped with a warning") {
  const unsigned cores = std::thread::hardware_concurrency();
  if (cores == 0) return;  // unknown: nothing to cap at
  const std::string dir = TempDir("threads");
  WriteFile(dir + "/t.json", kTune);
  CommandResult r = Cli("run '" + dir + "/t.json' --threads 10000 --quiet --out '" + dir + "/out'");
  REQUIRE_MESSAGE(r.status == 0, r.output);
  CHECK(r.output.find("warning: --threads = 10000, but this machine runs " + std::to_string(cores) + " threads at once: using " +
                      std::to_string(cores)) != std::string::npos);
  CHECK(Json::parse(Read(dir + "/out/config.resolved.json"))["task"]["threads"] == cores);
  WriteFile(dir + "/many.json", std::string(kTune).replace(std::string(kTune).find("\"seed\": 1"), 9, "\"seed\": 1, \"threads\": 10000"));
  r = Cli("validate '" + dir + "/many.json'");
  CHECK(r.status == 0);
  CHECK(r.output.find("warning: task.threads = 10000") != std::string::npos);
}

TEST_CASE("cli: malformed --params of simulate-plant gives a position, not the library's text") {
  const std::string dir = TempDir("params");
  WriteFile(dir + "/u.csv", "t,u\n0,1\n1,1\n2,1\n");
  for (const char* params : {"{\"a1\": }", "{\"a1\": 0.1, \"a1\": 0.2}"}) {
    CommandResult r = Cli("simulate-plant narx --input '" + dir + "/u.csv' --out '" + dir + "/y.csv' --params '" + params + "'");
    INFO(r.output);
    CHECK(r.status == 2);
    CHECK(r.output.find("--params:1:") != std::string::npos);
    CHECK_FALSE(HasLibraryText(r.output));
  }
  // A value of the wrong type that no check names yet still shows no library text.
  CommandResult r = Cli("simulate-plant narx --input '" + dir + "/u.csv' --out '" + dir + "/y.csv' --params '{\"dt\": \"x\"}'");
  CHECK(r.status == 2);
  CHECK_FALSE(HasLibraryText(r.output));
}
