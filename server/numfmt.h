/* numfmt.h: doubles as JSON number text, the value of printf's "%.12g"
 * (12 significant digits) without printf's cost. */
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

#endif
