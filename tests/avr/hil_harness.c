/*
 * Hardware in the loop on a simulated AVR with two USARTs (-m MCU, simavr's
 * name: atmega1284p by default, or atmega2560): loads a firmware ELF into
 * libsimavr at 16 MHz, bridges the AVR's USART0 to a TCP connection (a robot,
 * or the virtual Pioneer 3-DX of `fuzzyc robot --tcp HOST:PORT`), and runs
 * the AVR in real time (simavr's cycle count kept to the wall clock) for the
 * given number of seconds. With -o HOST:PORT, USART1 (the operator's radio
 * link) is bridged the same way to a second connection.
 *
 * The MCU and its clock are set here; the ELF needs no `.mmcu` section.
 * The register addresses below are the same on both MCUs.
 * USART0 and USART1 do not echo to stdout. Bytes from a socket enter its
 * USART's receiver at the baud rate the firmware set (simavr times each
 * byte), paced by the receiver's XON/XOFF signals.
 *
 * What the firmware may write (data-space addresses):
 *   GPIOR1 (0x4A)  step markers: 1 starts a step (the last 1 before 2
 *                  counts), 2..15 are stamped with the cycle count, 0 ends
 *                  the step and prints "step K:CYCLES ..." for each marker
 *                  K seen, CYCLES counted from the last marker 1, then
 *                  "0:CYCLES" for the end;
 *   GPIOR0 (0x3E)  output bytes, printed as "out N" (N unsigned decimal);
 *   GPIOR2 (0x4B)  stops the run: 0 is the end of a program that needs no
 *                  robot (exit code 0), any other value a panic (exit 4).
 *
 * HOST:PORT `none` runs without a connection (USART0's output is dropped).
 *
 * While running, on stdout: "vel2 CYCLE ARG" when a VEL2 packet (its
 * checksum right) has left USART0, ARG its signed argument (0 is
 * VEL2(0, 0)); "op CYCLE TYPE" when the last byte of an operator frame
 * (A5 5A LEN TYPE ..., LEN + 5 bytes) has been handed to USART1's receiver.
 *
 * At the end, on stdout: "cycles", "wall", "lag", "usart0", "usart1",
 * "robot" and "avr" (P2OS packets each way, counted by a framer that
 * watches the line), "stack" and "steps" lines (see the printf calls below). The stack's high-water mark is
 * measured by watching SP after every instruction.
 *
 * Exit codes: 0 the run lasted its time; 1 a peer closed its connection;
 * 2 bad usage, ELF or address; 3 the AVR crashed; 4 the firmware panicked.
 *
 * With -r PREFIX, the bytes each way are also written to PREFIX.rx (robot
 * to AVR, as they entered USART0) and PREFIX.tx (AVR to robot), and what
 * USART1 sent to PREFIX.op (and what it received, with -o, to PREFIX.opin).
 *
 * usage: hil_harness [-m MCU] [-r PREFIX] [-o HOST:PORT] FIRMWARE.elf HOST:PORT SECONDS
 */
#include <errno.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <time.h>
#include <unistd.h>

#include <simavr/avr_uart.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>
#include <simavr/sim_io.h>
#include <simavr/sim_irq.h>

#define F_CPU 16000000ULL
#define ADDR_GPIOR0 0x3E
#define ADDR_GPIOR1 0x4A
#define ADDR_GPIOR2 0x4B
#define ADDR_SPL 0x5D
#define ADDR_SPH 0x5E
/* Cycles run between two looks at the socket and the clock: 100 us. */
#define SLICE (F_CPU / 10000)
#define QUEUE 4096
#define MARKERS 16

/* A byte queue (socket -> USART input, USART output -> socket). */
struct queue {
    uint8_t buf[QUEUE];
    size_t head;
    size_t len;
};

static int queue_push(struct queue *q, uint8_t b)
{
    if (q->len == QUEUE)
        return 0;
    q->buf[(q->head + q->len) % QUEUE] = b;
    q->len++;
    return 1;
}

static uint8_t queue_pop(struct queue *q)
{
    uint8_t b = q->buf[q->head];
    q->head = (q->head + 1) % QUEUE;
    q->len--;
    return b;
}

/*
 * A P2OS framer watching one direction of the line: FA FB, count, then
 * count bytes (the last two the checksum); packets counted by type.
 */
struct framer {
    uint8_t buf[256];
    unsigned len;
    unsigned long long packets, bad_checksum, by_type[256];
    int vel2_lines; /* print a "vel2" line per VEL2 */
};

static avr_t *the_avr;

static void framer_push(struct framer *f, uint8_t b)
{
    if (f->len == 0 && b != 0xFA)
        return;
    if (f->len == 1 && b != 0xFB) {
        f->len = b == 0xFA ? 1 : 0;
        return;
    }
    f->buf[f->len++] = b;
    if (f->len == 3 && (b < 3 || b > 197)) {
        f->len = 0;
        return;
    }
    if (f->len < 3 || f->len < (unsigned)f->buf[2] + 3u)
        return;
    unsigned n = f->buf[2] - 2u;
    const uint8_t *d = f->buf + 3;
    uint16_t sum = 0;
    unsigned i = 0;
    for (; i + 1 < n; i += 2)
        sum = (uint16_t)(sum + (d[i] << 8 | d[i + 1]));
    if (i < n)
        sum ^= d[i];
    uint16_t got = (uint16_t)(f->buf[3 + n] << 8 | f->buf[4 + n]);
    if (sum == got) {
        f->packets++;
        f->by_type[d[0]]++;
        if (f->vel2_lines && d[0] == 32 && n >= 4) {
            int arg = d[2] | d[3] << 8;
            printf("vel2 %llu %d\n", (unsigned long long)the_avr->cycle,
                   d[1] == 0x1B ? -arg : arg);
        }
    } else {
        f->bad_checksum++;
    }
    f->len = 0;
}

static struct framer robot_to_avr, avr_to_robot;

/*
 * An operator frame going into USART1: A5 5A LEN TYPE ..., LEN + 5 bytes
 * in all; counted, and printed as it completes.
 */
static unsigned op_len = 0, op_need = 0, op_type = 0;
static unsigned long long op_frames = 0;

static void op_push(uint8_t b)
{
    if (op_len == 0 && b != 0xA5)
        return;
    if (op_len == 1 && b != 0x5A) {
        op_len = b == 0xA5 ? 1 : 0;
        return;
    }
    if (op_len == 2)
        op_need = b + 5u;
    if (op_len == 3)
        op_type = b;
    op_len++;
    if (op_len > 3 && op_len == op_need) {
        op_frames++;
        printf("op %llu %u\n", (unsigned long long)the_avr->cycle, op_type);
        op_len = 0;
    }
}

/* One USART bridged to a socket. */
struct port {
    struct queue in, out;
    int xoff;
    avr_irq_t *input;
    FILE *record_in, *record_out;
    unsigned long long rx_bytes, tx_bytes, dropped;
};

static struct port port0, port1;
static FILE *record_op;
static unsigned long long tx1_bytes = 0;

static avr_cycle_count_t stamp[MARKERS];
static unsigned seen = 0;
static unsigned long long steps = 0;
static int panicked = -1;

static void port_out(struct port *p, uint8_t b)
{
    p->tx_bytes++;
    if (p->record_out)
        fputc(b, p->record_out);
    if (!queue_push(&p->out, b))
        p->dropped++;
}

static void on_uart0_out(struct avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq;
    (void)param;
    framer_push(&avr_to_robot, (uint8_t)value);
    port_out(&port0, (uint8_t)value);
}

static void on_uart1_out(struct avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq;
    (void)param;
    tx1_bytes++;
    if (record_op)
        fputc((int)(value & 0xFF), record_op);
    port_out(&port1, (uint8_t)value);
}

static void on_xon(struct avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq;
    (void)value;
    ((struct port *)param)->xoff = 0;
}

static void on_xoff(struct avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq;
    (void)value;
    ((struct port *)param)->xoff = 1;
}

/* Hands queued socket bytes to a USART while its receiver takes them. */
static void feed_uart(struct port *p, struct framer *f)
{
    while (!p->xoff && p->in.len > 0) {
        uint8_t b = queue_pop(&p->in);
        p->rx_bytes++;
        if (f)
            framer_push(f, b);
        else
            op_push(b);
        if (p->record_in)
            fputc(b, p->record_in);
        avr_raise_irq(p->input, b);
    }
}

static void on_mark(avr_t *avr, avr_io_addr_t addr, uint8_t v, void *param)
{
    (void)addr;
    (void)param;
    if (v >= MARKERS)
        return;
    stamp[v] = avr->cycle;
    if (v == 1) {
        seen = 1u << 1;
        return;
    }
    seen |= 1u << v;
    if (v == 0 && (seen & ~(1u << 1 | 1u << 0))) {
        steps++;
        printf("step");
        for (unsigned k = 2; k < MARKERS; k++)
            if (seen & (1u << k))
                printf(" %u:%llu", k, (unsigned long long)(stamp[k] - stamp[1]));
        printf(" 0:%llu\n", (unsigned long long)(stamp[0] - stamp[1]));
        seen = 0;
    }
}

static void on_out(avr_t *avr, avr_io_addr_t addr, uint8_t v, void *param)
{
    (void)avr;
    (void)addr;
    (void)param;
    printf("out %u\n", v);
}

static void on_panic(avr_t *avr, avr_io_addr_t addr, uint8_t v, void *param)
{
    (void)avr;
    (void)addr;
    (void)param;
    panicked = v;
}

static double wall_seconds(const struct timespec *t0)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)(t.tv_sec - t0->tv_sec) + (double)(t.tv_nsec - t0->tv_nsec) / 1e9;
}

static int connect_to(const char *hostport)
{
    char host[256];
    const char *colon = strrchr(hostport, ':');
    if (!colon || colon == hostport || (size_t)(colon - hostport) >= sizeof host) {
        fprintf(stderr, "hil_harness: `%s` is not HOST:PORT\n", hostport);
        return -1;
    }
    memcpy(host, hostport, (size_t)(colon - hostport));
    host[colon - hostport] = 0;
    struct addrinfo hints, *res, *ai;
    memset(&hints, 0, sizeof hints);
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    int err = getaddrinfo(host, colon + 1, &hints, &res);
    if (err != 0) {
        fprintf(stderr, "hil_harness: %s: %s\n", hostport, gai_strerror(err));
        return -1;
    }
    int fd = -1;
    for (ai = res; ai; ai = ai->ai_next) {
        fd = socket(ai->ai_family, ai->ai_socktype, ai->ai_protocol);
        if (fd < 0)
            continue;
        if (connect(fd, ai->ai_addr, ai->ai_addrlen) == 0)
            break;
        close(fd);
        fd = -1;
    }
    freeaddrinfo(res);
    if (fd < 0) {
        fprintf(stderr, "hil_harness: cannot connect to %s: %s\n", hostport, strerror(errno));
        return -1;
    }
    int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
    return fd;
}

/* Moves bytes between the socket and the queues; 0 once the peer closed. */
static int pump_socket(int fd, struct port *p)
{
    struct queue *to_avr = &p->in, *from_avr = &p->out;
    uint8_t buf[512];
    while (to_avr->len + sizeof buf <= QUEUE) {
        ssize_t n = recv(fd, buf, sizeof buf, 0);
        if (n == 0)
            return 0;
        if (n < 0) {
            if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)
                break;
            return 0;
        }
        for (ssize_t i = 0; i < n; i++)
            queue_push(to_avr, buf[i]);
    }
    while (from_avr->len > 0) {
        size_t run = from_avr->len;
        if (from_avr->head + run > QUEUE)
            run = QUEUE - from_avr->head;
        ssize_t n = send(fd, from_avr->buf + from_avr->head, run, MSG_NOSIGNAL);
        if (n < 0) {
            if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)
                break;
            return 0;
        }
        from_avr->head = (from_avr->head + (size_t)n) % QUEUE;
        from_avr->len -= (size_t)n;
    }
    return 1;
}

static void quiet_uart(avr_t *avr, char name)
{
    uint32_t flags = 0;
    avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS(name), &flags);
    flags &= ~(uint32_t)(AVR_UART_FLAG_STDIO | AVR_UART_FLAG_POLL_SLEEP);
    avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS(name), &flags);
}

static FILE *open_record(const char *prefix, const char *ext)
{
    char name[4096];
    snprintf(name, sizeof name, "%s.%s", prefix, ext);
    FILE *f = fopen(name, "wb");
    if (!f)
        fprintf(stderr, "hil_harness: cannot write %s: %s\n", name, strerror(errno));
    return f;
}

static int usage(const char *argv0)
{
    fprintf(stderr, "usage: %s [-m MCU] [-r PREFIX] [-o HOST:PORT] FIRMWARE.elf HOST:PORT SECONDS\n",
            argv0);
    return 2;
}

int main(int argc, char **argv)
{
    const char *record = NULL;
    const char *mcu = "atmega1284p";
    const char *operator_addr = NULL;
    int opt;
    while ((opt = getopt(argc, argv, "m:r:o:")) != -1) {
        if (opt == 'r')
            record = optarg;
        else if (opt == 'o')
            operator_addr = optarg;
        else if (opt == 'm')
            mcu = optarg;
        else
            return usage(argv[0]);
    }
    if (argc - optind != 3)
        return usage(argv[0]);
    argv += optind - 1;
    char *end;
    double seconds = strtod(argv[3], &end);
    if (*end != 0 || !(seconds > 0.0) || seconds > 86400.0) {
        fprintf(stderr, "hil_harness: SECONDS must be a number in (0, 86400], got `%s`\n", argv[3]);
        return 2;
    }
    if (record) {
        port0.record_in = open_record(record, "rx");
        port0.record_out = open_record(record, "tx");
        record_op = open_record(record, "op");
        if (!port0.record_in || !port0.record_out || !record_op)
            return 2;
        if (operator_addr) {
            port1.record_in = open_record(record, "opin");
            if (!port1.record_in)
                return 2;
        }
    }
    elf_firmware_t fw;
    memset(&fw, 0, sizeof fw);
    if (elf_read_firmware(argv[1], &fw) != 0) {
        fprintf(stderr, "hil_harness: cannot read %s\n", argv[1]);
        return 2;
    }
    avr_t *avr = avr_make_mcu_by_name(mcu);
    if (!avr) {
        fprintf(stderr, "hil_harness: simavr has no %s\n", mcu);
        return 2;
    }
    avr_init(avr);
    the_avr = avr;
    avr_to_robot.vel2_lines = 1;
    avr->log = LOG_ERROR;
    avr_load_firmware(avr, &fw);
    avr->frequency = F_CPU;

    int fd = -1;
    if (strcmp(argv[2], "none") != 0) {
        fd = connect_to(argv[2]);
        if (fd < 0)
            return 2;
    }
    int fd1 = -1;
    if (operator_addr) {
        fd1 = connect_to(operator_addr);
        if (fd1 < 0)
            return 2;
    }

    quiet_uart(avr, '0');
    quiet_uart(avr, '1');
    port0.input = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
    port1.input = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('1'), UART_IRQ_INPUT);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT),
                            on_uart0_out, NULL);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XON),
                            on_xon, &port0);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XOFF),
                            on_xoff, &port0);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('1'), UART_IRQ_OUTPUT),
                            on_uart1_out, NULL);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('1'), UART_IRQ_OUT_XON),
                            on_xon, &port1);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('1'), UART_IRQ_OUT_XOFF),
                            on_xoff, &port1);
    avr_register_io_write(avr, ADDR_GPIOR0, on_out, NULL);
    avr_register_io_write(avr, ADDR_GPIOR1, on_mark, NULL);
    avr_register_io_write(avr, ADDR_GPIOR2, on_panic, NULL);

    const avr_cycle_count_t total = (avr_cycle_count_t)(seconds * (double)F_CPU);
    const uint16_t ramend = (uint16_t)avr->ramend;
    uint16_t min_sp = ramend;
    int sp_live = 0;
    double max_lag = 0.0;
    int code = 0;
    struct timespec t0;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    avr_cycle_count_t next_slice = 0;
    while (avr->cycle < total) {
        int state = avr_run(avr);
        if (state == cpu_Done || state == cpu_Crashed) {
            fprintf(stderr, "hil_harness: the AVR stopped (state %d) at cycle %llu\n", state,
                    (unsigned long long)avr->cycle);
            code = 3;
            break;
        }
        uint16_t sp = (uint16_t)(avr->data[ADDR_SPL] | avr->data[ADDR_SPH] << 8);
        if (sp_live) {
            if (sp < min_sp)
                min_sp = sp;
        } else if (sp == ramend) {
            sp_live = 1; /* the start-up code has set SP */
        }
        if (panicked == 0)
            break;
        if (panicked > 0) {
            fprintf(stderr, "hil_harness: the firmware panicked (GPIOR2 = %d) at cycle %llu\n",
                    panicked, (unsigned long long)avr->cycle);
            code = 4;
            break;
        }
        if (avr->cycle < next_slice)
            continue;
        next_slice = avr->cycle + SLICE;
        if (fd >= 0 && !pump_socket(fd, &port0)) {
            fprintf(stderr, "hil_harness: the robot closed the connection at %.3f s\n",
                    (double)avr->cycle / (double)F_CPU);
            code = 1;
            break;
        }
        if (fd1 >= 0 && !pump_socket(fd1, &port1)) {
            fprintf(stderr, "hil_harness: the operator closed the connection at %.3f s\n",
                    (double)avr->cycle / (double)F_CPU);
            code = 1;
            break;
        }
        feed_uart(&port0, &robot_to_avr);
        if (fd1 >= 0)
            feed_uart(&port1, NULL);
        double sim = (double)avr->cycle / (double)F_CPU;
        double wall = wall_seconds(&t0);
        if (sim > wall) {
            double ahead = sim - wall;
            struct timespec d = {(time_t)ahead, (long)((ahead - (double)(time_t)ahead) * 1e9)};
            nanosleep(&d, NULL);
        } else if (wall - sim > max_lag) {
            max_lag = wall - sim;
        }
    }
    if (fd >= 0) {
        pump_socket(fd, &port0);
        close(fd);
    }
    if (fd1 >= 0) {
        pump_socket(fd1, &port1);
        close(fd1);
    }
    if (record) {
        fclose(port0.record_in);
        fclose(port0.record_out);
        fclose(record_op);
        if (port1.record_in)
            fclose(port1.record_in);
    }
    double wall = wall_seconds(&t0);
    printf("cycles %llu simulated %.3f s\n", (unsigned long long)avr->cycle,
           (double)avr->cycle / (double)F_CPU);
    printf("wall %.3f s\n", wall);
    printf("lag max %.3f ms\n", max_lag * 1e3);
    printf("usart0 rx %llu tx %llu dropped %llu\n", port0.rx_bytes, port0.tx_bytes, port0.dropped);
    printf("usart1 rx %llu tx %llu dropped %llu operator_frames %llu\n", port1.rx_bytes, tx1_bytes,
           fd1 >= 0 ? port1.dropped : 0ULL, op_frames);
    printf("robot packets %llu sips %llu bad_checksum %llu\n", robot_to_avr.packets,
           robot_to_avr.by_type[0x32] + robot_to_avr.by_type[0x33], robot_to_avr.bad_checksum);
    printf("avr packets %llu vel2 %llu pulse %llu bad_checksum %llu\n", avr_to_robot.packets,
           avr_to_robot.by_type[32], avr_to_robot.by_type[0], avr_to_robot.bad_checksum);
    printf("stack ramend %u min_sp %u high_water %u\n", ramend, min_sp,
           (unsigned)(ramend - min_sp));
    printf("steps %llu\n", steps);
    fflush(stdout);
    return code;
}
