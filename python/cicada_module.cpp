// The Python module `cicada` (docs/python.md): run an experiment, list and describe the plugins.
// It calls the runtime functions the CLI calls (hosts/cicada/main.cpp), so results, messages
// and positions are the CLI's; errors become Python exceptions instead of exit codes.
#include <cstdint>
#include <new>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/filesystem.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "cicada/runtime/component_summary.hpp"
#include "cicada/runtime/csv.hpp"
#include "cicada/runtime/experiment.hpp"
#include "cicada/runtime/interrupt.hpp"
#include "cicada/runtime/whole_number.hpp"
#include "watched_run.hpp"

namespace py = pybind11;
namespace fs = boost::filesystem;
using namespace cicada::runtime;

namespace {

PyObject* g_error = nullptr;         // cicada.Error, the base of the two below
PyObject* g_config_error = nullptr;  // cicada.ConfigError: bad input (the CLI's exit 2)
PyObject* g_run_error = nullptr;     // cicada.RunError: the run failed (the CLI's exit 1)

// The module's plugins sit where the CLI's do, relative to it: lib/python/ beside
// lib/cicada/plugins/, in the build tree and in the install tree. The executable is the
// interpreter here, so the registry's own guess (next to the executable) would be wrong.
std::string PluginFolder() {
  fs::path here = boost::dll::this_line_location();
  return (here.parent_path().parent_path() / "cicada" / "plugins").string();
}

py::object FromJson(const Json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

std::string PathText(const py::object& p) { return py::module_::import("os").attr("fspath")(p).cast<std::string>(); }

// A Python value as JSON text: numpy scalars and arrays (a budget from np.arange, a vector
// parameter) by their tolist(); anything else without a JSON form is a TypeError naming `what`.
// indent > 0 (a whole config): one member a line, so that a message's line:col points somewhere.
std::string JsonText(const py::handle& v, const std::string& what, int indent = 0) {
  py::object dumps = py::module_::import("json").attr("dumps");
  py::cpp_function plain([what](py::object x) -> py::object {
    if (py::hasattr(x, "tolist")) return x.attr("tolist")();
    throw py::type_error(what + ": a value of type " + py::str(py::type::of(x).attr("__name__")).cast<std::string>() +
                         " has no JSON form");
  });
  py::object ind = indent > 0 ? py::object(py::int_(indent)) : py::object(py::none());
  return dumps(v, py::arg("default") = plain, py::arg("allow_nan") = false, py::arg("indent") = ind).cast<std::string>();
}

// set={"task.max_evaluations": 60} as --set task.max_evaluations=60: each value is written as
// JSON, so a Python str stays a string and a number stays a number. A list of "path=value"
// strings is passed on as the CLI's --set arguments are.
std::vector<std::string> Overrides(const py::object& set) {
  std::vector<std::string> out;
  if (set.is_none()) return out;
  if (py::isinstance<py::dict>(set)) {
    for (auto item : set.cast<py::dict>()) {
      if (!py::isinstance<py::str>(item.first)) throw py::type_error("set: keys must be str (a config path, e.g. 'task.seed')");
      out.push_back(item.first.cast<std::string>() + "=" + JsonText(item.second, "set"));
    }
    return out;
  }
  if (py::isinstance<py::str>(set)) throw py::type_error("set: a dict {path: value} or a list of 'path=value' strings");
  for (auto item : set) {
    if (!py::isinstance<py::str>(item)) throw py::type_error("set: a dict {path: value} or a list of 'path=value' strings");
    out.push_back(item.cast<std::string>());
  }
  return out;
}

// A folder for a run whose results are read and then dropped (out=None); removed on the way out.
class TemporaryFolder {
 public:
  TemporaryFolder() {
    boost::system::error_code ec;
    fs::path base = fs::temp_directory_path(ec);
    if (!ec) path_ = base / fs::unique_path("cicada-%%%%-%%%%-%%%%", ec);
    if (!ec) fs::create_directories(path_, ec);
    if (ec) throw RunError("cannot create a temporary results folder (out=None) under " + base.string() + ": " + ec.message());
  }
  TemporaryFolder(const TemporaryFolder&) = delete;
  TemporaryFolder& operator=(const TemporaryFolder&) = delete;
  ~TemporaryFolder() {
    boost::system::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string Child(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

// "plant.y [m]" -> {"plant.y", "m"}; "evaluations" -> {"evaluations", ""}. The CSV headers carry
// units (docs/experiments.md, timeseries.csv); Python keys are the bare signal names.
std::pair<std::string, std::string> SplitUnit(const std::string& header) {
  const size_t open = header.rfind(" [");
  if (open == std::string::npos || header.back() != ']') return {header, ""};
  return {header.substr(0, open), header.substr(open + 2, header.size() - open - 3)};
}

// Whether numpy can be imported: columns are numpy arrays then, lists of floats otherwise.
bool NumpyPresent() {
  try {
    py::module_::import("numpy");
    return true;
  } catch (py::error_already_set& e) {
    if (!e.matches(PyExc_ImportError)) throw;
    return false;
  }
}

py::object ColumnValues(const CsvTable& table, size_t c, bool numpy) {
  const auto n = static_cast<py::ssize_t>(table.rows.size());
  if (!numpy) {
    py::list l(n);
    for (py::ssize_t r = 0; r < n; ++r) l[static_cast<size_t>(r)] = py::float_(table.rows[static_cast<size_t>(r)][c]);
    return l;
  }
  py::array_t<double> a(n);
  auto v = a.mutable_unchecked<1>();
  for (py::ssize_t r = 0; r < n; ++r) v(r) = table.rows[static_cast<size_t>(r)][c];
  return a;
}

// A CSV of the results folder as {column: numpy array (a list without numpy)}, and its units.
py::dict Columns(const CsvTable& table, py::dict* units) {
  const bool numpy = NumpyPresent();
  py::dict columns;
  for (size_t c = 0; c < table.header.size(); ++c) {
    auto [name, unit] = SplitUnit(table.header[c]);
    columns[py::str(name)] = ColumnValues(table, c, numpy);
    if (units) (*units)[py::str(name)] = unit;
  }
  return columns;
}

// result[key] = the table's columns, or None when the task wrote no such file.
void AddColumns(py::dict& result, const char* key, const char* units_key, const std::optional<CsvTable>& table) {
  result[key] = py::none();
  if (!table) return;
  py::dict units;
  result[key] = Columns(*table, units_key ? &units : nullptr);
  if (units_key) result[units_key] = units;
}

std::optional<CsvTable> ReadIfPresent(const std::string& dir, const std::string& name) {
  fs::path p = fs::path(dir) / name;
  if (!fs::exists(p)) return std::nullopt;
  return ReadCsv(p.string());
}

struct RunResult {
  Json metrics;
  std::optional<CsvTable> timeseries, start_timeseries, history;
  // The swarm histories (tune: swarms.csv; compare: each of metrics' swarm_histories), by file name.
  std::vector<std::pair<std::string, CsvTable>> swarms;
};

// The swarm-history files the metrics name, read while the folder exists (out=None removes it).
std::vector<std::pair<std::string, CsvTable>> ReadSwarms(const std::string& dir, const Json& metrics) {
  std::vector<std::string> files;
  if (metrics.contains("swarms_file") && metrics["swarms_file"].is_string()) files.push_back(metrics["swarms_file"]);
  if (metrics.contains("swarm_histories") && metrics["swarm_histories"].is_array())
    for (const Json& f : metrics["swarm_histories"])
      if (f.is_string()) files.push_back(f);
  std::vector<std::pair<std::string, CsvTable>> out;
  for (const std::string& f : files)
    if (std::optional<CsvTable> t = ReadIfPresent(dir, f)) out.emplace_back(f, std::move(*t));
  return out;
}

// What `cicada run` does, without the summary line; runs without the GIL.
// config: a file's path, or (config_text set) the text of a dict, named config in messages.
RunResult RunInFolder(const std::string& config, const std::optional<std::string>& config_text, const RunOptions& ro,
                      const std::optional<std::string>& out) {
  PluginRegistry registry;
  registry.SetBuiltinFolder(PluginFolder());
  Experiment e = config_text ? LoadExperiment(JsonDocument::Parse(*config_text, config), ro, registry)
                             : LoadExperiment(config, ro, registry);
  std::optional<TemporaryFolder> tmp;  // out=None: removed when the results have been read
  if (!out) tmp.emplace();
  const std::string dir = out ? *out : tmp->Child(e.plan.name.empty() ? "run" : e.plan.name);
  RunResult r;
  StagedRun staged = StageExperiment(e, dir, ro);
  registry.Unload();  // as the CLI: every plugin's code ends before the results are put in place
  staged.Commit();
  // Read back while the run still owns the folder (staged holds its lock): another thread's run
  // into the same out= cannot replace it in between.
  r.metrics = staged.metrics();
  r.timeseries = ReadIfPresent(staged.target(), "timeseries.csv");
  r.start_timeseries = ReadIfPresent(staged.target(), "start_timeseries.csv");
  r.history = ReadIfPresent(staged.target(), "history.csv");
  r.swarms = ReadSwarms(staged.target(), r.metrics);
  return r;
}

// seed= and threads= as the CLI reads --seed and --threads (whole_number.hpp): any Python int,
// however big, reaches the same check and the same message; 2.0 is 2; True is not a number.
std::string NumberText(const py::object& v, const char* name) {
  if (py::isinstance<py::bool_>(v) || !(py::isinstance<py::int_>(v) || py::isinstance<py::float_>(v) || py::hasattr(v, "tolist")))
    throw py::type_error(std::string(name) + ": a whole number, got " +
                         py::str(py::type::of(v).attr("__name__")).cast<std::string>());
  py::object plain = py::hasattr(v, "tolist") ? v.attr("tolist")() : v;
  return py::str(py::isinstance<py::float_>(plain) ? py::repr(plain) : py::str(plain)).cast<std::string>();
}

py::dict Run(const py::object& config, const py::object& set, const py::object& threads, const py::object& seed,
             const py::object& out, bool quiet, bool resume, bool isolate, const py::object& progress) {
  if (!progress.is_none() && !PyCallable_Check(progress.ptr()))
    throw py::type_error("progress: a callable f(evaluations, budget, best), or None");
  RunOptions ro;
  ro.overrides = Overrides(set);
  if (!threads.is_none()) {
    const std::string text = NumberText(threads, "threads");
    const WholeNumber w = ReadWholeText(text, 0, 1 << 20);
    if (w.verdict != WholeNumber::Verdict::kWhole)
      throw py::value_error(WholeNumberMessage(w, "threads", "0", std::to_string(1 << 20), " (0 = every core)", text));
    ro.threads = static_cast<int>(w.value);
  }
  if (!seed.is_none()) {
    const std::string text = NumberText(seed, "seed");
    const WholeNumber w = ReadUnsignedWholeText(text);
    if (w.verdict != WholeNumber::Verdict::kWhole)
      throw py::value_error(WholeNumberMessage(w, "seed", "0", std::to_string(UINT64_MAX), "", text));
    ro.seed = w.unsigned_value;
  }
  ro.quiet = quiet;
  ro.resume = resume;
  ro.isolate = isolate;
  // A dict is the config itself: its text, named "<dict>" (no folder, so relative paths in it are
  // read against the working directory, as the components read theirs).
  std::optional<std::string> config_text;
  if (py::isinstance<py::dict>(config)) config_text = JsonText(config, "config", 2);
  const std::string config_path = config_text ? std::string("<dict>") : PathText(config);
  std::optional<std::string> out_dir;
  if (!out.is_none()) out_dir = PathText(out);
  if (resume && !out_dir) throw py::value_error("resume: needs out, the folder of the run to continue");
  RunResult r;
  // On a thread of its own, so that Ctrl-C and the progress callback are seen (watched_run.hpp).
  cicada::python::RunWatched(
      [&](const cicada::python::ProgressFn& report) {
        RunOptions mine = ro;
        if (!progress.is_none()) mine.progress = report;
        r = RunInFolder(config_path, config_text, mine, out_dir);
      },
      progress);
  py::dict result = FromJson(r.metrics);
  AddColumns(result, "timeseries", "units", r.timeseries);
  if (r.start_timeseries) AddColumns(result, "start_timeseries", nullptr, r.start_timeseries);
  AddColumns(result, "history", nullptr, r.history);
  result["swarms"] = py::none();
  if (!r.swarms.empty()) {
    py::dict swarms;
    for (const auto& [file, table] : r.swarms) swarms[py::str(file)] = Columns(table, nullptr);
    // A tune has one: its columns directly; a compare one per cooperative method, by file name.
    result["swarms"] = r.metrics.contains("swarms_file") ? swarms[py::str(r.swarms.front().first)] : py::object(swarms);
  }
  return result;
}

py::list Plugins() {
  PluginRegistry registry;
  registry.SetBuiltinFolder(PluginFolder());
  registry.LoadDefault();
  return FromJson(ComponentList(registry));
}

py::dict Describe(const std::string& name) {
  PluginRegistry registry;
  registry.SetBuiltinFolder(PluginFolder());
  registry.LoadDefault();
  return FromJson(DescribeComponent(registry, name).raw);
}

void Raise(PyObject* type, const std::string& message, py::list diagnostics = py::list()) {
  py::object e = py::reinterpret_borrow<py::object>(type)(message);
  e.attr("diagnostics") = diagnostics;
  PyErr_SetObject(type, e.ptr());
}

py::list DiagnosticList(const ConfigError& e) {
  py::list out;
  for (const Diagnostic& d : e.diagnostics())
    out.append(py::dict(py::arg("file") = d.file, py::arg("line") = d.line, py::arg("column") = d.column,
                        py::arg("message") = d.message));
  return out;
}

void TranslateErrors(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const ConfigError& e) {
    Raise(g_config_error, e.what(), DiagnosticList(e));
  } catch (const RunError& e) {
    Raise(g_run_error, e.what());
  } catch (const Interrupted& e) {
    PyErr_SetString(PyExc_KeyboardInterrupt, e.what());
  } catch (const nlohmann::json::exception&) {
    // As the CLI: the library's own text never reaches the user.
    Raise(g_config_error, "a value has the wrong type (no check names it yet: please report the command)");
  } catch (const std::bad_alloc&) {
    // As the CLI: what ran out, not "std::bad_alloc".
    PyErr_SetString(PyExc_MemoryError, "out of memory: the run needed more memory than this machine could give; the "
                                       "time-series log holds every step of every logged signal "
                                       "(simulation.max_log_mb, docs/experiments.md)");
  }
}

PyObject* NewError(const char* name, py::handle bases, const char* doc) {
  PyObject* type = PyErr_NewExceptionWithDoc(name, doc, bases.ptr(), nullptr);
  if (!type) throw py::error_already_set();
  return type;  // kept for the process's life, as the module is
}

}  // namespace

PYBIND11_MODULE(cicada, m) {
  m.doc() = "cicada: computational-intelligence control experiments (docs/python.md)";
  m.attr("__version__") = CICADA_VERSION;
  g_error = NewError("cicada.Error", PyExc_Exception, "Base of the errors cicada raises.");
  g_config_error = NewError("cicada.ConfigError", py::make_tuple(py::handle(g_error), py::handle(PyExc_ValueError)),
                            "Bad input: str(e) is the CLI's message, one 'file:line:col: message' line per problem; "
                            "e.diagnostics lists them as dicts (file, line, column, message).");
  g_run_error = NewError("cicada.RunError", py::make_tuple(py::handle(g_error), py::handle(PyExc_RuntimeError)),
                         "The run failed (a plugin error, a file that could not be written).");
  m.attr("Error") = py::handle(g_error);
  m.attr("ConfigError") = py::handle(g_config_error);
  m.attr("RunError") = py::handle(g_run_error);
  py::register_exception_translator(&TranslateErrors);

  m.def("run", &Run, py::arg("config"), py::kw_only(), py::arg("set") = py::none(), py::arg("threads") = py::none(),
        py::arg("seed") = py::none(), py::arg("out") = py::none(), py::arg("quiet") = true, py::arg("resume") = false,
        py::arg("isolate") = false, py::arg("progress") = py::none(),
        "Run an experiment as `cicada run` does and return metrics.json as a dict, with the time series\n"
        "(timeseries.csv) and the tuning history (history.csv) as {signal: numpy array} under 'timeseries'\n"
        "and 'history' (None when the task writes none), and the time series' units under 'units'. set: {config path: value} (--set); threads,\n"
        "seed: as --threads, --seed; out: the results folder (--out), None for a temporary one that is\n"
        "removed after reading; quiet=False prints the CLI's progress on stderr; resume: --resume;\n"
        "isolate: --isolate (tune and compare: candidates evaluated in child processes, so that a plugin\n"
        "that crashes or hangs costs a candidate, not the run); progress: f(evaluations, budget, best)\n"
        "called every 2 s and at the end (tune, compare). Ctrl-C stops the run at its next safe point and\n"
        "raises KeyboardInterrupt, leaving no results folder. 'swarms': a cooperative optimizer's swarm\n"
        "histories (swarms.csv; a compare: {file: columns}); columns are lists when numpy is missing.");
  m.def("plugins", &Plugins, "Every component of every plugin found, as `cicada plugins --json` lists them.");
  m.def("describe", &Describe, py::arg("name"),
        "A component's descriptor, as `cicada describe NAME` prints it; NAME may be a file a component opens (tank.fmu).");
}
