/* text.c: line iterator, field splitter and bounded number parser shared by
 * the text readers (see text.h). Nothing here allocates. */
#include "text.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void sl_text_init(sl_text *t, const void *data, size_t n) {
    t->data = (const char *)data;
    t->n = data ? n : 0;
    t->pos = 0;
    t->line = 0;
    /* a UTF-8 byte-order mark (Windows exports) is not part of line 1 */
    if (t->n >= 3 && (unsigned char)t->data[0] == 0xEF && (unsigned char)t->data[1] == 0xBB &&
        (unsigned char)t->data[2] == 0xBF)
        t->pos = 3;
}

int sl_text_next_line(sl_text *t, sl_span *line) {
    if (t->pos >= t->n)
        return 0;
    const char *start = t->data + t->pos;
    size_t rest = t->n - t->pos;
    size_t len = 0;
    while (len < rest && start[len] != '\n' && start[len] != '\r')
        len++;
    size_t adv = len;
    if (adv < rest) {
        if (start[adv] == '\r' && adv + 1 < rest && start[adv + 1] == '\n')
            adv += 2;
        else
            adv += 1;
    }
    t->pos += adv;
    t->line++;
    line->p = start;
    line->n = len;
    return 1;
}

static int is_space(char c) {
    return c == ' ' || c == '\t';
}

sl_span sl_span_trim(sl_span s) {
    while (s.n > 0 && is_space(s.p[0])) {
        s.p++;
        s.n--;
    }
    while (s.n > 0 && is_space(s.p[s.n - 1]))
        s.n--;
    return s;
}

void sl_fields_init(sl_fields *f, sl_span line, char delim) {
    f->line = line;
    f->pos = 0;
    f->delim = delim;
    f->done = 0;
    if (delim == ' ') {
        /* whitespace mode: leading blanks are not an empty first field */
        while (f->pos < line.n && is_space(line.p[f->pos]))
            f->pos++;
        if (f->pos >= line.n)
            f->done = 1;
    }
}

int sl_fields_next(sl_fields *f, sl_span *field) {
    if (f->done)
        return 0;
    const char *p = f->line.p;
    size_t n = f->line.n, i = f->pos;
    if (f->delim == ' ') {
        size_t s = i;
        while (i < n && !is_space(p[i]))
            i++;
        field->p = p + s;
        field->n = i - s;
        while (i < n && is_space(p[i]))
            i++;
        if (i >= n)
            f->done = 1;
        f->pos = i;
        return 1;
    }
    size_t s = i;
    const char *hit = s < n ? memchr(p + s, f->delim, n - s) : NULL;
    if (hit) {
        i = (size_t)(hit - p);
        f->pos = i + 1;
    } else {
        i = n;
        f->done = 1;
    }
    sl_span raw = {p + s, i - s};
    *field = sl_span_trim(raw);
    return 1;
}

size_t sl_fields_count(sl_span line, char delim, size_t cap) {
    if (delim != ' ') {
        size_t c = 1;
        const char *p = line.p, *end = line.p + line.n;
        while (p < end && c <= cap) {
            const char *hit = memchr(p, delim, (size_t)(end - p));
            if (!hit)
                break;
            c++;
            p = hit + 1;
        }
        return c;
    }
    sl_fields f;
    sl_span s;
    size_t c = 0;
    sl_fields_init(&f, line, delim);
    while (c <= cap && sl_fields_next(&f, &s))
        c++;
    return c;
}

int sl_span_eq(sl_span s, const char *lit) {
    size_t l = strlen(lit);
    return s.n == l && memcmp(s.p, lit, l) == 0;
}

static char lower(char c) {
    return (c >= 'A' && c <= 'Z') ? (char)(c - 'A' + 'a') : c;
}

int sl_span_ieq(sl_span s, const char *lit) {
    size_t l = strlen(lit);
    if (s.n != l)
        return 0;
    for (size_t i = 0; i < l; i++)
        if (lower(s.p[i]) != lower(lit[i]))
            return 0;
    return 1;
}

int sl_span_istarts(sl_span s, const char *lit) {
    size_t l = strlen(lit);
    if (s.n < l)
        return 0;
    sl_span h = {s.p, l};
    return sl_span_ieq(h, lit);
}

int sl_span_blank(sl_span s) {
    return sl_span_trim(s).n == 0;
}

void sl_span_copy(char *dst, size_t cap, sl_span s) {
    if (cap == 0)
        return;
    size_t l = s.n < cap - 1 ? s.n : cap - 1;
    if (l)
        memcpy(dst, s.p, l);
    dst[l] = '\0';
}

/* Clinger's fast path: a plain decimal whose digits fit an integer m < 2^53
 * and whose power of ten |e| <= 22 is m * 10^e or m / 10^-e with both
 * operands exact, so one IEEE operation gives the correctly rounded value,
 * bit-identical to strtod. Returns 0 when the token needs strtod. */
static int fast_decimal(const char *p, size_t n, double *out) {
    static const double p10[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                   1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                   1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
    size_t i = 0;
    int neg = 0, ndig = 0, any = 0;
    long e10 = 0;
    unsigned long long m = 0;
    if (i < n && (p[i] == '+' || p[i] == '-'))
        neg = p[i++] == '-';
    for (; i < n && p[i] >= '0' && p[i] <= '9'; i++) {
        any = 1;
        if (m || p[i] != '0')
            ndig++;
        if (ndig > 19)
            return 0;
        m = m * 10 + (unsigned)(p[i] - '0');
    }
    if (i < n && p[i] == '.') {
        for (i++; i < n && p[i] >= '0' && p[i] <= '9'; i++) {
            any = 1;
            if (m || p[i] != '0')
                ndig++;
            if (ndig > 19)
                return 0;
            m = m * 10 + (unsigned)(p[i] - '0');
            e10--;
        }
    }
    if (!any)
        return 0;
    if (i < n && (p[i] == 'e' || p[i] == 'E')) {
        i++;
        int eneg = 0;
        long ev = 0;
        if (i < n && (p[i] == '+' || p[i] == '-'))
            eneg = p[i++] == '-';
        size_t start = i;
        for (; i < n && p[i] >= '0' && p[i] <= '9'; i++) {
            if (i - start >= 4)
                return 0;
            ev = ev * 10 + (p[i] - '0');
        }
        if (i == start)
            return 0;
        e10 += eneg ? -ev : ev;
    }
    if (i != n || m > (1ULL << 53) || e10 < -22 || e10 > 22)
        return 0;
    double v = (double)m;
    v = e10 < 0 ? v / p10[-e10] : v * p10[e10];
    *out = neg ? -v : v;
    return 1;
}

int sl_text_number(sl_span s, double *out) {
    s = sl_span_trim(s);
    if (s.n == 0) {
        *out = NAN;
        return 1;
    }
    if (s.n >= SL_TEXT_TOKEN_MAX) {
        *out = NAN;
        return -1;
    }
    if (fast_decimal(s.p, s.n, out))
        return 0;
    char buf[SL_TEXT_TOKEN_MAX];
    memcpy(buf, s.p, s.n);
    buf[s.n] = '\0';
    /* strtod would accept hex floats and "infinity"; keep to decimal numbers
     * and nan: the first byte must be a sign, digit, '.', or n/N. */
    char c0 = buf[0] == '+' || buf[0] == '-' ? buf[1] : buf[0];
    if (!((c0 >= '0' && c0 <= '9') || c0 == '.' || c0 == 'n' || c0 == 'N')) {
        *out = NAN;
        return -1;
    }
    if (c0 == '0' && (buf[buf[0] == '0' ? 1 : 2] == 'x' || buf[buf[0] == '0' ? 1 : 2] == 'X')) {
        *out = NAN;
        return -1;
    }
    char *end = NULL;
    double v = strtod(buf, &end);
    if (end != buf + s.n || isinf(v)) {
        *out = NAN;
        return -1;
    }
    *out = isnan(v) ? NAN : v;
    return 0;
}

void sl_span_quote(char *dst, size_t cap, sl_span s) {
    if (cap == 0)
        return;
    size_t max = cap - 1 < 24 ? cap - 1 : 24;
    size_t l = s.n < max ? s.n : max;
    for (size_t i = 0; i < l; i++) {
        unsigned char c = (unsigned char)s.p[i];
        dst[i] = (c >= 32 && c < 127) ? (char)c : '?';
    }
    if (s.n > max && l >= 3) {
        dst[l - 1] = dst[l - 2] = dst[l - 3] = '.';
    }
    dst[l] = '\0';
}

const char *sl_text_name(const char *name) {
    return name && name[0] ? name : "(input)";
}

int sl_text_each_row(sl_text *t, int (*is_row)(void *ctx, sl_span line), sl_text_row_fn row,
                     void *ctx, size_t *n) {
    sl_span line;
    *n = 0;
    while (sl_text_next_line(t, &line)) {
        if (is_row ? !is_row(ctx, line) : sl_span_blank(line))
            continue;
        int rc = row(ctx, line, *n);
        if (rc != SL_OK)
            return rc;
        ++*n;
    }
    return SL_OK;
}

void sl_text_points_row(double *row, size_t got, size_t nval) {
    for (size_t q = got; q < nval; q++)
        row[q] = NAN;
    for (size_t q = 0; q + 2 < nval; q += 3) /* a point is valid or not */
        if (isnan(row[q]) || isnan(row[q + 1]) || isnan(row[q + 2]))
            row[q] = row[q + 1] = row[q + 2] = NAN;
}

int sl_text_coord_fail(sl_error *err, const char *name, size_t line, size_t col, const char *marker,
                       size_t v, sl_span s) {
    char q[32];
    sl_span_quote(q, sizeof q, s);
    return sl_text_fail(err, SL_EFORMAT, name, line, col, "%c of marker '%s': '%s' is not a number",
                        "XYZ"[v % 3], marker, q);
}

int sl_text_uniform_rate(const double *time, size_t n, double int_tol, const char *what,
                         const char *name, double *rate, sl_error *err) {
    double step = (time[n - 1] - time[0]) / (double)(n - 1);
    for (size_t i = 1; i < n; i++) {
        double d = time[i] - time[i - 1];
        if (d < 0.5 * step || d > 1.5 * step)
            return sl_text_fail(err, SL_EFORMAT, name, 0, 0,
                                "non-uniform %s at data row %zu (a step of %g s where the mean "
                                "is %g s): frames are missing or the file joins two trials",
                                what, i + 1, d, step);
    }
    double r = 1.0 / step;
    if (!isfinite(r) || !(r > 0) || r > 1e7)
        return sl_text_fail(err, SL_EFORMAT, name, 0, 0,
                            "the %s column gives no usable rate (a mean step of %g s)", what, step);
    *rate = fabs(r - round(r)) <= int_tol * r ? round(r) : r;
    return SL_OK;
}

int sl_text_fail(sl_error *err, int code, const char *name, size_t line, size_t col,
                 const char *fmt, ...) {
    if (!err)
        return code;
    char pos[SL_ERROR_FIELD_LEN] = "";
    if (line && col)
        snprintf(pos, sizeof pos, "line %zu, column %zu", line, col);
    else if (line)
        snprintf(pos, sizeof pos, "line %zu", line);
    char msg[SL_ERROR_MESSAGE_LEN];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (pos[0])
        return sl_error_set(err, code, pos, "%.80s: %s: %s", sl_text_name(name), pos, msg);
    return sl_error_set(err, code, "", "%.80s: %s", sl_text_name(name), msg);
}
