/* http_analyses.c: analyses over any filtered set of stored strikes, run on
 * the analysis workers: SI sweeps per group (core: sl_variant_builtin,
 * sl_prepare_points, sl_sweep_run),
 * model comparisons, group statistics with t-tests, one-way ANOVA and
 * Kruskal-Wallis on strikes or on per-subject means, and correlations
 * (core: stats.h) of the stored indicators. ?format=csv gives CSV.
 *
 * Only complete strikes enter an analysis unless the filter says
 * include_incomplete: status ok (any other status, "implausible" included,
 * is left out), a known foot and a pattern (measured or labelled), and for
 * the statistics that depend on the strike index (the indicators, the SI,
 * groups by pattern) an SI that was measured, not stated; the others are
 * counted in left_out.incomplete and per reason in left_out.reasons. An
 * implausible strike (failed a plausibility gate, strikelab/gates.h) that a
 * user accepted counts as ok; for the velocity-dependent quantities (T, Tc,
 * xi, mu_c, Tc_tilde, and every SI sweep) a strike whose pre-impact velocity
 * the data do not resolve is left out as "velocity_unresolved" (issue 17).
 *
 * Numbers: every measured value is written by sl_numfmt (numfmt.h, 12
 * significant digits), in the JSON (sl_http_number) and in the CSV (the same
 * text), like the strike rows and the analysis document; counts are integers. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "anthro.h"
#include "http.h"
#include "numfmt.h"
#include "strikelab/lists.h"
#include "strikelab/pipeline.h"
#include "strikelab/stats.h"

#define MAX_STRIKES 20000
#define MAX_SI 201
#define MAX_GROUPS 64

static const char *const variants[SL_DB_NVARIANT + 1] = {SL_LIST_VARIANT(SL_LIST_AT) NULL};

/* ---- one value of a stored strike ------------------------------------------- */

/* the quantities and what each depends on: strikelab/lists.h */
#define QUANTITY_NAME(name, uses_si, uses_velocity, force) name,
#define QUANTITY_SI(name, uses_si, uses_velocity, force) uses_si,
#define QUANTITY_VEL(name, uses_si, uses_velocity, force) uses_velocity,
static const char *const quantities[] = {SL_LIST_QUANTITY(QUANTITY_NAME) NULL};
static const char quantity_uses_si[] = {SL_LIST_QUANTITY(QUANTITY_SI)};
static const char quantity_uses_velocity[] = {SL_LIST_QUANTITY(QUANTITY_VEL)};

static double quantity(const sl_db_strike *s, int variant, int q) {
    const sl_db_indicators *d = &s->ind[variant];
    if (q >= 0 && q <= 6) { /* the model's indicators, in the list's order */
        const double v[] = {d->T, d->Tc, d->xi, d->m_eff, d->chi, d->mu_c, d->Tc_tilde};
        return d->ok ? v[q] : NAN;
    }
    if (q == 7)
        return s->si;
    if (q == 11) /* stance time: from the kinematics too, not only a plate */
        return s->stance_time;
    const double f[] = {s->F_imp, s->loading_rate, s->avg_loading_rate, NAN, s->active_peak};
    return q >= 8 && q <= 12 && s->has_force ? f[q - 8] : NAN;
}

/* The index of name in a NULL-ended list of names, -1 if not there. */
static int name_index(const char *const *names, const char *name) {
    for (int k = 0; names[k]; k++)
        if (!strcmp(names[k], name))
            return k;
    return -1;
}

/* ---- the common request: filter, group_by, model --------------------------------- */

typedef struct {
    cJSON *root;
    sl_db_strike_filter filter;
    sl_http_json_lookup lookup;
    int group_by; /* 0 none 1 pattern 2 subject 3 condition 4 foot 5 trial 6 footwear 7 tag */
    int variant;
    int csv;
    int include_incomplete;
    int upper_body; /* filter.upper_body: 0 any (default), 1 measured, 2 estimated */
} common;

static const char *const upper_body_names[] = {"any", "measured", "estimated", NULL};

/* Whether a quantity is one of the model's indicators (T .. Tc_tilde), whose
 * upper body may be estimated; the SI and the force indices have none. */
static int model_dependent(int q) {
    return q >= 0 && q <= 6;
}

/* filter.upper_body: whether variant v of the strike passes (a variant whose
 * upper body is estimated from the posture prior, docs/model.md). */
static int upper_body_pass(const common *c, const sl_db_strike *s, int v) {
    int est = s->ind[v].upper_body_estimated != 0;
    return c->upper_body == 0 || (c->upper_body == 1 && !est) || (c->upper_body == 2 && est);
}

static const char *const group_names[] = {"none",  "pattern",  "subject", "condition", "foot",
                                          "trial", "footwear", "tag",     NULL};

/* Why a strike's SI is not a measurement ("si_stated", "si_none"), or NULL
 * when it is one (the plate's centre of pressure, the foot strike angle).
 * The stated sources: the user's SI and the user's pattern. */
static const char *si_unmeasured(int source) {
    switch (source) {
    case SL_SI_NONE:
        return "si_none";
    case SL_SI_STATED: /* the user's SI or pattern */
        return "si_stated";
    default:
        return NULL;
    }
}

/* Whether a quantity depends on the strike index: the model's indicators
 * (computed at the strike's contact point) and the SI itself; T (the
 * system's kinetic energy) and the force indices do not. */
static int si_dependent(int q) {
    return q >= 0 && q < (int)sizeof quantity_uses_si && quantity_uses_si[q];
}

/* Whether a quantity depends on the pre-impact velocities (T, Tc, xi,
 * mu_c, Tc_tilde; not m_eff, chi, the SI or the force indices). */
static int velocity_dependent(int q) {
    return q >= 0 && q < (int)sizeof quantity_uses_velocity && quantity_uses_velocity[q];
}

/* Why a strike is not fit for the figures and tests (a short name: its
 * status when not ok, "foot_unknown", "no_pattern", "si_stated",
 * "si_none"), or NULL when it is: analysed without a problem, its foot
 * known, a pattern measured or labelled, and with uses_si (the statistic
 * depends on the SI) an SI measured, not stated. A pattern the lab labelled
 * is the lab's grouping, so a group by pattern uses the SI only without a
 * label. */
static const char *unfit(const sl_db_strike *s, int uses_si, int uses_velocity) {
    if (s->status != SL_STRIKE_OK && !(s->status == SL_STRIKE_IMPLAUSIBLE && s->accepted))
        return sl_strike_status_name(s->status);
    if (uses_velocity && s->velocity_resolved == 0)
        return "velocity_unresolved";
    if (s->foot != 0 && s->foot != 1)
        return "foot_unknown";
    if (uses_si && si_unmeasured(s->si_source))
        return si_unmeasured(s->si_source);
    if (!s->effective_pattern || !s->effective_pattern[0])
        return "no_pattern";
    return NULL;
}

/* Strikes counted per reason: left out, or (include_incomplete) kept
 * though flagged. */
#define MAX_REASONS 24
typedef struct {
    struct {
        char name[24];
        int n;
    } r[MAX_REASONS];
    int nr, total;
    int upper_body; /* left out by filter.upper_body (not flagged: not in total) */
} reasons;

static void reasons_add(reasons *rs, const char *name) {
    rs->total++;
    for (int i = 0; i < rs->nr; i++)
        if (!strcmp(rs->r[i].name, name)) {
            rs->r[i].n++;
            return;
        }
    if (rs->nr == MAX_REASONS) { /* more names than slots: the last one counts the rest */
        snprintf(rs->r[MAX_REASONS - 1].name, sizeof rs->r[0].name, "other");
        rs->r[MAX_REASONS - 1].n++;
        return;
    }
    snprintf(rs->r[rs->nr].name, sizeof rs->r[0].name, "%s", name);
    rs->r[rs->nr++].n = 1;
}

/* A measured number of the answer: sl_numfmt's 12 significant digits, null
 * when not finite (the one number format of every analysis document). */
static void add_num(cJSON *o, const char *k, double v) {
    cJSON_AddItemToObject(o, k, sl_http_number(v));
}

/* n numbers as a JSON array, each as add_num writes it */
static cJSON *num_array(const double *v, int n) {
    cJSON *a = cJSON_CreateArray();
    for (int i = 0; a && i < n; i++)
        cJSON_AddItemToArray(a, sl_http_number(v[i]));
    return a;
}

static cJSON *reasons_json(const reasons *rs) {
    cJSON *o = cJSON_CreateObject();
    for (int i = 0; i < rs->nr; i++)
        cJSON_AddNumberToObject(o, rs->r[i].name, rs->r[i].n);
    return o;
}

/* A strike for an analysis of uses_si: 1 to use it, 0 to leave it out
 * (counted in out); flagged strikes kept by include_incomplete are counted
 * in kept. */
static int take_strike(const common *c, const sl_db_strike *s, int uses_si, int uses_velocity,
                       reasons *out, reasons *kept) {
    const char *why = unfit(s, uses_si || (c->group_by == 1 && !s->label), uses_velocity);
    if (!why)
        return 1;
    reasons_add(c->include_incomplete ? kept : out, why);
    return c->include_incomplete;
}

static int parse_common(sl_http_req *req, common *c, const char *const *keys, int default_group,
                        sl_error *err) {
    memset(c, 0, sizeof *c);
    const char *fmt = sl_http_query(req, "format");
    if (fmt && strcmp(fmt, "csv") && strcmp(fmt, "json"))
        return sl_error_set(err, SL_EINVAL, "format", "format must be json or csv");
    c->csv = fmt && !strcmp(fmt, "csv");
    if (req->len) {
        if (sl_http_json_parse(&c->root, req->body, req->len, err) != SL_OK)
            return SL_EINVAL;
    } else {
        c->root = cJSON_CreateObject();
    }
    if (sl_http_only_keys(c->root, keys, err) != SL_OK)
        return SL_EINVAL;
    const cJSON *f = cJSON_GetObjectItemCaseSensitive(c->root, "filter");
    if (f && !cJSON_IsObject(f))
        return sl_error_set(err, SL_EINVAL, "filter", "filter must be an object");
    static const char *const fkeys[] = {
        "subject_id", "trial_id", "pattern",  "condition",          "foot",       "tag",
        "from",       "to",       "excluded", "include_incomplete", "upper_body", NULL};
    /* the filter's own fields; the strike filter's are read by sl_http_parse_filter */
    const char *ub = NULL;
    if (f && (sl_http_only_keys(f, fkeys, err) != SL_OK ||
              sl_http_get_bool(f, "include_incomplete", &c->include_incomplete, err) != SL_OK ||
              sl_http_get_string(f, "upper_body", &ub, 16, 0, err) != SL_OK)) {
        char field[SL_ERROR_FIELD_LEN]; /* the field's path from the body */
        snprintf(field, sizeof field, "filter.%.80s", err->field);
        snprintf(err->field, sizeof err->field, "%s", field);
        return SL_EINVAL;
    }
    c->lookup.obj = f;
    if (ub) {
        int k = name_index(upper_body_names, ub);
        if (k < 0)
            return sl_error_set(err, SL_EINVAL, "filter.upper_body",
                                "filter.upper_body must be any (the default: estimated upper "
                                "bodies included and counted), measured or estimated");
        c->upper_body = k;
    }
    if (sl_http_parse_filter(&c->filter, sl_http_lookup_json, &c->lookup, err) != SL_OK)
        return SL_EINVAL;
    c->filter.sort = "id";
    c->filter.limit = MAX_STRIKES;
    const char *g = NULL, *m = NULL;
    if (sl_http_get_string(c->root, "group_by", &g, 16, 0, err) ||
        sl_http_get_string(c->root, "model", &m, 16, 0, err))
        return SL_EINVAL;
    c->group_by = default_group;
    if (g) {
        int k = name_index(group_names, g);
        if (k < 0)
            return sl_error_set(
                err, SL_EINVAL, "group_by",
                "group_by must be none, pattern, subject, condition, foot, trial, footwear or "
                "tag");
        c->group_by = k;
    }
    c->variant = 0;
    if (m) {
        int k = name_index(variants, m);
        if (k < 0)
            return sl_error_set(err, SL_EINVAL, "model",
                                "model must be one of:" SL_LIST_VARIANT(SL_LIST_WORD));
        c->variant = k;
    }
    return SL_OK;
}

static void group_key(char key[72], const sl_db_strike *s, int group_by) {
    switch (group_by) {
    case 1:
        snprintf(key, 72, "%s", s->effective_pattern[0] ? s->effective_pattern : "none");
        break;
    case 2:
        snprintf(key, 72, "%s", s->subject_code);
        break;
    case 3:
        snprintf(key, 72, "%s", s->condition);
        break;
    case 4:
        snprintf(key, 72, "%s", s->foot == 0 ? "left" : s->foot == 1 ? "right" : "unknown");
        break;
    case 5:
        snprintf(key, 72, "trial %lld", (long long)s->trial_id);
        break;
    case 6:
        snprintf(key, 72, "%.71s", s->footwear && s->footwear[0] ? s->footwear : "(none)");
        break;
    case 7: /* the trial's whole set of tags, so that groups do not overlap */
        snprintf(key, 72, "%.71s", s->tags && s->tags[0] ? s->tags : "(no tags)");
        break;
    default:
        snprintf(key, 72, "all");
        break;
    }
}

/* ---- collected values per group ------------------------------------------------- */

typedef struct {
    char key[72];
    size_t n, cap;
    double *x, *y;
    int64_t *sid; /* the subject of each value */
    size_t n_est; /* values of a variant with its upper body estimated */
} group;

typedef struct {
    const common *c;
    int qx, qy; /* quantities collected (qy < 0: x only) */
    int variant;
    group g[MAX_GROUPS];
    int ng;
    int oom, too_many;
    reasons out, kept; /* strikes left out as flagged; flagged but included */
    int missing;       /* strikes left out without the quantity */
} collect;

static group *group_for(collect *col, const char *key) {
    for (int i = 0; i < col->ng; i++)
        if (!strcmp(col->g[i].key, key))
            return &col->g[i];
    if (col->ng == MAX_GROUPS) {
        col->too_many = 1;
        return NULL;
    }
    group *g = &col->g[col->ng++];
    memset(g, 0, sizeof *g);
    snprintf(g->key, sizeof g->key, "%s", key);
    return g;
}

static int push(group *g, double x, double y, int64_t sid) {
    if (g->n == g->cap) {
        size_t cap = g->cap ? 2 * g->cap : 64;
        double *nx = realloc(g->x, cap * sizeof *nx);
        if (!nx)
            return -1;
        g->x = nx;
        double *ny = realloc(g->y, cap * sizeof *ny);
        if (!ny)
            return -1;
        g->y = ny;
        int64_t *ns = realloc(g->sid, cap * sizeof *ns);
        if (!ns)
            return -1;
        g->sid = ns;
        g->cap = cap;
    }
    g->x[g->n] = x;
    g->y[g->n] = y;
    g->sid[g->n] = sid;
    g->n++;
    return 0;
}

static int collect_row(void *ctx, const sl_db_strike *s) {
    collect *col = ctx;
    if (!take_strike(col->c, s, si_dependent(col->qx) || (col->qy >= 0 && si_dependent(col->qy)),
                     velocity_dependent(col->qx) || (col->qy >= 0 && velocity_dependent(col->qy)),
                     &col->out, &col->kept))
        return 0;
    int by_model = model_dependent(col->qx) || (col->qy >= 0 && model_dependent(col->qy));
    if (by_model && !upper_body_pass(col->c, s, col->variant)) {
        col->out.upper_body++;
        return 0;
    }
    double x = quantity(s, col->variant, col->qx);
    double y = col->qy >= 0 ? quantity(s, col->variant, col->qy) : 0.0;
    if (!isfinite(x) || !isfinite(y)) {
        col->missing++; /* strikes without the quantity are left out (counted) */
        return 0;
    }
    char key[72];
    group_key(key, s, col->c->group_by);
    group *g = group_for(col, key);
    if (!g)
        return 0;
    if (push(g, x, y, s->subject_id) != 0) {
        col->oom = 1;
        return SL_ENOMEM;
    }
    if (by_model && s->ind[col->variant].upper_body_estimated)
        g->n_est++;
    return 0;
}

static void collect_free(collect *col) {
    for (int i = 0; i < col->ng; i++) {
        free(col->g[i].x);
        free(col->g[i].y);
        free(col->g[i].sid);
    }
}

/* The filtered strikes' values of quantity qx (and qy >= 0) by variant,
 * per group of c->group_by, into col; on failure col is freed and err says why. */
static int collect_run(sl_http_req *req, const common *c, int qx, int qy, int variant, collect *col,
                       sl_error *err) {
    memset(col, 0, sizeof *col);
    col->c = c;
    col->qx = qx;
    col->qy = qy;
    col->variant = variant;
    int ret = sl_db_strike_list(sl_http_db(req), &c->filter, NULL, collect_row, col, err);
    if (col->oom)
        ret = sl_error_set(err, SL_ENOMEM, "", "out of memory");
    if (ret != SL_OK)
        collect_free(col);
    return ret;
}

/* left_out: {incomplete: flagged strikes left out, missing: strikes
 * without the quantity, reasons: {name: count}, included: {name: count} of
 * the flagged strikes kept by include_incomplete} */
static void left_out_add(cJSON *o, const reasons *out, const reasons *kept, int missing) {
    cJSON *l = cJSON_AddObjectToObject(o, "left_out");
    cJSON_AddNumberToObject(l, "incomplete", out->total);
    cJSON_AddNumberToObject(l, "missing", missing);
    cJSON_AddItemToObject(l, "reasons", reasons_json(out));
    cJSON_AddItemToObject(l, "included", reasons_json(kept));
    cJSON_AddNumberToObject(l, "upper_body", out->upper_body);
}

static void left_out_json(cJSON *o, const collect *col) {
    left_out_add(o, &col->out, &col->kept, col->missing);
}

/* {n, mean, sd, min, q1, median, q3, max} of x[0..n-1] (null: none, sd
 * of one value); the same seven numbers in v[] (NaN: none) for the CSV */
#define NSUMMARY 7
static const char *const summary_keys[NSUMMARY] = {"mean",   "sd", "min", "q1",
                                                   "median", "q3", "max"};

static cJSON *summary_json(const double *x, size_t n, double v[NSUMMARY]) {
    cJSON *o = cJSON_CreateObject();
    cJSON_AddNumberToObject(o, "n", (double)n);
    sl_stats_summary s;
    double *scratch = n ? malloc(n * sizeof *scratch) : NULL;
    double none[NSUMMARY], *out = v ? v : none;
    for (int i = 0; i < NSUMMARY; i++)
        out[i] = NAN;
    if (n && scratch && sl_stats_summarize(&s, x, n, scratch, NULL) == SL_OK) {
        const double got[NSUMMARY] = {s.mean, s.sd, s.min, s.q1, s.median, s.q3, s.max};
        memcpy(out, got, sizeof got);
    }
    for (int i = 0; i < NSUMMARY; i++)
        add_num(o, summary_keys[i], out[i]);
    free(scratch);
    return o;
}

static int finish(sl_http_req *req, common *c, cJSON *json, char *csv, size_t csv_len) {
    cJSON_Delete(c->root);
    if (c->csv) {
        cJSON_Delete(json);
        return sl_http_take(req, 200, "text/csv; charset=utf-8", csv, csv_len);
    }
    free(csv);
    return sl_http_json(req, 200, json);
}

static int fail(sl_http_req *req, common *c, const sl_error *err) {
    cJSON_Delete(c->root);
    return sl_http_fail(req, err);
}

/* A growing CSV text. */
typedef struct {
    char *s;
    size_t len, cap;
} text;

static void tput(text *t, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

#include <stdarg.h>
static void tput(text *t, const char *fmt, ...) {
    for (;;) {
        size_t room = t->cap - t->len;
        va_list ap;
        va_start(ap, fmt);
        int n = t->s ? vsnprintf(t->s + t->len, room, fmt, ap) : -2;
        va_end(ap);
        if (n >= 0 && (size_t)n < room) {
            t->len += (size_t)n;
            return;
        }
        size_t cap = t->cap ? 2 * t->cap : 4096;
        while (n >= 0 && cap < t->len + (size_t)n + 1)
            cap *= 2;
        char *ns = realloc(t->s, cap);
        if (!ns)
            return;
        t->s = ns;
        t->cap = cap;
    }
}

/* CSV cells: group keys come from stored text; quote them and neutralise
 * formula prefixes. */
static void tput_cell(text *t, const char *s) {
    tput(t, "\"%s", (*s == '=' || *s == '+' || *s == '-' || *s == '@') ? "'" : "");
    for (; *s; s++)
        tput(t, *s == '"' ? "\"\"" : "%c", *s);
    tput(t, "\"");
}

/* A CSV number cell: the JSON's text (sl_numfmt), empty for null. */
static void tnum(text *t, double v) {
    char b[SL_NUMFMT_BUF];
    if (isfinite(v)) {
        sl_numfmt(b, v);
        tput(t, "%s", b);
    }
}

static cJSON *ttest_json(const sl_stats_ttest *t) {
    cJSON *o = cJSON_CreateObject();
    add_num(o, "t", t->t);
    add_num(o, "df", t->df);
    add_num(o, "p", t->p);
    add_num(o, "mean_diff", t->mean_diff);
    return o;
}

/* ---- model comparison -------------------------------------------------------------- */

/* One quantity by every variant, per strike (NaN: that variant has none),
 * for comparisons of two variants on the same strikes. */
typedef struct {
    const common *c;
    int q;
    size_t n, cap;
    double (*v)[SL_DB_NVARIANT];
    reasons out, kept;
} pairs_collect;

static int pairs_row(void *ctx, const sl_db_strike *s) {
    pairs_collect *pc = ctx;
    if (!take_strike(pc->c, s, si_dependent(pc->q), velocity_dependent(pc->q), &pc->out,
                     &pc->kept))
        return 0;
    if (pc->n == pc->cap) {
        size_t cap = pc->cap ? 2 * pc->cap : 64;
        double(*nv)[SL_DB_NVARIANT] = realloc(pc->v, cap * sizeof *nv);
        if (!nv)
            return SL_ENOMEM;
        pc->v = nv;
        pc->cap = cap;
    }
    for (int v = 0; v < SL_DB_NVARIANT; v++)
        pc->v[pc->n][v] = upper_body_pass(pc->c, s, v) ? quantity(s, v, pc->q) : NAN;
    pc->n++;
    return 0;
}

/* comparisons[]: each wanted variant m against the reference r on the
 * strikes where both have the quantity: n pairs, both means, the mean and
 * SD of m - r and the paired t-test (sl_stats_ttest_paired). */
static int add_comparisons(sl_http_req *req, common *c, cJSON *o, const int *want, int ref_asked,
                           sl_error *err) {
    static const int q[] = {1, 2, 4, 3}; /* Tc xi chi m_eff */
    static const char *const qn[] = {"Tc", "xi", "chi", "m_eff"};
    pairs_collect pc[4];
    memset(pc, 0, sizeof pc);
    int ret = SL_OK;
    for (int k = 0; k < 4 && ret == SL_OK; k++) {
        pc[k].c = c;
        pc[k].q = q[k];
        ret = sl_db_strike_list(sl_http_db(req), &c->filter, NULL, pairs_row, &pc[k], err);
        if (ret == SL_ENOMEM)
            sl_error_set(err, SL_ENOMEM, "", "out of memory");
    }
    /* the reference: the one asked for, else full, else the first variant
     * with a value of Tc */
    int ref = ref_asked;
    if (ref < 0 && ret == SL_OK) {
        for (int v = 0; v < SL_DB_NVARIANT && ref < 0; v++)
            for (size_t i = 0; i < pc[0].n; i++)
                if (isfinite(pc[0].v[i][v])) {
                    ref = v;
                    break;
                }
        if (ref < 0)
            ref = 0;
    }
    double *a = NULL, *b = NULL, *d = NULL;
    size_t nmax = 0;
    for (int k = 0; k < 4; k++)
        nmax = pc[k].n > nmax ? pc[k].n : nmax;
    if (ret == SL_OK && nmax) {
        a = malloc(nmax * sizeof *a);
        b = malloc(nmax * sizeof *b);
        d = malloc(nmax * sizeof *d);
        if (!a || !b || !d)
            ret = sl_error_set(err, SL_ENOMEM, "", "out of memory");
    }
    if (ret == SL_OK) {
        cJSON_AddStringToObject(o, "reference", variants[ref]);
        left_out_add(o, &pc[0].out, &pc[0].kept, 0);
        cJSON *arr = cJSON_AddArrayToObject(o, "comparisons");
        for (int v = 0; v < SL_DB_NVARIANT; v++) {
            if (!want[v] || v == ref)
                continue;
            for (int k = 0; k < 4; k++) {
                size_t n = 0;
                for (size_t i = 0; i < pc[k].n; i++)
                    if (isfinite(pc[k].v[i][v]) && isfinite(pc[k].v[i][ref])) {
                        a[n] = pc[k].v[i][v];
                        b[n] = pc[k].v[i][ref];
                        d[n] = a[n] - b[n];
                        n++;
                    }
                cJSON *x = cJSON_CreateObject();
                cJSON_AddStringToObject(x, "model", variants[v]);
                cJSON_AddStringToObject(x, "reference", variants[ref]);
                cJSON_AddStringToObject(x, "quantity", qn[k]);
                cJSON_AddNumberToObject(x, "n", (double)n);
                cJSON_AddItemToObject(x, "model_summary", summary_json(a, n, NULL));
                cJSON_AddItemToObject(x, "reference_summary", summary_json(b, n, NULL));
                cJSON_AddItemToObject(x, "difference", summary_json(d, n, NULL));
                sl_stats_ttest t;
                sl_error e;
                sl_error_clear(&e);
                if (sl_stats_ttest_paired(&t, a, b, n, &e) == SL_OK) {
                    cJSON_AddItemToObject(x, "paired", ttest_json(&t));
                    cJSON_AddStringToObject(x, "note", "");
                } else {
                    cJSON_AddNullToObject(x, "paired");
                    cJSON_AddStringToObject(
                        x, "note", n ? e.message : "no strike has this quantity by both models");
                }
                cJSON_AddItemToArray(arr, x);
            }
        }
    }
    free(a);
    free(b);
    free(d);
    for (int k = 0; k < 4; k++)
        free(pc[k].v);
    return ret;
}

int sl_http_analysis_models(sl_http_req *req) {
    static const char *const keys[] = {"filter", "models", "reference", NULL};
    common c;
    sl_error err;
    if (parse_common(req, &c, keys, 0, &err) != SL_OK)
        return fail(req, &c, &err);
    const char *rs = NULL;
    int ref = -1;
    if (sl_http_get_string(c.root, "reference", &rs, 16, 0, &err))
        return fail(req, &c, &err);
    if (rs && (ref = name_index(variants, rs)) < 0)
        return sl_error_set(&err, SL_EINVAL, "reference",
                            "reference must be one of:" SL_LIST_VARIANT(SL_LIST_WORD)),
               fail(req, &c, &err);
    int want[SL_DB_NVARIANT] = {1, 1, 1, 1, 1};
    const cJSON *ms = cJSON_GetObjectItemCaseSensitive(c.root, "models");
    if (ms) {
        if (!cJSON_IsArray(ms) || cJSON_GetArraySize(ms) < 1)
            return sl_error_set(&err, SL_EINVAL, "models", "models must be a non-empty array"),
                   fail(req, &c, &err);
        memset(want, 0, sizeof want);
        const cJSON *m;
        cJSON_ArrayForEach(m, ms) {
            int k = cJSON_IsString(m) ? name_index(variants, m->valuestring) : -1;
            if (k < 0)
                return sl_error_set(&err, SL_EINVAL, "models",
                                    "models are" SL_LIST_VARIANT(SL_LIST_WORD)),
                       fail(req, &c, &err);
            want[k] = 1;
        }
    }
    static const int q[] = {1, 2, 4, 3}; /* Tc xi chi m_eff */
    static const char *const qn[] = {"Tc", "xi", "chi", "m_eff"};
    cJSON *o = cJSON_CreateObject();
    cJSON *arr = cJSON_AddArrayToObject(o, "models");
    text csv = {0};
    tput(&csv, "model,quantity,n,mean,sd,median\n");
    size_t nmax = 0;
    for (int v = 0; v < SL_DB_NVARIANT; v++) {
        if (!want[v])
            continue;
        cJSON *mo = cJSON_CreateObject();
        cJSON_AddStringToObject(mo, "model", variants[v]);
        for (int k = 0; k < 4; k++) {
            collect col;
            common flat = c;
            flat.group_by = 0;
            if (collect_run(req, &flat, q[k], -1, v, &col, &err) != SL_OK) {
                cJSON_Delete(o);
                cJSON_Delete(mo);
                free(csv.s);
                return fail(req, &c, &err);
            }
            size_t n = col.ng ? col.g[0].n : 0;
            const double *x = col.ng ? col.g[0].x : NULL;
            double sv[NSUMMARY];
            cJSON *s = summary_json(x, n, sv);
            if (n > nmax)
                nmax = n;
            /* the JSON's numbers (12 significant digits), null an empty cell */
            tput(&csv, "%s,%s,%zu", variants[v], qn[k], n);
            static const int cell[3] = {0, 1, 4}; /* mean, sd, median */
            for (int ci = 0; ci < 3; ci++) {
                tput(&csv, ",");
                tnum(&csv, sv[cell[ci]]);
            }
            tput(&csv, "\n");
            cJSON_AddItemToObject(mo, qn[k], s);
            collect_free(&col);
        }
        cJSON_AddItemToArray(arr, mo);
    }
    cJSON_AddNumberToObject(o, "n", (double)nmax);
    /* the summaries above are each over the strikes that model has values
     * for; the comparisons are paired (the same strikes) */
    cJSON_AddStringToObject(o, "summaries", "each model over its own strikes (not paired)");
    if (add_comparisons(req, &c, o, want, ref, &err) != SL_OK) {
        cJSON_Delete(o);
        free(csv.s);
        return fail(req, &c, &err);
    }
    return finish(req, &c, o, csv.s, csv.len);
}

/* ---- group statistics -------------------------------------------------------------- */

/* One group's values in the unit of a test: its strikes, or one mean per
 * subject (the subjects in ascending id order). */
typedef struct {
    double *v;
    int64_t *sid; /* the subject of each mean */
    size_t n;
} unit_values;

typedef struct {
    int64_t sid;
    double x;
} sid_value;

static int by_sid(const void *a, const void *b) {
    const sid_value *p = a, *q = b;
    return p->sid < q->sid ? -1 : p->sid > q->sid;
}

/* Per-subject means of group g (out->v malloc'd). */
static int subject_means(const group *g, unit_values *out) {
    out->v = NULL;
    out->sid = NULL;
    out->n = 0;
    if (!g->n)
        return 0;
    sid_value *tmp = malloc(g->n * sizeof *tmp);
    out->v = malloc(g->n * sizeof *out->v);
    out->sid = malloc(g->n * sizeof *out->sid);
    if (!tmp || !out->v || !out->sid) {
        free(tmp);
        free(out->v);
        free(out->sid);
        out->v = NULL;
        out->sid = NULL;
        return -1;
    }
    for (size_t i = 0; i < g->n; i++) {
        tmp[i].sid = g->sid[i];
        tmp[i].x = g->x[i];
    }
    qsort(tmp, g->n, sizeof *tmp, by_sid);
    for (size_t a = 0; a < g->n;) {
        size_t b = a;
        double m = 0.0;
        for (; b < g->n && tmp[b].sid == tmp[a].sid; b++)
            m += (tmp[b].x - m) / (double)(b - a + 1);
        out->sid[out->n] = tmp[a].sid;
        out->v[out->n++] = m;
        a = b;
    }
    free(tmp);
    return 0;
}

static void unit_values_free(unit_values *u) {
    free(u->v);
    free(u->sid);
}

/* Subjects with values in both a and b (both sorted by subject id). */
static size_t shared_subjects(const unit_values *a, const unit_values *b) {
    size_t i = 0, j = 0, k = 0;
    while (i < a->n && j < b->n) {
        if (a->sid[i] == b->sid[j])
            k++, i++, j++;
        else if (a->sid[i] < b->sid[j])
            i++;
        else
            j++;
    }
    return k;
}

static const char *const unit_names[] = {"auto", "strikes", "subjects", NULL};

/* The unit a test over groups[0..k-1] uses: the one asked for, or (auto)
 * per-subject means when every group has at least 2 subjects, else strikes.
 * note explains an automatic choice of strikes. */
static int test_unit(int asked, group *const *gs, const unit_values *subj, int k, char *note,
                     size_t note_len) {
    note[0] = '\0';
    if (asked != 0)
        return asked;
    for (int i = 0; i < k; i++)
        if (subj[i].n < 2) {
            snprintf(note, note_len,
                     "group \"%.64s\" has strikes of %zu subject%s: the test is on strikes, "
                     "which are not independent (strikes of one runner); p is optimistic",
                     gs[i]->key, subj[i].n, subj[i].n == 1 ? "" : "s");
            return 1;
        }
    return 2;
}

int sl_http_analysis_groups(sl_http_req *req) {
    static const char *const keys[] = {"filter", "group_by", "model", "indicator",
                                       "a",      "b",        "unit",  NULL};
    common c;
    sl_error err;
    if (parse_common(req, &c, keys, 1, &err) != SL_OK)
        return fail(req, &c, &err);
    const char *ind = "Tc", *a = NULL, *b = NULL, *un = NULL;
    if (sl_http_get_string(c.root, "indicator", &ind, 32, 0, &err) ||
        sl_http_get_string(c.root, "a", &a, 72, 0, &err) ||
        sl_http_get_string(c.root, "b", &b, 72, 0, &err) ||
        sl_http_get_string(c.root, "unit", &un, 16, 0, &err))
        return fail(req, &c, &err);
    if (a && b && !strcmp(a, b))
        return sl_error_set(&err, SL_EINVAL, "b", "a and b must name two different groups"),
               fail(req, &c, &err);
    int q = name_index(quantities, ind);
    if (q < 0)
        return sl_error_set(&err, SL_EINVAL, "indicator", "unknown indicator \"%.32s\"", ind),
               fail(req, &c, &err);
    int unit = 0;
    if (un && (unit = name_index(unit_names, un)) < 0)
        return sl_error_set(&err, SL_EINVAL, "unit", "unit must be auto, strikes or subjects"),
               fail(req, &c, &err);
    collect col;
    if (collect_run(req, &c, q, -1, c.variant, &col, &err) != SL_OK)
        return fail(req, &c, &err);
    unit_values subj[MAX_GROUPS];
    memset(subj, 0, sizeof subj);
    for (int i = 0; i < col.ng; i++)
        if (subject_means(&col.g[i], &subj[i]) != 0) {
            for (int j = 0; j < i; j++)
                unit_values_free(&subj[j]);
            collect_free(&col);
            sl_error_set(&err, SL_ENOMEM, "", "out of memory");
            return fail(req, &c, &err);
        }
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "indicator", ind);
    cJSON_AddStringToObject(o, "model", variants[c.variant]);
    cJSON_AddStringToObject(o, "group_by", group_names[c.group_by]);
    cJSON_AddStringToObject(o, "unit", unit_names[unit]);
    cJSON_AddStringToObject(o, "upper_body", upper_body_names[c.upper_body]);
    left_out_json(o, &col);
    cJSON *gs = cJSON_AddArrayToObject(o, "groups");
    text csv = {0};
    tput(&csv, "group,n,mean,sd,min,q1,median,q3,max,n_subjects,subject_mean,subject_sd\n");
    for (int i = 0; i < col.ng; i++) {
        cJSON *g = cJSON_CreateObject();
        cJSON_AddStringToObject(g, "key", col.g[i].key);
        cJSON_AddNumberToObject(g, "n_strikes", (double)col.g[i].n);
        cJSON_AddNumberToObject(g, "n_subjects", (double)subj[i].n);
        cJSON_AddNumberToObject(g, "n_estimated", (double)col.g[i].n_est);
        double sv[NSUMMARY], ssv[NSUMMARY];
        cJSON *s = summary_json(col.g[i].x, col.g[i].n, sv);
        cJSON *ss = summary_json(subj[i].v, subj[i].n, ssv);
        tput_cell(&csv, col.g[i].key);
        tput(&csv, ",%zu", col.g[i].n);
        for (int j = 0; j < NSUMMARY; j++) {
            tput(&csv, ",");
            tnum(&csv, sv[j]);
        }
        tput(&csv, ",%zu", subj[i].n);
        for (int j = 0; j < 2; j++) { /* the subject means' mean and sd */
            tput(&csv, ",");
            tnum(&csv, ssv[j]);
        }
        tput(&csv, "\n");
        cJSON_AddItemToObject(g, "summary", s);
        cJSON_AddItemToObject(g, "subject_summary", ss);
        cJSON_AddItemToArray(gs, g);
    }
    /* t-test between a and b (default: RFS and FFS where both have strikes,
     * else the first two groups) */
    int ia = -1, ib = -1;
    if (!a && !b) {
        int ir = -1, jf = -1;
        for (int i = 0; i < col.ng; i++) {
            if (!strcmp(col.g[i].key, "RFS"))
                ir = i;
            if (!strcmp(col.g[i].key, "FFS"))
                jf = i;
        }
        if (ir >= 0 && jf >= 0)
            a = "RFS", b = "FFS";
    }
    for (int i = 0; i < col.ng; i++) {
        if (a ? !strcmp(col.g[i].key, a) : ia < 0)
            ia = ia >= 0 ? ia : i;
        else if (b ? !strcmp(col.g[i].key, b) : ib < 0)
            ib = ib >= 0 ? ib : i;
    }
    if ((a && ia < 0) || (b && ib < 0)) {
        for (int i = 0; i < col.ng; i++)
            unit_values_free(&subj[i]);
        collect_free(&col);
        cJSON_Delete(o);
        free(csv.s);
        sl_error_set(&err, SL_ENODATA, a && ia < 0 ? "a" : "b", "no strikes in group \"%s\"",
                     a && ia < 0 ? a : b);
        return fail(req, &c, &err);
    }
    char note[512];
    if (ia >= 0 && ib >= 0) {
        group *pair[2] = {&col.g[ia], &col.g[ib]};
        unit_values ps[2] = {subj[ia], subj[ib]};
        int u = test_unit(unit, pair, ps, 2, note, sizeof note);
        const double *xa = u == 2 ? ps[0].v : pair[0]->x, *xb = u == 2 ? ps[1].v : pair[1]->x;
        size_t na = u == 2 ? ps[0].n : pair[0]->n, nb = u == 2 ? ps[1].n : pair[1]->n;
        if (u == 2) {
            size_t k = shared_subjects(&ps[0], &ps[1]);
            size_t len = strlen(note);
            if (k)
                snprintf(note + len, sizeof note - len,
                         "%s%zu subject%s in both groups: the two samples are not independent "
                         "(a paired design); p is approximate",
                         len ? "; " : "", k, k == 1 ? " is" : "s are");
        }
        cJSON *t = cJSON_AddObjectToObject(o, "ttest");
        cJSON_AddStringToObject(t, "a", pair[0]->key);
        cJSON_AddStringToObject(t, "b", pair[1]->key);
        cJSON_AddStringToObject(t, "unit", unit_names[u]);
        cJSON_AddNumberToObject(t, "n_a", (double)na);
        cJSON_AddNumberToObject(t, "n_b", (double)nb);
        sl_stats_ttest w, st;
        sl_error e1, e2;
        sl_error_clear(&e1);
        sl_error_clear(&e2);
        if (sl_stats_ttest_welch(&w, xa, na, xb, nb, &e1) == SL_OK)
            cJSON_AddItemToObject(t, "welch", ttest_json(&w));
        else
            cJSON_AddNullToObject(t, "welch");
        if (sl_stats_ttest_student(&st, xa, na, xb, nb, &e2) == SL_OK)
            cJSON_AddItemToObject(t, "student", ttest_json(&st));
        else
            cJSON_AddNullToObject(t, "student");
        if (e1.code != SL_OK) {
            size_t len = strlen(note);
            snprintf(note + len, sizeof note - len, "%s%s", len ? "; " : "", e1.message);
        }
        cJSON_AddStringToObject(t, "note", note);
    } else {
        cJSON_AddNullToObject(o, "ttest");
    }
    /* more than two groups: one-way ANOVA and Kruskal-Wallis over all */
    if (col.ng > 2) {
        group *all[MAX_GROUPS];
        for (int i = 0; i < col.ng; i++)
            all[i] = &col.g[i];
        int u = test_unit(unit, all, subj, col.ng, note, sizeof note);
        const double *vals[MAX_GROUPS];
        size_t ns[MAX_GROUPS];
        cJSON *om = cJSON_AddObjectToObject(o, "omnibus");
        cJSON_AddStringToObject(om, "unit", unit_names[u]);
        cJSON *keys_a = cJSON_AddArrayToObject(om, "groups");
        cJSON *n_a = cJSON_AddArrayToObject(om, "n");
        for (int i = 0; i < col.ng; i++) {
            vals[i] = u == 2 ? subj[i].v : col.g[i].x;
            ns[i] = u == 2 ? subj[i].n : col.g[i].n;
            cJSON_AddItemToArray(keys_a, cJSON_CreateString(col.g[i].key));
            cJSON_AddItemToArray(n_a, cJSON_CreateNumber((double)ns[i]));
        }
        sl_stats_anova an;
        sl_stats_kruskal kw;
        sl_error e1, e2;
        sl_error_clear(&e1);
        sl_error_clear(&e2);
        if (sl_stats_anova_oneway(&an, vals, ns, (size_t)col.ng, &e1) == SL_OK) {
            cJSON *x = cJSON_AddObjectToObject(om, "anova");
            add_num(x, "F", an.F);
            add_num(x, "df1", an.df1);
            add_num(x, "df2", an.df2);
            add_num(x, "p", an.p);
        } else {
            cJSON_AddNullToObject(om, "anova");
        }
        if (sl_stats_kruskal_wallis(&kw, vals, ns, (size_t)col.ng, &e2) == SL_OK) {
            cJSON *x = cJSON_AddObjectToObject(om, "kruskal");
            add_num(x, "H", kw.H);
            add_num(x, "df", kw.df);
            add_num(x, "p", kw.p);
        } else {
            cJSON_AddNullToObject(om, "kruskal");
        }
        if (e1.code != SL_OK && !note[0])
            snprintf(note, sizeof note, "%s", e1.message);
        cJSON_AddStringToObject(om, "note", note);
    } else {
        cJSON_AddNullToObject(o, "omnibus");
    }
    for (int i = 0; i < col.ng; i++)
        unit_values_free(&subj[i]);
    collect_free(&col);
    return finish(req, &c, o, csv.s, csv.len);
}

/* ---- correlation ---------------------------------------------------------------------- */

int sl_http_analysis_correlation(sl_http_req *req) {
    static const char *const keys[] = {"filter", "model", "x", "y", NULL};
    common c;
    sl_error err;
    if (parse_common(req, &c, keys, 0, &err) != SL_OK)
        return fail(req, &c, &err);
    c.group_by = 0;
    const char *xs = "Tc", *ys = "F_imp";
    if (sl_http_get_string(c.root, "x", &xs, 32, 0, &err) ||
        sl_http_get_string(c.root, "y", &ys, 32, 0, &err))
        return fail(req, &c, &err);
    int qx = name_index(quantities, xs), qy = name_index(quantities, ys);
    if (qx < 0 || qy < 0)
        return sl_error_set(&err, SL_EINVAL, qx < 0 ? "x" : "y", "unknown quantity \"%.32s\"",
                            qx < 0 ? xs : ys),
               fail(req, &c, &err);
    collect col;
    if (collect_run(req, &c, qx, qy, c.variant, &col, &err) != SL_OK)
        return fail(req, &c, &err);
    size_t n = col.ng ? col.g[0].n : 0;
    sl_stats_pearson r;
    if (n < 3 || sl_stats_pearson_r(&r, col.g[0].x, col.g[0].y, n, &err) != SL_OK) {
        if (n < 3)
            sl_error_set(&err, SL_ENODATA, "filter",
                         "a correlation needs at least 3 strikes with both %s and %s (have %zu)",
                         xs, ys, n);
        else
            err.code = SL_ENODATA;
        collect_free(&col);
        return fail(req, &c, &err);
    }
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "model", variants[c.variant]);
    cJSON_AddStringToObject(o, "x", xs);
    cJSON_AddStringToObject(o, "y", ys);
    cJSON_AddStringToObject(o, "unit", "strikes");
    left_out_json(o, &col);
    cJSON_AddStringToObject(o, "upper_body", upper_body_names[c.upper_body]);
    cJSON_AddNumberToObject(o, "n_estimated", (double)(col.ng ? col.g[0].n_est : 0));
    cJSON_AddNumberToObject(o, "n", (double)r.n);
    add_num(o, "r", r.r);
    add_num(o, "p", r.p);
    add_num(o, "slope", r.slope);
    add_num(o, "intercept", r.intercept);
    cJSON *pts = cJSON_AddArrayToObject(o, "points");
    text csv = {0};
    tput(&csv, "%s,%s\n", xs, ys);
    for (size_t i = 0; i < n; i++) {
        const double xy[2] = {col.g[0].x[i], col.g[0].y[i]};
        cJSON_AddItemToArray(pts, num_array(xy, 2));
        tnum(&csv, xy[0]);
        tput(&csv, ",");
        tnum(&csv, xy[1]);
        tput(&csv, "\n");
    }
    collect_free(&col);
    return finish(req, &c, o, csv.s, csv.len);
}

/* ---- SI sweep per group ------------------------------------------------------------------ */

/* The indicators a sweep aggregates, with their sl_indicators fields. */
#define NSWEEPQ 6
static const char *const sweep_names[NSWEEPQ] = {"Tc", "xi", "m_eff", "chi", "mu_c", "Tc_tilde"};

static double sweep_value(const sl_indicators *r, int q) {
    const double v[NSWEEPQ] = {r->Tc, r->xi, r->m_eff, r->chi, r->mu_c, r->Tc_tilde};
    return v[q >= 0 && q < NSWEEPQ ? q : NSWEEPQ - 1];
}

/* Per group and SI: the running mean and sum of squared deviations of each
 * indicator (Welford's update, stable where sum-of-squares cancels). */
typedef struct {
    char key[72];
    int n;
    int n_est; /* strikes whose variant has its upper body estimated */
    double mean[NSWEEPQ][MAX_SI], m2[NSWEEPQ][MAX_SI];
} sweep_group;

typedef struct {
    const common *c;
    double si[MAX_SI];
    int nsi;
    sweep_group *g;
    int ng;
    int skipped;
    reasons out, kept;
    sl_indicators rows[MAX_SI];
    /* the model of the last subject seen (strikes come ordered by id) */
    sl_db *db;
    int64_t model_subject;
    sl_model model;
    int error;
    sl_error *err;
} sweep_ctx;

/* The core's chain for one stored strike: variant, tree rooted at the
 * contact ankle, state from the stored points, prepared strike, sweep. */
static int sweep_strike(sweep_ctx *x, const sl_db_strike *s) {
    if (!s->has_state || (s->foot != 0 && s->foot != 1))
        return -1;
    if (x->model_subject != s->subject_id) {
        char source[16];
        if (sl_anthro_load(x->db, s->subject_id, &x->model, source, x->err) != SL_OK)
            return -2;
        x->model_subject = s->subject_id;
    }
    const sl_model *m = &x->model;
    sl_variant v;
    sl_strike_prep *p = malloc(sizeof *p); /* large: off the worker's stack */
    if (!p)
        return -2;
    int ret = sl_variant_builtin(&v, m, variants[x->c->variant], s->foot, NULL);
    /* a variant given with its upper body estimated is swept with the same
     * estimate (the prior's central posture) on the stored lower body */
    double pts[SL_NPOINT][2], vel[SL_NPOINT][2];
    memcpy(pts, s->points, sizeof pts);
    memcpy(vel, s->velocities, sizeof vel);
    unsigned present = s->points_present;
    if (s->ind[x->c->variant].upper_body_estimated)
        (void)sl_pipeline_upper_body_central(pts, vel, &present, m, s->foot);
    if (ret == SL_OK)
        ret = sl_prepare_points(p, m, &v, s->foot, (const double(*)[2])pts,
                                (const double(*)[2])vel, NULL);
    if (ret == SL_OK)
        ret = sl_sweep_run(x->rows, p, &m->sole[s->foot], x->si, x->nsi, NULL);
    free(p);
    return ret == SL_OK ? 0 : -1;
}

/* the SD of indicator q at SI i over the group's strikes (NaN for one) */
static double sweep_sd(const sweep_group *g, int q, int i) {
    return g->n > 1 ? sqrt(g->m2[q][i] / (g->n - 1)) : NAN;
}

static int sweep_row(void *ctx, const sl_db_strike *s) {
    sweep_ctx *x = ctx;
    /* the sweep sets the SI itself: only a group by pattern uses the strike's */
    if (!take_strike(x->c, s, 0, 1, &x->out, &x->kept)) /* a sweep's figures use the velocity */
        return 0;
    if (!upper_body_pass(x->c, s, x->c->variant)) {
        x->out.upper_body++;
        return 0;
    }
    int r = sweep_strike(x, s);
    if (r == -2)
        return SL_ENOMEM;
    if (r < 0) {
        x->skipped++;
        return 0;
    }
    char key[72];
    group_key(key, s, x->c->group_by);
    int gi;
    for (gi = 0; gi < x->ng && strcmp(x->g[gi].key, key); gi++)
        ;
    if (gi == x->ng) {
        if (x->ng == MAX_GROUPS) {
            x->skipped++;
            return 0;
        }
        memset(&x->g[gi], 0, sizeof x->g[gi]);
        snprintf(x->g[gi].key, sizeof x->g[gi].key, "%s", key);
        x->ng++;
    }
    sweep_group *g = &x->g[gi];
    g->n++;
    g->n_est += s->ind[x->c->variant].upper_body_estimated != 0;
    for (int q = 0; q < NSWEEPQ; q++)
        for (int i = 0; i < x->nsi; i++) {
            double v = sweep_value(&x->rows[i], q), d = v - g->mean[q][i];
            g->mean[q][i] += d / g->n;
            g->m2[q][i] += d * (v - g->mean[q][i]);
        }
    return 0;
}

int sl_http_analysis_sweep(sl_http_req *req) {
    static const char *const keys[] = {"filter", "group_by", "model", "si", NULL};
    common c;
    sl_error err;
    if (parse_common(req, &c, keys, 1, &err) != SL_OK)
        return fail(req, &c, &err);
    double from = 0, to = 1, step = 0.05;
    const cJSON *si = cJSON_GetObjectItemCaseSensitive(c.root, "si");
    if (si) {
        if (!cJSON_IsObject(si))
            return sl_error_set(&err, SL_EINVAL, "si", "si must be {from, to, step}"),
                   fail(req, &c, &err);
        if (sl_http_get_number(si, "from", &from, 0, 1, 0, &err) ||
            sl_http_get_number(si, "to", &to, 0, 1, 0, &err) ||
            sl_http_get_number(si, "step", &step, 1e-4, 1, 0, &err))
            return snprintf(err.field, sizeof err.field, "si"), fail(req, &c, &err);
    }
    if (to < from)
        return sl_error_set(&err, SL_EINVAL, "si", "si.to must not be below si.from"),
               fail(req, &c, &err);
    double count = floor((to - from) / step + 1e-9) + 1;
    if (count > MAX_SI)
        return sl_error_set(&err, SL_EINVAL, "si", "at most %d SI points per sweep", MAX_SI),
               fail(req, &c, &err);
    sweep_ctx *x = calloc(1, sizeof *x);
    sweep_group *groups = calloc(MAX_GROUPS, sizeof *groups);
    if (!x || !groups) {
        free(x);
        free(groups);
        sl_error_set(&err, SL_ENOMEM, "", "out of memory");
        return fail(req, &c, &err);
    }
    x->c = &c;
    x->g = groups;
    x->nsi = (int)count;
    for (int i = 0; i < x->nsi; i++)
        x->si[i] = fmin(to, from + i * step);
    x->db = sl_http_db(req);
    x->err = &err;
    c.filter.want_state = 1;
    int ret = sl_db_strike_list(x->db, &c.filter, NULL, sweep_row, x, &err);
    if (ret != SL_OK) {
        free(x);
        free(groups);
        if (ret == SL_ENOMEM)
            sl_error_set(&err, SL_ENOMEM, "", "out of memory");
        return fail(req, &c, &err);
    }
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "model", variants[c.variant]);
    cJSON_AddStringToObject(o, "group_by", group_names[c.group_by]);
    cJSON_AddStringToObject(o, "upper_body", upper_body_names[c.upper_body]);
    cJSON_AddItemToObject(o, "si", num_array(x->si, x->nsi));
    cJSON_AddNumberToObject(o, "skipped", x->skipped);
    left_out_add(o, &x->out, &x->kept, x->skipped);
    cJSON *gs = cJSON_AddArrayToObject(o, "groups");
    text csv = {0};
    tput(&csv, "group,n,si");
    for (int q = 0; q < NSWEEPQ; q++)
        tput(&csv, ",%s_mean,%s_sd", sweep_names[q], sweep_names[q]);
    tput(&csv, "\n");
    for (int gi = 0; gi < x->ng; gi++) {
        sweep_group *g = &groups[gi];
        cJSON *go = cJSON_CreateObject();
        cJSON_AddStringToObject(go, "key", g->key);
        cJSON_AddNumberToObject(go, "n", g->n);
        cJSON_AddNumberToObject(go, "n_estimated", g->n_est);
        for (int q = 0; q < NSWEEPQ; q++) {
            char name[32];
            snprintf(name, sizeof name, "%s_mean", sweep_names[q]);
            cJSON_AddItemToObject(go, name, num_array(g->mean[q], x->nsi));
            snprintf(name, sizeof name, "%s_sd", sweep_names[q]);
            cJSON *sda = cJSON_AddArrayToObject(go, name);
            for (int i = 0; i < x->nsi; i++)
                cJSON_AddItemToArray(sda, sl_http_number(sweep_sd(g, q, i)));
        }
        for (int i = 0; i < x->nsi; i++) {
            tput_cell(&csv, g->key);
            tput(&csv, ",%d,", g->n);
            tnum(&csv, x->si[i]);
            for (int q = 0; q < NSWEEPQ; q++) {
                tput(&csv, ",");
                tnum(&csv, g->mean[q][i]);
                tput(&csv, ",");
                tnum(&csv, sweep_sd(g, q, i));
            }
            tput(&csv, "\n");
        }
        cJSON_AddItemToArray(gs, go);
    }
    free(x);
    free(groups);
    return finish(req, &c, o, csv.s, csv.len);
}
