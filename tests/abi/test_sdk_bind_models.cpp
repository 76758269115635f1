// bind_models through the SDK's block table (block.h 1.4): refs are matched to the declared slots
// by name, whatever their order, and BoundModel(i) follows the declaration order.
#include <doctest/doctest.h>

#include <string>

#include "cicada/block.hpp"

namespace {
namespace sdk_bind_models_test {

const cicada_host_info kHost = {sizeof(cicada_host_info), CICADA_ABI_VERSION, CICADA_ABI_VERSION, 0, nullptr, nullptr};

class TwoSlots : public cicada::Controller {
 public:
  static constexpr const char* kName = "test_bind_two_slots";
  static void Declare(cicada::Spec<TwoSlots>& s) {
    s.ModelSlot("first").Inputs(1).Outputs(1);
    s.ModelSlot("second").Inputs(2).Outputs(1);
    s.Input("u");
    s.Output("y").DependsOn({"u"});
  }
  void DoOutput(double, const double*, const double*, double* y) override { y[0] = 0; }
};

cicada_status Predict(cicada_model, int32_t, const double*, int32_t, double*, int32_t) { return CICADA_OK; }
cicada_status Learn(cicada_model, int32_t, const double*, int32_t, const double*, int32_t) { return CICADA_OK; }
int32_t Size(cicada_model) { return -1; }
const char* Error(cicada_model) { return ""; }
const cicada_model_api kModelApi = {sizeof(cicada_model_api), CICADA_ABI_VERSION, &Predict, nullptr, &Learn, &Size, &Error};

cicada_model_ref Ref(const char* slot, int32_t n_inputs) {
  return cicada_model_ref{sizeof(cicada_model_ref), CICADA_ABI_VERSION, slot, n_inputs, 1, 0, 0, &kModelApi, nullptr};
}

}  // namespace sdk_bind_models_test
}  // namespace

using namespace sdk_bind_models_test;

TEST_CASE("sdk bind_models: refs match slots by name, in any order") {
  const cicada_block_api* api = cicada::BlockTable<TwoSlots>::Api();
  cicada_block b = nullptr;
  REQUIRE(api->create(&kHost, nullptr, &b) == CICADA_OK);
  REQUIRE(api->configure(b, "{}") == CICADA_OK);
  const cicada_model_ref reversed[] = {Ref("second", 2), Ref("first", 1)};
  REQUIRE(api->bind_models(b, 2, reversed) == CICADA_OK);
  cicada::Block& blk = reinterpret_cast<cicada::Instance<TwoSlots>*>(b)->obj;
  CHECK(blk.BoundModel(0).Slot() == "first");
  CHECK(blk.BoundModel(1).Slot() == "second");
  CHECK(blk.BoundModel("second").Inputs() == 2);
  SUBCASE("a slot without its ref is refused, naming the slot") {
    const cicada_model_ref twice[] = {Ref("second", 2), Ref("second", 2)};
    CHECK(api->bind_models(b, 2, twice) == CICADA_ERROR);
    CHECK(std::string(api->last_error(b)) == "bind_models: no model for slot 'first'");
  }
  api->destroy(b);
}
