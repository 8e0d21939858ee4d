/* tokens.c: API tokens for scripts (Authorization: Bearer slt_...). The
 * secret is shown once at creation; the database keeps its SHA-256 and a
 * short prefix to recognise it in listings. */
#include <stdio.h>
#include <string.h>

#include "db_internal.h"

int sl_db_token_create(sl_db *db, int64_t user_id, const char *name, int expires_days,
                       char secret[SL_DB_SECRET_LEN], int64_t *id, sl_error *err) {
    static const char sql[] =
        "INSERT INTO tokens (user_id, name, prefix, hash, expires) VALUES (?1, ?2, ?3, ?4,"
        " CASE WHEN ?5 > 0 THEN strftime('%Y-%m-%dT%H:%M:%fZ', 'now', '+' || ?5 || ' days')"
        " END)";
    if (expires_days < 0 || expires_days > 3650)
        return sl_error_set(err, SL_EINVAL, "expires_in_days",
                            "a token expires after 1 to 3650 days (or never: 0)");
    if (name && strlen(name) > 64)
        return sl_error_set(err, SL_EINVAL, "name", "token name must be at most 64 bytes");
    char hex[65];
    int ret = sl_db_random_hex(hex, 32, err);
    if (ret != SL_OK)
        return ret;
    snprintf(secret, SL_DB_SECRET_LEN, "slt_%s", hex);
    char hash[65], prefix[13];
    sl_db_sha256_hex(hash, secret, strlen(secret));
    memcpy(prefix, secret, 12);
    prefix[12] = '\0';
    sqlite3_stmt *st;
    SL_STMT_OR_RETURN(st, db, sql, err);
    int rc = sqlite3_bind_int64(st, 1, user_id);
    SL_BIND(rc, sl_db_bind_text(st, 2, name));
    SL_BIND(rc, sl_db_bind_text(st, 3, prefix));
    SL_BIND(rc, sl_db_bind_text(st, 4, hash));
    SL_BIND(rc, sqlite3_bind_int(st, 5, expires_days));
    SL_BIND_CHECK(rc, st, db, err);
    ret = sl_db_exec_stmt(db, st, "creating a token", err);
    if (ret == SL_DB_ECONFLICT)
        return sl_error_set(err, SL_ENOTFOUND, "user_id", "no user %lld", (long long)user_id);
    if (ret == SL_OK && id)
        *id = sqlite3_last_insert_rowid(db->h);
    return ret;
}

int sl_db_token_lookup(sl_db *db, const char *secret, sl_db_user *user, sl_error *err) {
    static const char sql[] =
        "SELECT u.id, u.name, u.role, u.created, t.id,"
        " t.last_used IS NULL OR t.last_used < strftime('%Y-%m-%dT%H:%M:%fZ', 'now', '-60 seconds')"
        " FROM tokens t JOIN users u ON u.id = t.user_id"
        " WHERE t.hash = ?1 AND (t.expires IS NULL OR t.expires > "
        "strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))";
    static const char q_used[] =
        "UPDATE tokens SET last_used = strftime('%Y-%m-%dT%H:%M:%fZ', 'now') WHERE id = ?1";
    char hash[65];
    sl_db_sha256_hex(hash, secret, strlen(secret));
    sqlite3_stmt *st;
    SL_STMT_OR_RETURN(st, db, sql, err);
    int rc = sl_db_bind_text(st, 1, hash);
    SL_BIND_CHECK(rc, st, db, err);
    rc = sqlite3_step(st);
    int ret = SL_OK, stale = 0;
    int64_t tid = 0;
    if (rc == SQLITE_ROW) {
        user->id = sqlite3_column_int64(st, 0);
        snprintf(user->name, sizeof user->name, "%s", sl_db_col_text(st, 1));
        snprintf(user->role, sizeof user->role, "%s", sl_db_col_text(st, 2));
        snprintf(user->created, sizeof user->created, "%s", sl_db_col_text(st, 3));
        tid = sqlite3_column_int64(st, 4);
        stale = sqlite3_column_int(st, 5);
    } else if (rc == SQLITE_DONE) {
        ret = sl_error_set(err, SL_ENOTFOUND, "token", "unknown or expired API token");
    } else {
        ret = sl_db_fail(db, rc, "reading a token", err);
    }
    sl_db_done(st);
    /* last use, to the minute (one write per token and minute, not per
     * request); inside a caller's read snapshot it waits for the next use */
    if (ret == SL_OK && stale && sqlite3_get_autocommit(db->h)) {
        sqlite3_stmt *u = sl_db_stmt(db, q_used, NULL);
        if (u && sqlite3_bind_int64(u, 1, tid) == SQLITE_OK)
            (void)sl_db_exec_stmt(db, u, "recording a token's use", NULL);
        else if (u)
            sl_db_done(u);
    }
    return ret;
}

int sl_db_token_list(sl_db *db, int64_t user_id, sl_db_token_cb cb, void *ctx, sl_error *err) {
    static const char sql[] =
        "SELECT t.id, t.user_id, t.name, t.prefix, t.created, t.last_used, u.name, t.expires"
        " FROM tokens t JOIN users u ON u.id = t.user_id WHERE ?1 IS NULL OR t.user_id = ?1"
        " ORDER BY t.id";
    sqlite3_stmt *st;
    SL_STMT_OR_RETURN(st, db, sql, err);
    int rc = sl_db_bind_id(st, 1, user_id), ret = SL_OK;
    SL_BIND_CHECK(rc, st, db, err);
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
        sl_db_token t = {
            .id = sqlite3_column_int64(st, 0),
            .user_id = sqlite3_column_int64(st, 1),
            .name = sl_db_col_text(st, 2),
            .prefix = sl_db_col_text(st, 3),
            .created = sl_db_col_text(st, 4),
            .last_used = sqlite3_column_type(st, 5) == SQLITE_NULL ? NULL : sl_db_col_text(st, 5),
            .user = sl_db_col_text(st, 6),
            .expires = sqlite3_column_type(st, 7) == SQLITE_NULL ? NULL : sl_db_col_text(st, 7),
        };
        if ((ret = cb(ctx, &t)) != 0)
            break;
    }
    if (ret == SL_OK && rc != SQLITE_DONE)
        ret = sl_db_fail(db, rc, "listing tokens", err);
    sl_db_done(st);
    return ret;
}

int sl_db_token_delete(sl_db *db, int64_t id, int64_t user_id, sl_error *err) {
    static const char sql[] = "DELETE FROM tokens WHERE id = ?1 AND (?2 IS NULL OR user_id = ?2)";
    sqlite3_stmt *st;
    SL_STMT_OR_RETURN(st, db, sql, err);
    int rc = sqlite3_bind_int64(st, 1, id);
    SL_BIND(rc, sl_db_bind_id(st, 2, user_id));
    SL_BIND_CHECK(rc, st, db, err);
    int ret = sl_db_exec_stmt(db, st, "revoking a token", err);
    if (ret == SL_OK && sqlite3_changes(db->h) == 0)
        return sl_error_set(err, SL_ENOTFOUND, "id", "no token %lld", (long long)id);
    return ret;
}
