/* http_records.c: the flows that subjects and trials share (http.h,
 * sl_http_record): a listing's page or its error, a record created from a
 * JSON body and a record changed by a PATCH of some of its fields. Each
 * change runs in one transaction with its audit row; the answer is the
 * stored record as GET gives it. */
#include <stdio.h>

#include "http.h"

int sl_http_page_reply(sl_http_req *req, cJSON *items, int ret, const sl_error *err, int64_t total,
                       int64_t limit, int64_t offset) {
    if (ret != SL_OK) {
        cJSON_Delete(items);
        return sl_http_fail(req, err);
    }
    return sl_http_json(req, 200, sl_http_page_json(items, total, limit, offset));
}

static int answer(sl_http_req *req, const sl_http_record *k, int status, int64_t id) {
    sl_error err;
    cJSON *o = k->answer(sl_http_db(req), id, &err);
    return o ? sl_http_json(req, status, o) : sl_http_fail(req, &err);
}

int sl_http_record_get(sl_http_req *req, const sl_http_record *k) {
    return answer(req, k, 200, req->id[0]);
}

int sl_http_record_create(sl_http_req *req, const sl_http_record *k, void *row) {
    cJSON *root;
    sl_error err;
    /* row's strings borrow from root: it lives until the row is stored */
    if (sl_http_json_parse(&root, req->body, req->len, &err) ||
        sl_http_only_keys(root, k->keys, &err) ||
        k->row(SL_HTTP_ROW_CHECK, NULL, root, row, NULL, &err)) {
        cJSON_Delete(root);
        return sl_http_fail(req, &err);
    }
    sl_db *db = sl_http_db(req);
    int64_t id = 0;
    int ret = sl_db_begin(db, &err);
    if (ret == SL_OK)
        ret = k->row(SL_HTTP_ROW_CREATE, db, NULL, row, &id, &err);
    ret = sl_db_audit_end(db, ret, req->user.id, "create", k->name, id,
                          k->detail ? k->detail(row) : NULL, &err);
    cJSON_Delete(root);
    if (ret != SL_OK)
        return sl_http_fail(req, &err);
    snprintf(req->resp.location, sizeof req->resp.location, "%s/%lld", k->path, (long long)id);
    return answer(req, k, 201, id);
}

int sl_http_record_patch(sl_http_req *req, const sl_http_record *k, void *row) {
    cJSON *patch, *cur = NULL;
    sl_error err;
    if (sl_http_json_parse(&patch, req->body, req->len, &err) ||
        sl_http_only_keys(patch, k->keys, &err)) {
        cJSON_Delete(patch);
        return sl_http_fail(req, &err);
    }
    sl_db *db = sl_http_db(req);
    if (!(cur = k->stored(db, req->id[0], &err))) {
        cJSON_Delete(patch);
        return sl_http_fail(req, &err);
    }
    /* the stored record with the given fields put in, checked like a new one */
    for (cJSON *c = patch->child; c; c = c->next)
        if (!k->merge || !k->merge(cur, c))
            cJSON_ReplaceItemInObjectCaseSensitive(cur, c->string, cJSON_Duplicate(c, 1));
    int64_t id = req->id[0];
    int ret = k->row(SL_HTTP_ROW_CHECK, NULL, cur, row, NULL, &err);
    if (ret == SL_OK) {
        ret = sl_db_begin(db, &err);
        if (ret == SL_OK)
            ret = k->row(SL_HTTP_ROW_UPDATE, db, NULL, row, &id, &err);
        ret = sl_db_audit_end(db, ret, req->user.id, "update", k->name, req->id[0], NULL, &err);
    }
    cJSON_Delete(patch);
    cJSON_Delete(cur);
    if (ret != SL_OK)
        return sl_http_fail(req, &err);
    return answer(req, k, 200, req->id[0]);
}
