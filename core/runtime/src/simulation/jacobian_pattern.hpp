// Private: the sparsity pattern of the graph's d(xdot)/dx from its blocks' jacobian_pattern
// entries (block.h 1.3), for CVODE's sparse linear solver.
#pragma once

#include <string>
#include <vector>

#include "cicada/block.h"
#include "cicada/runtime/plan.hpp"

namespace cicada::runtime {

struct JacobianPattern {
  std::vector<int> col_ptr, rows;  // compressed columns over the whole state, rows sorted
};

// apis[i] and handles[i] are plan.blocks[i]'s, configured. Returns false with *why_not naming the
// block when some block with continuous states gives no pattern. A stateful block whose inputs
// read, in the same minor step, an output that depends on continuous states gets a full row
// (conservative: the pattern covers d(xdot)/du du/dx too); the diagonal is always in. Throws
// RunError naming the component for a malformed pattern or a failed call.
bool GraphJacobianPattern(const Plan& plan, const std::vector<const cicada_block_api*>& apis,
                          const std::vector<cicada_block>& handles, JacobianPattern* out, std::string* why_not);

}  // namespace cicada::runtime
