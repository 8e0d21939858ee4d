/* strikelab core: the planar multibody runner model and its impact indicators.
 *
 * Science contract: shared spec model.md (Pamies-Vila et al. 2017). Frame: X
 * forward (progression), Y up, SI units. No I/O, no allocation: every struct
 * here is a flat value the caller owns (stack or its own arrays).
 *
 * Stages, one source file each:
 *   model.c       the anthropometric model (segments, points, sole), Table 4,
 *                 scaling; variants (kept segments, welded joints)
 *   tree.c        rooting the segment graph at a point (the contact ankle)
 *   kinematics.c  state from the 13 points / generalized coordinates, forward
 *                 kinematics, point Jacobians
 *   inertia.c     joint-space mass matrix (composite rigid bodies, O(n^2))
 *   sole.c        strike index <-> contact point (l1, beta)
 *   indicators.c  T, Tc, xi, m_eff, chi, mu_c, Tc_tilde, impulse, qdot_plus
 *   sweep.c       the SI sweep (M factored once per strike)
 *   linalg.c      small dense Cholesky kernels
 *
 * Coordinates: q = (x, y of the root point, absolute angle of every kept
 * segment in tree order). The absolute angle of a segment is atan2 of
 * (distal - proximal), whatever direction the tree walks it. Indicators are
 * physical and do not depend on this choice (tests show it).
 */
#ifndef STRIKELAB_MODEL_H
#define STRIKELAB_MODEL_H

#include "strikelab/constants.h"
#include "strikelab/error.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SL_MAX_SEG 16
#define SL_MAX_POINT (SL_MAX_SEG + 1)
#define SL_MAX_DOF (SL_MAX_SEG + 2)
#define SL_NAME_LEN 24

/* The standard 13 points and 12 segments of model.md, in the spec's order. */
enum sl_point_id {
    SL_P_HIP, SL_P_SHOULDER, SL_P_HEAD, SL_P_ELBOW_R, SL_P_HAND_R, SL_P_ELBOW_L,
    SL_P_HAND_L, SL_P_KNEE_R, SL_P_ANKLE_R, SL_P_FOOT_R, SL_P_KNEE_L, SL_P_ANKLE_L,
    SL_P_FOOT_L, SL_NPOINT
};
enum sl_segment_id {
    SL_S_TRUNK, SL_S_HEAD, SL_S_ARM_R, SL_S_FOREARM_R, SL_S_ARM_L, SL_S_FOREARM_L,
    SL_S_THIGH_R, SL_S_SHANK_R, SL_S_HINDFOOT_R, SL_S_THIGH_L, SL_S_SHANK_L,
    SL_S_HINDFOOT_L, SL_NSEG
};
enum sl_foot { SL_FOOT_LEFT = 0, SL_FOOT_RIGHT = 1 };

/* Inertial parameters of one segment. */
typedef struct sl_segment_params {
    double length;  /* m, proximal to distal point */
    double com[2];  /* m, centre of mass in the segment frame (x' toward distal) */
    double mass;    /* kg, > 0 */
    double inertia; /* kg m^2, about the centre of mass, > 0 */
} sl_segment_params;

/* The sole of one foot: a straight line in the hindfoot frame (origin at the
 * ankle P2, x' toward P1) from the heel (SI = 0) to the toe tip (SI = 1). */
typedef struct sl_sole {
    double heel[2]; /* m, hindfoot frame */
    double toe[2];  /* m, hindfoot frame */
} sl_sole;

/* The anthropometric model: a planar tree of segments between named points. */
typedef struct sl_model {
    int npoint, nseg;
    char point_name[SL_MAX_POINT][SL_NAME_LEN];
    char seg_name[SL_MAX_SEG][SL_NAME_LEN];
    int proximal[SL_MAX_SEG]; /* point index */
    int distal[SL_MAX_SEG];   /* point index */
    sl_segment_params seg[SL_MAX_SEG];
    double body_mass;          /* kg, m_s: divides m_eff for chi */
    int foot_segment[2];       /* hindfoot segment of the left / right foot */
    sl_sole sole[2];           /* left / right */
} sl_model;

/* A model variant: which segments are kept and which are welded together.
 * Segments with the same group label rotate as one rigid body (a locked
 * joint); removed segments carry no mass. */
typedef struct sl_variant {
    char name[SL_NAME_LEN];
    unsigned kept;           /* bit s set: segment s is in the model */
    int group[SL_MAX_SEG];   /* weld label per segment; equal labels = welded */
} sl_variant;

/* The coordinate tree of a (reduced) mass matrix: parent[k] < k (-1 for
 * none) and the ancestors of every coordinate listed nearest first, so the
 * factorization kernels walk small arrays instead of chasing parents. */
typedef struct sl_dof_tree {
    int n;
    signed char parent[SL_MAX_DOF];
    unsigned char nanc[SL_MAX_DOF];
    unsigned char off[SL_MAX_DOF]; /* row k's first entry in a packed array (SL_DOF_PACKED) */
    unsigned char anc[SL_MAX_DOF][SL_MAX_DOF]; /* last: copies take the rows in use */
} sl_dof_tree;
/* Entries of a tree-sparse matrix below its diagonal, packed row after row
 * (row k's at its ancestors, nearest first, from off[k]): at most a chain's. */
#define SL_DOF_PACKED (SL_MAX_DOF * (SL_MAX_DOF - 1) / 2)

/* The segment graph rooted at a point, restricted to the kept segments.
 * Tree index i is a position in a parent-before-child order. */
typedef struct sl_tree {
    int root_point;
    int nseg;                   /* kept segments = angle coordinates */
    int nq;                     /* 2 + nseg */
    int seg[SL_MAX_SEG];        /* model segment of tree index i */
    int parent[SL_MAX_SEG];     /* tree index of the parent, -1 if on the root point */
    int reversed[SL_MAX_SEG];   /* 1 if walked from distal to proximal */
    int near_point[SL_MAX_SEG]; /* point of i on the root side */
    int far_point[SL_MAX_SEG];  /* point of i away from the root */
    int tree_of_seg[SL_MAX_SEG]; /* tree index of model segment s, -1 if not kept */
    /* locked-joint reduction: qdot = S u, S[i][g] = 1 if angle i is in group g */
    int ngroup;
    int group_of[SL_MAX_SEG];   /* reduced angle index of tree index i */
    int group_parent[SL_MAX_SEG]; /* parent group of group g, -1 if on the root point */
    int red_col[SL_MAX_DOF];    /* reduced column of full coordinate c: 0, 1, 2 + group_of */
    int ndof;                   /* 2 + ngroup */
    sl_dof_tree dof;            /* x -> y -> weld groups: the tree of the reduced M */
    /* The model's inertia along the tree, which depends on the model only:
     * computed once here, as a compiled model would (the functions that take
     * a tree and a model expect the model the tree was built from). */
    double total_mass;           /* kg, of the kept segments */
    double seg_len[SL_MAX_SEG];  /* m, signed: near -> far point is seg_len (cos q, sin q) */
    double seg_h[SL_MAX_SEG][2]; /* kg m, in i's frame from its near point: m_i c_i +
                                    (mass beyond i) e_i, inertia.c's h_i */
    double seg_jj[SL_MAX_SEG];   /* kg m^2, M[th_i][th_i] = I_i + m_i |c_i|^2 + m_out L_i^2 */
} sl_tree;

/* A configuration and its velocities in the tree's coordinates, with the
 * cosine and sine of every angle (filled by the constructors below, so the
 * kernels need no trigonometry). */
typedef struct sl_state {
    int nq;
    double q[SL_MAX_DOF];    /* x, y (m) of the root point, then angles (rad) */
    double qdot[SL_MAX_DOF]; /* m/s, rad/s */
    double cs[SL_MAX_SEG];   /* cos(q[2 + i]) */
    double sn[SL_MAX_SEG];   /* sin(q[2 + i]) */
} sl_state;

/* A contact point on the contact hindfoot, model.md: Q = P2 + l1 (cos(th - beta),
 * sin(th - beta)), beta measured clockwise from P2->P1. */
typedef struct sl_contact {
    double l1;   /* m, > 0 */
    double beta; /* rad */
} sl_contact;

/* Everything of model.md's indicator table for one state and contact point. */
typedef struct sl_indicators {
    int ndof;
    double T;        /* J, pre-impact kinetic energy of the variant */
    double Tc;       /* J, effective pre-impact kinetic energy */
    double xi;       /* Tc / T, a fraction */
    double m_eff;    /* kg, normal element of M_eff_v */
    double chi;      /* m_eff / body mass, a fraction */
    double mu_c;     /* critical friction coefficient */
    double Tc_tilde; /* J, 1/2 m_eff ydot_ankle^2 */
    double v_Q[2];   /* m/s, contact point velocity (t, n) */
    double W[2][2];  /* A M^-1 A^T, 1/kg */
    double M_eff_v[2][2]; /* W^-1, kg */
    double impulse[2];    /* N s, -W^-1 v_Q (t, n) */
    double T_plus;        /* J, kinetic energy after the impact */
    double l1, beta;      /* contact geometry used */
    double qdot_plus[SL_MAX_DOF]; /* post-impact velocities in the variant's u */
} sl_indicators;

/* Everything that does not depend on the contact point, for one strike and
 * variant: computed once, then any number of contact points are cheap. */
typedef struct sl_strike_prep {
    int ndof;
    int angle_col;               /* reduced column of the contact hindfoot angle */
    double cos_hf, sin_hf;       /* cosine and sine of the contact hindfoot's angle */
    double body_mass;            /* kg */
    double T;                    /* J */
    double ydot_ankle;           /* m/s, measured vertical velocity of the contact ankle */
    double u[SL_MAX_DOF];        /* pre-impact velocities of the variant */
    double Bu[3];                /* (v_P2x, v_P2y, theta_hf_dot) of u */
    double H[3][3];              /* B M^-1 B^T */
    double B[3][SL_MAX_DOF];     /* rows: contact ankle velocity (x, y), th_HF rate */
    int b_unit;                  /* B is the unit rows of coordinates 0, 1, angle_col */
    sl_dof_tree dof;             /* coordinate tree of the reduced M (x -> y -> angles) */
    /* The LTDL factor M = L^T D L of the reduced mass matrix (sl_linalg_ltdl),
     * packed as the kernels read it: L[k][dof.anc[k][a]] = Lp[dof.off[k] + a].
     * (Until issue 21 the struct kept M and L dense as well; nothing read
     * them and writing them was a tenth of an evaluation.) */
    double D[SL_MAX_DOF];
    double Dinv[SL_MAX_DOF];     /* 1 / D: the solves multiply */
    double Lp[SL_DOF_PACKED];
} sl_strike_prep;

/* ---- model.c ---------------------------------------------------------- */

/* The default model: Table 4 of the paper (inertia read as kg m^2), body
 * mass = sum of segment masses (71.439 kg), default soles. */
void sl_model_default(sl_model *m);

/* The subject of Table 4 (the scaling reference): SL_TABLE4_MASS_KG,
 * SL_TABLE4_HEIGHT_M in strikelab/constants.h */

/* Scale the default table to a subject: masses by mass/72, lengths and COM
 * offsets by height/1.75, inertias by (mass ratio)(length ratio)^2; the soles
 * scale with the hindfoot length. body_mass becomes mass. */
SL_MUST_CHECK int sl_model_scale(sl_model *m, double mass, double height, sl_error *err);

/* The default sole of model.md for a hindfoot of length L_hf: the line
 * through (SI 0.15: l1 = 0.096 L_hf/0.132, beta 78 deg) and (SI 0.73: P1). */
void sl_sole_default(sl_sole *sole, double hindfoot_length);

/* Check every segment for finite, positive length, mass, inertia and finite
 * COM; body_mass > 0. err names the segment field. */
SL_MUST_CHECK int sl_model_validate(const sl_model *m, sl_error *err);

int sl_model_point_index(const sl_model *m, const char *name);   /* -1 if none */
int sl_model_segment_index(const sl_model *m, const char *name); /* -1 if none */

/* The built-in variants: "full", "hat", "4seg", "3seg", "2seg" for a contact
 * foot. Returns SL_EINVAL for an unknown name. */
SL_MUST_CHECK int sl_variant_builtin(sl_variant *v, const sl_model *m, const char *name, int foot,
                                     sl_error *err);

/* A variant keeping every segment with no welds. */
void sl_variant_all(sl_variant *v, const sl_model *m);

/* Weld segments a and b (they must share a point). */
SL_MUST_CHECK int sl_variant_weld(sl_variant *v, const sl_model *m, int a, int b, sl_error *err);

/* ---- tree.c ------------------------------------------------------------ */

/* Root the kept segments of v at root_point. Fails if the kept segments are
 * not one connected tree touching the root point. */
SL_MUST_CHECK int sl_tree_build(sl_tree *t, const sl_model *m, const sl_variant *v, int root_point,
                                sl_error *err);

/* ---- kinematics.c ---------------------------------------------------- */

/* State from point positions and velocities (points[npoint][2], m; vels
 * [npoint][2], m/s). Angles are atan2(distal - proximal); rates (r x v)/|r|^2.
 * Only points of kept segments are read. Fails on non-finite numbers or a
 * zero-length segment, naming the point. */
SL_MUST_CHECK int sl_kin_state_from_points(sl_state *s, const sl_tree *t, const sl_model *m,
                                           const double (*points)[2], const double (*vels)[2],
                                           sl_error *err);

/* State from generalized coordinates directly (q, qdot: t->nq entries).
 * Fails on non-finite numbers. */
SL_MUST_CHECK int sl_kin_state_from_q(sl_state *s, const sl_tree *t, const double *q,
                                      const double *qdot, sl_error *err);

/* Positions of every point reachable in the tree (model lengths), in
 * out[npoint][2]; unreachable points are set to NaN. */
void sl_kin_points(double (*out)[2], const sl_tree *t, const sl_model *m, const sl_state *st);

/* Jacobian (2 x nq, row-major in J[2][SL_MAX_DOF]) of the point at local
 * coordinates p_local in the frame of model segment s (which must be kept). */
void sl_kin_jacobian(double J[2][SL_MAX_DOF], const sl_tree *t, const sl_model *m,
                     const sl_state *st, int s, const double p_local[2]);

/* World position of the point p_local of model segment s. */
void sl_kin_point_position(double out[2], const sl_tree *t, const sl_model *m,
                           const sl_state *st, int s, const double p_local[2]);

/* ---- inertia.c -------------------------------------------------------- */

/* Joint-space mass matrix M (nq x nq) of the tree at q by composite rigid
 * bodies, O(n^2), no allocation. The inertia is the tree's (sl_tree_build
 * keeps its model's constants): m must be the model t was built from. */
void sl_inertia_mass_matrix(double M[SL_MAX_DOF][SL_MAX_DOF], const sl_tree *t,
                            const sl_model *m, const sl_state *st);

/* Reduce to the locked variant: Mr = S^T M S (ndof x ndof). */
void sl_inertia_reduce(double Mr[SL_MAX_DOF][SL_MAX_DOF],
                       const double M[SL_MAX_DOF][SL_MAX_DOF], const sl_tree *t);

/* ---- sole.c ----------------------------------------------------------- */

/* Contact geometry (l1, beta) of the sole point at strike index si in [0,1]. */
SL_MUST_CHECK int sl_sole_contact(sl_contact *c, const sl_sole *sole, double si, sl_error *err);

/* Strike index of the sole point nearest to a point in the hindfoot frame
 * (projection on the heel-toe line, clamped to [0, 1]). */
double sl_sole_strike_index(const sl_sole *sole, const double p_local[2]);

/* Pattern by SI: "RFS" (< SL_SI_RFS_BELOW), "MFS" (< SL_SI_MFS_BELOW),
 * "FFS". model.md's ranges are RFS 0-0.33, MFS 0.34-0.67, FFS 0.68-1; the
 * gaps are split. */
#define SL_SI_RFS_BELOW 0.335
#define SL_SI_MFS_BELOW 0.675
const char *sl_sole_pattern(double si);

/* ---- indicators.c ------------------------------------------------------ */

/* Prepare one strike: reduced M, its factor, B M^-1 B^T and the variant's
 * pre-impact velocities u = Mr^-1 S^T M qdot. contact_segment is the model
 * segment of the contact hindfoot (whose proximal point is P2). */
SL_MUST_CHECK int sl_ind_prepare(sl_strike_prep *p, const sl_tree *t, const sl_model *m,
                                 const sl_state *s, int contact_segment, sl_error *err);

/* All indicators at one contact point. If want_qdot_plus is 0, qdot_plus is
 * left untouched and T_plus = T - Tc (an identity); else both are computed
 * explicitly. */
SL_MUST_CHECK int sl_ind_at_contact(sl_indicators *out, const sl_strike_prep *p,
                                    const sl_contact *c, int want_qdot_plus, sl_error *err);

/* The same at a contact point given in the hindfoot frame (m; origin at
 * the ankle P2, x' toward P1): no trigonometry but for l1 and beta. */
SL_MUST_CHECK int sl_ind_at_point(sl_indicators *out, const sl_strike_prep *p,
                                  const double p_local[2], int want_qdot_plus, sl_error *err);

/* ---- sweep.c ----------------------------------------------------------- */

/* Indicators at n strike indices si[0..n-1] for one prepared strike (no
 * allocation: rows[n] is the caller's). */
SL_MUST_CHECK int sl_sweep_run(sl_indicators *rows, const sl_strike_prep *p, const sl_sole *sole,
                               const double *si, int n, sl_error *err);

/* ---- linalg.c ----------------------------------------------------------- */

/* In-place Cholesky of the n x n SPD matrix in L (lower triangle written).
 * Returns SL_ESINGULAR if a pivot is not positive. */
SL_MUST_CHECK int sl_linalg_cholesky(double L[SL_MAX_DOF][SL_MAX_DOF], int n);

/* Solve L L^T x = b in place (b has n entries). */
void sl_linalg_cholesky_solve(const double L[SL_MAX_DOF][SL_MAX_DOF], int n, double *b);

/* The ancestor lists of a coordinate tree given by parent[0..n-1]
 * (parent[k] < k, -1 for a root). */
void sl_dof_tree_init(sl_dof_tree *d, const int *parent, int n);

/* Tree-sparse factorization M = L^T D L (Featherstone's LTDL) in place:
 * M[k][i] may be non-zero only for i an ancestor of k in d. No fill-in;
 * cost is the sum of squared depths instead of n^3/6. The ancestor entries
 * become L, the diagonal D. Returns SL_ESINGULAR if a pivot is not positive. */
SL_MUST_CHECK int sl_linalg_ltdl(double H[SL_MAX_DOF][SL_MAX_DOF], const sl_dof_tree *d);

/* Solve M x = b in place with the factor of sl_linalg_ltdl. */
void sl_linalg_ltdl_solve(const double H[SL_MAX_DOF][SL_MAX_DOF], const sl_dof_tree *d,
                          double *b);

/* ---- posture.c --------------------------------------------------------- */

/* A whole-body posture by absolute segment angles, rooted at the contact
 * ankle: what a person thinks in (trunk lean, thigh angle, ...) and what the
 * examples, benchmarks and the what-if view start from. */
typedef struct sl_posture {
    int foot;                  /* contact foot */
    double ankle[2];           /* m, contact ankle P2 */
    double ankle_vel[2];       /* m/s */
    double angle_deg[SL_MAX_SEG]; /* absolute angle of each model segment, deg */
    double rate[SL_MAX_SEG];      /* its angular rate, rad/s */
} sl_posture;

/* Realistic touchdown postures of a runner at 8 km/h in the belt frame,
 * pattern "RFS" or "FFS" (docs/postures.md says how they were built). */
SL_MUST_CHECK int sl_posture_example(sl_posture *p, const char *pattern, int foot, sl_error *err);
/* The example postures' names ("RFS", "FFS"; NULL past the last) and the
 * strike index each touches down at. */
const char *sl_posture_example_name(int k, double *strike_index);

/* The 13 points and their velocities ([npoint][2]) of a posture, with the
 * model's segment lengths. */
SL_MUST_CHECK int sl_posture_points(double (*points)[2], double (*vels)[2], const sl_model *m,
                                    const sl_posture *p, sl_error *err);

/* ---- convenience: one state, one variant, one contact ------------------ */

/* The chain up to the prepared strike: check the model, build the variant's
 * tree rooted at the contact ankle, read the state from the points
 * ([npoint][2], model point order), prepare. Any number of contact points
 * (sl_ind_at_contact, sl_sweep_run) then follow. */
SL_MUST_CHECK int sl_prepare_points(sl_strike_prep *p, const sl_model *m, const sl_variant *v,
                                    int foot, const double (*points)[2], const double (*vels)[2],
                                    sl_error *err);

/* The whole chain for one contact point: sl_prepare_points, then the
 * indicators (with qdot_plus). */
SL_MUST_CHECK int sl_evaluate_points(sl_indicators *out, const sl_model *m, const sl_variant *v,
                                     int foot, const double (*points)[2], const double (*vels)[2],
                                     const sl_contact *c, sl_error *err);

const char *sl_core_version(void);

#ifdef __cplusplus
}
#endif
#endif
