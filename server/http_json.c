/* http_json.c: the JSON shape of each database row in API responses
 * (subjects, trials, files, strikes, users, anthropometrics) and of pages.
 * Unknown numbers (NaN) become null. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "http.h"

static const char *const variant_names[SL_DB_NVARIANT] = {"full", "hat", "4seg", "3seg", "2seg"};

/* A double as JSON text with 12 significant digits (the database keeps
 * every bit; 12 digits are far beyond what a lab measures). Written by hand
 * because cJSON's printf + sscanf round trip dominated the time of a
 * strike listing. buf holds at least 32 bytes. */
static void format_num(char *buf, double v) {
    static const double p10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                 1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
    double a = fabs(v);
    if (a == 0.0) {
        memcpy(buf, "0", 2);
        return;
    }
    if (a < 1e-5 || a >= 1e15) {
        snprintf(buf, 32, "%.12g", v);
        return;
    }
    int e = (int)floor(log10(a)); /* a in [10^e, 10^(e+1)) up to rounding */
    int k = 11 - e;               /* scale to 12 digits: k in [-3, 16] */
    double scaled = k >= 0 ? a * p10[k] : a / p10[-k];
    long long m = llround(scaled);
    if (m >= 1000000000000LL) { /* log10 rounded down across a power of ten */
        k--;
        e++;
        m = llround(k >= 0 ? a * p10[k] : a / p10[-k]);
    } else if (m < 100000000000LL) {
        k++;
        e--;
        m = llround(k >= 0 ? a * p10[k] : a / p10[-k]);
    }
    char digits[16];
    for (int i = 11; i >= 0; i--) {
        digits[i] = (char)('0' + m % 10);
        m /= 10;
    }
    int nd = 12;
    while (nd > 1 && digits[nd - 1] == '0')
        nd--;
    char *o = buf;
    if (v < 0)
        *o++ = '-';
    if (e < 0) { /* 0.000ddd */
        *o++ = '0';
        *o++ = '.';
        for (int i = 0; i < -e - 1; i++)
            *o++ = '0';
        memcpy(o, digits, (size_t)nd);
        o += nd;
    } else if (e + 1 >= nd) { /* integral: ddd000 */
        memcpy(o, digits, (size_t)nd);
        o += nd;
        for (int i = nd; i < e + 1; i++)
            *o++ = '0';
    } else { /* ddd.ddd */
        memcpy(o, digits, (size_t)(e + 1));
        o += e + 1;
        *o++ = '.';
        memcpy(o, digits + e + 1, (size_t)(nd - e - 1));
        o += nd - e - 1;
    }
    *o = '\0';
}

static cJSON *num(double v) {
    if (!isfinite(v))
        return cJSON_CreateNull();
    char buf[32];
    format_num(buf, v);
    return cJSON_CreateRaw(buf);
}

cJSON *sl_http_number(double v) {
    return num(v);
}

/* Plain cJSON numbers for rows that PATCH reads back (subjects, trials). */
static void add_plain(cJSON *o, const char *k, double v) {
    cJSON_AddItemToObject(o, k, isfinite(v) ? cJSON_CreateNumber(v) : cJSON_CreateNull());
}

cJSON *sl_http_page_json(cJSON *items, int64_t total, int64_t limit, int64_t offset) {
    cJSON *o = cJSON_CreateObject();
    if (!o) {
        cJSON_Delete(items);
        return NULL;
    }
    cJSON_AddItemToObject(o, "items", items);
    cJSON_AddNumberToObject(o, "total", (double)total);
    cJSON_AddNumberToObject(o, "limit", (double)limit);
    cJSON_AddNumberToObject(o, "offset", (double)offset);
    return o;
}

int sl_http_page_args(sl_http_req *req, int64_t *limit, int64_t *offset) {
    *limit = 100;
    *offset = 0;
    const char *l = sl_http_query(req, "limit"), *o = sl_http_query(req, "offset");
    if (l && sl_http_parse_int(l, 1, 1000, limit))
        return sl_http_error(req, 400, "invalid", "limit",
                             "limit must be an integer from 1 to 1000");
    if (o && sl_http_parse_int(o, 0, INT64_MAX / 2, offset))
        return sl_http_error(req, 400, "invalid", "offset",
                             "offset must be a non-negative integer");
    return 0;
}

cJSON *sl_http_subject_json(const sl_db_subject *s) {
    cJSON *o = cJSON_CreateObject();
    cJSON_AddNumberToObject(o, "id", (double)s->id);
    cJSON_AddStringToObject(o, "code", s->code);
    cJSON_AddStringToObject(o, "name", s->name);
    cJSON_AddStringToObject(o, "sex", s->sex);
    if (s->birth_year)
        cJSON_AddNumberToObject(o, "birth_year", s->birth_year);
    else
        cJSON_AddNullToObject(o, "birth_year");
    add_plain(o, "mass", s->mass);
    add_plain(o, "height", s->height);
    cJSON_AddStringToObject(o, "notes", s->notes);
    cJSON_AddStringToObject(o, "anthropometrics", s->anthro_source ? s->anthro_source : "default");
    cJSON_AddNumberToObject(o, "trials", (double)s->ntrials);
    cJSON_AddStringToObject(o, "created", s->created ? s->created : "");
    return o;
}

cJSON *sl_http_trial_json(const sl_db_trial *t) {
    cJSON *o = cJSON_CreateObject();
    cJSON_AddNumberToObject(o, "id", (double)t->id);
    cJSON_AddNumberToObject(o, "subject_id", (double)t->subject_id);
    cJSON_AddStringToObject(o, "subject_code", t->subject_code ? t->subject_code : "");
    cJSON_AddStringToObject(o, "condition", t->condition);
    add_plain(o, "belt_speed", t->belt_speed);
    cJSON_AddStringToObject(o, "footwear", t->footwear);
    cJSON_AddStringToObject(o, "pattern", t->pattern);
    cJSON *tags = t->tags_json ? cJSON_Parse(t->tags_json) : NULL;
    cJSON_AddItemToObject(o, "tags", tags && cJSON_IsArray(tags) ? tags : cJSON_CreateArray());
    if (tags && !cJSON_IsArray(tags))
        cJSON_Delete(tags);
    cJSON_AddStringToObject(o, "notes", t->notes);
    cJSON_AddStringToObject(o, "created", t->created ? t->created : "");
    cJSON_AddStringToObject(o, "status", t->status ? t->status : "pending");
    cJSON_AddStringToObject(o, "reason", t->reason ? t->reason : "");
    cJSON_AddStringToObject(o, "pipeline_version", t->pipeline_version ? t->pipeline_version : "");
    cJSON_AddNumberToObject(o, "strikes", (double)t->nstrikes);
    cJSON_AddNumberToObject(o, "nfiles", (double)t->nfiles);
    return o;
}

cJSON *sl_http_file_json(const sl_db_file *f) {
    cJSON *o = cJSON_CreateObject();
    cJSON_AddNumberToObject(o, "id", (double)f->id);
    cJSON_AddNumberToObject(o, "trial_id", (double)f->trial_id);
    cJSON_AddStringToObject(o, "name", f->name);
    cJSON_AddNumberToObject(o, "size", (double)f->size);
    cJSON_AddStringToObject(o, "sha256", f->sha256);
    cJSON_AddStringToObject(o, "created", f->created ? f->created : "");
    return o;
}

/* ---- text writer (strike rows: the hot path of listings) -------------------- */

void sl_http_text_put(sl_http_text *t, const char *s, size_t n) {
    if (t->oom)
        return;
    if (t->len + n + 1 > t->cap) {
        size_t cap = t->cap ? t->cap : 4096;
        while (cap < t->len + n + 1)
            cap *= 2;
        char *b = realloc(t->buf, cap);
        if (!b) {
            t->oom = 1;
            return;
        }
        t->buf = b;
        t->cap = cap;
    }
    memcpy(t->buf + t->len, s, n);
    t->len += n;
    t->buf[t->len] = '\0';
}

static void put_lit(sl_http_text *t, const char *s) {
    sl_http_text_put(t, s, strlen(s));
}

/* A JSON string: quotes, backslash and control characters escaped. */
static void put_str(sl_http_text *t, const char *s) {
    static const char hex[] = "0123456789abcdef";
    sl_http_text_put(t, "\"", 1);
    const char *run = s;
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c >= 0x20 && c != '"' && c != '\\')
            continue;
        sl_http_text_put(t, run, (size_t)(s - run));
        char esc[6] = {'\\', 'u', '0', '0', hex[c >> 4], hex[c & 15]};
        if (c == '"' || c == '\\') {
            esc[1] = (char)c;
            sl_http_text_put(t, esc, 2);
        } else if (c == '\n') {
            sl_http_text_put(t, "\\n", 2);
        } else if (c == '\t') {
            sl_http_text_put(t, "\\t", 2);
        } else {
            sl_http_text_put(t, esc, 6);
        }
        run = s + 1;
    }
    sl_http_text_put(t, run, (size_t)(s - run));
    sl_http_text_put(t, "\"", 1);
}

static void put_num(sl_http_text *t, double v) {
    char b[32];
    if (!isfinite(v)) {
        sl_http_text_put(t, "null", 4);
        return;
    }
    format_num(b, v);
    put_lit(t, b);
}

static void put_int(sl_http_text *t, long long v) {
    char b[24];
    int n = snprintf(b, sizeof b, "%lld", v);
    sl_http_text_put(t, b, (size_t)(n > 0 ? n : 0));
}

/* ,"key": */
static void key(sl_http_text *t, const char *k) {
    sl_http_text_put(t, ",\"", 2);
    put_lit(t, k);
    sl_http_text_put(t, "\":", 2);
}

static void kv_num(sl_http_text *t, const char *k, double v) {
    key(t, k);
    put_num(t, v);
}

static void kv_str(sl_http_text *t, const char *k, const char *v) {
    key(t, k);
    put_str(t, v ? v : "");
}

static void put_pair(sl_http_text *t, double a, double b) {
    sl_http_text_put(t, "[", 1);
    put_num(t, a);
    sl_http_text_put(t, ",", 1);
    put_num(t, b);
    sl_http_text_put(t, "]", 1);
}

void sl_http_strike_write(sl_http_text *t, const sl_db_strike *s, int with_state) {
    static const char *const status_names[] = {"ok",   "no_si",         "off_plate",    "gap",
                                               "edge", "no_kinematics", "foot_unknown", "model"};
    static const char *const si_sources[] = {"none", "cop", "stated", "pattern"};
    put_lit(t, "{\"id\":");
    put_int(t, (long long)s->id);
    key(t, "trial_id");
    put_int(t, (long long)s->trial_id);
    key(t, "subject_id");
    put_int(t, (long long)s->subject_id);
    kv_str(t, "subject_code", s->subject_code);
    kv_str(t, "condition", s->condition);
    kv_str(t, "status", s->status >= 0 && s->status < 8 ? status_names[s->status] : "unknown");
    kv_str(t, "reason", s->reason);
    kv_str(t, "foot", s->foot == 0 ? "left" : s->foot == 1 ? "right" : "unknown");
    kv_num(t, "onset", s->onset);
    key(t, "onset_frame");
    put_int(t, (long long)s->onset_frame);
    kv_str(t, "event_source", s->event_source ? "kinematic" : "force");
    key(t, "plate");
    put_int(t, s->plate);
    kv_num(t, "si", s->si);
    kv_str(t, "si_source",
           s->si_source >= 0 && s->si_source < 4 ? si_sources[s->si_source] : "none");
    kv_str(t, "pattern", s->effective_pattern ? s->effective_pattern : s->pattern);
    kv_str(t, "measured_pattern", s->pattern);
    key(t, "label");
    if (s->label)
        put_str(t, s->label);
    else
        put_lit(t, "null");
    key(t, "excluded");
    put_lit(t, s->excluded ? "true" : "false");
    put_lit(t, ",\"force\":{\"F_imp\":");
    put_num(t, s->has_force ? s->F_imp : NAN);
    kv_num(t, "t_imp", s->has_force ? s->t_imp : NAN);
    kv_num(t, "loading_rate", s->has_force ? s->loading_rate : NAN);
    kv_num(t, "avg_loading_rate", s->has_force ? s->avg_loading_rate : NAN);
    kv_num(t, "stance_time", s->stance_time);
    kv_num(t, "active_peak", s->has_force ? s->active_peak : NAN);
    key(t, "has_transient");
    put_lit(t, s->has_transient ? "true" : "false");
    kv_num(t, "body_weight_n", s->body_weight_n);
    if (with_state) {
        kv_num(t, "t_active", s->has_force ? s->t_active : NAN);
        kv_num(t, "impulse_y", s->has_force ? s->impulse_y : NAN);
    }
    put_lit(t, "}");
    kv_num(t, "fit_rms_mm", s->fit_rms_mm);
    put_lit(t, ",\"indicators\":{");
    for (int v = 0; v < SL_DB_NVARIANT; v++) {
        const sl_db_indicators *d = &s->ind[v];
        if (v)
            put_lit(t, ",");
        put_str(t, variant_names[v]);
        if (!d->ok) {
            put_lit(t, ":{\"Tc\":null");
            kv_str(t, "reason", d->reason);
            put_lit(t, "}");
            continue;
        }
        put_lit(t, ":{\"T\":");
        put_num(t, d->T);
        kv_num(t, "Tc", d->Tc);
        kv_num(t, "xi", d->xi);
        kv_num(t, "m_eff", d->m_eff);
        kv_num(t, "chi", d->chi);
        kv_num(t, "mu_c", d->mu_c);
        kv_num(t, "Tc_tilde", d->Tc_tilde);
        put_lit(t, ",\"v_Q\":{\"t\":");
        put_num(t, d->v_Q[0]);
        kv_num(t, "n", d->v_Q[1]);
        put_lit(t, "},\"impulse\":{\"t\":");
        put_num(t, d->impulse[0]);
        kv_num(t, "n", d->impulse[1]);
        put_lit(t, "}");
        kv_num(t, "T_plus", d->T_plus);
        kv_num(t, "l1", d->l1);
        kv_num(t, "beta_deg", d->beta * 180.0 / 3.14159265358979323846);
        if (with_state) {
            put_lit(t, ",\"M_eff_v\":[");
            put_pair(t, d->M_eff_v[0][0], d->M_eff_v[0][1]);
            put_lit(t, ",");
            put_pair(t, d->M_eff_v[1][0], d->M_eff_v[1][1]);
            put_lit(t, "]");
        }
        put_lit(t, "}");
    }
    put_lit(t, "}");
    if (with_state && s->has_state) {
        sl_model m;
        sl_model_default(&m);
        kv_num(t, "pre_impact_time", s->pre_impact_time);
        kv_num(t, "toe_off", s->toe_off);
        kv_num(t, "cop_onset", s->cop_onset);
        for (int k = 0; k < 2; k++) {
            put_lit(t, k == 0 ? ",\"state\":{\"points\":{" : ",\"velocities\":{");
            int first = 1;
            for (int i = 0; i < SL_NPOINT; i++) {
                if (!(s->points_present & (1u << i)))
                    continue;
                if (!first)
                    put_lit(t, ",");
                first = 0;
                put_str(t, m.point_name[i]);
                put_lit(t, ":");
                const double *p = k == 0 ? s->points[i] : s->velocities[i];
                put_pair(t, p[0], p[1]);
            }
            put_lit(t, "}");
        }
        put_lit(t, "}");
    }
    put_lit(t, "}");
}

cJSON *sl_http_strike_json(const sl_db_strike *s, int with_state) {
    sl_http_text t = {0};
    sl_http_strike_write(&t, s, with_state);
    cJSON *o = t.oom ? NULL : cJSON_CreateRaw(t.buf);
    free(t.buf);
    return o;
}

cJSON *sl_http_user_json(const sl_db_user *u) {
    cJSON *o = cJSON_CreateObject();
    cJSON_AddNumberToObject(o, "id", (double)u->id);
    cJSON_AddStringToObject(o, "name", u->name);
    cJSON_AddStringToObject(o, "role", u->role);
    cJSON_AddStringToObject(o, "created", u->created);
    return o;
}

cJSON *sl_http_anthro_json(int64_t subject_id, const char *source, const sl_model *m) {
    cJSON *o = cJSON_CreateObject();
    cJSON_AddNumberToObject(o, "subject_id", (double)subject_id);
    cJSON_AddStringToObject(o, "source", source);
    cJSON_AddNumberToObject(o, "body_mass", m->body_mass);
    cJSON *segs = cJSON_AddObjectToObject(o, "segments");
    for (int s = 0; s < m->nseg; s++) {
        cJSON *x = cJSON_AddObjectToObject(segs, m->seg_name[s]);
        cJSON_AddNumberToObject(x, "length", m->seg[s].length);
        cJSON *com = cJSON_AddArrayToObject(x, "com");
        cJSON_AddItemToArray(com, cJSON_CreateNumber(m->seg[s].com[0]));
        cJSON_AddItemToArray(com, cJSON_CreateNumber(m->seg[s].com[1]));
        cJSON_AddNumberToObject(x, "mass", m->seg[s].mass);
        cJSON_AddNumberToObject(x, "inertia", m->seg[s].inertia);
    }
    return o;
}
