/* csv.c: the project's own 2D CSV (spec/trials.md) -> sl_trial.
 *
 *   # rate_hz: 200          optional "# key: value" lines (rate_hz, units m|mm,
 *   # units: mm              subject, condition, belt_speed); other '#' lines
 *   time,hip_x,hip_y,...     are comments; then the header row and one row per
 *   0.000,0.1,0.9,...        frame, comma separated (tab if the header has no comma).
 *
 * Kinematics: time plus <point>_x,<point>_y for the 13 model points (names of
 * model.md, any order, case-insensitive; extra columns ignored; missing
 * points are an error naming them). Force: time,fx,fy,cop_x (N, N, m or mm
 * with units: mm). The header tells them apart: fx/fy/cop_x and no point
 * columns is a force file.
 *
 * Into the 3D trial: x = progression, y = vertical (up), z = 0,
 * vertical_axis = 1. An empty cell is a gap (NaN; the whole point when one of
 * its coordinates is empty). The rate is rate_hz, else from the time column
 * (which must increase); when both are given they must agree within 1 %.
 * A force file gives one plate: force (fx, fy, 0), cop (cop_x, 0, 0), NaN
 * while fy < 10 N, no moments.
 */
#include "strikelab/readers.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "budget.h"
#include "strikelab/model.h"
#include "text.h"

#define CSV_COP_MIN_N 10.0

static const char *const point_names[SL_NPOINT] = {
    "hip",    "shoulder", "head",   "elbow_r", "hand_r",  "elbow_l", "hand_l",
    "knee_r", "ankle_r",  "foot_r", "knee_l",  "ankle_l", "foot_l"};

typedef struct meta {
    double rate;  /* 0 if not given */
    double scale; /* 1 or 1e-3 */
    double belt_speed;
    char subject[64];
    char condition[32];
} meta;

static int parse_meta(sl_span line, size_t lno, meta *m, const char *name, sl_error *err) {
    sl_span s = sl_span_trim((sl_span){line.p + 1, line.n - 1}); /* after '#' */
    const char *colon = memchr(s.p, ':', s.n);
    if (!colon)
        return SL_OK; /* a comment */
    sl_span k = sl_span_trim((sl_span){s.p, (size_t)(colon - s.p)});
    sl_span v = sl_span_trim((sl_span){colon + 1, s.n - (size_t)(colon - s.p) - 1});
    char q[32];
    sl_span_quote(q, sizeof q, v);
    if (sl_span_ieq(k, "rate_hz")) {
        if (sl_text_number(v, &m->rate) != 0 || !(m->rate > 0) || m->rate > 1e7)
            return sl_text_fail(err, SL_EFORMAT, name, lno, 0,
                                "rate_hz must be a positive number, not '%s'", q);
    } else if (sl_span_ieq(k, "units")) {
        if (sl_span_ieq(v, "m"))
            m->scale = 1.0;
        else if (sl_span_ieq(v, "mm"))
            m->scale = 1e-3;
        else
            return sl_text_fail(err, SL_EFORMAT, name, lno, 0, "units must be m or mm, not '%s'",
                                q);
    } else if (sl_span_ieq(k, "belt_speed")) {
        if (sl_text_number(v, &m->belt_speed) != 0 || !(fabs(m->belt_speed) < 100))
            return sl_text_fail(err, SL_EFORMAT, name, lno, 0,
                                "belt_speed must be a number of m/s, not '%s'", q);
    } else if (sl_span_ieq(k, "subject")) {
        sl_span_copy(m->subject, sizeof m->subject, v);
    } else if (sl_span_ieq(k, "condition")) {
        sl_span_copy(m->condition, sizeof m->condition, v);
    }
    return SL_OK;
}

/* the force columns */
enum { F_FX, F_FY, F_COP, F_N };

/* One reading: what each step below leaves for the next. */
typedef struct csv_read {
    const char *name;
    sl_error *err;
    sl_text tx;
    meta m;
    sl_span header;
    size_t hline;
    char delim;
    /* the header's map: column of each wanted name (index + 1, 0 if absent) */
    size_t tcol, pcol[SL_NPOINT][2], fcol[F_N];
    size_t ncol;
    int any_point, is_force;
    sl_text data_start; /* the text after the header */
    size_t nrows;
    double *row;  /* one row's ncol values */
    double *time; /* nrows */
    double rate;
    sl_trial tmp;
} csv_read;

/* the "# key: value" lines, then the header row; the delimiter is a comma,
 * or a tab when the header has tabs and no comma */
static int read_meta_and_header(csv_read *c) {
    sl_span line;
    int have = 0, rc;
    while (sl_text_next_line(&c->tx, &line)) {
        sl_span s = sl_span_trim(line);
        if (s.n == 0)
            continue;
        if (s.p[0] == '#') {
            if ((rc = parse_meta(s, c->tx.line, &c->m, c->name, c->err)) != SL_OK)
                return rc;
            continue;
        }
        have = 1;
        break;
    }
    if (!have)
        return sl_text_fail(c->err, SL_ENODATA, c->name, c->tx.line, 0, "no header row (time,...)");
    c->header = line;
    c->hline = c->tx.line;
    c->delim = memchr(line.p, ',', line.n) ? ',' : (memchr(line.p, '\t', line.n) ? '\t' : ',');
    return SL_OK;
}

/* map the header: time, fx/fy/cop_x, <point>_x/_y; other columns are extra */
static int map_header(csv_read *c) {
    sl_fields f;
    sl_span s;
    sl_fields_init(&f, c->header, c->delim);
    while (sl_fields_next(&f, &s)) {
        if (++c->ncol > SL_TEXT_MAX_COLUMNS)
            return sl_text_fail(c->err, SL_ERANGE, c->name, c->hline, 0, "more than %d columns",
                                SL_TEXT_MAX_COLUMNS);
        size_t *slot = NULL;
        if (sl_span_ieq(s, "time"))
            slot = &c->tcol;
        else if (sl_span_ieq(s, "fx"))
            slot = &c->fcol[F_FX];
        else if (sl_span_ieq(s, "fy"))
            slot = &c->fcol[F_FY];
        else if (sl_span_ieq(s, "cop_x"))
            slot = &c->fcol[F_COP];
        else if (s.n > 2 && s.p[s.n - 2] == '_' &&
                 (s.p[s.n - 1] == 'x' || s.p[s.n - 1] == 'y' || s.p[s.n - 1] == 'X' ||
                  s.p[s.n - 1] == 'Y')) {
            sl_span base = {s.p, s.n - 2};
            int axis = (s.p[s.n - 1] == 'y' || s.p[s.n - 1] == 'Y');
            for (int p = 0; p < SL_NPOINT; p++)
                if (sl_span_ieq(base, point_names[p])) {
                    slot = &c->pcol[p][axis];
                    c->any_point = 1;
                }
        }
        if (!slot)
            continue; /* extra column */
        if (*slot) {
            char q[32];
            sl_span_quote(q, sizeof q, s);
            return sl_text_fail(c->err, SL_EFORMAT, c->name, c->hline, c->ncol,
                                "column '%s' repeats column %zu", q, *slot);
        }
        *slot = c->ncol;
    }
    return SL_OK;
}

/* kinematics or force, not both; time and every column of the kind present
 * (the missing ones named) */
static int check_header(csv_read *c) {
    int any_force = c->fcol[F_FX] || c->fcol[F_FY] || c->fcol[F_COP];
    c->is_force = !c->any_point && any_force;
    if (c->any_point && any_force)
        return sl_text_fail(c->err, SL_EFORMAT, c->name, c->hline, 0,
                            "the header mixes point columns and force columns (fx, fy, cop_x): "
                            "use one file for kinematics and one for forces");
    if (!c->tcol)
        return sl_text_fail(c->err, SL_EFORMAT, c->name, c->hline, 0,
                            "no 'time' column in the header");
    char missing[SL_ERROR_MESSAGE_LEN] = "";
    size_t used = 0;
    int nmiss = 0;
    if (c->is_force) {
        static const char *const fn[F_N] = {"fx", "fy", "cop_x"};
        for (int k = 0; k < F_N; k++)
            if (!c->fcol[k]) {
                int w = snprintf(missing + used, sizeof missing - used, "%s%s", nmiss ? ", " : "",
                                 fn[k]);
                if (w > 0 && (size_t)w < sizeof missing - used)
                    used += (size_t)w;
                nmiss++;
            }
    } else {
        for (int p = 0; p < SL_NPOINT; p++)
            for (int a = 0; a < 2; a++)
                if (!c->pcol[p][a]) {
                    int w = snprintf(missing + used, sizeof missing - used, "%s%s_%c",
                                     nmiss ? ", " : "", point_names[p], "xy"[a]);
                    if (w > 0 && (size_t)w < sizeof missing - used)
                        used += (size_t)w;
                    nmiss++;
                }
    }
    if (nmiss)
        return sl_text_fail(c->err, SL_ENOTFOUND, c->name, c->hline, 0,
                            "%s file lacks %d column%s: %s", c->is_force ? "force" : "kinematics",
                            nmiss, nmiss > 1 ? "s" : "", missing);
    return SL_OK;
}

/* pass 1: count rows (comments and blank lines may appear anywhere), check
 * the budget and allocate (every row must have ncol fields, ncol - 1
 * delimiters, so this is bounded by n) */
static int count_rows(csv_read *c, const sl_read_limits *lim) {
    c->data_start = c->tx;
    sl_span line;
    size_t nrows = 0;
    while (sl_text_next_line(&c->tx, &line)) {
        sl_span s = sl_span_trim(line);
        if (s.n && s.p[0] != '#')
            nrows++;
    }
    c->nrows = nrows;
    if (nrows == 0)
        return sl_text_fail(c->err, SL_ENODATA, c->name, c->hline, 0,
                            "no data rows after the header");
    if (c->m.rate == 0 && nrows < 2)
        return sl_text_fail(c->err, SL_ENODATA, c->name, c->hline, 0,
                            "one data row and no rate_hz: the rate is unknown");
    sl_read_size sz;
    memset(&sz, 0, sizeof sz);
    if (c->is_force) {
        sz.plates = 1;
        sz.force_samples = nrows;
    } else {
        sz.frames = nrows;
        sz.points = SL_NPOINT;
        sz.rate = c->m.rate;
    }
    sz.scratch_bytes = sl_read_add(sl_read_mul(nrows, sizeof(double)), c->ncol * sizeof(double));
    int rc = sl_read_budget_check(lim, &sz, sl_text_name(c->name), c->err);
    if (rc != SL_OK)
        return rc;
    sl_trial *tmp = &c->tmp;
    c->row = malloc(c->ncol * sizeof *c->row);
    c->time = malloc(nrows * sizeof *c->time);
    if (c->is_force) {
        tmp->plates = calloc(1, sizeof *tmp->plates);
        if (tmp->plates) {
            tmp->nplates = 1;
            tmp->plates[0].force = malloc(nrows * 3 * sizeof(double));
            tmp->plates[0].cop = malloc(nrows * 3 * sizeof(double));
        }
    } else {
        tmp->labels = calloc(SL_NPOINT, sizeof *tmp->labels);
        tmp->xyz = malloc(nrows * SL_NPOINT * 3 * sizeof(double));
    }
    if (!c->row || !c->time ||
        (c->is_force ? !tmp->plates || !tmp->plates[0].force || !tmp->plates[0].cop
                     : !tmp->labels || !tmp->xyz))
        return sl_text_fail(c->err, SL_ENOMEM, c->name, 0, 0, "out of memory for %zu rows", nrows);
    return SL_OK;
}

/* one row's fields into c->row; a wanted column must hold a number (extra,
 * ignored columns may hold text), time must not be empty */
static int read_fields(csv_read *c, sl_span line) {
    sl_fields f;
    sl_span s;
    size_t j = 0;
    sl_fields_init(&f, line, c->delim);
    while (j < c->ncol && sl_fields_next(&f, &s)) {
        int k = sl_text_number(s, &c->row[j]);
        int needed = (j + 1 == c->tcol);
        if (k < 0 || (k == 1 && needed)) {
            int wanted = needed;
            for (int p = 0; p < SL_NPOINT && !wanted; p++)
                wanted = c->pcol[p][0] == j + 1 || c->pcol[p][1] == j + 1;
            for (int q = 0; q < F_N && !wanted; q++)
                wanted = c->fcol[q] == j + 1;
            if (wanted) {
                char q[32];
                sl_span_quote(q, sizeof q, s);
                if (k == 1)
                    return sl_text_fail(c->err, SL_EFORMAT, c->name, c->tx.line, j + 1,
                                        "empty time");
                return sl_text_fail(c->err, SL_EFORMAT, c->name, c->tx.line, j + 1,
                                    "'%s' is not a number", q);
            }
        }
        j++;
    }
    if (j < c->ncol)
        return sl_text_fail(c->err, SL_EFORMAT, c->name, c->tx.line, 0,
                            "%zu fields, but the header (line %zu) has %zu", j, c->hline, c->ncol);
    return SL_OK;
}

/* row r of the trial from c->row: the plate's force and centre of pressure
 * (NaN below CSV_COP_MIN_N), or the 13 points (a gap where a coordinate is
 * empty), in metres */
static void store_row(csv_read *c, size_t r) {
    const double *row = c->row;
    double scale = c->m.scale;
    if (c->is_force) {
        double fx = row[c->fcol[F_FX] - 1], fy = row[c->fcol[F_FY] - 1];
        double cx = row[c->fcol[F_COP] - 1] * scale;
        double *F = c->tmp.plates[0].force + 3 * r, *P = c->tmp.plates[0].cop + 3 * r;
        F[0] = fx;
        F[1] = fy;
        F[2] = 0;
        int loaded = fy >= CSV_COP_MIN_N && !isnan(cx);
        P[0] = loaded ? cx : NAN;
        P[1] = loaded ? 0 : NAN;
        P[2] = loaded ? 0 : NAN;
    } else {
        double *X = c->tmp.xyz + r * SL_NPOINT * 3;
        for (int p = 0; p < SL_NPOINT; p++) {
            double x = row[c->pcol[p][0] - 1], y = row[c->pcol[p][1] - 1];
            int ok = !isnan(x) && !isnan(y);
            X[3 * p] = ok ? x * scale : NAN;
            X[3 * p + 1] = ok ? y * scale : NAN;
            X[3 * p + 2] = ok ? 0 : NAN;
        }
    }
}

/* pass 2: every data row; time must increase */
static int read_rows(csv_read *c) {
    c->tx = c->data_start;
    sl_span line;
    size_t r = 0;
    double *time = c->time;
    int rc;
    while (sl_text_next_line(&c->tx, &line)) {
        sl_span tl = sl_span_trim(line);
        if (tl.n == 0 || tl.p[0] == '#')
            continue;
        if ((rc = read_fields(c, line)) != SL_OK)
            return rc;
        time[r] = c->row[c->tcol - 1];
        if (r > 0 && !(time[r] > time[r - 1]))
            return sl_text_fail(c->err, SL_EFORMAT, c->name, c->tx.line, c->tcol,
                                "time %g does not increase (previous row %g)", time[r],
                                time[r - 1]);
        store_row(c, r);
        r++;
    }
    if (r != c->nrows) /* both passes see the same lines; never happens */
        return sl_text_fail(c->err, SL_EFORMAT, c->name, 0, 0, "internal: %zu rows, then %zu",
                            c->nrows, r);
    return SL_OK;
}

/* the rate: rate_hz, else from the time column (uniform within 50 %, an
 * integer when within 1e-4 of one); both given must agree within 1 % */
static int sampling_rate(csv_read *c) {
    const double *time = c->time;
    size_t nrows = c->nrows;
    double rate = c->m.rate;
    if (nrows >= 2) {
        double trate;
        int rc = sl_text_uniform_rate(time, nrows, 1e-4, "time", c->name, &trate, c->err);
        if (rc != SL_OK)
            return rc;
        if (rate > 0 && fabs(trate - rate) > 0.01 * rate)
            return sl_text_fail(c->err, SL_EFORMAT, c->name, 0, 0,
                                "rate_hz is %g but the time column steps at %g Hz", rate, trate);
        if (rate == 0)
            rate = trate;
    }
    c->rate = rate;
    return SL_OK;
}

/* the rate, sizes, labels and the metadata into the trial */
static void finish_trial(csv_read *c) {
    sl_trial *tmp = &c->tmp;
    if (c->is_force) {
        tmp->force_rate = c->rate;
        tmp->nforce = c->nrows;
    } else {
        tmp->point_rate = c->rate;
        tmp->nframes = c->nrows;
        tmp->npoints = SL_NPOINT;
        for (int p = 0; p < SL_NPOINT; p++)
            snprintf(tmp->labels[p], SL_LABEL_LEN, "%s", point_names[p]);
    }
    tmp->vertical_axis = 1;
    tmp->belt_speed = c->m.belt_speed;
    snprintf(tmp->subject, sizeof tmp->subject, "%s", c->m.subject);
    snprintf(tmp->condition, sizeof tmp->condition, "%s", c->m.condition);
    snprintf(tmp->format, sizeof tmp->format, "csv");
    snprintf(tmp->source, sizeof tmp->source, "%s", sl_text_name(c->name));
}

int sl_csv_read_lim(sl_trial *t, const uint8_t *data, size_t n, const char *name,
                    const sl_read_limits *lim, sl_error *err) {
    csv_read c;
    memset(&c, 0, sizeof c);
    c.name = name;
    c.err = err;
    c.m = (meta){0, 1.0, NAN, "", ""};
    sl_trial_init(&c.tmp);
    sl_trial_free(t);
    sl_text_init(&c.tx, data, n);
    int rc;
    if ((rc = read_meta_and_header(&c)) == SL_OK && (rc = map_header(&c)) == SL_OK &&
        (rc = check_header(&c)) == SL_OK && (rc = count_rows(&c, lim)) == SL_OK &&
        (rc = read_rows(&c)) == SL_OK)
        rc = sampling_rate(&c);
    free(c.row);
    free(c.time);
    if (rc != SL_OK) {
        sl_trial_free(&c.tmp);
        sl_trial_free(t);
        return rc;
    }
    finish_trial(&c);
    *t = c.tmp;
    return SL_OK;
}

int sl_csv_read(sl_trial *t, const uint8_t *data, size_t n, const char *name, sl_error *err) {
    return sl_csv_read_lim(t, data, n, name, NULL, err);
}
