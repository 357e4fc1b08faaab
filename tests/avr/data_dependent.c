/*
 * A deliberately data-dependent p3dx_eval, linked into tests/avr/golden.c
 * in place of the generated source: its loop runs (e & 15) times, so its
 * cycle count varies over the input list. The simavr test uses it to show
 * that its constancy check fails when it must.
 */
#include <stdint.h>

#include "p3dx.h"

p3dx_outputs p3dx_eval(p3dx_inputs x)
{
    p3dx_outputs y;
    volatile int16_t acc = 0;
    for (int16_t k = 0; k < (x.e & 15); k++) {
        acc += x.de;
    }
    y.v_l = acc;
    y.v_r = x.de;
    return y;
}
