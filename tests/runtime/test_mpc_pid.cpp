// The quadrotor MPC-PID (plugins/controllers/mpc_pid, docs/mpc-pid.md) closed around the
// quadrotor plant: its tunables are the two swarms of thesis eqs. (127)-(128), hover is an
// equilibrium, it tracks the composite trajectory, and an unstable PID discretisation is a
// diverged candidate rather than an error.
#include <cmath>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "cicada/runtime/time_series.hpp"
#include "support.hpp"

using namespace test;

namespace {

const char* kFeedback =
    "\"plant.position -> ctrl.position\", \"plant.attitude -> ctrl.attitude\","
    " \"plant.velocity -> ctrl.velocity\", \"plant.rates -> ctrl.rates\", \"ctrl.U -> plant.U\"";

std::string Flight(const std::string& trajectory, const std::string& start, const std::string& ctrl_params,
                   double t_end) {
  return "{\"components\": {\"ref\": {\"type\": \"" + trajectory + "\"},"
         " \"ctrl\": {\"type\": \"mpc_pid\", \"params\": {" + ctrl_params + "}},"
         " \"plant\": {\"type\": \"quadrotor\", \"params\": {" + start + "}}},"
         " \"connections\": [\"ref.position -> ctrl.position_ref\", \"ref.velocity -> ctrl.velocity_ref\","
         " \"ref.acceleration -> ctrl.acceleration_ref\", \"ref.yaw -> ctrl.yaw_ref\", " +
         std::string(kFeedback) + "],"
         " \"simulation\": {\"t_end\": " + std::to_string(t_end) + ", \"dt\": 0.01, \"integrator\": \"rk4\"}}";
}

// A constant reference (p, p, p) with zero derivatives, from test_gain blocks.
std::string Hover(double p) {
  const std::string s = std::to_string(p);
  return "{\"components\": {"
         " \"pref\": {\"type\": \"test_gain\", \"params\": {\"width\": 3, \"k\": 0, \"offset\": " + s + "}},"
         " \"zero3\": {\"type\": \"test_gain\", \"params\": {\"width\": 3, \"k\": 0, \"offset\": 0}},"
         " \"yaw\": {\"type\": \"step\", \"params\": {\"initial\": 0, \"final\": 0}},"
         " \"ctrl\": {\"type\": \"mpc_pid\"},"
         " \"plant\": {\"type\": \"quadrotor\", \"params\": {\"x0\": " + s + ", \"y0\": " + s + ", \"z0\": " + s + "}}},"
         " \"connections\": [\"plant.position -> pref.u\", \"plant.velocity -> zero3.u\","
         " \"pref.y -> ctrl.position_ref\", \"zero3.y -> ctrl.velocity_ref\", \"zero3.y -> ctrl.acceleration_ref\","
         " \"yaw.r -> ctrl.yaw_ref\", " + std::string(kFeedback) + "],"
         " \"simulation\": {\"t_end\": 10, \"dt\": 0.01, \"integrator\": \"rk4\"}}";
}

double Ste(const Ran& r) {  // the metrics' convention: sum over k >= 1 of the position error norm
  std::vector<double> ref[3], out[3];
  for (int i = 0; i < 3; ++i) {
    ref[i] = r.ts->Column("ref.position[" + std::to_string(i) + "]");
    out[i] = r.ts->Column("plant.position[" + std::to_string(i) + "]");
  }
  double ste = 0;
  for (size_t k = 1; k < ref[0].size(); ++k) {
    double e2 = 0;
    for (int i = 0; i < 3; ++i) e2 += (ref[i][k] - out[i][k]) * (ref[i][k] - out[i][k]);
    ste += std::sqrt(e2);
  }
  return ste;
}

}  // namespace

TEST_CASE("mpc_pid declares its tunables as the two swarms of eqs. (127)-(128)") {
  Compiled c = Compile(Flight("spiral", "\"x0\": 0.5, \"z0\": 1", "", 1.0));
  const std::vector<std::string> mpc = {"Qz1", "Qz2", "Rz", "Gz1", "Gz2", "Qxy1", "Qxy2", "Rxy", "Gxy1", "Gxy2", "Nc", "Np"};
  const std::vector<std::string> pid = {"Kp_theta", "Ki_theta", "Kd_theta", "N_theta", "Kp_psi", "Ki_psi",
                                        "Kd_psi", "N_psi", "Kp_phi", "Ki_phi", "Kd_phi", "N_phi",
                                        "U1B", "U2B", "U3B", "U4B"};
  REQUIRE(c.plan.tunables.size() == mpc.size() + pid.size());
  REQUIRE(c.plan.group_names == std::vector<std::string>{"mpc", "pid"});
  for (size_t i = 0; i < c.plan.tunables.size(); ++i) {
    const auto& t = c.plan.tunables[i];
    const bool first = i < mpc.size();
    CAPTURE(t.name);
    CHECK(t.name == "ctrl." + (first ? mpc[i] : pid[i - mpc.size()]));
    CHECK(t.group_name == (first ? "mpc" : "pid"));
    CHECK(t.integer == (t.name == "ctrl.Nc" || t.name == "ctrl.Np"));
  }
}

TEST_CASE("mpc_pid holds hover: zero error stays zero at U1 = m g") {
  Ran r = Simulate(Hover(2.0));
  REQUIRE(r.outcome.reason == Outcome::Completed);
  for (const char* c : {"plant.position[0]", "plant.position[1]", "plant.position[2]"}) {
    CAPTURE(c);
    double e = 0;
    for (double v : r.ts->Column(c)) e = std::max(e, std::fabs(v - 2.0));
    CHECK(e < 1e-9);
  }
  CHECK(r.ts->Column("ctrl.U[0]").back() == doctest::Approx(9.81).epsilon(1e-9));
  CHECK(r.ts->Column("ctrl.attitude_ref[0]").back() == 0.0);
}

TEST_CASE("mpc_pid tracks the composite trajectory with its default weights and gains") {
  // 40 s of the composite (spiral, line and the start of the cone), RK4 at 0.01 s.
  Ran r = Simulate(Flight("composite", "\"x0\": 0.8, \"y0\": 0, \"z0\": 2", "", 40.0));
  REQUIRE(r.outcome.reason == Outcome::Completed);
  const auto t = r.ts->Column("t");
  std::vector<double> ref[3], out[3];
  for (int i = 0; i < 3; ++i) {
    ref[i] = r.ts->Column("ref.position[" + std::to_string(i) + "]");
    out[i] = r.ts->Column("plant.position[" + std::to_string(i) + "]");
  }
  double on_spiral = 0, on_line = 0;  // largest error inside the smooth segments, after transients
  for (size_t k = 0; k < t.size(); ++k) {
    double e2 = 0;
    for (int i = 0; i < 3; ++i) e2 += (ref[i][k] - out[i][k]) * (ref[i][k] - out[i][k]);
    if (t[k] >= 5 && t[k] <= 21) on_spiral = std::max(on_spiral, std::sqrt(e2));
    if (t[k] >= 25 && t[k] <= 37) on_line = std::max(on_line, std::sqrt(e2));
  }
  MESSAGE("STE over 40 s: " << Ste(r) << "; max error on the spiral " << on_spiral << ", on the line " << on_line);
  CHECK(Ste(r) < 110.0);       // measured 74.5 (the PID cascade: 68.1); margin x1.5
  CHECK(on_spiral < 0.0075);   // measured 0.0049, margin x1.5
  CHECK(on_line < 0.016);      // measured 0.0106, margin x1.5
  // The desired attitude stays inside the tilt clamp and U1 inside its bounds.
  for (const char* c : {"ctrl.attitude_ref[0]", "ctrl.attitude_ref[1]"})
    for (double v : r.ts->Column(c)) REQUIRE(std::fabs(v) <= 0.5 + 1e-12);
  for (double v : r.ts->Column("ctrl.U[0]")) REQUIRE((v >= 0.0 && v <= 30.0));
}

TEST_CASE("mpc_pid rejects an unstable PID discretisation as a diverged candidate") {
  Ran r = Simulate(Flight("spiral", "\"x0\": 0.5, \"z0\": 1", "\"N_phi\": 250", 1.0));
  CHECK(r.outcome.reason == Outcome::Diverged);
  CHECK(r.outcome.message.find("N*dt = 2.5") != std::string::npos);
}

TEST_CASE("a cooperative tuning of mpc_pid writes each swarm's history by group name and the per-axis error") {
  // configs/quadrotor_mpc_pid_spiral_tune_cpso.json cut to 2 generations (100 flights of 10 s).
  const std::string out = TempDir("mpc-tune");
  CommandResult r = Cli("run '" + std::string(CICADA_SOURCE_DIR) + "/configs/quadrotor_mpc_pid_spiral_tune_cpso.json'"
                        " --set task.optimizer.params.generations=2 --set task.max_evaluations=100"
                        " --set simulation.t_end=10 --plots png --out '" + out + "/run'");
  REQUIRE_MESSAGE(r.status == 0, r.output);
  std::ifstream swarms(out + "/run/swarms.csv");
  std::string header, row;
  std::getline(swarms, header);
  CHECK(header == "generation,swarm0,swarm1");
  int rows = 0;
  while (std::getline(swarms, row)) ++rows;
  CHECK(rows == 2);
  std::ifstream gp(out + "/run/swarms.gp");
  const std::string script((std::istreambuf_iterator<char>(gp)), std::istreambuf_iterator<char>());
  CHECK(script.find("swarm 0 (mpc)") != std::string::npos);
  CHECK(script.find("swarm 1 (pid)") != std::string::npos);
  std::ifstream err(out + "/run/error.gp");
  const std::string error_script((std::istreambuf_iterator<char>(err)), std::istreambuf_iterator<char>());
  CHECK(error_script.find("ref.position[2] - plant.position[2]") != std::string::npos);
}
