/* test_pipeline_synth.c: the pipeline on the synthetic runner: contact time
 * within one frame, SI, force indices and the indicators of the true
 * pre-impact state within stated tolerances, from the in-memory trial, the
 * project's CSV (kinematics + force file merged) and C3D, overground and
 * treadmill, across marker noise levels; plus the bias of each velocity
 * method (printed, and bounded). */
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
#include "strikelab/pipeline.h"
#include "strikelab/readers.h"
#include "strikelab/synth.h"

enum { SRC_MEM, SRC_CSV, SRC_C3D };

static int load(sl_trial *t, const sl_synth_params *p, int src, sl_synth_truth *truth) {
    sl_error e;
    if (src == SRC_MEM)
        return sl_synth_trial(t, p, truth, &e);
    uint8_t *b;
    size_t n;
    int rc =
        sl_synth_generate(&b, &n, p, src == SRC_C3D ? SL_SYNTH_C3D : SL_SYNTH_CSV_KIN, truth, &e);
    if (rc)
        return rc;
    sl_trial_init(t);
    rc = sl_read_any(t, b, n, src == SRC_C3D ? "synth.c3d" : "synth.csv", &e);
    free(b);
    if (rc) {
        print_error("read: %s\n", e.message);
        return rc;
    }
    if (src == SRC_CSV) {
        rc = sl_synth_generate(&b, &n, p, SL_SYNTH_CSV_FORCE, NULL, &e);
        if (rc)
            return rc;
        sl_trial f;
        sl_trial_init(&f);
        rc = sl_read_any(&f, b, n, "synth_force.csv", &e);
        free(b);
        if (!rc)
            rc = sl_trial_merge(t, &f, &e);
        sl_trial_free(&f);
        if (rc)
            print_error("force: %s\n", e.message);
    }
    return rc;
}

static void true_indicators(sl_indicators *I, const sl_model *m, const sl_synth_strike *ts,
                            const char *variant) {
    sl_variant v;
    sl_contact c;
    assert_int_equal(sl_variant_builtin(&v, m, variant, ts->foot, NULL), 0);
    assert_int_equal(sl_sole_contact(&c, &m->sole[ts->foot], ts->strike_index, NULL), 0);
    assert_int_equal(sl_evaluate_points(I, m, &v, ts->foot, (const double(*)[2])ts->points,
                                        (const double(*)[2])ts->velocities, &c, NULL),
                     0);
}

/* run one case; tolerances: onset within one point frame of the truth, SI
 * within si_tol, F_imp within 0.05 BW, Tc within tc_rel (relative), m_eff
 * within 5%, mu_c within 0.03 */
static void run_case(const char *pattern, int src, int treadmill, double noise_mm, double si_tol,
                     double tc_rel) {
    sl_synth_params p;
    sl_synth_params_default(&p);
    snprintf(p.pattern, sizeof p.pattern, "%s", pattern);
    p.noise_mm = noise_mm;
    p.force_noise_n = noise_mm > 0 ? 3.0 : 0.0;
    p.treadmill = treadmill;
    p.nstrikes = 8;
    p.seed = 7;
    sl_synth_truth *truth = malloc(sizeof *truth);
    assert_non_null(truth);
    sl_trial t;
    assert_int_equal(load(&t, &p, src, truth), 0);
    sl_model m;
    sl_model_default(&m);
    sl_pipeline_options o;
    sl_pipeline_options_default(&o);
    if (treadmill && src == SRC_C3D)
        o.belt_speed = p.speed; /* as a lab gives it (the file's TRIAL:BELT_SPEED agrees) */
    sl_analysis a;
    sl_analysis_init(&a);
    sl_error e;
    int rc = sl_pipeline_analyze(&a, &t, &m, &o, &e);
    if (rc)
        print_error("analyze: %s\n", e.message);
    assert_int_equal(rc, 0);
    int checked = 0;
    double dt = 1.0 / p.point_rate;
    for (int k = 0; k < truth->nstrikes; k++) {
        const sl_synth_strike *ts = &truth->strike[k];
        if (ts->plate < 0)
            continue;
        const sl_strike *s = NULL;
        for (int i = 0; i < a.nstrikes; i++)
            if (a.strikes[i].event_source == SL_EV_FORCE &&
                fabs(a.strikes[i].onset - ts->onset) < 0.05)
                s = &a.strikes[i];
        assert_non_null(s);
        if (ts->onset - 0.15 < 0.05) /* too early for the window: reported as such */
            continue;
        assert_int_equal(s->status, SL_STRIKE_OK);
        assert_int_equal(s->foot, ts->foot);
        assert_true(fabs(s->onset - ts->onset) < dt);
        assert_int_equal(s->onset_frame, ts->pre_frame);
        assert_true(fabs(s->strike_index - ts->strike_index) < si_tol);
        assert_string_equal(s->pattern, pattern);
        /* RFS: the transient peak within 0.05 BW; FFS: F at 8% of stance
         * within 0.08 BW (the force rises at ~25 BW/s there, so the 20 N
         * onset's 1-2 ms shift moves it by ~0.04 BW); MFS: a small transient
         * the 50 Hz filter may flatten, not checked */
        if (!strcmp(pattern, "RFS"))
            assert_true(fabs(s->F_imp - ts->F_imp) < 0.05);
        else if (!strcmp(pattern, "FFS"))
            assert_true(fabs(s->F_imp - ts->F_imp) < 0.08);
        assert_true(fabs(s->stance_time - p.contact_time) < 0.004);
        sl_indicators I;
        true_indicators(&I, &m, ts, "full");
        const sl_indicators *R = &s->ind[SL_PV_FULL];
        assert_true(s->variant_ok[SL_PV_FULL]);
        double etc = fabs(R->Tc - I.Tc) / I.Tc;
        /* with noise 6 %: the legs' state is fitted on the hip and leg
         * points alone (docs/pipeline.md, section 4), which on this exact
         * model leaves the noise a little more room than a joint fit */
        double meff_rel = noise_mm > 0 ? 0.06 : 0.05;
        if (etc > tc_rel || fabs(R->m_eff - I.m_eff) > meff_rel * I.m_eff ||
            fabs(R->mu_c - I.mu_c) > 0.03)
            print_error("%s src %d tread %d noise %.1f: Tc %.3f vs %.3f m_eff %.2f vs %.2f mu_c "
                        "%.3f vs %.3f\n",
                        pattern, src, treadmill, noise_mm, R->Tc, I.Tc, R->m_eff, I.m_eff, R->mu_c,
                        I.mu_c);
        assert_true(etc < tc_rel);
        assert_true(fabs(R->m_eff - I.m_eff) < meff_rel * I.m_eff);
        assert_true(fabs(R->mu_c - I.mu_c) < 0.03);
        for (int v = 0; v < SL_NVARIANT; v++)
            assert_true(s->variant_ok[v]);
        checked++;
    }
    assert_true(checked >= 2);
    assert_true(a.rms_residual_total_mm < 3.0 * noise_mm + 0.01);
    sl_analysis_free(&a);
    sl_trial_free(&t);
    free(truth);
}

static void test_memory_noise_free(void **st) {
    (void)st;
    run_case("RFS", SRC_MEM, 0, 0.0, 0.01, 0.06);
    run_case("FFS", SRC_MEM, 0, 0.0, 0.01, 0.10);
    run_case("MFS", SRC_MEM, 0, 0.0, 0.01, 0.10);
}

static void test_csv(void **st) {
    (void)st;
    run_case("RFS", SRC_CSV, 0, 0.0, 0.01, 0.06);
    run_case("FFS", SRC_CSV, 0, 0.5, 0.02, 0.5);
}

static void test_c3d(void **st) {
    (void)st;
    run_case("RFS", SRC_C3D, 0, 0.0, 0.01, 0.06);
    run_case("FFS", SRC_C3D, 1, 0.0, 0.01, 0.10);
    run_case("RFS", SRC_C3D, 1, 0.5, 0.02, 0.5);
}

static void test_treadmill_memory(void **st) {
    (void)st;
    run_case("RFS", SRC_MEM, 1, 0.0, 0.01, 0.06);
    run_case("FFS", SRC_MEM, 1, 0.0, 0.01, 0.10);
}

/* mean relative error of Tc (full) over the plate strikes of noise-level
 * trials, per method */
static double tc_bias(int method, const char *pattern, double noise, int seeds, double *spread) {
    int ssa = method == 3;
    if (ssa)
        method = SL_VEL_PREWINDOW;
    double sum = 0, sum2 = 0;
    int n = 0;
    sl_model m;
    sl_model_default(&m);
    for (int seed = 1; seed <= seeds; seed++) {
        sl_synth_params p;
        sl_synth_params_default(&p);
        snprintf(p.pattern, sizeof p.pattern, "%s", pattern);
        p.noise_mm = noise;
        p.treadmill = 1;
        p.nstrikes = 10;
        p.seed = (unsigned)seed;
        sl_synth_truth *truth = malloc(sizeof *truth);
        sl_trial t;
        assert_int_equal(sl_synth_trial(&t, &p, truth, NULL), 0);
        sl_pipeline_options o;
        sl_pipeline_options_default(&o);
        o.velocity_method = method;
        o.use_ssa = ssa;
        sl_analysis a;
        sl_analysis_init(&a);
        assert_int_equal(sl_pipeline_analyze(&a, &t, &m, &o, NULL), 0);
        for (int i = 0; i < a.nstrikes; i++) {
            const sl_strike *s = &a.strikes[i];
            if (s->status != SL_STRIKE_OK)
                continue;
            for (int k = 0; k < truth->nstrikes; k++)
                if (fabs(truth->strike[k].onset - s->onset) < 0.01) {
                    sl_indicators I;
                    true_indicators(&I, &m, &truth->strike[k], "full");
                    double r = (s->ind[SL_PV_FULL].Tc - I.Tc) / I.Tc;
                    sum += r, sum2 += r * r, n++;
                }
        }
        sl_analysis_free(&a);
        sl_trial_free(&t);
        free(truth);
    }
    assert_true(n > 0);
    double mean = sum / n;
    *spread = sqrt(fmax(0, sum2 / n - mean * mean));
    return mean;
}

static void test_velocity_method_bias(void **st) {
    (void)st;
    static const char *const names[4] = {"prewindow", "polyfit", "naive", "ssa-window"};
    double b[2][4][2], sd;
    const char *pats[2] = {"RFS", "FFS"};
    const double noises[2] = {0.0, 1.0};
    printf("# Tc bias (mean relative error vs the true pre-impact state, full model)\n");
    printf("# pattern noise_mm method mean_rel_err sd\n");
    for (int pi = 0; pi < 2; pi++)
        for (int ni = 0; ni < 2; ni++)
            for (int mth = 0; mth < 4; mth++) {
                double mean = tc_bias(mth, pats[pi], noises[ni], ni ? 3 : 1, &sd);
                b[pi][mth][ni] = mean;
                printf("%s %.1f %s %+.3f %.3f\n", pats[pi], noises[ni], names[mth], mean, sd);
            }
    /* the pre-contact window is within 10% without noise, the quadratic
     * fit within 20%; the naive
     * filter through the impact is worse than both for RFS (the kink) */
    for (int pi = 0; pi < 2; pi++) {
        assert_true(fabs(b[pi][SL_VEL_PREWINDOW][0]) < 0.10);
        assert_true(fabs(b[pi][SL_VEL_POLYFIT][0]) < 0.20);
    }
    assert_true(fabs(b[0][SL_VEL_NAIVE][0]) > fabs(b[0][SL_VEL_PREWINDOW][0]));
    /* with 1 mm of marker noise a strike scatters by ~20%, but the mean over
     * 30 strikes of the default method stays within 12% (its standard error
     * is about 4%), while the naive filter stays biased by more than 20% */
    for (int pi = 0; pi < 2; pi++) {
        assert_true(fabs(b[pi][SL_VEL_PREWINDOW][1]) < 0.12);
        assert_true(b[pi][SL_VEL_NAIVE][1] < -0.20);
    }
}

static void test_missing_points(void **st) {
    (void)st;
    /* drop head and hands: full and hat are skipped, 2/3/4seg computed */
    sl_synth_params p;
    sl_synth_params_default(&p);
    sl_trial t;
    assert_int_equal(sl_synth_trial(&t, &p, NULL, NULL), 0);
    snprintf(t.labels[SL_P_HEAD], SL_LABEL_LEN, "xhead");
    snprintf(t.labels[SL_P_HAND_R], SL_LABEL_LEN, "xhr");
    snprintf(t.labels[SL_P_HAND_L], SL_LABEL_LEN, "xhl");
    sl_model m;
    sl_model_default(&m);
    sl_analysis a;
    sl_analysis_init(&a);
    assert_int_equal(sl_pipeline_analyze(&a, &t, &m, NULL, NULL), 0);
    assert_false(a.variant_available[SL_PV_FULL]);
    assert_false(a.variant_available[SL_PV_HAT]);
    assert_true(a.variant_available[SL_PV_2SEG]);
    assert_non_null(strstr(a.variant_skipped[SL_PV_FULL], "head"));
    assert_non_null(strstr(a.missing_labels, "head"));
    int ok = 0;
    for (int i = 0; i < a.nstrikes; i++)
        if (a.strikes[i].status == SL_STRIKE_OK) {
            ok++;
            assert_false(a.strikes[i].variant_ok[SL_PV_FULL]);
            assert_true(a.strikes[i].variant_ok[SL_PV_4SEG]);
            assert_true(a.strikes[i].variant_ok[SL_PV_3SEG]);
            assert_true(a.strikes[i].variant_ok[SL_PV_2SEG]);
        }
    assert_true(ok > 0);
    sl_analysis_free(&a);
    sl_trial_free(&t);
}

static void test_no_plate_stated_pattern(void **st) {
    (void)st;
    sl_synth_params p;
    sl_synth_params_default(&p);
    p.nplates = 0;
    p.treadmill = 1;
    sl_synth_truth *truth = malloc(sizeof *truth);
    sl_trial t;
    assert_int_equal(sl_synth_trial(&t, &p, truth, NULL), 0);
    sl_model m;
    sl_model_default(&m);
    sl_pipeline_options o;
    sl_pipeline_options_default(&o);
    sl_analysis a;
    sl_analysis_init(&a);
    /* without a stated pattern and without the SI from the foot strike
     * angle (test_fsa.c tests that): strikes found, reason given */
    o.kinematic_si = SL_KSI_NEVER;
    assert_int_equal(sl_pipeline_analyze(&a, &t, &m, &o, NULL), 0);
    assert_true(a.nstrikes >= truth->nstrikes - 2);
    int nosi = 0;
    for (int i = 0; i < a.nstrikes; i++)
        nosi += a.strikes[i].status == SL_STRIKE_NO_SI;
    assert_true(nosi > 0);
    snprintf(o.stated_pattern, sizeof o.stated_pattern, "RFS");
    assert_int_equal(sl_pipeline_analyze(&a, &t, &m, &o, NULL), 0);
    int ok = 0;
    for (int i = 0; i < a.nstrikes; i++) {
        const sl_strike *s = &a.strikes[i];
        if (s->status != SL_STRIKE_OK)
            continue;
        ok++;
        assert_int_equal(s->si_source, SL_SI_STATED);
        assert_true(s->variant_ok[SL_PV_FULL]);
        /* kinematic onsets (sole-height method, RFS) within one frame */
        double best = 1;
        for (int k = 0; k < truth->nstrikes; k++)
            if (truth->strike[k].foot == s->foot)
                best = fmin(best, fabs(truth->strike[k].onset - s->onset));
        if (best > 3.0 / p.point_rate)
            printf("# kinematic onset %.3f s off the truth\n", best);
        assert_true(best <= 1.0 / p.point_rate);
    }
    assert_true(ok >= 3);
    sl_analysis_free(&a);
    sl_trial_free(&t);
    free(truth);
}

static void test_partly_off_plate(void **st) {
    (void)st;
    sl_synth_params p;
    sl_synth_params_default(&p);
    sl_trial t;
    assert_int_equal(sl_synth_trial(&t, &p, NULL, NULL), 0);
    /* move plate 1's outline 0.4 m forward: the foot that lands on it now
     * overhangs its back edge */
    for (int k = 0; k < 4; k++)
        t.plates[0].corners[k][0] += 0.4;
    sl_model m;
    sl_model_default(&m);
    sl_analysis a;
    sl_analysis_init(&a);
    assert_int_equal(sl_pipeline_analyze(&a, &t, &m, NULL, NULL), 0);
    int off = 0, ok = 0;
    for (int i = 0; i < a.nstrikes; i++) {
        const sl_strike *s = &a.strikes[i];
        if (s->plate == 0) {
            assert_int_equal(s->status, SL_STRIKE_OFF_PLATE);
            assert_non_null(strstr(s->reason, "partly off plate 1"));
            off++;
        }
        if (s->plate == 1)
            ok += s->status == SL_STRIKE_OK;
    }
    assert_int_equal(off, 1);
    assert_int_equal(ok, 1);
    sl_analysis_free(&a);
    sl_trial_free(&t);
}

/* stride_variability: off, every strike has the same truth; on, F_imp and
 * SI vary from strike to strike by about the documented SDs, the same seed
 * gives the same trial, and the pipeline still finds every strike */
static void sd_of(const double *v, int n, double *mean, double *sd) {
    double m = 0, q = 0;
    for (int i = 0; i < n; i++)
        m += v[i] / n;
    for (int i = 0; i < n; i++)
        q += (v[i] - m) * (v[i] - m) / (n - 1);
    *mean = m;
    *sd = sqrt(q);
}

static void test_stride_variability(void **st) {
    (void)st;
    sl_synth_truth *a = malloc(sizeof *a), *b = malloc(sizeof *b);
    double fimp[SL_SYNTH_MAX_STRIKES], si[SL_SYNTH_MAX_STRIKES], m, sd;
    for (int var = 0; var <= 1; var++) {
        sl_synth_params p;
        sl_synth_params_default(&p);
        p.treadmill = 1;
        p.duration = 30.0;
        p.stride_variability = var;
        p.seed = 7;
        sl_trial t;
        assert_int_equal(sl_synth_trial(&t, &p, a, NULL), 0);
        sl_trial_free(&t);
        for (int i = 0; i < a->nstrikes; i++) {
            fimp[i] = a->strike[i].F_imp;
            si[i] = a->strike[i].strike_index;
        }
        sd_of(fimp, a->nstrikes, &m, &sd);
        if (!var) {
            assert_true(sd < 1e-12);
        } else {
            /* transient CV 8%, active 3%: F_imp CV ~6% (0.03-0.09) */
            assert_true(sd / m > 0.03 && sd / m < 0.09);
            sd_of(si, a->nstrikes, &m, &sd);
            assert_true(sd > 0.015 && sd < 0.04);
            assert_true(m > 0.1 && m < 0.2);
            assert_int_equal(sl_synth_trial(&t, &p, b, NULL), 0); /* seeded */
            sl_trial_free(&t);
            assert_int_equal(a->nstrikes, b->nstrikes);
            for (int i = 0; i < a->nstrikes; i++)
                assert_true(a->strike[i].F_imp == b->strike[i].F_imp);
            p.seed = 8;
            assert_int_equal(sl_synth_trial(&t, &p, b, NULL), 0);
            sl_trial_free(&t);
            assert_true(a->strike[3].F_imp != b->strike[3].F_imp);
        }
    }
    sl_synth_params p;
    sl_synth_params_default(&p);
    p.stride_variability = 4;
    sl_trial t;
    sl_error err;
    assert_int_equal(sl_synth_trial(&t, &p, a, &err), SL_EINVAL);
    assert_string_equal(err.field, "stride_variability");
    free(a);
    free(b);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_stride_variability),
        cmocka_unit_test(test_memory_noise_free),
        cmocka_unit_test(test_treadmill_memory),
        cmocka_unit_test(test_csv),
        cmocka_unit_test(test_c3d),
        cmocka_unit_test(test_missing_points),
        cmocka_unit_test(test_no_plate_stated_pattern),
        cmocka_unit_test(test_partly_off_plate),
        cmocka_unit_test(test_velocity_method_bias),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
