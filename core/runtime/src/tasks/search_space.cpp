#include "tasks/search_space.hpp"

namespace cicada::runtime {

namespace {
// Appends without the key search of Json::operator[]: only for keys known to be unique (tunable
// names are, the graph builder makes them from unique component names).
void AppendUnique(Json::object_t& obj, const std::string& key, Json value) {
  obj.Json::object_t::Container::emplace_back(key, std::move(value));
}
}  // namespace

Json TunableValues(const Plan& plan, const std::vector<double>& x) {
  Json::object_t obj;
  for (size_t i = 0; i < plan.tunables.size() && i < x.size(); ++i) AppendUnique(obj, plan.tunables[i].name, x[i]);
  return Json(std::move(obj));
}

Json TunableValuesByGroup(const Plan& plan, const std::vector<double>& x) {
  std::vector<Json::object_t> groups(plan.group_names.size());  // Tunable::group indexes group_names
  std::vector<int> first_seen;
  for (size_t i = 0; i < plan.tunables.size() && i < x.size(); ++i) {
    const Tunable& tu = plan.tunables[i];
    if (groups[tu.group].empty()) first_seen.push_back(tu.group);
    AppendUnique(groups[tu.group], tu.name, x[i]);
  }
  Json::object_t obj;
  for (int g : first_seen) AppendUnique(obj, plan.group_names[g], Json(std::move(groups[g])));
  return Json(std::move(obj));
}

SearchSpace MakeSearchSpace(const Plan& plan) {
  SearchSpace space;
  for (auto& tu : plan.tunables) {
    space.lower.push_back(tu.lo);
    space.upper.push_back(tu.hi);
    space.is_integer.push_back(tu.integer ? 1 : 0);
    space.group_id.push_back(tu.group);
  }
  space.n_groups = static_cast<int>(plan.group_names.size());
  return space;
}

}  // namespace cicada::runtime
