/* cmd_serve.c: `strikelab serve`: the lab server (options, defaults). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "commands.h"
#include "http.h"

#ifndef SL_SOURCE_WEB
#define SL_SOURCE_WEB ""
#endif

static void usage(FILE *f) {
    fprintf(f,
            "usage: strikelab serve [--db PATH] [--port N] [--bind ADDR] [--web DIR]\n"
            "                       [--threads N] [--workers N] [--staging-max MIB]\n"
            "                       [--body-max MIB] [--hold-max MIB]\n"
            "                       [--allow-host NAME] [--no-demo]\n"
            "                       [--max-connections N] [--min-rate KIB] [--timings]\n"
            "  --db PATH     database file (default ./data/strikelab.db, created if needed)\n"
            "                or postgresql://USER@HOST/DB (password from PGPASSWORD or ~/.pgpass)\n"
            "  --port N      TCP port (default 8080; 0 picks a free one and prints it)\n"
            "  --bind ADDR   address (default 127.0.0.1); other than loopback needs users\n"
            "  --web DIR     front-end files (default web/dist or web/ if present)\n"
            "  --threads N   HTTP threads (default: the number of CPUs)\n"
            "  --workers N   analysis workers for long requests (default 2)\n"
            "  --queue-workers N  threads taking re-analysis jobs from the database's\n"
            "                queue (default 1; 0 when `strikelab worker`s do it all)\n"
            "  --staging-max MIB  disk for uploads in progress, all together (default 4096)\n"
            "  --allow-host NAME  a host name (Host, Origin) this server answers for,\n"
            "                besides loopback and the bound address (repeatable)\n"
            "  --trusted-proxy ADDR  a reverse proxy whose X-Forwarded-For names the\n"
            "                client (login throttle, audit); repeatable\n"
            "  --body-max MIB  memory for request bodies, all together (default 512)\n"
            "  --hold-max MIB  of it, what uploads held whole in memory may take, all\n"
            "                together (default a quarter of --body-max); beyond, an\n"
            "                upload is staged in the database as it arrives (0: always)\n"
            "  --max-connections N  open connections at most (default 1024); N/8, at most\n"
            "                128, from one IPv4 address or IPv6 /64; when full, slow ones\n"
            "                make room for other addresses\n"
            "  --min-rate KIB  the slowest a request body may arrive, in KiB/s over every\n"
            "                10 s (default 4; a head has 10 s in all); slower ones are cut\n"
            "  --no-demo     do not load the demo data into an empty database\n"
            "  --secure-cookies  mark the session cookie Secure (when served over TLS)\n"
            "  --timings     one line per upload on stderr: where its time went\n");
}

static int is_dir(const char *p) {
    struct stat sb;
    return p && *p && stat(p, &sb) == 0 && S_ISDIR(sb.st_mode);
}

static int file_exists(const char *dir, const char *name) {
    char p[4096];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    return access(p, R_OK) == 0;
}

int sl_cmd_serve(int argc, char **argv) {
    sl_http_config cfg = {
        .db_path = "data/strikelab.db",
        .bind = "127.0.0.1",
        .port = 8080,
        .web_dir = NULL,
        .threads = 0,
        .workers = 2,
        .queue_workers = 1,
        .staging_max = SL_HTTP_STAGED_BUDGET,
        .hold_max = SL_HTTP_HOLD_DEFAULT,
        .body_max = SL_HTTP_BODY_BUDGET,
        .demo = 1,
    };
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        int64_t n;
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(a, "--no-demo")) {
            cfg.demo = 0;
            continue;
        } else if (!strcmp(a, "--secure-cookies")) {
            cfg.secure_cookies = 1;
            continue;
        } else if (!strcmp(a, "--timings")) {
            cfg.timings = 1;
            continue;
        } else if (!v) {
            fprintf(stderr, "strikelab serve: %s needs a value\n", a);
            usage(stderr);
            return 2;
        } else if (!strcmp(a, "--db")) {
            cfg.db_path = v;
        } else if (!strcmp(a, "--bind")) {
            cfg.bind = v;
        } else if (!strcmp(a, "--web")) {
            cfg.web_dir = v;
        } else if (!strcmp(a, "--port")) {
            if (sl_http_parse_int(v, 0, 65535, &n)) {
                fprintf(stderr, "strikelab serve: --port %s is not a port number\n", v);
                return 2;
            }
            cfg.port = (int)n;
        } else if (!strcmp(a, "--staging-max")) {
            if (sl_http_parse_int(v, 1, 1 << 20, &n)) {
                fprintf(stderr, "strikelab serve: --staging-max %s: give 1 to 1048576 MiB\n", v);
                return 2;
            }
            cfg.staging_max = (uint64_t)n << 20;
        } else if (!strcmp(a, "--allow-host")) {
            if (cfg.nallow_hosts >= 8) {
                fprintf(stderr, "strikelab serve: at most 8 --allow-host names\n");
                return 2;
            }
            cfg.allow_hosts[cfg.nallow_hosts++] = v;
        } else if (!strcmp(a, "--trusted-proxy")) {
            if (cfg.ntrusted_proxies >= 8) {
                fprintf(stderr, "strikelab serve: at most 8 --trusted-proxy addresses\n");
                return 2;
            }
            cfg.trusted_proxies[cfg.ntrusted_proxies++] = v;
        } else if (!strcmp(a, "--body-max")) {
            if (sl_http_parse_int(v, 1, 1 << 16, &n)) {
                fprintf(stderr, "strikelab serve: --body-max %s: give 1 to 65536 MiB\n", v);
                return 2;
            }
            cfg.body_max = (uint64_t)n << 20;
        } else if (!strcmp(a, "--hold-max")) {
            if (sl_http_parse_int(v, 0, 1 << 16, &n)) {
                fprintf(stderr, "strikelab serve: --hold-max %s: give 0 to 65536 MiB\n", v);
                return 2;
            }
            cfg.hold_max = (uint64_t)n << 20;
        } else if (!strcmp(a, "--max-connections")) {
            if (sl_http_parse_int(v, 16, 65536, &n)) {
                fprintf(stderr, "strikelab serve: --max-connections %s: give 16 to 65536\n", v);
                return 2;
            }
            cfg.max_conns = (int)n;
        } else if (!strcmp(a, "--min-rate")) {
            if (sl_http_parse_int(v, 1, 1 << 20, &n)) {
                fprintf(stderr, "strikelab serve: --min-rate %s: give 1 to 1048576 KiB/s\n", v);
                return 2;
            }
            cfg.min_rate = (uint64_t)n << 10;
        } else if (!strcmp(a, "--queue-workers")) {
            if (sl_http_parse_int(v, 0, 16, &n)) {
                fprintf(stderr, "strikelab serve: --queue-workers %s: give 0 to 16\n", v);
                return 2;
            }
            cfg.queue_workers = (int)n;
        } else if (!strcmp(a, "--threads") || !strcmp(a, "--workers")) {
            if (sl_http_parse_int(v, 1, 64, &n)) {
                fprintf(stderr, "strikelab serve: %s %s: give 1 to 64\n", a, v);
                return 2;
            }
            *(a[2] == 't' ? &cfg.threads : &cfg.workers) = (int)n;
        } else {
            fprintf(stderr, "strikelab serve: unknown option %s\n", a);
            usage(stderr);
            return 2;
        }
        i++;
    }
    if (cfg.threads == 0) {
        long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
        cfg.threads = ncpu > 0 && ncpu < 64 ? (int)ncpu : 2;
    }
    if (cfg.web_dir && !is_dir(cfg.web_dir)) {
        fprintf(stderr, "strikelab serve: --web %s is not a folder\n", cfg.web_dir);
        return 2;
    }
    if (!cfg.web_dir) { /* the built front end, else its sources, here or in the source tree */
        static const char *const tries[] = {"web/dist", "web", SL_SOURCE_WEB "/dist",
                                            SL_SOURCE_WEB};
        for (size_t i = 0; i < sizeof tries / sizeof tries[0] && !cfg.web_dir; i++)
            if (is_dir(tries[i]) && file_exists(tries[i], "index.html"))
                cfg.web_dir = tries[i];
    }
#if defined(__GLIBC__)
    /* Keep freed memory for the next request (docs/server.md "Memory the
     * server keeps"): with glibc's defaults an upload's multi-MB buffers
     * (its bytes, the decoded arrays) are mapped fresh and returned to the
     * kernel each time, and their first-touch page faults (10-20 us each on
     * the virtual machines measured) cost an RBDS001runT35 upload 30 ms of
     * its 80. Blocks above 32 MiB are still mapped and returned at once. */
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 64 << 20);
#endif
    return sl_http_serve(&cfg);
}
