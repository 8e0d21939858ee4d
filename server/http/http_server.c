/* http_server.c: the lab server's daemon: libmicrohttpd with its internal
 * thread pool and epoll, limits, the access handler that collects each
 * request (headers, capped body) in its connection context, routing, the
 * analysis workers (suspend / resume) and graceful shutdown on SIGTERM. */
#define _GNU_SOURCE 1 /* POLLRDHUP: a peer that closed its side */
#include <arpa/inet.h>
#include <ctype.h>
#include <errno.h>
#include <microhttpd.h>
#include <netinet/in.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "http.h"
#include "queue_worker.h"

#define QUEUE_MAX 256
#define MAX_WORKERS 16
#define MAX_QUEUE_THREADS 16
#define QUEUE_IDLE_MS 1000 /* an idle queue thread looks again after this (other servers' jobs) */
#define DISCARD_MAX 64
#define CONN_MARGIN 64  /* connections shut down by us that MHD has not closed yet */
#define EVICT_AGE_S 2.0 /* a slow connection this old may make room for any newcomer */
#define PEER_KEY 17     /* kind, family, up to 16 address bytes (or an account id) */
#define LOG_BURST 20    /* libmicrohttpd messages per 10 s at most (the rest counted) */

/* One open connection, for the deadlines: MHD's timeout counts idle time
 * only, so a client sending a header byte every 20 s (slowloris) or a body
 * byte every 25 s would keep a connection for ever. */
typedef struct conn_track {
    int used, fd;
    /* 0 head awaited (or the next request's), 1 request handled or answered,
     * 2 body arriving, 3 body waiting for a worker (not read: no deadline) */
    int in_request;
    int evicted; /* shut down by us: not counted any more, MHD closes it */
    unsigned char peer[PEER_KEY];
    double since;              /* accepted, last request ended, or the body's window began */
    uint64_t bytes, win_bytes; /* body bytes received; of them, before the window */
} conn_track;

/* Counts per peer (connections of an address; body bytes of an address or
 * an account): open addressing, linear probing, deletion by backward shift;
 * an entry that drops to 0 is removed. Sized for twice the entries it can
 * hold at most (two per connection). */
typedef struct peer_slot {
    unsigned char key[PEER_KEY]; /* key[0] 0: empty */
    long long n;
} peer_slot;

typedef struct peer_map {
    peer_slot *slot;
    size_t mask, used;
} peer_map;

struct sl_http_server {
    sl_http_config cfg;
    sl_db_pool *pool;
    struct MHD_Daemon *daemon;
    int loopback;
    atomic_int port;  /* the port it listens on (cfg.port, or the one given for 0) */
    int open_allowed; /* open mode possible: loopback only, no proxy, no public name */
    atomic_int has_users;
    atomic_llong mode_checked; /* time(NULL) of the last user count */
    atomic_int inflight;
    atomic_int draining;        /* SIGTERM seen: new requests get 503 */
    atomic_llong buffered;      /* bytes of request bodies held, all requests */
    atomic_llong anon_buffered; /* of them, bodies of callers not known */
    atomic_int suspended;       /* connections suspended for a worker */
    atomic_int busy;            /* workers running a job */
    atomic_llong staged;        /* bytes staged in the database by uploads in progress */
    atomic_llong held;          /* bytes of uploads held whole in memory (cfg.hold_max) */
    /* analysis workers */
    pthread_t workers[MAX_WORKERS];
    int nworkers;
    pthread_mutex_t qmu;
    pthread_cond_t qcv;
    sl_http_req *queue[QUEUE_MAX];
    int qhead, qlen, stopping;
    /* staging rows of uploads cut off by their clients, for a worker to
     * delete (beyond DISCARD_MAX they wait for the next start) */
    int64_t discard[DISCARD_MAX];
    int ndiscard;
    /* queue threads: analysis jobs from the database's queue (jobs.c) */
    pthread_t qthreads[MAX_QUEUE_THREADS];
    int nqthreads;
    pthread_mutex_t jmu;
    pthread_cond_t jcv;
    int jkick, jstop;
    /* open connections (on_connection), swept by the main thread; their
     * number per peer (the accept policy) */
    pthread_mutex_t tmu;
    conn_track *tracks;
    size_t ntracks;
    peer_map conns;
    int nconns, nevicted, max_conns, per_peer;
    /* body bytes held per address and per account (reserve()) */
    pthread_mutex_t bmu;
    peer_map bodies;
    long long peer_body_max, anon_peer_max;
    /* this process's row of servers (db/servers.c): the owner of the
     * uploads it stages, its lease renewed by lease_main */
    int64_t server_id;
    char host_id[160];
    pthread_t lease_thread;
    int lease_started;
    atomic_int lease_stop;
};

static void suspend(sl_http_server *srv, sl_http_req *r);
static void resume(sl_http_server *srv, sl_http_req *r);
static void track_request(sl_http_server *srv, struct MHD_Connection *c, int in_request);

const char *sl_http_web_dir(const sl_http_server *srv) {
    return srv->cfg.web_dir;
}

int sl_http_secure_cookies(const sl_http_server *srv) {
    return srv->cfg.secure_cookies;
}

int sl_http_timings(const sl_http_server *srv) {
    return srv->cfg.timings;
}

void sl_http_refresh_mode(sl_http_server *srv, sl_db *db) {
    int64_t n = 0;
    if (sl_db_user_count(db, &n, NULL) == SL_OK)
        atomic_store(&srv->has_users, n > 0);
    atomic_store(&srv->mode_checked, (long long)time(NULL));
}

int sl_http_open_mode(sl_http_server *srv) {
    return srv->open_allowed && !atomic_load(&srv->has_users);
}

int sl_http_open_mode_now(sl_http_server *srv, sl_db *db) {
    if (!sl_http_open_mode(srv))
        return 0; /* accounts: once a user exists, only a credential opens the server */
    /* the cache says "no users": ask the database, since another server on
     * it (or `strikelab user add`) may have made the first one a moment ago;
     * in a held snapshot the count of an earlier snapshot of the same data
     * version serves (nothing was committed since: sl_db_memo_get) */
    static const char key[] = "#users";
    int64_t n = 0;
    const char *val;
    size_t vlen;
    if (db && sl_db_memo_get(db, key, sizeof key, &val, &vlen) && vlen == sizeof n) {
        memcpy(&n, val, sizeof n);
    } else {
        if (!db || sl_db_user_count(db, &n, NULL) != SL_OK)
            return 0; /* cannot tell: fail closed */
        (void)sl_db_memo_put(db, key, sizeof key, (const char *)&n, sizeof n);
    }
    if (n > 0) {
        atomic_store(&srv->has_users, 1);
        return 0;
    }
    return 1;
}

/* Take the request's connection, waiting at most SL_HTTP_POOL_WAIT_MS:
 * 0, or -1 with 503 busy set. Never an unbounded wait: a thread that
 * waited for ever for a connection held by responses it would itself send
 * was how the server could hang. */
static int take_db(sl_http_req *req) {
    if (req->db)
        return 0;
    req->db = sl_db_pool_take(req->srv->pool, SL_HTTP_POOL_WAIT_MS);
    if (req->db) {
        /* the mode follows users added by another process, within 5 s */
        long long now = (long long)time(NULL);
        if (now - atomic_load(&req->srv->mode_checked) >= 5)
            sl_http_refresh_mode(req->srv, req->db);
        return 0;
    }
    sl_http_error(req, 503, "busy", "",
                  "the server is busy (no database connection free): "
                  "try again shortly");
    return -1;
}

static void put_db(sl_http_req *req) {
    if (req->db) {
        sl_db_pool_put(req->srv->pool, req->db);
        req->db = NULL;
    }
}

sl_db *sl_http_db(sl_http_req *req) {
    /* taken before every handler that needs it (run_handler, stage_part) */
    if (!req->db)
        (void)take_db(req);
    return req->db;
}

/* Routes that never touch the database: they answer even when it is busy. */
static int needs_db(const sl_http_route *rt) {
    return rt && rt->fn != sl_http_static && rt->fn != sl_http_openapi &&
           rt->fn != sl_http_health && rt->fn != sl_http_model;
}

const char *sl_http_header(sl_http_req *req, const char *name) {
    return MHD_lookup_connection_value(req->conn, MHD_HEADER_KIND, name);
}

const char *sl_http_query(sl_http_req *req, const char *name) {
    return MHD_lookup_connection_value(req->conn, MHD_GET_ARGUMENT_KIND, name);
}

/* ---- routing ----------------------------------------------------------- */

/* Match path against a pattern; fills ids. 1 if it matches. */
static int match(const char *pattern, const char *path, int64_t id[2]) {
    int nid = 0;
    const char *p = pattern, *s = path;
    while (*p && *s) {
        if (*p == '{') {
            const char *close = strchr(p, '}');
            if (!close)
                return 0;
            const char *end = s;
            while (*end && *end != '/')
                end++;
            char buf[24];
            size_t n = (size_t)(end - s);
            if (n == 0 || n >= sizeof buf)
                return 0;
            memcpy(buf, s, n);
            buf[n] = '\0';
            int64_t v;
            if (sl_http_parse_int(buf, 1, INT64_MAX, &v) != 0 || nid >= 2)
                return 0;
            id[nid++] = v;
            p = close + 1;
            s = end;
        } else if (*p == *s) {
            p++;
            s++;
        } else {
            return 0;
        }
    }
    return *p == '\0' && *s == '\0';
}

static void route(sl_http_req *r, const char *url) {
    const char *m = !strcmp(r->method, "HEAD") ? "GET" : r->method;
    int path_found = 0;
    if (strncmp(url, "/api/", 5) != 0) { /* everything else is the front end */
        static const sl_http_route static_route = {.method = "GET",
                                                   .pattern = "/",
                                                   .role = SL_ROLE_NONE,
                                                   .flags = SL_R_PUBLIC,
                                                   .fn = sl_http_static};
        if (!strcmp(m, "GET"))
            r->route = &static_route;
        else
            r->bad_path = 405;
        snprintf(r->allow, sizeof r->allow, "GET, HEAD");
        return;
    }
    for (size_t i = 0; i < sl_http_nroutes; i++) {
        int64_t id[2] = {0, 0};
        if (!match(sl_http_routes[i].pattern, url, id))
            continue;
        const char *rm = sl_http_routes[i].method;
        size_t used = strlen(r->allow);
        snprintf(r->allow + used, sizeof r->allow - used, "%s%s%s", path_found ? ", " : "", rm,
                 strcmp(rm, "GET") ? "" : ", HEAD");
        path_found = 1;
        if (!strcmp(rm, m)) {
            r->route = &sl_http_routes[i];
            r->id[0] = id[0];
            r->id[1] = id[1];
            return;
        }
    }
    r->bad_path = path_found ? 405 : 404;
}

/* ---- responses ----------------------------------------------------------- */

typedef struct file_stream {
    sl_http_server *srv;
    int64_t file_id;
    uint64_t size;
    char sha256[65];
} file_stream;

/* MHD asks for the next bytes of a streamed file: one short read of the
 * database per call, on a connection taken for that read only. */
static ssize_t read_file_part(void *cls, uint64_t pos, char *buf, size_t max) {
    file_stream *fs = cls;
    if (pos >= fs->size)
        return MHD_CONTENT_READER_END_OF_STREAM;
    size_t n = fs->size - pos < max ? (size_t)(fs->size - pos) : max;
    sl_db *db = sl_db_pool_take(fs->srv->pool, SL_HTTP_POOL_WAIT_MS);
    if (!db)
        return MHD_CONTENT_READER_END_WITH_ERROR; /* the client sees a cut download */
    sl_error err;
    int ret = sl_db_file_read(db, fs->file_id, fs->sha256, pos, buf, n, &err);
    sl_db_pool_put(fs->srv->pool, db);
    if (ret != SL_OK) {
        if (!fs->srv->cfg.quiet)
            fprintf(stderr, "strikelab: download cut: %s\n", err.message);
        return MHD_CONTENT_READER_END_WITH_ERROR;
    }
    return (ssize_t)n;
}

#define FILE_STREAM_BLOCK (64u << 10)

static enum MHD_Result send_response(sl_http_req *r) {
    sl_http_resp *o = &r->resp;
    if (!o->status)
        sl_http_error(r, 500, "internal", "", "the handler produced no response");
    /* the body is complete: nothing of the database is needed to send it */
    put_db(r);
    struct MHD_Response *resp = NULL;
    if (o->file_id > 0 && o->status == 200) {
        file_stream *fs = calloc(1, sizeof *fs);
        if (!fs)
            return MHD_NO;
        fs->srv = r->srv;
        fs->file_id = o->file_id;
        fs->size = o->file_size;
        memcpy(fs->sha256, o->file_sha256, sizeof fs->sha256);
        resp = MHD_create_response_from_callback(o->file_size, FILE_STREAM_BLOCK, read_file_part,
                                                 fs, free);
        if (!resp) {
            free(fs);
            return MHD_NO;
        }
    } else {
        resp = MHD_create_response_from_buffer(o->len, o->body, MHD_RESPMEM_MUST_FREE);
        if (!resp)
            return MHD_NO;
        o->body = NULL; /* MHD owns it now */
    }
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CONTENT_TYPE,
                            o->type ? o->type : "application/json");
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CACHE_CONTROL, o->cache ? o->cache : "no-store");
    MHD_add_response_header(resp, "X-Content-Type-Options", "nosniff");
    MHD_add_response_header(resp, "Referrer-Policy", "same-origin");
    if (!o->type || strncmp(o->type, "text/html", 9) == 0)
        MHD_add_response_header(resp, "X-Frame-Options", "DENY");
    for (int i = 0; i < 2; i++)
        if (o->cookie[i][0])
            MHD_add_response_header(resp, MHD_HTTP_HEADER_SET_COOKIE, o->cookie[i]);
    if (o->disposition[0])
        MHD_add_response_header(resp, MHD_HTTP_HEADER_CONTENT_DISPOSITION, o->disposition);
    if (o->etag[0])
        MHD_add_response_header(resp, MHD_HTTP_HEADER_ETAG, o->etag);
    if (o->location[0])
        MHD_add_response_header(resp, MHD_HTTP_HEADER_LOCATION, o->location);
    if (atomic_load(&r->srv->draining))
        MHD_add_response_header(resp, MHD_HTTP_HEADER_CONNECTION, "close");
    if (o->status == 405)
        MHD_add_response_header(resp, MHD_HTTP_HEADER_ALLOW, r->allow); /* the path's methods */
    if (o->status == 503)
        MHD_add_response_header(resp, MHD_HTTP_HEADER_RETRY_AFTER, SL_HTTP_RETRY_AFTER);
    enum MHD_Result ret = MHD_queue_response(r->conn, (unsigned)o->status, resp);
    MHD_destroy_response(resp);
    return ret;
}

/* ---- analysis workers ------------------------------------------------------ */

static int hold_whole(sl_http_req *r);
static int held_grow(sl_http_req *r);
static void unreserve(sl_http_req *r, size_t grow);
static void drop_body(sl_http_req *r);

/* One part of a streamed body into its staging row; the first part is
 * authorized first. A failure sets the response and drops the rest. */
static void stage_part(sl_http_req *r) {
    if (!r->early && take_db(r) != 0)
        r->early = 1;
    if (!r->early && !r->admitted && sl_http_authorize(r) != 0)
        r->early = 1;
    r->admitted = 1;
    if (!r->early && !r->upload_id && !r->held && hold_whole(r)) {
        atomic_fetch_sub(&r->srv->staged, (long long)r->len); /* not staged after all */
        r->staged -= r->len;
    }
    if (!r->early && r->route->stage(r) != 0)
        r->early = 1;
    if (r->held && r->held_grow && !r->early && held_grow(r) != 0) {
        atomic_fetch_add(&r->srv->staged, (long long)r->len); /* staged after all */
        r->staged += r->len;
        if (r->route->stage(r) != 0)
            r->early = 1;
    }
    if (r->early && r->held) {
        unreserve(r, r->held_grow); /* never taken */
        r->held_grow = 0;
        drop_body(r); /* the rest is read and dropped: give its memory back now */
    }
    if (r->held)
        return; /* checked (trial, name, size): the rest is read into the same buffer */
    r->len = 0;
    if (r->body)
        r->body[0] = '\0';
}

static void discard_upload(sl_http_server *srv, int64_t id) {
    sl_db *db = sl_db_pool_get(srv->pool);
    sl_error err;
    if (sl_db_upload_discard(db, id, &err) != SL_OK && !srv->cfg.quiet)
        fprintf(stderr, "strikelab: unfinished upload %lld left for the next start: %s\n",
                (long long)id, err.message);
    sl_db_pool_put(srv->pool, db);
}

static void discard_later(sl_http_server *srv, int64_t id) {
    pthread_mutex_lock(&srv->qmu);
    if (srv->ndiscard < DISCARD_MAX) {
        srv->discard[srv->ndiscard++] = id;
        pthread_cond_signal(&srv->qcv);
    }
    pthread_mutex_unlock(&srv->qmu);
}

static void *worker_main(void *arg) {
    sl_http_server *srv = arg;
    for (;;) {
        pthread_mutex_lock(&srv->qmu);
        while (!srv->qlen && !srv->ndiscard && !srv->stopping)
            pthread_cond_wait(&srv->qcv, &srv->qmu);
        if (srv->ndiscard) {
            int64_t id = srv->discard[--srv->ndiscard];
            pthread_mutex_unlock(&srv->qmu);
            discard_upload(srv, id);
            continue;
        }
        if (!srv->qlen && srv->stopping) {
            pthread_mutex_unlock(&srv->qmu);
            return NULL;
        }
        sl_http_req *r = srv->queue[srv->qhead];
        srv->qhead = (srv->qhead + 1) % QUEUE_MAX;
        srv->qlen--;
        pthread_mutex_unlock(&srv->qmu);
        int staging = r->job == SL_HTTP_JOB_STAGE;
        atomic_fetch_add(&srv->busy, 1);
        if (staging)
            stage_part(r);
        else if (take_db(r) == 0)
            sl_http_call_route(r);
        put_db(r); /* give the connection back before the response goes out */
        atomic_fetch_sub(&srv->busy, 1);
        r->job = SL_HTTP_JOB_ROUTE;
        r->state = staging ? 0 : 2;
        if (staging)
            track_request(srv, r->conn, 2); /* read again: a new rate window */
        resume(srv, r);
    }
}

static void suspend(sl_http_server *srv, sl_http_req *r) {
    atomic_fetch_add(&srv->suspended, 1);
    MHD_suspend_connection(r->conn);
}

static void resume(sl_http_server *srv, sl_http_req *r) {
    MHD_resume_connection(r->conn);
    atomic_fetch_sub(&srv->suspended, 1);
}

static int enqueue(sl_http_server *srv, sl_http_req *r) {
    pthread_mutex_lock(&srv->qmu);
    int ok = srv->qlen < QUEUE_MAX && !srv->stopping && srv->nworkers > 0;
    if (ok) {
        srv->queue[(srv->qhead + srv->qlen) % QUEUE_MAX] = r;
        srv->qlen++;
        pthread_cond_signal(&srv->qcv);
    }
    pthread_mutex_unlock(&srv->qmu);
    return ok ? 0 : -1;
}

/* ---- the access handler ------------------------------------------------------ */

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---- peers, connection limits and deadlines ---------------------------------- */

static size_t pm_hash(const unsigned char *k) {
    uint64_t h = 1469598103934665603ull; /* FNV-1a */
    for (int i = 0; i < PEER_KEY; i++)
        h = (h ^ k[i]) * 1099511628211ull;
    return (size_t)h;
}

static int pm_init(peer_map *m, size_t entries) {
    size_t cap = 16;
    while (cap < 2 * entries)
        cap *= 2;
    m->slot = calloc(cap, sizeof *m->slot);
    m->mask = cap - 1;
    m->used = 0;
    return m->slot ? 0 : -1;
}

/* The entry of k, or NULL (absent, and not created or no room). */
static peer_slot *pm_find(peer_map *m, const unsigned char *k, int create) {
    for (size_t i = pm_hash(k) & m->mask;; i = (i + 1) & m->mask) {
        peer_slot *s = &m->slot[i];
        if (!s->key[0]) {
            if (!create || 2 * (m->used + 1) > m->mask + 1)
                return NULL;
            memcpy(s->key, k, PEER_KEY);
            s->n = 0;
            m->used++;
            return s;
        }
        if (!memcmp(s->key, k, PEER_KEY))
            return s;
    }
}

static long long pm_get(peer_map *m, const unsigned char *k) {
    const peer_slot *s = pm_find(m, k, 0);
    return s ? s->n : 0;
}

static void pm_remove(peer_map *m, peer_slot *s) {
    size_t i = (size_t)(s - m->slot);
    for (size_t j = (i + 1) & m->mask; m->slot[j].key[0]; j = (j + 1) & m->mask) {
        size_t h = pm_hash(m->slot[j].key) & m->mask;
        /* an entry whose home is not in (i, j] moves into the hole */
        if (i < j ? (h <= i || h > j) : (h <= i && h > j)) {
            m->slot[i] = m->slot[j];
            i = j;
        }
    }
    m->slot[i].key[0] = 0;
    m->used--;
}

/* Add d to k's count: 0, or -1 (no room for a new entry). */
static int pm_add(peer_map *m, const unsigned char *k, long long d) {
    peer_slot *s = pm_find(m, k, d > 0);
    if (!s)
        return d > 0 ? -1 : 0;
    s->n += d;
    if (s->n <= 0)
        pm_remove(m, s);
    return 0;
}

/* The peer an address belongs to: an IPv4 address (also IPv4-mapped IPv6),
 * or an IPv6 /64 (one host may hold a whole /64). kind tells the ledgers
 * apart: 'c' connections, 'P' bodies of known callers, 'A' of unknown ones. */
static void peer_key_in6(const struct in6_addr *a6, unsigned char kind, unsigned char *key) {
    memset(key, 0, PEER_KEY);
    key[0] = kind;
    if (IN6_IS_ADDR_V4MAPPED(a6)) {
        key[1] = 4;
        memcpy(key + 2, a6->s6_addr + 12, 4);
    } else {
        key[1] = 6;
        memcpy(key + 2, a6->s6_addr, 8);
    }
}

static void peer_key_sa(const struct sockaddr *sa, unsigned char kind, unsigned char *key) {
    memset(key, 0, PEER_KEY);
    key[0] = kind;
    if (sa && sa->sa_family == AF_INET) {
        key[1] = 4;
        memcpy(key + 2, &((const struct sockaddr_in *)(const void *)sa)->sin_addr, 4);
    } else if (sa && sa->sa_family == AF_INET6) {
        peer_key_in6(&((const struct sockaddr_in6 *)(const void *)sa)->sin6_addr, kind, key);
    }
}

static void peer_key_ip(const char *ip, unsigned char kind, unsigned char *key) {
    struct in_addr a4;
    struct in6_addr a6;
    memset(key, 0, PEER_KEY);
    key[0] = kind;
    if (inet_pton(AF_INET, ip, &a4) == 1) {
        key[1] = 4;
        memcpy(key + 2, &a4, 4);
    } else if (inet_pton(AF_INET6, ip, &a6) == 1) {
        peer_key_in6(&a6, kind, key);
    }
}

static int trusted_proxy(const sl_http_server *srv, const char *addr);

/* A connection that may be shut down to make room for another: waiting for
 * its head (or its next request), or a body behind the minimum rate (in its
 * first second: less than a second's worth); never one being handled or
 * answered, or waiting for a worker. */
static int slow_conn(const sl_http_server *srv, const conn_track *t, double now) {
    if (!t->used || t->evicted)
        return 0;
    if (t->in_request == 0)
        return 1;
    double el = now - t->since;
    return t->in_request == 2 &&
           (double)(t->bytes - t->win_bytes) < (double)srv->cfg.min_rate * (el < 1.0 ? 1.0 : el);
}

/* Shut a connection down (under tmu: the socket is still MHD's, it closes
 * it only after on_connection(CLOSED)); MHD then sees its end. */
static void evict(sl_http_server *srv, conn_track *t) {
    shutdown(t->fd, SHUT_RDWR);
    t->evicted = 1;
    srv->nconns--;
    srv->nevicted++;
    (void)pm_add(&srv->conns, t->peer, -1);
}

/* When full, the connection to shut down for a newcomer whose peer holds
 * mine. If a peer holds at least 2 more than mine (so no address or /64
 * can keep others out): one of that peer's (the one holding most) that
 * waits for a head or sends a body, the slow ones first (slow_conn), then
 * the oldest. Else (many peers of 1 or 2 each): the oldest slow one older
 * than EVICT_AGE_S. Never one being handled, answered or waiting for a
 * worker. */
static conn_track *pick_victim(sl_http_server *srv, long long mine, double now) {
    conn_track *best = NULL;
    long long best_n = 0;
    int best_slow = 0;
    for (size_t i = 0; i < srv->ntracks; i++) {
        conn_track *t = &srv->tracks[i];
        if (!t->used || t->evicted || (t->in_request != 0 && t->in_request != 2))
            continue;
        int slow = slow_conn(srv, t, now);
        long long n = pm_get(&srv->conns, t->peer);
        if (n <= mine + 1 && !(slow && now - t->since >= EVICT_AGE_S))
            continue;
        if (!best || n > best_n || (n == best_n && slow > best_slow) ||
            (n == best_n && slow == best_slow && t->since < best->since)) {
            best = t;
            best_n = n;
            best_slow = slow;
        }
    }
    return best;
}

/* MHD's accept policy: at most per_peer connections per peer (a trusted
 * proxy carries many clients: not limited), at most max_conns in all;
 * when full, a slow connection makes room (pick_victim) or the newcomer
 * is refused (closed at once). */
static enum MHD_Result accept_peer(void *cls, const struct sockaddr *sa, socklen_t len) {
    sl_http_server *srv = cls;
    (void)len;
    unsigned char key[PEER_KEY];
    peer_key_sa(sa, 'c', key);
    int exempt = 0;
    if (srv->cfg.ntrusted_proxies && sa) {
        char ip[64] = "";
        if (sa->sa_family == AF_INET)
            inet_ntop(AF_INET, &((const struct sockaddr_in *)(const void *)sa)->sin_addr, ip,
                      sizeof ip);
        else if (sa->sa_family == AF_INET6)
            inet_ntop(AF_INET6, &((const struct sockaddr_in6 *)(const void *)sa)->sin6_addr, ip,
                      sizeof ip);
        exempt = ip[0] && trusted_proxy(srv, ip);
    }
    enum MHD_Result ok = MHD_YES;
    pthread_mutex_lock(&srv->tmu);
    long long mine = pm_get(&srv->conns, key);
    if (!exempt && mine >= srv->per_peer) {
        ok = MHD_NO;
    } else if (srv->nconns >= srv->max_conns) {
        conn_track *v = srv->nevicted < CONN_MARGIN ? pick_victim(srv, mine, now_s()) : NULL;
        if (v)
            evict(srv, v);
        else
            ok = MHD_NO;
    }
    pthread_mutex_unlock(&srv->tmu);
    return ok;
}

static void on_connection(void *cls, struct MHD_Connection *c, void **socket_context,
                          enum MHD_ConnectionNotificationCode code) {
    sl_http_server *srv = cls;
    pthread_mutex_lock(&srv->tmu);
    if (code == MHD_CONNECTION_NOTIFY_STARTED) {
        const union MHD_ConnectionInfo *ci =
            MHD_get_connection_info(c, MHD_CONNECTION_INFO_CONNECTION_FD);
        const union MHD_ConnectionInfo *ca =
            MHD_get_connection_info(c, MHD_CONNECTION_INFO_CLIENT_ADDRESS);
        *socket_context = NULL;
        for (size_t i = 0; ci && i < srv->ntracks; i++)
            if (!srv->tracks[i].used) {
                conn_track *t = &srv->tracks[i];
                memset(t, 0, sizeof *t);
                t->used = 1;
                t->fd = ci->connect_fd;
                t->since = now_s();
                peer_key_sa(ca ? ca->client_addr : NULL, 'c', t->peer);
                if (pm_add(&srv->conns, t->peer, 1) != 0)
                    t->peer[0] = 0; /* not counted (no room: cannot happen) */
                srv->nconns++;
                *socket_context = t;
                break;
            }
    } else if (*socket_context) { /* closed: before MHD closes the socket */
        conn_track *t = *socket_context;
        if (t->evicted) {
            srv->nevicted--;
        } else {
            srv->nconns--;
            (void)pm_add(&srv->conns, t->peer, -1);
        }
        t->used = 0;
        *socket_context = NULL;
    }
    pthread_mutex_unlock(&srv->tmu);
}

static conn_track *track_of(struct MHD_Connection *c) {
    const union MHD_ConnectionInfo *ci =
        MHD_get_connection_info(c, MHD_CONNECTION_INFO_SOCKET_CONTEXT);
    return ci ? ci->socket_context : NULL;
}

/* The connection enters a phase (its clock starts again). */
static void track_request(sl_http_server *srv, struct MHD_Connection *c, int in_request) {
    conn_track *t = track_of(c);
    if (!t)
        return;
    pthread_mutex_lock(&srv->tmu);
    t->in_request = in_request;
    t->since = now_s();
    t->win_bytes = t->bytes;
    pthread_mutex_unlock(&srv->tmu);
}

/* n more body bytes arrived. */
static void track_bytes(sl_http_server *srv, struct MHD_Connection *c, size_t n) {
    conn_track *t = track_of(c);
    if (!t)
        return;
    pthread_mutex_lock(&srv->tmu);
    t->bytes += n;
    pthread_mutex_unlock(&srv->tmu);
}

/* Every second: shut down connections whose request head has not come
 * within SL_HTTP_HEAD_S, bodies that brought fewer than min_rate x
 * SL_HTTP_RATE_WINDOW_S bytes in a window of that length (a body waiting
 * for a worker is not read, so its clock stops), and those whose client
 * hung up while its body was still arriving (MHD then sees the socket end
 * and closes it, and the request's staged parts are discarded). The last:
 * libmicrohttpd 0.9.75 with epoll can miss the end of a connection that was
 * suspended for a worker when the client closed it, and then notices only
 * at the 30 s idle timeout (measured: 1 in 12 dropped uploads); a body can
 * never complete once its client has closed the socket. */
static void sweep_heads(sl_http_server *srv) {
    double now = now_s();
    double want = (double)srv->cfg.min_rate * SL_HTTP_RATE_WINDOW_S;
    pthread_mutex_lock(&srv->tmu);
    for (size_t i = 0; i < srv->ntracks; i++) {
        conn_track *t = &srv->tracks[i];
        if (!t->used || t->evicted)
            continue;
        if (t->in_request == 0 && now - t->since > SL_HTTP_HEAD_S) {
            evict(srv, t);
        } else if (t->in_request == 2 || t->in_request == 3) {
            struct pollfd pf = {.fd = t->fd, .events = POLLRDHUP};
            if (poll(&pf, 1, 0) == 1 && (pf.revents & (POLLRDHUP | POLLHUP | POLLERR))) {
                evict(srv, t);
            } else if (t->in_request == 2 && now - t->since >= SL_HTTP_RATE_WINDOW_S) {
                if ((double)(t->bytes - t->win_bytes) < want) {
                    evict(srv, t);
                } else {
                    t->since = now;
                    t->win_bytes = t->bytes;
                }
            }
        }
    }
    pthread_mutex_unlock(&srv->tmu);
}

static int type_is(const char *ct, const char *want) {
    if (!ct)
        return 0;
    size_t n = strlen(want);
    return strncasecmp(ct, want, n) == 0 && (ct[n] == '\0' || ct[n] == ';' || ct[n] == ' ');
}

/* ---- strict request heads ----------------------------------------------
 * What a proxy in front could read differently from us is refused (400):
 * two Content-Length values, Transfer-Encoding with Content-Length or other
 * than "chunked", no Host, NUL or control bytes in the path or a query
 * argument. Host must name this server (DNS rebinding), and a browser's
 * Origin on a write must be this server's (cross-site requests). */

/* Percent-decoding of the path and arguments (MHD's unescape callback): as
 * MHD's own, but a decoded NUL becomes DEL (0x7f) so the request is
 * refused, never cut short at the NUL ("/subjects/1%00junk" is not
 * subject 1). */
static size_t unescape(void *cls, struct MHD_Connection *c, char *s) {
    (void)cls;
    (void)c;
    char *w = s;
    for (const char *r = s; *r; r++) {
        if (r[0] == '%' && isxdigit((unsigned char)r[1]) && isxdigit((unsigned char)r[2])) {
            char hex[3] = {r[1], r[2], 0};
            int v = (int)strtol(hex, NULL, 16);
            *w++ = (char)(v == 0 ? 0x7f : v);
            r += 2;
        } else {
            *w++ = *r;
        }
    }
    *w = '\0';
    return (size_t)(w - s);
}

static int has_control(const char *s) {
    for (; s && *s; s++)
        if ((unsigned char)*s < 0x20 || *s == 0x7f)
            return 1;
    return 0;
}

typedef struct head_scan {
    int n_length, lengths_differ, n_te;
    const char *length, *te, *bad_arg;
} head_scan;

static enum MHD_Result scan_header(void *cls, enum MHD_ValueKind kind, const char *key,
                                   const char *value) {
    head_scan *h = cls;
    if (kind == MHD_GET_ARGUMENT_KIND) {
        if (!h->bad_arg && ((key && strchr(key, 0x7f)) || (value && strchr(value, 0x7f))))
            h->bad_arg = key; /* a NUL (tabs and newlines are search text) */
        return MHD_YES;
    }
    if (!strcasecmp(key, MHD_HTTP_HEADER_CONTENT_LENGTH)) {
        if (h->n_length++ && (!value || !h->length || strcmp(value, h->length)))
            h->lengths_differ = 1;
        h->length = value;
    } else if (!strcasecmp(key, MHD_HTTP_HEADER_TRANSFER_ENCODING)) {
        h->n_te++;
        h->te = value;
    }
    return MHD_YES;
}

/* ---- Host and Origin -------------------------------------------------------
 * Names are matched exactly, never by prefix (issue 16: "127.0.0.1.rebind.
 * attacker.example" began with "127." and was taken for loopback). A name is
 * this server's when it is a loopback name (localhost, 127.0.0.1, [::1]),
 * the address it is bound to, or an --allow-host entry; and the port, where
 * one is written, must be one this server is reached on: its own port, or
 * for an --allow-host entry (a reverse proxy's public name) the port that
 * entry gives, else any port in Host and the scheme's default in Origin.
 * docs/server.md "Host and Origin". */

typedef struct authority {
    char name[256];
    int port; /* -1 none written */
} authority;

/* Split "name", "name:port", "[v6]" or "[v6]:port": 0, or -1 if malformed
 * (an empty name, a port that is not 1-65535, junk after "]"). */
static int parse_authority(const char *s, authority *out) {
    const char *name = s, *end, *rest;
    if (s[0] == '[') {
        name = s + 1;
        end = strchr(name, ']');
        if (!end)
            return -1;
        rest = end + 1;
    } else {
        end = strchr(s, ':');
        if (!end)
            end = s + strlen(s);
        rest = end;
    }
    size_t k = (size_t)(end - name);
    if (k == 0 || k >= sizeof out->name)
        return -1;
    memcpy(out->name, name, k);
    out->name[k] = '\0';
    out->port = -1;
    if (*rest == '\0')
        return 0;
    if (*rest != ':' || !rest[1])
        return -1;
    int64_t port;
    if (sl_http_parse_int(rest + 1, 1, 65535, &port) != 0)
        return -1;
    out->port = (int)port;
    return 0;
}

static int is_loopback_name(const char *name) {
    return !strcasecmp(name, "localhost") || !strcmp(name, "127.0.0.1") || !strcmp(name, "::1");
}

/* The --allow-host entry that names a (its port in *entry_port, -1 none), or -1. */
static int allow_entry(const sl_http_server *srv, const authority *a, int *entry_port) {
    for (int i = 0; i < srv->cfg.nallow_hosts; i++) {
        authority e;
        if (parse_authority(srv->cfg.allow_hosts[i], &e) != 0)
            continue;
        if (!strcasecmp(e.name, a->name)) {
            *entry_port = e.port;
            return i;
        }
    }
    return -1;
}

/* Is a (from Host, or an Origin with its default port default_port: 0 for
 * Host) this server? */
static int authority_allowed(const sl_http_server *srv, const authority *a, int default_port) {
    int own = atomic_load(&srv->port);
    int port = a->port >= 0 ? a->port : default_port;
    int entry_port = -1;
    if (allow_entry(srv, a, &entry_port) >= 0) {
        if (entry_port >= 0)
            return port == entry_port;
        /* a proxy's public name: any port in Host, the scheme's own or ours in Origin */
        return default_port == 0 || a->port < 0 || a->port == default_port || a->port == own;
    }
    if (is_loopback_name(a->name) || !strcasecmp(a->name, srv->cfg.bind)) {
        /* Host without a port is allowed (a client may leave it out); an
         * Origin's port must be ours: another local page is another origin */
        return (default_port == 0 && a->port < 0) || port == own;
    }
    /* a wildcard bind with no --allow-host: any name (accounts are required there) */
    return srv->cfg.nallow_hosts == 0 && !srv->loopback &&
           (!strcmp(srv->cfg.bind, "0.0.0.0") || !strcmp(srv->cfg.bind, "::"));
}

static int host_allowed(const sl_http_server *srv, const char *hostport) {
    authority a;
    return parse_authority(hostport, &a) == 0 && authority_allowed(srv, &a, 0);
}

static int origin_allowed(const sl_http_server *srv, const char *origin) {
    int default_port;
    const char *rest;
    if (!strncasecmp(origin, "http://", 7)) {
        default_port = 80;
        rest = origin + 7;
    } else if (!strncasecmp(origin, "https://", 8)) {
        default_port = 443;
        rest = origin + 8;
    } else {
        return 0; /* "null" (sandboxed frames, files) or another scheme */
    }
    char buf[300];
    if (strlen(rest) >= sizeof buf || strchr(rest, '/') || strchr(rest, '@'))
        return 0; /* an Origin is scheme://host[:port], nothing more */
    snprintf(buf, sizeof buf, "%s", rest);
    authority a;
    return parse_authority(buf, &a) == 0 && authority_allowed(srv, &a, default_port);
}

/* 0, or -1 with a 400/403 set (answered at once, the connection closed). */
static int check_head(sl_http_req *r, struct MHD_Connection *c, const char *version) {
    head_scan h = {0};
    MHD_get_connection_values(c, MHD_HEADER_KIND | MHD_GET_ARGUMENT_KIND, scan_header, &h);
    if (has_control(r->url))
        return sl_http_error(r, 400, "invalid", "path",
                             "the path holds a NUL or control character (percent-encoded)");
    if (h.bad_arg)
        return sl_http_error(r, 400, "invalid", h.bad_arg,
                             "query argument %.40s holds a NUL or DEL byte", h.bad_arg);
    if (h.lengths_differ)
        return sl_http_error(r, 400, "invalid", "Content-Length",
                             "two different Content-Length headers");
    if (h.n_te && h.n_length)
        return sl_http_error(r, 400, "invalid", "Transfer-Encoding",
                             "Transfer-Encoding and Content-Length together");
    if (h.n_te > 1 || (h.te && strcasecmp(h.te, "chunked") != 0))
        return sl_http_error(r, 400, "invalid", "Transfer-Encoding",
                             "only Transfer-Encoding: chunked is accepted (got %.40s)",
                             h.te ? h.te : "several");
    const char *host = MHD_lookup_connection_value(c, MHD_HEADER_KIND, MHD_HTTP_HEADER_HOST);
    if (!host || !*host)
        return sl_http_error(r, 400, "invalid", "Host", "a Host header is required (%s)",
                             version ? version : "HTTP");
    if (!host_allowed(r->srv, host))
        return sl_http_error(r, 400, "invalid", "Host",
                             "this server does not answer for host %.80s (start it with "
                             "--allow-host NAME to add a name)",
                             host);
    const char *origin = MHD_lookup_connection_value(c, MHD_HEADER_KIND, "Origin");
    int writes =
        strcmp(r->method, "GET") && strcmp(r->method, "HEAD") && strcmp(r->method, "OPTIONS");
    if (writes && origin && !origin_allowed(r->srv, origin))
        return sl_http_error(r, 403, "forbidden", "Origin",
                             "requests from the web page at %.80s are not accepted", origin);
    return 0;
}

static int trusted_proxy(const sl_http_server *srv, const char *addr) {
    for (int i = 0; i < srv->cfg.ntrusted_proxies; i++)
        if (!strcmp(addr, srv->cfg.trusted_proxies[i]))
            return 1;
    return 0;
}

/* Behind a trusted proxy the client is the right-most X-Forwarded-For entry
 * that is not itself a trusted proxy; from any other peer the header is
 * ignored (anyone can write it). */
static void client_address(const sl_http_server *srv, struct MHD_Connection *c, char *ip,
                           size_t n) {
    if (!ip[0] || !trusted_proxy(srv, ip))
        return;
    const char *xff = MHD_lookup_connection_value(c, MHD_HEADER_KIND, "X-Forwarded-For");
    if (!xff)
        return;
    char buf[512];
    snprintf(buf, sizeof buf, "%s", xff);
    for (;;) {
        char *comma = strrchr(buf, ',');
        char *item = comma ? comma + 1 : buf;
        while (*item == ' ')
            item++;
        char *e = item + strlen(item);
        while (e > item && e[-1] == ' ')
            *--e = '\0';
        struct in6_addr a6;
        struct in_addr a4;
        int valid = inet_pton(AF_INET, item, &a4) == 1 || inet_pton(AF_INET6, item, &a6) == 1;
        if (!valid)
            return; /* not an address: keep the proxy's */
        if (!trusted_proxy(srv, item) || !comma) {
            snprintf(ip, n, "%s", item);
            return;
        }
        *comma = '\0';
    }
}

static sl_http_req *new_request(sl_http_server *srv, struct MHD_Connection *c, const char *url,
                                const char *method) {
    sl_http_req *r = calloc(1, sizeof *r);
    if (!r)
        return NULL;
    r->srv = srv;
    r->conn = c;
    r->url = url;
    r->t_start = now_s();
    const char *clen =
        MHD_lookup_connection_value(c, MHD_HEADER_KIND, MHD_HTTP_HEADER_CONTENT_LENGTH);
    const char *te =
        MHD_lookup_connection_value(c, MHD_HEADER_KIND, MHD_HTTP_HEADER_TRANSFER_ENCODING);
    track_request(srv, c, te || (clen && strcmp(clen, "0")) ? 2 : 1);
    snprintf(r->method, sizeof r->method, "%s", method);
    const union MHD_ConnectionInfo *ci =
        MHD_get_connection_info(c, MHD_CONNECTION_INFO_CLIENT_ADDRESS);
    if (ci && ci->client_addr) {
        const struct sockaddr *sa = ci->client_addr;
        if (sa->sa_family == AF_INET)
            inet_ntop(AF_INET, &((const struct sockaddr_in *)(const void *)sa)->sin_addr, r->ip,
                      sizeof r->ip);
        else if (sa->sa_family == AF_INET6)
            inet_ntop(AF_INET6, &((const struct sockaddr_in6 *)(const void *)sa)->sin6_addr, r->ip,
                      sizeof r->ip);
    }
    client_address(srv, c, r->ip, sizeof r->ip);
    route(r, url);
    unsigned flags = r->route ? r->route->flags : 0;
    /* the hash of a raw body (uploads); other requests have none to hash,
     * and OpenSSL's context is an allocation, a fetch under its lock and
     * an init a request (3 % of a POST /evaluate) */
    if ((flags & SL_R_RAW) && sl_sha256_init(&r->sha, NULL) != SL_OK) {
        free(r); /* out of memory: as if calloc had failed */
        return NULL;
    }
    r->limit = flags & SL_R_RAW    ? SL_HTTP_UPLOAD_MAX
               : flags & SL_R_JSON ? SL_HTTP_JSON_MAX
                                   : SL_HTTP_SMALL_MAX;
    const char *cl =
        MHD_lookup_connection_value(c, MHD_HEADER_KIND, MHD_HTTP_HEADER_CONTENT_LENGTH);
    int64_t n = 0;
    if (cl && sl_http_parse_int(cl, 0, INT64_MAX, &n) == 0 && (uint64_t)n > r->limit)
        r->too_large = 1;
    const char *ct = MHD_lookup_connection_value(c, MHD_HEADER_KIND, MHD_HTTP_HEADER_CONTENT_TYPE);
    /* raw uploads: any type but multipart (curl --data-binary sends
     * application/x-www-form-urlencoded; the bytes are taken as they are) */
    if ((flags & SL_R_RAW) && type_is(ct, "multipart/form-data"))
        r->bad_type = 1;
    if ((flags & SL_R_JSON) && !type_is(ct, "application/json"))
        r->bad_type = 1; /* also none: a cross-site form or fetch cannot send this type */
    return r;
}

/* The body's ledgers: its address's ('A' unknown callers, 'P' known ones)
 * and its account's ('U'; not in open mode), fixed at its first bytes. */
static void peer_keys(sl_http_req *r) {
    if (r->budget_key[0][0])
        return;
    peer_key_ip(r->ip, r->anon ? 'A' : 'P', r->budget_key[0]);
    if (!r->anon && r->user.id > 0 && (r->auth == SL_AUTH_SESSION || r->auth == SL_AUTH_TOKEN)) {
        unsigned char *k = r->budget_key[1];
        memset(k, 0, PEER_KEY);
        k[0] = 'U';
        memcpy(k + 1, &r->user.id, sizeof r->user.id);
    }
}

/* Count g more bytes against the body's address and account: 0, or -1
 * (either would pass its share; nothing counted). */
static int peer_reserve(sl_http_req *r, long long g) {
    sl_http_server *srv = r->srv;
    peer_keys(r);
    const unsigned char *ka = r->budget_key[0], *ku = r->budget_key[1];
    long long amax = r->anon ? srv->anon_peer_max : srv->peer_body_max;
    pthread_mutex_lock(&srv->bmu);
    int ok = pm_get(&srv->bodies, ka) + g <= amax &&
             (!ku[0] || pm_get(&srv->bodies, ku) + g <= srv->peer_body_max);
    if (ok && pm_add(&srv->bodies, ka, g) != 0)
        ok = 0;
    if (ok && ku[0] && pm_add(&srv->bodies, ku, g) != 0) {
        (void)pm_add(&srv->bodies, ka, -g);
        ok = 0;
    }
    pthread_mutex_unlock(&srv->bmu);
    return ok ? 0 : -1;
}

static void peer_release(sl_http_req *r, long long g) {
    if (!g || !r->budget_key[0][0])
        return;
    pthread_mutex_lock(&r->srv->bmu);
    (void)pm_add(&r->srv->bodies, r->budget_key[0], -g);
    if (r->budget_key[1][0])
        (void)pm_add(&r->srv->bodies, r->budget_key[1], -g);
    pthread_mutex_unlock(&r->srv->bmu);
}

/* Give back the memory of a body that will not be used (its budget too). */
static void drop_body(sl_http_req *r) {
    atomic_fetch_sub(&r->srv->buffered, (long long)r->cap);
    if (r->anon)
        atomic_fetch_sub(&r->srv->anon_buffered, (long long)r->cap);
    peer_release(r, (long long)r->cap);
    atomic_fetch_sub(&r->srv->held, (long long)r->held_n);
    r->held_n = 0;
    free(r->body);
    r->body = NULL;
    r->len = r->cap = 0;
}

/* Answer now (the rest of the body is read and dropped). */
static void answer_early(sl_http_req *r) {
    r->early = 1;
    drop_body(r);
}

/* Reserve grow more bytes of the body budgets: 0, or -1 (all bodies), -2
 * (the caller's address or account holds its share); nothing reserved. */
static int reserve(sl_http_req *r, size_t grow) {
    sl_http_server *srv = r->srv;
    long long g = (long long)grow;
    if (atomic_fetch_add(&srv->buffered, g) + g > (long long)srv->cfg.body_max) {
        atomic_fetch_sub(&srv->buffered, g);
        return -1;
    }
    if (r->anon && atomic_fetch_add(&srv->anon_buffered, g) + g > (long long)SL_HTTP_ANON_BUDGET) {
        atomic_fetch_sub(&srv->anon_buffered, g);
        atomic_fetch_sub(&srv->buffered, g);
        return -1;
    }
    if (peer_reserve(r, g) != 0) {
        if (r->anon)
            atomic_fetch_sub(&srv->anon_buffered, g);
        atomic_fetch_sub(&srv->buffered, g);
        return -2;
    }
    return 0;
}

/* Give back what reserve(r, grow) counted. */
static void unreserve(sl_http_req *r, size_t grow) {
    atomic_fetch_sub(&r->srv->buffered, (long long)grow);
    if (r->anon)
        atomic_fetch_sub(&r->srv->anon_buffered, (long long)grow);
    peer_release(r, (long long)grow);
}

/* At a streamed upload's first full part (on its worker, the connection
 * suspended): hold the whole body in memory instead of staging it, where
 * there is room for all of it now: its Content-Length (a chunked body is
 * staged) within --hold-max for all uploads held, the body budget of all
 * requests and its address's and account's shares. 1: held (the memory of
 * the whole body reserved, counted until the request ends; the buffer grows
 * to it by held_grow once the first part passed the route's checks), 0:
 * staged as before (docs/server.md "Held in memory, or streamed into the
 * database"). */
static int hold_whole(sl_http_req *r) {
    sl_http_server *srv = r->srv;
    const char *cl = sl_http_header(r, "Content-Length");
    int64_t total = 0;
    if (!cl || sl_http_parse_int(cl, 1, (int64_t)r->limit, &total) != 0 ||
        (uint64_t)total < r->seen)
        return 0;
    size_t cap = (size_t)total + 1;
    long long h = (long long)cap;
    if (srv->cfg.hold_max == 0 ||
        atomic_fetch_add(&srv->held, h) + h > (long long)srv->cfg.hold_max) {
        if (srv->cfg.hold_max)
            atomic_fetch_sub(&srv->held, h);
        return 0;
    }
    size_t grow = cap > r->cap ? cap - r->cap : 0;
    if (grow && reserve(r, grow) != 0) {
        atomic_fetch_sub(&srv->held, h);
        return 0;
    }
    r->held = 1;
    r->held_n = (uint64_t)h;
    r->held_grow = grow;
    return 1;
}

/* The buffer of a held body grown to what hold_whole reserved, once its
 * first part passed the route's checks (a body refused there never takes
 * the memory). 0, or -1: no memory (the reservation given back, the body
 * to be staged after all). */
static int held_grow(sl_http_req *r) {
    size_t grow = r->held_grow, cap = r->cap + grow;
    r->held_grow = 0;
    char *b = grow ? realloc(r->body, cap) : r->body;
    if (grow && !b) {
        unreserve(r, grow);
        atomic_fetch_sub(&r->srv->held, (long long)r->held_n);
        r->held_n = 0;
        r->held = 0;
        return -1;
    }
    r->body = b;
    r->cap = cap;
    return 0;
}

/* Append a body chunk. Bodies past the route's cap are counted, not kept
 * (413 at the end); a client that sends more than twice the cap is cut off
 * (-1). All bodies together stay within cfg.body_max, those of unknown
 * callers within SL_HTTP_ANON_BUDGET: beyond, 503 busy, never a body cut
 * short and handled as if whole. Buffers grow geometrically. */
static int append(sl_http_req *r, const char *data, size_t n) {
    r->seen += n;
    if (r->early || r->too_large) /* answered already: read and dropped */
        return r->seen > 2 * (uint64_t)r->limit + (1u << 20) ? -1 : 0;
    if (r->seen > r->limit) {
        r->too_large = 1;
        drop_body(r);
        return 0;
    }
    if (r->len + n + 1 > r->cap) {
        size_t cap = r->cap ? r->cap : 4096;
        while (cap < r->len + n + 1)
            cap *= 2;
        if (cap > r->limit + 1)
            cap = r->limit + 1;
        /* a streamed body holds one part and the chunk that completed it */
        size_t part_cap = SL_HTTP_UPLOAD_PART + (64u << 10);
        if (r->route && r->route->stage && cap > part_cap && r->len + n + 1 <= part_cap)
            cap = part_cap;
        if (cap < r->len + n + 1)
            cap = r->len + n + 1;
        int full = reserve(r, cap - r->cap);
        if (full == -2) {
            sl_http_error(r, 503, "busy", "",
                          "too many unfinished request bodies from this %s at once (%lld MiB "
                          "held): finish or close them, then try again",
                          r->budget_key[1][0] ? "account or address" : "address",
                          (r->anon ? r->srv->anon_peer_max : r->srv->peer_body_max) >> 20);
            answer_early(r);
            return 0;
        } else if (full) {
            sl_http_error(r, 503, "busy", "",
                          "the server holds too many request bodies at once: try again shortly");
            answer_early(r);
            return 0;
        }
        char *b = realloc(r->body, cap);
        if (!b) {
            unreserve(r, cap - r->cap);
            return -1;
        }
        r->body = b;
        r->cap = cap;
    }
    memcpy(r->body + r->len, data, n);
    r->len += n;
    r->body[r->len] = '\0';
    r->kept += n;
    if (r->route && (r->route->flags & SL_R_RAW))
        sl_sha256_update(&r->sha, data, n);
    return 0;
}

/* Hand the part held in r->body to a worker (the connection waits, so a
 * fast client cannot outrun the database); queue full: 503 at the end. */
static void stage(sl_http_req *r) {
    long long n = (long long)r->len;
    if (atomic_fetch_add(&r->srv->staged, n) + n > (long long)r->srv->cfg.staging_max) {
        atomic_fetch_sub(&r->srv->staged, n);
        r->early = 1;
        sl_http_error(r, 503, "busy", "",
                      "too many large uploads in progress at once: try again shortly");
        return;
    }
    r->staged += (uint64_t)n;
    put_db(r);
    r->state = 1;
    r->job = SL_HTTP_JOB_STAGE;
    track_request(r->srv, r->conn, 3); /* not read meanwhile: no rate to keep */
    suspend(r->srv, r);
    if (enqueue(r->srv, r) == 0)
        return;
    track_request(r->srv, r->conn, 2);
    r->state = 0;
    r->job = SL_HTTP_JOB_ROUTE;
    sl_http_error(r, 503, "busy", "", "the analysis queue is full: try again shortly");
    answer_early(r);
    resume(r->srv, r);
}

/* Check a request before its body is kept: the route exists, the body's
 * type suits it and the caller may use it (on the first bytes of a body,
 * or when a request without one is complete). 0 admitted, -1 answered
 * (the response is set, and any body is read and dropped). The database
 * connection of the check is given back: a body that arrives slowly holds
 * none. */
/* MHD_get_connection_values callback: stop at the first query parameter the
 * route does not take. */
static enum MHD_Result first_unknown(void *cls, enum MHD_ValueKind kind, const char *key,
                                     const char *value) {
    (void)kind;
    (void)value;
    sl_http_req *r = cls;
    if (key && sl_http_query_known(r->route, key))
        return MHD_YES;
    sl_http_error(r, 400, "invalid", key ? key : "", "unknown query parameter %.80s on %.80s",
                  key ? key : "", r->route->pattern);
    return MHD_NO;
}

/* 400 for a query parameter the route does not take; 0 if none. */
static int unknown_query(sl_http_req *r) {
    if (r->resp.status)
        return 0;
    MHD_get_connection_values(r->conn, MHD_GET_ARGUMENT_KIND, first_unknown, r);
    return r->resp.status != 0;
}

static int admit(sl_http_req *r, int has_body) {
    if (r->admitted)
        return r->early ? -1 : 0;
    r->admitted = 1;
    if (r->bad_path == 404)
        sl_http_error(r, 404, "not_found", "path", "no such resource: %s", r->url);
    else if (r->bad_path)
        sl_http_error(r, 405, "method_not_allowed", "method", "%s is not allowed on %s", r->method,
                      r->url);
    else if (unknown_query(r))
        ; /* 400 set */
    else if (r->too_large)
        sl_http_error(r, 413, "too_large", "body", "request body larger than %zu bytes", r->limit);
    else if (r->bad_type && has_body)
        sl_http_error(r, 415, "unsupported_media_type", "Content-Type",
                      (r->route->flags & SL_R_RAW)
                          ? "send the file as the raw request body (not a multipart form)"
                          : "send the body as application/json");
    else if (needs_db(r->route) && take_db(r) != 0)
        ; /* 503 set */
    else if (sl_http_authorize(r) == 0) {
        if (r->auth == SL_AUTH_NONE && (r->route->flags & SL_R_PUBLIC)) {
            r->anon = 1; /* e.g. a login: small bodies, a small shared budget */
            if (r->limit > SL_HTTP_SMALL_MAX)
                r->limit = SL_HTTP_SMALL_MAX;
        }
        return 0;
    }
    answer_early(r);
    return -1;
}

/* ---- answers kept per connection (SL_R_MEMO) --------------------------------
 * The key: the method, the path, every query argument in order (lengths
 * before bytes, so no value can pass for another split) and the caller (how
 * authenticated, user id, role). Found only in a held snapshot of the same
 * data version as the one the answer was read in (sl_db_memo_get): any
 * commit since, by anyone, and it is not found. */
typedef struct {
    char buf[2048];
    size_t n;
    int over;
} memo_key;

static void key_put(memo_key *k, const char *s, size_t n) {
    if (k->over || n > sizeof k->buf - k->n - sizeof(uint32_t)) {
        k->over = 1;
        return;
    }
    uint32_t len = (uint32_t)n;
    memcpy(k->buf + k->n, &len, sizeof len);
    memcpy(k->buf + k->n + sizeof len, s, n);
    k->n += sizeof len + n;
}

static enum MHD_Result key_arg(void *cls, enum MHD_ValueKind kind, const char *key,
                               const char *value) {
    (void)kind;
    memo_key *k = cls;
    key_put(k, key, strlen(key));
    if (value)
        key_put(k, value, strlen(value));
    else
        key_put(k, "\x01", 1); /* "?a" is not "?a=" */
    return MHD_YES;
}

static int memo_key_of(sl_http_req *r, memo_key *k) {
    k->n = 0;
    k->over = 0;
    key_put(k, r->method, strlen(r->method));
    key_put(k, r->url, strlen(r->url));
    (void)MHD_get_connection_values(r->conn, MHD_GET_ARGUMENT_KIND, key_arg, k);
    int64_t who[3] = {r->auth, r->user.id, r->role};
    key_put(k, (const char *)who, sizeof who);
    return k->over ? -1 : 0;
}

/* 1 if the kept answer was set */
static int memo_answer(sl_http_req *r, memo_key *k) {
    const char *val;
    size_t n;
    if (!sl_db_read_held(r->db) || memo_key_of(r, k) != 0 ||
        !sl_db_memo_get(r->db, k->buf, k->n, &val, &n))
        return 0;
    char *copy = malloc(n ? n : 1);
    if (!copy)
        return 0;
    memcpy(copy, val, n);
    return sl_http_take(r, 200, "application/json", copy, n) == 0;
}

/* after the handler: keep a plain 200 JSON answer read in the snapshot
 * still held (a write since ends it: then nothing is kept) */
static void memo_keep(sl_http_req *r, memo_key *k) {
    const sl_http_resp *o = &r->resp;
    if (o->status != 200 || !o->type || strcmp(o->type, "application/json") != 0 || o->cache ||
        o->cookie[0][0] || o->cookie[1][0] || o->disposition[0] || o->etag[0] || o->location[0] ||
        o->file_id > 0 || !sl_db_read_held(r->db) || k->over || !k->n)
        return;
    (void)sl_db_memo_put(r->db, k->buf, k->n, o->body ? o->body : "", o->body ? o->len : 0);
}

/* Run the route's handler: on a worker (the connection is suspended until
 * it is done) or here. */
static enum MHD_Result run_handler(sl_http_server *srv, sl_http_req *r) {
    if (r->route->flags & SL_R_WORKER) {
        put_db(r); /* queued jobs must not hold the pool */
        r->state = 1;
        suspend(srv, r);
        if (enqueue(srv, r) == 0)
            return MHD_YES;
        sl_http_error(r, 503, "busy", "", "the analysis queue is full: try again shortly");
        r->state = 2;
        resume(srv, r);
        return MHD_YES;
    }
    if (!needs_db(r->route) || take_db(r) == 0) {
        memo_key k; /* its buffer is written before it is read: not cleared */
        k.n = 0;
        k.over = 0;
        if (!(r->route->flags & SL_R_MEMO) || !memo_answer(r, &k)) {
            sl_http_call_route(r);
            if (r->route->flags & SL_R_MEMO)
                memo_keep(r, &k);
        }
    }
    sl_db_read_release(r->db); /* the open-mode read (http_auth.c) ends with the handler */
    r->state = 2;
    return send_response(r);
}

static enum MHD_Result on_request(void *cls, struct MHD_Connection *c, const char *url,
                                  const char *method, const char *version, const char *upload_data,
                                  size_t *upload_data_size, void **con_cls) {
    sl_http_server *srv = cls;
    sl_http_req *r = *con_cls;
    if (!r) {
        r = new_request(srv, c, url, method);
        if (!r)
            return MHD_NO;
        *con_cls = r;
        atomic_fetch_add(&srv->inflight, 1);
        if (atomic_load(&srv->draining)) {
            sl_http_error(r, 503, "busy", "", "the server is shutting down");
            r->state = 2;
            return send_response(r);
        }
        if (check_head(r, c, version) != 0) {
            r->state = 2;
            return send_response(r);
        }
        if (r->too_large) { /* refuse before the body is sent (closes the connection) */
            sl_http_error(r, 413, "too_large", "body", "request body larger than %zu bytes",
                          r->limit);
            r->state = 2;
            return send_response(r);
        }
        return MHD_YES;
    }
    if (*upload_data_size) {
        track_bytes(srv, c, *upload_data_size);
        if (r->state == 0 && !r->admitted) {
            (void)admit(r, 1); /* on the first bytes: nothing kept for a request refused */
            put_db(r);
        }
        if (r->state == 0 && append(r, upload_data, *upload_data_size) < 0)
            return MHD_NO;
        *upload_data_size = 0;
        if (r->state == 0 && !r->early && !r->held && r->len >= SL_HTTP_UPLOAD_PART && r->route &&
            r->route->stage)
            stage(r); /* a full part: checked, then held or into the database */
        return MHD_YES;
    }
    if (r->state == 1)
        return MHD_YES;
    if (r->state == 2)
        return send_response(r);
    track_request(srv, c, 1);        /* the body is complete */
    if (r->too_large && !r->early) { /* a chunked body past its cap */
        sl_http_error(r, 413, "too_large", "body", "request body larger than %zu bytes", r->limit);
        r->early = 1;
    }
    if (admit(r, 0) != 0 || r->early) {
        r->state = 2;
        return send_response(r);
    }
    return run_handler(srv, r);
}

static void on_completed(void *cls, struct MHD_Connection *c, void **con_cls,
                         enum MHD_RequestTerminationCode toe) {
    (void)toe;
    sl_http_server *srv = cls;
    sl_http_req *r = *con_cls;
    if (!r)
        return;
    track_request(srv, c, 0);
    put_db(r);
    if (r->upload_id) /* cut off, or failed before its file was stored */
        discard_later(srv, r->upload_id);
    atomic_fetch_sub(&srv->staged, (long long)r->staged);
    drop_body(r);
    sl_sha256_free(&r->sha);
    free(r->resp.body);
    free(r);
    *con_cls = NULL;
    atomic_fetch_sub(&srv->inflight, 1);
}

/* ---- start and stop ------------------------------------------------------------ */

static int is_loopback(const char *addr) {
    return !strcmp(addr, "localhost") || !strcmp(addr, "::1") || !strncmp(addr, "127.", 4);
}

/* Why requests from other machines could reach this server (NULL: they
 * cannot): open mode is for a lab's own machine only. A reverse proxy or a
 * public name forwards other machines' requests even on a loopback bind. */
static const char *reachable_from_elsewhere(sl_http_server *srv) {
    static _Thread_local char why[160];
    if (!srv->loopback) {
        snprintf(why, sizeof why, "it listens on %.60s, not a loopback address", srv->cfg.bind);
        return why;
    }
    if (srv->cfg.ntrusted_proxies > 0) {
        snprintf(why, sizeof why, "--trusted-proxy %.60s forwards other machines' requests",
                 srv->cfg.trusted_proxies[0]);
        return why;
    }
    for (int i = 0; i < srv->cfg.nallow_hosts; i++) {
        authority a;
        if (parse_authority(srv->cfg.allow_hosts[i], &a) == 0 && !is_loopback_name(a.name)) {
            snprintf(why, sizeof why, "--allow-host %.60s names it for other machines",
                     srv->cfg.allow_hosts[i]);
            return why;
        }
    }
    return NULL;
}

static int ensure_parent_dir(const char *path) {
    char dir[4096];
    snprintf(dir, sizeof dir, "%s", path);
    char *slash = strrchr(dir, '/');
    if (!slash || slash == dir)
        return 0;
    *slash = '\0';
    struct stat sb;
    if (stat(dir, &sb) == 0)
        return S_ISDIR(sb.st_mode) ? 0 : -1;
    return mkdir(dir, 0750) == 0 || errno == EEXIST ? 0 : -1;
}

/* the database target as shown: a URL's password ("user:pw@") masked */
static void shown_target(const char *target, char *out, size_t n) {
    const char *auth = strstr(target, "://");
    const char *at = auth ? strchr(auth + 3, '@') : NULL;
    const char *colon = auth ? strchr(auth + 3, ':') : NULL;
    const char *slash = auth ? strchr(auth + 3, '/') : NULL;
    if (at && colon && colon < at && (!slash || at < slash))
        snprintf(out, n, "%.*s:***%s", (int)(colon - target), target, at);
    else
        snprintf(out, n, "%s", target);
}

static int no_row(void *ctx, const sl_db_subject *s) {
    (void)ctx;
    (void)s;
    return 0;
}

/* ---- queue threads --------------------------------------------------------
 * Each takes jobs from the database's queue (queue_worker.c) until the
 * server stops: woken at once by a batch queued here, and every
 * QUEUE_IDLE_MS for jobs queued by other servers. */

void sl_http_queue_kick(sl_http_server *srv) {
    pthread_mutex_lock(&srv->jmu);
    srv->jkick = 1;
    pthread_cond_broadcast(&srv->jcv);
    pthread_mutex_unlock(&srv->jmu);
}

typedef struct {
    sl_http_server *srv;
    int index;
} queue_arg;

static queue_arg queue_args[MAX_QUEUE_THREADS];

static int queue_wait(sl_http_server *srv, int ms) {
    struct timespec until;
    clock_gettime(CLOCK_REALTIME, &until);
    until.tv_sec += ms / 1000;
    until.tv_nsec += (long)(ms % 1000) * 1000000L;
    if (until.tv_nsec >= 1000000000L) {
        until.tv_sec++;
        until.tv_nsec -= 1000000000L;
    }
    pthread_mutex_lock(&srv->jmu);
    while (!srv->jkick && !srv->jstop)
        if (pthread_cond_timedwait(&srv->jcv, &srv->jmu, &until) != 0)
            break;
    srv->jkick = 0;
    int stop = srv->jstop;
    pthread_mutex_unlock(&srv->jmu);
    return stop;
}

static int queue_stopped(sl_http_server *srv) {
    pthread_mutex_lock(&srv->jmu);
    int stop = srv->jstop;
    pthread_mutex_unlock(&srv->jmu);
    return stop;
}

static void *queue_main(void *arg) {
    queue_arg *qa = arg;
    sl_http_server *srv = qa->srv;
    sl_qw_options o;
    sl_qw_options_default(&o, qa->index);
    o.quiet = srv->cfg.quiet;
    while (!queue_stopped(srv)) {
        sl_db *db = sl_db_pool_take(srv->pool, SL_HTTP_POOL_WAIT_MS);
        if (!db)
            continue;
        int did = 0;
        sl_error err;
        sl_error_clear(&err);
        atomic_fetch_add(&srv->busy, 1);
        int ret = sl_qw_step(db, &o, &did, &err);
        atomic_fetch_sub(&srv->busy, 1);
        sl_db_pool_put(srv->pool, db);
        if (ret != SL_OK && !srv->cfg.quiet)
            fprintf(stderr, "strikelab serve: analysis job: %s\n", err.message);
        if ((!did || ret != SL_OK) && queue_wait(srv, QUEUE_IDLE_MS))
            break;
    }
    return NULL;
}

static void stop_queue_threads(sl_http_server *srv) {
    pthread_mutex_lock(&srv->jmu);
    srv->jstop = 1;
    pthread_cond_broadcast(&srv->jcv);
    pthread_mutex_unlock(&srv->jmu);
    for (int i = 0; i < srv->nqthreads; i++)
        pthread_join(srv->qthreads[i], NULL);
    srv->nqthreads = 0;
}

/* libmicrohttpd's messages (stderr), at most LOG_BURST in 10 s: a flood of
 * slow clients makes one per connection cut ("Socket has been disconnected
 * when reading request"), which would fill the log; those beyond are
 * counted and the count said with the next message let through. */
static void mhd_log(void *cls, const char *fmt, va_list ap) {
    static pthread_mutex_t mu = PTHREAD_MUTEX_INITIALIZER;
    static double t0;
    static long n, dropped;
    (void)cls;
    double now = now_s();
    pthread_mutex_lock(&mu);
    if (now - t0 >= 10.0) {
        t0 = now;
        n = 0;
    }
    if (n >= LOG_BURST) {
        dropped++;
        pthread_mutex_unlock(&mu);
        return;
    }
    n++;
    if (dropped)
        fprintf(stderr, "strikelab: (%ld more libmicrohttpd messages not shown)\n", dropped);
    dropped = 0;
    vfprintf(stderr, fmt, ap);
    pthread_mutex_unlock(&mu);
}

/* The connection limits (within the open-files limit, raised to its hard
 * limit if need be), the connection table and the peer ledgers: 0 or -1. */
static int limits_init(sl_http_server *srv) {
    int want = srv->cfg.max_conns;
    struct rlimit rl;
    rlim_t need = (rlim_t)want + CONN_MARGIN + 256; /* database files, pipes, logs */
    if (getrlimit(RLIMIT_NOFILE, &rl) == 0 && rl.rlim_cur != RLIM_INFINITY && rl.rlim_cur < need) {
        rl.rlim_cur = rl.rlim_max == RLIM_INFINITY || rl.rlim_max >= need ? need : rl.rlim_max;
        (void)setrlimit(RLIMIT_NOFILE, &rl);
        if (getrlimit(RLIMIT_NOFILE, &rl) == 0 && rl.rlim_cur < need) {
            long fit = (long)rl.rlim_cur - CONN_MARGIN - 256;
            want = fit < 16 ? 16 : (int)fit;
            fprintf(stderr,
                    "strikelab serve: the open-files limit (%ld, ulimit -n) allows %d "
                    "connections, not %d\n",
                    (long)rl.rlim_cur, want, srv->cfg.max_conns);
        }
    }
    srv->max_conns = want;
    srv->per_peer = want / 8 < 2                       ? 2
                    : want / 8 > SL_HTTP_CONN_PER_PEER ? SL_HTTP_CONN_PER_PEER
                                                       : want / 8;
    long long share = (long long)(srv->cfg.body_max / SL_HTTP_PEER_SHARE);
    if (share < (long long)SL_HTTP_PEER_BODY_MIN)
        share = (long long)SL_HTTP_PEER_BODY_MIN;
    srv->peer_body_max =
        share < (long long)srv->cfg.body_max ? share : (long long)srv->cfg.body_max;
    srv->anon_peer_max = (long long)(SL_HTTP_ANON_BUDGET / SL_HTTP_PEER_SHARE);
    srv->ntracks = (size_t)want + CONN_MARGIN + 64;
    srv->tracks = calloc(srv->ntracks, sizeof *srv->tracks);
    if (!srv->tracks || pm_init(&srv->conns, srv->ntracks) != 0 ||
        pm_init(&srv->bodies, 2 * srv->ntracks) != 0) {
        fprintf(stderr, "strikelab serve: out of memory for %d connections\n", want);
        return -1;
    }
    return 0;
}

static void limits_free(sl_http_server *srv) {
    free(srv->tracks);
    free(srv->conns.slot);
    free(srv->bodies.slot);
    srv->tracks = NULL;
    srv->conns.slot = srv->bodies.slot = NULL;
}

/* ---- staged uploads belong to the server that writes them (issue 16) --
 * Each server registers (db/servers.c) and renews its lease every
 * SL_DB_SERVER_RENEW_S; its uploads carry its id. At start and at every
 * renewal a server removes the uploads of servers that are gone: those
 * whose lease ran out (SL_DB_SERVER_LEASE_S, any host), and at once those
 * of its own host and process namespace whose process no longer exists (a
 * killed server restarted). Another live server's parts are never touched. */

int64_t sl_http_server_id(const sl_http_server *srv) {
    return srv->server_id;
}

/* host name, boot id and PID namespace: where a pid names one process */
static void host_identity(char *out, size_t n) {
    char host[64] = "", boot[40] = "", ns[64] = "";
    if (gethostname(host, sizeof host - 1) != 0)
        host[0] = '\0';
    FILE *f = fopen("/proc/sys/kernel/random/boot_id", "r");
    if (f) {
        if (!fgets(boot, sizeof boot, f))
            boot[0] = '\0';
        fclose(f);
        boot[strcspn(boot, "\n")] = '\0';
    }
    ssize_t k = readlink("/proc/self/ns/pid", ns, sizeof ns - 1);
    ns[k > 0 ? k : 0] = '\0';
    snprintf(out, n, "%s %s %s", host, boot, ns);
}

/* Remove the uploads of gone servers; how many, or -1 (err set). */
static int64_t sweep_servers(sl_http_server *srv, sl_db *db, sl_error *err) {
    sl_db_server list[64];
    int n = 0;
    int64_t removed = 0, now = (int64_t)time(NULL);
    if (sl_db_server_list(db, list, 64, &n, err) != SL_OK)
        return -1;
    for (int i = 0; i < n; i++) {
        const sl_db_server *o = &list[i];
        if (o->id == srv->server_id || strcmp(o->host, srv->host_id) || !srv->host_id[0])
            continue;
        int dead = o->pid == (int64_t)getpid() || o->pid <= 0 ||
                   (kill((pid_t)o->pid, 0) != 0 && errno == ESRCH);
        if (dead && sl_db_server_drop(db, o->id, &removed, err) != SL_OK)
            return -1;
    }
    if (sl_db_upload_discard_orphans(db, now, SL_DB_SERVER_LEASE_S, &removed, err) != SL_OK)
        return -1;
    return removed;
}

static void *lease_main(void *arg) {
    sl_http_server *srv = arg;
    int failing = 0;
    while (!atomic_load(&srv->lease_stop)) {
        for (int t = 0; t < SL_DB_SERVER_RENEW_S * 10 && !atomic_load(&srv->lease_stop); t++) {
            struct timespec tick = {0, 100 * 1000 * 1000};
            nanosleep(&tick, NULL);
        }
        if (atomic_load(&srv->lease_stop))
            break;
        sl_db *db = sl_db_pool_take(srv->pool, 1000);
        if (!db)
            continue;
        sl_error err;
        sl_error_clear(&err);
        int ok = sl_db_server_renew(db, srv->server_id, srv->host_id, (int64_t)getpid(),
                                    (int64_t)time(NULL), &err) == SL_OK &&
                 sweep_servers(srv, db, &err) >= 0;
        sl_db_pool_put(srv->pool, db);
        if (!ok && !failing) /* said once, not every few seconds */
            fprintf(stderr,
                    "strikelab serve: cannot renew this server's lease (its uploads in "
                    "progress are removed by other servers after %d s): %s\n",
                    SL_DB_SERVER_LEASE_S, err.message);
        failing = !ok;
    }
    return NULL;
}

/* ---- the server's life: start, wait, drain, stop -------------------------- */

/* The configuration with its defaults, the embedded OpenAPI, the signals
 * blocked (every thread MHD starts inherits that). 0, or 1 with the message
 * printed. */
static int serve_start_config(sl_http_server *srv, const sl_http_config *cfg, sigset_t *sigs) {
    memset(srv, 0, sizeof *srv);
    srv->cfg = *cfg;
    if (!srv->cfg.staging_max)
        srv->cfg.staging_max = SL_HTTP_STAGED_BUDGET;
    if (!srv->cfg.body_max)
        srv->cfg.body_max = SL_HTTP_BODY_BUDGET;
    if (srv->cfg.hold_max == SL_HTTP_HOLD_DEFAULT)
        srv->cfg.hold_max = srv->cfg.body_max / 4;
    if (srv->cfg.hold_max > srv->cfg.body_max)
        srv->cfg.hold_max = srv->cfg.body_max;
    if (!srv->cfg.min_rate)
        srv->cfg.min_rate = SL_HTTP_MIN_RATE;
    if (srv->cfg.max_conns <= 0)
        srv->cfg.max_conns = SL_HTTP_CONN_MAX;
    srv->loopback = is_loopback(cfg->bind);
    srv->open_allowed = reachable_from_elsewhere(srv) == NULL;
    atomic_store(&srv->port, cfg->port);
    if (sl_http_query_init() != 0) {
        fprintf(stderr, "strikelab serve: the embedded openapi.json does not parse\n");
        return 1;
    }

    /* the signals we wait for are blocked in every thread MHD starts */
    sigemptyset(sigs);
    sigaddset(sigs, SIGTERM);
    sigaddset(sigs, SIGINT);
    pthread_sigmask(SIG_BLOCK, sigs, NULL);
    signal(SIGPIPE, SIG_IGN);
    return 0;
}

/* The database opened, this server registered, the demo loaded. Refuses
 * open mode reachable from other machines. 0, or 1 with the message printed
 * and the database closed. */
static int serve_start_database(sl_http_server *srv) {
    const sl_http_config *cfg = &srv->cfg;
    sl_error err;
    sl_error_clear(&err);
    /* a file's folder is created; a URL (postgresql://...) names a server */
    if (!strstr(cfg->db_path, "://") && ensure_parent_dir(cfg->db_path) != 0) {
        fprintf(stderr, "strikelab serve: cannot create the folder of %s: %s\n", cfg->db_path,
                strerror(errno));
        return 1;
    }
    int nconn = cfg->threads + cfg->workers + cfg->queue_workers + 3; /* + lease_main */
    if (sl_db_pool_open(&srv->pool, cfg->db_path, nconn, &err) != SL_OK) {
        fprintf(stderr, "strikelab serve: %s\n", err.message);
        return 1;
    }
    sl_db *db = sl_db_pool_get(srv->pool);
    sl_http_refresh_mode(srv, db);
    if (cfg->demo) {
        int64_t nsub = 0;
        sl_db_subject_list(db, NULL, 1, 0, &nsub, no_row, NULL, NULL);
        if (nsub == 0 && sl_http_demo_load(db, &err) != SL_OK)
            fprintf(stderr, "strikelab serve: demo data not loaded: %s\n", err.message);
    }
    host_identity(srv->host_id, sizeof srv->host_id);
    int64_t stale = 0;
    if (sl_db_server_register(db, srv->host_id, (int64_t)getpid(), (int64_t)time(NULL),
                              &srv->server_id, &err) != SL_OK ||
        (stale = sweep_servers(srv, db, &err)) < 0)
        fprintf(stderr, "strikelab serve: %s\n", err.message);
    else if (stale && !cfg->quiet)
        fprintf(stderr, "strikelab serve: removed %lld unfinished upload(s) of stopped servers\n",
                (long long)stale);
    (void)sl_db_optimize(db, NULL); /* planner statistics for the data there is */
    sl_db_pool_put(srv->pool, db);
    const char *reachable = reachable_from_elsewhere(srv);
    if (reachable && !atomic_load(&srv->has_users)) {
        fprintf(stderr,
                "strikelab serve: refusing to serve without accounts: %s, so open mode (no "
                "users, everyone is admin) would be reachable from other machines. Create an "
                "admin first: strikelab user add NAME --role admin --db %s\n",
                reachable, cfg->db_path);
        if (srv->server_id > 0 && (db = sl_db_pool_take(srv->pool, 1000)) != NULL) {
            (void)sl_db_server_drop(db, srv->server_id, NULL, &err); /* it never served */
            sl_db_pool_put(srv->pool, db);
        }
        sl_db_pool_close(srv->pool);
        return 1;
    }
    return 0;
}

/* The limits, the lease thread, the analysis workers and the queue threads.
 * 0, or 1 with nothing of them left (the database is closed). */
static int serve_start_threads(sl_http_server *srv) {
    const sl_http_config *cfg = &srv->cfg;
    if (limits_init(srv) != 0) {
        limits_free(srv);
        sl_db_pool_close(srv->pool);
        return 1;
    }
    pthread_mutex_init(&srv->qmu, NULL);
    pthread_mutex_init(&srv->tmu, NULL);
    pthread_mutex_init(&srv->bmu, NULL);
    pthread_cond_init(&srv->qcv, NULL);
    if (srv->server_id > 0 && pthread_create(&srv->lease_thread, NULL, lease_main, srv) == 0)
        srv->lease_started = 1;
    int nw = cfg->workers < 1 ? 1 : cfg->workers > MAX_WORKERS ? MAX_WORKERS : cfg->workers;
    for (int i = 0; i < nw; i++)
        if (pthread_create(&srv->workers[i], NULL, worker_main, srv) == 0)
            srv->nworkers++;
    pthread_mutex_init(&srv->jmu, NULL);
    pthread_cond_init(&srv->jcv, NULL);
    int nq = cfg->queue_workers < 0                   ? 0
             : cfg->queue_workers > MAX_QUEUE_THREADS ? MAX_QUEUE_THREADS
                                                      : cfg->queue_workers;
    for (int i = 0; i < nq; i++) {
        queue_args[i] = (queue_arg){srv, i};
        if (pthread_create(&srv->qthreads[i], NULL, queue_main, &queue_args[i]) == 0)
            srv->nqthreads++;
    }
    return 0;
}

/* The MHD daemon listening on --bind and --port; prints the address served.
 * 0, or 1 with the message printed (the threads are still to be stopped). */
static int serve_start_listening(sl_http_server *srv) {
    const sl_http_config *cfg = &srv->cfg;
    struct sockaddr_in sa4;
    struct sockaddr_in6 sa6;
    struct sockaddr *sa = NULL;
    /* TURBO: no per-connection fcntl / cork round trips (Linux, epoll) */
    unsigned flags = MHD_USE_INTERNAL_POLLING_THREAD | MHD_USE_EPOLL | MHD_ALLOW_SUSPEND_RESUME |
                     MHD_USE_ERROR_LOG | MHD_USE_TURBO;
    const char *bind = !strcmp(cfg->bind, "localhost") ? "127.0.0.1" : cfg->bind;
    memset(&sa4, 0, sizeof sa4);
    memset(&sa6, 0, sizeof sa6);
    if (inet_pton(AF_INET, bind, &sa4.sin_addr) == 1) {
        sa4.sin_family = AF_INET;
        sa4.sin_port = htons((uint16_t)cfg->port);
        sa = (struct sockaddr *)&sa4;
    } else if (inet_pton(AF_INET6, bind, &sa6.sin6_addr) == 1) {
        sa6.sin6_family = AF_INET6;
        sa6.sin6_port = htons((uint16_t)cfg->port);
        sa = (struct sockaddr *)&sa6;
        flags |= MHD_USE_IPv6;
    } else {
        fprintf(stderr, "strikelab serve: --bind %s is not an IPv4 or IPv6 address\n", cfg->bind);
        return 1;
    }
    /* 16 KiB of connection memory, not 64: MHD clears the pool between the
     * requests of a keep-alive connection, and at 64 KiB that clearing cost a
     * quarter of the small-read throughput (measured with bench_http.sh).
     * Bodies are copied out as they arrive, so the pool only holds headers. */
    srv->daemon = MHD_start_daemon(
        flags, (uint16_t)cfg->port, accept_peer, srv, on_request, srv, MHD_OPTION_EXTERNAL_LOGGER,
        mhd_log, NULL, MHD_OPTION_SOCK_ADDR, sa, MHD_OPTION_THREAD_POOL_SIZE,
        (unsigned)(cfg->threads < 1 ? 1 : cfg->threads), MHD_OPTION_CONNECTION_LIMIT,
        (unsigned)(srv->max_conns + CONN_MARGIN), MHD_OPTION_NOTIFY_CONNECTION, on_connection, srv,
        MHD_OPTION_CONNECTION_MEMORY_LIMIT, (size_t)(16 * 1024), MHD_OPTION_CONNECTION_TIMEOUT,
        (unsigned)30, MHD_OPTION_LISTEN_BACKLOG_SIZE, (unsigned)512, MHD_OPTION_NOTIFY_COMPLETED,
        on_completed, srv, MHD_OPTION_UNESCAPE_CALLBACK, unescape, NULL, MHD_OPTION_END);
    if (!srv->daemon) {
        fprintf(stderr, "strikelab serve: cannot listen on %s port %d (in use, or not allowed)\n",
                cfg->bind, cfg->port);
        return 1;
    }
    const union MHD_DaemonInfo *info = MHD_get_daemon_info(srv->daemon, MHD_DAEMON_INFO_BIND_PORT);
    int port = info ? (int)info->port : cfg->port;
    atomic_store(&srv->port, port);
    char shown[1024];
    shown_target(cfg->db_path, shown, sizeof shown);
    printf("strikelab: serving http://%s%s%s:%d/ (database %s, %s)\n",
           sa == (struct sockaddr *)&sa6 ? "[" : "", bind, sa == (struct sockaddr *)&sa6 ? "]" : "",
           port, shown,
           sl_http_open_mode(srv) ? "open mode: no accounts, loopback only" : "accounts");
    fflush(stdout);
    return 0;
}

/* Serve until SIGTERM or SIGINT; sweep slow request heads every second.
 * Returns the signal. */
static int serve_wait(sl_http_server *srv, const sigset_t *sigs) {
    for (;;) {
        struct timespec sec = {1, 0};
        int sig = sigtimedwait(sigs, NULL, &sec);
        if (sig > 0)
            return sig;
        sweep_heads(srv);
    }
}

/* Let requests in flight finish for at most SL_HTTP_DRAIN_S (3 s: the server
 * exits within 5 s of SIGTERM, docs/server.md); new ones get 503 and
 * Connection: close. (MHD_quiesce_daemon panics in 0.9.75 with a thread pool
 * and epoll, so the listen socket stays open until the stop.) An analysis
 * still running after SL_HTTP_STOP_S ends the process here (_exit). */
static void serve_drain(sl_http_server *srv, int sig) {
    if (!srv->cfg.quiet)
        fprintf(stderr, "strikelab: signal %d: finishing requests in flight\n", sig);
    atomic_store(&srv->draining, 1);
    double t_stop = now_s();
    /* jobs still waiting in the queue are answered 503 now */
    pthread_mutex_lock(&srv->qmu);
    srv->stopping = 1;
    while (srv->qlen) {
        sl_http_req *r = srv->queue[srv->qhead];
        srv->qhead = (srv->qhead + 1) % QUEUE_MAX;
        srv->qlen--;
        sl_http_error(r, 503, "busy", "", "the server is shutting down");
        if (r->job == SL_HTTP_JOB_STAGE) {
            r->job = SL_HTTP_JOB_ROUTE;
            r->state = 0;
            track_request(srv, r->conn, 2);
            answer_early(r);
        } else {
            r->state = 2;
        }
        resume(srv, r);
    }
    pthread_cond_broadcast(&srv->qcv);
    pthread_mutex_unlock(&srv->qmu);
    stop_queue_threads(srv); /* each finishes the job it holds (or leaves it uncommitted) */
    /* requests in flight may finish for a while; clients that do not read
     * their responses are not waited for */
    struct timespec tick = {0, 10 * 1000 * 1000};
    while (atomic_load(&srv->inflight) > 0 && now_s() - t_stop < SL_HTTP_DRAIN_S)
        nanosleep(&tick, NULL);
    while ((atomic_load(&srv->suspended) > 0 || atomic_load(&srv->busy) > 0) &&
           now_s() - t_stop < SL_HTTP_STOP_S)
        nanosleep(&tick, NULL);
    if (atomic_load(&srv->suspended) > 0 || atomic_load(&srv->busy) > 0) {
        /* an analysis still running: its transaction is not committed, so
         * exiting loses nothing acknowledged (SQLite rolls it back) */
        fprintf(stderr,
                "strikelab: stopping with %d analysis job(s) unfinished: nothing of "
                "them is stored; their clients get no answer and may retry\n",
                atomic_load(&srv->busy));
        fflush(stderr);
        _exit(0);
    }
}

/* The daemon (when it listens), the threads, this server's row (its uploads
 * in progress end with it) and the database. */
static void serve_stop(sl_http_server *srv) {
    if (srv->daemon)
        MHD_stop_daemon(srv->daemon);
    srv->daemon = NULL;
    stop_queue_threads(srv);
    pthread_mutex_lock(&srv->qmu);
    srv->stopping = 1;
    pthread_cond_broadcast(&srv->qcv);
    pthread_mutex_unlock(&srv->qmu);
    for (int i = 0; i < srv->nworkers; i++)
        pthread_join(srv->workers[i], NULL);
    pthread_mutex_destroy(&srv->qmu);
    pthread_mutex_destroy(&srv->tmu);
    pthread_mutex_destroy(&srv->bmu);
    limits_free(srv);
    pthread_cond_destroy(&srv->qcv);
    pthread_mutex_destroy(&srv->jmu);
    pthread_cond_destroy(&srv->jcv);
    if (srv->lease_started) {
        atomic_store(&srv->lease_stop, 1);
        pthread_join(srv->lease_thread, NULL);
    }
    if (srv->server_id > 0) { /* its uploads in progress end with it */
        sl_db *sdb = sl_db_pool_take(srv->pool, 1000);
        if (sdb) {
            sl_error err;
            (void)sl_db_server_drop(sdb, srv->server_id, NULL, &err);
            sl_db_pool_put(srv->pool, sdb);
        }
    }
    sl_db_pool_close(srv->pool);
    sl_http_query_free();
}

int sl_http_serve(const sl_http_config *cfg) {
    static sl_http_server srv_storage;
    sl_http_server *srv = &srv_storage;
    sigset_t sigs;
    if (serve_start_config(srv, cfg, &sigs) != 0 || serve_start_database(srv) != 0 ||
        serve_start_threads(srv) != 0)
        return 1;
    if (serve_start_listening(srv) != 0) {
        serve_stop(srv);
        return 1;
    }
    serve_drain(srv, serve_wait(srv, &sigs));
    serve_stop(srv);
    return 0;
}
