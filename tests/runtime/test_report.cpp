// report.html (docs/report.md): thinning keeps every interval's extremes, every logged signal
// has a chart, the compare table is comparison.csv's, `cicada report` remakes the run's page from
// the folder alone, runs/index.html links the reports, and --plots chooses the files.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <set>

#include "child.hpp"
#include "cicada/runtime/report.hpp"
#include "results/report_folder.hpp"
#include "support.hpp"

using namespace test;
namespace fs = std::filesystem;

namespace {

const std::string kQuickstart = std::string(CICADA_SOURCE_DIR) + "/configs/quickstart_narx_pid_pso.json";
const std::string kCompare = std::string(CICADA_SOURCE_DIR) + "/configs/compare_narx_pid_pso_vs_nlopt.json";

// The charts the page draws: the JSON in its #report-data element.
Json ChartsOf(const std::string& html) {
  const std::string open = "<script type=\"application/json\" id=\"report-data\">";
  const size_t a = html.find(open);
  REQUIRE(a != std::string::npos);
  const size_t b = html.find("</script>", a);
  return Json::parse(html.substr(a + open.size(), b - a - open.size()));
}

// The cells of the first <table> after `marker`, row by row.
std::vector<std::vector<std::string>> TableAfter(const std::string& html, const std::string& marker) {
  std::vector<std::vector<std::string>> rows;
  size_t at = html.find(marker);
  REQUIRE(at != std::string::npos);
  const size_t end = html.find("</table>", at);
  for (size_t tr = html.find("<tr>", at); tr < end; tr = html.find("<tr>", tr + 1)) {
    std::vector<std::string> row;
    const size_t row_end = html.find("</tr>", tr);
    for (size_t c = html.find("<t", tr + 3); c < row_end; c = html.find("<t", c + 1)) {
      const size_t s = html.find('>', c) + 1, e = html.find("</t", s);
      row.push_back(html.substr(s, e - s));
      c = e;
    }
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

TEST_CASE("report: thinning keeps each interval's minimum and maximum, and the first and last row") {
  const size_t n = 100000, intervals = 100;
  std::vector<std::vector<double>> cols(2, std::vector<double>(n));
  for (size_t r = 0; r < n; ++r) cols[0][r] = std::sin(0.01 * r), cols[1][r] = std::cos(0.003 * r);
  cols[0][54321] = 1e6;    // a one-sample peak
  cols[1][777] = -1e6;     // and a one-sample dip
  const std::vector<size_t> kept = ThinnedRows(cols, n, intervals);
  CHECK(kept.size() <= 2 * intervals * cols.size() + 2);
  CHECK(kept.front() == 0);
  CHECK(kept.back() == n - 1);
  CHECK(std::is_sorted(kept.begin(), kept.end()));
  const std::set<size_t> k(kept.begin(), kept.end());
  CHECK(k.count(54321));
  CHECK(k.count(777));
  for (size_t i = 0; i < intervals; ++i) {  // every interval's extremes, of every column
    const size_t b = n * i / intervals, e = n * (i + 1) / intervals;
    for (const auto& c : cols) {
      const auto lo = std::min_element(c.begin() + b, c.begin() + e), hi = std::max_element(c.begin() + b, c.begin() + e);
      bool lo_kept = false, hi_kept = false;
      for (size_t r : kept) lo_kept |= r >= b && r < e && c[r] == *lo, hi_kept |= r >= b && r < e && c[r] == *hi;
      CHECK(lo_kept);
      CHECK(hi_kept);
    }
  }
  CHECK(ThinnedRows(cols, 50, intervals).size() == 50);  // few rows: all of them
}

TEST_CASE("report: a long wide series stays under 5 MB, every column drawn") {
  const std::string dir = TempDir("report-big");
  WriteFile(dir + "/metrics.json", "{\"task\": \"simulate\"}\n");
  std::string csv = "t [s]";
  for (int c = 0; c < 40; ++c) csv += ",plant.x[" + std::to_string(c) + "] [mg/l]";
  csv += "\n";
  for (int r = 0; r < 40000; ++r) {
    csv += std::to_string(r);
    for (int c = 0; c < 40; ++c) csv += "," + std::to_string(std::sin(r * 1e-3 * (c + 1)));
    csv += "\n";
  }
  WriteFile(dir + "/timeseries.csv", csv);
  const std::string html = ReportHtml(dir);
  CHECK(html.size() < 5u * 1024 * 1024);
  const Json charts = ChartsOf(html);
  REQUIRE(charts.size() == 1);  // one signal: its 40 elements in one panel
  CHECK(charts[0]["labels"].size() == 41);
  CHECK(charts[0]["ylabel"] == "[mg/l]");
}

TEST_CASE("report: a simulate's report has a chart for every logged signal, and cicada report remakes it") {
  const std::string dir = TempDir("report-sim");
  std::string cfg = ReadText(kQuickstart);
  const std::string from = "\"kind\": \"tune\"";
  cfg.replace(cfg.find(from), from.size(), "\"kind\": \"simulate\"");
  WriteFile(dir + "/sim.json", cfg);
  CommandResult r = Cli("run '" + dir + "/sim.json' --out '" + dir + "/out' --quiet");
  REQUIRE_MESSAGE(r.status == 0, r.output);
  const std::string html = ReadText(dir + "/out/report.html");
  std::set<std::string> drawn;
  for (const Json& c : ChartsOf(html))
    for (size_t i = 1; i < c["labels"].size(); ++i) drawn.insert(c["labels"][i].get<std::string>());
  const cicada::runtime::TextTable ts = cicada::runtime::ReportFolder(dir + "/out").Csv("timeseries.csv");
  REQUIRE(ts.header.size() > 1);
  for (size_t c = 1; c < ts.header.size(); ++c) CHECK_MESSAGE(drawn.count(ts.header[c]), ts.header[c]);
  CHECK(html.find("Dygraph") != std::string::npos);  // the library, inlined
  CHECK(html.find("<script src") == std::string::npos);

  fs::remove(dir + "/out/report.html");
  r = Cli("report '" + dir + "/out'");
  REQUIRE_MESSAGE(r.status == 0, r.output);
  CHECK(ReadText(dir + "/out/report.html") == html);  // from the folder's files alone, the same page

  r = Cli("report '" + dir + "'");  // a folder of runs: the index, linking the report
  REQUIRE_MESSAGE(r.status == 0, r.output);
  const std::string index = ReadText(dir + "/index.html");
  CHECK(index.find("<a href=\"out/report.html\">out</a>") != std::string::npos);
  CHECK(index.find("simulate") != std::string::npos);
  CHECK(index.find("completed") != std::string::npos);

  r = Cli("report '" + dir + "/nowhere'");
  CHECK(r.status == 2);
  CHECK(r.output.find("nowhere") != std::string::npos);
}

TEST_CASE("report: a compare's table holds comparison.csv's cells, and a strip of every run") {
  const std::string dir = TempDir("report-cmp");
  CommandResult r = Cli("run '" + kCompare + "' --out '" + dir + "/out' --quiet --set task.runs=3");
  REQUIRE_MESSAGE(r.status == 0, r.output);
  const std::string html = ReadText(dir + "/out/report.html");
  const cicada::runtime::TextTable csv = cicada::runtime::ReportFolder(dir + "/out").Csv("comparison.csv");
  const auto table = TableAfter(html, "<h2>Comparison</h2>");
  REQUIRE(table.size() == csv.rows.size() + 1);
  CHECK(table[0] == csv.header);
  for (size_t i = 0; i < csv.rows.size(); ++i) CHECK(table[i + 1] == csv.rows[i]);
  const Json charts = ChartsOf(html);
  bool strip = false, band = false;
  for (const Json& c : charts) {
    if (!c["categories"].empty()) {
      strip = true;
      CHECK(c["rows"].size() == 3 * c["categories"].size());
    }
    if (c["bands"] == true) {
      band = true;
      CHECK(c["labels"].size() == csv.rows.size() + 1);
    }
  }
  CHECK(strip);
  CHECK(band);
}

TEST_CASE("report: --plots chooses report.html, the gnuplot files, both or neither") {
  const std::string dir = TempDir("report-plots");
  std::string cfg = ReadText(kQuickstart);
  const std::string from = "\"kind\": \"tune\"";
  cfg.replace(cfg.find(from), from.size(), "\"kind\": \"simulate\"");
  WriteFile(dir + "/sim.json", cfg);
  struct Case { const char* plots; bool html, gp; };
  for (Case c : {Case{"none", false, false}, Case{"png", false, true}, Case{"all", true, true}, Case{"html", true, false}}) {
    CAPTURE(c.plots);
    const std::string out = dir + "/" + c.plots;
    CommandResult r = Cli("run '" + dir + "/sim.json' --out '" + out + "' --quiet --plots " + c.plots);
    REQUIRE_MESSAGE(r.status == 0, r.output);
    CHECK(Exists(out + "/report.html") == c.html);
    CHECK(Exists(out + "/timeseries.gp") == c.gp);
    CHECK(ReadText(out + "/timeseries.csv") == ReadText(dir + "/none/timeseries.csv"));
  }
  CommandResult r = Cli("run '" + dir + "/sim.json' --out '" + dir + "/bad' --plots svg");
  CHECK(r.status == 2);
  CHECK(r.output.find("--plots") != std::string::npos);
  CHECK_FALSE(Exists(dir + "/bad"));
}
