#include "cicada/runtime/plots.hpp"

#include <algorithm>
#include <atomic>
#include <cstdio>

#include <boost/process/search_path.hpp>

#include "cicada/runtime/child_process.hpp"

namespace cicada::runtime {

namespace {

std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += (c == '\'' ? std::string("''") : std::string(1, c));
  return q + "'";
}

// Draws one plot; a missing or failing gnuplot costs the PNG, never the run (a warning, once).
void RunGnuplot(RunFolder& folder, const std::string& script) {
  static std::atomic<bool> warned_missing{false};
  if (!GnuplotAvailable()) {
    if (!warned_missing.exchange(true))
      std::fprintf(stderr, "warning: gnuplot not found: no .png plots (the .gp scripts are in the results)\n");
    return;
  }
  ChildResult r = RunChild({"gnuplot", script}, folder.staging());
  if (!r.started && !warned_missing.exchange(true))
    std::fprintf(stderr, "warning: cannot start gnuplot (%s): no .png plots\n", r.error.c_str());
  else if (r.started && (r.exit_code != 0 || r.signal != 0))
    std::fprintf(stderr, "warning: gnuplot failed on %s (%s %d): that plot is missing\n", script.c_str(),
                 r.signal ? "signal" : "exit code", r.signal ? r.signal : r.exit_code);
}

}  // namespace

bool GnuplotAvailable() {
  static const bool ok = !boost::process::search_path("gnuplot").empty();
  return ok;
}

namespace {
// A panel's y label: "label [unit]" for one column, else its columns' distinct units.
std::string PanelYLabel(const TimeSeriesPlot& p, const std::vector<int>& panel) {
  if (panel.size() == 1) {
    const std::string& u = p.units[panel[0] - 1];
    return p.labels[panel[0] - 1] + (u.empty() ? "" : " [" + u + "]");
  }
  std::vector<std::string> seen;
  std::string shown;
  for (int c : panel) {
    const std::string& u = p.units[c - 1];
    if (u.empty() || std::find(seen.begin(), seen.end(), u) != seen.end()) continue;
    shown += (seen.empty() ? "" : ", ") + u;
    seen.push_back(u);
  }
  return shown.empty() ? "" : "[" + shown + "]";
}

// One panel's plot command: its columns from p.csv, and with a start CSV each one's start line
// dashed in the same colour.
std::string PanelPlot(const TimeSeriesPlot& p, const std::vector<int>& panel) {
  const bool both = !p.start_csv.empty();
  std::string cmd = "plot ";
  for (size_t i = 0; i < panel.size(); ++i) {
    const int c = panel[i];
    const std::string col = std::to_string(c), colour = std::to_string(i + 1);
    const std::string& label = p.labels[c - 1];
    cmd += (i ? ", " : "") + Quote(p.csv) + " using 1:" + col + " skip 1 with lines lc " + colour + " title " +
           Quote(both ? p.name + ": " + label : label);
    if (both)
      cmd += ", " + Quote(p.start_csv) + " using 1:" + col + " skip 1 with lines lc " + colour + " dt 2 title " +
             Quote(p.start_name + ": " + label);
  }
  return cmd + "\n";
}
}  // namespace

void PlotTimeSeries(RunFolder& folder, const TimeSeriesPlot& p, const std::string& png) {
  if (!folder.png_plots()) return;  // --plots html or none: no script, no gnuplot
  if (p.panels.empty()) return;
  std::string gp = "set datafile separator ','\nset terminal pngcairo size 1000," +
                   std::to_string(260 * p.panels.size() + 80) + " noenhanced\nset output " + Quote(png) +
                   "\nset multiplot layout " + std::to_string(p.panels.size()) + ",1 title " + Quote(p.title) +
                   "\nset grid\nset key outside right\n";
  for (size_t i = 0; i < p.panels.size(); ++i) {
    if (i + 1 == p.panels.size()) gp += "set xlabel " + Quote("t [" + p.time_unit + "]") + "\n";
    gp += "set ylabel " + Quote(PanelYLabel(p, p.panels[i])) + "\n" + PanelPlot(p, p.panels[i]);
  }
  gp += "unset multiplot\n";
  std::string script = png.substr(0, png.rfind('.')) + ".gp";
  folder.Write(script, gp);
  RunGnuplot(folder, script);
}

void PlotConvergence(RunFolder& folder, const std::string& csv, const std::string& png) {
  if (!folder.png_plots()) return;  // --plots html or none: no script, no gnuplot
  std::string gp = "set datafile separator ','\nset terminal pngcairo size 900,500 noenhanced\nset output " + Quote(png) +
                   "\nset grid\nset xlabel 'evaluations'\nset ylabel 'best fitness'\n"
                   "stats " + Quote(csv) + " using 2 skip 1 nooutput\n"
                   "if (STATS_min > 0) set logscale y\n"
                   "plot " + Quote(csv) + " using 1:2 skip 1 with steps lw 2 title 'best so far'\n";
  std::string script = png.substr(0, png.rfind('.')) + ".gp";
  folder.Write(script, gp);
  RunGnuplot(folder, script);
}

}  // namespace cicada::runtime

namespace cicada::runtime {

void PlotColumns(RunFolder& folder, const std::string& csv, const std::vector<std::string>& titles,
                 const std::string& xlabel, const std::string& ylabel, const std::string& png) {
  if (!folder.png_plots()) return;  // --plots html or none: no script, no gnuplot
  std::string gp = "set datafile separator ','\nset terminal pngcairo size 900,500 noenhanced\nset output " + Quote(png) +
                   "\nset grid\nset key outside right\nset xlabel " + Quote(xlabel) + "\nset ylabel " + Quote(ylabel) + "\n";
  std::string stats;
  for (size_t i = 0; i < titles.size(); ++i)
    stats += "stats " + Quote(csv) + " using " + std::to_string(i + 2) + " skip 1 nooutput prefix 'S" +
             std::to_string(i) + "'\n";
  gp += stats + "positive = 1\n";
  for (size_t i = 0; i < titles.size(); ++i) gp += "if (S" + std::to_string(i) + "_min <= 0) positive = 0\n";
  gp += "if (positive) set logscale y\nplot ";
  for (size_t i = 0; i < titles.size(); ++i)
    gp += (i ? ", " : "") + Quote(csv) + " using 1:" + std::to_string(i + 2) + " skip 1 with lines lw 2 title " + Quote(titles[i]);
  gp += "\n";
  std::string script = png.substr(0, png.rfind('.')) + ".gp";
  folder.Write(script, gp);
  RunGnuplot(folder, script);
}

}  // namespace cicada::runtime

namespace cicada::runtime {

void PlotPath3d(RunFolder& folder, const std::string& csv, const std::vector<int>& rc, const std::vector<int>& yc,
                const std::string& reference_title, const std::string& output_title, const std::string& png) {
  if (!folder.png_plots()) return;  // --plots html or none: no script, no gnuplot
  auto using_ = [](const std::vector<int>& c) {
    return std::to_string(c[0]) + ":" + std::to_string(c[1]) + ":" + std::to_string(c[2]);
  };
  std::string gp = "set datafile separator ','\nset terminal pngcairo size 900,700 noenhanced\nset output " + Quote(png) +
                   "\nset grid\nset xlabel 'x [m]'\nset ylabel 'y [m]'\nset zlabel 'z [m]' rotate parallel\n"
                   "set view 60,30\nset ticslevel 0\nset key top left\nsplot " + Quote(csv) + " using " + using_(rc) +
                   " skip 1 with lines lw 2 dt 2 title " + Quote(reference_title) + ", " + Quote(csv) + " using " +
                   using_(yc) + " skip 1 with lines lw 2 title " + Quote(output_title) + "\n";
  std::string script = png.substr(0, png.rfind('.')) + ".gp";
  folder.Write(script, gp);
  RunGnuplot(folder, script);
}

}  // namespace cicada::runtime

namespace cicada::runtime {

void PlotTrackingError(RunFolder& folder, const std::string& csv, const std::vector<int>& rc,
                       const std::vector<int>& yc, const std::vector<std::string>& titles,
                       const std::string& time_unit, const std::string& png) {
  if (!folder.png_plots()) return;  // --plots html or none: no script, no gnuplot
  const size_t n = rc.size();
  std::string gp = "set datafile separator ','\nset terminal pngcairo size 900," + std::to_string(220 * n + 60) +
                   " noenhanced\nset output " + Quote(png) + "\nset grid\nset multiplot layout " +
                   std::to_string(n) + ",1\nset key top right\n";
  for (size_t i = 0; i < n; ++i) {
    gp += (i + 1 == n ? "set xlabel " + Quote("t [" + time_unit + "]") + "\n" : std::string("unset xlabel\n")) +
          "plot " + Quote(csv) + " using 1:($" + std::to_string(rc[i]) + " - $" + std::to_string(yc[i]) +
          ") skip 1 with lines lw 2 title " + Quote(titles[i]) + "\n";
  }
  gp += "unset multiplot\n";
  std::string script = png.substr(0, png.rfind('.')) + ".gp";
  folder.Write(script, gp);
  RunGnuplot(folder, script);
}

}  // namespace cicada::runtime
