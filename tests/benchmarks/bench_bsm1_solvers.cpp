// What a Jacobian or sparsity entry in the block ABI would buy BSM1 (docs/bsm1.md, speed): the
// same 14-day dry-weather run as bench_bsm1, on the numeric kernel with CVODE called directly, so
// that the linear solver can be varied (the runtime's is fixed to dense + difference quotients):
//   dense-dq   what the runtime does: dense LU, Jacobian by 145 difference quotients;
//   dense-col  dense LU, Jacobian by coloured difference quotients (one RHS per colour);
//   klu-col    sparse LU (KLU), the same coloured Jacobian in compressed-column form.
// Prints median time, CVODE's counters and the final S_NH of reactor 5 for each.
//   bench_bsm1_solvers [repetitions=3] [rtol=1e-6] [atol=1e-8] [constant]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include "cicada/numerics/systems/wastewater/bsm1_plant.hpp"
#include "cicada/numerics/io/table.hpp"

namespace num = cicada::numerics;
using Clock = std::chrono::steady_clock;

namespace {
constexpr int N = num::kBsm1States;

struct Problem {
  const num::Bsm1Plant* plant;
  const num::TablePlayer* influent;
  bool constant = false;  // the constant influent instead of the table
  // Column colouring of the Jacobian's pattern: pattern[j] = rows of column j.
  std::vector<std::vector<int>> pattern;
  std::vector<int> colour;
  int colours = 0;
  long jac_rhs = 0;
};

int Rhs(realtype t, N_Vector y, N_Vector ydot, void* user) {
  auto* p = static_cast<Problem*>(user);
  double u[num::kBsm1InfluentSize];
  if (p->constant) num::Bsm1ConstantInfluent(u);
  else p->influent->Sample(t, u);
  return p->plant->Derivatives(N_VGetArrayPointer(y), u, N_VGetArrayPointer(ydot)) ? 0 : 1;
}

// The pattern as the union over a few states of the entries that a perturbation changes.
void FindPattern(Problem& p) {
  std::vector<std::vector<bool>> nz(N, std::vector<bool>(N, false));
  double u[num::kBsm1InfluentSize];
  num::Bsm1ConstantInfluent(u);
  std::vector<double> x(N), f0(N), f1(N);
  for (double scale : {1.0, 0.6, 1.4}) {
    num::Bsm1ReferenceSteadyState(x.data());
    for (int i = 0; i < N; ++i) x[i] = x[i] * scale + 0.05 * (i % 7);
    p.plant->Derivatives(x.data(), u, f0.data());
    for (int j = 0; j < N; ++j) {
      const double keep = x[j];
      x[j] += 1e-3 * std::max(1.0, std::abs(keep));
      p.plant->Derivatives(x.data(), u, f1.data());
      x[j] = keep;
      for (int i = 0; i < N; ++i)
        if (f1[i] != f0[i]) nz[i][j] = true;
    }
  }
  p.pattern.assign(N, {});
  for (int j = 0; j < N; ++j)
    for (int i = 0; i < N; ++i)
      if (nz[i][j] || i == j) p.pattern[j].push_back(i);
  // Greedy colouring: a column joins the first colour none of whose columns shares a row with it.
  p.colour.assign(N, -1);
  std::vector<std::vector<bool>> used;  // used[c][row]
  for (int j = 0; j < N; ++j) {
    int c = 0;
    for (; c < (int)used.size(); ++c) {
      bool clash = false;
      for (int i : p.pattern[j]) clash = clash || used[c][i];
      if (!clash) break;
    }
    if (c == (int)used.size()) used.emplace_back(N, false);
    for (int i : p.pattern[j]) used[c][i] = true;
    p.colour[j] = c;
  }
  p.colours = (int)used.size();
}

// J by coloured difference quotients; `put(i, j, v)` stores an entry.
template <class Put>
int ColouredJacobian(Problem& p, realtype t, N_Vector y, N_Vector fy, Put put) {
  double* x = N_VGetArrayPointer(y);
  const double* f0 = N_VGetArrayPointer(fy);
  std::vector<double> keep(x, x + N), h(N), f1(N);
  double u[num::kBsm1InfluentSize];
  if (p.constant) num::Bsm1ConstantInfluent(u);
  else p.influent->Sample(t, u);
  for (int c = 0; c < p.colours; ++c) {
    for (int j = 0; j < N; ++j)
      if (p.colour[j] == c) h[j] = 1e-7 * std::max(std::abs(keep[j]), 1e-2), x[j] += h[j];
    const bool ok = p.plant->Derivatives(x, u, f1.data());
    ++p.jac_rhs;
    for (int j = 0; j < N; ++j)
      if (p.colour[j] == c) x[j] = keep[j];
    if (!ok) return 1;
    for (int j = 0; j < N; ++j)
      if (p.colour[j] == c)
        for (int i : p.pattern[j]) put(i, j, (f1[i] - f0[i]) / h[j]);
  }
  return 0;
}

int DenseJac(realtype t, N_Vector y, N_Vector fy, SUNMatrix J, void* user, N_Vector, N_Vector, N_Vector) {
  SUNMatZero(J);
  return ColouredJacobian(*static_cast<Problem*>(user), t, y, fy,
                          [&](int i, int j, double v) { SM_ELEMENT_D(J, i, j) = v; });
}

int SparseJac(realtype t, N_Vector y, N_Vector fy, SUNMatrix J, void* user, N_Vector, N_Vector, N_Vector) {
  auto* p = static_cast<Problem*>(user);
  sunindextype* colptr = SUNSparseMatrix_IndexPointers(J);
  sunindextype* rowval = SUNSparseMatrix_IndexValues(J);
  double* data = SUNSparseMatrix_Data(J);
  sunindextype k = 0;
  for (int j = 0; j < N; ++j) {
    colptr[j] = k;
    for (int i : p->pattern[j]) rowval[k++] = i;
  }
  colptr[N] = k;
  std::vector<sunindextype> pos(N);  // next slot per column: entries come in pattern order
  for (int j = 0; j < N; ++j) pos[j] = colptr[j];
  return ColouredJacobian(*p, t, y, fy, [&](int, int j, double v) { data[pos[j]++] = v; });
}

struct Result {
  double seconds;
  long steps, rhs, jac, setups, newton, conv_fail, err_fail;
  double snh;
};

Result Run(Problem& p, const std::string& solver, double rtol, double atol) {
  SUNContext ctx;
  SUNContext_Create(nullptr, &ctx);
  N_Vector y = N_VNew_Serial(N, ctx);
  num::Bsm1ReferenceSteadyState(N_VGetArrayPointer(y));
  void* mem = CVodeCreate(CV_BDF, ctx);
  CVodeInit(mem, Rhs, 0.0, y);
  CVodeSetUserData(mem, &p);
  CVodeSStolerances(mem, rtol, atol);
  CVodeSetMaxNumSteps(mem, 100000);
  SUNMatrix A;
  SUNLinearSolver ls;
  if (solver == "klu-col") {
    long nnz = 0;
    for (auto& c : p.pattern) nnz += (long)c.size();
    A = SUNSparseMatrix(N, N, nnz, CSC_MAT, ctx);
    ls = SUNLinSol_KLU(y, A, ctx);
  } else {
    A = SUNDenseMatrix(N, N, ctx);
    ls = SUNLinSol_Dense(y, A, ctx);
  }
  CVodeSetLinearSolver(mem, ls, A);
  if (solver == "klu-col") CVodeSetJacFn(mem, SparseJac);
  if (solver == "dense-col") CVodeSetJacFn(mem, DenseJac);
  p.jac_rhs = 0;
  const auto a = Clock::now();
  realtype tret;
  const double dt = 1.0 / 96;
  for (int k = 1; k <= 1344; ++k) {  // 15-min major steps, as the runtime stops at each
    CVodeSetStopTime(mem, k * dt);
    if (CVode(mem, k * dt, y, &tret, CV_NORMAL) < 0) {
      std::fprintf(stderr, "%s: CVODE failed at t = %g\n", solver.c_str(), tret);
      std::exit(1);
    }
  }
  const auto b = Clock::now();
  Result r{};
  r.seconds = std::chrono::duration<double>(b - a).count();
  long v;
  CVodeGetNumSteps(mem, &v), r.steps = v;
  CVodeGetNumRhsEvals(mem, &v), r.rhs = v;
  CVodeGetNumLinRhsEvals(mem, &v), r.rhs += v + p.jac_rhs;
  CVodeGetNumJacEvals(mem, &v), r.jac = v;
  CVodeGetNumLinSolvSetups(mem, &v), r.setups = v;
  CVodeGetNumNonlinSolvIters(mem, &v), r.newton = v;
  CVodeGetNumNonlinSolvConvFails(mem, &v), r.conv_fail = v;
  CVodeGetNumErrTestFails(mem, &v), r.err_fail = v;
  r.snh = N_VGetArrayPointer(y)[4 * num::kAsm1Components + num::kSNH];
  CVodeFree(&mem);
  SUNLinSolFree(ls);
  SUNMatDestroy(A);
  N_VDestroy(y);
  SUNContext_Free(&ctx);
  return r;
}
}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::atoi(argv[1]) : 3;
  const double rtol = argc > 2 ? std::atof(argv[2]) : 1e-6, atol = argc > 3 ? std::atof(argv[3]) : 1e-8;
  num::Bsm1Layout layout;
  if (const char* eps = std::getenv("BSM1_FLUX_SMOOTHING")) layout.settler.flux_smoothing = std::atof(eps);
  const num::Bsm1Plant plant(num::Asm1Parameters{}, layout);
  const num::NumericTable table = num::ReadNumericTable(std::string(CICADA_SOURCE_DIR) + "/configs/data/bsm1/dryinfluent.csv");
  const num::TablePlayer influent(table, "t_d",
                                  {"S_I", "S_S", "X_I", "X_S", "X_BH", "X_BA", "X_P", "S_O", "S_NO", "S_NH", "S_ND",
                                   "X_ND", "S_ALK", "TSS", "Q"},
                                  num::Interpolation::kLinear, false);
  Problem p{&plant, &influent, argc > 4 && std::string(argv[4]) == "constant", {}, {}, 0, 0};
  FindPattern(p);
  long nnz = 0;
  for (auto& c : p.pattern) nnz += (long)c.size();
  std::printf("BSM1 14 d dry weather, CVODE BDF direct, rtol %g atol %g: Jacobian %d x %d, %ld non-zeros (%.1f %%), "
              "%d colours\n", rtol, atol, N, N, nnz, 100.0 * nnz / (N * N), p.colours);
  std::printf("%-10s %9s %7s %8s %6s %7s %8s %6s %6s %14s\n", "solver", "median ms", "steps", "rhs", "jac", "setups",
              "newton", "ncf", "etf", "S_NH(5) 14 d");
  const char* only = std::getenv("BSM1_SOLVER");  // one solver only, e.g. BSM1_SOLVER=klu-col
  for (const char* s : {"dense-dq", "dense-col", "klu-col"}) {
    if (only && std::string(only) != s) continue;
    std::vector<double> t;
    Result r{};
    for (int i = 0; i < reps; ++i) r = Run(p, s, rtol, atol), t.push_back(r.seconds);
    std::sort(t.begin(), t.end());
    std::printf("%-10s %9.1f %7ld %8ld %6ld %7ld %8ld %6ld %6ld %14.9g\n", s, t[t.size() / 2] * 1e3, r.steps, r.rhs,
                r.jac, r.setups, r.newton, r.conv_fail, r.err_fail, r.snh);
  }
  return 0;
}
