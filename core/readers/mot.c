/* mot.c: OpenSim .mot / .sto ground reaction force files -> sl_trial plates.
 *
 * Layout: header lines up to a line "endheader" (key=value as in version 1-3
 * files: nRows, nColumns, inDegrees, DataType, version, ...; or the legacy
 * "key value" form: name, datacolumns, datarows, range), then one line of
 * column labels, then one row per sample, tab (or whitespace) separated.
 *
 * Plates are found by column label (case-insensitive), with any prefix:
 *   <pre>ground_force_{vx,vy,vz}        force (N)           required
 *   <pre>ground_force_{px,py,pz}        point of application (m)
 *   <pre>ground_torque_{x,y,z}          torque at that point (N m)
 * and the numbered form <pre>ground_force_<k>_{vx,..,pz,mx,my,mz} /
 * <pre>ground_torque_<k>_{x,y,z} (AddBiomechanics). A plate is one
 * (prefix, k): "", "1_", "R_", "l_", "ground_force_3_" ... Plates keep the
 * order of their first column. Other columns (coordinates) are checked to be
 * numbers and ignored.
 *
 * Checks: nColumns/datacolumns must equal the number of labels; every row
 * must have that many fields; more rows than nRows/datarows is an error, fewer
 * is accepted (legacy exporters overstate it, see SOURCES.md subject02);
 * time must increase with a uniform step (within 50 %); the rate is
 * (rows - 1) / (t_last - t_first), rounded to an integer when within 1e-4.
 *
 * Into sl_trial: OpenSim is Y-up (vertical_axis = 1); force = v; cop = p,
 * NaN while v_y < 10 N; with torques: moment = p x v + T about the lab
 * origin (the plate origin is recorded as 0) and free_moment = T_y.
 */
#include "strikelab/readers.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "budget.h"
#include "text.h"

#define MOT_MAX_PLATES 64
#define MOT_COP_MIN_N 10.0

enum { C_VX, C_VY, C_VZ, C_PX, C_PY, C_PZ, C_TX, C_TY, C_TZ, C_N };

typedef struct plate_cols {
    char key[2 * SL_LABEL_LEN];
    size_t col[C_N]; /* column index + 1; 0 = absent */
} plate_cols;

static int comp_index(sl_span c, const char *const *names, int count) {
    for (int i = 0; i < count; i++)
        if (sl_span_ieq(c, names[i]))
            return i;
    return -1;
}

/* Find needle case-insensitively; returns offset or -1. */
static long find_ci(sl_span s, const char *needle) {
    size_t l = strlen(needle);
    for (size_t i = 0; i + l <= s.n; i++) {
        sl_span h = {s.p + i, s.n - i};
        if (sl_span_istarts(h, needle))
            return (long)i;
    }
    return -1;
}

/* Is this label a GRF column? Fills the plate key and the component. */
static int classify(sl_span s, char *key, size_t cap, int *comp) {
    static const char *const fcomp[] = {"vx", "vy", "vz", "px", "py", "pz", "mx", "my", "mz"};
    static const char *const tcomp[] = {"x", "y", "z"};
    const char *const stems[2] = {"ground_force_", "ground_torque_"};
    for (int w = 0; w < 2; w++) {
        long at = find_ci(s, stems[w]);
        if (at < 0)
            continue;
        size_t sl = strlen(stems[w]);
        sl_span pre = {s.p, (size_t)at};
        sl_span rest = {s.p + at + sl, s.n - (size_t)at - sl};
        sl_span k = {"", 0}, c = rest;
        int ci = w == 0 ? comp_index(c, fcomp, 6) : comp_index(c, tcomp, 3);
        if (ci < 0) {
            size_t u = rest.n;
            while (u > 0 && rest.p[u - 1] != '_')
                u--;
            if (u == 0)
                return 0;
            k = (sl_span){rest.p, u - 1};
            c = (sl_span){rest.p + u, rest.n - u};
            ci = w == 0 ? comp_index(c, fcomp, 9) : comp_index(c, tcomp, 3);
            if (ci < 0)
                return 0;
        }
        if (w == 1)
            ci += C_TX;
        *comp = ci;
        char a[SL_LABEL_LEN], b[SL_LABEL_LEN];
        sl_span_copy(a, sizeof a, pre);
        sl_span_copy(b, sizeof b, k);
        snprintf(key, cap, "%s|%s", a, b);
        return 1;
    }
    return 0;
}

static int parse_count(sl_span v, long *out) {
    v = sl_span_trim(v);
    if (v.n == 0 || v.n >= 24)
        return -1;
    char buf[24];
    memcpy(buf, v.p, v.n);
    buf[v.n] = '\0';
    char *end;
    long x = strtol(buf, &end, 10);
    if (*end || x < 0)
        return -1;
    *out = x;
    return 0;
}

typedef struct mot_header {
    long nrows, ncols; /* -1 if not given */
    size_t nrows_line, ncols_line;
} mot_header;

static int parse_header(sl_text *tx, mot_header *h, const char *name, sl_error *err) {
    sl_span line;
    h->nrows = h->ncols = -1;
    h->nrows_line = h->ncols_line = 0;
    while (sl_text_next_line(tx, &line)) {
        sl_span s = sl_span_trim(line);
        if (sl_span_ieq(s, "endheader"))
            return SL_OK;
        if (tx->line == 1 && s.n == 0)
            continue;
        const char *eq = memchr(s.p, '=', s.n);
        sl_span k, v;
        if (eq) {
            k = sl_span_trim((sl_span){s.p, (size_t)(eq - s.p)});
            v = sl_span_trim((sl_span){eq + 1, s.n - (size_t)(eq - s.p) - 1});
        } else {
            size_t i = 0;
            while (i < s.n && s.p[i] != ' ' && s.p[i] != '\t')
                i++;
            k = (sl_span){s.p, i};
            v = sl_span_trim((sl_span){s.p + i, s.n - i});
        }
        int is_rows = sl_span_ieq(k, "nRows") || sl_span_ieq(k, "datarows");
        int is_cols = sl_span_ieq(k, "nColumns") || sl_span_ieq(k, "datacolumns");
        if (is_rows || is_cols) {
            long x;
            if (parse_count(v, &x) != 0) {
                char q[32];
                sl_span_quote(q, sizeof q, v);
                return sl_text_fail(err, SL_EFORMAT, name, tx->line, 0,
                                    "%s must be a non-negative integer, not '%s'",
                                    is_rows ? "nRows" : "nColumns", q);
            }
            if (is_rows) {
                h->nrows = x;
                h->nrows_line = tx->line;
            } else {
                h->ncols = x;
                h->ncols_line = tx->line;
            }
        } else if (sl_span_ieq(k, "inDegrees")) {
            if (!sl_span_ieq(v, "yes") && !sl_span_ieq(v, "no")) {
                char q[32];
                sl_span_quote(q, sizeof q, v);
                return sl_text_fail(err, SL_EFORMAT, name, tx->line, 0,
                                    "inDegrees must be yes or no, not '%s'", q);
            }
        }
    }
    return sl_text_fail(err, SL_EFORMAT, name, tx->line, 0,
                        "no 'endheader' line: not an OpenSim .mot/.sto file");
}

static int cmp_cols(const plate_cols *p, int c0, int c1) {
    for (int c = c0; c <= c1; c++)
        if (!p->col[c])
            return 0;
    return 1;
}

/* One reading: what each step below leaves for the next. */
typedef struct mot_read {
    const char *name;
    sl_error *err;
    sl_text tx;
    mot_header h;
    sl_span labels; /* the column label line */
    size_t lab_line;
    char delim;
    size_t ncol;
    plate_cols *pc; /* MOT_MAX_PLATES */
    int nplates;
    sl_text data_start; /* the text after the labels */
    size_t nrows;
    double *vals; /* nrows x nplates x C_N */
    double *row;  /* one row's ncol values */
    double *time; /* nrows */
    double rate;
    sl_trial tmp;
} mot_read;

/* column labels: the first non-blank line after endheader; counts them up to
 * the last non-empty one (trailing tabs do not count) */
static int read_labels(mot_read *m) {
    int have = 0;
    while (sl_text_next_line(&m->tx, &m->labels))
        if (!sl_span_blank(m->labels)) {
            have = 1;
            break;
        }
    if (!have)
        return sl_text_fail(m->err, SL_EFORMAT, m->name, m->tx.line, 0,
                            "no column labels after endheader");
    m->lab_line = m->tx.line;
    m->delim = memchr(m->labels.p, '\t', m->labels.n) ? '\t' : ' ';
    m->ncol = 0;
    sl_fields f;
    sl_span s;
    size_t j = 0;
    sl_fields_init(&f, m->labels, m->delim);
    while (j <= SL_TEXT_MAX_COLUMNS && sl_fields_next(&f, &s)) {
        j++;
        if (s.n)
            m->ncol = j;
    }
    if (m->ncol > SL_TEXT_MAX_COLUMNS)
        return sl_text_fail(m->err, SL_ERANGE, m->name, m->lab_line, 0, "more than %d columns",
                            SL_TEXT_MAX_COLUMNS);
    if (m->h.ncols >= 0 && (size_t)m->h.ncols != m->ncol)
        return sl_text_fail(m->err, SL_EFORMAT, m->name, m->lab_line, 0,
                            "%zu column labels but nColumns is %ld (line %zu)", m->ncol, m->h.ncols,
                            m->h.ncols_line);
    return SL_OK;
}

/* map the columns to plates: time first, then each GRF label to its
 * (plate, component) */
static int map_columns(mot_read *m) {
    m->pc = calloc(MOT_MAX_PLATES, sizeof *m->pc);
    if (!m->pc)
        return sl_text_fail(m->err, SL_ENOMEM, m->name, 0, 0, "out of memory");
    plate_cols *pc = m->pc;
    sl_fields f;
    sl_span s;
    size_t j = 0;
    sl_fields_init(&f, m->labels, m->delim);
    while (j < m->ncol && sl_fields_next(&f, &s)) {
        j++;
        if (j == 1) {
            if (!sl_span_ieq(s, "time"))
                return sl_text_fail(m->err, SL_EFORMAT, m->name, m->lab_line, 1,
                                    "the first column must be 'time'");
            continue;
        }
        char key[2 * SL_LABEL_LEN];
        int comp;
        if (!classify(s, key, sizeof key, &comp))
            continue;
        int p = 0;
        while (p < m->nplates && strcmp(pc[p].key, key) != 0)
            p++;
        if (p == m->nplates) {
            if (m->nplates == MOT_MAX_PLATES)
                return sl_text_fail(m->err, SL_ERANGE, m->name, m->lab_line, j,
                                    "more than %d force plates", MOT_MAX_PLATES);
            snprintf(pc[p].key, sizeof pc[p].key, "%s", key);
            m->nplates++;
        }
        if (pc[p].col[comp]) {
            char q[32];
            sl_span_quote(q, sizeof q, s);
            return sl_text_fail(m->err, SL_EFORMAT, m->name, m->lab_line, j,
                                "column '%s' repeats column %zu", q, pc[p].col[comp]);
        }
        pc[p].col[comp] = j;
    }
    return SL_OK;
}

/* keep the plates that have a force; check the groups are complete */
static int keep_force_plates(mot_read *m) {
    plate_cols *pc = m->pc;
    int kept = 0;
    for (int p = 0; p < m->nplates; p++) {
        int any_v = pc[p].col[C_VX] || pc[p].col[C_VY] || pc[p].col[C_VZ];
        int any_p = pc[p].col[C_PX] || pc[p].col[C_PY] || pc[p].col[C_PZ];
        int any_t = pc[p].col[C_TX] || pc[p].col[C_TY] || pc[p].col[C_TZ];
        const char *what = NULL;
        if (!any_v)
            continue; /* torque-only group: nothing to apply it to */
        if (!cmp_cols(&pc[p], C_VX, C_VZ))
            what = "vx, vy and vz";
        else if (any_p && !cmp_cols(&pc[p], C_PX, C_PZ))
            what = "px, py and pz";
        else if (any_t && !cmp_cols(&pc[p], C_TX, C_TZ))
            what = "all three torque components";
        if (what) {
            char *bar = strchr(pc[p].key, '|');
            if (bar)
                *bar = '\0';
            return sl_text_fail(m->err, SL_EFORMAT, m->name, m->lab_line, 0,
                                "plate '%sground_force%s%s' needs %s", pc[p].key,
                                bar && bar[1] ? "_" : "", bar ? bar + 1 : "", what);
        }
        pc[kept++] = pc[p];
    }
    m->nplates = kept;
    if (m->nplates == 0)
        return sl_text_fail(m->err, SL_ENOTFOUND, m->name, m->lab_line, 0,
                            "no ground_force_vx/vy/vz columns: not a ground reaction force file");
    return SL_OK;
}

/* pass 1: count the rows, check them against nRows and the budget, and
 * allocate (each row has ncol fields, so nrows * ncol <= n: bounded) */
static int count_rows(mot_read *m, const sl_read_limits *lim) {
    m->data_start = m->tx;
    sl_span line;
    size_t nrows = 0;
    while (sl_text_next_line(&m->tx, &line))
        if (!sl_span_blank(line))
            nrows++;
    m->nrows = nrows;
    if (m->h.nrows >= 0 && nrows > (size_t)m->h.nrows)
        return sl_text_fail(m->err, SL_EFORMAT, m->name, 0, 0,
                            "%zu data rows but nRows is %ld (line %zu)", nrows, m->h.nrows,
                            m->h.nrows_line);
    if (nrows < 2)
        return sl_text_fail(m->err, SL_ENODATA, m->name, m->tx.line, 0,
                            "%zu data rows: at least 2 are needed for the rate", nrows);
    sl_read_size sz;
    memset(&sz, 0, sizeof sz);
    sz.plates = (size_t)m->nplates;
    sz.force_samples = nrows;
    /* vals, time, row and the column map */
    sz.scratch_bytes = sl_read_add(
        sl_read_mul(sl_read_mul(nrows, (size_t)C_N * (size_t)m->nplates + 1), sizeof(double)),
        m->ncol * sizeof(double) + MOT_MAX_PLATES * sizeof(plate_cols));
    int rc = sl_read_budget_check(lim, &sz, sl_text_name(m->name), m->err);
    if (rc != SL_OK)
        return rc;
    m->tmp.plates = calloc((size_t)m->nplates, sizeof *m->tmp.plates);
    m->vals = malloc(nrows * C_N * (size_t)m->nplates * sizeof *m->vals);
    m->time = malloc(nrows * sizeof *m->time);
    m->row = malloc(m->ncol * sizeof *m->row);
    if (!m->tmp.plates || !m->vals || !m->time || !m->row)
        return sl_text_fail(m->err, SL_ENOMEM, m->name, 0, 0, "out of memory for %zu rows", nrows);
    m->tmp.nplates = m->nplates;
    return SL_OK;
}

/* pass 2: every row's numbers; time must increase; the plates' columns into
 * vals (NaN where a plate has no such column) */
static int read_rows(mot_read *m) {
    m->tx = m->data_start;
    sl_span line;
    size_t r = 0, ncol = m->ncol;
    double *row = m->row, *time = m->time;
    while (sl_text_next_line(&m->tx, &line)) {
        if (sl_span_blank(line))
            continue;
        sl_fields f;
        sl_span s;
        size_t j = 0;
        sl_fields_init(&f, line, m->delim);
        while (sl_fields_next(&f, &s)) {
            if (j >= ncol) {
                if (s.n == 0)
                    continue; /* trailing tabs */
                return sl_text_fail(m->err, SL_EFORMAT, m->name, m->tx.line, j + 1,
                                    "more values than the %zu column labels", ncol);
            }
            int k = sl_text_number(s, &row[j]);
            if (k < 0 || (k == 1 && j == 0)) {
                char q[32];
                sl_span_quote(q, sizeof q, s);
                return sl_text_fail(m->err, SL_EFORMAT, m->name, m->tx.line, j + 1,
                                    "'%s' is not a number", q);
            }
            j++;
        }
        if (j < ncol)
            return sl_text_fail(m->err, SL_EFORMAT, m->name, m->tx.line, 0,
                                "%zu values, but there are %zu column labels", j, ncol);
        time[r] = row[0];
        if (r > 0 && !(time[r] > time[r - 1]))
            return sl_text_fail(m->err, SL_EFORMAT, m->name, m->tx.line, 1,
                                "time %g does not increase (previous row %g)", time[r],
                                time[r - 1]);
        for (int p = 0; p < m->nplates; p++)
            for (int c = 0; c < C_N; c++)
                m->vals[(r * (size_t)m->nplates + (size_t)p) * C_N + (size_t)c] =
                    m->pc[p].col[c] ? row[m->pc[p].col[c] - 1] : NAN;
        r++;
    }
    if (r != m->nrows) /* both passes see the same lines; never happens */
        return sl_text_fail(m->err, SL_EFORMAT, m->name, 0, 0, "internal: %zu rows, then %zu",
                            m->nrows, r);
    return SL_OK;
}

/* the rate from a uniform time step (within 50 %), an integer when within
 * 1e-4 of one */
static int sampling_rate(mot_read *m) {
    int rc = sl_text_uniform_rate(m->time, m->nrows, 1e-4, "time", m->name, &m->rate, m->err);
    free(m->time);
    m->time = NULL;
    return rc;
}

/* each plate's force, centre of pressure (NaN below MOT_COP_MIN_N) and,
 * with a point or torques, the moment about the lab origin */
static int fill_plates(mot_read *m) {
    size_t nrows = m->nrows;
    for (int p = 0; p < m->nplates; p++) {
        sl_trial_plate *pl = &m->tmp.plates[p];
        int has_t = m->pc[p].col[C_TX] != 0, has_p = m->pc[p].col[C_PX] != 0;
        pl->type = 0;
        pl->force = malloc(nrows * 3 * sizeof(double));
        pl->cop = malloc(nrows * 3 * sizeof(double));
        if (has_t)
            pl->free_moment = malloc(nrows * sizeof(double));
        if (has_t || has_p)
            pl->moment = malloc(nrows * 3 * sizeof(double));
        if (!pl->force || !pl->cop || ((has_t || has_p) && !pl->moment) ||
            (has_t && !pl->free_moment))
            return sl_text_fail(m->err, SL_ENOMEM, m->name, 0, 0, "out of memory");
        for (size_t i = 0; i < nrows; i++) {
            const double *v = m->vals + (i * (size_t)m->nplates + (size_t)p) * C_N;
            double *F = pl->force + 3 * i, *P = pl->cop + 3 * i;
            F[0] = v[C_VX];
            F[1] = v[C_VY];
            F[2] = v[C_VZ];
            int loaded = v[C_VY] >= MOT_COP_MIN_N;
            for (int a = 0; a < 3; a++)
                P[a] = loaded ? v[C_PX + a] : NAN;
            if (pl->moment) {
                double px = has_p ? v[C_PX] : 0, py = has_p ? v[C_PY] : 0, pz = has_p ? v[C_PZ] : 0;
                double tx_ = has_t ? v[C_TX] : 0, ty = has_t ? v[C_TY] : 0,
                       tz = has_t ? v[C_TZ] : 0;
                double *M = pl->moment + 3 * i;
                M[0] = py * F[2] - pz * F[1] + tx_;
                M[1] = pz * F[0] - px * F[2] + ty;
                M[2] = px * F[1] - py * F[0] + tz;
            }
            if (pl->free_moment)
                pl->free_moment[i] = v[C_TY];
        }
    }
    return SL_OK;
}

int sl_mot_read_lim(sl_trial *t, const uint8_t *data, size_t n, const char *name,
                    const sl_read_limits *lim, sl_error *err) {
    mot_read m;
    memset(&m, 0, sizeof m);
    m.name = name;
    m.err = err;
    sl_trial_init(&m.tmp);
    sl_trial_free(t);
    sl_text_init(&m.tx, data, n);
    int rc;
    if (!data || n == 0)
        rc = sl_text_fail(err, SL_ENODATA, name, 0, 0, "empty file");
    else if ((rc = parse_header(&m.tx, &m.h, name, err)) == SL_OK &&
             (rc = read_labels(&m)) == SL_OK && (rc = map_columns(&m)) == SL_OK &&
             (rc = keep_force_plates(&m)) == SL_OK && (rc = count_rows(&m, lim)) == SL_OK &&
             (rc = read_rows(&m)) == SL_OK && (rc = sampling_rate(&m)) == SL_OK)
        rc = fill_plates(&m);
    free(m.time);
    free(m.vals);
    free(m.row);
    free(m.pc);
    if (rc != SL_OK) {
        sl_trial_free(&m.tmp);
        sl_trial_free(t);
        return rc;
    }
    m.tmp.nforce = m.nrows;
    m.tmp.force_rate = m.rate;
    m.tmp.vertical_axis = 1;
    snprintf(m.tmp.format, sizeof m.tmp.format, "mot");
    snprintf(m.tmp.source, sizeof m.tmp.source, "%s", sl_text_name(name));
    *t = m.tmp;
    return SL_OK;
}

int sl_mot_read(sl_trial *t, const uint8_t *data, size_t n, const char *name, sl_error *err) {
    return sl_mot_read_lim(t, data, n, name, NULL, err);
}
