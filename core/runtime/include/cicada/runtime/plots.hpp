// PNG plots with gnuplot, written beside the data they show. The .gp script is always kept (so a
// user can restyle and re-run it); the PNG is made only when gnuplot is installed.
#pragma once

#include <string>
#include <vector>

#include "cicada/runtime/run_folder.hpp"

namespace cicada::runtime {

// A time-series plot: one panel per group of columns (e.g. each reference with its output), the
// title above them, t with its unit under the last, each panel's y axis labelled with its units.
struct TimeSeriesPlot {
  std::string csv;    // timeseries.csv
  std::string title;  // the experiment and its task: "quick_start (tune)"
  std::string time_unit;
  // Per CSV column c (1-based, column 1 is t): labels[c - 1] and units[c - 1].
  std::vector<std::string> labels, units;
  // Per panel, the CSV column numbers to draw.
  std::vector<std::vector<int>> panels;
  // Optional: a CSV with the same columns (a tune's start point flown), each of its lines drawn
  // dashed beside csv's; the lines then read "<start_name>: label" and "<name>: label".
  std::string start_csv, start_name = "start", name = "best";
};
void PlotTimeSeries(RunFolder& folder, const TimeSeriesPlot& plot, const std::string& png);
// Best fitness against evaluations (log scale when positive).
void PlotConvergence(RunFolder& folder, const std::string& csv, const std::string& png);
bool GnuplotAvailable();

}  // namespace cicada::runtime

namespace cicada::runtime {
// Several y columns (2, 3, ...) of a CSV against its first column, one line each, titled by
// `titles`; log scale on y when every value is positive.
void PlotColumns(RunFolder& folder, const std::string& csv, const std::vector<std::string>& titles,
                 const std::string& xlabel, const std::string& ylabel, const std::string& png);
}  // namespace cicada::runtime

namespace cicada::runtime {
// A 3-D path (x, y, z columns of a CSV) of an output against its reference.
void PlotPath3d(RunFolder& folder, const std::string& csv, const std::vector<int>& reference_columns,
                const std::vector<int>& output_columns, const std::string& reference_title,
                const std::string& output_title, const std::string& png);
}  // namespace cicada::runtime

namespace cicada::runtime {
// The tracking error per element, reference column minus output column against t, one panel per
// element (the thesis's per-axis error figures, e.g. Figs. 15 and 17). rc, yc: 1-based columns.
// time_unit labels the t axis.
void PlotTrackingError(RunFolder& folder, const std::string& csv, const std::vector<int>& rc,
                       const std::vector<int>& yc, const std::vector<std::string>& titles,
                       const std::string& time_unit, const std::string& png);
}  // namespace cicada::runtime
