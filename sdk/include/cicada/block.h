/* cicada/block.h — dynamic blocks: plants, models, controllers, trajectories, objectives.
 *
 * Revision log
 *   1.0  first stable table.
 *   1.1  appended `step` (output and update in one call) and `tunable_groups`, both optional.
 *        set_parameters indexes tunable slots (a vector parameter has one per element).
 *   1.2  appended `advance` (update, then the output of the next sample hit), optional.
 *   1.3  appended `jacobian_pattern` (sparsity of d(xdot)/dx in compressed columns), optional.
 *   1.4  appended the model-service entries `model_sizes`, `predict`, `jacobian`, `learn`,
 *        `model_size` (blocks of kind MODEL) and `bind_models` (blocks that declare model slots),
 *        all optional; see cicada/model.h.
 *   1.5  appended `configured_descriptor` (a descriptor decided by configure, for components
 *        whose shape comes from a file such as an FMU), optional.
 *   1.6  appended events (FMI model exchange's state, time and step events): `event_sizes`,
 *        `event_indicators`, `event`, `time_event`, `completed_step`, all optional; a table
 *        without them (1.5 and older) has no events.
 *
 * A block has input ports, output ports, an optional continuous state (integrated by the host),
 * optional discrete state (kept inside the instance) and parameters. Its JSON descriptor (see
 * docs/writing-a-plugin.md) gives the ports, sizes, parameters and sample time; the host reads it
 * before it creates anything.
 *
 * Buffers: u is every input port concatenated in declaration order, y every output port, x the
 * continuous state. All are owned by the caller, with their lengths passed alongside; a length
 * that differs from the configured size is refused with CICADA_ERROR.
 *
 * Lifecycle (a call in the wrong state returns CICADA_ERROR with "call order"):
 *
 *   create -> CREATED --configure--> CONFIGURED --init--> RUNNING --reset--> CONFIGURED
 *                                     ^ set_parameters          output/derivatives/update
 *   destroy is allowed in every state.
 *
 * Errors: a call that returns CICADA_ERROR leaves the instance unusable until reset, except
 * configure, whose refusal leaves it CREATED for another configure. reset of an instance that
 * was never configured (an ERROR from CREATED) returns it to CREATED.
 *
 * Threading: the table's functions may be called from any thread, but one instance is used by one
 * thread at a time. describe() is reentrant and creates no instance.
 */
#ifndef CICADA_BLOCK_H
#define CICADA_BLOCK_H

#include "cicada/abi.h"
#include "cicada/model.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cicada_block_s* cicada_block;

/* The kinds of an event (ABI 1.6), or-ed in `event`'s kind argument. */
enum { CICADA_EVENT_STATE = 1, CICADA_EVENT_TIME = 2, CICADA_EVENT_STEP = 4 };

/* [block-api] */
typedef struct cicada_block_api {
  uint32_t struct_size;
  uint32_t abi_version;
  const char* name; /* unique within its kind across loaded plugins, e.g. "narx" */
  cicada_kind kind;
  int32_t reserved0;

  /* Static JSON descriptor; lives as long as the library. */
  const char* (*describe)(void);

  /* Create an instance. `log_ctx` is passed back to host->log and names the component.
   * Returns OK and *out, or a failure with *out = NULL. */
  cicada_status (*create)(const cicada_host_info* host, void* log_ctx, cicada_block* out);
  void (*destroy)(cicada_block b);
  /* The message of the last failure or warning on this handle; never NULL. */
  const char* (*last_error)(cicada_block b);

  /* CREATED -> CONFIGURED. `params_json` is a JSON object of parameter values by name; the host
   * sends every declared parameter, defaults filled in and bounds checked. */
  cicada_status (*configure)(cicada_block b, const char* params_json);
  /* CONFIGURED only. Sets tunable parameters by slot: the descriptor's parameters in order, one
   * slot each, except a vector parameter ("size" in its descriptor entry), which takes one slot
   * per element. Without vector parameters a slot is the parameter's index. A real parameter
   * takes the value, an integer one the nearest whole number, a boolean one true unless 0. The
   * host sends only slots of parameters whose mutability is "tunable", within their bounds; the
   * C++ SDK refuses any other slot with ERROR (fixed, structural, online or string parameters
   * are configure's). The hot path for tuning: no strings. */
  cicada_status (*set_parameters)(cicada_block b, int32_t n, const int32_t* index,
                                  const double* value);
  /* CONFIGURED -> RUNNING. Writes the initial continuous state into x0 (nx values). Returns
   * DISCARD (staying CONFIGURED) when the parameters are infeasible together, e.g. tunable gains
   * that make a discretisation unstable: the host counts that run as diverged, not failed. */
  cicada_status (*init)(cicada_block b, double t0, double* x0, int32_t nx);
  /* RUNNING. y = g(t, x, u). Must not change the instance's state: the host may call it
   * several times per step (inside the integrator). u may hold garbage for inputs the block
   * declares without feedthrough. */
  cicada_status (*output)(cicada_block b, double t, const double* x, int32_t nx, const double* u,
                          int32_t nu, double* y, int32_t ny);
  /* RUNNING, continuous blocks. xdot = f(t, x, u). Return DISCARD when x is outside the model's
   * domain. */
  cicada_status (*derivatives)(cicada_block b, double t, const double* x, int32_t nx,
                               const double* u, int32_t nu, double* xdot);
  /* RUNNING, discrete blocks, at each sample hit after output(): advance the discrete state. */
  cicada_status (*update)(cicada_block b, double t, const double* u, int32_t nu);
  /* RUNNING, CONFIGURED or after an ERROR -> CONFIGURED, keeping parameters: reuse between
   * candidates, and the way out of ERROR (to CREATED when no configure has succeeded). */
  cicada_status (*reset)(cicada_block b);

  /* ---- 1.1: optional; check struct_size before use, may be NULL ---- */

  /* RUNNING, discrete blocks: output() then update() with the same u, in one call. The host uses
   * it for blocks whose every input is feedthrough (so u is already final when the output is
   * due), saving a call per sample on the hot path. Must behave exactly as the pair. */
  cicada_status (*step)(cicada_block b, double t, const double* u, int32_t nu, double* y,
                        int32_t ny);
  /* CONFIGURED or RUNNING. Groups of tunable elements that the configuration decides, as JSON
   * {"param": ["group", ...one per element]}, or NULL to keep the descriptor's groups. The host
   * asks once per experiment, on an instance it creates for the purpose. */
  const char* (*tunable_groups)(cicada_block b);

  /* ---- 1.2: optional; check struct_size before use, may be NULL ---- */

  /* RUNNING, discrete blocks: update() at t with u, then output() at the next sample hit t_next
   * into y, in one call. The host uses it for blocks that fire at every major step and none of
   * whose inputs is feedthrough (so the output at t_next depends only on the state this update
   * leaves), once every block has read this step's signals; the value is what output() at t_next
   * would give, and the zero-order hold and the order of a step are unchanged. Saves a call per
   * sample for plants such as a discrete NARX. Must behave exactly as the pair. A failure is
 * reported at t (the host cannot tell which half failed). */
  cicada_status (*advance)(cicada_block b, double t, const double* u, int32_t nu, double t_next,
                           double* y, int32_t ny);

  /* ---- 1.3: optional; check struct_size before use, may be NULL ---- */

  /* CONFIGURED or RUNNING, continuous blocks. The sparsity pattern of d(xdot)/dx at fixed t and
   * u, in compressed columns: *col_ptr gets nx + 1 offsets (col_ptr[0] = 0, non-decreasing) and
   * *row_idx col_ptr[nx] rows, each in [0, nx): column j may be non-zero only in rows
   * row_idx[col_ptr[j] .. col_ptr[j+1]). It must hold for every state, input, time and value of
   * set_parameters (a superset is fine; a missing entry makes the host's Jacobian wrong). The
   * arrays are the instance's, valid until its next jacobian_pattern, configure, reset or destroy.
   * Returns OK with both pointers NULL when the block has no pattern; ERROR with last_error when
   * it cannot give one. The host uses it for a sparse direct solver with a coloured
   * difference-quotient Jacobian, and refuses a malformed pattern naming the component. */
  cicada_status (*jacobian_pattern)(cicada_block b, int32_t nx, const int32_t** col_ptr,
                                    const int32_t** row_idx);

  /* ---- 1.4: optional; check struct_size before use, may be NULL (cicada/model.h) ---- */

  /* Model services (kind MODEL). CONFIGURED or RUNNING: the model's input and output widths, which
   * may come from its parameters or its model file. The host checks them against the caller's
   * slot at validation. A model with model_sizes must have predict. */
  cicada_status (*model_sizes)(cicada_block b, int32_t* n_inputs, int32_t* n_outputs);
  /* RUNNING. y = f(x) at n_points row-major points; n_x = n_points * n_inputs and
   * n_y = n_points * n_outputs. Must not change the model (it may run many times per sample), and
   * should not allocate. */
  cicada_status (*predict)(cicada_block b, int32_t n_points, const double* x, int32_t n_x, double* y,
                           int32_t n_y);
  /* RUNNING. Values as predict, and d y_j / d x_i at each point into dydx (row-major
   * n_outputs x n_inputs per point; n_j = n_points * n_outputs * n_inputs). NULL: no Jacobian. */
  cicada_status (*jacobian)(cicada_block b, int32_t n_points, const double* x, int32_t n_x, double* y,
                            int32_t n_y, double* dydx, int32_t n_j);
  /* RUNNING. Adapt to n_points measured samples, in order. NULL for offline models. */
  cicada_status (*learn)(cicada_block b, int32_t n_points, const double* x, int32_t n_x, const double* y,
                         int32_t n_y);
  /* RUNNING: the number of centres now (or another size the model reports), -1 for none. */
  int32_t (*model_size)(cicada_block b);

  /* Blocks that declare model slots ("models" in the descriptor). CONFIGURED, after configure and
   * before init: one ref per declared slot, each naming its slot (refs[i].slot). The host passes
   * them in declaration order, but match them by name: the C++ SDK does, in any order, and
   * refuses a count other than the slots' or a slot without a ref. The bindings survive reset.
   * Return ERROR with last_error to refuse (e.g. a model that cannot learn where the block
   * needs one that does). */
  cicada_status (*bind_models)(cicada_block b, int32_t n, const cicada_model_ref* refs);

  /* ---- 1.5: optional; check struct_size before use, may be NULL ---- */

  /* Blocks whose shape comes from their configuration: the static descriptor has
   * "shape": "configured" (an FMU, whose ports and parameters are in its modelDescription.xml).
   * CONFIGURED or RUNNING: this instance's descriptor, in describe()'s JSON form (kind, name,
   * inputs, outputs, parameters, states, sample_time, ...), as its configuration decided. It lists
   * every parameter of the static descriptor, declared as there, then those the configuration
   * adds. Valid until the next configure, reset or destroy of b; NULL with last_error on failure.
   *
   * The host's protocol: it creates a probe instance and configures it with the static
   * descriptor's parameters only (defaults filled in, checked), reads configured_descriptor, and
   * from then on treats that as the component's descriptor: the config's parameters are checked
   * against it, and every instance created to run is configured with all of its parameters. So
   * configure must accept both the static parameters alone and the full set, and the same static
   * parameters must always give the same shape. */
  const char* (*configured_descriptor)(cicada_block b);

  /* ---- 1.6: optional; check struct_size before use, may be NULL ---- */

  /* Events of continuous blocks, as in FMI model exchange. The host's integrator finds them and
   * calls `event` there; between events the state is smooth. A block without these has none, and
   * costs the host nothing.
   *
   * CONFIGURED or RUNNING: what this instance uses, as its configuration decided (an FMU's
   * numberOfEventIndicators), fixed from then on: *n_indicators event indicators (0: no state
   * events) and *uses, an or of CICADA_EVENT_TIME (it may ask for time events through time_event)
   * and CICADA_EVENT_STEP (it wants completed_step after every integrator step). All zero, or the
   * entry NULL: no events, and the host treats the block as a 1.5 one. */
  cicada_status (*event_sizes)(cicada_block b, int32_t* n_indicators, int32_t* uses);
  /* RUNNING. z = the nz event indicators at (t, x, u). A state event is where one changes sign:
   * from > 0 to <= 0, or from < 0 to >= 0. Must not change the instance's state (the host calls
   * it many times per step, inside the integrator's root finding). */
  cicada_status (*event_indicators)(cicada_block b, double t, const double* x, int32_t nx, const double* u,
                                    int32_t nu, double* z, int32_t nz);
  /* RUNNING, at an event at t with state x and inputs u (the held ones: the event does not make the
   * other blocks step). `kind` is an or of CICADA_EVENT_STATE (then roots[i] is +1 where indicator
   * i rose through 0, -1 where it fell, 0 elsewhere; nz entries), CICADA_EVENT_TIME (t is the time
   * the block asked for through time_event) and CICADA_EVENT_STEP (the block asked for one from
   * completed_step). The block updates its discrete state; it may overwrite x with a
   * reinitialised state, and then sets *states_changed = 1 (the host restarts its integrator
   * from there), else 0. Every block that has events is called at every event of the graph
   * (roots all 0 for those not its own), as FMI calls every FMU of a system. */
  cicada_status (*event)(cicada_block b, double t, double* x, int32_t nx, const double* u, int32_t nu,
                         int32_t kind, const int32_t* roots, int32_t nz, int32_t* states_changed);
  /* RUNNING: the time of the block's next time event, as init or the last event decided it, into
   * *t_next; +INFINITY for none. The host asks after init and after every event. */
  cicada_status (*time_event)(cicada_block b, double* t_next);
  /* RUNNING, when event_sizes said CICADA_EVENT_STEP: after every step the integrator completed (CVODE's and
   * ARKODE's internal steps, RK4's substeps), with the state and inputs there. *enter_event = 1
   * asks for a step event at t (FMI's completedIntegratorStep). */
  cicada_status (*completed_step)(cicada_block b, double t, const double* x, int32_t nx, const double* u,
                                  int32_t nu, int32_t* enter_event);
} cicada_block_api;
/* [block-api] */

#ifdef __cplusplus
}
#endif
#endif /* CICADA_BLOCK_H */
