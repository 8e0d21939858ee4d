/* stage_read.c: the first stage of an analysis. It checks what the caller
 * gave (the model is the standard 13-point one and valid, the options are in
 * range, the trial has points or plates at sane rates), fills the summary of
 * the trial in the analysis (rates, frames, duration, the reader's warnings)
 * with every field a later stage may leave unset, and chooses the marker map
 * (the caller's, else the best built-in marker set, jc_sets.c). It computes
 * nothing from the data. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "contacts.h"
#include "pipeline_internal.h"
#include "strikelab/jc.h"

/* Rates outside these ranges are not a motion-capture or force-plate
 * recording (Hz); they also bound every window and buffer of the stages. */
#define SL_PIPE_MIN_RATE_HZ 1.0
#define SL_PIPE_MAX_POINT_RATE_HZ 20000.0
#define SL_PIPE_MAX_FORCE_RATE_HZ 200000.0
/* the pre-contact window is at most this long (s) */
#define SL_PIPE_MAX_VEL_WINDOW_S 2.0
/* a belt faster than this (m/s) is an input error */
#define SL_PIPE_MAX_BELT_SPEED 30.0
/* the only filter order implemented: a 2nd-order section run forward and
 * backward */
#define SL_PIPE_FILTER_ORDER 4

/* SL_EINVAL unless the options are in range. */
static int check_options(const sl_pipeline_options *o, sl_error *err) {
    if (!(o->kin_cutoff_hz > 0) ||
        !(o->force_cutoff_hz >= 0 || o->force_cutoff_hz == SL_FORCE_CUTOFF_AUTO) ||
        !(o->force_threshold_n > 0) ||
        !(o->vel_window_s > 0 && o->vel_window_s <= SL_PIPE_MAX_VEL_WINDOW_S) ||
        !(o->min_stance_s >= 0) || !(o->max_stance_s > o->min_stance_s) || !(o->max_gap_s >= 0) ||
        o->velocity_method < 0 || o->velocity_method > 2 || o->kinematic_si < 0 ||
        o->kinematic_si > 2 ||
        (!isnan(o->stated_si) && !(o->stated_si >= 0 && o->stated_si <= 1)) ||
        (isfinite(o->belt_speed) && fabs(o->belt_speed) > SL_PIPE_MAX_BELT_SPEED))
        return sl_error_set(err, SL_EINVAL, "options",
                            "pipeline options out of range (cut-offs > 0, threshold > 0, "
                            "window 0..2 s, stated SI 0..1, belt speed |v| <= 30 m/s)");
    if (o->filter_order != SL_PIPE_FILTER_ORDER)
        return sl_error_set(err, SL_EINVAL, "filter_order",
                            "only the 4th-order zero-lag Butterworth (2nd order run twice) is "
                            "implemented");
    /* every other option that selects a method or an axis: a value out of
     * its list would be ignored or fall back silently later */
    if (o->si_method < SL_SIM_EXTRAPOLATE || o->si_method > SL_SIM_THEIL_SEN)
        return sl_error_set(err, SL_EINVAL, "si_method",
                            "unknown SI method %d (0 extrapolate, 1 median, 2 first, 3 Theil-Sen)",
                            o->si_method);
    if (o->runner_model < SL_RM_AUTO || o->runner_model > SL_RM_MEASURED)
        return sl_error_set(err, SL_EINVAL, "runner_model",
                            "unknown runner model mode %d (0 auto, 1 given, 2 measured)",
                            o->runner_model);
    if (o->model_origin < SL_MO_TABLE4 || o->model_origin > SL_MO_ENTERED)
        return sl_error_set(err, SL_EINVAL, "model_origin", "unknown model origin %d",
                            o->model_origin);
    if (o->kin_event_method != SL_KEV_SOLE && o->kin_event_method != SL_KEV_FVA)
        return sl_error_set(err, SL_EINVAL, "kin_event_method",
                            "unknown kinematic event method %d (0 sole, 1 foot velocity)",
                            o->kin_event_method);
    if (o->sex != SL_SEX_MALE && o->sex != SL_SEX_FEMALE)
        return sl_error_set(err, SL_EINVAL, "sex", "sex must be 0 (male) or 1 (female), not %d",
                            o->sex);
    if (o->vertical_axis < -1 || o->vertical_axis > 2 || o->progression_axis < -1 ||
        o->progression_axis > 2 || o->progression_sign < -1 || o->progression_sign > 1 ||
        (o->vertical_axis >= 0 && o->vertical_axis == o->progression_axis))
        return sl_error_set(err, SL_EINVAL, "vertical_axis",
                            "axes must be -1 (from the data) or 0 X, 1 Y, 2 Z, the progression "
                            "axis not the vertical one, the progression sign -1, 0 or +1");
    if (o->ssa_window < 0 || o->ssa_components < 0 || !(o->foot_vel_threshold > 0))
        return sl_error_set(err, SL_EINVAL, "ssa_window",
                            "the SSA window and components must be 0 (default) or positive, the "
                            "foot velocity threshold positive");
    if (o->stated_pattern[0] && strcmp(o->stated_pattern, "RFS") &&
        strcmp(o->stated_pattern, "MFS") && strcmp(o->stated_pattern, "FFS"))
        return sl_error_set(err, SL_EINVAL, "stated_pattern",
                            "the stated pattern must be RFS, MFS or FFS");
    return SL_OK;
}

/* The cut-offs against the trial's rates: a low-pass at or above the
 * Nyquist frequency (half the rate) is no filter at all, so it is refused
 * rather than run (the filter would fail, and the analysis would go on with
 * unfiltered data under a cut-off it did not apply). The default force
 * cut-off (SL_FORCE_CUTOFF_AUTO) is 50 Hz, or no force filter where the
 * plates' Nyquist frequency is at or below it (a note says so). */
static int check_cutoffs(sl_pipe_ctx *c, sl_analysis *out, sl_error *err) {
    const sl_trial *t = c->t;
    if (c->has_kin && !(c->o.kin_cutoff_hz < 0.5 * t->point_rate))
        return sl_error_set(err, SL_EINVAL, "kin_cutoff_hz",
                            "the points' filter cut-off %g Hz is at or above the Nyquist frequency "
                            "%g Hz of the %g Hz markers: give a cut-off below %g Hz",
                            c->o.kin_cutoff_hz, 0.5 * t->point_rate, t->point_rate,
                            0.5 * t->point_rate);
    if (c->o.force_cutoff_hz == SL_FORCE_CUTOFF_AUTO) {
        c->o.force_cutoff_hz = SL_FORCE_CUTOFF_DEFAULT_HZ;
        if (c->has_force && !(SL_FORCE_CUTOFF_DEFAULT_HZ < 0.5 * t->force_rate)) {
            c->o.force_cutoff_hz = 0;
            char msg[200];
            snprintf(msg, sizeof msg,
                     "forces at %g Hz: their Nyquist frequency %g Hz is at or below the default "
                     "%g Hz cut-off, so they are not filtered",
                     t->force_rate, 0.5 * t->force_rate, SL_FORCE_CUTOFF_DEFAULT_HZ);
            sl_pipe_append(out->warnings, sizeof out->warnings, msg);
        }
    } else if (c->has_force && c->o.force_cutoff_hz > 0 &&
               !(c->o.force_cutoff_hz < 0.5 * t->force_rate)) {
        return sl_error_set(err, SL_EINVAL, "force_cutoff_hz",
                            "the forces' filter cut-off %g Hz is at or above the Nyquist frequency "
                            "%g Hz of the %g Hz plates: give a cut-off below %g Hz, or 0 for no "
                            "force filter",
                            c->o.force_cutoff_hz, 0.5 * t->force_rate, t->force_rate,
                            0.5 * t->force_rate);
    }
    return SL_OK;
}

/* What the trial holds: c->has_kin, c->has_force; an error if its rates are
 * not a recording's or it holds nothing. */
static int check_trial(sl_pipe_ctx *c, const sl_trial *t, sl_error *err) {
    c->has_kin = t->npoints > 0 && t->nframes > 0 && t->point_rate > 0 && t->xyz;
    c->has_force = t->nplates > 0 && t->nforce > 0 && t->force_rate > 0 && t->plates;
    if (c->has_kin &&
        !(t->point_rate >= SL_PIPE_MIN_RATE_HZ && t->point_rate <= SL_PIPE_MAX_POINT_RATE_HZ))
        return sl_error_set(err, SL_ERANGE, "point_rate",
                            "%s: point rate %g Hz is outside 1..20000 Hz", t->source,
                            t->point_rate);
    if (c->has_force &&
        !(t->force_rate >= SL_PIPE_MIN_RATE_HZ && t->force_rate <= SL_PIPE_MAX_FORCE_RATE_HZ))
        return sl_error_set(err, SL_ERANGE, "force_rate",
                            "%s: force rate %g Hz is outside 1..200000 Hz", t->source,
                            t->force_rate);
    if (!c->has_kin && !c->has_force)
        return sl_error_set(err, SL_ENODATA, t->source,
                            "%s holds neither points nor force plates: nothing to analyse",
                            t->source[0] ? t->source : "the trial");
    return SL_OK;
}

/* The trial's summary, and every field of out that a later stage may not
 * reach set to its "not computed" value. */
static void init_summary(sl_pipe_ctx *c, sl_analysis *out) {
    const sl_trial *t = c->t;
    snprintf(out->core_version, sizeof out->core_version, "%s", sl_core_version());
    snprintf(out->source, sizeof out->source, "%s", t->source);
    snprintf(out->format, sizeof out->format, "%s", t->format);
    out->point_rate = c->has_kin ? t->point_rate : 0;
    out->nframes = c->has_kin ? t->nframes : 0;
    out->file_time0 = isfinite(t->time0) ? t->time0 : 0;
    out->force_rate = c->has_force ? t->force_rate : 0;
    out->nplates = c->has_force ? t->nplates : 0;
    out->duration = c->has_kin ? (double)(t->nframes - 1) / t->point_rate
                               : (double)(t->nforce - 1) / t->force_rate;
    out->body_mass = c->given->body_mass;
    out->warnings[0] = 0;
    if (t->warnings[0]) /* the reader's: frames missing, plates dropped */
        sl_pipe_append(out->warnings, sizeof out->warnings, t->warnings);
    c->belt = isfinite(c->o.belt_speed)  ? c->o.belt_speed
              : isfinite(t->belt_speed) ? t->belt_speed
                                        : 0.0;
    out->belt_speed = c->belt;
    out->treadmill = c->belt != 0.0;
    out->rms_residual_total_mm = NAN;
    out->rms_residual_legs_mm = NAN;
    out->rms_residual_upper_mm = NAN;
    out->fit_rms_given_mm = NAN;
    memset(out->point_gap_frames, 0, sizeof out->point_gap_frames);
    memset(out->variant_skipped, 0, sizeof out->variant_skipped);
    memset(out->missing_labels, 0, sizeof out->missing_labels);
    out->axes_detected = 0;
    for (int p = 0; p < SL_NPOINT; p++) {
        out->rms_residual_mm[p] = NAN;
        out->point_status[p] = SL_PT_UNMAPPED;
    }
    memset(out->marker_set, 0, sizeof out->marker_set);
    memset(out->jc_warnings, 0, sizeof out->jc_warnings);
    memset(out->static_source, 0, sizeof out->static_source);
    memset(out->hip_regression, 0, sizeof out->hip_regression);
    memset(out->variant_estimated, 0, sizeof out->variant_estimated);
    out->marker_set_labels = out->marker_set_size = 0;
    out->estimated_points = 0;
    for (int p = 0; p < SL_NPOINT; p++) {
        out->point_method[p] = SL_JC_MISSING;
        out->jc_residual_mm[p] = NAN;
    }
}

/* The static trial if it has points, and the marker map: the caller's, or
 * the built-in set that maps the most of the trial's labels. */
static int choose_map(sl_pipe_ctx *c, sl_analysis *out, sl_error *err) {
    int rc = SL_OK;
    if (c->st && !(c->st->npoints > 0 && c->st->nframes > 0 && c->st->xyz)) {
        sl_pipe_append(out->jc_warnings, sizeof out->jc_warnings,
                       "the static trial has no points: not used");
        c->st = NULL;
    }
    if (c->st)
        snprintf(out->static_source, sizeof out->static_source, "%s", c->st->source);
    if (!c->o.have_map) {
        int set = -1;
        if (c->has_kin)
            sl_jc_auto(&c->o.map, c->t, c->st, &set, &out->marker_set_labels, out->jc_warnings,
                       sizeof out->jc_warnings);
        else
            rc = sl_map_preset(&c->o.map, "joint-centres", err);
        if (rc)
            return rc;
        if (set >= 0) {
            snprintf(out->marker_set, sizeof out->marker_set, "%s", sl_jc_set_name(set));
            out->marker_set_size = sl_jc_set_size(set);
        }
    }
    c->o.have_map = 1;
    if (c->o.hide_upper_body) {
        /* the upper body hidden: its points unmapped, so nothing downstream
         * (joint centres, the runner's lengths, gates, variants) sees them */
        for (int p = 0; p < SL_NPOINT; p++)
            if (SL_UB_POINTS & (1u << p))
                memset(&c->o.map.point[p], 0, sizeof c->o.map.point[p]);
        sl_pipe_append(out->jc_warnings, sizeof out->jc_warnings,
                       "upper-body markers hidden on request (hide_upper_body): the "
                       "shoulder, head, elbow and hand points are not used");
    }
    snprintf(out->map_name, sizeof out->map_name, "%s", c->o.map.name);
    for (int p = 0; p < SL_NPOINT; p++) {
        int k = c->o.map.point[p].kind;
        if (k == SL_MAP_HIP_BELL || k == SL_MAP_HIP_HARRINGTON)
            snprintf(out->hip_regression, sizeof out->hip_regression, "%s",
                     k == SL_MAP_HIP_BELL ? "bell1990" : "harrington2007");
    }
    return rc;
}

int sl_pipe_read(sl_pipe_ctx *c, sl_analysis *out, const sl_trial *t, const sl_trial *st,
                 const sl_model *m, const sl_pipeline_options *opt, sl_error *err) {
    memset(c, 0, sizeof *c);
    c->vdata = -1;
    c->vstated = opt && opt->vertical_axis >= 0;
    c->t = t;
    c->st = st;
    c->given = c->m = m;
    if (opt)
        c->o = *opt;
    else
        sl_pipeline_options_default(&c->o);
    int rc = sl_model_validate(m, err);
    if (rc)
        return rc;
    if (m->nseg != SL_NSEG || m->npoint != SL_NPOINT)
        return sl_error_set(err, SL_EINVAL, "model",
                            "the pipeline needs the standard 13-point model");
    rc = check_options(&c->o, err);
    if (!rc)
        rc = check_trial(c, t, err);
    if (rc)
        return rc;
    init_summary(c, out);
    rc = check_cutoffs(c, out, err);
    if (rc)
        return rc;
    /* user-given contacts (contacts.c): checked against the trial */
    rc = sl_pipe_contacts_check(&c->o, c->has_force ? t->nplates : 0, out->duration, err);
    if (rc)
        return rc;
    rc = choose_map(c, out, err);
    if (rc)
        return rc;
    if (c->has_kin) {
        c->nf = t->nframes;
        c->rate = t->point_rate;
    }
    return SL_OK;
}
