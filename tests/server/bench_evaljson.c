/* bench_evaljson.c: the evaluate codec's time per request body
 * (sl_evaljson_handle: parse, evaluate, write the answer), in this thread's
 * CPU time, which other jobs on a shared machine move little: a benchmark,
 * not a test (the answers' bytes are test_eval_answers'). Usage:
 * bench_evaljson [FILE (default docs/examples/rfs_state.json)] [N (200000)]
 * [sweep]; prints us per body, median of 5 runs, and the answer's size. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "evaljson.h"

#define RUNS 5

static double cpu_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv) {
    const char *path = argc > 1 ? argv[1] : SL_SOURCE_DIR "/docs/examples/rfs_state.json";
    long n = argc > 2 ? strtol(argv[2], NULL, 10) : 200000;
    int sweep = argc > 3 && !strcmp(argv[3], "sweep");
    if (argc > 4 || n <= 0 || n > 100000000) {
        fprintf(stderr, "usage: bench_evaljson [FILE] [N (1 .. 100000000)] [sweep]\n");
        return 2;
    }
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "bench_evaljson: cannot open %s\n", path);
        return 1;
    }
    static char body[1 << 20];
    size_t len = fread(body, 1, sizeof body, f);
    fclose(f);
    char *out = NULL;
    int status = sl_evaljson_handle(body, len, sweep, &out);
    size_t answer = out ? strlen(out) : 0;
    free(out);
    double t[RUNS];
    for (int r = 0; r < RUNS; r++) {
        double t0 = cpu_s();
        for (long i = 0; i < n; i++) {
            sl_evaljson_handle(body, len, sweep, &out);
            free(out);
        }
        t[r] = (cpu_s() - t0) / (double)n * 1e6;
    }
    qsort(t, RUNS, sizeof t[0], cmp_double);
    printf("%s%s: status %d, answer %zu bytes, %.3f us a body (median of %d runs of %ld; "
           "min %.3f)\n",
           path, sweep ? " (sweep)" : "", status, answer, t[RUNS / 2], RUNS, n, t[0]);
    return 0;
}
