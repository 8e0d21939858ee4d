/* sql.h: the statement interface the db/ files speak, with one back end per
 * engine: SQLite (sql_sqlite.c, the embedded default) and PostgreSQL
 * (sql_pg.c, libpq). Internal to db/: nothing outside db/ includes it.
 *
 * The model is SQLite's own (prepare, bind, step, column, reset), so the
 * entity files read the same whatever the engine. The rules that keep one
 * SQL text valid on both engines:
 *
 *  - placeholders are "?" (numbered in order) or ":name" (the same name may
 *    appear several times; all uses share one value). The PostgreSQL back end
 *    rewrites them to $1, $2 ... outside quoted literals and comments.
 *  - new ids come from "INSERT ... RETURNING id" read with sl_sql_col_int64,
 *    never from a last-insert-rowid call.
 *  - timestamps are bound from C (sl_sql_now_iso), not computed in SQL.
 *  - integers are 64-bit on both (the PostgreSQL schema uses BIGINT),
 *    doubles are DOUBLE PRECISION, blobs are BYTEA; booleans are integers
 *    0/1 and are compared explicitly ("excluded = 0", never "WHERE excluded").
 *  - upserts are "ON CONFLICT (...) DO NOTHING / DO UPDATE SET x = excluded.x".
 *  - the few statements that cannot be shared are chosen with
 *    sl_sql_engine() (aggregates to JSON or strings, FOR UPDATE SKIP LOCKED).
 *
 * Result codes are the SQLite primary codes, so code written against SQLite's
 * (rc == SQLITE_ROW) reads the same with SL_SQL_ROW; the PostgreSQL back end
 * maps SQLSTATEs onto them (class 23 -> CONSTRAINT, 40001/40P01/55P03 -> BUSY).
 *
 * Every function that can fail returns one of these codes; the connection's
 * last error message is sl_sql_errmsg(). Statements belong to the
 * connection that prepared them and are used by one thread at a time, like
 * the connection itself.
 */
#ifndef SL_SQL_H
#define SL_SQL_H

#include <stddef.h>
#include <stdint.h>

#include "strikelab/error.h"

enum sl_sql_code {
    SL_SQL_OK = 0,
    SL_SQL_ERROR = 1,       /* any other failure (syntax, connection lost ...) */
    SL_SQL_BUSY = 5,        /* lock or serialization conflict: retry later */
    SL_SQL_NOMEM = 7,
    SL_SQL_IOERR = 10,      /* the storage failed (SQLite SQLITE_IOERR, PostgreSQL class 58) */
    SL_SQL_FULL = 13,       /* the storage is full (SQLITE_FULL, SQLSTATE 53100) */
    SL_SQL_CONSTRAINT = 19, /* unique, foreign key, check or not-null violation */
    SL_SQL_RANGE = 25,      /* bind or column index out of range */
    SL_SQL_ROW = 100,       /* sl_sql_step has a row ready */
    SL_SQL_DONE = 101       /* sl_sql_step finished */
};

enum sl_sql_engine { SL_SQL_SQLITE = 1, SL_SQL_POSTGRES = 2 };

enum sl_sql_type { SL_SQL_INTEGER = 1, SL_SQL_FLOAT = 2, SL_SQL_TEXT = 3, SL_SQL_BLOB = 4,
                   SL_SQL_NULL = 5 };

typedef struct sl_sql sl_sql;           /* one connection */
typedef struct sl_sql_stmt sl_sql_stmt; /* one prepared statement */

/* Open a connection. target is a libpq URL ("postgresql://..." or
 * "postgres://..."), "sqlite:PATH", or a plain file path (SQLite). A
 * PostgreSQL password comes from PGPASSWORD or ~/.pgpass, never from the
 * command line. The SQLite back end sets WAL, foreign keys and a busy
 * timeout. On failure *out is NULL and err says why. */
int sl_sql_open(sl_sql **out, const char *target, sl_error *err);
void sl_sql_close(sl_sql *c); /* finalizes nothing: close statements first; accepts NULL */

/* Which engine a target names, without opening it (0 when it names none). */
int sl_sql_target_engine(const char *target);
int sl_sql_engine(const sl_sql *c);

/* The last error message of the connection (never NULL). */
const char *sl_sql_errmsg(sl_sql *c);
/* The SQLSTATE (PostgreSQL) or extended code (SQLite) of the last error, as
 * text, for messages and tests ("23505", "2067"); "" if none. */
const char *sl_sql_errcode(sl_sql *c);

/* Run one or more statements without parameters or rows (DDL, BEGIN). */
int sl_sql_exec(sl_sql *c, const char *sql);

/* Transactions. begin_write takes the database's single writer lock for the
 * whole transaction (SQLite BEGIN IMMEDIATE; PostgreSQL BEGIN and a
 * transaction-level advisory lock), so read-then-write logic is serialized
 * as on SQLite. begin_read opens one consistent read snapshot (SQLite
 * BEGIN; PostgreSQL REPEATABLE READ, READ ONLY, whose BEGIN is sent with
 * the transaction's first statement: PostgreSQL takes the snapshot at the
 * first statement either way; a read's rollback is not waited for). */
int sl_sql_begin_write(sl_sql *c);
int sl_sql_begin_read(sl_sql *c);
int sl_sql_commit(sl_sql *c);
int sl_sql_rollback(sl_sql *c);
int sl_sql_in_transaction(sl_sql *c); /* 1 inside BEGIN..COMMIT */
/* Inside an open transaction (begin_read): the read snapshot established
 * now if it is not yet, and *out its data version, a number that differs
 * from one snapshot to the next whenever anything was committed to the
 * database in between, by this connection, another connection or another
 * process (SQLite: SQLITE_FCNTL_DATA_VERSION). SL_SQL_ERROR on an engine
 * without one (PostgreSQL). */
int sl_sql_data_version(sl_sql *c, uint64_t *out);

/* Statements. */
int sl_sql_prepare(sl_sql *c, const char *sql, sl_sql_stmt **out);
void sl_sql_finalize(sl_sql_stmt *st); /* accepts NULL */
/* Ready to run again; bindings are cleared. */
void sl_sql_reset(sl_sql_stmt *st);
int sl_sql_param_count(sl_sql_stmt *st);
/* 1-based index of a ":name" parameter (name with its colon), 0 if absent. */
int sl_sql_param_index(sl_sql_stmt *st, const char *name);

/* Bind a value to the 1-based parameter i. Text and blobs are copied. */
int sl_sql_bind_int64(sl_sql_stmt *st, int i, int64_t v);
int sl_sql_bind_double(sl_sql_stmt *st, int i, double v); /* NaN/inf are refused: bind NULL */
int sl_sql_bind_text(sl_sql_stmt *st, int i, const char *s, size_t n); /* n == (size_t)-1: strlen */
int sl_sql_bind_blob(sl_sql_stmt *st, int i, const void *p, size_t n);
int sl_sql_bind_null(sl_sql_stmt *st, int i);

/* Send st (bound) to be run without waiting for its rows. On PostgreSQL
 * the statements sent before any of them is stepped travel together, with
 * a read transaction's BEGIN, in one round trip (libpq's pipeline mode);
 * their rows are read by sl_sql_step as usual, in any order, and each
 * stands as if it had run at the first step (an error of one makes those
 * sent after it fail too, as in a transaction). A sent statement is
 * stepped or reset before it is bound again. SQLite: nothing, the step
 * runs it. */
int sl_sql_send(sl_sql_stmt *st);
/* Run: SL_SQL_ROW while rows come, then SL_SQL_DONE, or an error code. */
int sl_sql_step(sl_sql_stmt *st);
/* Rows inserted, updated or deleted by the last completed statement. */
int64_t sl_sql_changes(sl_sql *c);

/* Columns of the current row, 0-based. NULL reads as 0, 0.0, "" / NULL
 * blob; sl_sql_col_type tells NULL apart. Text and blob pointers stay valid
 * until the next step, reset or finalize of st. */
int sl_sql_col_count(sl_sql_stmt *st);
int sl_sql_col_type(sl_sql_stmt *st, int i);
int64_t sl_sql_col_int64(sl_sql_stmt *st, int i);
double sl_sql_col_double(sl_sql_stmt *st, int i);
const char *sl_sql_col_text(sl_sql_stmt *st, int i);
const void *sl_sql_col_blob(sl_sql_stmt *st, int i);
size_t sl_sql_col_bytes(sl_sql_stmt *st, int i);

/* Read n bytes at offset off of the blob in table.column of row id (the
 * integer primary key "id"), without loading the whole value: SQLite's
 * incremental blob I/O, PostgreSQL substr() on the bytea. Fails with
 * SL_SQL_RANGE past the end. */
int sl_sql_blob_read(sl_sql *c, const char *table, const char *column, int64_t id, int64_t off,
                     void *buf, size_t n);

/* Copy the whole database to the file dest as one consistent snapshot
 * (SQLite online backup). PostgreSQL: SL_SQL_ERROR with a message naming
 * pg_dump, the engine's own tool. */
int sl_sql_backup_file(sl_sql *c, const char *dest);

/* SQLite's WAL checkpoints off the connection's commits: no automatic
 * checkpoint on c; after each commit that leaves the WAL at frames >= 1000
 * (SQLite's own automatic threshold), ready(arg) is called (it must only
 * signal, e.g. a condition variable). sl_sql_wal_checkpoint runs a PASSIVE
 * checkpoint on another connection (what the automatic one did inside the
 * commit). ready NULL: SQLite's automatic checkpoint again. PostgreSQL:
 * nothing to do, SL_SQL_OK. */
int sl_sql_wal_defer(sl_sql *c, void (*ready)(void *arg), void *arg);
int sl_sql_wal_checkpoint(sl_sql *c);

/* The current UTC time as "YYYY-MM-DDTHH:MM:SS.mmmZ" (the format every
 * stored timestamp has), for binding. buf holds at least 25 bytes. */
void sl_sql_now_iso(char *buf, size_t n);

#endif
