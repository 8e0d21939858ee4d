/* test_joint_centres.c: the joint-centre methods on constructed data with
 * known centres: the rigid fit (exact on noise-free data, equal to the SVD
 * solution on noisy and nearly flat clusters, a proper rotation
 * on reflections, refusals), the calibrated landmarks of a static pose moved
 * rigidly, SCoRE on a cluster pair rotating about a known point (ball and
 * hinge), the functional shoulder's sphere fit, the Harrington and Rab regressions, the estimates,
 * and marker-set detection by labels. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <gsl/gsl_linalg.h>

#include "strikelab/constants.h"
#include "strikelab/jc.h"
#include "strikelab/pipeline.h"

/* rotation about unit axis u by angle a (Rodrigues), row-major */
static void rot(const double u0[3], double a, double R[9]) {
    double n = sqrt(u0[0] * u0[0] + u0[1] * u0[1] + u0[2] * u0[2]);
    double u[3] = {u0[0] / n, u0[1] / n, u0[2] / n}, c = cos(a), s = sin(a), C = 1 - c;
    R[0] = c + u[0] * u[0] * C, R[1] = u[0] * u[1] * C - u[2] * s,
    R[2] = u[0] * u[2] * C + u[1] * s;
    R[3] = u[1] * u[0] * C + u[2] * s, R[4] = c + u[1] * u[1] * C,
    R[5] = u[1] * u[2] * C - u[0] * s;
    R[6] = u[2] * u[0] * C - u[1] * s, R[7] = u[2] * u[1] * C + u[0] * s,
    R[8] = c + u[2] * u[2] * C;
}

static double det3(const double *R) {
    return R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) +
           R[2] * (R[3] * R[7] - R[4] * R[6]);
}

static double dist3(const double *a, const double *b) {
    return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                (a[2] - b[2]) * (a[2] - b[2]));
}

/* x' = R (x - c) + c + d: rotation about c, then translation d */
static void move(const double R[9], const double c[3], const double d[3], const double *x, int n,
                 double *out) {
    for (int i = 0; i < n; i++) {
        double y[3] = {x[3 * i] - c[0], x[3 * i + 1] - c[1], x[3 * i + 2] - c[2]};
        for (int k = 0; k < 3; k++)
            out[3 * i + k] =
                R[3 * k] * y[0] + R[3 * k + 1] * y[1] + R[3 * k + 2] * y[2] + c[k] + d[k];
    }
}

static const double thigh[4][3] = {
    {0.05, 0.02, 0.70}, {-0.03, 0.06, 0.68}, {0.04, 0.05, 0.55}, {-0.02, 0.01, 0.57}};
static const double shank[4][3] = {
    {0.04, 0.03, 0.40}, {-0.02, 0.07, 0.38}, {0.05, 0.06, 0.27}, {-0.01, 0.02, 0.25}};

static void test_rigid_exact(void **st) {
    (void)st;
    double R0[9], t0[3] = {0.3, -1.2, 0.05}, cur[12], R[9], t[3], rms;
    double ax[3] = {0.3, -0.5, 0.8}, zero[3] = {0, 0, 0};
    rot(ax, 1.1, R0);
    move(R0, zero, t0, &thigh[0][0], 4, cur);
    assert_int_equal(sl_jc_rigid_fit(&thigh[0][0], cur, 4, R, t, &rms, NULL), SL_OK);
    for (int i = 0; i < 9; i++)
        assert_true(fabs(R[i] - R0[i]) < 1e-12);
    for (int i = 0; i < 3; i++)
        assert_true(fabs(t[i] - t0[i]) < 1e-12);
    assert_true(rms < 1e-12);
    /* a missing marker (NaN) is skipped: 3 remain */
    cur[3] = NAN;
    assert_int_equal(sl_jc_rigid_fit(&thigh[0][0], cur, 4, R, t, &rms, NULL), SL_OK);
    assert_true(fabs(R[0] - R0[0]) < 1e-12 && rms < 1e-12);
}

static void test_rigid_reflection_and_refusals(void **st) {
    (void)st;
    /* the mirror image of the cluster: the best orthogonal map is a
     * reflection; the fit must still return a rotation */
    double cur[12], R[9], t[3], rms;
    for (int i = 0; i < 4; i++) {
        cur[3 * i] = -thigh[i][0];
        cur[3 * i + 1] = thigh[i][1];
        cur[3 * i + 2] = thigh[i][2];
    }
    assert_int_equal(sl_jc_rigid_fit(&thigh[0][0], cur, 4, R, t, &rms, NULL), SL_OK);
    assert_true(fabs(det3(R) - 1) < 1e-12);
    assert_true(rms > 1e-3); /* a rotation cannot mirror it */
    /* fewer than 3 markers, collinear markers: refused with a message */
    sl_error e;
    assert_int_equal(sl_jc_rigid_fit(&thigh[0][0], &thigh[0][0], 2, R, t, NULL, &e), SL_ENODATA);
    assert_non_null(strstr(e.message, "3 or more"));
    const double line[3][3] = {{0, 0, 0}, {0, 0, 0.1}, {0, 0, 0.2}};
    assert_int_equal(sl_jc_rigid_fit(&line[0][0], &line[0][0], 3, R, t, NULL, &e), SL_EINVAL);
    assert_non_null(strstr(e.message, "collinear"));
    /* the 1 mm limit on the spread off the principal line, in any direction */
    double axis[3] = {0.3, 0.9, -0.2}, Rr[9], zero[3] = {0, 0, 0};
    rot(axis, 0.7, Rr);
    for (int k = 0; k < 2; k++) {
        double off = k ? 0.005 : 0.0005; /* middle marker 5 mm / 0.5 mm off the line */
        const double near[4][3] = {{0, 0, 0}, {off, 0, 0.1}, {-off, 0, 0.2}, {0, 0, 0.3}};
        double moved[12];
        move(Rr, zero, zero, &near[0][0], 4, moved);
        assert_int_equal(sl_jc_rigid_fit(moved, moved, 4, R, t, NULL, NULL), k ? SL_OK : SL_EINVAL);
    }
}

static void test_static_moved_rigidly(void **st) {
    (void)st;
    /* static pose: the thigh cluster and the knee landmark; the running
     * frames move the whole segment rigidly */
    const double knee[3] = {0.01, 0.04, 0.47};
    sl_jc_cal cal;
    assert_int_equal(sl_jc_static_calibrate(&cal, &thigh[0][0], 4, knee, NULL), SL_OK);
    for (int f = 0; f < 50; f++) {
        double R[9], ax[3] = {sin(0.1 * f), 1, 0.2}, c[3] = {0, 0, 0.9}, d[3] = {0.02 * f, 0, 0};
        rot(ax, 0.02 * f - 0.5, R);
        double cur[12], want[3], got[3];
        move(R, c, d, &thigh[0][0], 4, cur);
        move(R, c, d, knee, 1, want);
        if (f % 7 == 0)
            cur[3 * (f % 4)] = NAN; /* one marker hidden: 3 still pose it */
        assert_int_equal(sl_jc_static_rebuild(&cal, cur, got, NULL), SL_OK);
        assert_true(dist3(got, want) < 1e-10);
    }
    /* a cluster that loses 2 of its 4 markers cannot pose it */
    double cur[12];
    memcpy(cur, thigh, sizeof cur);
    cur[0] = cur[3] = NAN;
    double got[3];
    sl_error e;
    assert_int_equal(sl_jc_static_rebuild(&cal, cur, got, &e), SL_ENODATA);
    assert_true(isnan(got[0]));
    /* a collinear static cluster is refused */
    const double line[3][3] = {{0, 0, 0}, {0, 0, 0.1}, {0, 0, 0.2}};
    assert_int_equal(sl_jc_static_calibrate(&cal, &line[0][0], 3, knee, &e), SL_EINVAL);
}

/* SCoRE: the thigh swings about a hip-like point, the shank about the knee
 * centre; both clusters are posed against their frame-0 positions */
static void score_case(int hinge, double tol) {
    const double c0[3] = {0.01, 0.04, 0.47}; /* the knee centre, frame 0 */
    double ref_a[12], ref_b[12];
    sl_jc_score sc;
    double prior[3] = {0.02, 0.05, 0.50};
    sl_jc_score_init(&sc, prior);
    double Rs[200][9], ts[200][3], Rb_s[200][9], tb_s[200][3];
    for (int f = 0; f < 200; f++) {
        double ph = 0.05 * f;
        /* the thigh: rotation about the hip (0, 0, 0.9) and a translation */
        double Ra[9], Rk[9], hipc[3] = {0, 0, 0.9}, d[3] = {0.01 * f, 0.002 * f, 0.01 * sin(ph)};
        double axa[3] = {0.1, 1, 0.05 * cos(ph)};
        rot(axa, 0.4 * sin(ph), Ra);
        /* the shank: relative rotation about the knee centre */
        double axk[3] = {hinge ? 0 : 0.4 * sin(2 * ph), 1, hinge ? 0 : 0.3 * cos(ph)};
        rot(axk, -0.8 * (1 + sin(ph)) / 2, Rk);
        double a[12], b0[12], b[12], zero[3] = {0, 0, 0};
        move(Ra, hipc, d, &thigh[0][0], 4, a);
        move(Rk, c0, zero, &shank[0][0], 4, b0); /* knee flexion in the thigh's frame 0 */
        move(Ra, hipc, d, b0, 4, b);             /* then the thigh's motion */
        if (f == 0) {
            memcpy(ref_a, a, sizeof a);
            memcpy(ref_b, b, sizeof b);
        }
        assert_int_equal(sl_jc_rigid_fit(ref_a, a, 4, Rs[f], ts[f], NULL, NULL), SL_OK);
        assert_int_equal(sl_jc_rigid_fit(ref_b, b, 4, Rb_s[f], tb_s[f], NULL, NULL), SL_OK);
        sl_jc_score_add(&sc, Rs[f], ts[f], Rb_s[f], tb_s[f]);
    }
    double ca[3], cb[3];
    assert_int_equal(sl_jc_score_solve(&sc, ca, cb, NULL), SL_OK);
    if (!hinge) {
        /* a ball joint: the centre itself */
        assert_true(dist3(ca, c0) < tol);
        assert_true(dist3(cb, c0) < tol);
    } else {
        /* a hinge: a point of the axis (0, 1, 0) through c0, the one nearest
         * the prior; its sagittal (x, z) position is exact */
        assert_true(fabs(ca[0] - c0[0]) < tol && fabs(ca[2] - c0[2]) < tol);
        assert_true(fabs(ca[1] - prior[1]) < 1e-3);
    }
    /* the two estimates coincide in every frame (zero residual) */
    for (int f = 0; f < 200; f += 17) {
        double xa[3], xb[3];
        sl_jc_pose_apply(Rs[f], ts[f], ca, xa);
        sl_jc_pose_apply(Rb_s[f], tb_s[f], cb, xb);
        assert_true(dist3(xa, xb) < tol);
    }
}

static void test_score_ball(void **st) {
    (void)st;
    score_case(0, 1e-8);
}

static void test_score_hinge(void **st) {
    (void)st;
    score_case(1, 1e-8);
}

static void test_score_refusals(void **st) {
    (void)st;
    double prior[3] = {0, 0, 0}, I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, t[3] = {0, 0, 0};
    sl_jc_score sc;
    sl_jc_score_init(&sc, prior);
    sl_error e;
    for (int f = 0; f < 5; f++)
        sl_jc_score_add(&sc, I, t, I, t);
    double ca[3], cb[3];
    assert_int_equal(sl_jc_score_solve(&sc, ca, cb, &e), SL_ENODATA);
    for (int f = 0; f < 20; f++)
        sl_jc_score_add(&sc, I, t, I, t); /* no relative motion */
    assert_int_equal(sl_jc_score_solve(&sc, ca, cb, &e), SL_EINVAL);
    assert_non_null(strstr(e.message, "rotate"));
}

/* the functional shoulder's sphere fit: an elbow swinging about a known
 * glenohumeral centre (flexion -60..+30 deg with 10..30 deg of abduction, a
 * patch of the sphere like a running arm's) is recovered exactly; a pure
 * hinge arc (a circle) gives its centre in the arc's plane and the prior's
 * coordinate along the plane's normal; too few points and a line refused */
static void test_sphere_fit(void **st) {
    (void)st;
    const double c[3] = {-0.012, -0.045, -0.025}, r = 0.29, prior[3] = {0, -0.06, 0};
    sl_jc_sphere s;
    sl_jc_sphere_init(&s);
    for (int i = 0; i < 200; i++) {
        double fl = (-60 + 90 * (i % 20) / 19.0) * SL_PI / 180, ab = (10 + i / 10) * SL_PI / 180;
        /* arm down (-y), flexed forward (+x), abducted laterally (+z) */
        double p[3] = {c[0] + r * sin(fl) * cos(ab), c[1] - r * cos(fl) * cos(ab),
                       c[2] + r * sin(ab)};
        sl_jc_sphere_add(&s, p);
    }
    double nan3[3] = {NAN, 0, 0};
    sl_jc_sphere_add(&s, nan3); /* skipped */
    double got[3], rad;
    int rank;
    assert_int_equal(sl_jc_sphere_solve(&s, prior, got, &rad, &rank, NULL), SL_OK);
    assert_int_equal(rank, 3);
    assert_true(dist3(got, c) < 1e-9);
    assert_true(fabs(rad - r) < 1e-9);
    /* a hinge: the elbow on a circle in the plane z = c[2] + 0.05 */
    sl_jc_sphere_init(&s);
    for (int i = 0; i < 50; i++) {
        double fl = (-60 + 90 * i / 49.0) * SL_PI / 180;
        double p[3] = {c[0] + 0.28 * sin(fl), c[1] - 0.28 * cos(fl), c[2] + 0.05};
        sl_jc_sphere_add(&s, p);
    }
    assert_int_equal(sl_jc_sphere_solve(&s, prior, got, &rad, &rank, NULL), SL_OK);
    assert_int_equal(rank, 2);
    assert_true(fabs(got[0] - c[0]) < 1e-9 && fabs(got[1] - c[1]) < 1e-9);
    assert_true(fabs(got[2] - prior[2]) < 1e-9);
    /* refusals */
    sl_error e;
    sl_jc_sphere_init(&s);
    for (int i = 0; i < 9; i++) {
        double p[3] = {0.01 * i, -0.3, 0.02 * i};
        sl_jc_sphere_add(&s, p);
    }
    assert_int_equal(sl_jc_sphere_solve(&s, prior, got, &rad, &rank, &e), SL_ENODATA);
    double p[3] = {0.09, -0.3, 0.18}; /* the tenth point, on the same line */
    sl_jc_sphere_add(&s, p);
    assert_int_equal(sl_jc_sphere_solve(&s, prior, got, &rad, &rank, &e), SL_EINVAL);
    assert_non_null(strstr(e.message, "1 direction"));
}

static void test_regressions(void **st) {
    (void)st;
    /* pelvis Z-up, facing +x: ASIS 0.24 m apart, PSIS midpoint 0.16 m behind */
    double lasi[3] = {0.1, 0.12, 1.0}, rasi[3] = {0.1, -0.12, 1.0}, post[3] = {-0.06, 0, 1.0};
    double hip[3];
    assert_int_equal(sl_jc_hip_harrington(lasi, rasi, post, 2, hip), 0);
    double pw = 0.24, pd = 0.16;
    assert_true(fabs(hip[0] - (0.1 - 0.24 * pd - 0.0099)) < 1e-12);
    assert_true(fabs(hip[1]) < 1e-12);
    assert_true(fabs(hip[2] - (1.0 - 0.30 * pw - 0.0109)) < 1e-12);
    /* swapped labels: still below the pelvis */
    assert_int_equal(sl_jc_hip_harrington(rasi, lasi, post, 2, hip), 0);
    assert_true(hip[2] < 1.0);
    /* degenerate pelvis */
    assert_int_equal(sl_jc_hip_harrington(lasi, lasi, post, 2, hip), -1);
    /* shoulder: 17% of the 0.36 m bi-acromial width below */
    double la[3] = {0, 0.18, 1.5}, ra[3] = {0, -0.18, 1.5}, down[3] = {0, 0, -2}, sh[3];
    assert_int_equal(sl_jc_shoulder_rab(la, ra, down, sh), 0);
    assert_true(fabs(sh[2] - (1.5 - 0.17 * 0.36)) < 1e-12 && fabs(sh[1]) < 1e-12);
    /* estimate: the head continues hip -> shoulder by its length */
    double h0[3] = {0, 0, 1.0}, s0[3] = {0.1, 0, 1.5}, head[3];
    assert_int_equal(sl_jc_estimate_along(h0, s0, 0.237, head), 0);
    assert_true(fabs(dist3(head, s0) - 0.237) < 1e-12);
    assert_true(head[0] > s0[0] && head[2] > s0[2]);
    assert_int_equal(sl_jc_estimate_along(s0, s0, 0.2, head), -1);
    assert_string_equal(sl_jc_method_name(SL_JC_FUNCTIONAL), "functional");
    assert_string_equal(sl_jc_method_name(99), "?");
}

static void make_trial(sl_trial *t, const char *const *labels, int n) {
    sl_trial_init(t);
    t->npoints = n;
    t->nframes = 2;
    t->point_rate = 100;
    t->labels = calloc((size_t)n, sizeof *t->labels);
    t->xyz = calloc((size_t)n * 2 * 3, sizeof(double));
    assert_non_null(t->labels);
    assert_non_null(t->xyz);
    for (int i = 0; i < n; i++)
        snprintf(t->labels[i], SL_LABEL_LEN, "%s", labels[i]);
    snprintf(t->source, sizeof t->source, "constructed.c3d");
}

static void test_set_detection(void **st) {
    (void)st;
    static const char *const ior[] = {"L_IAS", "R_IAS", "L_IPS", "R_IPS", "L_FLE", "L_FME",
                                      "R_FLE", "R_FME", "L_FAL", "L_TAM", "R_FAL", "R_TAM",
                                      "L_FM1", "L_FM5", "R_FM1", "R_FM5", "L_SAE", "R_SAE"};
    sl_trial t;
    make_trial(&t, ior, (int)(sizeof ior / sizeof ior[0]));
    sl_marker_map map;
    int set = -2, used = 0;
    sl_jc_auto(&map, &t, NULL, &set, &used, NULL, 0);
    assert_string_equal(sl_jc_set_name(set), "qualisys-ior");
    assert_int_equal(used, 18);
    assert_int_equal(map.point[SL_P_KNEE_R].kind, SL_MAP_LANDMARKS);
    assert_int_equal(map.point[SL_P_HIP].kind, SL_MAP_HIP_HARRINGTON);
    assert_int_equal(map.point[SL_P_SHOULDER].kind, SL_MAP_SHOULDER_RAB);
    assert_int_equal(map.point[SL_P_HEAD].kind, SL_MAP_ESTIMATED);
    sl_trial_free(&t);

    /* RBDS running labels: functional knee; with a static trial that has the
     * epicondyles, static; with a static of another set, a note naming the
     * static file, the landmark and the point */
    static const char *const run[] = {"R.Thigh.Top.Lateral",
                                      "R.Thigh.Top.Medial",
                                      "R.Thigh.Bottom.Lateral",
                                      "R.Thigh.Bottom.Medial",
                                      "R.Shank.Top.Lateral",
                                      "R.Shank.Top.Medial",
                                      "R.Shank.Bottom.Lateral",
                                      "R.Shank.Bottom.Medial",
                                      "L.ASIS",
                                      "R.ASIS",
                                      "L.PSIS",
                                      "R.PSIS"};
    static const char *const stat[] = {"R.Thigh.Top.Lateral",
                                       "R.Thigh.Top.Medial",
                                       "R.Thigh.Bottom.Lateral",
                                       "R.Thigh.Bottom.Medial",
                                       "R.Knee",
                                       "R.Knee.Medial"};
    static const char *const other[] = {"LASI", "RASI", "RKNE", "RANK"};
    sl_trial r, s, o;
    make_trial(&r, run, 12);
    make_trial(&s, stat, 6);
    make_trial(&o, other, 4);
    snprintf(o.source, sizeof o.source, "other-static.c3d");
    sl_jc_auto(&map, &r, NULL, &set, &used, NULL, 0);
    assert_string_equal(sl_jc_set_name(set), "rbds-cortex");
    assert_int_equal(map.point[SL_P_KNEE_R].kind, SL_MAP_FUNCTIONAL);
    assert_int_equal(map.point[SL_P_KNEE_R].nsplit, 4);
    sl_jc_auto(&map, &r, &s, &set, &used, NULL, 0);
    assert_int_equal(map.point[SL_P_KNEE_R].kind, SL_MAP_STATIC);
    assert_int_equal(map.point[SL_P_KNEE_R].nsplit, 2);
    char notes[512] = "";
    sl_jc_auto(&map, &r, &o, &set, &used, notes, sizeof notes);
    assert_int_equal(map.point[SL_P_KNEE_R].kind, SL_MAP_FUNCTIONAL);
    assert_non_null(strstr(notes, "other-static.c3d"));
    assert_non_null(strstr(notes, "R.Knee"));
    assert_non_null(strstr(notes, "knee_r"));
    sl_trial_free(&r);
    sl_trial_free(&s);
    sl_trial_free(&o);
    assert_true(sl_jc_nsets() >= 8);
    for (int k = 0; k < sl_jc_nsets(); k++)
        assert_true(sl_jc_set_size(k) >= 8);
}

/* The SVD solution (Soderkvist & Wedin 1993, with the determinant sign fix)
 * of the rotation mapping the centred a onto the centred b, by GSL: the
 * reference the quaternion fit of jc_rigid.c must equal. */
static void kabsch_svd(const double *a, const double *b, int n, double R[9]) {
    double ca[3] = {0, 0, 0}, cb[3] = {0, 0, 0}, H[9] = {0};
    for (int i = 0; i < n; i++)
        for (int k = 0; k < 3; k++)
            ca[k] += a[3 * i + k] / n, cb[k] += b[3 * i + k] / n;
    for (int i = 0; i < n; i++)
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++)
                H[3 * r + c] += (a[3 * i + r] - ca[r]) * (b[3 * i + c] - cb[c]);
    double V[9], sv[3], wk[3];
    gsl_matrix_view Uv = gsl_matrix_view_array(H, 3, 3), Vv = gsl_matrix_view_array(V, 3, 3);
    gsl_vector_view sw = gsl_vector_view_array(sv, 3), ww = gsl_vector_view_array(wk, 3);
    gsl_linalg_SV_decomp(&Uv.matrix, &Vv.matrix, &sw.vector, &ww.vector);
    double d = det3(V) * det3(H), D[3] = {1, 1, d < 0 ? -1 : 1};
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            double s = 0;
            for (int k = 0; k < 3; k++)
                s += V[3 * r + k] * D[k] * H[3 * c + k];
            R[3 * r + c] = s;
        }
}

/* uniform in [0, 1], a linear congruential generator (seeded, portable) */
static double rnd(unsigned *seed) {
    *seed = *seed * 1103515245u + 12345u;
    return (double)((*seed >> 8) & 0xffff) / 65535.0;
}

/* 2000 seeded clusters (3 to 6 markers, some nearly flat, 0-5 mm of noise,
 * any rotation): the fit's rotation equals the SVD solution within 1e-12
 * (both are the unique optimum; they differ by rounding) */
static void test_rigid_matches_svd(void **st) {
    (void)st;
    unsigned seed = 12345;
#define RND() rnd(&seed)
    double worst = 0;
    for (int trial = 0; trial < 2000; trial++) {
        int n = 3 + trial % 4;
        double a[18], b[18], R0[9], R[9], Rs[9], t[3];
        double flat = trial % 5 == 0 ? 0.01 : 1.0; /* a cluster on a thin plate */
        for (int i = 0; i < n; i++) {
            a[3 * i] = 0.1 * (RND() - 0.5);
            a[3 * i + 1] = 0.1 * (RND() - 0.5);
            a[3 * i + 2] = 0.1 * flat * (RND() - 0.5) + 0.5;
        }
        double ax[3], d[3];
        for (int k = 0; k < 3; k++) /* one draw per statement: a fixed order */
            ax[k] = RND() - 0.5;
        for (int k = 0; k < 3; k++)
            d[k] = RND();
        double zero[3] = {0, 0, 0};
        rot(ax, 6.28 * RND(), R0);
        move(R0, zero, d, a, n, b);
        double noise = 0.005 * (trial % 3) / 2;
        for (int i = 0; i < 3 * n; i++)
            b[i] += noise * (RND() - 0.5);
        if (sl_jc_rigid_fit(a, b, n, R, t, NULL, NULL) != SL_OK)
            continue; /* collinear by chance: refused, as the SVD fit was */
        kabsch_svd(a, b, n, Rs);
        assert_true(fabs(det3(R) - 1) < 1e-12);
        for (int i = 0; i < 9; i++)
            worst = fmax(worst, fabs(R[i] - Rs[i]));
    }
#undef RND
    assert_true(worst < 1e-12);
}

/* sl_jc_rigid_fit_spread: with the markers whose spread is known, the same
 * R and t bit for bit as sl_jc_rigid_fit, the collinearity test skipped
 * only for exactly that set; a calibration knows the markers it saw. */
static void test_rigid_spread_known(void **st) {
    (void)st;
    double R[9], t[3], Rs[9], ts[3];
    for (int f = 0; f < 40; f++) {
        double Rr[9], ax[3] = {sin(0.3 * f), 1, cos(0.7 * f)}, c[3] = {0, 0, 0.9};
        double d[3] = {0.01 * f, -0.02 * f, 0.003 * f}, cur[12];
        rot(ax, 0.05 * f - 1.0, Rr);
        move(Rr, c, d, &thigh[0][0], 4, cur);
        cur[f % 12] += 1e-4 * (f % 5); /* not rigid: a residual */
        if (f % 6 == 0)
            cur[3 * (f % 4) + 1] = NAN; /* a marker hidden: the test runs on the other 3 */
        int a = sl_jc_rigid_fit(&thigh[0][0], cur, 4, R, t, NULL, NULL);
        int b = sl_jc_rigid_fit_spread(&thigh[0][0], cur, 4, 0xfu, Rs, ts, NULL, NULL);
        assert_int_equal(a, b);
        assert_memory_equal(R, Rs, sizeof R);
        assert_memory_equal(t, ts, sizeof t);
    }
    /* markers 0-2 on a line, marker 3 off it: the four are not collinear,
     * but a frame without marker 3 must still be refused */
    const double ref[4][3] = {{0, 0, 0}, {0, 0, 0.1}, {0, 0, 0.2}, {0.05, 0, 0.1}};
    double cur[12];
    memcpy(cur, ref, sizeof cur);
    assert_int_equal(sl_jc_rigid_fit_spread(&ref[0][0], cur, 4, 0xfu, R, t, NULL, NULL), SL_OK);
    cur[9] = NAN;
    sl_error e;
    assert_int_equal(sl_jc_rigid_fit_spread(&ref[0][0], cur, 4, 0xfu, R, t, NULL, &e), SL_EINVAL);
    /* the calibration: the static markers seen, none of a hidden one */
    const double knee[3] = {0.01, 0.04, 0.47};
    sl_jc_cal cal;
    assert_int_equal(sl_jc_static_calibrate(&cal, &thigh[0][0], 4, knee, NULL), SL_OK);
    assert_int_equal(cal.spread_ok, 0xfu);
    double part[12];
    memcpy(part, thigh, sizeof part);
    part[6] = NAN;
    assert_int_equal(sl_jc_static_calibrate(&cal, part, 4, knee, NULL), SL_OK);
    assert_int_equal(cal.spread_ok, 0xbu);
}

/* sl_jc_cluster_check: a rigid cluster of five markers turning through a
 * running trial, its static positions as labelled, with a pair swapped,
 * one marker moved 30 mm, one lost, two faults; the fault found names the
 * right markers. */
static void test_cluster_check_faults(void **st) {
    (void)st;
    enum { NM = 5, NF = 60 };
    static const double body[NM][3] = {
        {0, 0, 0}, {0.055, 0, 0.01}, {0.01, 0.05, 0.02}, {0.21, 0.03, -0.02}, {0.2, -0.08, 0.0}};
    sl_trial t;
    memset(&t, 0, sizeof t);
    t.nframes = NF;
    t.npoints = NM;
    double *xyz = malloc(sizeof(double) * NF * NM * 3);
    assert_non_null(xyz);
    t.xyz = xyz;
    for (int f = 0; f < NF; f++) {
        double a = 0.02 * f, c = cos(a), sn = sin(a);
        for (int i = 0; i < NM; i++) {
            double *x = xyz + (f * NM + i) * 3;
            x[0] = c * body[i][0] - sn * body[i][1] + 0.01 * f;
            x[1] = sn * body[i][0] + c * body[i][1];
            x[2] = body[i][2] + 0.001 * f;
        }
    }
    int ridx[NM] = {0, 1, 2, 3, 4};
    double ref[NM][3];
    sl_jc_check ck;
    memcpy(ref, body, sizeof ref);
    sl_jc_cluster_check(&ck, &ref[0][0], &t, ridx, NM, SL_JC_CHECK_TOL_M);
    assert_int_equal(ck.fault, SL_JC_FAULT_NONE);
    assert_true(ck.worst_m < 1e-9 && ck.lost == 0);
    /* markers 3 and 4 exchanged in the static trial */
    memcpy(ref, body, sizeof ref);
    memcpy(ref[3], body[4], sizeof ref[3]);
    memcpy(ref[4], body[3], sizeof ref[4]);
    sl_jc_cluster_check(&ck, &ref[0][0], &t, ridx, NM, SL_JC_CHECK_TOL_M);
    assert_int_equal(ck.fault, SL_JC_FAULT_SWAPPED);
    assert_true(ck.a == 3 && ck.b == 4 && ck.worst_m > SL_JC_CHECK_TOL_M && ck.after_m < 1e-9);
    /* marker 1 stuck 40 mm further forward in the static trial */
    memcpy(ref, body, sizeof ref);
    ref[1][0] += 0.04;
    sl_jc_cluster_check(&ck, &ref[0][0], &t, ridx, NM, SL_JC_CHECK_TOL_M);
    assert_int_equal(ck.fault, SL_JC_FAULT_MOVED);
    assert_true(ck.a == 1 && ck.worst_m > 0.02 && ck.after_m < 1e-9);
    /* marker 2 absent from the running trial: lost, the rest consistent */
    memcpy(ref, body, sizeof ref);
    int lost[NM] = {0, 1, -1, 3, 4};
    sl_jc_cluster_check(&ck, &ref[0][0], &t, lost, NM, SL_JC_CHECK_TOL_M);
    assert_int_equal(ck.fault, SL_JC_FAULT_NONE);
    assert_int_equal(ck.lost, 1u << 2);
    /* a swap and a moved marker together: not explained by one fault */
    memcpy(ref, body, sizeof ref);
    memcpy(ref[3], body[4], sizeof ref[3]);
    memcpy(ref[4], body[3], sizeof ref[4]);
    ref[1][0] += 0.04;
    sl_jc_cluster_check(&ck, &ref[0][0], &t, ridx, NM, SL_JC_CHECK_TOL_M);
    assert_int_equal(ck.fault, SL_JC_FAULT_INCONSISTENT);
    free(xyz);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rigid_exact),
        cmocka_unit_test(test_rigid_reflection_and_refusals),
        cmocka_unit_test(test_rigid_matches_svd),
        cmocka_unit_test(test_rigid_spread_known),
        cmocka_unit_test(test_static_moved_rigidly),
        cmocka_unit_test(test_score_ball),
        cmocka_unit_test(test_score_hinge),
        cmocka_unit_test(test_score_refusals),
        cmocka_unit_test(test_sphere_fit),
        cmocka_unit_test(test_regressions),
        cmocka_unit_test(test_set_detection),
        cmocka_unit_test(test_cluster_check_faults),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
