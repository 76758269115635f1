#include "run_command.hpp"

#include "cicada/runtime/report.hpp"

#include <cstdio>
#include <new>

#include "cicada/runtime/diagnostics.hpp"
#include "cicada/runtime/interrupt.hpp"
#include "cicada/runtime/message_text.hpp"
#include "cicada/runtime/own_rule_budget.hpp"
#include "cicada/runtime/report.hpp"
#include "cicada/runtime/whole_number.hpp"

namespace cicada::host {

using namespace cicada::runtime;

namespace {

constexpr int64_t kMaxThreadsOption = 1 << 20;  // as task.threads

// A tune whose optimizer stopped by its own rule (generations, stall) before task.max_evaluations
// says so, even with --quiet: the budget the config states was not what ran. (A compare refuses
// that case before running: own_rule_budget.hpp.)
void NoteUnspentBudget(const Experiment& e, const Json& m) {
  const std::optional<OwnRuleStop> stop =
      StoppedByOwnRule(m["evaluations"].get<long>(), static_cast<long>(e.task.max_evaluations), m["optimizer_report"]);
  if (!stop) return;
  std::fprintf(stderr, "note: optimizer '%s' stopped by its own rule%s after %ld of task.max_evaluations %ld\n",
               m["optimizer"].get<std::string>().c_str(), stop->reason_in_brackets().c_str(), stop->ran, stop->budget);
}

}  // namespace

CLI::App* AddRunCommand(CLI::App& app, RunCommand& rc) {
  std::string kinds;
  for (size_t i = 0; i < TaskKinds().size(); ++i)
    kinds += (i == 0 ? "" : i + 1 == TaskKinds().size() ? " or " : ", ") + TaskKinds()[i];
  auto* run = app.add_subcommand("run", "run an experiment: its task.kind is " + kinds);
  run->add_option("config", rc.config, "experiment JSON")->required()->check(CLI::ExistingFile);
  run->add_option("--out", rc.out_dir, "results folder (default runs/<name>)");
  run->add_option("--set", rc.ro.overrides, "override a config value: path.to.key=value (JSON or bare string)");
  // Read as task.threads and task.seed are (whole_number.hpp): 2.0 is 2, out of range is said so,
  // and a seed past 2^64 - 1 is refused rather than saturated.
  const CLI::Validator threads_range(
      [](std::string& v) {
        const WholeNumber w = ReadWholeText(v, 0, kMaxThreadsOption);
        if (w.verdict != WholeNumber::Verdict::kWhole)
          return WholeNumberMessage(w, "--threads", "0", std::to_string(kMaxThreadsOption), " (0 = every core)", v);
        v = std::to_string(w.value);
        return std::string();
      },
      "0.." + std::to_string(kMaxThreadsOption));
  rc.threads_opt = run->add_option("--threads", rc.threads, "worker threads for tuning (0 = all cores)")->transform(threads_range);
  const CLI::Validator seed_range(
      [](std::string& v) {
        const WholeNumber w = ReadUnsignedWholeText(v);
        if (w.verdict != WholeNumber::Verdict::kWhole)
          return WholeNumberMessage(w, "--seed", "0", std::to_string(UINT64_MAX), "", v);
        v = std::to_string(w.unsigned_value);
        return std::string();
      },
      "0..2^64-1");
  rc.seed_opt = run->add_option("--seed", rc.seed, "master seed (overrides task.seed)")->transform(seed_range);
  run->add_option("--plots", rc.plots,
                  "html: report.html (the default); png: gnuplot's .png and .gp files; all: both; none: neither")
      ->check(CLI::IsMember({"html", "png", "all", "none"}));
  run->add_flag("--quiet", rc.ro.quiet, "no progress on stderr");
  run->add_flag("--resume", rc.ro.resume, "continue a killed tune or compare run from its checkpoint");
  run->add_flag("--isolate", rc.ro.isolate,
                "tune and compare: evaluate candidates in child processes, so that a plugin that crashes or hangs "
                "costs a candidate, not the run (as task.isolate: true)");
  return run;
}

void ApplyRunCommand(RunCommand& rc) {
  if (*rc.threads_opt) rc.ro.threads = rc.threads;
  if (*rc.seed_opt) rc.ro.seed = rc.seed;
  rc.ro.plots = ParsePlotSelection(rc.plots, "--plots");
}

void SayDone(const Experiment& e, const Json& m, const RunCommand& rc) {
  if (m["task"] == "tune") NoteUnspentBudget(e, m);
  if (rc.ro.quiet) return;
  const char* name = e.plan.name.c_str();
  const char* out = rc.out_dir.c_str();
  if (m["task"] == "fit")
    std::fprintf(stderr, "%s: s = %d, %d centres, test RMSE %s; model in %s/model.json\n", name, m["best_s"].get<int>(),
                 m["centres"].get<int>(), m["test"]["rmse"].dump().c_str(), out);
  else if (m["task"] == "compare")
    std::fprintf(stderr, "%s: %zu methods x %d runs (%.2f s); table in %s/comparison.md\n", name, m["methods"].size(),
                 m["runs"].get<int>(), m["wall_time_s"].get<double>(), out);
  else if (m.contains("best_fitness"))
    std::fprintf(stderr, "%s: best fitness %.6g after %ld evaluations (%.2f s); results in %s\n", name,
                 m["best_fitness"].get<double>(), m["evaluations"].get<long>(), m["wall_time_s"].get<double>(), out);
  else
    std::fprintf(stderr, "%s: %s; results in %s\n", name, m["outcome"]["reason"].get<std::string>().c_str(), out);
}

int ReportErrors(const std::function<int()>& body, std::ostream& err) {
  try {
    return body();
  } catch (const Interrupted& e) {
    err << e.what() << ": stopped, nothing written (earlier results are untouched)\n";
    return e.exit_code();
  } catch (const ConfigError& e) {
    for (auto& d : e.diagnostics()) err << TerminalText(d.ToString()) << "\n";
    return kBadInput;
  } catch (const RunError& e) {
    err << "error: " << TerminalText(e.what()) << "\n";
    return kRunFailed;
  } catch (const nlohmann::json::exception&) {
    // Values are type-checked where they are read; this is the net under a check still missing,
    // so that the library's own text never reaches the user.
    err << "error: a value has the wrong type (no check names it yet: please report the command)\n";
    return kBadInput;
  } catch (const std::bad_alloc&) {
    // Thrown wherever an allocation failed, so the words say what ran out, not where.
    err << "error: out of memory: the run needed more memory than this machine could give; nothing was written. "
           "The time-series log holds every step of every logged signal (simulation.max_log_mb, "
           "docs/experiments.md): log fewer signals, or use a larger simulation.dt or fewer threads\n";
    return kRunFailed;
  } catch (const std::exception& e) {
    err << "error: " << TerminalText(e.what()) << "\n";
    return kRunFailed;
  }
}

}  // namespace cicada::host
