/* strikelab trial pipeline: an sl_trial (strikelab/trial.h) in, analysed
 * foot strikes out. (The synthetic runner that makes trials with known
 * truth is strikelab/synth.h; SHA-256 is strikelab/sha256.h.) Shared specs:
 * trials.md (processing steps), model.md (indicators). Decisions and their
 * justification: docs/pipeline.md.
 *
 * Frame of every result: the model's sagittal frame (model.md): X along the
 * progression, Y up, ground at Y = 0 as the pipeline estimated it. SI units
 * (m, s, N, kg) except where a field says BW (body weights), mm or deg.
 * Treadmill trials are reported in the belt frame: the belt speed is added to
 * every forward velocity.
 *
 * Ownership: sl_analysis owns its strikes array (release with
 * sl_analysis_free, which accepts NULL and zeroed analyses). Every other
 * struct here is a flat value with fixed-size arrays, so a caller (e.g. the
 * server's database layer) can store fields one by one without following
 * pointers. Options hold no pointers either: the marker map is copied in.
 *
 * Threads: no global state; concurrent calls on different analyses are safe
 * (the server's thread pool may analyse several uploads at once).
 */
#ifndef STRIKELAB_PIPELINE_H
#define STRIKELAB_PIPELINE_H

#include <stddef.h>
#include <stdint.h>

#include "strikelab/error.h"
#include "strikelab/gates.h"
#include "strikelab/model.h"
#include "strikelab/trial.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- variants ---------------------------------------------------------- */

/* The five built-in model variants every strike is evaluated with. */
enum sl_pipe_variant { SL_PV_FULL, SL_PV_HAT, SL_PV_4SEG, SL_PV_3SEG, SL_PV_2SEG, SL_NVARIANT };

/* "full", "hat", "4seg", "3seg", "2seg"; NULL out of range. */
const char *sl_pipeline_variant_name(int v);

/* ---- marker map --------------------------------------------------------- */

#define SL_MAP_MAX_LABELS 10

/* How one model point is made from file labels. */
enum sl_map_kind {
    SL_MAP_UNSET = 0,   /* not mapped: the point is missing */
    SL_MAP_MEAN = 1,    /* mean of labels[0..nlabels-1] (one label = that marker) */
    SL_MAP_HIP_BELL = 2, /* mid-hip joint centre from pelvis markers by the Bell et
                           al. (1990) regression: labels = LASI, RASI, then one or
                           two posterior markers (LPSI, RPSI, or SACR); see
                           docs/pipeline.md */
    /* joint centres (jc, strikelab/jc.h; docs/pipeline.md "Joint centres") */
    SL_MAP_LANDMARKS = 3,      /* midpoint of a medial/lateral pair (labels[0..1]) */
    SL_MAP_HIP_HARRINGTON = 4, /* as SL_MAP_HIP_BELL, Harrington et al. 2007 */
    SL_MAP_SHOULDER_RAB = 5,   /* labels = left, right acromion (Rab et al. 2002) */
    SL_MAP_STATIC = 6,         /* labels[0..nsplit-1]: landmarks of the static trial
                                  (their mean), labels[nsplit..]: the segment's
                                  cluster (3+ markers in both trials) */
    SL_MAP_FUNCTIONAL = 7,     /* SCoRE: labels[0..nsplit-1] the proximal cluster,
                                  labels[nsplit..] the distal cluster */
    SL_MAP_ESTIMATED = 8,      /* no label: head from the trunk (hip -> shoulder),
                                  hand from the arm (shoulder -> elbow) */
    SL_MAP_LATERAL_OFFSET = 9  /* labels[0] lateral marker moved medially by offset_m
                                  (half the knee / ankle width plus the marker
                                  radius, Plug-in Gait style), toward labels[1] */
};

typedef struct sl_map_point {
    int kind;    /* enum sl_map_kind */
    int nlabels; /* 0..SL_MAP_MAX_LABELS */
    char labels[SL_MAP_MAX_LABELS][SL_LABEL_LEN];
    int nsplit;      /* SL_MAP_STATIC / SL_MAP_FUNCTIONAL: see the kinds */
    double offset_m; /* SL_MAP_LATERAL_OFFSET */
} sl_map_point;

/* File labels -> the 13 model points (model.h point order). */
typedef struct sl_marker_map {
    char name[SL_NAME_LEN];          /* "joint-centres", "plug-in-gait", "user", ... */
    sl_map_point point[SL_NPOINT];
} sl_marker_map;

/* Built-in presets: "joint-centres" (labels equal the model point names) and
 * "plug-in-gait" (Vicon Plug-in Gait / Helen Hayes labels: LANK, LKNE, LTOE,
 * mean(LSHO, RSHO), mean of the head markers, hip by SL_MAP_HIP_BELL ...).
 * SL_EINVAL for an unknown name. */
SL_MUST_CHECK int sl_map_preset(sl_marker_map *map, const char *name, sl_error *err);

/* Pick the preset that maps the most points of this trial's labels
 * (labels are matched case-insensitively, and also after a "subject:"
 * prefix as Vicon writes them). */
void sl_map_auto(sl_marker_map *map, const sl_trial *trial);

/* Set one point of a map from a list of labels (kind SL_MAP_MEAN), e.g. for a
 * map parsed from the user's JSON. SL_EINVAL for an unknown point name or
 * more than SL_MAP_MAX_LABELS labels. */
SL_MUST_CHECK int sl_map_set(sl_marker_map *map, const char *point_name, const char *const *labels,
                             int nlabels, sl_error *err);

/* Model point p's name in maps ("hip", "knee_r", ...); NULL out of range. */
const char *sl_pipeline_point_name(int p);

/* ---- options ------------------------------------------------------------ */

/* How the pre-impact velocities are estimated (docs/pipeline.md measures the
 * bias of each on the synthetic runner). */
enum sl_velocity_method {
    SL_VEL_PREWINDOW = 0, /* default: the zero-lag Butterworth over the pre-contact
                             window only (sl_filter_precontact: ends extended by a
                             local quadratic), derivative at the pre-impact frame;
                             with use_ssa, SSA of the same window instead */
    SL_VEL_POLYFIT = 1,   /* least-squares quadratic over the last vel_window_s
                             before onset, derivative at the pre-impact frame */
    SL_VEL_NAIVE = 2      /* for comparison only: Butterworth across the whole
                             trial (through the impact), central difference */
};

/* Where a strike's SI came from: a closed list, the same everywhere (CLI,
 * API, CSV, pages, report; sl_si_source_name). Only SL_SI_COP,
 * SL_SI_FSA_STATIC and SL_SI_FSA_TRIAL are measurements (they carry si_sd
 * and si_range); a stated value is never a measurement. The numbers 3 and 4
 * were "pattern" and "kinematic" (an FSA with or without a standing
 * reference) before migration 13 (docs/pipeline.md, "Where the SI comes
 * from"); they are not used any more. */
enum sl_si_source {
    SL_SI_NONE = 0,       /* no SI (the strike's reason says why): no indicators */
    SL_SI_COP = 1,        /* the plate's centre of pressure at onset on the foot's
                             sole (si_onset.c, stage_indicators.c) */
    SL_SI_STATED = 2,     /* options.stated_si, or options.stated_pattern's typical
                             SI (RFS 0.15, MFS 0.50, FFS 0.73): the user's value */
    SL_SI_FSA_STATIC = 5, /* the foot strike angle referenced to the static trial's
                             standing feet, through the FSA cut-offs (pattern-level) */
    SL_SI_FSA_TRIAL = 6,  /* the foot strike angle calibrated on the same trial's
                             plate strikes of the same foot (a line or a mean of
                             COP SI against FSA; uncertainty from its residuals) */
    /* old names, kept so that code written against them still builds */
    SL_SI_PATTERN = SL_SI_STATED,
    SL_SI_KINEMATIC = SL_SI_FSA_STATIC
};

/* "none", "cop", "stated", "fsa_static", "fsa_trial"; NULL for any other
 * value. */
const char *sl_si_source_name(int source);
/* 1 for the measured sources (cop, fsa_static, fsa_trial), else 0. */
int sl_si_source_measured(int source);

/* An FSA calibration (SL_SI_FSA_TRIAL) needs at least this many plate
 * strikes of the foot with a reliable COP SI; a line (rather than their
 * mean) also needs SL_SI_CAL_MIN_LINE of them spread over SL_SI_CAL_MIN_SPAN_DEG. */
#define SL_SI_CAL_MIN 3
#define SL_SI_CAL_MIN_LINE 5
#define SL_SI_CAL_MIN_SPAN_DEG 3.0

/* A strike index from the centre of pressure whose si_sd exceeds this is
 * unreliable: its 95% interval (+-1.96 si_sd) is wider than a third of the
 * sole, one pattern's band, so it cannot tell the pattern (0.085). Such a
 * strike takes the SI of its foot strike angle calibrated on the trial's
 * reliable plate strikes (fsa_trial), else referenced to a standing trial
 * (fsa_static), else keeps the COP's SI; its reason says which
 * (docs/pipeline.md, "RBDS001"). */
#define SL_SI_SD_MAX (1.0 / (3.0 * 2.0 * 1.96))

/* When a strike without a centre of pressure takes its SI from the foot
 * strike angle: calibrated on the trial's plate strikes (fsa_trial) or
 * referenced to a static trial's standing feet (fsa_static). An angle with
 * neither reference never gives an SI (the strike gets none, with a reason). */
enum sl_kinematic_si {
    SL_KSI_NEVER = 0, /* never: no SI without a plate or a stated SI / pattern */
    SL_KSI_AUTO = 1,  /* default: when no SI or pattern is stated */
    SL_KSI_PREFER = 2 /* asked for: also over a stated SI or pattern */
};

/* How strikes are found from kinematics (docs/pipeline.md compares them). */
enum sl_kin_event_method {
    SL_KEV_SOLE = 0, /* default: the model's sole line (on the ankle and foot points)
                        reaching the ground level */
    SL_KEV_FVA = 1   /* O'Connor et al. 2007 foot-velocity algorithm: minimum of the
                        foot centre's vertical velocity, refined to the impact's
                        acceleration peak */
};

/* Which signal found a strike's onset. SL_EV_FILE: a strike off the plates
 * whose onset (and toe-off, where the file has one) is the file's own event
 * of that foot (C3D EVENT Foot Strike / Foot Off): a kinematic contact
 * within SL_FILE_EVENT_MATCH_S of it, or a Foot Strike no contact was found
 * at. docs/pipeline.md "The file's own events". */
enum sl_event_source { SL_EV_FORCE = 0, SL_EV_KINEMATIC = 1, SL_EV_FILE = 2 };
/* "force", "kinematic", "file"; NULL for any other value (strikelab/lists.h) */
const char *sl_event_source_name(int source);

/* A contact given by the user (curation, core/pipeline/contacts.c): with
 * sl_pipeline_options.contacts set, the pipeline analyses exactly these
 * contacts instead of detecting events; each gives one strike (same onset,
 * in onset order) analysed as a detected one would be: force indices on
 * its plate between onset and toe-off (baseline-corrected, no onset
 * refinement), the COP at onset, the pre-impact state at onset. */
typedef struct sl_user_contact {
    int foot;       /* SL_FOOT_LEFT / SL_FOOT_RIGHT; -1: from the COP (plate contacts only) */
    int plate;      /* 0-based plate index; -1: not on a plate (kinematic, foot needed) */
    double onset;   /* s from the trial's first sample */
    double toe_off; /* s, NaN: unknown (no force indices) */
} sl_user_contact;

/* options.force_cutoff_hz's default: SL_FORCE_CUTOFF_DEFAULT_HZ where the
 * plates' rate allows it, no force filter where it does not */
#define SL_FORCE_CUTOFF_AUTO (-1.0)
#define SL_FORCE_CUTOFF_DEFAULT_HZ 50.0

typedef struct sl_pipeline_options {
    double kin_cutoff_hz;     /* 10: Butterworth cut-off for points */
    double force_cutoff_hz;   /* SL_FORCE_CUTOFF_AUTO (default): 50 Hz, or no filter
                                 where the plates' Nyquist frequency is at or below
                                 50 Hz (the analysis' options then say 0); else the
                                 Butterworth cut-off for forces, 0 = no filter. A
                                 cut-off (points or forces) at or above the Nyquist
                                 frequency is refused (SL_EINVAL naming the option) */
    int filter_order;         /* 4: order of the zero-lag (forward-backward) filter;
                                 only 4 (a 2nd-order section run twice) is offered */
    int use_ssa;              /* 0; 1: singular spectrum analysis instead of the
                                 Butterworth in SL_VEL_PREWINDOW */
    int ssa_window;           /* frames, SSA embedding window (0: rate / 10, at most
                                 half the window) */
    int ssa_components;       /* reconstruction components (0: 3) */
    double force_threshold_n; /* 20: onset where Fy, less the plate's unloaded level
                                 (baseline), first exceeds it, toe-off where it falls
                                 back below for the last time; the contact ends (hysteresis)
                                 below half of it. docs/pipeline.md "Contact events" */
    double min_stance_s;      /* 0.08: shorter contacts are rejected as noise (spikes) */
    double max_stance_s;      /* 3.0: longer ones (standing) are rejected; slow walking
                                 stances reach 2 s (Eb015pi.c3d) */
    double belt_speed;        /* m/s; NaN: the trial's metadata; 0 = overground */
    int vertical_axis;        /* -1 auto (trial->vertical_axis), else 0 X, 1 Y, 2 Z */
    int progression_axis;     /* -1 auto, else 0 X, 1 Y, 2 Z (not the vertical) */
    int progression_sign;     /* 0 auto, +1 / -1: the runner moves toward +/- axis */
    int have_map;             /* 0: sl_map_auto; 1: use map below */
    sl_marker_map map;
    double stated_si;         /* NaN: none. Used for strikes without a plate
                                 (and for all strikes if force_si_override) */
    char stated_pattern[4];   /* "" none, else "RFS"/"MFS"/"FFS" (if no stated_si) */
    int force_si_override;    /* 0; 1: stated SI wins over the COP */
    int velocity_method;      /* enum sl_velocity_method */
    double vel_window_s;      /* 0.15: pre-contact window for SL_VEL_PREWINDOW;
                                 SL_VEL_POLYFIT uses the last 0.06 s of it */
    int kinematic_fit;        /* 1: least-squares fit per frame with the model's
                                 segment lengths before filtering */
    double max_gap_s;         /* 0.1: marker gaps up to this are filled by linear
                                 interpolation (reported); longer stay missing */
    double foot_vel_threshold; /* 0.2 m/s: SL_KEV_FVA onset needs the foot centre's
                                 vertical velocity below -this */
    int kin_event_method;     /* enum sl_kin_event_method, for strikes without a plate */
    int kinematic_si;         /* enum sl_kinematic_si, SL_KSI_AUTO */
    int analyse_walking;      /* 0: a trial classified as walking (sl_analysis.gait) is
                                 stored and flagged, its strikes SL_STRIKE_WALKING without
                                 impact or model indicators; 1: analysed as running */
    /* runner model (runner): docs/pipeline.md "The runner's own model" */
    int si_method;            /* enum sl_si_method (strikelab/runner.h): how the COP
                                 at onset is taken; 0 extrapolated back to onset */
    int runner_model;         /* enum sl_runner_model_mode */
    int model_origin;         /* enum sl_model_origin: what the caller's model is */
    int body_mass_given;      /* 1: the model's body_mass is the subject's (from the
                                 --subject file or the server's subject record) */
    int sex;                  /* enum sl_sex, for de Leva's proportions (0 male) */
    unsigned static_robust;   /* bit s: static_length[s] is given (0: none), e.g.
                                 from sl_runner_segment_lengths on a static trial's
                                 points; given lengths replace the running trial's */
    double static_length[SL_NSEG]; /* m, sagittal segment lengths of a static trial */
    const sl_user_contact *contacts; /* NULL: events detected; else analyse exactly these
                                 ncontacts (borrowed: valid during the call only) */
    int ncontacts;
    int hide_upper_body;      /* 0; 1: the map's shoulder, head, elbow and hand points
                                 are dropped after the map is chosen, as if the trial
                                 had lower-body markers only (the upper-body
                                 estimate's validation: scripts/validate_upper_body.py) */
} sl_pipeline_options;

/* When the pipeline replaces the caller's model by the runner's own. */
enum sl_runner_model_mode {
    SL_RM_AUTO = 0,    /* default: the runner's own (de Leva, measured lengths) when
                          the kinematics give the lengths robustly and the table's
                          lengths do not fit them; else the caller's model */
    SL_RM_GIVEN = 1,   /* always the caller's model (Table 4: the paper's figures) */
    SL_RM_MEASURED = 2 /* the runner's own whenever a length is measured */
};

/* What the model passed to sl_pipeline_analyze is. */
enum sl_model_origin {
    SL_MO_TABLE4 = 0,  /* sl_model_default */
    SL_MO_SCALED = 1,  /* Table 4 scaled to the subject (sl_model_scale) */
    SL_MO_ENTERED = 2  /* the subject's own table: never replaced in SL_RM_AUTO */
};

void sl_pipeline_options_default(sl_pipeline_options *opt);

/* ---- results ------------------------------------------------------------ */

/* The trial's gait (docs/pipeline.md "Contact events and gait"): running
 * (flight phases, short stances), walking (double support, no flight, long
 * stances) or unknown. */
enum sl_gait { SL_GAIT_UNKNOWN = 0, SL_GAIT_RUNNING = 1, SL_GAIT_WALKING = 2 };

/* "unknown", "running", "walking" */
const char *sl_gait_name(int gait);

/* Strike status: SL_STRIKE_OK, or why it could not be (fully) analysed. */
enum sl_strike_status {
    SL_STRIKE_OK = 0,
    SL_STRIKE_NO_SI = 1,        /* no plate and no stated SI / pattern */
    SL_STRIKE_OFF_PLATE = 2,    /* kinematic strike not on any plate (indicators
                                   computed only with a stated SI) */
    SL_STRIKE_GAP = 3,          /* points missing around the impact */
    SL_STRIKE_EDGE = 4,         /* too close to the start of the recording */
    SL_STRIKE_NO_KINEMATICS = 5,/* force-only trial: force indices only */
    SL_STRIKE_FOOT_UNKNOWN = 6, /* no foot near the centre of pressure */
    SL_STRIKE_MODEL = 7,        /* the core refused the state (see reason) */
    SL_STRIKE_WALKING = 8,      /* the trial is walking (sl_analysis.gait): no running
                                   indicators unless options.analyse_walking */
    SL_STRIKE_IMPLAUSIBLE = 9   /* failed a plausibility gate (sl_strike.gates,
                                   strikelab/gates.h): its numbers are kept but are not
                                   a running strike's; left out of statistics unless a
                                   user accepts it */
};

#define SL_REASON_LEN 160

/* One foot strike. Times are seconds from the trial's first sample. */
typedef struct sl_strike {
    int status;               /* enum sl_strike_status */
    char reason[SL_REASON_LEN]; /* why the strike is not OK; for an OK strike a
                                   note on its SI (the centre of pressure too
                                   uncertain at onset), else "" */
    int foot;                 /* SL_FOOT_LEFT / SL_FOOT_RIGHT, -1 unknown */
    int event_source;         /* enum sl_event_source */
    int plate;                /* 0-based plate index, -1 none */
    double onset;             /* s, contact onset: plate strikes the first sample
                                 above the threshold, kinematic strikes the sole
                                 reaching the ground (interpolated) */
    long onset_frame;         /* 0-based point frame of the pre-impact state: the
                                 last frame before the contact (for plate strikes
                                 before the force leaves its baseline, which can
                                 precede the threshold crossing); -1 without
                                 kinematics */
    double pre_impact_time;   /* s, time of onset_frame */
    double toe_off;           /* s, NaN if not found */
    double stance_time;       /* s, toe_off - onset, NaN if not found */

    /* strike index */
    double strike_index;      /* 0..1, NaN if none */
    int si_source;            /* enum sl_si_source */
    char pattern[4];          /* "RFS"/"MFS"/"FFS", "" if no SI */
    double cop_onset;         /* m, X of the centre of pressure at onset (NaN) */
    double foot_strike_angle; /* deg, the model sole's angle to the ground at onset, toe
                                 up positive (Altman and Davis 2012); NaN without the
                                 contact foot's ankle and foot points */
    double si_sd;             /* standard error of the measured SI (NaN when not
                                 measured): cop: the COP fit's (options.si_method;
                                 a COP SI replaced for it, above SL_SI_SD_MAX, is
                                 named in the reason); fsa_trial: the calibration's
                                 prediction error; fsa_static: the SD of the
                                 pattern's band (uniform) */
    double si_raw;            /* the measured SI before it is limited to the sole
                                 [0, 1]: below 0 the COP lies behind the sole's heel
                                 point, above 1 past its toe (the reason says so);
                                 a stated SI as given; NaN none */
    double si_range[2];       /* [lo, hi] of the measured SI, not limited to [0, 1]:
                                 cop and fsa_trial the 95% interval (si_raw -+ 1.96
                                 si_sd), fsa_static the pattern's band; NaN when not
                                 measured */

    /* force indices (NaN without a plate), after Lieberman et al. 2010 */
    int has_force;
    double body_weight_n;     /* N, body mass * 9.81 used for BW */
    int has_transient;        /* 1 if a transient peak was found */
    double F_imp;             /* BW: transient peak (RFS) or F at 8% of stance (FFS
                                 or no transient) */
    double t_imp;             /* s from onset */
    double loading_rate;      /* BW/s: 200 N -> 90% F_imp (transient), 200 N -> 6.3%
                                 of stance (no transient) */
    double avg_loading_rate;  /* BW/s: from 20% to 80% of F_imp */
    double active_peak;       /* BW, maximum of Fy over stance */
    double t_active;          /* s from onset */
    double impulse_y;         /* BW s, integral of Fy over stance */

    /* pre-impact state, sagittal frame, belt frame velocities */
    unsigned points_present;  /* bit p: model point p available at this strike */
    double points[SL_NPOINT][2];     /* m, NaN where absent */
    double velocities[SL_NPOINT][2]; /* m/s, NaN where absent */
    double fit_rms_mm;        /* RMS residual of the kinematic fit at onset_frame */

    /* indicators per variant (enum sl_pipe_variant) at the strike's SI */
    int variant_ok[SL_NVARIANT];
    char variant_reason[SL_NVARIANT][SL_REASON_LEN]; /* why not computed */
    sl_indicators ind[SL_NVARIANT];
    /* variants whose upper body (shoulder, head, arms) is not measured but
     * estimated from a posture prior (hat, 4seg; docs/model.md "Estimated
     * upper body"): ind holds the values at the prior's central posture,
     * ind_range_prior the 5th and 95th percentiles over the prior, {lo, hi}
     * of Tc, m_eff, mu_c in that order, and ind_range the stated range: the
     * prior's combined with the estimate's model error (sl_ub_widen);
     * NaN-free only where estimated */
    int upper_body_estimated[SL_NVARIANT];
    double ind_range[SL_NVARIANT][3][2];
    double ind_range_prior[SL_NVARIANT][3][2];
    /* the file's own foot-strike event of this foot nearest the onset, within
     * SL_FILE_EVENT_MATCH_S (s from the trial's first sample; NaN none) */
    double file_event_onset;

    /* plausibility gates (strikelab/gates.h, core/pipeline/trial_gates.c) */
    unsigned gates;           /* bit g: gate g failed (SL_GATES_IMPLAUSIBLE ones make the
                                 status SL_STRIKE_IMPLAUSIBLE when it was OK) */
    char gate_text[SL_GATE_TEXT_LEN]; /* their reasons in plain words, "" none */
    int velocity_resolved;    /* 1: the pre-impact velocity is resolved by the data; 0:
                                 not (gate velocity_unresolved: T, Tc, xi, mu_c,
                                 Tc_tilde, v_Q, the impulses and T_plus are flagged,
                                 m_eff and chi are not); -1 no pre-impact state */
} sl_strike;

/* Place an upper body (shoulder, head, elbows, hands) on the hip of a
 * pre-impact state whose markers stop at the pelvis, at the running posture
 * prior's central posture (docs/model.md "Estimated upper body"): the
 * posture the hat and 4seg values of such a strike are given at, so a later
 * evaluation (an SI sweep) uses the same body. points, vels [SL_NPOINT][2]
 * with the hip set; nothing is done when any upper-body point is present.
 * Returns 1 if it placed them (their bits added to *present), else 0. */
int sl_pipeline_upper_body_central(double (*points)[2], double (*vels)[2], unsigned *present,
                                   const sl_model *m, int contact_foot);

/* A file event and a strike this close (s) are the same foot strike. */
#define SL_FILE_EVENT_MATCH_S 0.1

/* The estimated upper body's own model error (relative; Tc, m_eff, mu_c):
 * the 90th percentile of the estimate's error on the real full-body trials
 * with their upper body hidden (scripts/validate_upper_body.py,
 * docs/model.md); each estimated variant's range adds it in quadrature to
 * the posture prior's 5-95 % spread. */
#define SL_UB_MODEL_ERROR_TC 0.09
#define SL_UB_MODEL_ERROR_MEFF 0.06
#define SL_UB_MODEL_ERROR_MUC 0.03

/* Point status in the trial (quality report). */
enum sl_point_status { SL_PT_OK = 0, SL_PT_GAPFILLED = 1, SL_PT_MISSING = 2, SL_PT_UNMAPPED = 3 };

#define SL_MAX_INPUTS 4
#define SL_FIT_SERIES_MAX 128 /* frames of sl_analysis.fit_series */

typedef struct sl_analysis {
    char core_version[32];
    char source[256];
    char format[8];
    /* inputs: recorded by sl_analysis_add_input (names and SHA-256 in hex) */
    int ninputs;
    char input_name[SL_MAX_INPUTS][128];
    char input_sha256[SL_MAX_INPUTS][65];

    /* trial summary */
    double duration;          /* s */
    double point_rate;        /* Hz, 0 without kinematics */
    size_t nframes;
    double file_time0;        /* s, the file's own time of the trial's first sample
                                 (C3D first frame, TRC first Time); every time of the
                                 analysis is from that sample (0) */
    double force_rate;        /* Hz, 0 without plates */
    int nplates;
    int vertical_axis;        /* lab axis used as vertical (0 X, 1 Y, 2 Z) */
    int progression_axis;     /* lab axis used as progression */
    int progression_sign;     /* +1 / -1 */
    int axes_detected;        /* 1 if found from the data, 0 given by options */
    int treadmill;            /* 1 if belt_speed > 0 */
    double belt_speed;        /* m/s used (0 overground) */
    double body_mass;         /* kg, from the model */
    /* runner model (runner): the model, body mass and belt speed used and where
     * each came from (docs/pipeline.md) */
    char model_source[24];    /* "table4", "table4-scaled", "entered",
                                 "de-leva-measured" (all 12 lengths measured) or
                                 "de-leva-partial" (the unmeasured ones from the
                                 caller's table) */
    sl_model model;           /* the model used (the caller's, scaled, or the
                                 runner's own): what a re-evaluation of a stored
                                 strike needs */
    double segment_length[SL_NSEG];    /* m, the lengths of the model used */
    double measured_length[SL_NSEG];   /* m, median sagittal length from the data
                                          (NaN where a point is absent) */
    double measured_length_3d[SL_NSEG]; /* m, median 3D distance */
    double measured_spread[SL_NSEG];    /* interquartile range / median of
                                           measured_length */
    unsigned lengths_robust;  /* bit s: measured_length[s] is robust */
    char lengths_source[12];  /* "static" (options.static_length), "running" (this
                                 trial's joint centres) or "" (none measured) */
    double fit_rms_given_mm;  /* RMS fit residual with the caller's lengths (NaN if
                                 not computed: no kinematics or no fit) */
    char body_mass_source[12]; /* "subject", "file", "grf", "default" */
    double body_mass_grf;     /* kg, the GRF estimate (NaN without whole strides) */
    double body_mass_grf_sd;  /* kg, SD over its strides */
    int body_mass_strides;    /* strides integrated for it */
    double fsa_standing_deg[2]; /* deg, the foot strike angle of the standing foot
                                   (SL_FOOT_LEFT, RIGHT) in the static trial, which
                                   every strike's foot_strike_angle has had
                                   subtracted (Altman and Davis 2012: referenced to
                                   standing); 0 when fsa_standing is 0 */
    int fsa_standing;           /* 1: foot strike angles referenced to the static
                                   trial's standing feet; 0: to the model's sole */
    char belt_speed_source[12]; /* "option", "file", "estimated", "none" */
    double belt_speed_estimated; /* m/s, the stance-foot estimate (NaN if not made) */

    /* quality */
    char map_name[SL_NAME_LEN];
    int point_status[SL_NPOINT];     /* enum sl_point_status */
    int point_gap_frames[SL_NPOINT]; /* frames filled by interpolation */
    char missing_labels[256];        /* comma-separated file labels that were needed
                                        and absent, "" if none */
    double rms_residual_mm[SL_NPOINT]; /* RMS fit residual per point over the
                                          fitted frames, NaN if not fitted */
    double rms_residual_total_mm;
    double rms_residual_legs_mm;  /* the same over the hip's and the legs' points (the
                                     fit's first stage), NaN if not fitted */
    double rms_residual_upper_mm; /* over the upper body's points, fitted with the
                                     legs' hip held; NaN without them */
    /* the fit residual over the trial: the RMS over the points of each of
     * about 100 frames spread evenly (those of rms_residual_mm), model used */
    int nfit_series;
    double fit_series_t[SL_FIT_SERIES_MAX];  /* s from the first frame */
    double fit_series_mm[SL_FIT_SERIES_MAX]; /* mm */
    /* joint centres (jc): how each model point was made (docs/pipeline.md,
     * "Joint centres"; strikelab/jc.h) */
    char marker_set[SL_NAME_LEN];      /* built-in marker set detected, "" for a
                                          user map or the joint-centres preset */
    int marker_set_labels;             /* file labels the map uses */
    int marker_set_size;               /* labels in the set's table (0: not a set) */
    int point_method[SL_NPOINT];       /* enum sl_jc_method (strikelab/jc.h) */
    double jc_residual_mm[SL_NPOINT];  /* SCoRE residual (RMS distance between the
                                          two clusters' estimates), NaN if not
                                          functional */
    char hip_regression[16];           /* "bell1990", "harrington2007", "" */
    unsigned estimated_points;         /* bit p: point p is estimated */
    int variant_estimated[SL_NVARIANT]; /* 1: the variant uses an estimated point */
    int upper_body_estimated[SL_NVARIANT]; /* 1: its strikes' upper body is estimated
                                            from a posture prior (sl_strike's) */
    /* the events the file carries (C3D EVENT), as read (strikelab/trial.h) */
    int nfile_events;
    sl_trial_event file_events[SL_TRIAL_MAX_EVENTS];
    char static_source[256];           /* static trial used, "" none */
    char jc_warnings[1024];            /* joint-centre problems, each naming the
                                          file, the label and the point; "" none */
    int variant_available[SL_NVARIANT];  /* segments of the variant all present */
    char variant_skipped[SL_NVARIANT][SL_REASON_LEN]; /* why a variant is skipped for
                                                        the whole trial, "" if not */
    char warnings[1024];      /* trial-level notes, "" if none */
    /* gait (readers) */
    int gait;                 /* enum sl_gait, from the trial's contacts */
    char gait_reason[SL_REASON_LEN]; /* what decided it, in words */
    double gait_median_stance_s; /* s, NaN if no complete stance */
    int gait_double_support;  /* contact pairs loaded together (other foot or plate) */
    int gait_flights;         /* gaps of SL_GAIT flight length with nothing loaded */

    /* every parameter used (the map used is in options.map) */
    sl_pipeline_options options;

    int nstrikes;
    sl_strike *strikes;       /* [nstrikes], owned, in onset order */

    /* trial-level plausibility (trial_gates.c, docs/pipeline.md "Plausibility
     * gates"): which way is up by each kind of evidence (-1 none or unclear),
     * and whether they conflict */
    int vertical_markers;     /* lab axis the mapped body points say is up */
    int vertical_forces;      /* lab axis the plates' loads say is up */
    int vertical_static;      /* lab axis the static trial's standing posture says */
    int vertical_conflict;    /* 1: the evidence (or a stated axis) disagrees: every
                                 strike fails gate vertical_axis */
    char vertical_note[SL_REASON_LEN * 2]; /* what decided the vertical, in words */
    int nimplausible;         /* strikes made SL_STRIKE_IMPLAUSIBLE */
} sl_analysis;

/* ---- entry points -------------------------------------------------------- */

/* Zero an analysis (before add_input / analyze). */
void sl_analysis_init(sl_analysis *a);

/* Record one input file's name and SHA-256 (call before or after analyze;
 * at most SL_MAX_INPUTS, extra ones give SL_ERANGE). */
SL_MUST_CHECK int sl_analysis_add_input(sl_analysis *a, const char *name, const uint8_t *data,
                                        size_t n, sl_error *err);
/* The same with the input's SHA-256 (64 lowercase hex digits) already
 * known, e.g. computed while the bytes arrived: not computed again. */
SL_MUST_CHECK int sl_analysis_add_input_sha256(sl_analysis *a, const char *name,
                                               const char sha256_hex[65], sl_error *err);

/* Analyse a trial with a model (the subject's anthropometrics; body_mass
 * gives BW). opt NULL means defaults. out must have been sl_analysis_init'ed
 * (its inputs are kept). A trial with no strike succeeds with nstrikes = 0
 * and a warning; errors are for unusable input (no points and no plates,
 * bad options). On error out holds no strikes. */
SL_MUST_CHECK int sl_pipeline_analyze(sl_analysis *out, const sl_trial *trial,
                                      const sl_model *model, const sl_pipeline_options *opt,
                                      sl_error *err);

/* The same with a static calibration trial of the same subject (NULL: none):
 * anatomical landmarks seen only in the static trial (epicondyles,
 * malleoli) are rebuilt in the running trial from their segment's cluster
 * (docs/pipeline.md, "Joint centres"). A static trial that does not fit the
 * marker set is reported in jc_warnings, never an error. */
SL_MUST_CHECK int sl_pipeline_analyze_with_static(sl_analysis *out, const sl_trial *trial,
                                                  const sl_trial *static_trial,
                                                  const sl_model *model,
                                                  const sl_pipeline_options *opt, sl_error *err);

void sl_analysis_free(sl_analysis *a);

/* Status name: "ok", "no_si", "off_plate", "gap", "edge", "no_kinematics",
 * "foot_unknown", "model", "walking", "implausible". */
const char *sl_strike_status_name(int status);

/* ---- force indices on one curve (exposed for tests) ---------------------- */

/* Force indices of one stance: fy[0..n-1] vertical force (N) at rate Hz,
 * sample 0 = onset, n = stance length. Fills the force fields of s (F_imp ...
 * active_peak, has_transient, stance_time, body_weight_n). */
SL_MUST_CHECK int sl_force_indices(sl_strike *s, const double *fy, size_t n, double rate,
                                   double body_mass, sl_error *err);

#ifdef __cplusplus
}
#endif
#endif
