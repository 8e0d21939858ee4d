/* sql.c: sl_sql_* of sql.h, dispatched to the connection's back end
 * (sql_driver.h), and the engine-independent helpers (which engine a
 * target names, the timestamp format). */
#define _POSIX_C_SOURCE 200809L
#include "sql.h"

#include <stdio.h>
#include <string.h>
#include <time.h>

#include "sql_driver.h"

int sl_sql_target_engine(const char *target) {
    if (!target || !*target)
        return 0;
    if (strncmp(target, "postgresql://", 13) == 0 || strncmp(target, "postgres://", 11) == 0)
        return SL_SQL_POSTGRES;
    return SL_SQL_SQLITE; /* "sqlite:PATH" or a path */
}

int sl_sql_open(sl_sql **out, const char *target, sl_error *err) {
    *out = NULL;
    switch (sl_sql_target_engine(target)) {
    case SL_SQL_POSTGRES:
#ifdef SL_HAVE_LIBPQ
        return sl_sql_pg_open(out, target, err);
#else
        return sl_error_set(err, SL_EINVAL, "db",
                            "this strikelab was built without PostgreSQL support: install "
                            "libpq-dev (Debian) and rebuild, or use a SQLite path");
#endif
    case SL_SQL_SQLITE:
        return sl_sql_sqlite_open(out, strncmp(target, "sqlite:", 7) == 0 ? target + 7 : target,
                                  err);
    default:
        return sl_error_set(err, SL_EINVAL, "db", "no database given (a path or a URL)");
    }
}

void sl_sql_close(sl_sql *c) {
    if (c)
        c->drv->close(c);
}
int sl_sql_engine(const sl_sql *c) { return c->drv->engine; }
const char *sl_sql_errmsg(sl_sql *c) { return c->drv->errmsg(c); }
const char *sl_sql_errcode(sl_sql *c) { return c->drv->errcode(c); }
int sl_sql_exec(sl_sql *c, const char *sql) { return c->drv->exec(c, sql); }
int sl_sql_begin_write(sl_sql *c) { return c->drv->begin_write(c); }
int sl_sql_begin_read(sl_sql *c) { return c->drv->begin_read(c); }
int sl_sql_commit(sl_sql *c) { return c->drv->commit(c); }
int sl_sql_rollback(sl_sql *c) { return c->drv->rollback(c); }
int sl_sql_in_transaction(sl_sql *c) { return c->drv->in_transaction(c); }
int sl_sql_data_version(sl_sql *c, uint64_t *out) {
    *out = 0;
    return c->drv->data_version ? c->drv->data_version(c, out) : SL_SQL_ERROR;
}
int sl_sql_prepare(sl_sql *c, const char *sql, sl_sql_stmt **out) {
    return c->drv->prepare(c, sql, out);
}
void sl_sql_finalize(sl_sql_stmt *st) {
    if (st)
        st->drv->finalize(st);
}
void sl_sql_reset(sl_sql_stmt *st) { st->drv->reset(st); }
int sl_sql_param_count(sl_sql_stmt *st) { return st->drv->param_count(st); }
int sl_sql_param_index(sl_sql_stmt *st, const char *name) {
    return st->drv->param_index(st, name);
}
int sl_sql_bind_int64(sl_sql_stmt *st, int i, int64_t v) { return st->drv->bind_int64(st, i, v); }
int sl_sql_bind_double(sl_sql_stmt *st, int i, double v) {
    return st->drv->bind_double(st, i, v);
}
int sl_sql_bind_text(sl_sql_stmt *st, int i, const char *s, size_t n) {
    return st->drv->bind_text(st, i, s, n == (size_t)-1 && s ? strlen(s) : n);
}
int sl_sql_bind_blob(sl_sql_stmt *st, int i, const void *p, size_t n) {
    return st->drv->bind_blob(st, i, p, n);
}
int sl_sql_bind_null(sl_sql_stmt *st, int i) { return st->drv->bind_null(st, i); }
int sl_sql_send(sl_sql_stmt *st) { return st->drv->send ? st->drv->send(st) : SL_SQL_OK; }
int sl_sql_step(sl_sql_stmt *st) { return st->drv->step(st); }
int64_t sl_sql_changes(sl_sql *c) { return c->drv->changes(c); }
int sl_sql_col_count(sl_sql_stmt *st) { return st->drv->col_count(st); }
int sl_sql_col_type(sl_sql_stmt *st, int i) { return st->drv->col_type(st, i); }
int64_t sl_sql_col_int64(sl_sql_stmt *st, int i) { return st->drv->col_int64(st, i); }
double sl_sql_col_double(sl_sql_stmt *st, int i) { return st->drv->col_double(st, i); }
const char *sl_sql_col_text(sl_sql_stmt *st, int i) { return st->drv->col_text(st, i); }
const void *sl_sql_col_blob(sl_sql_stmt *st, int i) { return st->drv->col_blob(st, i); }
size_t sl_sql_col_bytes(sl_sql_stmt *st, int i) { return st->drv->col_bytes(st, i); }
int sl_sql_blob_read(sl_sql *c, const char *table, const char *column, int64_t id, int64_t off,
                     void *buf, size_t n) {
    return c->drv->blob_read(c, table, column, id, off, buf, n);
}
int sl_sql_backup_file(sl_sql *c, const char *dest) { return c->drv->backup_file(c, dest); }
int sl_sql_wal_defer(sl_sql *c, void (*ready)(void *arg), void *arg) {
    return c->drv->wal_defer ? c->drv->wal_defer(c, ready, arg) : SL_SQL_OK;
}
int sl_sql_wal_checkpoint(sl_sql *c) {
    return c->drv->wal_checkpoint ? c->drv->wal_checkpoint(c) : SL_SQL_OK;
}

void sl_sql_now_iso(char *buf, size_t n) {
    struct timespec ts;
    struct tm tm;
    clock_gettime(CLOCK_REALTIME, &ts);
    gmtime_r(&ts.tv_sec, &tm);
    char day[24];
    strftime(day, sizeof day, "%Y-%m-%dT%H:%M:%S", &tm);
    snprintf(buf, n, "%s.%03ldZ", day, ts.tv_nsec / 1000000L);
}
