// cicada — run, check and inspect experiments.
//
//   cicada run CONFIG.json [--out DIR] [--set path=value]... [--threads N] [--seed S] [--quiet] [--resume]
//   cicada validate CONFIG.json [--set path=value]...
//   cicada plugins [--json]
//   cicada runs [DIR] [--json]   (DIR: default runs/)
//   cicada report DIR            (a run folder: DIR/report.html; a folder of runs: DIR/index.html)
//   cicada describe NAME | FILE   (FILE: one a component opens, e.g. tank.fmu)
//   cicada simulate-plant NAME --input u.csv --out y.csv [--params JSON] [--dt S] [--t-end S]
//                         [--integrator I] [--rtol R] [--atol A]
//   cicada new KIND NAME [--dir DIR]
//   cicada export-fmu CONFIG COMPONENT --out X.fmu [--from RUN_DIR]
//   cicada --version
//
// Exit status: 0 success, 1 a run failed, 2 bad input (config, plugin, command line, --out),
// 128 + signal when stopped by SIGHUP (129), SIGINT (130) or SIGTERM (143).
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <CLI/CLI.hpp>

#include "cicada/runtime/component_summary.hpp"
#include "cicada/runtime/experiment.hpp"
#include "cicada/runtime/interrupt.hpp"
#include "cicada/runtime/provenance.hpp"
#include "cicada/runtime/report.hpp"
#include "cicada/runtime/run_list.hpp"
#include "cicada/runtime/simulate_plant.hpp"
#ifdef CICADA_HAVE_FMU_EXPORT
#include "export_fmu.hpp"
#endif
#include "run_command.hpp"
#include "scaffold.hpp"

using namespace cicada::runtime;

namespace {

using cicada::host::kBadInput;

std::string AbiString(uint32_t v) {
  return std::to_string(CICADA_ABI_MAJOR_OF(v)) + "." + std::to_string(CICADA_ABI_MINOR_OF(v));
}

// The version, and the plugin ABI range this host accepts (what it offers plugins at load).
std::string VersionText() {
  const cicada_host_info* h = PluginRegistry::HostInfo();
  const Json build = BuildProvenance();  // the commit and compiler that built this binary
  return std::string("cicada ") + CICADA_VERSION + " (build " + build["build_commit"].get<std::string>() + ", " +
         build["compiler"]["id"].get<std::string>() + " " + build["compiler"]["version"].get<std::string>() + ")" +
         "\nplugin ABI " + AbiString(h->abi_version) + " (loads plugins of ABI " +
         AbiString(h->abi_min_version) + " to " + AbiString(h->abi_version) + ")";
}

// "simlate" -> simulate-plant: a command is also matched by its first word, so a typo of
// "simulate" finds "simulate-plant". The same threshold as NearestHint.
std::string NearestCommand(const std::string& word, const std::vector<std::string>& commands) {
  std::string best;
  size_t best_d = SIZE_MAX;
  for (const std::string& c : commands) {
    size_t d = std::min(EditDistance(word, c), EditDistance(word, c.substr(0, c.find('-'))));
    if (d < best_d) best_d = d, best = c;
  }
  return best_d <= std::max<size_t>(2, word.size() / 3) ? best : "";
}

// argv[1] when it is neither an option nor a command: say so before CLI11, which would only say
// that a command is required.
int UnknownCommand(CLI::App& app, const std::string& word) {
  std::vector<std::string> names;
  std::string list;
  for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    names.push_back(sub->get_name());
    list += (list.empty() ? "" : ", ") + sub->get_name();
  }
  const std::string near = NearestCommand(word, names);
  std::cerr << "unknown command '" << word << "'" << (near.empty() ? "" : " (did you mean '" + near + "'?)")
            << "; the commands are " << list << " (cicada --help)\n";
  return kBadInput;
}

bool IsCommand(CLI::App& app, const std::string& word) {
  for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
    if (sub->check_name(word)) return true;
  return false;
}

std::string JoinKinds(const std::vector<std::string>& kinds, const char* last) {
  std::string s;
  for (size_t i = 0; i < kinds.size(); ++i) s += (i == 0 ? "" : i + 1 == kinds.size() ? last : ", ") + kinds[i];
  return s;
}

// A path as one shell word, quoted only when it needs to be, so that printed commands paste as is.
std::string ShellWord(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_./-+=:,@%") ==
                        std::string::npos)
    return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

int main(int argc, char** argv) {
  InstallStopHandlers();  // a signal stops at the next safe point; what was half written goes
  CLI::App app{"cicada: computational-intelligence control experiments"};
  app.require_subcommand(1);
  app.set_version_flag("--version", VersionText(), "print the version and the plugin ABI range, then exit");

  cicada::host::RunCommand rc;
  RunOptions& ro = rc.ro;
  std::string& config = rc.config;
  auto* run = cicada::host::AddRunCommand(app, rc);

  auto* validate = app.add_subcommand("validate", "check an experiment without running it");
  validate->add_option("config", config, "experiment JSON")->required();
  validate->add_option("--set", ro.overrides, "override a config value");

  bool as_json = false;
  auto* plugins = app.add_subcommand("plugins", "list the components of every plugin found");
  plugins->add_flag("--json", as_json, "machine-readable output");

  std::string runs_dir = "runs";
  auto* runs = app.add_subcommand("runs", "list the run folders under DIR: complete, resumable, stale partial");
  runs->add_option("dir", runs_dir, "folder of runs (default runs/)");
  runs->add_flag("--json", as_json, "machine-readable output");

  std::string report_dir;
  auto* report = app.add_subcommand("report", "write DIR/report.html from a run folder's files, or DIR/index.html for a folder of runs");
  report->add_option("dir", report_dir, "a run folder, or a folder of runs (runs/)")->required();

  std::string name;
  auto* describe = app.add_subcommand("describe", "print a component's descriptor");
  describe->add_option("name", name, "component name, or a file a component opens (e.g. tank.fmu)")->required();

  SimulatePlantOptions sp;
  std::string params_json;
  double dt = 0, t_end = 0;
  auto* simp = app.add_subcommand("simulate-plant", "open-loop simulation of a plant from an input table");
  simp->add_option("name", sp.plant, "plant component name")->required();
  simp->add_option("--input", sp.input_csv, "CSV: t, u_1..u_n (zero-order hold)")->required()->check(CLI::ExistingFile);
  simp->add_option("--out", sp.output_csv, "CSV to write: t, outputs")->required();
  simp->add_option("--params", params_json, "plant parameters as a JSON object");
  auto* dt_opt = simp->add_option("--dt", dt, "output sample period [s]");
  auto* tend_opt = simp->add_option("--t-end", t_end, "end time [s] (default: the table's last time)");
  simp->add_option("--integrator", sp.integrator, "auto | cvode | arkode | rk4");
  double rtol = 0, atol = 0;
  auto* rtol_opt = simp->add_option("--rtol", rtol, "relative tolerance of CVODE / ARKODE (default 1e-6)");
  auto* atol_opt = simp->add_option("--atol", atol, "absolute tolerance of CVODE / ARKODE (default 1e-8)");

  std::string new_kind, new_name, new_dir;
  auto* scaffold = app.add_subcommand("new", "write a plugin folder to build and run: the class, CMakeLists.txt, experiment.json");
  scaffold->add_option("kind", new_kind, JoinKinds(cicada::host::ScaffoldKinds(), " or "))->required();
  scaffold->add_option("name", new_name, "component name (lower case, digits, _): the config's \"type\"")->required();
  scaffold->add_option("--dir", new_dir, "folder to write (default NAME); must not exist, or be empty");

#ifdef CICADA_HAVE_FMU_EXPORT
  cicada::host::ExportFmuOptions ex;
  auto* export_fmu = app.add_subcommand("export-fmu", "write one component of an experiment as an FMI 2.0 co-simulation FMU");
  export_fmu->add_option("config", ex.config, "experiment JSON")->required();
  export_fmu->add_option("component", ex.component, "the component's name in the config")->required();
  export_fmu->add_option("--out", ex.out, "the .fmu file to write")->required();
  export_fmu->add_option("--from", ex.from, "a run folder whose tuned parameters become the start values");
#endif

  if (argc > 1 && argv[1][0] != '-' && !IsCommand(app, argv[1])) return UnknownCommand(app, argv[1]);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kBadInput;
  }

  PluginRegistry registry;
  return cicada::host::ReportErrors([&]() -> int {
    if (*run) {
      cicada::host::ApplyRunCommand(rc);
      Experiment e = LoadExperiment(config, ro, registry);
      if (rc.out_dir.empty()) rc.out_dir = "runs/" + e.plan.name;
      StagedRun staged = StageExperiment(e, rc.out_dir, ro);
      // Every plugin's code ends before the results are put in place: a library that crashes when
      // it is unloaded leaves no folder that says "completed" (e keeps only names and numbers).
      registry.Unload();
      staged.Commit();
      cicada::host::SayDone(e, staged.metrics(), rc);
      return 0;
    }
    if (*validate) {
      Experiment e = LoadExperiment(config, ro, registry);
      if (e.task.kind == "fit") {
        std::printf("%s: ok — fit task, %ld samples, %zu inputs, %zu outputs\n", config.c_str(), (long)e.fit.x.rows(),
                    e.fit.input_names.size(), e.fit.output_names.size());
        return 0;
      }
      std::printf("%s: ok — %zu components, %zu tunables in %zu group(s), task %s, integrator %s\n", config.c_str(),
                  e.plan.blocks.size(), e.plan.tunables.size(), e.plan.group_names.size(), e.task.kind.c_str(),
                  e.plan.integrator.c_str());
      // A compare task flies other graphs too: say what each method tunes, and what else is flown.
      for (const MethodSpec& m : e.task.methods) {
        const Plan& p = m.graph.plan ? *m.graph.plan : e.plan;
        std::string swapped;
        for (auto& [name, c] : m.components.items())
          if (c.is_object() && c.contains("type") && c["type"].is_string())
            swapped += (swapped.empty() ? ", " : " ") + name + " = " + c["type"].get<std::string>();
        std::printf("  method %s: %s, %zu tunables in %zu group(s)%s\n", m.name.c_str(),
                    m.optimizer ? m.optimizer->descriptor.name.c_str() : "?", p.tunables.size(), p.group_names.size(),
                    swapped.c_str());
      }
      for (const BaselineSpec& b : e.task.baselines) std::printf("  baseline %s: %s\n", b.name.c_str(), b.config.c_str());
      for (const EvaluationSpec& v : e.task.also_evaluate)
        std::printf("  also evaluated on %s (%zu baseline(s))\n", v.name.c_str(), v.baselines.size());
      return 0;
    }
    if (*runs) {
      const Json rows = ListRuns(runs_dir);  // reads folders only: no plugin is loaded
      std::cout << (as_json ? rows.dump(2) + "\n" : RunTable(rows));
      return 0;
    }
    if (*report) {  // from the files alone: no plugin is loaded
      const bool run_folder = std::filesystem::is_regular_file(std::filesystem::path(report_dir) / "metrics.json");
      const std::string file = run_folder ? WriteReport(report_dir) : WriteRunIndex(report_dir);
      std::fprintf(stderr, "wrote %s\n", file.c_str());
      return 0;
    }
#ifdef CICADA_HAVE_FMU_EXPORT
    if (*export_fmu) {
      const cicada::host::ExportedFmu x = cicada::host::ExportFmu(ex, registry);
      std::fprintf(stderr, "wrote %s: %s (%s) as FMI 2.0 co-simulation, model identifier %s, %d input(s), %d output(s), "
                   "%d parameter(s), step %g s%s\n", ex.out.c_str(), ex.component.c_str(), x.type.c_str(),
                   x.model_identifier.c_str(), x.inputs, x.outputs, x.parameters, x.step,
                   x.from.empty() ? "" : (", start values from " + ex.from + "/" + x.from).c_str());
      return 0;
    }
#endif
    registry.LoadDefault();
    if (*plugins) {
      if (as_json) {
        std::cout << ComponentList(registry).dump(2) << "\n";
      } else {
        for (auto& b : registry.blocks())
          std::printf("%-12s %-20s %s\n", b.descriptor.kind.c_str(), b.descriptor.name.c_str(), b.descriptor.summary.c_str());
        for (auto& o : registry.optimizers())
          std::printf("%-12s %-20s %s\n", "optimizer", o.descriptor.name.c_str(), o.descriptor.summary.c_str());
      }
      return 0;
    }
    if (*describe) {
      // A name, or a file that a component opens (a ConfigError, exit 2, when it refuses it).
      std::cout << DescribeComponent(registry, name).raw.dump(2) << "\n";
      return 0;
    }
    if (*scaffold) {
      cicada::host::Scaffolded s = cicada::host::Scaffold(new_kind, new_name, new_dir, registry);
      std::printf("wrote %s/ (a %s): ", s.dir.c_str(), new_kind.c_str());
      for (size_t i = 0; i < s.files.size(); ++i) std::printf("%s%s", i ? ", " : "", s.files[i].c_str());
      const std::string dir = ShellWord(s.dir), build = ShellWord(s.dir + "/build");
      std::printf("\nbuild and run it:\n  cmake -S %s -B %s -Dcicada_DIR=%s\n  cmake --build %s\n  %s run %s\n",
                  dir.c_str(), build.c_str(), ShellWord(cicada::host::PackageDir()).c_str(), build.c_str(),
                  ShellWord(argv[0]).c_str(), ShellWord(s.dir + "/experiment.json").c_str());
      return 0;
    }
    if (*simp) {
      if (!params_json.empty()) {
        sp.params = JsonDocument::Parse(params_json, "--params").root();  // a ConfigError at --params:line:col
      }
      if (*dt_opt) sp.dt = dt;
      if (*tend_opt) sp.t_end = t_end;
      if (*rtol_opt) sp.rtol = rtol;
      if (*atol_opt) sp.atol = atol;
      std::string outcome = SimulatePlant(registry, sp);
      std::fprintf(stderr, "%s: %s; wrote %s\n", sp.plant.c_str(), outcome.c_str(), sp.output_csv.c_str());
      return 0;
    }
    return 0;
  }, std::cerr);
}
