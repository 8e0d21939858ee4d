/* sql_sqlite.c: the SQLite back end of sql.h, the embedded default engine.
 * The only file of strikelab that includes <sqlite3.h>. A connection sets
 * WAL, foreign keys, a 5 s busy timeout and extended result codes; result
 * codes are handed up as SQLite primary codes (LOCKED reads as BUSY);
 * text and blobs are bound as copies (SQLITE_TRANSIENT). */
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <sqlite3.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sl_db.h"
#include "sql_driver.h"

typedef struct lite_conn {
    struct sl_sql base; /* first: an sl_sql * is a lite_conn * */
    sqlite3 *h;
    /* the transaction statements, prepared on first use */
    sqlite3_stmt *begin_write, *begin_read, *commit, *rollback, *data_version;
    int own; /* 1: the last error is msg (not SQLite's) */
    char msg[512];
    char code[16];
    void (*wal_ready)(void *arg); /* sl_sql_wal_defer's signal, NULL: none */
    void *wal_arg;
    /* The read snapshot's data version (lite_data_version), and the
     * deferred read (lite_begin_read): the WAL-index header, mapped once
     * (NULL until mapped; shm_tried: the mapping was attempted), as it was
     * before and after this connection's last snapshot was taken; while it
     * still reads the same, nothing was committed since and a read needs no
     * BEGIN until its first statement runs (deferred). */
    volatile const unsigned char *shm;
    int shm_tried;     /* 1: mapped, not a WAL, or tried; 0: try at the next read */
    int deferred;      /* a read begun, its BEGIN not yet run */
    int version_known; /* version is the open snapshot's (or the deferred one's) */
    uint64_t version;
    int begin_stamped; /* begin_stamp was read before the open snapshot's BEGIN */
    unsigned char begin_stamp[48];
    int stamp_ok; /* stamp and stamp_version are a snapshot's */
    unsigned char stamp[48];
    uint64_t stamp_version;
} lite_conn;

typedef struct lite_stmt {
    struct sl_sql_stmt base; /* first */
    sqlite3_stmt *st;
} lite_stmt;

static const struct sl_sql_driver lite_driver;

#define CONN(c) ((lite_conn *)(c))
#define STMT(s) ((lite_stmt *)(s))

/* SQLite's code as sql.h's: the primary code, LOCKED as BUSY. */
/* SQLite primary codes are sql.h's (SQLITE_FULL is SL_SQL_FULL, SQLITE_IOERR
 * SL_SQL_IOERR: db.c turns them into SL_DB_EFULL, SL_DB_EIO) */
_Static_assert(SL_SQL_FULL == SQLITE_FULL && SL_SQL_IOERR == SQLITE_IOERR &&
                   SL_SQL_BUSY == SQLITE_BUSY && SL_SQL_CONSTRAINT == SQLITE_CONSTRAINT,
               "sql.h codes are SQLite's primary codes");

static int code_of(int rc) {
    int prim = rc & 0xff;
    if (prim == SQLITE_LOCKED)
        return SL_SQL_BUSY;
    return prim;
}

/* An error of this layer (not of an SQLite call) on connection c. */
static int own_error(lite_conn *c, int code, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(c->msg, sizeof c->msg, fmt, ap);
    va_end(ap);
    c->own = 1;
    return code;
}

static void lite_close(sl_sql *sc) {
    lite_conn *c = CONN(sc);
    sqlite3_finalize(c->begin_write);
    sqlite3_finalize(c->begin_read);
    sqlite3_finalize(c->commit);
    sqlite3_finalize(c->rollback);
    sqlite3_finalize(c->data_version);
    if (c->h)
        sqlite3_close(c->h);
    free(c);
}

static const char *lite_errmsg(sl_sql *sc) {
    lite_conn *c = CONN(sc);
    if (c->own)
        return c->msg;
    return c->h ? sqlite3_errmsg(c->h) : "no connection";
}

static const char *lite_errcode(sl_sql *sc) {
    lite_conn *c = CONN(sc);
    int x = c->h && !c->own ? sqlite3_extended_errcode(c->h) : 0;
    if (x == SQLITE_OK || x == SQLITE_ROW || x == SQLITE_DONE)
        c->code[0] = '\0';
    else
        snprintf(c->code, sizeof c->code, "%d", x);
    return c->code;
}

static int materialize(lite_conn *c);

static int lite_exec(sl_sql *sc, const char *sql) {
    lite_conn *c = CONN(sc);
    int mrc = materialize(c);
    if (mrc != SL_SQL_OK)
        return mrc;
    c->own = 0;
    char *msg = NULL;
    int rc = sqlite3_exec(c->h, sql, NULL, NULL, &msg);
    if (rc != SQLITE_OK && msg)
        own_error(c, 0, "%s", msg);
    sqlite3_free(msg);
    return code_of(rc);
}

/* Run one of the connection's transaction statements (prepared once). */
static int run_cached(lite_conn *c, sqlite3_stmt **slot, const char *sql) {
    c->own = 0;
    if (!*slot) {
        int rc = sqlite3_prepare_v3(c->h, sql, -1, SQLITE_PREPARE_PERSISTENT, slot, NULL);
        if (rc != SQLITE_OK)
            return code_of(rc);
    }
    int rc = sqlite3_step(*slot);
    sqlite3_reset(*slot);
    return rc == SQLITE_DONE || rc == SQLITE_ROW ? SL_SQL_OK : code_of(rc);
}

/* The WAL-index header (SQLite's file format, "the wal-index header": 48
 * bytes written twice at the start of the -shm file, the second copy
 * first; isInit at byte 12) as it reads now, into out: 0 when it cannot be
 * read or a writer is between its two copies. Read without a lock, the way
 * SQLite itself reads it before it locks: first copy, barrier, second copy.
 * Every commit (its mxFrame and checksums), a WAL restart (its salts) and a
 * recovery rewrite it, so while it reads the same, the database holds what
 * it held. The mapping is the VFS's own (xShmMap of region 0, 32 KiB, not
 * extended), which stays mapped while this connection's WAL is open: for
 * the connection's life in WAL mode. */
static int wal_stamp(lite_conn *c, unsigned char out[48]) {
    if (!c->shm && !c->shm_tried) { /* set at open where the journal is not a WAL */
        c->shm_tried = 1;
        sqlite3_file *f = NULL;
        void volatile *p = NULL;
        if (sqlite3_file_control(c->h, "main", SQLITE_FCNTL_FILE_POINTER, &f) == SQLITE_OK && f &&
            f->pMethods && f->pMethods->iVersion >= 2 && f->pMethods->xShmMap &&
            f->pMethods->xShmMap(f, 0, 32768, 0, &p) == SQLITE_OK && p)
            c->shm = (volatile const unsigned char *)p;
        else
            c->shm_tried = 0; /* no WAL index yet: again at the next read */
    }
    if (!c->shm)
        return 0;
    /* words, loaded atomically: other connections write them as they run */
    volatile const uint32_t *w = (volatile const uint32_t *)c->shm;
    uint32_t first[12], second[12];
    for (int i = 0; i < 12; i++)
        first[i] = __atomic_load_n(&w[i], __ATOMIC_ACQUIRE);
    __atomic_thread_fence(__ATOMIC_SEQ_CST);
    for (int i = 0; i < 12; i++)
        second[i] = __atomic_load_n(&w[12 + i], __ATOMIC_ACQUIRE);
    memcpy(out, first, 48);
    return out[12] && memcmp(first, second, 48) == 0;
}

static int lite_begin_write(sl_sql *sc) {
    lite_conn *c = CONN(sc);
    c->deferred = 0;
    c->version_known = 0;
    return run_cached(c, &c->begin_write, "BEGIN IMMEDIATE");
}
/* BEGIN DEFERRED itself takes no snapshot: SQLite takes it at the first
 * read. When the WAL-index header is still the one this connection's last
 * snapshot was taken at, the BEGIN too waits for the first statement (see
 * materialize), and the data version is that snapshot's: a read answered
 * from what the connection kept (db.c's memo) runs no statement and takes
 * no lock. */
/* 1 when the WAL-index header reads now as ref did. */
static int wal_unchanged(lite_conn *c, const unsigned char ref[48]) {
    unsigned char now[48];
    return wal_stamp(c, now) && memcmp(now, ref, 48) == 0;
}
/* The read's BEGIN now, the header read just before it (lite_data_version
 * compares it with the header after the snapshot is taken). */
static int begin_now(lite_conn *c) {
    c->deferred = 0;
    c->version_known = 0;
    c->begin_stamped = wal_stamp(c, c->begin_stamp);
    return run_cached(c, &c->begin_read, "BEGIN DEFERRED");
}
static int lite_begin_read(sl_sql *sc) {
    lite_conn *c = CONN(sc);
    if (c->stamp_ok && sqlite3_get_autocommit(c->h) && wal_unchanged(c, c->stamp)) {
        c->deferred = 1;
        c->version = c->stamp_version;
        c->version_known = 1;
        c->begin_stamped = 0;
        c->own = 0;
        return SL_SQL_OK;
    }
    return begin_now(c);
}
/* The deferred read's BEGIN, before the first statement that reads: its
 * snapshot may be newer than the version handed out (a commit in between);
 * lite_data_version then gives the new one. */
static int materialize(lite_conn *c) {
    return c->deferred ? begin_now(c) : SL_SQL_OK;
}
static int lite_commit(sl_sql *sc) {
    lite_conn *c = CONN(sc);
    c->version_known = 0;
    if (c->deferred) {
        c->deferred = 0;
        return SL_SQL_OK; /* nothing ran */
    }
    return run_cached(c, &c->commit, "COMMIT");
}
static int lite_rollback(sl_sql *sc) {
    lite_conn *c = CONN(sc);
    c->version_known = 0;
    c->deferred = 0;
    if (sqlite3_get_autocommit(c->h))
        return SL_SQL_OK; /* nothing open */
    return run_cached(c, &c->rollback, "ROLLBACK");
}
static int lite_in_transaction(sl_sql *sc) {
    lite_conn *c = CONN(sc);
    return c->deferred || !sqlite3_get_autocommit(c->h);
}

/* A BEGIN DEFERRED takes no snapshot until the first read: the pragma is
 * that read (it opens the read transaction and keeps it, the transaction
 * being open). The file control then gives the pager's data version, which
 * SQLite moves whenever it finds the file changed by anyone else at the
 * start of a read transaction (when it drops its page cache) and at each
 * commit of this connection; PRAGMA data_version itself leaves out the
 * latter, so it is not the value used. */
static int lite_data_version(sl_sql *sc, uint64_t *out) {
    lite_conn *c = CONN(sc);
    if (c->version_known && (c->deferred || !sqlite3_get_autocommit(c->h))) {
        *out = c->version;
        return SL_SQL_OK;
    }
    if (sqlite3_get_autocommit(c->h))
        return own_error(c, SL_SQL_ERROR, "data version read outside a transaction");
    int rc = run_cached(c, &c->data_version, "PRAGMA data_version");
    if (rc != SL_SQL_OK)
        return rc;
    unsigned int v = 0;
    if (sqlite3_file_control(c->h, "main", SQLITE_FCNTL_DATA_VERSION, &v) != SQLITE_OK)
        return own_error(c, SL_SQL_ERROR, "cannot read the database's data version");
    *out = v;
    c->version = v;
    c->version_known = 1;
    /* the header the same before the BEGIN and now, with the snapshot
     * taken in between: the snapshot is of that header (a commit would have
     * changed it), so the next read that finds it unchanged may defer */
    if (c->begin_stamped && wal_unchanged(c, c->begin_stamp)) {
        memcpy(c->stamp, c->begin_stamp, 48);
        c->stamp_version = v;
        c->stamp_ok = 1;
    } else {
        c->stamp_ok = 0;
    }
    c->begin_stamped = 0;
    return SL_SQL_OK;
}

static int lite_prepare(sl_sql *sc, const char *sql, sl_sql_stmt **out) {
    lite_conn *c = CONN(sc);
    c->own = 0;
    *out = NULL;
    lite_stmt *s = calloc(1, sizeof *s);
    if (!s)
        return own_error(c, SL_SQL_NOMEM, "out of memory");
    int rc = sqlite3_prepare_v3(c->h, sql, -1, SQLITE_PREPARE_PERSISTENT, &s->st, NULL);
    if (rc != SQLITE_OK) {
        sqlite3_finalize(s->st);
        free(s);
        return code_of(rc);
    }
    if (!s->st) { /* only white space or comments */
        free(s);
        return own_error(c, SL_SQL_ERROR, "empty statement");
    }
    s->base.drv = &lite_driver;
    s->base.conn = sc;
    *out = &s->base;
    return SL_SQL_OK;
}

static void lite_finalize(sl_sql_stmt *ss) {
    sqlite3_finalize(STMT(ss)->st);
    free(ss);
}

static void lite_reset(sl_sql_stmt *ss) {
    sqlite3_reset(STMT(ss)->st);
    sqlite3_clear_bindings(STMT(ss)->st);
}

static int lite_param_count(sl_sql_stmt *ss) {
    return sqlite3_bind_parameter_count(STMT(ss)->st);
}
static int lite_param_index(sl_sql_stmt *ss, const char *name) {
    return sqlite3_bind_parameter_index(STMT(ss)->st, name);
}

/* A bind's code; clears the connection's own message. */
static int bound(sl_sql_stmt *ss, int rc) {
    CONN(ss->conn)->own = 0;
    return code_of(rc);
}

static int lite_bind_int64(sl_sql_stmt *ss, int i, int64_t v) {
    return bound(ss, sqlite3_bind_int64(STMT(ss)->st, i, (sqlite3_int64)v));
}
static int lite_bind_double(sl_sql_stmt *ss, int i, double v) {
    if (!isfinite(v))
        return own_error(CONN(ss->conn), SL_SQL_RANGE,
                         "parameter %d: a non-finite number cannot be stored (bind NULL)", i);
    return bound(ss, sqlite3_bind_double(STMT(ss)->st, i, v));
}
static int lite_bind_text(sl_sql_stmt *ss, int i, const char *s, size_t n) {
    if (!s)
        return bound(ss, sqlite3_bind_null(STMT(ss)->st, i));
    return bound(ss, sqlite3_bind_text64(STMT(ss)->st, i, s, (sqlite3_uint64)n, SQLITE_TRANSIENT,
                                         SQLITE_UTF8));
}
static int lite_bind_blob(sl_sql_stmt *ss, int i, const void *p, size_t n) {
    /* a zero-length blob, not NULL, when there are no bytes */
    return bound(
        ss, sqlite3_bind_blob64(STMT(ss)->st, i, p ? p : "", (sqlite3_uint64)n, SQLITE_TRANSIENT));
}
static int lite_bind_null(sl_sql_stmt *ss, int i) {
    return bound(ss, sqlite3_bind_null(STMT(ss)->st, i));
}

static int lite_step(sl_sql_stmt *ss) {
    int mrc = materialize(CONN(ss->conn));
    if (mrc != SL_SQL_OK)
        return mrc;
    CONN(ss->conn)->own = 0;
    int rc = sqlite3_step(STMT(ss)->st);
    return rc == SQLITE_ROW || rc == SQLITE_DONE ? rc : code_of(rc);
}

static int64_t lite_changes(sl_sql *sc) {
    return (int64_t)sqlite3_changes64(CONN(sc)->h);
}

static int lite_col_count(sl_sql_stmt *ss) {
    return sqlite3_column_count(STMT(ss)->st);
}
static int lite_col_type(sl_sql_stmt *ss, int i) {
    switch (sqlite3_column_type(STMT(ss)->st, i)) {
    case SQLITE_INTEGER:
        return SL_SQL_INTEGER;
    case SQLITE_FLOAT:
        return SL_SQL_FLOAT;
    case SQLITE_TEXT:
        return SL_SQL_TEXT;
    case SQLITE_BLOB:
        return SL_SQL_BLOB;
    default:
        return SL_SQL_NULL;
    }
}
static int64_t lite_col_int64(sl_sql_stmt *ss, int i) {
    return (int64_t)sqlite3_column_int64(STMT(ss)->st, i);
}
static double lite_col_double(sl_sql_stmt *ss, int i) {
    return sqlite3_column_double(STMT(ss)->st, i);
}
static const char *lite_col_text(sl_sql_stmt *ss, int i) {
    const unsigned char *s = sqlite3_column_text(STMT(ss)->st, i);
    return s ? (const char *)s : "";
}
static const void *lite_col_blob(sl_sql_stmt *ss, int i) {
    return sqlite3_column_blob(STMT(ss)->st, i);
}
static size_t lite_col_bytes(sl_sql_stmt *ss, int i) {
    return (size_t)sqlite3_column_bytes(STMT(ss)->st, i);
}

static int lite_blob_read(sl_sql *sc, const char *table, const char *column, int64_t id,
                          int64_t off, void *buf, size_t n) {
    lite_conn *c = CONN(sc);
    int mrc = materialize(c);
    if (mrc != SL_SQL_OK)
        return mrc;
    c->own = 0;
    sqlite3_blob *b = NULL;
    int rc = sqlite3_blob_open(c->h, "main", table, column, (sqlite3_int64)id, 0, &b);
    if (rc == SQLITE_OK) {
        int size = sqlite3_blob_bytes(b);
        if (off < 0 || n > (size_t)INT_MAX || off > size || (int64_t)n > size - off) {
            sqlite3_blob_close(b);
            return own_error(c, SL_SQL_RANGE, "bytes %lld..%lld are past the end (%d bytes)",
                             (long long)off, (long long)off + (long long)n, size);
        }
        rc = sqlite3_blob_read(b, buf, (int)n, (int)off);
    }
    if (b)
        sqlite3_blob_close(b);
    return code_of(rc);
}

/* The WAL hook replaces SQLite's automatic checkpoint (itself a WAL hook):
 * the commit returns without copying the WAL into the database file. */
static int wal_ready(void *arg, sqlite3 *h, const char *db, int frames) {
    (void)h, (void)db;
    lite_conn *c = arg;
    if (frames >= 1000 && c->wal_ready)
        c->wal_ready(c->wal_arg);
    return SQLITE_OK;
}

static int lite_wal_defer(sl_sql *sc, void (*ready)(void *arg), void *arg) {
    lite_conn *c = CONN(sc);
    c->wal_ready = ready;
    c->wal_arg = arg;
    if (!ready) /* back to SQLite's automatic checkpoint */
        return code_of(sqlite3_wal_autocheckpoint(c->h, 1000));
    sqlite3_wal_hook(c->h, wal_ready, c);
    return SL_SQL_OK;
}

static int lite_wal_checkpoint(sl_sql *sc) {
    lite_conn *c = CONN(sc);
    c->own = 0;
    return code_of(sqlite3_wal_checkpoint_v2(c->h, NULL, SQLITE_CHECKPOINT_PASSIVE, NULL, NULL));
}

static int lite_backup_file(sl_sql *sc, const char *dest) {
    lite_conn *c = CONN(sc);
    c->own = 0;
    sqlite3 *to = NULL;
    int rc = sqlite3_open_v2(dest, &to, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, NULL);
    if (rc != SQLITE_OK) {
        own_error(c, SL_SQL_ERROR, "cannot open backup file %s: %s", dest,
                  to ? sqlite3_errmsg(to) : sqlite3_errstr(rc));
        sqlite3_close(to);
        return SL_SQL_ERROR;
    }
    sqlite3_backup *b = sqlite3_backup_init(to, "main", c->h, "main");
    if (!b) {
        own_error(c, SL_SQL_ERROR, "cannot start the backup to %s: %s", dest, sqlite3_errmsg(to));
        sqlite3_close(to);
        return SL_SQL_ERROR;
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
    int ret = SL_SQL_OK;
    if (rc != SQLITE_DONE || frc != SQLITE_OK)
        ret = own_error(c, SL_SQL_ERROR, "backup to %s failed: %s", dest, sqlite3_errmsg(to));
    if (sqlite3_close(to) != SQLITE_OK && ret == SL_SQL_OK)
        ret = own_error(c, SL_SQL_ERROR, "closing the backup %s failed", dest);
    return ret;
}

static const struct sl_sql_driver lite_driver = {
    .engine = SL_SQL_SQLITE,
    .name = "sqlite",
    .close = lite_close,
    .errmsg = lite_errmsg,
    .errcode = lite_errcode,
    .exec = lite_exec,
    .begin_write = lite_begin_write,
    .begin_read = lite_begin_read,
    .commit = lite_commit,
    .rollback = lite_rollback,
    .in_transaction = lite_in_transaction,
    .data_version = lite_data_version,
    .prepare = lite_prepare,
    .finalize = lite_finalize,
    .reset = lite_reset,
    .param_count = lite_param_count,
    .param_index = lite_param_index,
    .bind_int64 = lite_bind_int64,
    .bind_double = lite_bind_double,
    .bind_text = lite_bind_text,
    .bind_blob = lite_bind_blob,
    .bind_null = lite_bind_null,
    .step = lite_step,
    .changes = lite_changes,
    .col_count = lite_col_count,
    .col_type = lite_col_type,
    .col_int64 = lite_col_int64,
    .col_double = lite_col_double,
    .col_text = lite_col_text,
    .col_blob = lite_col_blob,
    .col_bytes = lite_col_bytes,
    .blob_read = lite_blob_read,
    .backup_file = lite_backup_file,
    .wal_defer = lite_wal_defer,
    .wal_checkpoint = lite_wal_checkpoint,
};

/* Process-wide SQLite settings, before its first use: no allocation
 * statistics (they take a global mutex on every malloc, which the server's
 * threads then queue on). */
static void configure_sqlite(void) {
    (void)sqlite3_config(SQLITE_CONFIG_MEMSTATUS, 0);
}

int sl_sql_sqlite_open(sl_sql **out, const char *path, sl_error *err) {
    static pthread_once_t once = PTHREAD_ONCE_INIT;
    pthread_once(&once, configure_sqlite);
    *out = NULL;
    lite_conn *c = calloc(1, sizeof *c);
    if (!c)
        return sl_error_set(err, SL_ENOMEM, "", "out of memory");
    c->base.drv = &lite_driver;
    int rc = sqlite3_open_v2(
        path, &c->h, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX, NULL);
    if (rc != SQLITE_OK) {
        sl_error_set(err, SL_EIO, "db", "cannot open database %s: %s", path,
                     c->h ? sqlite3_errmsg(c->h) : sqlite3_errstr(rc));
        lite_close(&c->base);
        return SL_EIO;
    }
    sqlite3_extended_result_codes(c->h, 1);
    if ((rc = sqlite3_busy_timeout(c->h, 5000)) != SQLITE_OK) {
        sl_error_set(err, SL_EIO, "db", "setting the busy timeout of %s: %s", path,
                     sqlite3_errmsg(c->h));
        lite_close(&c->base);
        return SL_EIO;
    }
    char *msg = NULL;
    rc = sqlite3_exec(c->h,
                      "PRAGMA foreign_keys = ON; PRAGMA journal_mode = WAL;"
                      "PRAGMA synchronous = NORMAL; PRAGMA temp_store = MEMORY;",
                      NULL, NULL, &msg);
    if (rc != SQLITE_OK) {
        int busy = code_of(rc) == SL_SQL_BUSY;
        sl_error_set(err, busy ? SL_DB_EBUSY : SL_EIO, "", "setting pragmas: %s",
                     msg ? msg : sqlite3_errstr(rc));
        sqlite3_free(msg);
        lite_close(&c->base);
        return busy ? SL_DB_EBUSY : SL_EIO;
    }
    /* WAL refused (an in-memory database): no WAL index to read */
    sqlite3_stmt *jm = NULL;
    c->shm_tried = 1;
    if (sqlite3_prepare_v2(c->h, "PRAGMA journal_mode", -1, &jm, NULL) == SQLITE_OK &&
        sqlite3_step(jm) == SQLITE_ROW) {
        const unsigned char *mode = sqlite3_column_text(jm, 0);
        c->shm_tried = !(mode && strcmp((const char *)mode, "wal") == 0);
    }
    sqlite3_finalize(jm);
    *out = &c->base;
    return SL_OK;
}
