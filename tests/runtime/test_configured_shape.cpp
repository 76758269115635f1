// Components shaped by their configuration (ABI 1.5, block.h configured_descriptor): the `shaped`
// test plant takes its ports, states and parameters from the .shape file it opens, and works
// wherever a block works: wiring, parameters, tunables, the resolved config, describe, simulate-plant.
#include <cmath>
#include <fstream>
#include <sstream>

#include <doctest/doctest.h>

#include "cicada/runtime/configured_shape.hpp"
#include "cicada/runtime/simulate_plant.hpp"
#include "shaped_fixture.hpp"

using namespace test;

namespace {

bool Has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A config compiled as if read from dir/config.json (its relative files resolve there).
Compiled CompileIn(const std::string& dir, const std::string& text) {
  Compiled c;
  c.doc = std::make_unique<JsonDocument>(JsonDocument::Parse(text, dir + "/config.json"));
  c.plan = GraphBuilder(*c.doc, ShapedRegistry()).Build();
  return c;
}

std::string CompileErrorIn(const std::string& dir, const std::string& text) {
  try {
    CompileIn(dir, text);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

const PlannedBlock& Block(const Plan& p, const std::string& name) {
  for (const PlannedBlock& b : p.blocks)
    if (b.name == name) return b;
  throw std::runtime_error("no block " + name);
}

}  // namespace

TEST_CASE("configured shape: ports, units, states and feedthrough come from the file, wired by name") {
  struct Case {
    const char* name;
    std::string shape;
    std::string connections;
    int nu, ny, nx;
    bool feedthrough;
  };
  const std::string two = R"({"inputs": [{"name": "a"}, {"name": "u", "unit": "K"}],
      "outputs": [{"name": "y", "depends_on": ["a"]}, {"name": "z"}], "states": 2,
      "parameters": [{"name": "k", "default": 2, "lo": 0, "hi": 5}]})";
  const Case cases[] = {
      {"the tank", kTankShape, R"("source.r -> plant.u")", 1, 1, 1, false},
      {"two inputs, the first read directly", two, R"("source.r -> plant.u", "target.r -> plant.a")", 2, 2, 2, true},
  };
  for (const Case& c : cases) {
    CAPTURE(c.name);
    // A folder per case: the registry keeps one shape per file path (the same static parameters).
    const std::string dir = ShapedFolder(std::string("shape-ports-") + std::to_string(c.nu), "", c.shape);
    Compiled k = CompileIn(dir, ShapedConfig(R"({"file": "tank.shape"})", R"({"kind": "simulate"})", c.connections));
    const PlannedBlock& b = Block(k.plan, "plant");
    CHECK(b.nu == c.nu);
    CHECK(b.ny == c.ny);
    CHECK(b.nx == c.nx);
    CHECK(b.feedthrough == c.feedthrough);
    REQUIRE(k.plan.signals.count("plant.y"));
    CHECK(b.descriptor->inputs.back().unit == "K");
    // u is wired from the source by its name: the source's signal lands in u's slot.
    bool from_source = false;
    for (const InputCopy& in : b.inputs)
      from_source = from_source || (in.dst == c.nu - 1 && in.src == k.plan.signals.at("source.r").offset);
    CHECK(from_source);
  }
}

TEST_CASE("configured shape: the plant flies: y(t) = (1 - exp(-k t)) / k for a unit step") {
  const std::string dir = ShapedFolder("shape-fly", "");
  for (double k : {2.0, 0.5}) {
    CAPTURE(k);
    Compiled c = CompileIn(dir, ShapedConfig(R"({"file": "tank.shape", "k": )" + Json(k).dump() + "}"));
    GraphInstance g(c.plan);
    TimeSeries ts(c.plan, c.plan.signal_names);
    REQUIRE(g.Run(&ts).reason == Outcome::Completed);
    const auto& col = ts.Column("plant.y");
    CHECK(col.back() == doctest::Approx((1 - std::exp(-k * 4)) / k).epsilon(1e-6));
  }
}

TEST_CASE("configured shape: a name that is not a port gets the nearest port or the plugin's reason") {
  struct Case {
    const char* connections;
    const char* log;
    const char* message;
  };
  const Case cases[] = {
      {R"("source.r -> plant.uu")", "", "component 'plant' (shaped) has no input 'uu' (did you mean 'u'?)"},
      {R"("source.r -> plant.u", "plant.label -> target.r")", "",
       "component 'plant' (shaped) has no output 'label': 'label' is a String variable of tank.shape (cicada signals are real)"},
      {R"("source.r -> plant.label")", "",
       "component 'plant' (shaped) has no input 'label': 'label' is a String variable of tank.shape"},
      {R"("source.r -> plant.u")", R"(, "log": ["plant.label"])",
       "unknown signal 'plant.label': 'label' is a String variable of tank.shape"},
      {R"("source.r -> plant.u")", R"(, "log": ["plant.yy"])", "unknown signal 'plant.yy' (did you mean 'plant.y'?)"},
  };
  const std::string dir = ShapedFolder("shape-ports-bad", "");
  for (const Case& c : cases) {
    CAPTURE(c.connections);
    CAPTURE(c.log);
    const std::string e = CompileErrorIn(dir, ShapedConfig(R"({"file": "tank.shape"})", R"({"kind": "simulate"})", c.connections, c.log));
    CHECK_MESSAGE(Has(e, c.message), e);
  }
}

TEST_CASE("configured shape: parameters are checked against the file's declarations") {
  struct Case {
    const char* params;
    double k;             // the resolved value, when it compiles
    const char* message;  // else a part of the error
  };
  const Case cases[] = {
      {R"({"file": "tank.shape"})", 2.0, ""},              // the file's default
      {R"({"file": "tank.shape", "k": 3.5})", 3.5, ""},    // set from JSON
      {R"({"file": "tank.shape", "kk": 1})", 0, "unknown parameter 'kk' of component type 'shaped' (did you mean 'k'?)"},
      {R"({"file": "tank.shape", "k": 7})", 0, "parameter 'k' = 7 is outside its bounds [0.0, 5.0]"},
      {R"({"file": "tank.shape", "k": "fast"})", 0, "parameter 'k' must be a number"},
  };
  const std::string dir = ShapedFolder("shape-params", "");
  for (const Case& c : cases) {
    CAPTURE(c.params);
    const std::string text = ShapedConfig(c.params);
    if (*c.message) {
      const std::string e = CompileErrorIn(dir, text);
      CHECK_MESSAGE(Has(e, c.message), e);
      CHECK(Has(e, "config.json:"));  // located in the config
    } else {
      Compiled k = CompileIn(dir, text);
      CHECK(Block(k.plan, "plant").params["k"].get<double>() == c.k);
    }
  }
}

TEST_CASE("configured shape: one probe per component and static parameters, none for ordinary components") {
  const std::string dir = ShapedFolder("shape-probes", "");
  const int before = ShapedRegistry().probes_made();
  CompileIn(dir, ShapedConfig(R"({"file": "tank.shape", "k": 1})"));
  CHECK(ShapedRegistry().probes_made() == before + 1);
  CompileIn(dir, ShapedConfig(R"({"file": "tank.shape", "k": 3})"));  // k is not static: the same shape
  CHECK(ShapedRegistry().probes_made() == before + 1);
  CompileIn(dir, ShapedConfig(R"({"file": "tank.shape", "group": "fmu"})"));  // another static set
  CHECK(ShapedRegistry().probes_made() == before + 2);
  // An ordinary graph makes none.
  const std::string ordinary = R"({"components": {"s": {"type": "step"}, "p": {"type": "lag1", "params": {}}},
      "connections": ["s.r -> p.u"], "simulation": {"t_end": 1, "dt": 0.1}})";
  CompileIn(dir, ordinary);
  CHECK(ShapedRegistry().probes_made() == before + 2);
}

TEST_CASE("configured shape: the file is resolved against the config's folder, and a refusal exits 2 writing nothing") {
  struct Case {
    const char* name;
    std::string shape;
    const char* file;
    std::string message;  // "" = runs
  };
  const std::string dir = TempDir("shape-cli");
  const Case cases[] = {
      {"relative to the config", kTankShape, "tank.shape", ""},
      {"a missing file", kTankShape, "missing.shape",
       "component 'plant' (shaped): parameter 'file': no file " + dir + "/missing.shape (relative to the config's folder)"},
      {"a file the plugin refuses", "[1, 2", "tank.shape",
       "component 'plant' (shaped) refused its parameters: " + dir + "/tank.shape is not a JSON object"},
  };
  for (const Case& c : cases) {
    CAPTURE(c.name);
    WriteFile(dir + "/tank.shape", c.shape);
    WriteFile(dir + "/config.json", ShapedConfig(std::string(R"({"file": ")") + c.file + R"("})"));
    std::system(("rm -rf '" + dir + "/out'").c_str());
    const CommandResult r = Cli("run '" + dir + "/config.json' --out '" + dir + "/out' --quiet", "/");  // cwd elsewhere
    if (c.message.empty()) {
      REQUIRE_MESSAGE(r.status == 0, r.output);
      const Json resolved = Json::parse(Read(dir + "/out/config.resolved.json"));
      CHECK(resolved["components"]["plant"]["params"]["file"] == dir + "/tank.shape");
      CHECK(resolved["components"]["plant"]["params"]["k"] == 2.0);
    } else {
      CHECK(r.status == 2);
      CHECK_MESSAGE(Has(r.output, c.message), r.output);
      CHECK(!Exists(dir + "/out"));
    }
  }
}

TEST_CASE("configured shape: the resolved config lists k as a tunable, in the group the plugin declares") {
  const std::string dir = ShapedFolder("shape-resolved", "");
  Compiled c = CompileIn(dir, ShapedConfig(R"({"file": "tank.shape", "group": "plant_params"})", kShapedTune));
  REQUIRE(c.plan.tunables.size() == 1);
  CHECK(c.plan.tunables[0].name == "plant.k");
  CHECK(c.plan.tunables[0].lo == 0.0);
  CHECK(c.plan.tunables[0].hi == 5.0);
  CHECK(c.plan.tunables[0].group_name == "plant_params");
  const Json& listed = c.plan.resolved["tunables_resolved"];
  REQUIRE(listed.size() == 1);
  CHECK(listed[0]["name"] == "plant.k");
}

TEST_CASE("cli: describe FILE prints the configured descriptor of the component that opens it") {
  const std::string dir = ShapedFolder("shape-describe", "");
  const CommandResult r = ShapedCli("describe tank.shape", dir);
  REQUIRE_MESSAGE(r.status == 0, r.output);
  const Json d = Json::parse(r.output);
  CHECK(d["name"] == "shaped");
  CHECK(d["inputs"][0]["name"] == "u");
  CHECK(d["inputs"][0]["unit"] == "K");
  CHECK(d["parameters"][2]["name"] == "k");
  CHECK(d["unavailable_ports"].contains("label"));
  SUBCASE("a missing file: exit 2, naming the path tried") {
    const CommandResult m = ShapedCli("describe other.shape", dir);
    CHECK(m.status == 2);
    CHECK_MESSAGE(Has(m.output, "no file " + dir + "/other.shape (relative to the working directory)"), m.output);
  }
  SUBCASE("a file the plugin refuses: its message, exit 2") {
    WriteFile(dir + "/bad.shape", "not json");
    const CommandResult m = ShapedCli("describe bad.shape", dir);
    CHECK(m.status == 2);
    CHECK_MESSAGE(Has(m.output, "bad.shape is not a JSON object"), m.output);
  }
  SUBCASE("a name stays a name") {
    const CommandResult m = ShapedCli("describe shaped", dir);
    REQUIRE(m.status == 0);
    CHECK(Json::parse(m.output)["shape"] == "configured");
  }
}

TEST_CASE("simulate-plant: a shaped plant from its file, its outputs named as the file names them") {
  const std::string dir = ShapedFolder("shape-simp", "");
  WriteFile(dir + "/u.csv", "t,u\n0,1\n1,1\n2,1\n");
  SUBCASE("through the runtime") {
    SimulatePlantOptions o;
    o.plant = "shaped";
    o.input_csv = dir + "/u.csv";
    o.output_csv = dir + "/y.csv";
    o.params = Json{{"file", dir + "/tank.shape"}, {"k", 1.0}};
    o.dt = 0.5;
    o.integrator = "cvode";
    REQUIRE(SimulatePlant(ShapedRegistry(), o) == "completed");
    std::istringstream csv(Read(o.output_csv));
    std::string header, row;
    std::getline(csv, header);
    CHECK(Has(header, "plant.y"));
    while (std::getline(csv, row)) {
      const double t = std::stod(row.substr(0, row.find(','))), y = std::stod(row.substr(row.find(',') + 1));
      CHECK(y == doctest::Approx(1 - std::exp(-t)).epsilon(1e-4));
    }
  }
  SUBCASE("through the CLI, the file relative to the working directory") {
    const CommandResult r = ShapedCli(R"(simulate-plant shaped --params '{"file": "tank.shape"}' --input u.csv --out y.csv --dt 0.5)", dir);
    REQUIRE_MESSAGE(r.status == 0, r.output);
    CHECK(Has(Read(dir + "/y.csv"), "plant.y"));
    const CommandResult bad = ShapedCli(R"(simulate-plant shaped --params '{"file": "nope.shape"}' --input u.csv --out z.csv)", dir);
    CHECK(bad.status == 2);
    CHECK_MESSAGE(Has(bad.output, "no file " + dir + "/nope.shape"), bad.output);
    CHECK(!Exists(dir + "/z.csv"));
  }
}

TEST_CASE("configured shape: one_instance_per_process runs a two-thread tune on one thread, with a note") {
  std::string shape = kTankShape;
  shape.insert(shape.rfind('}'), R"(, "one_instance_per_process": true)");
  const std::string dir = ShapedFolder("shape-once", ShapedConfig(R"({"file": "tank.shape"})", kShapedTune), shape);
  const CommandResult r = Cli("run '" + dir + "/config.json' --out '" + dir + "/out' --threads 2", dir);
  REQUIRE_MESSAGE(r.status == 0, r.output);
  CHECK_MESSAGE(Has(r.output, "note: component 'plant' (shaped) can be instantiated only once per process: running "
                              "with one thread instead of 2"), r.output);
  CHECK(Json::parse(Read(dir + "/out/metrics.json"))["threads"] == 1);
  SUBCASE("without it, two threads") {
    const std::string plain = ShapedFolder("shape-twice", ShapedConfig(R"({"file": "tank.shape"})", kShapedTune));
    const CommandResult p = Cli("run '" + plain + "/config.json' --out '" + plain + "/out' --threads 2", plain);
    REQUIRE_MESSAGE(p.status == 0, p.output);
    CHECK(!Has(p.output, "once per process"));
    CHECK(Json::parse(Read(plain + "/out/metrics.json"))["threads"] == 2);
  }
}

TEST_CASE("configured shape: a tune killed mid-way resumes to the uninterrupted run's results") {
  const std::string dir = ShapedFolder("shape-resume", ShapedConfig(R"({"file": "tank.shape"})", kShapedTune));
  const std::string run = "run '" + dir + "/config.json' --quiet --out '" + dir;
  REQUIRE(Cli(run + "/full'", "/").status == 0);
  setenv("CICADA_TEST_KILL_AFTER", "3", 1);
  const CommandResult killed = Cli(run + "/cut'", "/");
  unsetenv("CICADA_TEST_KILL_AFTER");
  CHECK(killed.status != 0);
  REQUIRE(Exists(dir + "/.cut.checkpoint/tune.entry"));
  const CommandResult resumed = Cli(run + "/cut' --resume", "/");
  REQUIRE_MESSAGE(resumed.status == 0, resumed.output);
  CHECK(Read(dir + "/cut/history.csv") == Read(dir + "/full/history.csv"));
  const Json a = Json::parse(Read(dir + "/full/metrics.json")), b = Json::parse(Read(dir + "/cut/metrics.json"));
  CHECK(a["best_fitness"].get<double>() == b["best_fitness"].get<double>());  // bit-identical
  CHECK(a["best_parameters_flat"] == b["best_parameters_flat"]);
}

TEST_CASE("configured shape: --out may not hold the file the component opens, wherever the run starts") {
  const std::string dir = TempDir("shape-guard");
  std::system(("mkdir -p '" + dir + "/config' '" + dir + "/models'").c_str());
  WriteFile(dir + "/models/tank.shape", kTankShape);
  WriteFile(dir + "/config/config.json", ShapedConfig(R"({"file": "../models/tank.shape"})"));
  const CommandResult r = Cli("run '" + dir + "/config/config.json' --out '" + dir + "/models'", "/");
  CHECK(r.status == 2);
  CHECK_MESSAGE(Has(r.output, "it contains " + dir + "/models/tank.shape, which this run reads"), r.output);
  CHECK_MESSAGE(Has(r.output, "component 'plant' (shaped)"), r.output);
  CHECK(Exists(dir + "/models/tank.shape"));
}
