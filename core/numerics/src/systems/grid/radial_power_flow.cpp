#include "cicada/numerics/systems/grid/radial_power_flow.hpp"

#include <algorithm>
#include <cmath>
#include <queue>
#include <stdexcept>

namespace cicada::numerics {

using feeder::FeederData;
using feeder::FeederDataError;

RadialNetwork BuildRadialNetwork(const FeederData& d) {
  const int n = static_cast<int>(d.buses.size());
  RadialNetwork net;
  net.bus_count = n;
  net.slack = d.Slack();
  if (net.slack < 0) throw FeederDataError(d.dir + "/buses.csv: no slack bus");
  // Union-find over the closed branches: the first branch that joins two already connected
  // buses is the one that makes the network meshed. Switches go last, so that the branch named
  // is the tie switch that was closed, not a line of the loop it closes.
  std::vector<size_t> sequence;
  for (int pass = 0; pass < 2; ++pass)
    for (size_t b = 0; b < d.branches.size(); ++b)
      if ((d.branches[b].element == feeder::Element::Switch) == (pass == 1)) sequence.push_back(b);
  std::vector<int> root(n);
  for (int i = 0; i < n; ++i) root[i] = i;
  auto find = [&](int a) {
    while (root[a] != a) a = root[a] = root[root[a]];
    return a;
  };
  std::vector<std::vector<int>> incident(n);
  for (size_t b : sequence) {
    const auto& br = d.branches[b];
    if (!br.closed) continue;
    const int a = find(br.from), c = find(br.to);
    if (a == c)
      throw FeederDataError(br.where.Str() + ": branch " + br.name + " (" + d.buses[br.from].name + " - " +
                            d.buses[br.to].name + ") closes a loop, but the sweep needs a radial network: " +
                            "give one branch of the loop status open");
    root[a] = c;
    incident[br.from].push_back(static_cast<int>(b));
    incident[br.to].push_back(static_cast<int>(b));
  }
  net.parent.assign(n, -1);
  net.z.assign(n, Complex(0, 0));
  net.ratio.assign(n, 1.0);
  net.branch.assign(n, -1);
  net.distance.assign(n, 0.0);
  std::vector<char> seen(n, 0);
  std::queue<int> todo;
  todo.push(net.slack);
  seen[net.slack] = 1;
  while (!todo.empty()) {
    const int p = todo.front();
    todo.pop();
    net.order.push_back(p);
    for (int b : incident[p]) {
      const auto& br = d.branches[b];
      const int k = br.from == p ? br.to : br.from;
      if (seen[k]) continue;
      seen[k] = 1;
      net.parent[k] = p;
      net.z[k] = br.z;
      net.branch[k] = b;
      net.distance[k] = net.distance[p] + std::abs(br.z);
      todo.push(k);
    }
  }
  for (int i = 0; i < n; ++i)
    if (!seen[i])
      throw FeederDataError(d.buses[i].where.Str() + ": bus " + d.buses[i].name +
                            " is not connected to the slack bus by closed branches");
  return net;
}

void SetRegulatorTap(const FeederData& d, RadialNetwork& net, const std::string& name, int tap) {
  for (const auto& g : d.regulators) {
    if (g.name != name) continue;
    if (tap < g.tap_min || tap > g.tap_max)
      throw std::invalid_argument("regulator " + name + ": tap " + std::to_string(tap) + " outside [" +
                                  std::to_string(g.tap_min) + ", " + std::to_string(g.tap_max) + "]");
    const auto& br = d.branches[g.branch];
    // The tree may orient the branch either way; the ratio multiplies the to_bus side.
    const int k = net.parent[br.to] == br.from ? br.to : br.from;
    const double a = 1.0 + g.tap_step * tap;
    net.ratio[k] = k == br.to ? a : 1.0 / a;
    return;
  }
  throw std::invalid_argument("no regulator named '" + name + "'");
}

const char* ToString(FlowStatus s) {
  switch (s) {
    case FlowStatus::Converged: return "converged";
    case FlowStatus::NotConverged: return "not converged";
    case FlowStatus::Diverged: return "diverged";
  }
  return "?";
}

RadialPowerFlow::RadialPowerFlow(RadialNetwork net, PowerFlowOptions options)
    : net_(std::move(net)), options_(options), j_(net_.bus_count) {
  result_.v.resize(net_.bus_count);
  result_.branch_loss_p.assign(net_.bus_count, 0.0);
}

namespace {

// conj(s / v) + y v, written out: std::complex division takes the slow, NaN-careful library
// route (__divdc3), which dominated the sweep. |v| >= collapse_voltage > 0 here.
inline Complex LoadCurrent(Complex s, Complex y, Complex v) {
  const double vr = v.real(), vi = v.imag(), inv = 1.0 / (vr * vr + vi * vi);
  const double sr = s.real(), si = s.imag();
  // conj(s) v / |v|^2 = (sr - j si)(vr + j vi) / |v|^2
  return {(sr * vr + si * vi) * inv + y.real() * vr - y.imag() * vi,
          (sr * vi - si * vr) * inv + y.real() * vi + y.imag() * vr};
}

}  // namespace

void RadialPowerFlow::Backward(const std::vector<Complex>& s, const std::vector<Complex>& y) {
  const int n = net_.bus_count;
  const auto& v = result_.v;
  std::fill(j_.begin(), j_.end(), Complex(0, 0));
  // Leaves first: a bus's children come after it in `order`, so they are complete when it is.
  for (int i = n - 1; i >= 0; --i) {
    const int k = net_.order[i];
    j_[k] += LoadCurrent(s[k], y[k], v[k]);
    if (i > 0) j_[net_.parent[k]] += net_.ratio[k] * j_[k];
  }
}

const PowerFlowResult& RadialPowerFlow::Solve(Complex v_slack, const std::vector<Complex>& s,
                                              const std::vector<Complex>& y) {
  const int n = net_.bus_count;
  if (static_cast<int>(s.size()) != n || static_cast<int>(y.size()) != n)
    throw std::invalid_argument("power flow: demand and shunt vectors need one entry per bus");
  auto& v = result_.v;
  const int* order = net_.order.data();
  const int* parent = net_.parent.data();
  v[net_.slack] = v_slack;
  for (int i = 1; i < n; ++i) v[order[i]] = net_.ratio[order[i]] * v[parent[order[i]]];  // flat start
  result_.status = FlowStatus::NotConverged;
  result_.iterations = 0;
  for (int it = 1; it <= options_.max_iterations; ++it) {
    Backward(s, y);
    double change2 = 0;  // squared: no hypot in the loop
    bool collapsed = false;
    const double collapse2 = options_.collapse_voltage * options_.collapse_voltage;
    for (int i = 1; i < n; ++i) {  // forward: parents first
      const int k = order[i];
      const Complex vk = net_.ratio[k] * v[parent[k]] - net_.z[k] * j_[k];
      change2 = std::max(change2, std::norm(vk - v[k]));
      v[k] = vk;
      if (!(std::norm(vk) >= collapse2)) collapsed = true;  // also catches NaN
    }
    const double change = std::sqrt(change2);
    result_.iterations = it;
    result_.max_change = change;
    if (collapsed || !std::isfinite(change)) {
      result_.status = FlowStatus::Diverged;
      break;
    }
    if (change < options_.tolerance) {
      result_.status = FlowStatus::Converged;
      break;
    }
  }
  // Branch currents at the final voltages give the losses and the slack's power.
  Backward(s, y);
  Complex loss(0, 0);
  for (int i = 1; i < n; ++i) {
    const Complex l = net_.z[order[i]] * std::norm(j_[order[i]]);
    result_.branch_loss_p[order[i]] = l.real();
    loss += l;
  }
  result_.loss_p = loss.real();
  result_.loss_q = loss.imag();
  result_.s_slack = v_slack * std::conj(j_[net_.slack]);
  return result_;
}

}  // namespace cicada::numerics
