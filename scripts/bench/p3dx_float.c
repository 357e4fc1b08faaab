/*
 * The paper's controller written by hand in float C, the baseline a user
 * would write without the compiler: Table 1 as printed, M = 150 mm for e
 * and 100 mm/s for e', singletons 100/200/300 mm/s, min AND, weighted
 * average (10)-(11). Same interface as the generated C (p3dx.h), so the
 * same harnesses time it on the host and on the ATmega328P.
 */
#include "p3dx.h"

static float clampf(float x, float lo, float hi)
{
    return x < lo ? lo : (x > hi ? hi : x);
}

static float minf(float a, float b)
{
    return a < b ? a : b;
}

/* Degrees of N, Z and P of Fig. 6 with width m: a strong partition. */
static void fuzzify(float x, float m, float mu[3])
{
    float t = clampf(x / m, -1.0f, 1.0f);
    mu[0] = t < 0.0f ? -t : 0.0f;
    mu[2] = t > 0.0f ? t : 0.0f;
    mu[1] = 1.0f - mu[0] - mu[2];
}

/* Table 1: rows e' (N, Z, P), columns e (N, Z, P); L, M, H = 0, 1, 2. */
static const unsigned char LEFT[3][3] = {{2, 0, 0}, {2, 1, 1}, {1, 1, 0}};
static const unsigned char RIGHT[3][3] = {{0, 2, 1}, {0, 1, 2}, {0, 2, 2}};
static const float SPEED[3] = {100.0f, 200.0f, 300.0f};

p3dx_outputs p3dx_eval(p3dx_inputs in)
{
    float mu_e[3], mu_d[3];
    fuzzify(clampf((float)in.e, -1000.0f, 1000.0f), 150.0f, mu_e);
    fuzzify(clampf((float)in.de, -500.0f, 500.0f), 100.0f, mu_d);
    float sum = 0.0f, left = 0.0f, right = 0.0f;
    for (int r = 0; r < 3; r++) {
        for (int c = 0; c < 3; c++) {
            float z = minf(mu_d[r], mu_e[c]);
            sum += z;
            left += z * SPEED[LEFT[r][c]];
            right += z * SPEED[RIGHT[r][c]];
        }
    }
    p3dx_outputs out;
    if (sum > 0.0f) {
        out.v_l = (int16_t)(left / sum + 0.5f);
        out.v_r = (int16_t)(right / sum + 0.5f);
    } else {
        out.v_l = 0;
        out.v_r = 0;
    }
    return out;
}
