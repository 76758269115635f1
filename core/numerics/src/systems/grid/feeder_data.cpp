#include "cicada/numerics/systems/grid/feeder_data.hpp"
#include "cicada/numerics/io/input_path.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace cicada::numerics::feeder {
namespace {

[[noreturn]] void Fail(const Where& w, const std::string& msg) { throw FeederDataError(w.Str() + ": " + msg); }

std::string Trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t\r") - a + 1);
}

// A CSV table with a header; no quoting (the project's data files need none).
class Table {
 public:
  Table(const std::string& path, bool optional) : path_(path) {
    const std::string why = UnreadableReason(path);
    if (why == "no such file" && optional) return;
    if (!why.empty()) throw FeederDataError(path + ": " + why);
    std::ifstream in(path);
    if (!in) throw FeederDataError(path + ": cannot open the file");
    present_ = true;
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      ++n;
      // A UTF-8 byte-order mark (spreadsheets write one) is not part of the first column's name,
      // as ReadCsv takes it too.
      if (n == 1 && line.compare(0, 3, "\xEF\xBB\xBF") == 0) line.erase(0, 3);
      if (Trim(line).empty()) continue;
      if (line.find('"') != std::string::npos) Fail({path, n}, "quoted fields are not supported");
      std::vector<std::string> f;
      std::stringstream ss(line);
      std::string cell;
      while (std::getline(ss, cell, ',')) f.push_back(Trim(cell));
      if (!line.empty() && line.back() == ',') f.push_back("");
      if (header_.empty()) {
        header_ = f;
        continue;
      }
      if (f.size() != header_.size())
        Fail({path, n}, std::to_string(f.size()) + " fields, the header has " + std::to_string(header_.size()));
      rows_.push_back(std::move(f));
      lines_.push_back(n);
    }
    if (header_.empty()) Fail({path, 1}, "empty file (expected a header)");
  }
  bool present() const { return present_; }
  size_t size() const { return rows_.size(); }
  Where At(size_t r) const { return {path_, lines_[r]}; }
  int Column(const std::string& name) const {
    auto it = std::find(header_.begin(), header_.end(), name);
    if (it == header_.end()) Fail({path_, 1}, "missing column '" + name + "'");
    return static_cast<int>(it - header_.begin());
  }
  const std::string& Text(size_t r, const std::string& col) const { return rows_[r][Column(col)]; }
  double Number(size_t r, const std::string& col) const {
    const std::string& s = Text(r, col);
    size_t used = 0;
    double v = 0;
    try {
      v = std::stod(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (s.empty() || used != s.size() || !std::isfinite(v))
      Fail(At(r), "column '" + col + "': '" + s + "' is not a finite number");
    return v;
  }
  int Integer(size_t r, const std::string& col) const {
    const double v = Number(r, col);
    if (v != std::floor(v) || std::fabs(v) > 1e9) Fail(At(r), "column '" + col + "': expected an integer");
    return static_cast<int>(v);
  }

 private:
  std::string path_;
  bool present_ = false;
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<int> lines_;
};

// Rows keyed by a name or number (regulators, capacitors, PVs, scenarios): a second row with the
// same key is refused as a second bus row is, naming both lines; the later row would otherwise win
// or count twice without a word.
class Unique {
 public:
  explicit Unique(std::string what) : what_(std::move(what)) {}
  void Add(const Where& w, const std::string& key) {
    auto [it, fresh] = first_.emplace(key, w.line);
    if (!fresh) Fail(w, what_ + " '" + key + "' listed twice (first at line " + std::to_string(it->second) + ")");
  }

 private:
  std::string what_;
  std::map<std::string, int> first_;
};

int NeedBus(const FeederData& d, const Table& t, size_t r, const std::string& col, const std::string& what) {
  const std::string& name = t.Text(r, col);
  const int b = d.BusIndex(name);
  if (b < 0) Fail(t.At(r), what + " names bus '" + name + "' (column " + col + "), which buses.csv does not have");
  return b;
}

void ReadBuses(FeederData& d, const Table& t) {
  std::set<std::string> seen;
  for (size_t r = 0; r < t.size(); ++r) {
    Bus b;
    b.name = t.Text(r, "bus");
    b.where = t.At(r);
    if (b.name.empty()) Fail(b.where, "empty bus name");
    if (!seen.insert(b.name).second) Fail(b.where, "bus '" + b.name + "' listed twice");
    const std::string& type = t.Text(r, "bus_type");
    if (type != "slack" && type != "PQ") Fail(b.where, "bus_type '" + type + "': expected slack or PQ");
    b.slack = type == "slack";
    b.kv_ll = t.Number(r, "nominal_kv_ll");
    b.load = {t.Number(r, "p_load_pu"), t.Number(r, "q_load_pu")};
    d.buses.push_back(b);
  }
  const auto slacks = std::count_if(d.buses.begin(), d.buses.end(), [](const Bus& b) { return b.slack; });
  if (slacks != 1)
    throw FeederDataError(t.At(0).file + ": " + std::to_string(slacks) + " slack buses, expected exactly one");
}

Element ParseElement(const Table& t, size_t r) {
  const std::string& e = t.Text(r, "element");
  if (e == "line") return Element::Line;
  if (e == "switch") return Element::Switch;
  if (e == "regulator") return Element::Regulator;
  if (e == "transformer") return Element::Transformer;
  Fail(t.At(r), "element '" + e + "': expected line, switch, regulator or transformer");
}

void ReadBranches(FeederData& d, const Table& t) {
  for (size_t r = 0; r < t.size(); ++r) {
    Branch b;
    b.name = t.Text(r, "name");
    b.where = t.At(r);
    b.element = ParseElement(t, r);
    b.from = NeedBus(d, t, r, "from_bus", "branch " + b.name);
    b.to = NeedBus(d, t, r, "to_bus", "branch " + b.name);
    if (b.from == b.to) Fail(b.where, "branch " + b.name + " connects bus '" + d.buses[b.from].name + "' to itself");
    const std::string& s = t.Text(r, "status");
    if (s != "closed" && s != "open") Fail(b.where, "status '" + s + "': expected closed or open");
    b.closed = s == "closed";
    b.z = {t.Number(r, "r_pu"), t.Number(r, "x_pu")};
    if (b.z.real() < 0) Fail(b.where, "branch " + b.name + ": negative resistance");
    d.branches.push_back(b);
  }
}

void ReadRegulators(FeederData& d, const Table& t) {
  Unique seen("regulator");
  for (size_t r = 0; r < t.size(); ++r) {
    Regulator g;
    g.name = t.Text(r, "name");
    g.where = t.At(r);
    seen.Add(g.where, g.name);
    auto it = std::find_if(d.branches.begin(), d.branches.end(), [&](const Branch& b) {
      return b.name == g.name && b.element == Element::Regulator;
    });
    if (it == d.branches.end()) Fail(g.where, "regulator " + g.name + " has no branch of element regulator with that name");
    g.branch = static_cast<int>(it - d.branches.begin());
    g.tap_step = t.Number(r, "tap_step_pu");
    g.tap_min = t.Integer(r, "tap_min");
    g.tap_max = t.Integer(r, "tap_max");
    g.tap_case_c = t.Integer(r, "tap_case_c");
    if (g.tap_min > g.tap_max) Fail(g.where, "tap_min > tap_max");
    d.regulators.push_back(g);
  }
}

void ReadCapacitors(FeederData& d, const Table& t) {
  Unique seen("capacitor");
  for (size_t r = 0; r < t.size(); ++r) {
    Capacitor c;
    c.name = t.Text(r, "name");
    c.where = t.At(r);
    seen.Add(c.where, c.name);
    c.bus = NeedBus(d, t, r, "bus", "capacitor " + c.name);
    c.q_rated = t.Number(r, "q_pu_rated");
    d.capacitors.push_back(c);
  }
}

void ReadPvs(FeederData& d, const Table& t) {
  Unique seen("PV");
  for (size_t r = 0; r < t.size(); ++r) {
    Pv p;
    p.where = t.At(r);
    p.number = t.Integer(r, "pv");
    seen.Add(p.where, std::to_string(p.number));
    p.bus = NeedBus(d, t, r, "bus", "PV " + std::to_string(p.number));
    p.table1_bus = t.Text(r, "table1_bus");
    p.capacity = t.Number(r, "capacity_kw") / (1000.0 * d.s_base_mva);
    p.rating = t.Number(r, "rating_kva") / (1000.0 * d.s_base_mva);
    p.zone = t.Text(r, "zone");
    if (p.capacity < 0 || p.rating < p.capacity)
      Fail(p.where, "PV " + std::to_string(p.number) + ": needs 0 <= capacity_kw <= rating_kva");
    if (p.zone.empty()) Fail(p.where, "PV " + std::to_string(p.number) + ": empty zone");
    d.pvs.push_back(p);
  }
}

double Fraction(const Table& t, size_t r, const std::string& col, double hi) {
  const double v = t.Number(r, col);
  if (v < 0 || v > hi) Fail(t.At(r), "column '" + col + "' = " + t.Text(r, col) + " lies outside [0, " + (hi == 1 ? "1" : "10") + "]");
  return v;
}

void ReadScenarios(FeederData& d, const Table& t) {
  Unique seen("scenario");
  for (size_t r = 0; r < t.size(); ++r) {
    Scenario s;
    s.where = t.At(r);
    s.number = t.Integer(r, "scenario");
    seen.Add(s.where, std::to_string(s.number));
    s.slack_v = t.Number(r, "slack_v_pu");
    if (s.slack_v < 0.5 || s.slack_v > 1.5) Fail(s.where, "slack_v_pu outside [0.5, 1.5]");
    for (const std::string& z : d.ZoneNames()) {
      s.irradiance[z] = Fraction(t, r, "irradiance_" + z, 1.0);
      s.load_multiplier[z] = Fraction(t, r, "load_multiplier_" + z, 10.0);
    }
    d.scenarios.push_back(s);
  }
}

}  // namespace

int FeederData::BusIndex(const std::string& name) const {
  for (size_t i = 0; i < buses.size(); ++i)
    if (buses[i].name == name) return static_cast<int>(i);
  return -1;
}

int FeederData::Slack() const {
  for (size_t i = 0; i < buses.size(); ++i)
    if (buses[i].slack) return static_cast<int>(i);
  return -1;
}

std::vector<std::string> FeederData::ZoneNames() const {
  std::set<std::string> z;
  for (const Pv& p : pvs) z.insert(p.zone);
  return {z.begin(), z.end()};
}

FeederData LoadFeeder(const std::string& dir) {
  FeederData d;
  d.dir = dir;
  auto path = [&](const char* f) { return dir + "/" + f; };
  ReadBuses(d, Table(path("buses.csv"), false));
  ReadBranches(d, Table(path("branches.csv"), false));
  ReadRegulators(d, Table(path("regulators.csv"), false));
  ReadCapacitors(d, Table(path("capacitors.csv"), false));
  const Table pvs(path("pvs.csv"), true);
  if (pvs.present()) ReadPvs(d, pvs);
  const Table sc(path("scenarios.csv"), true);
  if (sc.present()) ReadScenarios(d, sc);
  return d;
}

}  // namespace cicada::numerics::feeder
