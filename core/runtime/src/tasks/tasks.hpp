// Private: the tasks a run can be (tune, compare, fit), as the experiment and the distributed
// ranks start them. Simulate is the experiment's own (config/experiment.cpp).
#pragma once

#include "cicada/runtime/experiment.hpp"
#include "cicada/runtime/run_folder.hpp"

namespace cicada::runtime {

class Checkpoint;  // checkpoint.hpp
Json RunTune(const Experiment& e, RunFolder& folder, const RunOptions& ro, Checkpoint& checkpoint);
Json RunCompare(const Experiment& e, RunFolder& folder, const RunOptions& ro, Checkpoint& checkpoint);
// A rank other than 0 of a distributed run: the task's workers, serving until rank 0 stops them.
class Distribution;
void ServeTune(const Experiment& e, Distribution& d);
void ServeCompare(const Experiment& e, Distribution& d);
FitSpec ParseFit(const JsonDocument& doc, const RunOptions& ro);
Json RunFit(const Experiment& e, RunFolder& folder, const RunOptions& ro);

}  // namespace cicada::runtime
