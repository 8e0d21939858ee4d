/* http_subjects.c: subjects CRUD and each subject's anthropometric table. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "anthro.h"
#include "http.h"

static const char *const subject_keys[] = {"code", "name",   "sex",   "birth_year",
                                           "mass", "height", "notes", NULL};

static int add_subject(void *ctx, const sl_db_subject *s) {
    cJSON_AddItemToArray(ctx, sl_http_subject_json(s));
    return 0;
}

static int one_subject(void *ctx, const sl_db_subject *s) {
    *(cJSON **)ctx = sl_http_subject_json(s);
    return 0;
}

static cJSON *subject_json(sl_db *db, int64_t id, sl_error *err) {
    cJSON *o = NULL;
    if (sl_db_subject_get(db, id, one_subject, &o, err) == SL_OK && !o)
        sl_error_set(err, SL_ENOMEM, "", "out of memory building the subject");
    return o;
}

static int subject_row(int op, sl_db *db, const cJSON *obj, void *row, int64_t *id, sl_error *err) {
    if (op == SL_HTTP_ROW_CHECK)
        return sl_http_body_subject(obj, row, err);
    return op == SL_HTTP_ROW_CREATE ? sl_db_subject_create(db, row, id, err)
                                    : sl_db_subject_update(db, *id, row, err);
}

static const char *subject_code(const void *row) { /* the audit row's detail */
    return ((const sl_db_subject *)row)->code;
}

static const sl_http_record subject_record = {
    "subject",    "/api/v1/subjects", subject_keys, subject_row,
    subject_code, subject_json,       subject_json, NULL};

int sl_http_subjects_list(sl_http_req *req) {
    int64_t limit, offset, total = 0;
    if (sl_http_page_args(req, &limit, &offset))
        return -1;
    const char *q = sl_http_query(req, "q");
    if (q && strlen(q) > 200)
        return sl_http_error(req, 400, "invalid", "q", "q is longer than 200 bytes");
    cJSON *items = cJSON_CreateArray();
    sl_error err;
    int ret = sl_db_subject_list(sl_http_db(req), q && *q ? q : NULL, limit, offset, &total,
                                 add_subject, items, &err);
    return sl_http_page_reply(req, items, ret, &err, total, limit, offset);
}

int sl_http_subjects_create(sl_http_req *req) {
    sl_db_subject in;
    return sl_http_record_create(req, &subject_record, &in);
}

int sl_http_subjects_get(sl_http_req *req) {
    return sl_http_record_get(req, &subject_record);
}

int sl_http_subjects_patch(sl_http_req *req) {
    sl_db_subject in;
    return sl_http_record_patch(req, &subject_record, &in);
}

int sl_http_subjects_delete(sl_http_req *req) {
    sl_error err;
    sl_db *db = sl_http_db(req);
    const char *cascade = sl_http_query(req, "cascade");
    if (cascade && strcmp(cascade, "true") && strcmp(cascade, "false"))
        return sl_http_error(req, 400, "invalid", "cascade", "cascade must be true or false");
    int all = cascade && !strcmp(cascade, "true");
    /* cascade=true: the subject with its trials (files, strikes, edits), one
     * transaction with its audit row; without it a subject with trials is 409 */
    int64_t ntrials = 0;
    char detail[64] = "";
    int ret = sl_db_begin(db, &err);
    if (ret == SL_OK)
        ret = all ? sl_db_subject_delete_cascade(db, req->id[0], &ntrials, &err)
                  : sl_db_subject_delete(db, req->id[0], &err);
    if (ret == SL_DB_ECONFLICT)
        snprintf(err.message, sizeof err.message,
                 "subject %lld has trials: delete them first, or delete the subject with them "
                 "(?cascade=true)",
                 (long long)req->id[0]);
    if (all)
        snprintf(detail, sizeof detail, "with %lld trials", (long long)ntrials);
    if (sl_db_audit_end(db, ret, req->user.id, "delete", "subject", req->id[0], detail, &err))
        return sl_http_fail(req, &err);
    return sl_http_no_content(req);
}

int sl_http_anthro_get(sl_http_req *req) {
    sl_model m;
    char source[16];
    sl_error err;
    if (sl_anthro_load(sl_http_db(req), req->id[0], &m, source, &err) != SL_OK)
        return sl_http_fail(req, &err);
    return sl_http_json(req, 200, sl_http_anthro_json(req->id[0], source, &m));
}

typedef struct {
    double mass, height;
} mass_height;

static int get_mh(void *ctx, const sl_db_subject *s) {
    mass_height *mh = ctx;
    mh->mass = s->mass;
    mh->height = s->height;
    return 0;
}

int sl_http_anthro_put(sl_http_req *req) {
    cJSON *root;
    sl_error err;
    if (sl_http_json_parse(&root, req->body, req->len, &err) != SL_OK)
        return sl_http_fail(req, &err);
    sl_db *db = sl_http_db(req);
    mass_height mh = {NAN, NAN};
    sl_model m;
    char source[16];
    int ret = sl_db_subject_get(db, req->id[0], get_mh, &mh, &err);
    if (ret == SL_OK)
        ret = sl_http_body_anthro(root, mh.mass, mh.height, &m, source, &err);
    cJSON_Delete(root);
    if (ret == SL_OK) {
        ret = sl_db_begin(db, &err);
        if (ret == SL_OK)
            ret = sl_anthro_store(db, req->id[0], source, &m, &err);
        ret = sl_db_audit_end(db, ret, req->user.id, "anthropometrics", "subject", req->id[0],
                              source, &err);
    }
    if (ret != SL_OK)
        return sl_http_fail(req, &err);
    return sl_http_anthro_get(req);
}
