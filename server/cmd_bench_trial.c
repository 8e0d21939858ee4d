/* cmd_bench_trial.c: `strikelab bench-trial [--repeat N] [--json]`: time a
 * 10 s synthetic treadmill trial (100 Hz points, 1000 Hz analog, 2 plates)
 * from its C3D bytes in memory to analysed strikes (read, SHA-256 of the
 * input, pipeline), median and minimum of N runs on one core. Target: under
 * 10 ms. Two rounds: with the C library's default allocator settings
 * (every large buffer is a fresh mmap, so each run pays its page faults),
 * and "steady" with glibc's mmap threshold raised so freed buffers are
 * reused, as in a long-running server. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif

#include "commands.h"
#include "strikelab/pipeline.h"
#include "strikelab/readers.h"

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

typedef struct round_result {
    double med[4], min[4]; /* read, sha256, analyse, total (ms) */
    int strikes, ok;
} round_result;

static int run_round(round_result *res, const uint8_t *bytes, size_t n, int repeat,
                     const sl_model *m, const sl_pipeline_options *o) {
    double *t[4];
    for (int k = 0; k < 4; k++)
        t[k] = malloc((size_t)repeat * sizeof(double));
    int rc = 0;
    sl_error e;
    for (int r = 0; r < repeat && !rc; r++) {
        if (!t[0] || !t[1] || !t[2] || !t[3]) {
            rc = 1;
            break;
        }
        sl_trial tr;
        sl_trial_init(&tr);
        sl_analysis a;
        sl_analysis_init(&a);
        double t0 = now();
        if (sl_read_any(&tr, bytes, n, "bench.c3d", &e)) {
            fprintf(stderr, "strikelab bench-trial: %s\n", e.message);
            rc = 1;
            break;
        }
        double t1 = now();
        sl_analysis_add_input(&a, "bench.c3d", bytes, n, NULL);
        double t2 = now();
        if (sl_pipeline_analyze(&a, &tr, m, o, &e)) {
            fprintf(stderr, "strikelab bench-trial: %s\n", e.message);
            sl_trial_free(&tr);
            rc = 1;
            break;
        }
        double t3 = now();
        t[0][r] = t1 - t0;
        t[1][r] = t2 - t1;
        t[2][r] = t3 - t2;
        t[3][r] = t3 - t0;
        res->strikes = a.nstrikes;
        res->ok = 0;
        for (int k = 0; k < a.nstrikes; k++)
            res->ok += a.strikes[k].status == SL_STRIKE_OK;
        sl_analysis_free(&a);
        sl_trial_free(&tr);
    }
    for (int k = 0; k < 4; k++) {
        if (!rc) {
            qsort(t[k], (size_t)repeat, sizeof(double), cmp);
            res->med[k] = 1e3 * t[k][repeat / 2];
            res->min[k] = 1e3 * t[k][0];
        }
        free(t[k]);
    }
    return rc;
}

int sl_cmd_bench_trial(int argc, char **argv) {
    int repeat = 21, json = 0;
    for (int i = 0; i < argc; i++) {
        if (!strcmp(argv[i], "--json"))
            json = 1;
        else if (!strcmp(argv[i], "--repeat") && i + 1 < argc) {
            char *end;
            long r = strtol(argv[++i], &end, 10);
            if (*end || r < 1 || r > 10000) {
                fprintf(stderr, "strikelab bench-trial: --repeat 1..10000\n");
                return 2;
            }
            repeat = (int)r;
        } else {
            fprintf(stderr, "usage: strikelab bench-trial [--repeat N] [--json]\n");
            return 2;
        }
    }
    sl_synth_params p;
    sl_synth_params_default(&p);
    p.duration = 10.0;
    p.treadmill = 1;
    p.nplates = 2;
    p.noise_mm = 1.0;
    p.force_noise_n = 3.0;
    uint8_t *bytes;
    size_t n;
    sl_error e;
    if (sl_synth_generate(&bytes, &n, &p, SL_SYNTH_C3D, NULL, &e)) {
        fprintf(stderr, "strikelab bench-trial: %s\n", e.message);
        return 1;
    }
    sl_model m;
    sl_model_default(&m);
    sl_pipeline_options o;
    sl_pipeline_options_default(&o);
    o.belt_speed = p.speed;
    round_result cold, steady;
    memset(&cold, 0, sizeof cold);
    memset(&steady, 0, sizeof steady);
    int rc = run_round(&cold, bytes, n, repeat, &m, &o);
#ifdef __GLIBC__
    mallopt(M_MMAP_THRESHOLD, 256 << 20);
    mallopt(M_TRIM_THRESHOLD, 512 << 20);
#endif
    if (!rc)
        rc = run_round(&steady, bytes, n, repeat, &m, &o);
    free(bytes);
    if (rc)
        return 1;
    static const char *const name[4] = {"read_ms", "sha256_ms", "analyse_ms", "total_ms"};
    if (json) {
        printf("{\"bytes\": %zu, \"strikes\": %d, \"strikes_ok\": %d, \"repeat\": %d, "
               "\"target_ms\": 10",
               n, steady.strikes, steady.ok, repeat);
        const round_result *rr[2] = {&cold, &steady};
        const char *rn[2] = {"default_malloc", "steady"};
        for (int k = 0; k < 2; k++) {
            printf(", \"%s\": {", rn[k]);
            for (int j = 0; j < 4; j++)
                printf("%s\"%s\": %.3f, \"%s_min\": %.3f", j ? ", " : "", name[j], rr[k]->med[j],
                       name[j], rr[k]->min[j]);
            printf("}");
        }
        printf("}\n");
    } else {
        printf("bench-trial: 10 s treadmill trial, 100 Hz points, 1000 Hz analog, 2 plates "
               "(%zu bytes of C3D), %d strikes (%d analysed); ms, median (min) of %d\n",
               n, steady.strikes, steady.ok, repeat);
        printf("  %-15s %15s %15s %15s %15s\n", "", "read", "sha256", "analyse", "total");
        const round_result *rr[2] = {&cold, &steady};
        const char *rn[2] = {"default malloc", "steady"};
        for (int k = 0; k < 2; k++) {
            printf("  %-15s", rn[k]);
            for (int j = 0; j < 4; j++) {
                char cell[40];
                snprintf(cell, sizeof cell, "%.2f (%.2f)", rr[k]->med[j], rr[k]->min[j]);
                printf(" %15s", cell);
            }
            printf("\n");
        }
        printf("  target: total < 10 ms on one core\n");
    }
    return 0;
}
