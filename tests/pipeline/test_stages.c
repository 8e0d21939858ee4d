/* test_stages.c: the pipeline's stages on their own (core/pipeline/ stage files,
 * pipeline_internal.h): gap filling (stage_joint_centres.c), the one-frame kinematic
 * fit (stage_fit.c) on an exact pose, the plate geometry check
 * (stage_indicators.c), the axes of an overground and a treadmill trial
 * (stage_axes.c), the arena's regions and its errors for a trial too large
 * (stage_arena.c: an error naming the trial's dimensions, never an empty result),
 * and the stage list run step by step on the synthetic runner (events
 * against the truth, then the same strikes as sl_pipeline_analyze).
 * Tolerances are stated beside each check; no randomness. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "../../core/pipeline/pipeline_internal.h"
#include "strikelab/constants.h"
#include "strikelab/pipeline.h"
#include "strikelab/synth.h"

#if defined(__SANITIZE_ADDRESS__)
#define SL_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer)
#define SL_TEST_ASAN 1
#endif
#endif

/* ---- stage_joint_centres.c: gap filling ----------------------------------- */

static void test_fill_gaps(void **st) {
    (void)st;
    double x[12] = {NAN, 1, NAN, NAN, 4, NAN, NAN, NAN, NAN, NAN, 10, NAN};
    int any = 0;
    size_t filled = sl_pipe_fill_gaps(x, 1, 12, 2, &any);
    assert_int_equal(filled, 2);
    assert_int_equal(any, 1);
    assert_true(isnan(x[0]));            /* before the first sample: left */
    assert_true(fabs(x[2] - 2) < 1e-15); /* linear inside a short gap */
    assert_true(fabs(x[3] - 3) < 1e-15);
    for (int i = 5; i < 10; i++) /* a gap longer than maxgap stays */
        assert_true(isnan(x[i]));
    assert_true(isnan(x[11])); /* after the last sample: left */
    /* a stride, and a signal with no sample */
    double y[6] = {0, 9, NAN, 9, 2, 9};
    assert_int_equal(sl_pipe_fill_gaps(y, 2, 3, 1, &any), 1);
    assert_true(fabs(y[2] - 1) < 1e-15 && y[1] == 9);
    double z[3] = {NAN, NAN, NAN};
    assert_int_equal(sl_pipe_fill_gaps(z, 1, 3, 5, &any), 0);
    assert_int_equal(any, 0);
}

/* ---- stage_fit.c: one frame ----------------------------------------------- */

/* The points of the model posed with hip (hx, hy) and segment s at angle
 * th0 + 0.1 s (rad). */
static void pose(const sl_model *m, double hx, double hy, double th0, double P[SL_NPOINT][2]) {
    P[SL_P_HIP][0] = hx;
    P[SL_P_HIP][1] = hy;
    for (int s = 0; s < m->nseg; s++) { /* parents first */
        double th = th0 + 0.1 * s, L = m->seg[s].length;
        P[m->distal[s]][0] = P[m->proximal[s]][0] + L * cos(th);
        P[m->distal[s]][1] = P[m->proximal[s]][1] + L * sin(th);
    }
}

static void test_fit_frame_exact(void **st) {
    (void)st;
    sl_model m;
    sl_model_default(&m);
    double P[SL_NPOINT][2], out[SL_NPOINT][2], res2[SL_NPOINT];
    pose(&m, 0.3, 0.95, -1.2, P);
    unsigned all = (1u << SL_NPOINT) - 1;
    assert_int_equal(sl_pipe_fit_frame(&m, (const double(*)[2])P, all, out, res2), SL_NPOINT);
    for (int p = 0; p < SL_NPOINT; p++) {
        assert_true(res2[p] < 1e-20); /* exact pose: nothing left (m^2) */
        assert_true(fabs(out[p][0] - P[p][0]) < 1e-9 && fabs(out[p][1] - P[p][1]) < 1e-9);
    }
    /* one point moved 1 cm: a residual appears, the fit spreads it */
    P[SL_P_FOOT_R][0] += 0.01;
    sl_pipe_fit_frame(&m, (const double(*)[2])P, all, out, res2);
    assert_true(res2[SL_P_FOOT_R] > 1e-6 && res2[SL_P_FOOT_R] < 1e-4);
    /* a point absent is not fitted; without the hip nothing is */
    unsigned some = all & ~(1u << SL_P_HEAD);
    assert_int_equal(sl_pipe_fit_frame(&m, (const double(*)[2])P, some, out, res2), SL_NPOINT - 1);
    assert_true(isnan(out[SL_P_HEAD][0]) && isnan(res2[SL_P_HEAD]));
    assert_int_equal(sl_pipe_fit_frame(&m, (const double(*)[2])P, all & ~1u, out, res2), 0);
    assert_true(isnan(out[SL_P_HIP][0]));
}

/* The upper body's markers never move the legs (docs/pipeline.md, section 4):
 * a trunk 4 cm longer than the model's and arms out of place leave the hip's
 * and the legs' fitted points where the legs alone put them; the residual
 * stays with the upper body's points, fitted on that hip. */
static void test_fit_frame_upper_held(void **st) {
    (void)st;
    sl_model m;
    sl_model_default(&m);
    double P[SL_NPOINT][2], out[SL_NPOINT][2], res2[SL_NPOINT];
    double ref[SL_NPOINT][2], ref2[SL_NPOINT];
    pose(&m, 0.3, 0.95, -1.2, P);
    P[SL_P_KNEE_R][0] += 0.004; /* the legs not exact either: a residual of their own */
    P[SL_P_ANKLE_L][1] -= 0.003;
    unsigned all = (1u << SL_NPOINT) - 1;
    assert_int_equal(sl_pipe_fit_frame(&m, (const double(*)[2])P, all, ref, ref2), SL_NPOINT);
    /* the upper body displaced: shoulder 4 cm further from the hip along the
     * trunk, the head and arms with it, the right hand 3 cm off its forearm */
    double tx = P[SL_P_SHOULDER][0] - P[SL_P_HIP][0], ty = P[SL_P_SHOULDER][1] - P[SL_P_HIP][1];
    double tl = sqrt(tx * tx + ty * ty);
    for (int p = 0; p < SL_NPOINT; p++)
        if (SL_UB_POINTS & (1u << p)) {
            P[p][0] += 0.04 * tx / tl;
            P[p][1] += 0.04 * ty / tl;
        }
    P[SL_P_HAND_R][0] += 0.03;
    assert_int_equal(sl_pipe_fit_frame(&m, (const double(*)[2])P, all, out, res2), SL_NPOINT);
    for (int p = 0; p < SL_NPOINT; p++)
        if (SL_PIPE_FIT_LEGS & (1u << p)) {
            assert_true(fabs(out[p][0] - ref[p][0]) < 1e-12 && fabs(out[p][1] - ref[p][1]) < 1e-12);
            assert_true(fabs(res2[p] - ref2[p]) < 1e-15);
        }
    /* the upper body's own fit, on the legs' hip: the shoulder keeps the
     * whole 4 cm (the hip is within 1 mm of its marker; a joint fit would
     * have moved the hip toward the shoulder and left less) */
    assert_true(sqrt(res2[SL_P_SHOULDER]) > 0.039);
    double hx = out[SL_P_SHOULDER][0] - out[SL_P_HIP][0],
           hy = out[SL_P_SHOULDER][1] - out[SL_P_HIP][1];
    assert_true(fabs(sqrt(hx * hx + hy * hy) - m.seg[SL_S_TRUNK].length) < 1e-12);
    /* the upper body without the legs' points: fitted on the measured hip */
    unsigned upper = SL_UB_POINTS | (1u << SL_P_HIP);
    assert_int_equal(sl_pipe_fit_frame(&m, (const double(*)[2])P, upper, out, res2), 7);
    assert_true(out[SL_P_HIP][0] == P[SL_P_HIP][0] && out[SL_P_HIP][1] == P[SL_P_HIP][1]);
    assert_true(isnan(out[SL_P_KNEE_R][0]));
}

/* ---- stage_indicators.c: the foot over its plate ------------------------ */

static void test_foot_on_plate(void **st) {
    (void)st;
    sl_trial_plate P;
    memset(&P, 0, sizeof P);
    /* a 0.6 m x 0.4 m plate centred on the origin, Z up (vaxis 2) */
    double c[4][3] = {{0.3, 0.2, 0}, {-0.3, 0.2, 0}, {-0.3, -0.2, 0}, {0.3, -0.2, 0}};
    memcpy(P.corners, c, sizeof c);
    double A[3] = {0, 0, 0.1}, F[3] = {0.1, 0, 0.05};
    assert_int_equal(sl_pipe_foot_on_plate(&P, A, F, 2), 1);
    F[0] = 0.32; /* 2 cm past the edge: inside the 3 cm margin */
    assert_int_equal(sl_pipe_foot_on_plate(&P, A, F, 2), 1);
    F[0] = 0.34; /* 4 cm past: off */
    assert_int_equal(sl_pipe_foot_on_plate(&P, A, F, 2), 0);
    F[0] = NAN; /* an absent point is not held against the strike */
    assert_int_equal(sl_pipe_foot_on_plate(&P, A, F, 2), 1);
    memset(P.corners, 0, sizeof P.corners); /* corners unknown: not judged */
    F[0] = 5;
    assert_int_equal(sl_pipe_foot_on_plate(&P, A, F, 2), 1);
}

/* ---- stage_axes.c --------------------------------------------------------- */

/* An axes stage over nf frames of P3 at 100 Hz, Z up in the file. */
typedef struct axes_fix {
    sl_pipe_ctx c;
    sl_pipe_ws w;
    sl_trial t;
    sl_analysis a;
} axes_fix;

static void axes_setup(axes_fix *x, size_t nf) {
    memset(x, 0, sizeof *x);
    sl_trial_init(&x->t);
    sl_analysis_init(&x->a);
    x->t.vertical_axis = 2;
    x->c.t = &x->t;
    sl_pipeline_options_default(&x->c.o);
    x->c.vdata = -1; /* no vertical axis from the data (sl_pipe_read sets it so) */
    x->c.has_kin = 1;
    x->c.nf = nf;
    x->c.rate = 100;
    x->w.P3 = malloc(nf * SL_NPOINT * 3 * sizeof *x->w.P3);
    x->w.S = malloc(nf * SL_NPOINT * 2 * sizeof *x->w.S);
    assert_non_null(x->w.P3);
    assert_non_null(x->w.S);
    for (size_t i = 0; i < nf * SL_NPOINT * 3; i++)
        x->w.P3[i] = NAN;
    x->c.present = (1u << SL_P_HIP) | (1u << SL_P_ANKLE_R) | (1u << SL_P_FOOT_R) |
                   (1u << SL_P_ANKLE_L) | (1u << SL_P_FOOT_L);
}

static void axes_teardown(axes_fix *x) {
    free(x->w.P3);
    free(x->w.S);
}

static double *P3at(axes_fix *x, size_t f, int p) {
    return x->w.P3 + (f * SL_NPOINT + (size_t)p) * 3;
}

static void test_axes_overground(void **st) {
    (void)st;
    axes_fix x;
    axes_setup(&x, 100);
    for (size_t f = 0; f < 100; f++) { /* the runner goes toward -Y at 3 m/s */
        double *h = P3at(&x, f, SL_P_HIP);
        h[0] = 0.5, h[1] = -0.03 * (double)f, h[2] = 1.0;
    }
    assert_int_equal(sl_pipe_axes(&x.c, &x.w, &x.a, NULL), SL_OK);
    assert_int_equal(x.c.vaxis, 2);
    assert_int_equal(x.c.paxis, 1);
    assert_int_equal(x.c.psign, -1);
    assert_int_equal(x.c.laxis, 0);
    assert_int_equal(x.c.stationary, 0);
    assert_int_equal(x.a.axes_detected, 1);
    /* sagittal: forward = -Y, up = Z */
    assert_true(fabs(sl_pipe_S(&x.c, &x.w, 10, SL_P_HIP)[0] - 0.3) < 1e-12);
    assert_true(sl_pipe_S(&x.c, &x.w, 10, SL_P_HIP)[1] == 1.0);
    axes_teardown(&x);
}

static void test_axes_treadmill(void **st) {
    (void)st;
    axes_fix x;
    axes_setup(&x, 200);
    const double om = 2 * SL_PI * 1.4; /* 1.4 strides per second */
    for (size_t f = 0; f < 200; f++) {
        double tt = (double)f / 100;
        double *h = P3at(&x, f, SL_P_HIP);
        h[0] = 0.01 * sin(om * tt), h[1] = 0, h[2] = 1.0; /* the hip stays */
        for (int side = 0; side < 2; side++) {
            double ph = om * tt + side * SL_PI;
            /* low (stance) when cos = -1, where x moves toward -X: the runner
             * faces +X */
            double px = 0.3 * sin(ph), z = 0.1 + 0.08 * cos(ph), y = side ? 0.1 : -0.1;
            int pa = side ? SL_P_ANKLE_L : SL_P_ANKLE_R, pf = side ? SL_P_FOOT_L : SL_P_FOOT_R;
            double *A = P3at(&x, f, pa), *F = P3at(&x, f, pf);
            A[0] = px, A[1] = y, A[2] = z;
            F[0] = px + 0.15, F[1] = y, F[2] = z - 0.05;
        }
    }
    assert_int_equal(sl_pipe_axes(&x.c, &x.w, &x.a, NULL), SL_OK);
    assert_int_equal(x.c.stationary, 1);
    assert_int_equal(x.c.paxis, 0);
    assert_int_equal(x.c.psign, 1);
    /* given axes win */
    x.c.o.progression_axis = 1;
    x.c.o.progression_sign = -1;
    assert_int_equal(sl_pipe_axes(&x.c, &x.w, &x.a, NULL), SL_OK);
    assert_int_equal(x.c.paxis, 1);
    assert_int_equal(x.c.psign, -1);
    axes_teardown(&x);
}

/* ---- stage_arena.c -------------------------------------------------------- */

static void synth_trial(sl_trial *t, sl_synth_truth *truth) {
    sl_synth_params p;
    sl_synth_params_default(&p);
    sl_error e;
    sl_trial_init(t);
    assert_int_equal(sl_synth_trial(t, &p, truth, &e), SL_OK);
}

/* The read and arena stages of trial t (options o, NULL defaults). */
static void start(sl_pipe_ctx *c, sl_pipe_ws *w, sl_analysis *a, const sl_trial *t,
                  const sl_model *m, const sl_pipeline_options *o) {
    sl_error e;
    sl_analysis_init(a);
    assert_int_equal(sl_pipe_read(c, a, t, NULL, m, o, &e), SL_OK);
    assert_int_equal(sl_pipe_ws_alloc(w, c, &e), SL_OK);
}

static void test_arena_regions(void **st) {
    (void)st;
    sl_trial t;
    synth_trial(&t, NULL);
    sl_model m;
    sl_model_default(&m);
    sl_analysis a;
    sl_pipe_ctx c;
    sl_pipe_ws w;
    start(&c, &w, &a, &t, &m, NULL);
    assert_non_null(w.P3);
    assert_non_null(w.S);
    assert_non_null(w.win);
    assert_non_null(w.kin);
    assert_non_null(w.force);
    assert_non_null(w.aux);
    assert_non_null(c.strikes);
    assert_null(w.naive); /* only for SL_VEL_NAIVE */
    assert_null(w.poses); /* only with a functional (SCoRE) centre */
    assert_non_null(w.model);
    assert_true(w.nmodel >= 3 * t.nforce && w.nmodel >= 4 * t.nframes);
    assert_non_null(w.grf_ev);
    /* regions lie inside the block, in order, without overlap */
    char *b = w.block;
    assert_true((char *)w.S >= (char *)(w.P3 + t.nframes * SL_NPOINT * 3));
    assert_true((char *)(w.work + w.nwork) <= b + w.bytes);
    assert_true(w.nwin * 2 > (size_t)(c.o.vel_window_s * t.point_rate));
    sl_pipe_ws_free(&w, &c);
    assert_null(w.block);
    assert_null(c.strikes);
    /* the naive method's whole-trial trajectories */
    sl_pipeline_options o;
    sl_pipeline_options_default(&o);
    o.velocity_method = SL_VEL_NAIVE;
    start(&c, &w, &a, &t, &m, &o);
    assert_non_null(w.naive);
    assert_non_null(w.naive_tmp);
    sl_pipe_ws_free(&w, &c);
    sl_trial_free(&t);
}

/* A force-only trial of nplates plates and n samples that holds no data
 * (the arena is sized before any stage reads it). */
static void huge_trial(sl_trial *t, sl_trial_plate *plates, int nplates, size_t n) {
    sl_trial_init(t);
    snprintf(t->source, sizeof t->source, "huge.mot");
    memset(plates, 0, (size_t)nplates * sizeof *plates);
    t->plates = plates;
    t->nplates = nplates;
    t->nforce = n;
    t->force_rate = 1000;
}

static void test_arena_too_large(void **st) {
    (void)st;
    sl_trial_plate plates[4];
    sl_trial t;
    sl_model m;
    sl_model_default(&m);
    sl_analysis a;
    sl_analysis_init(&a);
    sl_error e;
    /* sizes that overflow: SL_ERANGE naming the dimensions */
    huge_trial(&t, plates, 4, SIZE_MAX / 8);
    assert_int_equal(sl_pipeline_analyze(&a, &t, &m, NULL, &e), SL_ERANGE);
    assert_non_null(strstr(e.message, "force samples"));
    assert_int_equal(a.nstrikes, 0);
    assert_null(a.strikes);
#ifndef SL_TEST_ASAN
    /* sizes that fit in size_t but not in memory (2 TB): SL_ENOMEM naming
     * the trial and the size, not "no foot strike found" */
    huge_trial(&t, plates, 1, (size_t)1 << 37);
    int rc = sl_pipeline_analyze(&a, &t, &m, NULL, &e);
    assert_int_equal(rc, SL_ENOMEM);
    assert_non_null(strstr(e.message, "huge.mot"));
    assert_non_null(strstr(e.message, "MB of scratch"));
    assert_null(a.strikes);
#endif
}

/* ---- the stage list, step by step, on the synthetic runner ---------------- */

static void test_stages_on_synth(void **st) {
    (void)st;
    sl_trial t;
    sl_synth_truth truth;
    synth_trial(&t, &truth);
    sl_model m;
    sl_model_default(&m);
    sl_analysis a, ref;
    sl_analysis_init(&ref);
    sl_pipe_ctx c;
    sl_pipe_ws w;
    sl_error e;
    start(&c, &w, &a, &t, &m, NULL);
    assert_int_equal(sl_pipe_joint_centres(&c, &w, &a, &e), SL_OK);
    assert_int_equal(c.present, (1u << SL_NPOINT) - 1); /* every point, by name */
    assert_int_equal(sl_pipe_axes(&c, &w, &a, &e), SL_OK);
    assert_int_equal(c.vaxis, 2);
    assert_int_equal(c.psign, 1);
    assert_int_equal(sl_pipe_model(&c, &w, &a, &e), SL_OK);
    assert_int_equal(sl_pipe_fit(&c, &w, &a, &e), SL_OK);
    assert_true(a.rms_residual_total_mm < 1.0); /* noise-free: the model is the runner */
    assert_int_equal(sl_pipe_events(&c, &w, &a, &e), SL_OK);
    /* every strike found is one true contact, within one force sample
     * (plates) or 10 ms (kinematics), of the right foot and plate; every
     * contact on a plate is found (the run-out step at the end may be
     * too short for the kinematics) */
    assert_true(c.ns >= truth.nstrikes - 1 && c.ns <= truth.nstrikes);
    for (int k = 0; k < c.ns; k++) {
        const sl_strike *s = &c.strikes[k];
        double tol = s->event_source == SL_EV_FORCE ? 1.5 / t.force_rate : 0.01;
        int found = 0;
        for (int i = 0; i < truth.nstrikes; i++)
            if (fabs(s->onset - truth.strike[i].onset) < tol) {
                found++;
                assert_int_equal(s->foot, truth.strike[i].foot);
                assert_int_equal(s->plate, truth.strike[i].plate);
            }
        assert_int_equal(found, 1);
    }
    for (int i = 0; i < truth.nstrikes; i++) {
        int found = truth.strike[i].plate < 0;
        for (int k = 0; k < c.ns && !found; k++)
            found = c.strikes[k].plate == truth.strike[i].plate &&
                    fabs(c.strikes[k].onset - truth.strike[i].onset) < 1.5 / t.force_rate;
        assert_true(found);
    }
    assert_int_equal(sl_pipe_filter(&c, &w, &e), SL_OK);
    assert_int_equal(sl_pipe_force(&c, &w, &e), SL_OK);
    for (int k = 0; k < c.ns; k++)
        if (c.strikes[k].event_source == SL_EV_FORCE && w.aux[k].complete)
            assert_true(c.strikes[k].active_peak > 1.5); /* BW, a running stance */
    assert_int_equal(sl_pipe_prestate(&c, &w, &e), SL_OK);
    for (int k = 0; k < c.ns; k++)
        if (w.aux[k].analyse && c.strikes[k].status == SL_STRIKE_OK)
            assert_int_equal(w.aux[k].state_ok, 1);
    assert_int_equal(sl_pipe_indicators(&c, &w, &e), SL_OK);
    assert_int_equal(sl_pipe_upper_body(&c, &w, &e), SL_OK);
    assert_int_equal(sl_pipe_quality(&c, &w, &a, &e), SL_OK);
    sl_pipe_upper_body_summary(&a);
    sl_pipe_file_events(&t, &a);
    sl_pipe_ws_free(&w, &c);
    /* the same as the public entry point, byte for byte */
    assert_int_equal(sl_pipeline_analyze(&ref, &t, &m, NULL, &e), SL_OK);
    assert_int_equal(a.nstrikes, ref.nstrikes);
    assert_memory_equal(a.strikes, ref.strikes, (size_t)a.nstrikes * sizeof *a.strikes);
    sl_analysis_free(&a);
    sl_analysis_free(&ref);
    sl_trial_free(&t);
}

/* The same on the whole pipeline: the synthetic runner, and the same runner
 * with every upper-body marker 3 cm further up and 2 cm forward in every
 * frame (a trunk longer than the model's, as real markers give): the
 * strikes' pre-impact legs and the legs-only variants do not move, the
 * upper body's residual grows and is reported as its own. */
static void test_upper_markers_leave_legs(void **st) {
    (void)st;
    sl_trial t, u;
    synth_trial(&t, NULL);
    synth_trial(&u, NULL);
    for (size_t f = 0; f < u.nframes; f++)
        for (int p = 0; p < SL_NPOINT; p++)
            if (SL_UB_POINTS & (1u << p)) {
                u.xyz[(f * (size_t)u.npoints + (size_t)p) * 3 + 0] += 0.02;
                u.xyz[(f * (size_t)u.npoints + (size_t)p) * 3 + 2] += 0.03;
            }
    sl_model m;
    sl_model_default(&m);
    sl_pipeline_options o;
    sl_pipeline_options_default(&o);
    o.runner_model = SL_RM_GIVEN; /* the same lengths for both: the runner's */
    sl_analysis a, b;
    sl_error e;
    sl_analysis_init(&a);
    sl_analysis_init(&b);
    assert_int_equal(sl_pipeline_analyze(&a, &t, &m, &o, &e), SL_OK);
    assert_int_equal(sl_pipeline_analyze(&b, &u, &m, &o, &e), SL_OK);
    assert_true(a.rms_residual_legs_mm < 1.0 && a.rms_residual_upper_mm < 1.0);
    assert_true(fabs(b.rms_residual_legs_mm - a.rms_residual_legs_mm) < 1e-9);
    assert_true(b.rms_residual_upper_mm > 10.0); /* 36 mm off, the trunk's angle takes some */
    assert_int_equal(b.nstrikes, a.nstrikes);
    int compared = 0;
    for (int i = 0; i < a.nstrikes; i++) {
        const sl_strike *sa = &a.strikes[i], *sb = &b.strikes[i];
        assert_true(sa->onset == sb->onset);
        if (sa->status != SL_STRIKE_OK)
            continue;
        assert_int_equal(sb->status, SL_STRIKE_OK);
        for (int p = 0; p < SL_NPOINT; p++)
            if (SL_PIPE_FIT_LEGS & (1u << p))
                for (int k = 0; k < 2; k++) {
                    assert_true(fabs(sa->points[p][k] - sb->points[p][k]) < 1e-9);
                    assert_true(fabs(sa->velocities[p][k] - sb->velocities[p][k]) < 1e-9);
                }
        static const int legs_only[] = {SL_PV_3SEG, SL_PV_2SEG};
        for (int v = 0; v < 2; v++) {
            const sl_indicators *ia = &sa->ind[legs_only[v]], *ib = &sb->ind[legs_only[v]];
            assert_true(fabs(ia->m_eff - ib->m_eff) <= 1e-9 * fabs(ia->m_eff));
            assert_true(fabs(ia->Tc - ib->Tc) <= 1e-9 * fabs(ia->Tc));
            assert_true(fabs(ia->mu_c - ib->mu_c) <= 1e-9);
        }
        compared++;
    }
    assert_true(compared >= 2);
    sl_analysis_free(&a);
    sl_analysis_free(&b);
    sl_trial_free(&t);
    sl_trial_free(&u);
}

/* The fit warning judges the legs and the upper body each on its own
 * residual: upper-body points far off warn about 4seg / hat / full only and
 * leave the legs' warning (SI, every indicator rough) unsaid. */
static void test_fit_warning_split(void **st) {
    (void)st;
    sl_trial t;
    synth_trial(&t, NULL);
    for (size_t f = 0; f < t.nframes; f++)
        for (int p = 0; p < SL_NPOINT; p++)
            if (SL_UB_POINTS & (1u << p)) {
                t.xyz[(f * (size_t)t.npoints + (size_t)p) * 3 + 0] += 0.06 * (p % 2 ? 1 : -1);
                t.xyz[(f * (size_t)t.npoints + (size_t)p) * 3 + 2] += 0.09;
            }
    sl_model m;
    sl_model_default(&m);
    sl_pipeline_options o;
    sl_pipeline_options_default(&o);
    o.runner_model = SL_RM_GIVEN;
    sl_analysis a;
    sl_error e;
    sl_analysis_init(&a);
    assert_int_equal(sl_pipeline_analyze(&a, &t, &m, &o, &e), SL_OK);
    assert_true(a.rms_residual_legs_mm < 1.0);
    assert_true(a.rms_residual_upper_mm > 20.0);
    assert_true(a.rms_residual_total_mm > 20.0); /* the old rule would have warned on the legs */
    assert_non_null(strstr(a.warnings, "the kinematic fit of the upper body leaves"));
    assert_null(strstr(a.warnings, "the kinematic fit leaves"));
    sl_analysis_free(&a);
    sl_trial_free(&t);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fill_gaps),
        cmocka_unit_test(test_fit_frame_exact),
        cmocka_unit_test(test_fit_frame_upper_held),
        cmocka_unit_test(test_upper_markers_leave_legs),
        cmocka_unit_test(test_fit_warning_split),
        cmocka_unit_test(test_foot_on_plate),
        cmocka_unit_test(test_axes_overground),
        cmocka_unit_test(test_axes_treadmill),
        cmocka_unit_test(test_arena_regions),
        cmocka_unit_test(test_arena_too_large),
        cmocka_unit_test(test_stages_on_synth),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
