/* A test FMU, FMI 2.0, model exchange and co-simulation: the exothermic CSTR of
 * plugins/plants/cstr (thesis eqs. 179-180, Table 19), with the same state [cA mol/l, T K], input
 * Tj [K], parameters, units and domain checks, written as the native plugin computes them
 * (core/numerics/src/systems/cstr/cstr.cpp) so that both give the same numbers to rounding:
 *   dcA/dt = q (cA_in - cA) - 2 r,   dT/dt = q (T_in - T) + 2 beta r - gamma (T - Tj)
 *   r = k0 exp(-E / (R T)) cA^2,  q = F/V,  beta = dH/(rho cp),  gamma = UA/(V rho cp).
 * steady_start (default true): start at the steady state with concentration cA0, T0 from the mass
 * balance, as the native initial = "steady_state"; false: start at (cA0, T0).
 * A state outside the domain (cA outside [-m, max(cA0, cA_in) + m] with m = 1e-3 max(...), T <= 0,
 * Tj <= 0) makes fmi2GetDerivatives and fmi2DoStep return fmi2Discard, as the native plugin
 * returns CICADA_DISCARD.
 * Co-simulation: fixed-step classical RK4 inside fmi2DoStep, Tj held over the step, in
 * n = ceil(h / rk4_step) equal sub-steps (rk4_step: a parameter, 0.01 s by default). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cicada/fmi/fmi2_functions.h"

#define GUID "{c1cada00-c57a-4f0e-8d2b-000000000002}"
enum {
  VR_TIME, VR_CA, VR_T, VR_DER_CA, VR_DER_T, VR_TJ,
  VR_F, VR_V, VR_UA, VR_RHO, VR_CP, VR_DH, VR_K0, VR_E, VR_R, VR_T_IN, VR_CA_IN, VR_CA0, VR_T0, VR_RK4_STEP,
  VR_STEADY_START, VR_COUNT_REAL = VR_STEADY_START
};

typedef struct {
  fmi2CallbackFunctions cb;
  char name[64];
  double time;
  double x[2];
  double r[VR_COUNT_REAL]; /* every Real variable by value reference (states and derivatives aside) */
  int steady_start;
} Model;

static void set_defaults(Model* m) {
  static const double start[VR_COUNT_REAL] = {
      [VR_TJ] = 218.778, [VR_F] = 20.0, [VR_V] = 100.0, [VR_UA] = 20000.0, [VR_RHO] = 1000.0, [VR_CP] = 4.2,
      [VR_DH] = 596619.0, [VR_K0] = 6.85e11, [VR_E] = 76543.704, [VR_R] = 8.314, [VR_T_IN] = 275.0,
      [VR_CA_IN] = 1.0, [VR_CA0] = 0.1, [VR_T0] = 367.449, [VR_RK4_STEP] = 0.01};
  memcpy(m->r, start, sizeof start);
  m->time = 0;
  m->steady_start = 1;
  m->x[0] = m->r[VR_CA0];
  m->x[1] = m->r[VR_T0];
}

static fmi2Status say(Model* m, fmi2Status s, const char* category, const char* message, double value) {
  m->cb.logger(m->cb.componentEnvironment, m->name, s, category, "%s %g (t = %g)", message, value, m->time);
  return s;
}

/* The native plugin's CheckDomain: fmi2OK or fmi2Discard with a message. */
static fmi2Status check_domain(Model* m, const double* x, double Tj) {
  const double c_max = m->r[VR_CA0] > m->r[VR_CA_IN] ? m->r[VR_CA0] : m->r[VR_CA_IN];
  const double margin = 1e-3 * (c_max > 0.0 ? c_max : 1.0);
  if (!(x[0] >= -margin && x[0] <= c_max + margin))
    return say(m, fmi2Discard, "logStatusDiscard", "concentration cA outside its domain:", x[0]);
  if (!(x[1] > 0.0)) return say(m, fmi2Discard, "logStatusDiscard", "reactor temperature T is not positive:", x[1]);
  if (!(Tj > 0.0)) return say(m, fmi2Discard, "logStatusDiscard", "jacket temperature Tj is not positive:", Tj);
  return fmi2OK;
}

static void rhs(const Model* m, const double* x, double Tj, double* dx) {
  const double* p = m->r;
  const double q = p[VR_F] / p[VR_V], beta = p[VR_DH] / (p[VR_RHO] * p[VR_CP]);
  const double gamma = p[VR_UA] / (p[VR_V] * p[VR_RHO] * p[VR_CP]);
  const double r = p[VR_K0] * exp(-p[VR_E] / (p[VR_R] * x[1])) * x[0] * x[0];
  dx[0] = q * (p[VR_CA_IN] - x[0]) - 2.0 * r;
  dx[1] = q * (p[VR_T_IN] - x[1]) + 2.0 * beta * r - gamma * (x[1] - Tj);
}

/* The steady-state temperature at concentration cA0 (mass balance solved for k(T)), as
 * CstrSteadyStateAtConcentration computes it. */
static fmi2Status steady_temperature(Model* m, double* T) {
  const double* p = m->r;
  const double cA = p[VR_CA0];
  if (!(cA > 0.0 && cA < p[VR_CA_IN]))
    return say(m, fmi2Error, "logStatusError", "steady_start needs 0 < cA0 < cA_in; cA0 =", cA);
  const double q = p[VR_F] / p[VR_V];
  const double k = q * (p[VR_CA_IN] - cA) / (2.0 * cA * cA);
  if (k >= p[VR_K0]) return say(m, fmi2Error, "logStatusError", "no finite temperature is steady at cA0 =", cA);
  *T = p[VR_E] / (p[VR_R] * log(p[VR_K0] / k));
  return fmi2OK;
}

#define EXPORT __attribute__((visibility("default")))

EXPORT const char* fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char* fmi2GetVersion(void) { return "2.0"; }

EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                                     const fmi2CallbackFunctions* cb, fmi2Boolean visible, fmi2Boolean logging) {
  (void)type; (void)resources; (void)visible; (void)logging;
  if (!cb || !cb->logger) return NULL;
  if (!guid || strcmp(guid, GUID) != 0) {
    cb->logger(cb->componentEnvironment, name, fmi2Error, "logStatusError", "wrong GUID %s, expected %s",
               guid ? guid : "(null)", GUID);
    return NULL;
  }
  Model* m = (Model*)calloc(1, sizeof(Model));
  if (!m) return NULL;
  m->cb = *cb;
  strncpy(m->name, name ? name : "", sizeof m->name - 1);
  set_defaults(m);
  return m;
}

EXPORT void fmi2FreeInstance(fmi2Component c) { free(c); }
EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
  (void)c; (void)on; (void)n; (void)cats; return fmi2OK;
}
EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol, fmi2Real start,
                                      fmi2Boolean stop_defined, fmi2Real stop) {
  (void)tol_defined; (void)tol; (void)stop_defined; (void)stop;
  ((Model*)c)->time = start;
  return fmi2OK;
}
EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
  Model* m = (Model*)c;
  if (!(m->r[VR_RK4_STEP] > 0.0)) return say(m, fmi2Error, "logStatusError", "rk4_step must be > 0; it is", m->r[VR_RK4_STEP]);
  m->x[0] = m->r[VR_CA0];
  m->x[1] = m->r[VR_T0];
  return m->steady_start ? steady_temperature(m, &m->x[1]) : fmi2OK;
}
EXPORT fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }
EXPORT fmi2Status fmi2Reset(fmi2Component c) { set_defaults((Model*)c); return fmi2OK; }

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
  Model* m = (Model*)c;
  double dx[2] = {0.0, 0.0};
  for (size_t i = 0; i < n; ++i)  /* the right-hand side only when a derivative is asked for */
    if (vr[i] == VR_DER_CA || vr[i] == VR_DER_T) {
      rhs(m, m->x, m->r[VR_TJ], dx);
      break;
    }
  for (size_t i = 0; i < n; ++i) {
    switch (vr[i]) {
      case VR_TIME: v[i] = m->time; break;
      case VR_CA: v[i] = m->x[0]; break;
      case VR_T: v[i] = m->x[1]; break;
      case VR_DER_CA: v[i] = dx[0]; break;
      case VR_DER_T: v[i] = dx[1]; break;
      default:
        if (vr[i] >= VR_COUNT_REAL) return say(m, fmi2Error, "logStatusError", "no Real variable has value reference", vr[i]);
        v[i] = m->r[vr[i]];
    }
  }
  return fmi2OK;
}
EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
  Model* m = (Model*)c;
  for (size_t i = 0; i < n; ++i) {
    if (vr[i] < VR_TJ || vr[i] >= VR_COUNT_REAL) return say(m, fmi2Error, "logStatusError", "cannot set the Real variable with value reference", vr[i]);
    m->r[vr[i]] = v[i];
  }
  return fmi2OK;
}
EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
  (void)vr; (void)v;
  return n == 0 ? fmi2OK : say((Model*)c, fmi2Error, "logStatusError", "no Integer variables; asked for", (double)n);
}
EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
  (void)vr; (void)v;
  return n == 0 ? fmi2OK : say((Model*)c, fmi2Error, "logStatusError", "no Integer variables; asked for", (double)n);
}
EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
  Model* m = (Model*)c;
  for (size_t i = 0; i < n; ++i) {
    if (vr[i] != VR_STEADY_START) return say(m, fmi2Error, "logStatusError", "no Boolean variable has value reference", vr[i]);
    v[i] = m->steady_start ? fmi2True : fmi2False;
  }
  return fmi2OK;
}
EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
  Model* m = (Model*)c;
  for (size_t i = 0; i < n; ++i) {
    if (vr[i] != VR_STEADY_START) return say(m, fmi2Error, "logStatusError", "no Boolean variable has value reference", vr[i]);
    m->steady_start = v[i] != fmi2False;
  }
  return fmi2OK;
}
EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
  (void)vr; (void)v;
  return n == 0 ? fmi2OK : say((Model*)c, fmi2Error, "logStatusError", "no String variables; asked for", (double)n);
}
EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
  (void)vr; (void)v;
  return n == 0 ? fmi2OK : say((Model*)c, fmi2Error, "logStatusError", "no String variables; asked for", (double)n);
}

/* Model exchange: no events, so event mode has nothing to do. */
EXPORT fmi2Status fmi2EnterEventMode(fmi2Component c) { (void)c; return fmi2OK; }
EXPORT fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo* e) {
  (void)c;
  memset(e, 0, sizeof *e);
  return fmi2OK;
}
EXPORT fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { (void)c; return fmi2OK; }
EXPORT fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean no_set, fmi2Boolean* event,
                                              fmi2Boolean* stop) {
  (void)c; (void)no_set;
  *event = fmi2False;
  *stop = fmi2False;
  return fmi2OK;
}
EXPORT fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) {
  ((Model*)c)->time = t;
  return fmi2OK;
}
EXPORT fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n) {
  Model* m = (Model*)c;
  if (n != 2) return say(m, fmi2Error, "logStatusError", "two states; given", (double)n);
  m->x[0] = x[0];
  m->x[1] = x[1];
  return fmi2OK;
}
EXPORT fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
  Model* m = (Model*)c;
  if (n != 2) return say(m, fmi2Error, "logStatusError", "two states; asked for", (double)n);
  x[0] = m->x[0];
  x[1] = m->x[1];
  return fmi2OK;
}
EXPORT fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t n) {
  Model* m = (Model*)c;
  if (n != 2) return say(m, fmi2Error, "logStatusError", "two states; asked for", (double)n);
  const fmi2Status s = check_domain(m, m->x, m->r[VR_TJ]);
  if (s != fmi2OK) return s;
  rhs(m, m->x, m->r[VR_TJ], dx);
  return fmi2OK;
}
EXPORT fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t n) {
  (void)z;
  return n == 0 ? fmi2OK : say((Model*)c, fmi2Error, "logStatusError", "no event indicators; asked for", (double)n);
}
EXPORT fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
  Model* m = (Model*)c;
  if (n != 2) return say(m, fmi2Error, "logStatusError", "two states; asked for", (double)n);
  x[0] = 1.0;
  x[1] = 300.0;
  return fmi2OK;
}

/* Co-simulation: classical RK4, Tj held, every stage checked against the domain. */
static fmi2Status rk4_step(Model* m, double h) {
  const double Tj = m->r[VR_TJ];
  double k1[2], k2[2], k3[2], k4[2], y[2];
  fmi2Status s;
  if ((s = check_domain(m, m->x, Tj)) != fmi2OK) return s;
  rhs(m, m->x, Tj, k1);
  for (int i = 0; i < 2; ++i) y[i] = m->x[i] + 0.5 * h * k1[i];
  if ((s = check_domain(m, y, Tj)) != fmi2OK) return s;
  rhs(m, y, Tj, k2);
  for (int i = 0; i < 2; ++i) y[i] = m->x[i] + 0.5 * h * k2[i];
  if ((s = check_domain(m, y, Tj)) != fmi2OK) return s;
  rhs(m, y, Tj, k3);
  for (int i = 0; i < 2; ++i) y[i] = m->x[i] + h * k3[i];
  if ((s = check_domain(m, y, Tj)) != fmi2OK) return s;
  rhs(m, y, Tj, k4);
  for (int i = 0; i < 2; ++i) m->x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  return fmi2OK;
}

EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_set) {
  Model* m = (Model*)c;
  (void)no_set;
  m->time = t;
  if (!(h > 0.0)) return say(m, fmi2Error, "logStatusError", "a communication step must be > 0; it is", h);
  const double steps = ceil(h / m->r[VR_RK4_STEP] - 1e-9);
  const int n = steps < 1.0 ? 1 : (int)steps;
  const double x_before[2] = {m->x[0], m->x[1]};
  for (int i = 0; i < n; ++i) {
    const fmi2Status s = rk4_step(m, h / n);
    if (s != fmi2OK) {
      m->x[0] = x_before[0];  /* a discarded step leaves the state as it was */
      m->x[1] = x_before[1];
      return s;
    }
  }
  m->time = t + h;
  return fmi2OK;
}
