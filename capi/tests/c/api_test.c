/*
 * api_test.c: the C API of intent-capi, from C.
 *
 * Calls every exported function of both precisions (f32 intent_*, f64
 * intent64_*), drives every status of enum intent_status that a call can
 * return, and checks after every refused call that nothing changed: the
 * controller memories are byte-identical to a copy taken before the call
 * and every output struct still holds the sentinel pattern it was filled
 * with. The functional checks state their expected values.
 *
 * Build (see capi/tests/run):
 *   cargo build --release -p intent-capi --features f64
 *   gcc -std=c99 -Wall -Wextra -Wpedantic -Werror -DINTENT_F64 \
 *       -Icapi/include capi/tests/c/api_test.c \
 *       target/release/libintent_capi.a -lm -lpthread -ldl
 * Run: api_test GOLDEN_DIR   (the directory of golden_f32.bin and
 * golden_f64.bin, recorded by host-sim golden)
 *
 * Prints "N passed, 0 failed" last and exits 0, or lists each failure and
 * exits 1.
 */

#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef INTENT_F64
#define INTENT_F64 1
#endif
#include "intent.h"

/*
 * Under valgrind the padding inside a controller (and inside the structs
 * the library writes) is "undefined": the library copies whole Rust
 * values, whose padding bytes hold no value. The byte-for-byte "nothing
 * changed" comparisons compare such bytes too, which memcheck would report.
 * With API_TEST_MEMCHECK (capi/tests/run defines it when valgrind's
 * memcheck.h is installed) the comparisons run on copies marked defined;
 * the memory the library uses keeps its shadow state, so memcheck still
 * checks every read the library makes of it.
 */
#ifdef API_TEST_MEMCHECK
#include <valgrind/memcheck.h>
#define MARK_DEFINED(p, n) ((void)VALGRIND_MAKE_MEM_DEFINED((p), (n)))
#else
#define MARK_DEFINED(p, n) ((void)(p), (void)(n))
#endif

/* ------------------------------------------------------------ checking */

static unsigned long passed, failed;
static char context[256];

static void set_context(const char *fmt, ...)
{
    va_list ap;
    if (fmt == NULL) {
        context[0] = '\0';
        return;
    }
    va_start(ap, fmt);
    vsnprintf(context, sizeof context, fmt, ap);
    va_end(ap);
}

static void check(int ok, const char *fmt, ...)
{
    va_list ap;
    if (ok) {
        passed++;
        return;
    }
    failed++;
    printf("FAIL: ");
    va_start(ap, fmt);
    vprintf(fmt, ap);
    va_end(ap);
    if (context[0] != '\0') {
        printf("  [%s]", context);
    }
    printf("\n");
}

/*
 * The name of every status of the enum. The switch has no default: with
 * -Wall (-Wswitch) -Werror a status added to the header and not here is a
 * compile error, so this table is the enum, checked by the compiler.
 */
static const char *status_name(enum intent_status s)
{
    switch (s) {
#define S(x)                  \
    case INTENT_STATUS_##x:   \
        return #x;
        S(OK)
        S(NULL_POINTER)
        S(MISALIGNED)
        S(BUFFER_TOO_SMALL)
        S(NOT_INITIALISED)
        S(BAD_ENUM)
        S(NOT_A_LINK_ERROR)
        S(MODE_OUT_OF_RANGE)
        S(CONFIG_BAD_TIME_STEP)
        S(CONFIG_BAD_USER_LIMIT)
        S(CONFIG_BAD_ROTATION_LENGTH)
        S(CONFIG_INFERENCE_NON_FINITE)
        S(CONFIG_INFERENCE_NOT_POSITIVE)
        S(CONFIG_INFERENCE_OUT_OF_RANGE)
        S(CONFIG_SELECTION_NON_FINITE)
        S(CONFIG_SELECTION_BAD_SPEED)
        S(CONFIG_SELECTION_BAD_HORIZON)
        S(CONFIG_SELECTION_OUT_OF_RANGE)
        S(CONFIG_SELECTION_BAD_SAMPLING)
        S(CONFIG_BLEND_NON_FINITE)
        S(CONFIG_BLEND_BAD_RAMP)
        S(CONFIG_BLEND_NOT_POSITIVE)
        S(CONFIG_MODE_EMPTY_MODE)
        S(CONFIG_MODE_DIMENSION_OUT_OF_RANGE)
        S(CONFIG_MODE_BAD_DIMENSION_COUNT)
        S(CONFIG_MODE_NO_MODES)
        S(CONFIG_MODE_TOO_MANY_MODES)
        S(CONFIG_MODE_DOES_NOT_COVER)
        S(CONFIG_MODE_MODE_OUT_OF_RANGE)
        S(CONFIG_POSE_NON_FINITE)
        S(CONFIG_POSE_SPACE_MISMATCH)
        S(CONFIG_POSE_NO_GOALS)
        S(CONFIG_POSE_TOO_MANY_GOALS)
        S(CONFIG_POSE_OUT_OF_LIMITS)
        S(CONFIG_POSE_NOT_A_ROTATION)
        S(CONFIG_MODEL_NON_FINITE)
        S(CONFIG_MODEL_BAD_PARAMETER)
        S(CONFIG_DISTRIBUTION_EMPTY)
        S(CONFIG_DISTRIBUTION_TOO_MANY_GOALS)
        S(CONFIG_DISTRIBUTION_NON_FINITE)
        S(CONFIG_DISTRIBUTION_NEGATIVE)
        S(CONFIG_DISTRIBUTION_ZERO_MASS)
        S(CONFIG_MISMATCH)
        S(TICK_NON_FINITE_COMMAND)
        S(TICK_STATE_NON_FINITE)
        S(TICK_STATE_SPACE_MISMATCH)
        S(TICK_STATE_NO_GOALS)
        S(TICK_STATE_TOO_MANY_GOALS)
        S(TICK_STATE_OUT_OF_LIMITS)
        S(TICK_STATE_NOT_A_ROTATION)
        S(FRAME_DECODE)
        S(FRAME_CHECKSUM)
        S(FRAME_TOO_LARGE)
        S(LINK_NOT_STARTED)
#undef S
    }
    return NULL;
}

/*
 * Statuses no call of the C API can return, and why:
 *
 *  - TICK_STATE_NO_GOALS, TICK_STATE_TOO_MANY_GOALS: the core's PoseError
 *    has these variants for goal sets; a tick validates one state, never
 *    a goal set, so they exist only for the one-to-one mapping of
 *    TickError::State (the header says so).
 *  - CONFIG_MODEL_NON_FINITE, CONFIG_MODEL_BAD_PARAMETER: a kinematics
 *    model's parameters; a point robot has none and the MICO's are the
 *    library's own constants, so a C caller cannot pass a bad model.
 *  - FRAME_TOO_LARGE: a frame larger than its buffer. The C decode
 *    functions take a whole frame of any length; the encoders build each
 *    frame in an internal buffer sized for the largest message (an f64
 *    MICO start), so their FRAME_TOO_LARGE path cannot be reached, and a
 *    caller's short output buffer is BUFFER_TOO_SMALL.
 *  - LINK_NOT_STARTED: the board's control loop refusing a tick before a
 *    start; the C API has no loop. It (and each of the above) travels in
 *    a board ERROR frame, which test_link round-trips.
 */
static const enum intent_status not_producible[] = {
    INTENT_STATUS_TICK_STATE_NO_GOALS,   INTENT_STATUS_TICK_STATE_TOO_MANY_GOALS,
    INTENT_STATUS_CONFIG_MODEL_NON_FINITE, INTENT_STATUS_CONFIG_MODEL_BAD_PARAMETER,
    INTENT_STATUS_FRAME_TOO_LARGE,       INTENT_STATUS_LINK_NOT_STARTED,
};

/* The first call that returned each status (with the test's context). */
static char *seen_by[256];

/* Which precision's calls returned each status (context "f32 ..." or
 * "f64 ..."): each precision must reach every producible status. */
static unsigned char seen_prec[2][256];

static void note(enum intent_status st, const char *call)
{
    unsigned v = (unsigned)st;
    if (v >= 256) {
        check(0, "a call returned status %u, outside 0..255: %s", v, call);
        return;
    }
    if (strncmp(context, "f32", 3) == 0) {
        seen_prec[0][v] = 1;
    } else if (strncmp(context, "f64", 3) == 0) {
        seen_prec[1][v] = 1;
    }
    if (seen_by[v] == NULL) {
        size_t n = strlen(context) + strlen(call) + 4;
        seen_by[v] = (char *)malloc(n);
        if (seen_by[v] != NULL) {
            snprintf(seen_by[v], n, "%s%s%s", context, context[0] ? ": " : "", call);
        }
    }
}

/* ---------------------------------------------------------------- world */

/* Memory aligned for either controller, with room for a misaligned one. */
typedef union {
    unsigned char b[INTENT64_CONTROLLER_CAPACITY + 64];
    uint64_t align;
    double d;
} memory;

/*
 * Everything a call may write: the live controllers, a spare controller
 * memory, and every output. A refused call must leave all of it as it
 * was; REJECT snapshots the whole of W before the call and compares after.
 */
static struct {
    memory ctrl32;
    memory ctrl64;
    memory garbage;
    union {
        struct {
            struct intent_output out;
            struct intent_host_message host;
            struct intent_board_message board;
            struct intent_trace_message trace;
        } f32;
        uint64_t align;
    } o32;
    union {
        struct {
            struct intent64_output out;
            struct intent64_host_message host;
            struct intent64_board_message board;
            struct intent64_trace_message trace;
        } f64;
        uint64_t align;
    } o64;
    struct {
        uint8_t mode;
        size_t written;
        unsigned char enc[2048];
        union {
            unsigned char bytes[sizeof(struct intent64_trace_message) + 16];
            uint64_t align;
        } mis;
    } outs;
} W, SNAP, NOW;


/* Inputs at an odd address. */
static union {
    unsigned char b[sizeof(struct intent64_host_message) + 16];
    uint64_t align;
} MIS;

/* The first address at or after p that is 1 mod 8: misaligned for every
 * type wider than a byte. */
static void *misalign(void *p)
{
    unsigned char *c = (unsigned char *)p;
    while (((uintptr_t)c & 7u) != 1u) {
        c++;
    }
    return c;
}

/* Fills every output with a sentinel pattern, so an output left alone is
 * told from one written with the same bytes it held. */
static void fill_sentinel(void)
{
    memset(&W.o32, 0xA5, sizeof W.o32);
    memset(&W.o64, 0xA5, sizeof W.o64);
    memset(&W.outs, 0xA5, sizeof W.outs);
}

static void snapshot(void)
{
    memcpy(&SNAP, &W, sizeof W);
    MARK_DEFINED(&SNAP, sizeof SNAP);
}

static int same_bytes(const void *a, const void *b, size_t n)
{
    return memcmp(a, b, n) == 0;
}

static void check_unchanged(const char *call)
{
    int c32, c64, cg, o32, o64, mode, written, enc, mis;
    memcpy(&NOW, &W, sizeof W);
    MARK_DEFINED(&NOW, sizeof NOW);
    c32 = same_bytes(&SNAP.ctrl32, &NOW.ctrl32, sizeof W.ctrl32);
    c64 = same_bytes(&SNAP.ctrl64, &NOW.ctrl64, sizeof W.ctrl64);
    cg = same_bytes(&SNAP.garbage, &NOW.garbage, sizeof W.garbage);
    o32 = same_bytes(&SNAP.o32, &NOW.o32, sizeof W.o32);
    o64 = same_bytes(&SNAP.o64, &NOW.o64, sizeof W.o64);
    mode = SNAP.outs.mode == NOW.outs.mode;
    written = same_bytes(&SNAP.outs.written, &NOW.outs.written, sizeof W.outs.written);
    enc = same_bytes(SNAP.outs.enc, NOW.outs.enc, sizeof NOW.outs.enc);
    mis = same_bytes(&SNAP.outs.mis, &NOW.outs.mis, sizeof W.outs.mis);
    check(c32 && c64 && cg, "refused call changed controller memory (%s%s%s): %s",
          c32 ? "" : "f32 ", c64 ? "" : "f64 ", cg ? "" : "spare", call);
    check(o32 && o64 && mode && written && mis,
          "refused call wrote an output (%s%s%s%s%s): %s", o32 ? "" : "f32 structs ",
          o64 ? "" : "f64 structs ", mode ? "" : "mode ", written ? "" : "written ",
          mis ? "" : "misaligned struct ", call);
    /*
     * Regression check for a capi bug found by this program: the link
     * encoders used to write a partial frame into the caller's buffer
     * `out` before failing with INTENT_STATUS_BUFFER_TOO_SMALL (the
     * caller's buffer went straight to encode_frame), although a refused
     * call must write nothing. Fixed in capi/src/link.rs (frames are now
     * built aside and copied only when they fit).
     */
    check(enc, "[capi bug] refused call wrote into the frame buffer `out`: %s", call);
}

#define EXPECT_OK(...)                                                                \
    do {                                                                              \
        enum intent_status st_ = (__VA_ARGS__);                                       \
        note(st_, #__VA_ARGS__);                                                      \
        check(st_ == INTENT_STATUS_OK, "line %d: %s: %s (want OK)", __LINE__,         \
              #__VA_ARGS__, status_name(st_) ? status_name(st_) : "(not a status)"); \
    } while (0)

#define REJECT(want, ...)                                                             \
    do {                                                                              \
        enum intent_status st_;                                                       \
        fill_sentinel();                                                              \
        snapshot();                                                                   \
        st_ = (__VA_ARGS__);                                                          \
        note(st_, #__VA_ARGS__);                                                      \
        check(st_ == (want), "line %d: %s: %s (want %s)", __LINE__, #__VA_ARGS__,     \
              status_name(st_) ? status_name(st_) : "(not a status)",                 \
              status_name(want));                                                     \
        check_unchanged(#__VA_ARGS__);                                                \
    } while (0)

/* ---------------------------------------------------- the two precisions */

#define REAL float
#define N(x) intent_##x
#define F(x) x##_f32
#define PREC "f32"
#define CTRL ctrl32
#define OUTS o32.f32
#include "api_test_precision.h"
#undef REAL
#undef N
#undef F
#undef PREC
#undef CTRL
#undef OUTS

#define REAL double
#define N(x) intent64_##x
#define F(x) x##_f64
#define PREC "f64"
#define CTRL ctrl64
#define OUTS o64.f64
#include "api_test_precision.h"
#undef REAL
#undef N
#undef F
#undef PREC
#undef CTRL
#undef OUTS

/* ------------------------------------------------------ across precisions */

/* One precision's controller memory is not the other's controller. */
static void test_cross_precision(void)
{
    float u32[INTENT_MAX_DIMS] = {0};
    double u64[INTENT_MAX_DIMS] = {0};
    struct intent_state s32 = pose_state_f32(origin_f32);
    struct intent64_state s64 = pose_state_f64(origin_f64);
    struct intent_controller *c32 = ctrl_f32(), *c64 = ctrl_f64();

    set_context("cross precision");
    build_r2_f32();
    build_r2_f64();
    REJECT(INTENT_STATUS_NOT_INITIALISED, intent64_tick(c32, u64, &s64, &W.o64.f64.out));
    REJECT(INTENT_STATUS_NOT_INITIALISED, intent64_set_mode(c32, 0));
    REJECT(INTENT_STATUS_NOT_INITIALISED, intent64_mode(c32, &W.outs.mode));
    REJECT(INTENT_STATUS_NOT_INITIALISED, intent_tick(c64, u32, &s32, &W.o32.f32.out));
    REJECT(INTENT_STATUS_NOT_INITIALISED, intent_set_mode(c64, 0));
    REJECT(INTENT_STATUS_NOT_INITIALISED, intent_mode(c64, &W.outs.mode));
    /* The f64 controller is the larger (its state is twice as wide). */
    check(intent64_controller_size() > intent_controller_size(),
          "f64 controller %zu bytes > f32 %zu bytes", intent64_controller_size(),
          intent_controller_size());
    check(intent_controller_size() <= INTENT_CONTROLLER_CAPACITY &&
              intent64_controller_size() <= INTENT64_CONTROLLER_CAPACITY,
          "controller sizes within the header's capacities");
    /* The two precisions agree on the first tick of the R2 task: the
     * f32 command is the f64 one rounded (both exactly 0.2 here). */
    u32[0] = 0.2f;
    u64[0] = 0.2;
    EXPECT_OK(intent_tick(c32, u32, &s32, &W.o32.f32.out));
    EXPECT_OK(intent64_tick(c64, u64, &s64, &W.o64.f64.out));
    check(W.o32.f32.out.mode == W.o64.f64.out.mode &&
              W.o32.f32.out.command[0] == (float)W.o64.f64.out.command[0],
          "f32 and f64 first ticks agree: mode %u / %u", (unsigned)W.o32.f32.out.mode,
          (unsigned)W.o64.f64.out.mode);
    set_context(NULL);
}

/* intent_status_str: a distinct, non-empty message for each status,
 * "unknown status" for anything else. */
static void test_status_strings(void)
{
    unsigned v, w;
    unsigned long n = 0;
    for (v = 0; v < 256; v++) {
        const char *s = intent_status_str(v);
        if (status_name((enum intent_status)v) == NULL) {
            check(s != NULL && strcmp(s, "unknown status") == 0,
                  "intent_status_str(%u) is \"unknown status\" (got \"%s\")", v, s ? s : "NULL");
            continue;
        }
        n++;
        check(s != NULL && s[0] != '\0' && strcmp(s, "unknown status") != 0,
              "intent_status_str(%s) is a message", status_name((enum intent_status)v));
        for (w = 0; w < v; w++) {
            if (status_name((enum intent_status)w) != NULL) {
                const char *t = intent_status_str(w);
                check(s == NULL || t == NULL || strcmp(s, t) != 0,
                      "intent_status_str(%s) differs from intent_status_str(%s)",
                      status_name((enum intent_status)v), status_name((enum intent_status)w));
            }
        }
    }
    check(n == 54, "the enum has %lu statuses (54 in this version)", n);
    check(strcmp(intent_status_str(0xFFFFFFFFu), "unknown status") == 0 &&
              strcmp(intent_status_str(1000u), "unknown status") == 0 &&
              strcmp(intent_status_str(0x80000000u), "unknown status") == 0,
          "intent_status_str of large unknown values is \"unknown status\"");
    check(strcmp(intent_status_str(INTENT_STATUS_OK), "ok") == 0,
          "intent_status_str(OK) is \"ok\"");
}

/* Every status of the enum was returned by some call, except those listed
 * in not_producible, which none returned. */
static void test_coverage(void)
{
    unsigned v, k;
    unsigned long seen = 0, expected = 0;
    printf("statuses returned, with the first call that returned each:\n");
    for (v = 0; v < 256; v++) {
        const char *name = status_name((enum intent_status)v);
        int excluded = 0;
        if (name == NULL) {
            check(seen_by[v] == NULL, "a call returned %u, which is no status", v);
            continue;
        }
        for (k = 0; k < sizeof not_producible / sizeof not_producible[0]; k++) {
            if ((unsigned)not_producible[k] == v) {
                excluded = 1;
            }
        }
        if (excluded) {
            check(seen_by[v] == NULL,
                  "%s is listed as not producible but was returned by %s", name,
                  seen_by[v] ? seen_by[v] : "");
            printf("  %3u %-36s not producible through the C API\n", v, name);
            continue;
        }
        expected++;
        if (seen_by[v] != NULL) {
            seen++;
            printf("  %3u %-36s %.120s\n", v, name, seen_by[v]);
        }
        check(seen_by[v] != NULL, "status %s (%u) was never returned", name, v);
        check(seen_prec[0][v] && seen_prec[1][v],
              "status %s returned by the f32 API (%s) and the f64 API (%s)", name,
              seen_prec[0][v] ? "yes" : "no", seen_prec[1][v] ? "yes" : "no");
    }
    printf("%lu of %lu producible statuses returned; %u not producible\n", seen, expected,
           (unsigned)(sizeof not_producible / sizeof not_producible[0]));
}

static unsigned char *read_file(const char *dir, const char *name, size_t *len)
{
    char path[4096];
    FILE *f;
    unsigned char *buf;
    long n;
    *len = 0;
    if ((size_t)snprintf(path, sizeof path, "%s/%s", dir, name) >= sizeof path) {
        return NULL;
    }
    f = fopen(path, "rb");
    if (f == NULL) {
        printf("cannot open %s\n", path);
        return NULL;
    }
    if (fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) <= 0 || fseek(f, 0, SEEK_SET) != 0) {
        fclose(f);
        return NULL;
    }
    buf = (unsigned char *)malloc((size_t)n);
    if (buf != NULL && fread(buf, 1, (size_t)n, f) != (size_t)n) {
        free(buf);
        buf = NULL;
    }
    fclose(f);
    if (buf != NULL) {
        *len = (size_t)n;
    }
    return buf;
}

int main(int argc, char **argv)
{
    unsigned char *g32, *g64;
    size_t n32, n64;
    if (argc != 2) {
        fprintf(stderr, "usage: api_test GOLDEN_DIR\n");
        return 2;
    }
    g32 = read_file(argv[1], "golden_f32.bin", &n32);
    g64 = read_file(argv[1], "golden_f64.bin", &n64);

    fill_sentinel();
    run_all_f32(g32, n32);
    run_all_f64(g64, n64);
    test_cross_precision();
    test_status_strings();
    test_coverage();

    free(g32);
    free(g64);
    {
        unsigned v;
        for (v = 0; v < 256; v++) {
            free(seen_by[v]);
        }
    }
    printf("%lu passed, %lu failed\n", passed, failed);
    return failed == 0 ? 0 : 1;
}
