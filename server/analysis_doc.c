/* analysis_doc.c: the one JSON codec of an analysis (analysis_doc.h), used
 * by the API (http_ingest.c stores params and quality, http_trials.c and
 * http_strikes.c write strikes) and by `strikelab analyze` (cmd_analyze.c),
 * from the same records. docs/server.md "One analysis document" lists the
 * names and the decisions (plates 1-based, 12 significant digits, enums as
 * names, body mass and its source on top). */
#include "analysis_doc.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "events_json.h"
#include "jc_json.h"
#include "numfmt.h"
#include "strikelab/constants.h"

const char *sl_doc_axis_name(int axis) {
    return axis == 0 ? "x" : axis == 1 ? "y" : axis == 2 ? "z" : NULL;
}

/* a name from a closed list, "unknown" out of range */
static const char *pick(const char *const *names, int n, int i) {
    return i >= 0 && i < n ? names[i] : "unknown";
}

static void add_num(cJSON *o, const char *k, double v) {
    cJSON_AddItemToObject(o, k, sl_http_number(v));
}

static void add_int(cJSON *o, const char *k, double v) {
    cJSON_AddNumberToObject(o, k, v);
}

static void add_axis(cJSON *o, const char *k, int axis) {
    const char *n = sl_doc_axis_name(axis);
    if (n)
        cJSON_AddStringToObject(o, k, n);
    else
        cJSON_AddNullToObject(o, k);
}

static cJSON *pair(double a, double b) {
    cJSON *r = cJSON_CreateArray();
    cJSON_AddItemToArray(r, sl_http_number(a));
    cJSON_AddItemToArray(r, sl_http_number(b));
    return r;
}

static cJSON *inputs(int n, const char *const *name, const char *const *sha) {
    cJSON *in = cJSON_CreateArray();
    for (int i = 0; i < n; i++) {
        cJSON *x = cJSON_CreateObject();
        cJSON_AddStringToObject(x, "name", name[i]);
        cJSON_AddStringToObject(x, "sha256", sha[i]);
        cJSON_AddItemToArray(in, x);
    }
    return in;
}

cJSON *sl_doc_body_mass(double value, const char *source) {
    cJSON *o = cJSON_CreateObject();
    add_num(o, "value", value);
    cJSON_AddStringToObject(o, "source", source && *source ? source : "default");
    return o;
}

/* the names of the parameters' closed lists, by enum value (pipeline.h) */
const char *const sl_doc_kinematic_si[SL_DOC_NKSI] = {"never", "auto", "prefer"};
const char *const sl_doc_velocity_method[SL_DOC_NVEL] = {"prewindow", "polyfit", "naive"};
const char *const sl_doc_si_method[SL_DOC_NSIM] = {"extrapolate", "median", "first", "theil-sen"};
const char *const sl_doc_runner_model[SL_DOC_NRM] = {"auto", "table4", "measured"};

cJSON *sl_doc_params(const sl_analysis *a, const sl_doc_context *c) {
    const char *const *ksi = sl_doc_kinematic_si, *const *vm = sl_doc_velocity_method;
    const char *const *sim = sl_doc_si_method, *const *rmn = sl_doc_runner_model;
    const sl_pipeline_options *p = &a->options;
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "core_version", a->core_version);
    add_num(o, "kin_cutoff_hz", p->kin_cutoff_hz);
    add_num(o, "force_cutoff_hz", p->force_cutoff_hz);
    add_int(o, "filter_order", p->filter_order);
    cJSON_AddBoolToObject(o, "use_ssa", p->use_ssa);
    add_num(o, "force_threshold_n", p->force_threshold_n);
    add_num(o, "min_stance_s", p->min_stance_s);
    add_num(o, "max_stance_s", p->max_stance_s);
    cJSON_AddBoolToObject(o, "analyse_walking", p->analyse_walking);
    if (p->hide_upper_body) /* strikelab analyze --hide-upper-body: a validation run */
        cJSON_AddBoolToObject(o, "hide_upper_body", 1);
    cJSON_AddStringToObject(o, "kinematic_si", pick(ksi, SL_DOC_NKSI, p->kinematic_si));
    add_num(o, "belt_speed", p->belt_speed);
    add_axis(o, "vertical_axis", a->vertical_axis);
    add_axis(o, "progression_axis", a->progression_axis);
    add_int(o, "progression_sign", a->progression_sign);
    cJSON_AddStringToObject(o, "marker_map", a->map_name);
    add_num(o, "stated_si", p->stated_si);
    cJSON_AddStringToObject(o, "stated_pattern", p->stated_pattern);
    cJSON_AddStringToObject(o, "velocity_method", pick(vm, SL_DOC_NVEL, p->velocity_method));
    add_num(o, "vel_window_s", p->vel_window_s);
    cJSON_AddBoolToObject(o, "kinematic_fit", p->kinematic_fit);
    add_num(o, "max_gap_s", p->max_gap_s);
    add_num(o, "foot_vel_threshold", p->foot_vel_threshold);
    cJSON_AddStringToObject(o, "si_method", pick(sim, SL_DOC_NSIM, p->si_method));
    cJSON_AddStringToObject(o, "runner_model", pick(rmn, SL_DOC_NRM, p->runner_model));
    const char *nm[SL_MAX_INPUTS], *sh[SL_MAX_INPUTS];
    for (int i = 0; i < a->ninputs && i < SL_MAX_INPUTS; i++)
        nm[i] = a->input_name[i], sh[i] = a->input_sha256[i];
    cJSON_AddItemToObject(o, "inputs", inputs(a->ninputs, nm, sh));
    if (c && c->static_id) {
        cJSON *s = cJSON_AddObjectToObject(o, "static_trial");
        if (c->static_id > 0)
            add_int(s, "id", (double)c->static_id);
        else
            cJSON_AddNullToObject(s, "id");
        cJSON_AddItemToObject(s, "inputs", inputs(c->nstatic, c->static_name, c->static_sha256));
    } else {
        cJSON_AddNullToObject(o, "static_trial");
    }
    cJSON *m = cJSON_AddObjectToObject(o, "marker_map_used");
    if (c && c->map_source && c->map_source[0]) {
        cJSON_AddStringToObject(m, "source", c->map_source);
        if (c->map_id > 0)
            add_int(m, "id", (double)c->map_id);
        else
            cJSON_AddNullToObject(m, "id");
        cJSON_AddStringToObject(m, "name", c->map_name ? c->map_name : "");
    } else {
        cJSON_AddStringToObject(m, "source", "detected");
        cJSON_AddNullToObject(m, "id");
        cJSON_AddStringToObject(m, "name", a->marker_set[0] ? a->marker_set : a->map_name);
    }
    return o;
}

cJSON *sl_doc_quality(const sl_analysis *a, int has_static) {
    static const char *const st[] = {"ok", "gap_filled", "missing", "unmapped"};
    sl_model m;
    sl_model_default(&m);
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "source", a->source);
    cJSON_AddStringToObject(o, "format", a->format);
    add_num(o, "duration", a->duration);
    add_num(o, "point_rate", a->point_rate);
    add_int(o, "frames", (double)a->nframes);
    add_num(o, "force_rate", a->force_rate);
    add_int(o, "nplates", a->nplates);
    cJSON_AddBoolToObject(o, "axes_detected", a->axes_detected);
    cJSON_AddBoolToObject(o, "treadmill", a->treadmill);
    add_num(o, "body_mass", a->body_mass);
    /* runner model (runner) */
    cJSON_AddStringToObject(o, "body_mass_source", a->body_mass_source);
    add_num(o, "body_mass_grf", a->body_mass_grf);
    add_num(o, "body_mass_grf_sd", a->body_mass_grf_sd);
    add_int(o, "body_mass_strides", a->body_mass_strides);
    add_num(o, "belt_speed", a->belt_speed);
    cJSON_AddStringToObject(o, "belt_speed_source", a->belt_speed_source);
    add_num(o, "belt_speed_estimated", a->belt_speed_estimated);
    cJSON_AddStringToObject(o, "model_source", a->model_source);
    cJSON_AddStringToObject(o, "lengths_source", a->lengths_source);
    add_num(o, "fit_rms_given_mm", a->fit_rms_given_mm);
    /* the model the strikes were computed with, in the anthropometrics
     * shape: the what-if view re-evaluates a stored strike with it */
    cJSON *mod = sl_http_anthro_json(0, a->model_source, &a->model);
    cJSON_DeleteItemFromObjectCaseSensitive(mod, "subject_id");
    cJSON_AddItemToObject(o, "model", mod);
    /* the segment lengths the kinematics measured, beside the model's */
    cJSON *ms = cJSON_AddObjectToObject(o, "measured_segments");
    for (int sg = 0; sg < SL_NSEG; sg++) {
        cJSON *x = cJSON_AddObjectToObject(ms, m.seg_name[sg]);
        add_num(x, "length", a->measured_length[sg]);
        add_num(x, "length_3d", a->measured_length_3d[sg]);
        add_num(x, "spread", a->measured_spread[sg]);
        cJSON_AddBoolToObject(x, "robust", (a->lengths_robust >> sg) & 1u);
    }
    /* what the strikes' foot strike angles are relative to */
    cJSON_AddStringToObject(o, "fsa_reference", a->fsa_standing ? "standing" : "model_sole");
    if (a->fsa_standing)
        cJSON_AddItemToObject(
            o, "fsa_standing_deg",
            pair(a->fsa_standing_deg[SL_FOOT_LEFT], a->fsa_standing_deg[SL_FOOT_RIGHT]));
    else
        cJSON_AddNullToObject(o, "fsa_standing_deg");
    cJSON *pts = cJSON_AddObjectToObject(o, "points");
    for (int i = 0; i < SL_NPOINT; i++) {
        cJSON *x = cJSON_AddObjectToObject(pts, m.point_name[i]);
        cJSON_AddStringToObject(x, "status", pick(st, 4, a->point_status[i]));
        add_int(x, "gap_frames", a->point_gap_frames[i]);
        add_num(x, "rms_mm", a->rms_residual_mm[i]);
    }
    add_num(o, "rms_residual_total_mm", a->rms_residual_total_mm);
    /* each stage of the fit on its own: the legs, and the upper body on the
     * legs' hip (docs/pipeline.md, section 4) */
    add_num(o, "rms_residual_legs_mm", a->rms_residual_legs_mm);
    add_num(o, "rms_residual_upper_mm", a->rms_residual_upper_mm);
    /* the fit residual over the trial, frame by frame (about 100 frames) */
    cJSON *fs = cJSON_AddObjectToObject(o, "fit_series");
    cJSON *fst = cJSON_AddArrayToObject(fs, "t"), *fsr = cJSON_AddArrayToObject(fs, "rms_mm");
    for (int i = 0; i < a->nfit_series; i++) {
        cJSON_AddItemToArray(fst, sl_http_number(a->fit_series_t[i]));
        cJSON_AddItemToArray(fsr, sl_http_number(a->fit_series_mm[i]));
    }
    cJSON_AddStringToObject(o, "missing_labels", a->missing_labels);
    cJSON *vs = cJSON_AddObjectToObject(o, "variants_skipped");
    cJSON *ub = cJSON_AddObjectToObject(o, "upper_body_estimated");
    for (int v = 0; v < SL_NVARIANT; v++) {
        if (!a->variant_available[v])
            cJSON_AddStringToObject(vs, sl_pipeline_variant_name(v), a->variant_skipped[v]);
        if (a->upper_body_estimated[v])
            cJSON_AddStringToObject(ub, sl_pipeline_variant_name(v), a->variant_skipped[v]);
    }
    cJSON_AddStringToObject(o, "warnings", a->warnings);
    /* the same notes in plain words, each with the control that fixes it
     * (messages.c); the times of the document count from the first sample,
     * file_time0 is the file's own time of it */
    sl_http_msg_facts mf = {a->nframes, 0, has_static};
    cJSON_AddItemToObject(o, "messages", sl_http_messages(a->warnings, &mf));
    add_num(o, "file_time0", a->file_time0);
    sl_jc_json_add(o, a);
    /* gait (readers) */
    cJSON *g = cJSON_AddObjectToObject(o, "gait");
    cJSON_AddStringToObject(g, "class", sl_gait_name(a->gait));
    cJSON_AddStringToObject(g, "reason", a->gait_reason);
    add_num(g, "median_stance_s", a->gait_median_stance_s);
    add_int(g, "double_support", a->gait_double_support);
    add_int(g, "flight_phases", a->gait_flights);
    /* the events the file carries (C3D EVENT), beside the strikes found */
    cJSON_AddItemToObject(o, "file_events", sl_events_json(a->file_events, a->nfile_events));
    /* which way is up, by each kind of evidence (trial_gates.c) */
    cJSON *vq = cJSON_AddObjectToObject(o, "vertical");
    add_axis(vq, "markers", a->vertical_markers);
    add_axis(vq, "forces", a->vertical_forces);
    add_axis(vq, "static", a->vertical_static);
    cJSON_AddBoolToObject(vq, "conflict", a->vertical_conflict);
    cJSON_AddStringToObject(vq, "note", a->vertical_note);
    add_int(o, "implausible", a->nimplausible);
    return o;
}

void sl_doc_strike_from(sl_db_strike *d, const sl_strike *s) {
    memset(d, 0, sizeof *d);
    d->status = s->status;
    d->reason = s->reason;
    d->foot = s->foot;
    d->event_source = s->event_source;
    d->plate = s->plate;
    d->onset = s->onset;
    d->onset_frame = s->onset_frame;
    d->pre_impact_time = s->pre_impact_time;
    d->toe_off = s->toe_off;
    d->stance_time = s->stance_time;
    d->si = s->strike_index;
    d->si_sd = s->si_sd;
    d->si_source = s->si_source;
    d->si_raw = s->si_raw;
    d->si_lo = s->si_range[0];
    d->si_hi = s->si_range[1];
    d->pattern = s->pattern;
    d->cop_onset = s->cop_onset;
    d->has_force = s->has_force;
    d->has_transient = s->has_transient;
    d->body_weight_n = s->body_weight_n;
    d->F_imp = s->F_imp;
    d->t_imp = s->t_imp;
    d->loading_rate = s->loading_rate;
    d->avg_loading_rate = s->avg_loading_rate;
    d->active_peak = s->active_peak;
    d->t_active = s->t_active;
    d->impulse_y = s->impulse_y;
    d->points_present = s->points_present;
    memcpy(d->points, s->points, sizeof d->points);
    memcpy(d->velocities, s->velocities, sizeof d->velocities);
    d->has_state = 1; /* the database stores every strike's state */
    d->fit_rms_mm = s->fit_rms_mm;
    d->gates = s->gates;
    d->gate_text = s->gate_text;
    d->velocity_resolved = s->velocity_resolved;
    d->foot_strike_angle = s->foot_strike_angle;
    d->file_event_onset = s->file_event_onset;
    for (int v = 0; v < SL_DB_NVARIANT && v < SL_NVARIANT; v++) {
        sl_db_indicators *o = &d->ind[v];
        const sl_indicators *i = &s->ind[v];
        o->ok = s->variant_ok[v];
        o->reason = s->variant_reason[v];
        o->T = i->T;
        o->Tc = i->Tc;
        o->xi = i->xi;
        o->m_eff = i->m_eff;
        o->chi = i->chi;
        o->mu_c = i->mu_c;
        o->Tc_tilde = i->Tc_tilde;
        memcpy(o->v_Q, i->v_Q, sizeof o->v_Q);
        memcpy(o->impulse, i->impulse, sizeof o->impulse);
        memcpy(o->M_eff_v, i->M_eff_v, sizeof o->M_eff_v);
        o->T_plus = i->T_plus;
        o->l1 = i->l1;
        o->beta = i->beta;
        o->upper_body_estimated = s->upper_body_estimated[v];
        memcpy(o->range, s->ind_range[v], sizeof o->range);
    }
}

/* ---- strikes as text (the hot path of listings) ---------------------------- */

/* The values both writers of a strike (JSON, CSV) give, in one place. */
static const char *foot_name(int foot) {
    return foot == 0 ? "left" : foot == 1 ? "right" : "unknown";
}

static const char *pattern_of(const sl_db_strike *s) {
    return s->effective_pattern ? s->effective_pattern : s->pattern;
}

/* where variant v's upper body comes from (3seg, 2seg have none) */
static const char *upper_body_name(const sl_db_indicators *d, int v) {
    return d->upper_body_estimated ? "estimated" : v < 3 ? "measured" : "none";
}

/* the figures that depend on the pre-impact velocity (not_measured when it
 * is unresolved; m_eff and chi do not) */
static const char *const not_measured[] = {"T",        "Tc",  "xi",      "mu_c",
                                           "Tc_tilde", "v_Q", "impulse", "T_plus"};
#define NNOT_MEASURED (sizeof not_measured / sizeof not_measured[0])

static void put_lit(sl_http_text *t, const char *s) {
    sl_http_text_put(t, s, strlen(s));
}

/* A JSON string (NULL: ""): quotes, backslash and control characters escaped. */
static void put_str(sl_http_text *t, const char *s) {
    static const char hex[] = "0123456789abcdef";
    if (!s)
        s = "";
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

/* a string, or null when empty or absent (unknown, none) */
static void put_str_or_null(sl_http_text *t, const char *s) {
    if (s && *s)
        put_str(t, s);
    else
        sl_http_text_put(t, "null", 4);
}

static void put_num(sl_http_text *t, double v) {
    char b[32];
    if (!isfinite(v)) {
        sl_http_text_put(t, "null", 4);
        return;
    }
    sl_http_text_put(t, b, sl_numfmt(b, v));
}

static void put_int(sl_http_text *t, long long v) {
    char b[24], *o = b + sizeof b;
    unsigned long long u = v < 0 ? 0ull - (unsigned long long)v : (unsigned long long)v;
    do {
        *--o = (char)('0' + u % 10);
        u /= 10;
    } while (u);
    if (v < 0)
        *--o = '-';
    sl_http_text_put(t, o, (size_t)(b + sizeof b - o));
}

/* Literal text, keys and key-value pairs: the text is put together by the
 * compiler (one copy per key, no strlen). k and literals must be string
 * literals. */
#define PUT_LIT(t, lit) sl_http_text_put((t), "" lit, sizeof(lit) - 1)
#define KEY(t, k) PUT_LIT(t, ",\"" k "\":")
#define KV_NUM(t, k, v) (KEY(t, k), put_num((t), (v)))
#define KV_STR(t, k, v) (KEY(t, k), put_str((t), (v)))

static void put_pair(sl_http_text *t, double a, double b) {
    sl_http_text_put(t, "[", 1);
    put_num(t, a);
    sl_http_text_put(t, ",", 1);
    put_num(t, b);
    sl_http_text_put(t, "]", 1);
}

void sl_doc_strike_write(sl_http_text *t, const sl_db_strike *s, int with_state) {
    /* a stored strike's own record: where it is */
    if (s->id > 0) {
        PUT_LIT(t, "{\"id\":");
        put_int(t, (long long)s->id);
        KEY(t, "trial_id");
        put_int(t, (long long)s->trial_id);
        KEY(t, "subject_id");
        put_int(t, (long long)s->subject_id);
        KV_STR(t, "subject_code", s->subject_code);
        KV_STR(t, "condition", s->condition);
        KEY(t, "status");
    } else {
        PUT_LIT(t, "{\"status\":");
    }
    put_str(t, sl_strike_status_name(s->status)); /* "unknown" out of range */
    KEY(t, "reason");
    put_str_or_null(t, s->reason);
    KV_STR(t, "foot", foot_name(s->foot));
    KV_NUM(t, "onset", s->onset);
    KEY(t, "onset_frame");
    if (s->onset_frame >= 0)
        put_int(t, (long long)s->onset_frame);
    else
        PUT_LIT(t, "null");
    KV_STR(t, "event_source", sl_event_source_name(s->event_source));
    KEY(t, "plate");
    if (s->plate >= 0) /* 1-based, null: on no plate */
        put_int(t, s->plate + 1);
    else
        PUT_LIT(t, "null");
    KV_NUM(t, "si", s->si);
    KV_NUM(t, "si_sd", s->si_sd);
    const char *src = sl_si_source_name(s->si_source);
    KV_STR(t, "si_source", src ? src : "none");
    KEY(t, "si_measured");
    if (sl_si_source_measured(s->si_source))
        PUT_LIT(t, "true");
    else
        PUT_LIT(t, "false");
    KV_NUM(t, "si_raw", s->si_raw);
    KEY(t, "si_range");
    if (isfinite(s->si_lo) && isfinite(s->si_hi)) {
        PUT_LIT(t, "[");
        put_num(t, s->si_lo);
        PUT_LIT(t, ",");
        put_num(t, s->si_hi);
        PUT_LIT(t, "]");
    } else {
        PUT_LIT(t, "null");
    }
    KEY(t, "pattern");
    put_str_or_null(t, pattern_of(s));
    KEY(t, "measured_pattern");
    put_str_or_null(t, s->pattern);
    KEY(t, "label");
    if (s->label)
        put_str(t, s->label);
    else
        PUT_LIT(t, "null");
    KEY(t, "excluded");
    put_lit(t, s->excluded ? "true" : "false");
    KEY(t, "edited");
    put_lit(t, s->edited ? "true" : "false");
    /* plausibility gates (strikelab/gates.h): the failed ones' codes, their
     * reasons in words, the velocity flag, the user's acceptance */
    PUT_LIT(t, ",\"gates\":[");
    for (int g = 0, n = 0; g < SL_NGATE; g++)
        if ((s->gates >> g) & 1u) {
            if (n++)
                PUT_LIT(t, ",");
            put_str(t, sl_gate_name(g));
        }
    PUT_LIT(t, "]");
    KV_STR(t, "gate_text", s->gate_text ? s->gate_text : "");
    KEY(t, "velocity_resolved");
    put_lit(t, s->velocity_resolved < 0 ? "null" : s->velocity_resolved ? "true" : "false");
    KEY(t, "accepted");
    put_lit(t, s->accepted ? "true" : "false");
    PUT_LIT(t, ",\"force\":{\"F_imp\":");
    put_num(t, s->has_force ? s->F_imp : NAN);
    KV_NUM(t, "t_imp", s->has_force ? s->t_imp : NAN);
    KV_NUM(t, "loading_rate", s->has_force ? s->loading_rate : NAN);
    KV_NUM(t, "avg_loading_rate", s->has_force ? s->avg_loading_rate : NAN);
    KV_NUM(t, "stance_time", s->stance_time);
    KV_NUM(t, "active_peak", s->has_force ? s->active_peak : NAN);
    KEY(t, "has_transient");
    put_lit(t, s->has_transient ? "true" : "false");
    KV_NUM(t, "body_weight_n", s->body_weight_n);
    if (with_state) {
        KV_NUM(t, "t_active", s->has_force ? s->t_active : NAN);
        KV_NUM(t, "impulse_y", s->has_force ? s->impulse_y : NAN);
    }
    PUT_LIT(t, "}");
    KV_NUM(t, "fit_rms_mm", s->fit_rms_mm);
    KV_NUM(t, "foot_strike_angle_deg", s->foot_strike_angle); /* stored since migration 17 */
    KV_NUM(t, "file_event_onset", s->file_event_onset);
    PUT_LIT(t, ",\"indicators\":{");
    for (int v = 0; v < SL_DB_NVARIANT; v++) {
        const sl_db_indicators *d = &s->ind[v];
        if (v)
            PUT_LIT(t, ",");
        put_str(t, sl_pipeline_variant_name(v));
        if (!d->ok) {
            PUT_LIT(t, ":{\"Tc\":null");
            KV_STR(t, "reason", d->reason);
            PUT_LIT(t, "}");
            continue;
        }
        PUT_LIT(t, ":{\"T\":");
        put_num(t, d->T);
        KV_NUM(t, "Tc", d->Tc);
        KV_NUM(t, "xi", d->xi);
        KV_NUM(t, "m_eff", d->m_eff);
        KV_NUM(t, "chi", d->chi);
        KV_NUM(t, "mu_c", d->mu_c);
        KV_NUM(t, "Tc_tilde", d->Tc_tilde);
        PUT_LIT(t, ",\"v_Q\":{\"t\":");
        put_num(t, d->v_Q[0]);
        KV_NUM(t, "n", d->v_Q[1]);
        PUT_LIT(t, "},\"impulse\":{\"t\":");
        put_num(t, d->impulse[0]);
        KV_NUM(t, "n", d->impulse[1]);
        PUT_LIT(t, "}");
        KV_NUM(t, "T_plus", d->T_plus);
        KV_NUM(t, "l1", d->l1);
        KV_NUM(t, "beta_deg", d->beta * SL_DEG_PER_RAD);
        /* where the variant's upper body comes from (3seg, 2seg have none) */
        KV_STR(t, "upper_body", upper_body_name(d, v));
        if (d->upper_body_estimated) {
            static const char *const rq[] = {"Tc", "m_eff", "mu_c"};
            PUT_LIT(t, ",\"range\":{");
            for (int q = 0; q < 3; q++) {
                if (q)
                    PUT_LIT(t, ",");
                put_str(t, rq[q]);
                PUT_LIT(t, ":");
                put_pair(t, d->range[q][0], d->range[q][1]);
            }
            PUT_LIT(t, "}");
        }
        /* the pre-impact velocity unresolved (gate velocity_unresolved): the
         * figures that depend on it say so (m_eff and chi do not) */
        if (s->velocity_resolved == 0) {
            PUT_LIT(t, ",\"not_measured\":[");
            for (size_t k = 0; k < NNOT_MEASURED; k++) {
                if (k)
                    PUT_LIT(t, ",");
                put_str(t, not_measured[k]);
            }
            PUT_LIT(t, "]");
        }
        if (with_state) {
            PUT_LIT(t, ",\"M_eff_v\":[");
            put_pair(t, d->M_eff_v[0][0], d->M_eff_v[0][1]);
            PUT_LIT(t, ",");
            put_pair(t, d->M_eff_v[1][0], d->M_eff_v[1][1]);
            PUT_LIT(t, "]");
        }
        PUT_LIT(t, "}");
    }
    PUT_LIT(t, "}");
    if (with_state && s->has_state) {
        sl_model m;
        sl_model_default(&m);
        KV_NUM(t, "pre_impact_time", s->pre_impact_time);
        KV_NUM(t, "toe_off", s->toe_off);
        KV_NUM(t, "cop_onset", s->cop_onset);
        for (int k = 0; k < 2; k++) {
            put_lit(t, k == 0 ? ",\"state\":{\"points\":{" : ",\"velocities\":{");
            int first = 1;
            for (int i = 0; i < SL_NPOINT; i++) {
                if (!(s->points_present & (1u << i)))
                    continue;
                if (!first)
                    PUT_LIT(t, ",");
                first = 0;
                put_str(t, m.point_name[i]);
                PUT_LIT(t, ":");
                const double *p = k == 0 ? s->points[i] : s->velocities[i];
                put_pair(t, p[0], p[1]);
            }
            PUT_LIT(t, "}");
        }
        PUT_LIT(t, "}");
    }
    PUT_LIT(t, "}");
}

cJSON *sl_doc_strike_json(const sl_db_strike *s, int with_state) {
    sl_http_text t = {0};
    sl_doc_strike_write(&t, s, with_state);
    cJSON *o = t.oom ? NULL : cJSON_CreateRaw(t.buf);
    free(t.buf);
    return o;
}

/* ---- strikes as CSV (GET /export/strikes.csv, strikelab analyze --csv) ------ */

/* The one table of the CSV's columns. A column's name is the path of its
 * field in the strike row of GET /strikes (keys joined by ".", a pair's two
 * numbers .0 and .1); one row per strike and variant, `model` the variant's
 * key and `indicators.X` the field X of indicators[model]. The values are
 * the JSON's: numbers in sl_numfmt's 12 significant digits, plates 1-based,
 * enums by name, true / false, a list of codes joined by "|", null an empty
 * cell. docs/server.md "The strikes' CSV" has the table. */
#define SL_DOC_CSV_COLUMNS(X)                                                                      \
    X(ID, "id")                                                                                    \
    X(TRIAL_ID, "trial_id")                                                                        \
    X(SUBJECT_ID, "subject_id")                                                                    \
    X(SUBJECT_CODE, "subject_code")                                                                \
    X(CONDITION, "condition")                                                                      \
    X(STATUS, "status")                                                                            \
    X(REASON, "reason")                                                                            \
    X(FOOT, "foot")                                                                                \
    X(ONSET, "onset")                                                                              \
    X(ONSET_FRAME, "onset_frame")                                                                  \
    X(EVENT_SOURCE, "event_source")                                                                \
    X(PLATE, "plate")                                                                              \
    X(SI, "si")                                                                                    \
    X(SI_SD, "si_sd")                                                                              \
    X(SI_SOURCE, "si_source")                                                                      \
    X(SI_MEASURED, "si_measured")                                                                  \
    X(SI_RAW, "si_raw")                                                                            \
    X(SI_LO, "si_range.0")                                                                         \
    X(SI_HI, "si_range.1")                                                                         \
    X(PATTERN, "pattern")                                                                          \
    X(MEASURED_PATTERN, "measured_pattern")                                                        \
    X(LABEL, "label")                                                                              \
    X(EXCLUDED, "excluded")                                                                        \
    X(EDITED, "edited")                                                                            \
    X(GATES, "gates")                                                                              \
    X(GATE_TEXT, "gate_text")                                                                      \
    X(VELOCITY_RESOLVED, "velocity_resolved")                                                      \
    X(ACCEPTED, "accepted")                                                                        \
    X(F_IMP, "force.F_imp")                                                                        \
    X(T_IMP, "force.t_imp")                                                                        \
    X(LOADING_RATE, "force.loading_rate")                                                          \
    X(AVG_LOADING_RATE, "force.avg_loading_rate")                                                  \
    X(STANCE_TIME, "force.stance_time")                                                            \
    X(ACTIVE_PEAK, "force.active_peak")                                                            \
    X(HAS_TRANSIENT, "force.has_transient")                                                        \
    X(BODY_WEIGHT_N, "force.body_weight_n")                                                        \
    X(FIT_RMS_MM, "fit_rms_mm")                                                                    \
    X(FOOT_STRIKE_ANGLE_DEG, "foot_strike_angle_deg")                                              \
    X(FILE_EVENT_ONSET, "file_event_onset")                                                        \
    X(MODEL, "model")                                                                              \
    X(I_T, "indicators.T")                                                                         \
    X(I_TC, "indicators.Tc")                                                                       \
    X(I_XI, "indicators.xi")                                                                       \
    X(I_M_EFF, "indicators.m_eff")                                                                 \
    X(I_CHI, "indicators.chi")                                                                     \
    X(I_MU_C, "indicators.mu_c")                                                                   \
    X(I_TC_TILDE, "indicators.Tc_tilde")                                                           \
    X(I_VQ_T, "indicators.v_Q.t")                                                                  \
    X(I_VQ_N, "indicators.v_Q.n")                                                                  \
    X(I_IMPULSE_T, "indicators.impulse.t")                                                         \
    X(I_IMPULSE_N, "indicators.impulse.n")                                                         \
    X(I_T_PLUS, "indicators.T_plus")                                                               \
    X(I_L1, "indicators.l1")                                                                       \
    X(I_BETA_DEG, "indicators.beta_deg")                                                           \
    X(I_UPPER_BODY, "indicators.upper_body")                                                       \
    X(I_TC_LO, "indicators.range.Tc.0")                                                            \
    X(I_TC_HI, "indicators.range.Tc.1")                                                            \
    X(I_M_EFF_LO, "indicators.range.m_eff.0")                                                      \
    X(I_M_EFF_HI, "indicators.range.m_eff.1")                                                      \
    X(I_MU_C_LO, "indicators.range.mu_c.0")                                                        \
    X(I_MU_C_HI, "indicators.range.mu_c.1")                                                        \
    X(I_NOT_MEASURED, "indicators.not_measured")                                                   \
    X(I_REASON, "indicators.reason")

#define SL_DOC_COL_ENUM(id, name) COL_##id,
#define SL_DOC_COL_NAME(id, name) name,
enum sl_doc_csv_column { SL_DOC_CSV_COLUMNS(SL_DOC_COL_ENUM) SL_DOC_NCOL };
static const char *const csv_names[SL_DOC_NCOL] = {SL_DOC_CSV_COLUMNS(SL_DOC_COL_NAME)};

/* A text cell: quoted when it holds a comma, quote or line break; a leading
 * = + - @ is prefixed with ' so a spreadsheet does not run it as a formula. */
static void csv_str(sl_http_text *t, const char *s) {
    if (!s)
        return;
    int quote = strpbrk(s, ",\"\n\r") != NULL;
    if (quote)
        PUT_LIT(t, "\"");
    if (*s == '=' || *s == '+' || *s == '-' || *s == '@')
        PUT_LIT(t, "'");
    const char *run = s;
    for (; *s; s++)
        if (*s == '"') {
            sl_http_text_put(t, run, (size_t)(s - run + 1));
            PUT_LIT(t, "\"");
            run = s + 1;
        }
    sl_http_text_put(t, run, (size_t)(s - run));
    if (quote)
        PUT_LIT(t, "\"");
}

static void csv_num(sl_http_text *t, double v) {
    char b[SL_NUMFMT_BUF];
    if (isfinite(v))
        sl_http_text_put(t, b, sl_numfmt(b, v));
}

static void csv_bool(sl_http_text *t, int v) {
    put_lit(t, v ? "true" : "false");
}

static void csv_gates(sl_http_text *t, unsigned gates) {
    for (int g = 0, n = 0; g < SL_NGATE; g++)
        if ((gates >> g) & 1u) {
            if (n++)
                PUT_LIT(t, "|");
            put_lit(t, sl_gate_name(g));
        }
}

void sl_doc_csv_header(sl_http_text *t) {
    for (int c = 0; c < SL_DOC_NCOL; c++) {
        if (c)
            PUT_LIT(t, ",");
        put_lit(t, csv_names[c]);
    }
    PUT_LIT(t, "\n");
}

/* One cell of the row of strike s and variant v: the value sl_doc_strike_write
 * writes at the column's path (the same expressions), empty for null. */
static void csv_cell(sl_http_text *t, int col, const sl_db_strike *s, int v) {
    const sl_db_indicators *d = &s->ind[v];
    int upper = d->ok && d->upper_body_estimated;
    int stored = s->id > 0; /* the record's own fields: a stored strike's only */
    switch ((enum sl_doc_csv_column)col) {
    case COL_ID:
    case COL_TRIAL_ID:
    case COL_SUBJECT_ID:
        if (stored)
            put_int(t, col == COL_ID         ? (long long)s->id
                       : col == COL_TRIAL_ID ? (long long)s->trial_id
                                             : (long long)s->subject_id);
        break;
    case COL_SUBJECT_CODE:
        if (stored)
            csv_str(t, s->subject_code);
        break;
    case COL_CONDITION:
        if (stored)
            csv_str(t, s->condition);
        break;
    case COL_STATUS:
        csv_str(t, sl_strike_status_name(s->status));
        break;
    case COL_REASON:
        csv_str(t, s->reason);
        break;
    case COL_FOOT:
        csv_str(t, foot_name(s->foot));
        break;
    case COL_ONSET:
        csv_num(t, s->onset);
        break;
    case COL_ONSET_FRAME:
        if (s->onset_frame >= 0)
            put_int(t, (long long)s->onset_frame);
        break;
    case COL_EVENT_SOURCE:
        csv_str(t, s->event_source ? "kinematic" : "force");
        break;
    case COL_PLATE:
        if (s->plate >= 0)
            put_int(t, s->plate + 1);
        break;
    case COL_SI:
        csv_num(t, s->si);
        break;
    case COL_SI_SD:
        csv_num(t, s->si_sd);
        break;
    case COL_SI_SOURCE: {
        const char *src = sl_si_source_name(s->si_source);
        csv_str(t, src ? src : "none");
        break;
    }
    case COL_SI_MEASURED:
        csv_bool(t, sl_si_source_measured(s->si_source));
        break;
    case COL_SI_RAW:
        csv_num(t, s->si_raw);
        break;
    case COL_SI_LO:
    case COL_SI_HI:
        if (isfinite(s->si_lo) && isfinite(s->si_hi))
            csv_num(t, col == COL_SI_LO ? s->si_lo : s->si_hi);
        break;
    case COL_PATTERN:
        csv_str(t, pattern_of(s));
        break;
    case COL_MEASURED_PATTERN:
        csv_str(t, s->pattern);
        break;
    case COL_LABEL:
        csv_str(t, s->label);
        break;
    case COL_EXCLUDED:
        csv_bool(t, s->excluded);
        break;
    case COL_EDITED:
        csv_bool(t, s->edited);
        break;
    case COL_GATES:
        csv_gates(t, s->gates);
        break;
    case COL_GATE_TEXT:
        csv_str(t, s->gate_text);
        break;
    case COL_VELOCITY_RESOLVED:
        if (s->velocity_resolved >= 0)
            csv_bool(t, s->velocity_resolved);
        break;
    case COL_ACCEPTED:
        csv_bool(t, s->accepted);
        break;
    case COL_F_IMP:
        csv_num(t, s->has_force ? s->F_imp : NAN);
        break;
    case COL_T_IMP:
        csv_num(t, s->has_force ? s->t_imp : NAN);
        break;
    case COL_LOADING_RATE:
        csv_num(t, s->has_force ? s->loading_rate : NAN);
        break;
    case COL_AVG_LOADING_RATE:
        csv_num(t, s->has_force ? s->avg_loading_rate : NAN);
        break;
    case COL_STANCE_TIME:
        csv_num(t, s->stance_time);
        break;
    case COL_ACTIVE_PEAK:
        csv_num(t, s->has_force ? s->active_peak : NAN);
        break;
    case COL_HAS_TRANSIENT:
        csv_bool(t, s->has_transient);
        break;
    case COL_BODY_WEIGHT_N:
        csv_num(t, s->body_weight_n);
        break;
    case COL_FIT_RMS_MM:
        csv_num(t, s->fit_rms_mm);
        break;
    case COL_FOOT_STRIKE_ANGLE_DEG:
        csv_num(t, s->foot_strike_angle);
        break;
    case COL_FILE_EVENT_ONSET:
        csv_num(t, s->file_event_onset);
        break;
    case COL_MODEL:
        csv_str(t, sl_pipeline_variant_name(v));
        break;
    case COL_I_T:
        csv_num(t, d->ok ? d->T : NAN);
        break;
    case COL_I_TC:
        csv_num(t, d->ok ? d->Tc : NAN);
        break;
    case COL_I_XI:
        csv_num(t, d->ok ? d->xi : NAN);
        break;
    case COL_I_M_EFF:
        csv_num(t, d->ok ? d->m_eff : NAN);
        break;
    case COL_I_CHI:
        csv_num(t, d->ok ? d->chi : NAN);
        break;
    case COL_I_MU_C:
        csv_num(t, d->ok ? d->mu_c : NAN);
        break;
    case COL_I_TC_TILDE:
        csv_num(t, d->ok ? d->Tc_tilde : NAN);
        break;
    case COL_I_VQ_T:
    case COL_I_VQ_N:
        csv_num(t, d->ok ? d->v_Q[col - COL_I_VQ_T] : NAN);
        break;
    case COL_I_IMPULSE_T:
    case COL_I_IMPULSE_N:
        csv_num(t, d->ok ? d->impulse[col - COL_I_IMPULSE_T] : NAN);
        break;
    case COL_I_T_PLUS:
        csv_num(t, d->ok ? d->T_plus : NAN);
        break;
    case COL_I_L1:
        csv_num(t, d->ok ? d->l1 : NAN);
        break;
    case COL_I_BETA_DEG:
        csv_num(t, d->ok ? d->beta * SL_DEG_PER_RAD : NAN);
        break;
    case COL_I_UPPER_BODY:
        if (d->ok)
            csv_str(t, upper_body_name(d, v));
        break;
    case COL_I_TC_LO:
    case COL_I_TC_HI:
    case COL_I_M_EFF_LO:
    case COL_I_M_EFF_HI:
    case COL_I_MU_C_LO:
    case COL_I_MU_C_HI:
        if (upper) {
            int k = col - COL_I_TC_LO;
            csv_num(t, d->range[k / 2][k % 2]);
        }
        break;
    case COL_I_NOT_MEASURED:
        for (size_t k = 0; d->ok && s->velocity_resolved == 0 && k < NNOT_MEASURED; k++) {
            if (k)
                PUT_LIT(t, "|");
            put_lit(t, not_measured[k]);
        }
        break;
    case COL_I_REASON:
        if (!d->ok)
            csv_str(t, d->reason);
        break;
    case SL_DOC_NCOL:
        break;
    }
}

void sl_doc_csv_strike(sl_http_text *t, const sl_db_strike *s) {
    for (int v = 0; v < SL_DB_NVARIANT; v++) {
        for (int c = 0; c < SL_DOC_NCOL; c++) {
            if (c)
                PUT_LIT(t, ",");
            csv_cell(t, c, s, v);
        }
        PUT_LIT(t, "\n");
    }
}
