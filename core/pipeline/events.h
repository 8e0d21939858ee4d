/* events.h: contact events on a force plate (events.c), the gait of a
 * trial from its contacts (gait.c) and the foot strike angle with the SI
 * from it (fsa.c). Internal to the pipeline (not public API); decisions and
 * measurements in docs/pipeline.md, "Contact events and gait" and
 * "Kinematics-only trials". */
#ifndef SL_PIPELINE_EVENTS_H
#define SL_PIPELINE_EVENTS_H

#include <stddef.h>

#include "pipeline_internal.h"

/* ---- plate contacts (events.c) ------------------------------------------- */

/* The unloaded level is estimated in two steps: a low percentile of the
 * whole signal (robust to the loaded share of the trial, up to 1 - this),
 * then the median of the samples within the onset threshold of that level. */
#define SL_EV_BASELINE_PERCENTILE 0.05
/* fewer unloaded samples than this share of the trial: no baseline is
 * estimated (0 N is used and the plate is flagged) */
#define SL_EV_BASELINE_MIN_SHARE 0.05
/* a baseline larger than this (in body weights, either sign) is not an
 * offset but a load (a plate stood on all along): not subtracted, flagged */
#define SL_EV_BASELINE_MAX_BW 0.25
/* hysteresis: a contact ends only when the corrected force falls below this
 * fraction of the onset threshold (10 N for the default 20 N) */
#define SL_EV_RELEASE_FRACTION 0.5
/* a stance reaches at least this peak vertical force (body weights); lighter
 * loaded intervals (a foot brushing the plate, baseline noise, cable
 * artefacts) are not stances. Walking reaches about 1.1 BW, running 2-3 BW. */
#define SL_EV_MIN_PEAK_BW 0.3

typedef struct sl_plate_event_params {
    double threshold_n;  /* onset: the first sample above it (corrected signal) */
    double release_n;    /* the contact lasts until the corrected force falls below it
                            (<= threshold_n) */
    size_t min_len;      /* samples: shorter contacts are rejected (spikes) */
    size_t max_len;      /* samples: longer complete contacts are rejected (standing) */
    double min_peak_n;   /* N: contacts whose corrected peak stays below are rejected */
    double max_baseline_n; /* N: a larger |baseline| is not subtracted */
} sl_plate_event_params;

typedef struct sl_plate_event_stats {
    double baseline_n;   /* N, the unloaded level subtracted (0 if none was) */
    int baseline_ok;     /* 1 estimated and subtracted; 0 too few unloaded samples or
                            too large (see above): nothing subtracted */
    int rejected_short;  /* loaded intervals shorter than min_len (spikes) */
    int rejected_long;   /* complete intervals longer than max_len */
    int rejected_light;  /* intervals whose peak stays under min_peak_n */
    int at_start;        /* 1 if the plate was loaded at sample 0 (that interval is
                            never a strike) */
} sl_plate_event_stats;

/* The plate's unloaded level: fy[0..n-1] (stride in doubles), work[n]
 * scratch. *baseline the level (N), *ok as baseline_ok above (with ok 0,
 * *baseline is the estimate that was refused, or 0). SL_EINVAL on bad
 * arguments. */
int sl_plate_baseline(double *baseline, int *ok, const double *fy, size_t stride, size_t n,
                      double threshold_n, double max_baseline_n, double *work, sl_error *err);

/* Contacts of one plate: fy[0..n-1] the vertical force (N, up), corrected in
 * place by the baseline; work[n] scratch. Each contact: on = the first
 * sample above threshold_n, off = the first sample below threshold_n after
 * the contact's last sample above it, the contact lasting until the force
 * falls below release_n; accepted when min_len <= off - on <= max_len (or
 * still loaded at the end) and its peak reaches min_peak_n. *nev the count
 * (at most max). No allocation. */
int sl_plate_events(sl_force_event *ev, int max, int *nev, sl_plate_event_stats *st, double *fy,
                    size_t n, const sl_plate_event_params *p, double *work, sl_error *err);

/* The pipeline's parameters for rate (Hz) and body mass (kg): threshold and
 * durations from the options, release, minimum load and largest baseline
 * from the constants above. */
void sl_pipe_event_params(sl_plate_event_params *p, const sl_pipeline_options *o, double rate,
                          double body_mass);

/* The trial-level notes of the plate detection (rejected spikes and light
 * contacts, plates whose baseline was not subtracted: nobase lists them,
 * 1-based) appended to warnings. */
void sl_pipe_event_notes(char *warnings, size_t n, int nshort, int nlight, const char *nobase);

/* ---- gait (gait.c) ------------------------------------------------------- */

/* Two contacts of different feet (or on different plates) loaded together
 * for at least this long: double support. */
#define SL_GAIT_MIN_OVERLAP_S 0.04
/* ... and starting at least this much apart: a foot landing across two
 * plates loads both within a few milliseconds; two feet do not */
#define SL_GAIT_MIN_STAGGER_S 0.1
/* Consecutive contacts separated by a gap in [MIN, MAX]: a flight phase
 * (no room for a swing or an unseen stance in a gap that short). */
#define SL_GAIT_MIN_FLIGHT_S 0.02
#define SL_GAIT_MAX_FLIGHT_S 0.25
/* median stance time at or above this: walking; at or below RUN_MAX:
 * running (when neither double support nor flight decides) */
#define SL_GAIT_WALK_MIN_STANCE_S 0.5
#define SL_GAIT_RUN_MAX_STANCE_S 0.4
#define SL_GAIT_MAX_CONTACTS 512

/* One contact for the classifier. */
typedef struct sl_gait_contact {
    double on, off;  /* s; off NaN if unknown (not used for stance or overlap) */
    int foot;        /* SL_FOOT_LEFT / SL_FOOT_RIGHT, -1 unknown */
    int plate;       /* 0-based, -1 none (kinematic) */
} sl_gait_contact;

typedef struct sl_gait_result {
    int gait;                 /* enum sl_gait (pipeline.h) */
    int ncontacts;            /* complete contacts used */
    double median_stance_s;   /* NaN if none */
    int double_support;       /* pairs of contacts loaded together */
    int flights;              /* gaps judged flight phases */
    char reason[SL_REASON_LEN]; /* what decided, in words */
} sl_gait_result;

/* Classify from contacts c[0..n-1] (any order; at most SL_GAIT_MAX_CONTACTS
 * are used). No allocation. */
int sl_gait_classify(sl_gait_result *out, const sl_gait_contact *c, int n, sl_error *err);

/* The trial's gait from its strikes (onset, toe-off, foot, plate), into
 * a's gait block; then, for a walking trial without o->analyse_walking,
 * every strike gets SL_STRIKE_WALKING with a reason, and no impact or
 * model indicators (stance time, active peak, impulse and SI stay).
 * Returns SL_OK. */
int sl_pipe_gait(sl_analysis *a, sl_strike *s, int ns, const sl_pipeline_options *o,
                 sl_error *err);

/* ---- foot strike angle (fsa.c) ------------------------------------------ */

/* Mo et al. 2021's cut-offs (deg): FSA above RFS_MIN is a rearfoot strike,
 * below FFS_MAX a forefoot strike, between a midfoot strike */
#define SL_FSA_RFS_MIN_DEG 7.4
#define SL_FSA_FFS_MAX_DEG (-0.8)
/* the SI given for each pattern (as for a stated pattern) */
#define SL_SI_TYPICAL_RFS 0.15
#define SL_SI_TYPICAL_MFS 0.50
#define SL_SI_TYPICAL_FFS 0.73

/* The FSA (deg, toe up positive) of the model sole at the given ankle and
 * foot points (sagittal frame, X forward, Y up). */
int sl_foot_strike_angle(double *fsa_deg, const sl_sole *sole, const double ankle[2],
                         const double foot[2], sl_error *err);

/* SI and pattern from an FSA (the cut-offs above). */
int sl_fsa_strike_index(double *si, const char **pattern, double fsa_deg, sl_error *err);

#endif
