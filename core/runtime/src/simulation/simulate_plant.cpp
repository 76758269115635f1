#include "cicada/runtime/simulate_plant.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "cicada/runtime/configured_shape.hpp"
#include "cicada/runtime/csv.hpp"
#include "cicada/runtime/graph_builder.hpp"
#include "cicada/runtime/graph_instance.hpp"
#include "cicada/runtime/output_target.hpp"
#include "cicada/runtime/time_series.hpp"

#include <boost/filesystem.hpp>
#include <fstream>

namespace cicada::runtime {

namespace {

class TableInputs : public InputProvider {
 public:
  explicit TableInputs(const CsvTable& t) : t_(t) {}
  void Inputs(long, double t, int, double* u, int nu) override {
    while (row_ + 1 < t_.rows.size() && t_.rows[row_ + 1][0] <= t + 1e-12) ++row_;
    for (int i = 0; i < nu; ++i) u[i] = t_.rows[row_][i + 1];
  }

 private:
  const CsvTable& t_;
  size_t row_ = 0;
};

std::string Num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

// The output period: --dt, else the block's sample time (its parameter as given, or its default, or
// a fixed one), else the table's first interval. A sample time <= 0 (or not a number, which the
// graph builder reports) is a continuous block's.
double ChooseDt(const Descriptor& d, const SimulatePlantOptions& o, const CsvTable& table) {
  if (o.dt) {
    if (!(*o.dt > 0)) throw ConfigError("--dt must be > 0, got " + Num(*o.dt));
    return *o.dt;
  }
  Json ts = d.sample_time;
  if (!d.sample_time_param.empty()) {
    if (o.params.is_object() && o.params.contains(d.sample_time_param)) ts = o.params[d.sample_time_param];
    else if (int pi = d.ParamIndex(d.sample_time_param); pi >= 0) ts = d.parameters[pi].default_value;
  }
  if (ts.is_number() && ts.get<double>() > 0) return ts.get<double>();
  if (table.rows.size() < 2) throw ConfigError("give --dt: the plant is continuous and the table has a single row");
  return table.rows[1][0] - table.rows[0][0];
}

// The table is sampled at t0 + k dt (zero-order hold): a row between two of those takes effect at
// the next one, or never if another row follows first. Say so once, for the rows up to t_end.
void WarnOffGrid(const CsvTable& table, const std::string& file, double t0, double dt, double t_end) {
  long off = 0;
  size_t first = 0;
  for (size_t r = 0; r < table.rows.size() && table.rows[r][0] <= t_end; ++r) {
    const double n = (table.rows[r][0] - t0) / dt;
    if (std::fabs(n - std::round(n)) > 1e-9 * std::max(1.0, std::fabs(n)) && off++ == 0) first = r;
  }
  if (off > 0)
    std::fprintf(stderr, "warning: %s: %ld row(s) off the dt = %g s grid, the first is row %zu after the header (t = %g); the table is sampled at the grid times\n",
                 file.c_str(), off, dt, first + 1, table.rows[first][0]);
}

}  // namespace

std::string SimulatePlant(PluginRegistry& registry, const SimulatePlantOptions& o) {
  const BlockFactory* f = registry.FindBlock(o.plant);
  if (!f) throw ConfigError("unknown component type '" + o.plant + "'" + NearestHint(o.plant, registry.BlockNames()) + registry.SkippedNote());
  const std::string target = ResolveTarget(o.output_csv);
  CheckOutputFileTarget(target, {o.input_csv});  // before an hour's work, not after
  RemoveStalePartials(target);
  CsvTable table = ReadCsv(o.input_csv);
  if (table.rows.empty()) throw ConfigError({Diagnostic{o.input_csv, 0, 0, "the input table has no rows"}});
  for (size_t r = 1; r < table.rows.size(); ++r)
    if (!(table.rows[r][0] > table.rows[r - 1][0]))
      throw ConfigError({Diagnostic{o.input_csv, (int)r + 2, 1, "time must increase from row to row"}});

  for (auto [name, v] : {std::make_pair("--rtol", o.rtol), std::make_pair("--atol", o.atol)})
    if (v && !(*v > 0)) throw ConfigError(std::string(name) + " must be > 0, got " + Num(*v));

  const double t0 = table.rows.front()[0];
  const double dt = ChooseDt(*ShapeOf(registry, *f, o.params, ""), o, table);  // a configured shape's own
  double t_end = o.t_end ? *o.t_end : table.rows.back()[0];
  if (!(t_end > t0)) throw ConfigError("t_end must be after the table's first time (give --t-end for a one-row table)");
  double steps = std::floor((t_end - t0) / dt + 1e-9);
  t_end = t0 + steps * dt;
  WarnOffGrid(table, o.input_csv, t0, dt, t_end);

  Json cfg = {{"name", "simulate-plant"},
              {"components", {{"plant", {{"type", o.plant}, {"params", o.params}}}}},
              {"simulation", {{"t0", t0}, {"t_end", t_end}, {"dt", dt}, {"integrator", o.integrator}}}};
  if (o.rtol) cfg["simulation"]["rtol"] = *o.rtol;
  if (o.atol) cfg["simulation"]["atol"] = *o.atol;
  JsonDocument doc = JsonDocument::Parse(cfg.dump(), "<simulate-plant " + o.plant + ">");
  BuildOptions bo;
  bo.external_inputs = true;
  Plan plan = GraphBuilder(doc, registry, bo).Build();
  if ((int)table.header.size() - 1 != plan.blocks[0].nu)
    throw ConfigError({Diagnostic{o.input_csv, 1, 1, "the plant '" + o.plant + "' takes " +
                                                        std::to_string(plan.blocks[0].nu) + " input value(s); the table has " +
                                                        std::to_string(table.header.size() - 1) + " column(s) after t"}});
  GraphInstance g(plan);
  TimeSeries ts(plan, plan.signal_names);
  TableInputs in(table);
  Outcome out = g.Run(&ts, &in);
  if (out.reason == Outcome::Failed) throw RunError(out.message);
  WriteFileAtomically(target, ts.ToCsv());  // complete or not at all
  if (out.reason == Outcome::Diverged)
    std::fprintf(stderr, "warning: the simulation diverged at t = %g: %s (the table stops there)\n", out.t_reached,
                 out.message.c_str());
  return Outcome::Name(out.reason);
}

}  // namespace cicada::runtime
