// report.html (docs/report.md): thinning keeps every interval's extremes, every logged signal
// has a chart, the compare table is comparison.csv's, `cicada report` remakes the run's page from
// the folder alone, runs/index.html links the reports, and --plots chooses the files.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "child.hpp"
#include "cicada/runtime/method_files.hpp"
#include "cicada/runtime/report.hpp"
#include "results/report_folder.hpp"
#include "results/report_sections.hpp"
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
  for (size_t c = 1; c < ts.header.size(); ++c)
    CHECK_MESSAGE(drawn.count(cicada::runtime::LegendLabel(ts.header[c])), ts.header[c]);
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

  // The best run of each method overlaid: every method's file, every column of it in its panel.
  const Json metrics = Json::parse(ReadText(dir + "/out/metrics.json"));
  std::set<std::string> overlaid;
  size_t overlay_charts = 0;
  for (const Json& c : charts) {
    if (c["xlabel"] != "t [s]" || !c["categories"].empty()) continue;
    ++overlay_charts;
    for (size_t i = 1; i < c["labels"].size(); ++i) overlaid.insert(c["labels"][i].get<std::string>());
  }
  CHECK(overlay_charts == 2);  // the objective's reference and output together, then the controller's u
  REQUIRE(metrics["methods"].size() == 3);
  for (const Json& m : metrics["methods"]) {
    const std::string name = m["name"].get<std::string>(), file = "timeseries_" + cicada::runtime::MethodSlug(name) + ".csv";
    CAPTURE(file);
    REQUIRE(Exists(dir + "/out/" + file));
    const cicada::runtime::TextTable ts = cicada::runtime::ReportFolder(dir + "/out").Csv(file);
    REQUIRE(ts.header.size() == 4);
    for (size_t c = 1; c < ts.header.size(); ++c) {
      const std::string label = cicada::runtime::LegendLabel(ts.header[c]);
      const bool shared = ts.header[c].rfind("reference.r", 0) == 0;  // the same reference for both
      CHECK_MESSAGE(overlaid.count(shared ? label : name + ": " + label), ts.header[c]);
    }
  }
  CHECK(overlaid.size() == 7);  // reference.r once, plant.y and controller.u per method

  // Each file is the method's best run: its tuned-<method>.json flown gives the same series.
  for (const Json& m : metrics["methods"]) {
    const std::string slug = cicada::runtime::MethodSlug(m["name"].get<std::string>());
    r = Cli("run '" + dir + "/out/tuned-" + slug + ".json' --out '" + dir + "/fly-" + slug + "' --quiet --plots none");
    REQUIRE_MESSAGE(r.status == 0, r.output);
    CHECK(ReadText(dir + "/fly-" + slug + "/timeseries.csv") == ReadText(dir + "/out/timeseries_" + slug + ".csv"));
  }
}

TEST_CASE("report: the overlay of three methods' long wide series stays under 5 MB") {
  const std::string dir = TempDir("report-overlay-big");
  std::string metrics = "{\"task\": \"compare\", \"methods\": [";
  for (int k = 0; k < 3; ++k) {
    metrics += std::string(k ? "," : "") + "{\"name\": \"m" + std::to_string(k) + "\"}";
    std::string csv = "t [d]";
    for (int c = 0; c < 40; ++c) csv += ",plant.x[" + std::to_string(c) + "] [g/m3]";
    csv += "\n";
    for (int r = 0; r < 20000; ++r) {  // unthinned, the page would hold 2.4 M numbers (over 20 MB)
      csv += std::to_string(r);
      for (int c = 0; c < 40; ++c) csv += "," + std::to_string(std::sin(r * 1e-3 * (c + 1) + k));
      csv += "\n";
    }
    WriteFile(dir + "/timeseries_m" + std::to_string(k) + ".csv", csv);
  }
  WriteFile(dir + "/metrics.json", metrics + "]}\n");
  const std::string html = ReportHtml(dir);
  CHECK(html.size() < 5u * 1024 * 1024);
  const Json charts = ChartsOf(html);
  REQUIRE(charts.size() == 2);  // the (empty) strip of final fitnesses, and one signal: 3 x 40 series
  CHECK(charts[1]["labels"].size() == 121);
  CHECK(charts[1]["labels"][1] == "m0: plant.x[0] [g/m3]");
  CHECK(charts[1]["ylabel"] == "[g/m3]");
  fs::remove_all(dir);  // 23 MB of CSV
}

TEST_CASE("report: a legend shows name [unit] as the CSV header has it, and a unitless signal by its plain name") {
  const std::string dir = TempDir("report-units");
  WriteFile(dir + "/metrics.json", "{\"task\": \"simulate\"}\n");
  WriteFile(dir + "/timeseries.csv", "t [s],plant.y [],plant.u [V],plant.x[0] [],plant.x[1] []\n0,1,2,3,4\n1,2,3,4,5\n");
  const Json charts = ChartsOf(ReportHtml(dir));
  std::set<std::string> labels;
  for (const Json& c : charts)
    for (const Json& l : c["labels"]) labels.insert(l.get<std::string>());
  CHECK(labels == std::set<std::string>{"t [s]", "plant.y", "plant.u [V]", "plant.x[0]", "plant.x[1]"});
  for (const Json& c : charts) CHECK(c["ylabel"] != "[]");
}

TEST_CASE("report: a CPSO tune's swarm curves carry the names of the groups the swarms search") {
  const std::string dir = TempDir("report-cpso");
  Json cfg = Json::parse(ReadText(kQuickstart));
  cfg["task"]["optimizer"] = {{"type", "cpso"}, {"params", {{"swarm_size", 6}, {"generations", 5}}}};
  cfg["task"]["tunables"]["groups"] = {{"controller.kd", "derivative"}, {"controller.n", "derivative"}};
  cfg["task"]["max_evaluations"] = 60;
  WriteFile(dir + "/cpso.json", cfg.dump(2));
  CommandResult r = Cli("run '" + dir + "/cpso.json' --out '" + dir + "/out' --quiet");
  REQUIRE_MESSAGE(r.status == 0, r.output);
  const Json config = Json::parse(ReadText(dir + "/out/config.resolved.json"));
  std::set<std::string> groups;
  for (const Json& tu : config["tunables_resolved"]) groups.insert(tu["group"].get<std::string>());
  REQUIRE(groups.size() == 2);
  REQUIRE(groups.count("derivative"));
  bool found = false;
  for (const Json& c : ChartsOf(ReadText(dir + "/out/report.html"))) {
    if (c["xlabel"] != "generation") continue;
    found = true;
    std::set<std::string> labels;
    for (size_t i = 1; i < c["labels"].size(); ++i) labels.insert(c["labels"][i].get<std::string>());
    CHECK(labels == groups);
  }
  CHECK(found);
}

TEST_CASE("report: a fit's predicted-against-measured chart holds predictions.csv's validation rows, and the s search") {
  const std::string dir = TempDir("report-fit");
  std::string data = "x1,x2,y [m]\n";
  for (int i = 0; i < 200; ++i) {
    const double x1 = std::sin(0.37 * i), x2 = std::cos(0.11 * i);
    data += std::to_string(x1) + "," + std::to_string(x2) + "," + std::to_string(x1 * x1 + 0.5 * x2) + "\n";
  }
  WriteFile(dir + "/data.csv", data);
  WriteFile(dir + "/fit.json", R"({"name": "fit", "task": {"kind": "fit", "data": "data.csv", "inputs": ["x1", "x2"],
    "outputs": ["y [m]"], "s_range": [4, 9], "split": {"train": 0.5, "validation": 0.25, "seed": 3}}})");
  CommandResult r = Cli("run '" + dir + "/fit.json' --out '" + dir + "/out' --quiet");
  REQUIRE_MESSAGE(r.status == 0, r.output);
  const cicada::runtime::ReportFolder folder(dir + "/out");
  const cicada::runtime::TextTable p = folder.Csv("predictions.csv");
  REQUIRE(p.header == std::vector<std::string>{"sample", "split", "y [m]", "predicted y [m]"});
  REQUIRE(p.rows.size() == 200);
  // The validation rows give metrics.json's validation RMSE: they are the model's own predictions.
  const Json m = Json::parse(ReadText(dir + "/out/metrics.json"));
  double sum = 0;
  std::vector<std::pair<double, double>> validation;
  for (size_t i = 0; i < p.rows.size(); ++i) {
    CHECK(p.rows[i][0] == std::to_string(i));
    if (p.rows[i][1] != "validation") continue;
    const double y = std::stod(p.rows[i][2]), yp = std::stod(p.rows[i][3]);
    sum += (y - yp) * (y - yp), validation.push_back({y, yp});
  }
  REQUIRE(validation.size() == m["split"]["validation"].get<size_t>());
  CHECK(std::sqrt(sum / validation.size()) == doctest::Approx(m["validation"]["rmse"][0].get<double>()).epsilon(1e-12));

  const Json charts = ChartsOf(ReadText(dir + "/out/report.html"));
  const Json* scatter = nullptr;
  const Json* search = nullptr;
  for (const Json& c : charts) {
    if (c["points"].size() == 1) scatter = &c;
    if (c["title"].get<std::string>().rfind("Validation criterion", 0) == 0) search = &c;
  }
  REQUIRE(scatter);
  CHECK((*scatter)["labels"] == Json::array({"measured y [m]", "predicted (validation)", "predicted = measured"}));
  REQUIRE((*scatter)["rows"].size() == validation.size());  // few rows: every one drawn
  std::sort(validation.begin(), validation.end());
  std::multiset<std::pair<double, double>> want, got;
  for (auto& [y, yp] : validation) want.insert({cicada::runtime::Rounded(y), cicada::runtime::Rounded(yp)});
  for (const Json& row : (*scatter)["rows"]) {
    got.insert({row[0].get<double>(), row[1].get<double>()});
    CHECK(row[2] == row[0]);  // the line where predicted equals measured
  }
  CHECK(got == want);
  REQUIRE(search);
  const cicada::runtime::TextTable sel = folder.Csv("selection.csv");
  REQUIRE((*search)["rows"].size() == sel.rows.size());
  CHECK((*search)["rows"].size() == 6);  // s = 4..9
  for (size_t i = 0; i < sel.rows.size(); ++i) {
    CHECK((*search)["rows"][i][0].get<double>() == std::stod(sel.rows[i][0]));
    CHECK((*search)["rows"][i][1].get<double>() == cicada::runtime::Rounded(std::stod(sel.rows[i][2])));  // criterion
  }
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
