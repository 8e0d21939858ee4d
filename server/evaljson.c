/* evaljson.c: the evaluate and sweep contract of api.md on JSON text.
 *
 * Parsing is strict: unknown fields, missing points, non-numbers and
 * non-finite numbers are errors that name the field, so a typo in a script
 * is reported rather than silently defaulted. Ownership: cJSON trees (the request)
 * are created and deleted here; the answer is written as text (below);
 * returned strings are malloc'd for the caller. */
#include "evaljson.h"
#include "numfmt.h"
#include "status_http.h"

#include <cjson/cJSON.h>
#include <float.h>
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <stdint.h>

#include "strikelab/constants.h"
#include "strikelab/gates.h"
#include "strikelab/lists.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_BODY (1u << 20)

static int bad(sl_error *err, const char *field, const char *fmt, const char *arg) {
    return sl_error_set(err, SL_EINVAL, field, fmt, arg);
}

/* A number outside the plausible range [lo, hi] of its field: a state that
 * cannot be evaluated (SL_EFORMAT, 422). */
static int plausible(double v, double lo, double hi, const char *field, const char *unit,
                     sl_error *err) {
    if (v >= lo && v <= hi)
        return SL_OK;
    return sl_error_set(err, SL_EFORMAT, field, "%s = %g %s is not plausible: give %g to %g %s",
                        field, v, unit, lo, hi, unit);
}

/* A finite JSON number at item, else an error naming field. */
static int get_number(double *out, const cJSON *item, const char *field, sl_error *err) {
    if (!cJSON_IsNumber(item))
        return bad(err, field, "%s must be a number", field);
    if (!isfinite(item->valuedouble))
        return bad(err, field, "%s must be a finite number", field);
    *out = item->valuedouble;
    return SL_OK;
}

static int get_pair(double out[2], const cJSON *item, const char *field, sl_error *err) {
    if (!cJSON_IsArray(item) || cJSON_GetArraySize(item) != 2)
        return bad(err, field, "%s must be an array of two numbers [x, y]", field);
    int rc = get_number(&out[0], cJSON_GetArrayItem(item, 0), field, err);
    if (!rc)
        rc = get_number(&out[1], cJSON_GetArrayItem(item, 1), field, err);
    return rc;
}

static int check_known(const cJSON *obj, const char *const *known, const char *where,
                       sl_error *err) {
    for (const cJSON *it = obj->child; it; it = it->next) {
        int ok = 0;
        for (const char *const *k = known; *k; k++)
            if (it->string && !strcmp(it->string, *k))
                ok = 1;
        if (!ok) {
            char field[SL_ERROR_FIELD_LEN];
            snprintf(field, sizeof field, "%.30s%s%.60s", where, *where ? "." : "",
                     it->string ? it->string : "?");
            return bad(err, field, "unknown field %s", field);
        }
    }
    return SL_OK;
}

/* "what.name" as snprintf's "%.12s.%.60s" writes it, without printf (once
 * per point of every request) */
static void point_field(char *field, const char *what, const char *name) {
    size_t a = 0, b = 0;
    while (a < 12 && what[a])
        a++;
    while (b < 60 && name[b])
        b++;
    memcpy(field, what, a);
    field[a] = '.';
    memcpy(field + a + 1, name, b);
    field[a + 1 + b] = '\0';
}

/* points / velocities: an object of [x, y] pairs keyed by point name. Points
 * the variant does not use may be absent; absent ones become NaN. */
static int parse_points(double (*out)[2], const cJSON *obj, const char *what, const sl_model *m,
                        const sl_variant *v, sl_error *err) {
    char field[SL_ERROR_FIELD_LEN];
    for (int p = 0; p < SL_NPOINT; p++)
        out[p][0] = out[p][1] = NAN;
    if (!cJSON_IsObject(obj))
        return bad(err, what, "%s must be an object of [x, y] pairs keyed by point name", what);
    int speed = !strcmp(what, "velocities"), next = 0;
    double lim = speed ? SL_EVAL_SPEED_MAX : SL_EVAL_COORD_MAX;
    for (const cJSON *it = obj->child; it; it = it->next) {
        /* points usually come in the model's order: the next one first */
        int p = !it->string ? -1
                : next < m->npoint && !strcmp(m->point_name[next], it->string)
                    ? next
                    : sl_model_point_index(m, it->string);
        next = p + 1;
        /* the usual pair: two finite numbers within the bounds, taken as
         * they are; anything else goes the way below, which names the field */
        const cJSON *x = it->type == cJSON_Array ? it->child : NULL, *y = x ? x->next : NULL;
        if (p >= 0 && y && !y->next && x->type == cJSON_Number && y->type == cJSON_Number &&
            isfinite(x->valuedouble) && isfinite(y->valuedouble)) {
            double vx = x->valuedouble, vy = y->valuedouble;
            if (speed ? fabs(vx) <= 0.7 * lim && fabs(vy) <= 0.7 * lim
                      : vx >= -lim && vx <= lim && vy >= -lim && vy <= lim) {
                out[p][0] = vx, out[p][1] = vy;
                continue;
            }
        }
        point_field(field, what, it->string ? it->string : "?");
        if (p < 0)
            return bad(err, field, "unknown point %s: use the 13 point names of the model", field);
        int rc = get_pair(out[p], it, field, err);
        if (rc)
            return rc;
        /* |x|, |y| <= 0.7 lim: |v| <= 0.99 lim whatever hypot rounds */
        if (speed && !(fabs(out[p][0]) <= 0.7 * lim && fabs(out[p][1]) <= 0.7 * lim) &&
            hypot(out[p][0], out[p][1]) > lim)
            return sl_error_set(err, SL_EFORMAT, field,
                                "%s: a speed of %g m/s is not plausible (at most %g m/s)", field,
                                hypot(out[p][0], out[p][1]), lim);
        if (!speed && ((rc = plausible(out[p][0], -lim, lim, field, "m", err)) ||
                       (rc = plausible(out[p][1], -lim, lim, field, "m", err))))
            return rc;
    }
    for (int s = 0; s < m->nseg; s++) {
        if (!((v->kept >> s) & 1u))
            continue;
        int ends[2] = {m->proximal[s], m->distal[s]};
        for (int k = 0; k < 2; k++)
            if (isnan(out[ends[k]][0])) {
                snprintf(field, sizeof field, "%.12s.%.23s", what, m->point_name[ends[k]]);
                return bad(err, field, "%s is missing", field);
            }
        if (speed)
            continue;
        double dx = out[ends[1]][0] - out[ends[0]][0], dy = out[ends[1]][1] - out[ends[0]][1];
        if (fabs(dx) <= 0.7 * SL_EVAL_SPAN_MAX && fabs(dy) <= 0.7 * SL_EVAL_SPAN_MAX)
            continue; /* within 0.99 of the bound, whatever hypot rounds */
        double span = hypot(dx, dy);
        if (span > SL_EVAL_SPAN_MAX) {
            snprintf(field, sizeof field, "points.%.23s", m->point_name[ends[1]]);
            return sl_error_set(err, SL_EFORMAT, field,
                                "%s is %g m from points.%s: a segment (%s) is at most %g m long",
                                field, span, m->point_name[ends[0]], m->seg_name[s],
                                SL_EVAL_SPAN_MAX);
        }
    }
    return SL_OK;
}

static int parse_segment(sl_segment_params *sp, const cJSON *obj, const char *name, sl_error *err) {
    static const char *const known[] = {"length", "com", "mass", "inertia", NULL};
    char where[SL_ERROR_FIELD_LEN], field[SL_ERROR_FIELD_LEN];
    snprintf(where, sizeof where, "anthropometrics.%.23s", name);
    if (!cJSON_IsObject(obj))
        return bad(err, where, "%s must be an object {length, com, mass, inertia}", where);
    int rc = check_known(obj, known, where, err);
    if (rc)
        return rc;
    const cJSON *it;
    if ((it = cJSON_GetObjectItemCaseSensitive(obj, "length"))) {
        snprintf(field, sizeof field, "%.70s.length", where);
        if ((rc = get_number(&sp->length, it, field, err)) ||
            (rc = plausible(sp->length, SL_EVAL_SEG_LENGTH_MIN, SL_EVAL_SEG_LENGTH_MAX, field, "m",
                            err)))
            return rc;
    }
    if ((it = cJSON_GetObjectItemCaseSensitive(obj, "com"))) {
        snprintf(field, sizeof field, "%.70s.com", where);
        if ((rc = get_pair(sp->com, it, field, err)) ||
            (rc = plausible(sp->com[0], -SL_EVAL_SEG_COM_MAX, SL_EVAL_SEG_COM_MAX, field, "m",
                            err)) ||
            (rc =
                 plausible(sp->com[1], -SL_EVAL_SEG_COM_MAX, SL_EVAL_SEG_COM_MAX, field, "m", err)))
            return rc;
    }
    if ((it = cJSON_GetObjectItemCaseSensitive(obj, "mass"))) {
        snprintf(field, sizeof field, "%.70s.mass", where);
        if ((rc = get_number(&sp->mass, it, field, err)) ||
            (rc =
                 plausible(sp->mass, SL_EVAL_SEG_MASS_MIN, SL_EVAL_SEG_MASS_MAX, field, "kg", err)))
            return rc;
    }
    if ((it = cJSON_GetObjectItemCaseSensitive(obj, "inertia"))) {
        snprintf(field, sizeof field, "%.70s.inertia", where);
        if ((rc = get_number(&sp->inertia, it, field, err)) ||
            (rc = plausible(sp->inertia, SL_EVAL_SEG_INERTIA_MIN, SL_EVAL_SEG_INERTIA_MAX, field,
                            "kg m^2", err)))
            return rc;
    }
    return SL_OK;
}

static int parse_anthropometrics(sl_model *m, const cJSON *obj, int *hindfoot_changed,
                                 sl_error *err) {
    if (!cJSON_IsObject(obj))
        return bad(err, "anthropometrics", "%s must be an object keyed by segment name",
                   "anthropometrics");
    for (const cJSON *it = obj->child; it; it = it->next) {
        int s = it->string ? sl_model_segment_index(m, it->string) : -1;
        if (s < 0) {
            char field[SL_ERROR_FIELD_LEN];
            snprintf(field, sizeof field, "anthropometrics.%.60s", it->string ? it->string : "?");
            return bad(err, field, "unknown segment %s", field);
        }
        double before = m->seg[s].length;
        int rc = parse_segment(&m->seg[s], it, m->seg_name[s], err);
        if (rc)
            return rc;
        if (m->seg[s].length != before &&
            (s == m->foot_segment[SL_FOOT_LEFT] || s == m->foot_segment[SL_FOOT_RIGHT]))
            hindfoot_changed[s == m->foot_segment[SL_FOOT_RIGHT]] = 1;
    }
    return SL_OK;
}

static int parse_sole(sl_model *m, const cJSON *obj, int *given, sl_error *err) {
    static const char *const feet[] = {"left", "right", NULL};
    static const char *const known[] = {"heel", "toe", NULL};
    char field[SL_ERROR_FIELD_LEN];
    if (!cJSON_IsObject(obj))
        return bad(err, "sole", "%s must be an object {left: {heel, toe}, right: {...}}", "sole");
    int rc = check_known(obj, feet, "sole", err);
    if (rc)
        return rc;
    for (int f = 0; f < 2; f++) {
        const cJSON *o = cJSON_GetObjectItemCaseSensitive(obj, feet[f]);
        if (!o)
            continue;
        snprintf(field, sizeof field, "sole.%s", feet[f]);
        if (!cJSON_IsObject(o))
            return bad(err, field, "%s must be an object {heel: [x, y], toe: [x, y]}", field);
        if ((rc = check_known(o, known, field, err)))
            return rc;
        sl_sole s = m->sole[f];
        const cJSON *h = cJSON_GetObjectItemCaseSensitive(o, "heel");
        const cJSON *t = cJSON_GetObjectItemCaseSensitive(o, "toe");
        snprintf(field, sizeof field, "sole.%s.heel", feet[f]);
        if (!h || (rc = get_pair(s.heel, h, field, err)))
            return h ? rc : bad(err, field, "%s is missing", field);
        snprintf(field, sizeof field, "sole.%s.toe", feet[f]);
        if (!t || (rc = get_pair(s.toe, t, field, err)))
            return t ? rc : bad(err, field, "%s is missing", field);
        if (hypot(s.toe[0] - s.heel[0], s.toe[1] - s.heel[1]) < 0.01 ||
            hypot(s.toe[0] - s.heel[0], s.toe[1] - s.heel[1]) > 1.0)
            return bad(err, field, "%s: heel and toe must be 0.01 to 1 m apart", "sole");
        m->sole[f] = s;
        given[f] = 1;
    }
    return SL_OK;
}

/* model: a built-in name, or {"base": name, "segments": [...], "locked": [[a, b], ...]}. */
static int parse_variant(sl_variant *v, const sl_model *m, const cJSON *item, int foot,
                         sl_error *err) {
    if (!item)
        return sl_variant_builtin(v, m, "full", foot, err);
    if (cJSON_IsString(item))
        return sl_variant_builtin(v, m, item->valuestring, foot, err);
    if (!cJSON_IsObject(item))
        return bad(err, "model",
                   "%s must be a name (one of:" SL_LIST_VARIANT(SL_LIST_WORD) ") or an object",
                   "model");
    static const char *const known[] = {"base", "segments", "locked", NULL};
    int rc = check_known(item, known, "model", err);
    if (rc)
        return rc;
    const cJSON *base = cJSON_GetObjectItemCaseSensitive(item, "base");
    if (base && !cJSON_IsString(base))
        return bad(err, "model.base", "%s must be a model name", "model.base");
    if ((rc = sl_variant_builtin(v, m, base ? base->valuestring : "full", foot, err)))
        return rc;
    snprintf(v->name, sizeof v->name, "custom");
    const cJSON *segs = cJSON_GetObjectItemCaseSensitive(item, "segments");
    if (segs) {
        if (!cJSON_IsArray(segs) || cJSON_GetArraySize(segs) == 0)
            return bad(err, "model.segments", "%s must be a non-empty array of segment names",
                       "model.segments");
        v->kept = 0;
        for (const cJSON *s = segs->child; s; s = s->next) {
            int k = cJSON_IsString(s) ? sl_model_segment_index(m, s->valuestring) : -1;
            if (k < 0)
                return bad(err, "model.segments", "%s holds an unknown segment name",
                           "model.segments");
            v->kept |= 1u << k;
        }
    }
    const cJSON *locked = cJSON_GetObjectItemCaseSensitive(item, "locked");
    if (locked) {
        if (!cJSON_IsArray(locked))
            return bad(err, "model.locked", "%s must be an array of [segment, segment] pairs",
                       "model.locked");
        for (const cJSON *pr = locked->child; pr; pr = pr->next) {
            const cJSON *a = cJSON_GetArrayItem(pr, 0), *b = cJSON_GetArrayItem(pr, 1);
            if (!cJSON_IsArray(pr) || cJSON_GetArraySize(pr) != 2 || !cJSON_IsString(a) ||
                !cJSON_IsString(b))
                return bad(err, "model.locked", "%s must hold [segment, segment] pairs",
                           "model.locked");
            int ia = sl_model_segment_index(m, a->valuestring);
            int ib = sl_model_segment_index(m, b->valuestring);
            if ((rc = sl_variant_weld(v, m, ia, ib, err))) {
                if (err)
                    snprintf(err->field, sizeof err->field, "model.locked");
                return rc;
            }
        }
    }
    if (!((v->kept >> m->foot_segment[foot]) & 1u))
        return bad(err, "model.segments", "%s must include the contact hindfoot", "model.segments");
    return SL_OK;
}

static int parse_si_range(sl_eval_request *req, const cJSON *si, sl_error *err) {
    req->si_from = 0.0, req->si_to = 1.0, req->si_step = 0.01;
    if (!si)
        return SL_OK;
    if (!cJSON_IsObject(si))
        return bad(err, "si", "%s must be an object {from, to, step}", "si");
    static const char *const known[] = {"from", "to", "step", NULL};
    int rc = check_known(si, known, "si", err);
    const cJSON *it;
    if (!rc && (it = cJSON_GetObjectItemCaseSensitive(si, "from")))
        rc = get_number(&req->si_from, it, "si.from", err);
    if (!rc && (it = cJSON_GetObjectItemCaseSensitive(si, "to")))
        rc = get_number(&req->si_to, it, "si.to", err);
    if (!rc && (it = cJSON_GetObjectItemCaseSensitive(si, "step")))
        rc = get_number(&req->si_step, it, "si.step", err);
    if (rc)
        return rc;
    if (req->si_from < 0.0 || req->si_from > 1.0)
        return bad(err, "si.from", "%s must be in [0, 1]", "si.from");
    if (req->si_to < req->si_from || req->si_to > 1.0)
        return bad(err, "si.to", "%s must be in [si.from, 1]", "si.to");
    if (!(req->si_step > 0.0))
        return bad(err, "si.step", "%s must be positive", "si.step");
    if ((req->si_to - req->si_from) / req->si_step + 1.0 > SL_SWEEP_MAX_ROWS)
        return sl_error_set(err, SL_EINVAL, "si.step",
                            "the sweep would have more than %d rows: use a larger step",
                            SL_SWEEP_MAX_ROWS);
    return SL_OK;
}

/* The default model, built once (sl_model_default writes its names with
 * snprintf: a tenth of a request's time when built per request); each
 * request starts from a copy. */
static sl_model default_model;
static pthread_once_t default_once = PTHREAD_ONCE_INIT;

static void default_init(void) {
    sl_model_default(&default_model);
}

static int parse_tree(sl_eval_request *req, const cJSON *root, int sweep, sl_error *err) {
    static const char *const known_eval[] = {
        "model",      "contact_foot",    "strike_index", "contact", "points",
        "velocities", "anthropometrics", "body_mass",    "sole",    NULL};
    static const char *const known_sweep[] = {
        "model",           "contact_foot", "strike_index", "contact", "points", "velocities",
        "anthropometrics", "body_mass",    "sole",         "si",      NULL};
    if (!cJSON_IsObject(root))
        return bad(err, "", "%s", "the request body must be a JSON object");
    int rc = check_known(root, sweep ? known_sweep : known_eval, "", err);
    if (rc)
        return rc;

    const cJSON *foot = cJSON_GetObjectItemCaseSensitive(root, "contact_foot");
    if (!foot)
        return bad(err, "contact_foot", "%s is missing: give \"left\" or \"right\"",
                   "contact_foot");
    if (!cJSON_IsString(foot) ||
        (strcmp(foot->valuestring, "left") && strcmp(foot->valuestring, "right")))
        return bad(err, "contact_foot", "%s must be \"left\" or \"right\"", "contact_foot");
    req->foot = strcmp(foot->valuestring, "right") == 0 ? SL_FOOT_RIGHT : SL_FOOT_LEFT;

    (void)pthread_once(&default_once, default_init);
    req->model = default_model;
    const cJSON *it;
    int hf_changed[2] = {0, 0}, sole_given[2] = {0, 0};
    if ((it = cJSON_GetObjectItemCaseSensitive(root, "anthropometrics")) &&
        (rc = parse_anthropometrics(&req->model, it, hf_changed, err)))
        return rc;
    if ((it = cJSON_GetObjectItemCaseSensitive(root, "sole")) &&
        (rc = parse_sole(&req->model, it, sole_given, err)))
        return rc;
    for (int f = 0; f < 2; f++)
        if (hf_changed[f] && !sole_given[f])
            sl_sole_default(&req->model.sole[f], req->model.seg[req->model.foot_segment[f]].length);
    double mass = 0.0;
    for (int s = 0; s < req->model.nseg; s++)
        mass += req->model.seg[s].mass;
    req->model.body_mass = mass;
    if ((it = cJSON_GetObjectItemCaseSensitive(root, "body_mass"))) {
        if ((rc = get_number(&req->model.body_mass, it, "body_mass", err)))
            return rc;
        if ((rc = plausible(req->model.body_mass, SL_EVAL_BODY_MASS_MIN, SL_EVAL_BODY_MASS_MAX,
                            "body_mass", "kg", err)))
            return rc;
    }
    if ((rc = sl_model_validate(&req->model, err)))
        return rc;

    if ((rc = parse_variant(&req->variant, &req->model,
                            cJSON_GetObjectItemCaseSensitive(root, "model"), req->foot, err)))
        return rc;

    const cJSON *pts = cJSON_GetObjectItemCaseSensitive(root, "points");
    const cJSON *vel = cJSON_GetObjectItemCaseSensitive(root, "velocities");
    if (!pts)
        return bad(err, "points", "%s is missing", "points");
    if (!vel)
        return bad(err, "velocities", "%s is missing", "velocities");
    if ((rc = parse_points(req->points, pts, "points", &req->model, &req->variant, err)) ||
        (rc = parse_points(req->velocities, vel, "velocities", &req->model, &req->variant, err)))
        return rc;

    const cJSON *si = cJSON_GetObjectItemCaseSensitive(root, "strike_index");
    const cJSON *contact = cJSON_GetObjectItemCaseSensitive(root, "contact");
    if (si && contact)
        return bad(err, "contact", "%s", "give strike_index or contact, not both");
    req->has_strike_index = 0;
    if (si) {
        if ((rc = get_number(&req->strike_index, si, "strike_index", err)))
            return rc;
        if ((rc = sl_sole_contact(&req->contact, &req->model.sole[req->foot], req->strike_index,
                                  err)))
            return rc;
        req->has_strike_index = 1;
    } else if (contact) {
        static const char *const known[] = {"l1", "beta_deg", NULL};
        if (!cJSON_IsObject(contact))
            return bad(err, "contact", "%s must be an object {l1, beta_deg}", "contact");
        if ((rc = check_known(contact, known, "contact", err)))
            return rc;
        const cJSON *l1 = cJSON_GetObjectItemCaseSensitive(contact, "l1");
        const cJSON *beta = cJSON_GetObjectItemCaseSensitive(contact, "beta_deg");
        if (!l1)
            return bad(err, "contact.l1", "%s is missing", "contact.l1");
        if (!beta)
            return bad(err, "contact.beta_deg", "%s is missing", "contact.beta_deg");
        double b;
        if ((rc = get_number(&req->contact.l1, l1, "contact.l1", err)) ||
            (rc = get_number(&b, beta, "contact.beta_deg", err)))
            return rc;
        if (req->contact.l1 <= 0.0 || req->contact.l1 > 0.5)
            return bad(err, "contact.l1", "%s must be in (0, 0.5] m", "contact.l1");
        if (b < -180.0 || b > 180.0)
            return bad(err, "contact.beta_deg", "%s must be in [-180, 180]", "contact.beta_deg");
        req->contact.beta = b * SL_RAD_PER_DEG;
    } else if (!sweep) {
        return bad(err, "strike_index", "%s is missing: give strike_index or contact",
                   "strike_index");
    }
    if (sweep)
        return parse_si_range(req, cJSON_GetObjectItemCaseSensitive(root, "si"), err);
    return SL_OK;
}

/* ---- the request's tree without cJSON's parser, where that is safe ---------
 * Builds the same cJSON nodes cJSON_ParseWithLengthOpts builds (types,
 * keys, strings, values, order, the first child's prev at the last), all
 * in one block (the thread's scratch block for a body below 8 kB, else one
 * allocation), for plain JSON only: an object at the top, strings
 * without escapes or control characters, numbers of JSON's grammar (read
 * by sl_numfmt_scan, else strtod, as cJSON reads them), spaces, tabs
 * and line breaks between tokens, nothing after the object, at most 32
 * levels and FAST_NODES values. Anything else (including every malformed
 * body) gives NULL and cJSON's parser decides, with its errors: so the
 * answers, bad input's included, are the same whichever path read it
 * (tests/server/test_evaljson.c, tests/fuzz/fuzz_evaluate.c compare). */
#define FAST_NODES 4096
#define FAST_DEPTH 32

typedef struct {
    const char *p, *end;
    cJSON *node;
    size_t nn, ncap;
    int full; /* declined for want of nodes, not for the text */
    char *str;
} fast_parse;

static void fast_ws(fast_parse *f) {
    while (f->p < f->end && (*f->p == ' ' || *f->p == '\t' || *f->p == '\n' || *f->p == '\r'))
        f->p++;
}

/* after a value: what may follow it in a container (else NULL: decline) */
static int fast_delim(const fast_parse *f) {
    if (f->p >= f->end)
        return 1;
    char c = *f->p;
    return c == ',' || c == '}' || c == ']' || c == ' ' || c == '\t' || c == '\n' || c == '\r';
}

static char *fast_string(fast_parse *f) { /* at '"' */
    const char *s = ++f->p;
    while (f->p < f->end && *f->p != '"') {
        unsigned char c = (unsigned char)*f->p;
        if (c < 0x20 || c == '\\')
            return NULL;
        f->p++;
    }
    if (f->p >= f->end)
        return NULL;
    size_t n = (size_t)(f->p - s);
    char *out = f->str;
    memcpy(out, s, n);
    out[n] = '\0';
    f->str += n + 1;
    f->p++;
    return out;
}

static cJSON *fast_value(fast_parse *f, int depth);

static cJSON *fast_container(fast_parse *f, cJSON *item, int depth, int object) {
    item->type = object ? cJSON_Object : cJSON_Array;
    f->p++;
    fast_ws(f);
    if (f->p < f->end && *f->p == (object ? '}' : ']')) {
        f->p++;
        return item;
    }
    cJSON *head = NULL, *last = NULL;
    for (;;) {
        char *key = NULL;
        if (object) {
            if (f->p >= f->end || *f->p != '"' || !(key = fast_string(f)))
                return NULL;
            fast_ws(f);
            if (f->p >= f->end || *f->p != ':')
                return NULL;
            f->p++;
            fast_ws(f);
        }
        cJSON *v = fast_value(f, depth + 1);
        if (!v)
            return NULL;
        v->string = key;
        if (last) {
            last->next = v;
            v->prev = last;
        } else {
            head = v;
        }
        last = v;
        fast_ws(f);
        if (f->p >= f->end)
            return NULL;
        if (*f->p == ',') {
            f->p++;
            fast_ws(f);
            continue;
        }
        if (*f->p != (object ? '}' : ']'))
            return NULL;
        f->p++;
        break;
    }
    head->prev = last;
    item->child = head;
    return item;
}

static cJSON *fast_number(fast_parse *f, cJSON *item) {
    const char *s = f->p;
    double d;
    int exact;
    size_t n = sl_numfmt_scan(s, (size_t)(f->end - s), &d, &exact); /* JSON's grammar */
    f->p += n;
    if (!n || n > 40 || !fast_delim(f)) /* cJSON reads at most 63 characters */
        return NULL;
    if (!exact) {
        char buf[48];
        memcpy(buf, s, n);
        buf[n] = '\0';
        d = strtod(buf, NULL); /* as cJSON: the C locale's '.' */
    }
    item->type = cJSON_Number;
    item->valuedouble = d;
    item->valueint = d >= INT_MAX ? INT_MAX : d <= (double)INT_MIN ? INT_MIN : (int)d;
    return item;
}

static cJSON *fast_value(fast_parse *f, int depth) {
    if (f->nn >= f->ncap)
        f->full = 1;
    if (depth > FAST_DEPTH || f->nn >= f->ncap || f->p >= f->end)
        return NULL;
    cJSON *item = &f->node[f->nn++];
    memset(item, 0, sizeof *item);
    char c = *f->p;
    if (c == '{' || c == '[')
        return fast_container(f, item, depth, c == '{');
    if (c == '"') {
        item->type = cJSON_String;
        item->valuestring = fast_string(f);
        return item->valuestring && fast_delim(f) ? item : NULL;
    }
    static const struct {
        const char *text;
        size_t n;
        int type;
    } lit[] = {{"null", 4, cJSON_NULL}, {"false", 5, cJSON_False}, {"true", 4, cJSON_True}};
    for (size_t i = 0; i < sizeof lit / sizeof lit[0]; i++)
        if (c == lit[i].text[0] && (size_t)(f->end - f->p) >= lit[i].n &&
            !memcmp(f->p, lit[i].text, lit[i].n)) {
            f->p += lit[i].n;
            item->type = lit[i].type;
            item->valueint = lit[i].type == cJSON_True;
            return fast_delim(f) ? item : NULL;
        }
    return fast_number(f, item);
}

/* The bytes of s[0..n) that are ',', ':' or '[' (each value but the root
 * follows one): eight at a time, a byte's high bit set where it equals one */
static size_t count_seps(const char *s, size_t n) {
    static const unsigned char sep[3] = {',', ':', '['};
    const uint64_t ones = 0x0101010101010101ULL, low7 = 0x7f7f7f7f7f7f7f7fULL;
    size_t c = 0, i = 0;
    for (; i + 8 <= n; i += 8) {
        uint64_t w, hit = 0;
        memcpy(&w, s + i, sizeof w);
        for (int k = 0; k < 3; k++) {
            uint64_t x = w ^ (ones * sep[k]);          /* a zero byte where w's equals sep[k] */
            hit |= ~(((x & low7) + low7) | x) & ~low7; /* its high bit, no carries */
        }
        c += (size_t)(((hit >> 7) * ones) >> 56); /* the bytes of 0 or 1, summed */
    }
    for (; i < n; i++)
        c += s[i] == ',' || s[i] == ':' || s[i] == '[';
    return c;
}

/* the nodes and strings of a body of up to a few kB: this thread's, not a
 * malloc and free a request (fast_tree's tree is used and dropped before
 * the thread parses another) */
static _Thread_local cJSON fast_scratch[(16u << 10) / sizeof(cJSON)];

/* the tree of body, or NULL (decline); *block is what to free after */
/* the tree of body[0..len) in block b (nodes first, then ncap of them, then
 * the strings), or NULL */
static cJSON *fast_parse_in(const char *body, size_t len, char *b, size_t ncap, int *full) {
    fast_parse f = {body, body + len, (cJSON *)(void *)b, 0, ncap, 0, b + ncap * sizeof(cJSON)};
    fast_ws(&f);
    cJSON *root = f.p < f.end && *f.p == '{' ? fast_value(&f, 0) : NULL;
    if (root) {
        fast_ws(&f);
        if (f.p != f.end)
            root = NULL;
    }
    *full = f.full;
    return root;
}

static cJSON *fast_tree(const char *body, size_t len, void **block) {
    *block = NULL;
    int full = 0;
    /* a body of a few kB: in this thread's scratch block, as many nodes as
     * fit beside its strings (each string's copy and NUL take no more bytes
     * than the string and its quotes took in the body) */
    if (len < sizeof fast_scratch / 2) {
        size_t ncap = (sizeof fast_scratch - len) / sizeof(cJSON);
        cJSON *root = fast_parse_in(body, len, (char *)(void *)fast_scratch, ncap, &full);
        if (root || !full)
            return root;
    }
    /* more nodes: counted, in a block of their own */
    size_t nodes = 1 + count_seps(body, len);
    if (nodes > FAST_NODES)
        return NULL;
    char *b = malloc(nodes * sizeof(cJSON) + len + nodes);
    if (!b)
        return NULL;
    cJSON *root = fast_parse_in(body, len, b, nodes, &full);
    if (!root) {
        free(b);
        return NULL;
    }
    *block = b;
    return root;
}

static int parse_body(sl_eval_request *req, const char *body, size_t len, int sweep, int fast,
                      sl_error *err) {
    memset(req, 0, sizeof *req);
    if (len > MAX_BODY)
        return sl_error_set(err, SL_ETOOBIG, "", "the request body is larger than %u bytes",
                            MAX_BODY);
    void *block = NULL;
    cJSON *tree = fast ? fast_tree(body, len, &block) : NULL;
    if (tree) {
        int rc = parse_tree(req, tree, sweep, err);
        free(block); /* the nodes are not cJSON's: one block */
        return rc;
    }
    const char *end = NULL;
    cJSON *root = cJSON_ParseWithLengthOpts(body, len, &end, 0);
    if (!root) {
        size_t at = end && end >= body ? (size_t)(end - body) : 0;
        return sl_error_set(err, SL_EINVAL, "", "malformed JSON near byte %zu", at);
    }
    int rc = parse_tree(req, root, sweep, err);
    cJSON_Delete(root);
    return rc;
}

int sl_evaljson_parse(sl_eval_request *req, const char *body, size_t len, int sweep,
                      sl_error *err) {
    return parse_body(req, body, len, sweep, 1, err);
}

int sl_evaljson_parse_cjson(sl_eval_request *req, const char *body, size_t len, int sweep,
                            sl_error *err) {
    return parse_body(req, body, len, sweep, 0, err);
}

/* ---- the answer as text ------------------------------------------------------
 * Written straight into one growing buffer, in the order and with the
 * number and string text cJSON_PrintUnformatted gave from the tree this
 * replaced (byte for byte; tests/http/test_read_path.py,
 * tests/server/test_eval_answers.c): no tree, no allocation per value, and
 * each number as cJSON 1.7 prints it (%1.15g, or %1.17g where 15 digits do
 * not give the double back) from one exact computation (sl_numfmt_cjson). */

typedef struct {
    char *buf;
    size_t len, cap;
    int oom;
    const char *non_finite; /* the key of the first number that is not finite */
} jw;

/* room for n more bytes and the NUL: 1, or 0 (out of memory, noted) */
static int w_grow(jw *w, size_t n) {
    size_t cap = w->cap ? w->cap * 2 : 2048;
    while (cap < w->len + n + 1)
        cap *= 2;
    char *b = realloc(w->buf, cap);
    if (!b) {
        w->oom = 1;
        return 0;
    }
    w->buf = b;
    w->cap = cap;
    return 1;
}

/* inline: most pieces are a few constant bytes */
static inline void w_put(jw *w, const char *s, size_t n) {
    if (w->oom || (w->len + n + 1 > w->cap && !w_grow(w, n)))
        return;
    memcpy(w->buf + w->len, s, n);
    w->len += n;
    w->buf[w->len] = '\0';
}

#define W_LIT(w, lit) w_put((w), "" lit, sizeof(lit) - 1)

/* a JSON string as cJSON prints it: " \\ \b \f \n \r \t short, other
 * control characters as \u00XX, the rest as is */
static void w_str(jw *w, const char *s) {
    static const char hex[] = "0123456789abcdef";
    W_LIT(w, "\"");
    const char *run = s;
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c >= 0x20 && c != '"' && c != '\\')
            continue;
        w_put(w, run, (size_t)(s - run));
        char e[6] = {'\\', (char)c, 0, 0, 0, 0};
        size_t n = 2;
        switch (c) {
        case '"':
        case '\\':
            break;
        case '\b':
            e[1] = 'b';
            break;
        case '\f':
            e[1] = 'f';
            break;
        case '\n':
            e[1] = 'n';
            break;
        case '\r':
            e[1] = 'r';
            break;
        case '\t':
            e[1] = 't';
            break;
        default:
            e[1] = 'u', e[2] = '0', e[3] = '0', e[4] = hex[c >> 4], e[5] = hex[c & 15];
            n = 6;
        }
        w_put(w, e, n);
        run = s + 1;
    }
    w_put(w, run, (size_t)(s - run));
    W_LIT(w, "\"");
}

/* a number as cJSON 1.7 prints one made by cJSON_CreateNumber; name is
 * what a non-finite one is reported as */
static void w_num(jw *w, const char *name, double d) {
    char b[SL_NUMFMT_BUF];
    if (!isfinite(d)) {
        if (!w->non_finite)
            w->non_finite = name;
        W_LIT(w, "null");
        return;
    }
    size_t n = sl_numfmt_cjson(b, d); /* cJSON's text, without printf (numfmt.c) */
    w_put(w, b, n);
}

/* ,"k": (the comma unless first) */
static void w_key(jw *w, int first, const char *k) {
    if (!first)
        W_LIT(w, ",");
    w_str(w, k);
    W_LIT(w, ":");
}

static void w_kv_num(jw *w, const char *k, double v) {
    w_key(w, 0, k);
    w_num(w, k, v);
}

static void w_kv_str(jw *w, const char *k, const char *v) {
    w_key(w, 0, k);
    w_str(w, v);
}

static void w_pair_object(jw *w, const char *k, double t, double n) {
    w_key(w, 0, k);
    W_LIT(w, "{\"t\":");
    w_num(w, "t", t);
    W_LIT(w, ",\"n\":");
    w_num(w, "n", n);
    W_LIT(w, "}");
}

/* The fields of one evaluate response (also one sweep row, and a sweep's
 * at_contact: first, no comma before them). */
static void w_indicators(jw *w, const sl_indicators *r, int first) {
    w_key(w, first, "T");
    w_num(w, "T", r->T);
    w_kv_num(w, "Tc", r->Tc);
    w_kv_num(w, "xi", r->xi);
    w_kv_num(w, "m_eff", r->m_eff);
    w_kv_num(w, "chi", r->chi);
    w_kv_num(w, "mu_c", r->mu_c);
    w_kv_num(w, "Tc_tilde", r->Tc_tilde);
    w_pair_object(w, "v_Q", r->v_Q[0], r->v_Q[1]);
    w_key(w, 0, "M_eff_v");
    for (int i = 0; i < 2; i++) {
        w_put(w, i ? ",[" : "[[", 2);
        w_num(w, "?", r->M_eff_v[i][0]); /* no key of its own (as cJSON's walk said) */
        W_LIT(w, ",");
        w_num(w, "?", r->M_eff_v[i][1]);
        W_LIT(w, "]");
    }
    W_LIT(w, "]");
    w_pair_object(w, "impulse", r->impulse[0], r->impulse[1]);
    w_kv_num(w, "T_plus", r->T_plus);
    w_kv_num(w, "l1", r->l1);
    w_kv_num(w, "beta_deg", r->beta * SL_DEG_PER_RAD);
}

int sl_evaljson_status(const sl_error *err, const char **code) {
    int status = sl_status_http(err->code);
    /* a code not in the table is a fault of the program */
    *code = status == 500 && err->code != SL_ENOMEM && err->code != SL_EIO
                ? "internal"
                : sl_status_name(err->code);
    return status;
}

char *sl_evaljson_error_body(const sl_error *err) {
    cJSON *root = cJSON_CreateObject(), *e = cJSON_AddObjectToObject(root, "error");
    const char *code;
    (void)sl_evaljson_status(err, &code);
    cJSON_AddStringToObject(e, "code", code);
    cJSON_AddStringToObject(e, "message", err->message);
    cJSON_AddStringToObject(e, "field", err->field);
    char *s = cJSON_PrintUnformatted(root);
    cJSON_Delete(root);
    return s;
}

char *sl_evaljson_pretty(const char *json) {
    cJSON *t = cJSON_Parse(json);
    char *s = t ? cJSON_Print(t) : NULL;
    cJSON_Delete(t);
    return s;
}

/* The plausibility gates of the state at one contact (strikelab/gates.h,
 * the pipeline's own): a contact point moving away from the ground is
 * refused (no impact can happen: 422 naming the gate); a point under the
 * ground or a negative normal impulse is answered with the numbers and a
 * warning naming it (docs/server.md, "/evaluate gates"). */
static int gate_warnings(const sl_eval_request *req, const sl_contact *con, const sl_indicators *r,
                         int refuse, jw *warnings, unsigned *failed, sl_error *err) {
    unsigned present = 0;
    for (int p = 0; p < SL_NPOINT; p++)
        if (isfinite(req->points[p][0]) && isfinite(req->points[p][1]) &&
            isfinite(req->velocities[p][0]) && isfinite(req->velocities[p][1]))
            present |= 1u << p;
    sl_gate_state_result g;
    int rc = sl_gate_state(&g, &req->model, req->foot, (const double(*)[2])req->points,
                           (const double(*)[2])req->velocities, present, con, r, 1, err);
    if (rc)
        return rc;
    *failed = g.failed;
    if (refuse && (g.failed & (1u << SL_GATE_MOVING_AWAY))) {
        char msg[SL_GATE_TEXT_LEN];
        /* the moving-away reason alone (the text lists it first) */
        snprintf(msg, sizeof msg, "%s", g.text);
        char *semi = strstr(msg, "; ");
        if (semi)
            *semi = 0;
        return sl_error_set(err, SL_EFORMAT, "velocities", "moving_away: %s", msg);
    }
    int nw = 0;
    for (int k = 0; warnings && k < SL_NGATE; k++) {
        if (!((g.failed >> k) & 1u))
            continue;
        if (nw++)
            W_LIT(warnings, ",");
        W_LIT(warnings, "{\"gate\":");
        w_str(warnings, sl_gate_name(k));
        /* the reason of this gate: the part of the text that names it */
        char msg[SL_GATE_TEXT_LEN];
        snprintf(msg, sizeof msg, "%s", g.text);
        const char *key = k == SL_GATE_BELOW_GROUND  ? "below the contact point"
                          : k == SL_GATE_MOVING_AWAY ? "no impact can happen"
                                                     : "pull the foot";
        char *part = msg, *next;
        while (part) {
            next = strstr(part, "; ");
            if (next)
                *next = 0;
            if (strstr(part, key))
                break;
            part = next ? next + 2 : NULL;
        }
        w_kv_str(warnings, "message", part ? part : g.text);
        W_LIT(warnings, "}");
    }
    return SL_OK;
}

/* sl_prepare_points with the model's tree (sl_tree_build: its coordinates
 * and the inertia along it) kept per thread for the last model, variant and
 * root: requests that differ only in their state (the usual case) build it
 * once. The model was validated by parse_tree; the tree is a function of
 * (model, variant, root) alone, compared byte for byte (padding that
 * differs is a miss, never a wrong hit). */
typedef struct {
    int valid, root;
    sl_model model;
    sl_variant variant;
    sl_tree tree;
} tree_cache;
static _Thread_local tree_cache kept_tree;

static int prepare(sl_strike_prep *p, const sl_eval_request *req, sl_error *err) {
    const sl_model *m = &req->model;
    if (req->foot != SL_FOOT_LEFT && req->foot != SL_FOOT_RIGHT)
        return sl_prepare_points(p, m, &req->variant, req->foot, (const double(*)[2])req->points,
                                 (const double(*)[2])req->velocities, err);
    int hf = m->foot_segment[req->foot], root = m->proximal[hf], rc;
    tree_cache *c = &kept_tree;
    if (!c->valid || c->root != root || memcmp(&c->model, m, sizeof *m) != 0 ||
        memcmp(&c->variant, &req->variant, sizeof req->variant) != 0) {
        c->valid = 0;
        if ((rc = sl_tree_build(&c->tree, m, &req->variant, root, err)))
            return rc;
        memcpy(&c->model, m, sizeof *m);
        memcpy(&c->variant, &req->variant, sizeof req->variant);
        c->root = root;
        c->valid = 1;
    }
    sl_state s;
    if ((rc = sl_kin_state_from_points(&s, &c->tree, m, (const double(*)[2])req->points,
                                       (const double(*)[2])req->velocities, err)))
        return rc;
    return sl_ind_prepare(p, &c->tree, m, &s, hf, err);
}

static int answer(const sl_eval_request *req, int sweep, jw *out, sl_error *err) {
    sl_strike_prep p;
    int rc = prepare(&p, req, err);
    if (rc)
        return rc;
    W_LIT(out, "{\"model\":");
    w_str(out, req->variant.name);
    w_kv_str(out, "contact_foot", req->foot == SL_FOOT_RIGHT ? "right" : "left");
    w_kv_num(out, "dof", p.ndof);
    w_kv_num(out, "body_mass", req->model.body_mass);
    if (!sweep || req->has_strike_index || req->contact.l1 > 0.0) {
        sl_indicators r;
        if ((rc = sl_ind_at_contact(&r, &p, &req->contact, 1, err)))
            return rc;
        unsigned failed = 0;
        w_key(out, 0, "warnings");
        W_LIT(out, "[");
        if ((rc = gate_warnings(req, &req->contact, &r, !sweep, out, &failed, err)))
            return rc;
        W_LIT(out, "]");
        if (req->has_strike_index) {
            w_kv_num(out, "strike_index", req->strike_index);
            w_kv_str(out, "pattern", sl_sole_pattern(req->strike_index));
        }
        if (!sweep) {
            w_indicators(out, &r, 0);
            W_LIT(out, "}");
            return SL_OK;
        }
        w_key(out, 0, "at_contact");
        W_LIT(out, "{");
        w_indicators(out, &r, 1);
        W_LIT(out, "}");
    }
    w_kv_num(out, "T", p.T);
    w_key(out, 0, "si");
    W_LIT(out, "{\"from\":");
    w_num(out, "from", req->si_from);
    w_kv_num(out, "to", req->si_to);
    w_kv_num(out, "step", req->si_step);
    W_LIT(out, "}");
    w_key(out, 0, "rows");
    W_LIT(out, "[");
    int n = (int)floor((req->si_to - req->si_from) / req->si_step + 1e-9) + 1;
    double *x = malloc(sizeof *x * (size_t)n);
    sl_indicators *r = malloc(sizeof *r * (size_t)n);
    if (!x || !r) {
        free(x);
        free(r);
        return sl_error_set(err, SL_ENOMEM, "", "out of memory");
    }
    for (int k = 0; k < n; k++)
        x[k] = fmin(req->si_to, req->si_from + k * req->si_step);
    rc = sl_sweep_run(r, &p, &req->model.sole[req->foot], x, n, err);
    /* each row's failed gates (codes; never a refusal: the rows where no
     * impact can happen are marked so) */
    for (int k = 0; !rc && k < n; k++) {
        if (k)
            W_LIT(out, ",");
        W_LIT(out, "{\"si\":");
        w_num(out, "si", x[k]);
        w_kv_str(out, "pattern", sl_sole_pattern(x[k]));
        w_indicators(out, &r[k], 0);
        sl_contact con;
        unsigned failed = 0;
        if (!(rc = sl_sole_contact(&con, &req->model.sole[req->foot], x[k], err)))
            rc = gate_warnings(req, &con, &r[k], 0, NULL, &failed, err);
        w_key(out, 0, "gates");
        W_LIT(out, "[");
        int ng = 0;
        for (int g = 0; g < SL_NGATE; g++)
            if ((failed >> g) & 1u) {
                if (ng++)
                    W_LIT(out, ",");
                w_str(out, sl_gate_name(g));
            }
        W_LIT(out, "]}");
    }
    W_LIT(out, "]}");
    free(x);
    free(r);
    return rc;
}

int sl_evaljson_handle(const char *body, size_t len, int sweep, char **out_json) {
    sl_error err;
    sl_error_clear(&err);
    sl_eval_request *req = malloc(sizeof *req);
    if (!req) {
        sl_error_set(&err, SL_ENOMEM, "", "out of memory");
        *out_json = sl_evaljson_error_body(&err);
        return 500;
    }
    int rc = sl_evaljson_parse(req, body, len, sweep, &err);
    jw out = {0};
    if (!rc) {
        rc = answer(req, sweep, &out, &err);
        if (!rc && out.oom)
            rc = sl_error_set(&err, SL_ENOMEM, "", "out of memory");
        if (!rc && out.non_finite)
            rc = sl_error_set(&err, SL_EFORMAT, "points",
                              "the state gives no finite %s: check points, velocities and "
                              "anthropometrics",
                              out.non_finite);
    }
    free(req);
    if (rc) {
        free(out.buf);
        *out_json = sl_evaljson_error_body(&err);
        const char *code;
        return sl_evaljson_status(&err, &code);
    }
    *out_json = out.buf;
    return *out_json ? 200 : 500;
}
