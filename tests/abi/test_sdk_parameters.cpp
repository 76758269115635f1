// What set_parameters sets through the SDK's block table (block.h): tunable reals, integers
// (rounded) and booleans by slot, vector elements one slot each, and nothing else; and a size may
// name only an integer structural parameter, which set_parameters cannot change.
#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "cicada/block.hpp"

namespace {
namespace sdk_parameters_test {

const cicada_host_info kHost = {sizeof(cicada_host_info), CICADA_ABI_VERSION, CICADA_ABI_VERSION, 0, nullptr, nullptr};

// Slots: 0 gain, 1 steps, 2 clip, 3 offset (fixed), 4 rate (online), 5 width (structural),
// 6 label (string), 7 and 8 w[0], w[1].
class Tuned : public cicada::Controller {
 public:
  static constexpr const char* kName = "test_parameters_tuned";
  static void Declare(cicada::Spec<Tuned>& s) {
    s.Real("gain", &Tuned::gain_, 1.0).Bounds(0, 10).Tunable("g");
    s.Integer("steps", &Tuned::steps_, 1).Bounds(0, 10).Tunable("g");
    s.Boolean("clip", &Tuned::clip_, false).Tunable("g");
    s.Real("offset", &Tuned::offset_, 0.0);
    s.Real("rate", &Tuned::rate_, 0.1).Online();
    s.Integer("width", &Tuned::width_, 2).Bounds(1, 4).Structural();
    s.String("label", &Tuned::label_, "a").Tunable("g");
    s.RealVector("w", &Tuned::w_, "width", 0.0).Bounds(-5, 5).Tunable("g");
    s.Input("u", "width");
    s.Output("y").DependsOn({"u"});
  }
  void DoOutput(double, const double*, const double*, double* y) override { y[0] = 0; }
  double gain_ = 1, offset_ = 0, rate_ = 0.1;
  int steps_ = 1, width_ = 2;
  bool clip_ = false;
  std::string label_;
  std::vector<double> w_;
};

// A port sized by an integer that is tunable, not structural: set_parameters could resize it.
class SizedByTunable : public cicada::Controller {
 public:
  static constexpr const char* kName = "test_parameters_sized_by_tunable";
  static void Declare(cicada::Spec<SizedByTunable>& s) {
    s.Integer("n", &SizedByTunable::n_, 2).Bounds(1, 4).Tunable("g");
    s.Input("u", "n");
    s.Output("y").DependsOn({"u"});
  }
  void DoOutput(double, const double*, const double*, double* y) override { y[0] = 0; }
  int n_ = 2;
};

template <class T>
struct Configured {
  const cicada_block_api* api = cicada::BlockTable<T>::Api();
  cicada_block b = nullptr;
  Configured() {
    REQUIRE(api->create(&kHost, nullptr, &b) == CICADA_OK);
    REQUIRE(api->configure(b, "{}") == CICADA_OK);
  }
  ~Configured() { api->destroy(b); }
  T& obj() { return reinterpret_cast<cicada::Instance<T>*>(b)->obj; }
  // One slot; a refusal's message is kept in error(), and reset makes the instance usable again.
  cicada_status Set(int32_t slot, double value) {
    const cicada_status s = api->set_parameters(b, 1, &slot, &value);
    if (s != CICADA_OK) last_error = api->last_error(b), api->reset(b);
    return s;
  }
  const std::string& error() const { return last_error; }
  std::string last_error;
};

}  // namespace sdk_parameters_test
}  // namespace

using namespace sdk_parameters_test;

TEST_CASE("sdk set_parameters: tunable reals, integers (rounded) and booleans, by slot") {
  Configured<Tuned> c;
  const int32_t slots[] = {0, 1, 2, 7, 8};
  const double values[] = {2.5, 3.6, 1.0, -1.5, 4.0};
  REQUIRE(c.api->set_parameters(c.b, 5, slots, values) == CICADA_OK);
  CHECK(c.obj().gain_ == 2.5);
  CHECK(c.obj().steps_ == 4);
  CHECK(c.obj().clip_);
  CHECK(c.obj().w_ == std::vector<double>{-1.5, 4.0});
  REQUIRE(c.Set(2, 0.0) == CICADA_OK);
  CHECK_FALSE(c.obj().clip_);
}

TEST_CASE("sdk set_parameters: a slot of a parameter that is not tunable is refused, naming it") {
  Configured<Tuned> c;
  CHECK(c.Set(3, 1.0) == CICADA_ERROR);
  CHECK(c.error() == "parameter 'offset' is fixed, not tunable: only configure sets it");
  CHECK(c.obj().offset_ == 0.0);
  CHECK(c.Set(4, 1.0) == CICADA_ERROR);
  CHECK(c.error() == "parameter 'rate' is online, not tunable: only configure sets it");
  CHECK(c.Set(5, 3.0) == CICADA_ERROR);
  CHECK(c.error() == "parameter 'width' is structural, not tunable: only configure sets it");
  CHECK(c.obj().width_ == 2);
  CHECK(c.Set(6, 1.0) == CICADA_ERROR);
  CHECK(c.error().find("'label' is a string") != std::string::npos);
  CHECK(c.Set(9, 1.0) == CICADA_ERROR);
  CHECK(c.error() == "parameter slot 9 out of range");
}

TEST_CASE("sdk sizes: a size may name only an integer structural parameter") {
  const cicada_block_api* api = cicada::BlockTable<SizedByTunable>::Api();
  cicada_block b = nullptr;
  REQUIRE(api->create(&kHost, nullptr, &b) == CICADA_OK);
  CHECK(api->configure(b, "{}") == CICADA_ERROR);
  CHECK(std::string(api->last_error(b)) == "a size refers to 'n', which is not an integer structural parameter");
  api->destroy(b);
}
