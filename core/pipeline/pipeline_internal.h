/* pipeline_internal.h: helpers shared by the pipeline's source files (not
 * public API). */
#ifndef SL_PIPELINE_INTERNAL_H
#define SL_PIPELINE_INTERNAL_H

#include <stddef.h>

#include "strikelab/constants.h"
#include "strikelab/pipeline.h"
#include <math.h>

/* Small 3-vectors of the joint-centre code (map.c, jc*.c): one copy. */
static inline double sl_v3_dot(const double *a, const double *b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
static inline void sl_v3_sub(const double *a, const double *b, double *o) {
    o[0] = a[0] - b[0], o[1] = a[1] - b[1], o[2] = a[2] - b[2];
}
/* a scaled to length 1; -1 (a unchanged) if it is about 0 */
static inline int sl_v3_unit(double *a) {
    double n = sqrt(sl_v3_dot(a, a));
    if (!(n > 1e-9))
        return -1;
    a[0] /= n, a[1] /= n, a[2] /= n;
    return 0;
}
static inline int sl_v3_finite(const double *x) {
    return isfinite(x[0]) && isfinite(x[1]) && isfinite(x[2]);
}
#include "strikelab/runner.h"

/* Index of a trial label equal to want (case-insensitive, after any
 * "subject:" prefix), -1 if none. */
int sl_pipe_find_label(const sl_trial *t, const char *want);
/* The foot point of a cluster-only foot (map kind SL_MAP_STATIC without
 * landmarks): the standing foot's P1 from the static trial, rebuilt from
 * the foot cluster in each frame of t (jc_forefoot.c). Sets status[p]. */
int sl_pipe_forefoot_point(double *P, const sl_marker_map *map, const sl_trial *t,
                           const sl_trial *st, int p, int vaxis, const sl_model *m, int *status,
                           char *notes, size_t nnotes);

/* Apply a map: P[nframes][SL_NPOINT][3] lab coordinates (NaN where a label is
 * absent or invalid); status[SL_NPOINT] SL_PT_OK or SL_PT_UNMAPPED; the
 * needed labels absent from the file appended to missing (comma-separated). */
int sl_pipe_map_apply(double *P, const sl_marker_map *map, const sl_trial *t, int vaxis,
                      int *status, char *missing, size_t nmissing);

/* Name of model point p ("hip", ...), "?" out of range. */
const char *sl_pipe_point_name(int p);

/* Append a "; "-separated note to buf (printf style, truncated to fit). */
void sl_pipe_note(char *buf, size_t n, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Joint-centre stage (jc.c): what it reports. */
typedef struct sl_jc_report {
    int method[SL_NPOINT];      /* enum sl_jc_method */
    double residual_mm[SL_NPOINT]; /* SCoRE residual, NaN if not functional */
    unsigned estimated;         /* bit p: point p is estimated */
    int static_used;            /* points calibrated from the static trial (0: it was
                                   not used, e.g. of another marker set) */
} sl_jc_report;

/* Apply a map with joint-centre methods: P[nframes][SL_NPOINT][3] as
 * sl_pipe_map_apply (which it calls for the marker kinds), then the
 * regression, static, functional and estimated points, in that order.
 * st: the static trial (NULL none); m: the model (estimated segment
 * lengths). Problems a user can act on go to notes, naming the file, the
 * label and the point. SL_ENOMEM only; a point that cannot be made is
 * missing. poses: scratch for the functional centres (below), or NULL. */
int sl_pipe_jc_apply(double *P, const sl_marker_map *map, const sl_trial *t, const sl_trial *st,
                     int vaxis, const sl_model *m, int *status, char *missing, size_t nmissing,
                     sl_jc_report *rep, char *notes, size_t nnotes, double *poses,
                     size_t nposes);

/* doubles per frame of sl_pipe_jc_apply's poses scratch (two rigid poses,
 * R 9 + t 3 each, and whether each was posed): with nposes >= nframes *
 * this, the functional (SCoRE) centres fit each cluster's pose once per
 * frame instead of twice; NULL computes them twice (same results) */
#define SL_JC_POSE_DOUBLES 26

/* One contact found in a vertical force signal. */
typedef struct sl_force_event {
    size_t on, off;   /* sample of onset (first above threshold), of toe-off (first
                         below after it); off = n when the signal ends loaded
                         (found by sl_plate_events, events.h) */
    int complete;     /* 0 if the contact runs past the end */
} sl_force_event;

/* SHA-256 implementation choice (tests): 1 forces the portable C code even
 * where the CPU has the SHA extensions; accelerated() says which runs. */
void sl_pipe_sha256_force_portable(int on);
int sl_pipe_sha256_accelerated(void);

/* Quantile q (0..1, linear between order statistics) of v[0..n-1], n > 0;
 * reorders v. Linear time on average (runner_model.c). */
/* The k-th smallest of v[0..n-1] (0-based), reordering v (Hoare's
 * selection, iterative, no allocation); the one selection of the pipeline
 * (plate baselines, quantiles of lengths and velocities). */
double sl_pipe_select_kth(double *v, size_t n, size_t k);
double sl_pipe_quantile(double *v, size_t n, double q);
/* The up axis from the joint centres (hip above the ankles, axes_vertical.c):
 * 1 and *axis when decisive, else 0 (*axis -1). work: [nf] doubles. */
int sl_pipe_vertical_from_points(const double *P3, size_t nf, double *work, int *axis);

/* The runner stage (runner_stage.c, docs/pipeline.md): the body mass and
 * its source (out->body_mass_source, out->body_mass_grf ...; warnings
 * appended to out->warnings). vaxis: the lab's vertical axis. work: 3
 * nforce doubles, ev: SL_GRF_MAX_STEPS events (the arena's). */
int sl_pipe_body_mass(sl_analysis *out, double *mass, const sl_trial *t, const sl_model *given,
                      const sl_pipeline_options *o, int vaxis, double *work, sl_force_event *ev,
                      sl_error *err);

/* The belt speed and its source; S[nf][SL_NPOINT][2] the sagittal lab-frame
 * points (NULL without kinematics); stationary: the hip hardly travels. Sets
 * out->belt_speed, out->treadmill. work: 4 nf doubles. */
int sl_pipe_belt_speed(sl_analysis *out, double *belt, const sl_trial *t,
                       const sl_pipeline_options *o, int stationary, const double *S, size_t nf,
                       double rate, double *work, sl_error *err);

/* The model the analysis uses: the caller's (given) or the runner's own from
 * the trajectories P3[nf][SL_NPOINT][3] (NULL without kinematics), with
 * body mass mass. Sets out->model_source, segment_length, measured_length*,
 * lengths_robust, body_mass. */
/* Segment lengths of a static trial (its joint centres by the same map)
 * into o->static_length / static_robust, unless the caller gave them: a
 * standing runner's centres are the best measured (OpenSim's scaling uses
 * the static trial). A note says how many were taken. And the standing
 * feet: standing_elev[foot] (deg, SL_FOOT_LEFT / RIGHT) the median angle of
 * the ankle -> foot line above the horizontal (negative: the foot point
 * lies lower), NaN where the static trial does not give it. */
int sl_pipe_static_lengths(sl_pipeline_options *o, const sl_marker_map *map, const sl_trial *st,
                           const sl_model *m, int vaxis, int paxis, char *notes, size_t nnotes,
                           double *work, double standing_elev[2], sl_error *err);
int sl_pipe_runner_model(sl_analysis *out, sl_model *rm, const sl_model *given, double mass,
                         const sl_trial *t, const sl_pipeline_options *o, const double *P3,
                         size_t nf, int vaxis, int paxis, double *work, sl_error *err);

/* The estimators of runner.h on caller scratch (the arena's; the public
 * functions allocate it and call these): the GRF body mass (work[3 nforce],
 * ev[SL_GRF_MAX_STEPS]), the belt speed (work[4 nf]), segment lengths
 * (work[2 nframes]). */
#define SL_GRF_MAX_STEPS 1024 /* contacts the GRF body mass considers at most */
int sl_pipe_grf_mass(sl_grf_mass *out, const sl_trial *t, int vaxis, double threshold_n,
                     double min_stance_s, double max_stance_s, double *work, sl_force_event *ev,
                     sl_error *err);
int sl_pipe_belt_estimate(sl_belt_estimate *out, const double *S, size_t nf, double rate,
                          double *work, sl_error *err);
int sl_pipe_segment_lengths(sl_seg_lengths *out, const double *P, size_t nframes, int vaxis,
                            int paxis, double *work, sl_error *err);

/* ==== the analysis as a list of stages (pipeline.c) ========================
 * sl_pipeline_analyze_with_static calls, in this order, over one context
 * (sl_pipe_ctx) and one scratch arena (sl_pipe_ws):
 *   read          stage_read.c           check the model, options and trial; the summary
 *   arena         stage_arena.c          size and allocate every scratch buffer, once
 *   joint centres stage_joint_centres.c  marker map, joint-centre methods, gap filling
 *   axes          stage_axes.c           vertical / progression axes, sagittal points
 *   model         stage_model.c          body mass, belt speed, the runner's model, variants
 *   fit           stage_fit.c            the kinematic fit's residuals over the trial
 *   events        stage_events.c         plate contacts, COP at onset, foot; kinematic contacts
 *   filter        stage_filter.c         force low-pass, whole-trial trajectories (naive)
 *   force         stage_force.c          force indices of every plate stance (force.c)
 *   prestate      stage_prestate.c       the pre-contact window, its fit, positions, velocities
 *   indicators    stage_indicators.c     SI (COP, FSA, stated), every variant's indicators
 *   upper body    stage_upper_body.c     hat and 4seg with an estimated upper body
 *   quality       stage_quality.c        gait, trial warnings, the strikes handed to out
 * Each stage is in stage_<name>.c, its function sl_pipe_<name> (the arena's:
 * sl_pipe_ws_alloc); the other files are what the stages call (trial_gates.c:
 * the plausibility gates of the joint-centre and quality stages).
 * Nothing is allocated after the arena stage except the output strikes
 * array, which is allocated with it at its largest (SL_PIPE_MAX_EVENTS). */

/* At most this many strikes per trial (plate and kinematic together); more
 * are dropped with a warning. */
#define SL_PIPE_MAX_EVENTS 512
/* ankle and foot points closer than this (m) give the sole no direction */
#define SL_PIPE_MIN_FOOT_LEN_M 1e-6

/* What one strike carries between the stages (arena, aux[]). */
typedef struct sl_pipe_strike_aux {
    int analyse;           /* 1: the pre-impact state and indicators are computed */
    int state_ok;          /* 1: the pre-impact state was estimated (stage_prestate.c) */
    double onset_pre;      /* s: the onset the pre-impact frame is found from (plate
                              strikes: where the force leaves its baseline) */
    double cop_x;          /* m, belt-frame X of the COP at onset, NaN none */
    double cop_sd;         /* m, its standard error (NaN) */
    double cop_y;                     /* m, the COP's height at onset (the ground), 0 unknown */
    int ncop;                         /* plate strikes: the COP samples fitted (stage_events.c);
                                         the SI is fitted on them again (stage_indicators.c) */
    double cop_t[SL_SI_MAX_SAMPLES];  /* s from onset_pre */
    double cop_lx[SL_SI_MAX_SAMPLES]; /* m, sagittal lab-frame X (no belt shift) */
    double cop_ly[SL_SI_MAX_SAMPLES]; /* m, height */
    double cop_f[SL_SI_MAX_SAMPLES];  /* N, vertical force less the baseline */
    size_t on, off;        /* plate strikes: samples of onset and toe-off */
    int complete;          /* plate strikes: 0 if the contact runs past the end */
    size_t fo;             /* point frame nearest the onset (plate strikes) */
    double lab_vel[SL_NPOINT][2]; /* m/s, lab-frame velocities (stage_prestate.c) */
} sl_pipe_strike_aux;

/* The scratch arena of one analysis: one block, sized from the trial's
 * dimensions (frames nf, force samples n, plates np) before any stage
 * computes, and carved into named regions. A region is NULL when the trial
 * does not need it. Owned by the analysis; freed by sl_pipe_ws_free. */
typedef struct sl_pipe_ws {
    void *block;              /* the one allocation */
    size_t bytes;             /* its size */
    double *P3;               /* [nf][SL_NPOINT][3] lab points, NaN missing (jc stage) */
    double *S;                /* [nf][SL_NPOINT][2] sagittal lab-frame points (axes) */
    double *naive;            /* [nf][SL_NPOINT][2][2] position, velocity of
                                 SL_VEL_NAIVE (filter stage); NULL other methods */
    double *naive_tmp;        /* [2 nf] one coordinate and its derivative (filter) */
    double *win;              /* [nwin][SL_NPOINT][2] one strike's pre-contact window,
                                 fitted (stage_prestate.c) */
    size_t nwin;              /* frames win holds */
    double *poses;            /* [nf][SL_JC_POSE_DOUBLES] the SCoRE clusters' poses
                                 (jc stage) */
    double *kin;              /* [2 nf] kinematic events: the foot's height or
                                 velocity, and its sorted copy (stage_events.c) */
    double *force;            /* [np][n] each plate's baseline-corrected vertical force
                                 (events), low-passed in place (filter stage) */
    double *evwork;           /* [n] plate-event scratch */
    unsigned char *plate_used; /* [np] 1: the plate's force is in force[] */
    sl_pipe_strike_aux *aux;  /* [SL_PIPE_MAX_EVENTS], parallel to the strikes */
    double *model;            /* [nmodel] the model stage's estimators: the GRF body
                                 mass (3 n), the belt speed (4 nf), segment lengths
                                 (2 nf), the static trial's points and lengths
                                 (41 static frames), one after the other */
    size_t nmodel;
    sl_force_event *grf_ev;   /* [SL_GRF_MAX_STEPS] the GRF body mass's contacts */
    double *work;             /* [nwork] filter scratch (filtfilt, pre-contact, SSA) */
    size_t nwork;
} sl_pipe_ws;

/* The foot strike angle's calibration on one foot's plate strikes
 * (stage_indicators.c, SL_SI_FSA_TRIAL): SI = icpt + slope FSA (slope 0:
 * their mean), residual SD s on df degrees of freedom. */
typedef struct sl_pipe_fsa_cal {
    int n, line, df;
    double icpt, slope, s, mean_fsa, sxx, fsa_lo, fsa_hi;
} sl_pipe_fsa_cal;

/* Fit it on n (FSA deg, COP SI) pairs: 1 if usable (n >= SL_SI_CAL_MIN), a
 * line with SL_SI_CAL_MIN_LINE pairs over SL_SI_CAL_MIN_SPAN_DEG, else
 * the mean. */
int sl_pipe_fsa_calibrate(sl_pipe_fsa_cal *cal, const double *fsa, const double *si, int n);
/* Its SI at an angle, the prediction's SD and 95% interval (Student t);
 * 0 if the calibration is not usable. */
int sl_pipe_fsa_predict(const sl_pipe_fsa_cal *cal, double fsa, double *si, double *sd,
                        double range[2]);

/* The state of one analysis, filled stage by stage (the stage that sets a
 * field is named beside it). The arena's buffers are in sl_pipe_ws. */
typedef struct sl_pipe_ctx {
    const sl_trial *t;        /* the running trial (read) */
    const sl_trial *st;       /* its static trial, NULL none or unusable (read) */
    const sl_model *given;    /* the caller's model (read) */
    const sl_model *m;        /* the model used: given until the model stage, then rm */
    sl_model rm;              /* the runner's own model (model stage) */
    sl_pipeline_options o;    /* the options, with the map used (read) */
    int has_kin, has_force;   /* points, plates usable (read) */
    size_t nf;                /* point frames, 0 without kinematics (read) */
    double rate;              /* Hz, point rate (read) */
    unsigned present;         /* bit p: point p has data (jc stage) */
    int static_used;          /* points calibrated from the static trial (jc stage) */
    int vaxis, paxis, psign, laxis; /* lab axes (axes stage) */
    int vstated;                    /* the caller stated the vertical axis (read) */
    int vdata;                      /* the vertical axis the data show, -1 none clear or
                                       stated (jc stage, trial_gates.c) */
    int stationary;           /* the hip hardly travels: a treadmill (axes stage) */
    double belt;              /* m/s, belt speed (read, then the model stage) */
    double standing_elev[2];  /* deg, the standing feet's ankle -> foot angle in the
                                 static trial, NaN none (model stage) */
    int si_unreliable;        /* strikes whose COP SI was too uncertain (indicators) */
    int si_from_fsa;                /* of them, given the SI of their foot strike angle
                                       (calibrated or to standing; indicators) */
    sl_pipe_fsa_cal fsa_cal[2];     /* per foot (indicators) */
    double res_sum[SL_NPOINT]; /* m^2, the fit's squared residuals per point (fit) */
    long res_n[SL_NPOINT];    /* frames summed into res_sum (fit) */
    sl_strike *strikes;       /* [SL_PIPE_MAX_EVENTS] (arena stage), handed to out by
                                 the quality stage */
    int ns;                   /* strikes found (events) */
} sl_pipe_ctx;

/* Point p of frame f in the sagittal points S. */
static inline double *sl_pipe_S(const sl_pipe_ctx *c, const sl_pipe_ws *w, size_t f, int p) {
    (void)c;
    return w->S + (f * SL_NPOINT + (size_t)p) * 2;
}

/* The stages, in order (each file says what it is for). Each returns
 * SL_OK or an error code with err set. */
int sl_pipe_read(sl_pipe_ctx *c, sl_analysis *out, const sl_trial *t, const sl_trial *st,
                 const sl_model *m, const sl_pipeline_options *opt, sl_error *err);
int sl_pipe_ws_alloc(sl_pipe_ws *w, sl_pipe_ctx *c, sl_error *err);
void sl_pipe_ws_free(sl_pipe_ws *w, sl_pipe_ctx *c);
int sl_pipe_joint_centres(sl_pipe_ctx *c, sl_pipe_ws *w, sl_analysis *out, sl_error *err);
int sl_pipe_axes(sl_pipe_ctx *c, sl_pipe_ws *w, sl_analysis *out, sl_error *err);
int sl_pipe_model(sl_pipe_ctx *c, sl_pipe_ws *w, sl_analysis *out, sl_error *err);
int sl_pipe_fit(sl_pipe_ctx *c, sl_pipe_ws *w, sl_analysis *out, sl_error *err);
int sl_pipe_events(sl_pipe_ctx *c, sl_pipe_ws *w, sl_analysis *out, sl_error *err);
int sl_pipe_filter(sl_pipe_ctx *c, sl_pipe_ws *w, sl_error *err);
int sl_pipe_force(sl_pipe_ctx *c, sl_pipe_ws *w, sl_error *err);
int sl_pipe_prestate(sl_pipe_ctx *c, sl_pipe_ws *w, sl_error *err);
int sl_pipe_indicators(sl_pipe_ctx *c, sl_pipe_ws *w, sl_error *err);
int sl_pipe_quality(sl_pipe_ctx *c, sl_pipe_ws *w, sl_analysis *out, sl_error *err);
/* hat and 4seg with an estimated upper body where none is measured (stage_upper_body.c) */
int sl_pipe_upper_body(sl_pipe_ctx *c, sl_pipe_ws *w, sl_error *err);
/* after the quality stage: out's variants whose strikes have an estimated upper body */
void sl_pipe_upper_body_summary(sl_analysis *out);
/* after the quality stage: the file's own events beside the strikes (file_events.c) */
void sl_pipe_file_events(const sl_trial *t, sl_analysis *out);

/* ---- the estimated upper body (stage_upper_body.c; docs/model.md) -------- */

#define SL_UB_SAMPLES 64 /* draws of the prior per strike and variant (a Latin hypercube) */
/* the points the estimate makes: shoulder, head, elbows, hands */
#define SL_UB_POINTS                                                                               \
    ((1u << SL_P_SHOULDER) | (1u << SL_P_HEAD) | (1u << SL_P_ELBOW_R) | (1u << SL_P_HAND_R) |     \
     (1u << SL_P_ELBOW_L) | (1u << SL_P_HAND_L))

/* The posture prior at touchdown: {mean, SD} of normal quantities, {lo, hi}
 * of uniform ones. */
typedef struct sl_ub_prior {
    double trunk_lean_deg[2];    /* normal: lean from the vertical, forward + */
    double trunk_rate_rad_s[2];  /* normal: its rate, leaning further forward + */
    double arm_forward_deg[2];   /* uniform: the forward arm against the trunk */
    double arm_back_deg[2];      /* uniform: the other arm */
    double elbow_flexion_deg[2]; /* normal */
} sl_ub_prior;
extern const sl_ub_prior sl_ub_prior_running;

/* One posture drawn from the prior (rad, rad/s). */
typedef struct sl_ub_posture {
    double trunk_lean, trunk_rate, arm_forward, arm_back, elbow_flexion;
} sl_ub_posture;

/* The indicators at the central posture and the 5-95 % range of Tc, m_eff
 * and mu_c over the prior's draws (range[q] = {lo, hi}, q: 0 Tc, 1 m_eff,
 * 2 mu_c). */
typedef struct sl_ub_result {
    sl_indicators central;
    double range[3][2];
    int nsamples; /* draws that gave indicators */
} sl_ub_result;

/* Draw k of n (k < 0: the central posture), deterministic in seed. */
void sl_ub_draw(sl_ub_posture *out, const sl_ub_prior *pr, int k, int n, uint64_t seed);
/* Place the upper body's points and velocities on the hip (pts[SL_P_HIP],
 * vel[SL_P_HIP]) with the model's segment lengths; sets SL_UB_POINTS in *present. */
void sl_ub_place(double (*pts)[2], double (*vel)[2], unsigned *present, const sl_model *m,
                 int contact_foot, const sl_ub_posture *po);
/* The estimate's own model error, relative, per indicator (Tc, m_eff, mu_c):
 * the 90th percentile of |estimate - measured| / measured on the real
 * full-body files with their upper body hidden (docs/model.md "Estimated
 * upper body", scripts/validate_upper_body.py, held out file by file). */
extern const double sl_ub_model_error[3];
/* The stated range: the prior's 5-95 % range combined in quadrature with the
 * model error (both sides of the central value, independently). */
void sl_ub_widen(double out[3][2], const double prior[3][2], const sl_indicators *central);
/* A variant's indicators with the upper body estimated, and their range
 * (the prior's spread alone: out->range). */
int sl_ub_estimate(sl_ub_result *out, const sl_model *m, const sl_variant *var, int foot,
                   const double (*points)[2], const double (*vels)[2], unsigned present,
                   const sl_contact *con, const sl_ub_prior *pr, int nsamples, sl_error *err);

/* Plausibility gates (trial_gates.c). Which way is up from the data: the
 * mapped points P3 (NULL without kinematics), the plates and the static
 * trial; sets c->vdata and out->vertical_*. The strikes' gates (after the
 * gait): sets each strike's gates, gate_text, velocity_resolved and the
 * status SL_STRIKE_IMPLAUSIBLE. */
int sl_pipe_vertical(sl_pipe_ctx *c, const double *P3, int vguess, sl_analysis *out);
int sl_pipe_gates(sl_pipe_ctx *c, sl_pipe_ws *w, sl_analysis *out, sl_error *err);

/* ---- kernels the stages share (and tests call) ---------------------------- */

/* Append msg to the "; "-separated list buf[n] (the trial's warnings), as
 * the whole of it or nothing (no de-duplication, unlike sl_pipe_note). */
void sl_pipe_append(char *buf, size_t n, const char *msg);

/* Fill NaN runs of at most maxgap samples inside x[0..n-1] (stride) by linear
 * interpolation; returns the number of samples filled and sets *any_valid
 * (stage_joint_centres.c). */
size_t sl_pipe_fill_gaps(double *x, size_t stride, size_t n, size_t maxgap, int *any_valid);

/* the points of the fit's first stage: the hip and the legs (the rest,
 * SL_UB_POINTS, are fitted after with the legs' hip held) */
#define SL_PIPE_FIT_LEGS                                                                           \
    ((1u << SL_P_HIP) | (1u << SL_P_KNEE_R) | (1u << SL_P_ANKLE_R) | (1u << SL_P_FOOT_R) |        \
     (1u << SL_P_KNEE_L) | (1u << SL_P_ANKLE_L) | (1u << SL_P_FOOT_L))

/* The kinematic-consistency fit of one frame (stage_fit.c), in two stages
 * with the model's lengths, by Gauss-Newton: the hip position and the legs'
 * angles fitted to the present points of SL_PIPE_FIT_LEGS alone, then the
 * upper body's angles to its present points with that hip held (its markers
 * never move the legs); out the fitted points (NaN not fitted), res2 the
 * squared residual per point (m^2). Returns the points fitted (0: the hip is
 * absent, nothing fitted). No allocation. */
int sl_pipe_fit_frame(const sl_model *m, const double meas[SL_NPOINT][2], unsigned present,
                      double out[SL_NPOINT][2], double res2[SL_NPOINT]);

/* qsort comparison of doubles, ascending (kin_events.c). */
int sl_pipe_cmp_double(const void *a, const void *b);

/* Points a variant needs (bit p), and their names listed into buf. */
unsigned sl_pipe_variant_points(const sl_model *m, const sl_variant *v);
void sl_pipe_list_points(char *buf, size_t n, const sl_model *m, unsigned mask);

/* Kinematic contacts of one foot (stage_events.c): onsets and toe-offs (s,
 * NaN unknown) into on/off[0..max-1]; the number found. By the sole's
 * height (SL_KEV_SOLE) or O'Connor's foot velocity (SL_KEV_FVA). kin: the
 * arena's [2 nf] region. */
int sl_pipe_sole_events(const sl_pipe_ctx *c, const sl_pipe_ws *w, int foot, double *on,
                        double *off, int max);
int sl_pipe_fva_events(const sl_pipe_ctx *c, const sl_pipe_ws *w, int foot, double *on,
                       double *off, int max);
/* On a treadmill (c->stationary, c->belt > 0) with the default method: the
 * frames the ankle or the foot point moves backward at the belt speed
 * (kin_belt.c); *stance_speed: the speed the stance foot is measured to move
 * at (NaN unknown), used instead of the belt's when 10% off it. */
int sl_pipe_belt_events(const sl_pipe_ctx *c, const sl_pipe_ws *w, int foot, double *on,
                        double *off, int max, double *stance_speed);

/* Whether the ankle and forefoot A, F (lab, 3D) lie over plate P within
 * SL_PIPE_PLATE_MARGIN_M; 1 when the plate's corners are unknown
 * (stage_indicators.c). */
int sl_pipe_foot_on_plate(const sl_trial_plate *P, const double *A, const double *F, int vaxis);

#endif
