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
    static const double p10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,
                                 1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17,
                                 1e18, 1e19, 1e20, 1e21, 1e22};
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

cJSON *sl_http_number(double v) { return num(v); }

static void add_num(cJSON *o, const char *k, double v) { cJSON_AddItemToObject(o, k, num(v)); }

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
        return sl_http_error(req, 400, "invalid", "limit", "limit must be an integer from 1 to 1000");
    if (o && sl_http_parse_int(o, 0, INT64_MAX / 2, offset))
        return sl_http_error(req, 400, "invalid", "offset", "offset must be a non-negative integer");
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

static cJSON *pair(double a, double b) {
    cJSON *arr = cJSON_CreateArray();
    cJSON_AddItemToArray(arr, num(a));
    cJSON_AddItemToArray(arr, num(b));
    return arr;
}

static cJSON *tn(double t, double n) {
    cJSON *o = cJSON_CreateObject();
    add_num(o, "t", t);
    add_num(o, "n", n);
    return o;
}

cJSON *sl_http_strike_json(const sl_db_strike *s, int with_state) {
    static const char *const status_names[] = {"ok",   "no_si",         "off_plate",
                                               "gap",  "edge",          "no_kinematics",
                                               "foot_unknown", "model"};
    cJSON *o = cJSON_CreateObject();
    cJSON_AddNumberToObject(o, "id", (double)s->id);
    cJSON_AddNumberToObject(o, "trial_id", (double)s->trial_id);
    cJSON_AddNumberToObject(o, "subject_id", (double)s->subject_id);
    cJSON_AddStringToObject(o, "subject_code", s->subject_code ? s->subject_code : "");
    cJSON_AddStringToObject(o, "condition", s->condition ? s->condition : "");
    cJSON_AddStringToObject(o, "status", s->status >= 0 && s->status < 8 ? status_names[s->status]
                                                                          : "unknown");
    cJSON_AddStringToObject(o, "reason", s->reason ? s->reason : "");
    cJSON_AddStringToObject(o, "foot", s->foot == 0 ? "left" : s->foot == 1 ? "right" : "unknown");
    add_num(o, "onset", s->onset);
    cJSON_AddNumberToObject(o, "onset_frame", (double)s->onset_frame);
    cJSON_AddStringToObject(o, "event_source", s->event_source ? "kinematic" : "force");
    cJSON_AddNumberToObject(o, "plate", s->plate);
    add_num(o, "si", s->si);
    static const char *const si_sources[] = {"none", "cop", "stated", "pattern"};
    cJSON_AddStringToObject(o, "si_source", s->si_source >= 0 && s->si_source < 4
                                                ? si_sources[s->si_source] : "none");
    cJSON_AddStringToObject(o, "pattern", s->effective_pattern ? s->effective_pattern : s->pattern);
    cJSON_AddStringToObject(o, "measured_pattern", s->pattern ? s->pattern : "");
    if (s->label)
        cJSON_AddStringToObject(o, "label", s->label);
    else
        cJSON_AddNullToObject(o, "label");
    cJSON_AddBoolToObject(o, "excluded", s->excluded);
    cJSON *f = cJSON_AddObjectToObject(o, "force");
    add_num(f, "F_imp", s->has_force ? s->F_imp : NAN);
    add_num(f, "t_imp", s->has_force ? s->t_imp : NAN);
    add_num(f, "loading_rate", s->has_force ? s->loading_rate : NAN);
    add_num(f, "avg_loading_rate", s->has_force ? s->avg_loading_rate : NAN);
    add_num(f, "stance_time", s->stance_time);
    add_num(f, "active_peak", s->has_force ? s->active_peak : NAN);
    cJSON_AddBoolToObject(f, "has_transient", s->has_transient);
    add_num(o, "fit_rms_mm", s->fit_rms_mm);
    cJSON *ind = cJSON_AddObjectToObject(o, "indicators");
    for (int v = 0; v < SL_DB_NVARIANT; v++) {
        const sl_db_indicators *d = &s->ind[v];
        const char *name = variant_names[v];
        if (!d->ok) {
            cJSON *x = cJSON_AddObjectToObject(ind, name);
            cJSON_AddNullToObject(x, "Tc");
            cJSON_AddStringToObject(x, "reason", d->reason ? d->reason : "");
            continue;
        }
        cJSON *x = cJSON_AddObjectToObject(ind, name);
        add_num(x, "T", d->T);
        add_num(x, "Tc", d->Tc);
        add_num(x, "xi", d->xi);
        add_num(x, "m_eff", d->m_eff);
        add_num(x, "chi", d->chi);
        add_num(x, "mu_c", d->mu_c);
        add_num(x, "Tc_tilde", d->Tc_tilde);
        cJSON_AddItemToObject(x, "v_Q", tn(d->v_Q[0], d->v_Q[1]));
        cJSON_AddItemToObject(x, "impulse", tn(d->impulse[0], d->impulse[1]));
        add_num(x, "T_plus", d->T_plus);
        add_num(x, "l1", d->l1);
        add_num(x, "beta_deg", d->beta * 180.0 / 3.14159265358979323846);
        if (with_state) {
            cJSON *m = cJSON_AddArrayToObject(x, "M_eff_v");
            cJSON_AddItemToArray(m, pair(d->M_eff_v[0][0], d->M_eff_v[0][1]));
            cJSON_AddItemToArray(m, pair(d->M_eff_v[1][0], d->M_eff_v[1][1]));
        }
    }
    if (with_state && s->has_state) {
        sl_model m;
        sl_model_default(&m);
        cJSON *st = cJSON_AddObjectToObject(o, "state");
        cJSON *p = cJSON_AddObjectToObject(st, "points");
        cJSON *v = cJSON_AddObjectToObject(st, "velocities");
        for (int i = 0; i < SL_NPOINT; i++) {
            if (!(s->points_present & (1u << i)))
                continue;
            cJSON_AddItemToObject(p, m.point_name[i], pair(s->points[i][0], s->points[i][1]));
            cJSON_AddItemToObject(v, m.point_name[i],
                                  pair(s->velocities[i][0], s->velocities[i][1]));
        }
        add_num(o, "pre_impact_time", s->pre_impact_time);
        add_num(o, "toe_off", s->toe_off);
        add_num(o, "cop_onset", s->cop_onset);
        add_num(f, "t_active", s->has_force ? s->t_active : NAN);
        add_num(f, "impulse_y", s->has_force ? s->impulse_y : NAN);
        add_num(f, "body_weight_n", s->body_weight_n);
    }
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
