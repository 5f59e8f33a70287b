/*
 * main.c: the control-loop application in C, the C twin of the Rust
 * firmware's `control-loop` binary. A periodic task at the control period
 * (SysTick; the run's dt, 10 Hz in the studies) reads one input frame from
 * the UART (the first of a run carries the goals, modes and configuration;
 * the others the user's command and the robot's state), answers with one
 * output frame, and counts deadline misses. Frames are the core's link
 * frames, decoded and encoded by the C library (intent.h); a bad one is
 * answered with an error frame and changes nothing.
 *
 * Timing: the period starts when the clock reaches it (the core sleeps in
 * `wfi` until then, and while it waits for bytes). A tick's work is timed
 * from its input frame's last byte to its answer's last byte; a deadline
 * miss is a tick whose work exceeds the period. The time spent waiting for
 * the input is the world's, not the board's.
 */

#include "board.h"
#include "intent.h"

/** The control period before any run has started: 100 ms, the studies'
 * dt. A run's own dt replaces it. */
#define DEFAULT_PERIOD ((uint64_t)TIMER_HZ / 10u)

/** The input frame buffer's capacity (an f32 MICO start is under 1 KiB). */
#define INPUT_CAPACITY 1024u
/** The answer frame's buffer: an output with eight goals is about 70 bytes. */
#define OUTPUT_CAPACITY 200u

/* ---- collecting frames ---- */

/** A byte stream collected into frames: each zero byte completes one. A
 * frame longer than the buffer is dropped whole and reported as too large
 * when its zero arrives, so the stream stays in step. */
struct frame_buffer {
    uint8_t bytes[INPUT_CAPACITY];
    size_t len;
    bool overflowed;
};

enum push_result {
    PUSH_MORE,      /* no frame yet */
    PUSH_FRAME,     /* a frame: bytes[0 .. *len), its zero included */
    PUSH_TOO_LARGE, /* a frame that did not fit, now dropped */
};

static enum push_result frame_push(struct frame_buffer *b, uint8_t byte, size_t *len)
{
    if (b->len < INPUT_CAPACITY) {
        b->bytes[b->len] = byte;
        b->len++;
    } else {
        b->overflowed = true;
    }
    if (byte != 0u) {
        return PUSH_MORE;
    }
    bool overflowed = b->overflowed;
    *len = b->len;
    b->len = 0;
    b->overflowed = false;
    return overflowed ? PUSH_TOO_LARGE : PUSH_FRAME;
}

/* ---- the session: the run in progress and the counters ---- */

/** The controller's memory, owned here and lent to the library. */
static _Alignas(INTENT_CONTROLLER_ALIGN) uint8_t controller_memory[INTENT_CONTROLLER_CAPACITY];
#define CONTROLLER ((struct intent_controller *)(void *)controller_memory)

static struct frame_buffer input;
/* The decoded request and the answer: static, not on the stack (a start
 * request is about 700 bytes). */
static struct intent_host_message request;
static struct intent_board_message answer;
static uint8_t output[OUTPUT_CAPACITY];

/** True once a start has succeeded: a run is in the controller memory. */
static bool running;
/** The run's control period dt (s), valid while `running`. */
static float run_dt;
/** The loop's counters. */
static struct intent_loop_report report;

static void answer_error(uint32_t status)
{
    answer.kind = INTENT_BOARD_KIND_ERROR;
    answer.error = status;
}

/** The answer to one input frame (PUSH_FRAME: `len` bytes of `input`) or
 * to a frame too long to collect (PUSH_TOO_LARGE). A rejected frame changes
 * nothing but the `rejected` count; a refused start keeps the run that was
 * there (the library writes controller memory only on success). */
static void handle(enum push_result frame, size_t len)
{
    if (frame == PUSH_TOO_LARGE) {
        answer_error(INTENT_STATUS_FRAME_TOO_LARGE);
    } else {
        enum intent_status s = intent_link_decode_host(input.bytes, len, &request);
        if (s != INTENT_STATUS_OK) {
            answer_error(s);
        } else if (request.kind == INTENT_HOST_KIND_START) {
            s = intent_init_start(CONTROLLER, sizeof controller_memory, &request.start);
            if (s == INTENT_STATUS_OK) {
                running = true;
                run_dt = request.start.config.dt;
                answer.kind = INTENT_BOARD_KIND_STARTED;
                answer.id = request.start.id;
            } else {
                answer_error(s);
            }
        } else if (request.kind == INTENT_HOST_KIND_TICK) {
            if (!running) {
                answer_error(INTENT_STATUS_LINK_NOT_STARTED);
            } else {
                s = intent_tick(CONTROLLER, request.user, &request.state, &answer.output);
                if (s == INTENT_STATUS_OK) {
                    report.ticks++;
                    answer.kind = INTENT_BOARD_KIND_OUTPUT;
                } else {
                    answer_error(s);
                }
            }
        } else if (request.kind == INTENT_HOST_KIND_SWITCH) {
            /* The user pressed the mode button. */
            if (!running) {
                answer_error(INTENT_STATUS_LINK_NOT_STARTED);
            } else {
                s = intent_request_switch(CONTROLLER, &answer.mode);
                if (s == INTENT_STATUS_OK) {
                    answer.kind = INTENT_BOARD_KIND_SWITCHED;
                } else {
                    answer_error(s);
                }
            }
        } else {
            /* INTENT_HOST_KIND_REPORT: the counters go in just before the
             * answer is encoded. */
            answer.kind = INTENT_BOARD_KIND_REPORT;
        }
    }
    if (answer.kind == INTENT_BOARD_KIND_ERROR) {
        report.rejected++;
    }
}

/** The counts of `dt` seconds: f32 `dt * TIMER_HZ`, converted to u64
 * saturating as Rust's `as` does (NaN and negatives to 0), at least 1. */
static uint64_t period_counts(float dt)
{
    float counts = dt * (float)TIMER_HZ;
    uint64_t p;
    if (!(counts > 0.0f)) {
        p = 0;
    } else if (counts >= 18446744073709551616.0f) {
        p = UINT64_MAX;
    } else {
        p = (uint64_t)counts;
    }
    return p > 1u ? p : 1u;
}

int main(void)
{
    if (intent_controller_size() > sizeof controller_memory ||
        intent_controller_align() > INTENT_CONTROLLER_ALIGN) {
        fail("controller memory too small");
    }
    uart_init();
    clock_start();
    report.timer_hz = TIMER_HZ;
    report.counts_per_mega_instruction = clock_counts_per_mega_instruction();
    uint64_t period_start = clock_now();
    uint64_t period = DEFAULT_PERIOD;
    for (;;) {
        while (clock_now() < period_start) {
            wait_for_interrupt();
        }
        uint64_t t_in;
        for (;;) {
            size_t len = 0;
            enum push_result r = frame_push(&input, uart_read_byte(), &len);
            if (r != PUSH_MORE) {
                t_in = clock_now();
                handle(r, len);
                break;
            }
        }
        bool is_tick = answer.kind == INTENT_BOARD_KIND_OUTPUT;
        if (answer.kind == INTENT_BOARD_KIND_STARTED) {
            period = period_counts(run_dt);
        }
        if (answer.kind == INTENT_BOARD_KIND_REPORT) {
            report.stack_high_water = stack_high_water();
            answer.report = report;
        }
        size_t sent = 0;
        if (intent_link_encode_board(&answer, output, sizeof output, &sent) != INTENT_STATUS_OK) {
            /* The answer does not fit its buffer: say so instead (as the
             * Rust loop does); if even that fails, send nothing. */
            answer_error(INTENT_STATUS_FRAME_TOO_LARGE);
            if (intent_link_encode_board(&answer, output, sizeof output, &sent) !=
                INTENT_STATUS_OK) {
                sent = 0;
            }
        }
        uart_write_all(output, sent);
        uint64_t t_out = clock_now();
        if (is_tick) {
            uint64_t work = t_out - t_in;
            uint32_t w = work > UINT32_MAX ? UINT32_MAX : (uint32_t)work;
            if (w > report.worst_tick_counts) {
                report.worst_tick_counts = w;
            }
            if (work > period) {
                report.deadline_misses++;
            }
        }
        /* The next period; after an overrun, the first one not yet begun. */
        period_start += period;
        while (period_start + period <= t_out) {
            period_start += period;
        }
    }
}
