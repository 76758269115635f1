// The RBF-backstepping controller (plugins/controllers/rbf_backstepping, docs/rbf-backstepping.md):
// the network outputs enter the law exactly as eq. (97) corrected per ERRATA B2/B3 says (each h_i
// subtracted from its own channel's commanded acceleration, each network fed its own axis' two
// states), bad model files are refused with the parameter and the path, and with the committed
// networks it tracks the drag-affected spiral better than plain backstepping at the same gains.
#include <array>
#include <cmath>
#include <string>

#include <doctest/doctest.h>

#include "cicada/numerics/control/backstepping_law.hpp"
#include "cicada/numerics/learning/rbf_network.hpp"
#include "cicada/runtime/diagnostics.hpp"
#include "support.hpp"

using namespace test;
namespace law = cicada::numerics::backstepping;
using cicada::numerics::InputScaling;
using cicada::numerics::RbfNetwork;

namespace {

const char* kParams[6] = {"model_h_x",   "model_h_y",     "model_h_z",
                          "model_h_phi", "model_h_theta", "model_h_psi"};

// One controller instance driven through the C ABI, as the host does.
struct Controller {
  const cicada_block_api* api = nullptr;
  cicada_block b = nullptr;
  cicada_status configured = CICADA_ERROR;

  Controller(const std::string& type, const std::string& params_json) {
    const BlockFactory* f = Registry().FindBlock(type);
    REQUIRE(f != nullptr);
    api = f->api;
    REQUIRE(api->create(PluginRegistry::HostInfo(), nullptr, &b) == CICADA_OK);
    configured = api->configure(b, params_json.c_str());
  }
  ~Controller() { api->destroy(b); }
  std::string Error() const { return api->last_error(b); }

  // U at the first sample after init, for the input vector `in` (law::InputIndex layout).
  std::array<double, 4> FirstU(const std::array<double, law::kNumInputs>& in) {
    REQUIRE(configured == CICADA_OK);
    REQUIRE(api->init(b, 0.0, nullptr, 0) == CICADA_OK);
    std::array<double, 4> U{};
    REQUIRE(api->output(b, 0.0, nullptr, 0, in.data(), law::kNumInputs, U.data(), 4) == CICADA_OK);
    REQUIRE(api->reset(b) == CICADA_OK);
    return U;
  }
};

// A small two-input network, deliberately asymmetric in its inputs so that feeding them swapped
// or from another axis gives another value.
RbfNetwork TestNetwork(double scale, double shift) {
  InputScaling sc;
  sc.min = Eigen::Vector2d(-1.0, -1.0);
  sc.max = Eigen::Vector2d(1.0, 1.0);
  RbfNetwork::Matrix c(3, 2);
  c << 0.1, 0.7, 0.9, 0.2, 0.5 + shift, 0.45;
  Eigen::MatrixXd w(3, 1);
  w << 1.5 * scale, -2.0 * scale, 0.7 * scale;
  return RbfNetwork(sc, c, w, 0);
}

std::string ModelParams(const std::string files[6]) {
  std::string j;
  for (int i = 0; i < 6; ++i) j += std::string(i ? ", " : "") + "\"" + kParams[i] + "\": \"" + files[i] + "\"";
  return j;
}

// A state away from every clamp (tilt, thrust, torques), first sample (no angle history).
std::array<double, law::kNumInputs> TestInputs() {
  return {0.3, -0.2, 1.2,     // position_ref
          0.1, 0.05, 0.1,     // velocity_ref
          0.02, -0.01, 0.0,   // acceleration_ref
          0.1,                // yaw_ref
          0.25, -0.1, 1.0,    // position
          0.05, -0.04, 0.08,  // attitude
          0.2, -0.15, 0.3,    // velocity
          0.1, -0.2, 0.05};   // rates
}

// Spiral + controller (dt 0.1) + full-model quadrotor with Table 7 drag, from rest at the origin.
std::string SpiralLoop(const std::string& controller, double t_end) {
  return "{\"components\": {\"reference\": {\"type\": \"spiral\"},"
         " \"controller\": " + controller + ","
         " \"plant\": {\"type\": \"quadrotor\", \"params\": {\"Kx\": 0.096, \"Ky\": 0.222,"
         " \"Kz\": 0.092, \"Kphi\": 0.06, \"Ktheta\": 0.06, \"Kpsi\": 0.02}}},"
         " \"connections\": [\"reference.position -> controller.position_ref\","
         " \"reference.velocity -> controller.velocity_ref\","
         " \"reference.acceleration -> controller.acceleration_ref\","
         " \"reference.yaw -> controller.yaw_ref\","
         " \"plant.position -> controller.position\", \"plant.attitude -> controller.attitude\","
         " \"plant.velocity -> controller.velocity\", \"plant.rates -> controller.rates\","
         " \"controller.U -> plant.U\"],"
         " \"simulation\": {\"t_end\": " + std::to_string(t_end) + ", \"dt\": 0.01}}";
}

// The run error a config's controller raises when it is configured, or the config error the host
// gives before (a missing model file: the host checks file parameters), "" if none.
std::string RunErrorOf(const std::string& cfg) {
  try {
    Simulate(cfg);
  } catch (const RunError& e) {
    return e.what();
  } catch (const ConfigError& e) {
    std::string all;
    for (const Diagnostic& d : e.diagnostics()) all += d.message + "\n";
    return all;
  }
  return "";
}

}  // namespace

TEST_CASE("rbf_backstepping subtracts each network's output from its own channel (ERRATA B2, B3)") {
  const std::string dir = TempDir("rbfbs-law");
  const auto in = TestInputs();
  // Each axis' network, scaled so that at its own (position or angle, rate) pair it outputs a
  // distinct h: x, y, z in m/s^2, phi, theta, psi in rad/s^2.
  const double target[6] = {0.2, -0.3, 0.25, 1.5, -2.0, 1.2};
  std::string files[6], zeros[6];
  RbfNetwork nets[6];
  double h[6];
  for (int i = 0; i < 6; ++i) {
    const double pos = i < 3 ? in[law::kPos + i] : in[law::kAtt + i - 3];
    const double rate = i < 3 ? in[law::kVel + i] : in[law::kRates + i - 3];
    RbfNetwork net = TestNetwork(1.0, 0.05 * i);
    const double raw = net.Predict(Eigen::RowVector2d(pos, rate))[0];
    REQUIRE(std::fabs(raw) > 1e-3);
    net.set_weights(net.weights() * (target[i] / raw));
    nets[i] = net;
    h[i] = net.Predict(Eigen::RowVector2d(pos, rate))[0];
    CAPTURE(i);
    CHECK(h[i] == doctest::Approx(target[i]));
    // The test can tell the right inputs from swapped ones.
    CHECK(std::fabs(net.Predict(Eigen::RowVector2d(rate, pos))[0] - h[i]) > 1e-2);
    files[i] = dir + "/h" + std::to_string(i) + ".json";
    net.Save(files[i]);
    net.set_weights(Eigen::MatrixXd::Zero(3, 1));
    zeros[i] = dir + "/zero" + std::to_string(i) + ".json";
    net.Save(zeros[i]);
  }

  Controller plain("backstepping", "{}");
  const std::array<double, 4> U0 = plain.FirstU(in);

  SUBCASE("networks that output zero leave U bit-identical to backstepping") {
    Controller rbf("rbf_backstepping", "{" + ModelParams(zeros) + "}");
    const std::array<double, 4> U = rbf.FirstU(in);
    for (int j = 0; j < 4; ++j) CHECK(U[j] == U0[j]);
  }

  SUBCASE("h enters as an acceleration: U equals backstepping's with the channels shifted by -h") {
    Controller rbf("rbf_backstepping", "{" + ModelParams(files) + "}");
    const std::array<double, 4> U = rbf.FirstU(in);
    // x, y, z: nu = r'' + ... - h, so RBF-backstepping at r'' is backstepping at r'' - h (the
    // desired roll and pitch of eq. 83 follow through Ux, Uy).
    auto shifted = in;
    for (int a = 0; a < 3; ++a) shifted[law::kAccRef + a] -= h[a];
    const std::array<double, 4> Us = plain.FirstU(shifted);
    // Attitude: U2 = Ix (nu_phi - f4), nu_phi - h_phi, so U2 moves by -Ix h_phi (not -h_phi:
    // B3), U3 by -Iy h_theta (h_theta, not h_psi: B2), U4 by -Iz h_psi.
    const double I[3] = {8e-3, 8e-3, 14.2e-3};  // Table 11, the controller's defaults
    CHECK(U[0] == doctest::Approx(Us[0]).epsilon(1e-13));
    for (int j = 1; j < 4; ++j) {
      CAPTURE(j);
      CHECK(std::fabs(U[j] - (Us[j] - I[j - 1] * h[2 + j])) < 1e-14);
      CHECK(std::fabs(U[j] - Us[j]) > 1e-4);  // the shift is real, far above the tolerance
    }
    CHECK(std::fabs(U[0] - U0[0]) > 1e-3);
  }
}

TEST_CASE("rbf_backstepping refuses bad model files, naming the parameter and the path") {
  const std::string dir = TempDir("rbfbs-bad");
  std::string files[6];
  for (int i = 0; i < 6; ++i) {
    files[i] = dir + "/h" + std::to_string(i) + ".json";
    TestNetwork(1.0, 0.0).Save(files[i]);
  }
  auto with = [&](int i, const std::string& path) {
    std::string f[6];
    for (int k = 0; k < 6; ++k) f[k] = k == i ? path : files[k];
    return SpiralLoop("{\"type\": \"rbf_backstepping\", \"params\": {" + ModelParams(f) + "}}", 1.0);
  };
  CHECK(RunErrorOf(with(-1, "")) == "");  // all six good: it runs

  SUBCASE("missing") {
    const std::string e = RunErrorOf(with(1, dir + "/nope.json"));
    CHECK(e.find("model_h_y") != std::string::npos);
    CHECK(e.find(dir + "/nope.json") != std::string::npos);
    CHECK(e.find("parameter 'model_h_y': no file " + dir + "/nope.json") != std::string::npos);
  }
  SUBCASE("empty") {
    const std::string e = RunErrorOf(with(0, ""));
    CHECK(e.find("model_h_x") != std::string::npos);
    CHECK(e.find("empty") != std::string::npos);
  }
  SUBCASE("not a model") {
    WriteFile(dir + "/junk.json", "{\"format\": \"something else\"}");
    const std::string e = RunErrorOf(with(4, dir + "/junk.json"));
    CHECK(e.find("model_h_theta") != std::string::npos);
    CHECK(e.find(dir + "/junk.json") != std::string::npos);
    CHECK(e.find("not a valid RBF model") != std::string::npos);
  }
  // A one-centre network with n inputs and m outputs, saved to dir/name.
  auto save = [&](const std::string& name, int n, int m) {
    InputScaling sc;
    sc.min = Eigen::VectorXd::Zero(n);
    sc.max = Eigen::VectorXd::Ones(n);
    RbfNetwork(sc, RbfNetwork::Matrix::Constant(1, n, 0.5), Eigen::MatrixXd::Ones(1, m)).Save(dir + "/" + name);
    return dir + "/" + name;
  };
  SUBCASE("wrong number of inputs") {
    const std::string path = save("three.json", 3, 1);
    const std::string e = RunErrorOf(with(5, path));
    CHECK(e.find("model_h_psi") != std::string::npos);
    CHECK(e.find(path) != std::string::npos);
    CHECK(e.find("3 inputs and 1 outputs") != std::string::npos);
  }
  SUBCASE("wrong number of outputs") {
    const std::string path = save("two_out.json", 2, 2);
    const std::string e = RunErrorOf(with(2, path));
    CHECK(e.find("model_h_z") != std::string::npos);
    CHECK(e.find(path) != std::string::npos);
    CHECK(e.find("2 inputs and 2 outputs") != std::string::npos);
  }
}

namespace {

// The committed networks (scripts/train_rbf_backstepping.sh), by absolute path; `none` lists the
// axes (0..5) that get no network.
std::string CommittedModels(std::initializer_list<int> none = {}) {
  std::string f[6];
  const char* axes[6] = {"x", "y", "z", "phi", "theta", "psi"};
  for (int i = 0; i < 6; ++i) f[i] = std::string(CICADA_SOURCE_DIR) + "/configs/models/rbf_backstepping/h_" + axes[i] + ".json";
  for (int i : none) f[i] = "none";
  return ModelParams(f);
}

// SAE per axis and STE over t in (t0, t_end] of a tracking run.
struct Errors {
  double sae[3] = {0, 0, 0};
  double ste = 0;
};

Errors TrackingAfter(const Ran& r, double t0) {
  Errors e;
  auto t = r.ts->Column("t");
  std::vector<double> ref[3], pos[3];
  for (int i = 0; i < 3; ++i) {
    ref[i] = r.ts->Column("reference.position[" + std::to_string(i) + "]");
    pos[i] = r.ts->Column("plant.position[" + std::to_string(i) + "]");
  }
  for (size_t k = 0; k < t.size(); ++k) {
    if (t[k] <= t0) continue;
    double s2 = 0;
    for (int i = 0; i < 3; ++i) {
      const double d = ref[i][k] - pos[i][k];
      e.sae[i] += std::fabs(d);
      s2 += d * d;
    }
    e.ste += std::sqrt(s2);
  }
  return e;
}

std::string WithTrajectory(std::string cfg, const std::string& type) {
  const std::string from = "{\"type\": \"spiral\"}";
  cfg.replace(cfg.find(from), from.size(), "{\"type\": \"" + type + "\"}");
  return cfg;
}

}  // namespace

TEST_CASE("with the committed networks RBF-backstepping removes the drag lag that backstepping has") {
  SUBCASE("thesis rate (0.1 s), translational networks: the complex trajectory's climb") {
    // The complex trajectory climbs at a constant 0.3 m/s: plain backstepping lags by the drag
    // Kz zd / m = 0.028 m/s^2 over its z gains, RBF-backstepping cancels it. The attitude networks
    // are off here: at 0.1 s with the default gains, cancelling the rotational drag removes the
    // damping the sampled attitude loop relies on (docs/rbf-backstepping.md).
    Ran plain = Simulate(WithTrajectory(
        SpiralLoop("{\"type\": \"backstepping\", \"params\": {\"dt\": 0.1}}", 20.0), "complex"));
    Ran rbf = Simulate(WithTrajectory(
        SpiralLoop("{\"type\": \"rbf_backstepping\", \"params\": {\"dt\": 0.1, " +
                       CommittedModels({3, 4, 5}) + "}}", 20.0), "complex"));
    REQUIRE(plain.outcome.reason == Outcome::Completed);
    REQUIRE(rbf.outcome.reason == Outcome::Completed);
    const Errors p = TrackingAfter(plain, 10.0), q = TrackingAfter(rbf, 10.0);
    MESSAGE("SAE z over (10, 20] s: backstepping " << p.sae[2] << ", RBF-backstepping " << q.sae[2]);
    CHECK(q.sae[2] < 0.1 * p.sae[2]);
  }
  SUBCASE("all six networks at 0.01 s: the spiral after the start transient") {
    Ran plain = Simulate(SpiralLoop("{\"type\": \"backstepping\", \"params\": {\"dt\": 0.01}}", 20.0));
    Ran rbf = Simulate(SpiralLoop("{\"type\": \"rbf_backstepping\", \"params\": {\"dt\": 0.01, " +
                                  CommittedModels() + "}}", 20.0));
    REQUIRE(plain.outcome.reason == Outcome::Completed);
    REQUIRE(rbf.outcome.reason == Outcome::Completed);
    const Errors p = TrackingAfter(plain, 10.0), q = TrackingAfter(rbf, 10.0);
    MESSAGE("STE over (10, 20] s: backstepping " << p.ste << ", RBF-backstepping " << q.ste);
    CHECK(q.ste < 0.25 * p.ste);
    for (int i = 0; i < 3; ++i) CHECK(q.sae[i] < p.sae[i]);
  }
}
