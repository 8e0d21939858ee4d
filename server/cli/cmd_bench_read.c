/* cmd_bench_read.c: `strikelab bench-read [--json] [--cold] [-n N]
 * [--dir DIR] [FILE...]`: reader throughput. Each file is loaded into memory once, then
 * parsed N times (default 30) with sl_read_any (the trial freed each time:
 * the figure includes allocation, decoding, scaling and force-plate
 * computation); per file the median time gives MB/s (1 MB = 1e6 bytes of
 * input), then the median of the per-file figures and the aggregate (all
 * bytes / sum of the medians). Without FILE, every .c3d under DIR
 * (default /work/shared/data/real).
 *
 * Warm (default): glibc is told to keep freed memory (mallopt), so repeated
 * reads reuse pages and the figure is the reader's own work. --cold leaves
 * the allocator alone: big outputs then come from fresh pages on every read
 * (glibc maps and trims blocks of several MB), and the figure includes the
 * page faults, which are very expensive on some virtual machines. */
#include <cjson/cJSON.h>
#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <time.h>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "cli_file.h"
#include "commands.h"
#include "strikelab/readers.h"

#define MAX_FILES 512

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *x, int n) {
    qsort(x, (size_t)n, sizeof *x, cmp_double);
    return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

static int cmp_str(const void *a, const void *b) {
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* every *.c3d (any case) under dir, depth-first, at most MAX_FILES */
static void find_c3d(const char *dir, char **out, int *n, int depth) {
    if (depth > 8)
        return;
    DIR *d = opendir(dir);
    if (!d)
        return;
    struct dirent *e;
    while ((e = readdir(d)) && *n < MAX_FILES) {
        if (e->d_name[0] == '.')
            continue;
        char path[4096];
        int k = snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        if (k < 0 || (size_t)k >= sizeof path)
            continue;
        struct stat st;
        if (stat(path, &st))
            continue;
        size_t len = strlen(e->d_name);
        if (S_ISDIR(st.st_mode))
            find_c3d(path, out, n, depth + 1);
        else if (S_ISREG(st.st_mode) && len > 4 && !strcasecmp(e->d_name + len - 4, ".c3d"))
            out[(*n)++] = strdup(path);
    }
    closedir(d);
}

static void usage(FILE *f) {
    fprintf(f, "usage: strikelab bench-read [--json] [--cold] [-n N] [--dir DIR] [FILE...]\n"
               "  reader throughput (MB/s) per file, median of N reads (default 30);\n"
               "  without FILE, every .c3d under DIR (default /work/shared/data/real);\n"
               "  --cold: fresh pages for every read (allocator defaults)\n");
}

int sl_cmd_bench_read(int argc, char **argv) {
    int json = 0, reps = 30, cold = 0;
    const char *dir = "/work/shared/data/real";
    char *files[MAX_FILES];
    int nfiles = 0, owned = 0;
    for (int i = 0; i < argc; i++) {
        if (!strcmp(argv[i], "--json"))
            json = 1;
        else if (!strcmp(argv[i], "--cold"))
            cold = 1;
        else if (!strcmp(argv[i], "-n") && i + 1 < argc) {
            char *end;
            long v = strtol(argv[++i], &end, 10);
            if (*end || v < 1 || v > 100000) {
                fprintf(stderr, "strikelab bench-read: -n wants a count from 1 to 100000\n");
                return 2;
            }
            reps = (int)v;
        } else if (!strcmp(argv[i], "--dir") && i + 1 < argc)
            dir = argv[++i];
        else if (!strcmp(argv[i], "-h") || !strcmp(argv[i], "--help")) {
            usage(stdout);
            return 0;
        } else if (argv[i][0] == '-') {
            usage(stderr);
            return 2;
        } else if (nfiles < MAX_FILES)
            files[nfiles++] = argv[i];
    }
    if (nfiles == 0) {
        find_c3d(dir, files, &nfiles, 0);
        owned = 1;
        qsort(files, (size_t)nfiles, sizeof *files, cmp_str);
        if (nfiles == 0) {
            fprintf(stderr, "strikelab bench-read: no .c3d file under %s\n", dir);
            return 1;
        }
    }
#if defined(__GLIBC__)
    if (!cold) {
        mallopt(M_MMAP_THRESHOLD, 32 << 20);
        mallopt(M_TRIM_THRESHOLD, 256 << 20);
    }
#endif
    double *t = malloc(sizeof *t * (size_t)reps);
    double *mbs = malloc(sizeof *mbs * (size_t)nfiles);
    if (!t || !mbs) {
        free(t);
        free(mbs);
        return 1;
    }
    cJSON *root = cJSON_CreateObject(), *arr = cJSON_AddArrayToObject(root, "files");
    cJSON_AddNumberToObject(root, "reads", reps);
    cJSON_AddBoolToObject(root, "cold", cold);
    if (!json)
        printf("%-60s %10s %10s %9s\n", "file", "bytes", "ms", "MB/s");
    double total_bytes = 0, total_s = 0;
    int nok = 0, status = 0;
    for (int f = 0; f < nfiles; f++) {
        size_t n = 0;
        uint8_t *d = NULL;
        sl_error le;
        if (sl_cli_read_file(files[f], &d, &n, &le)) {
            fprintf(stderr, "strikelab bench-read: %s\n", le.message);
            status = 1;
            continue;
        }
        sl_error e;
        int rc = 0;
        for (int r = 0; r < reps && !rc; r++) {
            sl_trial tr;
            sl_trial_init(&tr);
            double t0 = now_s();
            rc = sl_read_any(&tr, d, n, files[f], &e);
            t[r] = now_s() - t0;
            sl_trial_free(&tr);
        }
        free(d);
        if (rc) {
            fprintf(stderr, "strikelab bench-read: %s\n", e.message);
            status = 1;
            continue;
        }
        double med = median(t, reps);
        double rate = (double)n / med / 1e6;
        mbs[nok++] = rate;
        total_bytes += (double)n;
        total_s += med;
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "file", files[f]);
        cJSON_AddNumberToObject(o, "bytes", (double)n);
        cJSON_AddNumberToObject(o, "ms_median", med * 1e3);
        cJSON_AddNumberToObject(o, "mb_per_s", rate);
        cJSON_AddItemToArray(arr, o);
        if (!json)
            printf("%-60s %10zu %10.3f %9.0f\n", files[f], n, med * 1e3, rate);
    }
    double medrate = nok ? median(mbs, nok) : 0;
    double agg = total_s > 0 ? total_bytes / total_s / 1e6 : 0;
    cJSON_AddNumberToObject(root, "median_mb_per_s", medrate);
    cJSON_AddNumberToObject(root, "aggregate_mb_per_s", agg);
    if (json) {
        char *s = cJSON_Print(root);
        if (s) {
            puts(s);
            cJSON_free(s);
        }
    } else {
        printf("%s, median over %d files: %.0f MB/s; aggregate (all bytes / all time): %.0f MB/s\n",
               cold ? "cold" : "warm", nok, medrate, agg);
    }
    cJSON_Delete(root);
    free(t);
    free(mbs);
    if (owned)
        for (int f = 0; f < nfiles; f++)
            free(files[f]);
    return status;
}
