/* db.c: opening the lab database (pragmas, migrations), the cache of
 * prepared statements, transactions, online backup, the integrity check
 * and the connection pool. */
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "db_internal.h"

int sl_db_fail(sl_db *db, int rc, const char *what, sl_error *err) {
    int prim = rc & 0xff;
    const char *msg = db && db->h ? sqlite3_errmsg(db->h) : sqlite3_errstr(rc);
    if (prim == SQLITE_CONSTRAINT)
        return sl_error_set(err, SL_DB_ECONFLICT, "", "%s: %s", what, msg);
    if (prim == SQLITE_BUSY || prim == SQLITE_LOCKED)
        return sl_error_set(err, SL_DB_EBUSY, "", "%s: database busy: %s", what, msg);
    if (prim == SQLITE_NOMEM)
        return sl_error_set(err, SL_ENOMEM, "", "%s: out of memory", what);
    if (prim == SQLITE_TOOBIG)
        return sl_error_set(err, SL_ERANGE, "", "%s: too big: %s", what, msg);
    if (prim == SQLITE_CORRUPT || prim == SQLITE_NOTADB)
        return sl_error_set(err, SL_EFORMAT, "", "%s: database damaged: %s", what, msg);
    return sl_error_set(err, SL_EIO, "", "%s: %s", what, msg);
}

static size_t slot_of(const char *sql) {
    uintptr_t p = (uintptr_t)sql;
    p ^= p >> 17;
    p *= 0x9E3779B97F4A7C15ull;
    return (size_t)(p >> 40) % STMT_CACHE;
}

sqlite3_stmt *sl_db_stmt(sl_db *db, const char *sql, sl_error *err) {
    size_t i = slot_of(sql);
    for (size_t k = 0; k < STMT_CACHE; k++, i = (i + 1) % STMT_CACHE) {
        if (db->sql[i] == sql)
            return db->stmt[i];
        if (!db->sql[i])
            break;
    }
    sqlite3_stmt *st = NULL;
    int rc = sqlite3_prepare_v3(db->h, sql, -1, SQLITE_PREPARE_PERSISTENT, &st, NULL);
    if (rc != SQLITE_OK) {
        sl_db_fail(db, rc, "preparing a statement", err);
        return NULL;
    }
    if (db->sql[i]) { /* cache full: use it once, uncached (never happens in practice) */
        sqlite3_finalize(st);
        sl_error_set(err, SL_ERANGE, "", "statement cache full");
        return NULL;
    }
    db->sql[i] = sql;
    db->stmt[i] = st;
    return st;
}

sqlite3_stmt *sl_db_stmt_dyn(sl_db *db, uint32_t key,
                             void (*build)(char *buf, size_t n, uint32_t key), sl_error *err) {
    for (int i = 0; i < DYN_CACHE; i++)
        if (db->dyn_key[i] == key && db->dyn_stmt[i])
            return db->dyn_stmt[i];
    char sql[4096];
    build(sql, sizeof sql, key);
    sqlite3_stmt *st = NULL;
    int rc = sqlite3_prepare_v3(db->h, sql, -1, SQLITE_PREPARE_PERSISTENT, &st, NULL);
    if (rc != SQLITE_OK) {
        sl_db_fail(db, rc, "preparing a statement", err);
        return NULL;
    }
    int i = db->dyn_next;
    db->dyn_next = (db->dyn_next + 1) % DYN_CACHE;
    if (db->dyn_stmt[i])
        sqlite3_finalize(db->dyn_stmt[i]);
    db->dyn_stmt[i] = st;
    db->dyn_key[i] = key;
    return st;
}

int sl_db_bind_named_int64(sqlite3_stmt *st, const char *name, int64_t v) {
    int i = sqlite3_bind_parameter_index(st, name);
    return i ? sqlite3_bind_int64(st, i, v) : SQLITE_OK;
}

int sl_db_bind_named_text(sqlite3_stmt *st, const char *name, const char *s) {
    int i = sqlite3_bind_parameter_index(st, name);
    return i ? sqlite3_bind_text(st, i, s, -1, SQLITE_TRANSIENT) : SQLITE_OK;
}

void sl_db_done(sqlite3_stmt *st) {
    if (st) {
        sqlite3_reset(st);
        sqlite3_clear_bindings(st);
    }
}

int sl_db_bind_text(sqlite3_stmt *st, int i, const char *s) {
    return sqlite3_bind_text(st, i, s ? s : "", -1, SQLITE_TRANSIENT);
}
int sl_db_bind_text_or_null(sqlite3_stmt *st, int i, const char *s) {
    return s ? sqlite3_bind_text(st, i, s, -1, SQLITE_TRANSIENT) : sqlite3_bind_null(st, i);
}
int sl_db_bind_real(sqlite3_stmt *st, int i, double v) {
    return isfinite(v) ? sqlite3_bind_double(st, i, v) : sqlite3_bind_null(st, i);
}
int sl_db_bind_id(sqlite3_stmt *st, int i, int64_t v) {
    return v ? sqlite3_bind_int64(st, i, v) : sqlite3_bind_null(st, i);
}
const char *sl_db_col_text(sqlite3_stmt *st, int i) {
    const unsigned char *s = sqlite3_column_text(st, i);
    return s ? (const char *)s : "";
}
double sl_db_col_real(sqlite3_stmt *st, int i) {
    return sqlite3_column_type(st, i) == SQLITE_NULL ? NAN : sqlite3_column_double(st, i);
}

int sl_db_exec_stmt(sl_db *db, sqlite3_stmt *st, const char *what, sl_error *err) {
    int rc = sqlite3_step(st);
    int ret = rc == SQLITE_DONE || rc == SQLITE_ROW ? SL_OK : sl_db_fail(db, rc, what, err);
    sl_db_done(st);
    return ret;
}

static int exec_simple(sl_db *db, const char *sql, const char *what, sl_error *err) {
    char *msg = NULL;
    int rc = sqlite3_exec(db->h, sql, NULL, NULL, &msg);
    if (rc != SQLITE_OK) {
        sl_error_set(err, SL_EIO, "", "%s: %s", what, msg ? msg : sqlite3_errstr(rc));
        sqlite3_free(msg);
        return (rc & 0xff) == SQLITE_BUSY ? SL_DB_EBUSY : SL_EIO;
    }
    return SL_OK;
}

/* Process-wide SQLite settings, before its first use: no allocation
 * statistics (they take a global mutex on every malloc, which the server's
 * threads then queue on). */
static void configure_sqlite(void) {
    (void)sqlite3_config(SQLITE_CONFIG_MEMSTATUS, 0);
}

int sl_db_open(sl_db **out, const char *path, sl_error *err) {
    static pthread_once_t once = PTHREAD_ONCE_INIT;
    pthread_once(&once, configure_sqlite);
    *out = NULL;
    sl_db *db = calloc(1, sizeof *db);
    if (!db)
        return sl_error_set(err, SL_ENOMEM, "", "out of memory");
    int rc = sqlite3_open_v2(
        path, &db->h, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX, NULL);
    if (rc != SQLITE_OK) {
        sl_error_set(err, SL_EIO, "db", "cannot open database %s: %s", path,
                     db->h ? sqlite3_errmsg(db->h) : sqlite3_errstr(rc));
        sl_db_close(db);
        return SL_EIO;
    }
    sqlite3_extended_result_codes(db->h, 1);
    if ((rc = sqlite3_busy_timeout(db->h, 5000)) != SQLITE_OK) {
        int ret = sl_db_fail(db, rc, "setting the busy timeout", err);
        sl_db_close(db);
        return ret;
    }
    int ret = exec_simple(db,
                          "PRAGMA foreign_keys = ON; PRAGMA journal_mode = WAL;"
                          "PRAGMA synchronous = NORMAL; PRAGMA temp_store = MEMORY;",
                          "setting pragmas", err);
    if (ret == SL_OK)
        ret = sl_db_migrate(db, err);
    if (ret != SL_OK) {
        sl_db_close(db);
        return ret;
    }
    *out = db;
    return SL_OK;
}

int sl_db_optimize(sl_db *db, sl_error *err) {
    /* approximate statistics (at most 1000 rows read per index) */
    return exec_simple(db, "PRAGMA analysis_limit = 1000; ANALYZE;", "optimizing", err);
}

void sl_db_close(sl_db *db) {
    if (!db)
        return;
    if (db->h && sqlite3_get_autocommit(db->h)) /* what this connection's queries used */
        (void)exec_simple(db, "PRAGMA analysis_limit = 1000; PRAGMA optimize;", "optimizing", NULL);
    for (int i = 0; i < STMT_CACHE; i++)
        if (db->stmt[i])
            sqlite3_finalize(db->stmt[i]);
    for (int i = 0; i < DYN_CACHE; i++)
        if (db->dyn_stmt[i])
            sqlite3_finalize(db->dyn_stmt[i]);
    if (db->h)
        sqlite3_close(db->h);
    free(db);
}

int sl_db_user_version(sl_db *db) {
    static const char sql[] = "PRAGMA user_version";
    sqlite3_stmt *st = sl_db_stmt(db, sql, NULL);
    if (!st)
        return -1;
    int v = sqlite3_step(st) == SQLITE_ROW ? sqlite3_column_int(st, 0) : -1;
    sl_db_done(st);
    return v;
}

int sl_db_begin(sl_db *db, sl_error *err) {
    static const char sql[] = "BEGIN IMMEDIATE";
    sqlite3_stmt *st = sl_db_stmt(db, sql, err);
    if (!st)
        return err ? err->code : SL_EIO;
    int ret = sl_db_exec_stmt(db, st, "starting a transaction", err);
    if (ret == SL_OK)
        db->in_tx = 1;
    return ret;
}

int sl_db_commit(sl_db *db, sl_error *err) {
    static const char sql[] = "COMMIT";
    sqlite3_stmt *st = sl_db_stmt(db, sql, err);
    if (!st)
        return err ? err->code : SL_EIO;
    int ret = sl_db_exec_stmt(db, st, "committing", err);
    if (ret == SL_OK)
        db->in_tx = 0;
    return ret;
}

void sl_db_rollback(sl_db *db) {
    if (!db || sqlite3_get_autocommit(db->h)) {
        if (db)
            db->in_tx = 0;
        return;
    }
    static const char sql[] = "ROLLBACK";
    sqlite3_stmt *st = sl_db_stmt(db, sql, NULL);
    if (st)
        (void)sl_db_exec_stmt(db, st, "rolling back", NULL);
    db->in_tx = 0;
}

int sl_db_backup(sl_db *db, const char *dest, sl_error *err) {
    sqlite3 *to = NULL;
    int rc = sqlite3_open_v2(dest, &to, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, NULL);
    if (rc != SQLITE_OK) {
        sl_error_set(err, SL_EIO, "dest", "cannot open backup file %s: %s", dest,
                     to ? sqlite3_errmsg(to) : sqlite3_errstr(rc));
        sqlite3_close(to);
        return SL_EIO;
    }
    sqlite3_backup *b = sqlite3_backup_init(to, "main", db->h, "main");
    if (!b) {
        sl_error_set(err, SL_EIO, "dest", "cannot start the backup to %s: %s", dest,
                     sqlite3_errmsg(to));
        sqlite3_close(to);
        return SL_EIO;
    }
    /* One step of all pages: the copy is one consistent snapshot (the
     * source's read lock is held for the step; in WAL mode writers go on).
     * Steps of a few pages restart after every write of another connection,
     * so under steady writes they never finish. */
    int tries = 0;
    do {
        rc = sqlite3_backup_step(b, -1);
        if (rc == SQLITE_BUSY || rc == SQLITE_LOCKED)
            sqlite3_sleep(20);
    } while ((rc == SQLITE_OK || rc == SQLITE_BUSY || rc == SQLITE_LOCKED) && ++tries < 1500);
    int frc = sqlite3_backup_finish(b);
    int ret = SL_OK;
    if (rc != SQLITE_DONE || frc != SQLITE_OK)
        ret =
            sl_error_set(err, SL_EIO, "dest", "backup to %s failed: %s", dest, sqlite3_errmsg(to));
    if (sqlite3_close(to) != SQLITE_OK && ret == SL_OK)
        ret = sl_error_set(err, SL_EIO, "dest", "closing the backup %s failed", dest);
    return ret;
}

int sl_db_check(sl_db *db, sl_error *err) {
    static const char q1[] = "PRAGMA integrity_check";
    static const char q2[] = "PRAGMA foreign_key_check";
    sqlite3_stmt *st = sl_db_stmt(db, q1, err);
    if (!st)
        return err ? err->code : SL_EIO;
    int rc = sqlite3_step(st), ret = SL_OK;
    if (rc != SQLITE_ROW)
        ret = sl_db_fail(db, rc, "integrity check", err);
    else if (strcmp(sl_db_col_text(st, 0), "ok") != 0)
        ret = sl_error_set(err, SL_EFORMAT, "", "integrity check: %s", sl_db_col_text(st, 0));
    sl_db_done(st);
    if (ret != SL_OK)
        return ret;
    if (!(st = sl_db_stmt(db, q2, err)))
        return err ? err->code : SL_EIO;
    rc = sqlite3_step(st);
    if (rc == SQLITE_ROW)
        ret = sl_error_set(err, SL_EFORMAT, "", "foreign key check: table %s row %lld",
                           sl_db_col_text(st, 0), (long long)sqlite3_column_int64(st, 1));
    else if (rc != SQLITE_DONE)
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
};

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
    for (int i = 0; i < p->n; i++)
        sl_db_close(p->all[i]);
    pthread_mutex_destroy(&p->mu);
    pthread_cond_destroy(&p->cv);
    free(p->all);
    free(p->free_list);
    free(p);
}

int sl_db_count(sl_db *db, sqlite3_stmt *st, int64_t *out, const char *what, sl_error *err) {
    int rc = sqlite3_step(st), ret = SL_OK;
    if (rc == SQLITE_ROW)
        *out = sqlite3_column_int64(st, 0);
    else
        ret = sl_db_fail(db, rc, what, err);
    sl_db_done(st);
    return ret;
}

int sl_db_tx_begin(sl_db *db, int *started, sl_error *err) {
    *started = 0;
    if (!sqlite3_get_autocommit(db->h))
        return SL_OK;
    int ret = sl_db_begin(db, err);
    if (ret == SL_OK)
        *started = 1;
    return ret;
}

int sl_db_read_begin(sl_db *db, int *started, sl_error *err) {
    static const char sql[] = "BEGIN DEFERRED";
    *started = 0;
    if (!sqlite3_get_autocommit(db->h))
        return SL_OK;
    sqlite3_stmt *st = sl_db_stmt(db, sql, err);
    if (!st)
        return err ? err->code : SL_EIO;
    int ret = sl_db_exec_stmt(db, st, "starting a read", err);
    if (ret == SL_OK)
        *started = 1;
    return ret;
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
