// Equal budgets in a compare (issue 25 item 1): a method whose optimizer would stop by its own
// rule before task.max_evaluations is refused by validate and run, unless task.budgets is
// "own_rules", which the table then states; every table has an "Evaluations used" column.
#include <algorithm>
#include <fstream>
#include <sstream>

#include <doctest/doctest.h>

#include "support.hpp"

using namespace test;

namespace {

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool Has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// Two PSO methods on the 2-D sphere: `a` and `b` are their params; 2 runs at `budget` each.
std::string SphereCompare(const std::string& a, const std::string& b, long budget, const std::string& extra = "") {
  return "{\n"
         "  \"components\": { \"f\": { \"type\": \"sphere\", \"params\": { \"dim\": 2 } } },\n"
         "  \"simulation\": { \"t_end\": 1.0, \"dt\": 1.0 },\n"
         "  \"task\": {\n"
         "    \"kind\": \"compare\", \"runs\": 3, \"max_evaluations\": " + std::to_string(budget) + ",\n" + extra +
         "    \"objective\": { \"signal\": \"f.f\" },\n"
         "    \"methods\": [\n"
         "      { \"name\": \"Full\", \"optimizer\": { \"type\": \"pso\", \"params\": " + a + " } },\n"
         "      { \"name\": \"PSO\", \"optimizer\": { \"type\": \"pso\", \"params\": " + b + " } }\n"
         "    ]\n"
         "  }\n"
         "}\n";
}

const char* kFull = "{ \"swarm_size\": 20, \"generations\": 20 }";   // 400
const char* kShort = "{ \"swarm_size\": 20, \"generations\": 10 }";  // 200

// The "| name |" row of a markdown table.
std::string Row(const std::string& md, const std::string& name) {
  const size_t at = md.find("| " + name + " |");
  return at == std::string::npos ? "" : md.substr(at, md.find('\n', at) - at);
}

}  // namespace

TEST_CASE("compare: a method stopped by its own rule before the budget is refused, naming it and both numbers") {
  const std::string dir = TempDir("budgets-refused");
  WriteFile(dir + "/cmp.json", SphereCompare(kFull, kShort, 400));
  for (const std::string cmd : {"validate '" + dir + "/cmp.json'", "run '" + dir + "/cmp.json' --out '" + dir + "/out' --quiet"}) {
    const CommandResult r = Cli(cmd);
    CHECK_MESSAGE(r.status == 2, r.output);
    CHECK_MESSAGE(Has(r.output, "method 'PSO' (optimizer 'pso') stops by its own rule (generations) after 200 "
                                "evaluations, but task.max_evaluations is 400"),
                  r.output);
    CHECK_MESSAGE(Has(r.output, "task.budgets to \"own_rules\""), r.output);
    CHECK_MESSAGE(!Has(r.output, "method 'Full'"), r.output);  // the method that spends the budget is fine
  }
  CHECK_FALSE(Exists(dir + "/out"));
}

TEST_CASE("compare: the committed reduced backstepping compare with one method at 10 generations is refused") {
  // The reproduction of issue 25: PSO 20 x 10 = 200 evaluations for "Backstepping", 400 for the other.
  const CommandResult r = Cli("validate configs/compare_rbf_backstepping_spiral_reduced.json "
                              "--set task.methods.1.optimizer.params.generations=10",
                              CICADA_SOURCE_DIR);
  CHECK_MESSAGE(r.status == 2, r.output);
  CHECK_MESSAGE(Has(r.output, "method 'Backstepping' (optimizer 'pso') stops by its own rule (generations) after 200 "
                              "evaluations, but task.max_evaluations is 400"),
                r.output);
  const CommandResult ok = Cli("validate configs/compare_rbf_backstepping_spiral_reduced.json", CICADA_SOURCE_DIR);
  CHECK_MESSAGE(ok.status == 0, ok.output);
}

TEST_CASE("compare: task.budgets \"own_rules\" runs unequal budgets and the table says so") {
  const std::string dir = TempDir("budgets-own");
  WriteFile(dir + "/cmp.json", SphereCompare(kFull, kShort, 400, "    \"budgets\": \"own_rules\",\n"));
  const CommandResult r = Cli("run '" + dir + "/cmp.json' --out '" + dir + "/out' --quiet");
  REQUIRE_MESSAGE(r.status == 0, r.output);
  const std::string md = ReadText(dir + "/out/comparison.md");
  CHECK_MESSAGE(Has(md, "Budgets: each method's own rules (task.budgets \"own_rules\"), at most 400 evaluations per run"), md);
  CHECK_FALSE(Has(md, "evaluations per run for every method"));
  CHECK_MESSAGE(Has(Row(md, "PSO"), "| 200 (200–200) |"), md);
  CHECK_MESSAGE(Has(Row(md, "Full"), "| 400 (400–400) |"), md);
  const Json m = Json::parse(ReadText(dir + "/out/metrics.json"));
  CHECK(m["budgets"] == "own_rules");
  CHECK(m["methods"][1]["evaluations_used"]["max"] == 200);

  WriteFile(dir + "/bad.json", SphereCompare(kFull, kShort, 400, "    \"budgets\": \"own_rule\",\n"));
  const CommandResult bad = Cli("validate '" + dir + "/bad.json'");
  CHECK(bad.status == 2);
  CHECK_MESSAGE(Has(bad.output, "not 'own_rule' (did you mean 'own_rules'?)"), bad.output);
}

TEST_CASE("compare: the Evaluations used column agrees with each run's evaluations, a stall rule's early stop shown") {
  const std::string dir = TempDir("budgets-column");
  // A stall rule stops after 3 generations that improve the best by less than 10 % (relative):
  // early, and after a different count in each run (100, 70, 50 here). Allowed under equal
  // budgets: it depends on the fitness.
  const std::string stall = "{ \"swarm_size\": 10, \"generations\": 40, \"stall_generations\": 3, \"function_tolerance\": 0.1 }";
  WriteFile(dir + "/cmp.json", SphereCompare("{ \"swarm_size\": 10, \"generations\": 40 }", stall, 400));
  const CommandResult r = Cli("run '" + dir + "/cmp.json' --out '" + dir + "/out' --quiet");
  REQUIRE_MESSAGE(r.status == 0, r.output);
  const std::string md = ReadText(dir + "/out/comparison.md");
  CHECK(Has(md, "| Evaluations used |"));
  CHECK(Has(md, "Budget: 400 evaluations per run for every method."));
  const Json m = Json::parse(ReadText(dir + "/out/metrics.json"));
  for (const Json& method : m["methods"]) {
    std::vector<double> used;
    for (const Json& run : method["runs"]) used.push_back(run["evaluations"].get<double>());
    const auto [lo, hi] = std::minmax_element(used.begin(), used.end());
    double mean = 0;
    for (double u : used) mean += u / used.size();
    const Json& col = method["evaluations_used"];
    CHECK(col["min"].get<double>() == *lo);
    CHECK(col["max"].get<double>() == *hi);
    CHECK(col["mean"].get<double>() == doctest::Approx(mean));
    char cell[96];
    std::snprintf(cell, sizeof cell, "| %.6g (%.6g–%.6g) |", mean, *lo, *hi);
    CHECK_MESSAGE(Has(Row(md, method["name"].get<std::string>()), cell), md);
  }
  CHECK(m["methods"][0]["evaluations_used"]["min"] == 400);
  CHECK(m["methods"][1]["evaluations_used"]["max"].get<double>() < 400);  // the stall rule stopped it early
  CHECK(m["methods"][1]["evaluations_used"]["min"] < m["methods"][1]["evaluations_used"]["max"]);
  const std::string csv = ReadText(dir + "/out/comparison.csv");
  CHECK(Has(csv.substr(0, csv.find('\n')), ",evaluations_mean,evaluations_min,evaluations_max"));
}

TEST_CASE("compare: a budget beyond the dry run's reach is not checked, and a note says so") {
  const std::string dir = TempDir("budgets-beyond");
  WriteFile(dir + "/cmp.json", SphereCompare(kFull, kShort, 3000000));
  const CommandResult r = Cli("validate '" + dir + "/cmp.json'");
  CHECK_MESSAGE(r.status == 0, r.output);
  CHECK_MESSAGE(Has(r.output, "note: task.max_evaluations 3000000 is above 2000000: the methods' own stopping rules are "
                              "not checked"),
                r.output);
}
