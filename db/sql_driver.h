/* sql_driver.h: what a database back end provides to sql.c, which
 * dispatches the sl_sql_* calls of sql.h. Each back end (sql_sqlite.c,
 * sql_pg.c) embeds struct sl_sql / struct sl_sql_stmt as the first member of
 * its own connection and statement structs and fills one sl_sql_driver.
 * Internal to db/. */
#ifndef SL_SQL_DRIVER_H
#define SL_SQL_DRIVER_H

#include "sql.h"

struct sl_sql_driver;

struct sl_sql {
    const struct sl_sql_driver *drv;
};

struct sl_sql_stmt {
    const struct sl_sql_driver *drv;
    sl_sql *conn;
};

struct sl_sql_driver {
    int engine; /* enum sl_sql_engine */
    const char *name;
    void (*close)(sl_sql *c);
    const char *(*errmsg)(sl_sql *c);
    const char *(*errcode)(sl_sql *c);
    int (*exec)(sl_sql *c, const char *sql);
    int (*begin_write)(sl_sql *c);
    int (*begin_read)(sl_sql *c);
    int (*commit)(sl_sql *c);
    int (*rollback)(sl_sql *c);
    int (*in_transaction)(sl_sql *c);
    int (*prepare)(sl_sql *c, const char *sql, sl_sql_stmt **out);
    void (*finalize)(sl_sql_stmt *st);
    void (*reset)(sl_sql_stmt *st);
    int (*param_count)(sl_sql_stmt *st);
    int (*param_index)(sl_sql_stmt *st, const char *name);
    int (*bind_int64)(sl_sql_stmt *st, int i, int64_t v);
    int (*bind_double)(sl_sql_stmt *st, int i, double v);
    int (*bind_text)(sl_sql_stmt *st, int i, const char *s, size_t n);
    int (*bind_blob)(sl_sql_stmt *st, int i, const void *p, size_t n);
    int (*bind_null)(sl_sql_stmt *st, int i);
    /* NULL where statements only run at their first step (SQLite) */
    int (*send)(sl_sql_stmt *st);
    int (*step)(sl_sql_stmt *st);
    int64_t (*changes)(sl_sql *c);
    int (*col_count)(sl_sql_stmt *st);
    int (*col_type)(sl_sql_stmt *st, int i);
    int64_t (*col_int64)(sl_sql_stmt *st, int i);
    double (*col_double)(sl_sql_stmt *st, int i);
    const char *(*col_text)(sl_sql_stmt *st, int i);
    const void *(*col_blob)(sl_sql_stmt *st, int i);
    size_t (*col_bytes)(sl_sql_stmt *st, int i);
    int (*blob_read)(sl_sql *c, const char *table, const char *column, int64_t id, int64_t off,
                     void *buf, size_t n);
    int (*backup_file)(sl_sql *c, const char *dest);
    /* NULL where the engine has no WAL checkpoints (PostgreSQL) */
    int (*wal_defer)(sl_sql *c, void (*ready)(void *arg), void *arg);
    int (*wal_checkpoint)(sl_sql *c);
    /* NULL where the engine has no data version (PostgreSQL) */
    int (*data_version)(sl_sql *c, uint64_t *out);
};

/* The back ends' open functions (target already stripped of "sqlite:" for
 * SQLite; the whole libpq URL for PostgreSQL). On failure *out is NULL and
 * err is filled. sl_sql_pg_open exists only when built with libpq
 * (SL_HAVE_LIBPQ); sql.c then says how to get it. */
int sl_sql_sqlite_open(sl_sql **out, const char *path, sl_error *err);
int sl_sql_pg_open(sl_sql **out, const char *url, sl_error *err);

#endif
