// Girvan-Newman zones, the coupling weights, the agreement indices, and the ORPF problem's
// inverter mapping and objectives on the IEEE 123 feeder.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>

#include <doctest/doctest.h>

#include "cicada/numerics/systems/grid/feeder_zones.hpp"
#include "cicada/numerics/systems/grid/orpf.hpp"

using namespace cicada::numerics;

namespace {
const std::string kData = std::string(CICADA_SOURCE_DIR) + "/plugins/objectives/ieee123_orpf/data";
}

TEST_CASE("Girvan-Newman: two triangles joined by one edge split at the bridge") {
  const std::vector<WeightedEdge> e = {{0, 1, 1}, {1, 2, 1}, {0, 2, 1}, {3, 4, 1}, {4, 5, 1}, {3, 5, 1}, {2, 3, 1}};
  const Communities c = GirvanNewman(6, e);
  CHECK(c.count == 2);
  CHECK(c.label == std::vector<int>{0, 0, 0, 1, 1, 1});
  // Q = 2 * (3/7 - (7/14)^2) = 5/14.
  CHECK(c.modularity == doctest::Approx(5.0 / 14.0));
  CHECK(Modularity(6, e, {0, 0, 0, 0, 0, 0}) == doctest::Approx(0.0));
}

TEST_CASE("Girvan-Newman: the weights choose where to stop") {
  // A path 0-1-2-3: betweenness removes the middle edge first whatever the weights; with a
  // heavy middle edge, keeping everything together has the higher modularity.
  const Communities light = GirvanNewman(4, {{0, 1, 1}, {1, 2, 0.01}, {2, 3, 1}});
  const Communities heavy = GirvanNewman(4, {{0, 1, 0.01}, {1, 2, 1}, {2, 3, 0.01}});
  CHECK(light.count == 2);
  CHECK(heavy.count == 1);
}

TEST_CASE("Rand and adjusted Rand indices") {
  CHECK(AdjustedRandIndex({0, 0, 1, 1}, {5, 5, 7, 7}) == doctest::Approx(1.0));
  CHECK(RandIndex({0, 0, 1, 1}, {0, 1, 0, 1}) == doctest::Approx(2.0 / 6.0));
  // Textbook example (Hubert & Arabie style): a = {0,0,0,1,1,1}, b = {0,0,1,1,2,2}.
  // pairs: sum C(n_ij,2) = 1+0+0+1 = 2; a: 3+3 = 6; b: 1+1+1 = 3; total 15; expected 18/15.
  CHECK(AdjustedRandIndex({0, 0, 0, 1, 1, 1}, {0, 0, 1, 1, 2, 2}) ==
        doctest::Approx((2 - 1.2) / (4.5 - 1.2)));
}

TEST_CASE("ieee123 zones: Girvan-Newman on sensitivity weights, compared with Table 1") {
  const auto d = feeder::LoadFeeder(kData);
  const RadialNetwork net = BuildRadialNetwork(d);
  const auto sens = VoltageSensitivity(d, net);
  const auto edges = CouplingEdges(net, sens);
  CHECK(edges.size() == 129);
  for (const auto& e : edges) CHECK((e.weight >= 0 && e.weight <= 1));
  const FeederZones z = ComputeFeederZones(d, net);
  REQUIRE(z.pv_group.size() == 20);
  CHECK(z.group_count >= 2);
  std::vector<int> table1;
  const auto names = d.ZoneNames();
  for (const auto& pv : d.pvs) table1.push_back(static_cast<int>(std::find(names.begin(), names.end(), pv.zone) - names.begin()));
  std::ostringstream os;
  os << "GN: " << z.buses.count << " bus communities, Q = " << z.buses.modularity << ", " << z.group_count
     << " PV groups; PV zone/group:";
  for (size_t i = 0; i < d.pvs.size(); ++i) os << " " << d.pvs[i].number << ":" << d.pvs[i].zone << "/" << z.pv_group[i] + 1;
  os << "; ARI = " << AdjustedRandIndex(table1, z.pv_group) << ", Rand = " << RandIndex(table1, z.pv_group);
  MESSAGE(os.str());
  // Same data, same zones: nothing random in it.
  CHECK(ComputeFeederZones(d, net).pv_group == z.pv_group);
  // Every Girvan-Newman group lies inside one Table 1 zone (a refinement of Table 1).
  for (size_t i = 0; i < d.pvs.size(); ++i)
    for (size_t j = 0; j < d.pvs.size(); ++j)
      if (z.pv_group[i] == z.pv_group[j]) CHECK(d.pvs[i].zone == d.pvs[j].zone);
  // At most 4 groups, as many as the thesis has.
  const FeederZones z4 = ComputeFeederZones(d, net, 4);
  CHECK(z4.group_count <= 4);
  CHECK(z4.buses.modularity <= z.buses.modularity);
  std::ostringstream o4;
  o4 << "GN, at most 4 PV groups: " << z4.buses.count << " bus communities, Q = " << z4.buses.modularity << "; PV zone/group:";
  for (size_t i = 0; i < d.pvs.size(); ++i) o4 << " " << d.pvs[i].number << ":" << d.pvs[i].zone << "/" << z4.pv_group[i] + 1;
  o4 << "; ARI = " << AdjustedRandIndex(table1, z4.pv_group) << ", Rand = " << RandIndex(table1, z4.pv_group);
  MESSAGE(o4.str());
}

TEST_CASE("inverter mapping: Q stays inside the capability that curtailment leaves") {
  feeder::Pv pv;
  pv.capacity = 0.28;
  pv.rating = 0.31;
  double p = 0, q = 0;
  PvDispatch(pv, 1.0, 1.0, 0.0, &p, &q);
  CHECK(p == doctest::Approx(0.28));
  CHECK(q == doctest::Approx(std::sqrt(0.31 * 0.31 - 0.28 * 0.28)));
  PvDispatch(pv, 1.0, -1.0, 1.0, &p, &q);  // full curtailment frees the whole rating
  CHECK(p == 0.0);
  CHECK(q == doctest::Approx(-0.31));
  PvDispatch(pv, 0.5, 0.5, 0.2, &p, &q);
  CHECK(p == doctest::Approx(0.8 * 0.5 * 0.28));
  CHECK(std::hypot(p, q / 0.5) == doctest::Approx(0.31));
  PvDispatch(pv, 1.0, 3.0, -1.0, &p, &q);  // outside the box: clamped, never beyond the rating
  CHECK(std::hypot(p, q) <= 0.31 + 1e-15);
}

TEST_CASE("ORPF: with every PV off, VDM and RPLM are those of reference case B") {
  auto d = std::make_shared<feeder::FeederData>(feeder::LoadFeeder(kData));
  OrpfSettings s = ScenarioSettings(*d, 1, OrpfObjective::Vdm);
  for (auto& [z, m] : s.load_multiplier) m = 1.0;
  OrpfProblem problem(d, s);
  std::vector<double> q(20, 0.0), apc(20, 1.0);
  const auto& e = problem.Evaluate(q.data(), apc.data());
  REQUIRE(e.status == FlowStatus::Converged);
  CHECK(e.rplm == doctest::Approx(0.0966383).epsilon(1e-5));  // reference_cases.json, case B
  CHECK(e.v_lo == doctest::Approx(0.95123654).epsilon(1e-7));
  CHECK(e.fitness == doctest::Approx(e.vdm + 100 * e.violation));
  CHECK(e.violation == 0.0);  // case B stays within [0.95, 1.05]
}

TEST_CASE("ORPF: scenario 1 gains from the PVs, scenario 2 is an overvoltage case") {
  auto d = std::make_shared<feeder::FeederData>(feeder::LoadFeeder(kData));
  std::vector<double> q0(20, 0.0), off(20, 1.0), on(20, 0.0);
  OrpfProblem s1(d, ScenarioSettings(*d, 1, OrpfObjective::Vdm));
  const double vdm_off = s1.Evaluate(q0.data(), off.data()).vdm;
  const double vdm_on = s1.Evaluate(q0.data(), on.data()).vdm;
  MESSAGE("scenario 1 VDM: PVs off " << vdm_off << ", unity power factor " << vdm_on);
  CHECK(vdm_on < vdm_off);
  OrpfProblem s2(d, ScenarioSettings(*d, 2, OrpfObjective::Rplm));
  const auto& e2 = s2.Evaluate(q0.data(), on.data());
  MESSAGE("scenario 2 at unity power factor: RPLM " << e2.rplm << " MW, V in [" << e2.v_lo << ", " << e2.v_hi
                                                   << "], violation " << e2.violation);
  CHECK(e2.status == FlowStatus::Converged);
}

TEST_CASE("ORPF: per-bus magnitudes and per-zone VDM and losses add up to the totals") {
  auto d = std::make_shared<feeder::FeederData>(feeder::LoadFeeder(kData));
  OrpfProblem problem(d, ScenarioSettings(*d, 1, OrpfObjective::Vdm));
  std::vector<double> q(20), apc(20);
  for (int i = 0; i < 20; ++i) q[i] = 0.1 * (i % 7) - 0.3, apc[i] = 0.05 * (i % 5);
  const auto& e = problem.Evaluate(q.data(), apc.data());
  REQUIRE(e.status == FlowStatus::Converged);
  const auto& m = problem.voltage_magnitudes();
  REQUIRE(m.size() == d->buses.size());
  for (size_t i = 0; i < m.size(); ++i) CHECK(m[i] == doctest::Approx(std::abs(problem.voltages()[i])));
  CHECK(*std::min_element(m.begin(), m.end()) == e.v_lo);
  CHECK(*std::max_element(m.begin(), m.end()) == e.v_hi);
  REQUIRE(problem.zone_vdm().size() == 4);
  double vdm = 0, rplm = 0;
  for (int z = 0; z < 4; ++z) {
    CHECK(problem.zone_vdm()[z] > 0);
    CHECK(problem.zone_rplm()[z] > 0);
    vdm += problem.zone_vdm()[z], rplm += problem.zone_rplm()[z];
  }
  CHECK(vdm == doctest::Approx(e.vdm).epsilon(1e-12));
  CHECK(rplm == doctest::Approx(e.rplm).epsilon(1e-12));
  // Zone C1 (index 0) holds the feeder head: moving PV 1's set point changes its share first.
  const double c1 = problem.zone_vdm()[0], c4 = problem.zone_vdm()[3];
  q[0] = 1.0;
  problem.Evaluate(q.data(), apc.data());
  CHECK(std::fabs(problem.zone_vdm()[0] - c1) > std::fabs(problem.zone_vdm()[3] - c4));
}

TEST_CASE("coupling weights: exact values on a hand-made asymmetric sensitivity matrix") {
  // A six-bus tree 0 (slack) - 1 - 2 - 3 - 5 and 1 - 4. IEEE 123's sensitivities are nearly
  // symmetric, so only an asymmetric matrix tells S_pk S_kp from S_pk^2 or S_kp^2.
  RadialNetwork net;
  net.bus_count = 6;
  net.parent = {-1, 0, 1, 2, 1, 3};
  std::vector<double> s(36, 0.0);
  auto at = [&](int i, int j) -> double& { return s[static_cast<size_t>(i) * 6 + j]; };  // d|V_i| / dQ_j
  at(1, 1) = 0.4, at(2, 2) = 0.9, at(3, 3) = 0.5, at(4, 4) = 2e-10, at(5, 5) = 0.4;
  at(1, 2) = 0.3, at(2, 1) = 0.36;   // w = sqrt((0.3 / 0.9) (0.36 / 0.4)) = sqrt(0.3)
  at(2, 3) = 0.45, at(3, 2) = -0.1;  // a negative coupling counts as none: 0
  at(1, 4) = 1e-10, at(4, 1) = 1e-10; // bus 4 barely responds (below the 1e-9 floor): 0
  at(3, 5) = 0.6, at(5, 3) = 0.7;    // (0.6 / 0.4) (0.7 / 0.5) = 2.1 > 1: capped at 1
  const std::vector<WeightedEdge> e = CouplingEdges(net, s);
  REQUIRE(e.size() == 5);
  const int ends[5][2] = {{0, 1}, {1, 2}, {2, 3}, {1, 4}, {3, 5}};
  const double weight[5] = {0.0, std::sqrt(0.3), 0.0, 0.0, 1.0};
  for (int i = 0; i < 5; ++i) {
    INFO("edge " << e[i].a << " - " << e[i].b);
    CHECK(e[i].a == ends[i][0]);
    CHECK(e[i].b == ends[i][1]);
    CHECK(e[i].weight == doctest::Approx(weight[i]).epsilon(1e-15));
  }
}

TEST_CASE("ORPF: undervoltage is penalised as the distance below v_min, summed over buses (both objectives)") {
  // With every PV off the feeder sags to 0.951 pu (case B); v_min = 0.99 puts many buses below it
  // and none above v_max.
  auto d = std::make_shared<feeder::FeederData>(feeder::LoadFeeder(kData));
  for (OrpfObjective objective : {OrpfObjective::Vdm, OrpfObjective::Rplm}) {
    OrpfSettings s = ScenarioSettings(*d, 1, objective);
    for (auto& [z, m] : s.load_multiplier) m = 1.0;
    s.v_min = 0.99;
    OrpfProblem problem(d, s);
    std::vector<double> q(20, 0.0), apc(20, 1.0);
    const auto& e = problem.Evaluate(q.data(), apc.data());
    REQUIRE(e.status == FlowStatus::Converged);
    REQUIRE(e.v_hi <= s.v_max);
    double below = 0;
    int buses = 0;
    for (double m : problem.voltage_magnitudes())
      if (m < s.v_min) below += s.v_min - m, ++buses;
    MESSAGE(buses << " buses below " << s.v_min << " pu, summed distance " << below);
    CHECK(buses > 10);
    CHECK(e.violation == doctest::Approx(below).epsilon(1e-12));
    const double objective_value = objective == OrpfObjective::Vdm ? e.vdm : e.rplm;
    CHECK(e.fitness == doctest::Approx(objective_value + 100 * below).epsilon(1e-12));
    CHECK(e.fitness > objective_value + 1.0);
  }
}

TEST_CASE("ORPF: VDM sums |V - V_nominal| over every bus but the slack") {
  // The slack at 1.03 pu: counting it would add 0.03.
  auto d = std::make_shared<feeder::FeederData>(feeder::LoadFeeder(kData));
  OrpfSettings s = ScenarioSettings(*d, 1, OrpfObjective::Vdm);
  s.slack_v = 1.03;
  OrpfProblem problem(d, s);
  std::vector<double> q(20, 0.0), apc(20, 0.0);
  const auto& e = problem.Evaluate(q.data(), apc.data());
  REQUIRE(e.status == FlowStatus::Converged);
  const int slack = BuildRadialNetwork(*d).slack;
  const auto& m = problem.voltage_magnitudes();
  CHECK(m[slack] == doctest::Approx(1.03).epsilon(1e-12));
  double vdm = 0;
  for (int i = 0; i < static_cast<int>(m.size()); ++i)
    if (i != slack) vdm += std::fabs(m[i] - s.v_nominal);
  CHECK(e.vdm == doctest::Approx(vdm).epsilon(1e-12));
}
