#include "tasks/swarm_histories.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>

#include "cicada/runtime/plots.hpp"

namespace cicada::runtime {

bool WriteSwarmHistories(RunFolder& folder, const std::vector<const Json*>& reports,
                         const std::vector<std::string>& group_names, const std::string& stem) {
  if (reports.empty()) return false;
  const Json& first = *reports[0];
  if (!first.contains("swarms") || !first["swarms"].is_array() || first["swarms"].empty()) return false;
  const size_t S = first["swarms"].size();
  size_t G = SIZE_MAX;
  for (const Json* r : reports) {
    const Json& sw = (*r)["swarms"];
    for (size_t q = 0; q < S && q < sw.size(); ++q) G = std::min(G, sw[q]["history"].size());
  }
  if (G == SIZE_MAX || G == 0) return false;
  std::string csv = "generation";
  std::vector<std::string> names;
  for (size_t q = 0; q < S; ++q) {
    const Json& g = first["swarms"][q].contains("group") ? first["swarms"][q]["group"] : Json();
    std::string label = std::to_string(q);
    if (g.is_number_integer() && g.get<long>() >= 0 && g.get<size_t>() < group_names.size())
      label = group_names[g.get<size_t>()];
    else if (!g.is_null())
      label = g.dump();
    names.push_back("swarm " + std::to_string(q) + " (" + label + ")");
    csv += ",swarm" + std::to_string(q);
  }
  csv += "\n";
  char buf[32];
  for (size_t g = 0; g < G; ++g) {
    csv += std::to_string(g);
    for (size_t q = 0; q < S; ++q) {
      double sum = 0;
      int n = 0;
      for (const Json* r : reports) {
        const Json& h = (*r)["swarms"][q]["history"][g]["best"];
        if (h.is_number()) sum += h.get<double>(), ++n;
      }
      std::snprintf(buf, sizeof buf, "%.12g", n ? sum / n : 0.0);
      csv += "," + (n ? std::string(buf) : std::string(""));
    }
    csv += "\n";
  }
  folder.Write(stem + ".csv", csv);
  PlotColumns(folder, stem + ".csv", names, "generation",
              reports.size() == 1 ? "swarm best fitness" : "mean best fitness over runs", stem + ".png");
  return true;
}

}  // namespace cicada::runtime
