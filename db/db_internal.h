/* db_internal.h: what the db/ files share: the connection struct, the
 * prepared-statement cache and small binding / column helpers. Not installed. */
#ifndef SL_DB_INTERNAL_H
#define SL_DB_INTERNAL_H

#include <sqlite3.h>
#include <stdint.h>

#include "sl_db.h"

#define STMT_CACHE 128
#define DYN_CACHE 64

struct sl_db {
    sqlite3 *h;
    const char *path;
    /* cache of prepared statements keyed by the address of their SQL text
     * (static strings); owned, finalized by sl_db_close */
    const char *sql[STMT_CACHE];
    sqlite3_stmt *stmt[STMT_CACHE];
    int in_tx;
    /* statements assembled from constant SQL fragments (filters present),
     * keyed by what was assembled; replaced round-robin when full */
    uint32_t dyn_key[DYN_CACHE];
    sqlite3_stmt *dyn_stmt[DYN_CACHE];
    int dyn_next;
};

/* The cached statement for sql (a string with static storage), reset and
 * unbound, or NULL with err filled. */
sqlite3_stmt *sl_db_stmt(sl_db *db, const char *sql, sl_error *err);
/* The cached statement for key (> 0), prepared from the text build()
 * writes into buf (at most n bytes) when it is not cached yet. The text
 * must be made only of constant fragments: values are bound. */
sqlite3_stmt *sl_db_stmt_dyn(sl_db *db, uint32_t key,
                             void (*build)(char *buf, size_t n, uint32_t key), sl_error *err);

/* Bind by name (":subject"): skipped (SQLITE_OK) when the statement has no
 * such parameter. */
int sl_db_bind_named_int64(sqlite3_stmt *st, const char *name, int64_t v);
int sl_db_bind_named_text(sqlite3_stmt *st, const char *name, const char *s);

/* Reset a statement after use (keeps it cached). */
void sl_db_done(sqlite3_stmt *st);

/* Map a SQLite result code to our codes, fill err with what and the SQLite
 * message. Constraint violations become SL_DB_ECONFLICT. */
int sl_db_fail(sl_db *db, int rc, const char *what, sl_error *err);

/* Bind helpers: 1-based index; NULL string -> "", NaN -> NULL. Return the
 * SQLite code. */
int sl_db_bind_text(sqlite3_stmt *st, int i, const char *s);
int sl_db_bind_text_or_null(sqlite3_stmt *st, int i, const char *s);
int sl_db_bind_real(sqlite3_stmt *st, int i, double v);
int sl_db_bind_id(sqlite3_stmt *st, int i, int64_t v); /* 0 -> NULL */

/* Column helpers: NULL -> "" / NaN. */
const char *sl_db_col_text(sqlite3_stmt *st, int i);
double sl_db_col_real(sqlite3_stmt *st, int i);

/* Run a statement expected to return no rows (SQLITE_DONE). */
int sl_db_exec_stmt(sl_db *db, sqlite3_stmt *st, const char *what, sl_error *err);

/* Migrations (migrations.c). */
int sl_db_migrate(sl_db *db, sl_error *err);

/* Accumulate bind results: the first failing code is kept. */
#define SL_BIND(rc, expr)                                                                          \
    do {                                                                                           \
        if ((rc) == SQLITE_OK)                                                                     \
            (rc) = (expr);                                                                         \
    } while (0)

/* After a chain of SL_BIND: on failure release st and return the error. */
#define SL_BIND_CHECK(rc, st, db, err)                                                             \
    do {                                                                                           \
        if ((rc) != SQLITE_OK) {                                                                   \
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
int sl_db_count(sl_db *db, sqlite3_stmt *st, int64_t *out, const char *what, sl_error *err);

/* Start a transaction unless one is open; *started tells tx_end whether to
 * commit (ret == 0) or roll back. */
int sl_db_tx_begin(sl_db *db, int *started, sl_error *err);
int sl_db_tx_end(sl_db *db, int started, int ret, sl_error *err);

/* SL_OK if trial_id has no file called name, else SL_DB_ECONFLICT (field
 * "name") or the SQLite failure (files.c). */
int sl_db_file_name_free(sl_db *db, int64_t trial_id, const char *name, sl_error *err);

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
