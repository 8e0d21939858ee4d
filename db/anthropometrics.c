/* anthropometrics.c: each subject's 12-segment table (model.md): Table 4 by
 * default, or stored rows (scaled to the subject, or entered by hand). */
#include <stdio.h>
#include <string.h>

#include "db_internal.h"

int sl_db_anthro_get(sl_db *db, int64_t subject_id, sl_model *m, char source[16], sl_error *err) {
    static const char q_subject[] =
        "SELECT anthro_source, anthro_body_mass FROM subjects WHERE id = ?1";
    static const char q_rows[] =
        "SELECT segment, length, com_x, com_y, mass, inertia FROM anthropometrics"
        " WHERE subject_id = ?1 ORDER BY segment";
    sqlite3_stmt *st;
    SL_STMT_OR_RETURN(st, db, q_subject, err);
    int rc = sqlite3_bind_int64(st, 1, subject_id);
    SL_BIND_CHECK(rc, st, db, err);
    rc = sqlite3_step(st);
    if (rc != SQLITE_ROW) {
        int ret = rc == SQLITE_DONE ? sl_error_set(err, SL_ENOTFOUND, "id", "no subject %lld",
                                                   (long long)subject_id)
                                    : sl_db_fail(db, rc, "reading anthropometrics", err);
        sl_db_done(st);
        return ret;
    }
    snprintf(source, 16, "%s", sl_db_col_text(st, 0));
    double body_mass = sl_db_col_real(st, 1);
    sl_db_done(st);

    sl_model_default(m);
    if (!strcmp(source, "default"))
        return SL_OK;
    SL_STMT_OR_RETURN(st, db, q_rows, err);
    if ((rc = sqlite3_bind_int64(st, 1, subject_id)) != SQLITE_OK) {
        sl_db_done(st);
        return sl_db_fail(db, rc, "binding", err);
    }
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
        int s = sqlite3_column_int(st, 0);
        if (s < 0 || s >= SL_NSEG)
            continue;
        m->seg[s].length = sqlite3_column_double(st, 1);
        m->seg[s].com[0] = sqlite3_column_double(st, 2);
        m->seg[s].com[1] = sqlite3_column_double(st, 3);
        m->seg[s].mass = sqlite3_column_double(st, 4);
        m->seg[s].inertia = sqlite3_column_double(st, 5);
    }
    int ret = rc == SQLITE_DONE ? SL_OK : sl_db_fail(db, rc, "reading anthropometrics", err);
    sl_db_done(st);
    if (ret != SL_OK)
        return ret;
    if (body_mass > 0)
        m->body_mass = body_mass;
    for (int foot = 0; foot < 2; foot++)
        sl_sole_default(&m->sole[foot], m->seg[m->foot_segment[foot]].length);
    return SL_OK;
}

static int anthro_set(sl_db *db, int64_t subject_id, const char *source, const sl_model *m,
                      sl_error *err) {
    static const char q_del[] = "DELETE FROM anthropometrics WHERE subject_id = ?1";
    static const char q_ins[] =
        "INSERT INTO anthropometrics (subject_id, segment, length, com_x, com_y, mass, inertia)"
        " VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)";
    static const char q_src[] =
        "UPDATE subjects SET anthro_source = ?2, anthro_body_mass = ?3 WHERE id = ?1";
    int is_default = !strcmp(source, "default");
    if (!is_default && strcmp(source, "scaled") && strcmp(source, "entered"))
        return sl_error_set(err, SL_EINVAL, "source", "source must be default, scaled or entered");
    if (!is_default && sl_model_validate(m, err) != SL_OK)
        return SL_EINVAL;
    sqlite3_stmt *st;
    SL_STMT_OR_RETURN(st, db, q_src, err);
    int rc = sqlite3_bind_int64(st, 1, subject_id);
    SL_BIND(rc, sl_db_bind_text(st, 2, source));
    SL_BIND(rc, is_default ? sqlite3_bind_null(st, 3) : sqlite3_bind_double(st, 3, m->body_mass));
    SL_BIND_CHECK(rc, st, db, err);
    int ret = sl_db_exec_stmt(db, st, "setting anthropometrics", err);
    if (ret != SL_OK)
        return ret;
    if (sqlite3_changes(db->h) == 0)
        return sl_error_set(err, SL_ENOTFOUND, "id", "no subject %lld", (long long)subject_id);
    SL_STMT_OR_RETURN(st, db, q_del, err);
    if ((rc = sqlite3_bind_int64(st, 1, subject_id)) != SQLITE_OK) {
        sl_db_done(st);
        return sl_db_fail(db, rc, "binding", err);
    }
    if ((ret = sl_db_exec_stmt(db, st, "setting anthropometrics", err)) != SL_OK)
        return ret;
    if (is_default)
        return SL_OK;
    for (int s = 0; s < SL_NSEG; s++) {
        SL_STMT_OR_RETURN(st, db, q_ins, err);
        rc = sqlite3_bind_int64(st, 1, subject_id);
        SL_BIND(rc, sqlite3_bind_int(st, 2, s));
        SL_BIND(rc, sqlite3_bind_double(st, 3, m->seg[s].length));
        SL_BIND(rc, sqlite3_bind_double(st, 4, m->seg[s].com[0]));
        SL_BIND(rc, sqlite3_bind_double(st, 5, m->seg[s].com[1]));
        SL_BIND(rc, sqlite3_bind_double(st, 6, m->seg[s].mass));
        SL_BIND(rc, sqlite3_bind_double(st, 7, m->seg[s].inertia));
        SL_BIND_CHECK(rc, st, db, err);
        if ((ret = sl_db_exec_stmt(db, st, "storing a segment", err)) != SL_OK)
            return ret;
    }
    return SL_OK;
}

int sl_db_anthro_set(sl_db *db, int64_t subject_id, const char *source, const sl_model *m,
                     sl_error *err) {
    int started, ret = sl_db_tx_begin(db, &started, err);
    if (ret != SL_OK)
        return ret;
    return sl_db_tx_end(db, started, anthro_set(db, subject_id, source, m, err), err);
}
