// Optimal reactive power flow with PV inverters on a radial feeder (thesis section 2.4.1): the
// control of eq. (20), one (Q, APC) pair per PV, mapped onto each inverter's capability set, a
// sweep power flow, and the objectives VDM or RPLM with the voltage limits as a penalty.
//
// Per PV i (capacity C_i, inverter rating S_i, irradiance r of its zone, all per unit):
//   P_i = (1 - APC_i) r C_i,   Q_i = q_i sqrt(S_i^2 - P_i^2),   q_i in [-1, 1], APC_i in [0, 1]
// so every (q, APC) in the box is a feasible set point, and q = +-1 is the capability's edge.
// Q_i > 0 injects reactive power. docs/ieee123.md gives the reasons.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cicada/numerics/systems/grid/feeder_data.hpp"
#include "cicada/numerics/systems/grid/radial_power_flow.hpp"

namespace cicada::numerics {

enum class OrpfObjective { Vdm, Rplm };

struct OrpfSettings {
  OrpfObjective objective = OrpfObjective::Vdm;
  double slack_v = 1.0;                             // pu, Table 2
  std::map<std::string, double> irradiance;         // by zone label, fraction of capacity
  std::map<std::string, double> load_multiplier;    // by zone label
  bool capacitors = true;                           // constant-impedance shunts at rated kvar
  std::map<std::string, int> taps;                  // regulator taps (absent: 0)
  double v_min = 0.95, v_max = 1.05;                // pu, the constraint
  double penalty_weight = 100;                      // objective units per pu of violation
  double v_nominal = 1.0;                           // VDM's reference
  PowerFlowOptions flow;
};

// The settings of scenario `number` of the data's scenarios.csv (throws if absent).
OrpfSettings ScenarioSettings(const feeder::FeederData& data, int number, OrpfObjective objective);

struct OrpfEvaluation {
  FlowStatus status = FlowStatus::NotConverged;
  int iterations = 0;
  double vdm = 0;        // sum over the non-slack buses of |V_i - v_nominal|, pu
  double rplm = 0;       // series losses, MW (pu on the MVA base times the base)
  double violation = 0;  // sum over buses of the distance outside [v_min, v_max], pu
  double v_lo = 0, v_hi = 0;
  double fitness = 0;    // objective + penalty_weight * violation (meaningful if converged)
};

// Active and reactive output of one PV at (q, apc) under irradiance r (see the file comment).
void PvDispatch(const feeder::Pv& pv, double irradiance, double q, double apc, double* p, double* qout);

// Zone of every bus: the Table 1 zone of its electrically nearest PV (smallest sum of |z| along
// the tree path; ties to the lower PV number). Indices into data.ZoneNames().
std::vector<int> BusZones(const feeder::FeederData& data, const RadialNetwork& net);

class OrpfProblem {
 public:
  OrpfProblem(std::shared_ptr<const feeder::FeederData> data, const OrpfSettings& settings);

  int pv_count() const { return static_cast<int>(data_->pvs.size()); }
  const feeder::FeederData& data() const { return *data_; }
  const OrpfSettings& settings() const { return settings_; }
  const std::vector<int>& bus_zone() const { return bus_zone_; }

  // q[i] in [-1, 1], apc[i] in [0, 1] for PV i (clamped to those ranges).
  const OrpfEvaluation& Evaluate(const double* q, const double* apc);
  // Voltages and per-PV set points of the last Evaluate (call Evaluate first).
  const std::vector<Complex>& voltages() const { return last_->v; }
  const std::vector<double>& voltage_magnitudes() const { return v_mag_; }  // per bus, pu
  // Per zone of data().ZoneNames() (a bus's zone: bus_zone()): the VDM of its non-slack buses
  // [pu] and the real losses of the branches feeding its buses [MW]; each sums to vdm, rplm.
  const std::vector<double>& zone_vdm() const { return zone_vdm_; }
  const std::vector<double>& zone_rplm() const { return zone_rplm_; }
  const std::vector<double>& pv_p() const { return pv_p_; }
  const std::vector<double>& pv_q() const { return pv_q_; }

 private:
  std::shared_ptr<const feeder::FeederData> data_;
  OrpfSettings settings_;
  std::vector<int> bus_zone_;
  std::vector<Complex> demand_, shunt_, s_;   // scaled loads, shunts, net demand workspace
  std::vector<double> pv_irradiance_, pv_p_, pv_q_;
  std::vector<double> v_mag_, zone_vdm_, zone_rplm_;
  RadialPowerFlow flow_;
  const PowerFlowResult* last_ = nullptr;
  OrpfEvaluation eval_;
};

}  // namespace cicada::numerics
