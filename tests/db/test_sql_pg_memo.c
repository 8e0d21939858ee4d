/* test_sql_pg_memo.c: PostgreSQL's data version (migration 18, db/db.c's
 * read_hold_pg), which the connection memo (sl_db_memo_*, the server's kept
 * answers) is checked against: every kind of write made outside db/, by a
 * plain SQL connection (INSERT, UPDATE, DELETE, TRUNCATE, several
 * statements in one transaction), makes the memo miss, and a rolled-back
 * one or a write to a table no kept answer reads does not; the counter
 * moves once per transaction and its row is taken only at commit (a writer
 * waiting on another's open transaction would be a new lock); every table
 * has the trigger but the listed ones (a new table without it fails
 * here); migration 18 on an existing database with data; a role with no
 * right on data_version still writes, and is seen. Needs SL_TEST_PG
 * (skips without, fails under CI=true). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "pg_test.h"
#include "sl_db.h"
#include "sql.h"

static const char *base_url;

/* the tables no kept answer reads (migration 18 leaves them untriggered),
 * and the version's own */
static const char *const untriggered[] = {"sessions",          "tokens",         "login_failures",
                                          "servers",           "uploads",        "upload_parts",
                                          "idempotency",       "audit",          "jobs",
                                          "job_batches",       "schema_version", "data_version",
                                          "data_version_bumps"};

typedef struct {
    char name[64];
    char url[1024];
    sl_db *db;   /* through db/, as the server */
    sl_sql *raw; /* plain SQL, as psql */
} fixture;

static int setup(void **state) {
    fixture *f = calloc(1, sizeof *f);
    if (!f ||
        pg_test_create(base_url, "sl_memotest", f->name, sizeof f->name, f->url, sizeof f->url))
        return -1;
    sl_error err;
    if (sl_db_open(&f->db, f->url, &err) != SL_OK || sl_sql_open(&f->raw, f->url, &err) != SL_OK) {
        fprintf(stderr, "open %s: %s\n", f->name, err.message);
        return -1;
    }
    *state = f;
    return 0;
}

static int teardown(void **state) {
    fixture *f = *state;
    sl_db_close(f->db);
    sl_sql_close(f->raw);
    pg_test_drop(base_url, f->name);
    free(f);
    return 0;
}

static void exec_ok(sl_sql *c, const char *sql) {
    int rc = sl_sql_exec(c, sql);
    if (rc != SL_SQL_OK)
        fail_msg("%s: %s", sql, sl_sql_errmsg(c));
}

static int64_t one_int(sl_sql *c, const char *sql) {
    sl_sql_stmt *st = NULL;
    assert_int_equal(sl_sql_prepare(c, sql, &st), SL_SQL_OK);
    if (sl_sql_step(st) != SL_SQL_ROW)
        fail_msg("%s: %s", sql, sl_sql_errmsg(c));
    int64_t v = sl_sql_col_int64(st, 0);
    sl_sql_finalize(st);
    return v;
}

static int64_t counter(fixture *f) {
    return one_int(f->raw, "SELECT v FROM data_version");
}

static int count_cb(void *ctx, const sl_db_subject *s) {
    (void)s;
    ++*(int *)ctx;
    return 0;
}

/* keep "k" = "v" in a held read, as the server keeps an answer */
static void keep(sl_db *db) {
    sl_error err;
    assert_int_equal(sl_db_read_hold(db, &err), SL_OK);
    assert_int_equal(sl_db_read_held(db), 1);
    assert_int_equal(sl_db_memo_put(db, "k", 1, "v", 1), 1);
    sl_db_read_release(db);
}

static int kept(sl_db *db) {
    sl_error err;
    assert_int_equal(sl_db_read_hold(db, &err), SL_OK);
    const char *v = NULL;
    size_t n = 0;
    int hit = sl_db_memo_get(db, "k", 1, &v, &n);
    if (hit)
        assert_true(n == 1 && v[0] == 'v');
    sl_db_read_release(db);
    return hit;
}

/* after sql (plain SQL, another connection): is the kept value still found? */
static int kept_after(fixture *f, const char *sql) {
    keep(f->db);
    assert_int_equal(kept(f->db), 1); /* nothing written: found again */
    exec_ok(f->raw, sql);
    return kept(f->db);
}

static void test_writes_seen(void **state) {
    fixture *f = *state;
    assert_int_equal(kept_after(f, "INSERT INTO subjects (code) VALUES ('S-1')"), 0);
    assert_int_equal(kept_after(f, "UPDATE subjects SET name = 'n' WHERE code = 'S-1'"), 0);
    assert_int_equal(kept_after(f, "INSERT INTO trials (subject_id, condition)"
                                   " SELECT id, 'overground' FROM subjects"),
                     0);
    assert_int_equal(kept_after(f, "INSERT INTO trial_tags (trial_id, tag)"
                                   " SELECT id, 'a' FROM trials"),
                     0);
    assert_int_equal(kept_after(f, "TRUNCATE trial_tags"), 0);
    assert_int_equal(kept_after(f, "DELETE FROM trials"), 0);
    assert_int_equal(kept_after(f, "INSERT INTO users (name, role, pw_hash)"
                                   " VALUES ('u', 'viewer', 'x')"),
                     0); /* `strikelab user add`: the open-mode count */
    /* not written: a rolled-back transaction, a rolled-back savepoint, a
     * read, a table no kept answer reads */
    assert_int_equal(kept_after(f, "BEGIN; UPDATE subjects SET name = 'm'; ROLLBACK"), 1);
    assert_int_equal(kept_after(f, "BEGIN; SAVEPOINT a; UPDATE subjects SET name = 'm';"
                                   " ROLLBACK TO a; COMMIT"),
                     1);
    assert_int_equal(kept_after(f, "SELECT count(*) FROM strikes"), 1);
    assert_int_equal(kept_after(f, "DELETE FROM login_failures"), 1);
    /* a savepoint rolled back after the transaction was noted: the write
     * kept before it still moves the counter */
    assert_int_equal(kept_after(f, "BEGIN; UPDATE subjects SET name = 'p'; SAVEPOINT a;"
                                   " UPDATE subjects SET name = 'q'; ROLLBACK TO a; COMMIT"),
                     0);
    assert_int_equal(kept_after(f, "BEGIN; SAVEPOINT a; UPDATE subjects SET name = 'r';"
                                   " ROLLBACK TO a; UPDATE subjects SET name = 's'; COMMIT"),
                     0);
    /* db/'s own writes, on this connection and on another */
    keep(f->db);
    sl_error err;
    sl_db_subject s = {.code = "S-2", .mass = 70, .height = 1.8};
    assert_int_equal(sl_db_subject_create(f->db, &s, NULL, &err), SL_OK);
    assert_int_equal(kept(f->db), 0);
    sl_db *other = NULL;
    assert_int_equal(sl_db_open(&other, f->url, &err), SL_OK);
    keep(f->db);
    sl_db_subject s3 = {.code = "S-3", .mass = 70, .height = 1.8};
    assert_int_equal(sl_db_subject_create(other, &s3, NULL, &err), SL_OK);
    assert_int_equal(kept(f->db), 0);
    sl_db_close(other);
    /* the version is read at the hold, the data in the snapshot after it:
     * a commit between the two is in the data, and the next hold misses */
    assert_int_equal(sl_db_read_hold(f->db, &err), SL_OK);
    exec_ok(f->raw, "UPDATE subjects SET name = 'between' WHERE code = 'S-2'");
    int64_t total = 0;
    int n = 0;
    assert_int_equal(sl_db_subject_list(f->db, "between", 10, 0, &total, count_cb, &n, &err),
                     SL_OK);
    assert_int_equal(total, 1);
    assert_int_equal(sl_db_memo_put(f->db, "k", 1, "v", 1), 1);
    sl_db_read_release(f->db);
    assert_int_equal(kept(f->db), 0);
}

/* once per transaction, whatever it wrote; nothing left in
 * data_version_bumps; the row taken at commit only */
static void test_counter(void **state) {
    fixture *f = *state;
    int64_t v0 = counter(f);
    exec_ok(f->raw, "BEGIN; INSERT INTO subjects (code) VALUES ('A'); INSERT INTO subjects (code)"
                    " VALUES ('B'); UPDATE subjects SET name = 'x'; DELETE FROM subjects WHERE"
                    " code = 'B'; TRUNCATE trial_tags; COMMIT");
    assert_int_equal(counter(f), v0 + 1);
    exec_ok(f->raw, "INSERT INTO subjects (code) VALUES ('C')");
    assert_int_equal(counter(f), v0 + 2);
    assert_int_equal(one_int(f->raw, "SELECT count(*) FROM data_version_bumps"), 0);
    /* a cascade: the statements on the child tables queue their triggers
     * before the parent's runs; still one move */
    exec_ok(f->raw, "INSERT INTO trials (subject_id, condition) SELECT id, 'overground' FROM"
                    " subjects WHERE code = 'C'");
    exec_ok(f->raw, "INSERT INTO trial_tags (trial_id, tag) SELECT id, 't' FROM trials");
    v0 += 2;
    assert_int_equal(counter(f), v0 + 2);
    exec_ok(f->raw, "DELETE FROM trials");
    assert_int_equal(counter(f), v0 + 3);
    assert_int_equal(one_int(f->raw, "SELECT count(*) FROM trial_tags"), 0);
    /* a writer whose transaction stays open does not hold back another */
    sl_sql *b = NULL;
    sl_error err;
    assert_int_equal(sl_sql_open(&b, f->url, &err), SL_OK);
    exec_ok(f->raw, "BEGIN; INSERT INTO subjects (code) VALUES ('D')");
    exec_ok(b, "SET lock_timeout = '2s'");
    exec_ok(b, "INSERT INTO subjects (code) VALUES ('E')"); /* waits for nothing */
    assert_int_equal(one_int(b, "SELECT v FROM data_version"), v0 + 4);
    exec_ok(f->raw, "COMMIT");
    assert_int_equal(counter(f), v0 + 5);
    sl_sql_close(b);
}

static int untriggered_table(const char *t) {
    for (size_t i = 0; i < sizeof untriggered / sizeof *untriggered; i++)
        if (!strcmp(t, untriggered[i]))
            return 1;
    return 0;
}

static void check_triggers(sl_sql *c) {
    sl_sql_stmt *st = NULL;
    assert_int_equal(
        sl_sql_prepare(c,
                       "SELECT c.relname, EXISTS (SELECT 1 FROM pg_trigger g WHERE g.tgrelid ="
                       " c.oid AND g.tgname = 'data_version' AND g.tgenabled <> 'D')"
                       " FROM pg_class c WHERE c.relkind IN ('r', 'p')"
                       " AND c.relnamespace = current_schema()::regnamespace ORDER BY 1",
                       &st),
        SL_SQL_OK);
    int n = 0, rc;
    while ((rc = sl_sql_step(st)) == SL_SQL_ROW) {
        const char *t = sl_sql_col_text(st, 0);
        int has = (int)sl_sql_col_int64(st, 1);
        if (has == untriggered_table(t))
            fail_msg("table %s %s the data_version trigger: every table a kept answer may read "
                     "needs it (migration 18), the others are listed in db/migrations.c",
                     t, has ? "has" : "lacks");
        n++;
    }
    assert_int_equal(rc, SL_SQL_DONE);
    sl_sql_finalize(st);
    assert_true(n > 20);
}

static void test_every_table_triggered(void **state) {
    fixture *f = *state;
    check_triggers(f->raw);
}

/* migration 18 on a database at 17 with data in it */
static void test_migration_on_existing_database(void **state) {
    fixture *f = *state;
    exec_ok(f->raw, "INSERT INTO subjects (code) VALUES ('OLD')");
    sl_db_close(f->db);
    f->db = NULL;
    exec_ok(f->raw, "BEGIN;"
                    "DO $$ DECLARE t TEXT; BEGIN FOR t IN SELECT c.relname FROM pg_trigger g"
                    " JOIN pg_class c ON c.oid = g.tgrelid WHERE g.tgname = 'data_version' LOOP"
                    " EXECUTE format('DROP TRIGGER data_version ON %I', t); END LOOP; END $$;"
                    "DROP TABLE data_version_bumps; DROP TABLE data_version;"
                    "DROP FUNCTION data_version_note(); DROP FUNCTION data_version_bump();"
                    "UPDATE schema_version SET version = 17; COMMIT");
    sl_error err;
    if (sl_db_open(&f->db, f->url, &err) != SL_OK)
        fail_msg("migrating 17 -> 18: %s", err.message);
    assert_int_equal(sl_db_user_version(f->db), sl_db_schema_version());
    check_triggers(f->raw);
    assert_int_equal(one_int(f->raw, "SELECT count(*) FROM subjects WHERE code = 'OLD'"), 1);
    assert_int_equal(kept_after(f, "UPDATE subjects SET name = 'new' WHERE code = 'OLD'"), 0);
}

/* a role that may update subjects and nothing else (no right on
 * data_version): its writes go through, and move the version */
static void test_other_role_writes(void **state) {
    fixture *f = *state;
    char role[64], sql[256], url[1200];
    snprintf(role, sizeof role, "sl_memo_tool_%ld", (long)getpid());
    snprintf(sql, sizeof sql,
             "CREATE ROLE %s LOGIN; GRANT USAGE ON SCHEMA public TO %s;"
             " GRANT SELECT, UPDATE ON subjects TO %s",
             role, role, role);
    exec_ok(f->raw, sql);
    exec_ok(f->raw, "INSERT INTO subjects (code) VALUES ('R-1')");
    const char *at = strstr(f->url, "://"), *end = at ? strchr(at + 3, '@') : NULL;
    assert_non_null(end);
    snprintf(url, sizeof url, "%.*s%s%s", (int)(at + 3 - f->url), f->url, role, end);
    sl_sql *tool = NULL;
    sl_error err;
    assert_int_equal(sl_sql_open(&tool, url, &err), SL_OK);
    keep(f->db);
    assert_int_equal(kept(f->db), 1);
    int rc = sl_sql_exec(tool, "UPDATE subjects SET name = 'by the tool'");
    if (rc != SL_SQL_OK)
        fail_msg("the tool's update: %s", sl_sql_errmsg(tool));
    assert_int_equal(sl_sql_exec(tool, "SELECT v FROM data_version"), SL_SQL_ERROR); /* no right */
    sl_sql_close(tool);
    assert_int_equal(kept(f->db), 0);
    snprintf(sql, sizeof sql, "DROP OWNED BY %s; DROP ROLE %s", role, role);
    exec_ok(f->raw, sql);
}

int main(void) {
    if (!(base_url = pg_test_url("test_sql_pg_memo")))
        return pg_test_missing();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_writes_seen, setup, teardown),
        cmocka_unit_test_setup_teardown(test_counter, setup, teardown),
        cmocka_unit_test_setup_teardown(test_every_table_triggered, setup, teardown),
        cmocka_unit_test_setup_teardown(test_migration_on_existing_database, setup, teardown),
        cmocka_unit_test_setup_teardown(test_other_role_writes, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
