#include "cicada/runtime/report.hpp"

#include <filesystem>

#include "cicada/runtime/diagnostics.hpp"
#include "cicada/runtime/file_writing.hpp"
#include "results/report_sections.hpp"

namespace cicada::runtime {

PlotSelection ParsePlotSelection(const std::string& text, const std::string& source) {
  if (text == "html") return {true, false};
  if (text == "png") return {false, true};
  if (text == "all") return {true, true};
  if (text == "none") return {false, false};
  throw ConfigError(source + ": \"" + text + "\" is not a plot choice: html, png, all or none");
}

std::string ReportHtml(const std::string& path) {
  const ReportFolder folder(path);
  if (!folder.Has("metrics.json"))
    throw ConfigError({Diagnostic{path, 0, 0, "not a run folder: it has no metrics.json"}});
  const Json m = folder.JsonFile("metrics.json"), config = folder.JsonFile("config.resolved.json");
  if (!m.is_object()) throw ConfigError({Diagnostic{path + "/metrics.json", 0, 0, "not a JSON object"}});
  ReportPage page;
  AddHeader(page, folder, m, config);
  const std::string task = m.value("task", "simulate");
  if (task == "tune") AddTune(page, folder, m, config);
  if (task == "compare") AddCompare(page, folder, m, config);
  if (task == "fit") AddFit(page, folder, m);
  AddSignals(page, folder, m, "timeseries.csv");
  page.Heading("Configuration");
  AddResolvedConfig(page, folder);
  const std::string name = config.is_object() && config.contains("name") && config["name"].is_string()
                               ? config["name"].get<std::string>()
                               : std::filesystem::path(path).filename().string();
  return page.Finish(name + " - cicada report");
}

std::string WriteReport(const std::string& folder) {
  const std::string html = ReportHtml(folder);
  const std::string file = (std::filesystem::path(folder) / "report.html").string();
  WriteNewFile(file, html);
  return file;
}

}  // namespace cicada::runtime
