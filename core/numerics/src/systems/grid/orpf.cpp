#include "cicada/numerics/systems/grid/orpf.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace cicada::numerics {

using feeder::FeederData;

OrpfSettings ScenarioSettings(const FeederData& d, int number, OrpfObjective objective) {
  for (const auto& s : d.scenarios) {
    if (s.number != number) continue;
    OrpfSettings o;
    o.objective = objective;
    o.slack_v = s.slack_v;
    o.irradiance = s.irradiance;
    o.load_multiplier = s.load_multiplier;
    return o;
  }
  throw std::invalid_argument("scenario " + std::to_string(number) + " is not in " + d.dir + "/scenarios.csv");
}

void PvDispatch(const feeder::Pv& pv, double irradiance, double q, double apc, double* p, double* qout) {
  q = std::clamp(q, -1.0, 1.0);
  apc = std::clamp(apc, 0.0, 1.0);
  *p = (1.0 - apc) * irradiance * pv.capacity;
  *qout = q * std::sqrt(std::max(0.0, pv.rating * pv.rating - *p * *p));
}

std::vector<int> BusZones(const FeederData& d, const RadialNetwork& net) {
  const auto zones = d.ZoneNames();
  std::vector<int> depth(net.bus_count, 0);
  for (int i = 1; i < net.bus_count; ++i) depth[net.order[i]] = depth[net.parent[net.order[i]]] + 1;
  auto lca = [&](int a, int b) {
    while (depth[a] > depth[b]) a = net.parent[a];
    while (depth[b] > depth[a]) b = net.parent[b];
    while (a != b) a = net.parent[a], b = net.parent[b];
    return a;
  };
  std::vector<int> zone(net.bus_count, -1);
  for (int i = 0; i < net.bus_count; ++i) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& pv : d.pvs) {
      const double dist = net.distance[i] + net.distance[pv.bus] - 2 * net.distance[lca(i, pv.bus)];
      if (dist < best - 1e-15) {
        best = dist;
        zone[i] = static_cast<int>(std::find(zones.begin(), zones.end(), pv.zone) - zones.begin());
      }
    }
  }
  return zone;
}

namespace {

double ZoneValue(const std::map<std::string, double>& m, const std::string& zone, const char* what) {
  auto it = m.find(zone);
  if (it == m.end()) throw std::invalid_argument(std::string("no ") + what + " given for zone " + zone);
  return it->second;
}

RadialNetwork TappedNetwork(const FeederData& d, const OrpfSettings& s) {
  RadialNetwork net = BuildRadialNetwork(d);
  for (const auto& [name, tap] : s.taps) SetRegulatorTap(d, net, name, tap);
  return net;
}

}  // namespace

OrpfProblem::OrpfProblem(std::shared_ptr<const FeederData> data, const OrpfSettings& s)
    : data_(std::move(data)), settings_(s), flow_(TappedNetwork(*data_, s), s.flow) {
  const auto& d = *data_;
  const auto zones = d.ZoneNames();
  bus_zone_ = BusZones(d, flow_.network());
  const size_t n = d.buses.size();
  demand_.assign(n, Complex(0, 0));
  shunt_.assign(n, Complex(0, 0));
  s_.assign(n, Complex(0, 0));
  for (size_t i = 0; i < n; ++i) {
    const double m = bus_zone_[i] >= 0 ? ZoneValue(s.load_multiplier, zones[bus_zone_[i]], "load multiplier") : 1.0;
    demand_[i] = m * d.buses[i].load;
  }
  if (s.capacitors)
    for (const auto& c : d.capacitors) shunt_[c.bus] += Complex(0, c.q_rated);
  for (const auto& pv : d.pvs) {
    const double r = ZoneValue(s.irradiance, pv.zone, "irradiance");
    if (!(r >= 0 && r <= 1))
      throw std::invalid_argument("irradiance of zone " + pv.zone + " = " + std::to_string(r) + " lies outside [0, 1]");
    pv_irradiance_.push_back(r);
  }
  pv_p_.assign(d.pvs.size(), 0.0);
  pv_q_.assign(d.pvs.size(), 0.0);
  v_mag_.assign(n, 0.0);
  zone_vdm_.assign(zones.size(), 0.0);
  zone_rplm_.assign(zones.size(), 0.0);
  if (!(s.v_min < s.v_max)) throw std::invalid_argument("voltage limits need v_min < v_max");
}

const OrpfEvaluation& OrpfProblem::Evaluate(const double* q, const double* apc) {
  const auto& d = *data_;
  std::copy(demand_.begin(), demand_.end(), s_.begin());
  for (size_t i = 0; i < d.pvs.size(); ++i) {
    PvDispatch(d.pvs[i], pv_irradiance_[i], q[i], apc[i], &pv_p_[i], &pv_q_[i]);
    s_[d.pvs[i].bus] -= Complex(pv_p_[i], pv_q_[i]);
  }
  last_ = &flow_.Solve(settings_.slack_v, s_, shunt_);
  const PowerFlowResult& r = *last_;
  OrpfEvaluation& e = eval_;
  e = OrpfEvaluation{};
  e.status = r.status;
  e.iterations = r.iterations;
  e.v_lo = std::numeric_limits<double>::infinity();
  e.v_hi = -e.v_lo;
  const int slack = flow_.network().slack;
  std::fill(zone_vdm_.begin(), zone_vdm_.end(), 0.0);
  std::fill(zone_rplm_.begin(), zone_rplm_.end(), 0.0);
  for (int i = 0; i < static_cast<int>(r.v.size()); ++i) {
    const double m = std::sqrt(std::norm(r.v[i]));  // not std::abs: hypot is slow
    v_mag_[i] = m;
    e.v_lo = std::min(e.v_lo, m);
    e.v_hi = std::max(e.v_hi, m);
    e.violation += std::max(0.0, m - settings_.v_max) + std::max(0.0, settings_.v_min - m);
    const int z = bus_zone_[i];
    if (i != slack) {
      const double dev = std::fabs(m - settings_.v_nominal);
      e.vdm += dev;
      if (z >= 0) zone_vdm_[z] += dev;
    }
    if (z >= 0) zone_rplm_[z] += r.branch_loss_p[i] * d.s_base_mva;
  }
  e.rplm = r.loss_p * d.s_base_mva;
  const double objective = settings_.objective == OrpfObjective::Vdm ? e.vdm : e.rplm;
  e.fitness = objective + settings_.penalty_weight * e.violation;
  return e;
}

}  // namespace cicada::numerics
