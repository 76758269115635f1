// Private: which loop a tuning run's graphs step with (simulation.loop: generic, kernel, auto).
#pragma once

#include <memory>
#include <vector>

#include "cicada/runtime/experiment.hpp"
#include "cicada/runtime/graph_instance.hpp"

namespace cicada::runtime {

// simulation.loop for a tuning run: the loop kernel for the plan (g an instance of it) with the
// objective's tracking pair fused, compiled or found in LoopKernel::DefaultDir(); null for the
// generic loop. "kernel" throws RunError when the graph or objective does not qualify or the
// compiler fails; "auto" then says why on stderr (unless quiet) and returns null.
std::shared_ptr<const LoopKernel> MakeLoopKernel(const Plan& plan, const ObjectiveSpec& objective, const GraphInstance& g,
                                                 bool quiet);
// The same, given to every instance; null when they run the generic loop.
std::shared_ptr<const LoopKernel> AttachLoopKernel(const Plan& plan, const ObjectiveSpec& objective,
                                                   const std::vector<std::unique_ptr<GraphInstance>>& graphs,
                                                   bool quiet);

}  // namespace cicada::runtime
