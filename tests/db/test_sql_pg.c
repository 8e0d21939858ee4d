/* test_sql_pg.c: the PostgreSQL back end of db/sql.h (db/sql_pg.c) against
 * the cluster named by SL_TEST_PG (scripts/pg.sh start runs one): the
 * placeholder rewriting (literals, identifiers and comments left alone,
 * repeated :names, casts), int64 extremes, doubles bit for bit, NULLs,
 * UTF-8 text, blobs with NUL bytes, RETURNING id, constraint codes,
 * changes(), blob_read ranges, the writer lock serializing two
 * connections, the read snapshot, statements sent together (sl_sql_send:
 * one round trip, libpq's pipeline mode), a failed transaction storing nothing, a
 * lost connection opened again (never inside a transaction),
 * backup refused naming pg_dump, a password never shown. Each test gets a
 * fresh database, dropped after. Without SL_TEST_PG it skips (77), or fails
 * under CI=true. */
#include <float.h>
#include <math.h>
#include <pthread.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <cmocka.h>

#include "pg_test.h"
#include "sql.h"

static const char *base_url;

typedef struct {
    char name[64];
    char url[1024];
    sl_sql *c;
} fixture;

static int setup(void **state) {
    fixture *f = calloc(1, sizeof *f);
    if (!f || pg_test_create(base_url, "sl_sqltest", f->name, sizeof f->name, f->url,
                             sizeof f->url))
        return -1;
    sl_error err;
    if (sl_sql_open(&f->c, f->url, &err) != SL_OK) {
        fprintf(stderr, "open %s: %s\n", f->name, err.message);
        return -1;
    }
    *state = f;
    return 0;
}

static int teardown(void **state) {
    fixture *f = *state;
    sl_sql_close(f->c);
    pg_test_drop(base_url, f->name);
    free(f);
    return 0;
}

static void exec_ok(sl_sql *c, const char *sql) {
    int rc = sl_sql_exec(c, sql);
    if (rc != SL_SQL_OK)
        fail_msg("%s: %s", sql, sl_sql_errmsg(c));
}

static sl_sql_stmt *prep(sl_sql *c, const char *sql) {
    sl_sql_stmt *st = NULL;
    assert_int_equal(sl_sql_prepare(c, sql, &st), SL_SQL_OK);
    assert_non_null(st);
    return st;
}

static void step_is(sl_sql_stmt *st, sl_sql *c, int want) {
    int rc = sl_sql_step(st);
    if (rc != want)
        fail_msg("step: %d, wanted %d: %s", rc, want, sl_sql_errmsg(c));
}

/* statements prepared on the server by this connection */
static int64_t prepared_on_server(sl_sql *c) {
    sl_sql_stmt *st = prep(c, "SELECT count(*) FROM pg_prepared_statements");
    step_is(st, c, SL_SQL_ROW);
    int64_t n = sl_sql_col_int64(st, 0);
    sl_sql_finalize(st);
    return n;
}

static void test_placeholders(void **state) {
    fixture *f = *state;
    /* "?" and ":x" inside a literal, an E'' literal with an escaped quote,
     * a quoted identifier and both kinds of comment are text; "::" is a
     * cast; :x used twice is one parameter */
    sl_sql_stmt *st = prep(f->c, "SELECT '?:x''?' AS \"a?:x\", ?::bigint, :x::text,"
                                 " E'\\'? :y' || :x, -- ? :z\n"
                                 " /* ? /* :w */ ? */ ?::bigint, :y::int");
    assert_int_equal(sl_sql_param_count(st), 4);
    assert_int_equal(sl_sql_param_index(st, ":x"), 2);
    assert_int_equal(sl_sql_param_index(st, ":y"), 4);
    assert_int_equal(sl_sql_param_index(st, ":z"), 0);
    assert_int_equal(sl_sql_param_index(st, ":w"), 0);
    assert_int_equal(sl_sql_bind_int64(st, 1, 7), SL_SQL_OK);
    assert_int_equal(sl_sql_bind_text(st, 2, "xv", (size_t)-1), SL_SQL_OK);
    assert_int_equal(sl_sql_bind_int64(st, 3, 9), SL_SQL_OK);
    assert_int_equal(sl_sql_bind_int64(st, 4, 11), SL_SQL_OK);
    assert_int_equal(sl_sql_bind_int64(st, 5, 1), SL_SQL_RANGE);
    assert_int_equal(sl_sql_bind_int64(st, 0, 1), SL_SQL_RANGE);
    step_is(st, f->c, SL_SQL_ROW);
    assert_int_equal(sl_sql_col_count(st), 6);
    assert_string_equal(sl_sql_col_text(st, 0), "?:x'?");
    assert_int_equal(sl_sql_col_int64(st, 1), 7);
    assert_string_equal(sl_sql_col_text(st, 2), "xv");
    assert_string_equal(sl_sql_col_text(st, 3), "'? :yxv");
    assert_int_equal(sl_sql_col_int64(st, 4), 9);
    assert_int_equal(sl_sql_col_int64(st, 5), 11);
    step_is(st, f->c, SL_SQL_DONE);
    /* reset clears the bindings; the statement runs again */
    sl_sql_reset(st);
    assert_int_equal(sl_sql_bind_int64(st, 1, -1), SL_SQL_OK);
    step_is(st, f->c, SL_SQL_ROW);
    assert_int_equal(sl_sql_col_int64(st, 1), -1);
    assert_int_equal(sl_sql_col_type(st, 2), SL_SQL_NULL);
    sl_sql_finalize(st);
    /* "?NNN" keeps its number and may repeat; a bare "?" takes the next
     * after the largest so far (SQLite's rule) */
    st = prep(f->c, "SELECT ?2::bigint, ?1::text, ?2::bigint + 1, ?::bigint");
    assert_int_equal(sl_sql_param_count(st), 3);
    sl_sql_bind_text(st, 1, "one", (size_t)-1);
    sl_sql_bind_int64(st, 2, 40);
    sl_sql_bind_int64(st, 3, 3);
    step_is(st, f->c, SL_SQL_ROW);
    assert_int_equal(sl_sql_col_int64(st, 0), 40);
    assert_string_equal(sl_sql_col_text(st, 1), "one");
    assert_int_equal(sl_sql_col_int64(st, 2), 41);
    assert_int_equal(sl_sql_col_int64(st, 3), 3);
    sl_sql_finalize(st);
    assert_int_not_equal(sl_sql_prepare(f->c, "SELECT ?0", &st), SL_SQL_OK);
    assert_null(st);
    /* a statement run again is prepared on the server from its second run:
     * the results stay right while values, NULLs and types change */
    st = prep(f->c, "SELECT coalesce(?1, 'none'), ?1 IS NULL, ?2");
    const char *vals[] = {NULL, NULL, "a", "b", NULL, "c", NULL, NULL, "d", "e"};
    for (int k = 0; k < 10; k++) {
        sl_sql_reset(st);
        if (vals[k])
            sl_sql_bind_text(st, 1, vals[k], (size_t)-1);
        if (k < 6) /* a change of type from k = 6 on */
            sl_sql_bind_int64(st, 2, k);
        else
            sl_sql_bind_double(st, 2, k + 0.5);
        step_is(st, f->c, SL_SQL_ROW);
        assert_string_equal(sl_sql_col_text(st, 0), vals[k] ? vals[k] : "none");
        assert_int_equal(sl_sql_col_int64(st, 1), vals[k] == NULL);
        assert_int_equal(sl_sql_col_type(st, 2), k < 6 ? SL_SQL_INTEGER : SL_SQL_FLOAT);
        assert_true(sl_sql_col_double(st, 2) == (k < 6 ? k : k + 0.5));
        step_is(st, f->c, SL_SQL_DONE);
    }
    assert_int_equal(prepared_on_server(f->c), 1);
    sl_sql_finalize(st);
    assert_int_equal(prepared_on_server(f->c), 0); /* deallocated */
    st = prep(f->c, "SELECT 41 + 1"); /* no parameters: prepared all the same */
    for (int k = 0; k < 3; k++) {
        sl_sql_reset(st);
        step_is(st, f->c, SL_SQL_ROW);
        assert_int_equal(sl_sql_col_int64(st, 0), 42);
    }
    assert_int_equal(prepared_on_server(f->c), 1);
    sl_sql_finalize(st);
    /* a syntax error is an error with a message and an SQLSTATE */
    st = prep(f->c, "SELEC 1");
    assert_int_equal(sl_sql_step(st), SL_SQL_ERROR);
    assert_string_equal(sl_sql_errcode(f->c), "42601");
    assert_non_null(strstr(sl_sql_errmsg(f->c), "syntax"));
    sl_sql_finalize(st);
}

static void test_integers_and_nulls(void **state) {
    fixture *f = *state;
    exec_ok(f->c, "CREATE TABLE t (k BIGINT PRIMARY KEY, i BIGINT, d DOUBLE PRECISION,"
                  " s TEXT, b BYTEA)");
    const int64_t v[] = {INT64_MIN, INT64_MAX, 0, -1, 1, (int64_t)1 << 53};
    sl_sql_stmt *ins = prep(f->c, "INSERT INTO t (k, i) VALUES (?, ?)");
    for (int k = 0; k < 6; k++) {
        sl_sql_reset(ins);
        assert_int_equal(sl_sql_bind_int64(ins, 1, k), SL_SQL_OK);
        assert_int_equal(sl_sql_bind_int64(ins, 2, v[k]), SL_SQL_OK);
        step_is(ins, f->c, SL_SQL_DONE);
    }
    sl_sql_finalize(ins);
    sl_sql_stmt *st = prep(f->c, "SELECT i, i = :v FROM t WHERE k = :k");
    for (int k = 0; k < 6; k++) {
        sl_sql_reset(st);
        sl_sql_bind_int64(st, sl_sql_param_index(st, ":k"), k);
        sl_sql_bind_int64(st, sl_sql_param_index(st, ":v"), v[k]);
        step_is(st, f->c, SL_SQL_ROW);
        assert_int_equal(sl_sql_col_type(st, 0), SL_SQL_INTEGER);
        assert_true(sl_sql_col_int64(st, 0) == v[k]);
        assert_int_equal(sl_sql_col_int64(st, 1), 1); /* boolean true reads as 1 */
        step_is(st, f->c, SL_SQL_DONE);
    }
    sl_sql_finalize(st);
    /* NULLs of every type, bound and read */
    st = prep(f->c, "INSERT INTO t (k, i, d, s, b) VALUES (100, ?, ?, ?, ?)");
    for (int i = 1; i <= 4; i++)
        assert_int_equal(sl_sql_bind_null(st, i), SL_SQL_OK);
    step_is(st, f->c, SL_SQL_DONE);
    sl_sql_finalize(st);
    st = prep(f->c, "SELECT i, d, s, b FROM t WHERE k = 100");
    step_is(st, f->c, SL_SQL_ROW);
    for (int i = 0; i < 4; i++)
        assert_int_equal(sl_sql_col_type(st, i), SL_SQL_NULL);
    assert_int_equal(sl_sql_col_int64(st, 0), 0);
    assert_true(sl_sql_col_double(st, 1) == 0.0);
    assert_string_equal(sl_sql_col_text(st, 2), "");
    assert_null(sl_sql_col_blob(st, 3));
    assert_int_equal(sl_sql_col_bytes(st, 3), 0);
    sl_sql_finalize(st);
    /* "?1 IS NULL OR col = ?1" with NULL (PostgreSQL cannot type a NULL
     * parameter that only stands in IS NULL): every row; with a value: one */
    st = prep(f->c, "SELECT count(*) FROM t WHERE (?1 IS NULL OR i = ?1) AND (?2 IS NULL OR"
                    " s = ?2) AND k < 6");
    step_is(st, f->c, SL_SQL_ROW);
    assert_int_equal(sl_sql_col_int64(st, 0), 6);
    sl_sql_reset(st);
    sl_sql_bind_int64(st, 1, INT64_MAX);
    sl_sql_bind_null(st, 2);
    step_is(st, f->c, SL_SQL_ROW);
    assert_int_equal(sl_sql_col_int64(st, 0), 1);
    sl_sql_finalize(st);
    /* aggregates: count is an integer, avg a number */
    st = prep(f->c, "SELECT count(*), avg(k), sum(k) FROM t WHERE k < 6");
    step_is(st, f->c, SL_SQL_ROW);
    assert_int_equal(sl_sql_col_type(st, 0), SL_SQL_INTEGER);
    assert_int_equal(sl_sql_col_int64(st, 0), 6);
    assert_true(sl_sql_col_double(st, 1) == 2.5);
    assert_int_equal(sl_sql_col_int64(st, 1), 2); /* truncated, as SQLite does */
    assert_int_equal(sl_sql_col_int64(st, 2), 15);
    sl_sql_finalize(st);
}

static void test_doubles_bit_exact(void **state) {
    fixture *f = *state;
    exec_ok(f->c, "CREATE TABLE t (k BIGINT PRIMARY KEY, d DOUBLE PRECISION)");
    const double v[] = {0.1, 1.0 / 3.0, 3.141592653589793, 1e-300, -0.0, DBL_MAX, DBL_MIN, 5e-324,
                        -2.5e17, 123456.78901234567, 9007199254740993.0, 0.30000000000000004};
    const int n = (int)(sizeof v / sizeof v[0]);
    sl_sql_stmt *ins = prep(f->c, "INSERT INTO t VALUES (?, ?)");
    for (int k = 0; k < n; k++) {
        sl_sql_reset(ins);
        sl_sql_bind_int64(ins, 1, k);
        assert_int_equal(sl_sql_bind_double(ins, 2, v[k]), SL_SQL_OK);
        step_is(ins, f->c, SL_SQL_DONE);
    }
    /* NaN and infinity are refused, not stored as something else */
    sl_sql_reset(ins);
    assert_int_not_equal(sl_sql_bind_double(ins, 2, NAN), SL_SQL_OK);
    assert_int_not_equal(sl_sql_bind_double(ins, 2, INFINITY), SL_SQL_OK);
    sl_sql_finalize(ins);
    sl_sql_stmt *st = prep(f->c, "SELECT d, d = ? FROM t WHERE k = ?");
    for (int k = 0; k < n; k++) {
        sl_sql_reset(st);
        sl_sql_bind_double(st, 1, v[k]);
        sl_sql_bind_int64(st, 2, k);
        step_is(st, f->c, SL_SQL_ROW);
        assert_int_equal(sl_sql_col_type(st, 0), SL_SQL_FLOAT);
        double got = sl_sql_col_double(st, 0);
        if (memcmp(&got, &v[k], sizeof got) != 0)
            fail_msg("double %d: stored %.17g, read %.17g (%s)", k, v[k], got,
                     sl_sql_col_text(st, 0));
        assert_int_equal(sl_sql_col_int64(st, 1), 1);
    }
    sl_sql_finalize(st);
    /* the sign of zero survives */
    st = prep(f->c, "SELECT d FROM t WHERE k = 4");
    step_is(st, f->c, SL_SQL_ROW);
    assert_true(signbit(sl_sql_col_double(st, 0)));
    sl_sql_finalize(st);
}

static void test_text_and_blobs(void **state) {
    fixture *f = *state;
    exec_ok(f->c, "CREATE TABLE t (id BIGINT GENERATED BY DEFAULT AS IDENTITY PRIMARY KEY,"
                  " s TEXT NOT NULL, b BYTEA NOT NULL)");
    const char *utf8 = "Gr\xc3\xbc\xc3\x9f" "e \xe2\x80\x93 \xe8\xb5\xb0\xe3\x82\x8b "
                       "\xf0\x9f\x8f\x83"; /* Grüße – 走る 🏃 */
    unsigned char blob[1000];
    for (size_t i = 0; i < sizeof blob; i++)
        blob[i] = (unsigned char)(i * 7 % 256);
    blob[0] = blob[500] = blob[999] = 0;
    sl_sql_stmt *st = prep(f->c, "INSERT INTO t (s, b) VALUES (:s, :b) RETURNING id");
    assert_int_equal(sl_sql_bind_text(st, 1, utf8, (size_t)-1), SL_SQL_OK);
    assert_int_equal(sl_sql_bind_blob(st, 2, blob, sizeof blob), SL_SQL_OK);
    step_is(st, f->c, SL_SQL_ROW);
    assert_int_equal(sl_sql_col_int64(st, 0), 1);
    step_is(st, f->c, SL_SQL_DONE);
    assert_int_equal(sl_sql_changes(f->c), 1);
    sl_sql_reset(st);
    sl_sql_bind_text(st, 1, "", 0);
    sl_sql_bind_blob(st, 2, NULL, 0); /* an empty blob, not NULL */
    step_is(st, f->c, SL_SQL_ROW);
    assert_int_equal(sl_sql_col_int64(st, 0), 2);
    sl_sql_finalize(st);
    /* text with a NUL byte cannot be text */
    st = prep(f->c, "SELECT ?");
    assert_int_not_equal(sl_sql_bind_text(st, 1, "a\0b", 3), SL_SQL_OK);
    sl_sql_finalize(st);

    st = prep(f->c, "SELECT s, length(s), b, octet_length(b) FROM t ORDER BY id");
    step_is(st, f->c, SL_SQL_ROW);
    assert_string_equal(sl_sql_col_text(st, 0), utf8);
    assert_int_equal(sl_sql_col_int64(st, 1), 12); /* characters, not bytes */
    assert_int_equal(sl_sql_col_type(st, 2), SL_SQL_BLOB);
    assert_int_equal(sl_sql_col_bytes(st, 2), sizeof blob);
    assert_memory_equal(sl_sql_col_blob(st, 2), blob, sizeof blob);
    assert_int_equal(sl_sql_col_int64(st, 3), (int64_t)sizeof blob);
    step_is(st, f->c, SL_SQL_ROW);
    assert_int_equal(sl_sql_col_type(st, 2), SL_SQL_BLOB);
    assert_int_equal(sl_sql_col_bytes(st, 2), 0);
    assert_int_equal(sl_sql_col_int64(st, 3), 0);
    step_is(st, f->c, SL_SQL_DONE);
    sl_sql_finalize(st);

    /* blob_read: ranges inside, up to the end, past the end */
    unsigned char buf[1000];
    assert_int_equal(sl_sql_blob_read(f->c, "t", "b", 1, 0, buf, 10), SL_SQL_OK);
    assert_memory_equal(buf, blob, 10);
    assert_int_equal(sl_sql_blob_read(f->c, "t", "b", 1, 495, buf, 10), SL_SQL_OK);
    assert_memory_equal(buf, blob + 495, 10);
    assert_int_equal(sl_sql_blob_read(f->c, "t", "b", 1, 0, buf, 1000), SL_SQL_OK);
    assert_memory_equal(buf, blob, 1000);
    assert_int_equal(sl_sql_blob_read(f->c, "t", "b", 1, 990, buf, 10), SL_SQL_OK);
    assert_memory_equal(buf, blob + 990, 10);
    assert_int_equal(sl_sql_blob_read(f->c, "t", "b", 1, 1000, buf, 0), SL_SQL_OK);
    assert_int_equal(sl_sql_blob_read(f->c, "t", "b", 1, 995, buf, 10), SL_SQL_RANGE);
    assert_non_null(strstr(sl_sql_errmsg(f->c), "past the end"));
    assert_int_equal(sl_sql_blob_read(f->c, "t", "b", 1, 1001, buf, 0), SL_SQL_RANGE);
    assert_int_equal(sl_sql_blob_read(f->c, "t", "b", 1, -1, buf, 1), SL_SQL_RANGE);
    assert_int_equal(sl_sql_blob_read(f->c, "t", "b", 2, 0, buf, 1), SL_SQL_RANGE);
    assert_int_equal(sl_sql_blob_read(f->c, "t", "b", 3, 0, buf, 1), SL_SQL_ERROR);
    assert_non_null(strstr(sl_sql_errmsg(f->c), "no row 3"));
    /* names are checked before they reach the SQL text */
    assert_int_equal(sl_sql_blob_read(f->c, "t; DROP TABLE t", "b", 1, 0, buf, 1),
                     SL_SQL_ERROR);
    assert_int_equal(sl_sql_blob_read(f->c, "t", "b\"", 1, 0, buf, 1), SL_SQL_ERROR);
}

static void test_constraints_and_changes(void **state) {
    fixture *f = *state;
    exec_ok(f->c, "CREATE TABLE p (id BIGINT PRIMARY KEY);"
                  "CREATE TABLE t (id BIGINT GENERATED BY DEFAULT AS IDENTITY PRIMARY KEY,"
                  " code TEXT NOT NULL UNIQUE, n BIGINT CHECK (n >= 0),"
                  " p BIGINT REFERENCES p(id));"
                  "INSERT INTO p VALUES (1)");
    sl_sql_stmt *st = prep(f->c, "INSERT INTO t (code, n, p) VALUES (?, ?, ?) RETURNING id");
    const struct {
        const char *code;
        int64_t n, p;
        int rc;
        const char *state;
    } cases[] = {{"a", 1, 1, SL_SQL_ROW, ""},     {"b", 2, 1, SL_SQL_ROW, ""},
                 {"c", 3, 1, SL_SQL_ROW, ""},     {"a", 1, 1, SL_SQL_CONSTRAINT, "23505"},
                 {"d", -1, 1, SL_SQL_CONSTRAINT, "23514"}, {"e", 1, 9, SL_SQL_CONSTRAINT, "23503"},
                 {NULL, 1, 1, SL_SQL_CONSTRAINT, "23502"}};
    int64_t want_id = 1;
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        sl_sql_reset(st);
        if (cases[k].code)
            sl_sql_bind_text(st, 1, cases[k].code, (size_t)-1);
        else
            sl_sql_bind_null(st, 1);
        sl_sql_bind_int64(st, 2, cases[k].n);
        sl_sql_bind_int64(st, 3, cases[k].p);
        int rc = sl_sql_step(st);
        if (rc != cases[k].rc)
            fail_msg("case %zu: %d, wanted %d: %s", k, rc, cases[k].rc, sl_sql_errmsg(f->c));
        if (rc == SL_SQL_ROW) {
            assert_int_equal(sl_sql_col_int64(st, 0), want_id++);
        } else {
            assert_string_equal(sl_sql_errcode(f->c), cases[k].state);
            assert_true(strlen(sl_sql_errmsg(f->c)) > 0);
        }
    }
    sl_sql_finalize(st);
    st = prep(f->c, "UPDATE t SET n = n + 1 WHERE n >= ?");
    sl_sql_bind_int64(st, 1, 2);
    step_is(st, f->c, SL_SQL_DONE);
    assert_int_equal(sl_sql_changes(f->c), 2);
    sl_sql_finalize(st);
    /* a query leaves changes() alone */
    st = prep(f->c, "SELECT count(*) FROM t");
    step_is(st, f->c, SL_SQL_ROW);
    assert_int_equal(sl_sql_col_int64(st, 0), 3);
    sl_sql_finalize(st);
    assert_int_equal(sl_sql_changes(f->c), 2);
    exec_ok(f->c, "DELETE FROM t");
    assert_int_equal(sl_sql_changes(f->c), 3);
}

/* disk full (53100) and I/O errors (class 58) come back as their own codes,
 * from a statement run at once and from a prepared one (issue 16) */
static void test_storage_errors(void **state) {
    fixture *f = *state;
    assert_int_equal(sl_sql_exec(f->c, "DO $$ BEGIN RAISE EXCEPTION 'could not extend file: No "
                                       "space left on device' USING ERRCODE = 'disk_full'; END $$"),
                     SL_SQL_FULL);
    assert_string_equal(sl_sql_errcode(f->c), "53100");
    assert_non_null(strstr(sl_sql_errmsg(f->c), "No space left"));
    assert_int_equal(sl_sql_exec(f->c, "DO $$ BEGIN RAISE EXCEPTION 'could not read block' USING "
                                       "ERRCODE = 'io_error'; END $$"),
                     SL_SQL_IOERR);
    assert_string_equal(sl_sql_errcode(f->c), "58030");
    exec_ok(f->c, "CREATE FUNCTION full_now() RETURNS bigint LANGUAGE plpgsql AS $$ BEGIN RAISE "
                  "EXCEPTION 'no space' USING ERRCODE = 'disk_full'; END $$");
    sl_sql_stmt *st = prep(f->c, "SELECT full_now()");
    assert_int_equal(sl_sql_step(st), SL_SQL_FULL);
    sl_sql_finalize(st);
}

static void test_failed_transaction_stores_nothing(void **state) {
    fixture *f = *state;
    exec_ok(f->c, "CREATE TABLE t (k TEXT PRIMARY KEY)");
    assert_int_equal(sl_sql_in_transaction(f->c), 0);
    assert_int_equal(sl_sql_begin_write(f->c), SL_SQL_OK);
    assert_int_equal(sl_sql_in_transaction(f->c), 1);
    exec_ok(f->c, "INSERT INTO t VALUES ('a')");
    assert_int_equal(sl_sql_exec(f->c, "INSERT INTO t VALUES ('a')"), SL_SQL_CONSTRAINT);
    assert_int_equal(sl_sql_in_transaction(f->c), 1);
    /* PostgreSQL has aborted the transaction: its commit stores nothing and
     * says so */
    assert_int_not_equal(sl_sql_commit(f->c), SL_SQL_OK);
    assert_int_equal(sl_sql_in_transaction(f->c), 0);
    sl_sql_stmt *st = prep(f->c, "SELECT count(*) FROM t");
    step_is(st, f->c, SL_SQL_ROW);
    assert_int_equal(sl_sql_col_int64(st, 0), 0);
    sl_sql_finalize(st);
    /* rollback of a good transaction */
    assert_int_equal(sl_sql_begin_write(f->c), SL_SQL_OK);
    exec_ok(f->c, "INSERT INTO t VALUES ('b')");
    assert_int_equal(sl_sql_rollback(f->c), SL_SQL_OK);
    st = prep(f->c, "SELECT count(*) FROM t");
    step_is(st, f->c, SL_SQL_ROW);
    assert_int_equal(sl_sql_col_int64(st, 0), 0);
    sl_sql_finalize(st);
}

typedef struct {
    const char *url;
    volatile int locked;
    int rc;
    int64_t seen;
} writer;

static void *second_writer(void *p) {
    writer *w = p;
    sl_error err;
    sl_sql *c = NULL;
    if (sl_sql_open(&c, w->url, &err) != SL_OK) {
        w->rc = -1;
        return NULL;
    }
    w->rc = sl_sql_begin_write(c); /* waits for the first writer's commit */
    __atomic_store_n(&w->locked, 1, __ATOMIC_SEQ_CST);
    sl_sql_stmt *st = NULL;
    if (w->rc == SL_SQL_OK && sl_sql_prepare(c, "SELECT count(*) FROM t", &st) == SL_SQL_OK &&
        sl_sql_step(st) == SL_SQL_ROW)
        w->seen = sl_sql_col_int64(st, 0);
    sl_sql_finalize(st);
    sl_sql_commit(c);
    sl_sql_close(c);
    return NULL;
}

static void sleep_ms(long ms) {
    struct timespec ts = {ms / 1000, (ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

static void test_writers_serialize(void **state) {
    fixture *f = *state;
    exec_ok(f->c, "CREATE TABLE t (k BIGINT)");
    assert_int_equal(sl_sql_begin_write(f->c), SL_SQL_OK);
    writer w = {.url = f->url, .seen = -1};
    pthread_t th;
    assert_int_equal(pthread_create(&th, NULL, second_writer, &w), 0);
    sleep_ms(400);
    /* the second writer is still waiting while the first holds the lock */
    assert_int_equal(__atomic_load_n(&w.locked, __ATOMIC_SEQ_CST), 0);
    exec_ok(f->c, "INSERT INTO t VALUES (1)");
    assert_int_equal(sl_sql_commit(f->c), SL_SQL_OK);
    pthread_join(th, NULL);
    assert_int_equal(w.rc, SL_SQL_OK);
    assert_int_equal(w.locked, 1);
    /* and it saw what the first wrote before it */
    assert_int_equal(w.seen, 1);
    /* readers do not wait for a writer */
    sl_error err;
    sl_sql *r = NULL;
    assert_int_equal(sl_sql_open(&r, f->url, &err), SL_OK);
    assert_int_equal(sl_sql_begin_write(f->c), SL_SQL_OK);
    assert_int_equal(sl_sql_begin_read(r), SL_SQL_OK);
    sl_sql_stmt *st = prep(r, "SELECT count(*) FROM t");
    step_is(st, r, SL_SQL_ROW);
    assert_int_equal(sl_sql_col_int64(st, 0), 1);
    sl_sql_finalize(st);
    assert_int_equal(sl_sql_commit(r), SL_SQL_OK);
    assert_int_equal(sl_sql_commit(f->c), SL_SQL_OK);
    sl_sql_close(r);
}

static int64_t count_rows(sl_sql *c) {
    sl_sql_stmt *st = prep(c, "SELECT count(*) FROM t");
    step_is(st, c, SL_SQL_ROW);
    int64_t n = sl_sql_col_int64(st, 0);
    sl_sql_finalize(st);
    return n;
}

static void test_read_snapshot(void **state) {
    fixture *f = *state;
    exec_ok(f->c, "CREATE TABLE t (k BIGINT); INSERT INTO t VALUES (1)");
    sl_error err;
    sl_sql *w = NULL;
    assert_int_equal(sl_sql_open(&w, f->url, &err), SL_OK);
    assert_int_equal(sl_sql_begin_read(f->c), SL_SQL_OK);
    assert_int_equal(count_rows(f->c), 1);
    exec_ok(w, "INSERT INTO t VALUES (2)"); /* committed meanwhile */
    assert_int_equal(count_rows(f->c), 1);  /* the snapshot does not see it */
    /* a read transaction refuses writes */
    assert_int_not_equal(sl_sql_exec(f->c, "INSERT INTO t VALUES (3)"), SL_SQL_OK);
    assert_int_equal(sl_sql_rollback(f->c), SL_SQL_OK);
    assert_int_equal(count_rows(f->c), 2);
    sl_sql_close(w);
}

/* sl_sql_send: statements sent together (libpq's pipeline mode, with the
 * read transaction's BEGIN), read in any order, prepared on their second
 * run as before; one failing makes those sent after it fail with its
 * message; a sent statement reset unread; autocommit statements sent
 * together; the read's rollback not waited for, the next command fine. */
static void test_pipeline(void **state) {
    fixture *f = *state;
    exec_ok(f->c, "CREATE TABLE t (k BIGINT); INSERT INTO t VALUES (1), (2), (3)");
    sl_error err;
    sl_sql *w = NULL;
    assert_int_equal(sl_sql_open(&w, f->url, &err), SL_OK);
    sl_sql_stmt *a = prep(f->c, "SELECT count(*) FROM t WHERE k > ?1");
    sl_sql_stmt *b = prep(f->c, "SELECT k FROM t WHERE k > ?1 ORDER BY k");
    for (int run = 0; run < 3; run++) { /* the second run prepares both */
        assert_int_equal(sl_sql_begin_read(f->c), SL_SQL_OK);
        assert_int_equal(sl_sql_in_transaction(f->c), 1);
        assert_int_equal(sl_sql_bind_int64(a, 1, 1), SL_SQL_OK);
        assert_int_equal(sl_sql_bind_int64(b, 1, 1), SL_SQL_OK);
        assert_int_equal(sl_sql_send(a), SL_SQL_OK);
        assert_int_equal(sl_sql_send(b), SL_SQL_OK);
        int64_t want = 2 + run; /* k > 1 among 1..3+run */
        step_is(b, f->c, SL_SQL_ROW); /* b first: both were read at once */
        assert_int_equal(sl_sql_col_int64(b, 0), 2);
        int64_t nb = 1;
        while (sl_sql_step(b) == SL_SQL_ROW)
            nb++;
        assert_int_equal(nb, want);
        step_is(a, f->c, SL_SQL_ROW);
        assert_int_equal(sl_sql_col_int64(a, 0), want);
        step_is(a, f->c, SL_SQL_DONE);
        /* one snapshot: a row committed now is not seen by the next
         * statement of the same read */
        char sql[64];
        snprintf(sql, sizeof sql, "INSERT INTO t VALUES (%d)", 4 + run);
        exec_ok(w, sql);
        sl_sql_reset(a);
        assert_int_equal(sl_sql_bind_int64(a, 1, 1), SL_SQL_OK);
        step_is(a, f->c, SL_SQL_ROW);
        assert_int_equal(sl_sql_col_int64(a, 0), want);
        sl_sql_reset(a);
        sl_sql_reset(b);
        assert_int_equal(sl_sql_rollback(f->c), SL_SQL_OK);
        assert_int_equal(sl_sql_in_transaction(f->c), 0);
    }
    assert_true(prepared_on_server(f->c) >= 2);
    assert_int_equal(count_rows(f->c), 6); /* right after the rollback not waited for */
    /* a read that ran nothing ends without a word to the server */
    assert_int_equal(sl_sql_begin_read(f->c), SL_SQL_OK);
    assert_int_equal(sl_sql_rollback(f->c), SL_SQL_OK);
    assert_int_equal(sl_sql_begin_read(f->c), SL_SQL_OK);
    assert_int_equal(sl_sql_commit(f->c), SL_SQL_OK);
    assert_int_equal(sl_sql_in_transaction(f->c), 0);
    /* a failure: the statement sent after it fails with its message */
    sl_sql_stmt *bad = prep(f->c, "SELECT 1 / (k - k) FROM t");
    assert_int_equal(sl_sql_begin_read(f->c), SL_SQL_OK);
    assert_int_equal(sl_sql_bind_int64(a, 1, 0), SL_SQL_OK);
    assert_int_equal(sl_sql_send(bad), SL_SQL_OK);
    assert_int_equal(sl_sql_send(a), SL_SQL_OK);
    assert_int_not_equal(sl_sql_step(a), SL_SQL_ROW);
    assert_non_null(strstr(sl_sql_errmsg(f->c), "division by zero"));
    assert_int_not_equal(sl_sql_step(bad), SL_SQL_ROW);
    assert_non_null(strstr(sl_sql_errmsg(f->c), "division by zero"));
    assert_string_equal(sl_sql_errcode(f->c), "22012");
    sl_sql_reset(a);
    sl_sql_reset(bad);
    assert_int_equal(sl_sql_rollback(f->c), SL_SQL_OK);
    assert_int_equal(count_rows(f->c), 6);
    /* sent, then reset unread: its result is dropped, the next is right */
    assert_int_equal(sl_sql_bind_int64(a, 1, 5), SL_SQL_OK);
    assert_int_equal(sl_sql_send(a), SL_SQL_OK);
    sl_sql_reset(a);
    assert_int_equal(sl_sql_bind_int64(a, 1, 4), SL_SQL_OK);
    step_is(a, f->c, SL_SQL_ROW);
    assert_int_equal(sl_sql_col_int64(a, 0), 2);
    sl_sql_reset(a);
    /* autocommit statements sent together: each stored */
    sl_sql_stmt *i1 = prep(f->c, "INSERT INTO t VALUES (?1)");
    sl_sql_stmt *i2 = prep(f->c, "INSERT INTO t VALUES (?1) RETURNING k");
    assert_int_equal(sl_sql_bind_int64(i1, 1, 100), SL_SQL_OK);
    assert_int_equal(sl_sql_bind_int64(i2, 1, 101), SL_SQL_OK);
    assert_int_equal(sl_sql_send(i1), SL_SQL_OK);
    assert_int_equal(sl_sql_send(i2), SL_SQL_OK);
    step_is(i2, f->c, SL_SQL_ROW);
    assert_int_equal(sl_sql_col_int64(i2, 0), 101);
    step_is(i1, f->c, SL_SQL_DONE);
    assert_int_equal(sl_sql_changes(f->c), 1);
    assert_int_equal(count_rows(w), 8);
    sl_sql_finalize(i1);
    sl_sql_finalize(i2);
    sl_sql_finalize(bad);
    sl_sql_finalize(a);
    sl_sql_finalize(b);
    sl_sql_close(w);
}

static int64_t backend_pid(sl_sql *c) {
    sl_sql_stmt *st = prep(c, "SELECT pg_backend_pid()");
    step_is(st, c, SL_SQL_ROW);
    int64_t pid = sl_sql_col_int64(st, 0);
    sl_sql_finalize(st);
    return pid;
}

static void terminate(sl_sql *by, int64_t pid) {
    sl_sql_stmt *st = prep(by, "SELECT pg_terminate_backend(?1::int)");
    sl_sql_bind_int64(st, 1, pid);
    step_is(st, by, SL_SQL_ROW);
    sl_sql_finalize(st);
    sleep_ms(100);
}

static void test_lost_connection(void **state) {
    fixture *f = *state;
    exec_ok(f->c, "CREATE TABLE t (k BIGINT)");
    sl_error err;
    sl_sql *other = NULL;
    assert_int_equal(sl_sql_open(&other, f->url, &err), SL_OK);
    /* outside a transaction: the statement that meets the closed connection
     * fails, the next one runs on a new connection with the same settings
     * (and a statement prepared on the old one is prepared again) */
    sl_sql_stmt *ins = prep(f->c, "INSERT INTO t VALUES (?1)");
    for (int k = 0; k < 2; k++) { /* the second run prepares it */
        sl_sql_reset(ins);
        sl_sql_bind_int64(ins, 1, 10);
        step_is(ins, f->c, SL_SQL_DONE);
    }
    exec_ok(f->c, "DELETE FROM t");
    int64_t pid = backend_pid(f->c);
    terminate(other, pid);
    assert_int_not_equal(sl_sql_exec(f->c, "INSERT INTO t VALUES (1)"), SL_SQL_OK);
    exec_ok(f->c, "INSERT INTO t VALUES (2)");
    sl_sql_reset(ins);
    sl_sql_bind_int64(ins, 1, 20);
    step_is(ins, f->c, SL_SQL_DONE);
    exec_ok(f->c, "DELETE FROM t WHERE k = 20");
    sl_sql_finalize(ins);
    assert_true(backend_pid(f->c) != pid);
    sl_sql_stmt *st = prep(f->c, "SHOW extra_float_digits");
    step_is(st, f->c, SL_SQL_ROW);
    assert_string_equal(sl_sql_col_text(st, 0), "3");
    sl_sql_finalize(st);
    /* inside one: nothing runs until the rollback (no half transaction
     * committed statement by statement), then all is well again */
    assert_int_equal(sl_sql_begin_write(f->c), SL_SQL_OK);
    exec_ok(f->c, "INSERT INTO t VALUES (3)");
    terminate(other, backend_pid(f->c));
    assert_int_not_equal(sl_sql_exec(f->c, "INSERT INTO t VALUES (4)"), SL_SQL_OK);
    assert_int_not_equal(sl_sql_exec(f->c, "INSERT INTO t VALUES (5)"), SL_SQL_OK);
    assert_int_equal(sl_sql_in_transaction(f->c), 1);
    assert_int_not_equal(sl_sql_commit(f->c), SL_SQL_OK);
    assert_int_equal(sl_sql_in_transaction(f->c), 0);
    assert_int_equal(count_rows(f->c), 1); /* only the 2 */
    /* a read whose statements are sent together (libpq's pipeline mode):
     * they fail, the rollback ends it, then a new connection serves */
    sl_sql_stmt *q1 = prep(f->c, "SELECT count(*) FROM t");
    sl_sql_stmt *q2 = prep(f->c, "SELECT k FROM t");
    assert_int_equal(sl_sql_begin_read(f->c), SL_SQL_OK);
    step_is(q1, f->c, SL_SQL_ROW);
    sl_sql_reset(q1);
    terminate(other, backend_pid(f->c));
    (void)sl_sql_send(q1);
    (void)sl_sql_send(q2);
    assert_int_not_equal(sl_sql_step(q2), SL_SQL_ROW);
    assert_int_not_equal(sl_sql_step(q1), SL_SQL_ROW);
    sl_sql_reset(q1);
    sl_sql_reset(q2);
    (void)sl_sql_rollback(f->c);
    assert_int_equal(sl_sql_in_transaction(f->c), 0);
    for (int k = 0; k < 2; k++) { /* the second prepares them on the new connection */
        assert_int_equal(sl_sql_begin_read(f->c), SL_SQL_OK);
        assert_int_equal(sl_sql_send(q1), SL_SQL_OK);
        assert_int_equal(sl_sql_send(q2), SL_SQL_OK);
        step_is(q1, f->c, SL_SQL_ROW);
        assert_int_equal(sl_sql_col_int64(q1, 0), 1);
        step_is(q2, f->c, SL_SQL_ROW);
        assert_int_equal(sl_sql_col_int64(q2, 0), 2);
        sl_sql_reset(q1);
        sl_sql_reset(q2);
        assert_int_equal(sl_sql_rollback(f->c), SL_SQL_OK);
    }
    sl_sql_finalize(q1);
    sl_sql_finalize(q2);
    sl_sql_close(other);
}

static void test_backup_and_messages(void **state) {
    fixture *f = *state;
    assert_int_equal(sl_sql_engine(f->c), SL_SQL_POSTGRES);
    assert_int_equal(sl_sql_target_engine(f->url), SL_SQL_POSTGRES);
    assert_int_equal(sl_sql_backup_file(f->c, "/tmp/x.db"), SL_SQL_ERROR);
    assert_non_null(strstr(sl_sql_errmsg(f->c), "pg_dump"));
    /* a failed connection names the target with its password masked */
    const char *bad[] = {"postgresql://u:s3cret@/nodb?host=/nonexistent-sl&port=1",
                         "postgresql:///nodb?host=/nonexistent-sl&port=1&password=s3cret"};
    for (int k = 0; k < 2; k++) {
        sl_error err;
        sl_sql *c = (sl_sql *)&err; /* must come back NULL */
        assert_int_not_equal(sl_sql_open(&c, bad[k], &err), SL_OK);
        assert_null(c);
        assert_null(strstr(err.message, "s3cret"));
        assert_non_null(strstr(err.message, "***"));
        assert_non_null(strstr(err.message, "nodb"));
    }
    char ts[32];
    sl_sql_now_iso(ts, sizeof ts);
    /* the schema's default timestamps have the format of sl_sql_now_iso */
    sl_sql_stmt *st = prep(f->c, "SELECT to_char(now() AT TIME ZONE 'UTC',"
                                 " 'YYYY-MM-DD\"T\"HH24:MI:SS.MS\"Z\"')");
    step_is(st, f->c, SL_SQL_ROW);
    assert_int_equal(strlen(sl_sql_col_text(st, 0)), strlen(ts));
    assert_memory_equal(sl_sql_col_text(st, 0), ts, 11); /* same day (UTC), give or take midnight */
    sl_sql_finalize(st);
}

int main(void) {
    if (!(base_url = pg_test_url("test_sql_pg")))
        return pg_test_missing();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_placeholders, setup, teardown),
        cmocka_unit_test_setup_teardown(test_integers_and_nulls, setup, teardown),
        cmocka_unit_test_setup_teardown(test_doubles_bit_exact, setup, teardown),
        cmocka_unit_test_setup_teardown(test_text_and_blobs, setup, teardown),
        cmocka_unit_test_setup_teardown(test_constraints_and_changes, setup, teardown),
        cmocka_unit_test_setup_teardown(test_storage_errors, setup, teardown),
        cmocka_unit_test_setup_teardown(test_failed_transaction_stores_nothing, setup, teardown),
        cmocka_unit_test_setup_teardown(test_writers_serialize, setup, teardown),
        cmocka_unit_test_setup_teardown(test_read_snapshot, setup, teardown),
        cmocka_unit_test_setup_teardown(test_pipeline, setup, teardown),
        cmocka_unit_test_setup_teardown(test_lost_connection, setup, teardown),
        cmocka_unit_test_setup_teardown(test_backup_and_messages, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
