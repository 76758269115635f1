/* A C99 plugin with one broken table or descriptor, the fault chosen at build time by
 * BAD_DESCRIPTOR (tests/plugins/CMakeLists.txt builds one library per fault). The loader must
 * skip each with a one-line warning naming the file and the fault (test_descriptor_faults.cpp). */
#include <cicada/block.h>

#ifndef BAD_DESCRIPTOR
#error "build with -DBAD_DESCRIPTOR=<fault number>"
#endif

/* Macros, not an enum: the preprocessor compares them. */
#define NULL_BLOCK_LIST 1       /* n_blocks = 1, blocks = NULL */
#define NULL_TABLE 2            /* blocks[0] = NULL */
#define EMPTY_TYPE_NAME 3       /* the table's name is "" */
#define EMPTY_PARAMETER_NAME 4  /* a parameter named "" */
#define DUPLICATE_PARAMETER 5   /* two parameters named "k" */
#define DUPLICATE_PORT 6        /* two outputs named "y" */
#define DEFAULT_OUT_OF_BOUNDS 7 /* default 5 in [0, 1] */
#define MIN_ABOVE_MAX 8         /* min 2, max 1 */
#define NEWER_ABI_MINOR 9       /* chooses a minor the host does not speak */
#define NULL_DESCRIPTOR 10      /* describe() returns NULL */
#define MALFORMED_DESCRIPTOR 11 /* describe() returns text that is not JSON */
#define NULL_ENTRY_POINT 12     /* create = NULL */
#define NEGATIVE_COUNT 13       /* n_blocks = -1 */
#define SHAPE_WITHOUT_ENTRY 14  /* "shape": "configured" in a table without configured_descriptor */
#define UNKNOWN_SHAPE 15        /* "shape": "dynamic" */
#define ELEMENTS_MISMATCH 16    /* 2 element names for an output of 3 elements */

#define FAULT BAD_DESCRIPTOR

/* Each fault leaves some of the pieces below unused. */
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wunused-const-variable"

static const char* Describe(void) {
#if FAULT == EMPTY_PARAMETER_NAME
  return "{\"kind\":\"plant\",\"name\":\"broken\",\"parameters\":[{\"name\":\"\",\"default\":1}]}";
#elif FAULT == DUPLICATE_PARAMETER
  return "{\"kind\":\"plant\",\"name\":\"broken\",\"parameters\":[{\"name\":\"k\",\"default\":1},"
         "{\"name\":\"k\",\"default\":2}]}";
#elif FAULT == DUPLICATE_PORT
  return "{\"kind\":\"plant\",\"name\":\"broken\",\"outputs\":[{\"name\":\"y\"},{\"name\":\"y\"}]}";
#elif FAULT == DEFAULT_OUT_OF_BOUNDS
  return "{\"kind\":\"plant\",\"name\":\"broken\",\"parameters\":[{\"name\":\"k\",\"default\":5,\"min\":0,\"max\":1}]}";
#elif FAULT == MIN_ABOVE_MAX
  return "{\"kind\":\"plant\",\"name\":\"broken\",\"parameters\":[{\"name\":\"k\",\"default\":1.5,\"min\":2,\"max\":1}]}";
#elif FAULT == NULL_DESCRIPTOR
  return 0;
#elif FAULT == MALFORMED_DESCRIPTOR
  return "{\"kind\":\"plant\",";
#elif FAULT == SHAPE_WITHOUT_ENTRY
  return "{\"kind\":\"plant\",\"name\":\"broken\",\"shape\":\"configured\",\"opens\":[\".x\"]}";
#elif FAULT == UNKNOWN_SHAPE
  return "{\"kind\":\"plant\",\"name\":\"broken\",\"shape\":\"dynamic\"}";
#elif FAULT == ELEMENTS_MISMATCH
  return "{\"kind\":\"plant\",\"name\":\"broken\",\"outputs\":[{\"name\":\"y\",\"size\":3,\"elements\":[\"a\",\"b\"]}]}";
#else
  return "{\"kind\":\"plant\",\"name\":\"broken\",\"outputs\":[{\"name\":\"y\"}]}";
#endif
}

static cicada_status Create(const cicada_host_info* h, void* ctx, cicada_block* out) {
  (void)h, (void)ctx;
  *out = 0;
  return CICADA_ERROR;
}
static void Destroy(cicada_block b) { (void)b; }
static const char* LastError(cicada_block b) { (void)b; return "broken on purpose"; }
static cicada_status Configure(cicada_block b, const char* p) { (void)b, (void)p; return CICADA_ERROR; }
static cicada_status SetParameters(cicada_block b, int32_t n, const int32_t* i, const double* v) {
  (void)b, (void)n, (void)i, (void)v;
  return CICADA_ERROR;
}
static cicada_status Init(cicada_block b, double t, double* x, int32_t n) { (void)b, (void)t, (void)x, (void)n; return CICADA_ERROR; }
static cicada_status Output(cicada_block b, double t, const double* x, int32_t nx, const double* u, int32_t nu,
                            double* y, int32_t ny) {
  (void)b, (void)t, (void)x, (void)nx, (void)u, (void)nu, (void)y, (void)ny;
  return CICADA_ERROR;
}
static cicada_status Derivatives(cicada_block b, double t, const double* x, int32_t nx, const double* u, int32_t nu,
                                 double* d) {
  (void)b, (void)t, (void)x, (void)nx, (void)u, (void)nu, (void)d;
  return CICADA_ERROR;
}
static cicada_status Update(cicada_block b, double t, const double* u, int32_t nu) { (void)b, (void)t, (void)u, (void)nu; return CICADA_ERROR; }
static cicada_status Reset(cicada_block b) { (void)b; return CICADA_ERROR; }

static const cicada_block_api kBlock = {
    .struct_size = offsetof(cicada_block_api, reset) + sizeof(void*), /* a 1.0 table */
    .abi_version = CICADA_ABI_VERSION,
#if FAULT == EMPTY_TYPE_NAME
    .name = "",
#else
    .name = "broken",
#endif
    .kind = CICADA_KIND_PLANT,
    .describe = &Describe,
#if FAULT != NULL_ENTRY_POINT
    .create = &Create,
#endif
    .destroy = &Destroy,
    .last_error = &LastError,
    .configure = &Configure,
    .set_parameters = &SetParameters,
    .init = &Init,
    .output = &Output,
    .derivatives = &Derivatives,
    .update = &Update,
    .reset = &Reset};

static const cicada_block_api* const kBlocks[] = {
#if FAULT == NULL_TABLE
    0
#else
    &kBlock
#endif
};

CICADA_EXPORT cicada_status cicada_plugin_entry(const cicada_host_info* host, cicada_plugin_info* info) {
  (void)host;
#if FAULT == NEWER_ABI_MINOR
  info->abi_version = CICADA_ABI_VERSION + 1u;
#else
  info->abi_version = CICADA_ABI_VERSION;
#endif
  info->plugin_name = "bad_descriptor";
#if FAULT == NEGATIVE_COUNT
  info->n_blocks = -1;
#else
  info->n_blocks = 1;
#endif
  info->n_optimizers = 0;
#if FAULT == NULL_BLOCK_LIST
  info->blocks = 0;
#else
  info->blocks = kBlocks;
#endif
  return CICADA_OK;
}
