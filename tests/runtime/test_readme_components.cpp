// The README's "Components that ship" table names exactly the components `cicada plugins --json`
// lists: a new plugin without a README row, or a row for a component that is gone, fails here.
#include <fstream>
#include <set>
#include <sstream>

#include <doctest/doctest.h>

#include "support.hpp"

using namespace test;

namespace {

// The `name`s in the second column of the table under "## Components that ship".
std::set<std::string> ReadmeComponents() {
  std::ifstream in(std::string(CICADA_SOURCE_DIR) + "/README.md");
  std::string line;
  while (std::getline(in, line) && line != "## Components that ship") {
  }
  std::set<std::string> names;
  bool in_table = false;
  while (std::getline(in, line) && line.rfind("## ", 0) != 0) {
    if (line.rfind("|", 0) != 0) {
      if (in_table) break;  // the table has ended
      continue;
    }
    in_table = true;
    const size_t a = line.find('|', 1), b = line.find('|', a + 1);
    const std::string cell = line.substr(a + 1, b - a - 1);
    for (size_t open = cell.find('`'); open != std::string::npos; open = cell.find('`', open + 1)) {
      const size_t close = cell.find('`', open + 1);
      names.insert(cell.substr(open + 1, close - open - 1));
      open = close;
    }
  }
  return names;
}

}  // namespace

TEST_CASE("readme: the component table names every component cicada plugins lists, and no other") {
  const std::set<std::string> readme = ReadmeComponents();
  REQUIRE(readme.size() > 10);
  CommandResult r = Cli("plugins --json");
  REQUIRE_MESSAGE(r.status == 0, r.output);
  std::set<std::string> shipped;
  const std::string test_plugins = CICADA_TEST_PLUGIN_DIR;  // Cli() adds them; they do not ship
  for (const Json& c : Json::parse(r.output))
    if (c["library"].get<std::string>().rfind(test_plugins, 0) != 0) shipped.insert(c["name"].get<std::string>());
  REQUIRE(shipped.size() > 10);
  for (const std::string& n : shipped) CHECK_MESSAGE(readme.count(n) == 1, "README.md has no row for " << n);
  for (const std::string& n : readme) CHECK_MESSAGE(shipped.count(n) == 1, "README.md lists " << n << ", which cicada plugins does not");
}
