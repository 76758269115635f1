// tuned.json: a tuned experiment as one to run. The resolved config of the graph that was tuned
// with the best parameters written into its components' params and the task turned into a
// simulate with the tuning objective, so that `cicada run <run folder>/tuned.json` flies the best
// candidate and reports its fitness (docs/results.md, "tuned.json").
#pragma once

#include <string>
#include <vector>

#include "cicada/runtime/experiment.hpp"

namespace cicada::runtime {

// `plan` is the graph that was tuned (a compare method's own graph, or the experiment's), x its
// best tunable values, name the experiment's new name; `e` gives the objective, tracking, divergence penalty and the config's
// folder. Paths in parameters and plugin_paths become absolute, so the file runs from anywhere.
Json TunedConfig(const Experiment& e, const Plan& plan, const std::vector<double>& x, const std::string& name,
                 const Json& provenance);

}  // namespace cicada::runtime
