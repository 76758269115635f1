#include "simulation/jacobian_pattern.hpp"

#include <algorithm>
#include <cstddef>

#include "cicada/runtime/diagnostics.hpp"

namespace cicada::runtime {

namespace {

std::string Who(const Plan& plan, const cicada_block_api* api, int i) {
  return "component '" + plan.blocks[i].name + "' (" + api->name + ")";
}

// Which blocks' outputs depend, within one minor step, on continuous states: stateful continuous
// blocks, and continuous blocks that pass such an output through a feedthrough input. Discrete
// outputs are held between major steps.
std::vector<bool> StateDependentOutputs(const Plan& plan) {
  std::vector<bool> dep(plan.blocks.size(), false);
  for (int i : plan.continuous_order) {
    const PlannedBlock& b = plan.blocks[i];
    dep[i] = b.nx > 0;
    for (const InputCopy& c : b.inputs)
      if (c.feedthrough && c.src_block >= 0 && dep[c.src_block]) dep[i] = true;
  }
  return dep;
}

// The block's own pattern, checked, shifted to its place in the state vector.
void AddBlockPattern(const Plan& plan, const cicada_block_api* api, int i, const int32_t* cp,
                     const int32_t* rw, std::vector<std::vector<int>>& cols) {
  const PlannedBlock& b = plan.blocks[i];
  if (cp[0] != 0) throw RunError(Who(plan, api, i) + ": jacobian_pattern: col_ptr[0] is " + std::to_string(cp[0]) + ", not 0");
  for (int j = 0; j < b.nx; ++j) {
    if (cp[j + 1] < cp[j])
      throw RunError(Who(plan, api, i) + ": jacobian_pattern: col_ptr decreases at column " + std::to_string(j));
    for (int k = cp[j]; k < cp[j + 1]; ++k) {
      if (rw[k] < 0 || rw[k] >= b.nx)
        throw RunError(Who(plan, api, i) + ": jacobian_pattern: row " + std::to_string(rw[k]) + " of column " +
                       std::to_string(j) + " is outside its " + std::to_string(b.nx) + " states");
      cols[b.x_offset + j].push_back(b.x_offset + rw[k]);
    }
  }
}

}  // namespace

bool GraphJacobianPattern(const Plan& plan, const std::vector<const cicada_block_api*>& apis,
                          const std::vector<cicada_block>& handles, JacobianPattern* out, std::string* why_not) {
  const int n = plan.n_states;
  std::vector<std::vector<int>> cols(n);
  const std::vector<bool> dep = StateDependentOutputs(plan);
  for (int i : plan.continuous_order) {
    const PlannedBlock& b = plan.blocks[i];
    if (b.nx == 0) continue;
    const cicada_block_api* api = apis[i];
    const bool has = api->struct_size >= offsetof(cicada_block_api, jacobian_pattern) + sizeof(api->jacobian_pattern) &&
                     api->jacobian_pattern;
    const int32_t *cp = nullptr, *rw = nullptr;
    if (has && api->jacobian_pattern(handles[i], b.nx, &cp, &rw) < 0)
      throw RunError(Who(plan, api, i) + ": jacobian_pattern failed: " + api->last_error(handles[i]));
    if (!cp || !rw) {
      *why_not = Who(plan, api, i) + " gives no Jacobian pattern";
      return false;
    }
    AddBlockPattern(plan, api, i, cp, rw, cols);
    bool coupled = false;  // its inputs move with some state inside the step
    for (const InputCopy& c : b.inputs) coupled = coupled || (c.src_block >= 0 && dep[c.src_block]);
    if (coupled)
      for (int j = 0; j < n; ++j)
        for (int r = 0; r < b.nx; ++r) cols[j].push_back(b.x_offset + r);
  }
  out->col_ptr.assign(1, 0);
  out->rows.clear();
  for (int j = 0; j < n; ++j) {
    cols[j].push_back(j);
    std::sort(cols[j].begin(), cols[j].end());
    cols[j].erase(std::unique(cols[j].begin(), cols[j].end()), cols[j].end());
    out->rows.insert(out->rows.end(), cols[j].begin(), cols[j].end());
    out->col_ptr.push_back((int)out->rows.size());
  }
  return true;
}

}  // namespace cicada::runtime
