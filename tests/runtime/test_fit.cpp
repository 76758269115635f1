// The fit task: an RBF network by fuzzy means from CSV data, with s chosen on a validation split.
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include <doctest/doctest.h>

#include "cicada/numerics/learning/rbf_network.hpp"
#include "support.hpp"

using namespace test;

namespace {

// y = sin(2 x1) cos(x2) + 0.5 x1 on [-1, 1]^2, plus an unused column.
std::string SmoothData(int n) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  std::string s = "x1,noise,x2,y\n";
  char buf[128];
  for (int i = 0; i < n; ++i) {
    double a = u(rng), b = u(rng);
    std::snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g,%.17g\n", a, u(rng), b, std::sin(2 * a) * std::cos(b) + 0.5 * a);
    s += buf;
  }
  return s;
}

}  // namespace

TEST_CASE("fit: SFM with an s search fits a smooth function and writes a loadable model") {
  std::string dir = TempDir("fit");
  WriteFile(dir + "/data.csv", SmoothData(2000));
  WriteFile(dir + "/fit.json",
            "{\"name\": \"fit_smooth\", \"task\": {\"kind\": \"fit\", \"data\": \"data.csv\", \"inputs\": [\"x1\", \"x2\"],"
            " \"outputs\": [\"y\"], \"s_range\": [4, 20]}}");
  CommandResult r = Cli("run '" + dir + "/fit.json' --out '" + dir + "/out' --quiet");
  REQUIRE_MESSAGE(r.status == 0, r.output);
  std::ifstream in(dir + "/out/metrics.json");
  std::stringstream ss;
  ss << in.rdbuf();
  Json m = Json::parse(ss.str());
  CHECK(m["samples"] == 2000);
  CHECK(m["split"]["train"] == 1000);
  CHECK(m["best_s"].get<int>() >= 4);
  CHECK(m["best_s"].get<int>() <= 20);
  CHECK(m["test"]["rmse"][0].get<double>() < 0.02);
  // The model is an artifact: it loads and predicts the function.
  auto model = cicada::numerics::RbfNetwork::Load(dir + "/out/model.json");
  CHECK(model.inputs() == 2);
  CHECK(model.centres_count() == m["centres"].get<int>());
  Eigen::RowVectorXd x(2);
  x << 0.3, -0.4;
  CHECK(model.Predict(x)[0] == doctest::Approx(std::sin(0.6) * std::cos(0.4) + 0.15).epsilon(0.03));
  CHECK(Exists(dir + "/out/selection.csv"));
}

TEST_CASE("fit: unknown columns and a bad s range are refused with hints") {
  std::string dir = TempDir("fitbad");
  WriteFile(dir + "/data.csv", SmoothData(50));
  WriteFile(dir + "/fit.json",
            "{\"task\": {\"kind\": \"fit\", \"data\": \"data.csv\", \"inputs\": [\"x1\", \"x3\"], \"outputs\": [\"y\"],"
            " \"s_range\": [10, 4]}}");
  CommandResult r = Cli("validate '" + dir + "/fit.json'");
  CHECK(r.status == 2);
  CHECK(r.output.find("no column 'x3'") != std::string::npos);
  CHECK(r.output.find("did you mean 'x1'") != std::string::npos);
  CHECK(r.output.find("s_range") != std::string::npos);
  WriteFile(dir + "/fit2.json", "{\"task\": {\"kind\": \"fit\", \"data\": \"missing.csv\", \"inputs\": [\"a\"], \"outputs\": [\"b\"]}}");
  r = Cli("validate '" + dir + "/fit2.json'");
  CHECK(r.status == 2);
  CHECK(r.output.find("missing.csv") != std::string::npos);
}
