/* sl_db.h: the lab database of strikelab (SQLite, or PostgreSQL where built
 * with libpq), the only code that speaks SQL. One sl_db is one database
 * connection: not shared between threads at the same time (take one from an
 * sl_db_pool per request). db/ knows no mechanics: it links sl_base (the
 * error type), not the core; the server converts models to its records.
 *
 * Conventions:
 * - Every function returns 0 (SL_OK) or a negative code: SL_E* of
 *   strikelab/error.h, or SL_DB_ECONFLICT (a unique or reference rule would
 *   break), SL_DB_EAUTH (wrong credentials), SL_DB_EBUSY (locked too long),
 *   SL_DB_EFULL (disk full), SL_DB_EIO (the storage's I/O failed).
 *   err (may be NULL) gets the code, the field at fault and a message.
 * - Rows are handed to callbacks as structs whose strings are BORROWED: they
 *   point into SQLite's row buffers and are valid only during the callback.
 *   A callback returns 0 to go on, non-zero to stop (that value is returned).
 * - Input structs hold pointers the caller owns; NULL strings mean "".
 * - Numbers: NaN means "unknown" (stored as NULL); ids are > 0.
 * - Writes of one request are grouped by the caller with sl_db_begin /
 *   sl_db_commit / sl_db_rollback (an upload is one transaction).
 */
#ifndef SL_DB_H
#define SL_DB_H

#include <stddef.h>
#include <stdint.h>

#include "strikelab/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/* the database's status codes: entries of the one table (strikelab/error.h) */
#define SL_DB_ECONFLICT SL_ECONFLICT
#define SL_DB_EAUTH SL_EAUTH
#define SL_DB_EBUSY SL_EBUSY
/* the storage under the database is full (SQLite SQLITE_FULL, PostgreSQL
 * SQLSTATE 53100 disk_full): nothing of the write was kept */
#define SL_DB_EFULL SL_EFULL
/* the storage failed to read or write (SQLite SQLITE_IOERR, PostgreSQL
 * class 58: io_error and other system errors) */
#define SL_DB_EIO SL_ESTORAGE

/* The model points and segments of model.md, in its order (the core's
 * SL_NPOINT and SL_NSEG; the server checks that they agree). */
#define SL_DB_NPOINT 13
#define SL_DB_NSEG 12

/* Schema version this build migrates to (SQLite: PRAGMA user_version;
 * PostgreSQL: the table schema_version). */
int sl_db_schema_version(void);

typedef struct sl_db sl_db;

/* Open (creating if needed) the database at path ("sqlite:PATH", a file
 * path, or a "postgresql://" URL), apply pending migrations; SQLite: set
 * foreign keys, WAL, busy timeout (5 s). *out is NULL on error.
 * A database newer than this build is refused. */
int sl_db_open(sl_db **out, const char *path, sl_error *err);
void sl_db_close(sl_db *db); /* accepts NULL */

/* The schema version of the open database (-1 if it cannot be read). */
int sl_db_user_version(sl_db *db);

/* The database's single writer lock for the whole transaction (SQLite
 * BEGIN IMMEDIATE; PostgreSQL BEGIN and an advisory lock). */
int sl_db_begin(sl_db *db, sl_error *err);
int sl_db_commit(sl_db *db, sl_error *err);
void sl_db_rollback(sl_db *db); /* no-op outside a transaction */

/* Online backup of the whole database to the file dest (overwritten), one
 * consistent snapshot while others keep using the database (SQLite; on
 * PostgreSQL SL_EIO with a message naming pg_dump). */
int sl_db_backup(sl_db *db, const char *dest, sl_error *err);

/* Refresh the query planner's statistics (SQLite: ANALYZE with an analysis
 * limit, milliseconds even on large databases; PostgreSQL: ANALYZE). The
 * server calls it at start; closing a SQLite connection runs PRAGMA
 * optimize. */
int sl_db_optimize(sl_db *db, sl_error *err);

/* SQLite: PRAGMA integrity_check and foreign_key_check, SL_OK or SL_EFORMAT
 * with the first problem in err. PostgreSQL checks pages and foreign keys
 * itself on every write: there, that the connection answers. */
int sl_db_check(sl_db *db, sl_error *err);

/* A fixed set of connections for threads. get blocks until one is free
 * (for start-up and tools); take waits at most timeout_ms and returns NULL
 * when none became free (a server answers 503 busy then, never hangs). */
typedef struct sl_db_pool sl_db_pool;
int sl_db_pool_open(sl_db_pool **out, const char *path, int n, sl_error *err);
sl_db *sl_db_pool_get(sl_db_pool *p);
sl_db *sl_db_pool_take(sl_db_pool *p, int timeout_ms);
void sl_db_pool_put(sl_db_pool *p, sl_db *db);
void sl_db_pool_close(sl_db_pool *p); /* all connections must be back; accepts NULL */

/* ---- crypto helpers (libcrypto, libargon2) --------------------------- */

/* SHA-256 of data[0..n) as 64 lower-case hex digits + NUL. */
void sl_db_sha256_hex(char hex[65], const void *data, size_t n);
/* nbytes (<= 64) random bytes from the OS as 2*nbytes hex digits + NUL. */
int sl_db_random_hex(char *hex, size_t nbytes, sl_error *err);

/* ---- audit log (audit.c) -------------------------------------------- */

/* user_id 0: no user (open mode, command line). detail may be NULL. Only
 * inside a transaction (sl_db_begin), the one of the change it records: an
 * audit row is never missing for a change that was stored (SL_EINVAL
 * outside one). */
int sl_db_audit(sl_db *db, int64_t user_id, const char *action, const char *entity,
                int64_t entity_id, const char *detail, sl_error *err);
/* End a change begun with sl_db_begin: when ret is SL_OK write its audit
 * row and commit; on any failure (ret, the audit row, the commit) roll it
 * all back. Returns the first failure or SL_OK. The pattern of every write:
 *   int ret = sl_db_begin(db, &err);
 *   if (ret == SL_OK) ret = sl_db_subject_create(db, &in, &id, &err);
 *   ret = sl_db_audit_end(db, ret, user, "create", "subject", id, code, &err); */
int sl_db_audit_end(sl_db *db, int ret, int64_t user_id, const char *action, const char *entity,
                    int64_t entity_id, const char *detail, sl_error *err);

typedef struct sl_db_audit_row {
    int64_t id, entity_id;                            /* entity_id 0: none */
    const char *at, *user, *action, *entity, *detail; /* user NULL: none */
} sl_db_audit_row;
typedef int (*sl_db_audit_cb)(void *ctx, const sl_db_audit_row *row);
int sl_db_audit_list(sl_db *db, int64_t limit, int64_t offset, int64_t *total, sl_db_audit_cb cb,
                     void *ctx, sl_error *err);

/* ---- subjects (subjects.c) ------------------------------------------ */

typedef struct sl_db_subject {
    int64_t id;
    const char *code;               /* unique lab code, 1..64 bytes */
    const char *name, *sex, *notes; /* sex: "", "f", "m", "x" */
    int birth_year;                 /* 0: unknown */
    double mass;                    /* kg, NaN unknown */
    double height;                  /* m, NaN unknown */
    /* output only */
    const char *created, *anthro_source;
    int64_t ntrials;
} sl_db_subject;
typedef int (*sl_db_subject_cb)(void *ctx, const sl_db_subject *s);

int sl_db_subject_create(sl_db *db, const sl_db_subject *in, int64_t *id, sl_error *err);
/* Replace every input field of subject id. */
int sl_db_subject_update(sl_db *db, int64_t id, const sl_db_subject *in, sl_error *err);
/* SL_DB_ECONFLICT if the subject has trials. */
int sl_db_subject_delete(sl_db *db, int64_t id, sl_error *err);
/* The subject with its trials, their files, strikes and edits (call inside
 * a transaction); *ntrials receives how many trials went (may be NULL). */
int sl_db_subject_delete_cascade(sl_db *db, int64_t id, int64_t *ntrials, sl_error *err);
/* SL_ENOTFOUND if absent. */
int sl_db_subject_get(sl_db *db, int64_t id, sl_db_subject_cb cb, void *ctx, sl_error *err);
/* q: substring of code or name (NULL: all); ordered by code. */
int sl_db_subject_list(sl_db *db, const char *q, int64_t limit, int64_t offset, int64_t *total,
                       sl_db_subject_cb cb, void *ctx, sl_error *err);
/* Find by exact code: *id = 0 if none. */
int sl_db_subject_find(sl_db *db, const char *code, int64_t *id, sl_error *err);

/* ---- anthropometrics (anthropometrics.c) ------------------------------ */

/* One segment row of the anthropometric table (model.md units). */
typedef struct sl_db_segment {
    double length;       /* m */
    double com_x, com_y; /* m, centre of mass in the segment frame */
    double mass;         /* kg, > 0 */
    double inertia;      /* kg m^2, > 0 */
} sl_db_segment;

/* A subject's anthropometrics as stored: source "default" (Table 4: no
 * rows), "scaled" or "entered" (the 12 segment rows, segment = model.md
 * order, and the body mass). */
typedef struct sl_db_anthro {
    char source[16];
    double body_mass; /* kg; NaN: none stored */
    unsigned present; /* get: bit s set when segment s has a row */
    sl_db_segment seg[SL_DB_NSEG];
} sl_db_anthro;

/* The subject's stored anthropometrics (SL_ENOTFOUND: no subject). */
int sl_db_anthro_get(sl_db *db, int64_t subject_id, sl_db_anthro *out, sl_error *err);
/* Store in's 12 segments and body mass under in->source ("default" deletes
 * the stored rows and ignores the rest). The caller checks the model
 * (the core's model checks); the schema refuses non-positive lengths, masses and
 * inertias. present is not read. */
int sl_db_anthro_set(sl_db *db, int64_t subject_id, const sl_db_anthro *in, sl_error *err);

/* ---- trials (trials.c) ---------------------------------------------- */

#define SL_DB_MAX_TAGS 32

typedef struct sl_db_trial {
    int64_t id, subject_id;
    const char *condition;                  /* "overground" / "treadmill" */
    double belt_speed;                      /* m/s, NaN unknown */
    const char *footwear, *pattern, *notes; /* pattern "", RFS, MFS, FFS */
    const char *kind;                       /* "running" (NULL: running) or "static" */
    const char *settings;   /* the trial's analysis settings, a JSON object text (NULL: "{}") */
    char settings_buf[256]; /* storage a caller may point settings at (input) */
    int ntags;
    const char *tags[SL_DB_MAX_TAGS];
    /* output only */
    const char *subject_code, *created, *status, *reason, *pipeline_version;
    const char *tags_json;       /* JSON array text of the tags */
    const char *file_names_json; /* JSON array text of its files' names, upload order */
    int64_t nstrikes, nfiles;
} sl_db_trial;
typedef int (*sl_db_trial_cb)(void *ctx, const sl_db_trial *t);

typedef struct sl_db_trial_filter {
    int64_t subject_id;                                         /* 0 any */
    const char *condition, *pattern, *tag, *status, *from, *to; /* NULL any */
    const char *sort; /* "id", "created", "subject"; NULL id */
    int desc;
    int64_t limit, offset;
} sl_db_trial_filter;

/* New trials are "pending". SL_ENOTFOUND (field subject_id) if no subject. */
int sl_db_trial_create(sl_db *db, const sl_db_trial *in, int64_t *id, sl_error *err);
int sl_db_trial_update(sl_db *db, int64_t id, const sl_db_trial *in, sl_error *err);
int sl_db_trial_delete(sl_db *db, int64_t id, sl_error *err);
int sl_db_trial_get(sl_db *db, int64_t id, sl_db_trial_cb cb, void *ctx, sl_error *err);
int sl_db_trial_list(sl_db *db, const sl_db_trial_filter *f, int64_t *total, sl_db_trial_cb cb,
                     void *ctx, sl_error *err);
/* Record the outcome of an analysis: status "pending", "analysed",
 * "no_strikes", "failed"; reason may be NULL; params and quality are JSON
 * text (may be NULL); versions of the core and pipeline used. */
int sl_db_trial_set_result(sl_db *db, int64_t id, const char *status, const char *reason,
                           const char *pipeline_version, const char *params_json,
                           const char *quality_json, sl_error *err);
/* The subject's static calibration trial: the newest trial of kind
 * "static" with files; *trial_id 0 if it has none. */
int sl_db_trial_static_of(sl_db *db, int64_t subject_id, int64_t *trial_id, sl_error *err);
/* The processing record of the trial's last analysis (params and quality
 * are JSON text, borrowed). SL_ENOTFOUND if it was never analysed. */
typedef struct sl_db_processing {
    const char *core_version, *pipeline_version, *params, *quality, *created;
} sl_db_processing;
int sl_db_trial_processing(sl_db *db, int64_t id, int (*cb)(void *ctx, const sl_db_processing *p),
                           void *ctx, sl_error *err);
/* Ids of trials with files whose pipeline_version differs from version
 * (or is NULL), ascending, at most max; *n receives the count. */
int sl_db_trial_outdated(sl_db *db, const char *version, int64_t *ids, int max, int *n,
                         sl_error *err);

/* ---- trial files (files.c) -------------------------------------------- */

typedef struct sl_db_file {
    int64_t id, trial_id, size;
    const char *name, *sha256, *created;
} sl_db_file;
typedef int (*sl_db_file_cb)(void *ctx, const sl_db_file *f, const void *data);

/* Store the bytes unchanged with their SHA-256 (sha256_out may be NULL).
 * SL_DB_ECONFLICT if the trial has a file of that name. */
int sl_db_file_add(sl_db *db, int64_t trial_id, const char *name, const void *data, size_t n,
                   int64_t *id, char sha256_out[65], sl_error *err);
/* The same with the bytes' SHA-256 (64 lowercase hex digits) known by the
 * caller, who is answerable for it (the upload computes it once, as the
 * bytes arrive, and checks the assembled bytes against it). */
int sl_db_file_add_sha256(sl_db *db, int64_t trial_id, const char *name, const void *data, size_t n,
                          const char *sha256, int64_t *id, sl_error *err);
/* SL_OK if trial_id has no file called name, else SL_DB_ECONFLICT (field
 * "name") or the database failure. */
int sl_db_file_name_free(sl_db *db, int64_t trial_id, const char *name, sl_error *err);
/* Files of a trial in upload order; with_data: data points to the bytes
 * (borrowed), else data is NULL. */
int sl_db_file_list(sl_db *db, int64_t trial_id, int with_data, sl_db_file_cb cb, void *ctx,
                    sl_error *err);
int sl_db_file_get(sl_db *db, int64_t trial_id, int64_t file_id, sl_db_file_cb cb, void *ctx,
                   sl_error *err);
/* The file's row without its bytes (for a download that streams them). */
int sl_db_file_meta(sl_db *db, int64_t trial_id, int64_t file_id, sl_db_file_cb cb, void *ctx,
                    sl_error *err);
/* n bytes at offset of file file_id into buf, in one short read
 * transaction; SL_ENOTFOUND if the file is gone or its SHA-256 is no longer
 * sha256 (deleted, or the id reused), SL_ERANGE past its end. */
int sl_db_file_read(sl_db *db, int64_t file_id, const char *sha256, uint64_t offset, void *buf,
                    size_t n, sl_error *err);

/* Stored files with this SHA-256 (64 hex digits), oldest first, at most
 * max: where a file about to be uploaded is already kept. */
typedef struct sl_db_file_where {
    int64_t file_id, trial_id, subject_id;
    const char *name, *subject_code, *created;
} sl_db_file_where;
int sl_db_file_find_sha256(sl_db *db, const char *sha256, int max,
                           int (*cb)(void *ctx, const sl_db_file_where *w), void *ctx,
                           sl_error *err);

/* ---- failed-login throttle (logins.c) ---------------------------------- */

typedef struct sl_db_throttle {
    int max_fails;         /* failures within window_s that block a network */
    int max_fails_account; /* failures within window_s that block an account name */
    int window_s;          /* s */
    int block_s;           /* s the network or account is then refused */
} sl_db_throttle;

/* Check and count one login attempt at account (the name sent, whether or
 * not such a user exists) from network (the caller's address prefix), in one
 * transaction, before its password is verified: *wait_s > 0 if the network
 * or the account is refused now (nothing counted; *by_account 1 if it is the
 * account), else the attempt counts as a failure of both until
 * sl_db_login_succeeded takes it back. Parallel attempts cannot pass the
 * limit together. Rows older than the window and unblocked are pruned. */
int sl_db_login_attempt(sl_db *db, const char *account, const char *network, int64_t now,
                        const sl_db_throttle *policy, int64_t *wait_s, int *by_account,
                        sl_error *err);
/* A correct password for account from network: the failures at that
 * account from that network (this attempt and earlier typos) are taken back
 * from both counts; nothing else is (another account's success, or this
 * account's from another network, leaves a guesser's count as it is). */
int sl_db_login_succeeded(sl_db *db, const char *account, const char *network, sl_error *err);

/* ---- uploads staged while they arrive (uploads.c) --------------------- */

/* A new staging row for a file named name of trial trial_id: SL_ENOTFOUND
 * if there is no such trial, SL_DB_ECONFLICT if it has a file of that name
 * (both known before the body is sent). */
int sl_db_upload_start(sl_db *db, int64_t trial_id, const char *name, int64_t server_id,
                       int64_t *id, sl_error *err);
/* The same checks without a row (an upload held in memory, not staged):
 * SL_ENOTFOUND no such trial, SL_DB_ECONFLICT a file of that name, else SL_OK. */
int sl_db_upload_check(sl_db *db, int64_t trial_id, const char *name, sl_error *err);
/* Append n bytes (one part, its own transaction unless one is open). */
int sl_db_upload_append(sl_db *db, int64_t id, const void *data, size_t n, sl_error *err);
/* All the bytes received so far, in order, in a malloc'd buffer (NUL after
 * the last byte; the caller frees it). */
int sl_db_upload_read(sl_db *db, int64_t id, char **data, size_t *n, sl_error *err);
/* The same followed by tail (ntail bytes, not staged: the body's last
 * part, still in memory), in one buffer. */
int sl_db_upload_read_tail(sl_db *db, int64_t id, const void *tail, size_t ntail, char **data,
                           size_t *n, sl_error *err);
/* Remove a staging row and its parts (inside the upload's transaction once
 * the file is stored; alone for an abandoned upload). Absent: SL_OK. */
int sl_db_upload_discard(sl_db *db, int64_t id, sl_error *err);
/* The same for an upload whose bytes the caller's transaction has just
 * stored as a file: its staged copy is not overwritten as it is freed
 * (SQLite's secure_delete, on in Debian's build, would zero every freed
 * page: the body's size written again to the WAL and by the checkpoint,
 * for bytes that stay in the database anyway). */
int sl_db_upload_discard_stored(sl_db *db, int64_t id, sl_error *err);
/* Remove every staging row, whoever stages it; *n receives how many, may be
 * NULL. (The server removes only those of stopped servers:
 * sl_db_upload_discard_orphans.) */
int sl_db_upload_discard_all(sl_db *db, int64_t *n, sl_error *err);

/* ---- server processes and their leases (servers.c) -------------------- */

/* A server whose lease was not renewed for this long is taken for gone (its
 * staged uploads are removed by the next server to look); servers renew it
 * every SL_DB_SERVER_RENEW_S. */
#define SL_DB_SERVER_LEASE_S 60
#define SL_DB_SERVER_RENEW_S 5

typedef struct sl_db_server {
    int64_t id;
    char host[160]; /* who can tell whether pid still runs */
    int64_t pid;
    int64_t seen; /* unix s of the last renewal */
} sl_db_server;

/* A row for this server process (host: the caller's name for its host and
 * process namespace), seen now; *id owns the uploads it stages. */
int sl_db_server_register(sl_db *db, const char *host, int64_t pid, int64_t now, int64_t *id,
                          sl_error *err);
/* Renew the lease of server id (seen = now); its row is put back if another
 * server had taken it for dead. */
int sl_db_server_renew(sl_db *db, int64_t id, const char *host, int64_t pid, int64_t now,
                       sl_error *err);
/* Up to max registered servers, by id. */
int sl_db_server_list(sl_db *db, sl_db_server *out, int max, int *n, sl_error *err);
/* Remove server id and its staged uploads (it stopped, or the caller knows
 * it is dead); adds their count to *uploads (may be NULL). */
int sl_db_server_drop(sl_db *db, int64_t id, int64_t *uploads, sl_error *err);
/* Remove servers whose lease ran out (seen before now - lease_s) and every
 * staged upload without a registered owner; adds their count to *n (may be
 * NULL). Never touches an upload of a server whose lease holds. */
int sl_db_upload_discard_orphans(sl_db *db, int64_t now, int64_t lease_s, int64_t *n,
                                 sl_error *err);

/* ---- strikes (strikes.c) ---------------------------------------------- */

#define SL_DB_NVARIANT 5

typedef struct sl_db_indicators {
    int ok; /* 0: not computed, reason says why */
    const char *reason;
    double T, Tc, xi, m_eff, chi, mu_c, Tc_tilde;
    double v_Q[2], impulse[2], M_eff_v[2][2];
    double T_plus, l1, beta;  /* beta in rad */
    int upper_body_estimated; /* 1: the upper body is estimated (posture prior) */
    double range[3][2];       /* then the 5-95 % range of Tc, m_eff, mu_c (else NaN) */
} sl_db_indicators;

typedef struct sl_db_strike {
    int64_t id, trial_id;
    int status; /* enum sl_strike_status of pipeline.h */
    const char *reason;
    int foot; /* 0 left, 1 right, -1 unknown */
    int event_source, plate;
    double onset; /* s */
    int64_t onset_frame;
    double pre_impact_time, toe_off, stance_time; /* s, NaN unknown */
    double si;                                    /* NaN none */
    double si_sd;                                 /* SE of si from the COP fit, NaN none */
    int si_source;               /* enum sl_si_source; stored also as its name (strikes.si_origin,
                                    migration 13, docs/server.md) */
    double si_raw, si_lo, si_hi; /* the measured SI before it is limited to [0, 1] and
                                    its range (sl_strike.si_raw, si_range); NaN none */
    const char *pattern;         /* measured: "" RFS MFS FFS */
    double cop_onset;
    int has_force, has_transient;
    double body_weight_n, F_imp, t_imp, loading_rate, avg_loading_rate, active_peak, t_active,
        impulse_y;
    unsigned points_present;
    double points[SL_DB_NPOINT][2], velocities[SL_DB_NPOINT][2]; /* NaN absent */
    double fit_rms_mm;
    sl_db_indicators ind[SL_DB_NVARIANT]; /* pipeline.h variant order */
    /* editable */
    int edited; /* the events (onset, toe-off, plate) were given by a user edit */
    int excluded;
    const char *label; /* NULL: none, else RFS MFS FFS */
    /* output only */
    int64_t subject_id;
    const char *subject_code, *condition, *created, *effective_pattern;
    const char *footwear; /* the trial's */
    const char *tags;     /* the trial's tags, sorted, joined by "," ("" none) */
    int has_state;        /* points/velocities filled */
    /* plausibility gates (strikelab/gates.h; migration 15) */
    unsigned gates;        /* bit g: gate g failed */
    const char *gate_text; /* their reasons in words ("" none) */
    int velocity_resolved; /* 1, 0, -1 no pre-impact state */
    int accepted;          /* editable: a user accepted the implausible strike */
    /* the foot strike angle (deg) and the matched file event's onset (s);
     * NaN unknown, and for rows stored before migration 17 */
    double foot_strike_angle, file_event_onset;
} sl_db_strike;
typedef int (*sl_db_strike_cb)(void *ctx, const sl_db_strike *s);

typedef struct sl_db_strike_filter {
    int64_t subject_id, trial_id;            /* 0 any */
    const char *pattern;                     /* effective pattern (label if relabelled) */
    const char *condition, *tag, *from, *to; /* from/to: trial created, dates */
    int foot;                                /* -1 any */
    int excluded;                            /* 0 only included, 1 only excluded, 2 all */
    const char *sort;                        /* id onset si created subject pattern foot; NULL id */
    int desc;
    int64_t limit, offset; /* limit 0: no limit */
    int want_state;        /* read points / velocities too */
    int want_indicators;
} sl_db_strike_filter;

void sl_db_strike_filter_init(sl_db_strike_filter *f);

/* Add one strike of a trial with its indicators (variants ind[v].ok). Its
 * id: s->id > 0 keeps an id given before (a strike of the trial found again
 * by a re-analysis, its old row deleted in the same transaction); else a
 * new one, higher than every id ever given (ids are never reused). */
int sl_db_strike_add(sl_db *db, int64_t trial_id, const sl_db_strike *s, int64_t *id,
                     sl_error *err);
/* Delete every strike of a trial (before re-analysis). */
int sl_db_strike_delete_trial(sl_db *db, int64_t trial_id, sl_error *err);
int sl_db_strike_get(sl_db *db, int64_t id, sl_db_strike_cb cb, void *ctx, sl_error *err);
int sl_db_strike_list(sl_db *db, const sl_db_strike_filter *f, int64_t *total, sl_db_strike_cb cb,
                      void *ctx, sl_error *err);
/* excluded: -1 keep, 0/1 set. label: set_label 0 keep; 1 set to label
 * (NULL clears). */
int sl_db_strike_patch(sl_db *db, int64_t id, int excluded, int set_label, const char *label,
                       sl_error *err);

/* ---- the lab's edits of strikes (strike_edits.c) ------------------------ */

enum sl_db_edit_action {
    SL_DB_EDIT_EXCLUDE = 0, /* excluded = 0/1 */
    SL_DB_EDIT_LABEL = 1,   /* label (NULL clears) */
    SL_DB_EDIT_MOVE = 2,    /* new onset / toe-off (NaN keep) / plate (set_plate) */
    SL_DB_EDIT_DELETE = 3,  /* a false strike */
    SL_DB_EDIT_ADD = 4,     /* a missed strike: foot, new_onset, new_toe_off, plate */
    SL_DB_EDIT_ACCEPT = 5,  /* an implausible strike the user takes as it is (issue 17) */
    SL_DB_EDIT_NACTION = 6
};

typedef struct sl_db_edit {
    int64_t id, trial_id;
    int action;                    /* enum sl_db_edit_action */
    int foot;                      /* 0 left, 1 right, -1 unknown: the strike's */
    double onset;                  /* s: the edited strike's onset when edited (add: NaN) */
    double new_onset, new_toe_off; /* s, NaN: keep (move) / unknown (add toe-off) */
    int set_plate, new_plate;      /* set_plate 0: keep; new_plate -1: none, else 0-based */
    int excluded;                  /* exclude: 0/1 (-1 in other actions) */
    const char *label;             /* label: RFS MFS FFS, NULL clears */
    /* output only */
    int matched;                       /* the last analysis found the edit's strike */
    const char *note, *created, *user; /* user NULL: none */
} sl_db_edit;
typedef int (*sl_db_edit_cb)(void *ctx, const sl_db_edit *e);

const char *sl_db_edit_action_name(int action);
int sl_db_edit_action(const char *name); /* -1 if unknown */
int sl_db_edit_add(sl_db *db, int64_t trial_id, int64_t user_id, const sl_db_edit *e, int64_t *id,
                   sl_error *err);
/* The trial's edits in the order they were made. */
int sl_db_edit_list(sl_db *db, int64_t trial_id, sl_db_edit_cb cb, void *ctx, sl_error *err);
/* SL_ENOTFOUND (field edit_id) unless the trial has that edit. */
int sl_db_edit_delete(sl_db *db, int64_t trial_id, int64_t id, sl_error *err);
/* Remove the applied exclude (or label) edits of the strike at exactly
 * (foot, onset): a new one of the same action replaces them (the audit log
 * keeps the history). */
int sl_db_edit_supersede(sl_db *db, int64_t trial_id, int action, int foot, double onset,
                         sl_error *err);
/* Record what the last replay found: matched 0/1 and a note (why not). */
int sl_db_edit_mark(sl_db *db, int64_t id, int matched, const char *note, sl_error *err);

/* ---- idempotent POSTs (idempotency.c) ---------------------------------- */

#define SL_DB_IDEM_TTL_S (24 * 3600)
#define SL_DB_IDEM_CLAIM_S 600 /* a claim not answered within this is abandoned */

typedef struct sl_db_idem {
    int status;
    const char *method, *path, *body_sha256, *type, *location;
    const void *body;
    size_t len;
} sl_db_idem;

/* The stored answer of (user_id, key) younger than SL_DB_IDEM_TTL_S:
 * cb is called with it (borrowed; status 0: claimed by a request still
 * running), *found 1; else *found 0. Older rows are pruned. */
int sl_db_idem_get(sl_db *db, int64_t user_id, const char *key, int64_t now,
                   int (*cb)(void *ctx, const sl_db_idem *r), void *ctx, int *found, sl_error *err);
/* Store the first answer (over its claim; an answered row is kept). */
int sl_db_idem_put(sl_db *db, int64_t user_id, const char *key, int64_t now, const sl_db_idem *r,
                   sl_error *err);
/* Claim a key before running its request: *claimed 0 if a row of that key
 * exists (another request has it). */
int sl_db_idem_claim(sl_db *db, int64_t user_id, const char *key, int64_t now, const char *method,
                     const char *path, const char *body_sha256, int *claimed, sl_error *err);
/* Drop an unanswered claim (the request was refused: the key may be used again). */
int sl_db_idem_release(sl_db *db, int64_t user_id, const char *key, sl_error *err);

/* ---- users, sessions, API tokens (users.c, sessions.c, tokens.c) ------ */

typedef struct sl_db_user {
    int64_t id;
    char name[65];
    char role[8]; /* admin member viewer */
    char created[32];
} sl_db_user;
typedef int (*sl_db_user_cb)(void *ctx, const sl_db_user *u);

int sl_db_user_count(sl_db *db, int64_t *n, sl_error *err);
/* password is hashed with argon2id. SL_DB_ECONFLICT if the name is taken. */
int sl_db_user_create(sl_db *db, const char *name, const char *role, const char *password,
                      int64_t *id, sl_error *err);
/* role / password NULL: unchanged. SL_DB_ECONFLICT if no admin would be left. */
int sl_db_user_update(sl_db *db, int64_t id, const char *role, const char *password, sl_error *err);
int sl_db_user_delete(sl_db *db, int64_t id, sl_error *err);
int sl_db_user_get(sl_db *db, int64_t id, sl_db_user *out, sl_error *err);
int sl_db_user_list(sl_db *db, sl_db_user_cb cb, void *ctx, sl_error *err);
/* Check a password (slow: argon2id). SL_DB_EAUTH if wrong or no such user. */
int sl_db_user_login(sl_db *db, const char *name, const char *password, sl_db_user *out,
                     sl_error *err);

#define SL_DB_SECRET_LEN 72 /* buffer for a session or API token secret */

/* A session for user_id valid ttl_s seconds: the secret (for the cookie)
 * and a CSRF token (derived from the secret); only the secret's SHA-256 is
 * stored. */
int sl_db_session_create(sl_db *db, int64_t user_id, int64_t ttl_s, char secret[SL_DB_SECRET_LEN],
                         char csrf[SL_DB_SECRET_LEN], sl_error *err);
/* SL_ENOTFOUND for an unknown or expired session. */
int sl_db_session_lookup(sl_db *db, const char *secret, sl_db_user *user,
                         char csrf[SL_DB_SECRET_LEN], sl_error *err);
int sl_db_session_delete(sl_db *db, const char *secret, sl_error *err);

typedef struct sl_db_token {
    int64_t id, user_id;
    const char *name, *prefix, *created, *last_used, *user; /* last_used may be NULL */
    const char *expires;                                    /* NULL: never */
} sl_db_token;
typedef int (*sl_db_token_cb)(void *ctx, const sl_db_token *t);

/* A new API token "slt_<hex>"; the secret is only returned here. */
int sl_db_token_create(sl_db *db, int64_t user_id, const char *name, int expires_days,
                       char secret[SL_DB_SECRET_LEN], int64_t *id, sl_error *err);
int sl_db_token_lookup(sl_db *db, const char *secret, sl_db_user *user, sl_error *err);
/* user_id 0: tokens of every user. */
int sl_db_token_list(sl_db *db, int64_t user_id, sl_db_token_cb cb, void *ctx, sl_error *err);
/* user_id 0: any owner; SL_ENOTFOUND if no such token of that user. */
int sl_db_token_delete(sl_db *db, int64_t id, int64_t user_id, sl_error *err);

/* ---- marker maps (marker_maps.c) -------------------------------------- */

/* A marker map stored by the lab: the lab's (subject_id 0; one of them may
 * be the lab default) or one subject's (at most one per subject). document
 * is the map's JSON text, checked by the caller with the parser of
 * `strikelab analyze --map` before it is stored. */
typedef struct sl_db_marker_map {
    int64_t id;
    const char *name;     /* 1..64 bytes; unique among the lab's maps */
    int64_t subject_id;   /* 0: the lab's map */
    int is_default;       /* the lab default (lab maps only) */
    const char *document; /* JSON text */
    /* output only */
    const char *created, *updated;
    const char *created_by, *updated_by; /* user names, NULL: no user */
    int64_t ntrials;                     /* trials that name it as their upload's map */
} sl_db_marker_map;
typedef int (*sl_db_marker_map_cb)(void *ctx, const sl_db_marker_map *m);

/* A new map (making it the lab default takes that from any other).
 * SL_ENOTFOUND (subject_id) for no such subject, SL_DB_ECONFLICT when the
 * subject has a map already or a lab map has that name. user_id 0: none. */
int sl_db_marker_map_create(sl_db *db, const sl_db_marker_map *in, int64_t user_id, int64_t *id,
                            sl_error *err);
/* Replace name, document and is_default of map id (its scope stays). */
int sl_db_marker_map_replace(sl_db *db, int64_t id, const sl_db_marker_map *in, int64_t user_id,
                             sl_error *err);
/* The map and the uploads' links to it (those trials fall back to the
 * subject's or the lab's map at their next analysis). */
int sl_db_marker_map_delete(sl_db *db, int64_t id, sl_error *err);
int sl_db_marker_map_get(sl_db *db, int64_t id, sl_db_marker_map_cb cb, void *ctx, sl_error *err);
/* subject_id -1: every map, 0: the lab's maps, > 0: that subject's. By id. */
int sl_db_marker_map_list(sl_db *db, int64_t subject_id, sl_db_marker_map_cb cb, void *ctx,
                          sl_error *err);
/* The map trial_id is analysed with: the one its upload named, else its
 * subject's, else the lab default. source (8 bytes): "trial", "subject",
 * "lab", or "" (cb not called) when there is none. */
int sl_db_marker_map_for_trial(sl_db *db, int64_t trial_id, char source[8], sl_db_marker_map_cb cb,
                               void *ctx, sl_error *err);
/* The same as if trial_id named trial_map (-1: as stored; 0: none named,
 * so its subject's or the lab's), for an analysis made before the upload
 * that names it is stored. */
int sl_db_marker_map_for_trial_as(sl_db *db, int64_t trial_id, int64_t trial_map, char source[8],
                                  sl_db_marker_map_cb cb, void *ctx, sl_error *err);
/* SL_OK if trial_id may name map_id (0: none): the trial and the map exist
 * and the map is the lab's or the trial's subject's; reads only. */
int sl_db_marker_map_check_trial(sl_db *db, int64_t trial_id, int64_t map_id, sl_error *err);
/* Name map_id as trial_id's map (0: the trial names none). */
int sl_db_marker_map_set_trial(sl_db *db, int64_t trial_id, int64_t map_id, sl_error *err);

/* ---- the analysis queue (jobs.c) -------------------------------------- */

typedef struct sl_db_job {
    int64_t id, batch_id, trial_id;
    int attempts;    /* claims so far, this one included */
    int unmatched;   /* done jobs: the trial's edits no new strike matched */
    char error[320]; /* failed jobs only */
} sl_db_job;
typedef int (*sl_db_job_cb)(void *ctx, const sl_db_job *j);

typedef struct sl_db_job_batch {
    int64_t id, target_id; /* target: the trial or subject, 0 for all/outdated */
    char kind[16];         /* trial, subject, all, outdated */
    char pipeline_version[64];
    int64_t total, queued, running, done, failed;
    int64_t unmatched_edits;        /* over the done jobs */
    char created[32], finished[32]; /* finished "" while jobs remain */
} sl_db_job_batch;

/* Queue one job per trial with files the kind selects ("trial" and
 * "subject": target_id; "all"; "outdated": not analysed by
 * pipeline_version), in one batch. Call inside a transaction. */
int sl_db_job_batch_create(sl_db *db, const char *kind, int64_t target_id,
                           const char *pipeline_version, int64_t user_id, int64_t *batch_id,
                           int64_t *total, sl_error *err);
/* Take the oldest free job (queued, or running with its lease run out
 * fewer than max_attempts times) for worker, leased for lease_seconds.
 * job->id is 0 when there is none. Outside a transaction: one statement. */
int sl_db_job_claim(sl_db *db, const char *worker, double lease_seconds, int max_attempts,
                    sl_db_job *job, sl_error *err);
/* Inside the transaction that stores the job's result: SL_DB_ECONFLICT
 * unless the job is still running for worker; renews the lease. */
int sl_db_job_hold(sl_db *db, int64_t job_id, const char *worker, double lease_seconds,
                   sl_error *err);
/* Mark the job done (ok, with the trial's edits no new strike matched) or
 * failed with error; SL_DB_ECONFLICT if another worker holds it now. */
int sl_db_job_finish(sl_db *db, int64_t job_id, const char *worker, int ok, const char *error,
                     int unmatched, sl_error *err);
int sl_db_job_batch_get(sl_db *db, int64_t batch_id, sl_db_job_batch *b, sl_error *err);
/* The batch's failed jobs (SL_DB_JOBS_FAILED, oldest first) or done jobs
 * whose trial kept edits no new strike matched (SL_DB_JOBS_UNMATCHED, by
 * trial), at most limit. */
enum { SL_DB_JOBS_FAILED = 1, SL_DB_JOBS_UNMATCHED = 2 };
int sl_db_job_list(sl_db *db, int64_t batch_id, int which, int64_t limit, sl_db_job_cb cb,
                   void *ctx, sl_error *err);
/* One read snapshot around several reads (a worker's load of a trial);
 * nested in an open transaction it does nothing; end passes ret through. */
int sl_db_snapshot_begin(sl_db *db, int *started, sl_error *err);
int sl_db_snapshot_end(sl_db *db, int started, int ret);
/* SQLite: a read snapshot opened ahead of the reads of one request (the
 * open-mode check and the handler's reads then share it: one WAL read lock
 * instead of two). Snapshots begun inside it reuse it; a write (sl_db_begin,
 * a write statement) ends it first, so nothing is written from a stale
 * snapshot; sl_db_read_release ends it if still open. PostgreSQL: one
 * statement reads the data version (migration 18's data_version), then a
 * read transaction is marked whose BEGIN goes with its first read, if any. */
int sl_db_read_hold(sl_db *db, sl_error *err);
void sl_db_read_release(sl_db *db);
/* 1 while sl_db_read_hold's snapshot is open with a data version (SQLite's,
 * or PostgreSQL's data_version): what the memo below needs. */
int sl_db_read_held(const sl_db *db);
/* A memo of this connection: values computed from what was read in the held
 * snapshot, found again in a later held snapshot only if nothing at all was
 * committed to the database in between (its data version, which any commit
 * moves: of this connection, another, another process). get: 1 and *val
 * (valid until the next memo call or the snapshot's end; NUL-terminated)
 * if key was put in a snapshot of the same version, else 0. put: 1 if kept;
 * 0 without a held snapshot (a write since the hold, none held)
 * or past its bounds (64 kB a value, 1 MB a connection). Put only values
 * made from the held snapshot's reads and the key's bytes. */
int sl_db_memo_get(sl_db *db, const void *key, size_t klen, const char **val, size_t *vlen);
int sl_db_memo_put(sl_db *db, const void *key, size_t klen, const char *val, size_t vlen);
/* Jobs queued or running, all batches. */
int sl_db_job_pending(sl_db *db, int64_t *n, sl_error *err);

#ifdef __cplusplus
}
#endif
#endif
