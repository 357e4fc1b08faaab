/*
 * A libsimavr harness for the AVR golden runs and benchmarks: loads an ELF
 * into a simulated ATmega328P at 16 MHz and runs it to the end.
 *
 * The program talks through three general-purpose I/O registers:
 *   GPIOR0  output bytes, printed as "out N" (N unsigned decimal);
 *   GPIOR1  markers: 1 starts an interval, 2 ends it; each interval's length
 *           in cycles is printed as "cycles N";
 *   GPIOR2  exit: the value written is the harness's exit code.
 * Other lines on stdout (simavr's loader talks there) start differently.
 * A program that crashes, sleeps with interrupts off or runs longer than
 * the cycle limit without writing GPIOR2 exits with code 3.
 *
 * usage: harness [-l CYCLE_LIMIT] FILE.elf
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>

/* Data-space addresses of GPIOR0..2 on the ATmega328P. */
#define ADDR_GPIOR0 0x3E
#define ADDR_GPIOR1 0x4A
#define ADDR_GPIOR2 0x4B

static int finished = 0;
static int exit_code = 3;
static avr_cycle_count_t started = 0;
static int in_interval = 0;

static void on_out(avr_t *avr, avr_io_addr_t addr, uint8_t v, void *param)
{
    (void)avr;
    (void)addr;
    (void)param;
    printf("out %u\n", v);
}

static void on_mark(avr_t *avr, avr_io_addr_t addr, uint8_t v, void *param)
{
    (void)addr;
    (void)param;
    if (v == 1) {
        started = avr->cycle;
        in_interval = 1;
    } else if (v == 2 && in_interval) {
        printf("cycles %llu\n", (unsigned long long)(avr->cycle - started));
        in_interval = 0;
    }
}

static void on_exit_port(avr_t *avr, avr_io_addr_t addr, uint8_t v, void *param)
{
    (void)avr;
    (void)addr;
    (void)param;
    exit_code = v;
    finished = 1;
}

int main(int argc, char **argv)
{
    unsigned long long limit = 2000000000ULL;
    int opt;
    while ((opt = getopt(argc, argv, "l:")) != -1) {
        switch (opt) {
        case 'l':
            limit = strtoull(optarg, NULL, 10);
            break;
        default:
            fprintf(stderr, "usage: %s [-l CYCLE_LIMIT] FILE.elf\n", argv[0]);
            return 2;
        }
    }
    if (optind + 1 != argc) {
        fprintf(stderr, "usage: %s [-l CYCLE_LIMIT] FILE.elf\n", argv[0]);
        return 2;
    }
    elf_firmware_t fw;
    memset(&fw, 0, sizeof fw);
    if (elf_read_firmware(argv[optind], &fw) != 0) {
        fprintf(stderr, "harness: cannot read %s\n", argv[optind]);
        return 2;
    }
    avr_t *avr = avr_make_mcu_by_name("atmega328p");
    if (!avr) {
        fprintf(stderr, "harness: simavr has no atmega328p\n");
        return 2;
    }
    avr_init(avr);
    avr->log = LOG_ERROR;
    avr_load_firmware(avr, &fw);
    avr->frequency = 16000000;
    avr_register_io_write(avr, ADDR_GPIOR0, on_out, NULL);
    avr_register_io_write(avr, ADDR_GPIOR1, on_mark, NULL);
    avr_register_io_write(avr, ADDR_GPIOR2, on_exit_port, NULL);
    while (!finished) {
        int state = avr_run(avr);
        if (state == cpu_Done || state == cpu_Crashed) {
            fprintf(stderr, "harness: the program stopped (state %d) without an exit code\n", state);
            break;
        }
        if (avr->cycle > limit) {
            fprintf(stderr, "harness: cycle limit %llu reached\n", limit);
            break;
        }
    }
    fflush(stdout);
    fprintf(stderr, "harness: %llu cycles, exit %d\n", (unsigned long long)avr->cycle, exit_code);
    return exit_code;
}
