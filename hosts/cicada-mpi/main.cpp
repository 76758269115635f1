// cicada-mpi — `cicada run` over the ranks of an MPI job, with the numbers of one process.
//
//   mpirun -n N cicada-mpi run CONFIG.json [--out DIR] [--set path=value]... [--threads N] [--seed S] [--quiet] [--resume]
//
// Every rank parses the same command line and loads the same experiment; rank 0 runs the task,
// the others evaluate for it (distribution.hpp) and write nothing. Rank 0 alone prints and
// writes the run folder. Exit status as cicada's (0, 1 a run failed, 2 bad input); mpirun
// passes rank 0's on. docs/mpi.md.
#include <cstdlib>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>

#include "cicada/runtime/distribution.hpp"
#include "cicada/runtime/experiment.hpp"
#include "cicada/runtime/interrupt.hpp"
#include "mpi_transport.hpp"
#include "run_command.hpp"

using namespace cicada::runtime;
using namespace cicada::host;

namespace {

// What one rank loaded: the experiment, or the status and message of why not.
struct Loaded {
  std::optional<Experiment> experiment;
  int status = 0;
  std::string error;
};

// Parses and loads on this rank. Only rank 0 prints (help, diagnostics); another rank keeps the
// text for the start-up check, so that N ranks do not print one mistake N times.
Loaded Load(int argc, char** argv, bool root, RunCommand& rc, PluginRegistry& registry) {
  CLI::App app{"cicada-mpi: run a cicada experiment across the ranks of an MPI job"};
  app.require_subcommand(1);
  AddRunCommand(app, rc);
  Loaded l;
  std::ostringstream quiet_err;
  std::ostream& err = root ? std::cerr : quiet_err;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    l.status = root ? (app.exit(e) == 0 ? 0 : kBadInput) : (e.get_exit_code() == 0 ? 0 : kBadInput);
    l.error = root ? "bad command line" : e.what();
    if (l.error.empty()) l.error = "nothing to run";
    return l;
  }
  ApplyRunCommand(rc);
  if (!root) rc.ro.quiet = true;
  l.status = ReportErrors([&] {
    l.experiment.emplace(LoadExperiment(rc.config, rc.ro, registry));
    return 0;
  }, err);
  if (l.status != 0) l.error = root ? "see above" : quiet_err.str();
  return l;
}

// CICADA_MPI_HAND_OUT: how a tune's batches go out (docs/mpi.md). Unset or "auto": rank 0 times
// even slices and chunks and keeps the faster; "static" or "dynamic" force one way, to diagnose
// or to measure.
bool SetHandOut(Distribution& d) {
  const char* v = std::getenv("CICADA_MPI_HAND_OUT");
  const std::string mode = v ? v : "";
  if (mode.empty() || mode == "auto") d.SetHandOut(HandOutMode::Auto);
  else if (mode == "static") d.SetHandOut(HandOutMode::Static);
  else if (mode == "dynamic") d.SetHandOut(HandOutMode::Dynamic);
  else {
    std::cerr << "error: CICADA_MPI_HAND_OUT='" << mode << "': expected auto, static or dynamic\n";
    return false;
  }
  return true;
}

// Rank 0: the run, then the stop for the other ranks on every path.
int RunRoot(const Experiment& e, RunCommand& rc, Distribution& d) {
  if (!SetHandOut(d)) {
    d.Stop();
    return kBadInput;
  }
  if (d.size() > 1) rc.ro.distribution = &d;
  if (const std::string crowded = d.CrowdedRanks(e.task.threads); !crowded.empty())
    std::cerr << "warning: " << crowded << "\n";
  if (rc.out_dir.empty()) rc.out_dir = "runs/" + e.plan.name;
  const int status = ReportErrors([&] {
    const Json m = RunExperiment(e, rc.out_dir, rc.ro);
    SayDone(e, m, rc);
    return 0;
  }, std::cerr);
  d.Stop();
  return status;
}

// `cicada-mpi validate` (or new, plugins, describe, simulate-plant): cicada's commands, which
// need no MPI job. Said by name, with the command that does it, instead of CLI11's "The following
// argument was not expected". Every rank decides alike from its own argv; only rank 0 prints.
int OtherHostsCommand(int argc, char** argv, bool root) {
  static const char* const kCicadaOnly[] = {"validate", "new", "plugins", "describe", "simulate-plant"};
  if (argc < 2) return 0;
  for (const char* command : kCicadaOnly)
    if (std::string(argv[1]) == command) {
      if (root)
        std::cerr << "error: '" << command << "' is a command of cicada, not of cicada-mpi (which only runs: "
                  << "cicada-mpi run CONFIG ...); use: cicada " << command << " ...\n";
      return kBadInput;
    }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  MpiSession mpi(argc, argv);
  if (const int status = OtherHostsCommand(argc, argv, MpiTransport().rank() == 0)) return status;
  InstallStopHandlers();  // mpirun passes SIGINT / SIGTERM on; rank 0 stops between batches
  MpiTransport transport;
  Distribution d(transport);
  RunCommand rc;
  PluginRegistry registry;
  Loaded l = Load(argc, argv, d.root(), rc, registry);
  const std::string verdict = d.StartUp(ComponentFingerprints(registry), l.experiment ? "" : l.error);
  if (!d.root()) {
    if (!verdict.empty()) return l.status;  // rank 0 says why
    std::ostringstream err;
    const int status = ReportErrors([&] {
      ServeExperiment(*l.experiment, d);
      return 0;
    }, err);
    return status;
  }
  if (!l.experiment) return l.status;  // printed by Load
  if (!verdict.empty()) {
    std::cerr << "error: " << verdict << "\n";
    return kBadInput;
  }
  return RunRoot(*l.experiment, rc, d);
}
