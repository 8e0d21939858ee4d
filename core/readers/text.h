/* text.h: internal helpers shared by the text readers (TRC, MOT/STO, CSV and
 * the force text export): a line iterator over a byte buffer that is not
 * NUL-terminated (LF, CRLF or CR line ends, last line without a newline),
 * a field splitter, and a bounded number parser (strtod on a copy of at most
 * SL_TEXT_TOKEN_MAX bytes: never reads past the buffer).
 *
 * Not a public header: only core/readers/ includes it.
 */
#ifndef STRIKELAB_READERS_TEXT_H
#define STRIKELAB_READERS_TEXT_H

#include <stddef.h>

#include "strikelab/error.h"

/* The longest numeric token accepted (a double printed with %.17g plus sign
 * and exponent needs about 25 bytes; leading spaces are trimmed first). */
#define SL_TEXT_TOKEN_MAX 64
/* Hard caps for hostile input: columns in one line, markers in a file. */
#define SL_TEXT_MAX_COLUMNS 65536
/* A reader may allocate at most this many doubles per input byte plus
 * SL_TEXT_VALUE_SLACK doubles (rows shorter than the header become NaN). */
#define SL_TEXT_VALUES_PER_BYTE 4
#define SL_TEXT_VALUE_SLACK ((size_t)1 << 16)

typedef struct sl_text {
    const char *data;
    size_t n;
    size_t pos;  /* offset of the next line */
    size_t line; /* 1-based number of the line last returned, 0 before */
} sl_text;

/* A field or line: a pointer into the buffer and a length (no NUL). */
typedef struct sl_span {
    const char *p;
    size_t n;
} sl_span;

/* Start at the first line (after a UTF-8 byte-order mark, if any). */
void sl_text_init(sl_text *t, const void *data, size_t n);
/* Next line without its line end; returns 0 at the end of the buffer. */
int sl_text_next_line(sl_text *t, sl_span *line);

/* Field splitter. delim is the separator byte; delim == ' ' splits on runs of
 * spaces and tabs (whitespace-separated files). Fields are returned trimmed
 * of spaces and tabs around them. Returns 0 when the line is exhausted. */
typedef struct sl_fields {
    sl_span line;
    size_t pos;
    char delim;
    int done;
} sl_fields;
void sl_fields_init(sl_fields *f, sl_span line, char delim);
int sl_fields_next(sl_fields *f, sl_span *field);
/* Number of fields in the line (stops counting at cap + 1). */
size_t sl_fields_count(sl_span line, char delim, size_t cap);

sl_span sl_span_trim(sl_span s);
int sl_span_eq(sl_span s, const char *lit);      /* exact */
int sl_span_ieq(sl_span s, const char *lit);     /* ASCII case-insensitive */
int sl_span_istarts(sl_span s, const char *lit); /* case-insensitive prefix */
int sl_span_blank(sl_span s);                    /* only spaces/tabs */
/* Copy into dst (size cap, always NUL-terminated, truncated). */
void sl_span_copy(char *dst, size_t cap, sl_span s);

/* Parse a whole field as a double. Returns 0 and the value; 1 for an empty
 * field (*out = NaN); -1 if it is not a number (trailing junk, too long).
 * "nan", "NaN", "-nan" parse to NaN; infinities are refused (-1). */
int sl_text_number(sl_span s, double *out);

/* Quote a field for an error message: at most 24 bytes, non-printable bytes
 * as '?'. */
void sl_span_quote(char *dst, size_t cap, sl_span s);

/* The file name for messages ("(input)" if NULL or empty). */
const char *sl_text_name(const char *name);

/* Pass 2 of a reader of rows: each line of t that is_row takes (NULL:
 * each line not blank) given to row with its 0-based index, t at that line
 * (for messages); stops at row's first error. *n: the rows given. */
typedef int (*sl_text_row_fn)(void *ctx, sl_span line, size_t r);
int sl_text_each_row(sl_text *t, int (*is_row)(void *ctx, sl_span line), sl_text_row_fn row,
                     void *ctx, size_t *n);

/* A row of points read as x, y, z triples into row[0..nval-1] with got
 * values given: the values not given are NaN, and a point with any
 * coordinate missing is missing as a whole (NaN, NaN, NaN). */
void sl_text_points_row(double *row, size_t got, size_t nval);

/* The error of value v (0-based: v / 3 the point, v % 3 its axis) of a
 * row of points, field s at line and column col: "Y of marker 'R.Heel':
 * 'abc' is not a number" (SL_EFORMAT). */
int sl_text_coord_fail(sl_error *err, const char *name, size_t line, size_t col, const char *marker,
                       size_t v, sl_span s);

/* The sampling rate of n >= 2 increasing times: one over the mean step,
 * every step within 50 % of it (else SL_EFORMAT: frames missing or two
 * trials joined), a whole number when within int_tol * rate of one, at most
 * 1e7 Hz. what names the time column in messages ("Time", "time"). */
int sl_text_uniform_rate(const double *time, size_t n, double int_tol, const char *what,
                         const char *name, double *rate, sl_error *err);

/* Fill err with "<name>: line L[, column C]: <message>" (line 0: no position;
 * col 0: no column) and field "line L[, column C]"; returns code. */
int sl_text_fail(sl_error *err, int code, const char *name, size_t line, size_t col,
                 const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 6, 7)))
#endif
    ;

#endif
