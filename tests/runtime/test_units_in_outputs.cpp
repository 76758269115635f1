// Units and names in the outputs (issue 25, item 5): the time unit a plant declares heads t in
// timeseries.csv and labels the plot's t axis, a vector port's declared element names and units
// head its columns, every plot has a title and y labels with units; and the tune's plot shows the
// start point's flight beside the best's (item 3), from start_timeseries.csv.
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "support.hpp"

using namespace test;

namespace {

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string FirstLine(const std::string& text) { return text.substr(0, text.find('\n')); }

std::vector<std::vector<double>> DataRows(const std::string& csv) {
  std::vector<std::vector<double>> rows;
  std::stringstream in(csv);
  std::string line;
  std::getline(in, line);  // the header
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

const std::string kSource = CICADA_SOURCE_DIR;

}  // namespace

TEST_CASE("units: BSM1's days head t, its effluent columns carry component names and units, the plot says both") {
  const std::string out = TempDir("units-bsm1") + "/out";
  CommandResult r = Cli("run configs/bsm1_open_loop_dry.json --quiet --plots png --out '" + out +
                            "' --set simulation.t_end=0.03125 --set 'simulation.log=[\"plant.effluent\", \"plant.sensors\"]'",
                        kSource);
  REQUIRE_MESSAGE(r.status == 0, r.output);
  const std::string header = FirstLine(Read(out + "/timeseries.csv"));
  CHECK(header.rfind("t [d],plant.effluent[S_I] [g COD/m3],plant.effluent[S_S] [g COD/m3],", 0) == 0);
  CHECK(header.find("plant.effluent[S_O] [g O2/m3]") != std::string::npos);
  CHECK(header.find("plant.effluent[S_NH] [g N/m3]") != std::string::npos);
  CHECK(header.find("plant.effluent[S_ALK] [mol/m3],plant.effluent[TSS] [g SS/m3]") != std::string::npos);
  CHECK(header.find("effluent[9]") == std::string::npos);
  // The sensors port is sized by a parameter and names nothing: indices, the port's unit.
  CHECK(header.find(",plant.sensors[0] [g/m3],plant.sensors[1] [g/m3]") != std::string::npos);

  const std::string gp = Read(out + "/timeseries.gp");
  CHECK(gp.find("set multiplot layout 6,1 title 'bsm1_open_loop_dry (simulate)'") != std::string::npos);
  CHECK(gp.find("set xlabel 't [d]'") != std::string::npos);
  CHECK(gp.find("set xlabel 't [s]'") == std::string::npos);
  CHECK(gp.find("set ylabel 'plant.effluent[S_I] [g COD/m3]'") != std::string::npos);
  CHECK(gp.find("title 'plant.effluent[S_S]'") != std::string::npos);
}

TEST_CASE("units: the CSTR's seconds head t, its y port names cA and T with their own units") {
  const std::string dir = TempDir("units-cstr"), out = dir + "/out";
  WriteFile(dir + "/cstr.json", R"({"name": "cstr_units",
    "components": {"jacket": {"type": "step", "params": {"initial": 218.7777, "final": 218.7777}},
                   "plant": {"type": "cstr"}},
    "connections": ["jacket.r -> plant.Tj"],
    "simulation": {"t_end": 1, "dt": 0.5, "integrator": "cvode", "log": ["plant.y", "jacket.r"]}})");
  CommandResult r = Cli("run '" + dir + "/cstr.json' --quiet --plots png --out '" + out + "'");
  REQUIRE_MESSAGE(r.status == 0, r.output);
  CHECK(FirstLine(Read(out + "/timeseries.csv")) == "t [s],plant.y[cA] [mol/l],plant.y[T] [K],jacket.r []");
  const std::string gp = Read(out + "/timeseries.gp");
  CHECK(gp.find("set xlabel 't [s]'") != std::string::npos);
  CHECK(gp.find("title 'cstr_units (simulate)'") != std::string::npos);
  CHECK(gp.find("set ylabel 'plant.y[T] [K]'") != std::string::npos);
  CHECK(gp.find("set ylabel 'jacket.r'") != std::string::npos);  // no unit declared: none shown
}

TEST_CASE("units: components that declare different time units are refused, naming both") {
  const std::string message = CompileError(R"({"components": {
      "plant": {"type": "bsm1"}, "reactor": {"type": "cstr"},
      "influent": {"type": "step", "params": {"initial": 1, "final": 1}}},
    "connections": [],
    "simulation": {"t_end": 1, "dt": 0.5}})");
  CHECK(message.find("test.json:2:") != std::string::npos);  // at the component
  CHECK(message.find("component 'reactor' counts time in s, but 'plant' in d: one graph has one time unit") !=
        std::string::npos);
}

TEST_CASE("units: the descriptor carries time_unit and the element names and units, which the plan keeps") {
  const Compiled c = Compile(R"({"components": {
      "jacket": {"type": "step", "params": {"initial": 218.7777, "final": 218.7777}}, "plant": {"type": "cstr"}},
    "connections": ["jacket.r -> plant.Tj"],
    "simulation": {"t_end": 1, "dt": 0.5, "integrator": "cvode"}})");
  CHECK(c.plan.time_unit == "s");
  const SignalRef& y = c.plan.signals.at("plant.y");
  CHECK(y.elements == std::vector<std::string>{"cA", "T"});
  CHECK(y.element_units == std::vector<std::string>{"mol/l", "K"});
  CHECK(c.plan.signals.at("plant.cA").elements.empty());
  const Descriptor& quad = Registry().FindBlock("quadrotor")->descriptor;
  CHECK(quad.time_unit.empty());  // declares none: s is assumed
  CHECK(quad.outputs[0].elements == std::vector<std::string>{"x", "y", "z"});
  const Descriptor& bsm1 = Registry().FindBlock("bsm1")->descriptor;
  CHECK(bsm1.time_unit == "d");
  REQUIRE(bsm1.inputs.size() == 1);
  CHECK(bsm1.inputs[0].elements.back() == "Q");
  CHECK(bsm1.inputs[0].element_units.back() == "m3/d");
}

TEST_CASE("units: a tune's plot shows the start point's flight beside the best's, from start_timeseries.csv") {
  const std::string out = TempDir("units-start") + "/out";
  CommandResult r = Cli("run configs/quickstart_narx_pid_pso.json --quiet --plots png --out '" + out +
                            "' --set task.max_evaluations=60",
                        kSource);
  REQUIRE_MESSAGE(r.status == 0, r.output);
  const Json m = Json::parse(Read(out + "/metrics.json"));
  REQUIRE(m["start_fitness"].is_number());
  CHECK(m.value("start_timeseries_file", "") == "start_timeseries.csv");
  const std::string start = Read(out + "/start_timeseries.csv");
  CHECK(FirstLine(start) == FirstLine(Read(out + "/timeseries.csv")));
  // The file is the start point's flight: its SAE (k >= 1, as metrics.hpp sums) is the start fitness.
  const auto rows = DataRows(start);
  REQUIRE(rows.size() == 401);
  double sae = 0;
  for (size_t k = 1; k < rows.size(); ++k) sae += std::fabs(rows[k][1] - rows[k][2]);
  CHECK(sae == doctest::Approx(m["start_fitness"].get<double>()).epsilon(1e-9));
  CHECK(sae != doctest::Approx(m["best_fitness"].get<double>()).epsilon(1e-3));

  const std::string gp = Read(out + "/timeseries.gp");
  CHECK(gp.find("title 'quickstart_narx_pid_pso (tune)'") != std::string::npos);
  CHECK(gp.find("'timeseries.csv' using 1:3 skip 1 with lines lc 2 title 'best: plant.y'") != std::string::npos);
  CHECK(gp.find("'start_timeseries.csv' using 1:3 skip 1 with lines lc 2 dt 2 title 'start: plant.y'") !=
        std::string::npos);
}

TEST_CASE("units: a start point outside the bounds has no start flight, and the plot draws the best alone") {
  const std::string out = TempDir("units-nostart") + "/out";
  CommandResult r = Cli("run configs/quickstart_narx_pid_pso.json --quiet --plots png --out '" + out +
                            "' --set task.max_evaluations=30 --set components.controller.params.kp=6",
                        kSource);
  REQUIRE_MESSAGE(r.status == 0, r.output);
  const Json m = Json::parse(Read(out + "/metrics.json"));
  CHECK(m["start_fitness"].is_null());
  CHECK_FALSE(m.contains("start_timeseries_file"));
  CHECK_FALSE(Exists(out + "/start_timeseries.csv"));
  const std::string gp = Read(out + "/timeseries.gp");
  CHECK(gp.find("start_timeseries.csv") == std::string::npos);
  CHECK(gp.find("title 'plant.y'") != std::string::npos);
}
