/* db.c: opening the lab database (a connection of sql.h, migrations), the
 * cache of prepared statements, transactions, online backup, the integrity
 * check and the connection pool. */
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "db_internal.h"

int sl_db_fail(sl_db *db, int rc, const char *what, sl_error *err) {
    const char *msg = db && db->h ? sl_sql_errmsg(db->h) : "no connection";
    if (rc == SL_SQL_CONSTRAINT)
        return sl_error_set(err, SL_DB_ECONFLICT, "", "%s: %s", what, msg);
    if (rc == SL_SQL_BUSY)
        return sl_error_set(err, SL_DB_EBUSY, "", "%s: database busy: %s", what, msg);
    if (rc == SL_SQL_NOMEM)
        return sl_error_set(err, SL_ENOMEM, "", "%s: out of memory", what);
    if (rc == SL_SQL_FULL)
        return sl_error_set(err, SL_DB_EFULL, "",
                            "%s: the database's disk is full (%s): nothing of this change was "
                            "kept; free space on the database's storage and try again",
                            what, msg);
    if (rc == SL_SQL_IOERR)
        return sl_error_set(err, SL_DB_EIO, "",
                            "%s: the database's storage failed to read or write (%s): nothing of "
                            "this change was kept; check the disk and try again",
                            what, msg);
    if (rc == SL_SQL_TOOBIG)
        return sl_error_set(err, SL_ERANGE, "", "%s: too big: %s", what, msg);
    if (rc == SL_SQL_CORRUPT || rc == SL_SQL_NOTADB)
        return sl_error_set(err, SL_EFORMAT, "", "%s: database damaged: %s", what, msg);
    return sl_error_set(err, SL_EIO, "", "%s: %s", what, msg);
}

static size_t slot_of(const char *sql) {
    uintptr_t p = (uintptr_t)sql;
    p ^= p >> 17;
    p *= 0x9E3779B97F4A7C15ull;
    return (size_t)(p >> 40) % STMT_CACHE;
}

sl_sql_stmt *sl_db_stmt(sl_db *db, const char *sql, sl_error *err) {
    size_t i = slot_of(sql);
    for (size_t k = 0; k < STMT_CACHE; k++, i = (i + 1) % STMT_CACHE) {
        if (db->sql[i] == sql)
            return db->stmt[i];
        if (!db->sql[i])
            break;
    }
    sl_sql_stmt *st = NULL;
    int rc = sl_sql_prepare(db->h, sql, &st);
    if (rc != SL_SQL_OK) {
        sl_db_fail(db, rc, "preparing a statement", err);
        return NULL;
    }
    if (db->sql[i]) { /* cache full: use it once, uncached (never happens in practice) */
        sl_sql_finalize(st);
        sl_error_set(err, SL_ERANGE, "", "statement cache full");
        return NULL;
    }
    db->sql[i] = sql;
    db->stmt[i] = st;
    return st;
}

sl_sql_stmt *sl_db_stmt_dyn(sl_db *db, uint32_t key,
                            void (*build)(char *buf, size_t n, uint32_t key), sl_error *err) {
    if (db->dyn_last[0] != key) {
        db->dyn_last[2] = db->dyn_last[1];
        db->dyn_last[1] = db->dyn_last[0];
        db->dyn_last[0] = key;
    }
    for (int i = 0; i < DYN_CACHE; i++)
        if (db->dyn_key[i] == key && db->dyn_stmt[i])
            return db->dyn_stmt[i];
    char sql[4096];
    build(sql, sizeof sql, key);
    sl_sql_stmt *st = NULL;
    int rc = sl_sql_prepare(db->h, sql, &st);
    if (rc != SL_SQL_OK) {
        sl_db_fail(db, rc, "preparing a statement", err);
        return NULL;
    }
    int i = db->dyn_next;
    while (db->dyn_stmt[i] &&
           (db->dyn_key[i] == db->dyn_last[1] || db->dyn_key[i] == db->dyn_last[2]))
        i = (i + 1) % DYN_CACHE; /* the two taken before this one stay */
    db->dyn_next = (i + 1) % DYN_CACHE;
    sl_sql_finalize(db->dyn_stmt[i]);
    db->dyn_stmt[i] = st;
    db->dyn_key[i] = key;
    return st;
}

int sl_db_bind_named_int64(sl_sql_stmt *st, const char *name, int64_t v) {
    int i = sl_sql_param_index(st, name);
    return i ? sl_sql_bind_int64(st, i, v) : SL_SQL_OK;
}

int sl_db_bind_named_text(sl_sql_stmt *st, const char *name, const char *s) {
    int i = sl_sql_param_index(st, name);
    return i ? sl_sql_bind_text(st, i, s ? s : "", (size_t)-1) : SL_SQL_OK;
}

void sl_db_done(sl_sql_stmt *st) {
    if (st)
        sl_sql_reset(st);
}

int sl_db_bind_text(sl_sql_stmt *st, int i, const char *s) {
    return sl_sql_bind_text(st, i, s ? s : "", (size_t)-1);
}
int sl_db_bind_text_or_null(sl_sql_stmt *st, int i, const char *s) {
    return s ? sl_sql_bind_text(st, i, s, (size_t)-1) : sl_sql_bind_null(st, i);
}
int sl_db_bind_real(sl_sql_stmt *st, int i, double v) {
    return isfinite(v) ? sl_sql_bind_double(st, i, v) : sl_sql_bind_null(st, i);
}
int sl_db_bind_id(sl_sql_stmt *st, int i, int64_t v) {
    return v ? sl_sql_bind_int64(st, i, v) : sl_sql_bind_null(st, i);
}
void sl_db_time_iso(char *buf, size_t n, double offset_s) {
    struct timespec ts;
    struct tm tm;
    clock_gettime(CLOCK_REALTIME, &ts);
    long long ms = (long long)ts.tv_sec * 1000 + ts.tv_nsec / 1000000L + llround(offset_s * 1000);
    time_t t = (time_t)(ms / 1000);
    gmtime_r(&t, &tm);
    char day[24];
    strftime(day, sizeof day, "%Y-%m-%dT%H:%M:%S", &tm);
    snprintf(buf, n, "%s.%03lldZ", day, ms % 1000);
}
int sl_db_bind_now(sl_sql_stmt *st, int i) {
    char now[32];
    sl_sql_now_iso(now, sizeof now);
    return sl_sql_bind_text(st, i, now, (size_t)-1);
}
const char *sl_db_col_text(sl_sql_stmt *st, int i) {
    const char *s = sl_sql_col_text(st, i);
    return s ? s : "";
}
double sl_db_col_real(sl_sql_stmt *st, int i) {
    return sl_sql_col_type(st, i) == SL_SQL_NULL ? NAN : sl_sql_col_double(st, i);
}
int sl_db_col_int(sl_sql_stmt *st, int i) {
    return (int)sl_sql_col_int64(st, i);
}

/* PostgreSQL: the data version is data_version's row (migration 18: every
 * transaction that writes a table a kept answer reads moves it at commit),
 * read by one autocommit statement; then a read transaction is marked, and
 * its BEGIN goes out only with a first read (db/sql_pg.c), so an answer
 * found in the memo costs that one statement. The version is read before
 * the snapshot the request's reads then take: what they read is of that
 * version or newer, never older, so a memo entry is tagged with a version
 * no later than its data, and found again only if nothing was committed
 * since (a commit in between moves the counter the next hold reads). The
 * row's xmin (the transaction that wrote it last) goes into the version
 * too: a table restored with an older counter cannot repeat a version. */
static int read_hold_pg(sl_db *db, sl_error *err) {
    static const char sql[] = "SELECT v, xmin::text::bigint FROM data_version";
    if (db->held || sl_sql_in_transaction(db->h))
        return SL_OK;
    sl_sql_stmt *st = sl_db_stmt(db, sql, err);
    if (!st)
        return err ? err->code : SL_EIO;
    int rc = sl_sql_step(st), ret = SL_OK;
    uint64_t v = 0, x = 0;
    int found = rc == SL_SQL_ROW;
    if (found) {
        v = (uint64_t)sl_sql_col_int64(st, 0);
        x = (uint64_t)sl_sql_col_int64(st, 1);
    } else if (rc != SL_SQL_DONE) {
        ret = sl_db_fail(db, rc, "reading the data version", err);
    }
    sl_db_done(st);
    if (ret != SL_OK || !found) /* no row (deleted by hand): nothing is kept */
        return ret;
    if ((rc = sl_sql_begin_read(db->h)) != SL_SQL_OK)
        return sl_db_fail(db, rc, "starting a read", err);
    db->version = v ^ (x << 32);
    db->held = 1;
    db->has_version = 1;
    return SL_OK;
}

int sl_db_read_hold(sl_db *db, sl_error *err) {
    if (sl_sql_engine(db->h) == SL_SQL_POSTGRES)
        return read_hold_pg(db, err);
    if (db->held || sl_sql_engine(db->h) != SL_SQL_SQLITE || sl_sql_in_transaction(db->h))
        return SL_OK;
    int rc = sl_sql_begin_read(db->h);
    if (rc != SL_SQL_OK)
        return sl_db_fail(db, rc, "starting a read", err);
    /* the snapshot is taken now (not at the first read of the request), so
     * its data version is the version of everything read in it */
    rc = sl_sql_data_version(db->h, &db->version);
    if (rc != SL_SQL_OK) {
        int ret = sl_db_fail(db, rc, "starting a read", err);
        (void)sl_sql_rollback(db->h);
        return ret;
    }
    db->held = 1;
    db->has_version = 1;
    return SL_OK;
}

int sl_db_read_held(const sl_db *db) {
    return db && db->held && db->has_version;
}

static void memo_clear(sl_db *db) {
    for (int i = 0; i < MEMO_SLOTS; i++) {
        free(db->memo[i].data);
        db->memo[i].data = NULL;
    }
    db->memo_bytes = 0;
}

static uint64_t memo_hash(const void *key, size_t n) { /* FNV-1a */
    const unsigned char *k = key;
    uint64_t h = 0xcbf29ce484222325ull;
    for (size_t i = 0; i < n; i++)
        h = (h ^ k[i]) * 0x100000001b3ull;
    return h;
}

/* the memo as of the held snapshot: emptied when its version is not the
 * snapshot's; 0 when there is no such snapshot */
static int memo_sync(sl_db *db) {
    if (!sl_db_read_held(db))
        return 0;
    /* SQLite: the snapshot's version now: a read begun without its BEGIN
     * (the database unchanged, sql_sqlite.c) takes its snapshot at its
     * first statement, which may find a commit made since. PostgreSQL's
     * version was read before the snapshot (read_hold_pg) and stays. */
    if (sl_sql_engine(db->h) == SL_SQL_SQLITE &&
        sl_sql_data_version(db->h, &db->version) != SL_SQL_OK)
        return 0;
    if (db->memo_version != db->version) {
        memo_clear(db);
        db->memo_version = db->version;
    }
    return 1;
}

int sl_db_memo_get(sl_db *db, const void *key, size_t klen, const char **val, size_t *vlen) {
    *val = NULL;
    *vlen = 0;
    if (!memo_sync(db))
        return 0;
    uint64_t h = memo_hash(key, klen);
    const sl_db_memo_entry *e = &db->memo[h % MEMO_SLOTS];
    if (!e->data || e->hash != h || e->klen != klen || memcmp(e->data, key, klen) != 0)
        return 0;
    *val = e->data + klen;
    *vlen = e->vlen;
    return 1;
}

int sl_db_memo_put(sl_db *db, const void *key, size_t klen, const char *val, size_t vlen) {
    if (vlen > MEMO_MAX_VALUE || klen > MEMO_MAX_VALUE || !memo_sync(db))
        return 0;
    uint64_t h = memo_hash(key, klen);
    sl_db_memo_entry *e = &db->memo[h % MEMO_SLOTS];
    if (e->data) {
        db->memo_bytes -= e->klen + e->vlen;
        free(e->data);
        e->data = NULL;
    }
    if (db->memo_bytes + klen + vlen > MEMO_MAX_BYTES)
        memo_clear(db);
    char *d = malloc(klen + vlen + 1);
    if (!d)
        return 0;
    memcpy(d, key, klen);
    if (vlen)
        memcpy(d + klen, val, vlen);
    d[klen + vlen] = '\0';
    e->data = d;
    e->hash = h;
    e->klen = klen;
    e->vlen = vlen;
    db->memo_bytes += klen + vlen;
    return 1;
}

void sl_db_read_release(sl_db *db) {
    if (!db || !db->held)
        return;
    db->held = 0;
    db->has_version = 0;
    if (sl_sql_in_transaction(db->h))
        (void)sl_sql_rollback(db->h); /* a read: nothing to keep */
}

int sl_db_exec_stmt(sl_db *db, sl_sql_stmt *st, const char *what, sl_error *err) {
    sl_db_read_release(db); /* a write: not from the held snapshot */
    int rc = sl_sql_step(st);
    int ret = rc == SL_SQL_DONE || rc == SL_SQL_ROW ? SL_OK : sl_db_fail(db, rc, what, err);
    sl_db_done(st);
    return ret;
}

int sl_db_insert_id(sl_db *db, sl_sql_stmt *st, int64_t *id, const char *what, sl_error *err) {
    sl_db_read_release(db);
    int rc = sl_sql_step(st);
    int64_t got = rc == SL_SQL_ROW ? sl_sql_col_int64(st, 0) : 0;
    if (rc == SL_SQL_ROW) /* to the end: the statement completes */
        rc = sl_sql_step(st);
    int ret = rc == SL_SQL_DONE ? SL_OK : sl_db_fail(db, rc, what, err);
    sl_db_done(st);
    if (ret == SL_OK && got <= 0)
        ret = sl_error_set(err, SL_EIO, "", "%s: no id returned", what);
    if (ret == SL_OK && id)
        *id = got;
    return ret;
}

static int exec_simple(sl_db *db, const char *sql, const char *what, sl_error *err) {
    int rc = sl_sql_exec(db->h, sql);
    if (rc != SL_SQL_OK) {
        sl_error_set(err, SL_EIO, "", "%s: %s", what, sl_sql_errmsg(db->h));
        return rc == SL_SQL_BUSY ? SL_DB_EBUSY : SL_EIO;
    }
    return SL_OK;
}

int sl_db_open(sl_db **out, const char *path, sl_error *err) {
    *out = NULL;
    sl_db *db = calloc(1, sizeof *db);
    if (!db)
        return sl_error_set(err, SL_ENOMEM, "", "out of memory");
    int ret = sl_sql_open(&db->h, path, err);
    if (ret == SL_OK)
        ret = sl_db_migrate(db, err);
    if (ret != SL_OK) {
        sl_db_close(db);
        return ret;
    }
    *out = db;
    return SL_OK;
}

/* SQLite: approximate statistics (at most 1000 rows read per index).
 * PostgreSQL: ANALYZE (autovacuum keeps them fresh afterwards). */
int sl_db_optimize(sl_db *db, sl_error *err) {
    if (sl_sql_engine(db->h) == SL_SQL_POSTGRES)
        return exec_simple(db, "ANALYZE", "optimizing", err);
    return exec_simple(db, "PRAGMA analysis_limit = 1000; ANALYZE;", "optimizing", err);
}

void sl_db_close(sl_db *db) {
    if (!db)
        return;
    /* SQLite: statistics for what this connection's queries used (PostgreSQL
     * has autovacuum for that) */
    if (db->h && sl_sql_engine(db->h) == SL_SQL_SQLITE && !sl_sql_in_transaction(db->h))
        (void)exec_simple(db, "PRAGMA analysis_limit = 1000; PRAGMA optimize;", "optimizing", NULL);
    for (int i = 0; i < STMT_CACHE; i++)
        sl_sql_finalize(db->stmt[i]);
    for (int i = 0; i < DYN_CACHE; i++)
        sl_sql_finalize(db->dyn_stmt[i]);
    memo_clear(db);
    sl_sql_close(db->h);
    free(db);
}

int sl_db_begin(sl_db *db, sl_error *err) {
    sl_db_read_release(db);
    int rc = sl_sql_begin_write(db->h);
    if (rc != SL_SQL_OK)
        return sl_db_fail(db, rc, "starting a transaction", err);
    db->in_tx = 1;
    return SL_OK;
}

int sl_db_commit(sl_db *db, sl_error *err) {
    int rc = sl_sql_commit(db->h);
    if (rc != SL_SQL_OK)
        return sl_db_fail(db, rc, "committing", err);
    db->in_tx = 0;
    return SL_OK;
}

void sl_db_rollback(sl_db *db) {
    if (!db)
        return;
    db->held = 0;
    db->has_version = 0;
    if (sl_sql_in_transaction(db->h))
        (void)sl_sql_rollback(db->h);
    db->in_tx = 0;
}

int sl_db_backup(sl_db *db, const char *dest, sl_error *err) {
    if (sl_sql_backup_file(db->h, dest) != SL_SQL_OK)
        return sl_error_set(err, SL_EIO, "dest", "%s", sl_sql_errmsg(db->h));
    return SL_OK;
}

/* SQLite: PRAGMA integrity_check and foreign_key_check. PostgreSQL keeps
 * its own pages and foreign keys checked (a violation cannot be stored):
 * the check there is that the connection answers a query. */
int sl_db_check(sl_db *db, sl_error *err) {
    static const char q1[] = "PRAGMA integrity_check";
    static const char q2[] = "PRAGMA foreign_key_check";
    static const char q_pg[] = "SELECT 1";
    sl_sql_stmt *st;
    if (sl_sql_engine(db->h) == SL_SQL_POSTGRES) {
        int64_t one = 0;
        SL_STMT_OR_RETURN(st, db, q_pg, err);
        return sl_db_count(db, st, &one, "integrity check", err);
    }
    SL_STMT_OR_RETURN(st, db, q1, err);
    int rc = sl_sql_step(st), ret = SL_OK;
    if (rc != SL_SQL_ROW)
        ret = sl_db_fail(db, rc, "integrity check", err);
    else if (strcmp(sl_db_col_text(st, 0), "ok") != 0)
        ret = sl_error_set(err, SL_EFORMAT, "", "integrity check: %s", sl_db_col_text(st, 0));
    sl_db_done(st);
    if (ret != SL_OK)
        return ret;
    SL_STMT_OR_RETURN(st, db, q2, err);
    rc = sl_sql_step(st);
    if (rc == SL_SQL_ROW)
        ret = sl_error_set(err, SL_EFORMAT, "", "foreign key check: table %s row %lld",
                           sl_db_col_text(st, 0), (long long)sl_sql_col_int64(st, 1));
    else if (rc != SL_SQL_DONE)
        ret = sl_db_fail(db, rc, "foreign key check", err);
    sl_db_done(st);
    return ret;
}

/* ---- pool ------------------------------------------------------------- */

struct sl_db_pool {
    pthread_mutex_t mu;
    pthread_cond_t cv;
    int n, nfree;
    sl_db **all, **free_list;
    /* SQLite: WAL checkpoints on a thread of the pool's own, not inside the
     * commit that crossed the threshold (a 2.5 MB upload's commit spent
     * 40-50 ms copying the WAL into the database file and syncing it) */
    sl_sql *ck;
    pthread_t ck_thread;
    pthread_mutex_t ck_mu;
    pthread_cond_t ck_cv;
    int ck_started, ck_pending, ck_stop;
};

static void pool_wal_ready(void *arg) {
    sl_db_pool *p = arg;
    pthread_mutex_lock(&p->ck_mu);
    p->ck_pending = 1;
    pthread_cond_signal(&p->ck_cv);
    pthread_mutex_unlock(&p->ck_mu);
}

static void *pool_checkpointer(void *arg) {
    sl_db_pool *p = arg;
    pthread_mutex_lock(&p->ck_mu);
    for (;;) {
        while (!p->ck_pending && !p->ck_stop)
            pthread_cond_wait(&p->ck_cv, &p->ck_mu);
        if (p->ck_stop)
            break;
        p->ck_pending = 0;
        pthread_mutex_unlock(&p->ck_mu);
        /* PASSIVE, as SQLite's automatic one: it copies what no reader
         * still needs; what it could not is copied after the next signal */
        (void)sl_sql_wal_checkpoint(p->ck);
        pthread_mutex_lock(&p->ck_mu);
    }
    pthread_mutex_unlock(&p->ck_mu);
    return NULL;
}

/* SQLite: the pool's connections leave their checkpoints to its thread. */
static int pool_defer_checkpoints(sl_db_pool *p, const char *path, sl_error *err) {
    if (sl_sql_engine(p->all[0]->h) != SL_SQL_SQLITE)
        return SL_OK;
    int ret = sl_sql_open(&p->ck, path, err);
    if (ret != SL_OK)
        return ret;
    pthread_mutex_init(&p->ck_mu, NULL);
    pthread_cond_init(&p->ck_cv, NULL);
    if (pthread_create(&p->ck_thread, NULL, pool_checkpointer, p) != 0) {
        pthread_mutex_destroy(&p->ck_mu);
        pthread_cond_destroy(&p->ck_cv);
        sl_sql_close(p->ck);
        p->ck = NULL;
        return sl_error_set(err, SL_ENOMEM, "", "cannot start the checkpoint thread");
    }
    p->ck_started = 1;
    for (int i = 0; i < p->n; i++)
        (void)sl_sql_wal_defer(p->all[i]->h, pool_wal_ready, p);
    return SL_OK;
}

int sl_db_pool_open(sl_db_pool **out, const char *path, int n, sl_error *err) {
    *out = NULL;
    if (n < 1 || n > 256)
        return sl_error_set(err, SL_EINVAL, "connections", "pool size %d not in 1..256", n);
    sl_db_pool *p = calloc(1, sizeof *p);
    if (!p)
        return sl_error_set(err, SL_ENOMEM, "", "out of memory");
    p->all = calloc((size_t)n, sizeof *p->all);
    p->free_list = calloc((size_t)n, sizeof *p->free_list);
    if (!p->all || !p->free_list) {
        free(p->all);
        free(p->free_list);
        free(p);
        return sl_error_set(err, SL_ENOMEM, "", "out of memory");
    }
    pthread_mutex_init(&p->mu, NULL);
    pthread_cond_init(&p->cv, NULL);
    for (int i = 0; i < n; i++) {
        int ret = sl_db_open(&p->all[i], path, err);
        if (ret != SL_OK) {
            p->n = i;
            p->nfree = i;
            for (int k = 0; k < i; k++)
                p->free_list[k] = p->all[k];
            sl_db_pool_close(p);
            return ret;
        }
        p->free_list[i] = p->all[i];
    }
    p->n = p->nfree = n;
    int ret = pool_defer_checkpoints(p, path, err);
    if (ret != SL_OK) {
        sl_db_pool_close(p);
        return ret;
    }
    *out = p;
    return SL_OK;
}

sl_db *sl_db_pool_get(sl_db_pool *p) {
    pthread_mutex_lock(&p->mu);
    while (p->nfree == 0)
        pthread_cond_wait(&p->cv, &p->mu);
    sl_db *db = p->free_list[--p->nfree];
    pthread_mutex_unlock(&p->mu);
    return db;
}

sl_db *sl_db_pool_take(sl_db_pool *p, int timeout_ms) {
    struct timespec until;
    clock_gettime(CLOCK_REALTIME, &until);
    until.tv_sec += timeout_ms / 1000;
    until.tv_nsec += (long)(timeout_ms % 1000) * 1000000L;
    if (until.tv_nsec >= 1000000000L) {
        until.tv_sec++;
        until.tv_nsec -= 1000000000L;
    }
    sl_db *db = NULL;
    pthread_mutex_lock(&p->mu);
    int rc = 0;
    while (p->nfree == 0 && rc != ETIMEDOUT)
        rc = pthread_cond_timedwait(&p->cv, &p->mu, &until);
    if (p->nfree > 0)
        db = p->free_list[--p->nfree];
    pthread_mutex_unlock(&p->mu);
    return db;
}

void sl_db_pool_put(sl_db_pool *p, sl_db *db) {
    if (!db)
        return;
    sl_db_rollback(db); /* a handler that failed half-way leaves nothing open */
    pthread_mutex_lock(&p->mu);
    p->free_list[p->nfree++] = db;
    pthread_cond_signal(&p->cv);
    pthread_mutex_unlock(&p->mu);
}

void sl_db_pool_close(sl_db_pool *p) {
    if (!p)
        return;
    if (p->ck_started) {
        pthread_mutex_lock(&p->ck_mu);
        p->ck_stop = 1;
        pthread_cond_signal(&p->ck_cv);
        pthread_mutex_unlock(&p->ck_mu);
        pthread_join(p->ck_thread, NULL);
        pthread_mutex_destroy(&p->ck_mu);
        pthread_cond_destroy(&p->ck_cv);
    }
    /* the WAL left: copied by the last connection's close (SQLite does) */
    for (int i = 0; i < p->n; i++)
        (void)sl_sql_wal_defer(p->all[i]->h, NULL, NULL);
    sl_sql_close(p->ck);
    for (int i = 0; i < p->n; i++)
        sl_db_close(p->all[i]);
    pthread_mutex_destroy(&p->mu);
    pthread_cond_destroy(&p->cv);
    free(p->all);
    free(p->free_list);
    free(p);
}

int sl_db_count(sl_db *db, sl_sql_stmt *st, int64_t *out, const char *what, sl_error *err) {
    int rc = sl_sql_step(st), ret = SL_OK;
    if (rc == SL_SQL_ROW)
        *out = sl_sql_col_int64(st, 0);
    else
        ret = sl_db_fail(db, rc, what, err);
    sl_db_done(st);
    return ret;
}

int sl_db_tx_begin(sl_db *db, int *started, sl_error *err) {
    *started = 0;
    sl_db_read_release(db);
    if (sl_sql_in_transaction(db->h))
        return SL_OK;
    int ret = sl_db_begin(db, err);
    if (ret == SL_OK)
        *started = 1;
    return ret;
}

int sl_db_read_begin(sl_db *db, int *started, sl_error *err) {
    *started = 0;
    if (sl_sql_in_transaction(db->h))
        return SL_OK;
    int rc = sl_sql_begin_read(db->h);
    if (rc != SL_SQL_OK)
        return sl_db_fail(db, rc, "starting a read", err);
    *started = 1;
    return SL_OK;
}

int sl_db_read_end(sl_db *db, int started, int ret) {
    if (started)
        sl_db_rollback(db); /* nothing was written: ending the read is all it does */
    return ret;
}

int sl_db_tx_end(sl_db *db, int started, int ret, sl_error *err) {
    if (!started)
        return ret;
    if (ret != SL_OK) {
        sl_db_rollback(db);
        return ret;
    }
    ret = sl_db_commit(db, err);
    if (ret != SL_OK)
        sl_db_rollback(db);
    return ret;
}

int sl_db_snapshot_begin(sl_db *db, int *started, sl_error *err) {
    return sl_db_read_begin(db, started, err);
}

int sl_db_snapshot_end(sl_db *db, int started, int ret) {
    return sl_db_read_end(db, started, ret);
}
