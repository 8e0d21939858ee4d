/* pipeline.c: from an sl_trial to analysed strikes (trials.md, steps 1-6),
 * as a list of stages over one context and one scratch arena, the way
 * MuJoCo's mj_forward lists its stages: read, arena, joint centres, axes,
 * model, fit, events, filter, force indices, pre-impact state, indicators,
 * quality. Each stage is a file of its own (pipeline_internal.h lists them);
 * this file holds the list, the options' defaults and the analysis' small
 * bookkeeping. docs/pipeline.md, "How the pipeline is organised". */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pipeline_internal.h"
#include "strikelab/lists.h"
#include "strikelab/sha256.h"

static const char *const variant_names[SL_NVARIANT] = {SL_LIST_VARIANT(SL_LIST_AT)};

const char *sl_pipeline_variant_name(int v) {
    return v >= 0 && v < SL_NVARIANT ? variant_names[v] : NULL;
}

const char *sl_strike_status_name(int status) {
    static const char *const n[] = {SL_LIST_STRIKE_STATUS(SL_LIST_AT)};
    return status >= 0 && status < (int)(sizeof n / sizeof n[0]) ? n[status] : "unknown";
}

/* the defaults, as pipeline.h states them */
void sl_pipeline_options_default(sl_pipeline_options *o) {
    memset(o, 0, sizeof *o);
    o->kin_cutoff_hz = 10.0;
    o->force_cutoff_hz = SL_FORCE_CUTOFF_AUTO;
    o->filter_order = 4;
    o->force_threshold_n = 20.0;
    o->min_stance_s = 0.08;
    o->max_stance_s = 3.0;
    o->belt_speed = NAN;
    o->vertical_axis = -1;
    o->progression_axis = -1;
    o->progression_sign = 0;
    o->stated_si = NAN;
    o->velocity_method = SL_VEL_PREWINDOW;
    o->vel_window_s = 0.15;
    o->kinematic_fit = 1;
    o->max_gap_s = 0.1;
    o->foot_vel_threshold = 0.2;
    o->kinematic_si = SL_KSI_AUTO;
}

void sl_analysis_init(sl_analysis *a) {
    memset(a, 0, sizeof *a);
}

void sl_analysis_free(sl_analysis *a) {
    if (!a)
        return;
    free(a->strikes);
    a->strikes = NULL;
    a->nstrikes = 0;
}

int sl_analysis_add_input(sl_analysis *a, const char *name, const uint8_t *data, size_t n,
                          sl_error *err) {
    if (a->ninputs >= SL_MAX_INPUTS)
        return sl_error_set(err, SL_ERANGE, "files", "at most %d files make one trial",
                            SL_MAX_INPUTS);
    snprintf(a->input_name[a->ninputs], sizeof a->input_name[0], "%s", name ? name : "");
    sl_sha256_hex(a->input_sha256[a->ninputs], data, n);
    a->ninputs++;
    return SL_OK;
}

int sl_analysis_add_input_sha256(sl_analysis *a, const char *name, const char sha256_hex[65],
                                 sl_error *err) {
    if (a->ninputs >= SL_MAX_INPUTS)
        return sl_error_set(err, SL_ERANGE, "files", "at most %d files make one trial",
                            SL_MAX_INPUTS);
    if (!sha256_hex || strlen(sha256_hex) != 64)
        return sl_error_set(err, SL_EINVAL, "sha256", "an input's SHA-256 is 64 hex digits");
    snprintf(a->input_name[a->ninputs], sizeof a->input_name[0], "%s", name ? name : "");
    memcpy(a->input_sha256[a->ninputs], sha256_hex, 65);
    a->ninputs++;
    return SL_OK;
}

const char *sl_si_source_name(int source) {
    static const char *const n[] = {SL_LIST_SI_SOURCE(SL_LIST_AT)};
    return source >= 0 && source < (int)(sizeof n / sizeof n[0]) ? n[source] : NULL;
}

const char *sl_event_source_name(int source) {
    static const char *const n[] = {SL_LIST_EVENT_SOURCE(SL_LIST_AT)};
    return source >= 0 && source < (int)(sizeof n / sizeof n[0]) ? n[source] : NULL;
}

int sl_si_source_measured(int source) {
    return source == SL_SI_COP || source == SL_SI_FSA_STATIC || source == SL_SI_FSA_TRIAL;
}

void sl_pipe_append(char *buf, size_t n, const char *msg) {
    size_t l = strlen(buf);
    if (l + 3 < n)
        snprintf(buf + l, n - l, "%s%s", l ? "; " : "", msg);
}

int sl_pipeline_analyze(sl_analysis *out, const sl_trial *t, const sl_model *m,
                        const sl_pipeline_options *opt, sl_error *err) {
    return sl_pipeline_analyze_with_static(out, t, NULL, m, opt, err);
}

int sl_pipeline_analyze_with_static(sl_analysis *out, const sl_trial *t, const sl_trial *st,
                                    const sl_model *m, const sl_pipeline_options *opt,
                                    sl_error *err) {
    sl_pipe_ctx c;
    sl_pipe_ws w;
    memset(&w, 0, sizeof w);
    sl_analysis_free(out);
    int rc = sl_pipe_read(&c, out, t, st, m, opt, err); /* check the inputs, summary, map */
    if (!rc)
        rc = sl_pipe_ws_alloc(&w, &c, err); /* the scratch arena, once */
    if (!rc)
        rc = sl_pipe_joint_centres(&c, &w, out, err); /* points from the markers, gaps */
    if (!rc)
        rc = sl_pipe_axes(&c, &w, out, err); /* lab axes, sagittal points */
    if (!rc)
        rc = sl_pipe_model(&c, &w, out, err); /* body mass, belt, runner's model */
    if (!rc)
        rc = sl_pipe_fit(&c, &w, out, err); /* the model's fit over the trial */
    if (!rc)
        rc = sl_pipe_events(&c, &w, out, err); /* plate and kinematic strikes */
    if (!rc)
        rc = sl_pipe_filter(&c, &w, err); /* forces, whole-trial trajectories */
    if (!rc)
        rc = sl_pipe_force(&c, &w, err); /* force indices per stance */
    if (!rc)
        rc = sl_pipe_prestate(&c, &w, err); /* pre-impact positions, velocities */
    if (!rc)
        rc = sl_pipe_indicators(&c, &w, err); /* SI, every variant's indicators */
    if (!rc)
        rc = sl_pipe_upper_body(&c, &w, err); /* hat, 4seg with an estimated trunk */
    if (!rc)
        rc = sl_pipe_quality(&c, &w, out, err); /* gait, warnings, strikes to out */
    if (!rc)
        sl_pipe_upper_body_summary(out); /* variants with an estimated trunk */
    if (!rc)
        sl_pipe_file_events(t, out); /* the file's own events beside them */
    sl_pipe_ws_free(&w, &c);
    if (rc)
        sl_analysis_free(out);
    return rc;
}
