/* cicada/abi.h — the plugin entry point, versions, statuses and component kinds.
 *
 * Revision log
 *   1.0  first stable ABI: entry negotiation, block and optimizer tables.
 *   1.1  cicada_block_api.step appended.
 *   1.2  cicada_block_api.advance appended.
 *   1.3  cicada_block_api.jacobian_pattern appended.
 *   1.4  model services: cicada_block_api.model_sizes, predict, jacobian, learn, model_size and
 *        bind_models appended; cicada_model_api and cicada_model_ref (cicada/model.h). A 1.3
 *        plugin still loads: its blocks just offer no model service and take no models.
 *   1.5  cicada_block_api.configured_descriptor appended: a descriptor decided by configure, for
 *        blocks whose static descriptor says "shape": "configured" (FMUs). A 1.4 plugin still
 *        loads: its blocks keep their static descriptors.
 *   1.6  events: cicada_block_api.event_sizes, event_indicators, event, time_event and
 *        completed_step appended (state, time and step events, FMI model exchange's). A 1.5
 *        plugin still loads: its blocks have no events.
 *
 * Rules every table and struct here follows (the headers are the spec):
 *   - Plain C99; nothing of C++ crosses. Fixed-width integers and double only.
 *   - Every struct starts with struct_size and abi_version. Fields are only ever appended;
 *     a field counts only if it ends within struct_size.
 *   - Enums are stored in int32_t and end at 0x7FFFFFFF.
 *   - Strings a plugin returns stay valid until the next call on the same handle (or, for
 *     descriptors and names, for as long as the library is loaded).
 */
#ifndef CICADA_ABI_H
#define CICADA_ABI_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* [abi-version] */
#define CICADA_ABI_MAJOR 1
#define CICADA_ABI_MINOR 6
#define CICADA_ABI_VERSION ((uint32_t)((CICADA_ABI_MAJOR << 16) | CICADA_ABI_MINOR))
#define CICADA_ABI_MAJOR_OF(v) ((uint32_t)(v) >> 16)
#define CICADA_ABI_MINOR_OF(v) ((uint32_t)(v) & 0xFFFFu)
/* [abi-version] */

/* [abi-choose] The version a plugin built against this header speaks to a host that accepts
 * [host_min, host_max]: the newest both sides speak, the older of host_max and CICADA_ABI_VERSION.
 * A plugin speaks every minor of its major up to its own, because tables only grow (an older host
 * reads the fields it knows and ignores the rest); it cannot speak a newer minor or another major.
 * Returns 0 (no version) when the choice is below host_min or of another major: the entry then
 * refuses with CICADA_FATAL. */
static inline uint32_t cicada_abi_choose(uint32_t host_min, uint32_t host_max) {
  const uint32_t v = host_max < CICADA_ABI_VERSION ? host_max : CICADA_ABI_VERSION;
  return (CICADA_ABI_MAJOR_OF(v) == CICADA_ABI_MAJOR && v >= host_min) ? v : 0u;
}
/* [abi-choose] */

/* Does the table or struct *p of type T hold field f (does f end within struct_size)? The rule
 * above, for readers of optional fields: CICADA_HAS_FIELD(api, cicada_block_api, advance). */
#define CICADA_HAS_FIELD(p, T, f) ((p)->struct_size >= offsetof(T, f) + sizeof((p)->f))

/* [status] Status codes, with the meanings of FMI. Failures are negative. */
typedef int32_t cicada_status;
enum {
  CICADA_OK = 0,
  CICADA_WARNING = 1,  /* done, but last_error() holds something worth logging */
  CICADA_DISCARD = -1, /* step rejected, state unchanged: retry smaller or mark the run diverged */
  CICADA_ERROR = -2,   /* this instance is unusable until reset; from configure: still CREATED,
                          to be configured again (there is nothing yet to reset to) */
  CICADA_FATAL = -3,   /* the whole plugin is unusable */
  CICADA_STATUS_MAX_ = 0x7FFFFFFF
};
/* [status] */

/* [kind] Component kinds. Values from 0x10000 up are reserved for out-of-tree families. */
typedef int32_t cicada_kind;
enum {
  CICADA_KIND_PLANT = 1,
  CICADA_KIND_MODEL = 2,
  CICADA_KIND_CONTROLLER = 3,
  CICADA_KIND_TRAJECTORY = 4,
  CICADA_KIND_OBJECTIVE = 5,
  CICADA_KIND_OPTIMIZER = 6,
  CICADA_KIND_USER_FIRST = 0x10000,
  CICADA_KIND_MAX_ = 0x7FFFFFFF
};
/* [kind] */

enum {
  CICADA_LOG_DEBUG = 0,
  CICADA_LOG_INFO = 1,
  CICADA_LOG_WARNING = 2,
  CICADA_LOG_ERROR = 3,
  CICADA_LOG_MAX_ = 0x7FFFFFFF
};

/* The host's logger. `ctx` is the pointer the host handed to create(); it names the component.
 * The logger never re-enters the plugin. `message` need only live for the call. */
typedef void (*cicada_log_fn)(void* ctx, int32_t level, const char* message);

/* [host-info] What the host tells the plugin. Owned by the host, valid while the library is loaded. */
typedef struct cicada_host_info {
  uint32_t struct_size;
  uint32_t abi_version;     /* the newest ABI the host speaks */
  uint32_t abi_min_version; /* the oldest ABI the host accepts */
  uint32_t reserved0;
  cicada_log_fn log;        /* may be NULL */
  const void* ext;          /* extension chain, NULL in 1.0 */
} cicada_host_info;
/* [host-info] */

struct cicada_block_api;
struct cicada_optimizer_api;

/* [plugin-info] What the plugin answers. The host allocates it, zeroes it and sets struct_size and
 * abi_version to its own; the plugin fills the fields that fit in struct_size and sets abi_version
 * to the version it chose. The tables it points to live as long as the library. */
typedef struct cicada_plugin_info {
  uint32_t struct_size;
  uint32_t abi_version;
  const char* plugin_name;
  int32_t n_blocks;
  int32_t n_optimizers;
  const struct cicada_block_api* const* blocks;
  const struct cicada_optimizer_api* const* optimizers;
  const char* message; /* why the plugin refused, when the entry returns a failure */
  const void* ext;
} cicada_plugin_info;
/* [plugin-info] */

/* [entry] The one exported symbol of a plugin library. Returns CICADA_OK with info->abi_version =
 * the version it chose in [host->abi_min_version, host->abi_version] (cicada_abi_choose), or
 * CICADA_FATAL with info->message set when no version in that range suits it, or when host does
 * not hold the 1.0 fields up to `log`. */
#define CICADA_PLUGIN_ENTRY_SYMBOL "cicada_plugin_entry"
typedef cicada_status (*cicada_plugin_entry_fn)(const cicada_host_info* host,
                                                cicada_plugin_info* info);
/* [entry] */

#if defined(_WIN32)
#define CICADA_EXPORT __declspec(dllexport)
#else
#define CICADA_EXPORT __attribute__((visibility("default")))
#endif

#ifdef __cplusplus
}
#endif
#endif /* CICADA_ABI_H */
