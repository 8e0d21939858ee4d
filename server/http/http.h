/* http.h: the lab server's internals shared by the server/http/http_*.c files:
 * the request context kept in MHD's connection context, the response a
 * handler fills, the route table, auth and the analysis workers.
 *
 * Flow of one request (http_server.c): MHD calls the access handler once
 * with the headers (we create an sl_http_req and match the route), then once
 * per body chunk (appended, capped), then once more with no data: auth and
 * the role are checked and the route's handler runs, inline or on a worker
 * (MHD_suspend_connection, handler on a worker thread, resume), filling
 * req->resp. The response is queued on that later call, never on the first
 * (in MHD 0.9.75 that would force Connection: close).
 *
 * Ownership: sl_http_req is allocated on the first call and freed in the
 * completion callback; resp.body is malloc'd and handed to MHD
 * (MHD_RESPMEM_MUST_FREE). Handlers take a database connection with
 * sl_http_db(req): it is returned to the pool when the request ends.
 */
#ifndef SL_SERVER_HTTP_H
#define SL_SERVER_HTTP_H

#include <cjson/cJSON.h>
#include <stddef.h>
#include <stdint.h>

#include "sl_db.h"
#include "strikelab/error.h"
#include "strikelab/pipeline.h"
#include "strikelab/sha256.h" /* sl_sha256_ctx */

/* ---- limits ---------------------------------------------------------- */
#define SL_HTTP_JSON_MAX (1u << 20)        /* JSON request bodies: 1 MiB */
#define SL_HTTP_UPLOAD_MAX (64u << 20)     /* one uploaded file: 64 MiB */
#define SL_HTTP_SMALL_MAX (64u << 10)      /* bodies of routes taking none */
#define SL_HTTP_BODY_BUDGET (512ull << 20) /* all request bodies held at once */
#define SL_HTTP_UPLOAD_PART (256u << 10)   /* raw bodies staged in the database in parts */
#define SL_HTTP_STAGED_BUDGET (4ull << 30) /* default --staging-max: staged by all uploads */
/* default --hold-max: a quarter of body_max for uploads held whole in memory */
#define SL_HTTP_HOLD_DEFAULT UINT64_MAX
#define SL_HTTP_ANON_BUDGET (16ull << 20) /* bodies of callers not (yet) known */
#define SL_HTTP_SESSION_TTL (12 * 3600)   /* s */
#define SL_HTTP_POOL_WAIT_MS 1000         /* longest wait for a database connection */
#define SL_HTTP_RETRY_AFTER "2"           /* s, Retry-After of every 503 */
#define SL_HTTP_DRAIN_S 3.0               /* SIGTERM: requests in flight may finish */
#define SL_HTTP_STOP_S 4.5                /* SIGTERM: exit within this, whatever runs */
/* slow clients (docs/server.md, "Slow clients") */
#define SL_HTTP_CONN_MAX 1024              /* default --max-connections */
#define SL_HTTP_CONN_PER_PEER 128          /* from one IPv4 address or IPv6 /64, at most */
#define SL_HTTP_HEAD_S 10.0                /* the whole request head (and a keep-alive pause) */
#define SL_HTTP_MIN_RATE (4u << 10)        /* default --min-rate: bytes/s of a body ... */
#define SL_HTTP_RATE_WINDOW_S 10.0         /* ... in every window of this, else it is cut */
#define SL_HTTP_PEER_SHARE 16              /* one address or account: body budget / this */
#define SL_HTTP_PEER_BODY_MIN (4ull << 20) /* ... but at least this (the whole if smaller) */

enum sl_http_role { SL_ROLE_NONE = 0, SL_ROLE_VIEWER = 1, SL_ROLE_MEMBER = 2, SL_ROLE_ADMIN = 3 };
enum sl_http_auth { SL_AUTH_NONE = 0, SL_AUTH_OPEN, SL_AUTH_SESSION, SL_AUTH_TOKEN };
/* run the route's fn (the body is complete), or stage one part of it */
enum sl_http_job { SL_HTTP_JOB_ROUTE = 0, SL_HTTP_JOB_STAGE = 1 };

/* route flags */
#define SL_R_PUBLIC 1u /* no auth needed */
#define SL_R_JSON 2u   /* body is JSON (Content-Type application/json), <= JSON_MAX */
#define SL_R_RAW 4u    /* body is a raw file, <= UPLOAD_MAX */
#define SL_R_WORKER 8u /* runs on an analysis worker, not on an MHD thread */
/* a GET whose 200 answer is a function of the path, the query, the caller
 * and the database alone: kept per database connection and answered again
 * while nothing was committed since (http_server.c, docs/server.md) */
#define SL_R_MEMO 16u

typedef struct sl_http_server sl_http_server;
typedef struct sl_http_req sl_http_req;

typedef int (*sl_http_handler)(sl_http_req *req);

typedef struct sl_http_route {
    const char *method;  /* "GET", "POST", ... */
    const char *pattern; /* "/api/v1/trials/{id}/files/{file_id}": {x} = integer > 0 */
    int role;            /* minimum role (ignored with SL_R_PUBLIC) */
    unsigned flags;
    sl_http_handler fn;
    /* SL_R_RAW routes that stream their body to the database: called on a
     * worker with each part (req->body, req->len <= about UPLOAD_PART) while
     * the body arrives, after authorization; 0, or -1 with the error
     * response set (the rest of the body is then read and dropped). fn runs
     * when the body is complete, with the last part in req->body. */
    sl_http_handler stage;
} sl_http_route;

extern const sl_http_route sl_http_routes[];
extern const size_t sl_http_nroutes;

typedef struct sl_http_resp {
    int status;
    char *body; /* malloc'd, may be NULL (empty) */
    size_t len;
    const char *type;      /* Content-Type */
    const char *cache;     /* Cache-Control, NULL: no-store */
    char cookie[2][256];   /* Set-Cookie values, "" if none */
    char disposition[320]; /* Content-Disposition, "" if none */
    char etag[80];
    char location[128];
    /* what a replay of this request's Idempotency-Key answers instead of
     * body (status 0: body itself): an answer that shows a secret once
     * (a new API token) is never kept, only this, without the secret */
    int replay_status;
    char replay[480];
    /* a stored file streamed in parts (file_id > 0): read from the database
     * under a short read transaction per part while it is sent, so no
     * connection is held and no copy of the file is kept */
    int64_t file_id;
    uint64_t file_size;
    char file_sha256[65];
} sl_http_resp;

struct sl_http_req {
    sl_http_server *srv;
    struct MHD_Connection *conn;
    char method[8];
    const char *url; /* MHD's, valid for the request */
    const sl_http_route *route;
    int bad_path;   /* 404 (no route) or 405 (method) pending */
    char allow[48]; /* 405: the path's methods, for the Allow header */
    int64_t id[2];  /* path parameters in order */
    /* body */
    char *body;
    size_t len, cap, limit;
    int too_large, bad_type;
    int admitted;      /* route, type and caller checked (on the first body bytes) */
    int anon;          /* a public route's body from an unknown caller (small budget) */
    uint64_t seen;     /* body bytes received, kept or not */
    uint64_t kept;     /* body bytes kept (held or staged), hashed into sha */
    sl_sha256_ctx sha; /* SHA-256 of the kept bytes: an upload's stored file must match */
    int64_t upload_id; /* staging row of a streamed body (0: none, or moved) */
    int held;          /* a streamed route's body held whole in memory, not staged */
    uint64_t held_n;   /* bytes of it counted against cfg.hold_max */
    size_t held_grow;  /* of them, reserved but not yet in the buffer */
    uint64_t staged;   /* bytes of it counted against SL_HTTP_STAGED_BUDGET */
    /* the per-address and per-account ledgers the body's memory is counted
     * in (fixed at its first reservation; key[0] 0: none) */
    unsigned char budget_key[2][17];
    int early; /* response set while the body arrives: drop the rest */
    /* auth */
    int auth;        /* enum sl_http_auth */
    int role;        /* enum sl_http_role */
    sl_db_user user; /* id 0 in open mode */
    char csrf[SL_DB_SECRET_LEN];
    char session[SL_DB_SECRET_LEN]; /* cookie secret, "" if none */
    char ip[64];
    /* lifecycle */
    int state; /* 0 receiving, 1 queued to worker, 2 response ready */
    int job;   /* enum sl_http_job: what a worker does with the request */
    sl_db *db; /* taken from the pool on demand */
    sl_http_resp resp;
    double t_start;
};

/* ---- server (http_server.c) -------------------------------------------- */

typedef struct sl_http_config {
    const char *db_path;
    const char *bind;           /* "127.0.0.1" */
    int port;                   /* 0: any free port (printed) */
    const char *web_dir;        /* static files, NULL: none */
    int threads;                /* MHD thread pool size */
    int workers;                /* analysis workers */
    int queue_workers;          /* threads taking jobs from the database's queue (0: none) */
    uint64_t staging_max;       /* bytes staged in the database by uploads in progress */
    uint64_t body_max;          /* bytes of request bodies held in memory, all requests */
    uint64_t hold_max;          /* of them, uploads held whole (SL_HTTP_HOLD_DEFAULT: body_max/4) */
    int max_conns;              /* open connections at most (0: SL_HTTP_CONN_MAX) */
    uint64_t min_rate;          /* bytes/s a body must keep up (0: SL_HTTP_MIN_RATE) */
    const char *allow_hosts[8]; /* more names this server answers for (Host, Origin) */
    int nallow_hosts;
    const char *trusted_proxies[8]; /* peers whose X-Forwarded-For names the client */
    int ntrusted_proxies;
    int demo;           /* load demo data into an empty database */
    int secure_cookies; /* mark the session cookie Secure (behind TLS) */
    int timings;        /* print where each upload's time went (stderr) */
    int quiet;
} sl_http_config;

/* Wake the server's queue threads: a batch was queued. */
void sl_http_queue_kick(sl_http_server *srv);

/* Run the server until SIGTERM / SIGINT; returns the exit status. */
int sl_http_serve(const sl_http_config *cfg);

/* The server's state a handler may read. */
const char *sl_http_web_dir(const sl_http_server *srv);
/* Open mode as last seen (no users, loopback only): for what a page shows. */
int sl_http_open_mode(sl_http_server *srv);
/* Open mode decided for this request from the database (db): 1 only when
 * the server may run open and no user exists now. What grants admin rights. */
int sl_http_open_mode_now(sl_http_server *srv, sl_db *db);
int sl_http_secure_cookies(const sl_http_server *srv);
int sl_http_timings(const sl_http_server *srv);
/* This process's id in the servers table: the owner of the uploads it stages. */
int64_t sl_http_server_id(const sl_http_server *srv);
/* Re-read whether any user exists (after creating / deleting users). */
void sl_http_refresh_mode(sl_http_server *srv, sl_db *db);

/* The request's database connection. The server takes it from the pool
 * (waiting at most SL_HTTP_POOL_WAIT_MS, else 503 busy) before a handler
 * runs and gives it back before the response is sent. */
sl_db *sl_http_db(sl_http_req *req);

/* Request headers and query arguments (NULL if absent). */
const char *sl_http_header(sl_http_req *req, const char *name);
const char *sl_http_query(sl_http_req *req, const char *name);

/* ---- query parameters (http_query.c) ------------------------------------ */

/* Read each route's query parameters from the embedded openapi.json (once,
 * before serving); 0 or -1. */
int sl_http_query_init(void);
void sl_http_query_free(void);
/* Whether the document names query parameter name for route. */
int sl_http_query_known(const sl_http_route *route, const char *name);

/* ---- responses (http_util.c) ------------------------------------------- */

/* Set a JSON response from a cJSON tree (the tree is deleted). */
int sl_http_json(sl_http_req *req, int status, cJSON *tree);
/* Set a response body from bytes (copied). */
int sl_http_bytes(sl_http_req *req, int status, const char *type, const void *data, size_t n);
/* Take a malloc'd buffer as the body (ownership passes to the response). */
int sl_http_take(sl_http_req *req, int status, const char *type, char *data, size_t n);
/* {"error": {"code", "message", "field"}} with a printf message. */
int sl_http_error(sl_http_req *req, int status, const char *code, const char *field,
                  const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 5, 6)))
#endif
    ;
/* The error for a failed db / core call: status and code from err->code
 * (SL_ENOTFOUND 404, SL_DB_ECONFLICT 409, SL_EINVAL 400, SL_EFORMAT 422,
 * SL_ERANGE 413 for bodies else 400, SL_DB_EBUSY 503, others 500). */
int sl_http_fail(sl_http_req *req, const sl_error *err);
int sl_http_no_content(sl_http_req *req);

/* Stable error code name of an HTTP status. */
const char *sl_http_code_name(int status);

/* ---- JSON bodies (http_body.c: no MHD, fuzzed) -------------------------- */

/* Parse body[0..n) as a JSON object (*root, caller deletes). */
int sl_http_json_parse(cJSON **root, const char *body, size_t n, sl_error *err);
/* Fields of an object: absent = default; wrong type = SL_EINVAL naming the
 * field. Strings are borrowed from the tree. max_len in bytes. */
int sl_http_get_string(const cJSON *obj, const char *key, const char **out, size_t max_len,
                       int nullable, sl_error *err);
int sl_http_get_number(const cJSON *obj, const char *key, double *out, double lo, double hi,
                       int nullable, sl_error *err);
int sl_http_get_int(const cJSON *obj, const char *key, int64_t *out, int64_t lo, int64_t hi,
                    sl_error *err);
int sl_http_get_bool(const cJSON *obj, const char *key, int *out, sl_error *err);
/* Reject keys not in the NULL-terminated list. */
int sl_http_only_keys(const cJSON *obj, const char *const *keys, sl_error *err);

/* A subject / trial from a JSON object (strings borrowed from obj). */
int sl_http_body_subject(const cJSON *obj, sl_db_subject *out, sl_error *err);
int sl_http_body_trial(const cJSON *obj, sl_db_trial *out, sl_error *err);
/* A trial condition: free text of 1-64 bytes, no control characters, no space at either end. */
int sl_http_valid_condition(const char *v);
/* A trial's analysis settings (the "settings" object of a trial; docs/server.md
 * "Trial settings"): what the person set instead of a default. */
typedef struct sl_http_trial_settings {
    int analyse_walking;      /* -1 default (no), 0, 1: analyse as running even if
                                 the trial does not look like running */
    int vertical_axis;        /* -1 auto (from the data), 0 X, 1 Y, 2 Z */
    double kin_cutoff_hz;     /* NaN default */
    double force_cutoff_hz;   /* NaN default; 0 no force filter */
    double force_threshold_n; /* NaN default */
} sl_http_trial_settings;
/* Parse and check a settings object (NULL or JSON null: all defaults):
 * SL_EINVAL naming the key "settings.<key>". */
int sl_http_trial_settings_parse(const cJSON *obj, sl_http_trial_settings *out, sl_error *err);
/* The settings as a canonical JSON object text (only the keys set). */
void sl_http_trial_settings_text(const sl_http_trial_settings *s, char *buf, size_t n);
/* Anthropometrics input: source and, for "entered", segments over Table 4;
 * for "scaled" the subject's mass and height (NaN: missing -> SL_EFORMAT). */
int sl_http_body_anthro(const cJSON *obj, double mass, double height, sl_model *m, char source[16],
                        sl_error *err);
/* Strike patch: *excluded -1 keep; *set_label 0 keep. */
int sl_http_body_strike_patch(const cJSON *obj, int *excluded, int *set_label, const char **label,
                              sl_error *err);
/* Strike filter from a lookup of string values by key (query arguments or
 * a JSON "filter" object); strings borrowed from what lookup returns. */
typedef const char *(*sl_http_lookup)(void *ctx, const char *key);
int sl_http_parse_filter(sl_db_strike_filter *f, sl_http_lookup get, void *ctx, sl_error *err);
/* The JSON "filter" object as a lookup: ctx is a cJSON object, numbers are
 * formatted into scratch (owned by the caller, 16 x 32 bytes). */
typedef struct sl_http_json_lookup {
    const cJSON *obj;
    char scratch[16][32];
    int used;
} sl_http_json_lookup;
const char *sl_http_lookup_json(void *ctx, const char *key);
/* Integer from text: whole string, lo..hi. */
int sl_http_parse_int(const char *s, int64_t lo, int64_t hi, int64_t *out);

/* ---- JSON of db rows (http_json.c) -------------------------------------- */

/* A number node printed with 12 significant digits (fast); null if not finite. */
cJSON *sl_http_number(double v);
cJSON *sl_http_subject_json(const sl_db_subject *s);
cJSON *sl_http_trial_json(const sl_db_trial *t);
cJSON *sl_http_file_json(const sl_db_file *f);
/* A growing text (malloc'd buf, caller frees; oom set if an append failed). */
typedef struct sl_http_text {
    char *buf;
    size_t len, cap;
    int oom;
} sl_http_text;
void sl_http_text_put(sl_http_text *t, const char *s, size_t n);
/* strikes: sl_doc_strike_write (analysis_doc.h), the one serializer */
cJSON *sl_http_user_json(const sl_db_user *u);
cJSON *sl_http_anthro_json(int64_t subject_id, const char *source, const sl_model *m);
/* {"items": [...], "total", "limit", "offset"} */
cJSON *sl_http_page_json(cJSON *items, int64_t total, int64_t limit, int64_t offset);
/* limit / offset query arguments (default 100, max 1000). */
int sl_http_page_args(sl_http_req *req, int64_t *limit, int64_t *offset);

/* ---- records created and changed as JSON objects (http_records.c) ----------- */

/* The answer of a listing: the page of items, or (ret not SL_OK) err, items freed. */
int sl_http_page_reply(sl_http_req *req, cJSON *items, int ret, const sl_error *err, int64_t total,
                       int64_t limit, int64_t offset);
/* A kind of record (subject, trial): its body's fields, how a JSON object
 * becomes the database's row (row: an sl_db_subject, sl_db_trial ...), its
 * database calls and its JSON. */
enum sl_http_row_op { SL_HTTP_ROW_CHECK = 0, SL_HTTP_ROW_CREATE = 1, SL_HTTP_ROW_UPDATE = 2 };
typedef struct sl_http_record {
    const char *name;        /* "subject": the audit row's kind */
    const char *path;        /* "/api/v1/subjects": Location is path/id */
    const char *const *keys; /* the fields a body may have */
    /* op SL_HTTP_ROW_CHECK: obj checked into row; CREATE: row stored as a
     * new record, its id in *id; UPDATE: row stored over record *id */
    int (*row)(int op, sl_db *db, const cJSON *obj, void *row, int64_t *id, sl_error *err);
    /* what the audit row of a creation notes (NULL, or NULL returned: nothing) */
    const char *(*detail)(const void *row);
    cJSON *(*stored)(sl_db *db, int64_t id, sl_error *err); /* the row a PATCH starts from */
    cJSON *(*answer)(sl_db *db, int64_t id, sl_error *err); /* GET's answer */
    /* PATCH: put field c into cur its own way (1), or 0: c replaces cur's (NULL: always) */
    int (*merge)(cJSON *cur, const cJSON *c);
} sl_http_record;
/* GET id (req->id[0]); POST: 201 with Location; PATCH id: 200. row is the
 * caller's storage for the kind's row. */
int sl_http_record_get(sl_http_req *req, const sl_http_record *k);
int sl_http_record_create(sl_http_req *req, const sl_http_record *k, void *row);
int sl_http_record_patch(sl_http_req *req, const sl_http_record *k, void *row);

/* ---- auth (http_auth.c) ---------------------------------------------------- */

/* Identify the caller (open mode, Bearer token, session cookie + CSRF) and
 * check the route's role. Returns 0 if allowed, else sets the error
 * response and returns -1. */
int sl_http_authorize(sl_http_req *req);

/* ---- the pipeline on stored files (http_ingest.c) ------------------------- */

/* The budget every trial the server reads is held to (strikelab/readers.h
 * defaults, with the way to analyse a larger file anyway). */
struct sl_read_limits;
const struct sl_read_limits *sl_http_read_limits(void);

/* Analyse every stored file of trial_id with the subject's model and store
 * status, processing record and strikes (replacing the old ones). Call
 * inside a transaction. A file that cannot be read fails with SL_EFORMAT
 * (the caller rolls back). */
int sl_http_analyse_trial(sl_db *db, int64_t trial_id, sl_error *err);
/* The trial's summed ground reaction force from its stored files (readers),
 * on the axes its analysis used: {trial_id, rate, nplates, vertical_axis,
 * t[], fy[], fx[]} (N; fx empty if the progression axis is unknown).
 * SL_ENOTFOUND if the trial has no plate data. */
int sl_http_trial_forces(sl_db *db, int64_t trial_id, cJSON **out, sl_error *err);
/* The same series as CSV: t_s,fy_N,fx_N[,fy_BW] (fy_BW if the analysis knew the body mass). */
int sl_http_trial_forces_csv(sl_db *db, int64_t trial_id, sl_http_text *out, sl_error *err);
/* The same, with how many of the trial's edits could not be applied
 * (unmatched may be NULL). */
int sl_http_analyse_trial_report(sl_db *db, int64_t trial_id, int *unmatched, sl_error *err);
/* The trial's stored files read and merged into *run, and its subject's
 * static trial into *static_trial (*static_id 0: none); both to be freed
 * with sl_trial_free. SL_ENOTFOUND (field labels) without marker data. */
int sl_http_trial_load(sl_db *db, int64_t trial_id, sl_trial *run, sl_trial *static_trial,
                       int64_t *static_id, sl_error *err);

/* The axes a trial's last analysis used (its processing record's params):
 * a sl_db_trial_processing callback filling an sl_http_axes whose fields
 * keep their values where the record says nothing. */
typedef struct sl_http_axes {
    int vertical, progression, sign;
} sl_http_axes;
int sl_http_processing_axes(void *ctx, const sl_db_processing *p);

/* The same analysis in three phases (http_ingest.c), for workers that
 * compute outside the write transaction: load reads (any snapshot),
 * compute runs the pipeline without the database, store writes inside the
 * caller's write transaction and fails with SL_DB_EBUSY when the trial's
 * inputs (files, subject, model, static trial) changed since load. A
 * compute failure is the content's (SL_EFORMAT, 422) or memory's. */
typedef struct sl_http_analysis sl_http_analysis;
int sl_http_analysis_load(sl_db *db, int64_t trial_id, sl_http_analysis **out, sl_error *err);
int sl_http_analysis_compute(sl_http_analysis *x, sl_error *err);
int sl_http_analysis_store(sl_db *db, sl_http_analysis *x, int *unmatched, sl_error *err);
void sl_http_analysis_free(sl_http_analysis *x); /* accepts NULL */
/* Whether store refused because the inputs changed (load and compute again). */
int sl_http_analysis_stale(const sl_http_analysis *x);
/* Where a prepare's time went (ms, its last try): the inputs read in the
 * snapshot, the pipeline (serve --timings). */
void sl_http_analysis_times(const sl_http_analysis *x, double *load_ms, double *compute_ms);
/* Inside the write transaction: the trial's inputs are still those loaded
 * (else SL_DB_EBUSY and stale). store checks unless this was called first. */
int sl_http_analysis_check(sl_db *db, sl_http_analysis *x, sl_error *err);

/* What a request is about to add to the trial, analysed as if stored: a
 * file (name NULL: none) and the marker map its upload names (map_id -1:
 * as stored, 0: none named, > 0 that map). */
typedef struct sl_http_pending {
    const char *name;
    const void *data;
    size_t n;
    int64_t map_id;
    const char *sha256; /* the file's SHA-256 in hex, known by the caller; NULL: computed */
} sl_http_pending;
#define SL_HTTP_PREPARE_TRIES 3
/* An analysis outside the database's write lock (issue 16): load in one
 * read snapshot (with pend, may be NULL), compute without the database,
 * then open the write transaction and check the inputs are unchanged
 * (loaded and computed again while they are not, SL_HTTP_PREPARE_TRIES
 * times). Call outside any transaction. On SL_OK the caller's write
 * transaction is open: it stores what pend describes, then
 * sl_http_analysis_store, then commits. On error no transaction is open. */
int sl_http_analysis_prepare(sl_db *db, int64_t trial_id, const sl_http_pending *pend,
                             sl_http_analysis **out, sl_error *err);

/* ---- curation (http_curation.c) --------------------------------------------- */

#define SL_HTTP_MATCH_S                                                                            \
    0.030 /* s: an edit's strike is found within the nearer of                                     \
             this and half its stance */
/* The matching tolerance (s) of a strike with these events. */
double sl_http_match_tolerance(double onset, double toe_off);
/* Replay the trial's edits on the analysis a (of trial t, static trial st,
 * model m, options opt) and store the strikes (replacing the trial's old
 * ones; strikes found again keep their ids). *nstored: strikes stored;
 * *unmatched: edits not applied (kept, marked, with a note). */
int sl_http_curate_store(sl_db *db, int64_t trial_id, const sl_analysis *a, const sl_trial *t,
                         const sl_trial *st, const sl_model *m, const sl_pipeline_options *opt,
                         int *nstored, int *unmatched, sl_error *err);
cJSON *sl_http_edit_json(const sl_db_edit *e);
/* {trial, strikes, edits, unmatched_edits} of an analysed trial (http_trials.c). */
cJSON *sl_http_analysed_reply(sl_db *db, int64_t trial_id, sl_error *err);
/* Files stored with this SHA-256 other than skip_file: [{file_id, trial_id,
 * subject_id, subject_code, name, created}] (http_trials.c). */
cJSON *sl_http_file_copies(sl_db *db, const char *sha256, int64_t skip_file, sl_error *err);

/* What the messages of an analysis depend on besides the core's text. */
typedef struct {
    size_t nframes; /* the trial's frames (0: no kinematics) */
    int is_static;  /* the trial is of kind static */
    int has_static; /* the analysis used the subject's static trial */
} sl_http_msg_facts;
/* The analysis's notes as [{code, text, fix}] in plain words, from the one
 * table in messages.c (fix: the control that applies it, or null). */
cJSON *sl_http_messages(const char *warnings, const sl_http_msg_facts *f);

/* Version string of the pipeline stored with results. */
const char *sl_http_pipeline_version(void);
/* Load the demo data (four synthetic runners and the real public runner of
 * server/demo/, http_demo.c) into an empty database, in one transaction. */
int sl_http_demo_load(sl_db *db, sl_error *err);

/* Run the route's handler; a POST with an Idempotency-Key answers the
 * first answer of that key again (http_idem.c). */
void sl_http_call_route(sl_http_req *req);

/* ---- handlers (one file per resource) ------------------------------------- */
int sl_http_health(sl_http_req *req);
int sl_http_openapi(sl_http_req *req);
int sl_http_model(sl_http_req *req);
int sl_http_static(sl_http_req *req);
int sl_http_login(sl_http_req *req);
/* The network a login is counted against: "a.b.c.0/24" for IPv4 (and
 * IPv4-mapped IPv6), "p:q:r:s::/64" for IPv6, else ip itself. */
void sl_http_login_network(const char *ip, char *out, size_t n);
int sl_http_logout(sl_http_req *req);
int sl_http_me(sl_http_req *req);
int sl_http_tokens_list(sl_http_req *req);
int sl_http_tokens_create(sl_http_req *req);
int sl_http_tokens_delete(sl_http_req *req);
int sl_http_users_list(sl_http_req *req);
int sl_http_users_create(sl_http_req *req);
int sl_http_users_patch(sl_http_req *req);
int sl_http_users_delete(sl_http_req *req);
int sl_http_audit_list(sl_http_req *req);
int sl_http_subjects_list(sl_http_req *req);
int sl_http_subjects_create(sl_http_req *req);
int sl_http_subjects_get(sl_http_req *req);
int sl_http_subjects_patch(sl_http_req *req);
int sl_http_subjects_delete(sl_http_req *req);
int sl_http_anthro_get(sl_http_req *req);
int sl_http_anthro_put(sl_http_req *req);
int sl_http_trials_list(sl_http_req *req);
int sl_http_trials_create(sl_http_req *req);
int sl_http_trials_get(sl_http_req *req);
int sl_http_trials_patch(sl_http_req *req);
int sl_http_trials_delete(sl_http_req *req);
int sl_http_files_list(sl_http_req *req);
int sl_http_trials_forces(sl_http_req *req);
int sl_http_files_upload(sl_http_req *req);
int sl_http_files_stage(sl_http_req *req);
int sl_http_files_download(sl_http_req *req);
int sl_http_trials_reanalyse(sl_http_req *req);
int sl_http_reanalyse_all(sl_http_req *req);
int sl_http_subjects_reanalyse(sl_http_req *req);
int sl_http_batches_get(sl_http_req *req);
int sl_http_strikes_list(sl_http_req *req);
int sl_http_strikes_get(sl_http_req *req);
int sl_http_strikes_patch(sl_http_req *req);
int sl_http_edits_list(sl_http_req *req);
int sl_http_edits_create(sl_http_req *req);
int sl_http_edits_delete(sl_http_req *req);
int sl_http_files_find(sl_http_req *req);
int sl_http_export_strikes(sl_http_req *req);
int sl_http_analysis_sweep(sl_http_req *req);
int sl_http_analysis_models(sl_http_req *req);
int sl_http_analysis_groups(sl_http_req *req);
int sl_http_analysis_correlation(sl_http_req *req);
int sl_http_evaluate(sl_http_req *req);
int sl_http_evaluate_sweep(sl_http_req *req);
int sl_http_maps_list(sl_http_req *req);
int sl_http_maps_create(sl_http_req *req);
int sl_http_maps_get(sl_http_req *req);
int sl_http_maps_replace(sl_http_req *req);
int sl_http_maps_delete(sl_http_req *req);
int sl_http_trials_labels(sl_http_req *req);

/* The embedded OpenAPI document (openapi_data.c, generated at build time). */
extern const unsigned char sl_http_openapi_json[];
extern const size_t sl_http_openapi_json_len;

#endif
