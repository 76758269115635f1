/* A test FMU, FMI 2.0, model exchange only: an event indicator that depends on an input alone.
 *   x' = 1 (a timer),  z = u - threshold,  outputs x and crossings.
 * The FMU remembers on which side of the threshold u was at the last event (or at
 * initialisation); in event mode, if u is now on the other side, it counts a crossing and resets
 * x to 0 (valuesOfContinuousStatesChanged). u held piecewise constant (a table, a discrete
 * controller) crosses only at a communication point, between two integrations: an importer sees
 * it only if it evaluates the indicators after setting the new input and enters event mode when
 * one changed sign, as the standard asks, which the integrator's root finding alone never does. */
#include <stdlib.h>
#include <string.h>

#include "cicada/fmi/fmi2_functions.h"

#define GUID "{c1cada00-1e7e-4f0e-8d2b-000000000003}"
enum { VR_TIME, VR_X, VR_DER_X, VR_U, VR_THRESHOLD, VR_CROSSINGS };

typedef struct {
  fmi2CallbackFunctions cb;
  char name[64];
  double time, x, u, threshold, crossings;
  int above; /* u > threshold at the last event or at initialisation */
} Model;

static void set_defaults(Model* m) {
  m->time = 0; m->x = 0; m->u = 0; m->threshold = 0.5; m->crossings = 0; m->above = 0;
}

static fmi2Status fail(Model* m, const char* message, double value) {
  m->cb.logger(m->cb.componentEnvironment, m->name, fmi2Error, "logStatusError", "%s %g", message, value);
  return fmi2Error;
}

#define EXPORT __attribute__((visibility("default")))

EXPORT const char* fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char* fmi2GetVersion(void) { return "2.0"; }

EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                                     const fmi2CallbackFunctions* cb, fmi2Boolean visible, fmi2Boolean logging) {
  (void)resources; (void)visible; (void)logging;
  if (!cb || !cb->logger || type != fmi2ModelExchange) return NULL;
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
  m->above = m->u > m->threshold;
  return fmi2OK;
}
EXPORT fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }
EXPORT fmi2Status fmi2Reset(fmi2Component c) { set_defaults((Model*)c); return fmi2OK; }

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
  Model* m = (Model*)c;
  for (size_t i = 0; i < n; ++i) {
    switch (vr[i]) {
      case VR_TIME: v[i] = m->time; break;
      case VR_X: v[i] = m->x; break;
      case VR_DER_X: v[i] = 1.0; break;
      case VR_U: v[i] = m->u; break;
      case VR_THRESHOLD: v[i] = m->threshold; break;
      case VR_CROSSINGS: v[i] = m->crossings; break;
      default: return fail(m, "no Real variable has value reference", vr[i]);
    }
  }
  return fmi2OK;
}
EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
  Model* m = (Model*)c;
  for (size_t i = 0; i < n; ++i) {
    if (vr[i] == VR_U) m->u = v[i];
    else if (vr[i] == VR_THRESHOLD) m->threshold = v[i];
    else return fail(m, "cannot set the Real variable with value reference", vr[i]);
  }
  return fmi2OK;
}
EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
  (void)vr; (void)v;
  return n == 0 ? fmi2OK : fail((Model*)c, "no Integer variables; asked for", (double)n);
}
EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
  (void)vr; (void)v;
  return n == 0 ? fmi2OK : fail((Model*)c, "no Integer variables; asked for", (double)n);
}
EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
  (void)vr; (void)v;
  return n == 0 ? fmi2OK : fail((Model*)c, "no Boolean variables; asked for", (double)n);
}
EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
  (void)vr; (void)v;
  return n == 0 ? fmi2OK : fail((Model*)c, "no Boolean variables; asked for", (double)n);
}
EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
  (void)vr; (void)v;
  return n == 0 ? fmi2OK : fail((Model*)c, "no String variables; asked for", (double)n);
}
EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
  (void)vr; (void)v;
  return n == 0 ? fmi2OK : fail((Model*)c, "no String variables; asked for", (double)n);
}

EXPORT fmi2Status fmi2EnterEventMode(fmi2Component c) { (void)c; return fmi2OK; }
/* The crossing, if u is on the other side of the threshold than at the last event. */
EXPORT fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo* e) {
  Model* m = (Model*)c;
  memset(e, 0, sizeof *e);
  const int above = m->u > m->threshold;
  if (above != m->above) {
    m->above = above;
    m->crossings += 1;
    m->x = 0;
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
  ((Model*)c)->time = t;
  return fmi2OK;
}
EXPORT fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n) {
  Model* m = (Model*)c;
  if (n != 1) return fail(m, "one state; given", (double)n);
  m->x = x[0];
  return fmi2OK;
}
EXPORT fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
  Model* m = (Model*)c;
  if (n != 1) return fail(m, "one state; asked for", (double)n);
  x[0] = m->x;
  return fmi2OK;
}
EXPORT fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t n) {
  Model* m = (Model*)c;
  if (n != 1) return fail(m, "one state; asked for", (double)n);
  dx[0] = 1.0;
  return fmi2OK;
}
EXPORT fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t n) {
  Model* m = (Model*)c;
  if (n != 1) return fail(m, "one event indicator; asked for", (double)n);
  z[0] = m->u - m->threshold;
  return fmi2OK;
}
EXPORT fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
  Model* m = (Model*)c;
  if (n != 1) return fail(m, "one state; asked for", (double)n);
  x[0] = 1.0;
  return fmi2OK;
}
