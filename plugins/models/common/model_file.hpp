// A model file (the model.json a fit task writes) loaded for a model block's parameter, every
// refusal naming the parameter and the file: missing, unreadable, not an RBF model, or of
// another size than the block's ports. Called from configure, which `cicada validate` runs too.
// `size_rule` says what size the caller needs, when a wrong size needs more than the numbers
// (default: "the parameters inputs and outputs say I and O").
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>

#include "cicada/numerics/learning/rbf_network.hpp"

namespace cicada_models {

inline cicada::numerics::RbfNetwork LoadModelFile(const std::string& param, const std::string& path, int inputs,
                                                  int outputs, std::string size_rule = "") {
  if (path.empty()) throw std::invalid_argument("parameter '" + param + "' is empty: name a model.json");
  std::error_code ec;
  std::string where = "parameter '" + param + "' = '" + path + "'";
  if (std::filesystem::path(path).is_relative())
    where += " (" + std::filesystem::absolute(path, ec).lexically_normal().string() + ")";
  if (std::filesystem::is_directory(path, ec))
    throw std::invalid_argument(where + ": is a folder, not a model file");
  if (!std::filesystem::is_regular_file(path, ec))
    throw std::invalid_argument(where + ": no such model file");
  cicada::numerics::RbfNetwork net;
  try {
    net = cicada::numerics::RbfNetwork::Load(path);
  } catch (const std::exception& e) {
    throw std::invalid_argument(where + ": not a valid RBF model: " + e.what());
  }
  if (size_rule.empty())
    size_rule = "the parameters inputs and outputs say " + std::to_string(inputs) + " and " + std::to_string(outputs);
  if (net.inputs() != inputs || net.outputs() != outputs)
    throw std::invalid_argument(where + ": the network has " + std::to_string(net.inputs()) + " inputs and " +
                                std::to_string(net.outputs()) + " outputs; " + size_rule);
  return net;
}

}  // namespace cicada_models
