// What a model-service call costs (ABI 1.4, docs/model-services.md): rbf_model with L centres and
// 3 inputs through its C table, predict and jacobian per point, one point a call and in batches of
// 14 (a horizon), against RbfNetwork::Predict (the allocating Eigen path) in the same process.
// The host's forwarding table adds one indirect call per batch on top. Prints medians of 7 runs.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "cicada/numerics/learning/rbf_network.hpp"
#include "cicada/runtime/plugin_registry.hpp"

using Clock = std::chrono::steady_clock;
namespace cn = cicada::numerics;

namespace {

cn::RbfNetwork Network(int l) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  cn::InputScaling s;
  s.min = Eigen::Vector3d(-1, -1, -1);
  s.max = Eigen::Vector3d(1, 1, 1);
  cn::RbfNetwork::Matrix c(l, 3);
  Eigen::MatrixXd w(l, 1);
  for (int i = 0; i < l; ++i) c(i, 0) = u(rng), c(i, 1) = u(rng), c(i, 2) = u(rng), w(i, 0) = u(rng) - 0.5;
  return cn::RbfNetwork(s, c, w);
}

template <class F>
double NsPerPoint(F f, long points) {
  std::vector<double> t;
  for (int rep = 0; rep < 7; ++rep) {
    const auto a = Clock::now();
    f();
    t.push_back(std::chrono::duration<double, std::nano>(Clock::now() - a).count() / points);
  }
  std::sort(t.begin(), t.end());
  return t[3];
}

}  // namespace

int main() {
  cicada::runtime::PluginRegistry registry;
  registry.LoadFolder(CICADA_PLUGIN_DIR);
  const cicada_block_api* api = registry.FindBlock("rbf_model")->api;
  const int kPoints = 14 * 2000;
  std::vector<double> x(3 * kPoints), y(kPoints), jac(3 * kPoints);
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-1, 1);
  for (double& v : x) v = u(rng);
  std::printf("centres  predict/pt  batch14/pt  jacobian/pt  jac batch14/pt  Eigen Predict/pt  (ns)\n");
  for (int l : {20, 100, 400}) {
    const std::string path = "/tmp/bench_model_service_" + std::to_string(l) + ".json";
    const cn::RbfNetwork net = Network(l);
    net.Save(path);
    cicada_block b = nullptr;
    api->create(cicada::runtime::PluginRegistry::HostInfo(), nullptr, &b);
    const std::string params = "{\"file\": \"" + path + "\", \"inputs\": 3, \"outputs\": 1}";
    if (api->configure(b, params.c_str()) < 0 || api->init(b, 0, nullptr, 0) < 0) {
      std::printf("rbf_model refused: %s\n", api->last_error(b));
      return 1;
    }
    const double one = NsPerPoint([&] { for (int p = 0; p < kPoints; ++p) api->predict(b, 1, &x[3 * p], 3, &y[p], 1); }, kPoints);
    const double batch = NsPerPoint([&] { for (int p = 0; p < kPoints; p += 14) api->predict(b, 14, &x[3 * p], 42, &y[p], 14); }, kPoints);
    const double j1 = NsPerPoint([&] {
      for (int p = 0; p < kPoints; ++p) api->jacobian(b, 1, &x[3 * p], 3, &y[p], 1, &jac[3 * p], 3);
    }, kPoints);
    const double jb = NsPerPoint([&] {
      for (int p = 0; p < kPoints; p += 14) api->jacobian(b, 14, &x[3 * p], 42, &y[p], 14, &jac[3 * p], 42);
    }, kPoints);
    double sink = 0;
    const double eig = NsPerPoint([&] {
      for (int p = 0; p < kPoints; ++p) sink += net.Predict(Eigen::Map<const Eigen::RowVector3d>(&x[3 * p]))[0];
    }, kPoints);
    std::printf("%7d  %10.0f  %10.0f  %11.0f  %14.0f  %16.0f%s\n", l, one, batch, j1, jb, eig, sink == 12345 ? " " : "");
    api->destroy(b);
  }
  return 0;
}
