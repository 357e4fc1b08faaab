/*
 * AVR golden run of the paper's controller: evaluates every input of
 * golden_inputs.h (written by the test) with p3dx_eval, each evaluation
 * between two markers, and sends both outputs as little-endian bytes. The
 * first interval has the same data movement and no evaluation: the
 * markers' and the copies' own cost. Built with avr-gcc, run by harness.c.
 */
#include <stdint.h>
#include <avr/io.h>
#include <avr/pgmspace.h>

#include "p3dx.h"
#include "golden_inputs.h"

static volatile int16_t vin[2];
static volatile int16_t vout[2];

static void put16(int16_t v)
{
    GPIOR0 = (uint8_t)v;
    GPIOR0 = (uint8_t)((uint16_t)v >> 8);
}

int main(void)
{
    vin[0] = 0;
    vin[1] = 0;
    GPIOR1 = 1;
    vout[0] = vin[0];
    vout[1] = vin[1];
    GPIOR1 = 2;
    for (uint16_t k = 0; k < GOLDEN_COUNT; k++) {
        vin[0] = (int16_t)pgm_read_word(&GOLDEN_INPUTS[k][0]);
        vin[1] = (int16_t)pgm_read_word(&GOLDEN_INPUTS[k][1]);
        GPIOR1 = 1;
        p3dx_inputs x;
        x.e = vin[0];
        x.de = vin[1];
        p3dx_outputs y = p3dx_eval(x);
        vout[0] = y.v_l;
        vout[1] = y.v_r;
        GPIOR1 = 2;
        put16(vout[0]);
        put16(vout[1]);
    }
    GPIOR2 = 0;
    for (;;) {
    }
}
