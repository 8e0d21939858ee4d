/* db_internal.h: what the db/ files share: the connection struct, the
 * prepared-statement cache and small binding / column helpers, all on the
 * engine-independent statement interface of sql.h. Not installed. */
#ifndef SL_DB_INTERNAL_H
#define SL_DB_INTERNAL_H

#include <stdint.h>

#include "sl_db.h"
#include "sql.h"

#define STMT_CACHE 128
#define DYN_CACHE 64
/* sl_db_memo_*: slots a connection, the largest value kept and the most
 * bytes a connection keeps (then it starts over) */
#define MEMO_SLOTS 64
#define MEMO_MAX_VALUE (64u * 1024u)
#define MEMO_MAX_BYTES (1024u * 1024u)

typedef struct {
    uint64_t hash;
    size_t klen, vlen;
    char *data; /* the key, then the value; NULL: free slot */
} sl_db_memo_entry;

/* The version the PostgreSQL baseline schema (schema_pg.c) stands for: a
 * fresh PostgreSQL database runs sl_db_pg_baseline, then the PostgreSQL
 * text of every later migration. */
#define SL_DB_PG_BASELINE_VERSION 9
extern const char sl_db_pg_baseline[];

/* Largest file or upload part stored (SQLite's default SQLITE_MAX_LENGTH;
 * PostgreSQL's bytea holds at most 1 GB). */
#define SL_DB_MAX_BLOB 1000000000u

/* A LIMIT that takes every row (SQLite's LIMIT -1 is an error on
 * PostgreSQL). */
#define SL_DB_NO_LIMIT INT64_MAX

/* One of two SQL texts (static strings) by the connection's engine, for the
 * few statements that cannot be shared (sql.h). */
#define SL_DB_BY_ENGINE(db, sqlite_text, pg_text)                                                  \
    (sl_sql_engine((db)->h) == SL_SQL_POSTGRES ? (pg_text) : (sqlite_text))

/* SQLite primary codes beyond sql.h's that the SQLite back end passes up. */
#define SL_SQL_CORRUPT 11
#define SL_SQL_TOOBIG 18
#define SL_SQL_NOTADB 26

struct sl_db {
    sl_sql *h;
    const char *path;
    /* cache of prepared statements keyed by the address of their SQL text
     * (static strings); owned, finalized by sl_db_close */
    const char *sql[STMT_CACHE];
    sl_sql_stmt *stmt[STMT_CACHE];
    int in_tx;
    int held; /* sl_db_read_hold's snapshot is open: the next write ends it first */
    /* held with a data version (SQLite): the snapshot's, read in it */
    int has_version;
    uint64_t version;
    /* sl_db_memo_*: values read in a snapshot of data version memo_version */
    sl_db_memo_entry memo[MEMO_SLOTS];
    uint64_t memo_version;
    size_t memo_bytes;
    /* statements assembled from constant SQL fragments (filters present),
     * keyed by what was assembled; replaced round-robin when full */
    uint32_t dyn_key[DYN_CACHE];
    sl_sql_stmt *dyn_stmt[DYN_CACHE];
    int dyn_next;
    /* the keys of the statements returned last: the two before the one
     * asked for are never the ones replaced, since a caller may hold them
     * while it takes a third (a PostgreSQL listing sends its count,
     * indicators and page before it reads any) */
    uint32_t dyn_last[3];
};

/* The cached statement for sql (a string with static storage), reset and
 * unbound, or NULL with err filled. */
sl_sql_stmt *sl_db_stmt(sl_db *db, const char *sql, sl_error *err);
/* The cached statement for key (> 0), prepared from the text build()
 * writes into buf (at most n bytes) when it is not cached yet. The text
 * must be made only of constant fragments: values are bound. */
sl_sql_stmt *sl_db_stmt_dyn(sl_db *db, uint32_t key,
                            void (*build)(char *buf, size_t n, uint32_t key), sl_error *err);

/* Bind by name (":subject"): skipped (SL_SQL_OK) when the statement has no
 * such parameter. */
int sl_db_bind_named_int64(sl_sql_stmt *st, const char *name, int64_t v);
int sl_db_bind_named_text(sl_sql_stmt *st, const char *name, const char *s);

/* Reset a statement after use (keeps it cached). */
void sl_db_done(sl_sql_stmt *st);

/* Map an sql.h result code to our codes, fill err with what and the
 * engine's message. Constraint violations become SL_DB_ECONFLICT. */
int sl_db_fail(sl_db *db, int rc, const char *what, sl_error *err);

/* Bind helpers: 1-based index; NULL string -> "", NaN -> NULL. Return the
 * sql.h code. */
int sl_db_bind_text(sl_sql_stmt *st, int i, const char *s);
int sl_db_bind_text_or_null(sl_sql_stmt *st, int i, const char *s);
int sl_db_bind_real(sl_sql_stmt *st, int i, double v);
int sl_db_bind_id(sl_sql_stmt *st, int i, int64_t v); /* 0 -> NULL */
/* The current time (sl_sql_now_iso) for a timestamp column. */
int sl_db_bind_now(sl_sql_stmt *st, int i);
/* The time offset_s seconds from now in the format of sl_sql_now_iso, for
 * comparisons with stored timestamps (text order is time order). */
void sl_db_time_iso(char *buf, size_t n, double offset_s); /* to the millisecond */

/* Column helpers: NULL -> "" / NaN. */
const char *sl_db_col_text(sl_sql_stmt *st, int i);
double sl_db_col_real(sl_sql_stmt *st, int i);
int sl_db_col_int(sl_sql_stmt *st, int i);

/* Run a statement expected to return no rows (SL_SQL_DONE). */
int sl_db_exec_stmt(sl_db *db, sl_sql_stmt *st, const char *what, sl_error *err);
/* Run an "INSERT ... RETURNING id": *id (may be NULL) gets the new id. */
int sl_db_insert_id(sl_db *db, sl_sql_stmt *st, int64_t *id, const char *what, sl_error *err);

/* Migrations (migrations.c). */
int sl_db_migrate(sl_db *db, sl_error *err);

/* Accumulate bind results: the first failing code is kept. */
#define SL_BIND(rc, expr)                                                                          \
    do {                                                                                           \
        if ((rc) == SL_SQL_OK)                                                                     \
            (rc) = (expr);                                                                         \
    } while (0)

/* After a chain of SL_BIND: on failure release st and return the error. */
#define SL_BIND_CHECK(rc, st, db, err)                                                             \
    do {                                                                                           \
        if ((rc) != SL_SQL_OK) {                                                                   \
            sl_db_done(st);                                                                        \
            return sl_db_fail((db), (rc), "binding", (err));                                       \
        }                                                                                          \
    } while (0)

/* Return the error of a failed sl_db_stmt. */
#define SL_STMT_OR_RETURN(st, db, sql, err)                                                        \
    do {                                                                                           \
        if (!((st) = sl_db_stmt((db), (sql), (err))))                                              \
            return (err) ? (err)->code : SL_EIO;                                                   \
    } while (0)

/* Step a query whose single row holds one integer (count(*)). */
int sl_db_count(sl_db *db, sl_sql_stmt *st, int64_t *out, const char *what, sl_error *err);

/* Start a transaction unless one is open; *started tells tx_end whether to
 * commit (ret == 0) or roll back. */
int sl_db_tx_begin(sl_db *db, int *started, sl_error *err);
int sl_db_tx_end(sl_db *db, int started, int ret, sl_error *err);

/* One read snapshot around several queries (a count and the page it
 * describes): they agree with each other, and the WAL read lock is taken
 * once instead of once per statement. Nested inside an open transaction it
 * does nothing. read_end passes ret through. */
int sl_db_read_begin(sl_db *db, int *started, sl_error *err);
int sl_db_read_end(sl_db *db, int started, int ret);
/* return call (an expression giving an SL_ code) run inside one snapshot */
#define SL_DB_RETURN_IN_SNAPSHOT(db, err, call)                                                    \
    do {                                                                                           \
        int started_, ret_ = sl_db_read_begin((db), &started_, (err));                             \
        if (ret_ != SL_OK)                                                                         \
            return ret_;                                                                           \
        return sl_db_read_end((db), started_, (call));                                             \
    } while (0)
#endif
