/* trc.c: OpenSim / Motion Analysis .trc marker files -> sl_trial.
 *
 * Layout (tab separated; comma-separated files are accepted too):
 *   1 PathFileType  4  (X/Y/Z)  <path>
 *   2 DataRate CameraRate NumFrames NumMarkers Units OrigDataRate ...
 *   3 <the values of line 2>
 *   4 Frame#  Time  <name1>  ""  ""  <name2> ...   (one name every 3 columns)
 *   5 ""  ""  X1 Y1 Z1 X2 ...                        (optional)
 *   then one row per frame: frame number, time, x y z per marker; empty
 *   fields (gaps) and "nan" become NaN; blank lines are skipped.
 * The markers are the names of line 4 (NumMarkers is only a hint: Gait.trc
 * says 66 for 33 names); values past the named markers are ignored; rows
 * shorter than the header leave NaN. NumFrames is a hint too: the frames are
 * the rows present. Units mm, cm or m become metres. OpenSim is Y-up, so
 * vertical_axis = 1.
 */
#include "strikelab/readers.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "budget.h"
#include "text.h"

#define TRC_MAX_MARKERS 65535

typedef struct header {
    double rate;
    double scale;
    int have_rate, have_units;
} header;

static int parse_header(header *h, sl_text *tx, char delim, const char *name, sl_error *err) {
    sl_span keys, vals;
    if (!sl_text_next_line(tx, &keys))
        return sl_text_fail(err, SL_EFORMAT, name, tx->line + 1, 0,
                            "file ends before the DataRate/Units header line");
    size_t key_line = tx->line;
    if (!sl_text_next_line(tx, &vals))
        return sl_text_fail(err, SL_EFORMAT, name, tx->line + 1, 0,
                            "file ends before the line of header values");
    sl_fields fk, fv;
    sl_fields_init(&fk, keys, delim);
    sl_fields_init(&fv, vals, delim);
    sl_span k, v;
    size_t col = 0;
    int has_v = 1;
    while (sl_fields_next(&fk, &k)) {
        col++;
        if (col > SL_TEXT_MAX_COLUMNS)
            return sl_text_fail(err, SL_ERANGE, name, key_line, col, "too many header columns");
        if (has_v)
            has_v = sl_fields_next(&fv, &v);
        if (!has_v)
            v = (sl_span){"", 0};
        if (sl_span_ieq(k, "DataRate")) {
            double r;
            if (sl_text_number(v, &r) != 0 || !(r > 0) || r > 1e7)
                return sl_text_fail(err, SL_EFORMAT, name, tx->line, col,
                                    "DataRate must be a positive number of Hz");
            h->rate = r;
            h->have_rate = 1;
        } else if (sl_span_ieq(k, "Units")) {
            if (sl_span_ieq(v, "mm"))
                h->scale = 1e-3;
            else if (sl_span_ieq(v, "cm"))
                h->scale = 1e-2;
            else if (sl_span_ieq(v, "m"))
                h->scale = 1.0;
            else {
                char q[32];
                sl_span_quote(q, sizeof q, v);
                return sl_text_fail(err, SL_EFORMAT, name, tx->line, col,
                                    "Units '%s' not understood (mm, cm or m)", q);
            }
            h->have_units = 1;
        }
    }
    if (!h->have_rate)
        return sl_text_fail(err, SL_EFORMAT, name, key_line, 0, "no DataRate in the header");
    if (!h->have_units)
        return sl_text_fail(err, SL_EFORMAT, name, key_line, 0, "no Units in the header");
    return SL_OK;
}

/* Line 4: count the marker slots and (if labels) copy the names. */
static int parse_names(sl_span line, size_t lno, char delim, char (*labels)[SL_LABEL_LEN],
                       int *npoints, const char *name, sl_error *err) {
    sl_fields f;
    sl_span s;
    size_t j = 0;
    int last = -1;
    sl_fields_init(&f, line, delim);
    while (sl_fields_next(&f, &s)) {
        if (j == 0 && !sl_span_istarts(s, "Frame"))
            return sl_text_fail(err, SL_EFORMAT, name, lno, 1,
                                "expected 'Frame#' to start the marker-name line");
        if (j >= 2 && s.n) {
            if ((j - 2) % 3 != 0) {
                char q[32];
                sl_span_quote(q, sizeof q, s);
                return sl_text_fail(err, SL_EFORMAT, name, lno, j + 1,
                                    "marker name '%s' is not at a 3-column boundary", q);
            }
            size_t m = (j - 2) / 3;
            if (m >= TRC_MAX_MARKERS)
                return sl_text_fail(err, SL_ERANGE, name, lno, j + 1, "more than %d markers",
                                    TRC_MAX_MARKERS);
            if (labels)
                sl_span_copy(labels[m], SL_LABEL_LEN, s);
            last = (int)m;
        }
        j++;
    }
    *npoints = last + 1;
    return SL_OK;
}

/* A row of only blanks and delimiters (",,,,,") is a blank line too. */
static int is_data_row(sl_span line, char delim) {
    for (size_t i = 0; i < line.n; i++)
        if (line.p[i] != ' ' && line.p[i] != '\t' && line.p[i] != delim)
            return 1;
    return 0;
}

/* One reading: what each step below leaves for the next. */
typedef struct trc_read {
    const char *name;
    sl_error *err;
    size_t n; /* the file's bytes */
    sl_text tx;
    char delim;
    header h;
    sl_span names; /* the marker-name line */
    size_t names_line;
    int npoints;
    sl_text data_start; /* the first frame's line */
    size_t nrows, nval_pt;
    sl_trial tmp;
} trc_read;

/* line 1 (PathFileType, which sets the delimiter), the header lines 2-3,
 * the marker names (line 4) */
static int read_head(trc_read *c, const uint8_t *data) {
    sl_span l1;
    if (!data || !sl_text_next_line(&c->tx, &l1))
        return sl_text_fail(c->err, SL_ENODATA, c->name, 0, 0, "empty file");
    c->delim = memchr(l1.p, '\t', l1.n) ? '\t' : (memchr(l1.p, ',', l1.n) ? ',' : ' ');
    sl_fields f;
    sl_span s;
    sl_fields_init(&f, l1, c->delim);
    if (!sl_fields_next(&f, &s) || !sl_span_ieq(s, "PathFileType"))
        return sl_text_fail(c->err, SL_EFORMAT, c->name, 1, 1,
                            "not a TRC file: line 1 must start with PathFileType");
    c->h = (header){0, 1.0, 0, 0};
    int rc = parse_header(&c->h, &c->tx, c->delim, c->name, c->err);
    if (rc != SL_OK)
        return rc;
    if (!sl_text_next_line(&c->tx, &c->names))
        return sl_text_fail(c->err, SL_EFORMAT, c->name, c->tx.line + 1, 0,
                            "file ends before the marker-name line (Frame# Time ...)");
    c->names_line = c->tx.line;
    if ((rc = parse_names(c->names, c->names_line, c->delim, NULL, &c->npoints, c->name, c->err)) !=
        SL_OK)
        return rc;
    if (c->npoints == 0)
        return sl_text_fail(c->err, SL_ENODATA, c->name, c->names_line, 0, "no marker names");
    return SL_OK;
}

/* Optional line 5 (X1 Y1 Z1 ...): skip it unless it is already data. */
static void skip_coordinate_line(trc_read *c) {
    sl_text after_names = c->tx;
    sl_span l5;
    if (sl_text_next_line(&c->tx, &l5)) {
        sl_fields f;
        sl_span s;
        double v;
        sl_fields_init(&f, l5, c->delim);
        if (sl_fields_next(&f, &s) && s.n && sl_text_number(s, &v) == 0)
            c->tx = after_names; /* no coordinate line: this is the first frame */
    }
    c->data_start = c->tx;
}

/* pass 1: count the frames, check them against the file's size and the
 * budget; allocate, and the labels (marker<k> where a name is empty) */
static int count_frames(trc_read *c, const sl_read_limits *lim) {
    size_t nrows = 0;
    sl_span line;
    while (sl_text_next_line(&c->tx, &line))
        if (is_data_row(line, c->delim))
            nrows++;
    if (nrows == 0)
        return sl_text_fail(c->err, SL_ENODATA, c->name, c->tx.line, 0, "no data rows");
    c->nrows = nrows;
    c->nval_pt = (size_t)c->npoints * 3;
    if (nrows > (SL_TEXT_VALUES_PER_BYTE * c->n + SL_TEXT_VALUE_SLACK) / c->nval_pt)
        return sl_text_fail(c->err, SL_ERANGE, c->name, 0, 0,
                            "%zu rows of %d markers is far more data than the file holds "
                            "(rows much shorter than the header)",
                            nrows, c->npoints);
    sl_read_size sz;
    memset(&sz, 0, sizeof sz);
    sz.frames = nrows;
    sz.points = (size_t)c->npoints;
    sz.rate = c->h.rate;
    int rc = sl_read_budget_check(lim, &sz, sl_text_name(c->name), c->err);
    if (rc != SL_OK)
        return rc;
    sl_trial *tmp = &c->tmp;
    tmp->labels = calloc((size_t)c->npoints, sizeof *tmp->labels);
    tmp->xyz = malloc(nrows * c->nval_pt * sizeof *tmp->xyz);
    if (!tmp->labels || !tmp->xyz)
        return sl_text_fail(c->err, SL_ENOMEM, c->name, 0, 0, "out of memory for %zu frames",
                            nrows);
    tmp->npoints = c->npoints;
    int dummy;
    parse_names(c->names, c->names_line, c->delim, tmp->labels, &dummy, c->name, NULL);
    for (int m = 0; m < c->npoints; m++)
        if (!tmp->labels[m][0])
            snprintf(tmp->labels[m], SL_LABEL_LEN, "marker%d", m + 1);
    return SL_OK;
}

/* one frame's row: frame number, time, x y z per marker, in metres; NaN
 * past the row's end, a point with one NaN coordinate is NaN */
static int read_row(trc_read *c, sl_span line, double *row, int first) {
    sl_fields f;
    sl_span s;
    size_t j = 0, nval_pt = c->nval_pt;
    sl_fields_init(&f, line, c->delim);
    while (j < 2 + nval_pt && sl_fields_next(&f, &s)) {
        double v = NAN;
        int k = sl_text_number(s, &v);
        if (k < 0) {
            if (j >= 2)
                return sl_text_coord_fail(c->err, c->name, c->tx.line, j + 1,
                                          c->tmp.labels[(j - 2) / 3], j - 2, s);
            char q[32];
            sl_span_quote(q, sizeof q, s);
            return sl_text_fail(c->err, SL_EFORMAT, c->name, c->tx.line, j + 1,
                                "%s '%s' is not a number", j == 0 ? "frame number" : "time", q);
        }
        if (j == 0 && k != 0)
            return sl_text_fail(c->err, SL_EFORMAT, c->name, c->tx.line, 1, "missing frame number");
        if (j == 1 && first && isfinite(v)) /* the file's own time of its first frame */
            c->tmp.time0 = v;
        if (j >= 2)
            row[j - 2] = v * c->h.scale;
        j++;
    }
    sl_text_points_row(row, j < 2 ? 0 : j - 2, nval_pt);
    return SL_OK;
}

/* pass 2: the values */
static int frame_is_row(void *ctx, sl_span line) {
    return is_data_row(line, ((const trc_read *)ctx)->delim);
}

static int frame_row(void *ctx, sl_span line, size_t r) {
    trc_read *c = ctx;
    return read_row(c, line, c->tmp.xyz + r * c->nval_pt, r == 0);
}

static int read_frames(trc_read *c) {
    c->tx = c->data_start;
    size_t r;
    return sl_text_each_row(&c->tx, frame_is_row, frame_row, c, &r);
}

int sl_trc_read_lim(sl_trial *t, const uint8_t *data, size_t n, const char *name,
                    const sl_read_limits *lim, sl_error *err) {
    trc_read c;
    memset(&c, 0, sizeof c);
    c.name = name;
    c.err = err;
    c.n = n;
    sl_trial_init(&c.tmp);
    sl_trial_free(t);
    sl_text_init(&c.tx, data, n);
    int rc = read_head(&c, data);
    if (rc == SL_OK) {
        skip_coordinate_line(&c);
        if ((rc = count_frames(&c, lim)) == SL_OK)
            rc = read_frames(&c);
    }
    if (rc != SL_OK) {
        sl_trial_free(&c.tmp);
        sl_trial_free(t);
        return rc;
    }
    c.tmp.nframes = c.nrows;
    c.tmp.point_rate = c.h.rate;
    c.tmp.vertical_axis = 1;
    c.tmp.first_frame = 1;
    snprintf(c.tmp.format, sizeof c.tmp.format, "trc");
    snprintf(c.tmp.source, sizeof c.tmp.source, "%s", sl_text_name(name));
    *t = c.tmp;
    return SL_OK;
}

int sl_trc_read(sl_trial *t, const uint8_t *data, size_t n, const char *name, sl_error *err) {
    return sl_trc_read_lim(t, data, n, name, NULL, err);
}
