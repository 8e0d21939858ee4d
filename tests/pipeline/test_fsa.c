/* test_fsa.c: the foot strike angle and the strike index from it
 * (core/pipeline/fsa.c) on constructed feet (the default sole turned by
 * known angles), the cut-offs at their boundaries, and kinematics-only
 * synthetic trials: each pattern's strikes get si_source kinematic and the
 * right pattern; a stated pattern wins unless kinematic_si is "prefer";
 * "never" leaves them without SI. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "../../core/pipeline/events.h"
#include "strikelab/pipeline.h"

#define PI 3.14159265358979323846

/* ankle and foot points such that the sole line makes angle deg with +X */
static void place(const sl_sole *so, double deg, double A[2], double F[2]) {
    double sole0 = atan2(so->toe[1] - so->heel[1], so->toe[0] - so->heel[0]);
    double th = deg * PI / 180.0 - sole0; /* angle of ankle -> foot */
    A[0] = 0.3, A[1] = 0.09;
    F[0] = A[0] + 0.15 * cos(th);
    F[1] = A[1] + 0.15 * sin(th);
}

static void test_angle(void **s) {
    (void)s;
    sl_model m;
    sl_model_default(&m);
    for (int f = 0; f < 2; f++)
        for (double deg = -30; deg <= 30; deg += 2.5) {
            double A[2], F[2], fsa;
            place(&m.sole[f], deg, A, F);
            assert_int_equal(sl_foot_strike_angle(&fsa, &m.sole[f], A, F, NULL), SL_OK);
            assert_true(fabs(fsa - deg) < 1e-9);
        }
    double A[2] = {0.3, 0.1}, fsa;
    assert_int_equal(sl_foot_strike_angle(&fsa, &m.sole[0], A, A, NULL), SL_EINVAL);
    assert_true(isnan(fsa));
    double N[2] = {NAN, 0};
    assert_int_equal(sl_foot_strike_angle(&fsa, &m.sole[0], A, N, NULL), SL_EINVAL);
}

static void test_cutoffs(void **s) {
    (void)s;
    struct {
        double fsa, si;
        const char *pat;
    } c[] = {{20, 0.15, "RFS"}, {7.5, 0.15, "RFS"}, {7.4, 0.50, "MFS"}, {0, 0.50, "MFS"},
             {-0.8, 0.50, "MFS"}, {-0.9, 0.73, "FFS"}, {-15, 0.73, "FFS"}};
    for (size_t i = 0; i < sizeof c / sizeof c[0]; i++) {
        double si;
        const char *p;
        assert_int_equal(sl_fsa_strike_index(&si, &p, c[i].fsa, NULL), SL_OK);
        assert_true(si == c[i].si);
        assert_string_equal(p, c[i].pat);
        assert_string_equal(sl_sole_pattern(si), c[i].pat);
    }
    double si;
    const char *p;
    assert_int_equal(sl_fsa_strike_index(&si, &p, NAN, NULL), SL_EINVAL);
}

static int run(sl_analysis *a, const char *pattern, int ksi, const char *stated) {
    sl_synth_params p;
    sl_synth_params_default(&p);
    snprintf(p.pattern, sizeof p.pattern, "%s", pattern);
    p.nplates = 0;
    p.nstrikes = 8;
    sl_trial t;
    assert_int_equal(sl_synth_trial(&t, &p, NULL, NULL), SL_OK);
    sl_model m;
    sl_model_default(&m);
    sl_pipeline_options o;
    sl_pipeline_options_default(&o);
    assert_int_equal(o.kinematic_si, SL_KSI_AUTO);
    o.kinematic_si = ksi;
    if (stated)
        snprintf(o.stated_pattern, sizeof o.stated_pattern, "%s", stated);
    sl_analysis_init(a);
    int rc = sl_pipeline_analyze(a, &t, &m, &o, NULL);
    sl_trial_free(&t);
    return rc;
}

/* synthetic runner without plates: FSA per pattern (its foot posture is
 * set per pattern), SI and pattern from it, indicators computed */
static void test_synth_kinematic(void **s) {
    (void)s;
    const char *pats[3] = {"RFS", "MFS", "FFS"};
    for (int k = 0; k < 3; k++) {
        sl_analysis a;
        assert_int_equal(run(&a, pats[k], SL_KSI_AUTO, NULL), SL_OK);
        int ok = 0;
        double mean = 0;
        for (int i = 0; i < a.nstrikes; i++) {
            const sl_strike *x = &a.strikes[i];
            if (x->status != SL_STRIKE_OK)
                continue;
            ok++;
            mean += x->foot_strike_angle;
            assert_int_equal(x->si_source, SL_SI_KINEMATIC);
            assert_string_equal(x->pattern, pats[k]);
            assert_true(x->variant_ok[SL_PV_FULL]);
        }
        assert_true(ok >= 3);
        print_message("synthetic %s, no plates: mean FSA %.1f deg over %d strikes\n", pats[k],
                      mean / ok, ok);
        sl_analysis_free(&a);
    }
}

static void test_choice(void **s) {
    (void)s;
    sl_analysis a;
    /* a stated pattern wins in auto */
    assert_int_equal(run(&a, "FFS", SL_KSI_AUTO, "RFS"), SL_OK);
    for (int i = 0; i < a.nstrikes; i++)
        if (a.strikes[i].status == SL_STRIKE_OK) {
            assert_int_equal(a.strikes[i].si_source, SL_SI_PATTERN);
            assert_string_equal(a.strikes[i].pattern, "RFS");
        }
    sl_analysis_free(&a);
    /* prefer: the angle wins over the stated pattern */
    assert_int_equal(run(&a, "FFS", SL_KSI_PREFER, "RFS"), SL_OK);
    int ok = 0;
    for (int i = 0; i < a.nstrikes; i++)
        if (a.strikes[i].status == SL_STRIKE_OK) {
            ok++;
            assert_int_equal(a.strikes[i].si_source, SL_SI_KINEMATIC);
            assert_string_equal(a.strikes[i].pattern, "FFS");
        }
    assert_true(ok >= 3);
    sl_analysis_free(&a);
    /* never: no SI */
    assert_int_equal(run(&a, "RFS", SL_KSI_NEVER, NULL), SL_OK);
    int nosi = 0;
    for (int i = 0; i < a.nstrikes; i++) {
        assert_int_not_equal(a.strikes[i].si_source, SL_SI_KINEMATIC);
        nosi += a.strikes[i].status == SL_STRIKE_NO_SI;
        if (a.strikes[i].status == SL_STRIKE_NO_SI)
            assert_true(isfinite(a.strikes[i].foot_strike_angle)); /* still reported */
    }
    assert_true(nosi >= 3);
    sl_analysis_free(&a);
    /* out of range */
    assert_int_equal(run(&a, "RFS", 3, NULL), SL_EINVAL);
    sl_analysis_free(&a);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_angle),
        cmocka_unit_test(test_cutoffs),
        cmocka_unit_test(test_synth_kinematic),
        cmocka_unit_test(test_choice),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
