// Private: a cooperative optimizer's per-swarm convergence, as a CSV and a plot.
#pragma once

#include <string>
#include <vector>

#include "cicada/runtime/json_document.hpp"
#include "cicada/runtime/run_folder.hpp"

namespace cicada::runtime {

// A cooperative optimizer's per-swarm histories (report["swarms"][q]["history"][g]["best"]): the
// mean over `reports` of each swarm's best per generation, written as <stem>.csv and plotted as
// <stem>.png (the thesis's Fig. 28), each swarm labelled by its group's name. Returns false (and
// writes nothing) when the reports carry no swarm histories.
bool WriteSwarmHistories(RunFolder& folder, const std::vector<const Json*>& reports,
                         const std::vector<std::string>& group_names, const std::string& stem);

}  // namespace cicada::runtime
