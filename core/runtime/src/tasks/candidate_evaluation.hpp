// Private: one candidate's fitness, from one simulation of a graph with its tunables set.
#pragma once

#include "cicada/runtime/experiment.hpp"
#include "cicada/runtime/graph_instance.hpp"
#include "cicada/runtime/optimizer_driver.hpp"

namespace cicada::runtime {

// Simulates one candidate on a graph and returns its (penalised) fitness; throws RunError when a
// component fails.
CandidateResult EvaluateCandidate(const Experiment& e, GraphInstance& g, const double* x);
// The same for any graph instance and objective (resolved on that instance's plan): x = nullptr
// keeps the tunables as they are (a fresh instance: the configured values); `extra`, if given,
// sees every step too (tracking metrics of the same flight).
struct Evaluated {
  CandidateResult candidate;
  Outcome outcome;
};
Evaluated EvaluateOn(const ObjectiveSpec& objective, double divergence_penalty, GraphInstance& g, const double* x,
                     StepObserver* extra = nullptr);

}  // namespace cicada::runtime
