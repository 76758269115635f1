/* A test FMU, FMI 2.0, model exchange and co-simulation: the first-order system
 *   x' = -k x + u,  y = x,  x(0) = x0
 * with a state event: when x falls to x_low (> 0), x is reset to x0 and `resets` counts it.
 * `fail_at`: a step that reaches this time returns fmi2Error with a log message, so an importer's
 * error path can be tested. Co-simulation steps exactly (u held over the step), so the result is
 * the analytic one; a reset in co-simulation happens at the end of the step that crosses x_low.
 * Built twice by tests/fmus/CMakeLists.txt: once whole, once without fmi2DoStep. */
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "cicada/fmi/fmi2_functions.h"

#define GUID "{c1cada00-f1a5-4f0e-8d2b-000000000001}"
enum { VR_TIME, VR_Y, VR_DER_Y, VR_U, VR_K, VR_X0, VR_X_LOW, VR_RESETS, VR_FAIL_AT };

typedef struct {
  fmi2CallbackFunctions cb;
  char name[64];
  double time, x, u, k, x0, x_low, fail_at;
  int resets;
} Model;

static void set_defaults(Model* m) {
  m->time = 0; m->u = 0; m->k = 1; m->x0 = 1; m->x_low = 0; m->fail_at = 1e300; m->resets = 0;
  m->x = m->x0;
}

static fmi2Status fail(Model* m, const char* message) {
  m->cb.logger(m->cb.componentEnvironment, m->name, fmi2Error, "logStatusError", "%s (t = %g)", message, m->time);
  return fmi2Error;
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
  m->x = m->x0;
  return m->k < 0 ? fail(m, "k must not be negative") : fmi2OK;
}
EXPORT fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }
EXPORT fmi2Status fmi2Reset(fmi2Component c) { set_defaults((Model*)c); return fmi2OK; }

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
  Model* m = (Model*)c;
  for (size_t i = 0; i < n; ++i) {
    switch (vr[i]) {
      case VR_TIME: v[i] = m->time; break;
      case VR_Y: v[i] = m->x; break;
      case VR_DER_Y: v[i] = -m->k * m->x + m->u; break;
      case VR_U: v[i] = m->u; break;
      case VR_K: v[i] = m->k; break;
      case VR_X0: v[i] = m->x0; break;
      case VR_X_LOW: v[i] = m->x_low; break;
      case VR_FAIL_AT: v[i] = m->fail_at; break;
      default: return fail(m, "no Real variable with this value reference");
    }
  }
  return fmi2OK;
}
EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
  Model* m = (Model*)c;
  for (size_t i = 0; i < n; ++i) {
    switch (vr[i]) {
      case VR_U: m->u = v[i]; break;
      case VR_K: m->k = v[i]; break;
      case VR_X0: m->x0 = v[i]; break;
      case VR_X_LOW: m->x_low = v[i]; break;
      case VR_FAIL_AT: m->fail_at = v[i]; break;
      default: return fail(m, "this Real variable cannot be set");
    }
  }
  return fmi2OK;
}
EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
  Model* m = (Model*)c;
  for (size_t i = 0; i < n; ++i) {
    if (vr[i] != VR_RESETS) return fail(m, "no Integer variable with this value reference");
    v[i] = m->resets;
  }
  return fmi2OK;
}
EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
  (void)vr; (void)v;
  return n == 0 ? fmi2OK : fail((Model*)c, "no Integer variable can be set");
}
EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
  (void)vr; (void)v;
  return n == 0 ? fmi2OK : fail((Model*)c, "no Boolean variables");
}
EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
  (void)vr; (void)v;
  return n == 0 ? fmi2OK : fail((Model*)c, "no Boolean variables");
}
EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
  (void)vr; (void)v;
  return n == 0 ? fmi2OK : fail((Model*)c, "no String variables");
}
EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
  (void)vr; (void)v;
  return n == 0 ? fmi2OK : fail((Model*)c, "no String variables");
}

/* Model exchange. */
EXPORT fmi2Status fmi2EnterEventMode(fmi2Component c) { (void)c; return fmi2OK; }
EXPORT fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo* e) {
  Model* m = (Model*)c;
  memset(e, 0, sizeof *e);
  if (m->x_low > 0 && m->x <= m->x_low) {
    m->x = m->x0;
    ++m->resets;
    e->valuesOfContinuousStatesChanged = fmi2True;
  }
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
  Model* m = (Model*)c;
  m->time = t;
  return t >= m->fail_at ? fail(m, "the test asked me to fail here") : fmi2OK;
}
EXPORT fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n) {
  if (n != 1) return fail((Model*)c, "one state");
  ((Model*)c)->x = x[0];
  return fmi2OK;
}
EXPORT fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
  if (n != 1) return fail((Model*)c, "one state");
  x[0] = ((Model*)c)->x;
  return fmi2OK;
}
EXPORT fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t n) {
  Model* m = (Model*)c;
  if (n != 1) return fail(m, "one state");
  dx[0] = -m->k * m->x + m->u;
  return fmi2OK;
}
EXPORT fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t n) {
  Model* m = (Model*)c;
  if (n != 1) return fail(m, "one event indicator");
  z[0] = m->x - m->x_low;
  return fmi2OK;
}
EXPORT fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
  if (n != 1) return fail((Model*)c, "one state");
  x[0] = 1.0;
  return fmi2OK;
}

/* Co-simulation. */
#ifndef FIRST_ORDER_WITHOUT_DO_STEP
EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_set) {
  Model* m = (Model*)c;
  (void)no_set;
  m->time = t;
  if (t + h >= m->fail_at) return fail(m, "the test asked me to fail here");
  const double steady = m->k > 0 ? m->u / m->k : 0.0;
  m->x = m->k > 0 ? steady + (m->x - steady) * exp(-m->k * h) : m->x + h * m->u;
  m->time = t + h;
  if (m->x_low > 0 && m->x <= m->x_low) {
    m->x = m->x0;
    ++m->resets;
  }
  return fmi2OK;
}
#endif
