// Backward/forward sweep power flow on a radial feeder (positive sequence, per unit): constant-PQ
// loads, constant-impedance shunts (capacitors), ideal fixed-ratio regulators. docs/ieee123.md
// says why a sweep rather than Newton-Raphson.
//
// Branch model (parent p -> bus k): V_k = a_k V_p - z_k J_k, I_from = a_k J_k, with J_k the
// current the subtree of k draws and a_k the branch's real ratio (1 for lines, switches and
// transformers at nominal ratio, 1 + step * tap for a regulator). Non-convergence is an outcome
// (FlowStatus), never an exception.
#pragma once

#include <complex>
#include <string>
#include <vector>

#include "cicada/numerics/systems/grid/feeder_data.hpp"

namespace cicada::numerics {

using Complex = std::complex<double>;

// The closed branches of a feeder as a tree rooted at the slack bus.
struct RadialNetwork {
  int bus_count = 0;
  int slack = -1;
  std::vector<int> order;       // buses, parents before children; order[0] = slack
  std::vector<int> parent;      // per bus, -1 for the slack
  std::vector<Complex> z;       // per bus: impedance of the branch from its parent
  std::vector<double> ratio;    // per bus: ratio of that branch (1 unless a regulator is tapped)
  std::vector<int> branch;      // per bus: index of that branch in FeederData::branches, -1 for the slack
  std::vector<double> distance; // per bus: branch length along the tree from the slack [in z units: sum |z|]
};

// Builds the tree from the closed branches. Throws feeder::FeederDataError naming the branch row
// that closes a loop, or the bus row of a bus the slack does not reach.
RadialNetwork BuildRadialNetwork(const feeder::FeederData& data);

// Sets a regulator's ratio 1 + tap_step * tap in `net` (tap checked against its range).
void SetRegulatorTap(const feeder::FeederData& data, RadialNetwork& net, const std::string& regulator, int tap);

enum class FlowStatus { Converged, NotConverged, Diverged };
const char* ToString(FlowStatus s);

struct PowerFlowOptions {
  double tolerance = 1e-10;   // max |V_new - V_old| [pu] between sweeps
  int max_iterations = 100;
  double collapse_voltage = 0.2;  // |V| below this (or non-finite) at any bus: Diverged
};

struct PowerFlowResult {
  FlowStatus status = FlowStatus::NotConverged;
  int iterations = 0;
  double max_change = 0;        // at the last sweep
  std::vector<Complex> v;       // bus voltages, pu
  Complex s_slack;              // power the slack delivers, pu
  double loss_p = 0, loss_q = 0;  // series losses, pu
  std::vector<double> branch_loss_p;  // per bus: real loss of the branch from its parent, pu (0 at the slack)
};

class RadialPowerFlow {
 public:
  explicit RadialPowerFlow(RadialNetwork net, PowerFlowOptions options = {});
  const RadialNetwork& network() const { return net_; }
  RadialNetwork& network() { return net_; }

  // s_demand: constant-PQ demand per bus (load minus generation), y_shunt: shunt admittance per
  // bus drawing y V (a capacitor of q pu at 1 pu is +j q). Flat start every call, so a result
  // depends on its inputs only. The returned reference lives until the next Solve.
  const PowerFlowResult& Solve(Complex v_slack, const std::vector<Complex>& s_demand,
                               const std::vector<Complex>& y_shunt);

 private:
  void Backward(const std::vector<Complex>& s_demand, const std::vector<Complex>& y_shunt);
  RadialNetwork net_;
  PowerFlowOptions options_;
  std::vector<Complex> j_;  // subtree currents
  PowerFlowResult result_;
};

}  // namespace cicada::numerics
