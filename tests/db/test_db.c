/* test_db.c: the lab database (db/): migrations and reopening, subjects and
 * their conflicts, trials with tags and filters, files kept byte for byte
 * with SHA-256 (FIPS 180-2 test vector), strikes with indicators, filters
 * and patches, rollback leaving nothing, users (argon2id), sessions,
 * tokens, anthropometrics round trip, backup and the integrity check.
 * Each test works in its own temporary folder; with SL_TEST_DB_ENGINE=pg
 * (ctest db/test_db_pg) on its own PostgreSQL database instead. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <sys/types.h>
#include <sys/wait.h>

#include <cmocka.h>
#include <sqlite3.h>

#include "pg_test.h"
#include "sl_db.h"
#include "sql.h"

char *mkdtemp(char *template); /* POSIX 2008, not declared under -std=c11 */

/* |a - b| <= tol (cmocka 1.1 has no double assertion) */
#define assert_near(a, b, tol) assert_true(fabs((double)(a) - (double)(b)) <= (tol))

/* SL_TEST_DB_ENGINE=pg (ctest db/test_db_pg): every test on a fresh
 * database of the SL_TEST_PG cluster instead of a SQLite file; the
 * SQLite-only tests (migrations of old files, triggers, the file backup)
 * skip there */
/* what migration 13 adds to indicators, taken off again */
#define UNDO_13                                                                                    \
    "ALTER TABLE indicators DROP COLUMN upper_body_estimated;"                                     \
    "ALTER TABLE indicators DROP COLUMN tc_lo;"                                                    \
    "ALTER TABLE indicators DROP COLUMN tc_hi;"                                                    \
    "ALTER TABLE indicators DROP COLUMN meff_lo;"                                                  \
    "ALTER TABLE indicators DROP COLUMN meff_hi;"                                                  \
    "ALTER TABLE indicators DROP COLUMN muc_lo;"                                                   \
    "ALTER TABLE indicators DROP COLUMN muc_hi;"
/* what migrations 14 to 17 add to strikes and trials, taken off again (an
 * older schema made again; each test drops what came before) */
#define UNDO_14_TO_17                                                                              \
    "ALTER TABLE strikes DROP COLUMN si_origin;"                                                   \
    "ALTER TABLE strikes DROP COLUMN si_raw;"                                                      \
    "ALTER TABLE strikes DROP COLUMN si_lo;"                                                       \
    "ALTER TABLE strikes DROP COLUMN si_hi;"                                                       \
    "ALTER TABLE strikes DROP COLUMN gates;"                                                       \
    "ALTER TABLE strikes DROP COLUMN gate_text;"                                                   \
    "ALTER TABLE strikes DROP COLUMN velocity_resolved;"                                           \
    "ALTER TABLE strikes DROP COLUMN accepted;"                                                    \
    "ALTER TABLE trials DROP COLUMN settings;"                                                     \
    "ALTER TABLE strikes DROP COLUMN foot_strike_angle_deg;"                                       \
    "ALTER TABLE strikes DROP COLUMN file_event_onset;"

static const char *pg_base;
#define SQLITE_ONLY()                                                                              \
    do {                                                                                           \
        if (pg_base)                                                                               \
            skip();                                                                                \
    } while (0)

typedef struct {
    char dir[64];
    char path[1024]; /* the file, or the PostgreSQL URL */
    char pgname[64];
    sl_db *db;
} fixture;

static int setup(void **state) {
    fixture *f = calloc(1, sizeof *f);
    snprintf(f->dir, sizeof f->dir, "/tmp/sl-dbtest-XXXXXX");
    if (!f || !mkdtemp(f->dir))
        return -1;
    snprintf(f->path, sizeof f->path, "%s/lab.db", f->dir);
    if (pg_base &&
        pg_test_create(pg_base, "sl_dbtest", f->pgname, sizeof f->pgname, f->path, sizeof f->path))
        return -1;
    sl_error err;
    if (sl_db_open(&f->db, f->path, &err) != SL_OK) {
        fprintf(stderr, "open: %s\n", err.message);
        return -1;
    }
    *state = f;
    return 0;
}

static int teardown(void **state) {
    fixture *f = *state;
    sl_db_close(f->db);
    if (pg_base)
        pg_test_drop(pg_base, f->pgname);
    char cmd[160];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", f->dir);
    if (system(cmd) != 0)
        fprintf(stderr, "could not remove %s\n", f->dir);
    free(f);
    return 0;
}

static int64_t subject(sl_db *db, const char *code) {
    sl_db_subject s = {
        .code = code, .name = "n", .sex = "", .notes = "", .mass = NAN, .height = NAN};
    int64_t id = 0;
    sl_error err;
    assert_int_equal(sl_db_subject_create(db, &s, &id, &err), SL_OK);
    assert_true(id > 0);
    return id;
}

static int64_t trial(sl_db *db, int64_t subject_id, const char *tag) {
    sl_db_trial t = {.subject_id = subject_id,
                     .condition = "overground",
                     .belt_speed = NAN,
                     .footwear = "",
                     .pattern = "",
                     .notes = "",
                     .ntags = tag ? 1 : 0,
                     .tags = {tag}};
    int64_t id = 0;
    sl_error err;
    assert_int_equal(sl_db_trial_create(db, &t, &id, &err), SL_OK);
    return id;
}

static void test_migrations(void **state) {
    SQLITE_ONLY();
    fixture *f = *state;
    assert_int_equal(sl_db_user_version(f->db), sl_db_schema_version());
    /* reopening applies nothing and keeps the data */
    int64_t id = subject(f->db, "KEEP");
    sl_db_close(f->db);
    sl_error err;
    assert_int_equal(sl_db_open(&f->db, f->path, &err), SL_OK);
    int64_t found = 0;
    assert_int_equal(sl_db_subject_find(f->db, "KEEP", &found, &err), SL_OK);
    assert_int_equal(found, id);
    /* a database from a newer strikelab is refused with a clear message */
    sqlite3 *h;
    assert_int_equal(sqlite3_open(f->path, &h), SQLITE_OK);
    assert_int_equal(sqlite3_exec(h, "PRAGMA user_version = 999", NULL, NULL, NULL), SQLITE_OK);
    sqlite3_close(h);
    sl_db *newer = NULL;
    assert_int_equal(sl_db_open(&newer, f->path, &err), SL_ERANGE);
    assert_null(newer);
    assert_non_null(strstr(err.message, "newer"));
    /* a version-1 database (the indexes of migration 2, the tables of 3
     * and 4, the columns of 5, 6 and 7 absent) is brought up to date on open,
     * keeping its rows */
    assert_int_equal(sqlite3_open(f->path, &h), SQLITE_OK);
    assert_int_equal(
        sqlite3_exec(
            h,
            "DROP INDEX strikes_excluded; DROP INDEX strikes_pattern;"
            "DROP INDEX strikes_si; DROP INDEX strikes_foot;"
            "DROP INDEX trials_created; DROP TABLE upload_parts;"
            "DROP TABLE uploads; DROP TABLE login_failures;"
            "ALTER TABLE tokens DROP COLUMN expires;"
            "ALTER TABLE trials DROP COLUMN kind;"
            "ALTER TABLE strikes DROP COLUMN si_sd;"
            "DROP TABLE trial_marker_maps; DROP TABLE marker_maps;"
            "DROP TABLE strike_ids; DROP TABLE strike_edits;"
            "DROP TABLE idempotency; DROP INDEX trial_files_sha256;"
            "ALTER TABLE strikes DROP COLUMN edited;"
            "DROP TABLE jobs; DROP TABLE job_batches; DROP TABLE servers;" UNDO_13 UNDO_14_TO_17
            "PRAGMA user_version = 1;",
            NULL, NULL, NULL),
        SQLITE_OK);
    sqlite3_close(h);
    assert_int_equal(sl_db_open(&newer, f->path, &err), SL_OK);
    assert_int_equal(sl_db_user_version(newer), sl_db_schema_version());
    assert_int_equal(sl_db_subject_find(newer, "KEEP", &found, &err), SL_OK);
    assert_int_equal(found, id);
    sl_db_close(newer);
    assert_int_equal(sqlite3_open(f->path, &h), SQLITE_OK);
    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(h,
                                        "SELECT count(*) FROM sqlite_schema WHERE name = "
                                        "'strikes_si'",
                                        -1, &st, NULL),
                     SQLITE_OK);
    assert_int_equal(sqlite3_step(st), SQLITE_ROW);
    assert_int_equal(sqlite3_column_int(st, 0), 1);
    sqlite3_finalize(st);
    sqlite3_close(h);
}

static int count_cb(void *ctx, const sl_db_subject *s) {
    (void)s;
    ++*(int *)ctx;
    return 0;
}

static int64_t subject_total(sl_db *db) {
    int n = 0;
    int64_t total = -1;
    sl_error err;
    assert_int_equal(sl_db_subject_list(db, NULL, 10, 0, &total, count_cb, &n, &err), SL_OK);
    return total;
}

/* A held read (the open-mode check's, http_auth.c): the reads after it see
 * its snapshot (SQLite: taken at the hold; PostgreSQL: at its first read),
 * and a write ends it first, so it succeeds and sees the other connection's
 * row. */
static void test_read_hold(void **state) {
    fixture *f = *state;
    sl_error err;
    sl_db *other;
    assert_int_equal(sl_db_open(&other, f->path, &err), SL_OK);
    assert_int_equal(sl_db_read_hold(f->db, &err), SL_OK);
    assert_int_equal(subject_total(f->db), 0);
    subject(other, "B-1");
    assert_int_equal(subject_total(f->db), 0); /* the held snapshot */
    subject(f->db, "A-1");                                   /* a write: the hold ends first */
    assert_int_equal(subject_total(f->db), 2);
    sl_db_read_release(f->db); /* nothing held any more: no effect */
    assert_int_equal(sl_db_read_hold(f->db, &err), SL_OK);
    assert_int_equal(subject_total(f->db), 2);
    assert_int_equal(sl_db_begin(f->db, &err), SL_OK); /* a transaction ends it too */
    assert_int_equal(sl_db_commit(f->db, &err), SL_OK);
    assert_int_equal(sl_db_read_hold(f->db, &err), SL_OK);
    sl_db_read_release(f->db);
    subject(other, "B-2");
    assert_int_equal(subject_total(f->db), 3); /* released: the latest */
    sl_db_close(other);
}

/* The memo of a connection (sl_db_memo_*, the server's kept answers): found
 * again only in a held snapshot with nothing committed since, by this
 * connection, another one or another process (PostgreSQL: a connection
 * writing plain SQL, not through db/); nothing kept from a snapshot a
 * write ended. */
static int memo_has(sl_db *db, const char *key, const char *want) {
    sl_error err;
    assert_int_equal(sl_db_read_hold(db, &err), SL_OK);
    const char *v = NULL;
    size_t n = 0;
    int hit = sl_db_memo_get(db, key, strlen(key), &v, &n);
    if (hit)
        assert_memory_equal(v, want, strlen(want) + 1); /* NUL-terminated */
    if (hit)
        assert_int_equal(n, strlen(want));
    sl_db_read_release(db);
    return hit;
}

static void memo_put(sl_db *db, const char *key, const char *val) {
    sl_error err;
    assert_int_equal(sl_db_read_hold(db, &err), SL_OK);
    assert_int_equal(sl_db_memo_put(db, key, strlen(key), val, strlen(val)), 1);
    sl_db_read_release(db);
}

static void test_read_memo(void **state) {
    fixture *f = *state;
    sl_error err;
    sl_db *other;
    assert_int_equal(sl_db_open(&other, f->path, &err), SL_OK);
    assert_int_equal(memo_has(f->db, "k", "v1"), 0);
    memo_put(f->db, "k", "v1");
    assert_int_equal(memo_has(f->db, "k", "v1"), 1);
    assert_int_equal(memo_has(f->db, "k", "v1"), 1);
    assert_int_equal(memo_has(f->db, "kk", "v1"), 0); /* another key */
    subject_total(other);                             /* a read elsewhere changes nothing */
    assert_int_equal(memo_has(f->db, "k", "v1"), 1);
    subject(other, "B-1"); /* another connection's commit */
    assert_int_equal(memo_has(f->db, "k", "v1"), 0);
    memo_put(f->db, "k", "v2");
    assert_int_equal(memo_has(f->db, "k", "v2"), 1);
    subject(f->db, "A-1"); /* this connection's own commit */
    assert_int_equal(memo_has(f->db, "k", "v2"), 0);
    memo_put(f->db, "k", "v3");
    assert_int_equal(memo_has(f->db, "k", "v3"), 1);
    if (pg_base) { /* plain SQL on a connection of its own */
        sl_sql *h = NULL;
        assert_int_equal(sl_sql_open(&h, f->path, &err), SL_OK);
        assert_int_equal(
            sl_sql_exec(h, "UPDATE subjects SET name = 'changed' WHERE code = 'A-1'"), SL_SQL_OK);
        sl_sql_close(h);
    }
    pid_t pid = pg_base ? -1 : fork(); /* another process's commit, through SQLite alone */
    if (pid == 0) {
        sqlite3 *h;
        int ok = sqlite3_open(f->path, &h) == SQLITE_OK &&
                 sqlite3_busy_timeout(h, 5000) == SQLITE_OK &&
                 sqlite3_exec(h, "UPDATE subjects SET name = 'changed' WHERE code = 'A-1'", NULL,
                              NULL, NULL) == SQLITE_OK;
        sqlite3_close(h);
        _exit(ok ? 0 : 1);
    }
    if (!pg_base) {
        int status = -1;
        assert_true(pid > 0 && waitpid(pid, &status, 0) == pid);
        assert_int_equal(status, 0);
    }
    assert_int_equal(memo_has(f->db, "k", "v3"), 0);
    /* a write inside the held snapshot ends it: nothing is kept from it */
    assert_int_equal(sl_db_read_hold(f->db, &err), SL_OK);
    subject(f->db, "A-2");
    assert_int_equal(sl_db_read_held(f->db), 0);
    assert_int_equal(sl_db_memo_put(f->db, "k", 1, "v4", 2), 0);
    assert_int_equal(memo_has(f->db, "k", "v4"), 0);
    /* and without a held snapshot neither */
    assert_int_equal(sl_db_memo_put(f->db, "k", 1, "v5", 2), 0);
    sl_db_close(other);
}

static void test_subjects(void **state) {
    fixture *f = *state;
    sl_error err;
    int64_t a = subject(f->db, "A-1");
    sl_db_subject dup = {.code = "A-1"};
    assert_int_equal(sl_db_subject_create(f->db, &dup, NULL, &err), SL_DB_ECONFLICT);
    assert_string_equal(err.field, "code");
    sl_db_subject nasty = {
        .code = "x'); DROP TABLE subjects;--", .name = "%_", .mass = 70, .height = 1.8};
    int64_t b = 0;
    assert_int_equal(sl_db_subject_create(f->db, &nasty, &b, &err), SL_OK);
    int n = 0;
    int64_t total = 0;
    assert_int_equal(sl_db_subject_list(f->db, "%", 10, 0, &total, count_cb, &n, &err), SL_OK);
    assert_int_equal(total, 1); /* "%" is matched literally: only the name "%_" */
    n = 0;
    assert_int_equal(sl_db_subject_list(f->db, NULL, 10, 0, &total, count_cb, &n, &err), SL_OK);
    assert_int_equal(total, 2);
    assert_int_equal(n, 2);
    /* inside a write transaction the listing reads that transaction (it must
     * neither commit nor end it), and the rollback then removes the row */
    assert_int_equal(sl_db_begin(f->db, &err), SL_OK);
    sl_db_subject tmp = {.code = "T-1", .mass = NAN, .height = NAN};
    assert_int_equal(sl_db_subject_create(f->db, &tmp, NULL, &err), SL_OK);
    assert_int_equal(sl_db_subject_list(f->db, NULL, 1, 0, &total, count_cb, &n, &err), SL_OK);
    assert_int_equal(total, 3);
    assert_int_equal(sl_db_subject_list(f->db, NULL, 1, 0, &total, count_cb, &n, &err), SL_OK);
    sl_db_rollback(f->db);
    assert_int_equal(sl_db_subject_list(f->db, NULL, 10, 0, &total, count_cb, &n, &err), SL_OK);
    assert_int_equal(total, 2);
    sl_db_subject upd = {.code = "A-2", .mass = 60, .height = NAN};
    assert_int_equal(sl_db_subject_update(f->db, a, &upd, &err), SL_OK);
    assert_int_equal(sl_db_subject_update(f->db, 9999, &upd, &err), SL_ENOTFOUND);
    trial(f->db, a, NULL);
    assert_int_equal(sl_db_subject_delete(f->db, a, &err), SL_DB_ECONFLICT);
    assert_int_equal(sl_db_subject_delete(f->db, b, &err), SL_OK);
    assert_int_equal(sl_db_subject_delete(f->db, b, &err), SL_ENOTFOUND);
}

typedef struct {
    int n;
    char tags[256];
} trial_seen;

static int trial_cb(void *ctx, const sl_db_trial *t) {
    trial_seen *s = ctx;
    s->n++;
    snprintf(s->tags, sizeof s->tags, "%s", t->tags_json);
    return 0;
}

static void test_trials_and_tags(void **state) {
    fixture *f = *state;
    sl_error err;
    int64_t s = subject(f->db, "T-1");
    int64_t t1 = trial(f->db, s, "fatigue"), t2 = trial(f->db, s, "fresh");
    (void)t2;
    sl_db_trial_filter flt = {.tag = "fatigue"};
    trial_seen seen = {0};
    int64_t total = 0;
    assert_int_equal(sl_db_trial_list(f->db, &flt, &total, trial_cb, &seen, &err), SL_OK);
    assert_int_equal(total, 1);
    assert_string_equal(seen.tags, "[\"fatigue\"]");
    sl_db_trial bad = {.subject_id = 999, .condition = "overground"};
    assert_int_equal(sl_db_trial_create(f->db, &bad, NULL, &err), SL_ENOTFOUND);
    assert_string_equal(err.field, "subject_id");
    /* conditions are free text (migration 8), but never empty */
    sl_db_trial wrong = {.subject_id = s, .condition = ""};
    assert_int_not_equal(sl_db_trial_create(f->db, &wrong, NULL, &err), SL_OK);
    flt.tag = NULL;
    flt.sort = "nonsense";
    assert_int_equal(sl_db_trial_list(f->db, &flt, &total, trial_cb, &seen, &err), SL_EINVAL);
    assert_int_equal(sl_db_trial_set_result(f->db, t1, "analysed", "", "v1", "{}", "{}", &err),
                     SL_OK);
    assert_int_equal(sl_db_trial_set_result(f->db, t1, "bogus", "", NULL, NULL, NULL, &err),
                     SL_EINVAL);
    assert_int_equal(sl_db_trial_delete(f->db, t1, &err), SL_OK);
    assert_int_equal(sl_db_trial_delete(f->db, t1, &err), SL_ENOTFOUND);
}

typedef struct {
    char sha[65];
    size_t size;
    char first[4];
} file_seen;

static int file_cb(void *ctx, const sl_db_file *f, const void *data) {
    file_seen *s = ctx;
    snprintf(s->sha, sizeof s->sha, "%s", f->sha256);
    s->size = (size_t)f->size;
    if (data && f->size >= 3)
        memcpy(s->first, data, 3);
    return 0;
}

static void test_files(void **state) {
    fixture *f = *state;
    sl_error err;
    int64_t t = trial(f->db, subject(f->db, "F-1"), NULL);
    char sha[65];
    int64_t fid = 0;
    assert_int_equal(sl_db_file_add(f->db, t, "abc.csv", "abc", 3, &fid, sha, &err), SL_OK);
    /* FIPS 180-2, appendix B.1 */
    assert_string_equal(sha, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    assert_int_equal(sl_db_file_add(f->db, t, "abc.csv", "x", 1, NULL, NULL, &err),
                     SL_DB_ECONFLICT);
    assert_int_equal(sl_db_file_add(f->db, 9999, "x.csv", "x", 1, NULL, NULL, &err), SL_ENOTFOUND);
    file_seen seen = {0};
    assert_int_equal(sl_db_file_get(f->db, t, fid, file_cb, &seen, &err), SL_OK);
    assert_int_equal(seen.size, 3);
    assert_memory_equal(seen.first, "abc", 3);
    assert_int_equal(sl_db_file_get(f->db, t, fid + 1, file_cb, &seen, &err), SL_ENOTFOUND);
    /* binary with NUL bytes survives */
    unsigned char bin[256];
    for (int i = 0; i < 256; i++)
        bin[i] = (unsigned char)i;
    assert_int_equal(sl_db_file_add(f->db, t, "bin.c3d", bin, sizeof bin, &fid, NULL, &err), SL_OK);
    assert_int_equal(sl_db_file_get(f->db, t, fid, file_cb, &seen, &err), SL_OK);
    assert_int_equal(seen.size, 256);
}

static int64_t count_rows(fixture *f, const char *table) {
    sl_sql *h = NULL;
    sl_error err;
    assert_int_equal(sl_sql_open(&h, f->path, &err), SL_OK);
    char sql[96];
    snprintf(sql, sizeof sql, "SELECT count(*) FROM %s", table);
    sl_sql_stmt *st = NULL;
    assert_int_equal(sl_sql_prepare(h, sql, &st), SL_SQL_OK);
    assert_int_equal(sl_sql_step(st), SL_SQL_ROW);
    int64_t n = sl_sql_col_int64(st, 0);
    sl_sql_finalize(st);
    sl_sql_close(h);
    return n;
}

static void test_uploads(void **state) {
    fixture *f = *state;
    sl_error err;
    int64_t t = trial(f->db, subject(f->db, "U-1"), NULL);
    assert_int_equal(sl_db_file_add(f->db, t, "taken.c3d", "x", 1, NULL, NULL, &err), SL_OK);
    int64_t id = 0;
    /* what the first part can know: the trial and the name */
    assert_int_equal(sl_db_upload_start(f->db, 9999, "a.c3d", 0, &id, &err), SL_ENOTFOUND);
    assert_string_equal(err.field, "id");
    assert_int_equal(sl_db_upload_start(f->db, t, "taken.c3d", 0, &id, &err), SL_DB_ECONFLICT);
    assert_string_equal(err.field, "name");
    /* the same checks for a body held in memory: no row written */
    assert_int_equal(sl_db_upload_check(f->db, 9999, "a.c3d", &err), SL_ENOTFOUND);
    assert_string_equal(err.field, "id");
    assert_int_equal(sl_db_upload_check(f->db, t, "taken.c3d", &err), SL_DB_ECONFLICT);
    assert_string_equal(err.field, "name");
    assert_int_equal(sl_db_upload_check(f->db, t, "a.c3d", &err), SL_OK);
    assert_int_equal(count_rows(f, "uploads"), 0);
    assert_int_equal(sl_db_upload_start(f->db, t, "a.c3d", 0, &id, &err), SL_OK);
    assert_true(id > 0);
    /* parts of different sizes, binary, read back in arrival order */
    static unsigned char bytes[70000];
    for (size_t i = 0; i < sizeof bytes; i++)
        bytes[i] = (unsigned char)(i * 7 + i / 251);
    size_t cuts[] = {0, 1, 4096, 4097, 65536, sizeof bytes};
    for (size_t k = 0; k + 1 < sizeof cuts / sizeof cuts[0]; k++)
        assert_int_equal(
            sl_db_upload_append(f->db, id, bytes + cuts[k], cuts[k + 1] - cuts[k], &err), SL_OK);
    assert_int_equal(count_rows(f, "upload_parts"), 5);
    char *data = NULL;
    size_t n = 0;
    assert_int_equal(sl_db_upload_read(f->db, id, &data, &n, &err), SL_OK);
    assert_int_equal(n, sizeof bytes);
    assert_memory_equal(data, bytes, sizeof bytes);
    assert_int_equal(data[n], '\0');
    free(data);
    /* with a last part that is not staged: after the staged ones */
    assert_int_equal(sl_db_upload_read_tail(f->db, id, "xyz", 3, &data, &n, &err), SL_OK);
    assert_int_equal(n, sizeof bytes + 3);
    assert_memory_equal(data, bytes, sizeof bytes);
    assert_memory_equal(data + sizeof bytes, "xyz", 4);
    free(data);
    assert_int_equal(count_rows(f, "upload_parts"), 5);
    assert_int_equal(sl_db_upload_append(f->db, id + 1, "x", 1, &err), SL_ENOTFOUND);
    assert_int_equal(sl_db_upload_read(f->db, id + 1, &data, &n, &err), SL_ENOTFOUND);
    assert_null(data);
    /* discarding removes the row and its parts; twice is fine */
    assert_int_equal(sl_db_upload_discard(f->db, id, &err), SL_OK);
    assert_int_equal(sl_db_upload_discard(f->db, id, &err), SL_OK);
    assert_int_equal(count_rows(f, "upload_parts"), 0);
    /* a rolled-back discard keeps them (the upload's transaction failed) */
    assert_int_equal(sl_db_upload_start(f->db, t, "b.c3d", 0, &id, &err), SL_OK);
    assert_int_equal(sl_db_upload_append(f->db, id, "abc", 3, &err), SL_OK);
    assert_int_equal(sl_db_begin(f->db, &err), SL_OK);
    assert_int_equal(sl_db_upload_discard(f->db, id, &err), SL_OK);
    sl_db_rollback(f->db);
    assert_int_equal(sl_db_upload_read(f->db, id, &data, &n, &err), SL_OK);
    assert_int_equal(n, 3);
    free(data);
    /* a second upload, then the start-up sweep removes both */
    int64_t id2 = 0;
    assert_int_equal(sl_db_upload_start(f->db, t, "c.c3d", 0, &id2, &err), SL_OK);
    assert_int_equal(sl_db_upload_append(f->db, id2, "de", 2, &err), SL_OK);
    int64_t swept = 0;
    assert_int_equal(sl_db_upload_discard_all(f->db, &swept, &err), SL_OK);
    assert_int_equal(swept, 2);
    assert_int_equal(count_rows(f, "uploads") + count_rows(f, "upload_parts"), 0);
    /* deleting the trial removes an upload in progress */
    assert_int_equal(sl_db_upload_start(f->db, t, "d.c3d", 0, &id, &err), SL_OK);
    assert_int_equal(sl_db_upload_append(f->db, id, "fg", 2, &err), SL_OK);
    assert_int_equal(sl_db_trial_delete(f->db, t, &err), SL_OK);
    assert_int_equal(count_rows(f, "uploads") + count_rows(f, "upload_parts"), 0);
}

/* The SQLite WAL's size (0 if absent). */
static long wal_size(fixture *f) {
    char wal[1100];
    snprintf(wal, sizeof wal, "%s-wal", f->path);
    FILE *w = fopen(wal, "rb");
    if (!w)
        return 0;
    fseek(w, 0, SEEK_END);
    long n = ftell(w);
    fclose(w);
    return n;
}

/* A statement run on a connection of its own: the first column of its
 * first row as an integer (-1 if none). */
static int64_t side_int(fixture *f, const char *sql) {
    sqlite3 *h = NULL;
    assert_int_equal(sqlite3_open(f->path, &h), SQLITE_OK);
    sqlite3_stmt *st = NULL;
    assert_int_equal(sqlite3_prepare_v2(h, sql, -1, &st, NULL), SQLITE_OK);
    int64_t v = sqlite3_step(st) == SQLITE_ROW ? sqlite3_column_int64(st, 0) : -1;
    sqlite3_finalize(st);
    sqlite3_close(h);
    return v;
}

/* An upload moved into trial_files by its transaction: the file is stored
 * with the SHA-256 its caller computed, and its staged parts are removed
 * without overwriting them (SQLite's secure_delete, on in Debian's build,
 * zeroes every freed page: the parts' size again in the WAL), while a
 * plain discard on the same connection still overwrites (the setting is
 * restored). */
static void test_upload_discard_stored(void **state) {
    fixture *f = *state;
    SQLITE_ONLY();
    sl_error err;
    int64_t t = trial(f->db, subject(f->db, "U-2"), NULL);
    static unsigned char bytes[300000];
    for (size_t i = 0; i < sizeof bytes; i++)
        bytes[i] = (unsigned char)(i * 13 + i / 509 + 1);
    char sha[65];
    sl_db_sha256_hex(sha, bytes, sizeof bytes);
    int64_t a = 0, b = 0, fid = 0;
    assert_int_equal(sl_db_upload_start(f->db, t, "a.c3d", 0, &a, &err), SL_OK);
    assert_int_equal(sl_db_upload_start(f->db, t, "b.c3d", 0, &b, &err), SL_OK);
    for (size_t k = 0; k < sizeof bytes; k += 100000) {
        assert_int_equal(sl_db_upload_append(f->db, a, bytes + k, 100000, &err), SL_OK);
        assert_int_equal(sl_db_upload_append(f->db, b, bytes + k, 100000, &err), SL_OK);
    }
    /* a SHA-256 that is not 64 hex digits is refused, nothing stored */
    assert_int_equal(
        sl_db_file_add_sha256(f->db, t, "a.c3d", bytes, sizeof bytes, "abc", &fid, &err),
        SL_EINVAL);
    assert_int_equal(side_int(f, "PRAGMA wal_checkpoint(TRUNCATE)"), 0);
    assert_int_equal(sl_db_begin(f->db, &err), SL_OK);
    assert_int_equal(sl_db_file_add_sha256(f->db, t, "a.c3d", bytes, sizeof bytes, sha, &fid, &err),
                     SL_OK);
    assert_int_equal(sl_db_upload_discard_stored(f->db, a, &err), SL_OK);
    assert_int_equal(sl_db_commit(f->db, &err), SL_OK);
    long moved = wal_size(f);
    file_seen seen = {0};
    assert_int_equal(sl_db_file_get(f->db, t, fid, file_cb, &seen, &err), SL_OK);
    assert_string_equal(seen.sha, sha);
    assert_int_equal(seen.size, sizeof bytes);
    assert_int_equal(side_int(f, "PRAGMA wal_checkpoint(TRUNCATE)"), 0);
    assert_int_equal(sl_db_upload_discard(f->db, b, &err), SL_OK);
    long plain = wal_size(f);
    assert_int_equal(count_rows(f, "uploads") + count_rows(f, "upload_parts"), 0);
    /* the file's own pages are in the first WAL: it holds at least the bytes */
    assert_true(moved >= (long)sizeof bytes);
    if (side_int(f, "PRAGMA secure_delete") == 0) {
        print_message("secure_delete is off in this SQLite: no overwrite to compare\n");
        return;
    }
    /* the plain discard zeroed about 73 pages; the moved one wrote the
     * file's pages and the few b-tree pages of the rows */
    assert_true(plain > (long)sizeof bytes * 9 / 10);
    assert_true(moved < (long)sizeof bytes + plain / 4);
}

/* staged uploads belong to their server: removed only when it is gone
 * (lease run out, dropped) or when they have no owner (issue 16) */
static void test_server_leases(void **state) {
    fixture *f = *state;
    sl_error err;
    int64_t t = trial(f->db, subject(f->db, "L-1"), NULL);
    int64_t a = 0, b = 0, ua = 0, ub = 0, u0 = 0, n = 0;
    assert_int_equal(sl_db_server_register(f->db, "h1", 100, 1000, &a, &err), SL_OK);
    assert_int_equal(sl_db_server_register(f->db, "h2", 100, 1000, &b, &err), SL_OK);
    assert_true(a > 0 && b > a);
    assert_int_equal(sl_db_upload_start(f->db, t, "a.c3d", a, &ua, &err), SL_OK);
    assert_int_equal(sl_db_upload_start(f->db, t, "b.c3d", b, &ub, &err), SL_OK);
    assert_int_equal(sl_db_upload_start(f->db, t, "none.c3d", 0, &u0, &err), SL_OK);
    assert_int_equal(sl_db_upload_append(f->db, ua, "xy", 2, &err), SL_OK);
    /* both leases hold: only the ownerless upload goes */
    assert_int_equal(sl_db_upload_discard_orphans(f->db, 1059, 60, &n, &err), SL_OK);
    assert_int_equal(n, 1);
    assert_int_equal(count_rows(f, "uploads"), 2);
    /* b renews, a does not: a's lease runs out, its upload (and part) go */
    assert_int_equal(sl_db_server_renew(f->db, b, "h2", 100, 1050, &err), SL_OK);
    n = 0;
    assert_int_equal(sl_db_upload_discard_orphans(f->db, 1070, 60, &n, &err), SL_OK);
    assert_int_equal(n, 1);
    assert_int_equal(count_rows(f, "upload_parts"), 0);
    sl_db_server list[4];
    int k = 0;
    assert_int_equal(sl_db_server_list(f->db, list, 4, &k, &err), SL_OK);
    assert_int_equal(k, 1);
    assert_int_equal(list[0].id, b);
    assert_string_equal(list[0].host, "h2");
    assert_int_equal(list[0].seen, 1050);
    /* a was only frozen: its renewal puts its row back, same id */
    assert_int_equal(sl_db_server_renew(f->db, a, "h1", 100, 1080, &err), SL_OK);
    assert_int_equal(sl_db_server_list(f->db, list, 4, &k, &err), SL_OK);
    assert_int_equal(k, 2);
    assert_int_equal(list[0].id, a);
    /* a stopping server drops its row and its uploads */
    n = 0;
    assert_int_equal(sl_db_server_drop(f->db, b, &n, &err), SL_OK);
    assert_int_equal(n, 1);
    assert_int_equal(count_rows(f, "uploads"), 0);
    assert_int_equal(count_rows(f, "servers"), 1);
}

static void test_login_throttle(void **state) {
    fixture *f = *state;
    sl_error err;
    const sl_db_throttle p = {
        .max_fails = 3, .max_fails_account = 5, .window_s = 300, .block_s = 60};
    const char *net = "10.0.0.0/24", *other_net = "10.9.9.0/24";
    int64_t wait = -1, t0 = 1000000;
    int by_account = -1;
#define TRY(acc, nw, t)                                                                            \
    assert_int_equal(sl_db_login_attempt(f->db, acc, nw, t, &p, &wait, &by_account, &err), SL_OK)
    /* two typos at eve then her success: both taken back */
    TRY("eve", net, t0);
    TRY("eve", net, t0);
    assert_int_equal(wait, 0);
    TRY("eve", net, t0 + 1);
    assert_int_equal(sl_db_login_succeeded(f->db, "eve", net, &err), SL_OK);
    /* another account's success takes back nothing of the guesses at admin */
    for (int i = 0; i < 3; i++) {
        TRY("admin", net, t0 + 2);
        assert_int_equal(wait, 0);
        if (i == 1) {
            TRY("eve", net, t0 + 2);
            assert_int_equal(wait, 0);
            assert_int_equal(sl_db_login_succeeded(f->db, "eve", net, &err), SL_OK);
        }
    }
    TRY("admin", net, t0 + 5); /* the network's 4th: refused */
    assert_int_equal(wait, 60);
    assert_int_equal(by_account, 0);
    TRY("eve", net, t0 + 50);
    assert_int_equal(wait, 15);
    /* seen by a second connection (another server process) */
    sl_db *other = NULL;
    assert_int_equal(sl_db_open(&other, f->path, &err), SL_OK);
    assert_int_equal(sl_db_login_attempt(other, "x", net, t0 + 6, &p, &wait, &by_account, &err),
                     SL_OK);
    assert_int_equal(wait, 59);
    sl_db_close(other);
    /* the account's count goes on from other networks: 3 at admin so far, 2
     * more, then the 6th is refused wherever it comes from */
    TRY("admin", other_net, t0 + 7);
    assert_int_equal(wait, 0);
    TRY("admin", "10.8.8.0/24", t0 + 7);
    assert_int_equal(wait, 0);
    TRY("admin", "10.7.7.0/24", t0 + 8);
    assert_int_equal(wait, 60);
    assert_int_equal(by_account, 1);
    TRY("bob", "10.7.7.0/24", t0 + 8); /* another account from there is not */
    assert_int_equal(wait, 0);
    /* a success of admin from elsewhere takes back only its own network's */
    TRY("carl", "10.6.6.0/24", t0 + 9);
    TRY("carl", "10.5.5.0/24", t0 + 9);
    TRY("carl", "10.5.5.0/24", t0 + 9);
    assert_int_equal(sl_db_login_succeeded(f->db, "carl", "10.6.6.0/24", &err), SL_OK);
    TRY("carl", "10.4.4.0/24", t0 + 9);
    TRY("carl", "10.4.4.0/24", t0 + 9);
    TRY("carl", "10.4.4.0/24", t0 + 9); /* carl: 2 + 3 = 5 */
    assert_int_equal(wait, 0);
    TRY("carl", "10.3.3.0/24", t0 + 10);
    assert_int_equal(wait, 60);
    assert_int_equal(by_account, 1);
    /* blocks end */
    TRY("eve", net, t0 + 65);
    assert_int_equal(wait, 0);
    /* failures further apart than the window never add up */
    for (int i = 0; i < 5; i++) {
        TRY("dan", "10.0.3.0/24", t0 + 301 * i);
        assert_int_equal(wait, 0);
    }
    /* old unblocked rows are pruned by the next attempt: a:, n: and p: of it */
    TRY("fay", "10.0.4.0/24", t0 + 100000);
    assert_int_equal(count_rows(f, "login_failures"), 3);
#undef TRY
}

/* The database closed, changed by sql on a raw SQLite connection (an older
 * schema made again) and opened again: migrated to this version. */
static void reopen_at(fixture *f, const char *sql) {
    sl_error err;
    sl_db_close(f->db);
    f->db = NULL;
    sqlite3 *h;
    assert_int_equal(sqlite3_open(f->path, &h), SQLITE_OK);
    assert_int_equal(sqlite3_exec(h, sql, NULL, NULL, NULL), SQLITE_OK);
    sqlite3_close(h);
    assert_int_equal(sl_db_open(&f->db, f->path, &err), SL_OK);
    assert_int_equal(sl_db_user_version(f->db), sl_db_schema_version());
}

static sl_db_strike a_strike(int foot, double si, const char *pattern) {
    sl_db_strike s;
    memset(&s, 0, sizeof s);
    s.foot = foot;
    s.onset = 0.5 + si;
    s.onset_frame = 50;
    s.pre_impact_time = s.toe_off = s.stance_time = s.cop_onset = NAN;
    s.si = si;
    s.pattern = pattern;
    s.plate = -1;
    s.has_force = 1;
    s.F_imp = 2.0;
    s.t_imp = s.loading_rate = s.avg_loading_rate = s.active_peak = s.t_active = s.impulse_y =
        s.body_weight_n = s.fit_rms_mm = NAN;
    for (int p = 0; p < SL_DB_NPOINT; p++) {
        s.points[p][0] = 0.1 * p;
        s.points[p][1] = 1.0 - 0.05 * p;
        s.velocities[p][0] = 3.0;
        s.velocities[p][1] = -0.5;
    }
    s.points_present = (1u << SL_DB_NPOINT) - 1;
    for (int v = 0; v < SL_DB_NVARIANT; v++) {
        s.ind[v].ok = v != 4;
        s.ind[v].reason = v == 4 ? "skipped" : "";
        s.ind[v].Tc = 1.0 + v + si;
        s.ind[v].xi = 0.01;
    }
    return s;
}

typedef struct {
    int n;
    double last_si;
    int sorted;
    double tc0, tc4;
    int has_state;
    double p5x;
    double fsa, onset; /* the last strike's foot strike angle and file event onset */
} strike_seen;

static int strike_cb(void *ctx, const sl_db_strike *s) {
    strike_seen *x = ctx;
    if (x->n && s->si > x->last_si)
        x->sorted = 0;
    x->last_si = s->si;
    x->n++;
    x->tc0 = s->ind[0].Tc;
    x->tc4 = s->ind[4].ok ? 1 : 0;
    x->has_state = s->has_state;
    x->p5x = s->points[5][0];
    x->fsa = s->foot_strike_angle;
    x->onset = s->file_event_onset;
    return 0;
}

static void test_strikes(void **state) {
    fixture *f = *state;
    sl_error err;
    int64_t t = trial(f->db, subject(f->db, "K-1"), "tagged");
    int64_t ids[4];
    const double sis[] = {0.1, 0.5, 0.8, 0.2};
    const char *const pats[] = {"RFS", "MFS", "FFS", "RFS"};
    for (int i = 0; i < 4; i++) {
        sl_db_strike s = a_strike(i % 2, sis[i], pats[i]);
        assert_int_equal(sl_db_strike_add(f->db, t, &s, &ids[i], &err), SL_OK);
    }
    sl_db_strike_filter flt;
    sl_db_strike_filter_init(&flt);
    flt.pattern = "RFS";
    strike_seen seen = {.sorted = 1};
    int64_t total = 0;
    assert_int_equal(sl_db_strike_list(f->db, &flt, &total, strike_cb, &seen, &err), SL_OK);
    assert_int_equal(total, 2);
    sl_db_strike_filter_init(&flt);
    flt.sort = "si";
    flt.desc = 1;
    flt.tag = "tagged";
    seen = (strike_seen){.sorted = 1};
    assert_int_equal(sl_db_strike_list(f->db, &flt, &total, strike_cb, &seen, &err), SL_OK);
    assert_int_equal(seen.n, 4);
    assert_true(seen.sorted);
    assert_true(seen.has_state);
    assert_near(seen.p5x, 0.5, 1e-15);
    assert_near(seen.tc0, 1.1, 1e-12); /* last row: the smallest SI, 0.1 */
    assert_int_equal(seen.tc4, 0);
    flt.foot = 1;
    assert_int_equal(sl_db_strike_list(f->db, &flt, &total, strike_cb, &seen, &err), SL_OK);
    assert_int_equal(total, 2);
    /* exclusion and relabelling */
    assert_int_equal(sl_db_strike_patch(f->db, ids[0], 1, 1, "FFS", &err), SL_OK);
    sl_db_strike_filter_init(&flt);
    assert_int_equal(sl_db_strike_list(f->db, &flt, &total, strike_cb, &seen, &err), SL_OK);
    assert_int_equal(total, 3);
    flt.excluded = 1;
    flt.pattern = "FFS";
    assert_int_equal(sl_db_strike_list(f->db, &flt, &total, strike_cb, &seen, &err), SL_OK);
    assert_int_equal(total, 1);
    assert_int_equal(sl_db_strike_patch(f->db, ids[0], -1, 1, "HEEL", &err), SL_EINVAL);
    assert_int_equal(sl_db_strike_patch(f->db, 9999, 0, 0, NULL, &err), SL_ENOTFOUND);
    flt.sort = "nope";
    assert_int_equal(sl_db_strike_list(f->db, &flt, &total, strike_cb, &seen, &err), SL_EINVAL);
    /* deleting the trial takes its strikes and indicators */
    assert_int_equal(sl_db_trial_delete(f->db, t, &err), SL_OK);
    assert_int_equal(sl_db_check(f->db, &err), SL_OK);
}

typedef struct {
    int n;
    int64_t ids[8];
    int actions[8];
    int matched[8];
} edits_seen;

static int edit_cb(void *ctx, const sl_db_edit *e) {
    edits_seen *x = ctx;
    if (x->n < 8) {
        x->ids[x->n] = e->id;
        x->actions[x->n] = e->action;
        x->matched[x->n] = e->matched;
    }
    x->n++;
    return 0;
}

static int count_where(void *ctx, const sl_db_file_where *w) {
    (void)w;
    ++*(int *)ctx;
    return 0;
}

static int idem_cb(void *ctx, const sl_db_idem *r) {
    *(int *)ctx = r->status;
    return 0;
}

/* Issue 11: strike ids are never reused (not even the highest one after
 * it is deleted), a strike found again keeps its id, edits are stored in
 * order and marked, idempotent answers expire after 24 h, a subject goes
 * with its trials only when asked. */
static void test_curation(void **state) {
    fixture *f = *state;
    sl_error err;
    int64_t subj = subject(f->db, "CUR-1");
    int64_t t = trial(f->db, subj, "c");
    sl_db_strike s = a_strike(0, 0.2, "RFS");
    int64_t a = 0, b = 0, c = 0;
    assert_int_equal(sl_db_strike_add(f->db, t, &s, &a, &err), SL_OK);
    assert_int_equal(sl_db_strike_add(f->db, t, &s, &b, &err), SL_OK);
    assert_true(b > a);
    assert_int_equal(sl_db_strike_delete_trial(f->db, t, &err), SL_OK);
    assert_int_equal(sl_db_strike_add(f->db, t, &s, &c, &err), SL_OK);
    assert_true(c > b); /* b was the highest and is gone: not given again */
    s.id = a;           /* found again by a re-analysis: keeps its id */
    int64_t again = 0;
    assert_int_equal(sl_db_strike_add(f->db, t, &s, &again, &err), SL_OK);
    assert_int_equal(again, a);
    s.id = c + 1000; /* never given: refused */
    assert_int_equal(sl_db_strike_add(f->db, t, &s, NULL, &err), SL_EINVAL);
    s.id = 0;
    /* edits, in order */
    sl_db_edit e;
    memset(&e, 0, sizeof e);
    e.action = SL_DB_EDIT_EXCLUDE;
    e.foot = 0;
    e.onset = 1.0;
    e.excluded = 1;
    e.new_onset = e.new_toe_off = NAN;
    int64_t e1 = 0, e2 = 0;
    assert_int_equal(sl_db_edit_add(f->db, t, 0, &e, &e1, &err), SL_OK);
    e.action = SL_DB_EDIT_ADD;
    e.onset = NAN;
    e.new_onset = 2.0;
    e.set_plate = 1;
    e.new_plate = 0;
    assert_int_equal(sl_db_edit_add(f->db, t, 0, &e, &e2, &err), SL_OK);
    e.action = SL_DB_EDIT_MOVE;
    assert_int_equal(sl_db_edit_add(f->db, t, 0, &e, NULL, &err), SL_EINVAL); /* no onset */
    assert_string_equal(err.field, "onset");
    assert_int_equal(sl_db_edit_mark(f->db, e2, 0, "no strike there", &err), SL_OK);
    edits_seen seen = {0};
    assert_int_equal(sl_db_edit_list(f->db, t, edit_cb, &seen, &err), SL_OK);
    assert_int_equal(seen.n, 2);
    assert_int_equal(seen.ids[0], e1);
    assert_int_equal(seen.actions[1], SL_DB_EDIT_ADD);
    assert_int_equal(seen.matched[0], 1);
    assert_int_equal(seen.matched[1], 0);
    assert_int_equal(sl_db_edit_delete(f->db, t, e1, &err), SL_OK);
    assert_int_equal(sl_db_edit_delete(f->db, t, e1, &err), SL_ENOTFOUND);
    /* files by SHA-256 */
    char sha[65];
    assert_int_equal(sl_db_file_add(f->db, t, "a.csv", "xyz", 3, NULL, sha, &err), SL_OK);
    int nwhere = 0;
    assert_int_equal(sl_db_file_find_sha256(f->db, sha, 10, count_where, &nwhere, &err), SL_OK);
    assert_int_equal(nwhere, 1);
    /* idempotent answers */
    sl_db_idem r = {201, "POST", "/api/v1/subjects", "abc", "application/json", "", "{}", 2};
    int found = 0, status = 0;
    assert_int_equal(sl_db_idem_put(f->db, 0, "k1", 1000, &r, &err), SL_OK);
    assert_int_equal(sl_db_idem_get(f->db, 0, "k1", 1000 + 60, idem_cb, &status, &found, &err),
                     SL_OK);
    assert_int_equal(found, 1);
    assert_int_equal(status, 201);
    assert_int_equal(sl_db_idem_get(f->db, 7, "k1", 1000 + 60, idem_cb, &status, &found, &err),
                     SL_OK);
    assert_int_equal(found, 0); /* another user's key */
    assert_int_equal(
        sl_db_idem_get(f->db, 0, "k1", 1000 + SL_DB_IDEM_TTL_S + 1, idem_cb, &status, &found, &err),
        SL_OK);
    assert_int_equal(found, 0); /* expired */
    /* a subject with trials: refused, or gone with them when asked */
    assert_int_equal(sl_db_subject_delete(f->db, subj, &err), SL_DB_ECONFLICT);
    int64_t ntrials = 0;
    assert_int_equal(sl_db_begin(f->db, &err), SL_OK);
    assert_int_equal(sl_db_subject_delete_cascade(f->db, subj, &ntrials, &err), SL_OK);
    assert_int_equal(sl_db_commit(f->db, &err), SL_OK);
    assert_int_equal(ntrials, 1);
    seen.n = 0;
    assert_int_equal(sl_db_edit_list(f->db, t, edit_cb, &seen, &err), SL_OK);
    assert_int_equal(seen.n, 0);
    assert_int_equal(sl_db_check(f->db, &err), SL_OK);
}

/* Migration 9 keeps the lab's work: exclusions and labels stored before it
 * become edits (replayed by the next analysis), and strike ids go on above
 * the highest one. */
static void test_migration7_keeps_curation(void **state) {
    SQLITE_ONLY();
    fixture *f = *state;
    sl_error err;
    int64_t t = trial(f->db, subject(f->db, "MIG-7"), "m");
    sl_db_strike s = a_strike(1, 0.2, "RFS");
    int64_t a = 0, b = 0;
    assert_int_equal(sl_db_strike_add(f->db, t, &s, &a, &err), SL_OK);
    assert_int_equal(sl_db_strike_add(f->db, t, &s, &b, &err), SL_OK);
    assert_int_equal(sl_db_strike_patch(f->db, a, 1, 1, "FFS", &err), SL_OK);
    reopen_at(f, "DROP TABLE trial_marker_maps; DROP TABLE marker_maps;"
                 "DROP TABLE strike_ids; DROP TABLE strike_edits;"
                 "DROP TABLE idempotency; DROP INDEX trial_files_sha256;"
                 "ALTER TABLE strikes DROP COLUMN edited;"
                 "DROP TABLE jobs; DROP TABLE job_batches; DROP TABLE servers; "
                 "DROP INDEX uploads_server;"
                 "ALTER TABLE uploads DROP COLUMN server_id;" UNDO_13 UNDO_14_TO_17
                 "PRAGMA user_version = 8;");
    edits_seen seen = {0};
    assert_int_equal(sl_db_edit_list(f->db, t, edit_cb, &seen, &err), SL_OK);
    assert_int_equal(seen.n, 2);
    assert_int_equal(seen.actions[0], SL_DB_EDIT_EXCLUDE);
    assert_int_equal(seen.actions[1], SL_DB_EDIT_LABEL);
    int64_t c = 0;
    s.id = 0;
    assert_int_equal(sl_db_strike_add(f->db, t, &s, &c, &err), SL_OK);
    assert_true(c > b);
}

static void test_rollback_stores_nothing(void **state) {
    fixture *f = *state;
    sl_error err;
    int64_t t = trial(f->db, subject(f->db, "R-1"), NULL);
    assert_int_equal(sl_db_begin(f->db, &err), SL_OK);
    assert_int_equal(sl_db_file_add(f->db, t, "a.c3d", "data", 4, NULL, NULL, &err), SL_OK);
    sl_db_strike s = a_strike(0, 0.3, "RFS");
    assert_int_equal(sl_db_strike_add(f->db, t, &s, NULL, &err), SL_OK);
    sl_db_rollback(f->db);
    file_seen fs = {0};
    assert_int_equal(sl_db_file_get(f->db, t, 1, file_cb, &fs, &err), SL_ENOTFOUND);
    sl_db_strike_filter flt;
    sl_db_strike_filter_init(&flt);
    flt.excluded = 2;
    int64_t total = -1;
    strike_seen seen = {0};
    assert_int_equal(sl_db_strike_list(f->db, &flt, &total, strike_cb, &seen, &err), SL_OK);
    assert_int_equal(total, 0);
}

static void test_users_sessions_tokens(void **state) {
    fixture *f = *state;
    sl_error err;
    int64_t admin = 0, viewer = 0, n = -1;
    assert_int_equal(sl_db_user_count(f->db, &n, &err), SL_OK);
    assert_int_equal(n, 0);
    assert_int_equal(sl_db_user_create(f->db, "ada", "admin", "correct horse", &admin, &err),
                     SL_OK);
    assert_int_equal(sl_db_user_create(f->db, "ada", "viewer", "correct horse", NULL, &err),
                     SL_DB_ECONFLICT);
    assert_int_equal(sl_db_user_create(f->db, "bob", "viewer", "short", NULL, &err), SL_EINVAL);
    assert_int_equal(sl_db_user_create(f->db, "bob", "king", "long enough", NULL, &err), SL_EINVAL);
    assert_int_equal(sl_db_user_create(f->db, "b b", "viewer", "long enough", NULL, &err),
                     SL_EINVAL);
    assert_int_equal(sl_db_user_create(f->db, "vic", "viewer", "long enough", &viewer, &err),
                     SL_OK);
    sl_db_user u;
    assert_int_equal(sl_db_user_login(f->db, "ada", "correct horse", &u, &err), SL_OK);
    assert_string_equal(u.role, "admin");
    assert_int_equal(sl_db_user_login(f->db, "ada", "wrong horse", &u, &err), SL_DB_EAUTH);
    assert_int_equal(sl_db_user_login(f->db, "nobody", "correct horse", &u, &err), SL_DB_EAUTH);
    /* the last admin stays */
    assert_int_equal(sl_db_user_update(f->db, admin, "viewer", NULL, &err), SL_DB_ECONFLICT);
    assert_int_equal(sl_db_user_delete(f->db, admin, &err), SL_DB_ECONFLICT);
    /* sessions */
    char secret[SL_DB_SECRET_LEN], csrf[SL_DB_SECRET_LEN], csrf2[SL_DB_SECRET_LEN];
    assert_int_equal(sl_db_session_create(f->db, viewer, 60, secret, csrf, &err), SL_OK);
    assert_int_equal(strlen(secret), 64);
    assert_int_equal(sl_db_session_lookup(f->db, secret, &u, csrf2, &err), SL_OK);
    assert_string_equal(u.name, "vic");
    assert_string_equal(csrf, csrf2);
    assert_int_equal(sl_db_session_lookup(f->db, "forged", &u, csrf2, &err), SL_ENOTFOUND);
    char expired[SL_DB_SECRET_LEN];
    assert_int_equal(sl_db_session_create(f->db, viewer, -10, expired, csrf, &err), SL_OK);
    assert_int_equal(sl_db_session_lookup(f->db, expired, &u, csrf2, &err), SL_ENOTFOUND);
    /* a new password ends the sessions */
    assert_int_equal(sl_db_user_update(f->db, viewer, NULL, "another one", &err), SL_OK);
    assert_int_equal(sl_db_session_lookup(f->db, secret, &u, csrf2, &err), SL_ENOTFOUND);
    assert_int_equal(sl_db_user_login(f->db, "vic", "another one", &u, &err), SL_OK);
    /* tokens: stored hashed, found by the secret */
    char tok[SL_DB_SECRET_LEN];
    int64_t tid = 0;
    assert_int_equal(sl_db_token_create(f->db, viewer, "script", 0, tok, &tid, &err), SL_OK);
    assert_memory_equal(tok, "slt_", 4);
    assert_int_equal(sl_db_token_lookup(f->db, tok, &u, &err), SL_OK);
    assert_string_equal(u.name, "vic");
    assert_int_equal(sl_db_token_delete(f->db, tid, admin, &err), SL_ENOTFOUND); /* not ada's */
    assert_int_equal(sl_db_token_delete(f->db, tid, viewer, &err), SL_OK);
    assert_int_equal(sl_db_token_lookup(f->db, tok, &u, &err), SL_ENOTFOUND);
    /* deleting a user takes their sessions and tokens */
    assert_int_equal(sl_db_token_create(f->db, viewer, "", 0, tok, &tid, &err), SL_OK);
    assert_int_equal(sl_db_user_delete(f->db, viewer, &err), SL_OK);
    assert_int_equal(sl_db_token_lookup(f->db, tok, &u, &err), SL_ENOTFOUND);
    assert_int_equal(sl_db_check(f->db, &err), SL_OK);
}

/* A second connection of sql.h on the fixture's database, for reading and
 * setting stored timestamps directly. */
static sl_sql *raw_open(const char *target) {
    sl_sql *c = NULL;
    sl_error err;
    assert_int_equal(sl_sql_open(&c, target, &err), SL_OK);
    return c;
}

/* Run sql with the optional text ?1; the first column of its first row
 * (if any) into out. */
static void raw_run(sl_sql *c, const char *sql, const char *arg, char *out, size_t n) {
    sl_sql_stmt *st = NULL;
    assert_int_equal(sl_sql_prepare(c, sql, &st), SL_SQL_OK);
    if (arg)
        assert_int_equal(sl_sql_bind_text(st, 1, arg, (size_t)-1), SL_SQL_OK);
    int rc = sl_sql_step(st);
    assert_true(rc == SL_SQL_ROW || rc == SL_SQL_DONE);
    if (out) {
        assert_int_equal(rc, SL_SQL_ROW);
        snprintf(out, n, "%s", sl_sql_col_text(st, 0));
    }
    sl_sql_finalize(st);
}

/* t as a stored timestamp at its whole second ("...:SS.000Z"). */
static void iso_at(char *buf, size_t n, time_t t) {
    struct tm tm;
    gmtime_r(&t, &tm);
    char day[24];
    strftime(day, sizeof day, "%Y-%m-%dT%H:%M:%S", &tm);
    snprintf(buf, n, "%s.000Z", day);
}

/* "YYYY-MM-DDTHH:MM:SS.mmmZ" */
static int is_iso(const char *s) {
    static const char form[] = "dddd-dd-ddTdd:dd:dd.dddZ";
    if (strlen(s) != sizeof form - 1)
        return 0;
    for (size_t i = 0; form[i]; i++)
        if (form[i] == 'd' ? !(s[i] >= '0' && s[i] <= '9') : s[i] != form[i])
            return 0;
    return 1;
}

/* The clock the database stamps rows with (CLOCK_REALTIME; time() reads a
 * coarser clock that may still show the last second for a few ms after it). */
static time_t real_now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return ts.tv_sec;
}

/* Timestamps bound from C have the format the former SQL defaults wrote
 * (test_sql.c compares it with SQLite's strftime), and the text
 * comparisons on them hold: a token's expiry, its last use recorded once a
 * minute. */
static void test_token_times(void **state) {
    fixture *f = *state;
    sl_error err;
    int64_t uid = 0, tid = 0;
    char tok[SL_DB_SECRET_LEN], v[64], lo[32], hi[32], prev[64];
    time_t t0 = real_now();
    assert_int_equal(sl_db_user_create(f->db, "tim", "member", "long enough", &uid, &err), SL_OK);
    assert_int_equal(sl_db_token_create(f->db, uid, "t", 30, tok, &tid, &err), SL_OK);
    time_t t1 = real_now();
    sl_sql *c = raw_open(f->path);
    raw_run(c, "SELECT created FROM users", NULL, v, sizeof v);
    assert_true(is_iso(v));
    raw_run(c, "SELECT created FROM tokens", NULL, v, sizeof v);
    assert_true(is_iso(v));
    iso_at(lo, sizeof lo, t0);
    iso_at(hi, sizeof hi, t1 + 1);
    assert_true(strcmp(lo, v) <= 0 && strcmp(v, hi) < 0);
    raw_run(c, "SELECT expires FROM tokens", NULL, v, sizeof v);
    assert_true(is_iso(v));
    iso_at(lo, sizeof lo, t0 + 30 * 86400);
    iso_at(hi, sizeof hi, t1 + 1 + 30 * 86400);
    assert_true(strcmp(lo, v) <= 0 && strcmp(v, hi) < 0);

    sl_db_user u;
    assert_int_equal(sl_db_token_lookup(f->db, tok, &u, &err), SL_OK);
    raw_run(c, "SELECT last_used FROM tokens", NULL, v, sizeof v);
    assert_true(is_iso(v));
    iso_at(lo, sizeof lo, t0);
    iso_at(hi, sizeof hi, real_now() + 1);
    assert_true(strcmp(lo, v) <= 0 && strcmp(v, hi) < 0);
    /* a use 30 s ago is not rewritten; one 2 min ago is */
    iso_at(prev, sizeof prev, real_now() - 30);
    raw_run(c, "UPDATE tokens SET last_used = ?1", prev, NULL, 0);
    assert_int_equal(sl_db_token_lookup(f->db, tok, &u, &err), SL_OK);
    raw_run(c, "SELECT last_used FROM tokens", NULL, v, sizeof v);
    assert_string_equal(v, prev);
    iso_at(prev, sizeof prev, real_now() - 120);
    raw_run(c, "UPDATE tokens SET last_used = ?1", prev, NULL, 0);
    assert_int_equal(sl_db_token_lookup(f->db, tok, &u, &err), SL_OK);
    raw_run(c, "SELECT last_used FROM tokens", NULL, v, sizeof v);
    assert_true(is_iso(v) && strcmp(v, prev) > 0);
    /* expired a second ago: refused */
    iso_at(prev, sizeof prev, real_now() - 1);
    raw_run(c, "UPDATE tokens SET expires = ?1", prev, NULL, 0);
    assert_int_equal(sl_db_token_lookup(f->db, tok, &u, &err), SL_ENOTFOUND);
    assert_string_equal(err.message, "unknown or expired API token");
    /* a minute left: accepted */
    iso_at(prev, sizeof prev, real_now() + 60);
    raw_run(c, "UPDATE tokens SET expires = ?1", prev, NULL, 0);
    assert_int_equal(sl_db_token_lookup(f->db, tok, &u, &err), SL_OK);
    sl_sql_close(c);
}

/* Records in, records out: the rows come back bit for bit; a bad row is
 * refused and leaves the stored table as it was. */
static void test_anthropometrics(void **state) {
    fixture *f = *state;
    sl_error err;
    int64_t s = subject(f->db, "AN-1");
    sl_db_anthro in, back;
    assert_int_equal(sl_db_anthro_get(f->db, s, &back, &err), SL_OK);
    assert_string_equal(back.source, "default");
    assert_int_equal(back.present, 0);
    assert_true(isnan(back.body_mass));
    memset(&in, 0, sizeof in);
    snprintf(in.source, sizeof in.source, "scaled");
    in.body_mass = 80.0;
    for (int k = 0; k < SL_DB_NSEG; k++) {
        in.seg[k] = (sl_db_segment){.length = 0.1 + k / 3.0,
                                    .com_x = 0.05 * k - 0.2,
                                    .com_y = -0.01 * (k + 1),
                                    .mass = 1.0 + k / 7.0,
                                    .inertia = 0.001 * (k + 1) / 3.0};
    }
    assert_int_equal(sl_db_anthro_set(f->db, s, &in, &err), SL_OK);
    assert_int_equal(sl_db_anthro_get(f->db, s, &back, &err), SL_OK);
    assert_string_equal(back.source, "scaled");
    assert_int_equal(back.present, (1u << SL_DB_NSEG) - 1);
    assert_memory_equal(back.seg, in.seg, sizeof in.seg);
    assert_true(back.body_mass == 80.0);
    /* refused rows: nothing of the change is kept */
    sl_db_anthro bad = in;
    snprintf(bad.source, sizeof bad.source, "entered");
    bad.seg[11].mass = -1;
    assert_int_equal(sl_db_anthro_set(f->db, s, &bad, &err), SL_EINVAL);
    assert_string_equal(err.field, "segments");
    bad.seg[11].mass = 1;
    bad.seg[3].length = NAN;
    assert_int_equal(sl_db_anthro_set(f->db, s, &bad, &err), SL_EINVAL);
    assert_int_equal(sl_db_anthro_get(f->db, s, &back, &err), SL_OK);
    assert_string_equal(back.source, "scaled");
    assert_memory_equal(back.seg, in.seg, sizeof in.seg);
    snprintf(bad.source, sizeof bad.source, "guessed");
    assert_int_equal(sl_db_anthro_set(f->db, s, &bad, &err), SL_EINVAL);
    assert_string_equal(err.field, "source");
    snprintf(in.source, sizeof in.source, "default");
    assert_int_equal(sl_db_anthro_set(f->db, 9999, &in, &err), SL_ENOTFOUND);
    assert_int_equal(sl_db_anthro_set(f->db, s, &in, &err), SL_OK);
    assert_int_equal(sl_db_anthro_get(f->db, s, &back, &err), SL_OK);
    assert_string_equal(back.source, "default");
    assert_int_equal(back.present, 0);
    assert_true(isnan(back.body_mass));
}

static void test_backup_and_audit(void **state) {
    fixture *f = *state;
    sl_error err;
    subject(f->db, "B-1");
    /* an audit row only inside its change's transaction */
    assert_int_equal(sl_db_audit(f->db, 0, "create", "subject", 1, "x'y", &err), SL_EINVAL);
    assert_int_equal(sl_db_begin(f->db, &err), SL_OK);
    assert_int_equal(sl_db_audit_end(f->db, SL_OK, 0, "create", "subject", 1, "x'y", &err), SL_OK);
    char dest[160];
    snprintf(dest, sizeof dest, "%s/copy.db", f->dir);
    if (pg_base) { /* PostgreSQL: pg_dump, named in the refusal */
        assert_int_not_equal(sl_db_backup(f->db, dest, &err), SL_OK);
        assert_non_null(strstr(err.message, "pg_dump"));
        assert_int_equal(sl_db_check(f->db, &err), SL_OK);
        return;
    }
    assert_int_equal(sl_db_backup(f->db, dest, &err), SL_OK);
    sl_db *copy = NULL;
    assert_int_equal(sl_db_open(&copy, dest, &err), SL_OK);
    assert_int_equal(sl_db_check(copy, &err), SL_OK);
    int64_t id = 0;
    assert_int_equal(sl_db_subject_find(copy, "B-1", &id, &err), SL_OK);
    assert_true(id > 0);
    sl_db_close(copy);
    assert_int_equal(sl_db_backup(f->db, "/nonexistent/dir/x.db", &err), SL_EIO);
    assert_string_equal(err.field, "dest");
}

static int count_h(sqlite3 *h, const char *sql) {
    sqlite3_stmt *st;
    assert_int_equal(sqlite3_prepare_v2(h, sql, -1, &st, NULL), SQLITE_OK);
    int n = -1;
    if (sqlite3_step(st) == SQLITE_ROW)
        n = sqlite3_column_int(st, 0);
    sqlite3_finalize(st);
    return n;
}

/* migration 8 rebuilds trials (free-text conditions): a version-7 database
 * (the old CHECK on condition) keeps every trial, id, tag and file, and the
 * foreign keys still cascade afterwards */
/* migration 14 (issue 17): the stored SI sources keep a meaning. A strike
 * stored with "pattern" (3) becomes stated (2); "kinematic" (4) becomes
 * fsa_static (5) on a trial whose subject has a static trial, else no SI
 * (0, status no_si, no SI or measured pattern, a reason saying why); the
 * name is in si_origin. */
static void test_migration13_si_sources(void **state) {
    SQLITE_ONLY();
    fixture *f = *state;
    int64_t with = subject(f->db, "WITHSTATIC"), without = subject(f->db, "NOSTATIC");
    int64_t tw = trial(f->db, with, NULL), tn = trial(f->db, without, NULL);
    sl_db_trial st = {.subject_id = with,
                      .condition = "static",
                      .belt_speed = NAN,
                      .footwear = "",
                      .pattern = "",
                      .notes = "",
                      .kind = "static"};
    int64_t sid = 0;
    sl_error err;
    assert_int_equal(sl_db_trial_create(f->db, &st, &sid, &err), SL_OK);
    /* si_source: 1 cop, 3 pattern, 4 kinematic on each trial */
    int64_t ids[6];
    const int src[3] = {1, 3, 4};
    for (int i = 0; i < 6; i++) {
        sl_db_strike s = a_strike(i % 2, 0.15 + 0.1 * i, "RFS");
        s.si_source = src[i % 3];
        s.si_sd = s.si_raw = s.si_lo = s.si_hi = NAN;
        s.reason = "";
        assert_int_equal(sl_db_strike_add(f->db, i < 3 ? tw : tn, &s, &ids[i], &err), SL_OK);
    }
    reopen_at(f, UNDO_14_TO_17 "UPDATE strikes SET si_source = 3 WHERE si_source = 2;"
                               "PRAGMA user_version = 13;");
    sqlite3 *h;
    assert_int_equal(sqlite3_open(f->path, &h), SQLITE_OK);
    struct {
        int i, source, status;
        const char *origin;
    } want[] = {{0, 1, 0, "cop"}, {1, 2, 0, "stated"}, {2, 5, 0, "fsa_static"},
                {3, 1, 0, "cop"}, {4, 2, 0, "stated"}, {5, 0, 1, "none"}};
    for (size_t k = 0; k < sizeof want / sizeof want[0]; k++) {
        char q[200];
        snprintf(q, sizeof q,
                 "SELECT count(*) FROM strikes WHERE id = %lld AND si_source = %d AND status = %d"
                 " AND si_origin = '%s' AND si_raw IS NULL AND si_lo IS NULL",
                 (long long)ids[want[k].i], want[k].source, want[k].status, want[k].origin);
        assert_int_equal(count_h(h, q), 1);
    }
    char q[200];
    snprintf(q, sizeof q,
             "SELECT count(*) FROM strikes WHERE id = %lld AND reason LIKE '%%no standing "
             "reference%%' AND si IS NULL AND pattern = ''",
             (long long)ids[5]);
    assert_int_equal(count_h(h, q), 1);
    /* the closed list is checked */
    assert_int_not_equal(
        sqlite3_exec(h, "UPDATE strikes SET si_origin = 'kinematic'", NULL, NULL, NULL), SQLITE_OK);
    sqlite3_close(h);
}

/* migration 17 (issue 18): a strike keeps its foot strike angle and the
 * onset of the file event matched to it (read back as stored, NaN for
 * none); a row stored before the migration reads NaN for both (NULL) */
static void test_migration17_strike_angles(void **state) {
    fixture *f = *state;
    sl_error err;
    int64_t t = trial(f->db, subject(f->db, "FSA-1"), NULL);
    sl_db_strike s = a_strike(0, 0.3, "RFS");
    s.foot_strike_angle = 7.25;
    s.file_event_onset = 0.8125;
    int64_t id = 0, none = 0;
    assert_int_equal(sl_db_strike_add(f->db, t, &s, &id, &err), SL_OK);
    s.foot_strike_angle = s.file_event_onset = NAN;
    assert_int_equal(sl_db_strike_add(f->db, t, &s, &none, &err), SL_OK);
    strike_seen a = {0};
    assert_int_equal(sl_db_strike_get(f->db, id, strike_cb, &a, &err), SL_OK);
    assert_int_equal(a.n, 1);
    assert_true(a.fsa == 7.25 && a.onset == 0.8125);
    a.n = 0;
    assert_int_equal(sl_db_strike_get(f->db, none, strike_cb, &a, &err), SL_OK);
    assert_true(a.n == 1 && isnan(a.fsa) && isnan(a.onset));
    if (pg_base)
        return; /* the downgrade below is SQLite's */
    reopen_at(f, "ALTER TABLE strikes DROP COLUMN foot_strike_angle_deg;"
                 "ALTER TABLE strikes DROP COLUMN file_event_onset;"
                 "PRAGMA user_version = 16;");
    a.n = 0;
    assert_int_equal(sl_db_strike_get(f->db, id, strike_cb, &a, &err), SL_OK);
    assert_true(a.n == 1 && isnan(a.fsa) && isnan(a.onset));
}

static void test_migration_free_conditions(void **state) {
    SQLITE_ONLY();
    fixture *f = *state;
    int64_t sid = subject(f->db, "MIG");
    int64_t t1 = trial(f->db, sid, "a"), t2 = trial(f->db, sid, "b");
    sl_error err;
    static const uint8_t bytes[] = "x,y\n1,2\n";
    assert_int_equal(sl_db_file_add(f->db, t2, "f.csv", bytes, sizeof bytes, NULL, NULL, &err),
                     SL_OK);
    sl_db_close(f->db);
    f->db = NULL;
    sqlite3 *h;
    assert_int_equal(sqlite3_open(f->path, &h), SQLITE_OK);
    /* back to version 7: the trials table with migration 1's CHECK */
    assert_int_equal(
        sqlite3_exec(h,
                     "PRAGMA foreign_keys = OFF; BEGIN;"
                     /* what migrations 9 and 10 make, made again after */
                     "DROP TABLE trial_marker_maps; DROP TABLE marker_maps;"
                     "DROP TABLE jobs; DROP TABLE job_batches; DROP TABLE servers; DROP INDEX "
                     "uploads_server;"
                     "ALTER TABLE uploads DROP COLUMN server_id;" UNDO_13
                     "ALTER TABLE strikes DROP COLUMN si_origin;"
                     "ALTER TABLE strikes DROP COLUMN si_raw;"
                     "ALTER TABLE strikes DROP COLUMN si_lo;"
                     "ALTER TABLE strikes DROP COLUMN si_hi;"
                     "DROP TABLE strike_ids; DROP TABLE strike_edits;"
                     "DROP TABLE idempotency; DROP INDEX trial_files_sha256;"
                     "ALTER TABLE strikes DROP COLUMN edited;"
                     "ALTER TABLE strikes DROP COLUMN gates;"
                     "ALTER TABLE strikes DROP COLUMN gate_text;"
                     "ALTER TABLE strikes DROP COLUMN velocity_resolved;"
                     "ALTER TABLE strikes DROP COLUMN accepted;"
                     "ALTER TABLE trials DROP COLUMN settings;"
                     "ALTER TABLE strikes DROP COLUMN foot_strike_angle_deg;"
                     "ALTER TABLE strikes DROP COLUMN file_event_onset;"
                     "CREATE TABLE t6 AS SELECT * FROM trials; DROP TABLE trials;"
                     "CREATE TABLE trials (id INTEGER PRIMARY KEY, subject_id INTEGER NOT NULL"
                     " REFERENCES subjects(id) ON DELETE RESTRICT, condition TEXT NOT NULL"
                     " CHECK (condition IN ('overground', 'treadmill')), belt_speed REAL,"
                     " footwear TEXT NOT NULL DEFAULT '', pattern TEXT NOT NULL DEFAULT '',"
                     " notes TEXT NOT NULL DEFAULT '', created TEXT NOT NULL, status TEXT NOT"
                     " NULL DEFAULT 'pending', reason TEXT NOT NULL DEFAULT '',"
                     " pipeline_version TEXT, analysed TEXT, kind TEXT NOT NULL DEFAULT"
                     " 'running' CHECK (kind IN ('running', 'static')));"
                     "INSERT INTO trials SELECT * FROM t6; DROP TABLE t6;"
                     "CREATE INDEX trials_subject ON trials(subject_id);"
                     "CREATE INDEX trials_created ON trials(created);"
                     "PRAGMA user_version = 7; COMMIT;",
                     NULL, NULL, NULL),
        SQLITE_OK);
    assert_int_not_equal(
        sqlite3_exec(h, "UPDATE trials SET condition = 'fatigued'", NULL, NULL, NULL), SQLITE_OK);
    sqlite3_close(h);
    assert_int_equal(sl_db_open(&f->db, f->path, &err), SL_OK);
    assert_int_equal(sl_db_user_version(f->db), sl_db_schema_version());
    assert_int_equal(sqlite3_open(f->path, &h), SQLITE_OK);
    assert_int_equal(count_h(h, "SELECT count(*) FROM trials"), 2);
    char q[160];
    snprintf(q, sizeof q, "SELECT count(*) FROM trial_tags WHERE trial_id IN (%lld, %lld)",
             (long long)t1, (long long)t2);
    assert_int_equal(count_h(h, q), 2);
    snprintf(q, sizeof q, "SELECT count(*) FROM trial_files WHERE trial_id = %lld", (long long)t2);
    assert_int_equal(count_h(h, q), 1);
    assert_int_equal(count_h(h, "SELECT count(*) FROM pragma_foreign_key_check"), 0);
    assert_int_equal(count_h(h, "SELECT count(*) FROM sqlite_schema WHERE name IN"
                                " ('trials_subject', 'trials_created', 'trials_new')"),
                     2);
    sqlite3_close(h);
    /* free text now; foreign keys on again in the library's connection */
    sl_db_trial t = {.subject_id = sid,
                     .condition = "treadmill 5% incline",
                     .belt_speed = 3.0,
                     .footwear = "",
                     .pattern = "",
                     .notes = ""};
    int64_t t3 = 0;
    assert_int_equal(sl_db_trial_create(f->db, &t, &t3, &err), SL_OK);
    assert_true(t3 > t2);
    assert_int_equal(sl_db_trial_delete(f->db, t2, &err), SL_OK);
    assert_int_equal(sqlite3_open(f->path, &h), SQLITE_OK);
    assert_int_equal(count_h(h, "SELECT count(*) FROM trial_files"), 0); /* cascaded */
    sqlite3_close(h);
}

/* A change whose audit row cannot be written is not stored: the audit
 * insert is made to fail by a trigger, and the change rolls back. */
static void test_failed_audit_rolls_back(void **state) {
    fixture *f = *state;
    sl_error err;
    int64_t sid = subject(f->db, "A-1");
    /* the audit insert made to fail (PostgreSQL: a plpgsql trigger) */
    sl_sql *h = NULL;
    assert_int_equal(sl_sql_open(&h, f->path, &err), SL_OK);
    assert_int_equal(sl_sql_exec(h, pg_base ? "CREATE FUNCTION no_audit() RETURNS trigger"
                                              " LANGUAGE plpgsql AS $$BEGIN RAISE EXCEPTION"
                                              " 'audit refused'; END$$;"
                                              "CREATE TRIGGER no_audit BEFORE INSERT ON audit"
                                              " FOR EACH ROW EXECUTE FUNCTION no_audit()"
                                            : "CREATE TRIGGER no_audit BEFORE INSERT ON audit"
                                              " BEGIN SELECT RAISE(ABORT, 'audit refused'); END"),
                     SL_SQL_OK);
    sl_sql_close(h);

    sl_db_subject s = {
        .code = "A-2", .name = "", .sex = "", .notes = "", .mass = NAN, .height = NAN};
    int64_t id = 0;
    int ret = sl_db_begin(f->db, &err);
    if (ret == SL_OK)
        ret = sl_db_subject_create(f->db, &s, &id, &err);
    assert_int_equal(ret, SL_OK);
    assert_int_not_equal(sl_db_audit_end(f->db, ret, 0, "create", "subject", id, "A-2", &err),
                         SL_OK);
    assert_int_equal(count_rows(f, "subjects WHERE code = 'A-2'"), 0);

    ret = sl_db_begin(f->db, &err);
    if (ret == SL_OK)
        ret = sl_db_subject_delete(f->db, sid, &err);
    assert_int_not_equal(sl_db_audit_end(f->db, ret, 0, "delete", "subject", sid, NULL, &err),
                         SL_OK);
    assert_int_equal(count_rows(f, "subjects WHERE code = 'A-1'"), 1);
    assert_int_equal(count_rows(f, "audit"), 0);

    /* a failed change writes no audit row and stays failed */
    ret = sl_db_begin(f->db, &err);
    if (ret == SL_OK)
        ret = sl_db_subject_delete(f->db, 999, &err);
    assert_int_equal(sl_db_audit_end(f->db, ret, 0, "delete", "subject", 999, NULL, &err),
                     SL_ENOTFOUND);
}

/* the analysis queue (jobs.c): a job is one worker's at a time; a lease run
 * out lets another take it, and the first can then neither hold nor finish
 * it; the batch counts what is done */
static void test_jobs(void **state) {
    fixture *f = *state;
    sl_error err;
    int64_t subj = subject(f->db, "J-1");
    int64_t t1 = trial(f->db, subj, NULL), t2 = trial(f->db, subj, NULL);
    (void)trial(f->db, subj, NULL); /* no file: no job */
    assert_int_equal(sl_db_file_add(f->db, t1, "a.c3d", "x", 1, NULL, NULL, &err), SL_OK);
    assert_int_equal(sl_db_file_add(f->db, t2, "b.c3d", "y", 1, NULL, NULL, &err), SL_OK);
    int64_t bid = 0, total = 0;
    assert_int_equal(sl_db_begin(f->db, &err), SL_OK);
    assert_int_equal(sl_db_job_batch_create(f->db, "every", 0, "v1", 0, &bid, &total, &err),
                     SL_EINVAL);
    assert_string_equal(err.field, "kind");
    assert_int_equal(sl_db_job_batch_create(f->db, "subject", subj, "v1", 0, &bid, &total, &err),
                     SL_OK);
    assert_int_equal(sl_db_commit(f->db, &err), SL_OK);
    assert_int_equal(total, 2);
    sl_db_job a, b, c;
    assert_int_equal(sl_db_job_claim(f->db, "A", 60, 3, &a, &err), SL_OK);
    assert_int_equal(a.trial_id, t1);
    assert_int_equal(a.attempts, 1);
    assert_int_equal(sl_db_job_claim(f->db, "B", 60, 3, &b, &err), SL_OK);
    assert_int_equal(b.trial_id, t2);
    assert_int_equal(sl_db_job_claim(f->db, "C", 60, 3, &c, &err), SL_OK);
    assert_int_equal(c.id, 0); /* both taken */
    /* B cannot hold or finish A's job */
    assert_int_equal(sl_db_begin(f->db, &err), SL_OK);
    assert_int_equal(sl_db_job_hold(f->db, a.id, "B", 60, &err), SL_DB_ECONFLICT);
    assert_int_equal(sl_db_job_hold(f->db, a.id, "A", 60, &err), SL_OK);
    assert_int_equal(sl_db_job_finish(f->db, a.id, "B", 1, NULL, 0, &err), SL_DB_ECONFLICT);
    assert_int_equal(sl_db_job_finish(f->db, a.id, "A", 1, NULL, 2, &err), SL_OK);
    assert_int_equal(sl_db_commit(f->db, &err), SL_OK);
    sl_db_job_batch bt;
    assert_int_equal(sl_db_job_batch_get(f->db, bid, &bt, &err), SL_OK);
    assert_int_equal(bt.total, 2);
    assert_int_equal(bt.done, 1);
    assert_int_equal(bt.running, 1);
    assert_int_equal(bt.unmatched_edits, 2);
    assert_string_equal(bt.finished, "");
    /* B's lease runs out: C takes the job, B's finish is refused */
    assert_int_equal(sl_db_begin(f->db, &err), SL_OK);
    assert_int_equal(sl_db_job_hold(f->db, b.id, "B", 0.001, &err), SL_OK);
    assert_int_equal(sl_db_commit(f->db, &err), SL_OK);
    struct timespec ts = {0, 20 * 1000 * 1000};
    nanosleep(&ts, NULL);
    assert_int_equal(sl_db_job_claim(f->db, "C", 60, 3, &c, &err), SL_OK);
    assert_int_equal(c.id, b.id);
    assert_int_equal(c.attempts, 2);
    assert_int_equal(sl_db_job_finish(f->db, b.id, "B", 1, NULL, 0, &err), SL_DB_ECONFLICT);
    assert_int_equal(sl_db_job_finish(f->db, c.id, "C", 0, "unreadable", 0, &err), SL_OK);
    assert_int_equal(sl_db_job_batch_get(f->db, bid, &bt, &err), SL_OK);
    assert_int_equal(bt.done, 1);
    assert_int_equal(bt.failed, 1);
    assert_string_not_equal(bt.finished, "");
    assert_int_equal(sl_db_job_batch_get(f->db, bid + 1, &bt, &err), SL_ENOTFOUND);
    /* a deleted trial takes its jobs along and counts as done */
    assert_int_equal(sl_db_begin(f->db, &err), SL_OK);
    assert_int_equal(sl_db_job_batch_create(f->db, "trial", t1, "v1", 0, &bid, &total, &err),
                     SL_OK);
    assert_int_equal(sl_db_commit(f->db, &err), SL_OK);
    assert_int_equal(total, 1);
    assert_int_equal(sl_db_begin(f->db, &err), SL_OK);
    assert_int_equal(sl_db_trial_delete(f->db, t1, &err), SL_OK);
    assert_int_equal(sl_db_commit(f->db, &err), SL_OK);
    assert_int_equal(sl_db_job_batch_get(f->db, bid, &bt, &err), SL_OK);
    assert_int_equal(bt.done, 1);
    assert_int_equal(bt.queued, 0);
    int64_t pending = -1;
    assert_int_equal(sl_db_job_pending(f->db, &pending, &err), SL_OK);
    assert_int_equal(pending, 0);
}

int main(void) {
    const char *engine = getenv("SL_TEST_DB_ENGINE");
    if (engine && !strcmp(engine, "pg") && !(pg_base = pg_test_url("test_db on PostgreSQL")))
        return pg_test_missing();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_failed_audit_rolls_back, setup, teardown),
        cmocka_unit_test_setup_teardown(test_migrations, setup, teardown),
        cmocka_unit_test_setup_teardown(test_migration_free_conditions, setup, teardown),
        cmocka_unit_test_setup_teardown(test_subjects, setup, teardown),
        cmocka_unit_test_setup_teardown(test_read_hold, setup, teardown),
        cmocka_unit_test_setup_teardown(test_read_memo, setup, teardown),
        cmocka_unit_test_setup_teardown(test_trials_and_tags, setup, teardown),
        cmocka_unit_test_setup_teardown(test_files, setup, teardown),
        cmocka_unit_test_setup_teardown(test_uploads, setup, teardown),
        cmocka_unit_test_setup_teardown(test_upload_discard_stored, setup, teardown),
        cmocka_unit_test_setup_teardown(test_jobs, setup, teardown),
        cmocka_unit_test_setup_teardown(test_server_leases, setup, teardown),
        cmocka_unit_test_setup_teardown(test_login_throttle, setup, teardown),
        cmocka_unit_test_setup_teardown(test_strikes, setup, teardown),
        cmocka_unit_test_setup_teardown(test_curation, setup, teardown),
        cmocka_unit_test_setup_teardown(test_migration7_keeps_curation, setup, teardown),
        cmocka_unit_test_setup_teardown(test_rollback_stores_nothing, setup, teardown),
        cmocka_unit_test_setup_teardown(test_users_sessions_tokens, setup, teardown),
        cmocka_unit_test_setup_teardown(test_token_times, setup, teardown),
        cmocka_unit_test_setup_teardown(test_anthropometrics, setup, teardown),
        cmocka_unit_test_setup_teardown(test_backup_and_audit, setup, teardown),
        cmocka_unit_test_setup_teardown(test_migration13_si_sources, setup, teardown),
        cmocka_unit_test_setup_teardown(test_migration17_strike_angles, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
