// The `run` command's options and its ending, shared by the cicada and cicada-mpi hosts so that
// both take the same command line and say the same things.
#pragma once

#include <cstdint>
#include <functional>
#include <ostream>
#include <string>

#include <CLI/CLI.hpp>

#include "cicada/runtime/experiment.hpp"

namespace cicada::host {

constexpr int kRunFailed = 1;
constexpr int kBadInput = 2;

struct RunCommand {
  runtime::RunOptions ro;
  std::string config, out_dir;
  std::string plots = "html";  // --plots: into ro.plots by ApplyRunCommand
  int threads = 0;
  uint64_t seed = 0;
  CLI::Option* threads_opt = nullptr;
  CLI::Option* seed_opt = nullptr;
};

// Adds `run CONFIG [--out DIR] [--set k=v]... [--threads N] [--seed S] [--plots P] [--quiet] [--resume]`.
CLI::App* AddRunCommand(CLI::App& app, RunCommand& rc);
// After parsing: --threads and --seed into rc.ro (only when given), and --plots.
void ApplyRunCommand(RunCommand& rc);
// The one-line summary of a finished run on stderr (unless quiet), and the unspent-budget note.
void SayDone(const runtime::Experiment& e, const runtime::Json& m, const RunCommand& rc);
// Runs body and turns what it throws into a message on `err` and the exit status (1 a run failed,
// 2 bad input, 128 + signal when stopped).
int ReportErrors(const std::function<int()>& body, std::ostream& err);

}  // namespace cicada::host
