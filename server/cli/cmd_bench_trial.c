/* cmd_bench_trial.c: `strikelab bench-trial [--repeat N] [--json]
 * [--file RUN [--static STATIC]]`: time a 10 s synthetic treadmill trial
 * (100 Hz points, 1000 Hz analog, 2 plates) from its C3D bytes in memory to
 * analysed strikes (read, SHA-256 of the input, pipeline), median and minimum
 * of N runs on one core. Target: under 10 ms. With --file, a lab file
 * instead (and its static trial, read and hashed in the same timings), with
 * the default model and options as `strikelab analyze RUN --static STATIC`
 * uses them; target for the 30 s RBDS001 treadmill trial with its static:
 * under 50 ms. Two rounds: with the C library's default allocator settings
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

#include "cli_file.h"
#include "commands.h"
#include "strikelab/pipeline.h"
#include "strikelab/readers.h"
#include "strikelab/synth.h"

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

/* The input of one run: the trial's bytes and, optionally, its static's. */
typedef struct bench_input {
    const uint8_t *bytes, *sbytes; /* sbytes NULL: no static trial */
    size_t n, sn;
    const char *name, *sname;
} bench_input;

static int run_round(round_result *res, const bench_input *in, int repeat, const sl_model *m,
                     const sl_pipeline_options *o) {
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
        sl_trial tr, st;
        sl_trial_init(&tr);
        sl_trial_init(&st);
        sl_analysis a;
        sl_analysis_init(&a);
        double t0 = now();
        if (sl_read_any(&tr, in->bytes, in->n, in->name, &e) ||
            (in->sbytes && sl_read_any(&st, in->sbytes, in->sn, in->sname, &e))) {
            fprintf(stderr, "strikelab bench-trial: %s\n", e.message);
            sl_trial_free(&tr);
            rc = 1;
            break;
        }
        double t1 = now();
        if (sl_analysis_add_input(&a, in->name, in->bytes, in->n, &e) ||
            (in->sbytes && sl_analysis_add_input(&a, in->sname, in->sbytes, in->sn, &e))) {
            fprintf(stderr, "strikelab bench-trial: %s\n", e.message);
            sl_trial_free(&tr);
            sl_trial_free(&st);
            rc = 1;
            break;
        }
        double t2 = now();
        if (sl_pipeline_analyze_with_static(&a, &tr, in->sbytes ? &st : NULL, m, o, &e)) {
            fprintf(stderr, "strikelab bench-trial: %s\n", e.message);
            sl_trial_free(&tr);
            sl_trial_free(&st);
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
        sl_trial_free(&st);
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

/* The whole of file path into *bytes (malloc'ed, the caller frees), 1 with a
 * message on stderr if it cannot be read. */
static int slurp(uint8_t **bytes, size_t *n, const char *path) {
    sl_error e;
    *bytes = NULL;
    *n = 0;
    if (sl_cli_read_file(path, bytes, n, &e) == SL_OK)
        return 0;
    fprintf(stderr, "strikelab bench-trial: %s\n", e.message);
    return 1;
}

int sl_cmd_bench_trial(int argc, char **argv) {
    int repeat = 21, json = 0;
    const char *file = NULL, *sfile = NULL;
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
        } else if (!strcmp(argv[i], "--file") && i + 1 < argc) {
            file = argv[++i];
        } else if (!strcmp(argv[i], "--static") && i + 1 < argc) {
            sfile = argv[++i];
        } else {
            fprintf(stderr, "usage: strikelab bench-trial [--repeat N] [--json] "
                            "[--file RUN [--static STATIC]]\n");
            return 2;
        }
    }
    if (sfile && !file) {
        fprintf(stderr, "strikelab bench-trial: --static needs --file RUN\n");
        return 2;
    }
    sl_model m;
    sl_model_default(&m);
    sl_pipeline_options o;
    sl_pipeline_options_default(&o);
    uint8_t *bytes = NULL, *sbytes = NULL;
    size_t n = 0, sn = 0;
    if (file) {
        if (slurp(&bytes, &n, file) || (sfile && slurp(&sbytes, &sn, sfile))) {
            free(bytes);
            return 1;
        }
    } else {
        sl_synth_params p;
        sl_synth_params_default(&p);
        p.duration = 10.0;
        p.treadmill = 1;
        p.nplates = 2;
        p.noise_mm = 1.0;
        p.force_noise_n = 3.0;
        sl_error e;
        if (sl_synth_generate(&bytes, &n, &p, SL_SYNTH_C3D, NULL, &e)) {
            fprintf(stderr, "strikelab bench-trial: %s\n", e.message);
            return 1;
        }
        o.belt_speed = p.speed;
    }
    bench_input in = {bytes, sbytes, n, sn, file ? file : "bench.c3d", sfile};
    double target = file ? 50.0 : 10.0;
    round_result cold, steady;
    memset(&cold, 0, sizeof cold);
    memset(&steady, 0, sizeof steady);
    int rc = run_round(&cold, &in, repeat, &m, &o);
#ifdef __GLIBC__
    mallopt(M_MMAP_THRESHOLD, 256 << 20);
    mallopt(M_TRIM_THRESHOLD, 512 << 20);
#endif
    if (!rc)
        rc = run_round(&steady, &in, repeat, &m, &o);
    free(bytes);
    free(sbytes);
    if (rc)
        return 1;
    static const char *const name[4] = {"read_ms", "sha256_ms", "analyse_ms", "total_ms"};
    if (json) {
        printf("{\"bytes\": %zu, \"strikes\": %d, \"strikes_ok\": %d, \"repeat\": %d, "
               "\"target_ms\": %g",
               n + sn, steady.strikes, steady.ok, repeat, target);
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
        if (file)
            printf("bench-trial: %s%s%s (%zu bytes), %d strikes (%d analysed); ms, median (min) "
                   "of %d\n",
                   file, sfile ? " with static " : "", sfile ? sfile : "", n + sn, steady.strikes,
                   steady.ok, repeat);
        else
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
        printf("  target: total < %g ms on one core\n", target);
    }
    return 0;
}
