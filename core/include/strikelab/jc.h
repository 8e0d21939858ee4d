/* strikelab joint centres: the 13 model points from real lab marker sets.
 *
 * The building blocks of the pipeline's joint-centre stage (docs/pipeline.md,
 * "Joint centres"), public so that they can be tested on constructed data:
 *   - a least-squares rigid fit of a marker cluster (Soderkvist & Wedin 1993),
 *   - calibrated anatomical landmarks from a static trial (Cappozzo et al. 1995),
 *   - the functional joint centre of two clusters (SCoRE, Ehrig et al. 2006),
 *   - regressions: hip (Harrington et al. 2007; Bell et al. 1990 is in map.c),
 *     shoulder (Rab et al. 2002), and estimated head / hand points,
 *   - marker sets recognised by their labels (data tables, jc_sets.c).
 *
 * Coordinates: lab frame, metres. Rotation matrices are row-major 3x3
 * (R[3*i+j]). A pose x' = R x + t maps a cluster's reference positions to its
 * current ones. No allocation anywhere here; every function is thread-safe.
 */
#ifndef STRIKELAB_JC_H
#define STRIKELAB_JC_H

#include "strikelab/error.h"
#include "strikelab/model.h"
#include "strikelab/pipeline.h"
#include "strikelab/trial.h"

#ifdef __cplusplus
extern "C" {
#endif

/* How a model point was obtained (sl_analysis.point_method). */
enum sl_jc_method {
    SL_JC_MISSING = 0,    /* no evidence in the data */
    SL_JC_MARKER = 1,     /* a marker (or the mean of markers) placed on it */
    SL_JC_LANDMARKS = 2,  /* midpoint of a medial/lateral landmark pair, or a
                             lateral marker moved medially by a stated offset */
    SL_JC_REGRESSION = 3, /* hip from the pelvis, shoulder from the acromia */
    SL_JC_STATIC = 4,     /* calibrated anatomical landmark (static trial) */
    SL_JC_FUNCTIONAL = 5, /* SCoRE centre of two clusters in the running trial */
    SL_JC_ESTIMATED = 6,  /* placed from the trunk with anthropometric proportions */
    SL_JC_NMETHOD
};

/* "missing", "marker", "landmarks", "regression", "static", "functional",
 * "estimated"; "?" out of range. */
const char *sl_jc_method_name(int method);

/* ---- rigid fit (jc_rigid.c) --------------------------------------------- */

/* Least-squares rigid motion (R, t) minimising sum |R ref_i + t - cur_i|^2
 * over the n markers (ref, cur: [n][3]) that are finite in both; R is a
 * proper rotation (det +1, also when the best orthogonal map would be a
 * reflection). rms (may be NULL): RMS residual, m. SL_ENODATA with fewer
 * than 3 valid markers, SL_EINVAL when they are collinear (within 1 mm). */
SL_MUST_CHECK int sl_jc_rigid_fit(const double *ref, const double *cur, int n, double R[9],
                                  double t[3], double *rms, sl_error *err);
/* The same, with spread_ok the markers (bit i: marker i) on which the
 * reference is already known not to be collinear: a fit on exactly those
 * markers skips that test (its result would be the same), any other set is
 * tested. 0: always tested. */
SL_MUST_CHECK int sl_jc_rigid_fit_spread(const double *ref, const double *cur, int n,
                                         unsigned spread_ok, double R[9], double t[3], double *rms,
                                         sl_error *err);

/* out = R x + t (out may alias x). */
void sl_jc_pose_apply(const double R[9], const double t[3], const double x[3], double out[3]);

/* ---- calibrated anatomical landmarks (jc_static.c) ---------------------- */

#define SL_JC_MAX_CLUSTER 8

/* A landmark expressed in its segment cluster's technical frame: the
 * cluster's static positions are the reference pose, so the landmark's
 * static position is its technical-frame coordinate (Cappozzo et al. 1995). */
typedef struct sl_jc_cal {
    int n;                                /* cluster markers */
    double cluster[SL_JC_MAX_CLUSTER][3]; /* static positions, m (NaN: not seen) */
    double landmark[3];                   /* static position, m */
    unsigned spread_ok; /* the markers the calibration's fit found not collinear (bits) */
} sl_jc_cal;

/* Mean position of trial point idx over its valid frames (a static trial);
 * -1 if never valid. */
int sl_jc_mean_position(const sl_trial *t, int idx, double out[3]);

/* Calibrate: cluster_static [n][3], the landmark's static position.
 * SL_ERANGE for n > SL_JC_MAX_CLUSTER, SL_ENODATA for fewer than 3 markers
 * seen, SL_EINVAL if they are collinear. */
SL_MUST_CHECK int sl_jc_static_calibrate(sl_jc_cal *cal, const double *cluster_static, int n,
                                         const double landmark[3], sl_error *err);

/* Rebuild the landmark from the cluster's current positions [cal->n][3]
 * (NaN for markers not seen in this frame): rigid fit, then R l + t. */
SL_MUST_CHECK int sl_jc_static_rebuild(const sl_jc_cal *cal, const double *cluster_now,
                                       double out[3], sl_error *err);

/* A cluster's markers in the static trial against the running trial: a
 * rigid cluster keeps the distances between its markers, so a marker whose
 * label was swapped with another's, that was moved on the skin or shoe, or
 * that is lost between the two trials shows in them (issue 19 item 5:
 * RBDS001's R.MT1 and R.MT5 are swapped between its running and its static
 * trial). */
enum sl_jc_fault {
    SL_JC_FAULT_NONE = 0,        /* every distance within the tolerance */
    SL_JC_FAULT_SWAPPED = 1,     /* markers a and b: exchanging their static
                                    positions makes every distance agree */
    SL_JC_FAULT_MOVED = 2,       /* marker a: without it every distance agrees */
    SL_JC_FAULT_INCONSISTENT = 3 /* none of these explains it (not rigid, or
                                    more than one fault) */
};

typedef struct sl_jc_check {
    int fault;      /* enum sl_jc_fault */
    int a, b;       /* cluster indices (see fault); -1 none */
    unsigned lost;  /* bit i: marker i not in both trials (left out of the check) */
    double worst_m; /* the largest change of a distance, as labelled */
    double after_m; /* the largest change once the fault is allowed for */
} sl_jc_check;

/* The tolerance of sl_jc_cluster_check in the pipeline: 15 mm (skin and
 * shoe markers of one segment keep their distances within a few mm
 * during running: RBDS001's left foot within 3 mm). */
#define SL_JC_CHECK_TOL_M 0.015

/* ref [n][3]: the cluster's static positions (NaN: not in the static
 * trial); run, ridx[n]: its markers in the running trial (-1: absent). The
 * running trial's distances are the median over up to 400 frames spread
 * over the trial. n <= SL_JC_MAX_CLUSTER. No allocation. */
void sl_jc_cluster_check(sl_jc_check *out, const double *ref, const sl_trial *run, const int *ridx,
                         int n, double tol_m);

/* ---- SCoRE (jc_functional.c) ------------------------------------------- */

/* Normal equations of the symmetrical centre of rotation estimation: find
 * c_a, c_b (in the reference poses of clusters a and b) such that
 * R_a c_a + t_a = R_b c_b + t_b in every frame. Directions the motion does not
 * determine (a hinge's axis) are resolved toward the prior. */
typedef struct sl_jc_score {
    double ata[36];
    double atb[6];
    double prior[3];
    int nframes;
} sl_jc_score;

void sl_jc_score_init(sl_jc_score *s, const double prior[3]);
void sl_jc_score_add(sl_jc_score *s, const double Ra[9], const double ta[3], const double Rb[9],
                     const double tb[3]);
/* SL_ENODATA with fewer than 10 frames, SL_EINVAL when the two clusters did
 * not move relative to each other (no rotation to find a centre from). */
SL_MUST_CHECK int sl_jc_score_solve(const sl_jc_score *s, double ca[3], double cb[3],
                                    sl_error *err);

/* ---- functional shoulder: sphere fit (jc_functional.c) ---------------- */

/* The glenohumeral centre as the centre of the sphere the elbow marker moves
 * on relative to its acromion marker, in a trunk frame (x anterior, y up
 * along the trunk, z from the left to the right acromion): the algebraic
 * (Kasa) least-squares sphere, centred on the points' mean. Moments of the
 * points are accumulated one by one (no storage); directions along which the
 * elbow hardly moves (eigenvalues of its scatter below 1% of the largest)
 * are solved toward the prior. */
typedef struct sl_jc_sphere {
    double n;
    double s[3];   /* sum p */
    double spp[9]; /* sum p p^T */
    double spq[3]; /* sum p |p|^2 */
    double sqq;    /* sum |p|^2 */
} sl_jc_sphere;

void sl_jc_sphere_init(sl_jc_sphere *s);
/* one point (local frame, m); NaN points are skipped */
void sl_jc_sphere_add(sl_jc_sphere *s, const double p[3]);
/* The centre c and radius r. SL_ENODATA with fewer than 10 points, SL_EINVAL
 * when the points span fewer than 2 directions (no sphere to fit). *rank: the
 * directions the points determined (1..3). */
SL_MUST_CHECK int sl_jc_sphere_solve(const sl_jc_sphere *s, const double prior[3], double c[3],
                                     double *r, int *rank, sl_error *err);

/* ---- regressions and estimates (jc_regression.c) ----------------------- */

/* Mid-hip joint centre (midpoint of the two HJCs) by Harrington et al. 2007:
 * pelvis frame at the ASIS midpoint, PW = inter-ASIS width, PD = ASIS
 * midpoint to posterior point (PSIS midpoint or sacrum); each HJC at
 * (-0.24 PD - 9.9 mm, -0.30 PW - 10.9 mm, +-(0.33 PW + 7.3 mm)). vaxis keeps
 * the pelvis frame up. -1 for a degenerate pelvis. */
int sl_jc_hip_harrington(const double lasi[3], const double rasi[3], const double post[3],
                         int vaxis, double out[3]);

/* Mid-shoulder joint centre from the two acromion markers (Rab et al. 2002):
 * each glenohumeral centre 17% of the bi-acromial width below its acromion,
 * along down (unit, e.g. shoulder -> hip). -1 if degenerate. */
int sl_jc_shoulder_rab(const double lacr[3], const double racr[3], const double down[3],
                       double out[3]);

/* An estimated distal point: from + length * unit(from - base), i.e. the
 * segment continues the line base -> from (head: base hip, from shoulder,
 * the model's head length; hand: base shoulder, from elbow, forearm length).
 * -1 if base and from coincide. */
int sl_jc_estimate_along(const double base[3], const double from[3], double length, double out[3]);

/* ---- marker sets (jc_sets.c) -------------------------------------------- */

/* The map a marker set gives this trial: per point the first of its rules
 * whose labels exist (static rules also need the static trial's landmarks).
 * Returns the number of model points mapped; *used: the distinct file labels
 * the map uses. */
int sl_jc_set_resolve(sl_marker_map *map, int set, const sl_trial *run,
                      const sl_trial *static_trial, int *used);

/* Number of built-in marker sets and their names ("plug-in-gait", ...). */
int sl_jc_nsets(void);
const char *sl_jc_set_name(int set);
/* Labels in a set's table. */
int sl_jc_set_size(int set);

/* Pick the marker set (or the joint-centres preset) that maps the most
 * points of run; ties go to the set using more of the file's labels.
 * *set: its index, -1 for joint-centres; *used: labels used. notes (may be
 * NULL): why the static trial's landmarks could not be used, per point. */
void sl_jc_auto(sl_marker_map *map, const sl_trial *run, const sl_trial *static_trial, int *set,
                int *used, char *notes, size_t nnotes);

#ifdef __cplusplus
}
#endif
#endif
