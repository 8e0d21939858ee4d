/* numfmt.c: doubles as JSON text with 12 significant digits (numfmt.h).
 * Written by hand because cJSON's printf + sscanf round trip dominated the
 * time of a strike listing: the decimal exponent comes from the binary one
 * (no log10) and the digits two at a time. tests/server/test_numfmt.c
 * compares it with snprintf("%.12g") over millions of doubles. */
#include "numfmt.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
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

size_t sl_numfmt_g(char *buf, double v, int p) {
    double a = fabs(v);
    if (p < 1 || p > 17 || !(a >= 1e-5 && a < 1e15)) {
        int n = snprintf(buf, SL_NUMFMT_BUF, "%1.*g", p, v);
        return n > 0 ? (size_t)n : 0;
    }
    int e2;
    double f = frexp(a, &e2); /* a = f 2^e2, f in [0.5, 1) */
    uint64_t m = (uint64_t)ldexp(f, 53);
    int s = 53 - e2;              /* a = m 2^-s, s > 0 in this range */
    int x = (int)floor(log10(a)); /* the decimal exponent, corrected below */
    u128 q = 0, rest = 0, lo = pow10_u128(p - 1), hi = lo * 10;
    for (int tries = 0; tries < 3; tries++) {
        int k = p - 1 - x;
        if (k < 0 || k > 22)
            break;
        u128 num = (u128)m * pow10_u128(k);
        q = num >> s;
        rest = num - (q << s);
        if (q < lo)
            x--;
        else if (q >= hi)
            x++;
        else
            goto digits;
    }
    {
        int n = snprintf(buf, SL_NUMFMT_BUF, "%1.*g", p, v);
        return n > 0 ? (size_t)n : 0;
    }
digits:;
    u128 half = (u128)1 << (s - 1);
    if (rest > half || (rest == half && (q & 1)))
        q++;
    if (q == hi) {
        q = lo;
        x++;
    }
    char d[20];
    uint64_t q64 = (uint64_t)q; /* < 10^17 */
    for (int i = p - 1; i >= 0; i--) {
        d[i] = (char)('0' + (int)(q64 % 10));
        q64 /= 10;
    }
    int nd = p; /* significant digits kept: trailing zeros go (no '#') */
    char *o = buf;
    if (v < 0)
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

int sl_numfmt_read_exact(const char *s, size_t n, double *out) {
#if defined(FLT_EVAL_METHOD) && FLT_EVAL_METHOD != 0
    (void)s, (void)n, (void)out;
    return 0; /* extended precision: the one rounding is not a double's */
#else
    static const double p10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                 1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
    size_t i = 0;
    int neg = 0;
    if (i < n && s[i] == '-')
        neg = 1, i++;
    if (i >= n || s[i] < '0' || s[i] > '9' ||
        (s[i] == '0' && i + 1 < n && s[i + 1] >= '0' && s[i + 1] <= '9'))
        return 0; /* JSON: no leading zeros, a digit first */
    uint64_t mant = 0;
    int digits = 0, scale = 0;
    for (; i < n && s[i] >= '0' && s[i] <= '9'; i++) {
        if (digits || s[i] != '0')
            digits++;
        mant = mant * 10 + (uint64_t)(s[i] - '0');
        if (digits > 15)
            return 0;
    }
    if (i < n && s[i] == '.') {
        i++;
        if (i >= n || s[i] < '0' || s[i] > '9')
            return 0;
        for (; i < n && s[i] >= '0' && s[i] <= '9'; i++) {
            if (digits || s[i] != '0')
                digits++;
            mant = mant * 10 + (uint64_t)(s[i] - '0');
            scale--;
            if (digits > 15 || scale < -22)
                return 0;
        }
    }
    if (i < n && (s[i] == 'e' || s[i] == 'E')) {
        i++;
        int eneg = 0, ex = 0;
        if (i < n && (s[i] == '+' || s[i] == '-'))
            eneg = s[i++] == '-';
        if (i >= n || s[i] < '0' || s[i] > '9')
            return 0;
        for (; i < n && s[i] >= '0' && s[i] <= '9'; i++) {
            ex = ex * 10 + (s[i] - '0');
            if (ex > 400)
                return 0;
        }
        scale += eneg ? -ex : ex;
    }
    if (i != n || scale < -22 || scale > 22)
        return 0;
    /* mant < 10^15 < 2^53 and 10^|scale| are exact: one correctly rounded
     * operation, so the double nearest the decimal value, as strtod gives */
    double v = (double)mant;
    v = scale < 0 ? v / p10[-scale] : v * p10[scale];
    *out = neg ? -v : v;
    return 1;
#endif
}
