// libFuzzer harness for the model file reader (the model.json of a fit task, read by the
// rbf_model block). Any text is either a network that predicts and writes itself back
// unchanged, or a std::invalid_argument; anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "cicada/numerics/learning/rbf_network.hpp"

using cicada::numerics::RbfNetwork;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  RbfNetwork net;
  try {
    net = RbfNetwork::FromJson(text);
  } catch (const std::invalid_argument&) {
    return 0;  // a refusal
  }
  (void)net.Predict(net.scaling().min.transpose());
  // What was read is what is written: a second read gives the same document.
  const std::string written = net.ToJson();
  if (RbfNetwork::FromJson(written).ToJson() != written) std::abort();
  return 0;
}
