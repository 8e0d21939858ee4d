/* test_schema_pg.c: the PostgreSQL schema that sl_db_open builds (the
 * baseline of db/schema_pg.c and any later migration; schema_version aside)
 * against the SQLite schema that the migrations build: the same tables, the same
 * columns in the same order (names compared in lower case, as PostgreSQL
 * folds them), the same types (INTEGER = bigint, REAL = double precision,
 * TEXT = text, BLOB = bytea), the same NOT NULLs outside primary keys, and
 * the same named indexes. Needs SL_TEST_PG (skips without, fails under
 * CI=true). */
#include <ctype.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "pg_test.h"
#include "sl_db.h"
#include "sql.h"

char *mkdtemp(char *template); /* POSIX 2008, not declared under -std=c11 */

static const char *base_url;

/* one line per column: "table.column type notnull", or per index "index name" */
typedef struct {
    char line[400][128];
    int n;
} listing;

static void lower(char *s) {
    for (; *s; s++)
        *s = (char)tolower((unsigned char)*s);
}

static void add(listing *l, const char *fmt, const char *a, const char *b, const char *c,
                const char *d) {
    assert_true(l->n < 400);
    snprintf(l->line[l->n], sizeof l->line[0], fmt, a, b, c, d);
    lower(l->line[l->n]);
    l->n++;
}

static void collect(sl_sql *c, const char *sql, listing *l, const char *fmt) {
    sl_sql_stmt *st = NULL;
    if (sl_sql_prepare(c, sql, &st) != SL_SQL_OK)
        fail_msg("%s: %s", sql, sl_sql_errmsg(c));
    int rc;
    while ((rc = sl_sql_step(st)) == SL_SQL_ROW) {
        const char *v[4] = {"", "", "", ""};
        for (int i = 0; i < sl_sql_col_count(st) && i < 4; i++)
            v[i] = sl_sql_col_text(st, i);
        add(l, fmt, v[0], v[1], v[2], v[3]);
    }
    if (rc != SL_SQL_DONE)
        fail_msg("%s: %s", sql, sl_sql_errmsg(c));
    sl_sql_finalize(st);
}

static void test_same_tables_columns_indexes(void **state) {
    (void)state;
    /* SQLite: a fresh database, every migration applied */
    char dir[64] = "/tmp/sl-schematest-XXXXXX", path[128];
    assert_non_null(mkdtemp(dir));
    snprintf(path, sizeof path, "%s/lab.db", dir);
    sl_error err;
    sl_db *db = NULL;
    if (sl_db_open(&db, path, &err) != SL_OK)
        fail_msg("open %s: %s", path, err.message);
    sl_db_close(db);
    sl_sql *lite = NULL;
    assert_int_equal(sl_sql_open(&lite, path, &err), SL_OK);
    static listing a, b;
    a.n = b.n = 0;
    collect(lite,
            "SELECT m.name, p.name,"
            " CASE upper(p.type) WHEN 'INTEGER' THEN 'bigint' WHEN 'REAL' THEN 'double'"
            "  WHEN 'TEXT' THEN 'text' WHEN 'BLOB' THEN 'bytea' ELSE p.type END,"
            " CASE WHEN p.pk > 0 THEN 'key' WHEN p.\"notnull\" THEN 'not null' ELSE 'null' END"
            " FROM sqlite_schema m, pragma_table_info(m.name) p"
            " WHERE m.type = 'table' AND m.name NOT LIKE 'sqlite_%'"
            " ORDER BY m.name, p.cid",
            &a, "%s.%s %s %s");
    collect(lite,
            "SELECT name FROM sqlite_schema WHERE type = 'index' AND sql IS NOT NULL"
            " ORDER BY name",
            &a, "index %s%s%s%s");
    sl_sql_close(lite);
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    assert_int_equal(system(cmd), 0);

    /* PostgreSQL: a fresh database with the baseline */
    char name[64], url[1024];
    assert_int_equal(pg_test_create(base_url, "sl_schematest", name, sizeof name, url,
                                    sizeof url),
                     0);
    /* the migration runner's first open: the baseline and the version */
    if (sl_db_open(&db, url, &err) != SL_OK)
        fail_msg("open %s: %s", url, err.message);
    assert_int_equal(sl_db_user_version(db), sl_db_schema_version());
    sl_db_close(db);
    sl_sql *pg = NULL;
    assert_int_equal(sl_sql_open(&pg, url, &err), SL_OK);
    collect(pg,
            "SELECT c.table_name, c.column_name,"
            " CASE c.data_type WHEN 'double precision' THEN 'double' ELSE c.data_type END,"
            " CASE WHEN k.column_name IS NOT NULL THEN 'key'"
            "  WHEN c.is_nullable = 'NO' THEN 'not null' ELSE 'null' END"
            " FROM information_schema.columns c"
            " LEFT JOIN (SELECT u.table_name, u.column_name"
            "  FROM information_schema.table_constraints t"
            "  JOIN information_schema.key_column_usage u USING (constraint_schema,"
            "   constraint_name)"
            "  WHERE t.constraint_type = 'PRIMARY KEY' AND t.table_schema = current_schema())"
            "  k USING (table_name, column_name)"
            " WHERE c.table_schema = current_schema()"
            " AND c.table_name NOT IN ('schema_version', 'data_version', 'data_version_bumps')"
            " ORDER BY c.table_name COLLATE \"C\", c.ordinal_position",
            &b, "%s.%s %s %s");
    collect(pg,
            "SELECT i.indexname FROM pg_indexes i WHERE i.schemaname = current_schema()"
            " AND NOT EXISTS (SELECT 1 FROM pg_constraint k WHERE k.conname = i.indexname)"
            " ORDER BY i.indexname COLLATE \"C\"",
            &b, "index %s%s%s%s");
    sl_sql_close(pg);
    pg_test_drop(base_url, name);

    /* both listings are in the same order (tables by name in byte order,
     * columns by position, then indexes by name): compared line by line */
    int bad = 0;
    for (int i = 0; i < a.n || i < b.n; i++) {
        const char *x = i < a.n ? a.line[i] : "(none)", *y = i < b.n ? b.line[i] : "(none)";
        if (strcmp(x, y)) {
            fprintf(stderr, "SQLite: %-50s PostgreSQL: %s\n", x, y);
            bad++;
        }
    }
    assert_int_equal(bad, 0);
    assert_true(a.n > 150); /* every table was listed, not an empty schema */
}

int main(void) {
    if (!(base_url = pg_test_url("test_schema_pg")))
        return pg_test_missing();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_same_tables_columns_indexes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
