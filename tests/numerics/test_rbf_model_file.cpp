// The model file reader (RbfNetwork::FromJson) on malformed files: every one is refused with a
// std::invalid_argument that names the problem, never another exception, a crash or an
// allocation the file does not justify. Reproducers found by fuzzing (tests/fuzz/fuzz_rbf_model)
// live in tests/fuzz/crashes/rbf_model/ and are replayed here.
#include <doctest/doctest.h>

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include <filesystem>

#include "cicada/numerics/learning/rbf_network.hpp"

using cicada::numerics::RbfNetwork;

namespace {

// What the fuzz harness checks: a read network predicts, or the reader refuses with
// std::invalid_argument. Anything else escapes and fails the test.
bool ReadsOrRefuses(const std::string& text) {
  try {
    const RbfNetwork net = RbfNetwork::FromJson(text);
    (void)net.Predict(net.scaling().min.transpose());
    return true;
  } catch (const std::invalid_argument&) {
    return false;
  }
}

std::string Model(const std::string& members) {
  return R"({"format": "cicada.rbf", "version": 1, "activation": "thin_plate_log1p", )" + members + "}";
}

}  // namespace

TEST_CASE("model file reader: every fuzzing reproducer is read or refused, nothing else") {
  const std::filesystem::path dir = std::filesystem::path(CICADA_SOURCE_DIR) / "tests/fuzz/crashes/rbf_model";
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    std::ifstream in(entry.path().string(), std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    INFO(entry.path().string());
    CHECK_NOTHROW((void)ReadsOrRefuses(text.str()));
    ++files;
  }
  CHECK(files > 0);
}

TEST_CASE("model file reader: a member of the wrong type is refused by name, not by the JSON library") {
  const std::string body = R"("outputs": 1, "input_min": [0], "input_max": [1], "centres": [[0.5]], "weights": [[2]])";
  CHECK(ReadsOrRefuses(Model(body)));
  auto refused = [](const std::string& text) {
    try {
      RbfNetwork::FromJson(text);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("read");
  };
  // Found by fuzzing: "format" a number made the library's type_error escape.
  CHECK(refused(R"({"format": 1})") == "RbfNetwork JSON: not a cicada.rbf document");
  CHECK(refused(R"({"format": "cicada.rbf", "version": "1"})") ==
        "RbfNetwork JSON: version must be a whole number from 0 to 2147483647");
  CHECK(refused(R"({"format": "cicada.rbf", "version": 1, "activation": 5})") ==
        "RbfNetwork JSON: activation must be a string");
  // Out of int's range: converting 1e20 to int was undefined behaviour.
  CHECK(refused(Model(body + R"(, "fuzzy_sets": 1e20)")) ==
        "RbfNetwork JSON: fuzzy_sets must be a whole number from 0 to 2147483647");
  CHECK(refused(Model(R"("outputs": "1", "input_min": [0], "input_max": [1], "centres": [[0.5]], "weights": [[2]])")) ==
        "RbfNetwork JSON: outputs must be a whole number from 1 to 2147483647");
  CHECK(refused(Model(R"("outputs": -1, "input_min": [0], "input_max": [1], "centres": [[0.5]], "weights": [[2]])")) ==
        "RbfNetwork JSON: outputs must be a whole number from 1 to 2147483647");
}

TEST_CASE("model file reader: sizes the file does not hold are refused before anything is allocated") {
  // 2^31 - 1 outputs with one weight: refused by the row check, not after allocating 16 GB.
  CHECK_THROWS_WITH_AS(
      RbfNetwork::FromJson(Model(R"("outputs": 2147483647, "input_min": [0], "input_max": [1], "centres": [[0.5]], "weights": [[2]])")),
      "RbfNetwork JSON: weights row 0 has the wrong length", std::invalid_argument);
  // Without a centre nothing bounds the outputs: a network read so would allocate them at Predict.
  CHECK_THROWS_WITH_AS(
      RbfNetwork::FromJson(Model(R"("outputs": 2147483647, "input_min": [0], "input_max": [1], "centres": [], "weights": [])")),
      "RbfNetwork JSON: a network needs at least one input and one centre", std::invalid_argument);
  CHECK_THROWS_WITH_AS(
      RbfNetwork::FromJson(Model(R"("outputs": 1, "input_min": [], "input_max": [], "centres": [[]], "weights": [[1]])")),
      "RbfNetwork JSON: a network needs at least one input and one centre", std::invalid_argument);
}
