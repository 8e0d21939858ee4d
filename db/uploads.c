/* uploads.c: request bodies staged in the database while they arrive, so a
 * large or slow upload holds a bounded amount of server memory. An upload is
 * a row of uploads with its parts in upload_parts, in arrival order. When
 * the body is complete its bytes are read back, analysed and stored in
 * trial_files by the upload's transaction, which also deletes the staging
 * rows: a trial never shows a half-received file. Rows left by a dropped
 * client are removed by sl_db_upload_discard, those of a stopped or killed
 * server by servers.c (each upload names the server staging it). */
#include <stdlib.h>
#include <string.h>

#include "db_internal.h"

static int upload_check(sl_db *db, int64_t trial_id, const char *name, sl_error *err) {
    static const char q_trial[] = "SELECT 1 FROM trials WHERE id = ?1";
    sl_sql_stmt *st;
    SL_STMT_OR_RETURN(st, db, q_trial, err);
    int rc = sl_sql_bind_int64(st, 1, trial_id);
    SL_BIND_CHECK(rc, st, db, err);
    rc = sl_sql_step(st);
    sl_db_done(st);
    if (rc == SL_SQL_DONE)
        return sl_error_set(err, SL_ENOTFOUND, "id", "no trial %lld", (long long)trial_id);
    if (rc != SL_SQL_ROW)
        return sl_db_fail(db, rc, "finding the trial", err);
    return sl_db_file_name_free(db, trial_id, name, err);
}

int sl_db_upload_check(sl_db *db, int64_t trial_id, const char *name, sl_error *err) {
    SL_DB_RETURN_IN_SNAPSHOT(db, err, upload_check(db, trial_id, name, err));
}

int sl_db_upload_start(sl_db *db, int64_t trial_id, const char *name, int64_t server_id,
                       int64_t *id, sl_error *err) {
    static const char q_add[] = "INSERT INTO uploads (trial_id, name, created, server_id)"
                                " VALUES (?1, ?2, ?3, ?4) RETURNING id";
    int ret = upload_check(db, trial_id, name, err);
    if (ret != SL_OK)
        return ret;
    sl_sql_stmt *st;
    SL_STMT_OR_RETURN(st, db, q_add, err);
    int rc = sl_sql_bind_int64(st, 1, trial_id);
    SL_BIND(rc, sl_db_bind_text(st, 2, name));
    SL_BIND(rc, sl_db_bind_now(st, 3));
    SL_BIND(rc, server_id > 0 ? sl_sql_bind_int64(st, 4, server_id) : sl_sql_bind_null(st, 4));
    SL_BIND_CHECK(rc, st, db, err);
    return sl_db_insert_id(db, st, id, "starting an upload", err);
}

static int append_part(sl_db *db, int64_t id, const void *data, size_t n, sl_error *err) {
    static const char q_part[] = "INSERT INTO upload_parts (upload_id, data) VALUES (?1, ?2)";
    static const char q_count[] = "UPDATE uploads SET received = received + ?2 WHERE id = ?1";
    sl_sql_stmt *st;
    SL_STMT_OR_RETURN(st, db, q_count, err);
    int rc = sl_sql_bind_int64(st, 1, id);
    SL_BIND(rc, sl_sql_bind_int64(st, 2, (int64_t)n));
    SL_BIND_CHECK(rc, st, db, err);
    int ret = sl_db_exec_stmt(db, st, "counting upload bytes", err);
    if (ret != SL_OK)
        return ret;
    if (sl_sql_changes(db->h) == 0)
        return sl_error_set(err, SL_ENOTFOUND, "upload", "no upload %lld in progress",
                            (long long)id);
    SL_STMT_OR_RETURN(st, db, q_part, err);
    rc = sl_sql_bind_int64(st, 1, id);
    SL_BIND(rc, sl_sql_bind_blob(st, 2, data, n));
    SL_BIND_CHECK(rc, st, db, err);
    return sl_db_exec_stmt(db, st, "storing upload bytes", err);
}

int sl_db_upload_append(sl_db *db, int64_t id, const void *data, size_t n, sl_error *err) {
    if (n == 0)
        return SL_OK;
    int started;
    int ret = sl_db_tx_begin(db, &started, err);
    if (ret != SL_OK)
        return ret;
    return sl_db_tx_end(db, started, append_part(db, id, data, n, err), err);
}

static int read_parts(sl_db *db, int64_t id, const void *tail, size_t ntail, char **data, size_t *n,
                      sl_error *err) {
    static const char q_size[] = "SELECT received FROM uploads WHERE id = ?1";
    static const char q_parts[] = "SELECT data FROM upload_parts WHERE upload_id = ?1 ORDER BY id";
    sl_sql_stmt *st;
    SL_STMT_OR_RETURN(st, db, q_size, err);
    int rc = sl_sql_bind_int64(st, 1, id);
    SL_BIND_CHECK(rc, st, db, err);
    rc = sl_sql_step(st);
    int64_t total = rc == SL_SQL_ROW ? sl_sql_col_int64(st, 0) : -1;
    sl_db_done(st);
    if (rc == SL_SQL_DONE)
        return sl_error_set(err, SL_ENOTFOUND, "upload", "no upload %lld in progress",
                            (long long)id);
    if (rc != SL_SQL_ROW)
        return sl_db_fail(db, rc, "reading an upload", err);
    SL_STMT_OR_RETURN(st, db, q_parts, err);
    rc = sl_sql_bind_int64(st, 1, id);
    SL_BIND_CHECK(rc, st, db, err);
    char *buf = malloc((size_t)total + ntail + 1);
    if (!buf) {
        sl_db_done(st);
        return sl_error_set(err, SL_ENOMEM, "", "out of memory for an upload of %lld bytes",
                            (long long)total);
    }
    size_t got = 0;
    int ret = SL_OK;
    while ((rc = sl_sql_step(st)) == SL_SQL_ROW) {
        size_t len = (size_t)sl_sql_col_bytes(st, 0);
        if (len > (size_t)total - got) {
            ret = sl_error_set(err, SL_EFORMAT, "upload",
                               "upload %lld is damaged: more bytes "
                               "than counted",
                               (long long)id);
            break;
        }
        if (len)
            memcpy(buf + got, sl_sql_col_blob(st, 0), len);
        got += len;
    }
    if (ret == SL_OK && rc != SL_SQL_DONE)
        ret = sl_db_fail(db, rc, "reading an upload", err);
    sl_db_done(st);
    if (ret == SL_OK && got != (size_t)total)
        ret = sl_error_set(err, SL_EFORMAT, "upload", "upload %lld is damaged: %zu of %lld bytes",
                           (long long)id, got, (long long)total);
    if (ret != SL_OK) {
        free(buf);
        return ret;
    }
    if (ntail)
        memcpy(buf + got, tail, ntail);
    got += ntail;
    buf[got] = '\0';
    *data = buf;
    *n = got;
    return SL_OK;
}

int sl_db_upload_read(sl_db *db, int64_t id, char **data, size_t *n, sl_error *err) {
    return sl_db_upload_read_tail(db, id, NULL, 0, data, n, err);
}

int sl_db_upload_read_tail(sl_db *db, int64_t id, const void *tail, size_t ntail, char **data,
                           size_t *n, sl_error *err) {
    *data = NULL;
    *n = 0;
    SL_DB_RETURN_IN_SNAPSHOT(db, err, read_parts(db, id, tail, ntail, data, n, err));
}

int sl_db_upload_discard(sl_db *db, int64_t id, sl_error *err) {
    static const char sql[] = "DELETE FROM uploads WHERE id = ?1"; /* parts: cascade */
    sl_sql_stmt *st;
    SL_STMT_OR_RETURN(st, db, sql, err);
    int rc = sl_sql_bind_int64(st, 1, id);
    SL_BIND_CHECK(rc, st, db, err);
    return sl_db_exec_stmt(db, st, "discarding an upload", err);
}

int sl_db_upload_discard_stored(sl_db *db, int64_t id, sl_error *err) {
    if (sl_sql_engine(db->h) != SL_SQL_SQLITE) /* PostgreSQL overwrites nothing on delete */
        return sl_db_upload_discard(db, id, err);
    sl_sql_stmt *st;
    SL_STMT_OR_RETURN(st, db, "PRAGMA secure_delete", err);
    int rc = sl_sql_step(st);
    int64_t was = rc == SL_SQL_ROW ? sl_sql_col_int64(st, 0) : -1;
    sl_db_done(st);
    if (was < 0)
        return sl_db_fail(db, rc, "reading secure_delete", err);
    if (was != 0 && (rc = sl_sql_exec(db->h, "PRAGMA secure_delete = 0")) != SL_SQL_OK)
        return sl_db_fail(db, rc, "setting secure_delete", err);
    int ret = sl_db_upload_discard(db, id, err);
    if (was != 0 &&
        (rc = sl_sql_exec(db->h, was == 2 ? "PRAGMA secure_delete = FAST"
                                          : "PRAGMA secure_delete = 1")) != SL_SQL_OK &&
        ret == SL_OK)
        ret = sl_db_fail(db, rc, "restoring secure_delete", err);
    return ret;
}

int sl_db_upload_discard_all(sl_db *db, int64_t *n, sl_error *err) {
    static const char sql[] = "DELETE FROM uploads";
    sl_sql_stmt *st;
    SL_STMT_OR_RETURN(st, db, sql, err);
    int ret = sl_db_exec_stmt(db, st, "discarding unfinished uploads", err);
    if (ret == SL_OK && n)
        *n = sl_sql_changes(db->h);
    return ret;
}
