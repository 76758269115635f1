// The names of a compare method's own files in its run folder (best_signals_<slug>.csv,
// swarms_<slug>.csv, tuned-<slug>.json, timeseries_<slug>.csv): the compare task writes them and
// report.html finds them by the same rule, from metrics.json's method names alone.
#pragma once

#include <string>

namespace cicada::runtime {

// A method's name in a file name: lower case, anything but a letter or digit as '_'.
std::string MethodSlug(const std::string& name);
// timeseries_<slug>.csv: the logged signals of the method's best run, columns as timeseries.csv.
std::string MethodTimeSeriesFile(const std::string& name);

}  // namespace cicada::runtime
