/*
 * Host timing of C evaluators of the paper's controller, all with the
 * interface of the generated p3dx.h, linked under distinct names
 * (-Dp3dx_eval=...): the generated C (inline and table strategies) and the
 * hand-written float C. Reads the input list ("e de" lines) from argv[1];
 * writes each evaluator's outputs to argv[2]/NAME.out ("v_l v_r" lines)
 * and prints "NAME NS" (best of 7 rounds, ns per evaluation).
 */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "p3dx.h"

p3dx_outputs p3dx_eval_inline(p3dx_inputs in);
p3dx_outputs p3dx_eval_table(p3dx_inputs in);
p3dx_outputs p3dx_eval_float(p3dx_inputs in);

typedef p3dx_outputs (*eval_fn)(p3dx_inputs);

static double now_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e9 + (double)t.tv_nsec;
}

static volatile long sink;

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: %s INPUTS OUTDIR\n", argv[0]);
        return 2;
    }
    FILE *f = fopen(argv[1], "r");
    if (!f) {
        perror(argv[1]);
        return 2;
    }
    static p3dx_inputs list[100000];
    int n = 0, e, de;
    while (n < 100000 && fscanf(f, "%d %d", &e, &de) == 2) {
        list[n].e = (int16_t)e;
        list[n].de = (int16_t)de;
        n++;
    }
    fclose(f);
    const char *names[3] = {"c_inline", "c_table", "c_float_by_hand"};
    eval_fn fns[3] = {p3dx_eval_inline, p3dx_eval_table, p3dx_eval_float};
    for (int k = 0; k < 3; k++) {
        char path[4096];
        snprintf(path, sizeof path, "%s/%s.out", argv[2], names[k]);
        FILE *o = fopen(path, "w");
        if (!o) {
            perror(path);
            return 2;
        }
        for (int i = 0; i < n; i++) {
            p3dx_outputs y = fns[k](list[i]);
            fprintf(o, "%d %d\n", y.v_l, y.v_r);
        }
        fclose(o);
        double best = 1e30;
        const int rounds = 2000;
        for (int rep = 0; rep < 7; rep++) {
            long acc = 0;
            double t0 = now_ns();
            for (int r = 0; r < rounds; r++) {
                for (int i = 0; i < n; i++) {
                    p3dx_outputs y = fns[k](list[i]);
                    acc += y.v_l + y.v_r;
                }
            }
            double t = (now_ns() - t0) / ((double)rounds * n);
            sink = acc;
            if (t < best) {
                best = t;
            }
        }
        printf("%s %.3f\n", names[k], best);
    }
    return 0;
}
