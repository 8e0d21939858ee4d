/* test_numfmt.c: the JSON number writer (server/numfmt.c) against
 * snprintf("%.12g") directly: for millions of random doubles (uniform bit
 * patterns, uniform decades, lab-sized values, values on rounding ties and
 * digit-count boundaries) the text must be a JSON number whose value is
 * exactly that of printf's text. The writer's speed is bench_numfmt's
 * (tests/server/bench_numfmt.c), not a test. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "numfmt.h"

static uint64_t rng = 0x9e3779b97f4a7c15ULL;
static uint64_t next(void) { /* xorshift64* */
    rng ^= rng >> 12;
    rng ^= rng << 25;
    rng ^= rng >> 27;
    return rng * 2685821657736338717ULL;
}
static double unit(void) {
    return (double)(next() >> 11) * 0x1.0p-53;
}

/* a JSON number: -?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)? */
static int is_json_number(const char *s) {
    if (*s == '-')
        s++;
    if (*s == '0')
        s++;
    else if (*s >= '1' && *s <= '9')
        while (*s >= '0' && *s <= '9')
            s++;
    else
        return 0;
    if (*s == '.') {
        s++;
        if (!(*s >= '0' && *s <= '9'))
            return 0;
        while (*s >= '0' && *s <= '9')
            s++;
    }
    if (*s == 'e' || *s == 'E') {
        s++;
        if (*s == '+' || *s == '-')
            s++;
        if (!(*s >= '0' && *s <= '9'))
            return 0;
        while (*s >= '0' && *s <= '9')
            s++;
    }
    return *s == '\0';
}

static long failures;

static void check(double v) {
    if (!isfinite(v))
        return;
    char got[SL_NUMFMT_BUF + 8], want[64];
    memset(got, 'x', sizeof got);
    size_t n = sl_numfmt(got, v);
    snprintf(want, sizeof want, "%.12g", v);
    int ok = n == strlen(got) && n < SL_NUMFMT_BUF && is_json_number(got) &&
             strtod(got, NULL) == strtod(want, NULL);
    if (!ok && failures++ < 10)
        print_error("%.17g: wrote %s, %%.12g gives %s\n", v, got, want);
}

static void test_edges(void **state) {
    (void)state;
    static const double edge[] = {0.0,
                                  -0.0,
                                  1.0,
                                  -1.0,
                                  0.5,
                                  1e-5,
                                  9.99999999999e-6,
                                  1e-4,
                                  1e15,
                                  999999999999999.9,
                                  1e12,
                                  999999999999.5,
                                  999999999999.49994,
                                  99999999999.5,
                                  0.1,
                                  0.2,
                                  0.3,
                                  -1305447.3238349999,
                                  1305447.323835,
                                  2.5e-5,
                                  123456789012.5,
                                  4503599627370495.5,
                                  0x1p-1074,
                                  0x1p-1022,
                                  1.7976931348623157e308,
                                  72.0,
                                  9.81,
                                  0.335,
                                  0.14,
                                  1e-300,
                                  1e300};
    for (size_t i = 0; i < sizeof edge / sizeof edge[0]; i++) {
        check(edge[i]);
        check(-edge[i]);
        check(nextafter(edge[i], 0.0));
        check(nextafter(edge[i], INFINITY));
    }
    /* every power of ten and its neighbours, every x.5 tie at 12 digits
     * in each decade the fast path takes */
    for (int e = -320; e <= 308; e++) {
        double p = pow(10.0, e);
        check(p);
        check(nextafter(p, 0.0));
        check(nextafter(p, INFINITY));
    }
    for (int e = -5; e < 15; e++)
        for (int i = 0; i < 10000; i++) {
            double m = 100000000000.0 + (double)(next() % 900000000000ULL) + 0.5;
            double v = m * pow(10.0, e - 11);
            check(v);
            check(nextafter(v, 0.0));
            check(nextafter(v, INFINITY));
        }
    assert_int_equal(failures, 0);
}

static void test_random(void **state) {
    (void)state;
    const long n = 1000000; /* 4 million doubles */
    for (long i = 0; i < n; i++) {
        uint64_t b = next();
        double v;
        memcpy(&v, &b, sizeof v); /* any bit pattern */
        check(v);
        check(copysign(pow(10.0, unit() * 40.0 - 20.0), unit() - 0.5)); /* uniform decades */
        check((unit() - 0.5) * 4e6);                                    /* lab coordinates */
        check(round((unit() - 0.5) * 1e10) / 1e4);                      /* 4 decimals */
    }
    assert_int_equal(failures, 0);
}

/* sl_numfmt_g: byte for byte printf's "%1.15g" and "%1.17g" (what the
 * evaluate answer writes, cJSON's rule); sl_numfmt_read_exact: the value
 * strtod gives, or 0 (never a different value) */
static long g_failures;

static void check_g(double v) {
    if (!isfinite(v))
        return;
    static const int ps[] = {15, 17};
    for (int i = 0; i < 2; i++) {
        char got[SL_NUMFMT_BUF + 8], want[64];
        memset(got, 'x', sizeof got);
        size_t n = sl_numfmt_g(got, v, ps[i]);
        snprintf(want, sizeof want, "%1.*g", ps[i], v);
        if ((n != strlen(got) || strcmp(got, want) != 0) && g_failures++ < 10)
            print_error("%a: %%1.%dg wrote %s, printf gives %s\n", v, ps[i], got, want);
        double back;
        if (sl_numfmt_read_exact(want, strlen(want), &back) &&
            memcmp(&back, &(double){strtod(want, NULL)}, sizeof back) != 0 && g_failures++ < 10)
            print_error("read_exact(%s) = %a, strtod %a\n", want, back, strtod(want, NULL));
    }
}

static void test_g_edges(void **state) {
    (void)state;
    static const double edge[] = {1e-5, 1e-4, 1e15, 999999999999999.9, 1.0, 0.5, 0.1, 0.3,
                                  /* ties at 17 and at 15 digits, exactly representable */
                                  1000000000000000.25, 1000000000000000.75, 100000000000000.5,
                                  123456789012345.5, 4503599627370495.5, 0.00825529628801709,
                                  233.15385027133638, 9.999999999999999e-5, 99999.999999999985,
                                  0.99999999999999994, 9.9999999999999995e14};
    for (size_t i = 0; i < sizeof edge / sizeof edge[0]; i++)
        for (int k = -3; k <= 3; k++) {
            double v = edge[i];
            for (int j = 0; j < (k < 0 ? -k : k); j++)
                v = nextafter(v, k < 0 ? 0.0 : INFINITY);
            check_g(v);
            check_g(-v);
        }
    for (int e = -6; e <= 16; e++) {
        double p = pow(10.0, e);
        check_g(p);
        check_g(nextafter(p, 0.0));
        check_g(nextafter(p, INFINITY));
    }
    /* binary fractions whose decimal text ends in 5 at the 16th or 18th
     * digit: the exact ties of %1.15g and %1.17g */
    for (int i = 0; i < 200000; i++) {
        uint64_t m = (next() % 9007199254740991ULL) | 1;
        for (int sh = 1; sh <= 8; sh++)
            check_g(ldexp((double)m, -sh));
    }
    /* JSON number texts the reader must take exactly or not at all */
    static const char *const txt[] = {"0",
                                      "-0",
                                      "-0.0",
                                      "0.0955",
                                      "-0.2224",
                                      "1e-05",
                                      "1.5E+3",
                                      "123456789012345",
                                      "1234567890123456",
                                      "0.000000000000000000001",
                                      "1e22",
                                      "1e23",
                                      "01",
                                      "1.",
                                      ".5",
                                      "-",
                                      "1e",
                                      "4.9406564584124654e-324"};
    for (size_t i = 0; i < sizeof txt / sizeof txt[0]; i++) {
        double back;
        if (sl_numfmt_read_exact(txt[i], strlen(txt[i]), &back)) {
            double want = strtod(txt[i], NULL);
            if (memcmp(&back, &want, sizeof back) != 0 && g_failures++ < 10)
                print_error("read_exact(%s) = %a, strtod %a\n", txt[i], back, want);
        }
    }
    double r;
    assert_int_equal(sl_numfmt_read_exact("01", 2, &r), 0);
    assert_int_equal(sl_numfmt_read_exact("1.", 2, &r), 0);
    assert_int_equal(sl_numfmt_read_exact("1e23", 4, &r), 0);
    assert_int_equal(sl_numfmt_read_exact("-0.2224", 7, &r), 1);
    assert_true(r == -0.2224);
    assert_int_equal(sl_numfmt_read_exact("-0", 2, &r), 1);
    assert_true(r == 0 && signbit(r));
    assert_int_equal(g_failures, 0);
}

static void test_g_random(void **state) {
    (void)state;
    for (long i = 0; i < 300000; i++) {
        uint64_t b = next();
        double v;
        memcpy(&v, &b, sizeof v);
        check_g(v);
        check_g(copysign(pow(10.0, unit() * 21.0 - 6.0), unit() - 0.5)); /* the fast range */
        check_g((unit() - 0.5) * 4e3);
        check_g(round((unit() - 0.5) * 1e8) / 1e4); /* 4 decimals, as requests carry */
    }
    for (long i = 0; i < 300000; i++) { /* decimal texts: read_exact is strtod or declines */
        char t[48];
        int digits = 1 + (int)(next() % 17), scale = (int)(next() % 50) - 25;
        uint64_t m = next() % 100000000000000000ULL;
        int n = snprintf(t, sizeof t, "%s%.*llue%d", next() & 1 ? "-" : "", digits,
                         (unsigned long long)(m % (uint64_t)pow(10.0, digits)), scale);
        (void)n;
        char *p = t + (t[0] == '-');
        while (p[0] == '0' && p[1] >= '0' && p[1] <= '9')
            memmove(p, p + 1, strlen(p));
        double back;
        if (sl_numfmt_read_exact(t, strlen(t), &back)) {
            double want = strtod(t, NULL);
            if (memcmp(&back, &want, sizeof back) != 0 && g_failures++ < 10)
                print_error("read_exact(%s) = %a, strtod %a\n", t, back, want);
        }
    }
    assert_int_equal(g_failures, 0);
}

/* sl_numfmt_cjson: byte for byte cJSON 1.7's rule done with printf and
 * strtod ("%1.15g"; "%1.17g" where strtod of that is not within
 * DBL_EPSILON of v), what the evaluate answers were written with */
static long c_failures;

static void check_cjson(double v) {
    if (!isfinite(v))
        return;
    char got[SL_NUMFMT_BUF + 8], want[64];
    memset(got, 'x', sizeof got);
    size_t n = sl_numfmt_cjson(got, v);
    snprintf(want, sizeof want, "%1.15g", v);
    double back = strtod(want, NULL);
    double mx = fabs(back) > fabs(v) ? fabs(back) : fabs(v);
    if (!(fabs(back - v) <= mx * DBL_EPSILON))
        snprintf(want, sizeof want, "%1.17g", v);
    if ((n != strlen(got) || strcmp(got, want) != 0) && c_failures++ < 10)
        print_error("%a: sl_numfmt_cjson wrote %s, cJSON's rule gives %s\n", v, got, want);
}

static void test_cjson(void **state) {
    (void)state;
    static const double edge[] = {0.0,
                                  1e-5,
                                  1e-4,
                                  1e15,
                                  999999999999999.9,
                                  999999999999999.4,
                                  99999999999999.99,
                                  1.0,
                                  0.5,
                                  0.1,
                                  0.3,
                                  0.096,
                                  78.0,
                                  71.439,
                                  100000000000000.5,
                                  123456789012345.5,
                                  0.00825529628801709,
                                  233.15385027133644,
                                  9.999999999999999e-5,
                                  99999.999999999985,
                                  0.99999999999999994,
                                  9.9999999999999995e14,
                                  1e300,
                                  5e-324};
    for (size_t i = 0; i < sizeof edge / sizeof edge[0]; i++)
        for (int k = -40; k <= 40; k++) {
            double v = edge[i];
            for (int j = 0; j < (k < 0 ? -k : k); j++)
                v = nextafter(v, k < 0 ? 0.0 : INFINITY);
            check_cjson(v);
            check_cjson(-v);
        }
    for (int e = -7; e <= 16; e++) {
        double p = pow(10.0, e);
        for (int k = -20; k <= 20; k++) {
            double v = p;
            for (int j = 0; j < (k < 0 ? -k : k); j++)
                v = nextafter(v, k < 0 ? 0.0 : INFINITY);
            check_cjson(v);
        }
    }
    /* decimals of 15 and 16 digits (the two answers' border), their
     * neighbours, and exact binary ties at the 16th and 18th digit */
    for (long i = 0; i < 300000; i++) {
        int dig = 14 + (int)(next() % 4), x = (int)(next() % 21) - 5;
        double m = (double)(next() % (uint64_t)pow(10.0, dig));
        double v = x - dig + 1 < 0 ? m / pow(10.0, dig - 1 - x) : m * pow(10.0, x - dig + 1);
        check_cjson(v);
        check_cjson(nextafter(v, 0.0));
        check_cjson(nextafter(v, INFINITY));
        uint64_t mm = (next() % 9007199254740991ULL) | 1;
        check_cjson(ldexp((double)mm, -(int)(1 + next() % 60)));
    }
    for (long i = 0; i < 300000; i++) {
        uint64_t b = next();
        double v;
        memcpy(&v, &b, sizeof v);
        check_cjson(v);
        check_cjson(copysign(pow(10.0, unit() * 22.0 - 7.0), unit() - 0.5));
        check_cjson((unit() - 0.5) * 4e3);
        check_cjson(round((unit() - 0.5) * 1e8) / 1e4);
    }
    assert_int_equal(c_failures, 0);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_edges),   cmocka_unit_test(test_random),
        cmocka_unit_test(test_g_edges), cmocka_unit_test(test_g_random),
        cmocka_unit_test(test_cjson),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
