// Private: one block of a running graph instance, as graph_instance.cpp and graph_events.cpp use it.
#pragma once
#include <memory>
#include <vector>

#include "cicada/block.h"
#include "cicada/runtime/graph_instance.hpp"
#include "graph/model_service.hpp"

namespace cicada::runtime {

struct GraphInstance::Live {
  const cicada_block_api* api = nullptr;
  cicada_block handle = nullptr;
  const PlannedBlock* plan = nullptr;
  std::vector<std::unique_ptr<ModelService>> models;  // this instance's own, one per model slot
};

}  // namespace cicada::runtime
