/* test_sql.c: the statement interface db/sql.h on its SQLite back end
 * (db/sql_sqlite.c): targets, placeholders (?N and repeated :name), binding
 * and reading every type with NULLs, reset clearing bindings, result codes
 * (constraint, range, busy), RETURNING ids, transactions, reads deferred
 * while the database is unchanged, incremental blob
 * reads, the online backup, WAL checkpoints deferred off the commit (and
 * back to automatic), and the timestamp format (the one SQLite's
 * strftime('%Y-%m-%dT%H:%M:%fZ','now') writes, so stored text compares). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "sql.h"

char *mkdtemp(char *template); /* POSIX 2008, not declared under -std=c11 */

typedef struct {
    char dir[64];
    char path[128];
    sl_sql *c;
} fixture;

static int setup(void **state) {
    fixture *f = calloc(1, sizeof *f);
    if (!f)
        return -1;
    snprintf(f->dir, sizeof f->dir, "/tmp/sl-sqltest-XXXXXX");
    if (!mkdtemp(f->dir))
        return -1;
    snprintf(f->path, sizeof f->path, "%s/t.db", f->dir);
    char target[160];
    snprintf(target, sizeof target, "sqlite:%s", f->path);
    sl_error err;
    if (sl_sql_open(&f->c, target, &err) != SL_OK) {
        fprintf(stderr, "open: %s\n", err.message);
        return -1;
    }
    if (sl_sql_exec(f->c, "CREATE TABLE t (id INTEGER PRIMARY KEY, name TEXT NOT NULL UNIQUE,"
                          " x REAL, n INTEGER, b BLOB)") != SL_SQL_OK) {
        fprintf(stderr, "create: %s\n", sl_sql_errmsg(f->c));
        return -1;
    }
    *state = f;
    return 0;
}

static int teardown(void **state) {
    fixture *f = *state;
    sl_sql_close(f->c);
    char cmd[160];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", f->dir);
    if (system(cmd) != 0)
        fprintf(stderr, "could not remove %s\n", f->dir);
    free(f);
    return 0;
}

static sl_sql_stmt *prep(sl_sql *c, const char *sql) {
    sl_sql_stmt *st = NULL;
    int rc = sl_sql_prepare(c, sql, &st);
    if (rc != SL_SQL_OK)
        fprintf(stderr, "prepare %s: %s\n", sql, sl_sql_errmsg(c));
    assert_int_equal(rc, SL_SQL_OK);
    assert_non_null(st);
    return st;
}

/* INSERT ... RETURNING id of one row; the statement runs to DONE. */
static int64_t insert(sl_sql *c, const char *name, double x) {
    sl_sql_stmt *st = prep(c, "INSERT INTO t (name, x) VALUES (?1, ?2) RETURNING id");
    assert_int_equal(sl_sql_bind_text(st, 1, name, (size_t)-1), SL_SQL_OK);
    assert_int_equal(sl_sql_bind_double(st, 2, x), SL_SQL_OK);
    assert_int_equal(sl_sql_step(st), SL_SQL_ROW);
    int64_t id = sl_sql_col_int64(st, 0);
    assert_int_equal(sl_sql_step(st), SL_SQL_DONE);
    assert_int_equal(sl_sql_changes(c), 1);
    sl_sql_finalize(st);
    return id;
}

static int64_t count(sl_sql *c) {
    sl_sql_stmt *st = prep(c, "SELECT count(*) FROM t");
    assert_int_equal(sl_sql_step(st), SL_SQL_ROW);
    int64_t n = sl_sql_col_int64(st, 0);
    sl_sql_finalize(st);
    return n;
}

static void test_targets(void **state) {
    (void)state;
    assert_int_equal(sl_sql_target_engine("postgresql://u@h/db"), SL_SQL_POSTGRES);
    assert_int_equal(sl_sql_target_engine("postgres://h/db"), SL_SQL_POSTGRES);
    assert_int_equal(sl_sql_target_engine("sqlite:/tmp/x.db"), SL_SQL_SQLITE);
    assert_int_equal(sl_sql_target_engine("lab.db"), SL_SQL_SQLITE);
    assert_int_equal(sl_sql_target_engine(""), 0);
    sl_sql *c = (sl_sql *)1;
    sl_error err;
    assert_int_equal(sl_sql_open(&c, "", &err), SL_EINVAL);
    assert_null(c);
    assert_int_equal(sl_sql_open(&c, "sqlite:/nonexistent/dir/x.db", &err), SL_EIO);
    assert_null(c);
    assert_non_null(strstr(err.message, "/nonexistent/dir/x.db"));
}

static void test_bind_and_read(void **state) {
    fixture *f = *state;
    assert_int_equal(sl_sql_engine(f->c), SL_SQL_SQLITE);
    sl_sql_stmt *st = prep(f->c, "INSERT INTO t (name, x, n, b) VALUES (:name, :x, :n, :b)"
                                 " RETURNING id, name");
    assert_int_equal(sl_sql_param_count(st), 4);
    assert_int_equal(sl_sql_param_index(st, ":x"), 2);
    assert_int_equal(sl_sql_param_index(st, ":nope"), 0);
    const unsigned char bytes[5] = {0, 1, 0xff, 0, 7};
    assert_int_equal(sl_sql_bind_text(st, 1, "a\xc3\xa9z", 4), SL_SQL_OK);
    assert_int_equal(sl_sql_bind_double(st, 2, 0.1), SL_SQL_OK);
    assert_int_equal(sl_sql_bind_int64(st, 3, INT64_MIN), SL_SQL_OK);
    assert_int_equal(sl_sql_bind_blob(st, 4, bytes, sizeof bytes), SL_SQL_OK);
    assert_int_equal(sl_sql_step(st), SL_SQL_ROW);
    int64_t id = sl_sql_col_int64(st, 0);
    assert_true(id > 0);
    assert_string_equal(sl_sql_col_text(st, 1), "a\xc3\xa9z");
    assert_int_equal(sl_sql_step(st), SL_SQL_DONE);
    sl_sql_finalize(st);

    /* the same :name twice shares one value; ?N reads the row back */
    st = prep(f->c, "SELECT :v * 2 + :v, x, n, b, name FROM t WHERE id = :id");
    assert_int_equal(sl_sql_param_count(st), 2);
    assert_int_equal(sl_sql_bind_int64(st, sl_sql_param_index(st, ":v"), 7), SL_SQL_OK);
    assert_int_equal(sl_sql_bind_int64(st, sl_sql_param_index(st, ":id"), id), SL_SQL_OK);
    assert_int_equal(sl_sql_step(st), SL_SQL_ROW);
    assert_int_equal(sl_sql_col_count(st), 5);
    assert_int_equal(sl_sql_col_int64(st, 0), 21);
    assert_int_equal(sl_sql_col_type(st, 1), SL_SQL_FLOAT);
    assert_true(sl_sql_col_double(st, 1) == 0.1); /* bit for bit */
    assert_int_equal(sl_sql_col_type(st, 2), SL_SQL_INTEGER);
    assert_true(sl_sql_col_int64(st, 2) == INT64_MIN);
    assert_int_equal(sl_sql_col_type(st, 3), SL_SQL_BLOB);
    assert_int_equal(sl_sql_col_bytes(st, 3), sizeof bytes);
    assert_memory_equal(sl_sql_col_blob(st, 3), bytes, sizeof bytes);
    assert_int_equal(sl_sql_col_type(st, 4), SL_SQL_TEXT);
    assert_int_equal(sl_sql_step(st), SL_SQL_DONE);
    sl_sql_finalize(st);

    /* NULLs read as 0, 0.0, "" and a NULL blob */
    st = prep(f->c, "SELECT NULL, NULL, NULL, NULL");
    assert_int_equal(sl_sql_step(st), SL_SQL_ROW);
    assert_int_equal(sl_sql_col_type(st, 0), SL_SQL_NULL);
    assert_int_equal(sl_sql_col_int64(st, 0), 0);
    assert_true(sl_sql_col_double(st, 1) == 0.0);
    assert_string_equal(sl_sql_col_text(st, 2), "");
    assert_null(sl_sql_col_blob(st, 3));
    assert_int_equal(sl_sql_col_bytes(st, 3), 0);
    sl_sql_finalize(st);

    /* an empty blob is a blob, not NULL */
    st = prep(f->c, "SELECT ?1");
    assert_int_equal(sl_sql_bind_blob(st, 1, NULL, 0), SL_SQL_OK);
    assert_int_equal(sl_sql_step(st), SL_SQL_ROW);
    assert_int_equal(sl_sql_col_type(st, 0), SL_SQL_BLOB);
    assert_int_equal(sl_sql_col_bytes(st, 0), 0);
    sl_sql_finalize(st);
}

static void test_reset_and_codes(void **state) {
    fixture *f = *state;
    sl_sql_stmt *st = prep(f->c, "SELECT ?1");
    assert_int_equal(sl_sql_bind_int64(st, 1, 5), SL_SQL_OK);
    assert_int_equal(sl_sql_step(st), SL_SQL_ROW);
    assert_int_equal(sl_sql_col_int64(st, 0), 5);
    sl_sql_reset(st); /* bindings cleared */
    assert_int_equal(sl_sql_step(st), SL_SQL_ROW);
    assert_int_equal(sl_sql_col_type(st, 0), SL_SQL_NULL);
    sl_sql_reset(st);
    /* non-finite numbers and indexes out of range are refused */
    assert_int_equal(sl_sql_bind_double(st, 1, NAN), SL_SQL_RANGE);
    assert_non_null(strstr(sl_sql_errmsg(f->c), "non-finite"));
    assert_int_equal(sl_sql_bind_double(st, 1, INFINITY), SL_SQL_RANGE);
    assert_int_equal(sl_sql_bind_int64(st, 2, 1), SL_SQL_RANGE);
    sl_sql_finalize(st);

    int64_t a = insert(f->c, "one", 1.0), b = insert(f->c, "two", 2.0);
    assert_true(b > a);
    /* a unique violation is CONSTRAINT, with SQLite's extended code as text */
    st = prep(f->c, "INSERT INTO t (name) VALUES (?1)");
    assert_int_equal(sl_sql_bind_text(st, 1, "one", (size_t)-1), SL_SQL_OK);
    assert_int_equal(sl_sql_step(st), SL_SQL_CONSTRAINT);
    assert_string_equal(sl_sql_errcode(f->c), "2067"); /* SQLITE_CONSTRAINT_UNIQUE */
    assert_non_null(strstr(sl_sql_errmsg(f->c), "UNIQUE"));
    sl_sql_reset(st);
    assert_int_equal(sl_sql_bind_null(st, 1), SL_SQL_OK); /* NOT NULL */
    assert_int_equal(sl_sql_step(st), SL_SQL_CONSTRAINT);
    sl_sql_finalize(st);
    /* a syntax error fails the prepare, with nothing to finalize */
    st = (sl_sql_stmt *)1;
    assert_int_equal(sl_sql_prepare(f->c, "SELEC 1", &st), SL_SQL_ERROR);
    assert_null(st);
    assert_non_null(strstr(sl_sql_errmsg(f->c), "syntax"));
    assert_int_equal(sl_sql_exec(f->c, "DELETE FROM t WHERE id = 1 OR id = 2"), SL_SQL_OK);
    assert_int_equal(sl_sql_changes(f->c), 2);
    assert_int_equal(count(f->c), 0);
}

static void test_transactions(void **state) {
    fixture *f = *state;
    assert_int_equal(sl_sql_in_transaction(f->c), 0);
    assert_int_equal(sl_sql_rollback(f->c), SL_SQL_OK); /* nothing open: no-op */
    assert_int_equal(sl_sql_begin_write(f->c), SL_SQL_OK);
    assert_int_equal(sl_sql_in_transaction(f->c), 1);
    insert(f->c, "gone", 1.0);
    assert_int_equal(sl_sql_rollback(f->c), SL_SQL_OK);
    assert_int_equal(sl_sql_in_transaction(f->c), 0);
    assert_int_equal(count(f->c), 0);
    assert_int_equal(sl_sql_begin_write(f->c), SL_SQL_OK);
    insert(f->c, "kept", 1.0);
    assert_int_equal(sl_sql_commit(f->c), SL_SQL_OK);
    assert_int_equal(count(f->c), 1);

    /* a read snapshot does not see a later commit of another connection */
    sl_sql *other = NULL;
    sl_error err;
    assert_int_equal(sl_sql_open(&other, f->path, &err), SL_OK);
    assert_int_equal(sl_sql_begin_read(f->c), SL_SQL_OK);
    assert_int_equal(count(f->c), 1);
    insert(other, "later", 2.0);
    assert_int_equal(count(f->c), 1);
    assert_int_equal(sl_sql_commit(f->c), SL_SQL_OK);
    assert_int_equal(count(f->c), 2);
    sl_sql_close(other);
}

/* A read begun while the database is unchanged since the connection's
 * last snapshot holds no lock until its first statement (sql_sqlite.c's
 * deferred BEGIN): a TRUNCATE checkpoint of another connection completes
 * past it, where an open snapshot makes it busy. The version it gives is
 * the unchanged one; a commit before its first statement is seen by that
 * statement, and the version then read is the new snapshot's. */
static void test_read_deferred(void **state) {
    fixture *f = *state;
    sl_sql *other = NULL;
    sl_error err;
    assert_int_equal(sl_sql_open(&other, f->path, &err), SL_OK);
    insert(other, "first", 1.0); /* frames in the WAL */
    uint64_t v1 = 0, v = 0;
    assert_int_equal(sl_sql_begin_read(f->c), SL_SQL_OK);
    assert_int_equal(sl_sql_data_version(f->c, &v1), SL_SQL_OK);
    assert_int_equal(count(f->c), 1);
    assert_int_equal(sl_sql_rollback(f->c), SL_SQL_OK);

    assert_int_equal(sl_sql_begin_read(f->c), SL_SQL_OK);
    assert_int_equal(sl_sql_in_transaction(f->c), 1);
    assert_int_equal(sl_sql_data_version(f->c, &v), SL_SQL_OK);
    assert_true(v == v1);
    assert_int_equal(sl_sql_exec(other, "PRAGMA busy_timeout = 0"), SL_SQL_OK);
    sl_sql_stmt *ck = prep(other, "PRAGMA wal_checkpoint(TRUNCATE)");
    assert_int_equal(sl_sql_step(ck), SL_SQL_ROW);
    assert_int_equal(sl_sql_col_int64(ck, 0), 0); /* not busy: no reader held it back */
    sl_sql_finalize(ck);
    assert_int_equal(count(f->c), 1); /* the first statement takes the snapshot */
    insert(other, "second", 2.0);
    assert_int_equal(count(f->c), 1); /* and keeps it */
    assert_int_equal(sl_sql_rollback(f->c), SL_SQL_OK);
    assert_int_equal(sl_sql_in_transaction(f->c), 0);

    /* a commit between the deferred BEGIN and the first statement */
    assert_int_equal(sl_sql_begin_read(f->c), SL_SQL_OK);
    assert_int_equal(sl_sql_data_version(f->c, &v1), SL_SQL_OK);
    assert_int_equal(count(f->c), 2);
    assert_int_equal(sl_sql_rollback(f->c), SL_SQL_OK);
    assert_int_equal(sl_sql_begin_read(f->c), SL_SQL_OK);
    assert_int_equal(sl_sql_data_version(f->c, &v), SL_SQL_OK);
    assert_true(v == v1); /* unchanged since: deferred, the same version */
    insert(other, "third", 3.0);
    assert_int_equal(count(f->c), 3);
    assert_int_equal(sl_sql_data_version(f->c, &v), SL_SQL_OK);
    assert_true(v != v1); /* what was read is of a newer version */
    assert_int_equal(sl_sql_commit(f->c), SL_SQL_OK);
    /* and a write ends a deferred read as it ends an open one */
    assert_int_equal(sl_sql_begin_read(f->c), SL_SQL_OK);
    assert_int_equal(sl_sql_rollback(f->c), SL_SQL_OK);
    assert_int_equal(sl_sql_begin_write(f->c), SL_SQL_OK);
    insert(f->c, "fourth", 4.0);
    assert_int_equal(sl_sql_commit(f->c), SL_SQL_OK);
    assert_int_equal(count(other), 4);
    sl_sql_close(other);
}

static void test_blob_read(void **state) {
    fixture *f = *state;
    unsigned char data[100];
    for (int i = 0; i < 100; i++)
        data[i] = (unsigned char)(i * 7 + 3);
    sl_sql_stmt *st = prep(f->c, "INSERT INTO t (name, b) VALUES ('blob', ?1) RETURNING id");
    assert_int_equal(sl_sql_bind_blob(st, 1, data, sizeof data), SL_SQL_OK);
    assert_int_equal(sl_sql_step(st), SL_SQL_ROW);
    int64_t id = sl_sql_col_int64(st, 0);
    assert_int_equal(sl_sql_step(st), SL_SQL_DONE);
    sl_sql_finalize(st);
    unsigned char buf[16];
    assert_int_equal(sl_sql_blob_read(f->c, "t", "b", id, 90, buf, 10), SL_SQL_OK);
    assert_memory_equal(buf, data + 90, 10);
    assert_int_equal(sl_sql_blob_read(f->c, "t", "b", id, 0, buf, 0), SL_SQL_OK);
    assert_int_equal(sl_sql_blob_read(f->c, "t", "b", id, 95, buf, 10), SL_SQL_RANGE);
    assert_non_null(strstr(sl_sql_errmsg(f->c), "past the end"));
    assert_int_equal(sl_sql_blob_read(f->c, "t", "b", id, -1, buf, 1), SL_SQL_RANGE);
    assert_int_equal(sl_sql_blob_read(f->c, "t", "b", id + 1, 0, buf, 1), SL_SQL_ERROR);
}

static void test_backup(void **state) {
    fixture *f = *state;
    insert(f->c, "saved", 3.5);
    char dest[160];
    snprintf(dest, sizeof dest, "%s/copy.db", f->dir);
    assert_int_equal(sl_sql_backup_file(f->c, dest), SL_SQL_OK);
    sl_sql *copy = NULL;
    sl_error err;
    assert_int_equal(sl_sql_open(&copy, dest, &err), SL_OK);
    assert_int_equal(count(copy), 1);
    sl_sql_close(copy);
    assert_int_equal(sl_sql_backup_file(f->c, "/nonexistent/dir/x.db"), SL_SQL_ERROR);
    assert_non_null(strstr(sl_sql_errmsg(f->c), "cannot open backup file /nonexistent/dir/x.db"));
}

static void count_ready(void *arg) {
    ++*(int *)arg;
}

static long file_size(const char *path) {
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return -1;
    fseek(fp, 0, SEEK_END);
    long n = ftell(fp);
    fclose(fp);
    return n;
}

/* one commit of a 5 MB blob: past the 1000-frame threshold */
static void insert_big(sl_sql *c, const char *name) {
    static char big[5 << 20];
    memset(big, 'x', sizeof big);
    sl_sql_stmt *st;
    assert_int_equal(sl_sql_prepare(c, "INSERT INTO t (name, b) VALUES (?1, ?2)", &st), SL_SQL_OK);
    assert_int_equal(sl_sql_bind_text(st, 1, name, strlen(name)), SL_SQL_OK);
    assert_int_equal(sl_sql_bind_blob(st, 2, big, sizeof big), SL_SQL_OK);
    assert_int_equal(sl_sql_step(st), SL_SQL_DONE);
    sl_sql_finalize(st);
}

static void test_wal_defer(void **state) {
    fixture *f = *state;
    int ready = 0;
    assert_int_equal(sl_sql_wal_defer(f->c, count_ready, &ready), SL_SQL_OK);
    insert_big(f->c, "a");
    /* the commit signalled and copied nothing into the database file */
    assert_int_equal(ready, 1);
    assert_true(file_size(f->path) < (1 << 20));
    char target[160];
    snprintf(target, sizeof target, "sqlite:%s", f->path);
    sl_sql *ck;
    sl_error err;
    assert_int_equal(sl_sql_open(&ck, target, &err), SL_OK);
    assert_int_equal(sl_sql_wal_checkpoint(ck), SL_SQL_OK); /* another connection copies it */
    assert_true(file_size(f->path) >= (5 << 20));
    sl_sql_close(ck);
    /* back to SQLite's automatic checkpoint: inside the commit again */
    assert_int_equal(sl_sql_wal_defer(f->c, NULL, NULL), SL_SQL_OK);
    insert_big(f->c, "b");
    assert_int_equal(ready, 1);
    assert_true(file_size(f->path) >= (10 << 20));
}

/* The bound timestamps have the stored format, and sort with SQLite's own
 * (the old DEFAULTs): a token expiry or window compares as time. */
static void test_now_iso(void **state) {
    fixture *f = *state;
    char before[32], after[32];
    sl_sql_now_iso(before, sizeof before);
    sl_sql_stmt *st =
        prep(f->c, "SELECT strftime('%Y-%m-%dT%H:%M:%fZ','now'),"
                   " length(?1), ?1 GLOB"
                   " '[0-9][0-9][0-9][0-9]-[0-9][0-9]-[0-9][0-9]T[0-9][0-9]:[0-9][0-9]:"
                   "[0-9][0-9].[0-9][0-9][0-9]Z'");
    assert_int_equal(sl_sql_bind_text(st, 1, before, (size_t)-1), SL_SQL_OK);
    assert_int_equal(sl_sql_step(st), SL_SQL_ROW);
    char lite[32];
    snprintf(lite, sizeof lite, "%s", sl_sql_col_text(st, 0));
    assert_int_equal(sl_sql_col_int64(st, 1), 24);
    assert_int_equal(sl_sql_col_int64(st, 2), 1);
    sl_sql_finalize(st);
    sl_sql_now_iso(after, sizeof after);
    assert_int_equal(strlen(lite), 24);
    assert_true(strcmp(before, lite) <= 0);
    assert_true(strcmp(lite, after) <= 0);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_targets),
        cmocka_unit_test_setup_teardown(test_bind_and_read, setup, teardown),
        cmocka_unit_test_setup_teardown(test_reset_and_codes, setup, teardown),
        cmocka_unit_test_setup_teardown(test_transactions, setup, teardown),
        cmocka_unit_test_setup_teardown(test_read_deferred, setup, teardown),
        cmocka_unit_test_setup_teardown(test_blob_read, setup, teardown),
        cmocka_unit_test_setup_teardown(test_backup, setup, teardown),
        cmocka_unit_test_setup_teardown(test_wal_defer, setup, teardown),
        cmocka_unit_test_setup_teardown(test_now_iso, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
