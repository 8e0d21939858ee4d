/* test_csv.c: the project's 2D CSV reader (spec/trials.md): kinematics and
 * force files, "# key: value" metadata, 2D -> 3D placement, gaps, and every
 * error (missing points named, bad cells with line and column). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "strikelab/readers.h"

static const char *const names[13] = {"hip",     "shoulder", "head",   "elbow_r", "hand_r",
                                      "elbow_l", "hand_l",   "knee_r", "ankle_r", "foot_r",
                                      "knee_l",  "ankle_l",  "foot_l"};

/* A kinematics file: points in reverse order, an extra column, rows rows;
 * point p at frame f is (p + f/10, 2p + 1) in the file's units; skip names
 * the point left out of the header (-1 none). */
static char *make_kin(const char *meta, int rows, int skip, size_t *n) {
    size_t cap = 8192 + (size_t)rows * 600;
    char *s = malloc(cap);
    size_t k = (size_t)snprintf(s, cap, "%stime,note", meta);
    for (int p = 12; p >= 0; p--)
        if (p != skip)
            k += (size_t)snprintf(s + k, cap - k, ",%s_x,%s_y", names[p], names[p]);
    s[k++] = '\n';
    for (int f = 0; f < rows; f++) {
        k += (size_t)snprintf(s + k, cap - k, "%.3f,free text", f * 0.005);
        for (int p = 12; p >= 0; p--)
            if (p != skip) {
                if (f == 1 && p == 4)
                    k += (size_t)snprintf(s + k, cap - k, ",,%d", 2 * p + 1); /* gap in x */
                else
                    k += (size_t)snprintf(s + k, cap - k, ",%g,%d", p + f / 10.0, 2 * p + 1);
            }
        s[k++] = '\n';
    }
    *n = k;
    return s;
}

static void test_kinematics(void **state) {
    (void)state;
    size_t n;
    char *s = make_kin("# rate_hz: 200\n# units: mm\n# subject: S07\n# condition: shod\n"
                       "# belt_speed: 3.5\n# a plain comment\n\n",
                       4, -1, &n);
    sl_trial t;
    sl_error e;
    sl_trial_init(&t);
    int rc = sl_csv_read(&t, (uint8_t *)s, n, "kin.csv", &e);
    free(s);
    if (rc)
        fail_msg("%s", e.message);
    assert_int_equal(t.npoints, 13);
    assert_int_equal(t.nframes, 4);
    assert_true(t.point_rate == 200);
    assert_int_equal(t.vertical_axis, 1);
    assert_string_equal(t.subject, "S07");
    assert_string_equal(t.condition, "shod");
    assert_true(t.belt_speed == 3.5);
    for (int p = 0; p < 13; p++)
        assert_string_equal(t.labels[p], names[p]);
    /* frame 2, point knee_r (7): x = 7.2 mm, y = 15 mm, z = 0; tol 1e-15 m */
    const double *X = t.xyz + (2 * 13 + 7) * 3;
    assert_true(fabs(X[0] - 0.0072) < 1e-15 && fabs(X[1] - 0.015) < 1e-15 && X[2] == 0);
    /* the gap: the whole point is NaN */
    X = t.xyz + (1 * 13 + 4) * 3;
    assert_true(isnan(X[0]) && isnan(X[1]) && isnan(X[2]));
    sl_trial_free(&t);
}

static void test_rate_from_time_crlf(void **state) {
    (void)state;
    size_t n;
    char *s = make_kin("", 5, -1, &n);
    /* to CRLF without a final newline, in an exact-size buffer */
    char *d = malloc(2 * n);
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        if (s[i] == '\n')
            d[k++] = '\r';
        d[k++] = s[i];
    }
    k -= 2;
    char *exact = malloc(k);
    memcpy(exact, d, k);
    sl_trial t;
    sl_error e;
    sl_trial_init(&t);
    int rc = sl_csv_read(&t, (uint8_t *)exact, k, "kin.csv", &e);
    free(s);
    free(d);
    free(exact);
    if (rc)
        fail_msg("%s", e.message);
    assert_int_equal(t.nframes, 5);
    assert_true(t.point_rate == 200); /* from the time column, rounded */
    assert_true(isnan(t.belt_speed));
    assert_true(fabs(t.xyz[(4 * 13 + 0) * 3] - 0.4) < 1e-15); /* m by default */
    sl_trial_free(&t);
}

static void test_force(void **state) {
    (void)state;
    const char s[] = "# rate_hz: 1000\n# units: mm\n"
                     "time,fx,fy,cop_x,extra\n"
                     "0,1,5,100,a\n"
                     "0.001,-20,800,120,b\n"
                     "0.002,-25,900,,c\n";
    sl_trial t;
    sl_error e;
    sl_trial_init(&t);
    int rc = sl_csv_read(&t, (const uint8_t *)s, sizeof s - 1, "f.csv", &e);
    if (rc)
        fail_msg("%s", e.message);
    assert_int_equal(t.npoints, 0);
    assert_int_equal(t.nplates, 1);
    assert_int_equal(t.nforce, 3);
    assert_true(t.force_rate == 1000);
    const sl_trial_plate *p = &t.plates[0];
    assert_true(p->force[3] == -20 && p->force[4] == 800 && p->force[5] == 0);
    assert_true(isnan(p->cop[0])); /* 5 N: below 10 N */
    assert_true(fabs(p->cop[3] - 0.12) < 1e-15 && p->cop[4] == 0);
    assert_true(isnan(p->cop[6])); /* empty cop_x */
    assert_null(p->moment);
    sl_trial_free(&t);
}

typedef struct bad_case {
    const char *text;
    int code;
    const char *field;
    const char *snippet;
} bad_case;

static void test_errors(void **state) {
    (void)state;
    static const bad_case cases[] = {
        {"", SL_ENODATA, "", "no header"},
        {"# rate_hz: fast\ntime,fx,fy,cop_x\n", SL_EFORMAT, "line 1", "rate_hz must be"},
        {"# units: inch\ntime,fx,fy,cop_x\n", SL_EFORMAT, "line 1", "units must be m or mm"},
        {"# belt_speed: quick\ntime,fx,fy,cop_x\n", SL_EFORMAT, "line 1", "belt_speed"},
        {"fx,fy,cop_x\n1,2,3\n", SL_EFORMAT, "line 1", "no 'time'"},
        {"time,fx,fy\n0,1,2\n", SL_ENOTFOUND, "line 1", "force file lacks 1 column: cop_x"},
        {"time,hip_x,hip_y,fx\n", SL_EFORMAT, "line 1", "mixes"},
        {"time,fx,fy,cop_x,fy\n", SL_EFORMAT, "line 1, column 5", "repeats column 3"},
        {"time,fx,fy,cop_x\n", SL_ENODATA, "line 1", "no data rows"},
        {"time,fx,fy,cop_x\n0,1,2,3\n", SL_ENODATA, "line 1", "one data row"},
        {"time,fx,fy,cop_x\n0,1,2,3\n0.1,1,2\n", SL_EFORMAT, "line 3", "3 fields"},
        {"time,fx,fy,cop_x\n0,1,2,3\n0.1,1,two,3\n", SL_EFORMAT, "line 3, column 3", "'two'"},
        {"time,fx,fy,cop_x\n0,1,2,3\n,1,2,3\n", SL_EFORMAT, "line 3, column 1", "empty time"},
        {"time,fx,fy,cop_x\n0,1,2,3\n0,1,2,3\n", SL_EFORMAT, "line 3, column 1",
         "does not increase"},
        {"# rate_hz: 100\ntime,fx,fy,cop_x\n0,1,2,3\n0.001,1,2,3\n", SL_EFORMAT, "",
         "rate_hz is 100 but the time column steps at 1000 Hz"},
        {"time,fx,fy,cop_x\n0,1,2,3\n0.1,1,2,3\n0.5,1,2,3\n", SL_EFORMAT, "", "non-uniform"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        sl_trial t;
        sl_error e;
        sl_trial_init(&t);
        sl_error_clear(&e);
        int rc =
            sl_csv_read(&t, (const uint8_t *)cases[i].text, strlen(cases[i].text), "bad.csv", &e);
        if (rc != cases[i].code || strcmp(e.field, cases[i].field) != 0 ||
            !strstr(e.message, cases[i].snippet) || !strstr(e.message, "bad.csv"))
            fail_msg("case %zu: rc %d field '%s' message '%s'", i, rc, e.field, e.message);
        assert_null(t.plates);
        assert_null(t.xyz);
    }
}

static void test_missing_points_named(void **state) {
    (void)state;
    size_t n;
    char *s = make_kin("", 3, 10 /* knee_l */, &n);
    sl_trial t;
    sl_error e;
    sl_trial_init(&t);
    int rc = sl_csv_read(&t, (uint8_t *)s, n, "kin.csv", &e);
    free(s);
    assert_int_equal(rc, SL_ENOTFOUND);
    assert_non_null(strstr(e.message, "kinematics file lacks 2 columns: knee_l_x, knee_l_y"));
    assert_string_equal(e.field, "line 1");
    /* a header of only time: all 26 named */
    const char only[] = "time,a\n0,1\n";
    rc = sl_csv_read(&t, (const uint8_t *)only, sizeof only - 1, "kin.csv", &e);
    assert_int_equal(rc, SL_ENOTFOUND);
    assert_non_null(strstr(e.message, "26 columns: hip_x, hip_y, shoulder_x"));
    assert_non_null(strstr(e.message, "foot_l_y"));
}

static void test_hostile(void **state) {
    (void)state;
    /* 10^6 columns in the header: a range error */
    size_t cols = 1000000;
    char *s = malloc(8 + 2 * cols);
    size_t k = 0;
    memcpy(s, "time", 4);
    k = 4;
    for (size_t i = 0; i < cols; i++) {
        s[k++] = ',';
        s[k++] = 'a';
    }
    sl_trial t;
    sl_error e;
    sl_trial_init(&t);
    assert_int_equal(sl_csv_read(&t, (uint8_t *)s, k, "wide.csv", &e), SL_ERANGE);
    free(s);
    /* a 100 kB token and NaN everywhere */
    size_t big = 100000;
    s = malloc(big + 64);
    k = (size_t)snprintf(s, 64, "time,fx,fy,cop_x\n0,nan,NaN,-nan\n0.1,");
    memset(s + k, '1', big);
    k += big;
    memcpy(s + k, ",2,3\n", 5);
    k += 5;
    int rc = sl_csv_read(&t, (uint8_t *)s, k, "long.csv", &e);
    assert_int_equal(rc, SL_EFORMAT);
    assert_string_equal(e.field, "line 3, column 2");
    free(s);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_kinematics),
        cmocka_unit_test(test_rate_from_time_crlf),
        cmocka_unit_test(test_force),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_missing_points_named),
        cmocka_unit_test(test_hostile),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
