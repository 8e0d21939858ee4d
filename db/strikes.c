/* strikes.c: the analysed foot strikes of each trial (onset, strike index,
 * force indices, pre-impact state) and their indicators per model variant;
 * listing with filters, sorting and pages; exclusion and relabelling. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "db_internal.h"
#include "strikelab/lists.h"
#include "strikelab/pipeline.h"

#define NSTATE (4 * SL_DB_NPOINT) /* points[13][2] then velocities[13][2] */

void sl_db_strike_filter_init(sl_db_strike_filter *f) {
    memset(f, 0, sizeof *f);
    f->foot = -1;
    f->want_indicators = 1;
}

static int add_indicators(sl_db *db, int64_t strike_id, int v, const sl_db_indicators *in,
                          sl_error *err) {
    static const char sql[] =
        "INSERT INTO indicators (strike_id, variant, ok, reason, T, Tc, xi, m_eff, chi, mu_c,"
        " Tc_tilde, vq_t, vq_n, imp_t, imp_n, meff_tt, meff_tn, meff_nt, meff_nn, T_plus, l1,"
        " beta, upper_body_estimated, tc_lo, tc_hi, meff_lo, meff_hi, muc_lo, muc_hi)"
        " VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16,"
        " ?17, ?18, ?19, ?20, ?21, ?22, ?23, ?24, ?25, ?26, ?27, ?28, ?29)";
    sl_sql_stmt *st;
    SL_STMT_OR_RETURN(st, db, sql, err);
    int rc = sl_sql_bind_int64(st, 1, strike_id);
    SL_BIND(rc, sl_sql_bind_int64(st, 2, v));
    SL_BIND(rc, sl_sql_bind_int64(st, 3, in->ok ? 1 : 0));
    SL_BIND(rc, sl_db_bind_text(st, 4, in->reason));
    const double vals[] = {in->T,
                           in->Tc,
                           in->xi,
                           in->m_eff,
                           in->chi,
                           in->mu_c,
                           in->Tc_tilde,
                           in->v_Q[0],
                           in->v_Q[1],
                           in->impulse[0],
                           in->impulse[1],
                           in->M_eff_v[0][0],
                           in->M_eff_v[0][1],
                           in->M_eff_v[1][0],
                           in->M_eff_v[1][1],
                           in->T_plus,
                           in->l1,
                           in->beta};
    for (int i = 0; i < (int)(sizeof vals / sizeof vals[0]); i++)
        SL_BIND(rc, in->ok ? sl_db_bind_real(st, 5 + i, vals[i]) : sl_sql_bind_null(st, 5 + i));
    int est = in->ok && in->upper_body_estimated;
    SL_BIND(rc, sl_sql_bind_int64(st, 23, est));
    for (int i = 0; i < 6; i++)
        SL_BIND(rc, est ? sl_db_bind_real(st, 24 + i, in->range[i / 2][i % 2])
                        : sl_sql_bind_null(st, 24 + i));
    if (rc != SL_SQL_OK) {
        sl_db_done(st);
        return sl_db_fail(db, rc, "binding indicators", err);
    }
    return sl_db_exec_stmt(db, st, "storing indicators", err);
}

/* Strike ids are never reused: strike_ids (migration 7) keeps the highest
 * id ever given, new strikes take the next. A strike kept through a
 * re-analysis may keep its old id (sl_db_strike_add with s->id > 0). */
static int next_strike_id(sl_db *db, int64_t *id, sl_error *err) {
    static const char sql[] =
        "UPDATE strike_ids SET last = max(last, (SELECT coalesce(max(id), 0) FROM strikes)) + 1"
        " RETURNING last";
    static const char sql_pg[] = "UPDATE strike_ids SET last ="
                                 " greatest(last, (SELECT coalesce(max(id), 0) FROM strikes)) + 1"
                                 " RETURNING last";
    sl_sql_stmt *st;
    SL_STMT_OR_RETURN(st, db, SL_DB_BY_ENGINE(db, sql, sql_pg), err);
    int rc = sl_sql_step(st);
    if (rc != SL_SQL_ROW) {
        int ret = sl_db_fail(db, rc, "numbering a strike", err);
        sl_db_done(st);
        return ret;
    }
    *id = sl_sql_col_int64(st, 0);
    while ((rc = sl_sql_step(st)) == SL_SQL_ROW)
        ;
    sl_db_done(st);
    return rc == SL_SQL_DONE ? SL_OK : sl_db_fail(db, rc, "numbering a strike", err);
}

static int last_strike_id(sl_db *db, int64_t *last, sl_error *err) {
    static const char sql[] = "SELECT max(last, (SELECT coalesce(max(id), 0) FROM strikes))"
                              " FROM strike_ids";
    static const char sql_pg[] = "SELECT greatest(last, (SELECT coalesce(max(id), 0) FROM strikes))"
                                 " FROM strike_ids";
    sl_sql_stmt *st;
    SL_STMT_OR_RETURN(st, db, SL_DB_BY_ENGINE(db, sql, sql_pg), err);
    return sl_db_count(db, st, last, "reading the last strike id", err);
}

/* strikes.si_origin: the name of enum sl_si_source, from its one list
 * (strikelab/lists.h; the enum's values from pipeline.h, a header only: the
 * db links no pipeline), "none" for any other */
static const char *si_origin(int source) {
    static const char *const names[] = {SL_LIST_SI_SOURCE(SL_LIST_AT)};
    int n = (int)(sizeof names / sizeof names[0]);
    return source >= 0 && source < n && names[source] ? names[source] : "none";
}

int sl_db_strike_add(sl_db *db, int64_t trial_id, const sl_db_strike *s, int64_t *id,
                     sl_error *err) {
    static const char sql[] =
        "INSERT INTO strikes (trial_id, status, reason, foot, event_source, plate, onset,"
        " onset_frame, pre_impact_time, toe_off, stance_time, si, si_source, pattern, cop_onset,"
        " has_force, has_transient, body_weight_n, F_imp, t_imp, loading_rate, avg_loading_rate,"
        " active_peak, t_active, impulse_y, points_present, state, fit_rms_mm, excluded, label,"
        " si_sd, id, edited, si_origin, si_raw, si_lo, si_hi, gates, gate_text,"
        " velocity_resolved, accepted, foot_strike_angle_deg, file_event_onset)"
        " VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17,"
        " ?18, ?19, ?20, ?21, ?22, ?23, ?24, ?25, ?26, ?27, ?28, ?29, ?30, ?31, ?32, ?33, ?34,"
        " ?35, ?36, ?37, ?38, ?39, ?40, ?41, ?42, ?43)";
    if (!isfinite(s->onset))
        return sl_error_set(err, SL_EINVAL, "onset", "strike onset is not a number");
    int64_t new_id = s->id;
    int ret;
    if (new_id > 0) {
        int64_t last = 0;
        if ((ret = last_strike_id(db, &last, err)) != SL_OK)
            return ret;
        if (new_id > last)
            return sl_error_set(err, SL_EINVAL, "id", "strike id %lld was never given",
                                (long long)new_id);
    } else if ((ret = next_strike_id(db, &new_id, err)) != SL_OK) {
        return ret;
    }
    double state[NSTATE];
    memcpy(state, s->points, sizeof s->points);
    memcpy(state + 2 * SL_DB_NPOINT, s->velocities, sizeof s->velocities);
    sl_sql_stmt *st;
    SL_STMT_OR_RETURN(st, db, sql, err);
    int rc = sl_sql_bind_int64(st, 1, trial_id);
    SL_BIND(rc, sl_sql_bind_int64(st, 2, s->status));
    SL_BIND(rc, sl_db_bind_text(st, 3, s->reason));
    SL_BIND(rc, sl_sql_bind_int64(st, 4, s->foot < 0 ? -1 : s->foot ? 1 : 0));
    SL_BIND(rc, sl_sql_bind_int64(st, 5, s->event_source));
    SL_BIND(rc, sl_sql_bind_int64(st, 6, s->plate));
    SL_BIND(rc, sl_sql_bind_double(st, 7, s->onset));
    SL_BIND(rc, sl_sql_bind_int64(st, 8, s->onset_frame));
    SL_BIND(rc, sl_db_bind_real(st, 9, s->pre_impact_time));
    SL_BIND(rc, sl_db_bind_real(st, 10, s->toe_off));
    SL_BIND(rc, sl_db_bind_real(st, 11, s->stance_time));
    SL_BIND(rc, sl_db_bind_real(st, 12, s->si));
    SL_BIND(rc, sl_sql_bind_int64(st, 13, s->si_source));
    SL_BIND(rc, sl_db_bind_text(st, 14, s->pattern));
    SL_BIND(rc, sl_db_bind_real(st, 15, s->cop_onset));
    SL_BIND(rc, sl_sql_bind_int64(st, 16, s->has_force ? 1 : 0));
    SL_BIND(rc, sl_sql_bind_int64(st, 17, s->has_transient ? 1 : 0));
    SL_BIND(rc, sl_db_bind_real(st, 18, s->body_weight_n));
    SL_BIND(rc, sl_db_bind_real(st, 19, s->F_imp));
    SL_BIND(rc, sl_db_bind_real(st, 20, s->t_imp));
    SL_BIND(rc, sl_db_bind_real(st, 21, s->loading_rate));
    SL_BIND(rc, sl_db_bind_real(st, 22, s->avg_loading_rate));
    SL_BIND(rc, sl_db_bind_real(st, 23, s->active_peak));
    SL_BIND(rc, sl_db_bind_real(st, 24, s->t_active));
    SL_BIND(rc, sl_db_bind_real(st, 25, s->impulse_y));
    SL_BIND(rc, sl_sql_bind_int64(st, 26, (int64_t)s->points_present));
    SL_BIND(rc, sl_sql_bind_blob(st, 27, state, sizeof state));
    SL_BIND(rc, sl_db_bind_real(st, 28, s->fit_rms_mm));
    SL_BIND(rc, sl_sql_bind_int64(st, 29, s->excluded ? 1 : 0));
    SL_BIND(rc, sl_db_bind_text_or_null(st, 30, s->label));
    SL_BIND(rc, sl_db_bind_real(st, 31, s->si_sd));
    SL_BIND(rc, sl_sql_bind_int64(st, 32, new_id));
    SL_BIND(rc, sl_sql_bind_int64(st, 33, s->edited ? 1 : 0));
    SL_BIND(rc, sl_db_bind_text(st, 34, si_origin(s->si_source)));
    SL_BIND(rc, sl_db_bind_real(st, 35, s->si_raw));
    SL_BIND(rc, sl_db_bind_real(st, 36, s->si_lo));
    SL_BIND(rc, sl_db_bind_real(st, 37, s->si_hi));
    SL_BIND(rc, sl_sql_bind_int64(st, 38, (int64_t)s->gates));
    SL_BIND(rc, sl_db_bind_text(st, 39, s->gate_text ? s->gate_text : ""));
    SL_BIND(rc, s->velocity_resolved < 0 ? sl_sql_bind_null(st, 40)
                                         : sl_sql_bind_int64(st, 40, s->velocity_resolved ? 1 : 0));
    SL_BIND(rc, sl_sql_bind_int64(st, 41, s->accepted ? 1 : 0));
    SL_BIND(rc, sl_db_bind_real(st, 42, s->foot_strike_angle)); /* migration 17 */
    SL_BIND(rc, sl_db_bind_real(st, 43, s->file_event_onset));
    if (rc != SL_SQL_OK) {
        sl_db_done(st);
        return sl_db_fail(db, rc, "binding a strike", err);
    }
    ret = sl_db_exec_stmt(db, st, "storing a strike", err);
    if (ret == SL_DB_ECONFLICT)
        return sl_error_set(err, SL_EINVAL, "strike", "strike refused by the schema: %s",
                            sl_sql_errmsg(db->h));
    if (ret != SL_OK)
        return ret;
    int64_t sid = new_id;
    if (id)
        *id = sid;
    for (int v = 0; v < SL_DB_NVARIANT; v++)
        if ((ret = add_indicators(db, sid, v, &s->ind[v], err)) != SL_OK)
            return ret;
    return SL_OK;
}

int sl_db_strike_delete_trial(sl_db *db, int64_t trial_id, sl_error *err) {
    static const char sql[] = "DELETE FROM strikes WHERE trial_id = ?1";
    sl_sql_stmt *st;
    SL_STMT_OR_RETURN(st, db, sql, err);
    int rc = sl_sql_bind_int64(st, 1, trial_id);
    SL_BIND_CHECK(rc, st, db, err);
    return sl_db_exec_stmt(db, st, "deleting strikes", err);
}

#define STRIKE_COLS_WITH(tags)                                                                     \
    "SELECT k.id, k.trial_id, k.status, k.reason, k.foot, k.event_source, k.plate, k.onset,"       \
    " k.onset_frame, k.pre_impact_time, k.toe_off, k.stance_time, k.si, k.si_source,"              \
    " k.pattern, k.cop_onset, k.has_force, k.has_transient, k.body_weight_n, k.F_imp,"             \
    " k.t_imp, k.loading_rate, k.avg_loading_rate, k.active_peak, k.t_active, k.impulse_y,"        \
    " k.points_present, k.fit_rms_mm, k.excluded, k.label, t.subject_id, s.code,"                  \
    " t.condition, t.created, coalesce(k.label, k.pattern), k.state, k.si_sd, t.footwear,"          \
    tags ", k.edited, k.si_raw, k.si_lo, k.si_hi, k.gates, k.gate_text, k.velocity_resolved,"   \
    " k.accepted, k.foot_strike_angle_deg, k.file_event_onset"
/* the trial's tags in order, comma-separated (NULL: none) */
#define TAGS_SQLITE                                                                                \
    " (SELECT group_concat(tag, ',') FROM (SELECT tag FROM trial_tags g"                           \
    " WHERE g.trial_id = k.trial_id ORDER BY tag))"
#define TAGS_PG " (SELECT string_agg(tag, ',' ORDER BY tag) FROM trial_tags g WHERE g.trial_id = k.trial_id)"
#define STRIKE_COLS STRIKE_COLS_WITH(TAGS_SQLITE)
#define STRIKE_COLS_PG STRIKE_COLS_WITH(TAGS_PG)
#define STRIKE_JOIN " JOIN trials t ON t.id = k.trial_id JOIN subjects s ON s.id = t.subject_id"
/* a strike's indicators: its id, then what indicators_row reads */
#define IND_COLS                                                                                   \
    "SELECT i.strike_id, i.variant, i.ok, i.reason, i.T, i.Tc, i.xi, i.m_eff, i.chi, i.mu_c,"      \
    " i.Tc_tilde, i.vq_t, i.vq_n, i.imp_t, i.imp_n, i.meff_tt, i.meff_tn, i.meff_nt, i.meff_nn,"   \
    " i.T_plus, i.l1, i.beta, i.upper_body_estimated, i.tc_lo, i.tc_hi, i.meff_lo, i.meff_hi,"    \
    " i.muc_lo, i.muc_hi"
#define STRIKE_SELECT STRIKE_COLS " FROM strikes k" STRIKE_JOIN
#define STRIKE_SELECT_PG STRIKE_COLS_PG " FROM strikes k" STRIKE_JOIN

/* The filtered listing and its count are assembled from constant fragments,
 * one per filter present, so SQLite plans each combination with its indexes
 * (a "?1 IS NULL OR ..." form would scan and join every strike). Values are
 * bound by name. */
enum {
    F_SUBJECT = 1u << 0,
    F_TRIAL = 1u << 1,
    F_PATTERN = 1u << 2,
    F_CONDITION = 1u << 3,
    F_TAG = 1u << 4,
    F_FROM = 1u << 5,
    F_TO = 1u << 6,
    F_FOOT = 1u << 7,
    F_EXCLUDED = 1u << 8,
    F_NEEDS_TRIAL = F_SUBJECT | F_CONDITION | F_TAG | F_FROM | F_TO,
    K_SORT_SHIFT = 9,
    K_DESC = 1u << 13,
    K_COUNT = 1u << 14,
    K_IND = 1u << 15, /* the indicators of the page's strikes, in one query */
    K_LATERAL = 1u << 16, /* ... read strike by strike (a small page) */
    K_PG = 1u << 29, /* the PostgreSQL text */
    K_STRIKES = 1u << 30
};

static const char *const fragments[] = {
    " AND t.subject_id = :subject",
    " AND k.trial_id = :trial",
    " AND coalesce(k.label, k.pattern) = :pattern",
    " AND t.condition = :condition",
    " AND EXISTS (SELECT 1 FROM trial_tags g WHERE g.trial_id = k.trial_id AND g.tag = :tag)",
    " AND t.created >= :from",
    " AND substr(t.created, 1, length(:to)) <= :to",
    " AND k.foot = :foot",
    " AND k.excluded = :excluded",
};

static const char *const orders[][2] = {
    {"k.id", "k.id DESC"},
    {"k.trial_id, k.onset, k.id", "k.trial_id DESC, k.onset DESC, k.id DESC"},
    /* NULLs first going up, last going down: SQLite's default, spelled out
     * for PostgreSQL (whose default is the other way round) */
    {"k.si NULLS FIRST, k.id", "k.si DESC NULLS LAST, k.id DESC"},
    {"t.created, k.id", "t.created DESC, k.id DESC"},
    {"s.code, k.id", "s.code DESC, k.id DESC"},
    {"coalesce(k.label, k.pattern), k.id", "coalesce(k.label, k.pattern) DESC, k.id DESC"},
    {"k.foot, k.id", "k.foot DESC, k.id DESC"},
};
static const char *const sort_names[] = {"id",      "onset",   "si",  "created",
                                         "subject", "pattern", "foot"};
#define NSORT ((int)(sizeof sort_names / sizeof sort_names[0]))

static void put(char *buf, size_t n, size_t *len, const char *s) {
    size_t k = strlen(s);
    if (*len + k + 1 > n)
        k = n - *len - 1; /* cannot happen: the longest text is < 2 kB */
    memcpy(buf + *len, s, k);
    *len += k;
    buf[*len] = '\0';
}

static void build_list(char *buf, size_t n, uint32_t key) {
    size_t len = 0;
    buf[0] = '\0';
    int count = (key & K_COUNT) != 0, ind = (key & K_IND) != 0;
    int lateral = ind && (key & K_LATERAL);
    if (ind) /* the page's strikes as a subquery (PostgreSQL only) */
        put(buf, n, &len,
            lateral ? IND_COLS " FROM (SELECT k.id"
                    : IND_COLS " FROM indicators i WHERE i.strike_id IN (SELECT k.id");
    put(buf, n, &len,
        ind                  ? " FROM strikes k"
        : count              ? "SELECT count(*) FROM strikes k"
        : (key & K_PG) != 0 ? STRIKE_COLS_PG " FROM strikes k"
                             : STRIKE_COLS " FROM strikes k");
    if (!count || (key & F_NEEDS_TRIAL))
        put(buf, n, &len, STRIKE_JOIN);
    put(buf, n, &len, " WHERE 1 = 1");
    for (int f = 0; f < 9; f++)
        if (key & (1u << f))
            put(buf, n, &len, fragments[f]);
    if (!count) {
        int sort = (int)((key >> K_SORT_SHIFT) & 15u);
        put(buf, n, &len, " ORDER BY ");
        put(buf, n, &len, orders[sort < NSORT ? sort : 0][(key & K_DESC) ? 1 : 0]);
        put(buf, n, &len, " LIMIT :limit OFFSET :offset");
    }
    /* a small page's: each strike's rows by the primary key; with the
     * page's size unknown (a generic plan) PostgreSQL would otherwise hash
     * the whole table (0.27 against 0.05 ms for a page of one); OFFSET 0
     * keeps the lateral subquery from being merged into a join it plans
     * that way */
    if (lateral)
        put(buf, n, &len,
            ") p CROSS JOIN LATERAL (SELECT * FROM indicators i WHERE i.strike_id = p.id"
            " OFFSET 0) i ORDER BY i.strike_id, i.variant");
    else if (ind)
        put(buf, n, &len, ") ORDER BY i.strike_id, i.variant");
}

/* One variant's indicators from columns first..first+27 of st (IND_COLS
 * after the strike id): variant, ok, reason, the numbers, the estimated upper body. */
static void indicators_row(sl_sql_stmt *st, int first, sl_db_strike *s, char reasons[][160]) {
    int v = sl_db_col_int(st, first);
    if (v < 0 || v >= SL_DB_NVARIANT)
        return;
    sl_db_indicators *d = &s->ind[v];
    d->ok = sl_db_col_int(st, first + 1);
    const char *why = sl_db_col_text(st, first + 2);
    size_t n = strnlen(why, 159);
    memcpy(reasons[v], why, n);
    reasons[v][n] = '\0';
    d->reason = reasons[v];
        double *dst[] = {&d->T,
                         &d->Tc,
                         &d->xi,
                         &d->m_eff,
                         &d->chi,
                         &d->mu_c,
                         &d->Tc_tilde,
                         &d->v_Q[0],
                         &d->v_Q[1],
                         &d->impulse[0],
                         &d->impulse[1],
                         &d->M_eff_v[0][0],
                         &d->M_eff_v[0][1],
                         &d->M_eff_v[1][0],
                         &d->M_eff_v[1][1],
                         &d->T_plus,
                         &d->l1,
                         &d->beta};
        for (int i = 0; i < (int)(sizeof dst / sizeof dst[0]); i++)
            *dst[i] = sl_db_col_real(st, first + 3 + i);
        int c = first + 3 + (int)(sizeof dst / sizeof dst[0]);
        d->upper_body_estimated = sl_db_col_int(st, c);
        for (int i = 0; i < 6; i++)
            d->range[i / 2][i % 2] = sl_db_col_real(st, c + 1 + i);
}

/* One strike's indicators (sl_db_strike_get). */
static int read_indicators(sl_db *db, sl_db_strike *s, char reasons[][160], sl_error *err) {
    static const char sql[] = IND_COLS " FROM indicators i WHERE i.strike_id = ?1";
    sl_sql_stmt *st;
    SL_STMT_OR_RETURN(st, db, sql, err);
    int rc = sl_sql_bind_int64(st, 1, s->id);
    SL_BIND_CHECK(rc, st, db, err);
    while ((rc = sl_sql_step(st)) == SL_SQL_ROW)
        indicators_row(st, 1, s, reasons);
    int ret = rc == SL_SQL_DONE ? SL_OK : sl_db_fail(db, rc, "reading indicators", err);
    sl_db_done(st);
    return ret;
}

/* The indicators of a listing's page, read with one query (K_IND) before
 * its strikes: one round trip instead of one per strike on PostgreSQL.
 * Rows in strike id order; a strike's are found by binary search. */
typedef struct {
    int64_t strike_id;
    sl_db_strike s; /* only ind[] is used: its reason pointers are not (rows move) */
    char reasons[SL_DB_NVARIANT][160];
} page_ind;

typedef struct {
    page_ind *rows;
    size_t n, cap;
} page_inds;

static int page_inds_read(sl_db *db, sl_sql_stmt *st, page_inds *p, sl_error *err) {
    int rc, ret = SL_OK;
    while ((rc = sl_sql_step(st)) == SL_SQL_ROW) {
        int64_t id = sl_sql_col_int64(st, 0);
        if (!p->n || p->rows[p->n - 1].strike_id != id) {
            if (p->n == p->cap) {
                size_t cap = p->cap ? 2 * p->cap : 64;
                page_ind *r = realloc(p->rows, cap * sizeof *r);
                if (!r) {
                    ret = sl_error_set(err, SL_ENOMEM, "", "out of memory");
                    break;
                }
                p->rows = r;
                p->cap = cap;
            }
            page_ind *r = &p->rows[p->n++];
            memset(r, 0, sizeof *r);
            r->strike_id = id;
            for (int v = 0; v < SL_DB_NVARIANT; v++)
                r->s.ind[v].reason = "";
        }
        page_ind *r = &p->rows[p->n - 1];
        indicators_row(st, 1, &r->s, r->reasons);
    }
    if (ret == SL_OK && rc != SL_SQL_DONE)
        ret = sl_db_fail(db, rc, "reading indicators", err);
    sl_db_done(st);
    return ret;
}

/* Copy the page's indicators of strike s->id into s (reasons into reasons). */
static void page_inds_get(const page_inds *p, sl_db_strike *s, char reasons[][160]) {
    size_t lo = 0, hi = p->n;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (p->rows[mid].strike_id < s->id)
            lo = mid + 1;
        else
            hi = mid;
    }
    if (lo == p->n || p->rows[lo].strike_id != s->id)
        return;
    const page_ind *r = &p->rows[lo];
    for (int v = 0; v < SL_DB_NVARIANT; v++) {
        s->ind[v] = r->s.ind[v];
        memcpy(reasons[v], r->reasons[v], sizeof r->reasons[v]);
        s->ind[v].reason = reasons[v]; /* "" for a variant without a row, as before */
    }
}

static int each_row(sl_db *db, sl_sql_stmt *st, int want_ind, const page_inds *page,
                    sl_db_strike_cb cb, void *ctx, int *nrows, sl_error *err) {
    int rc, ret = SL_OK;
    *nrows = 0;
    while ((rc = sl_sql_step(st)) == SL_SQL_ROW) {
        sl_db_strike s;
        char reasons[SL_DB_NVARIANT][160];
        memset(&s, 0, sizeof s);
        s.id = sl_sql_col_int64(st, 0);
        s.trial_id = sl_sql_col_int64(st, 1);
        s.status = sl_db_col_int(st, 2);
        s.reason = sl_db_col_text(st, 3);
        s.foot = sl_db_col_int(st, 4);
        s.event_source = sl_db_col_int(st, 5);
        s.plate = sl_db_col_int(st, 6);
        s.onset = sl_sql_col_double(st, 7);
        s.onset_frame = sl_sql_col_int64(st, 8);
        s.pre_impact_time = sl_db_col_real(st, 9);
        s.toe_off = sl_db_col_real(st, 10);
        s.stance_time = sl_db_col_real(st, 11);
        s.si = sl_db_col_real(st, 12);
        s.si_source = sl_db_col_int(st, 13);
        s.pattern = sl_db_col_text(st, 14);
        s.cop_onset = sl_db_col_real(st, 15);
        s.si_sd = sl_db_col_real(st, 36);
        s.has_force = sl_db_col_int(st, 16);
        s.has_transient = sl_db_col_int(st, 17);
        s.body_weight_n = sl_db_col_real(st, 18);
        s.F_imp = sl_db_col_real(st, 19);
        s.t_imp = sl_db_col_real(st, 20);
        s.loading_rate = sl_db_col_real(st, 21);
        s.avg_loading_rate = sl_db_col_real(st, 22);
        s.active_peak = sl_db_col_real(st, 23);
        s.t_active = sl_db_col_real(st, 24);
        s.impulse_y = sl_db_col_real(st, 25);
        s.points_present = (unsigned)sl_sql_col_int64(st, 26);
        s.fit_rms_mm = sl_db_col_real(st, 27);
        s.excluded = sl_db_col_int(st, 28);
        s.label = sl_sql_col_type(st, 29) == SL_SQL_NULL ? NULL : sl_db_col_text(st, 29);
        s.subject_id = sl_sql_col_int64(st, 30);
        s.subject_code = sl_db_col_text(st, 31);
        s.condition = sl_db_col_text(st, 32);
        s.created = sl_db_col_text(st, 33);
        s.effective_pattern = sl_db_col_text(st, 34);
        s.footwear = sl_db_col_text(st, 37);
        s.tags = sl_db_col_text(st, 38);
        const void *blob = sl_sql_col_blob(st, 35);
        if (blob && sl_sql_col_bytes(st, 35) == (int)(NSTATE * sizeof(double))) {
            double state[NSTATE];
            memcpy(state, blob, sizeof state);
            memcpy(s.points, state, sizeof s.points);
            memcpy(s.velocities, state + 2 * SL_DB_NPOINT, sizeof s.velocities);
            s.has_state = 1;
        }
        s.edited = sl_db_col_int(st, 39);
        s.si_raw = sl_db_col_real(st, 40);
        s.si_lo = sl_db_col_real(st, 41);
        s.si_hi = sl_db_col_real(st, 42);
        s.gates = (unsigned)sl_sql_col_int64(st, 43);
        s.gate_text = sl_db_col_text(st, 44);
        s.velocity_resolved = sl_sql_col_type(st, 45) == SL_SQL_NULL ? -1 : sl_db_col_int(st, 45);
        s.accepted = sl_db_col_int(st, 46);
        s.foot_strike_angle = sl_db_col_real(st, 47); /* NULL (NaN): stored before migration 17 */
        s.file_event_onset = sl_db_col_real(st, 48);
        for (int v = 0; v < SL_DB_NVARIANT; v++)
            s.ind[v].reason = "";
        if (want_ind && page)
            page_inds_get(page, &s, reasons);
        else if (want_ind && (ret = read_indicators(db, &s, reasons, err)) != SL_OK)
            break;
        ++*nrows;
        if ((ret = cb(ctx, &s)) != 0)
            break;
    }
    if (ret == SL_OK && rc != SL_SQL_DONE)
        ret = sl_db_fail(db, rc, "reading strikes", err);
    sl_db_done(st);
    return ret;
}

int sl_db_strike_get(sl_db *db, int64_t id, sl_db_strike_cb cb, void *ctx, sl_error *err) {
    static const char sql[] = STRIKE_SELECT " WHERE k.id = ?1";
    static const char sql_pg[] = STRIKE_SELECT_PG " WHERE k.id = ?1";
    sl_sql_stmt *st;
    SL_STMT_OR_RETURN(st, db, SL_DB_BY_ENGINE(db, sql, sql_pg), err);
    int rc = sl_sql_bind_int64(st, 1, id);
    SL_BIND_CHECK(rc, st, db, err);
    int n, ret = each_row(db, st, 1, NULL, cb, ctx, &n, err);
    if (ret == SL_OK && n == 0)
        return sl_error_set(err, SL_ENOTFOUND, "id", "no strike %lld", (long long)id);
    return ret;
}

static uint32_t filter_mask(const sl_db_strike_filter *f) {
    uint32_t m = 0;
    m |= f->subject_id ? F_SUBJECT : 0;
    m |= f->trial_id ? F_TRIAL : 0;
    m |= f->pattern ? F_PATTERN : 0;
    m |= f->condition ? F_CONDITION : 0;
    m |= f->tag ? F_TAG : 0;
    m |= f->from ? F_FROM : 0;
    m |= f->to ? F_TO : 0;
    m |= f->foot >= 0 ? F_FOOT : 0;
    m |= f->excluded != 2 ? F_EXCLUDED : 0;
    return m;
}

static int bind_filter(sl_sql_stmt *st, const sl_db_strike_filter *f) {
    int rc = sl_db_bind_named_int64(st, ":subject", f->subject_id);
    SL_BIND(rc, sl_db_bind_named_int64(st, ":trial", f->trial_id));
    SL_BIND(rc, sl_db_bind_named_text(st, ":pattern", f->pattern));
    SL_BIND(rc, sl_db_bind_named_text(st, ":condition", f->condition));
    SL_BIND(rc, sl_db_bind_named_text(st, ":tag", f->tag));
    SL_BIND(rc, sl_db_bind_named_text(st, ":from", f->from));
    SL_BIND(rc, sl_db_bind_named_text(st, ":to", f->to));
    SL_BIND(rc, sl_db_bind_named_int64(st, ":foot", f->foot));
    SL_BIND(rc, sl_db_bind_named_int64(st, ":excluded",
                                       f->excluded < 0 || f->excluded > 1 ? 0 : f->excluded));
    return rc;
}

/* A page of at most SMALL_PAGE strikes, on PostgreSQL, in the listing's
 * own snapshot or the request's (sl_db_read_hold: a read that ends with
 * the request): its statements are planned once per connection
 * (plan_cache_mode force_generic_plan, SET LOCAL, so for this transaction
 * only). With LIMIT and OFFSET parameters PostgreSQL otherwise plans the
 * page anew at every run (its generic plan's guess of a tenth of the rows
 * never looks cheaper than a plan for LIMIT 1): 0.2-0.4 ms of planning for
 * 0.05-0.3 ms of execution. A larger page keeps plans made for its size. */
#define SMALL_PAGE 100
static int strike_list_snapshot(sl_db *db, const sl_db_strike_filter *f, int64_t *total,
                                int generic, sl_db_strike_cb cb, void *ctx, sl_error *err) {
    static const char sql_generic[] = "SET LOCAL plan_cache_mode = force_generic_plan";
    int sort = 0;
    if (f->sort) {
        for (sort = 0; sort < NSORT && strcmp(f->sort, sort_names[sort]); sort++)
            ;
        if (sort == NSORT)
            return sl_error_set(err, SL_EINVAL, "sort",
                                "sort must be id, onset, si, created, subject, pattern or foot");
    }
    int pg = sl_sql_engine(db->h) == SL_SQL_POSTGRES;
    uint32_t mask = filter_mask(f) | (pg ? K_PG : 0);
    uint32_t key = K_STRIKES | mask | ((uint32_t)sort << K_SORT_SHIFT) | (f->desc ? K_DESC : 0);
    int64_t limit = f->limit > 0 ? f->limit : SL_DB_NO_LIMIT;
    /* On PostgreSQL the page's indicators are read by one query, not one
     * per strike, and every statement of the listing is sent before the
     * first is read (sl_sql_send): the snapshot's BEGIN, the plan mode,
     * the count, the indicators and the page travel in one round trip.
     * SQLite reads each strike's in-process, which is as fast, and faster
     * for small pages (measured: docs/deploy.md). */
    int by_page = f->want_indicators && pg;
    int small = pg && f->limit > 0 && f->limit <= SMALL_PAGE;
    generic = generic && small;
    sl_sql_stmt *gen = NULL, *count = NULL, *ind = NULL, *st = NULL;
    page_inds page = {0};
    int rc = SL_SQL_OK, ret = SL_OK;
    if (generic && pg) {
        if (!(gen = sl_db_stmt(db, sql_generic, err)))
            return err ? err->code : SL_EIO;
        rc = sl_sql_send(gen);
    }
    if (rc == SL_SQL_OK && total) {
        if (!(count = sl_db_stmt_dyn(db, K_STRIKES | K_COUNT | mask, build_list, err)))
            ret = err ? err->code : SL_EIO;
        else if ((rc = bind_filter(count, f)) == SL_SQL_OK)
            rc = sl_sql_send(count);
    }
    if (ret == SL_OK && rc == SL_SQL_OK && by_page) {
        if (!(ind = sl_db_stmt_dyn(db, key | K_IND | (small ? K_LATERAL : 0), build_list, err))) {
            ret = err ? err->code : SL_EIO;
        } else {
            rc = bind_filter(ind, f);
            SL_BIND(rc, sl_db_bind_named_int64(ind, ":limit", limit));
            SL_BIND(rc, sl_db_bind_named_int64(ind, ":offset", f->offset));
            SL_BIND(rc, sl_sql_send(ind));
        }
    }
    if (ret == SL_OK && rc == SL_SQL_OK) {
        if (!(st = sl_db_stmt_dyn(db, key, build_list, err))) {
            ret = err ? err->code : SL_EIO;
        } else {
            rc = bind_filter(st, f);
            SL_BIND(rc, sl_db_bind_named_int64(st, ":limit", limit));
            SL_BIND(rc, sl_db_bind_named_int64(st, ":offset", f->offset));
            SL_BIND(rc, sl_sql_send(st));
        }
    }
    if (ret == SL_OK && rc != SL_SQL_OK)
        ret = sl_db_fail(db, rc, "binding", err);
    if (ret == SL_OK && gen) {
        if ((rc = sl_sql_step(gen)) != SL_SQL_DONE)
            ret = sl_db_fail(db, rc, "setting the plan mode", err);
    }
    sl_db_done(gen);
    if (ret == SL_OK && count) {
        ret = sl_db_count(db, count, total, "counting strikes", err);
        count = NULL; /* sl_db_count resets it */
    }
    sl_db_done(count);
    if (ret == SL_OK && ind) {
        ret = page_inds_read(db, ind, &page, err);
        ind = NULL; /* page_inds_read resets it */
    }
    sl_db_done(ind);
    if (ret == SL_OK && st) {
        int n;
        ret = each_row(db, st, f->want_indicators, by_page ? &page : NULL, cb, ctx, &n, err);
        st = NULL; /* each_row resets it */
    }
    sl_db_done(st);
    free(page.rows);
    return ret;
}

int sl_db_strike_list(sl_db *db, const sl_db_strike_filter *f, int64_t *total, sl_db_strike_cb cb,
                      void *ctx, sl_error *err) {
    int started, ret = sl_db_read_begin(db, &started, err);
    if (ret != SL_OK)
        return ret;
    return sl_db_read_end(db, started,
                          strike_list_snapshot(db, f, total, started || db->held, cb, ctx,
                                               err));
}

int sl_db_strike_patch(sl_db *db, int64_t id, int excluded, int set_label, const char *label,
                       sl_error *err) {
    static const char sql[] =
        "UPDATE strikes SET excluded = CASE WHEN ?2 < 0 THEN excluded ELSE ?2 END,"
        " label = CASE WHEN ?3 = 1 THEN ?4 ELSE label END WHERE id = ?1";
    sl_sql_stmt *st;
    SL_STMT_OR_RETURN(st, db, sql, err);
    int rc = sl_sql_bind_int64(st, 1, id);
    SL_BIND(rc, sl_sql_bind_int64(st, 2, excluded < 0 ? -1 : excluded ? 1 : 0));
    SL_BIND(rc, sl_sql_bind_int64(st, 3, set_label ? 1 : 0));
    SL_BIND(rc, sl_db_bind_text_or_null(st, 4, label));
    SL_BIND_CHECK(rc, st, db, err);
    int ret = sl_db_exec_stmt(db, st, "changing a strike", err);
    if (ret == SL_DB_ECONFLICT)
        return sl_error_set(err, SL_EINVAL, "label", "label must be RFS, MFS, FFS or null");
    if (ret == SL_OK && sl_sql_changes(db->h) == 0)
        return sl_error_set(err, SL_ENOTFOUND, "id", "no strike %lld", (long long)id);
    return ret;
}
