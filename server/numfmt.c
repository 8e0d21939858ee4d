/* numfmt.c: doubles as JSON text with 12 significant digits (numfmt.h).
 * Written by hand because cJSON's printf + sscanf round trip dominated the
 * time of a strike listing: the decimal exponent comes from the binary one
 * (no log10) and the digits two at a time. tests/server/test_numfmt.c
 * compares it with snprintf("%.12g") over millions of doubles. */
#include "numfmt.h"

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
