// The cicada command end to end: exit statuses, messages, and files complete or absent.
#include <fstream>
#include <sstream>

#include <doctest/doctest.h>

#include "support.hpp"

using namespace test;

namespace {

std::string Config(const std::string& name) { return std::string(CICADA_SOURCE_DIR) + "/configs/" + name; }

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const char* kLoop =
    "{\n"
    "  \"components\": {\n"
    "    \"ref\": {\"type\": \"sine\"},\n"
    "    \"pid\": {\"type\": \"pid\", \"params\": {\"dt\": 1.0}},\n"
    "    \"plant\": {\"type\": \"narx\"}\n"
    "  },\n"
    "  \"connections\": [\"ref.r -> pid.r\", \"plant.y -> pid.y\", \"pid.u -> plant.u\"],\n"
    "  \"simulation\": {\"t_end\": 20, \"dt\": 1}\n"
    "}\n";

}  // namespace

TEST_CASE("cli: the quick start runs end to end and writes every result file") {
  std::string out = TempDir("qs") + "/run";
  CommandResult r = Cli("run '" + Config("quickstart_narx_pid_pso.json") + "' --out '" + out + "' --quiet");
  CHECK_MESSAGE(r.status == 0, r.output);
  for (const char* f : {"config.resolved.json", "metrics.json", "timeseries.csv", "history.csv", "report.html"})
    CHECK_MESSAGE(Exists(out + "/" + f), f);
  // --plots html (the default): the report, and no gnuplot script or picture
  CHECK_FALSE(Exists(out + "/timeseries.gp"));
  CHECK_FALSE(Exists(out + "/timeseries.png"));
  Json m = Json::parse(Read(out + "/metrics.json"));
  CHECK(m["evaluations"] == 1800);
  CHECK(m["best_parameters"].contains("pid"));
  CHECK(m["best_fitness"].get<double>() < 12.0);
  Json resolved = Json::parse(Read(out + "/config.resolved.json"));
  CHECK(resolved["tunables_resolved"].size() == 4);
  CHECK(resolved["components"]["plant"]["params"]["a1"] == 0.72);
  std::string csv = Read(out + "/timeseries.csv");
  CHECK(csv.rfind("t [s],reference.r [],plant.y [],controller.u []\n", 0) == 0);
}

TEST_CASE("cli: simulate task and --set override") {
  std::string dir = TempDir("sim");
  WriteFile(dir + "/loop.json", kLoop);
  CommandResult r = Cli("run '" + dir + "/loop.json' --out '" + dir + "/out' --set components.pid.params.kp=0.3 --quiet");
  CHECK_MESSAGE(r.status == 0, r.output);
  Json m = Json::parse(Read(dir + "/out/metrics.json"));
  CHECK(m["outcome"]["reason"] == "completed");
  Json resolved = Json::parse(Read(dir + "/out/config.resolved.json"));
  CHECK(resolved["components"]["pid"]["params"]["kp"] == 0.3);
}

TEST_CASE("cli: validate prints file:line:col and exits 2, nothing is written") {
  std::string dir = TempDir("bad");
  std::string bad = kLoop;
  bad.replace(bad.find("\"narx\""), 6, "\"narxx\"");
  WriteFile(dir + "/bad.json", bad);
  CommandResult r = Cli("validate '" + dir + "/bad.json'");
  CHECK(r.status == 2);
  CHECK(r.output.find(dir + "/bad.json:5:") != std::string::npos);
  CHECK(r.output.find("did you mean 'narx'") != std::string::npos);
  r = Cli("run '" + dir + "/bad.json' --out '" + dir + "/out'");
  CHECK(r.status == 2);
  CHECK_FALSE(Exists(dir + "/out"));
}

TEST_CASE("cli: validate of a compare task says what each method tunes and what else is flown") {
  CommandResult r = Cli("validate '" + std::string(CICADA_SOURCE_DIR) + "/configs/compare_mpc_pid_spiral_reduced.json'");
  CHECK(r.status == 0);
  CHECK(r.output.find("method COOP-PSO: cpso, 28 tunables in 2 group(s)") != std::string::npos);
  CHECK(r.output.find("method GA: ga, 28 tunables") != std::string::npos);
  CHECK(r.output.find("baseline PID: quadrotor_pid_cascade_spiral_rk4.json") != std::string::npos);
  CHECK(r.output.find("also evaluated on complex_helical (1 baseline(s))") != std::string::npos);
  // Its controller's model files are named from the repository root, and validate loads them.
  r = Cli("validate configs/compare_rbf_backstepping_spiral_reduced.json", CICADA_SOURCE_DIR);
  CHECK_MESSAGE(r.status == 0, r.output);
  CHECK(r.output.find("method RBF-backstepping: pso, 12 tunables in 1 group(s), controller = rbf_backstepping") !=
        std::string::npos);
}

TEST_CASE("cli: malformed JSON gives line and column") {
  std::string dir = TempDir("malformed");
  WriteFile(dir + "/m.json", "{\n  \"components\": {\n    \"p\": {\"type\": \"narx\"\n  }\n");
  CommandResult r = Cli("validate '" + dir + "/m.json'");
  CHECK(r.status == 2);
  CHECK(r.output.find("m.json:") != std::string::npos);
  CHECK(r.output.find("malformed JSON") != std::string::npos);
}

TEST_CASE("cli: a plugin error during a run exits 1 naming the component, leaving no results") {
  std::string dir = TempDir("err");
  WriteFile(dir + "/e.json",
            "{\"components\": {\"f\": {\"type\": \"test_faulty\", \"params\": {\"mode\": \"error\", \"at\": 0.2}}},"
            " \"simulation\": {\"t_end\": 1, \"dt\": 0.1}}");
  CommandResult r = Cli("run '" + dir + "/e.json' --out '" + dir + "/out' --quiet");
  CHECK(r.status == 1);
  CHECK(r.output.find("component 'f'") != std::string::npos);
  CHECK(r.output.find("sensor exploded") != std::string::npos);
  CHECK_FALSE(Exists(dir + "/out"));
  // Earlier results at the same place survive a failed run.
  WriteFile(dir + "/ok.json", kLoop);
  REQUIRE(Cli("run '" + dir + "/ok.json' --out '" + dir + "/out' --quiet").status == 0);
  CHECK(Cli("run '" + dir + "/e.json' --out '" + dir + "/out' --quiet").status == 1);
  CHECK(Exists(dir + "/out/metrics.json"));
}

TEST_CASE("cli: a diverging simulation is a result (exit 0, outcome diverged)") {
  std::string dir = TempDir("div");
  WriteFile(dir + "/d.json",
            "{\"components\": {\"f\": {\"type\": \"test_faulty\", \"params\": {\"mode\": \"nan\", \"at\": 0.2}}},"
            " \"simulation\": {\"t_end\": 1, \"dt\": 0.1}}");
  CommandResult r = Cli("run '" + dir + "/d.json' --out '" + dir + "/out' --quiet");
  CHECK_MESSAGE(r.status == 0, r.output);
  Json m = Json::parse(Read(dir + "/out/metrics.json"));
  CHECK(m["outcome"]["reason"] == "diverged");
  CHECK(m["outcome"]["component"] == "f");
}

TEST_CASE("cli: plugins --json lists every component with kind and parameters") {
  CommandResult r = Cli("plugins --json");
  REQUIRE(r.status == 0);
  Json all = Json::parse(r.output);
  std::map<std::string, std::string> kinds;
  for (auto& c : all) {
    kinds[c["name"].get<std::string>()] = c["kind"].get<std::string>();
    CHECK(c["parameters"].is_array());
  }
  CHECK(kinds["narx"] == "plant");
  CHECK(kinds["pid"] == "controller");
  CHECK(kinds["sine"] == "trajectory");
  CHECK(kinds["pso"] == "optimizer");
  CHECK(kinds["nlopt"] == "optimizer");
}

TEST_CASE("cli: describe, and an unknown name with a hint") {
  CommandResult r = Cli("describe pso");
  CHECK(r.status == 0);
  CHECK(Json::parse(r.output)["kind"] == "optimizer");
  r = Cli("describe psoo");
  CHECK(r.status == 2);
  CHECK(r.output.find("did you mean 'pso'") != std::string::npos);
}

TEST_CASE("cli: simulate-plant runs a plant open loop from a zero-order-hold table") {
  std::string dir = TempDir("simp");
  WriteFile(dir + "/u.csv", "t,u\n0,0.5\n10,0.5\n");
  CommandResult r = Cli("simulate-plant narx --input '" + dir + "/u.csv' --out '" + dir + "/y.csv'");
  CHECK_MESSAGE(r.status == 0, r.output);
  std::string y = Read(dir + "/y.csv");
  CHECK(y.rfind("t [s],plant.y []\n", 0) == 0);
  // y(3) = 0.72 y(2) + 0.025 y(1) u + 0.01 u^2 + 0.2 u with y(1) = 0, y(2) = 0.0025.
  CHECK(y.find("\n3,0.1043") != std::string::npos);
  // A continuous plant with --dt, and parameters.
  WriteFile(dir + "/u2.csv", "t,u\n0,1\n");
  r = Cli("simulate-plant lag1 --input '" + dir + "/u2.csv' --out '" + dir + "/y2.csv' --dt 0.5 --t-end 2 --params '{\"tau\": 0.5}'");
  CHECK_MESSAGE(r.status == 0, r.output);
  CHECK(Read(dir + "/y2.csv").find("\n2,0.98168") != std::string::npos);  // 1 - e^-4
  // A table with the wrong number of columns is refused.
  WriteFile(dir + "/u3.csv", "t,u,v\n0,1,2\n");
  r = Cli("simulate-plant lag1 --input '" + dir + "/u3.csv' --out '" + dir + "/y3.csv' --dt 0.5 --t-end 1");
  CHECK(r.status == 2);
  CHECK(r.output.find("takes 1 input value") != std::string::npos);
  CHECK_FALSE(Exists(dir + "/y3.csv"));
}

TEST_CASE("cli: the host executable links no plugin library") {
  CommandResult r = Cli("--help");
  CHECK(r.status == 0);
  std::string cmd = std::string("readelf -d '") + CICADA_CLI + "' | grep NEEDED | grep -c cicada_ || true";
  FILE* p = popen(cmd.c_str(), "r");
  char buf[64] = {0};
  REQUIRE(fgets(buf, sizeof buf, p));
  pclose(p);
  CHECK(std::string(buf) == "0\n");
}

TEST_CASE("cli: a value of the wrong JSON type is a located config error (exit 2)") {
  std::string dir = TempDir("types");
  std::string bad = kLoop;
  bad.replace(bad.find("\"t_end\": 20"), 11, "\"t_end\": 20, \"integrator\": 4");
  WriteFile(dir + "/t.json", bad);
  CommandResult r = Cli("validate '" + dir + "/t.json'");
  CHECK(r.status == 2);
  CHECK(r.output.find("t.json") != std::string::npos);
  r = Cli("validate '" + dir + "/t.json' --set connections.x=1");
  CHECK(r.status == 2);
  CHECK(r.output.find("must be a number") != std::string::npos);
}

TEST_CASE("cli: simulate-plant restarts the integrator where the input table jumps") {
  std::string dir = TempDir("jump");
  WriteFile(dir + "/u.csv", "t,u\n0,0\n1,1\n");
  CommandResult r = Cli("simulate-plant oscillator --input '" + dir + "/u.csv' --out '" + dir + "/y.csv' --dt 0.1 --t-end 5");
  CHECK_MESSAGE(r.status == 0, r.output);
  CHECK(r.output.find("completed") != std::string::npos);
}

TEST_CASE("cli: a three-element tracking pair gets a 3-D flight plot") {
  std::string out = TempDir("flight") + "/run";
  CommandResult r = Cli("run '" + Config("quadrotor_pid_cascade_spiral.json") + "' --out '" + out +
                        "' --set simulation.t_end=2 --quiet --plots png");
  REQUIRE_MESSAGE(r.status == 0, r.output);
  CHECK(Exists(out + "/flight.gp"));
  CHECK(Exists(out + "/timeseries.gp"));
}
