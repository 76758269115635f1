// The fit task: an RBF network by symmetric fuzzy means from a CSV table, with the number of
// fuzzy sets s chosen by exhaustive search on a validation split (thesis section 5.1.3.2).
//
//   "task": {"kind": "fit", "data": "samples.csv", "inputs": ["x1", "x2"], "outputs": ["y"],
//            "s_range": [4, 50], "split": {"train": 0.5, "validation": 0.25,
//            "mode": "shuffled", "seed": 1}, "metric": "rmse"}
//
// Writes model.json (an artifact other components load), selection.csv (s, centres, validation
// error per output), selection.png, predictions.csv (measured and predicted, per sample and
// split), and metrics.json (best s, centres, validation and test MAE
// and RMSE per output).
#include <cstdio>

#include <boost/filesystem.hpp>

#include "cicada/numerics/learning/fuzzy_means.hpp"
#include "cicada/runtime/file_parameter.hpp"
#include "cicada/runtime/csv.hpp"
#include "cicada/runtime/plots.hpp"
#include "cicada/runtime/whole_number.hpp"
#include "config/config_access.hpp"
#include "tasks/tasks.hpp"
#include "tasks/worker_threads.hpp"

namespace cicada::runtime {

namespace {

const std::vector<std::string> kFitKeys = {"kind", "data", "inputs", "outputs", "s_range", "split", "metric", "threads"};
const std::vector<std::string> kSplitKeys = {"train", "validation", "mode", "seed"};

std::vector<int> Columns(const JsonDocument& doc, const std::string& ptr, const Json& names, const CsvTable& t,
                         const std::string& data, std::vector<Diagnostic>& errs) {
  std::vector<int> cols;
  if (!names.is_array() || names.empty()) {
    errs.push_back(doc.At(ptr, "expected a non-empty array of column names of " + data));
    return cols;
  }
  for (size_t i = 0; i < names.size(); ++i) {
    if (!names[i].is_string()) {
      ConfigAccess(doc, errs).Wrong(ptr + "/" + std::to_string(i), "a column name of " + data, names[i]);
      continue;
    }
    const std::string n = names[i].get<std::string>();
    auto it = std::find(t.header.begin(), t.header.end(), n);
    if (it == t.header.end())
      errs.push_back(doc.At(ptr + "/" + std::to_string(i), "no column '" + n + "' in " + data + NearestHint(n, t.header)));
    else
      cols.push_back(static_cast<int>(it - t.header.begin()));
  }
  return cols;
}

// An input column that holds one value gives the network an empty input box, which no model file
// may hold (rbf_network.cpp): it carries nothing to fit, so it is refused by name.
void RefuseConstantInputs(const JsonDocument& doc, const CsvTable& t, const std::vector<int>& cols,
                          std::vector<Diagnostic>& errs) {
  for (size_t i = 0; i < cols.size() && !t.rows.empty(); ++i) {
    bool constant = true;
    for (const auto& row : t.rows) constant = constant && row[cols[i]] == t.rows.front()[cols[i]];
    if (constant)
      errs.push_back(doc.At("/task/inputs/" + std::to_string(i), "input column '" + t.header[cols[i]] +
                                                                    "' holds one value in every row: it carries nothing "
                                                                    "for the network to fit; drop it from task.inputs"));
  }
}

Eigen::MatrixXd Take(const CsvTable& t, const std::vector<int>& cols) {
  Eigen::MatrixXd m(t.rows.size(), cols.size());
  for (size_t r = 0; r < t.rows.size(); ++r)
    for (size_t c = 0; c < cols.size(); ++c) m(r, c) = t.rows[r][cols[c]];
  return m;
}

Json Vec(const Eigen::VectorXd& v) {
  Json j = Json::array();
  for (int i = 0; i < v.size(); ++i) j.push_back(v[i]);
  return j;
}

// predictions.csv: every sample in data order, its split, and per output the measured value and
// the chosen model's prediction, to 17 digits. Each split is predicted on its own rows, as
// SelectSfmModel scores it, so the validation rows give metrics.json's validation errors exactly.
std::string PredictionsCsv(const FitSpec& f, const numerics::SelectionResult& r) {
  const size_t n = static_cast<size_t>(f.x.rows());
  std::vector<const char*> split_of(n, nullptr);
  Eigen::MatrixXd predicted(f.x.rows(), f.y.cols());
  const std::pair<const char*, const std::vector<int>*> splits[] = {
      {"train", &r.split.train}, {"validation", &r.split.validation}, {"test", &r.split.test}};
  for (const auto& [name, rows] : splits) {
    if (rows->empty()) continue;
    Eigen::MatrixXd x(rows->size(), f.x.cols());
    for (size_t i = 0; i < rows->size(); ++i) x.row(i) = f.x.row((*rows)[i]);
    const Eigen::MatrixXd p = r.model.PredictBatch(x);
    for (size_t i = 0; i < rows->size(); ++i) split_of[(*rows)[i]] = name, predicted.row((*rows)[i]) = p.row(i);
  }
  std::string csv = "sample,split";
  for (auto& name : f.output_names) csv += "," + name + ",predicted " + name;
  csv += "\n";
  char buf[64];
  for (size_t i = 0; i < n; ++i) {
    if (!split_of[i]) continue;
    csv += std::to_string(i) + "," + split_of[i];
    for (Eigen::Index o = 0; o < f.y.cols(); ++o) {
      std::snprintf(buf, sizeof buf, ",%.17g,%.17g", f.y(i, o), predicted(i, o));
      csv += buf;
    }
    csv += "\n";
  }
  return csv;
}

}  // namespace

FitSpec ParseFit(const JsonDocument& doc, const RunOptions& ro) {
  std::vector<Diagnostic> errs;
  ConfigAccess ca(doc, errs);
  const Json& root = doc.root();
  ca.String("", root, "description", "");
  for (auto k = root.begin(); k != root.end(); ++k)
    if (k.key() != "name" && k.key() != "description" && k.key() != "task")
      errs.push_back(doc.At(PointerJoin("", k.key()), "a fit experiment has only name, description and task; unknown key '" +
                                                         k.key() + "'"));
  const Json& task = root["task"];
  for (auto k = task.begin(); k != task.end(); ++k)
    if (std::find(kFitKeys.begin(), kFitKeys.end(), k.key()) == kFitKeys.end())
      errs.push_back(doc.At(PointerJoin("/task", k.key()), "unknown key '" + k.key() + "' in a fit task" + NearestHint(k.key(), kFitKeys)));
  FitSpec f;
  if (!task.contains("data") || !task["data"].is_string()) {
    errs.push_back(doc.At("/task", "a fit task needs \"data\": the CSV file (relative to the config)"));
    throw ConfigError(errs);
  }
  std::string why;
  f.data = ResolvePath(task["data"].get<std::string>(), "file", ConfigFolder(doc), "task.data", why);
  if (f.data.empty()) {
    errs.push_back(doc.At("/task/data", why));
    throw ConfigError(errs);
  }
  CsvTable table;
  try {
    table = ReadCsv(f.data);
  } catch (const ConfigError& e) {
    errs.insert(errs.end(), e.diagnostics().begin(), e.diagnostics().end());
    throw ConfigError(errs);
  }
  f.input_columns = Columns(doc, "/task/inputs", task.value("inputs", Json()), table, f.data, errs);
  f.output_columns = Columns(doc, "/task/outputs", task.value("outputs", Json()), table, f.data, errs);
  for (int c : f.input_columns) f.input_names.push_back(table.header[c]);
  RefuseConstantInputs(doc, table, f.input_columns, errs);
  for (int c : f.output_columns) f.output_names.push_back(table.header[c]);
  const Json* given_range = ConfigAccess::Find(task, "s_range");
  const Json range = given_range ? *given_range : Json::array({4, 50});
  const WholeNumber s_min = range.is_array() && range.size() == 2 ? ReadWhole(range[0], 2, 1000000) : WholeNumber();
  const WholeNumber s_max = range.is_array() && range.size() == 2 ? ReadWhole(range[1], 2, 1000000) : WholeNumber();
  if (s_min.verdict != WholeNumber::Verdict::kWhole || s_max.verdict != WholeNumber::Verdict::kWhole ||
      s_max.value < s_min.value)
    errs.push_back(doc.At("/task/s_range", "s_range is [s_min, s_max], whole numbers with 2 <= s_min <= s_max <= 1000000, got " +
                                               (range.is_array() && range.size() <= 4 ? range.dump() : Quoted(range))));
  else
    f.options.s_min = static_cast<int>(s_min.value), f.options.s_max = static_cast<int>(s_max.value);
  const Json& split = ca.Object("/task", task, "split");
  for (auto k = split.begin(); k != split.end(); ++k)
    if (std::find(kSplitKeys.begin(), kSplitKeys.end(), k.key()) == kSplitKeys.end())
      errs.push_back(doc.At(PointerJoin("/task/split", k.key()), "unknown key '" + k.key() + "' in task.split" + NearestHint(k.key(), kSplitKeys)));
  const size_t before_split = errs.size();
  f.options.train_fraction = ca.Number("/task/split", split, "train", 0.5);
  f.options.validation_fraction = ca.Number("/task/split", split, "validation", 0.25);
  if (errs.size() == before_split && !(f.options.train_fraction > 0 && f.options.validation_fraction > 0 &&
        f.options.train_fraction + f.options.validation_fraction <= 1))
    errs.push_back(doc.At("/task/split", "train and validation fractions must be positive and add up to at most 1"));
  const size_t before_mode = errs.size();
  std::string mode = ca.String("/task/split", split, "mode", "shuffled");
  if (errs.size() == before_mode && mode != "shuffled" && mode != "contiguous")
    errs.push_back(doc.At("/task/split/mode", "split mode is \"shuffled\" or \"contiguous\""));
  f.options.split = mode == "contiguous" ? numerics::SplitMode::Contiguous : numerics::SplitMode::Shuffled;
  f.options.seed = ca.UnsignedWhole("/task/split", split, "seed", 1);
  const size_t before_metric = errs.size();
  std::string metric = ca.String("/task", task, "metric", "rmse");
  if (errs.size() == before_metric && metric != "rmse" && metric != "mae") errs.push_back(doc.At("/task/metric", "metric is \"rmse\" or \"mae\""));
  f.options.metric = metric == "mae" ? numerics::SelectionMetric::Mae : numerics::SelectionMetric::Rmse;
  const int64_t threads = ca.Whole("/task", task, "threads", 0, 1 << 20, 1, " (0 = every core)");
  f.options.threads = WorkerThreads(ro.threads ? *ro.threads : threads, ro.threads ? "--threads" : "task.threads");
  if (!errs.empty()) throw ConfigError(errs);
  f.x = Take(table, f.input_columns);
  f.y = Take(table, f.output_columns);
  return f;
}

Json RunFit(const Experiment& e, RunFolder& folder, const RunOptions& ro) {
  const FitSpec& f = e.fit;
  if (!ro.quiet)
    std::fprintf(stderr, "[%s] fitting %ld samples, s = %d..%d\n", e.plan.name.c_str(), (long)f.x.rows(),
                 f.options.s_min, f.options.s_max);
  numerics::SelectionResult r;
  try {
    r = numerics::SelectSfmModel(f.x, f.y, f.options);
  } catch (const std::invalid_argument& err) {
    throw RunError(std::string("fit: ") + err.what());
  }
  folder.Write("model.json", r.model.ToJson(2) + "\n");
  std::string csv = "s,centres,criterion";
  for (auto& n : f.output_names) csv += ",validation_rmse_" + n;
  csv += "\n";
  char buf[64];
  for (auto& p : r.curve) {
    std::snprintf(buf, sizeof buf, "%d,%d,%.10g", p.s, p.centres, p.criterion);
    csv += buf;
    for (int i = 0; i < p.validation_rmse.size(); ++i) {
      std::snprintf(buf, sizeof buf, ",%.10g", p.validation_rmse[i]);
      csv += buf;
    }
    csv += "\n";
  }
  folder.Write("selection.csv", csv);
  PlotColumns(folder, "selection.csv", {"centres", "validation criterion"}, "s (fuzzy sets per input)", "", "selection.png");
  folder.Write("predictions.csv", PredictionsCsv(f, r));
  Json m;
  m["task"] = "fit";
  m["data"] = f.data;
  m["inputs"] = f.input_names;
  m["outputs"] = f.output_names;
  m["samples"] = f.x.rows();
  m["split"] = {{"train", r.split.train.size()}, {"validation", r.split.validation.size()}, {"test", r.split.test.size()}};
  m["best_s"] = r.best_s;
  m["centres"] = r.model.centres_count();
  m["validation"] = {{"mae", Vec(r.validation.mae)}, {"rmse", Vec(r.validation.rmse)}};
  m["test"] = {{"mae", Vec(r.test.mae)}, {"rmse", Vec(r.test.rmse)}, {"samples", r.test.samples}};
  m["model_file"] = "model.json";
  return m;
}

}  // namespace cicada::runtime
