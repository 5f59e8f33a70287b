/*
 * replay.c: replays the golden traces through the C API and checks every
 * tick's output bit for bit against the recorded one.
 *
 * A trace file is a sequence of COBS frames, each ending in a zero byte:
 * one HEADER frame per run, the run's TICK frames, and one END frame with
 * the counts (core-nostd/src/trace.rs). This program follows the Rust
 * replayer (firmware-example/src/replay.rs) step by step:
 *
 *   - a frame that does not decode, a TICK before any HEADER, a HEADER
 *     whose controller does not build, END counts that differ from what
 *     was replayed, or a file without an END frame: the trace is corrupt
 *     (the Rust replayer's Verdict::Corrupt; it tolerates no header that
 *     fails to build, and neither does this one);
 *   - a TICK the controller refuses: Verdict::Rejected;
 *   - a TICK whose output differs: Verdict::Mismatch, with the first
 *     differing field (floats compared by their bits, any NaN equal to
 *     any NaN, as core-nostd's trace::first_difference does);
 *   - the END frame ends the replay (bytes after it are not read).
 *
 * Usage: replay DIR [--perturb]
 *   Replays DIR/golden_f32.bin and DIR/golden_f64.bin. On success prints
 *   "replay-c: PASS f32 runs=R ticks=T" and the same for f64, exit 0; on
 *   the first failure prints it (run id, tick, field) and exits 1.
 *   --perturb flips the lowest bit of one recorded alpha (f32 trace, the
 *   tick after the 100th) before it is compared: the replay must then
 *   report a mismatch in "alpha", which shows the comparison can fail.
 */

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef INTENT_F64
#define INTENT_F64 1
#endif
#include "intent.h"

/* Controller memory: aligned for any controller of either precision. */
typedef union {
    unsigned char bytes[INTENT64_CONTROLLER_CAPACITY];
    uint64_t u64;
    double d;
    void *p;
} controller_memory;

static controller_memory memory;

static int perturb = 0;

/* Reads a whole file; NULL (with a message) when it cannot. */
static unsigned char *read_file(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    unsigned char *buf = NULL;
    size_t cap = 0, n = 0;
    if (f == NULL) {
        fprintf(stderr, "replay-c: cannot open %s\n", path);
        return NULL;
    }
    for (;;) {
        size_t got;
        if (n == cap) {
            size_t ncap = cap ? cap * 2 : (size_t)1 << 20;
            unsigned char *nb = (unsigned char *)realloc(buf, ncap);
            if (nb == NULL) {
                free(buf);
                fclose(f);
                fprintf(stderr, "replay-c: out of memory reading %s\n", path);
                return NULL;
            }
            buf = nb;
            cap = ncap;
        }
        got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (got == 0) {
            break;
        }
    }
    if (ferror(f)) {
        free(buf);
        fclose(f);
        fprintf(stderr, "replay-c: cannot read %s\n", path);
        return NULL;
    }
    fclose(f);
    *len = n;
    return buf;
}

/* Float equality as the Rust replayer's: bits, NaN as a class. */
static int same_f32(float a, float b)
{
    uint32_t x, y;
    if (isnan(a) && isnan(b)) {
        return 1;
    }
    memcpy(&x, &a, sizeof x);
    memcpy(&y, &b, sizeof y);
    return x == y;
}

static int same_f64(double a, double b)
{
    uint64_t x, y;
    if (isnan(a) && isnan(b)) {
        return 1;
    }
    memcpy(&x, &a, sizeof x);
    memcpy(&y, &b, sizeof y);
    return x == y;
}

static char field_buf[64];

/*
 * The replayer of one precision. FIRST_DIFF names the first field in
 * which two outputs differ (NULL when none); REPLAY walks a file's frames.
 */
#define DEFINE_REPLAY(SUFFIX, LABEL, IS_F32, TRACE_MSG, OUTPUT, DECODE, INIT, TICK, SWITCH, SIZE, \
                      SAME)                                                            \
    static const char *first_difference_##SUFFIX(const OUTPUT *a, const OUTPUT *b)     \
    {                                                                                  \
        int i;                                                                         \
        for (i = 0; i < INTENT_MAX_DIMS; i++) {                                        \
            if (!SAME(a->command[i], b->command[i])) {                                 \
                sprintf(field_buf, "command[%d]", i);                                  \
                return field_buf;                                                      \
            }                                                                          \
        }                                                                              \
        if (a->mode != b->mode) {                                                      \
            return "mode";                                                             \
        }                                                                              \
        if (a->mode_changed != b->mode_changed) {                                      \
            return "mode_changed";                                                     \
        }                                                                              \
        if (a->goal != b->goal) {                                                      \
            return "goal";                                                             \
        }                                                                              \
        if (!SAME(a->alpha, b->alpha)) {                                               \
            return "alpha";                                                            \
        }                                                                              \
        if (a->n_goals != b->n_goals) {                                                \
            return "n_goals";                                                          \
        }                                                                              \
        for (i = 0; i < a->n_goals && i < INTENT_MAX_GOALS; i++) {                     \
            if (!SAME(a->distribution[i], b->distribution[i])) {                       \
                sprintf(field_buf, "distribution[%d]", i);                             \
                return field_buf;                                                      \
            }                                                                          \
        }                                                                              \
        return NULL;                                                                   \
    }                                                                                  \
                                                                                       \
    static int replay_##SUFFIX(unsigned char *data, size_t len)                        \
    {                                                                                  \
        size_t pos = 0;                                                                \
        int have_controller = 0;                                                       \
        unsigned run_id = 0;                                                           \
        unsigned long tick_in_run = 0, ticks = 0;                                      \
        unsigned long runs = 0;                                                        \
        static TRACE_MSG msg;                                                          \
        static OUTPUT out;                                                             \
        if (SIZE() > sizeof memory.bytes) {                                            \
            printf("replay-c: FAIL " LABEL " controller needs %zu bytes\n", SIZE());  \
            return 1;                                                                  \
        }                                                                              \
        while (pos < len) {                                                            \
            size_t end = pos, offset = pos;                                            \
            enum intent_status st;                                                     \
            while (end < len && data[end] != 0) {                                      \
                end++;                                                                 \
            }                                                                          \
            if (end == len) {                                                          \
                break; /* no zero byte: a truncated frame */                           \
            }                                                                          \
            pos = end + 1;                                                             \
            st = DECODE(data + offset, pos - offset, &msg);                            \
            if (st != INTENT_STATUS_OK) {                                              \
                printf("replay-c: FAIL " LABEL " corrupt frame at offset %zu: %s\n",  \
                       offset, intent_status_str(st));                                 \
                return 1;                                                              \
            }                                                                          \
            switch (msg.kind) {                                                        \
            case INTENT_TRACE_KIND_HEADER:                                             \
                st = INIT((struct intent_controller *)memory.bytes, sizeof memory.bytes,\
                          &msg.header);                                                \
                if (st != INTENT_STATUS_OK) {                                          \
                    printf("replay-c: FAIL " LABEL " run %u (offset %zu): header does "\
                           "not build: %s\n",                                          \
                           (unsigned)msg.header.id, offset, intent_status_str(st));    \
                    return 1;                                                          \
                }                                                                      \
                have_controller = 1;                                                   \
                run_id = msg.header.id;                                                \
                tick_in_run = 0;                                                       \
                runs++;                                                                \
                if (runs > 65535UL) {                                                  \
                    printf("replay-c: FAIL " LABEL " more runs than a u16 counts\n"); \
                    return 1;                                                          \
                }                                                                      \
                break;                                                                 \
            case INTENT_TRACE_KIND_TICK: {                                             \
                const char *field;                                                     \
                if (!have_controller) {                                                \
                    printf("replay-c: FAIL " LABEL " tick before any header (offset "  \
                           "%zu)\n",                                                   \
                           offset);                                                    \
                    return 1;                                                          \
                }                                                                      \
                st = TICK((struct intent_controller *)memory.bytes, msg.user,          \
                          &msg.state, &out);                                           \
                if (st != INTENT_STATUS_OK) {                                          \
                    printf("replay-c: FAIL " LABEL " run %u tick %lu: rejected: %s\n", \
                           run_id, tick_in_run, intent_status_str(st));                \
                    return 1;                                                          \
                }                                                                      \
                if (perturb && IS_F32 && ticks == 100) {                      \
                    unsigned char *b = (unsigned char *)&msg.output.alpha;             \
                    b[0] ^= 1; /* lowest bit on a little-endian host */                \
                }                                                                      \
                field = first_difference_##SUFFIX(&out, &msg.output);                  \
                if (field != NULL) {                                                   \
                    printf("replay-c: FAIL " LABEL " mismatch: run %u tick %lu field " \
                           "%s\n",                                                     \
                           run_id, tick_in_run, field);                                \
                    return 1;                                                          \
                }                                                                      \
                tick_in_run++;                                                         \
                ticks++;                                                               \
                break;                                                                 \
            }                                                                          \
            case INTENT_TRACE_KIND_SWITCH: {                                           \
                unsigned char mode = 0;                                                \
                if (!have_controller) {                                                \
                    printf("replay-c: FAIL " LABEL " mode button before any header "   \
                           "(offset %zu)\n",                                          \
                           offset);                                                    \
                    return 1;                                                          \
                }                                                                      \
                st = SWITCH((struct intent_controller *)memory.bytes, &mode);          \
                if (st != INTENT_STATUS_OK || mode != msg.mode) {                      \
                    printf("replay-c: FAIL " LABEL " run %u before tick %lu: mode "    \
                           "button gave mode %u, recorded %u\n",                      \
                           run_id, tick_in_run, (unsigned)mode, (unsigned)msg.mode);   \
                    return 1;                                                          \
                }                                                                      \
                break;                                                                 \
            }                                                                          \
            case INTENT_TRACE_KIND_END:                                                \
                if (msg.runs != runs || msg.total_ticks != ticks) {                    \
                    printf("replay-c: FAIL " LABEL " end frame counts runs=%u "        \
                           "ticks=%lu, replayed runs=%lu ticks=%lu\n",                 \
                           (unsigned)msg.runs, (unsigned long)msg.total_ticks, runs,   \
                           ticks);                                                     \
                    return 1;                                                          \
                }                                                                      \
                printf("replay-c: PASS " LABEL " runs=%lu ticks=%lu\n", runs, ticks);  \
                return 0;                                                              \
            default:                                                                   \
                printf("replay-c: FAIL " LABEL " unknown frame kind %u\n",             \
                       (unsigned)msg.kind);                                            \
                return 1;                                                              \
            }                                                                          \
        }                                                                              \
        printf("replay-c: FAIL " LABEL " truncated: no end frame (after %lu runs, "    \
               "%lu ticks)\n",                                                         \
               runs, ticks);                                                           \
        return 1;                                                                      \
    }

DEFINE_REPLAY(f32, "f32", 1, struct intent_trace_message, struct intent_output,
              intent_trace_decode, intent_init_start, intent_tick, intent_request_switch,
              intent_controller_size, same_f32)
DEFINE_REPLAY(f64, "f64", 0, struct intent64_trace_message, struct intent64_output,
              intent64_trace_decode, intent64_init_start, intent64_tick,
              intent64_request_switch, intent64_controller_size, same_f64)

static int replay_path(const char *dir, const char *name, int f64)
{
    char path[4096];
    size_t len = 0;
    unsigned char *data;
    int r;
    if ((size_t)snprintf(path, sizeof path, "%s/%s", dir, name) >= sizeof path) {
        fprintf(stderr, "replay-c: path too long\n");
        return 1;
    }
    data = read_file(path, &len);
    if (data == NULL) {
        printf("replay-c: FAIL cannot read %s\n", path);
        return 1;
    }
    r = f64 ? replay_f64(data, len) : replay_f32(data, len);
    free(data);
    return r;
}

int main(int argc, char **argv)
{
    int i;
    const char *dir = NULL;
    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--perturb") == 0) {
            perturb = 1;
        } else if (dir == NULL) {
            dir = argv[i];
        } else {
            dir = NULL;
            break;
        }
    }
    if (dir == NULL) {
        fprintf(stderr, "usage: replay DIR [--perturb]\n");
        return 2;
    }
    if (intent_controller_align() > sizeof(uint64_t) ||
        intent64_controller_align() > sizeof(uint64_t)) {
        printf("replay-c: FAIL controller alignment above 8\n");
        return 1;
    }
    if (replay_path(dir, "golden_f32.bin", 0) != 0) {
        return 1;
    }
    if (replay_path(dir, "golden_f64.bin", 1) != 0) {
        return 1;
    }
    return 0;
}
