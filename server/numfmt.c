/* numfmt.c: doubles as JSON text with 12 significant digits (numfmt.h).
 * Written by hand because cJSON's printf + sscanf round trip dominated the
 * time of a strike listing: the decimal exponent comes from the binary one
 * (no log10) and the digits two at a time. tests/server/test_numfmt.c
 * compares it with snprintf("%.12g") over millions of doubles. Also the
 * evaluate answer's numbers (printf's %1.15g / %1.17g, cJSON's choice
 * between them) and the exact reading of short JSON numbers. */
#include "numfmt.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static size_t via_printf(char *buf, double v) {
    int n = snprintf(buf, SL_NUMFMT_BUF, "%.12g", v);
    return n > 0 ? (size_t)n : 0;
}

size_t sl_numfmt(char *buf, double v) {
    static const double p10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                 1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
    static const char pairs[] = "0001020304050607080910111213141516171819"
                                "2021222324252627282930313233343536373839"
                                "4041424344454647484950515253545556575859"
                                "6061626364656667686970717273747576777879"
                                "8081828384858687888990919293949596979899";
    double a = fabs(v);
    if (a == 0.0) {
        memcpy(buf, "0", 2);
        return 1;
    }
    if (!(a >= 1e-5 && a < 1e15))
        return via_printf(buf, v);
    uint64_t bits;
    memcpy(&bits, &a, sizeof bits);
    int e2 = (int)((bits >> 52) & 0x7ff) - 1023;  /* a in [2^e2, 2^(e2+1)), a normal */
    int e = (int)floor(e2 * 0.30102999566398120); /* floor(log10 a), or one less */
    int k = 11 - e;                               /* scale to 12 digits: k in -3..16 */
    double scaled = 0.0;
    for (int tries = 0; tries < 4; tries++) { /* settles in at most two */
        scaled = k >= 0 ? a * p10[k] : a / p10[-k];
        if (fabs(scaled - 999999999999.5) < 1e-3 || fabs(scaled - 99999999999.5) < 1e-3)
            return via_printf(buf, v); /* on a digit-count boundary: as below */
        if (scaled >= 999999999999.5)
            k--;
        else if (scaled < 99999999999.5)
            k++;
        else
            break;
    }
    /* scaled is a * 10^k rounded once (10^k is exact for k <= 22), so it is
     * within half an ulp of 2^40 (6e-5) of the exact product. Its rounding
     * to an integer is then the exact one unless the fraction is that close
     * to one half (about 1 double in 500): there printf decides from the
     * exact binary value. */
    double fl = floor(scaled), frac = scaled - fl;
    if (fabs(frac - 0.5) < 1e-3)
        return via_printf(buf, v);
    uint64_t m = (uint64_t)fl + (frac > 0.5);
    if (m >= 1000000000000ULL) { /* 999999999999.5x rounded up: 10^12 */
        m /= 10;
        k--;
    }
    e = 11 - k;
    char digits[12];
    for (int i = 10; i >= 0; i -= 2) {
        memcpy(digits + i, pairs + 2 * (m % 100), 2);
        m /= 100;
    }
    int nd = 12;
    while (nd > 1 && digits[nd - 1] == '0')
        nd--;
    char *o = buf;
    if (v < 0)
        *o++ = '-';
    if (e < 0) { /* 0.000ddd */
        *o++ = '0';
        *o++ = '.';
        for (int i = 0; i < -e - 1; i++)
            *o++ = '0';
        memcpy(o, digits, (size_t)nd);
        o += nd;
    } else if (e + 1 >= nd) { /* integral: ddd000 */
        memcpy(o, digits, (size_t)nd);
        o += nd;
        for (int i = nd; i < e + 1; i++)
            *o++ = '0';
    } else { /* ddd.ddd */
        memcpy(o, digits, (size_t)(e + 1));
        o += e + 1;
        *o++ = '.';
        memcpy(o, digits + e + 1, (size_t)(nd - e - 1));
        o += nd - e - 1;
    }
    *o = '\0';
    return (size_t)(o - buf);
}

/* ---- printf's %1.<p>g exactly, and strtod's fast case (evaljson.c) --------
 * For finite |v| in [1e-5, 1e15): v = m 2^-s with m < 2^53, so v 10^k for
 * k <= 22 is the integer m 10^k (< 2^127) shifted right by s: the digits
 * and the rest are exact, rounded to nearest, ties to even as glibc's
 * printf does in the default rounding mode. Outside that range, printf. */

__extension__ typedef unsigned __int128 u128;

static u128 pow10_u128(int k) { /* k <= 22 */
    static const uint64_t p[] = {1ULL,
                                 10ULL,
                                 100ULL,
                                 1000ULL,
                                 10000ULL,
                                 100000ULL,
                                 1000000ULL,
                                 10000000ULL,
                                 100000000ULL,
                                 1000000000ULL,
                                 10000000000ULL,
                                 100000000000ULL,
                                 1000000000000ULL,
                                 10000000000000ULL,
                                 100000000000000ULL,
                                 1000000000000000ULL,
                                 10000000000000000ULL,
                                 100000000000000000ULL,
                                 1000000000000000000ULL,
                                 10000000000000000000ULL};
    return k <= 19 ? (u128)p[k] : (u128)p[19] * p[k - 19];
}

/* printf's %1.<p>g text of the p-digit integer q (in [10^(p-1), 10^p))
 * times 10^(x-p+1), negative if neg */
static size_t put_g(char *buf, int neg, uint64_t q64, int x, int p) {
    static const char pairs[] = "0001020304050607080910111213141516171819"
                                "2021222324252627282930313233343536373839"
                                "4041424344454647484950515253545556575859"
                                "6061626364656667686970717273747576777879"
                                "8081828384858687888990919293949596979899";
    char d[20];
    int at = p - 1;
    for (; at >= 1; at -= 2) { /* two digits a division */
        memcpy(d + at - 1, pairs + 2 * (q64 % 100), 2);
        q64 /= 100;
    }
    if (at == 0)
        d[0] = (char)('0' + (int)q64);
    int nd = p; /* significant digits kept: trailing zeros go (no '#') */
    char *o = buf;
    if (neg)
        *o++ = '-';
    if (x < -4 || x >= p) { /* 1.2345e-05 */
        while (nd > 1 && d[nd - 1] == '0')
            nd--;
        *o++ = d[0];
        if (nd > 1) {
            *o++ = '.';
            memcpy(o, d + 1, (size_t)(nd - 1));
            o += nd - 1;
        }
        int ex = x < 0 ? -x : x;
        *o++ = 'e';
        *o++ = x < 0 ? '-' : '+';
        if (ex >= 100)
            *o++ = (char)('0' + ex / 100);
        *o++ = (char)('0' + ex / 10 % 10);
        *o++ = (char)('0' + ex % 10);
    } else if (x >= 0) { /* 233.153850271336 */
        while (nd > x + 1 && d[nd - 1] == '0')
            nd--;
        memcpy(o, d, (size_t)(x + 1));
        o += x + 1;
        if (nd > x + 1) {
            *o++ = '.';
            memcpy(o, d + x + 1, (size_t)(nd - x - 1));
            o += nd - x - 1;
        }
    } else { /* 0.00825529628801709 */
        while (nd > 1 && d[nd - 1] == '0')
            nd--;
        *o++ = '0';
        *o++ = '.';
        for (int i = 0; i < -x - 1; i++)
            *o++ = '0';
        memcpy(o, d, (size_t)nd);
        o += nd;
    }
    *o = '\0';
    return (size_t)(o - buf);
}

/* For finite a in [1e-5, 1e15): a = m 2^-s, and the p digits of a 10^k
 * truncated, q in [10^(p-1), 10^p), with the exact rest (num - q 2^s) and
 * the decimal exponent x of a (k = p - 1 - x). 0 if not found (printf). */
static int digits_of(double a, int p, uint64_t *m_out, int *s_out, u128 *q_out, u128 *rest_out,
                     int *x_out) {
    uint64_t bits;
    memcpy(&bits, &a, sizeof bits);
    int be = (int)((bits >> 52) & 0x7ff); /* normal in this range */
    uint64_t m = (bits & ((1ULL << 52) - 1)) | (1ULL << 52);
    int s = 1075 - be;                                     /* a = m 2^-s, s > 0 */
    int x = (int)floor((be - 1023) * 0.30102999566398120); /* floor(log10 a), or one less */
    u128 lo = pow10_u128(p - 1), hi = lo * 10;
    for (int tries = 0; tries < 3; tries++) {
        int k = p - 1 - x;
        if (k < 0 || k > 22)
            return 0;
        u128 num = (u128)m * pow10_u128(k);
        u128 q = num >> s;
        if (q < lo) {
            x--;
        } else if (q >= hi) {
            x++;
        } else {
            *m_out = m, *s_out = s, *q_out = q, *rest_out = num - (q << s), *x_out = x;
            return 1;
        }
    }
    return 0;
}

size_t sl_numfmt_g(char *buf, double v, int p) {
    double a = fabs(v);
    uint64_t m;
    int s, x;
    u128 q, rest;
    if (p < 1 || p > 17 || !(a >= 1e-5 && a < 1e15) || !digits_of(a, p, &m, &s, &q, &rest, &x)) {
        int n = snprintf(buf, SL_NUMFMT_BUF, "%1.*g", p, v);
        return n > 0 ? (size_t)n : 0;
    }
    u128 half = (u128)1 << (s - 1), hi = pow10_u128(p);
    if (rest > half || (rest == half && (q & 1)))
        q++;
    if (q == hi) {
        q = hi / 10;
        x++;
    }
    return put_g(buf, v < 0, (uint64_t)q, x, p); /* q < 10^17 */
}

/* cJSON 1.7's rule on the doubles it writes: %1.15g; if the double that
 * text reads back as is not within DBL_EPSILON (relative) of v, %1.17g */
static size_t cjson_by_printf(char *buf, double v) {
    size_t n = sl_numfmt_g(buf, v, 15); /* integers too: -0 stays "-0" */
    double back;
    if (!sl_numfmt_read_exact(buf, n, &back))
        back = strtod(buf, NULL);
    double mx = fabs(back) > fabs(v) ? fabs(back) : fabs(v);
    if (!(fabs(back - v) <= mx * DBL_EPSILON))
        n = sl_numfmt_g(buf, v, 17);
    return n;
}

size_t sl_numfmt_cjson(char *buf, double v) {
#if defined(FLT_EVAL_METHOD) && FLT_EVAL_METHOD != 0
    return cjson_by_printf(buf, v); /* the division below would not round once */
#else
    static const double p10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                 1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
    double a = fabs(v);
    uint64_t m;
    int s, x;
    u128 q17, rest;
    if (!(a >= 1e-5 && a < 1e15) || !digits_of(a, 17, &m, &s, &q17, &rest, &x))
        return cjson_by_printf(buf, v);
    /* 15 digits from the same product: a 10^(k-2) = (q17 + rest 2^-s) / 100,
     * so its integer part is q17 / 100 and its fraction compares with one
     * half as (q17 % 100) 2^s + rest with 50 2^s, exactly */
    uint64_t q15 = (uint64_t)(q17 / 100);
    u128 frac = ((u128)(uint64_t)(q17 % 100) << s) + rest, half15 = (u128)50 << s;
    int x15 = x;
    if (frac > half15 || (frac == half15 && (q15 & 1)))
        q15++;
    if (q15 == 1000000000000000ULL) {
        q15 = 100000000000000ULL;
        x15++;
    }
    /* the double that text reads back as: q15 10^(x15-14) rounded once
     * (q15 < 2^53 and the power of ten are exact), which is what strtod
     * (or sl_numfmt_read_exact) gives for the printed text of any form */
    int sc = x15 - 14; /* -19 .. 1 */
    double back = sc < 0 ? (double)q15 / p10[-sc] : (double)q15 * p10[sc];
    double mx = back > a ? back : a;
    if (fabs(back - a) <= mx * DBL_EPSILON)
        return put_g(buf, v < 0, q15, x15, 15);
    u128 half = (u128)1 << (s - 1), hi = pow10_u128(17);
    if (rest > half || (rest == half && (q17 & 1)))
        q17++;
    if (q17 == hi) {
        q17 = hi / 10;
        x++;
    }
    return put_g(buf, v < 0, (uint64_t)q17, x, 17);
#endif
}

size_t sl_numfmt_scan(const char *s, size_t n, double *out, int *exact) {
    static const double p10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                 1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
#if defined(FLT_EVAL_METHOD) && FLT_EVAL_METHOD != 0
    int ok = 0; /* extended precision: the one rounding is not a double's */
#else
    int ok = 1; /* so far at most 15 significant digits, the scale within 10^+-22 */
#endif
    size_t i = 0;
    int neg = 0;
    *exact = 0;
    if (i < n && s[i] == '-')
        neg = 1, i++;
    if (i >= n || s[i] < '0' || s[i] > '9')
        return 0; /* JSON: a digit first */
    uint64_t mant = 0;
    int digits = 0, scale = 0;
    if (s[i] == '0') {
        i++; /* no leading zeros: a digit after it ends the number here */
    } else {
        for (; i < n && s[i] >= '0' && s[i] <= '9'; i++)
            if (ok) {
                digits++;
                mant = mant * 10 + (uint64_t)(s[i] - '0');
                ok = digits <= 15;
            }
    }
    if (i < n && s[i] == '.') {
        i++;
        if (i >= n || s[i] < '0' || s[i] > '9')
            return 0;
        for (; i < n && s[i] >= '0' && s[i] <= '9'; i++)
            if (ok) {
                if (digits || s[i] != '0')
                    digits++;
                mant = mant * 10 + (uint64_t)(s[i] - '0');
                scale--;
                ok = digits <= 15 && scale >= -22;
            }
    }
    if (i < n && (s[i] == 'e' || s[i] == 'E')) {
        i++;
        int eneg = 0, ex = 0;
        if (i < n && (s[i] == '+' || s[i] == '-'))
            eneg = s[i++] == '-';
        if (i >= n || s[i] < '0' || s[i] > '9')
            return 0;
        for (; i < n && s[i] >= '0' && s[i] <= '9'; i++)
            if (ok) {
                ex = ex * 10 + (s[i] - '0');
                ok = ex <= 400;
            }
        scale += eneg ? -ex : ex;
    }
    if (ok && scale >= -22 && scale <= 22) {
        /* mant < 10^15 < 2^53 and 10^|scale| are exact: one correctly
         * rounded operation, so the double nearest the decimal value, as
         * strtod gives */
        double v = (double)mant;
        v = scale < 0 ? v / p10[-scale] : v * p10[scale];
        *out = neg ? -v : v;
        *exact = 1;
    }
    return i;
}

int sl_numfmt_read_exact(const char *s, size_t n, double *out) {
    int exact;
    double v;
    if (sl_numfmt_scan(s, n, &v, &exact) != n || !exact)
        return 0;
    *out = v;
    return 1;
}
