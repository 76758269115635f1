// A distribution feeder read from CSV files (buses, branches, regulators, capacitors, PV
// installations, snapshot scenarios), as in plugins/objectives/ieee123_orpf/data/README.md.
// Every record keeps its file and line, so a later check (a loop in the network, say) can name
// the row at fault. Bad input throws FeederDataError "file:line: message".
#pragma once

#include <complex>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace cicada::numerics::feeder {

struct FeederDataError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Where {
  std::string file;  // path as opened
  int line = 0;      // 1-based, the header is line 1
  std::string Str() const { return file + ":" + std::to_string(line); }
};

struct Bus {
  std::string name;
  bool slack = false;
  double kv_ll = 0;
  std::complex<double> load;  // constant-PQ demand, pu on the system base
  Where where;
};

enum class Element { Line, Switch, Regulator, Transformer };

struct Branch {
  std::string name;
  Element element = Element::Line;
  int from = -1, to = -1;  // bus indices
  bool closed = true;
  std::complex<double> z;  // series impedance, pu
  Where where;
};

struct Regulator {
  std::string name;
  int branch = -1;  // index of its branch (element regulator, same name)
  double tap_step = 0.00625;
  int tap_min = -16, tap_max = 16, tap_case_c = 0;
  Where where;
};

struct Capacitor {
  std::string name;
  int bus = -1;
  double q_rated = 0;  // pu at 1 pu voltage (constant impedance)
  Where where;
};

struct Pv {
  int number = 0;
  int bus = -1;
  std::string table1_bus;     // the bus name printed in the thesis's Table 1
  double capacity = 0;        // pu (kW / 1000)
  double rating = 0;          // inverter apparent power, pu
  std::string zone;           // Table 1's zone label
  Where where;
};

struct Scenario {
  int number = 0;
  double slack_v = 1.0;
  std::map<std::string, double> irradiance, load_multiplier;  // by zone label, fractions
  Where where;
};

struct FeederData {
  std::string dir;
  double s_base_mva = 1.0;
  std::vector<Bus> buses;
  std::vector<Branch> branches;
  std::vector<Regulator> regulators;
  std::vector<Capacitor> capacitors;
  std::vector<Pv> pvs;
  std::vector<Scenario> scenarios;

  int BusIndex(const std::string& name) const;  // -1 if absent
  int Slack() const;
  std::vector<std::string> ZoneNames() const;  // the PVs' zone labels, sorted, unique
};

// Reads dir/{buses,branches,regulators,capacitors,pvs,scenarios}.csv. pvs.csv and scenarios.csv
// may be absent (no PVs, no scenarios).
FeederData LoadFeeder(const std::string& dir);

}  // namespace cicada::numerics::feeder
