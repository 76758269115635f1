#include "cicada/runtime/simulate_plant.hpp"

#include <algorithm>
#include <cmath>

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

  const double t0 = table.rows.front()[0];
  double dt = 0;
  if (o.dt) dt = *o.dt;
  else if (!f->descriptor.sample_time_param.empty() && o.params.contains(f->descriptor.sample_time_param))
    dt = o.params[f->descriptor.sample_time_param].get<double>();
  else if (!f->descriptor.sample_time_param.empty()) {
    int pi = f->descriptor.ParamIndex(f->descriptor.sample_time_param);
    if (pi >= 0 && f->descriptor.parameters[pi].default_value.is_number()) dt = f->descriptor.parameters[pi].default_value.get<double>();
  } else if (f->descriptor.sample_time > 0)
    dt = f->descriptor.sample_time;
  else if (table.rows.size() > 1)
    dt = table.rows[1][0] - table.rows[0][0];
  if (!(dt > 0)) throw ConfigError("give --dt: the plant is continuous and the table has a single row");
  double t_end = o.t_end ? *o.t_end : table.rows.back()[0];
  if (!(t_end > t0)) throw ConfigError("t_end must be after the table's first time (give --t-end for a one-row table)");
  double steps = std::floor((t_end - t0) / dt + 1e-9);
  t_end = t0 + steps * dt;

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
