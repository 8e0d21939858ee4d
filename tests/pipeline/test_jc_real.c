/* test_jc_real.c: the joint-centre stage on every shared real running file:
 * the marker set detected, the method per model point, hip / knee / ankle /
 * foot present, strikes analysed (no longer all `gap`), JA1's full and hat
 * variants computed with the head flagged estimated, RBDS with its static
 * trial, and the bad inputs of issue 10 (a static trial of another set or
 * without landmarks, a cluster of fewer than 3 markers, a map naming absent
 * labels), each reported with the file, the label and the point while the
 * trial is still analysed. Skips when the shared folder is absent. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "real_files.h"

#include "strikelab/jc.h"
#include "strikelab/pipeline.h"
#include "strikelab/readers.h"

static int shared_present(void) {
    char path[512];
    snprintf(path, sizeof path, "%s/data/real/SOURCES.md", SL_SHARED_DIR);
    FILE *f = fopen(path, "rb");
    if (!f) {
        printf("skip: %s is absent (real lab files live only in the development workspace)\n",
               path);
        return 0;
    }
    fclose(f);
    return 1;
}

static int load(sl_trial *t, const char *rel) {
    return sl_test_load_real(t, rel);
}

typedef struct expect {
    const char *files[2];
    const char *static_file;
    const char *set;
    int method[SL_NPOINT]; /* enum sl_jc_method */
    int min_ok;            /* strikes with status ok */
    int full;              /* full and hat computed */
} expect;

enum { MI = SL_JC_MISSING, MK = SL_JC_MARKER, LM = SL_JC_LANDMARKS, RG = SL_JC_REGRESSION,
       ST = SL_JC_STATIC, FN = SL_JC_FUNCTIONAL, ES = SL_JC_ESTIMATED };

/* point order: hip shoulder head elbow_r hand_r elbow_l hand_l knee_r ankle_r
 * foot_r knee_l ankle_l foot_l */
static const expect cases[] = {
    {{"nimblephysics/JA1Gait35.c3d", NULL}, NULL, "ja1-dorn2012",
     {RG, FN, ES, MK, MK, MK, MK, MK, MK, LM, MK, MK, LM}, 4, 1},
    {{"nimblephysics/JA1Gait35.trc", "nimblephysics/JA1Gait35_grf.mot"}, NULL, "ja1-dorn2012",
     {RG, FN, ES, MK, MK, MK, MK, MK, MK, LM, MK, MK, LM}, 4, 1},
    {{"fukuchi-bmc-ric/RBDS001runT35.c3d", NULL}, NULL, "rbds-cortex",
     {RG, MI, MI, MI, MI, MI, MI, FN, FN, LM, FN, FN, LM}, 80, 0},
    {{"fukuchi-bmc-ric/RBDS001runT35.c3d", NULL}, "fukuchi-bmc-ric/RBDS001static.c3d",
     "rbds-cortex", {RG, MI, MI, MI, MI, MI, MI, ST, ST, LM, ST, ST, LM}, 80, 0},
    {{"zmp-opensim-hamner2013/Run_3.trc", "zmp-opensim-hamner2013/Run_3_grf.mot"}, NULL,
     "hamner-rajagopal", {RG, RG, ES, LM, LM, LM, LM, FN, FN, MK, FN, FN, MK}, 10, 1},
    {{"opensim-models/subject02_running.trc", "opensim-models/subject02_running_grf.mot"}, NULL,
     "opensim-hamner2010", {RG, FN, MK, MK, LM, MK, LM, FN, FN, LM, FN, FN, LM}, 25, 1},
};

/* A strike analysed: OK, or implausible only because the model's impact
 * would give a negative normal impulse (a property of the state's
 * velocities, issue 17's gate; not of the joint centres or the events
 * tested here). Any other failed gate is not analysed. */
static int analysed(const sl_strike *s) {
    return s->status == SL_STRIKE_OK ||
           (s->status == SL_STRIKE_IMPLAUSIBLE &&
            (s->gates & SL_GATES_IMPLAUSIBLE) == (1u << SL_GATE_NEGATIVE_IMPULSE));
}

static void run_case(const expect *x, sl_analysis *a, const sl_pipeline_options *o) {
    sl_trial t, s;
    sl_trial_init(&t);
    sl_trial_init(&s);
    for (int k = 0; k < 2 && x->files[k]; k++)
        assert_int_equal(load(&t, x->files[k]), 0);
    if (x->static_file)
        assert_int_equal(load(&s, x->static_file), 0);
    sl_model m;
    sl_model_default(&m);
    sl_analysis_init(a);
    sl_error e;
    int rc = sl_pipeline_analyze_with_static(a, &t, x->static_file ? &s : NULL, &m, o, &e);
    if (rc)
        print_error("%s\n", e.message);
    assert_int_equal(rc, 0);
    sl_trial_free(&t);
    sl_trial_free(&s);
}

static void test_every_file(void **st) {
    (void)st;
    if (!shared_present())
        skip();
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        const expect *x = &cases[c];
        sl_analysis a;
        run_case(x, &a, NULL);
        int ok = 0, full = 0, gap = 0;
        for (int i = 0; i < a.nstrikes; i++) {
            ok += analysed(&a.strikes[i]);
            gap += a.strikes[i].status == SL_STRIKE_GAP;
            full += a.strikes[i].variant_ok[SL_PV_FULL] && a.strikes[i].variant_ok[SL_PV_HAT];
        }
        printf("# %s%s%s: set %s (%d of %d labels), fit %.1f mm, %d strikes, %d ok, %d gap, "
               "full+hat %d; knee_r residual %.1f mm; fit legs %.1f, upper body %.1f mm%s%s\n",
               x->files[0], x->static_file ? " + " : "", x->static_file ? x->static_file : "",
               a.marker_set, a.marker_set_labels, a.marker_set_size, a.rms_residual_total_mm,
               a.nstrikes, ok, gap, full, a.jc_residual_mm[SL_P_KNEE_R],
               a.rms_residual_legs_mm, a.rms_residual_upper_mm, a.jc_warnings[0] ? ", notes: " : "", a.jc_warnings);
        assert_string_equal(a.marker_set, x->set);
        assert_true(a.marker_set_labels >= 12);
        for (int p = 0; p < SL_NPOINT; p++) {
            if (a.point_method[p] != x->method[p])
                print_error("%s: point %d is %s, expected %s\n", x->files[0], p,
                            sl_jc_method_name(a.point_method[p]), sl_jc_method_name(x->method[p]));
            assert_int_equal(a.point_method[p], x->method[p]);
            if (x->method[p] == SL_JC_FUNCTIONAL)
                assert_true(a.jc_residual_mm[p] >= 0 && a.jc_residual_mm[p] < 20);
            else
                assert_true(isnan(a.jc_residual_mm[p]));
        }
        static const int leg[] = {SL_P_HIP,  SL_P_KNEE_R, SL_P_ANKLE_R, SL_P_FOOT_R,
                                  SL_P_KNEE_L, SL_P_ANKLE_L, SL_P_FOOT_L};
        for (size_t i = 0; i < sizeof leg / sizeof leg[0]; i++)
            assert_true(a.point_status[leg[i]] == SL_PT_OK ||
                        a.point_status[leg[i]] == SL_PT_GAPFILLED);
        assert_true(ok >= x->min_ok);
        assert_true(gap < a.nstrikes);
        assert_string_equal(a.hip_regression, "harrington2007");
        if (x->full) {
            assert_true(full >= x->min_ok);
            int head_est = x->method[SL_P_HEAD] == SL_JC_ESTIMATED;
            assert_int_equal(a.variant_estimated[SL_PV_FULL], head_est);
            assert_int_equal(a.variant_estimated[SL_PV_HAT], head_est);
            assert_int_equal(a.variant_estimated[SL_PV_2SEG], 0);
            assert_int_equal(!!(a.estimated_points & (1u << SL_P_HEAD)), head_est);
        }
        if (x->static_file) {
            assert_non_null(strstr(a.static_source, "RBDS001static"));
            /* the leg lengths come from the standing runner's joint centres,
             * within 2 cm of the running trial's medians (the same runner) */
            assert_string_equal(a.lengths_source, "static");
            static const int legseg[] = {SL_S_THIGH_R, SL_S_SHANK_R, SL_S_THIGH_L,
                                         SL_S_SHANK_L};
            for (size_t i = 0; i < 4; i++) {
                int sg = legseg[i];
                assert_true(fabs(a.segment_length[sg] - a.measured_length[sg]) < 0.02);
            }
        }
        /* Run_3's functional shoulder fails its gate (the left elbow's
         * sphere centre 92 mm below the acromion, Rab's 55 mm): said, and
         * the shoulder by Rab's regression */
        if (x->method[SL_P_SHOULDER] == SL_JC_REGRESSION && x->full)
            assert_non_null(strstr(a.jc_warnings, "by regression (Rab 2002) instead"));
        /* no upper-body markers (RBDS): the trial says which variants are
         * absent and which segments the markers do not give */
        if (!x->full && x->method[SL_P_SHOULDER] == SL_JC_MISSING) {
            assert_non_null(strstr(a.warnings, "variants full, hat, 4seg not computed"));
            assert_non_null(strstr(a.warnings, "no trunk, head, arm_r"));
        }
        /* every running file's legs fit their model under 15 mm RMS (issue
         * 10); the upper body, fitted on the legs' hip (docs/pipeline.md,
         * section 4), under the 20 mm of the fit quality warning */
        assert_true(a.rms_residual_legs_mm < 15.0);
        assert_true(isnan(a.rms_residual_upper_mm) || a.rms_residual_upper_mm < 20.0);
        sl_analysis_free(&a);
    }
}

#define SL_PIPE_TEST_MAX 512

/* RBDS001's treadmill plate (issue 17): an independent measurement put the
 * COP at onset 170-190 mm ahead of the heel marker, SI about 0.6, foot
 * flat. Before, 4 strikes had a COP SI at the sole's end (three 0, one 1)
 * with si_sd below 0.01 (a line extrapolated from the plate's noise, then
 * limited to the sole with zero spread) and passed the reliability gate. Now no COP SI is a clamp
 * with zero spread, the reliable COP SIs lie near the measurement, and a
 * strike whose COP is too uncertain takes the SI of its foot strike angle
 * calibrated on this trial's reliable plate strikes (fsa_trial), said in
 * its reason; every ok strike carries a measured source with a range. */
static void test_rbds_si(void **st) {
    (void)st;
    if (!shared_present())
        skip();
    for (int k = 0; k < 2; k++) {
        expect x = cases[2 + k];
        sl_analysis a;
        run_case(&x, &a, NULL);
        int flagged = 0, cal = 0, cop_ok = 0, mfs = 0, ok = 0;
        double si[SL_PIPE_TEST_MAX];
        for (int i = 0; i < a.nstrikes; i++) {
            const sl_strike *s = &a.strikes[i];
            if (s->status != SL_STRIKE_OK)
                continue;
            ok++;
            assert_true(sl_si_source_measured(s->si_source));
            assert_true(isfinite(s->si_sd) && s->si_sd > 0.005);
            assert_true(isfinite(s->si_range[0]) && s->si_range[0] < s->si_range[1]);
            assert_true(s->si_range[0] <= s->si_raw && s->si_raw <= s->si_range[1]);
            if (s->strike_index == 0.0 || s->strike_index == 1.0)
                assert_true(s->si_raw < 0 || s->si_raw > 1); /* reported as such */
            mfs += !strcmp(s->pattern, "MFS");
            if (s->si_source == SL_SI_COP && s->si_sd <= SL_SI_SD_MAX)
                si[cop_ok++] = s->si_raw;
            if (s->si_source == SL_SI_FSA_TRIAL) {
                cal++;
                assert_non_null(strstr(s->reason, "too uncertain"));
                assert_non_null(strstr(s->reason, "calibrated"));
            }
            if (s->si_source == SL_SI_COP && s->si_sd > SL_SI_SD_MAX)
                flagged++;
        }
        /* the median reliable COP SI */
        for (int i = 1; i < cop_ok; i++)
            for (int j = i; j > 0 && si[j - 1] > si[j]; j--) {
                double tmp = si[j];
                si[j] = si[j - 1];
                si[j - 1] = tmp;
            }
        double med = cop_ok ? si[cop_ok / 2] : NAN;
        printf("# RBDS001%s: %d ok, %d reliable COP SIs (median %.2f, %.2f..%.2f), %d from the "
               "calibrated FSA, %d uncertain COP kept, %d MFS\n",
               k ? " + static" : "", ok, cop_ok, med, cop_ok ? si[0] : NAN,
               cop_ok ? si[cop_ok - 1] : NAN, cal, flagged, mfs);
        assert_true(ok >= 80);
        assert_true(cop_ok >= 20);
        assert_true(med > 0.45 && med < 0.7); /* the measurement: about 0.6 */
        assert_true(cal >= 10);
        assert_true(mfs > ok * 3 / 4);
        assert_non_null(strstr(a.warnings, "too uncertain for an SI"));
        assert_int_equal(a.fsa_standing, k);
        if (k)
            for (int f = 0; f < 2; f++)
                assert_true(a.fsa_standing_deg[f] > 10 && a.fsa_standing_deg[f] < 25);
        sl_analysis_free(&a);
    }
}

/* a real QTM file (ezc3d-testFiles/Qualisys.c3d, walking, IOR labels):
 * the qualisys-ior set maps all 13 points from its own spellings (the
 * acromioclavicular L_SAJ, the ulnar head L_UHE, the four head markers) */
static void test_qualisys_labels(void **st) {
    (void)st;
    if (!shared_present())
        skip();
    sl_trial t;
    sl_trial_init(&t);
    assert_int_equal(load(&t, "ezc3d-testFiles/Qualisys.c3d"), 0);
    sl_marker_map map;
    int set = -2, used = 0;
    sl_jc_auto(&map, &t, NULL, &set, &used, NULL, 0);
    printf("# Qualisys.c3d: set %s, %d labels used\n", sl_jc_set_name(set), used);
    assert_string_equal(sl_jc_set_name(set), "qualisys-ior");
    for (int p = 0; p < SL_NPOINT; p++)
        assert_int_not_equal(map.point[p].kind, SL_MAP_UNSET);
    assert_int_equal(map.point[SL_P_SHOULDER].kind, SL_MAP_SHOULDER_RAB);
    assert_string_equal(map.point[SL_P_SHOULDER].labels[0], "L_SAJ");
    assert_int_equal(map.point[SL_P_HEAD].kind, SL_MAP_MEAN);
    assert_int_equal(map.point[SL_P_HEAD].nlabels, 4);
    assert_string_equal(map.point[SL_P_HAND_R].labels[1], "R_UHE");
    assert_int_equal(map.point[SL_P_KNEE_L].kind, SL_MAP_LANDMARKS);
    assert_int_equal(map.point[SL_P_FOOT_L].kind, SL_MAP_LANDMARKS);
    assert_true(used >= 28);
    sl_trial_free(&t);
}

/* a static trial of another marker set, and a static trial without
 * landmarks: notes naming the static file, the landmark and the point; the
 * knee and ankle fall back to SCoRE and the strikes are still analysed */
static void test_bad_static(void **st) {
    (void)st;
    if (!shared_present())
        skip();
    const char *stat[2] = {"nimblephysics/JA1Gait35.c3d", "fukuchi-bmc-ric/RBDS001runT35.c3d"};
    for (int k = 0; k < 2; k++) {
        expect x = cases[2];
        x.static_file = stat[k];
        sl_analysis a;
        run_case(&x, &a, NULL);
        printf("# static %s: %s\n", stat[k], a.jc_warnings);
        assert_non_null(strstr(a.jc_warnings, stat[k]));
        assert_non_null(strstr(a.jc_warnings, "R.Knee"));
        assert_non_null(strstr(a.jc_warnings, "knee_r"));
        assert_int_equal(a.point_method[SL_P_KNEE_R], SL_JC_FUNCTIONAL);
        int ok = 0;
        for (int i = 0; i < a.nstrikes; i++)
            ok += analysed(&a.strikes[i]);
        assert_true(ok >= 80);
        assert_non_null(strstr(a.jc_warnings, "was not used"));
        sl_analysis_free(&a);
    }
    /* RBDS001's R.MT1 and R.MT5 are swapped between its static and its
     * running trial (issue 19 item 5): said, naming both; the left foot and
     * the clusters of thigh and shank are not flagged */
    {
        sl_analysis b;
        run_case(&cases[3], &b, NULL);
        printf("# RBDS001 + static: %s\n", b.jc_warnings);
        assert_non_null(strstr(b.jc_warnings, "R.MT1 and R.MT5 are swapped between the static"));
        assert_null(strstr(b.jc_warnings, "L.MT"));
        assert_null(strstr(b.jc_warnings, "moved between"));
        assert_null(strstr(b.jc_warnings, "not the same rigid body"));
        sl_analysis_free(&b);
    }
    /* a set without static rules (JA1) given the RBDS static: said, not used */
    expect x = cases[0];
    x.static_file = "fukuchi-bmc-ric/RBDS001static.c3d";
    sl_analysis a;
    run_case(&x, &a, NULL);
    printf("# JA1 + RBDS static: %s\n", a.jc_warnings);
    assert_non_null(strstr(a.jc_warnings, "RBDS001static.c3d was not used"));
    assert_string_equal(a.marker_set, "ja1-dorn2012");
    sl_analysis_free(&a);
}

/* a user map: a label the file does not have, a functional point whose
 * cluster has only 2 markers in the file, a static point without a static
 * trial: each noted with the file, the label and the point, the rest of the
 * trial analysed */
static void test_bad_user_map(void **st) {
    (void)st;
    if (!shared_present())
        skip();
    sl_pipeline_options o;
    sl_pipeline_options_default(&o);
    sl_marker_map *m = &o.map;
    o.have_map = 1;
    snprintf(m->name, sizeof m->name, "user");
    const char *hip[4] = {"L.ASIS", "R.ASIS", "L.PSIS", "R.PSIS"};
    assert_int_equal(sl_map_set(m, "hip", hip, 4, NULL), 0);
    m->point[SL_P_HIP].kind = SL_MAP_HIP_HARRINGTON;
    const char *foot[2] = {"R.MT1", "R.MT5"}, *footl[2] = {"L.MT1", "L.NoSuchMT5"};
    assert_int_equal(sl_map_set(m, "foot_r", foot, 2, NULL), 0);
    assert_int_equal(sl_map_set(m, "foot_l", footl, 2, NULL), 0);
    m->point[SL_P_FOOT_R].kind = SL_MAP_LANDMARKS;
    const char *kr[8] = {"R.Thigh.Top.Lateral", "R.Thigh.Top.Medial", "R.Thigh.Bottom.Lateral",
                         "R.Thigh.Bottom.Medial", "R.Shank.Top.Lateral", "R.Shank.Top.Medial",
                         "R.Shank.Gone1", "R.Shank.Gone2"};
    assert_int_equal(sl_map_set(m, "knee_r", kr, 8, NULL), 0);
    m->point[SL_P_KNEE_R].kind = SL_MAP_FUNCTIONAL;
    m->point[SL_P_KNEE_R].nsplit = 4;
    const char *ar[6] = {"R.Ankle", "R.Ankle.Medial", "R.Shank.Top.Lateral", "R.Shank.Top.Medial",
                         "R.Shank.Bottom.Lateral", "R.Shank.Bottom.Medial"};
    assert_int_equal(sl_map_set(m, "ankle_r", ar, 6, NULL), 0);
    m->point[SL_P_ANKLE_R].kind = SL_MAP_STATIC;
    m->point[SL_P_ANKLE_R].nsplit = 2;
    sl_analysis a;
    expect x = cases[2];
    run_case(&x, &a, &o);
    printf("# user map: %s\n", a.jc_warnings);
    assert_string_equal(a.marker_set, "");
    assert_non_null(strstr(a.jc_warnings, "L.NoSuchMT5"));
    assert_non_null(strstr(a.jc_warnings, "foot_l"));
    assert_non_null(strstr(a.jc_warnings, "R.Shank.Gone1"));
    assert_non_null(strstr(a.jc_warnings, "knee_r"));
    assert_non_null(strstr(a.jc_warnings, "fewer than 3"));
    assert_non_null(strstr(a.jc_warnings, "ankle_r"));
    assert_non_null(strstr(a.jc_warnings, "--static"));
    assert_non_null(strstr(a.jc_warnings, "RBDS001runT35.c3d"));
    assert_int_equal(a.point_method[SL_P_FOOT_R], SL_JC_LANDMARKS);
    assert_int_equal(a.point_method[SL_P_FOOT_L], SL_JC_MISSING);
    assert_int_equal(a.point_method[SL_P_KNEE_R], SL_JC_MISSING);
    assert_int_equal(a.point_method[SL_P_ANKLE_R], SL_JC_MISSING);
    assert_true(a.nstrikes >= 80); /* still found on the plate, with reasons */
    for (int i = 0; i < a.nstrikes; i++)
        assert_true(a.strikes[i].status == SL_STRIKE_OK || strlen(a.strikes[i].reason) > 10);
    sl_analysis_free(&a);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_file),
        cmocka_unit_test(test_qualisys_labels),
        cmocka_unit_test(test_rbds_si),
        cmocka_unit_test(test_bad_static),
        cmocka_unit_test(test_bad_user_map),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
