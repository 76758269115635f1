// report.html: one self-contained page per run folder (docs/report.md), made from the folder's
// files alone, so that `cicada run` (into its staging folder) and `cicada report RUN_DIR` (later)
// write the same page. Charts are drawn by Debian's dygraphs, inlined with the data.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "cicada/runtime/json_document.hpp"

namespace cicada::runtime {

// Which plot files a run writes (`--plots html|png|all|none`; default html): report.html, and
// today's gnuplot .gp scripts with their PNGs. Only png starts gnuplot.
struct PlotSelection {
  bool html = true, png = false;
};
// "html", "png", "all" or "none"; anything else: a ConfigError naming `source` and the choices.
PlotSelection ParsePlotSelection(const std::string& text, const std::string& source);

// The page for the run folder at `folder` (metrics.json required). Throws ConfigError naming
// the folder or file when they cannot be read.
std::string ReportHtml(const std::string& folder);
// ReportHtml written to folder/report.html (`cicada report RUN_DIR`); returns that path.
std::string WriteReport(const std::string& folder);

// runs/index.html: one row per run of `rows` (ListRuns in run_list.hpp: name, date, task,
// result, status), linking to each report.html that exists under dir.
std::string RunIndexHtml(const std::string& dir, const Json& rows);
// RunIndexHtml(dir, ListRuns(dir)) written to dir/index.html (`cicada report runs/`); its path.
std::string WriteRunIndex(const std::string& dir);

// Rows of a series kept for drawing: within each of `intervals` equal runs of rows, the rows that
// hold every column's minimum and maximum (so no peak disappears), plus the first and last row.
// Every row when there are few enough. Ascending.
std::vector<size_t> ThinnedRows(const std::vector<std::vector<double>>& columns, size_t rows, size_t intervals);

}  // namespace cicada::runtime
