/* cicada/optimizer.h — ask/tell optimizers.
 *
 * Revision log
 *   1.0  first stable table.
 *   1.1  appended `save_state` and `load_state` (checkpoint and resume), both optional.
 *        A host finds them by struct_size (CICADA_HAS_FIELD) and a non-NULL pointer, never by
 *        the ABI number, which stays at abi.h's.
 *
 * The host asks for a batch of candidates, evaluates them however it likes (threads, later MPI)
 * and tells the fitnesses back, matched by id. An optimizer never calls the objective. Fitness is
 * minimised.
 *
 * Lifecycle: create -> CREATED --configure--> CONFIGURED --init--> RUNNING (ask/tell/recommend)
 *            --reset--> CONFIGURED. destroy in every state. Errors as for blocks (block.h): ERROR
 *            leaves the instance unusable until reset, except a refused configure, which leaves
 *            it CREATED; reset of an instance never configured returns it to CREATED.
 *
 * The descriptor may declare "sequential_only": true (ask returns one candidate and expects its
 * tell before the next ask) and "max_batch": N.
 */
#ifndef CICADA_OPTIMIZER_H
#define CICADA_OPTIMIZER_H

#include "cicada/abi.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct cicada_optimizer_s* cicada_optimizer;

/* [problem] The search space, owned by the host, valid during init(). */
typedef struct cicada_problem {
  uint32_t struct_size;
  uint32_t abi_version;
  int32_t dim;
  int32_t n_groups;          /* group ids are 0 .. n_groups-1 */
  const double* lower;       /* dim values */
  const double* upper;       /* dim values */
  const int32_t* is_integer; /* dim flags: the optimizer must only propose whole numbers there;
                              * NULL = all continuous */
  const int32_t* group_id;   /* dim ids, the groups the plugins declared (CPSO: one swarm each);
                              * NULL = all in group 0 */
  uint64_t seed;             /* all randomness derives from it */
  int64_t max_evaluations;   /* budget set by the task; 0 = the optimizer's own stopping rules */
} cicada_problem;
/* [problem] */

/* [eval-status] What became of one candidate. */
enum {
  CICADA_EVAL_COMPLETE = 0,
  CICADA_EVAL_DIVERGED = 1, /* the simulation diverged; f holds the penalised fitness */
  CICADA_EVAL_FAILED = 2,   /* no fitness (f is NaN); treat as worst */
  CICADA_EVAL_MAX_ = 0x7FFFFFFF
};
/* [eval-status] */

/* [optimizer-api] */
typedef struct cicada_optimizer_api {
  uint32_t struct_size;
  uint32_t abi_version;
  const char* name;
  cicada_kind kind; /* CICADA_KIND_OPTIMIZER */
  int32_t reserved0;
  const char* (*describe)(void);
  cicada_status (*create)(const cicada_host_info* host, void* log_ctx, cicada_optimizer* out);
  void (*destroy)(cicada_optimizer o);
  const char* (*last_error)(cicada_optimizer o);
  /* CREATED -> CONFIGURED; a JSON object with every declared parameter. */
  cicada_status (*configure)(cicada_optimizer o, const char* params_json);
  /* CONFIGURED -> RUNNING. lower and upper must not be NULL: ERROR with last_error. */
  cicada_status (*init)(cicada_optimizer o, const cicada_problem* problem);
  /* RUNNING. Writes up to max_n candidates (row-major, dim values each) into x and their ids
   * into ids; *n_out = how many. *n_out = 0 means: wait for outstanding tells, or done. */
  cicada_status (*ask)(cicada_optimizer o, int32_t max_n, double* x, int64_t* ids,
                       int32_t* n_out);
  /* RUNNING. Fitnesses of asked candidates, in any order and batching. An id that was never
   * asked, or is told twice, returns ERROR. An eval_status value this optimizer does not know
   * (added in a later ABI) counts as FAILED. eval_status may be NULL: all COMPLETE. */
  cicada_status (*tell)(cicada_optimizer o, int32_t n, const int64_t* ids, const double* f,
                        const int32_t* eval_status);
  /* RUNNING. 1 when the optimizer's stopping rule has fired, else 0. */
  int32_t (*is_done)(cicada_optimizer o);
  /* RUNNING. The best point so far (dim values) and its fitness. */
  cicada_status (*recommend)(cicada_optimizer o, double* x, double* f);
  /* RUNNING. Optimizer-specific JSON (per-generation history, per-swarm bests, ...);
   * valid until the next call on the handle. */
  const char* (*report)(cicada_optimizer o);
  /* RUNNING, CONFIGURED or after an ERROR -> CONFIGURED, keeping parameters (to CREATED when no
   * configure has succeeded). OK clears last_error, as for blocks. */
  cicada_status (*reset)(cicada_optimizer o);

  /* [optimizer-state] 1.1, optional: NULL (or beyond struct_size) = the optimizer cannot save its
   * state, and a host that resumes a killed run starts it again.
   *
   * save_state: RUNNING. Writes the whole run state (population, bests, counters, the random
   * generators' state, the ask/tell bookkeeping) into buf, which the caller owns, as cap bytes,
   * and sets *len to the state's size. buf may be NULL when cap is 0: a size query. The bytes are
   * opaque to the host and only mean something to the same optimizer version, configured with
   * the same parameters, initialised on the same problem. Saving changes nothing.
   *   OK       written (or, for a size query, *len set);
   *   DISCARD  nothing written, state unchanged: *len > cap (retry with a buffer of *len bytes),
   *            or candidates are outstanding (*len = 0, last_error says so; tell them first);
   *   ERROR    the state could not be produced (the instance is unusable until reset).
   *
   * load_state: RUNNING, normally right after init, with the parameters and problem of the run
   * that saved it. Replaces the whole run state with len bytes from buf (read during the call
   * only); candidates asked before it are forgotten. Afterwards ask, tell, recommend and report
   * behave bit for bit as the saved instance would have.
   *   OK       loaded;
   *   ERROR    the bytes are not a state this optimizer saved for this problem (another
   *            version, parameters or dimension, or damaged): unusable until reset. */
  cicada_status (*save_state)(cicada_optimizer o, uint8_t* buf, int64_t cap, int64_t* len);
  cicada_status (*load_state)(cicada_optimizer o, const uint8_t* buf, int64_t len);
  /* [optimizer-state] */
} cicada_optimizer_api;
/* [optimizer-api] */

#ifdef __cplusplus
}
#endif
#endif /* CICADA_OPTIMIZER_H */
