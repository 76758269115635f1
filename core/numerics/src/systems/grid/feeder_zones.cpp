#include "cicada/numerics/systems/grid/feeder_zones.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

namespace cicada::numerics {

using feeder::FeederData;

namespace {

std::string Pu(Complex z) {
  char text[64];
  std::snprintf(text, sizeof text, "%.6g%+.6gj pu", z.real(), z.imag());
  return text;
}

// What makes a radial flow diverge is nearly always one row: a load too heavy or a branch too
// long for the feeder to carry. Name the largest of each, with their lines, so the user can look.
std::string LargestRows(const FeederData& d) {
  std::string text;
  const auto load = std::max_element(d.buses.begin(), d.buses.end(), [](const feeder::Bus& a, const feeder::Bus& b) {
    return std::abs(a.load) < std::abs(b.load);
  });
  if (load != d.buses.end())
    text += "the largest load is bus '" + load->name + "' (" + load->where.Str() + ", " + Pu(load->load) + ")";
  const auto z = std::max_element(d.branches.begin(), d.branches.end(), [](const feeder::Branch& a,
                                                                            const feeder::Branch& b) {
    return std::abs(a.z) < std::abs(b.z);
  });
  if (z != d.branches.end())
    text += std::string(text.empty() ? "" : "; ") + "the largest impedance is branch '" + z->name + "' (" +
            z->where.Str() + ", " + Pu(z->z) + ")";
  return text;
}

}  // namespace

std::vector<double> VoltageSensitivity(const FeederData& d, const RadialNetwork& net, double dq) {
  const int n = net.bus_count;
  RadialPowerFlow pf(net, {1e-13, 200, 0.2});
  std::vector<Complex> s(n), y(n, Complex(0, 0));
  for (int i = 0; i < n; ++i) s[i] = d.buses[i].load;
  for (const auto& c : d.capacitors) y[c.bus] += Complex(0, c.q_rated);
  const auto& base = pf.Solve(1.0, s, y);
  if (base.status != FlowStatus::Converged)
    throw std::runtime_error(std::string("zones: the base power flow (every load, capacitors on) ") + ToString(base.status) +
                             " after " + std::to_string(base.iterations) + " sweeps: " + LargestRows(d));
  std::vector<double> v0(n);
  for (int i = 0; i < n; ++i) v0[i] = std::abs(base.v[i]);
  std::vector<double> sens(static_cast<size_t>(n) * n, 0.0);
  for (int j = 0; j < n; ++j) {
    s[j] -= Complex(0, dq);  // inject dq at bus j
    const auto& r = pf.Solve(1.0, s, y);
    if (r.status != FlowStatus::Converged) throw std::runtime_error("zones: a perturbed power flow did not converge");
    for (int i = 0; i < n; ++i) sens[static_cast<size_t>(i) * n + j] = (std::abs(r.v[i]) - v0[i]) / dq;
    s[j] += Complex(0, dq);
  }
  return sens;
}

std::vector<WeightedEdge> CouplingEdges(const RadialNetwork& net, const std::vector<double>& sens) {
  const int n = net.bus_count;
  auto at = [&](int i, int j) { return sens[static_cast<size_t>(i) * n + j]; };
  const double floor = 1e-9;  // below: the bus does not respond (the slack, ideal elements next to it)
  std::vector<WeightedEdge> edges;
  for (int k = 0; k < n; ++k) {
    const int p = net.parent[k];
    if (p < 0) continue;
    double w = 0;
    if (at(k, k) > floor && at(p, p) > floor)
      w = std::sqrt(std::max(0.0, at(p, k) / at(k, k)) * std::max(0.0, at(k, p) / at(p, p)));
    edges.push_back({p, k, std::min(w, 1.0)});
  }
  return edges;
}

FeederZones ComputeFeederZones(const FeederData& d, const RadialNetwork& net, int max_groups) {
  FeederZones z;
  PartitionFilter few;
  if (max_groups > 0)
    few = [&](const std::vector<int>& label, int) {
      std::vector<int> used;
      for (const auto& pv : d.pvs)
        if (std::find(used.begin(), used.end(), label[pv.bus]) == used.end()) used.push_back(label[pv.bus]);
      return static_cast<int>(used.size()) <= max_groups;
    };
  z.buses = GirvanNewman(net.bus_count, CouplingEdges(net, VoltageSensitivity(d, net)), few);
  std::map<int, int> renumber;  // bus community -> PV group, in order of first PV
  for (const auto& pv : d.pvs) {
    const int c = z.buses.label[pv.bus];
    auto it = renumber.find(c);
    if (it == renumber.end()) it = renumber.emplace(c, static_cast<int>(renumber.size())).first;
    z.pv_group.push_back(it->second);
  }
  z.group_count = static_cast<int>(renumber.size());
  for (int g = 0; g < z.group_count; ++g) z.group_name.push_back("zone" + std::to_string(g + 1));
  return z;
}

namespace {

double Choose2(double x) { return x * (x - 1) / 2; }

}  // namespace

double RandIndex(const std::vector<int>& a, const std::vector<int>& b) {
  if (a.size() != b.size()) throw std::invalid_argument("RandIndex: labellings of different length");
  const size_t n = a.size();
  if (n < 2) return 1.0;
  double agree = 0;
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j) agree += (a[i] == a[j]) == (b[i] == b[j]);
  return agree / Choose2(static_cast<double>(n));
}

double AdjustedRandIndex(const std::vector<int>& a, const std::vector<int>& b) {
  if (a.size() != b.size()) throw std::invalid_argument("AdjustedRandIndex: labellings of different length");
  std::map<std::pair<int, int>, double> cell;
  std::map<int, double> ra, rb;
  for (size_t i = 0; i < a.size(); ++i) {
    cell[{a[i], b[i]}] += 1;
    ra[a[i]] += 1;
    rb[b[i]] += 1;
  }
  double index = 0, sa = 0, sb = 0;
  for (auto& [k, v] : cell) index += Choose2(v);
  for (auto& [k, v] : ra) sa += Choose2(v);
  for (auto& [k, v] : rb) sb += Choose2(v);
  const double total = Choose2(static_cast<double>(a.size()));
  const double expected = total > 0 ? sa * sb / total : 0;
  const double max = 0.5 * (sa + sb);
  if (max == expected) return 1.0;  // both trivial partitions
  return (index - expected) / (max - expected);
}

}  // namespace cicada::numerics
