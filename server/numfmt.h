/* numfmt.h: doubles as JSON number text, the value of printf's "%.12g"
 * (12 significant digits) or cJSON's text, and JSON number text as
 * doubles, without printf's and strtod's cost where that can be exact. */
#ifndef SL_SERVER_NUMFMT_H
#define SL_SERVER_NUMFMT_H

#include <stddef.h>

/* Write finite v into buf (at least SL_NUMFMT_BUF bytes, NUL-terminated) as
 * a JSON number whose value is that of snprintf("%.12g", v): the same 12
 * significant digits, correctly rounded from the exact binary value (ties
 * as printf). The text may differ in notation (1234567890120 where %.12g
 * gives 1.23456789012e+12, 0.0000123 for 1.23e-05). Returns the length.
 * Not for NaN or infinities (the caller writes null). */
#define SL_NUMFMT_BUF 32
size_t sl_numfmt(char *buf, double v);

/* Write finite v into buf (at least SL_NUMFMT_BUF bytes) exactly as
 * snprintf(buf, n, "%1.*g", p, v) does (p 1..17), without printf where
 * |v| is in [1e-5, 1e15) (exact integer digits, ties to even). Returns the
 * length. */
size_t sl_numfmt_g(char *buf, double v, int p);

/* Write finite v into buf (at least SL_NUMFMT_BUF bytes) as cJSON 1.7
 * prints a double: snprintf's "%1.15g", or "%1.17g" where the double read
 * back from the 15 digits is not within DBL_EPSILON (relative) of v; byte
 * for byte that, with one exact product for both where |v| is in [1e-5,
 * 1e15) (elsewhere printf and strtod). Returns the length. */
size_t sl_numfmt_cjson(char *buf, double v);

/* The double nearest the JSON number text s[0..n) (all of it) where that
 * takes one exact operation: at most 15 significant digits and a decimal
 * scale within 10^+-22 (then it is what strtod gives). 1 and *out, or 0
 * when s is not such a number (the caller uses strtod). */
int sl_numfmt_read_exact(const char *s, size_t n, double *out);

/* The JSON number at the start of s[0..n): its length (0: none there; it
 * ends where the grammar does, so "01" is "0" followed by more), and where
 * sl_numfmt_read_exact would take it, *exact = 1 and *out its double
 * (else *exact = 0: the caller reads the text with strtod). One pass. */
size_t sl_numfmt_scan(const char *s, size_t n, double *out, int *exact);

#endif
