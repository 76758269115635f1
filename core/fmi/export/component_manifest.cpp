#include "component_manifest.hpp"

#include <cmath>
#include <limits>

namespace cicada::fmi_export {

namespace {
// JSON has no infinity: an unbounded side is null.
nlohmann::json Bound(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
double BoundOf(const nlohmann::json& j, double infinite) { return j.is_null() ? infinite : j.get<double>(); }
}  // namespace

nlohmann::json ComponentManifest::ToJson() const {
  nlohmann::json ps = nlohmann::json::array();
  for (const ExportedParameter& p : parameters)
    ps.push_back({{"name", p.name}, {"type", p.type}, {"element", p.element}, {"start", p.start},
                  {"min", Bound(p.lo)}, {"max", Bound(p.hi)}});
  return {{"format", 1},   {"library", library}, {"component", component}, {"guid", guid},
          {"sample_time", sample_time}, {"nu", nu}, {"ny", ny}, {"params", params}, {"parameters", ps}};
}

ComponentManifest ComponentManifest::FromJson(const nlohmann::json& j) {
  const double inf = std::numeric_limits<double>::infinity();
  ComponentManifest m;
  m.library = j.at("library").get<std::string>();
  m.component = j.at("component").get<std::string>();
  m.guid = j.at("guid").get<std::string>();
  m.sample_time = j.at("sample_time").get<double>();
  m.nu = j.at("nu").get<int>();
  m.ny = j.at("ny").get<int>();
  m.params = j.at("params");
  for (const nlohmann::json& p : j.at("parameters"))
    m.parameters.push_back({p.at("name").get<std::string>(), p.at("type").get<std::string>(), p.at("element").get<int>(),
                            p.at("start").get<double>(), BoundOf(p.at("min"), -inf), BoundOf(p.at("max"), inf)});
  return m;
}

}  // namespace cicada::fmi_export
