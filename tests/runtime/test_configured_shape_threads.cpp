// A tune of a shape-configured component's parameter (ABI 1.5) on several threads: each worker
// configures its own instance with every parameter, and the files equal those of one thread.
#include <fstream>
#include <map>
#include <sstream>

#include <boost/filesystem.hpp>
#include <doctest/doctest.h>

#include "shaped_fixture.hpp"

using namespace test;

namespace {

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Every file of a run folder but those that name the thread count or the time taken.
std::map<std::string, std::string> Files(const std::string& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : boost::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name != "metrics.json" && name != "config.resolved.json" && name != "report.html" && boost::filesystem::is_regular_file(e.path()))
      out[name] = ReadAll(e.path().string());
  }
  return out;
}

}  // namespace

TEST_CASE("configured shape threads: a CPSO tune of the file's k gives the same files on 1 and 2 threads") {
  const std::string dir = ShapedFolder("shape-threads", ShapedConfig(R"({"file": "tank.shape", "group": "tank"})", kShapedTune));
  RunOptions ro;
  ro.quiet = true;
  Json metrics[2];
  for (int threads : {1, 2}) {
    ro.threads = threads;
    Experiment e = LoadExperiment(dir + "/config.json", ro, ShapedRegistry());
    metrics[threads - 1] = RunExperiment(e, dir + "/out" + std::to_string(threads), ro);
  }
  CHECK(metrics[0]["threads"] == 1);
  CHECK(metrics[1]["threads"] == 2);
  CHECK(metrics[0]["evaluations"] == 60);
  CHECK(metrics[0]["best_fitness"].get<double>() == metrics[1]["best_fitness"].get<double>());  // bit-identical
  CHECK(metrics[0]["best_parameters_flat"] == metrics[1]["best_parameters_flat"]);
  // The search found k near 2 (y settles at 1/k = 0.5).
  CHECK(metrics[0]["best_parameters_flat"]["plant.k"].get<double>() == doctest::Approx(2.0).epsilon(0.1));
  CHECK(metrics[0]["best_parameters"]["tank"].contains("plant.k"));  // in the group the plugin declared
  const auto one = Files(dir + "/out1"), two = Files(dir + "/out2");
  CHECK(one.size() >= 2);
  for (const auto& [name, text] : one) {
    CAPTURE(name);
    REQUIRE(two.count(name));
    CHECK(text == two.at(name));
  }
}
