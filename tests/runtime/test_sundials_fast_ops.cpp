// The optimised N_Vector and sparse SUNMatrix operations (core/runtime/src/simulation/sundials_fast_ops.*)
// against SUNDIALS' own: the same bits for every operation CVODE calls, including the special
// cases of N_VLinearSum (a or b = +-1, a = +-b, the result aliasing an operand), and SUNDIALS'
// own code where a case needs reallocation.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include <doctest/doctest.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include "../../core/runtime/src/simulation/sundials_fast_ops.hpp"

using cicada::runtime::UseFastSparseOps;
using cicada::runtime::UseFastVectorOps;

namespace {

constexpr int kN = 145;

struct Context {
  SUNContext ctx = nullptr;
  Context() { SUNContext_Create(nullptr, &ctx); }
  ~Context() { SUNContext_Free(&ctx); }
};

bool Same(N_Vector a, N_Vector b) { return std::memcmp(NV_DATA_S(a), NV_DATA_S(b), sizeof(double) * kN) == 0; }

void Fill(N_Vector v, std::mt19937& rng) {
  std::uniform_real_distribution<double> d(-3.0, 3.0);
  for (int i = 0; i < kN; ++i) NV_DATA_S(v)[i] = d(rng) * (i % 5 == 0 ? 1e-6 : 1.0) + (i % 7 == 0 ? 1e3 : 0.0);
}

// A pair of vectors, SUNDIALS' own (o) and fast (f) ops, holding the same values.
struct Pair {
  N_Vector o, f;
  Pair(SUNContext ctx, std::mt19937& rng) : o(N_VNew_Serial(kN, ctx)), f(N_VNew_Serial(kN, ctx)) {
    UseFastVectorOps(f);
    Fill(o, rng);
    std::memcpy(NV_DATA_S(f), NV_DATA_S(o), sizeof(double) * kN);
  }
  ~Pair() { N_VDestroy(o), N_VDestroy(f); }
};

}  // namespace

TEST_CASE("sundials fast ops: every replaced vector operation gives SUNDIALS' bits") {
  Context c;
  std::mt19937 rng(11);
  Pair x(c.ctx, rng), y(c.ctx, rng), z(c.ctx, rng), w(c.ctx, rng);
  for (int i = 0; i < kN; ++i) NV_DATA_S(w.o)[i] = NV_DATA_S(w.f)[i] = 1.0 / (1e-6 * std::abs(NV_DATA_S(x.o)[i]) + 1e-8);
  const double cs[] = {1.0, -1.0, 0.5, -0.5, 2.75, 0.0};
  for (double a : cs)
    for (double b : cs) {
      CAPTURE(a);
      CAPTURE(b);
      N_VLinearSum(a, x.o, b, y.o, z.o), N_VLinearSum(a, x.f, b, y.f, z.f);
      CHECK(Same(z.o, z.f));
      Pair y2(c.ctx, rng), x2(c.ctx, rng);  // the result in place of y, then of x
      N_VLinearSum(a, x.o, b, y2.o, y2.o), N_VLinearSum(a, x.f, b, y2.f, y2.f);
      CHECK(Same(y2.o, y2.f));
      N_VLinearSum(a, x2.o, b, y.o, x2.o), N_VLinearSum(a, x2.f, b, y.f, x2.f);
      CHECK(Same(x2.o, x2.f));
    }
  N_VProd(x.o, y.o, z.o), N_VProd(x.f, y.f, z.f);
  CHECK(Same(z.o, z.f));
  N_VDiv(x.o, y.o, z.o), N_VDiv(x.f, y.f, z.f);
  CHECK(Same(z.o, z.f));
  N_VScale(-0.3, x.o, z.o), N_VScale(-0.3, x.f, z.f);
  CHECK(Same(z.o, z.f));
  N_VAbs(x.o, z.o), N_VAbs(x.f, z.f);
  CHECK(Same(z.o, z.f));
  N_VInv(x.o, z.o), N_VInv(x.f, z.f);
  CHECK(Same(z.o, z.f));
  N_VAddConst(x.o, 1e-8, z.o), N_VAddConst(x.f, 1e-8, z.f);
  CHECK(Same(z.o, z.f));
  N_VConst(4.5, z.o), N_VConst(4.5, z.f);
  CHECK(Same(z.o, z.f));
  CHECK(N_VWrmsNorm(x.o, w.o) == N_VWrmsNorm(x.f, w.f));
  CHECK(N_VWSqrSumLocal(x.o, w.o) == N_VWSqrSumLocal(x.f, w.f));
  CHECK(N_VMaxNorm(x.o) == N_VMaxNorm(x.f));
  // The fused forms against SUNDIALS' fallback (scale, then one linear sum per vector).
  for (bool in_place : {false, true}) {
    CAPTURE(in_place);
    Pair a(c.ctx, rng), b(c.ctx, rng), d(c.ctx, rng);
    double coef[3] = {in_place ? 1.0 : 0.7, -1.3, 0.25};
    N_Vector Xo[3] = {in_place ? d.o : a.o, b.o, x.o}, Xf[3] = {in_place ? d.f : a.f, b.f, x.f};
    N_VLinearCombination(3, coef, Xo, d.o), N_VLinearCombination(3, coef, Xf, d.f);
    CHECK(Same(d.o, d.f));
  }
  {
    Pair y1(c.ctx, rng), y2(c.ctx, rng), z1(c.ctx, rng), z2(c.ctx, rng);
    double coef[2] = {0.3, -2.0};
    N_Vector Yo[2] = {y1.o, y2.o}, Yf[2] = {y1.f, y2.f}, Zo[2] = {z1.o, z2.o}, Zf[2] = {z1.f, z2.f};
    N_VScaleAddMulti(2, coef, x.o, Yo, Zo), N_VScaleAddMulti(2, coef, x.f, Yf, Zf);
    CHECK(Same(z1.o, z1.f));
    CHECK(Same(z2.o, z2.f));
  }
  N_Vector clone = N_VClone(x.f);  // what CVODE's internal vectors are made from
  CHECK((clone->ops->nvlinearsum == x.f->ops->nvlinearsum));
  CHECK((clone->ops->nvlinearsum != x.o->ops->nvlinearsum));
  N_VDestroy(clone);
}

namespace {
// A 145 x 145 compressed-column matrix: a tridiagonal band, with or without its diagonal.
SUNMatrix Band(SUNContext ctx, bool diagonal, std::mt19937& rng) {
  SUNMatrix A = SUNSparseMatrix(kN, kN, 3 * kN, CSC_MAT, ctx);
  std::uniform_real_distribution<double> d(-2.0, 2.0);
  sunindextype k = 0;
  for (int j = 0; j < kN; ++j) {
    SM_INDEXPTRS_S(A)[j] = k;
    for (int i = std::max(0, j - 1); i <= std::min(kN - 1, j + 1); ++i)
      if (i != j || diagonal) SM_INDEXVALS_S(A)[k] = i, SM_DATA_S(A)[k++] = d(rng);
  }
  SM_INDEXPTRS_S(A)[kN] = k;
  return A;
}

bool SameMatrix(SUNMatrix A, SUNMatrix B) {
  const sunindextype nnz = SM_INDEXPTRS_S(A)[kN];
  return nnz == SM_INDEXPTRS_S(B)[kN] &&
         std::memcmp(SM_INDEXPTRS_S(A), SM_INDEXPTRS_S(B), sizeof(sunindextype) * (kN + 1)) == 0 &&
         std::memcmp(SM_INDEXVALS_S(A), SM_INDEXVALS_S(B), sizeof(sunindextype) * nnz) == 0 &&
         std::memcmp(SM_DATA_S(A), SM_DATA_S(B), sizeof(double) * nnz) == 0;
}
}  // namespace

TEST_CASE("sundials fast ops: sparse copy, scale-add-identity, zero and clone give SUNDIALS' matrices") {
  Context c;
  for (bool diagonal : {true, false}) {
    CAPTURE(diagonal);
    std::mt19937 r1(5), r2(5);
    SUNMatrix own = Band(c.ctx, diagonal, r1), fast = Band(c.ctx, diagonal, r2);
    UseFastSparseOps(fast);
    REQUIRE(SameMatrix(own, fast));
    SUNMatrix own_copy = SUNMatClone(own), fast_copy = SUNMatClone(fast);
    CHECK((fast_copy->ops->copy == fast->ops->copy));  // CVODE's saved Jacobian is a clone
    CHECK(SUNMatCopy(own, own_copy) == 0);
    CHECK(SUNMatCopy(fast, fast_copy) == 0);
    CHECK(SameMatrix(own_copy, fast_copy));
    // Without the diagonal SUNDIALS reallocates to insert it; the replacement hands over.
    CHECK(SUNMatScaleAddI(-0.37, own) == 0);
    CHECK(SUNMatScaleAddI(-0.37, fast) == 0);
    CHECK(SameMatrix(own, fast));
    CHECK(SUNMatZero(own_copy) == 0);
    CHECK(SUNMatZero(fast_copy) == 0);
    CHECK(SameMatrix(own_copy, fast_copy));
    for (SUNMatrix m : {own, fast, own_copy, fast_copy}) SUNMatDestroy(m);
  }
}
