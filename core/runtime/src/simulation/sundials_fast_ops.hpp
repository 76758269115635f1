// Optimised replacements for the hot N_Vector (serial) and SUNMatrix (sparse) operations that
// CVODE calls through their operation tables. Debian's libsundials 6.4 is built without
// optimisation (its loops keep every value on the stack: about 20 instructions per element,
// measured with callgrind), so for a plant of ~150 states the vector and matrix arithmetic of
// CVODE cost more than the plant and the LU together. Same results to the last bit for the
// element-wise operations; the norms sum in the same order.
#pragma once

#include <nvector/nvector_serial.h>
#include <sundials/sundials_matrix.h>

namespace cicada::runtime {

// Installs the replacements in v's table; vectors CVODE clones from v inherit them.
void UseFastVectorOps(N_Vector v);
// Installs them in a compressed-column SUNSparseMatrix's table (copy, scale-add-identity, zero,
// and clone so that CVODE's saved Jacobian has them too). Falls back to SUNDIALS' own where a
// case needs reallocation (a pattern without its diagonal, a copy into a smaller matrix).
void UseFastSparseOps(SUNMatrix A);

}  // namespace cicada::runtime
