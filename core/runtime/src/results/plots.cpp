#include "cicada/runtime/plots.hpp"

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

void PlotTimeSeries(RunFolder& folder, const std::string& csv, const std::vector<std::string>& headers,
                    const std::vector<std::vector<int>>& panels, const std::string& png) {
  if (!folder.png_plots()) return;  // --plots html or none: no script, no gnuplot
  if (panels.empty()) return;
  std::string gp = "set datafile separator ','\nset terminal pngcairo size 1000," +
                   std::to_string(260 * panels.size() + 60) + " noenhanced\nset output " + Quote(png) +
                   "\nset multiplot layout " + std::to_string(panels.size()) + ",1\nset grid\nset key outside right\n";
  for (size_t p = 0; p < panels.size(); ++p) {
    if (p + 1 == panels.size()) gp += "set xlabel 't [s]'\n";
    gp += "plot ";
    for (size_t i = 0; i < panels[p].size(); ++i) {
      int c = panels[p][i];
      gp += (i ? ", " : "") + Quote(csv) + " using 1:" + std::to_string(c) + " skip 1 with lines title " +
            Quote(headers[c - 1]);
    }
    gp += "\n";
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
                       const std::vector<int>& yc, const std::vector<std::string>& titles, const std::string& png) {
  if (!folder.png_plots()) return;  // --plots html or none: no script, no gnuplot
  const size_t n = rc.size();
  std::string gp = "set datafile separator ','\nset terminal pngcairo size 900," + std::to_string(220 * n + 60) +
                   " noenhanced\nset output " + Quote(png) + "\nset grid\nset multiplot layout " +
                   std::to_string(n) + ",1\nset key top right\n";
  for (size_t i = 0; i < n; ++i) {
    gp += std::string(i + 1 == n ? "set xlabel 't [s]'\n" : "unset xlabel\n") + "plot " + Quote(csv) + " using 1:($" +
          std::to_string(rc[i]) + " - $" + std::to_string(yc[i]) + ") skip 1 with lines lw 2 title " +
          Quote(titles[i]) + "\n";
  }
  gp += "unset multiplot\n";
  std::string script = png.substr(0, png.rfind('.')) + ".gp";
  folder.Write(script, gp);
  RunGnuplot(folder, script);
}

}  // namespace cicada::runtime
