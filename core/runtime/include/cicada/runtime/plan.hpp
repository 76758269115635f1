// The compiled experiment graph: immutable, validated, with every name turned into an index.
// Workers instantiate it (GraphInstance) as many times as there are threads.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cicada/runtime/json_document.hpp"
#include "cicada/runtime/plugin_registry.hpp"

namespace cicada::runtime {

struct SignalRef {
  int offset = 0;  // into the global signal vector
  int size = 1;
  std::string unit;
  // The port's element names and units, when declared for exactly `size` elements (else empty).
  std::vector<std::string> elements, element_units;
};

struct InputCopy {  // signals[src .. src+len) -> u[dst .. dst+len)
  int src = 0, dst = 0, len = 0;
  int src_block = -1;
  bool feedthrough = true;  // an output of the receiving block reads this input directly
};

struct SafeRangeCheck {  // signals[offset .. offset+len) must stay in [lo, hi]
  int offset = 0, len = 0;
  double lo = 0, hi = 0;
  std::string port;
};

// A model bound to a block's slot (ABI 1.4, docs/model-services.md): one instance of it per graph
// instance, created and configured with the block, inited before the blocks, reset with them.
struct PlannedModel {
  std::string slot;
  std::string log_name;  // "block.slot": names the model in log messages and errors
  const BlockFactory* factory = nullptr;
  Json params;           // every declared parameter of the model type, sent at configure
  int n_inputs = 1, n_outputs = 1;  // what the slot takes (the block's parameters resolved)
  int centres_signal = -1, rmse_signal = -1;  // "block.slot.centres" / ".rmse" in the signal vector
};

struct PlannedBlock {
  std::string name;  // instance name from the config
  const BlockFactory* factory = nullptr;
  // This component's shape: its ports, states, sample time and parameters. The factory's static
  // descriptor, or for a shape-configured type (ABI 1.5) the one its configuration decided.
  std::shared_ptr<const Descriptor> descriptor;
  Json params;       // every declared parameter with its value, sent at configure
  int nu = 0, ny = 0, nx = 0;
  std::vector<int> input_sizes, output_sizes;
  bool continuous = true;
  double sample_time = 0.0;
  int period_steps = 1;   // discrete: sample hits every period_steps major steps
  int y_offset = 0;       // this block's outputs in the signal vector
  int x_offset = 0;       // this block's continuous states in the state vector
  std::vector<InputCopy> inputs;
  // Some output reads an input directly (declared depends_on, else the kind's default), whether
  // or not that input is connected: such a block's output at t_k needs u(t_k).
  bool feedthrough = true;
  std::vector<SafeRangeCheck> ranges;
  std::vector<PlannedModel> models;  // in the order of the descriptor's model slots
};

struct Tunable {
  std::string name;  // "pid.kp"
  int block = 0;     // index into Plan::blocks
  int param = 0;     // index into the block descriptor's parameters
  double lo = 0, hi = 0;
  bool integer = false;
  int group = 0;
  std::string group_name;
  double initial = 0;  // the value in the config (or the default)
  bool opt_in = false; // searched only when task.tunables names it (ParamInfo::opt_in)
};

struct Plan {
  std::string name;
  std::vector<PlannedBlock> blocks;  // config order
  std::vector<int> order;            // evaluation order (feedthrough respected)
  std::vector<int> continuous_order; // the continuous blocks, in evaluation order
  int n_signals = 0, n_states = 0;
  // Signals [0, n_block_signals) are block outputs; the rest are the model slots' centres and
  // RMSE, written by the host at each learn (docs/model-services.md).
  int n_block_signals = 0;
  std::map<std::string, SignalRef> signals;  // "block.port"
  std::vector<std::string> signal_names;     // in signal-vector order

  double t0 = 0, dt = 1, t_end = 1;
  std::string time_unit = "s";    // of t, t0, dt, t_end: the one the components declare (BSM1: "d")
  long steps = 1;                 // major steps: t_k = t0 + k dt, k = 0..steps
  std::string integrator = "rk4"; // resolved: cvode | arkode | rk4
  std::string linear_solver = "auto";  // cvode: auto | dense | sparse (docs/experiments.md)
  std::string loop = "generic";   // generic | kernel | auto: the loop a tuning run uses (docs/loop-kernels.md)
  double rtol = 1e-6, atol = 1e-8, max_step = 0;
  int max_order = 0;  // cvode: the BDF order limit 1..5; 0 = CVODE's own (5)
  std::vector<std::string> logged;  // signals written to the time series

  std::vector<Tunable> tunables;
  std::vector<std::string> group_names;

  Json resolved;  // the config with every default filled in: written as config.resolved.json
};

}  // namespace cicada::runtime
