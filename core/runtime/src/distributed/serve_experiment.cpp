// A rank other than 0: the task's workers, serving rank 0 until it stops them. Tasks that do not
// spread (simulate, fit) run on rank 0 alone; the other ranks only wait for the stop.
#include "cicada/runtime/distribution.hpp"
#include "cicada/runtime/experiment.hpp"
#include "tasks/tasks.hpp"

namespace cicada::runtime {

void ServeExperiment(const Experiment& e, Distribution& d) {
  try {
    if (e.task.kind == "tune") return ServeTune(e, d);
    if (e.task.kind == "compare") return ServeCompare(e, d);
  } catch (const std::exception& err) {  // set-up failed here (a component's create or init)
    return d.ServeFailed(err.what());
  }
  d.Serve(nullptr, {});
}

}  // namespace cicada::runtime
