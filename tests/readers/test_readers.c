/* test_readers.c: sl_read_any (dispatch by C3D magic, extension, content),
 * the RBDS forces text export, and sl_trial_merge. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "strikelab/readers.h"
/* the internal number parser, tested against strtod bit for bit */
#include "../../core/readers/text.h"

static const char TRC[] = "PathFileType\t4\t(X/Y/Z)\ta.trc\n"
                          "DataRate\tUnits\n100\tmm\n"
                          "Frame#\tTime\tA\n\t\tX1\tY1\tZ1\n"
                          "1\t0\t1\t2\t3\n2\t0.01\t1\t2\t3\n";
static const char MOT[] = "nRows=2\nendheader\n"
                          "time\tground_force_vx\tground_force_vy\tground_force_vz\n"
                          "0\t1\t2\t3\n0.001\t1\t2\t3\n";
static const char CSVF[] = "# belt_speed: 3\ntime,fx,fy,cop_x\n0,1,20,0.1\n0.001,1,20,0.1\n";
static const char RBDS[] = "Time\tFx\tFy\tFz\tCOPx\tCOPy\tCOPz\tTy\n"
                           "1\t-184.63\t328.67\t-72.78\t2591.73\t0\t1134.51\t-15305.2\n"
                           "2\t-194.63\t5\t-66.45\t2514.68\t0\t1123.29\t9418.18\n"
                           "3\t-194.63\t348.66\t-66.45\t2514.68\t0\t1123.29\t9418.18\n";

static int any(sl_trial *t, const char *s, const char *name, sl_error *e) {
    return sl_read_any(t, (const uint8_t *)s, strlen(s), name, e);
}

static void test_dispatch_text(void **state) {
    (void)state;
    sl_trial t;
    sl_error e;
    sl_trial_init(&t);
    assert_int_equal(any(&t, TRC, "A.TRC", &e), SL_OK);
    assert_string_equal(t.format, "trc");
    assert_int_equal(any(&t, TRC, "noext", &e), SL_OK); /* sniffed: PathFileType */
    assert_string_equal(t.format, "trc");
    assert_int_equal(any(&t, MOT, "b.sto", &e), SL_OK);
    assert_string_equal(t.format, "mot");
    assert_int_equal(any(&t, MOT, "b.data", &e), SL_OK); /* sniffed: endheader */
    assert_string_equal(t.format, "mot");
    assert_int_equal(any(&t, CSVF, "c.csv", &e), SL_OK);
    assert_string_equal(t.format, "csv");
    assert_int_equal(any(&t, CSVF, "c", &e), SL_OK); /* sniffed: '#' */
    assert_string_equal(t.format, "csv");
    assert_int_equal(any(&t, RBDS, "RBDS001runT25forces.txt", &e), SL_OK);
    assert_string_equal(t.format, "txt");
    sl_trial_free(&t);
    /* a UTF-8 byte-order mark is skipped */
    char bom[sizeof TRC + 3] = "\xEF\xBB\xBF";
    memcpy(bom + 3, TRC, sizeof TRC);
    assert_int_equal(any(&t, bom, "bom.trc", &e), SL_OK);
    assert_int_equal(t.npoints, 1);
    /* a text file whose second byte is 'P' (the C3D magic 0x50) and that is
     * long enough for a C3D header is still read as text under .csv */
    size_t big = 600;
    char *p = malloc(big + 1);
    int k = snprintf(p, big, "#P comment\ntime,fx,fy,cop_x\n");
    for (double tt = 0; k < (int)big - 40; tt += 0.001)
        k += snprintf(p + k, big - (size_t)k, "%.3f,1,20,0.1\n", tt);
    assert_int_equal(sl_read_any(&t, (uint8_t *)p, (size_t)k, "p.csv", &e), SL_OK);
    assert_string_equal(t.format, "csv");
    free(p);
    sl_trial_free(&t);

    assert_int_equal(any(&t, "hello world\n", "x.bin", &e), SL_EFORMAT);
    assert_non_null(strstr(e.message, "x.bin: unknown format"));
    assert_int_equal(any(&t, "Trajectories\r\n100\r\n", "markers.csv", &e), SL_EFORMAT);
    assert_non_null(strstr(e.message, "Vicon Nexus CSV"));
    assert_int_equal(sl_read_any(&t, NULL, 0, "e.trc", &e), SL_ENODATA);
    /* a .trc name does not make a MOT a TRC: the TRC reader's error */
    assert_int_equal(any(&t, MOT, "wrong.trc", &e), SL_EFORMAT);
    assert_non_null(strstr(e.message, "PathFileType"));
}

static void test_rbds_fixture(void **state) {
    (void)state;
    sl_trial t;
    sl_error e;
    sl_trial_init(&t);
    assert_int_equal(any(&t, RBDS, "f.txt", &e), SL_OK);
    assert_int_equal(t.nplates, 1);
    assert_int_equal(t.nforce, 3);
    assert_true(t.force_rate == 300); /* sample numbers: the dataset's 300 Hz */
    assert_int_equal(t.vertical_axis, 1);
    const sl_trial_plate *p = &t.plates[0];
    assert_true(p->force[1] == 328.67 && p->force[2] == -72.78);
    assert_true(fabs(p->cop[0] - 2.59173) < 1e-12 && fabs(p->cop[2] - 1.13451) < 1e-12);
    assert_true(isnan(p->cop[3])); /* Fy = 5 N */
    assert_true(fabs(p->free_moment[0] + 15.3052) < 1e-12);
    sl_trial_free(&t);
    /* a Time column in seconds gives the rate */
    const char sec[] = "Time\tFx\tFy\tFz\tCOPx\tCOPy\tCOPz\tTy\n"
                       "0.000\t1\t2\t3\t4\t5\t6\t7\n0.002\t1\t2\t3\t4\t5\t6\t7\n";
    assert_int_equal(any(&t, sec, "s.txt", &e), SL_OK);
    assert_true(t.force_rate == 500);
    sl_trial_free(&t);
    const char bad[] = "Time\tFx\tFy\tFz\tCOPx\tCOPy\tCOPz\tTy\n1\t1\t2\t3\t4\t5\t6\t7\n"
                       "2\t1\t2\t3\t4\t5\t6\n";
    assert_int_equal(any(&t, bad, "s.txt", &e), SL_EFORMAT);
    assert_string_equal(e.field, "line 3");
    assert_non_null(strstr(e.message, "7 values, expected 8"));
}

/* warnings append with "; " and never overflow */
static void test_warn(void **state) {
    (void)state;
    sl_trial t;
    sl_trial_init(&t);
    assert_string_equal(t.warnings, "");
    sl_trial_warn(&t, "one");
    sl_trial_warn(&t, "two %s", "x");
    assert_string_equal(t.warnings, "one; two x");
    for (int i = 0; i < 100; i++)
        sl_trial_warn(&t, "a long sentence to fill the warnings buffer, number %d", i);
    assert_true(strlen(t.warnings) < sizeof t.warnings);
    assert_int_equal(strncmp(t.warnings, "one; two x; a long", 18), 0);
    sl_trial_free(&t);
    assert_string_equal(t.warnings, "");
}

static void test_merge(void **state) {
    (void)state;
    sl_trial k, f, g;
    sl_error e;
    sl_trial_init(&k);
    sl_trial_init(&f);
    sl_trial_init(&g);
    assert_int_equal(any(&k, TRC, "a.trc", &e), SL_OK);
    assert_int_equal(any(&f, MOT, "a.mot", &e), SL_OK);
    /* the merged file's warnings come along, after dst's own */
    sl_trial_warn(&k, "a.trc: first");
    sl_trial_warn(&f, "a.mot: second %d", 2);
    assert_int_equal(sl_trial_merge(&k, &f, &e), SL_OK);
    assert_string_equal(k.warnings, "a.trc: first; a.mot: second 2");
    assert_int_equal(k.npoints, 1);
    assert_int_equal(k.nplates, 1);
    assert_true(k.force_rate == 1000 && k.point_rate == 100);
    assert_string_equal(k.format, "trc+mot");
    assert_non_null(strstr(k.source, "a.trc + a.mot"));
    assert_int_equal(f.nplates, 0);
    assert_null(f.plates);
    /* both with plates: refused, nothing moves */
    assert_int_equal(any(&g, CSVF, "b.csv", &e), SL_OK);
    assert_int_equal(sl_trial_merge(&k, &g, &e), SL_EINVAL);
    assert_non_null(strstr(e.message, "both carry force plates"));
    assert_int_equal(g.nplates, 1);
    /* forces first, kinematics second: dst takes the points; metadata too */
    sl_trial_free(&k);
    assert_int_equal(any(&k, TRC, "a.trc", &e), SL_OK);
    assert_int_equal(sl_trial_merge(&g, &k, &e), SL_OK);
    assert_int_equal(g.npoints, 1);
    assert_true(g.belt_speed == 3);
    /* both with points */
    assert_int_equal(any(&k, TRC, "a.trc", &e), SL_OK);
    assert_int_equal(sl_trial_merge(&g, &k, &e), SL_EINVAL);
    assert_non_null(strstr(e.message, "both carry points"));
    /* different vertical axes */
    sl_trial_free(&g);
    assert_int_equal(any(&g, MOT, "a.mot", &e), SL_OK);
    k.vertical_axis = 2;
    assert_int_equal(sl_trial_merge(&k, &g, &e), SL_EINVAL);
    assert_non_null(strstr(e.message, "vertical axis"));
    assert_int_equal(sl_trial_merge(NULL, &g, &e), SL_EINVAL);
    sl_trial_free(&k);
    sl_trial_free(&f);
    sl_trial_free(&g);
}

static uint8_t *slurp(const char *path, size_t *n) {
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return NULL;
    fseek(fp, 0, SEEK_END);
    long sz = ftell(fp);
    fseek(fp, 0, SEEK_SET);
    uint8_t *b = malloc(sz > 0 ? (size_t)sz : 1);
    *n = fread(b, 1, (size_t)sz, fp);
    fclose(fp);
    return b;
}

static int shared_dir(char *dir, size_t cap) {
    struct stat st;
    snprintf(dir, cap, "%s/data/real", SL_SHARED_DIR);
    if (stat(dir, &st) != 0) {
        printf("SKIP: %s is absent (real files are in the development workspace only)\n", dir);
        return 0;
    }
    return 1;
}

static void test_real_rbds(void **state) {
    (void)state;
    char dir[512], path[768];
    if (!shared_dir(dir, sizeof dir))
        skip();
    snprintf(path, sizeof path, "%s/fukuchi-bmc-ric/RBDS001runT25forces.txt", dir);
    size_t n;
    uint8_t *b = slurp(path, &n);
    assert_non_null(b);
    sl_trial t;
    sl_error e;
    sl_trial_init(&t);
    int rc = sl_read_any(&t, b, n, "RBDS001runT25forces.txt", &e);
    free(b);
    if (rc)
        fail_msg("%s", e.message);
    assert_int_equal(t.nforce, 9000);
    assert_true(t.force_rate == 300);
    /* SOURCES.md: about 117 contacts above 50 N (measured here: counted as
     * rising crossings of 50 N) */
    int contacts = 0;
    for (size_t i = 1; i < t.nforce; i++)
        if (t.plates[0].force[3 * i + 1] > 50 && t.plates[0].force[3 * (i - 1) + 1] <= 50)
            contacts++;
    printf("RBDS001runT25forces.txt: %zu samples at %g Hz, %d rising crossings of 50 N\n", t.nforce,
           t.force_rate, contacts);
    assert_true(contacts >= 110 && contacts <= 125);
    sl_trial_free(&t);
}

static void test_real_dispatch_c3d_and_pairs(void **state) {
    (void)state;
    char dir[512], path[768];
    if (!shared_dir(dir, sizeof dir))
        skip();
    /* C3D by magic (and not by name): same result as the C3D reader itself */
    snprintf(path, sizeof path, "%s/btk-data/Eb015pi.c3d", dir);
    size_t n;
    uint8_t *b = slurp(path, &n);
    assert_non_null(b);
    sl_trial a, c;
    sl_error e;
    sl_trial_init(&a);
    sl_trial_init(&c);
    int ra = sl_read_any(&a, b, n, "upload.bin", &e);
    int rc = sl_c3d_read(&c, b, n, "upload.bin", &e);
    free(b);
    assert_int_equal(ra, rc);
    assert_int_equal(a.npoints, c.npoints);
    assert_int_equal(a.nframes, c.nframes);
    sl_trial_free(&a);
    sl_trial_free(&c);
    /* the OpenSim pair of one trial merges into one trial */
    static const char *const pairs[][2] = {
        {"nimblephysics/JA1Gait35.trc", "nimblephysics/JA1Gait35_grf.mot"},
        {"zmp-opensim-hamner2013/Run_3.trc", "zmp-opensim-hamner2013/Run_3_grf.mot"},
    };
    for (size_t i = 0; i < 2; i++) {
        sl_trial k, f;
        sl_trial_init(&k);
        sl_trial_init(&f);
        for (int j = 0; j < 2; j++) {
            snprintf(path, sizeof path, "%s/%s", dir, pairs[i][j]);
            b = slurp(path, &n);
            assert_non_null(b);
            int r = sl_read_any(j ? &f : &k, b, n, pairs[i][j], &e);
            free(b);
            if (r)
                fail_msg("%s", e.message);
        }
        assert_int_equal(sl_trial_merge(&k, &f, &e), SL_OK);
        assert_true(k.npoints > 0 && k.nplates > 0);
        sl_trial_free(&k);
        sl_trial_free(&f);
    }
}

static int same_bits(double a, double b) {
    return memcmp(&a, &b, sizeof a) == 0;
}

static void test_number_parser_matches_strtod(void **state) {
    (void)state;
    static const char *const edge[] = {"0",
                                       "-0",
                                       "+0.0",
                                       "1e22",
                                       "1e23",
                                       "9007199254740992",
                                       "9007199254740993",
                                       "123456789012345678901",
                                       "0.1",
                                       ".5",
                                       "5.",
                                       "-.5e-3",
                                       "1E+4",
                                       "2.2250738585072014e-308",
                                       "4.9e-324",
                                       "1.7976931348623157e308",
                                       "0.000000000000000000001",
                                       "1234.5678e-22",
                                       "3.14159265358979323846264",
                                       "00000000000000000000012",
                                       "-1e-22",
                                       "7e0"};
    for (size_t i = 0; i < sizeof edge / sizeof edge[0]; i++) {
        sl_span s = {edge[i], strlen(edge[i])};
        double v;
        assert_int_equal(sl_text_number(s, &v), 0);
        if (!same_bits(v, strtod(edge[i], NULL)))
            fail_msg("'%s': %.17g vs strtod %.17g", edge[i], v, strtod(edge[i], NULL));
    }
    static const char *const bad[] = {"",      "-",   ".",         "e5",  "1e",  "1e+", "1.2.3",
                                      "0x1p3", "inf", "-Infinity", "1,5", "12a", "--1", "1e99999"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        sl_span s = {bad[i], strlen(bad[i])};
        double v;
        if (sl_text_number(s, &v) == 0)
            fail_msg("'%s' accepted as %g", bad[i], v);
    }
    /* 200000 seeded random values printed 5 ways (the lab exports' styles) */
    static const char *const fmts[] = {"%.17g", "%.5f", "%g", "%.3e", "%.9f"};
    unsigned long long r = 987654321;
    char buf[64];
    for (int i = 0; i < 200000; i++) {
        r = r * 6364136223846793005ULL + 1442695040888963407ULL;
        double mant = (double)(r >> 11) / 9007199254740992.0 - 0.5;
        int ex = (int)((r >> 3) % 17) - 8;
        double x = mant * pow(10.0, ex);
        snprintf(buf, sizeof buf, fmts[i % 5], x);
        sl_span s = {buf, strlen(buf)};
        double v;
        assert_int_equal(sl_text_number(s, &v), 0);
        if (!same_bits(v, strtod(buf, NULL)))
            fail_msg("'%s': %.17g vs strtod %.17g", buf, v, strtod(buf, NULL));
    }
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_number_parser_matches_strtod),
        cmocka_unit_test(test_dispatch_text),
        cmocka_unit_test(test_rbds_fixture),
        cmocka_unit_test(test_warn),
        cmocka_unit_test(test_merge),
        cmocka_unit_test(test_real_rbds),
        cmocka_unit_test(test_real_dispatch_c3d_and_pairs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
