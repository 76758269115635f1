// The sections of report.html, one file each: the header every task has (report_header.cpp),
// the logged signals (report_signals.cpp), and a tune's, a compare's and a fit's own parts.
#pragma once

#include <string>

#include "results/report_folder.hpp"
#include "results/report_page.hpp"

namespace cicada::runtime {

// Name, date, provenance, outcome and metrics; `config`: config.resolved.json (or null).
void AddHeader(ReportPage& page, const ReportFolder& folder, const Json& metrics, const Json& config);
void AddResolvedConfig(ReportPage& page, const ReportFolder& folder);
// The columns of a time-series CSV (timeseries.csv) as zoomable charts: each tracking pair of
// metrics.json in one panel, then every other signal (its elements together) in its own.
void AddSignals(ReportPage& page, const ReportFolder& folder, const Json& metrics, const std::string& file);
void AddTune(ReportPage& page, const ReportFolder& folder, const Json& metrics, const Json& config);
void AddCompare(ReportPage& page, const ReportFolder& folder, const Json& metrics, const Json& config);
// A compare's best run of each method (timeseries_<method>.csv): each signal's panel overlays the
// methods (the objective's pair from `config`, config.resolved.json, in one panel); a column the
// same in every method's file (a shared reference) is drawn once.
void AddBestRunsOverlay(ReportPage& page, const ReportFolder& folder, const Json& metrics, const Json& config);
void AddFit(ReportPage& page, const ReportFolder& folder, const Json& metrics);

// A time-series CSV header cell as the report reads it: "plant.y[2] [m]" -> signal "plant.y",
// unit "m". A legend shows a cell as the CSV has it, without the empty " []" of a unitless one.
std::string SignalOf(const std::string& header);
std::string UnitOf(const std::string& header);  // "" when there is none
std::string LegendLabel(const std::string& header);

// A CSV file's columns 2.. against its first, thinned for drawing; null cells are gaps.
ReportChart ColumnsChart(const TextTable& table, const std::string& title, size_t intervals);
// A <table> of a text table, cells as the file has them (numbers right-aligned).
std::string HtmlTable(const TextTable& table);

}  // namespace cicada::runtime
