// Optimal reactive power flow on the IEEE 123-bus feeder with 20 PV inverters (thesis section
// 2.4.1, eqs. 20-22, Tables 1-2) as an objective block: the tunables are each PV's normalised
// reactive set point q and its active power curtailment apc, the output `f` the fitness (VDM or
// RPLM plus the voltage-limit penalty) of one power flow.
//
// The tunables' groups are computed at configure by Girvan-Newman on the feeder's voltage
// coupling (cicada/numerics/systems/grid/feeder_zones.hpp), so cpso forms one swarm per voltage zone with no
// grouping in the config. docs/ieee123.md.
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <boost/dll/runtime_symbol_info.hpp>
#include <cicada/plugin.hpp>

#include "cicada/numerics/systems/grid/feeder_zones.hpp"
#include "cicada/numerics/systems/grid/orpf.hpp"

namespace {

namespace num = cicada::numerics;

// Where the network files are: data_dir if given (the host made it absolute, from the config's folder), else the
// share folder beside this plugin's lib folder, as installed and as in the build tree.
std::string DataDir(const std::string& given) {
  if (!given.empty()) return given;
  return (boost::dll::this_line_location().parent_path() / ".." / ".." / ".." / "share" / "cicada" / "ieee123")
      .lexically_normal()
      .string();
}

class Ieee123Orpf : public cicada::Objective {
 public:
  static constexpr const char* kName = "ieee123_orpf";
  static constexpr int kZones = 4;  // Table 1's C1..C4, as irradiance and load_multiplier

  static void Declare(cicada::Spec<Ieee123Orpf>& s) {
    using T = Ieee123Orpf;
    s.Summary("ORPF on the IEEE 123-bus feeder with 20 PV inverters (thesis 2.4.1): VDM or RPLM of one sweep "
              "power flow plus a voltage-limit penalty; tunables grouped by Girvan-Newman voltage zones");
    s.String("data_dir", &T::data_dir_, "")
        .Folder()
        .Doc("folder of the network files (buses.csv, branches.csv, ...); \"\" = the installed "
             "share/cicada/ieee123; a relative path is taken from the config's folder");
    s.Integer("scenario", &T::scenario_, 1).Bounds(0, 1000000)
        .Doc("row of scenarios.csv (Table 2: 1 = partial cloud, undervoltage; 2 = full sun, overvoltage); "
             "0 = custom: slack_voltage, irradiance and load_multiplier below");
    s.String("objective", &T::objective_, "vdm").Choices({"vdm", "rplm"})
        .Doc("vdm: sum over the non-slack buses of |V - 1| [pu]; rplm: real power losses [MW]");
    s.Real("slack_voltage", &T::slack_v_, 1.0).Bounds(0.9, 1.1).Unit("pu").Doc("scenario 0 only");
    s.RealVector("irradiance", &T::irradiance_, 4, 1.0).Bounds(0, 1)
        .Doc("scenario 0 only: irradiance per zone C1..C4 of Table 1, fraction of the PV capacity");
    s.RealVector("load_multiplier", &T::load_mult_, 4, 1.0).Bounds(0, 10)
        .Doc("scenario 0 only: load multiplier per zone C1..C4 (a bus's zone: that of its nearest PV)");
    s.Boolean("capacitors", &T::capacitors_, true).Doc("the 4 capacitors in service (constant impedance)");
    s.Real("v_min", &T::v_min_, 0.95).Bounds(0.5, 1.5).Unit("pu").Doc("lower voltage limit (ANSI C84.1 range A)");
    s.Real("v_max", &T::v_max_, 1.05).Bounds(0.5, 1.5).Unit("pu").Doc("upper voltage limit");
    s.Real("penalty_weight", &T::penalty_, 100.0).Bounds(0, 1e12)
        .Doc("f = objective + penalty_weight * (sum over buses of the voltage outside [v_min, v_max], pu)");
    s.String("grouping", &T::grouping_, "girvan_newman").Choices({"girvan_newman", "table1", "single"})
        .Doc("the tunables' groups: Girvan-Newman voltage zones (computed), Table 1's zone column, or one group");
    s.Integer("max_groups", &T::max_groups_, 0).Bounds(0, 100000)
        .Doc("girvan_newman only: 0 = the partition of highest modularity; k > 0 = the best of the "
             "partitions that put the PVs in at most k groups (4 reproduces Table 1's zones)");
    s.Integer("pv_count", &T::pv_count_, 20).Bounds(1, 100000).Structural().Doc("rows of pvs.csv");
    s.Integer("bus_count", &T::bus_count_, 130).Bounds(1, 100000).Structural()
        .Doc("rows of buses.csv (the size of the output v)");
    s.RealVector("q", &T::q_, "pv_count", 0.0).Bounds(-1, 1).Tunable("ieee123")
        .Doc("per PV: reactive set point as a share of the capability left by P, Q = q sqrt(S^2 - P^2)");
    s.RealVector("apc", &T::apc_, "pv_count", 0.0).Bounds(0, 1).Tunable("ieee123")
        .Doc("per PV: active power curtailment, P = (1 - apc) irradiance capacity");
    s.Output("f").Doc("fitness: the objective plus the penalty");
    s.Output("vdm", 1, "pu").Doc("voltage deviation");
    s.Output("rplm", 1, "MW").Doc("real power losses");
    s.Output("violation", 1, "pu").Doc("sum of the voltage-limit violations");
    s.Output("v_min", 1, "pu").Doc("lowest bus voltage");
    s.Output("v_max", 1, "pu").Doc("highest bus voltage");
    s.Output("v", "bus_count", "pu").Doc("voltage magnitude per bus, in buses.csv order (the voltage profile)");
    s.Output("vdm_zone", kZones, "pu")
        .Doc("VDM per Table 1 zone C1..C4 (a bus's zone: that of its nearest PV); sums to vdm");
    s.Output("rplm_zone", kZones, "MW").Doc("real losses of the branches feeding each zone's buses; sums to rplm");
  }

  void DoConfigure() override {
    const std::string dir = DataDir(data_dir_);
    auto data = std::make_shared<num::feeder::FeederData>(num::feeder::LoadFeeder(dir));
    if (static_cast<int>(data->pvs.size()) != pv_count_)
      throw std::invalid_argument("pv_count = " + std::to_string(pv_count_) + " but " + dir + "/pvs.csv has " +
                                  std::to_string(data->pvs.size()) + " PVs");
    if (static_cast<int>(data->buses.size()) != bus_count_)
      throw std::invalid_argument("bus_count = " + std::to_string(bus_count_) + " but " + dir + "/buses.csv has " +
                                  std::to_string(data->buses.size()) + " buses");
    if (data->ZoneNames().size() != kZones)
      throw std::invalid_argument(dir + "/pvs.csv names " + std::to_string(data->ZoneNames().size()) +
                                  " zones; this block has 4 (Table 1's C1..C4)");
    const auto kind = objective_ == "rplm" ? num::OrpfObjective::Rplm : num::OrpfObjective::Vdm;
    num::OrpfSettings s;
    if (scenario_ > 0) {
      s = num::ScenarioSettings(*data, scenario_, kind);
    } else {
      const auto zones = data->ZoneNames();
      s.objective = kind;
      s.slack_v = slack_v_;
      for (size_t z = 0; z < zones.size(); ++z) {
        s.irradiance[zones[z]] = irradiance_[z];
        s.load_multiplier[zones[z]] = load_mult_[z];
      }
    }
    s.capacitors = capacitors_;
    s.v_min = v_min_;
    s.v_max = v_max_;
    s.penalty_weight = penalty_;
    problem_ = std::make_unique<num::OrpfProblem>(data, s);
    groups_ = Groups(*data);
  }

  // One power flow per candidate, at init (parameters are set then); a failed flow rejects the
  // candidate, which the host counts as diverged.
  void DoInit(double, double*) override {
    const auto& e = problem_->Evaluate(q_.data(), apc_.data());
    if (e.status != num::FlowStatus::Converged)
      throw cicada::Discard(std::string("power flow ") + num::ToString(e.status) + " after " +
                            std::to_string(e.iterations) + " sweeps");
    out_[0] = e.fitness, out_[1] = e.vdm, out_[2] = e.rplm, out_[3] = e.violation, out_[4] = e.v_lo, out_[5] = e.v_hi;
  }

  // y: f, vdm, rplm, violation, v_min, v_max, v[bus_count], vdm_zone[4], rplm_zone[4].
  void DoOutput(double, const double*, const double*, double* y) override {
    for (int i = 0; i < 6; ++i) y[i] = out_[i];
    y = std::copy(problem_->voltage_magnitudes().begin(), problem_->voltage_magnitudes().end(), y + 6);
    y = std::copy(problem_->zone_vdm().begin(), problem_->zone_vdm().end(), y);
    std::copy(problem_->zone_rplm().begin(), problem_->zone_rplm().end(), y);
  }

  std::string DoTunableGroups() const override { return groups_; }

 private:
  std::string Groups(const num::feeder::FeederData& d) const {
    std::vector<std::string> name(d.pvs.size(), "all");
    if (grouping_ == "girvan_newman") {
      const auto z = num::ComputeFeederZones(d, num::BuildRadialNetwork(d), max_groups_);
      for (size_t i = 0; i < d.pvs.size(); ++i) name[i] = z.group_name[z.pv_group[i]];
    } else if (grouping_ == "table1") {
      for (size_t i = 0; i < d.pvs.size(); ++i) name[i] = d.pvs[i].zone;
    }
    std::string list;
    for (size_t i = 0; i < name.size(); ++i) list += (i ? ",\"" : "\"") + name[i] + "\"";
    return "{\"q\": [" + list + "], \"apc\": [" + list + "]}";
  }

  std::string data_dir_, objective_ = "vdm", grouping_ = "girvan_newman";
  int scenario_ = 1, pv_count_ = 20, bus_count_ = 130, max_groups_ = 0;
  double slack_v_ = 1.0, v_min_ = 0.95, v_max_ = 1.05, penalty_ = 100.0;
  bool capacitors_ = true;
  std::vector<double> irradiance_, load_mult_, q_, apc_;
  std::unique_ptr<num::OrpfProblem> problem_;
  std::string groups_;
  double out_[6] = {0, 0, 0, 0, 0, 0};
};

}  // namespace

CICADA_PLUGIN("ieee123_orpf", Ieee123Orpf)
