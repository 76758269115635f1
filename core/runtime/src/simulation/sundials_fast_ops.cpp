// docs/bsm1.md (speed) gives the measurements behind these replacements.
#include "simulation/sundials_fast_ops.hpp"

#include <cmath>
#include <cstring>

#include <sunmatrix/sunmatrix_sparse.h>

namespace cicada::runtime {

namespace {

inline sunindextype Len(N_Vector v) { return NV_LENGTH_S(v); }
inline realtype* Data(N_Vector v) { return NV_DATA_S(v); }

void LinearSum(realtype a, N_Vector x, realtype b, N_Vector y, N_Vector z) {
  const realtype *xd = Data(x), *yd = Data(y);
  realtype* zd = Data(z);
  const sunindextype n = Len(x);
  // SUNDIALS' own special cases, so that the results agree to the last bit.
  if (a == b && a != 1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * (xd[i] + yd[i]);
  } else if (a == -b && a != 1.0 && a != -1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * (xd[i] - yd[i]);
  } else {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
  }
}
void Const(realtype c, N_Vector z) {
  realtype* zd = Data(z);
  const sunindextype n = Len(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = c;
}
void Prod(N_Vector x, N_Vector y, N_Vector z) {
  const realtype *xd = Data(x), *yd = Data(y);
  realtype* zd = Data(z);
  for (sunindextype i = 0, n = Len(x); i < n; ++i) zd[i] = xd[i] * yd[i];
}
void Div(N_Vector x, N_Vector y, N_Vector z) {
  const realtype *xd = Data(x), *yd = Data(y);
  realtype* zd = Data(z);
  for (sunindextype i = 0, n = Len(x); i < n; ++i) zd[i] = xd[i] / yd[i];
}
void Scale(realtype c, N_Vector x, N_Vector z) {
  const realtype* xd = Data(x);
  realtype* zd = Data(z);
  for (sunindextype i = 0, n = Len(x); i < n; ++i) zd[i] = c * xd[i];
}
void Abs(N_Vector x, N_Vector z) {
  const realtype* xd = Data(x);
  realtype* zd = Data(z);
  for (sunindextype i = 0, n = Len(x); i < n; ++i) zd[i] = std::fabs(xd[i]);
}
void Inv(N_Vector x, N_Vector z) {
  const realtype* xd = Data(x);
  realtype* zd = Data(z);
  for (sunindextype i = 0, n = Len(x); i < n; ++i) zd[i] = 1.0 / xd[i];
}
void AddConst(N_Vector x, realtype b, N_Vector z) {
  const realtype* xd = Data(x);
  realtype* zd = Data(z);
  for (sunindextype i = 0, n = Len(x); i < n; ++i) zd[i] = xd[i] + b;
}
realtype WSqrSumLocal(N_Vector x, N_Vector w) {
  const realtype *xd = Data(x), *wd = Data(w);
  realtype sum = 0;
  for (sunindextype i = 0, n = Len(x); i < n; ++i) {
    const realtype p = xd[i] * wd[i];
    sum += p * p;
  }
  return sum;
}
realtype WrmsNorm(N_Vector x, N_Vector w) { return std::sqrt(WSqrSumLocal(x, w) / Len(x)); }
realtype MaxNorm(N_Vector x) {
  const realtype* xd = Data(x);
  realtype m = 0;
  for (sunindextype i = 0, n = Len(x); i < n; ++i) m = std::fabs(xd[i]) > m ? std::fabs(xd[i]) : m;
  return m;
}
// z = sum_j c_j X_j (CVODE's prediction and history updates).
int LinearCombination(int nv, realtype* c, N_Vector* X, N_Vector z) {
  realtype* zd = Data(z);
  const sunindextype n = Len(z);
  if (nv < 1) return -1;
  if (X[0] == z && c[0] == 1.0) {
    for (int j = 1; j < nv; ++j) {
      const realtype* xd = Data(X[j]);
      const realtype cj = c[j];
      for (sunindextype i = 0; i < n; ++i) zd[i] += cj * xd[i];
    }
    return 0;
  }
  if (X[0] == z) {
    const realtype c0 = c[0];
    for (sunindextype i = 0; i < n; ++i) zd[i] *= c0;
  } else {
    const realtype* xd = Data(X[0]);
    const realtype c0 = c[0];
    for (sunindextype i = 0; i < n; ++i) zd[i] = c0 * xd[i];
  }
  for (int j = 1; j < nv; ++j) {
    const realtype* xd = Data(X[j]);
    const realtype cj = c[j];
    for (sunindextype i = 0; i < n; ++i) zd[i] += cj * xd[i];
  }
  return 0;
}
// Z_j = c_j x + Y_j.
int ScaleAddMulti(int nv, realtype* c, N_Vector x, N_Vector* Y, N_Vector* Z) {
  const realtype* xd = Data(x);
  const sunindextype n = Len(x);
  for (int j = 0; j < nv; ++j) {
    const realtype* yd = Data(Y[j]);
    realtype* zd = Data(Z[j]);
    const realtype cj = c[j];
    for (sunindextype i = 0; i < n; ++i) zd[i] = cj * xd[i] + yd[i];
  }
  return 0;
}

// SUNDIALS' own sparse operations, for the cases these do not cover.
int (*own_copy)(SUNMatrix, SUNMatrix) = nullptr;
int (*own_scaleaddi)(realtype, SUNMatrix) = nullptr;

int SparseCopy(SUNMatrix A, SUNMatrix B) {
  const sunindextype nnz = SM_INDEXPTRS_S(A)[SM_NP_S(A)];
  if (SM_NNZ_S(B) < nnz || SM_NP_S(A) != SM_NP_S(B) || SM_SPARSETYPE_S(A) != SM_SPARSETYPE_S(B))
    return own_copy(A, B);
  std::memcpy(SM_INDEXPTRS_S(B), SM_INDEXPTRS_S(A), sizeof(sunindextype) * (SM_NP_S(A) + 1));
  std::memcpy(SM_INDEXVALS_S(B), SM_INDEXVALS_S(A), sizeof(sunindextype) * nnz);
  std::memcpy(SM_DATA_S(B), SM_DATA_S(A), sizeof(realtype) * nnz);
  return 0;
}
// A = c A + I, in place when every column holds its diagonal.
int SparseScaleAddI(realtype c, SUNMatrix A) {
  const sunindextype np = SM_NP_S(A);
  const sunindextype *cp = SM_INDEXPTRS_S(A), *rows = SM_INDEXVALS_S(A);
  realtype* data = SM_DATA_S(A);
  if (SM_ROWS_S(A) != SM_COLUMNS_S(A) || SM_SPARSETYPE_S(A) != CSC_MAT) return own_scaleaddi(c, A);
  for (sunindextype j = 0; j < np; ++j) {
    bool diagonal = false;
    for (sunindextype k = cp[j]; k < cp[j + 1]; ++k) diagonal = diagonal || rows[k] == j;
    if (!diagonal) return own_scaleaddi(c, A);
  }
  for (sunindextype j = 0; j < np; ++j)
    for (sunindextype k = cp[j]; k < cp[j + 1]; ++k) data[k] = c * data[k] + (rows[k] == j ? 1.0 : 0.0);
  return 0;
}
int SparseZero(SUNMatrix A) {
  std::memset(SM_DATA_S(A), 0, sizeof(realtype) * SM_NNZ_S(A));
  std::memset(SM_INDEXVALS_S(A), 0, sizeof(sunindextype) * SM_NNZ_S(A));
  std::memset(SM_INDEXPTRS_S(A), 0, sizeof(sunindextype) * (SM_NP_S(A) + 1));
  return 0;
}
SUNMatrix SparseClone(SUNMatrix A) {
  SUNMatrix B = SUNSparseMatrix(SM_ROWS_S(A), SM_COLUMNS_S(A), SM_NNZ_S(A), SM_SPARSETYPE_S(A), A->sunctx);
  if (B) UseFastSparseOps(B);
  return B;
}

}  // namespace

void UseFastVectorOps(N_Vector v) {
  N_Vector_Ops o = v->ops;
  o->nvlinearsum = LinearSum;
  o->nvconst = Const;
  o->nvprod = Prod;
  o->nvdiv = Div;
  o->nvscale = Scale;
  o->nvabs = Abs;
  o->nvinv = Inv;
  o->nvaddconst = AddConst;
  o->nvwsqrsumlocal = WSqrSumLocal;
  o->nvwrmsnorm = WrmsNorm;
  o->nvmaxnorm = MaxNorm;
  o->nvlinearcombination = LinearCombination;
  o->nvscaleaddmulti = ScaleAddMulti;
}

void UseFastSparseOps(SUNMatrix A) {
  if (!own_copy) own_copy = A->ops->copy, own_scaleaddi = A->ops->scaleaddi;
  A->ops->copy = SparseCopy;
  A->ops->scaleaddi = SparseScaleAddI;
  A->ops->zero = SparseZero;
  A->ops->clone = SparseClone;
}

}  // namespace cicada::runtime
