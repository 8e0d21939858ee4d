/* cmd_bench_trial.c: `strikelab bench-trial [--repeat N] [--json]`: time a
 * 10 s synthetic treadmill trial (100 Hz points, 1000 Hz analog, 2 plates)
 * from its C3D bytes in memory to analysed strikes (read + pipeline),
 * median of N runs on one core. Target: under 10 ms. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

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
    double *tr = malloc((size_t)repeat * sizeof *tr), *ta = malloc((size_t)repeat * sizeof *ta);
    double *tt = malloc((size_t)repeat * sizeof *tt), *ts = malloc((size_t)repeat * sizeof *ts);
    int nstrikes = 0, nok = 0, rc = 0;
    for (int r = 0; r < repeat && tr && ta && tt && ts; r++) {
        sl_trial t;
        sl_trial_init(&t);
        sl_analysis a;
        sl_analysis_init(&a);
        double t0 = now();
        if (sl_read_any(&t, bytes, n, "bench.c3d", &e)) {
            fprintf(stderr, "strikelab bench-trial: %s\n", e.message);
            rc = 1;
            break;
        }
        double t1 = now();
        sl_analysis_add_input(&a, "bench.c3d", bytes, n, NULL);
        double th = now();
        ts[r] = th - t1;
        if (sl_pipeline_analyze(&a, &t, &m, &o, &e)) {
            fprintf(stderr, "strikelab bench-trial: %s\n", e.message);
            sl_trial_free(&t);
            rc = 1;
            break;
        }
        double t2 = now();
        tr[r] = t1 - t0;
        ta[r] = t2 - th;
        tt[r] = t2 - t0;
        nstrikes = a.nstrikes;
        nok = 0;
        for (int k = 0; k < a.nstrikes; k++)
            nok += a.strikes[k].status == SL_STRIKE_OK;
        sl_analysis_free(&a);
        sl_trial_free(&t);
    }
    if (!rc && tr && ta && tt && ts) {
        qsort(ts, (size_t)repeat, sizeof *ts, cmp);
        qsort(tr, (size_t)repeat, sizeof *tr, cmp);
        qsort(ta, (size_t)repeat, sizeof *ta, cmp);
        qsort(tt, (size_t)repeat, sizeof *tt, cmp);
        double mh = ts[repeat / 2] * 1e3, mr = tr[repeat / 2] * 1e3, ma = ta[repeat / 2] * 1e3, mt = tt[repeat / 2] * 1e3;
        if (json)
            printf("{\"bytes\": %zu, \"strikes\": %d, \"strikes_ok\": %d, \"read_ms\": %.3f, \"sha256_ms\": %.3f, "
                   "\"analyse_ms\": %.3f, \"total_ms\": %.3f, \"repeat\": %d, \"target_ms\": 10}\n",
                   n, nstrikes, nok, mr, mh, ma, mt, repeat);
        else
            printf("bench-trial: 10 s treadmill trial, 100 Hz points, 1000 Hz analog, 2 plates "
                   "(%zu bytes of C3D)\n  %d strikes (%d analysed)\n  read %.3f ms + SHA-256 %.3f ms + "
                   "analyse %.3f ms = %.3f ms (median of %d; target < 10 ms)\n",
                   n, nstrikes, nok, mr, mh, ma, mt, repeat);
    } else if (!rc) {
        fprintf(stderr, "strikelab bench-trial: out of memory\n");
        rc = 1;
    }
    free(tr);
    free(ta);
    free(tt);
    free(ts);
    free(bytes);
    return rc;
}
