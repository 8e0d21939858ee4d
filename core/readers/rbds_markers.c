/* rbds_markers.c: the marker text files of the Fukuchi et al. 2017 running
 * dataset (RBDS, figshare / regifukuchi/BMC-RIC-running-biomechanics), e.g.
 * RBDS001runT25markers.txt and RBDS001static.txt -> sl_trial.
 *
 * Layout (tab separated; runs of spaces accepted too):
 *   line 1   Time  <label>X  <label>Y  <label>Z  <label2>X ...
 *   then one row per frame: the time in s, then x y z per marker in mm.
 * A marker is three consecutive columns whose names are one label followed
 * by X, Y and Z (case-insensitive). Empty fields and "nan" become NaN; a
 * point with any coordinate missing is missing. Blank lines are skipped.
 *
 * The rate is not stated: it is the number of frame steps over the time
 * span, (N - 1) / (t_last - t_first). The dataset prints the time with three
 * decimals (0, 0.007, 0.013 ... at 150 Hz), so single steps are uneven by up
 * to 1 ms; each step must lie within half a mean step of the mean, and the
 * rate is rounded to a whole Hz when it is within 0.1 % of one (the rounding
 * of the two end times moves it by less than that once the trial spans
 * 1 s: 0.5 ms / 1 s = 0.05 %).
 *
 * Units: mm (the dataset's), converted to m. The RBDS lab is Y-up (the
 * treadmill plate's corners have y = 0 in the dataset's C3D files, and its
 * forces text has Fy vertical), so vertical_axis = 1.
 */
#include "strikelab/readers.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "budget.h"
#include "text.h"

#define RBDS_MAX_MARKERS 65535

/* "R.HeelX" -> stem "R.Heel" and axis 0; -1 if the name does not end in
 * X/Y/Z or has nothing before it. */
static int split_axis(sl_span s, sl_span *stem) {
    if (s.n < 2)
        return -1;
    char c = s.p[s.n - 1];
    int a = (c == 'X' || c == 'x')   ? 0
            : (c == 'Y' || c == 'y') ? 1
            : (c == 'Z' || c == 'z') ? 2
                                     : -1;
    if (a < 0)
        return -1;
    *stem = (sl_span){s.p, s.n - 1};
    return a;
}

static int span_eq_span_ci(sl_span a, sl_span b) {
    if (a.n != b.n)
        return 0;
    for (size_t i = 0; i < a.n; i++) {
        char x = a.p[i], y = b.p[i];
        if (x >= 'A' && x <= 'Z')
            x = (char)(x - 'A' + 'a');
        if (y >= 'A' && y <= 'Z')
            y = (char)(y - 'A' + 'a');
        if (x != y)
            return 0;
    }
    return 1;
}

/* Check the header line; count the markers and (if labels) copy their
 * names. With err NULL it only answers "is this an RBDS marker header". */
static int parse_header(sl_span line, char delim, char (*labels)[SL_LABEL_LEN], int *npoints,
                        const char *name, sl_error *err) {
    sl_fields f;
    sl_span s, stem = {"", 0};
    size_t j = 0;
    int trailing = 0;
    sl_fields_init(&f, line, delim);
    while (sl_fields_next(&f, &s)) {
        if (j == 0) {
            if (!sl_span_ieq(s, "Time"))
                return sl_text_fail(err, SL_EFORMAT, name, 1, 1,
                                    "not an RBDS marker file: the first column must be 'Time'");
            j++;
            continue;
        }
        if (s.n == 0) { /* trailing delimiters end the header; an empty name inside it not */
            trailing = 1;
            continue;
        }
        if (trailing)
            return sl_text_fail(err, SL_EFORMAT, name, 1, j + 1, "an empty column name");
        size_t k = (j - 1) % 3;
        sl_span st;
        int a = split_axis(s, &st);
        char q[32];
        sl_span_quote(q, sizeof q, s);
        if (a != (int)k)
            return sl_text_fail(err, SL_EFORMAT, name, 1, j + 1,
                                "column '%s' should be a marker's %c coordinate "
                                "(<label>X, <label>Y, <label>Z)",
                                q, "XYZ"[k]);
        if (k == 0)
            stem = st;
        else if (!span_eq_span_ci(st, stem))
            return sl_text_fail(err, SL_EFORMAT, name, 1, j + 1,
                                "column '%s' does not continue the marker of the column before it",
                                q);
        size_t m = (j - 1) / 3;
        if (m >= RBDS_MAX_MARKERS)
            return sl_text_fail(err, SL_ERANGE, name, 1, j + 1, "more than %d markers",
                                RBDS_MAX_MARKERS);
        if (labels && k == 0)
            sl_span_copy(labels[m], SL_LABEL_LEN, st);
        j++;
    }
    if (j < 2)
        return sl_text_fail(err, SL_ENODATA, name, 1, 0, "no marker columns after 'Time'");
    if ((j - 1) % 3 != 0)
        return sl_text_fail(err, SL_EFORMAT, name, 1, j, "the last marker lacks its %c column",
                            "XYZ"[(j - 1) % 3]);
    *npoints = (int)((j - 1) / 3);
    return SL_OK;
}

static sl_span header_line(const uint8_t *data, size_t n, sl_text *after) {
    sl_text tx;
    sl_span l = {"", 0};
    sl_text_init(&tx, data, n);
    while (sl_text_next_line(&tx, &l))
        if (!sl_span_blank(l))
            break;
    if (after)
        *after = tx;
    return l;
}

static char delim_of(sl_span l) {
    return memchr(l.p, '\t', l.n) ? '\t' : ' ';
}

int sl_rbds_markers_sniff(const uint8_t *data, size_t n) {
    if (!data || n == 0)
        return 0;
    sl_span l = header_line(data, n, NULL);
    int np = 0;
    return parse_header(l, delim_of(l), NULL, &np, NULL, NULL) == SL_OK && np > 0;
}

int sl_rbds_markers_read(sl_trial *t, const uint8_t *data, size_t n, const char *name,
                         sl_error *err) {
    return sl_rbds_markers_read_lim(t, data, n, name, NULL, err);
}

/* One reading: what each step below leaves for the next. */
typedef struct rbds_read {
    const char *name;
    sl_error *err;
    size_t n; /* the file's bytes */
    sl_text tx;
    sl_span head; /* the header line */
    char delim;
    int npoints;
    sl_text data_start; /* the text after the header */
    size_t nrows, nval_pt;
    double *time; /* nrows */
    double rate;
    sl_trial tmp;
} rbds_read;

/* pass 1: count the rows, check them against the file's size and the
 * budget (before anything is allocated); allocate, and the labels */
static int count_rows(rbds_read *c, const sl_read_limits *lim) {
    c->data_start = c->tx;
    size_t nrows = 0;
    sl_span line;
    while (sl_text_next_line(&c->tx, &line))
        if (!sl_span_blank(line))
            nrows++;
    if (nrows < 2)
        return sl_text_fail(c->err, SL_ENODATA, c->name, c->tx.line, 0,
                            "%zu data rows: at least 2 are needed to know the rate", nrows);
    c->nrows = nrows;
    c->nval_pt = (size_t)c->npoints * 3;
    if (nrows > (SL_TEXT_VALUES_PER_BYTE * c->n + SL_TEXT_VALUE_SLACK) / (c->nval_pt + 1))
        return sl_text_fail(c->err, SL_ERANGE, c->name, 0, 0,
                            "%zu rows of %d markers is far more data than the file holds "
                            "(rows much shorter than the header)",
                            nrows, c->npoints);
    sl_read_size sz = {0};
    sz.frames = nrows;
    sz.points = (size_t)c->npoints;
    sz.scratch_bytes = sl_read_mul(nrows, sizeof(double));
    int rc = sl_read_budget_check(lim, &sz, sl_text_name(c->name), c->err);
    if (rc != SL_OK)
        return rc;
    sl_trial *tmp = &c->tmp;
    tmp->labels = calloc((size_t)c->npoints, sizeof *tmp->labels);
    tmp->xyz = malloc(nrows * c->nval_pt * sizeof *tmp->xyz);
    c->time = malloc(nrows * sizeof *c->time);
    if (!tmp->labels || !tmp->xyz || !c->time)
        return sl_text_fail(c->err, SL_ENOMEM, c->name, 0, 0, "out of memory for %zu frames",
                            nrows);
    tmp->npoints = c->npoints;
    int dummy = 0;
    parse_header(c->head, c->delim, tmp->labels, &dummy, c->name, NULL);
    return SL_OK;
}

/* one row: Time, then x y z per marker in mm (into metres); NaN past the
 * row's end, a point with one NaN coordinate is NaN */
static int read_row(rbds_read *c, sl_span line, double *row, double *time) {
    sl_fields f;
    sl_span s;
    size_t j = 0, nval_pt = c->nval_pt;
    sl_fields_init(&f, line, c->delim);
    while (sl_fields_next(&f, &s)) {
        if (j >= 1 + nval_pt) {
            if (s.n == 0)
                continue;
            return sl_text_fail(c->err, SL_EFORMAT, c->name, c->tx.line, j + 1,
                                "more values than the header's %zu columns", 1 + nval_pt);
        }
        double v = NAN;
        int k = sl_text_number(s, &v);
        if (k < 0 || (j == 0 && k != 0)) {
            if (j > 0)
                return sl_text_coord_fail(c->err, c->name, c->tx.line, j + 1,
                                          c->tmp.labels[(j - 1) / 3], j - 1, s);
            char q[32];
            sl_span_quote(q, sizeof q, s);
            return sl_text_fail(c->err, SL_EFORMAT, c->name, c->tx.line, 1,
                                "Time '%s' is not a number", q);
        }
        if (j == 0) {
            if (isnan(v))
                return sl_text_fail(c->err, SL_EFORMAT, c->name, c->tx.line, 1,
                                    "Time is not a number");
            *time = v;
        } else {
            row[j - 1] = v * 1e-3;
        }
        j++;
    }
    sl_text_points_row(row, j < 1 ? 0 : j - 1, nval_pt);
    return SL_OK;
}

/* row r of pass 2; Time must increase */
static int time_row(void *ctx, sl_span line, size_t r) {
    rbds_read *c = ctx;
    double *time = c->time;
    int rc = read_row(c, line, c->tmp.xyz + r * c->nval_pt, &time[r]);
    if (rc == SL_OK && r > 0 && !(time[r] > time[r - 1]))
        rc = sl_text_fail(c->err, SL_EFORMAT, c->name, c->tx.line, 1,
                          "Time does not increase (%g after %g)", time[r], time[r - 1]);
    return rc;
}

/* pass 2: every row not blank */
static int read_rows(rbds_read *c) {
    c->tx = c->data_start;
    size_t r = 0;
    int rc = sl_text_each_row(&c->tx, NULL, time_row, c, &r);
    if (rc != SL_OK)
        return rc;
    if (r != c->nrows) /* both passes see the same lines */
        return sl_text_fail(c->err, SL_EFORMAT, c->name, 0, 0, "internal: %zu rows, then %zu",
                            c->nrows, r);
    return SL_OK;
}

/* the rate from a uniform Time step (within 50 %), an integer when within
 * 1e-3 of one */
static int sampling_rate(rbds_read *c) {
    return sl_text_uniform_rate(c->time, c->nrows, 1e-3, "Time", c->name, &c->rate, c->err);
}

int sl_rbds_markers_read_lim(sl_trial *t, const uint8_t *data, size_t n, const char *name,
                             const sl_read_limits *lim, sl_error *err) {
    rbds_read c;
    memset(&c, 0, sizeof c);
    c.name = name;
    c.err = err;
    c.n = n;
    sl_trial_init(&c.tmp);
    sl_trial_free(t);
    int rc;
    if (!data || n == 0) {
        rc = sl_text_fail(err, SL_ENODATA, name, 0, 0, "empty file");
    } else {
        c.head = header_line(data, n, &c.tx);
        c.delim = delim_of(c.head);
        if ((rc = parse_header(c.head, c.delim, NULL, &c.npoints, name, err)) == SL_OK &&
            (rc = count_rows(&c, lim)) == SL_OK && (rc = read_rows(&c)) == SL_OK)
            rc = sampling_rate(&c);
    }
    free(c.time);
    if (rc != SL_OK) {
        sl_trial_free(&c.tmp);
        sl_trial_free(t);
        return rc;
    }
    c.tmp.nframes = c.nrows;
    c.tmp.point_rate = c.rate;
    c.tmp.vertical_axis = 1;
    c.tmp.first_frame = 1;
    snprintf(c.tmp.format, sizeof c.tmp.format, "txt");
    snprintf(c.tmp.source, sizeof c.tmp.source, "%s", sl_text_name(name));
    *t = c.tmp;
    return SL_OK;
}
