// Every file and folder an experiment reads, so that its --out target never holds one of them
// (docs/experiments.md, "Results"): a run replaces its target as a whole, and would delete them.
#pragma once

#include <vector>

#include "cicada/runtime/experiment.hpp"
#include "cicada/runtime/output_target.hpp"

namespace cicada::runtime {

// The config file, a fit task's data, the compare baselines' config files, the plugin_paths, and
// every string parameter of every component and model of every graph the task flies whose value
// names something that exists (plugins resolve their file parameters against the working
// directory, and the descriptors do not say which strings are paths: a string that names an
// existing file or folder is taken for one). Each names who reads it.
std::vector<RunInput> InputsOf(const Experiment& e);

}  // namespace cicada::runtime
