/* http_trials.c: trials (create, list, get, change, delete), their files
 * (raw-body upload analysed outside the write lock and stored in one short
 * transaction, listing, download of the original bytes) and re-analysis. */
#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <time.h>

#include "analysis_doc.h"
#include "http.h"
#include "strikelab/readers.h"

static const char *const trial_keys[] = {"subject_id", "condition", "belt_speed", "footwear",
                                         "pattern",    "tags",      "notes",      "kind",
                                         "settings",   NULL};

static int add_trial(void *ctx, const sl_db_trial *t) {
    cJSON_AddItemToArray(ctx, sl_http_trial_json(t));
    return 0;
}

static int one_trial(void *ctx, const sl_db_trial *t) {
    *(cJSON **)ctx = sl_http_trial_json(t);
    return 0;
}

static int add_file(void *ctx, const sl_db_file *f, const void *data) {
    (void)data;
    cJSON_AddItemToArray(ctx, sl_http_file_json(f));
    return 0;
}

/* item as o's first member named key: the body mass used stands at the top
 * of every analysis document (analysis_doc.h) */
static void put_first(cJSON *o, const char *key, cJSON *item) {
    cJSON_AddItemToObject(o, key, item);
    cJSON *it = cJSON_DetachItemViaPointer(o, item);
    if (it && !cJSON_InsertItemInArray(o, 0, it))
        cJSON_AddItemToObject(o, key, it); /* keeps its name: cannot fail */
}

static int add_processing(void *ctx, const sl_db_processing *p) {
    cJSON *o = ctx, *proc = cJSON_AddObjectToObject(o, "processing");
    cJSON_AddStringToObject(proc, "core_version", p->core_version);
    cJSON_AddStringToObject(proc, "pipeline_version", p->pipeline_version);
    cJSON_AddStringToObject(proc, "analysed", p->created);
    cJSON *params = cJSON_Parse(p->params), *quality = cJSON_Parse(p->quality);
    cJSON_AddItemToObject(proc, "params", params ? params : cJSON_CreateObject());
    cJSON_AddItemToObject(o, "quality", quality ? quality : cJSON_CreateObject());
    const cJSON *bm = cJSON_GetObjectItemCaseSensitive(quality, "body_mass");
    const cJSON *bs = cJSON_GetObjectItemCaseSensitive(quality, "body_mass_source");
    put_first(o, "body_mass", /* a static trial has none */
              cJSON_IsNumber(bm)
                  ? sl_doc_body_mass(bm->valuedouble, cJSON_IsString(bs) ? bs->valuestring : "")
                  : cJSON_CreateNull());
    return 0;
}

static cJSON *trial_row(sl_db *db, int64_t id, sl_error *err) {
    cJSON *o = NULL;
    if (sl_db_trial_get(db, id, one_trial, &o, err) == SL_OK && !o)
        sl_error_set(err, SL_ENOMEM, "", "out of memory building the trial");
    return o;
}

/* One trial with its files, and the processing record and quality report
 * of its last analysis (null if never analysed). */
static cJSON *trial_with_files(sl_db *db, int64_t id, sl_error *err) {
    cJSON *o = trial_row(db, id, err);
    if (!o)
        return NULL;
    cJSON *files = cJSON_AddArrayToObject(o, "files");
    if (sl_db_file_list(db, id, 0, add_file, files, err) != SL_OK) {
        cJSON_Delete(o);
        return NULL;
    }
    sl_error e;
    int ret = sl_db_trial_processing(db, id, add_processing, o, &e);
    if (ret == SL_ENOTFOUND) {
        put_first(o, "body_mass", cJSON_CreateNull());
        cJSON_AddNullToObject(o, "processing");
        cJSON_AddNullToObject(o, "quality");
    } else if (ret != SL_OK) {
        *err = e;
        cJSON_Delete(o);
        return NULL;
    }
    return o;
}

static int trial_row_op(int op, sl_db *db, const cJSON *obj, void *row, int64_t *id,
                        sl_error *err) {
    if (op == SL_HTTP_ROW_CHECK)
        return sl_http_body_trial(obj, row, err);
    return op == SL_HTTP_ROW_CREATE ? sl_db_trial_create(db, row, id, err)
                                    : sl_db_trial_update(db, *id, row, err);
}

/* settings change key by key: the ones not named keep their values, a null
 * one goes back to its default */
static int trial_merge(cJSON *cur, const cJSON *c) {
    cJSON *was = cJSON_GetObjectItemCaseSensitive(cur, "settings");
    if (strcmp(c->string, "settings") || !cJSON_IsObject(c) || !cJSON_IsObject(was))
        return 0;
    for (const cJSON *k = c->child; k; k = k->next) {
        cJSON_DeleteItemFromObjectCaseSensitive(was, k->string);
        if (!cJSON_IsNull(k))
            cJSON_AddItemToObject(was, k->string, cJSON_Duplicate(k, 1));
    }
    return 1;
}

static const sl_http_record trial_record = {
    "trial", "/api/v1/trials", trial_keys,       trial_row_op,
    NULL,    trial_row,        trial_with_files, trial_merge};

static const char *query_lookup(void *ctx, const char *key) {
    return sl_http_query(ctx, key);
}

int sl_http_trials_list(sl_http_req *req) {
    sl_db_trial_filter f;
    memset(&f, 0, sizeof f);
    if (sl_http_page_args(req, &f.limit, &f.offset))
        return -1;
    const char *v;
    int64_t n;
    if ((v = sl_http_query(req, "subject_id"))) {
        if (sl_http_parse_int(v, 1, INT64_MAX, &n))
            return sl_http_error(req, 400, "invalid", "subject_id",
                                 "subject_id must be a positive integer");
        f.subject_id = n;
    }
    /* the same checks as strike filters */
    static const struct {
        const char *key;
        const char *const opts[5];
    } enums[] = {{"pattern", {"RFS", "MFS", "FFS", NULL}},
                 {"status", {"pending", "analysed", "no_strikes", "failed", NULL}},
                 {"sort", {"id", "created", "subject", NULL}},
                 {"order", {"asc", "desc", NULL}}};
    if ((v = sl_http_query(req, "condition"))) {
        if (!sl_http_valid_condition(v))
            return sl_http_error(req, 400, "invalid", "condition",
                                 "condition must be 1 to 64 characters of text");
        f.condition = v;
    }
    const char **dst[] = {&f.pattern, &f.status, &f.sort, NULL};
    for (size_t i = 0; i < sizeof enums / sizeof enums[0]; i++) {
        if (!(v = sl_http_query(req, enums[i].key)))
            continue;
        int ok = 0;
        for (int k = 0; enums[i].opts[k]; k++)
            ok |= !strcmp(v, enums[i].opts[k]);
        if (!ok)
            return sl_http_error(req, 400, "invalid", enums[i].key, "unknown %s \"%.40s\"",
                                 enums[i].key, v);
        if (dst[i])
            *dst[i] = v;
        else
            f.desc = !strcmp(v, "desc");
    }
    /* tag, from, to: validated by the strike filter parser */
    sl_db_strike_filter sf;
    sl_error err;
    if (sl_http_parse_filter(&sf, query_lookup, req, &err) != SL_OK)
        return sl_http_fail(req, &err);
    f.tag = sf.tag;
    f.from = sf.from;
    f.to = sf.to;
    cJSON *items = cJSON_CreateArray();
    int64_t total = 0;
    int ret = sl_db_trial_list(sl_http_db(req), &f, &total, add_trial, items, &err);
    return sl_http_page_reply(req, items, ret, &err, total, f.limit, f.offset);
}

int sl_http_trials_create(sl_http_req *req) {
    sl_db_trial in;
    return sl_http_record_create(req, &trial_record, &in);
}

int sl_http_trials_get(sl_http_req *req) {
    return sl_http_record_get(req, &trial_record);
}

int sl_http_trials_patch(sl_http_req *req) {
    sl_db_trial in;
    return sl_http_record_patch(req, &trial_record, &in);
}

int sl_http_trials_delete(sl_http_req *req) {
    sl_error err;
    sl_db *db = sl_http_db(req);
    /* the trial, its files, strikes and edits, and the audit row: together */
    int ret = sl_db_begin(db, &err);
    if (ret == SL_OK)
        ret = sl_db_trial_delete(db, req->id[0], &err);
    if (sl_db_audit_end(db, ret, req->user.id, "delete", "trial", req->id[0], NULL, &err))
        return sl_http_fail(req, &err);
    return sl_http_no_content(req);
}

int sl_http_trials_forces(sl_http_req *req) {
    cJSON *o = NULL;
    sl_error err;
    const char *fmt = sl_http_query(req, "format");
    if (fmt && strcmp(fmt, "csv") && strcmp(fmt, "json"))
        return sl_http_error(req, 400, "invalid", "format", "format must be json or csv");
    if (fmt && !strcmp(fmt, "csv")) {
        sl_http_text b;
        if (sl_http_trial_forces_csv(sl_http_db(req), req->id[0], &b, &err) != SL_OK)
            return sl_http_fail(req, &err);
        sl_http_take(req, 200, "text/csv; charset=utf-8", b.buf, b.len);
        snprintf(req->resp.disposition, sizeof req->resp.disposition,
                 "attachment; filename=\"trial-%lld-forces.csv\"", (long long)req->id[0]);
        return 0;
    }
    if (sl_http_trial_forces(sl_http_db(req), req->id[0], &o, &err) != SL_OK)
        return sl_http_fail(req, &err);
    return sl_http_json(req, 200, o);
}

int sl_http_files_list(sl_http_req *req) {
    sl_db *db = sl_http_db(req);
    sl_error err;
    cJSON *t = NULL;
    if (sl_db_trial_get(db, req->id[0], one_trial, &t, &err) != SL_OK)
        return sl_http_fail(req, &err);
    cJSON_Delete(t);
    cJSON *items = cJSON_CreateArray();
    if (sl_db_file_list(db, req->id[0], 0, add_file, items, &err) != SL_OK) {
        cJSON_Delete(items);
        return sl_http_fail(req, &err);
    }
    cJSON *o = cJSON_CreateObject();
    cJSON_AddItemToObject(o, "items", items);
    return sl_http_json(req, 200, o);
}

/* A file name: 1..200 bytes of letters, digits, space and . _ - ( ) + ,
 * not starting with a dot, no path separators, ending in an extension a
 * reader knows (.c3d .trc .mot .sto .csv .txt, any case). */
static int valid_name(const char *s) {
    size_t n = strlen(s);
    if (n < 1 || n > 200 || s[0] == '.')
        return 0;
    const char *dot = strrchr(s, '.');
    static const char *const exts[] = {".c3d", ".trc", ".mot", ".sto", ".csv", ".txt"};
    int known = 0;
    for (size_t i = 0; dot && i < sizeof exts / sizeof exts[0]; i++)
        known |= strcasecmp(dot, exts[i]) == 0;
    if (!known)
        return 0;
    for (size_t i = 0; i < n; i++) {
        unsigned char c = (unsigned char)s[i];
        if (!(isalnum(c) || c == '.' || c == '_' || c == '-' || c == ' ' || c == '(' || c == ')' ||
              c == '+' || c == ','))
            return 0;
    }
    return 1;
}

typedef struct {
    cJSON *strikes;
} strikes_ctx;

static int add_strike(void *ctx, const sl_db_strike *s) {
    cJSON_AddItemToArray(((strikes_ctx *)ctx)->strikes, sl_doc_strike_json(s, 0));
    return 0;
}

static int add_edit(void *ctx, const sl_db_edit *e) {
    cJSON *a = ctx;
    cJSON_AddItemToArray(a, sl_http_edit_json(e));
    return 0;
}

/* The trial, its strikes, and its edits with what the last analysis made
 * of each (unmatched_edits: how many it could not apply). */
cJSON *sl_http_analysed_reply(sl_db *db, int64_t trial_id, sl_error *err) {
    cJSON *o = cJSON_CreateObject();
    cJSON *t = trial_with_files(db, trial_id, err);
    if (!t) {
        cJSON_Delete(o);
        return NULL;
    }
    cJSON_AddItemToObject(o, "trial", t);
    strikes_ctx sc = {cJSON_AddArrayToObject(o, "strikes")};
    sl_db_strike_filter f;
    sl_db_strike_filter_init(&f);
    f.trial_id = trial_id;
    f.excluded = 2;
    f.sort = "onset";
    cJSON *edits = cJSON_AddArrayToObject(o, "edits");
    if (sl_db_strike_list(db, &f, NULL, add_strike, &sc, err) != SL_OK ||
        sl_db_edit_list(db, trial_id, add_edit, edits, err) != SL_OK) {
        cJSON_Delete(o);
        return NULL;
    }
    int unmatched = 0;
    for (cJSON *e = edits->child; e; e = e->next)
        unmatched += cJSON_IsFalse(cJSON_GetObjectItemCaseSensitive(e, "matched"));
    cJSON_AddNumberToObject(o, "unmatched_edits", unmatched);
    return o;
}

static int one_file(void *ctx, const sl_db_file *f, const void *data) {
    (void)data;
    *(cJSON **)ctx = sl_http_file_json(f);
    return 0;
}

static int check_name(sl_http_req *req, const char **name) {
    *name = sl_http_query(req, "name");
    if (*name && valid_name(*name))
        return 0;
    return sl_http_error(req, 400, "invalid", "name",
                         "give the file name as ?name=run.c3d: 1-200 letters, digits, "
                         "space, . _ - ( ) + , no path, ending in .c3d .trc .mot .sto "
                         ".csv or .txt");
}

/* A part of a large upload into its staging row (the first part creates
 * it, after the trial and the name are checked). A body the server holds
 * whole in memory (req->held) comes here once, at its first part, for the
 * same checks without a row. */
int sl_http_files_stage(sl_http_req *req) {
    sl_db *db = sl_http_db(req);
    sl_error err;
    if (req->upload_id) {
        if (sl_db_upload_append(db, req->upload_id, req->body, req->len, &err) != SL_OK)
            return sl_http_fail(req, &err);
        return 0;
    }
    const char *name;
    if (check_name(req, &name))
        return -1;
    if (req->held) { /* held whole in memory: the same checks, no staging row */
        if (sl_db_upload_check(db, req->id[0], name, &err) != SL_OK)
            return sl_http_fail(req, &err);
    } else {
        int64_t id = 0;
        int ret = sl_db_begin(db, &err); /* the row and its first part together */
        if (ret == SL_OK)
            ret = sl_db_upload_start(db, req->id[0], name, sl_http_server_id(req->srv), &id, &err);
        if (ret == SL_OK)
            ret = sl_db_upload_append(db, id, req->body, req->len, &err);
        if (ret == SL_OK)
            ret = sl_db_commit(db, &err);
        if (ret != SL_OK) {
            sl_db_rollback(db);
            return sl_http_fail(req, &err);
        }
        req->upload_id = id;
    }
    /* a C3D whose header and parameters (in this part) put it past the
     * analysis budget: 413 now, the rest of the body dropped, not staged
     * (its staging row goes when the request ends) */
    const char *cl = sl_http_header(req, "Content-Length");
    int64_t total = 0;
    if (cl && sl_http_parse_int(cl, 0, INT64_MAX, &total) == 0 &&
        sl_read_probe((const uint8_t *)req->body, req->len, (size_t)total, name,
                      sl_http_read_limits(), &err) != SL_OK) {
        snprintf(err.field, sizeof err.field, "%s", "body");
        return sl_http_fail(req, &err);
    }
    return 0;
}

/* The whole body: in memory, or the staged parts followed by the last one
 * (in memory: not staged only to be read back). */
static int upload_bytes(sl_http_req *req, sl_db *db, char **data, size_t *n, sl_error *err) {
    if (!req->upload_id) {
        *data = req->body ? req->body : "";
        *n = req->len;
        return SL_OK;
    }
    return sl_db_upload_read_tail(db, req->upload_id, req->body, req->len, data, n, err);
}

/* The file about to be stored is every byte received: as many as the
 * Content-Length announced, and no fewer than came in. */
static int check_received(sl_http_req *req, size_t n, sl_error *err) {
    const char *cl = sl_http_header(req, "Content-Length");
    int64_t want = -1;
    if (cl && sl_http_parse_int(cl, 0, INT64_MAX, &want) == 0 && (uint64_t)want != req->seen)
        return sl_error_set(err, SL_EINVAL, "body",
                            "the body has %llu bytes but Content-Length announced %lld: the "
                            "upload was cut short, send it again",
                            (unsigned long long)req->seen, (long long)want);
    if ((uint64_t)n != req->kept || req->kept != req->seen)
        return sl_error_set(err, SL_EIO, "body",
                            "%zu bytes assembled from %llu received (%llu kept): nothing stored", n,
                            (unsigned long long)req->seen, (unsigned long long)req->kept);
    return SL_OK;
}

/* The SHA-256 of the bytes as they arrived (computed while they were
 * read) into sha, the one the file is stored, analysed and named by. A
 * staged body put together from the database is checked against it, once
 * (the only other pass over its bytes); a body held in memory is the bytes
 * hashed as they came. */
static int received_sha(sl_http_req *req, const char *data, size_t n, char sha[65], sl_error *err) {
    int rc = sl_sha256_peek(&req->sha, sha, err);
    if (rc != SL_OK || !req->upload_id)
        return rc;
    char got[65];
    sl_db_sha256_hex(got, n ? data : "", n);
    if (strcmp(got, sha) != 0)
        return sl_error_set(err, SL_EIO, "body",
                            "the file to store (SHA-256 %.12s...) is not the body received "
                            "(%.12s...): nothing stored",
                            got, sha);
    return SL_OK;
}

static double mono_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* this thread's CPU time, s: a phase's own work, which other processes on
 * a shared machine move much less than its wall time */
static double cpu_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int sl_http_files_upload(sl_http_req *req) {
    /* where the upload's time goes (--timings): the body's arrival (read,
     * SHA-256 and staging, as it came), its bytes put together, the
     * analysis (inputs read in a snapshot, the pipeline), storing the file,
     * storing the analysis, the commit and the answer */
    double tm[8], tc[8];
    int staged = req->upload_id != 0;
    tm[0] = mono_s();
    tc[0] = cpu_s();
    const char *name;
    if (check_name(req, &name))
        return -1;
    if (req->len == 0 && !req->upload_id)
        return sl_http_error(req, 400, "invalid", "body",
                             "the request body is the file: it is empty");
    /* the marker map the upload names for its trial (overrides the
     * subject's and the lab's; 0: back to them) */
    const char *mq = sl_http_query(req, "marker_map_id");
    int64_t map_id = -1;
    if (mq && sl_http_parse_int(mq, 0, INT64_MAX, &map_id))
        return sl_http_error(req, 400, "invalid", "marker_map_id",
                             "marker_map_id must be a stored marker map's id (0: none)");
    sl_db *db = sl_http_db(req);
    sl_error err;
    int64_t fid = 0;
    char *data = NULL;
    size_t n = 0;
    char sha_stored[65] = "";
    int ret = upload_bytes(req, db, &data, &n, &err);
    if (ret == SL_OK)
        ret = check_received(req, n, &err);
    if (ret == SL_OK)
        ret = received_sha(req, data, n, sha_stored, &err);
    tm[1] = mono_s();
    tc[1] = cpu_s();
    /* the analysis runs outside the write lock, the file analysed as if
     * stored; the transaction opened then stores all or nothing */
    sl_http_pending pend = {name, data, n, map_id, sha_stored};
    sl_http_analysis *x = NULL;
    if (ret == SL_OK)
        ret = sl_http_analysis_prepare(db, req->id[0], &pend, &x, &err);
    tm[2] = mono_s();
    tc[2] = cpu_s();
    if (ret == SL_OK)
        ret = sl_db_file_add_sha256(db, req->id[0], name, data, n, sha_stored, &fid, &err);
    if (ret == SL_OK && map_id >= 0)
        ret = sl_db_marker_map_set_trial(db, req->id[0], map_id, &err);
    tm[3] = mono_s();
    tc[3] = cpu_s();
    if (ret == SL_OK)
        ret = sl_http_analysis_store(db, x, NULL, &err);
    tm[4] = mono_s();
    tc[4] = cpu_s();
    double load_ms, compute_ms;
    sl_http_analysis_times(x, &load_ms, &compute_ms);
    sl_http_analysis_free(x);
    if (ret == SL_OK)
        ret = sl_db_audit(db, req->user.id, "upload", "trial", req->id[0], name, &err);
    if (ret == SL_OK && req->upload_id) /* staged: moved, in the same transaction */
        ret = sl_db_upload_discard_stored(db, req->upload_id, &err);
    double t_discarded = mono_s();
    if (ret == SL_OK)
        ret = sl_db_commit(db, &err);
    tm[5] = mono_s();
    tc[5] = cpu_s();
    if (req->upload_id) {
        free(data);
        if (ret == SL_OK)
            req->upload_id = 0;
    }
    if (ret != SL_OK) {
        sl_db_rollback(db); /* a staging row left is discarded when the request ends */
        return sl_http_fail(req, &err);
    }
    cJSON *o = sl_http_analysed_reply(db, req->id[0], &err);
    cJSON *file = NULL;
    if (o && sl_db_file_meta(db, req->id[0], fid, one_file, &file, &err) == SL_OK)
        cJSON_AddItemToObject(o, "file", file);
    /* the same bytes stored before (other trials, other names): said, not refused */
    cJSON *copies = o ? sl_http_file_copies(db, sha_stored, fid, &err) : NULL;
    if (o)
        cJSON_AddItemToObject(o, "duplicates", copies ? copies : cJSON_CreateArray());
    snprintf(req->resp.location, sizeof req->resp.location, "/api/v1/trials/%lld/files/%lld",
             (long long)req->id[0], (long long)fid);
    int rc = o ? sl_http_json(req, 201, o) : sl_http_fail(req, &err);
    tm[6] = mono_s();
    tc[6] = cpu_s();
    if (sl_http_timings(req->srv)) {
        static const char *const what[] = {"bytes put together",
                                           "analysis (read, pipeline)",
                                           "file stored",
                                           "analysis stored",
                                           "commit",
                                           "answer"};
        char line[768];
        int k = snprintf(line, sizeof line,
                         "strikelab: upload trial %lld %s %.2f MB: body %.1f ms (received, "
                         "SHA-256, %s)",
                         (long long)req->id[0], name, (double)n / 1048576.0,
                         1e3 * (tm[0] - req->t_start),
                         req->held ? "held in memory"
                         : staged  ? "staged"
                                   : "one part");
        for (int i = 0; i < 6 && k > 0 && (size_t)k < sizeof line; i++)
            k += snprintf(line + k, sizeof line - (size_t)k, ", %s %.1f ms (cpu %.1f)", what[i],
                          1e3 * (tm[i + 1] - tm[i]), 1e3 * (tc[i + 1] - tc[i]));
        fprintf(stderr,
                "%s, total %.1f ms (analysis: inputs read %.1f ms, pipeline %.1f ms; commit: "
                "staging rows removed %.1f ms)\n",
                line, 1e3 * (tm[6] - req->t_start), load_ms, compute_ms,
                1e3 * (t_discarded - tm[4]));
    }
    return rc;
}

typedef struct {
    sl_http_req *req;
} download_ctx;

static int send_file(void *ctx, const sl_db_file *f, const void *data) {
    (void)data;
    sl_http_req *req = ((download_ctx *)ctx)->req;
    /* the bytes are streamed from the database in parts as they are sent */
    req->resp.status = 200;
    req->resp.type = "application/octet-stream";
    req->resp.file_id = f->id;
    req->resp.file_size = (uint64_t)f->size;
    snprintf(req->resp.file_sha256, sizeof req->resp.file_sha256, "%s", f->sha256);
    /* the name passed valid_name at upload: no quotes or separators */
    snprintf(req->resp.disposition, sizeof req->resp.disposition, "attachment; filename=\"%s\"",
             f->name);
    snprintf(req->resp.etag, sizeof req->resp.etag, "\"%s\"", f->sha256);
    req->resp.cache = "private, max-age=3600";
    return 0;
}

int sl_http_files_download(sl_http_req *req) {
    download_ctx c = {req};
    sl_error err;
    if (sl_db_file_meta(sl_http_db(req), req->id[0], req->id[1], send_file, &c, &err) != SL_OK)
        return sl_http_fail(req, &err);
    return 0;
}

int sl_http_trials_reanalyse(sl_http_req *req) {
    sl_db *db = sl_http_db(req);
    sl_error err;
    cJSON *t = NULL;
    int ret = sl_db_trial_get(db, req->id[0], one_trial, &t, &err);
    cJSON_Delete(t);
    sl_http_analysis *x = NULL; /* computed outside the write lock */
    if (ret == SL_OK)
        ret = sl_http_analysis_prepare(db, req->id[0], NULL, &x, &err);
    if (ret == SL_OK)
        ret = sl_http_analysis_store(db, x, NULL, &err);
    sl_http_analysis_free(x);
    ret = sl_db_audit_end(db, ret, req->user.id, "reanalyse", "trial", req->id[0], NULL, &err);
    if (ret != SL_OK)
        return sl_http_fail(req, &err);
    cJSON *o = sl_http_analysed_reply(db, req->id[0], &err);
    return o ? sl_http_json(req, 200, o) : sl_http_fail(req, &err);
}

/* ---- where a file is already stored (GET /files?sha256=) ------------------ */

typedef struct {
    cJSON *items;
    int64_t skip_file;
} where_ctx;

static int add_where(void *ctx, const sl_db_file_where *w) {
    where_ctx *c = ctx;
    if (w->file_id == c->skip_file)
        return 0;
    cJSON *o = cJSON_CreateObject();
    cJSON_AddNumberToObject(o, "file_id", (double)w->file_id);
    cJSON_AddNumberToObject(o, "trial_id", (double)w->trial_id);
    cJSON_AddNumberToObject(o, "subject_id", (double)w->subject_id);
    cJSON_AddStringToObject(o, "subject_code", w->subject_code);
    cJSON_AddStringToObject(o, "name", w->name);
    cJSON_AddStringToObject(o, "created", w->created);
    cJSON_AddItemToArray(c->items, o);
    return 0;
}

static int valid_sha256(const char *s) {
    if (!s || strlen(s) != 64)
        return 0;
    for (int i = 0; i < 64; i++)
        if (!isxdigit((unsigned char)s[i]) || isupper((unsigned char)s[i]))
            return 0;
    return 1;
}

/* The copies of a file already stored: [] if none (at most 20). */
cJSON *sl_http_file_copies(sl_db *db, const char *sha256, int64_t skip_file, sl_error *err) {
    where_ctx c = {cJSON_CreateArray(), skip_file};
    if (sl_db_file_find_sha256(db, sha256, 21, add_where, &c, err) != SL_OK) {
        cJSON_Delete(c.items);
        return NULL;
    }
    return c.items;
}

int sl_http_files_find(sl_http_req *req) {
    const char *sha = sl_http_query(req, "sha256");
    if (!valid_sha256(sha))
        return sl_http_error(req, 400, "invalid", "sha256",
                             "give sha256: the file's SHA-256 as 64 lower-case hex digits");
    sl_error err;
    cJSON *items = sl_http_file_copies(sl_http_db(req), sha, 0, &err);
    if (!items)
        return sl_http_fail(req, &err);
    cJSON *o = cJSON_CreateObject();
    cJSON_AddItemToObject(o, "items", items);
    return sl_http_json(req, 200, o);
}
