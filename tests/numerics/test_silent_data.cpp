// Issue 22, class 8 (numerics half): data that used to be taken silently wrong is refused by name.
// IEEE-123 rows listed twice, a UTF-8 byte-order mark, a base power flow that does not converge;
// an RBF model file whose input box is empty, inverted or infinite.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include <doctest/doctest.h>
#include <unistd.h>

#include "cicada/numerics/systems/grid/feeder_data.hpp"
#include "cicada/numerics/systems/grid/feeder_zones.hpp"
#include "cicada/numerics/systems/grid/radial_power_flow.hpp"
#include "cicada/numerics/learning/rbf_network.hpp"

using namespace cicada::numerics;
namespace fs = std::filesystem;

namespace {

const std::string kData = std::string(CICADA_SOURCE_DIR) + "/plugins/objectives/ieee123_orpf/data";

// A copy of the IEEE-123 folder with `from` replaced by `to` in one file.
struct Edited {
  fs::path dir;
  Edited(const std::string& file, const std::string& from, const std::string& to) {
    dir = fs::temp_directory_path() / ("cicada_silent_" + std::to_string(::getpid()) + "_" + file);
    fs::remove_all(dir);
    fs::create_directories(dir);
    for (auto& e : fs::directory_iterator(kData)) fs::copy_file(e.path(), dir / e.path().filename());
    std::ifstream in(dir / file);
    std::stringstream ss;
    ss << in.rdbuf();
    std::string text = ss.str();
    const auto at = text.find(from);
    REQUIRE(at != std::string::npos);
    text.replace(at, from.size(), to);
    std::ofstream(dir / file, std::ios::trunc) << text;
  }
  ~Edited() { fs::remove_all(dir); }
};

// What loading the feeder (and, with zones, its base power flow) says; "" when it works.
std::string Refusal(const Edited& e, bool zones = false) {
  try {
    const auto d = feeder::LoadFeeder(e.dir.string());
    if (zones) ComputeFeederZones(d, BuildRadialNetwork(d));
  } catch (const std::exception& x) {
    return x.what();
  }
  return "";
}

std::string Model(const std::string& box) {
  return R"({"format": "cicada.rbf", "version": 1, "activation": "thin_plate_log1p", "outputs": 1, )" + box +
         R"(, "centres": [[0.5, 0.5]], "weights": [[2]]})";
}

}  // namespace

TEST_CASE("ieee123 rows: a second row with the same key is refused as a second bus row is, naming both lines") {
  struct Case {
    const char *file, *from, *to, *says;
  };
  const Case cases[] = {
      {"capacitors.csv", "C88a,88,0.05", "C83,88,0.05", "capacitors.csv:3: capacitor 'C83' listed twice (first at line 2)"},
      {"regulators.csv", "reg2,0.00625", "reg1,0.00625", "regulators.csv:3: regulator 'reg1' listed twice (first at line 2)"},
      {"scenarios.csv", "\n2,1.02", "\n1,1.02", "scenarios.csv:3: scenario '1' listed twice (first at line 2)"},
      {"pvs.csv", "\n2,10,10", "\n1,10,10", "pvs.csv:3: PV '1' listed twice (first at line 2)"},
  };
  for (const Case& c : cases) {
    INFO(c.file);
    const std::string m = Refusal(Edited(c.file, c.from, c.to));
    INFO(m);
    CHECK(m.find(c.says) != std::string::npos);
  }
}

TEST_CASE("ieee123 rows: a UTF-8 byte-order mark is taken as the other CSV readers take it") {
  for (const char* file : {"buses.csv", "capacitors.csv", "scenarios.csv"}) {
    INFO(file);
    std::ifstream in(kData + "/" + file);
    std::string header;
    std::getline(in, header);
    CHECK(Refusal(Edited(file, header, "\xEF\xBB\xBF" + header)) == "");
  }
}

TEST_CASE("ieee123 base flow: a flow that does not converge names the largest load and impedance with their rows") {
  const std::string m = Refusal(Edited("buses.csv", "\n1,PQ,4.16,0.04,0.02", "\n1,PQ,4.16,400,200"), true);
  INFO(m);
  CHECK(m.find("the base power flow") != std::string::npos);
  CHECK(m.find("the largest load is bus '1' (") != std::string::npos);
  CHECK(m.find("buses.csv:2, 400+200j pu)") != std::string::npos);
  CHECK(m.find("the largest impedance is branch '") != std::string::npos);
}

TEST_CASE("rbf model file: an input box that is empty, inverted or infinite is refused, as asfm_model refuses it") {
  struct Case {
    const char *box, *says;
  };
  const Case cases[] = {
      {R"("input_min": [0, 1], "input_max": [1, 1])", "input_min[1] = 1 must be below input_max[1] = 1"},
      {R"("input_min": [2, 0], "input_max": [1, 1])", "input_min[0] = 2 must be below input_max[0] = 1"},
      {R"("input_min": [0, 0], "input_max": [0.5, -3e-7])", "input_min[1] = 0 must be below input_max[1] = -3e-07"},
      // Lengths first: the box check read input_max past its end (found by .ci/fuzz).
      {R"("input_min": [0, -2.5], "input_max": [1])", "input_min has 2 values and input_max 1"},
      // Non-finite bounds cannot be written in JSON; the parser refuses them first.
      {R"("input_min": [0, 0], "input_max": [1e999, 1])", "number overflow parsing '1e999'"},
  };
  for (const Case& c : cases) {
    INFO(c.box);
    std::string m;
    try {
      RbfNetwork::FromJson(Model(c.box));
    } catch (const std::invalid_argument& e) {
      m = e.what();
    }
    INFO(m);
    CHECK(m.find(c.says) != std::string::npos);
  }
  CHECK_NOTHROW(RbfNetwork::FromJson(Model(R"("input_min": [0, 0], "input_max": [1, 1])")));
}
