/*
 * link_test.c: the protocol paths the study never takes, checked on the
 * emulated board. A host program (linked with the host build of the C
 * library): it starts QEMU on a control-loop image, its UART connected to a
 * TCP socket here, and sends frames the study does not send -- a tick before
 * any start, a corrupt frame, a frame longer than the board's buffer, a
 * refused start, a NaN command -- then a good run whose outputs must equal,
 * bit for bit, those of the same controller run here, and a report whose
 * counters must count exactly what was sent.
 *
 * Usage: link_test MACHINE CPU IMAGE TIMER_HZ
 * Prints `link_test: PASS ...` and exits 0, or `link_test: FAIL ...`, 1.
 */

#define _POSIX_C_SOURCE 200809L

#include "intent.h"

#include <arpa/inet.h>
#include <math.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

static pid_t qemu = -1;
static int uart = -1;

static void stop_qemu(void)
{
    if (qemu > 0) {
        kill(qemu, SIGKILL);
        waitpid(qemu, NULL, 0);
        qemu = -1;
    }
}

static void fail(const char *what, long detail)
{
    printf("link_test: FAIL %s (%ld)\n", what, detail);
    stop_qemu();
    exit(1);
}

/** Starts QEMU on the image and accepts its UART's connection. */
static void start_board(const char *machine, const char *cpu, const char *image)
{
    int listener = socket(AF_INET, SOCK_STREAM, 0);
    struct sockaddr_in addr;
    memset(&addr, 0, sizeof addr);
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = 0;
    socklen_t len = sizeof addr;
    if (listener < 0 || bind(listener, (struct sockaddr *)&addr, sizeof addr) != 0 ||
        listen(listener, 1) != 0 || getsockname(listener, (struct sockaddr *)&addr, &len) != 0) {
        fail("cannot open a local TCP port", 0);
    }
    char serial[64];
    snprintf(serial, sizeof serial, "tcp:127.0.0.1:%u,nodelay=on", (unsigned)ntohs(addr.sin_port));
    qemu = fork();
    if (qemu < 0) {
        fail("fork", 0);
    }
    if (qemu == 0) {
        execlp("qemu-system-arm", "qemu-system-arm", "-machine", machine, "-cpu", cpu, "-icount",
               "shift=5,sleep=off", "-nographic", "-monitor", "none", "-serial", serial,
               "-semihosting-config", "enable=on,target=native", "-kernel", image, (char *)NULL);
        _exit(127);
    }
    struct timeval timeout = {.tv_sec = 60, .tv_usec = 0};
    setsockopt(listener, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
    uart = accept(listener, NULL, NULL);
    if (uart < 0) {
        fail("QEMU's UART did not connect", 0);
    }
    close(listener);
    int one = 1;
    setsockopt(uart, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    setsockopt(uart, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
}

static void send_bytes(const uint8_t *bytes, size_t n)
{
    while (n > 0) {
        ssize_t w = write(uart, bytes, n);
        if (w <= 0) {
            fail("writing to the board's UART", (long)w);
        }
        bytes += w;
        n -= (size_t)w;
    }
}

/** Reads the board's next answer frame and decodes it. */
static struct intent_board_message receive(void)
{
    static uint8_t frame[512];
    size_t n = 0;
    for (;;) {
        uint8_t b;
        if (read(uart, &b, 1) != 1) {
            fail("the board did not answer", 0);
        }
        if (n == sizeof frame) {
            fail("an answer longer than 512 bytes", 0);
        }
        frame[n++] = b;
        if (b == 0) {
            break;
        }
    }
    struct intent_board_message m;
    enum intent_status s = intent_link_decode_board(frame, n, &m);
    if (s != INTENT_STATUS_OK) {
        fail("an answer does not decode", s);
    }
    return m;
}

static struct intent_board_message request(const struct intent_host_message *m)
{
    static uint8_t frame[2048];
    size_t n = 0;
    enum intent_status s = intent_link_encode_host(m, frame, sizeof frame, &n);
    if (s != INTENT_STATUS_OK) {
        fail("encoding a request", s);
    }
    send_bytes(frame, n);
    return receive();
}

static void expect_error(const struct intent_board_message *a, uint32_t status, const char *what)
{
    if (a->kind != INTENT_BOARD_KIND_ERROR || a->error != status) {
        printf("link_test: %s: kind %u error %u, want ERROR %u\n", what, (unsigned)a->kind,
               (unsigned)a->error, (unsigned)status);
        fail(what, (long)a->kind);
    }
}

static intent_pose r2(float x, float y)
{
    intent_pose p;
    memset(&p, 0, sizeof p);
    p.space = INTENT_SPACE_R2;
    p.position[0] = x;
    p.position[1] = y;
    return p;
}

/** The Rust session test's run: R2, two goals, one mode per dimension. */
static intent_start start_message(uint16_t id)
{
    intent_start s;
    memset(&s, 0, sizeof s);
    s.id = id;
    s.robot = INTENT_ROBOT_R2;
    s.config = intent_config_default();
    s.n_goals = 2;
    s.goals[0] = r2(0.5f, 0.3f);
    s.goals[1] = r2(0.5f, -0.3f);
    s.n_dims = 2;
    s.n_modes = 2;
    s.modes[0] = 1u << 0;
    s.modes[1] = 1u << 1;
    s.initial_mode = 0;
    s.start.kind = INTENT_STATE_KIND_POSE;
    s.start.pose = r2(0.0f, 0.0f);
    return s;
}

static struct intent_host_message tick_message(float x, float u0)
{
    struct intent_host_message m;
    memset(&m, 0, sizeof m);
    m.kind = INTENT_HOST_KIND_TICK;
    m.user[0] = u0;
    m.state.kind = INTENT_STATE_KIND_POSE;
    m.state.pose = r2(x, 0.0f);
    return m;
}

static _Alignas(INTENT_CONTROLLER_ALIGN) uint8_t local_memory[INTENT_CONTROLLER_CAPACITY];

int main(int argc, char **argv)
{
    if (argc != 5) {
        fprintf(stderr, "usage: link_test MACHINE CPU IMAGE TIMER_HZ\n");
        return 2;
    }
    unsigned long timer_hz = strtoul(argv[4], NULL, 10);
    start_board(argv[1], argv[2], argv[3]);
    uint32_t sent_errors = 0;
    struct intent_board_message a;

    /* 1. A tick before any start. */
    struct intent_host_message tick = tick_message(0.0f, 0.2f);
    a = request(&tick);
    expect_error(&a, INTENT_STATUS_LINK_NOT_STARTED, "a tick before any start");
    sent_errors++;
    struct intent_host_message early;
    memset(&early, 0, sizeof early);
    early.kind = INTENT_HOST_KIND_SWITCH;
    a = request(&early);
    expect_error(&a, INTENT_STATUS_LINK_NOT_STARTED, "a mode-button press before any start");
    sent_errors++;

    /* 2. A corrupt frame: COBS-valid, not a message with its CRC. */
    static const uint8_t corrupt[] = {0x05, 0x01, 0x02, 0x03, 0x04, 0x00};
    send_bytes(corrupt, sizeof corrupt);
    a = receive();
    if (a.kind != INTENT_BOARD_KIND_ERROR ||
        (a.error != INTENT_STATUS_FRAME_DECODE && a.error != INTENT_STATUS_FRAME_CHECKSUM)) {
        fail("a corrupt frame was not refused as one", (long)a.error);
    }
    sent_errors++;

    /* 3. A frame longer than the board's 1024-byte buffer, then one that
     * just fits (1023 bytes and its zero): both refused, the first as too
     * large, the second as corrupt, and the stream stays in step. */
    static uint8_t big[1500];
    memset(big, 0x55, sizeof big);
    big[sizeof big - 1] = 0;
    send_bytes(big, sizeof big);
    a = receive();
    expect_error(&a, INTENT_STATUS_FRAME_TOO_LARGE, "a frame longer than the buffer");
    sent_errors++;
    send_bytes(big + sizeof big - 1024, 1024);
    a = receive();
    if (a.kind != INTENT_BOARD_KIND_ERROR || a.error == INTENT_STATUS_FRAME_TOO_LARGE) {
        fail("a 1024-byte frame was not collected whole", (long)a.error);
    }
    sent_errors++;

    /* 4. A start the core refuses (initial mode out of range): no run. */
    struct intent_host_message start;
    memset(&start, 0, sizeof start);
    start.kind = INTENT_HOST_KIND_START;
    start.start = start_message(3);
    start.start.initial_mode = 9;
    a = request(&start);
    expect_error(&a, INTENT_STATUS_CONFIG_MODE_MODE_OUT_OF_RANGE, "a refused start");
    sent_errors++;
    a = request(&tick);
    expect_error(&a, INTENT_STATUS_LINK_NOT_STARTED, "a tick after a refused start");
    sent_errors++;

    /* 5. A good run: the board's outputs equal the local controller's. */
    start.start = start_message(7);
    a = request(&start);
    if (a.kind != INTENT_BOARD_KIND_STARTED || a.id != 7) {
        fail("the start was not answered STARTED 7", (long)a.kind);
    }
    struct intent_controller *local = (struct intent_controller *)(void *)local_memory;
    enum intent_status s = intent_init_start(local, sizeof local_memory, &start.start);
    if (s != INTENT_STATUS_OK) {
        fail("the local controller", s);
    }
    const uint32_t ticks = 6;
    for (uint32_t k = 0; k < ticks; k++) {
        tick = tick_message(0.02f * (float)k, 0.2f);
        a = request(&tick);
        intent_output want;
        s = intent_tick(local, tick.user, &tick.state, &want);
        if (s != INTENT_STATUS_OK) {
            fail("the local tick", s);
        }
        if (a.kind != INTENT_BOARD_KIND_OUTPUT || memcmp(&a.output, &want, sizeof want) != 0) {
            fail("a tick's output differs from the local controller's", (long)k);
        }
    }

    /* 6. A NaN command: refused by the controller, the run goes on. */
    tick = tick_message(0.1f, NAN);
    a = request(&tick);
    expect_error(&a, INTENT_STATUS_TICK_NON_FINITE_COMMAND, "a NaN command");
    sent_errors++;

    /* 7. A second start with another id replaces the run. */
    start.start = start_message(8);
    a = request(&start);
    if (a.kind != INTENT_BOARD_KIND_STARTED || a.id != 8) {
        fail("the second start was not answered STARTED 8", (long)a.kind);
    }

    /* 7b. The mode button: two modes, from mode 0 to 1 and back to 0. */
    struct intent_host_message press;
    memset(&press, 0, sizeof press);
    press.kind = INTENT_HOST_KIND_SWITCH;
    a = request(&press);
    if (a.kind != INTENT_BOARD_KIND_SWITCHED || a.mode != 1) {
        fail("the first mode-button press was not answered SWITCHED 1", (long)a.mode);
    }
    a = request(&press);
    if (a.kind != INTENT_BOARD_KIND_SWITCHED || a.mode != 0) {
        fail("the second mode-button press was not answered SWITCHED 0", (long)a.mode);
    }

    /* 8. The report counts what was sent. */
    struct intent_host_message report;
    memset(&report, 0, sizeof report);
    report.kind = INTENT_HOST_KIND_REPORT;
    a = request(&report);
    if (a.kind != INTENT_BOARD_KIND_REPORT) {
        fail("the report request was not answered REPORT", (long)a.kind);
    }
    const intent_loop_report *r = &a.report;
    if (r->ticks != ticks || r->rejected != sent_errors || r->deadline_misses != 0 ||
        r->timer_hz != timer_hz || r->worst_tick_counts == 0 ||
        r->counts_per_mega_instruction == 0 || r->stack_high_water == 0) {
        printf("link_test: report ticks=%u rejected=%u misses=%u timer_hz=%u worst=%u "
               "cpmi=%u stack=%u\n",
               (unsigned)r->ticks, (unsigned)r->rejected, (unsigned)r->deadline_misses,
               (unsigned)r->timer_hz, (unsigned)r->worst_tick_counts,
               (unsigned)r->counts_per_mega_instruction, (unsigned)r->stack_high_water);
        fail("the report's counters", 0);
    }
    printf("link_test: PASS machine=%s ticks=%u rejected=%u worst_tick_counts=%u "
           "counts_per_mega_instruction=%u stack_high_water=%u\n",
           argv[1], (unsigned)r->ticks, (unsigned)r->rejected, (unsigned)r->worst_tick_counts,
           (unsigned)r->counts_per_mega_instruction, (unsigned)r->stack_high_water);
    stop_qemu();
    return 0;
}
