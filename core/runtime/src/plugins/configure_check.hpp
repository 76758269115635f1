// Private: the plugins' own checks of their parameters, run at validation. Each block of a plan
// (and each optimizer) is created, configured as `run` will configure it, and destroyed, so that
// what a plugin refuses in configure (a model file that is missing, broken or of the wrong size,
// an inconsistent pair of parameters) is a config error that `validate` reports, naming the
// component, instead of a failed run.
#pragma once

#include <set>
#include <string>
#include <vector>

#include "cicada/runtime/json_document.hpp"
#include "cicada/runtime/plan.hpp"
#include "cicada/runtime/plugin_registry.hpp"

namespace cicada::runtime {

// Errors are located at /components/<name> and prefixed with `who` ("method 'PSO': ") when given;
// `seen` holds the (component, type, parameters) already checked, so a graph derived from another
// configures only what changed.
void CheckBlocksConfigure(const JsonDocument& doc, const Plan& plan, const std::string& who,
                          std::set<std::string>& seen, std::vector<Diagnostic>& errors);

// The models bound to the configured block h (ABI 1.4): each configured, its widths against the
// slot, and the block's bind_models. Errors are located at <at>/models/<slot>.
void CheckModels(const JsonDocument& doc, const PlannedBlock& b, const cicada_block_api* api, cicada_block h,
                 const std::string& at, const std::string& prefix, std::vector<Diagnostic>& errors);

// An optimizer with its resolved parameters; errors are located at `pointer` (its "params").
void CheckOptimizerConfigure(const JsonDocument& doc, const std::string& pointer, const OptimizerFactory& factory,
                             const Json& params, std::vector<Diagnostic>& errors);

}  // namespace cicada::runtime
