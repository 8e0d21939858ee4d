/* http_ingest.c: running the trials pipeline (core: readers + pipeline) on
 * a trial's stored files and storing what it found: the strikes with their
 * indicators, the trial's status, and the processing record (parameters,
 * versions, input SHA-256, quality). No file parsing or mechanics here: only
 * calls to the core. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <time.h>

#include "analysis_doc.h"
#include "anthro.h"
#include "http.h"
#include "map_json.h"
#include "numfmt.h"
#include "strikelab/constants.h"
#include "strikelab/jc.h"
#include "strikelab/pipeline.h"
#include "strikelab/readers.h"
#include "strikelab/runner.h"

const char *sl_http_pipeline_version(void) {
    return sl_core_version();
}

/* The budget every trial the server reads is held to (readers.h defaults):
 * refused before its data is allocated, with the way to analyse it anyway. */
static const sl_read_limits server_limits = {
    SL_READ_MAX_FRAMES,
    SL_READ_MAX_POINT_VALUES,
    SL_READ_MAX_ANALOG_SAMPLES,
    SL_READ_MAX_ANALOG_VALUES,
    SL_READ_MAX_BYTES,
    "the server analyses no more per trial: split the recording into shorter files, or "
    "analyse it with strikelab analyze --no-limits"};

const sl_read_limits *sl_http_read_limits(void) {
    return &server_limits;
}

typedef struct {
    sl_trial trial[SL_MAX_INPUTS];
    int n;
    int merge_failed; /* the files were read but do not make one trial */
    sl_error *err;
    sl_analysis *a;
    struct text_buf *fp; /* the stored files' fingerprint lines (fp_file), NULL: none */
} load_ctx;

typedef struct text_buf {
    char *buf;
    size_t n, cap;
} text_buf;
static int fp_file(void *ctx, const sl_db_file *f, const void *data);

static int load_file(void *ctx, const sl_db_file *f, const void *data) {
    load_ctx *c = ctx;
    if (c->fp && f->id > 0 && fp_file(c->fp, f, NULL) != SL_OK)
        return SL_ENOMEM;
    if (c->n >= SL_MAX_INPUTS)
        return sl_error_set(c->err, SL_EFORMAT, "name", "a trial holds at most %d files",
                            SL_MAX_INPUTS);
    sl_trial *t = &c->trial[c->n];
    sl_trial_init(t);
    int ret = sl_read_any_limited(t, data, (size_t)f->size, f->name, &server_limits, c->err);
    if (ret != SL_OK) {
        /* the file, not the request, is at fault: 422, or 413 beyond the budget */
        int code = ret == SL_ENOMEM || ret == SL_ETOOBIG ? ret : SL_EFORMAT;
        if (ret != SL_ENOMEM && c->err) {
            c->err->code = code;
            snprintf(c->err->field, sizeof c->err->field, "%s", "body");
        }
        return code;
    }
    c->n++;
    if (c->a && f->sha256 && f->id == 0) /* the upload's: its SHA-256 computed as it arrived */
        ret = sl_analysis_add_input_sha256(c->a, f->name, f->sha256, c->err);
    else if (c->a)
        ret = sl_analysis_add_input(c->a, f->name, data, (size_t)f->size, c->err);
    if (ret != SL_OK)
        return ret;
    return SL_OK;
}

/* A trial's stored files read (c->n of them) and merged into c->trial[0]:
 * kinematics and forces from separate files make one trial. With a, each
 * file is also an input of that analysis (its name and SHA-256). *out is
 * the caller's to free with free_files, also on failure. */
static int read_files(sl_db *db, int64_t trial_id, sl_analysis *a, const sl_http_pending *pend,
                      text_buf *fp, load_ctx **out, sl_error *err) {
    load_ctx *c = calloc(1, sizeof *c);
    *out = c;
    if (!c)
        return sl_error_set(err, SL_ENOMEM, "", "out of memory");
    c->err = err;
    c->a = a;
    c->fp = fp;
    int ret = sl_db_file_list(db, trial_id, 1, load_file, c, err);
    if (ret == SL_OK && pend && pend->name) { /* the upload's file, last as it will be stored */
        sl_db_file f;
        memset(&f, 0, sizeof f);
        f.trial_id = trial_id;
        f.size = (int64_t)pend->n;
        f.name = pend->name;
        f.sha256 = pend->sha256;
        ret = load_file(c, &f, pend->n ? pend->data : "");
    }
    for (int i = 1; ret == SL_OK && i < c->n; i++)
        if ((ret = sl_trial_merge(&c->trial[0], &c->trial[i], err)) != SL_OK)
            c->merge_failed = 1;
    return ret;
}

static void free_files(load_ctx *c) {
    if (!c)
        return;
    for (int i = 0; i < c->n; i++)
        sl_trial_free(&c->trial[i]);
    free(c);
}

typedef struct {
    int64_t subject_id;
    int is_static;
    int treadmill;
    double belt_speed;
    char pattern[4];
    sl_http_trial_settings settings; /* what the person set for its analysis */
} trial_info;

static int get_info(void *ctx, const sl_db_trial *t) {
    trial_info *ti = ctx;
    ti->subject_id = t->subject_id;
    ti->is_static = t->kind && !strcmp(t->kind, "static");
    /* free-text conditions: "treadmill" or any text starting with it */
    ti->treadmill = !strncasecmp(t->condition, "treadmill", 9);
    ti->belt_speed = t->belt_speed;
    snprintf(ti->pattern, sizeof ti->pattern, "%s", t->pattern);
    /* checked when stored; a text that no longer parses means the defaults */
    cJSON *set = t->settings ? cJSON_Parse(t->settings) : NULL;
    if (sl_http_trial_settings_parse(set, &ti->settings, NULL) != SL_OK)
        (void)sl_http_trial_settings_parse(NULL, &ti->settings, NULL);
    cJSON_Delete(set);
    return 0;
}

/* the subject record's mass, height and sex */
typedef struct {
    double mass, height;
    int female;
} subject_info;

static int get_subject(void *ctx, const sl_db_subject *s) {
    subject_info *si = ctx;
    si->mass = s->mass;
    si->height = s->height;
    si->female = s->sex && s->sex[0] == 'f';
    return 0;
}

/* The subject's mass and height enter the analysis when the record has
 * them (body_mass_source "subject"): Table 4 is scaled to them, a stored
 * table keeps its segments and takes the record's mass as m_s. */
static int subject_model(subject_info si, sl_model *model, const char *source,
                         sl_pipeline_options *opt, sl_error *err) {
    int ret = SL_OK;
    opt->sex = si.female ? SL_SEX_FEMALE : SL_SEX_MALE;
    int have_m = isfinite(si.mass) && si.mass > 0, have_h = isfinite(si.height) && si.height > 0;
    if (!strcmp(source, "default")) {
        opt->model_origin = SL_MO_TABLE4;
        if (have_m || have_h) {
            double table_mass = model->body_mass;
            /* Table 4's 72 kg keeps its masses when only the height is known */
            ret = sl_model_scale(model, have_m ? si.mass : SL_TABLE4_MASS_KG,
                                 have_h ? si.height : SL_TABLE4_HEIGHT_M, err);
            if (ret != SL_OK)
                return ret;
            if (!have_m)
                model->body_mass = table_mass;
            opt->model_origin = SL_MO_SCALED;
        }
    } else {
        /* a table stored for this subject carries the subject's mass */
        opt->model_origin = !strcmp(source, "entered") ? SL_MO_ENTERED : SL_MO_SCALED;
        opt->body_mass_given = 1;
    }
    if (have_m) {
        model->body_mass = si.mass;
        opt->body_mass_given = 1;
    }
    return SL_OK;
}

static void add_num(cJSON *o, const char *k, double v) {
    if (isfinite(v))
        cJSON_AddNumberToObject(o, k, v);
    else
        cJSON_AddNullToObject(o, k);
}

/* Which marker map an analysis used (issue 11): one the lab stored (its
 * upload's, the subject's, the lab default) or, with none stored, the
 * marker set the pipeline detected. */
typedef struct {
    char source[8]; /* "trial", "subject", "lab"; "" detected */
    int64_t id;
    char name[80];
    char *document; /* malloc'd JSON text, NULL if none stored */
} map_choice;

static int copy_map(void *ctx, const sl_db_marker_map *m) {
    map_choice *c = ctx;
    c->id = m->id;
    snprintf(c->name, sizeof c->name, "%s", m->name);
    free(c->document);
    size_t n = strlen(m->document);
    c->document = malloc(n + 1);
    if (c->document)
        memcpy(c->document, m->document, n + 1);
    return c->document ? 0 : SL_ENOMEM;
}

/* The stored map trial_id is analysed with into opt (none: opt untouched,
 * the pipeline detects the set). A stored map that no longer parses is the
 * trial's fault to report: SL_EFORMAT naming the map. */
static int choose_map(sl_db *db, int64_t trial_id, int64_t trial_map, map_choice *c,
                      sl_pipeline_options *opt, sl_error *err) {
    memset(c, 0, sizeof *c);
    int ret = sl_db_marker_map_for_trial_as(db, trial_id, trial_map, c->source, copy_map, c, err);
    if (ret == SL_ENOMEM)
        return sl_error_set(err, SL_ENOMEM, "", "out of memory");
    if (ret != SL_OK || !c->source[0])
        return ret;
    char what[120];
    snprintf(what, sizeof what, "marker map %lld (%s)", (long long)c->id, c->name);
    ret = sl_map_json_parse_text(&opt->map, c->document, strlen(c->document), what, err);
    if (ret != SL_OK) {
        if (err)
            err->code = SL_EFORMAT;
        return SL_EFORMAT;
    }
    snprintf(opt->map.name, sizeof opt->map.name, "%s:%lld", c->source, (long long)c->id);
    opt->have_map = 1;
    return SL_OK;
}

/* ---- static calibration trials ---------------------------------------------
 * A trial of kind "static" holds the subject standing with the anatomical
 * landmarks (epicondyles, malleoli, ...) that the running trials do not
 * carry. It has no strikes; the subject's newest static trial is read with
 * every running trial of the subject and given to the pipeline, and its id
 * and files' SHA-256 are recorded in the running trial's processing record. */

typedef struct {
    sl_trial trial; /* the static trial's files, merged */
    int64_t id;     /* 0: the subject has none */
    int n;
    char name[SL_MAX_INPUTS][128];
    char sha256[SL_MAX_INPUTS][65];
    sl_error *err;
    text_buf fp; /* its files' fingerprint lines, all of them */
    int fp_ok;   /* fp lists every file of static trial id */
} static_ctx;

static int load_static_file(void *ctx, const sl_db_file *f, const void *data) {
    static_ctx *c = ctx;
    if (fp_file(&c->fp, f, NULL) != SL_OK)
        return SL_ENOMEM;
    if (c->n >= SL_MAX_INPUTS)
        return SL_OK;
    sl_trial t;
    sl_trial_init(&t);
    int ret = sl_read_any_limited(c->n ? &t : &c->trial, data, (size_t)f->size, f->name,
                                  &server_limits, c->err);
    if (ret == SL_OK && c->n)
        ret = sl_trial_merge(&c->trial, &t, c->err);
    if (c->n)
        sl_trial_free(&t);
    if (ret != SL_OK)
        return ret;
    snprintf(c->name[c->n], sizeof c->name[0], "%s", f->name);
    snprintf(c->sha256[c->n], sizeof c->sha256[0], "%s", f->sha256);
    c->n++;
    return SL_OK;
}

/* The subject's static trial, read; a static trial that cannot be read is
 * not an error of the running trial: it is analysed without, with a note. */
static void load_static(sl_db *db, int64_t subject_id, static_ctx *c, char *note, size_t nnote) {
    sl_error err;
    sl_error_clear(&err);
    c->err = &err;
    sl_trial_init(&c->trial);
    if (sl_db_trial_static_of(db, subject_id, &c->id, &err) != SL_OK)
        return;
    c->fp_ok = 1;
    if (!c->id)
        return;
    if (sl_db_file_list(db, c->id, 1, load_static_file, c, &err) != SL_OK) {
        c->fp_ok = 0;
        snprintf(note, nnote, "the static trial %lld could not be read (%s): analysed without it",
                 (long long)c->id, err.message);
        sl_trial_free(&c->trial);
        sl_trial_init(&c->trial);
        c->id = 0;
        c->n = 0;
    }
}

/* The processing record's parameters (analysis_doc.c), with the static
 * trial and the marker map this server gave the analysis. */
static char *params_json(const sl_analysis *a, const static_ctx *sc, const map_choice *mc) {
    sl_doc_context c = {0};
    if (sc && sc->id) {
        c.static_id = sc->id;
        c.nstatic = sc->n;
        for (int i = 0; i < sc->n; i++)
            c.static_name[i] = sc->name[i], c.static_sha256[i] = sc->sha256[i];
    }
    if (mc && mc->source[0]) {
        c.map_source = mc->source;
        c.map_id = mc->id;
        c.map_name = mc->name;
    }
    cJSON *o = sl_doc_params(a, &c);
    char *s = o ? cJSON_PrintUnformatted(o) : NULL;
    cJSON_Delete(o);
    return s;
}

static char *quality_json(const sl_analysis *a, int has_static) {
    cJSON *o = sl_doc_quality(a, has_static);
    char *s = o ? cJSON_PrintUnformatted(o) : NULL;
    cJSON_Delete(o);
    return s;
}

/* A static trial's own record: what it holds, no strikes. */
static int store_static(sl_db *db, int64_t trial_id, const sl_trial *t, const sl_analysis *a,
                        sl_error *err) {
    sl_marker_map map;
    int set = -1, used = 0;
    sl_jc_auto(&map, t, t, &set, &used, NULL, 0);
    cJSON *q = cJSON_CreateObject();
    cJSON_AddStringToObject(q, "kind", "static");
    add_num(q, "point_rate", t->point_rate);
    cJSON_AddNumberToObject(q, "nframes", (double)t->nframes);
    cJSON_AddNumberToObject(q, "labels", t->npoints);
    cJSON_AddStringToObject(q, "marker_set", set >= 0 ? sl_jc_set_name(set) : "joint-centres");
    cJSON_AddNumberToObject(q, "labels_used", used);
    cJSON *p = cJSON_CreateObject();
    cJSON_AddStringToObject(p, "core_version", sl_core_version());
    cJSON *in = cJSON_AddArrayToObject(p, "inputs");
    for (int i = 0; i < a->ninputs; i++) {
        cJSON *x = cJSON_CreateObject();
        cJSON_AddStringToObject(x, "name", a->input_name[i]);
        cJSON_AddStringToObject(x, "sha256", a->input_sha256[i]);
        cJSON_AddItemToArray(in, x);
    }
    char *qs = cJSON_PrintUnformatted(q), *ps = cJSON_PrintUnformatted(p);
    cJSON_Delete(q);
    cJSON_Delete(p);
    char reason[200];
    snprintf(reason, sizeof reason,
             "static calibration trial (%d labels, marker set %s): used for the joint centres "
             "of this subject's running trials",
             t->npoints, set >= 0 ? sl_jc_set_name(set) : "joint-centres");
    int ret = sl_db_strike_delete_trial(db, trial_id, err);
    if (ret == SL_OK)
        ret = sl_db_trial_set_result(db, trial_id, "analysed", reason, sl_http_pipeline_version(),
                                     ps, qs, err);
    cJSON_free(qs);
    cJSON_free(ps);
    return ret;
}

/* ---- one trial's analysis in three phases ---------------------------------
 * load reads what the analysis needs (the trial, its subject's model, its
 * files and the subject's static trial); compute runs the pipeline and
 * touches no database; store writes the strikes (with the lab's edits
 * replayed) and the trial's result, inside the caller's write transaction.
 * An analysis worker loads and computes outside any transaction, so workers
 * compute in parallel and hold the single writer lock only to store; store
 * then checks that the trial's inputs are still the ones loaded. */

struct sl_http_analysis {
    int64_t trial_id;
    trial_info ti;
    sl_model model;
    char source[16];
    load_ctx *c;
    sl_analysis a;
    static_ctx *sc;
    char static_note[SL_ERROR_MESSAGE_LEN + 80];
    sl_pipeline_options opt; /* defaults with the subject's sex, model origin and map */
    map_choice mc;           /* the stored marker map used, if any */
    char inputs[65];         /* fingerprint of the inputs loaded */
    int computed;
    int checked;                /* the inputs were found unchanged in the store's transaction */
    int stale;                  /* the check found the inputs changed since load */
    double load_ms, compute_ms; /* sl_http_analysis_times */
};

static int text_add(text_buf *b, const char *s) {
    size_t k = strlen(s);
    if (b->n + k + 1 > b->cap) {
        size_t cap = b->cap ? b->cap * 2 : 512;
        while (cap < b->n + k + 1)
            cap *= 2;
        char *p = realloc(b->buf, cap);
        if (!p)
            return SL_ENOMEM;
        b->buf = p;
        b->cap = cap;
    }
    memcpy(b->buf + b->n, s, k + 1);
    b->n += k;
    return SL_OK;
}

static int fp_file(void *ctx, const sl_db_file *f, const void *data) {
    (void)data;
    char line[256];
    snprintf(line, sizeof line, "file %lld %s %s\n", (long long)f->id, f->name, f->sha256);
    return text_add(ctx, line);
}

static int fp_trial(void *ctx, const sl_db_trial *t) {
    char line[256];
    snprintf(line, sizeof line, "trial %lld %s %s %.17g %s %.120s\n", (long long)t->subject_id,
             t->kind ? t->kind : "", t->condition, t->belt_speed, t->pattern,
             t->settings ? t->settings : "{}");
    return text_add(ctx, line);
}

static int fp_subject(void *ctx, const sl_db_subject *s) {
    char line[128];
    snprintf(line, sizeof line, "subject %.17g %.17g %s\n", s->mass, s->height, s->sex);
    return text_add(ctx, line);
}

/* What an analysis load already read, for its fingerprint (each record
 * read once per load): a NULL part is read here. */
typedef struct {
    const trial_info *ti;
    const text_buf *trial, *subject, *files; /* their fingerprint lines */
    const sl_model *model;
    const char *source;
    const static_ctx *sc; /* fp_ok: its id and files' lines */
    const map_choice *map;
} fp_known;

static int put_map_line(text_buf *b, const map_choice *mc) {
    char h[65], line[120];
    sl_db_sha256_hex(h, mc->document ? mc->document : "", mc->document ? strlen(mc->document) : 0);
    snprintf(line, sizeof line, "map %s %lld %s\n", mc->source, (long long)mc->id, h);
    return text_add(b, line);
}

/* The SHA-256 of everything the analysis of trial_id reads (metadata, not
 * the bytes: files are immutable and named by their SHA-256); k: what the
 * load read (NULL at the store's check: everything read again). */
static int inputs_fingerprint(sl_db *db, int64_t trial_id, const fp_known *k, char out[65],
                              sl_error *err) {
    text_buf b = {0};
    trial_info ti;
    memset(&ti, 0, sizeof ti);
    int ret = SL_OK;
    if (k) {
        ti = *k->ti;
        ret = text_add(&b, k->trial->buf ? k->trial->buf : "");
    } else {
        ret = sl_db_trial_get(db, trial_id, get_info, &ti, err);
        if (ret == SL_OK)
            ret = sl_db_trial_get(db, trial_id, fp_trial, &b, err);
    }
    if (ret == SL_OK && k)
        ret = text_add(&b, k->subject->buf ? k->subject->buf : "");
    else if (ret == SL_OK)
        ret = sl_db_subject_get(db, ti.subject_id, fp_subject, &b, err);
    sl_model m;
    char source[16];
    if (ret == SL_OK && k) {
        memcpy(&m, k->model, sizeof m); /* every byte, as hashed */
        snprintf(source, sizeof source, "%s", k->source);
    } else if (ret == SL_OK) {
        ret = sl_anthro_load(db, ti.subject_id, &m, source, err);
    }
    if (ret == SL_OK) {
        char h[65], line[100];
        sl_db_sha256_hex(h, &m, sizeof m);
        snprintf(line, sizeof line, "model %s %s\n", source, h);
        ret = text_add(&b, line);
    }
    if (ret == SL_OK && k)
        ret = text_add(&b, k->files->buf ? k->files->buf : "");
    else if (ret == SL_OK)
        ret = sl_db_file_list(db, trial_id, 0, fp_file, &b, err);
    int64_t sid = 0;
    int static_known = k && k->sc && k->sc->fp_ok;
    if (ret == SL_OK && !ti.is_static) {
        if (static_known)
            sid = k->sc->id;
        else
            ret = sl_db_trial_static_of(db, ti.subject_id, &sid, err);
    }
    if (ret == SL_OK && sid) {
        char line[64];
        snprintf(line, sizeof line, "static %lld\n", (long long)sid);
        ret = text_add(&b, line);
        if (ret == SL_OK && static_known)
            ret = text_add(&b, k->sc->fp.buf ? k->sc->fp.buf : "");
        else if (ret == SL_OK)
            ret = sl_db_file_list(db, sid, 0, fp_file, &b, err);
    }
    if (ret == SL_OK && !ti.is_static) { /* the stored marker map it is analysed with */
        if (k && k->map) {
            ret = put_map_line(&b, k->map);
        } else {
            map_choice mc;
            memset(&mc, 0, sizeof mc);
            ret = sl_db_marker_map_for_trial(db, trial_id, mc.source, copy_map, &mc, err);
            if (ret == SL_OK)
                ret = put_map_line(&b, &mc);
            free(mc.document);
        }
    }
    if (ret == SL_ENOMEM)
        sl_error_set(err, SL_ENOMEM, "", "out of memory");
    if (ret == SL_OK)
        sl_db_sha256_hex(out, b.buf ? b.buf : "", b.n);
    free(b.buf);
    return ret;
}

/* the trial and its subject, each read once: their fields and their
 * fingerprint lines */
typedef struct {
    trial_info *ti;
    subject_info *si;
    text_buf *b;
} record_read;

static int load_trial(void *ctx, const sl_db_trial *t) {
    record_read *r = ctx;
    get_info(r->ti, t);
    return fp_trial(r->b, t);
}

static int load_subject(void *ctx, const sl_db_subject *s) {
    record_read *r = ctx;
    get_subject(r->si, s);
    return fp_subject(r->b, s);
}

void sl_http_analysis_free(sl_http_analysis *x) {
    if (!x)
        return;
    sl_analysis_free(&x->a);
    free_files(x->c);
    if (x->sc)
        sl_trial_free(&x->sc->trial);
    if (x->sc)
        free(x->sc->fp.buf);
    free(x->sc);
    free(x->mc.document);
    free(x);
}

/* The trial, its subject and model, its files, the static trial and the
 * marker map, each read once (docs/deploy.md "Performance"), and the
 * fingerprint of them made from those reads. */
static int analysis_load(sl_db *db, int64_t trial_id, const sl_http_pending *pend,
                         sl_http_analysis **out, sl_error *err) {
    *out = NULL;
    sl_http_analysis *x = calloc(1, sizeof *x);
    if (!x)
        return sl_error_set(err, SL_ENOMEM, "", "out of memory");
    x->trial_id = trial_id;
    sl_analysis_init(&x->a);
    text_buf ft = {0}, fs = {0}, ff = {0}; /* the trial's, subject's, files' lines */
    subject_info si = {NAN, NAN, 0};
    record_read rt = {&x->ti, &si, &ft}, rs = {&x->ti, &si, &fs};
    int ret = sl_db_trial_get(db, trial_id, load_trial, &rt, err);
    if (ret == SL_OK && pend && pend->name) /* a taken name: 409 before any work */
        ret = sl_db_file_name_free(db, trial_id, pend->name, err);
    if (ret == SL_OK && pend && pend->map_id >= 0) /* the map it names: 404 / 400 too */
        ret = sl_db_marker_map_check_trial(db, trial_id, pend->map_id, err);
    if (ret == SL_OK)
        ret = sl_db_subject_get(db, x->ti.subject_id, load_subject, &rs, err);
    if (ret == SL_OK)
        ret = sl_anthro_load(db, x->ti.subject_id, &x->model, x->source, err);
    sl_model loaded; /* the fingerprint's: before the subject scales it */
    memcpy(&loaded, &x->model, sizeof loaded);
    if (ret == SL_OK && (ret = read_files(db, trial_id, &x->a, pend, &ff, &x->c, err)) != SL_OK &&
        x->c && x->c->merge_failed && err) {
        err->code = ret = SL_EFORMAT; /* files that do not make one trial: 422 */
        snprintf(err->field, sizeof err->field, "%s", "body");
    }
    int analysed = ret == SL_OK && x->c->n > 0 && !x->ti.is_static;
    if (analysed) {
        if (!(x->sc = calloc(1, sizeof *x->sc)))
            ret = sl_error_set(err, SL_ENOMEM, "", "out of memory");
        else
            load_static(db, x->ti.subject_id, x->sc, x->static_note, sizeof x->static_note);
    }
    sl_pipeline_options_default(&x->opt);
    if (ret == SL_OK && analysed)
        ret = subject_model(si, &x->model, x->source, &x->opt, err);
    if (ret == SL_OK && analysed)
        ret = choose_map(db, trial_id, pend ? pend->map_id : -1, &x->mc, &x->opt, err);
    if (ret == SL_ENOMEM)
        sl_error_set(err, SL_ENOMEM, "", "out of memory");
    if (ret == SL_OK) { /* the map chosen is the stored one unless the upload names another */
        fp_known k = {
            &x->ti,  &ft,       &fs,   &ff,
            &loaded, x->source, x->sc, analysed && (!pend || pend->map_id < 0) ? &x->mc : NULL};
        ret = inputs_fingerprint(db, trial_id, &k, x->inputs, err);
    }
    free(ft.buf);
    free(fs.buf);
    free(ff.buf);
    if (ret != SL_OK) {
        sl_http_analysis_free(x);
        return ret;
    }
    *out = x;
    return SL_OK;
}

int sl_http_analysis_load(sl_db *db, int64_t trial_id, sl_http_analysis **out, sl_error *err) {
    return analysis_load(db, trial_id, NULL, out, err);
}

int sl_http_analysis_compute(sl_http_analysis *x, sl_error *err) {
    if (x->c->n == 0 || x->ti.is_static) {
        x->computed = 1;
        return SL_OK;
    }
    sl_pipeline_options opt = x->opt;
    opt.belt_speed = x->ti.treadmill ? (isfinite(x->ti.belt_speed) ? x->ti.belt_speed : NAN) : 0.0;
    if (x->ti.pattern[0])
        snprintf(opt.stated_pattern, sizeof opt.stated_pattern, "%s", x->ti.pattern);
    /* the trial's own settings (the trial page, the upload) over the defaults */
    const sl_http_trial_settings *ts = &x->ti.settings;
    if (ts->analyse_walking >= 0)
        opt.analyse_walking = ts->analyse_walking;
    if (ts->vertical_axis >= 0)
        opt.vertical_axis = ts->vertical_axis;
    if (isfinite(ts->kin_cutoff_hz))
        opt.kin_cutoff_hz = ts->kin_cutoff_hz;
    if (isfinite(ts->force_cutoff_hz))
        opt.force_cutoff_hz = ts->force_cutoff_hz;
    if (isfinite(ts->force_threshold_n))
        opt.force_threshold_n = ts->force_threshold_n;
    int ret = sl_pipeline_analyze_with_static(
        &x->a, &x->c->trial[0], x->sc->id ? &x->sc->trial : NULL, &x->model, &opt, err);
    if (ret == SL_OK && x->static_note[0]) {
        size_t k = strlen(x->a.warnings);
        snprintf(x->a.warnings + k, sizeof x->a.warnings - k, "%s%s", k ? "; " : "",
                 x->static_note);
    }
    if (ret != SL_OK && ret != SL_ENOMEM && err) {
        err->code = ret = SL_EFORMAT; /* unusable content: 422, nothing stored */
        if (!err->field[0])
            snprintf(err->field, sizeof err->field, "%s", "body");
    }
    if (ret == SL_OK)
        x->computed = 1;
    return ret;
}

int sl_http_analysis_store(sl_db *db, sl_http_analysis *x, int *unmatched, sl_error *err) {
    if (unmatched)
        *unmatched = 0;
    if (!x->computed)
        return sl_error_set(err, SL_EINVAL, "", "the analysis of trial %lld was not computed",
                            (long long)x->trial_id);
    int ret = x->checked ? SL_OK : sl_http_analysis_check(db, x, err);
    if (ret != SL_OK)
        return ret;
    int64_t trial_id = x->trial_id;
    if (x->c->n > 0 && x->ti.is_static)
        return store_static(db, trial_id, &x->c->trial[0], &x->a, err);
    int nstored = 0;
    if (x->c->n == 0)
        ret = sl_db_strike_delete_trial(db, trial_id, err);
    else {                                      /* the lab's edits replayed (http_curation.c) */
        sl_pipeline_options opt = x->a.options; /* as used: the map and axes it resolved */
        ret = sl_http_curate_store(db, trial_id, &x->a, &x->c->trial[0],
                                   x->sc->id ? &x->sc->trial : NULL, &x->model, &opt, &nstored,
                                   unmatched, err);
    }
    if (ret == SL_OK) {
        const sl_analysis *a = &x->a;
        int n = x->c->n;
        char *params = n ? params_json(a, x->sc, &x->mc) : NULL,
             *quality = n ? quality_json(a, x->sc && x->sc->id) : NULL;
        const char *status = n == 0 ? "pending" : nstored ? "analysed" : "no_strikes";
        const char *reason = n == 0           ? "no files yet"
                             : a->warnings[0] ? a->warnings
                             : nstored        ? ""
                                              : "no strike found in the recording";
        ret = sl_db_trial_set_result(db, trial_id, status, reason,
                                     n ? sl_http_pipeline_version() : NULL, params, quality, err);
        cJSON_free(params);
        cJSON_free(quality);
    }
    return ret;
}

int sl_http_analysis_check(sl_db *db, sl_http_analysis *x, sl_error *err) {
    char now[65];
    int ret = inputs_fingerprint(db, x->trial_id, NULL, now, err);
    if (ret != SL_OK)
        return ret;
    x->stale = strcmp(now, x->inputs) != 0;
    if (x->stale)
        return sl_error_set(err, SL_DB_EBUSY, "trial",
                            "trial %lld changed while it was analysed (a file, its subject or "
                            "the static trial): analyse it again",
                            (long long)x->trial_id);
    x->checked = 1;
    return SL_OK;
}

int sl_http_analysis_stale(const sl_http_analysis *x) {
    return x->stale;
}

void sl_http_analysis_times(const sl_http_analysis *x, double *load_ms, double *compute_ms) {
    *load_ms = x ? x->load_ms : 0;
    *compute_ms = x ? x->compute_ms : 0;
}

static double mono_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return 1e3 * (double)ts.tv_sec + 1e-6 * (double)ts.tv_nsec;
}

/* test hook (tests/http/test_attack_budget.py): SL_TEST_ANALYSIS_SLOW_MS
 * makes each computation of prepare that much longer, so a test can change
 * the trial's inputs while it runs */
static void test_slow(void) {
    const char *s = getenv("SL_TEST_ANALYSIS_SLOW_MS");
    long ms = s ? strtol(s, NULL, 10) : 0;
    if (ms > 0) {
        struct timespec ts = {ms / 1000, (ms % 1000) * 1000000L};
        nanosleep(&ts, NULL);
    }
}

int sl_http_analysis_prepare(sl_db *db, int64_t trial_id, const sl_http_pending *pend,
                             sl_http_analysis **out, sl_error *err) {
    *out = NULL;
    for (int attempt = 0; attempt < SL_HTTP_PREPARE_TRIES; attempt++) {
        sl_http_analysis *x = NULL;
        int started;
        double t0 = mono_ms();
        int ret = sl_db_snapshot_begin(db, &started, err);
        if (ret == SL_OK)
            ret = sl_db_snapshot_end(db, started, analysis_load(db, trial_id, pend, &x, err));
        double t1 = mono_ms();
        if (ret == SL_OK)
            ret = sl_http_analysis_compute(x, err);
        if (x) {
            x->load_ms = t1 - t0;
            x->compute_ms = mono_ms() - t1;
        }
        if (ret == SL_OK)
            test_slow();
        if (ret == SL_OK)
            ret = sl_db_begin(db, err);
        if (ret == SL_OK && (ret = sl_http_analysis_check(db, x, err)) != SL_OK)
            sl_db_rollback(db);
        if (ret == SL_OK) {
            *out = x;
            return SL_OK;
        }
        int stale = x && x->stale;
        sl_http_analysis_free(x);
        if (!stale)
            return ret;
    }
    return sl_error_set(err, SL_DB_EBUSY, "trial",
                        "trial %lld kept changing while it was analysed (%d tries): try again",
                        (long long)trial_id, SL_HTTP_PREPARE_TRIES);
}

int sl_http_analyse_trial(sl_db *db, int64_t trial_id, sl_error *err) {
    return sl_http_analyse_trial_report(db, trial_id, NULL, err);
}

int sl_http_analyse_trial_report(sl_db *db, int64_t trial_id, int *unmatched, sl_error *err) {
    if (unmatched)
        *unmatched = 0;
    sl_http_analysis *x;
    int ret = sl_http_analysis_load(db, trial_id, &x, err);
    if (ret != SL_OK)
        return ret;
    ret = sl_http_analysis_compute(x, err);
    if (ret == SL_OK)
        ret = sl_http_analysis_store(db, x, unmatched, err);
    sl_http_analysis_free(x);
    return ret;
}

/* ---- the force series of a trial (GET /trials/{id}/forces) ---------------- */

/* an axis of a processing record: "x", "y", "z" (API 2), or 0..2 (records
 * written before it); -1 none */
static int axis_of(const cJSON *j) {
    if (cJSON_IsNumber(j) && j->valuedouble >= 0 && j->valuedouble <= 2)
        return (int)j->valuedouble;
    if (cJSON_IsString(j) && j->valuestring[0] >= 'x' && j->valuestring[0] <= 'z' &&
        !j->valuestring[1])
        return j->valuestring[0] - 'x';
    return -1;
}

int sl_http_processing_axes(void *ctx, const sl_db_processing *p) {
    sl_http_axes *x = ctx;
    cJSON *j = cJSON_Parse(p->params);
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(j, "vertical_axis");
    const cJSON *g = cJSON_GetObjectItemCaseSensitive(j, "progression_axis");
    const cJSON *sg = cJSON_GetObjectItemCaseSensitive(j, "progression_sign");
    int k = axis_of(v);
    if (k >= 0)
        x->vertical = k;
    if ((k = axis_of(g)) >= 0)
        x->progression = k;
    if (cJSON_IsNumber(sg) && (sg->valuedouble == 1 || sg->valuedouble == -1))
        x->sign = (int)sg->valuedouble;
    cJSON_Delete(j);
    return 0;
}

/* the body mass the analysis used (its quality record's body_mass), 0 if unknown */
static int get_mass(void *ctx, const sl_db_processing *p) {
    double *m = ctx;
    cJSON *j = cJSON_Parse(p->quality);
    const cJSON *b = cJSON_GetObjectItemCaseSensitive(j, "body_mass");
    if (cJSON_IsNumber(b) && isfinite(b->valuedouble) && b->valuedouble > 0)
        *m = b->valuedouble;
    cJSON_Delete(j);
    return 0;
}

typedef struct {
    size_t n;
    double rate, body_mass;
    int nplates, vertical;
    double *t, *fy, *fx; /* fx NULL if the progression axis is unknown */
} force_series;

static void series_free(force_series *s) {
    free(s->t);
    free(s->fy);
    free(s->fx);
}

static int load_series(sl_db *db, int64_t trial_id, force_series *s, sl_error *err) {
    memset(s, 0, sizeof *s);
    trial_info ti;
    int ret = sl_db_trial_get(db, trial_id, get_info, &ti, err);
    if (ret != SL_OK)
        return ret;
    load_ctx *c;
    ret = read_files(db, trial_id, NULL, NULL, NULL, &c, err);
    if (!c)
        return ret;
    const sl_trial *t = &c->trial[0];
    if (ret == SL_OK && (c->n == 0 || t->nplates == 0 || t->force_rate <= 0 || t->nforce == 0))
        ret = sl_error_set(err, SL_ENOTFOUND, "forces", "trial %lld has no force plate data",
                           (long long)trial_id);
    /* the axes the pipeline used, else the reader's vertical and no fx */
    sl_http_axes ax = {c->n ? t->vertical_axis : 2, -1, 1};
    if (ret == SL_OK) {
        (void)sl_db_trial_processing(db, trial_id, sl_http_processing_axes, &ax, NULL);
        (void)sl_db_trial_processing(db, trial_id, get_mass, &s->body_mass, NULL);
    }
    if (ret == SL_OK && (ax.vertical < 0 || ax.vertical > 2))
        ax.vertical = 2;
    if (ret == SL_OK) {
        size_t n = t->nforce;
        s->n = n;
        s->rate = t->force_rate;
        s->nplates = t->nplates;
        s->vertical = ax.vertical;
        s->t = malloc(n * sizeof *s->t);
        s->fy = calloc(n, sizeof *s->fy);
        s->fx = ax.progression >= 0 ? calloc(n, sizeof *s->fx) : NULL;
        if (!s->t || !s->fy || (ax.progression >= 0 && !s->fx)) {
            series_free(s);
            ret = sl_error_set(err, SL_ENOMEM, "", "out of memory");
        } else {
            for (size_t k = 0; k < n; k++) {
                s->t[k] = (double)k / t->force_rate;
                for (int p = 0; p < t->nplates; p++) { /* the ground's force on the feet, summed */
                    const double *f = t->plates[p].force + 3 * k;
                    if (isfinite(f[ax.vertical]))
                        s->fy[k] += f[ax.vertical];
                    if (s->fx && isfinite(f[ax.progression]))
                        s->fx[k] += ax.sign * f[ax.progression];
                }
            }
        }
    }
    free_files(c);
    return ret;
}

int sl_http_trial_forces(sl_db *db, int64_t trial_id, cJSON **out, sl_error *err) {
    *out = NULL;
    force_series s;
    sl_error e;
    int ret = load_series(db, trial_id, &s, &e);
    if (ret == SL_ENOTFOUND && !strcmp(e.field, "forces")) {
        /* a trial recorded without plates: an answer, not a missing resource */
        cJSON *o = cJSON_CreateObject();
        cJSON_AddNumberToObject(o, "trial_id", (double)trial_id);
        cJSON_AddNullToObject(o, "rate");
        cJSON_AddNumberToObject(o, "nplates", 0);
        cJSON_AddNullToObject(o, "vertical_axis");
        cJSON_AddArrayToObject(o, "t");
        cJSON_AddArrayToObject(o, "fy");
        cJSON_AddArrayToObject(o, "fx");
        cJSON_AddStringToObject(o, "no_force_data",
                                "no force data: the trial's files hold no force plate "
                                "(kinematics only)");
        *out = o;
        return SL_OK;
    }
    if (ret != SL_OK) {
        if (err)
            *err = e;
        return ret;
    }
    cJSON *o = cJSON_CreateObject();
    cJSON_AddNumberToObject(o, "trial_id", (double)trial_id);
    cJSON_AddNumberToObject(o, "rate", s.rate);
    cJSON_AddNumberToObject(o, "nplates", s.nplates);
    cJSON_AddNumberToObject(o, "vertical_axis", s.vertical);
    cJSON *ta = cJSON_AddArrayToObject(o, "t"), *ya = cJSON_AddArrayToObject(o, "fy");
    cJSON *xa = cJSON_AddArrayToObject(o, "fx");
    for (size_t k = 0; k < s.n; k++) {
        cJSON_AddItemToArray(ta, sl_http_number(s.t[k]));
        cJSON_AddItemToArray(ya, sl_http_number(s.fy[k]));
        if (s.fx)
            cJSON_AddItemToArray(xa, sl_http_number(s.fx[k]));
    }
    *out = o;
    series_free(&s);
    return SL_OK;
}

/* one CSV cell: the number with 12 significant digits, empty if unknown */
static void csv_num(sl_http_text *b, double v, int comma) {
    char t[SL_NUMFMT_BUF];
    if (comma)
        sl_http_text_put(b, ",", 1);
    if (isfinite(v))
        sl_http_text_put(b, t, sl_numfmt(t, v));
}

int sl_http_trial_forces_csv(sl_db *db, int64_t trial_id, sl_http_text *out, sl_error *err) {
    memset(out, 0, sizeof *out);
    force_series s;
    int ret = load_series(db, trial_id, &s, err);
    if (ret != SL_OK)
        return ret;
    /* fy_BW only when the analysis knew the body mass (weight = mass * g) */
    const double bw = s.body_mass > 0 ? s.body_mass * SL_GRAVITY : 0;
    static const char head[] = "t_s,fy_N,fx_N", head_bw[] = ",fy_BW";
    sl_http_text_put(out, head, sizeof head - 1);
    if (bw > 0)
        sl_http_text_put(out, head_bw, sizeof head_bw - 1);
    sl_http_text_put(out, "\n", 1);
    for (size_t k = 0; k < s.n && !out->oom; k++) {
        csv_num(out, s.t[k], 0);
        csv_num(out, s.fy[k], 1);
        csv_num(out, s.fx ? s.fx[k] : NAN, 1);
        if (bw > 0)
            csv_num(out, s.fy[k] / bw, 1);
        sl_http_text_put(out, "\n", 1);
    }
    series_free(&s);
    if (out->oom) {
        free(out->buf);
        memset(out, 0, sizeof *out);
        return sl_error_set(err, SL_ENOMEM, "", "out of memory");
    }
    return SL_OK;
}

/* ---- a trial's files for the marker-map editor (http_maps.c) --------------- */

int sl_http_trial_load(sl_db *db, int64_t trial_id, sl_trial *run, sl_trial *static_trial,
                       int64_t *static_id, sl_error *err) {
    sl_trial_init(run);
    sl_trial_init(static_trial);
    *static_id = 0;
    trial_info ti;
    memset(&ti, 0, sizeof ti);
    int ret = sl_db_trial_get(db, trial_id, get_info, &ti, err);
    if (ret != SL_OK)
        return ret;
    load_ctx *c;
    ret = read_files(db, trial_id, NULL, NULL, NULL, &c, err);
    if (!c)
        return ret;
    if (ret == SL_OK && (c->n == 0 || c->trial[0].npoints == 0 || c->trial[0].nframes == 0))
        ret = sl_error_set(err, SL_ENOTFOUND, "labels",
                           "trial %lld has no marker data: upload its kinematics file (TRC, C3D "
                           "or CSV) first",
                           (long long)trial_id);
    if (ret == SL_OK) {
        *run = c->trial[0]; /* moved */
        sl_trial_init(&c->trial[0]);
    }
    free_files(c);
    if (ret != SL_OK || ti.is_static)
        return ret;
    static_ctx *sc = calloc(1, sizeof *sc);
    if (!sc) {
        sl_trial_free(run);
        return sl_error_set(err, SL_ENOMEM, "", "out of memory");
    }
    char note[SL_ERROR_MESSAGE_LEN + 80] = "";
    load_static(db, ti.subject_id, sc, note, sizeof note);
    if (sc->id) {
        *static_trial = sc->trial; /* moved */
        *static_id = sc->id;
    } else {
        sl_trial_free(&sc->trial);
    }
    free(sc);
    return SL_OK;
}
