#include "tasks/loop_kernel_choice.hpp"

#include <cstdio>

namespace cicada::runtime {

std::shared_ptr<const LoopKernel> MakeLoopKernel(const Plan& plan, const ObjectiveSpec& objective, const GraphInstance& g,
                                                 bool quiet) {
  if (plan.loop == "generic") return nullptr;
  auto decline = [&](const std::string& why) -> std::shared_ptr<const LoopKernel> {
    if (plan.loop == "kernel") throw RunError("simulation.loop = \"kernel\": " + why);
    if (!quiet) std::fprintf(stderr, "%s: generic loop (no loop kernel: %s)\n", plan.name.c_str(), why.c_str());
    return nullptr;
  };
  // The kernel accumulates the objective's tracking sums itself: a scalar pair is needed.
  if (objective.metric == "signal") return decline("the objective reads a signal's final value, not a tracking pair");
  TrackingMetrics probe(objective.pair);
  StepObserver::ScalarTracking fused;
  if (!probe.FusedScalarTracking(&fused)) return decline("the objective's tracking pair is not scalar");
  const LoopKernelSpec spec = g.LoopKernelFor(&fused);
  if (spec.source.empty()) return decline(spec.why);
  try {
    return LoopKernel::Compile(spec, LoopKernel::DefaultDir());
  } catch (const RunError& err) {
    if (plan.loop == "kernel") throw;
    return decline(err.what());
  }
}

std::shared_ptr<const LoopKernel> AttachLoopKernel(const Plan& plan, const ObjectiveSpec& objective,
                                                   const std::vector<std::unique_ptr<GraphInstance>>& graphs,
                                                   bool quiet) {
  if (graphs.empty()) return nullptr;
  std::shared_ptr<const LoopKernel> kernel = MakeLoopKernel(plan, objective, *graphs[0], quiet);
  if (kernel)
    for (auto& g : graphs) g->UseLoopKernel(kernel);
  return kernel;
}

}  // namespace cicada::runtime
