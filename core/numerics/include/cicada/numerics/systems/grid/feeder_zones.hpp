// Voltage-coupled zones of a radial feeder (thesis section 2.4.1.2): Girvan-Newman on the feeder's
// graph with edge weights from reactive-power voltage sensitivities of the power flow, and the PV
// groups (the CPSO swarms of eq. 21) that follow from them.
#pragma once

#include <string>
#include <vector>

#include "cicada/numerics/systems/grid/feeder_data.hpp"
#include "cicada/numerics/systems/grid/girvan_newman.hpp"
#include "cicada/numerics/systems/grid/radial_power_flow.hpp"

namespace cicada::numerics {

// S(i, j) = d|V_i| / dQ_j [pu/pu] at the base operating point (loads as given, no PV output,
// capacitors in, slack 1 pu), by a one-sided finite difference of dq pu injected at bus j.
// Row-major, bus_count x bus_count.
std::vector<double> VoltageSensitivity(const feeder::FeederData& data, const RadialNetwork& net, double dq = 1e-3);

// One edge per closed branch, weighted by the symmetric coupling of its two buses p, k:
//   w = sqrt( (S_pk / S_kk) (S_kp / S_pp) )  in [0, 1],
// the geometric mean of how much a reactive injection at one end moves the other, relative to
// how much it moves its own end. 0 where a bus is insensitive (the slack and buses tied to it).
std::vector<WeightedEdge> CouplingEdges(const RadialNetwork& net, const std::vector<double>& sensitivity);

struct FeederZones {
  Communities buses;                  // Girvan-Newman communities of the buses
  std::vector<int> pv_group;          // per PV: its group, 0..group_count-1, numbered by first PV
  int group_count = 0;
  std::vector<std::string> group_name;  // "zone1", ... per group
};

// max_groups > 0: the best partition among those that put the PVs in at most that many groups
// (the thesis has 4); 0: the partition of highest modularity outright.
FeederZones ComputeFeederZones(const feeder::FeederData& data, const RadialNetwork& net, int max_groups = 0);

// Adjusted Rand index of two labellings of the same items (1 = identical partitions, about 0 =
// chance agreement), and the plain Rand index (share of item pairs on which they agree).
double AdjustedRandIndex(const std::vector<int>& a, const std::vector<int>& b);
double RandIndex(const std::vector<int>& a, const std::vector<int>& b);

}  // namespace cicada::numerics
