// The regressor layout of the NMPC's prediction models as data (eqs. 178, 182-183) and its checks.
#include <doctest/doctest.h>

#include <stdexcept>
#include <string>

#include "cicada/numerics/learning/regressor_layout.hpp"
#include "cicada/numerics/learning/signal_history.hpp"

namespace cn = cicada::numerics;

namespace {
const char* kNarx = R"({"inputs": 1, "outputs": 1, "models": [{"predicts": [0], "regressor": [
  {"signal": "y", "index": 0, "lag": 1}, {"signal": "y", "index": 0, "lag": 2},
  {"signal": "u", "index": 0, "lag": 1}, {"signal": "u", "index": 0, "lag": 2}, {"signal": "u", "index": 0, "lag": 3}]}]})";
const char* kCstr = R"({"inputs": 1, "outputs": 2, "models": [
  {"predicts": [0], "regressor": [{"signal": "u", "index": 0, "lag": 1}, {"signal": "y", "index": 0, "lag": 1}, {"signal": "y", "index": 1, "lag": 1}]},
  {"predicts": [1], "regressor": [{"signal": "u", "index": 0, "lag": 1}, {"signal": "y", "index": 0, "lag": 1}, {"signal": "y", "index": 1, "lag": 1}]}]})";

std::string ErrorOf(const std::string& json) {
  try {
    cn::RegressorLayout::FromJson(json);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("regressor layout: the NARX (eq. 178) and CSTR (eqs. 182-183) layouts read from JSON") {
  const auto narx = cn::RegressorLayout::FromJson(kNarx);
  CHECK(narx.models() == 1);
  CHECK(narx.max_input_lag() == 3);
  CHECK(narx.max_output_lag() == 2);
  CHECK(narx.model(0).regressor[4].signal == cn::Signal::Input);
  CHECK(narx.model(0).regressor[4].lag == 3);
  const auto cstr = cn::RegressorLayout::FromJson(kCstr);
  CHECK(cstr.models() == 2);
  CHECK(cstr.model(1).predicts == std::vector<int>{1});
  CHECK(cstr.model(1).regressor[2].index == 1);
  CHECK_NOTHROW(cstr.CheckModel(0, 3, 1));
}

TEST_CASE("regressor layout: bad layouts are refused with the JSON pointer or the model named") {
  std::string narx = kNarx;
  CHECK(ErrorOf(std::string(kNarx).replace(narx.find("\"lag\": 3"), 8, "\"lag\": 0")) ==
        "regressor layout /models/0/regressor/4/lag: must be an integer in [1, 1000]");
  CHECK(ErrorOf(std::string(kNarx).replace(narx.find("\"u\""), 3, "\"x\"")) ==
        "regressor layout /models/0/regressor/2/signal: must be \"u\" (an input) or \"y\" (an output)");
  CHECK(ErrorOf(R"({"inputs": 1, "outputs": 2, "models": [{"predicts": [0], "regressor": [{"signal": "u", "index": 0, "lag": 1}]}]})") ==
        "regressor layout: no prediction model predicts y1");
  CHECK(ErrorOf(R"({"inputs": 1, "outputs": 1, "models": [{"predicts": [0], "regressor": [{"signal": "u", "index": 1, "lag": 1}]}]})")
            .find("prediction model 0, regressor entry 0: u1 does not exist") != std::string::npos);
  CHECK(ErrorOf(R"({"inputs": 1, "outputs": 1, "models": [{"predicts": [0], "regressor": [{"signal": "u", "index": 0, "lag": 1}]},
                   {"predicts": [0], "regressor": [{"signal": "u", "index": 0, "lag": 1}]}]})") ==
        "regressor layout: y0 is predicted by both prediction model 0 and prediction model 1");
  CHECK(ErrorOf("{\"inputs\": 1,") .find("not valid JSON") != std::string::npos);
}

TEST_CASE("regressor layout: a model whose sizes do not fit its slot is refused") {
  const auto cstr = cn::RegressorLayout::FromJson(kCstr);
  CHECK_THROWS_WITH_AS(cstr.CheckModel(1, 2, 1, "cA/T models"),
                       "cA/T models: prediction model 1 (predicts y1) has 2 inputs; its regressor in the layout has 3 entries",
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(cstr.CheckModel(0, 3, 2), "prediction model 0 (predicts y0) has 2 outputs; the layout has it predict 1",
                       std::invalid_argument);
}

TEST_CASE("signal history: the target regressor of the newest output follows the lags") {
  const auto narx = cn::RegressorLayout::FromJson(kNarx);
  cn::SignalHistory h(narx);
  const double y0 = 0, u0 = 0;
  h.Fill(&y0, &u0);
  // k = 1..4: y(k) = 10 k, u(k) = k.
  for (int k = 1; k <= 4; ++k) {
    const double y = 10.0 * k, u = k;
    h.PushOutput(&y);
    if (k < 4) h.PushInput(&u);
  }
  // Target y(4): [y(3), y(2), u(3), u(2), u(1)].
  double x[5];
  h.TargetRegressor(narx, 0, x);
  CHECK(x[0] == 30);
  CHECK(x[1] == 20);
  CHECK(x[2] == 3);
  CHECK(x[3] == 2);
  CHECK(x[4] == 1);
  CHECK(h.output(0, 0) == 40);
  CHECK(h.input(0, 0) == 3);
  // The u(3) just pushed was in fact 7 (an excitation added to it): only the newest input changes.
  const double applied = 7;
  h.ReplaceNewestInput(&applied);
  h.TargetRegressor(narx, 0, x);
  CHECK(x[2] == 7);
  CHECK(x[3] == 2);
  CHECK(x[4] == 1);
  CHECK(h.input(0, 0) == 7);
}
