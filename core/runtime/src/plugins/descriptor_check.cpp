#include "plugins/descriptor_check.hpp"

#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

namespace cicada::runtime {

namespace {

[[noreturn]] void Fault(const std::string& who, const std::string& what) {
  throw std::runtime_error(who + ": " + what);
}

std::string Number(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

// The entry points every caller relies on; the optional ones are checked where they are used.
template <class Api>
void CheckCommon(const Api* api, const std::string& who) {
  if (!api->name || !*api->name) Fault(who, "the table has an empty type name");
  if (!api->describe || !api->create || !api->destroy || !api->last_error || !api->configure || !api->reset)
    Fault(who, "an entry the host calls (describe, create, destroy, last_error, configure or reset) is NULL");
  const char* d = api->describe();
  if (!d) Fault(who, "describe() returned NULL (no descriptor)");
}

template <class Ports>
void CheckNames(const Ports& items, const std::string& who, const char* what) {
  std::set<std::string> seen;
  for (const auto& p : items) {
    if (p.name.empty()) Fault(who, std::string("a ") + what + " has an empty name");
    if (!seen.insert(p.name).second) Fault(who, std::string(what) + " '" + p.name + "' is declared twice");
  }
}

// Element names and units: one per element of a port of numeric size, names unique; of a port
// sized by a parameter the lengths are checked when the graph is built (the names are used only
// when they match the size there).
void CheckElements(const std::vector<PortInfo>& ports, const std::string& who) {
  for (const PortInfo& p : ports) {
    const std::string port = "port '" + p.name + "'";
    if (!p.element_units.empty() && p.element_units.size() != p.elements.size())
      Fault(who, port + ": " + std::to_string(p.element_units.size()) + " element units for " +
                     std::to_string(p.elements.size()) + " element names");
    if (p.elements.empty()) continue;
    if (p.size_param.empty() && p.elements.size() != static_cast<size_t>(p.size))
      Fault(who, port + ": " + std::to_string(p.elements.size()) + " element names for " + std::to_string(p.size) +
                     " elements");
    std::set<std::string> seen;
    for (const std::string& e : p.elements)
      if (e.empty() || !seen.insert(e).second) Fault(who, port + ": element name '" + e + "' is empty or declared twice");
  }
}

// Each number of a default (a scalar, or every element of a vector's) within [lo, hi].
void CheckDefault(const ParamInfo& p, const std::string& who) {
  const Json& v = p.default_value;
  auto check = [&](const Json& x) {
    if (!x.is_number()) return;
    const double d = x.get<double>();
    if (!(d >= p.lo && d <= p.hi))
      Fault(who, "parameter '" + p.name + "': default " + Number(d) + " is outside [" + Number(p.lo) + ", " +
                     Number(p.hi) + "]");
  };
  if (v.is_array())
    for (const Json& x : v) check(x);
  else
    check(v);
}

}  // namespace

void CheckBlockTable(const cicada_block_api* api, int index) {
  const std::string at = "block table " + std::to_string(index);
  if (!api) Fault(at, "is NULL");
  if (!CICADA_HAS_FIELD(api, cicada_block_api, reset)) Fault(at, "is truncated");
  CheckCommon(api, api->name && *api->name ? "component '" + std::string(api->name) + "'" : at);
  if (!api->set_parameters || !api->init || !api->output || !api->derivatives || !api->update)
    Fault("component '" + std::string(api->name) + "'",
          "an entry the host calls (set_parameters, init, output, derivatives or update) is NULL");
}

void CheckOptimizerTable(const cicada_optimizer_api* api, int index) {
  const std::string at = "optimizer table " + std::to_string(index);
  if (!api) Fault(at, "is NULL");
  if (!CICADA_HAS_FIELD(api, cicada_optimizer_api, reset)) Fault(at, "is truncated");
  CheckCommon(api, api->name && *api->name ? "optimizer '" + std::string(api->name) + "'" : at);
  if (!api->init || !api->ask || !api->tell || !api->is_done || !api->recommend || !api->report)
    Fault("optimizer '" + std::string(api->name) + "'",
          "an entry the host calls (init, ask, tell, is_done, recommend or report) is NULL");
}

void CheckDescriptor(const Descriptor& d, const char* table_name) {
  const std::string who = "component '" + std::string(table_name) + "'";
  if (d.name.empty()) Fault(who, "its descriptor has an empty name");
  if (d.name != table_name) Fault(who, "its descriptor is named '" + d.name + "'");
  CheckNames(d.inputs, who, "input");
  CheckNames(d.outputs, who, "output");
  CheckElements(d.inputs, who);
  CheckElements(d.outputs, who);
  CheckNames(d.model_slots, who, "model slot");
  CheckNames(d.parameters, who, "parameter");
  for (const ParamInfo& p : d.parameters) {
    if (std::isnan(p.lo) || std::isnan(p.hi) || p.lo > p.hi)
      Fault(who, "parameter '" + p.name + "': min " + Number(p.lo) + " is above max " + Number(p.hi));
    if (p.numeric()) CheckDefault(p, who);
  }
}

}  // namespace cicada::runtime
