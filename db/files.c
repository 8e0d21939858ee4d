/* files.c: the original bytes of every uploaded file, kept unchanged with
 * their size and SHA-256, so a trial can be re-analysed or downloaded. */
#include <stdio.h>
#include <string.h>

#include "db_internal.h"

int sl_db_file_name_free(sl_db *db, int64_t trial_id, const char *name, sl_error *err) {
    static const char sql[] = "SELECT 1 FROM trial_files WHERE trial_id = ?1 AND name = ?2";
    sl_sql_stmt *st;
    SL_STMT_OR_RETURN(st, db, sql, err);
    int rc = sl_sql_bind_int64(st, 1, trial_id);
    SL_BIND(rc, sl_db_bind_text(st, 2, name));
    SL_BIND_CHECK(rc, st, db, err);
    rc = sl_sql_step(st);
    sl_db_done(st);
    if (rc == SL_SQL_ROW)
        return sl_error_set(err, SL_DB_ECONFLICT, "name",
                            "trial %lld already has a file named \"%s\"", (long long)trial_id,
                            name);
    return rc == SL_SQL_DONE ? SL_OK : sl_db_fail(db, rc, "checking file names", err);
}

int sl_db_file_add(sl_db *db, int64_t trial_id, const char *name, const void *data, size_t n,
                   int64_t *id, char sha256_out[65], sl_error *err) {
    if (n > SL_DB_MAX_BLOB)
        return sl_error_set(err, SL_ETOOBIG, "body", "file of %zu bytes is too large", n);
    char sha[65];
    sl_db_sha256_hex(sha, n ? data : "", n);
    int ret = sl_db_file_add_sha256(db, trial_id, name, data, n, sha, id, err);
    if (ret == SL_OK && sha256_out)
        memcpy(sha256_out, sha, sizeof sha);
    return ret;
}

int sl_db_file_add_sha256(sl_db *db, int64_t trial_id, const char *name, const void *data, size_t n,
                          const char *sha, int64_t *id, sl_error *err) {
    static const char sql[] =
        "INSERT INTO trial_files (trial_id, name, size, sha256, data, created)"
        " VALUES (?1, ?2, ?3, ?4, ?5, ?6) RETURNING id";
    if (n > SL_DB_MAX_BLOB)
        return sl_error_set(err, SL_ETOOBIG, "body", "file of %zu bytes is too large", n);
    if (!sha || strlen(sha) != 64)
        return sl_error_set(err, SL_EINVAL, "sha256", "a file's SHA-256 is 64 hex digits");
    int ret = sl_db_file_name_free(db, trial_id, name, err);
    if (ret != SL_OK)
        return ret;
    sl_sql_stmt *st;
    SL_STMT_OR_RETURN(st, db, sql, err);
    int rc = sl_sql_bind_int64(st, 1, trial_id);
    SL_BIND(rc, sl_db_bind_text(st, 2, name));
    SL_BIND(rc, sl_sql_bind_int64(st, 3, (int64_t)n));
    SL_BIND(rc, sl_db_bind_text(st, 4, sha));
    SL_BIND(rc, sl_sql_bind_blob(st, 5, n ? data : "", n));
    SL_BIND(rc, sl_db_bind_now(st, 6));
    if (rc != SL_SQL_OK) {
        sl_db_done(st);
        return sl_db_fail(db, rc, "binding a file", err);
    }
    ret = sl_db_insert_id(db, st, id, "storing a file", err);
    if (ret == SL_DB_ECONFLICT)
        return sl_error_set(err, SL_ENOTFOUND, "id", "no trial %lld", (long long)trial_id);
    return ret;
}

static int each_row(sl_db *db, sl_sql_stmt *st, int with_data, sl_db_file_cb cb, void *ctx,
                    int *nrows, sl_error *err) {
    int rc, ret = SL_OK;
    *nrows = 0;
    while ((rc = sl_sql_step(st)) == SL_SQL_ROW) {
        sl_db_file f = {
            .id = sl_sql_col_int64(st, 0),
            .trial_id = sl_sql_col_int64(st, 1),
            .name = sl_db_col_text(st, 2),
            .size = sl_sql_col_int64(st, 3),
            .sha256 = sl_db_col_text(st, 4),
            .created = sl_db_col_text(st, 5),
        };
        const void *data = NULL;
        if (with_data) {
            data = sl_sql_col_blob(st, 6);
            if (!data)
                data = "";
            if ((int64_t)sl_sql_col_bytes(st, 6) != f.size) {
                ret = sl_error_set(err, SL_EFORMAT, "file", "stored file %lld is damaged",
                                   (long long)f.id);
                break;
            }
        }
        ++*nrows;
        if ((ret = cb(ctx, &f, data)) != 0)
            break;
    }
    if (ret == SL_OK && rc != SL_SQL_DONE)
        ret = sl_db_fail(db, rc, "reading files", err);
    sl_db_done(st);
    return ret;
}

int sl_db_file_list(sl_db *db, int64_t trial_id, int with_data, sl_db_file_cb cb, void *ctx,
                    sl_error *err) {
    static const char q_meta[] =
        "SELECT id, trial_id, name, size, sha256, created FROM trial_files WHERE trial_id = ?1"
        " ORDER BY id";
    static const char q_data[] =
        "SELECT id, trial_id, name, size, sha256, created, data FROM trial_files"
        " WHERE trial_id = ?1 ORDER BY id";
    sl_sql_stmt *st;
    SL_STMT_OR_RETURN(st, db, with_data ? q_data : q_meta, err);
    int rc = sl_sql_bind_int64(st, 1, trial_id);
    SL_BIND_CHECK(rc, st, db, err);
    int n;
    return each_row(db, st, with_data, cb, ctx, &n, err);
}

/* One file of a trial, with or without its bytes. */
static int file_one(sl_db *db, int64_t trial_id, int64_t file_id, int with_data, sl_db_file_cb cb,
                    void *ctx, sl_error *err) {
    static const char q_data[] =
        "SELECT id, trial_id, name, size, sha256, created, data FROM trial_files"
        " WHERE trial_id = ?1 AND id = ?2";
    static const char q_meta[] = "SELECT id, trial_id, name, size, sha256, created FROM trial_files"
                                 " WHERE trial_id = ?1 AND id = ?2";
    sl_sql_stmt *st;
    SL_STMT_OR_RETURN(st, db, with_data ? q_data : q_meta, err);
    int rc = sl_sql_bind_int64(st, 1, trial_id);
    SL_BIND(rc, sl_sql_bind_int64(st, 2, file_id));
    SL_BIND_CHECK(rc, st, db, err);
    int n, ret = each_row(db, st, with_data, cb, ctx, &n, err);
    if (ret == SL_OK && n == 0)
        return sl_error_set(err, SL_ENOTFOUND, "file_id", "trial %lld has no file %lld",
                            (long long)trial_id, (long long)file_id);
    return ret;
}

int sl_db_file_get(sl_db *db, int64_t trial_id, int64_t file_id, sl_db_file_cb cb, void *ctx,
                   sl_error *err) {
    return file_one(db, trial_id, file_id, 1, cb, ctx, err);
}

int sl_db_file_meta(sl_db *db, int64_t trial_id, int64_t file_id, sl_db_file_cb cb, void *ctx,
                    sl_error *err) {
    return file_one(db, trial_id, file_id, 0, cb, ctx, err);
}

/* One short read transaction: the row must still be the file whose SHA-256
 * the download began with (a file deleted meanwhile, or its id taken by a
 * new one, is SL_ENOTFOUND), then the bytes through sl_sql_blob_read
 * (SQLite's incremental blob API: no copy of the whole file). */
int sl_db_file_read(sl_db *db, int64_t file_id, const char *sha256, uint64_t offset, void *buf,
                    size_t n, sl_error *err) {
    static const char sql[] = "SELECT size FROM trial_files WHERE id = ?1 AND sha256 = ?2";
    int started = 0;
    int ret = sl_db_read_begin(db, &started, err);
    if (ret != SL_OK)
        return ret;
    sl_sql_stmt *st = sl_db_stmt(db, sql, err);
    if (!st)
        return sl_db_read_end(db, started, err ? err->code : SL_EIO);
    int rc = sl_sql_bind_int64(st, 1, file_id);
    SL_BIND(rc, sl_db_bind_text(st, 2, sha256));
    if (rc == SL_SQL_OK)
        rc = sl_sql_step(st);
    int64_t size = rc == SL_SQL_ROW ? sl_sql_col_int64(st, 0) : -1;
    sl_db_done(st);
    if (rc != SL_SQL_ROW && rc != SL_SQL_DONE)
        return sl_db_read_end(db, started, sl_db_fail(db, rc, "reading a file", err));
    if (size < 0)
        return sl_db_read_end(db, started,
                              sl_error_set(err, SL_ENOTFOUND, "file_id",
                                           "file %lld was deleted or replaced during the download",
                                           (long long)file_id));
    if (offset > (uint64_t)size || n > (uint64_t)size - offset)
        return sl_db_read_end(db, started,
                              sl_error_set(err, SL_ERANGE, "offset",
                                           "bytes %llu..%llu are past the end of file %lld",
                                           (unsigned long long)offset,
                                           (unsigned long long)(offset + n), (long long)file_id));
    if (n == 0)
        return sl_db_read_end(db, started, SL_OK);
    rc = sl_sql_blob_read(db->h, "trial_files", "data", file_id, (int64_t)offset, buf, n);
    if (rc != SL_SQL_OK)
        ret = sl_db_fail(db, rc, "reading a file", err);
    return sl_db_read_end(db, started, ret);
}

static int find_sha_snapshot(sl_db *db, const char *sha256, int max,
                             int (*cb)(void *ctx, const sl_db_file_where *w), void *ctx,
                             sl_error *err) {
    static const char sql[] =
        "SELECT f.id, f.trial_id, t.subject_id, f.name, s.code, f.created FROM trial_files f"
        " JOIN trials t ON t.id = f.trial_id JOIN subjects s ON s.id = t.subject_id"
        " WHERE f.sha256 = ?1 ORDER BY f.id LIMIT ?2";
    sl_sql_stmt *st;
    SL_STMT_OR_RETURN(st, db, sql, err);
    int rc = sl_db_bind_text(st, 1, sha256);
    SL_BIND(rc, sl_sql_bind_int64(st, 2, max));
    SL_BIND_CHECK(rc, st, db, err);
    int ret = SL_OK;
    while ((rc = sl_sql_step(st)) == SL_SQL_ROW) {
        sl_db_file_where w;
        w.file_id = sl_sql_col_int64(st, 0);
        w.trial_id = sl_sql_col_int64(st, 1);
        w.subject_id = sl_sql_col_int64(st, 2);
        w.name = sl_db_col_text(st, 3);
        w.subject_code = sl_db_col_text(st, 4);
        w.created = sl_db_col_text(st, 5);
        if ((ret = cb(ctx, &w)) != 0)
            break;
    }
    if (ret == SL_OK && rc != SL_SQL_DONE)
        ret = sl_db_fail(db, rc, "finding files", err);
    sl_db_done(st);
    return ret;
}

int sl_db_file_find_sha256(sl_db *db, const char *sha256, int max,
                           int (*cb)(void *ctx, const sl_db_file_where *w), void *ctx,
                           sl_error *err) {
    SL_DB_RETURN_IN_SNAPSHOT(db, err, find_sha_snapshot(db, sha256, max, cb, ctx, err));
}
