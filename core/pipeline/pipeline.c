/* pipeline.c: from an sl_trial to analysed strikes (trials.md, steps 1-6):
 * axes, marker map and gap filling, the kinematic-consistency fit, contact
 * events (force threshold, O'Connor foot velocity), pre-impact state from
 * data before onset only, strike index from the centre of pressure, force
 * indices, and the indicators of every model variant. docs/pipeline.md. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "contacts.h"
#include "events.h"
#include "pipeline_internal.h"
#include "strikelab/jc.h"
#include "strikelab/runner.h"

/* A trial whose kinematic fit leaves more than this RMS residual (mm) is
 * flagged: its points do not fit the model's lengths (docs/pipeline.md). */
#define SL_FIT_WARN_MM 20.0
#include "strikelab/filter.h"

#define MAX_EVENTS 512

static const char *const variant_names[SL_NVARIANT] = {"full", "hat", "4seg", "3seg", "2seg"};

const char *sl_pipeline_variant_name(int v) {
    return v >= 0 && v < SL_NVARIANT ? variant_names[v] : NULL;
}

const char *sl_strike_status_name(int status) {
    static const char *const n[] = {"ok",   "no_si",         "off_plate",    "gap",
                                    "edge", "no_kinematics", "foot_unknown", "model",
                                    "walking"};
    return status >= 0 && status < (int)(sizeof n / sizeof n[0]) ? n[status] : "unknown";
}

void sl_pipeline_options_default(sl_pipeline_options *o) {
    memset(o, 0, sizeof *o);
    o->kin_cutoff_hz = 10.0;
    o->force_cutoff_hz = 50.0;
    o->filter_order = 4;
    o->force_threshold_n = 20.0;
    o->min_stance_s = 0.08;
    o->max_stance_s = 3.0;
    o->belt_speed = NAN;
    o->vertical_axis = -1;
    o->progression_axis = -1;
    o->progression_sign = 0;
    o->stated_si = NAN;
    o->velocity_method = SL_VEL_PREWINDOW;
    o->vel_window_s = 0.15;
    o->kinematic_fit = 1;
    o->max_gap_s = 0.1;
    o->foot_vel_threshold = 0.2;
    o->kinematic_si = SL_KSI_AUTO;
}

void sl_analysis_init(sl_analysis *a) {
    memset(a, 0, sizeof *a);
}

void sl_analysis_free(sl_analysis *a) {
    if (!a)
        return;
    free(a->strikes);
    a->strikes = NULL;
    a->nstrikes = 0;
}

int sl_analysis_add_input(sl_analysis *a, const char *name, const uint8_t *data, size_t n,
                          sl_error *err) {
    if (a->ninputs >= SL_MAX_INPUTS)
        return sl_error_set(err, SL_ERANGE, "files", "at most %d files make one trial",
                            SL_MAX_INPUTS);
    snprintf(a->input_name[a->ninputs], sizeof a->input_name[0], "%s", name ? name : "");
    sl_sha256_hex(a->input_sha256[a->ninputs], data, n);
    a->ninputs++;
    return SL_OK;
}

/* ---- helpers ------------------------------------------------------------- */

static void note(char *buf, size_t n, const char *msg) {
    size_t l = strlen(buf);
    if (l + 3 < n)
        snprintf(buf + l, n - l, "%s%s", l ? "; " : "", msg);
}

/* fill NaN runs of at most maxgap samples inside x[0..n-1] (stride) by
 * linear interpolation; returns the number of samples filled, and sets
 * *any_valid */
static size_t fill_gaps(double *x, size_t stride, size_t n, size_t maxgap, int *any_valid) {
    size_t filled = 0, i = 0, last = (size_t)-1;
    *any_valid = 0;
    while (i < n) {
        if (!isnan(x[i * stride])) {
            *any_valid = 1;
            last = i++;
            continue;
        }
        size_t j = i;
        while (j < n && isnan(x[j * stride]))
            j++;
        if (last != (size_t)-1 && j < n && j - i <= maxgap) {
            double a = x[last * stride], b = x[j * stride];
            for (size_t k = i; k < j; k++)
                x[k * stride] = a + (b - a) * (double)(k - last) / (double)(j - last);
            filled += j - i;
        }
        i = j;
    }
    return filled;
}

/* ---- kinematic-consistency fit -------------------------------------------- */

/* Fit hip position and segment angles (model lengths) to the present points
 * of one frame by Gauss-Newton; out gets the fitted points (NaN for points
 * not fitted), res2 the squared residual per point (m^2). Returns the
 * number of points fitted (0: nothing fitted, out = meas). */
static int fit_frame(const sl_model *m, const double meas[SL_NPOINT][2], unsigned present,
                     double out[SL_NPOINT][2], double res2[SL_NPOINT]) {
    int fitted_seg[SL_NSEG], nfs = 0, col[SL_NSEG];
    unsigned reach = 0;
    for (int p = 0; p < SL_NPOINT; p++) {
        out[p][0] = out[p][1] = NAN;
        res2[p] = NAN;
    }
    if (!(present & (1u << SL_P_HIP)))
        return 0;
    reach = 1u << SL_P_HIP;
    /* segments in an order where the proximal point is already reached
     * (the model table lists parents first) */
    for (int pass = 0; pass < 3; pass++)
        for (int s = 0; s < SL_NSEG; s++) {
            int pr = m->proximal[s], di = m->distal[s];
            if ((reach & (1u << pr)) && !(reach & (1u << di)) && (present & (1u << di))) {
                reach |= 1u << di;
                fitted_seg[nfs++] = s;
            }
        }
    double th[SL_NSEG], hip[2] = {meas[SL_P_HIP][0], meas[SL_P_HIP][1]};
    int seg_of_distal[SL_NPOINT];
    for (int p = 0; p < SL_NPOINT; p++)
        seg_of_distal[p] = -1;
    for (int k = 0; k < nfs; k++) {
        int s = fitted_seg[k];
        th[k] = atan2(meas[m->distal[s]][1] - meas[m->proximal[s]][1],
                      meas[m->distal[s]][0] - meas[m->proximal[s]][0]);
        seg_of_distal[m->distal[s]] = k;
        col[k] = 2 + k;
    }
    int nq = 2 + nfs;
    double cs[SL_NSEG], sn[SL_NSEG];
    for (int it = 0; it < 4; it++) {
        /* forward kinematics */
        double pos[SL_NPOINT][2];
        pos[SL_P_HIP][0] = hip[0];
        pos[SL_P_HIP][1] = hip[1];
        for (int k = 0; k < nfs; k++) {
            int s = fitted_seg[k];
            double L = m->seg[s].length;
            cs[k] = cos(th[k]);
            sn[k] = sin(th[k]);
            pos[m->distal[s]][0] = pos[m->proximal[s]][0] + L * cs[k];
            pos[m->distal[s]][1] = pos[m->proximal[s]][1] + L * sn[k];
        }
        double JtJ[SL_MAX_DOF][SL_MAX_DOF], g[SL_MAX_DOF];
        memset(JtJ, 0, sizeof JtJ);
        memset(g, 0, sizeof g);
        for (int p = 0; p < SL_NPOINT; p++) {
            if (!(reach & (1u << p)))
                continue;
            double r[2] = {meas[p][0] - pos[p][0], meas[p][1] - pos[p][1]};
            res2[p] = r[0] * r[0] + r[1] * r[1];
            /* Jacobian columns: hip x, hip y, then the segments on the path */
            double J[2][SL_MAX_DOF];
            int cols[SL_MAX_DOF], nc = 0;
            J[0][nc] = 1, J[1][nc] = 0, cols[nc++] = 0;
            J[0][nc] = 0, J[1][nc] = 1, cols[nc++] = 1;
            for (int q = p; q != SL_P_HIP && seg_of_distal[q] >= 0;) {
                int k = seg_of_distal[q], s = fitted_seg[k];
                double L = m->seg[s].length;
                J[0][nc] = -L * sn[k];
                J[1][nc] = L * cs[k];
                cols[nc++] = col[k];
                q = m->proximal[s];
            }
            for (int a = 0; a < nc; a++) {
                g[cols[a]] += J[0][a] * r[0] + J[1][a] * r[1];
                for (int b = 0; b < nc; b++)
                    JtJ[cols[a]][cols[b]] += J[0][a] * J[0][b] + J[1][a] * J[1][b];
            }
        }
        for (int p = 0; p < SL_NPOINT; p++)
            if (reach & (1u << p)) {
                out[p][0] = pos[p][0];
                out[p][1] = pos[p][1];
            }
        if (it == 3)
            break;
        for (int a = 0; a < nq; a++)
            JtJ[a][a] += 1e-12;
        if (sl_linalg_cholesky(JtJ, nq))
            break;
        sl_linalg_cholesky_solve(JtJ, nq, g);
        double step = 0;
        hip[0] += g[0];
        hip[1] += g[1];
        for (int k = 0; k < nfs; k++) {
            th[k] += g[2 + k];
            step += fabs(g[2 + k]);
        }
        step += fabs(g[0]) + fabs(g[1]);
        if (step < 1e-7)
            it = 2; /* converged (0.1 um / urad): one more pass refreshes out and res2 */
    }
    return nfs + 1;
}

/* ---- the analysis -------------------------------------------------------------- */

typedef struct ctx {
    const sl_trial *t;
    const sl_model *m;
    sl_pipeline_options o;
    size_t nf;
    double rate;
    double *S;        /* [nf][13][2] sagittal, lab frame, gap-filled, NaN missing */
    unsigned present; /* points with data */
    int vaxis, paxis, psign, laxis;
    double belt;
    double *work;
    size_t nwork;
    double *naive; /* [nf][13][2][2] pos and vel (naive method), or NULL */
    double res_sum[SL_NPOINT];
    long res_n[SL_NPOINT];
    int stationary; /* the hip hardly travels: a treadmill */
} ctx;

static double *S_at(const ctx *c, size_t f, int p) {
    return c->S + (f * SL_NPOINT + (size_t)p) * 2;
}

/* The first and last of nf frames in which point p is present (f0 = nf,
 * f1 = 0 when it never is). */
static void present_span(const double *P3, size_t nf, int p, size_t *f0, size_t *f1) {
    *f0 = nf;
    *f1 = 0;
    for (size_t f = 0; f < nf; f++)
        if (!isnan(P3[(f * SL_NPOINT + (size_t)p) * 3])) {
            if (*f0 == nf)
                *f0 = f;
            *f1 = f;
        }
}

static int pick_axes(ctx *c, const double *P3, sl_analysis *a) {
    const sl_trial *t = c->t;
    int v = c->o.vertical_axis >= 0 ? c->o.vertical_axis : t->vertical_axis;
    if (v < 0 || v > 2)
        v = 2;
    c->vaxis = v;
    int h[2], nh = 0;
    for (int k = 0; k < 3; k++)
        if (k != v)
            h[nh++] = k;
    a->axes_detected = 0;
    if (c->o.progression_axis >= 0 && c->o.progression_axis != v) {
        c->paxis = c->o.progression_axis;
    } else {
        a->axes_detected = 1;
        /* hip (or any mapped point) displacement, else the spread */
        static const int pref[] = {SL_P_HIP, SL_P_SHOULDER, SL_P_ANKLE_R, SL_P_ANKLE_L};
        int p = -1;
        for (size_t k = 0; k < 4 && p < 0; k++)
            if (c->present & (1u << pref[k]))
                p = pref[k];
        double disp[2] = {0, 0}, var[2] = {0, 0};
        if (p >= 0) {
            size_t f0, f1;
            present_span(P3, c->nf, p, &f0, &f1);
            if (f0 < f1)
                for (int k = 0; k < 2; k++)
                    disp[k] = P3[(f1 * SL_NPOINT + (size_t)p) * 3 + (size_t)h[k]] -
                              P3[(f0 * SL_NPOINT + (size_t)p) * 3 + (size_t)h[k]];
            double dur = (double)(f1 > f0 ? f1 - f0 : 1) / c->rate;
            if (fabs(disp[0]) / dur > 0.5 || fabs(disp[1]) / dur > 0.5) {
                c->paxis = fabs(disp[0]) >= fabs(disp[1]) ? h[0] : h[1];
            } else {
                c->stationary = 1;
                /* treadmill: the principal horizontal axis of the feet */
                for (int k = 0; k < 2; k++) {
                    double s = 0, s2 = 0;
                    long n = 0;
                    for (size_t f = 0; f < c->nf; f++)
                        for (int q = SL_P_ANKLE_R; q <= SL_P_FOOT_L; q++) {
                            double x = P3[(f * SL_NPOINT + (size_t)q) * 3 + (size_t)h[k]];
                            if (!isnan(x))
                                s += x, s2 += x * x, n++;
                        }
                    var[k] = n ? s2 / n - (s / n) * (s / n) : 0;
                }
                c->paxis = var[0] >= var[1] ? h[0] : h[1];
            }
        } else {
            c->paxis = h[0];
        }
    }
    c->laxis = 3 - c->vaxis - c->paxis;
    if (c->o.progression_sign == 1 || c->o.progression_sign == -1) {
        c->psign = c->o.progression_sign;
    } else {
        a->axes_detected = 1;
        c->psign = 1;
        /* overground: the direction of the hip's travel; treadmill: the
         * feet move backward while low (in stance) */
        int p = (c->present & (1u << SL_P_HIP)) ? SL_P_HIP : -1;
        double d = 0;
        if (p >= 0) {
            size_t f0, f1;
            present_span(P3, c->nf, p, &f0, &f1);
            if (f0 < f1)
                d = P3[(f1 * SL_NPOINT + (size_t)p) * 3 + (size_t)c->paxis] -
                    P3[(f0 * SL_NPOINT + (size_t)p) * 3 + (size_t)c->paxis];
            double dur = (double)(f1 > f0 ? f1 - f0 : 1) / c->rate;
            if (fabs(d) / dur > 0.5) {
                c->psign = d > 0 ? 1 : -1;
                return 0;
            }
        }
        double sv = 0;
        for (int q = SL_P_ANKLE_R; q <= SL_P_FOOT_L; q++) {
            if (q == SL_P_KNEE_L)
                continue;
            double ymin = INFINITY, ymax = -INFINITY;
            for (size_t f = 0; f < c->nf; f++) {
                double y = P3[(f * SL_NPOINT + (size_t)q) * 3 + (size_t)c->vaxis];
                if (!isnan(y))
                    ymin = fmin(ymin, y), ymax = fmax(ymax, y);
            }
            if (!(ymax > ymin))
                continue;
            for (size_t f = 1; f + 1 < c->nf; f++) {
                double y = P3[(f * SL_NPOINT + (size_t)q) * 3 + (size_t)c->vaxis];
                double x0 = P3[((f - 1) * SL_NPOINT + (size_t)q) * 3 + (size_t)c->paxis];
                double x1 = P3[((f + 1) * SL_NPOINT + (size_t)q) * 3 + (size_t)c->paxis];
                if (!isnan(y) && !isnan(x0) && !isnan(x1) && y < ymin + 0.2 * (ymax - ymin))
                    sv += x1 - x0;
            }
        }
        c->psign = sv > 0 ? -1 : 1;
    }
    return 0;
}

/* pre-impact position and lab-frame velocity of point p at frame pre by
 * the chosen method; win/fit hold the fitted window [w0..pre] */
static int estimate(ctx *c, const double *win, size_t nwin, size_t pre, int p, double pos[2],
                    double vel[2], sl_error *err) {
    int method = c->o.velocity_method;
    for (int a = 0; a < 2; a++) {
        const double *x = win + (size_t)p * 2 + (size_t)a;
        size_t stride = SL_NPOINT * 2;
        if (method == SL_VEL_NAIVE && c->naive) {
            pos[a] = c->naive[((pre * SL_NPOINT + (size_t)p) * 2 + (size_t)a) * 2];
            vel[a] = c->naive[((pre * SL_NPOINT + (size_t)p) * 2 + (size_t)a) * 2 + 1];
        } else if (method == SL_VEL_POLYFIT) {
            size_t mfit = (size_t)floor(0.06 * c->rate + 0.5) + 1;
            if (mfit < 4)
                mfit = 4;
            if (mfit > nwin)
                mfit = nwin;
            /* least squares x = c0 + c1 t + c2 t^2, t = 0 at the last sample */
            double S[3][3] = {{0}}, b[3] = {0};
            for (size_t i = nwin - mfit; i < nwin; i++) {
                double tt = ((double)i - (double)(nwin - 1)) / c->rate, xv = x[i * stride];
                double pw[3] = {1, tt, tt * tt};
                for (int r = 0; r < 3; r++) {
                    b[r] += pw[r] * xv;
                    for (int q = 0; q < 3; q++)
                        S[r][q] += pw[r] * pw[q];
                }
            }
            /* Cramer's rule on the 3x3 normal equations */
            double det = S[0][0] * (S[1][1] * S[2][2] - S[1][2] * S[2][1]) -
                         S[0][1] * (S[1][0] * S[2][2] - S[1][2] * S[2][0]) +
                         S[0][2] * (S[1][0] * S[2][1] - S[1][1] * S[2][0]);
            if (fabs(det) < 1e-300)
                return sl_error_set(err, SL_ESINGULAR, "velocity", "polynomial fit is singular");
            double d0 = b[0] * (S[1][1] * S[2][2] - S[1][2] * S[2][1]) -
                        S[0][1] * (b[1] * S[2][2] - S[1][2] * b[2]) +
                        S[0][2] * (b[1] * S[2][1] - S[1][1] * b[2]);
            double d1 = S[0][0] * (b[1] * S[2][2] - S[1][2] * b[2]) -
                        b[0] * (S[1][0] * S[2][2] - S[1][2] * S[2][0]) +
                        S[0][2] * (S[1][0] * b[2] - b[1] * S[2][0]);
            pos[a] = d0 / det;
            vel[a] = d1 / det;
        } else if (c->o.use_ssa) {
            /* singular spectrum analysis of the pre-contact window (the
             * paper's choice), then the one-sided derivative at its end */
            size_t L =
                c->o.ssa_window > 0 ? (size_t)c->o.ssa_window : (size_t)floor(c->rate / 10.0 + 0.5);
            size_t k = c->o.ssa_components > 0 ? (size_t)c->o.ssa_components : 3;
            if (L > nwin / 2)
                L = nwin / 2;
            if (L < 2)
                L = 2;
            if (k > L)
                k = L;
            size_t need = sl_filter_ssa_work(nwin, L, k);
            if (need + 2 * nwin > c->nwork)
                return sl_error_set(err, SL_ERANGE, "ssa_window", "SSA window too large");
            double *y = c->work + need, *dy = y + nwin;
            int rc = sl_filter_ssa(y, 1, x, stride, nwin, L, k, c->work, need, err);
            if (!rc)
                rc = sl_filter_diff(dy, 1, y, 1, nwin, c->rate, err);
            if (rc)
                return rc;
            pos[a] = y[nwin - 1];
            vel[a] = dy[nwin - 1];
        } else {
            int rc = sl_filter_precontact(&pos[a], &vel[a], x, stride, nwin, c->rate,
                                          c->o.kin_cutoff_hz, c->work, c->nwork, err);
            if (rc)
                return rc;
        }
    }
    return SL_OK;
}

/* points needed by a variant for this foot */
static unsigned variant_points(const sl_model *m, const sl_variant *v) {
    unsigned need = 0;
    for (int s = 0; s < m->nseg; s++)
        if (v->kept & (1u << s))
            need |= (1u << m->proximal[s]) | (1u << m->distal[s]);
    return need;
}

static void list_points(char *buf, size_t n, const sl_model *m, unsigned mask) {
    buf[0] = 0;
    for (int p = 0; p < SL_NPOINT; p++)
        if (mask & (1u << p)) {
            size_t l = strlen(buf);
            snprintf(buf + l, n - l, "%s%s", l ? ", " : "", m->point_name[p]);
        }
}

/* the pre-impact state, SI and indicators of one strike whose onset,
 * foot and (maybe) COP are set */
static void analyse_strike(ctx *c, sl_strike *s, double cop_onset_x, double cop_sd,
                           double cop_ground_y, double *win) {
    const sl_model *m = c->m;
    int foot = s->foot;
    for (int p = 0; p < SL_NPOINT; p++)
        for (int a = 0; a < 2; a++)
            s->points[p][a] = s->velocities[p][a] = NAN;
    s->onset_frame = -1;
    if (!c->S)
        return;
    /* the pre-impact frame: last frame before onset */
    double fr = s->onset * c->rate;
    long pre = (long)ceil(fr) - 1;
    if (pre >= (long)c->nf)
        pre = (long)c->nf - 1;
    s->onset_frame = pre;
    s->pre_impact_time = (double)pre / c->rate;
    size_t nwin = (size_t)floor(c->o.vel_window_s * c->rate + 0.5) + 1;
    size_t minwin = SL_FILTER_PADLEN + 4;
    if (nwin < minwin)
        nwin = minwin;
    if (pre < 0 || (size_t)pre + 1 < minwin) {
        s->status = SL_STRIKE_EDGE;
        snprintf(s->reason, sizeof s->reason,
                 "too close to the start of the recording (%.3f s) for the pre-contact window",
                 s->onset);
        return;
    }
    if ((size_t)pre + 1 < nwin)
        nwin = (size_t)pre + 1;
    size_t w0 = (size_t)pre + 1 - nwin;
    /* which points are usable over the window (no NaN after gap filling) */
    unsigned ok = 0;
    for (int p = 0; p < SL_NPOINT; p++) {
        if (!(c->present & (1u << p)))
            continue;
        int good = 1;
        for (size_t f = w0; f <= (size_t)pre && good; f++)
            good = !isnan(S_at(c, f, p)[0]) && !isnan(S_at(c, f, p)[1]);
        if (good)
            ok |= 1u << p;
    }
    int r = foot == SL_FOOT_RIGHT;
    unsigned leg = (1u << (r ? SL_P_ANKLE_R : SL_P_ANKLE_L)) |
                   (1u << (r ? SL_P_FOOT_R : SL_P_FOOT_L)) |
                   (1u << (r ? SL_P_KNEE_R : SL_P_KNEE_L));
    if ((ok & leg) != leg) {
        char b[96];
        list_points(b, sizeof b, m, leg & ~ok);
        s->status = SL_STRIKE_GAP;
        snprintf(s->reason, sizeof s->reason,
                 "the contact leg's points are missing before the impact: %s", b);
        return;
    }
    /* fit the window's frames */
    for (size_t f = w0; f <= (size_t)pre; f++) {
        double meas[SL_NPOINT][2], out[SL_NPOINT][2], res2[SL_NPOINT];
        double *wf = win + (f - w0) * SL_NPOINT * 2;
        for (int p = 0; p < SL_NPOINT; p++) {
            meas[p][0] = S_at(c, f, p)[0];
            meas[p][1] = S_at(c, f, p)[1];
        }
        int nfit = c->o.kinematic_fit ? fit_frame(m, (const double(*)[2])meas, ok, out, res2) : 0;
        for (int p = 0; p < SL_NPOINT; p++) {
            int use_fit = nfit > 0 && !isnan(out[p][0]);
            wf[p * 2] = use_fit ? out[p][0] : meas[p][0];
            wf[p * 2 + 1] = use_fit ? out[p][1] : meas[p][1];
        }
        if (f == (size_t)pre && nfit > 0) {
            double ss = 0;
            int nn = 0;
            for (int p = 0; p < SL_NPOINT; p++)
                if ((ok & (1u << p)) && !isnan(res2[p]))
                    ss += res2[p], nn++;
            s->fit_rms_mm = nn ? 1000.0 * sqrt(ss / nn) : NAN;
        }
    }
    if (!c->o.kinematic_fit)
        s->fit_rms_mm = NAN;
    sl_error e;
    double lab_vel[SL_NPOINT][2];
    for (int p = 0; p < SL_NPOINT; p++) {
        if (!(ok & (1u << p)))
            continue;
        if (estimate(c, win, nwin, (size_t)pre, p, s->points[p], lab_vel[p], &e)) {
            s->status = SL_STRIKE_MODEL;
            snprintf(s->reason, sizeof s->reason, "velocity estimate failed: %.120s", e.message);
            return;
        }
        s->velocities[p][0] = lab_vel[p][0] + c->belt;
        s->velocities[p][1] = lab_vel[p][1];
    }
    s->points_present = ok;
    /* strike index from the centre of pressure at onset, on the contact foot
     * at onset (extrapolated from the pre-impact frame, lab frame) */
    int pa = r ? SL_P_ANKLE_R : SL_P_ANKLE_L, pf = r ? SL_P_FOOT_R : SL_P_FOOT_L;
    if (!isnan(cop_onset_x) && !c->o.force_si_override) {
        double dt = s->onset - s->pre_impact_time;
        double A[2] = {s->points[pa][0] + lab_vel[pa][0] * dt,
                       s->points[pa][1] + lab_vel[pa][1] * dt};
        double F[2] = {s->points[pf][0] + lab_vel[pf][0] * dt,
                       s->points[pf][1] + lab_vel[pf][1] * dt};
        double ux = F[0] - A[0], uy = F[1] - A[1], L = hypot(ux, uy);
        if (L > 1e-6) {
            ux /= L, uy /= L;
            double dx = cop_onset_x - A[0], dy = cop_ground_y - A[1];
            double loc[2] = {dx * ux + dy * uy, -dx * uy + dy * ux};
            s->strike_index = sl_sole_strike_index(&m->sole[foot], loc);
            s->si_source = SL_SI_COP;
            /* the COP's uncertainty carried through the projection */
            if (isfinite(cop_sd)) {
                double loc2[2] = {loc[0] + cop_sd * ux, loc[1] - cop_sd * uy};
                s->si_sd = fabs(sl_sole_strike_index(&m->sole[foot], loc2) - s->strike_index);
            }
        }
    }
    /* the foot strike angle at onset (fsa.c), and the SI from it where asked */
    {
        double dt = s->onset - s->pre_impact_time;
        double A[2] = {s->points[pa][0] + lab_vel[pa][0] * dt,
                       s->points[pa][1] + lab_vel[pa][1] * dt};
        double F[2] = {s->points[pf][0] + lab_vel[pf][0] * dt,
                       s->points[pf][1] + lab_vel[pf][1] * dt};
        if (sl_foot_strike_angle(&s->foot_strike_angle, &m->sole[foot], A, F, NULL))
            s->foot_strike_angle = NAN;
        const char *kp;
        if (s->si_source == SL_SI_NONE && c->o.kinematic_si == SL_KSI_PREFER &&
            sl_fsa_strike_index(&s->strike_index, &kp, s->foot_strike_angle, NULL) == SL_OK)
            s->si_source = SL_SI_KINEMATIC;
    }
    if (s->si_source == SL_SI_NONE) {
        if (!isnan(c->o.stated_si)) {
            s->strike_index = c->o.stated_si;
            s->si_source = SL_SI_STATED;
        } else if (c->o.stated_pattern[0]) {
            const char *sp = c->o.stated_pattern;
            s->strike_index = !strcmp(sp, "FFS") ? 0.73 : !strcmp(sp, "MFS") ? 0.50 : 0.15;
            s->si_source = SL_SI_PATTERN;
        } else if (c->o.kinematic_si == SL_KSI_AUTO) {
            const char *kp;
            if (sl_fsa_strike_index(&s->strike_index, &kp, s->foot_strike_angle, NULL) == SL_OK)
                s->si_source = SL_SI_KINEMATIC;
        }
    }
    if (s->si_source == SL_SI_NONE) {
        if (s->status == SL_STRIKE_OK) {
            s->status = SL_STRIKE_NO_SI;
            snprintf(s->reason, sizeof s->reason,
                     "no force plate under this strike: state the pattern or the SI of the trial");
        }
        return;
    }
    snprintf(s->pattern, sizeof s->pattern, "%s", sl_sole_pattern(s->strike_index));
    /* indicators of every variant */
    sl_contact con;
    if (sl_sole_contact(&con, &m->sole[foot], s->strike_index, &e)) {
        s->status = SL_STRIKE_MODEL;
        snprintf(s->reason, sizeof s->reason, "%.150s", e.message);
        return;
    }
    for (int v = 0; v < SL_NVARIANT; v++) {
        sl_variant var;
        s->variant_ok[v] = 0;
        if (sl_variant_builtin(&var, m, variant_names[v], foot, &e)) {
            snprintf(s->variant_reason[v], SL_REASON_LEN, "%.150s", e.message);
            continue;
        }
        unsigned need = variant_points(m, &var);
        if ((need & ok) != need) {
            char b[120];
            list_points(b, sizeof b, m, need & ~ok);
            snprintf(s->variant_reason[v], SL_REASON_LEN, "needs points not in the data: %s", b);
            continue;
        }
        int rc = sl_evaluate_points(&s->ind[v], m, &var, foot, (const double(*)[2])s->points,
                                    (const double(*)[2])s->velocities, &con, &e);
        if (rc) {
            snprintf(s->variant_reason[v], SL_REASON_LEN, "%.150s", e.message);
            continue;
        }
        s->variant_ok[v] = 1;
    }
}

/* kinematic strikes of one foot (O'Connor et al. 2007 foot-velocity
 * algorithm): local minima of the foot centre's vertical velocity below
 * -threshold while the foot is in the lower half of its range; toe-off at
 * the next local maximum */
static int fva_events(ctx *c, int foot, double *on, double *off, int max) {
    int r = foot == SL_FOOT_RIGHT;
    int pa = r ? SL_P_ANKLE_R : SL_P_ANKLE_L, pf = r ? SL_P_FOOT_R : SL_P_FOOT_L;
    if (!(c->present & (1u << pa)) || !(c->present & (1u << pf)) || c->nf < 3 * SL_FILTER_PADLEN)
        return 0;
    size_t nf = c->nf;
    double *y = malloc(nf * 2 * sizeof *y);
    if (!y)
        return 0;
    double *vy = y + nf;
    int n = 0;
    /* contiguous runs without NaN are processed separately */
    size_t i = 0;
    while (i < nf && n < max) {
        while (i < nf && (isnan(S_at(c, i, pa)[1]) || isnan(S_at(c, i, pf)[1])))
            i++;
        size_t j = i;
        while (j < nf && !isnan(S_at(c, j, pa)[1]) && !isnan(S_at(c, j, pf)[1]))
            j++;
        size_t len = j - i;
        if (len > SL_FILTER_PADLEN + 2 && len * 1 <= c->nwork) {
            double ymin = INFINITY, ymax = -INFINITY;
            for (size_t k = 0; k < len; k++) {
                y[k] = 0.5 * (S_at(c, i + k, pa)[1] + S_at(c, i + k, pf)[1]);
                ymin = fmin(ymin, y[k]), ymax = fmax(ymax, y[k]);
            }
            double fc = 2.0 * c->o.kin_cutoff_hz;
            if (fc > 0.4 * c->rate)
                fc = 0.4 * c->rate;
            if (fc > 0)
                sl_filter_lowpass(y, 1, y, 1, len, c->rate, fc, c->work, c->nwork, NULL);
            sl_filter_diff(vy, 1, y, 1, len, c->rate, NULL);
            /* acceleration of the less filtered centre locates the impact:
             * O'Connor's velocity minimum brackets it, the peak upward
             * acceleration in the 0.15 s after it is the onset */
            double last = -INFINITY;
            for (size_t k = 1; k + 1 < len && n < max; k++) {
                if (vy[k] <= vy[k - 1] && vy[k] < vy[k + 1] && vy[k] < -c->o.foot_vel_threshold &&
                    y[k] < ymin + 0.5 * (ymax - ymin)) {
                    size_t best = k;
                    double bacc = -INFINITY;
                    size_t kend = k + (size_t)ceil(0.15 * c->rate);
                    for (size_t q = k + 1; q + 1 < len && q <= kend; q++) {
                        double av = (vy[q + 1] - vy[q - 1]) * 0.5 * c->rate;
                        if (av > bacc)
                            bacc = av;
                    }
                    /* the first local maximum above 30% of the largest: the
                     * impact, not the foot flat that follows a heel strike */
                    for (size_t q = k + 1; q + 2 < len && q <= kend; q++) {
                        double a0 = (vy[q] - vy[q - 1]) * c->rate,
                               a1 = (vy[q + 1] - vy[q]) * c->rate,
                               a2 = (vy[q + 2] - vy[q + 1]) * c->rate;
                        if (a1 >= a0 && a1 >= a2 && a1 > 0.3 * bacc) {
                            best = q;
                            break;
                        }
                    }
                    double t = (double)(i + best) / c->rate;
                    if (t - last < 0.2)
                        continue;
                    last = t;
                    on[n] = t;
                    off[n] = NAN;
                    for (size_t q = best + 1; q + 1 < len; q++) {
                        if ((double)(q - best) / c->rate > c->o.max_stance_s)
                            break;
                        if (vy[q] >= vy[q - 1] && vy[q] > vy[q + 1] &&
                            vy[q] > c->o.foot_vel_threshold) {
                            off[n] = (double)(i + q) / c->rate;
                            break;
                        }
                    }
                    n++;
                }
            }
        }
        i = j;
    }
    free(y);
    return n;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* kinematic strikes of one foot by the height of the sole (default): the
 * lowest point of the model's heel-to-toe sole line (placed on the measured
 * ankle and foot points) against the ground level (10th percentile of that
 * height over the trial). Onset when the sole comes down to 2 mm above the
 * ground after at least 50 ms more than 3 cm above it, interpolated between
 * frames; toe-off when it rises 1 cm above the ground again. */
static int sole_events(ctx *c, int foot, double *on, double *off, int max) {
    int r = foot == SL_FOOT_RIGHT;
    int pa = r ? SL_P_ANKLE_R : SL_P_ANKLE_L, pf = r ? SL_P_FOOT_R : SL_P_FOOT_L;
    if (!(c->present & (1u << pa)) || !(c->present & (1u << pf)) || c->nf < 8)
        return 0;
    size_t nf = c->nf;
    double *h = malloc(nf * 2 * sizeof *h);
    if (!h)
        return 0;
    double *sorted = h + nf;
    const sl_sole *so = &c->m->sole[foot];
    size_t nv = 0;
    for (size_t i = 0; i < nf; i++) {
        const double *A = S_at(c, i, pa), *F = S_at(c, i, pf);
        double ux = F[0] - A[0], uy = F[1] - A[1], L = hypot(ux, uy);
        if (isnan(L) || L < 1e-6) {
            h[i] = NAN;
            continue;
        }
        ux /= L, uy /= L;
        /* world y of a local point (x', y'): A_y + x' uy + y' ux; the
         * candidates are the paper's two contact points, SI 0.15 (heel
         * strike) and 0.73 (P1): the straight sole's ends stand for a
         * rounded heel and flexible toes */
        double hy[2];
        for (int q = 0; q < 2; q++) {
            double si = q ? 0.73 : 0.15;
            double lx = so->heel[0] + si * (so->toe[0] - so->heel[0]);
            double ly = so->heel[1] + si * (so->toe[1] - so->heel[1]);
            hy[q] = A[1] + lx * uy + ly * ux;
        }
        h[i] = fmin(hy[0], hy[1]);
    }
    /* light smoothing (twice the kinematic cut-off) against marker noise */
    size_t i0 = 0;
    while (i0 < nf) {
        while (i0 < nf && isnan(h[i0]))
            i0++;
        size_t i1 = i0;
        while (i1 < nf && !isnan(h[i1]))
            i1++;
        double fc = fmin(2.0 * c->o.kin_cutoff_hz, 0.4 * c->rate);
        if (i1 - i0 > SL_FILTER_PADLEN + 1 && fc > 0)
            sl_filter_lowpass(h + i0, 1, h + i0, 1, i1 - i0, c->rate, fc, c->work, c->nwork, NULL);
        i0 = i1;
    }
    for (size_t i = 0; i < nf; i++)
        if (!isnan(h[i]))
            sorted[nv++] = h[i];
    int n = 0;
    if (nv < 8) {
        free(h);
        return 0;
    }
    qsort(sorted, nv, sizeof *sorted, cmp_double);
    double ground = sorted[nv / 10];
    const double lev_on = ground + 0.002, lev_air = ground + 0.03, lev_off = ground + 0.01;
    size_t air_need = (size_t)ceil(0.05 * c->rate);
    size_t air = 0;
    int in_contact = 1; /* wait for a first flight */
    for (size_t i = 1; i < nf && n < max; i++) {
        if (isnan(h[i]) || isnan(h[i - 1])) {
            air = 0;
            in_contact = 1;
            continue;
        }
        if (!in_contact) {
            if (h[i] > lev_air)
                air++;
            if (air >= air_need && h[i] <= lev_on && h[i - 1] > lev_on) {
                double a = (h[i - 1] - lev_on) / (h[i - 1] - h[i]);
                on[n] = ((double)(i - 1) + a) / c->rate;
                off[n] = NAN;
                in_contact = 1;
                air = 0;
                n++;
            }
        } else if (h[i] > lev_off && h[i - 1] <= lev_off) {
            if (n > 0 && isnan(off[n - 1])) {
                double a = (lev_off - h[i - 1]) / (h[i] - h[i - 1]);
                off[n - 1] = ((double)(i - 1) + a) / c->rate;
                if (off[n - 1] - on[n - 1] < c->o.min_stance_s) {
                    n--; /* a touch, not a stance */
                }
            }
            in_contact = 0;
            air = 0;
        }
    }
    free(h);
    return n;
}

/* A new strike at the end of *strikes (grown by doubling), zeroed but for
 * the values that are unknown until found: NULL when out of memory. */
static sl_strike *append_strike(sl_strike **strikes, int *ns, int *cap) {
    if (*ns == *cap) {
        sl_strike *g = realloc(*strikes, (size_t)*cap * 2 * sizeof **strikes);
        if (!g)
            return NULL;
        *strikes = g;
        *cap *= 2;
    }
    sl_strike *s = &(*strikes)[(*ns)++];
    memset(s, 0, sizeof *s);
    s->strike_index = NAN;
    s->cop_onset = NAN;
    s->foot_strike_angle = NAN;
    s->fit_rms_mm = NAN;
    s->si_sd = NAN;
    return s;
}

static int kinematic_events(ctx *c, int foot, double *on, double *off, int max) {
    return c->o.kin_event_method == SL_KEV_FVA ? fva_events(c, foot, on, off, max)
                                               : sole_events(c, foot, on, off, max);
}

/* whether the ankle and forefoot at onset lie over the plate (3 cm margin);
 * 1 when the plate's corners are unknown */
static int foot_on_plate(const sl_trial_plate *P, const double *A, const double *F, int vaxis) {
    double C[3], x[3], y[3], hx = 0, hy = 0;
    for (int i = 0; i < 3; i++) {
        C[i] = 0.25 * (P->corners[0][i] + P->corners[1][i] + P->corners[2][i] + P->corners[3][i]);
        x[i] =
            0.5 * ((P->corners[0][i] + P->corners[3][i]) - (P->corners[1][i] + P->corners[2][i]));
        y[i] =
            0.5 * ((P->corners[0][i] + P->corners[1][i]) - (P->corners[2][i] + P->corners[3][i]));
    }
    x[vaxis] = y[vaxis] = 0;
    for (int i = 0; i < 3; i++)
        hx += x[i] * x[i], hy += y[i] * y[i];
    hx = sqrt(hx), hy = sqrt(hy);
    if (!(hx > 0.05 && hy > 0.05) || !isfinite(hx + hy))
        return 1;
    const double *pts[2] = {A, F};
    for (int k = 0; k < 2; k++) {
        if (isnan(pts[k][0]) || isnan(pts[k][1]) || isnan(pts[k][2]))
            continue;
        double px = 0, py = 0;
        for (int i = 0; i < 3; i++) {
            if (i == vaxis)
                continue;
            px += (pts[k][i] - C[i]) * x[i] / hx;
            py += (pts[k][i] - C[i]) * y[i] / hy;
        }
        if (fabs(px) > hx / 2 + 0.03 || fabs(py) > hy / 2 + 0.03)
            return 0;
    }
    return 1;
}

/* squared fit residuals of about 100 frames spread over the trial with
 * model fm, summed per point into res_sum / res_n */
static void fit_quality(const ctx *c, const sl_model *fm, double res_sum[SL_NPOINT],
                        long res_n[SL_NPOINT]) {
    size_t step = c->nf / 100 > 0 ? c->nf / 100 : 1;
    for (size_t f = 0; f < c->nf; f += step) {
        double meas[SL_NPOINT][2], fo[SL_NPOINT][2], res2[SL_NPOINT];
        unsigned okf = 0;
        for (int p = 0; p < SL_NPOINT; p++) {
            meas[p][0] = S_at(c, f, p)[0];
            meas[p][1] = S_at(c, f, p)[1];
            if ((c->present & (1u << p)) && !isnan(meas[p][0]) && !isnan(meas[p][1]))
                okf |= 1u << p;
        }
        if (fit_frame(fm, (const double(*)[2])meas, okf, fo, res2) > 1)
            for (int p = 0; p < SL_NPOINT; p++)
                if ((okf & (1u << p)) && !isnan(res2[p])) {
                    res_sum[p] += res2[p];
                    res_n[p]++;
                }
    }
}

static int cmp_strike(const void *a, const void *b) {
    double x = ((const sl_strike *)a)->onset, y = ((const sl_strike *)b)->onset;
    return x < y ? -1 : x > y;
}

int sl_pipeline_analyze(sl_analysis *out, const sl_trial *t, const sl_model *m,
                        const sl_pipeline_options *opt, sl_error *err) {
    return sl_pipeline_analyze_with_static(out, t, NULL, m, opt, err);
}

int sl_pipeline_analyze_with_static(sl_analysis *out, const sl_trial *t, const sl_trial *st,
                                    const sl_model *m, const sl_pipeline_options *opt,
                                    sl_error *err) {
    sl_analysis_free(out);
    ctx c;
    memset(&c, 0, sizeof c);
    c.t = t;
    c.m = m;
    if (opt)
        c.o = *opt;
    else
        sl_pipeline_options_default(&c.o);
    int rc = sl_model_validate(m, err);
    if (rc)
        return rc;
    if (m->nseg != SL_NSEG || m->npoint != SL_NPOINT)
        return sl_error_set(err, SL_EINVAL, "model",
                            "the pipeline needs the standard 13-point model");
    if (!(c.o.kin_cutoff_hz > 0) || !(c.o.force_cutoff_hz >= 0) || !(c.o.force_threshold_n > 0) ||
        !(c.o.vel_window_s > 0 && c.o.vel_window_s <= 2.0) || !(c.o.min_stance_s >= 0) ||
        !(c.o.max_stance_s > c.o.min_stance_s) || !(c.o.max_gap_s >= 0) ||
        c.o.velocity_method < 0 || c.o.velocity_method > 2 || c.o.kinematic_si < 0 ||
        c.o.kinematic_si > 2 ||
        (!isnan(c.o.stated_si) && !(c.o.stated_si >= 0 && c.o.stated_si <= 1)) ||
        (isfinite(c.o.belt_speed) && fabs(c.o.belt_speed) > 30))
        return sl_error_set(err, SL_EINVAL, "options",
                            "pipeline options out of range (cut-offs > 0, threshold > 0, "
                            "window 0..2 s, stated SI 0..1, belt speed |v| <= 30 m/s)");
    if (c.o.filter_order != 4)
        return sl_error_set(err, SL_EINVAL, "filter_order",
                            "only the 4th-order zero-lag Butterworth (2nd order run twice) is "
                            "implemented");
    int has_kin = t->npoints > 0 && t->nframes > 0 && t->point_rate > 0 && t->xyz;
    int has_force = t->nplates > 0 && t->nforce > 0 && t->force_rate > 0 && t->plates;
    /* rates bound every window and buffer below */
    if (has_kin && !(t->point_rate >= 1.0 && t->point_rate <= 20000.0))
        return sl_error_set(err, SL_ERANGE, "point_rate",
                            "%s: point rate %g Hz is outside 1..20000 Hz", t->source,
                            t->point_rate);
    if (has_force && !(t->force_rate >= 1.0 && t->force_rate <= 200000.0))
        return sl_error_set(err, SL_ERANGE, "force_rate",
                            "%s: force rate %g Hz is outside 1..200000 Hz", t->source,
                            t->force_rate);
    if (!has_kin && !has_force)
        return sl_error_set(err, SL_ENODATA, t->source,
                            "%s holds neither points nor force plates: nothing to analyse",
                            t->source[0] ? t->source : "the trial");
    snprintf(out->core_version, sizeof out->core_version, "%s", sl_core_version());
    snprintf(out->source, sizeof out->source, "%s", t->source);
    snprintf(out->format, sizeof out->format, "%s", t->format);
    out->point_rate = has_kin ? t->point_rate : 0;
    out->nframes = has_kin ? t->nframes : 0;
    out->force_rate = has_force ? t->force_rate : 0;
    out->nplates = has_force ? t->nplates : 0;
    out->duration = has_kin ? (double)(t->nframes - 1) / t->point_rate
                            : (double)(t->nforce - 1) / t->force_rate;
    out->body_mass = m->body_mass;
    if ((rc = sl_pipe_contacts_check(&c.o, has_force ? t->nplates : 0, out->duration, err)))
        return rc;
    out->warnings[0] = 0;
    if (t->warnings[0]) /* the reader's: frames missing, plates dropped */
        note(out->warnings, sizeof out->warnings, t->warnings);
    c.belt = isfinite(c.o.belt_speed)  ? c.o.belt_speed
             : isfinite(t->belt_speed) ? t->belt_speed
                                       : 0.0;
    out->belt_speed = c.belt;
    out->treadmill = c.belt != 0.0;
    out->rms_residual_total_mm = NAN;
    out->fit_rms_given_mm = NAN;
    const sl_model *given_model = m;
    memset(out->point_gap_frames, 0, sizeof out->point_gap_frames);
    memset(out->variant_skipped, 0, sizeof out->variant_skipped);
    memset(out->missing_labels, 0, sizeof out->missing_labels);
    out->axes_detected = 0;
    for (int p = 0; p < SL_NPOINT; p++) {
        out->rms_residual_mm[p] = NAN;
        out->point_status[p] = SL_PT_UNMAPPED;
    }
    /* joint centres (jc): the marker set, or the user's map */
    memset(out->marker_set, 0, sizeof out->marker_set);
    memset(out->jc_warnings, 0, sizeof out->jc_warnings);
    memset(out->static_source, 0, sizeof out->static_source);
    memset(out->hip_regression, 0, sizeof out->hip_regression);
    memset(out->variant_estimated, 0, sizeof out->variant_estimated);
    out->marker_set_labels = out->marker_set_size = 0;
    out->estimated_points = 0;
    for (int p = 0; p < SL_NPOINT; p++) {
        out->point_method[p] = SL_JC_MISSING;
        out->jc_residual_mm[p] = NAN;
    }
    if (st && !(st->npoints > 0 && st->nframes > 0 && st->xyz)) {
        note(out->jc_warnings, sizeof out->jc_warnings,
             "the static trial has no points: not used");
        st = NULL;
    }
    if (st)
        snprintf(out->static_source, sizeof out->static_source, "%s", st->source);
    if (!c.o.have_map) {
        int set = -1;
        if (has_kin)
            sl_jc_auto(&c.o.map, t, st, &set, &out->marker_set_labels, out->jc_warnings,
                       sizeof out->jc_warnings);
        else
            sl_map_preset(&c.o.map, "joint-centres", NULL);
        if (set >= 0) {
            snprintf(out->marker_set, sizeof out->marker_set, "%s", sl_jc_set_name(set));
            out->marker_set_size = sl_jc_set_size(set);
        }
    }
    c.o.have_map = 1;
    snprintf(out->map_name, sizeof out->map_name, "%s", c.o.map.name);
    for (int p = 0; p < SL_NPOINT; p++)
        if (c.o.map.point[p].kind == SL_MAP_HIP_BELL || c.o.map.point[p].kind == SL_MAP_HIP_HARRINGTON)
            snprintf(out->hip_regression, sizeof out->hip_regression, "%s",
                     c.o.map.point[p].kind == SL_MAP_HIP_BELL ? "bell1990" : "harrington2007");

    double *P3 = NULL;
    int static_used = 0;
    size_t maxn = has_kin ? t->nframes : 0;
    if (has_force && t->nforce > maxn)
        maxn = t->nforce;
    c.nwork = sl_filter_filtfilt_work(maxn) +
              sl_filter_precontact_work(maxn, has_kin ? t->point_rate : 100.0, c.o.kin_cutoff_hz) +
              16;
    c.work = malloc(c.nwork * sizeof(double));
    if (!c.work)
        return sl_error_set(err, SL_ENOMEM, NULL, "out of memory");
    int status = SL_OK;
    sl_strike *strikes = NULL;
    int ns = 0;
    double *win = NULL;
    double *fyf = NULL;
    if (has_kin) {
        c.nf = t->nframes;
        c.rate = t->point_rate;
        if (c.nf > SIZE_MAX / (SL_NPOINT * 4 * sizeof(double))) {
            status = sl_error_set(err, SL_ERANGE, "frames", "too many frames");
            goto done;
        }
        P3 = malloc(c.nf * SL_NPOINT * 3 * sizeof *P3);
        c.S = malloc(c.nf * SL_NPOINT * 2 * sizeof *c.S);
        if (!P3 || !c.S) {
            status = sl_error_set(err, SL_ENOMEM, NULL, "out of memory for %zu frames", c.nf);
            goto done;
        }
        int vguess = c.o.vertical_axis >= 0 ? c.o.vertical_axis : t->vertical_axis;
        if (vguess < 0 || vguess > 2)
            vguess = 2;
        sl_jc_report jr;
        status = sl_pipe_jc_apply(P3, &c.o.map, t, st, vguess, m, out->point_status,
                                  out->missing_labels, sizeof out->missing_labels, &jr,
                                  out->jc_warnings, sizeof out->jc_warnings);
        if (status) {
            sl_error_set(err, status, "joint centres", "out of memory in the joint centres");
            goto done;
        }
        memcpy(out->point_method, jr.method, sizeof out->point_method);
        memcpy(out->jc_residual_mm, jr.residual_mm, sizeof out->jc_residual_mm);
        out->estimated_points = jr.estimated;
        static_used = jr.static_used;
        size_t maxgap = (size_t)floor(c.o.max_gap_s * c.rate + 0.5);
        for (int p = 0; p < SL_NPOINT; p++) {
            if (out->point_status[p] == SL_PT_UNMAPPED)
                continue;
            int any = 0, any2;
            size_t filled = 0;
            for (int a = 0; a < 3; a++)
                filled = fill_gaps(P3 + (size_t)p * 3 + (size_t)a, SL_NPOINT * 3, c.nf, maxgap,
                                   a == 0 ? &any : &any2);
            /* a sample is valid only if all 3 coordinates are */
            for (size_t f = 0; f < c.nf; f++) {
                double *x = P3 + (f * SL_NPOINT + (size_t)p) * 3;
                if (isnan(x[0]) || isnan(x[1]) || isnan(x[2]))
                    x[0] = x[1] = x[2] = NAN;
            }
            out->point_gap_frames[p] = (int)filled;
            if (!any) {
                out->point_status[p] = SL_PT_MISSING;
            } else {
                c.present |= 1u << p;
                out->point_status[p] = filled ? SL_PT_GAPFILLED : SL_PT_OK;
            }
        }
        pick_axes(&c, P3, out);
        for (size_t f = 0; f < c.nf; f++)
            for (int p = 0; p < SL_NPOINT; p++) {
                const double *x = P3 + (f * SL_NPOINT + (size_t)p) * 3;
                double *o = S_at(&c, f, p);
                o[0] = c.psign * x[c.paxis];
                o[1] = x[c.vaxis];
            }
        if (c.o.velocity_method == SL_VEL_NAIVE) {
            c.naive = malloc(c.nf * SL_NPOINT * 4 * sizeof *c.naive);
            double *tmp = malloc(c.nf * 2 * sizeof *tmp);
            if (!c.naive || !tmp) {
                free(tmp);
                status = sl_error_set(err, SL_ENOMEM, NULL, "out of memory");
                goto done;
            }
            for (int p = 0; p < SL_NPOINT; p++)
                for (int a = 0; a < 2; a++) {
                    for (size_t f = 0; f < c.nf; f++)
                        tmp[f] = S_at(&c, f, p)[a];
                    int good = c.nf > SL_FILTER_PADLEN + 1;
                    for (size_t f = 0; f < c.nf && good; f++)
                        good = !isnan(tmp[f]);
                    if (good)
                        sl_filter_lowpass(tmp, 1, tmp, 1, c.nf, c.rate, c.o.kin_cutoff_hz, c.work,
                                          c.nwork, NULL);
                    if (good)
                        sl_filter_diff(tmp + c.nf, 1, tmp, 1, c.nf, c.rate, NULL);
                    for (size_t f = 0; f < c.nf; f++) {
                        double *o = c.naive + ((f * SL_NPOINT + (size_t)p) * 2 + (size_t)a) * 2;
                        o[0] = good ? tmp[f] : NAN;
                        o[1] = good ? tmp[c.nf + f] : NAN;
                    }
                }
            free(tmp);
        }
        size_t nwin = (size_t)floor(c.o.vel_window_s * c.rate + 0.5) + SL_FILTER_PADLEN + 8;
        win = malloc(nwin * SL_NPOINT * 2 * sizeof *win);
        if (!win) {
            status = sl_error_set(err, SL_ENOMEM, NULL, "out of memory");
            goto done;
        }
    } else {
        c.vaxis = t->vertical_axis >= 0 && t->vertical_axis <= 2 ? t->vertical_axis : 2;
        if (c.o.vertical_axis >= 0)
            c.vaxis = c.o.vertical_axis;
        c.paxis = c.o.progression_axis >= 0 ? c.o.progression_axis : (c.vaxis == 0 ? 1 : 0);
        c.psign = c.o.progression_sign ? c.o.progression_sign : 1;
        c.laxis = 3 - c.vaxis - c.paxis;
        out->axes_detected = 0;
        note(out->warnings, sizeof out->warnings,
             "no kinematics: force indices only, no pre-impact state or indicators");
    }
    out->vertical_axis = c.vaxis;
    out->progression_axis = c.paxis;
    out->progression_sign = c.psign;

    /* runner model (runner): body mass, belt speed and the model used, each
     * with its source (runner_stage.c) */
    sl_model rm;
    {
        double mass;
        sl_pipe_body_mass(out, &mass, t, m, &c.o, c.vaxis);
        sl_pipe_belt_speed(out, &c.belt, t, &c.o, c.stationary, c.S, c.nf, c.rate);
        if (has_kin && st && static_used) { /* a static trial of this runner's set */
            status = sl_pipe_static_lengths(&c.o, &c.o.map, st, m, c.vaxis, c.paxis,
                                            out->jc_warnings, sizeof out->jc_warnings, err);
            if (status)
                goto done;
        }
        status = sl_pipe_runner_model(out, &rm, m, mass, t, &c.o, P3, c.nf, c.vaxis, c.paxis, err);
        if (status)
            goto done;
        given_model = m;
        m = c.m = &rm;
    }

    /* trial-level variant availability (either foot) */
    for (int v = 0; v < SL_NVARIANT; v++) {
        unsigned miss_any = 0;
        int avail = 0;
        for (int f = 0; f < 2; f++) {
            sl_variant var;
            sl_variant_builtin(&var, m, variant_names[v], f, NULL);
            unsigned need = variant_points(m, &var);
            if ((need & c.present) == need)
                avail = 1;
            else
                miss_any |= need & ~c.present;
        }
        out->variant_available[v] = avail;
        out->variant_estimated[v] = 0;
        for (int f = 0; f < 2; f++) { /* jc: flagged if it uses an estimated point */
            sl_variant var;
            sl_variant_builtin(&var, m, variant_names[v], f, NULL);
            if (variant_points(m, &var) & c.present & out->estimated_points)
                out->variant_estimated[v] = 1;
        }
        if (!avail) {
            char b[120];
            list_points(b, sizeof b, m, miss_any);
            snprintf(out->variant_skipped[v], SL_REASON_LEN, "points not in the data: %s", b);
        }
    }

    int cap = 32;
    strikes = malloc((size_t)cap * sizeof *strikes);
    if (!strikes) {
        status = sl_error_set(err, SL_ENOMEM, NULL, "out of memory");
        goto done;
    }
    /* force events */
    double fmatched_on[MAX_EVENTS];
    int fmatched_foot[MAX_EVENTS], nfm = 0;
    if (has_force) {
        size_t n = t->nforce;
        double fr = t->force_rate;
        fyf = malloc(n * 3 * sizeof *fyf);
        if (!fyf) {
            status = sl_error_set(err, SL_ENOMEM, NULL, "out of memory");
            goto done;
        }
        double *raw = fyf + n, *evwork = fyf + 2 * n;
        int nshort = 0, nlight = 0;
        char nobase[64] = "";
        sl_plate_event_params ep;
        sl_pipe_event_params(&ep, &c.o, fr, m->body_mass);
        for (int pl = 0; pl < t->nplates && ns < MAX_EVENTS; pl++) {
            const sl_trial_plate *P = &t->plates[pl];
            if (!P->force)
                continue;
            int finite = 1;
            for (size_t k = 0; k < n; k++) {
                raw[k] = P->force[3 * k + (size_t)c.vaxis];
                if (!isfinite(raw[k])) {
                    raw[k] = 0;
                    finite = 0;
                }
            }
            if (!finite)
                note(out->warnings, sizeof out->warnings,
                     "non-finite force samples were read as 0 N");
            /* events on the baseline-corrected force (raw is corrected in
             * place); the force indices use the same corrected signal */
            sl_force_event ev[MAX_EVENTS];
            sl_plate_event_stats est;
            int ne = 0;
            status = sl_plate_events(ev, MAX_EVENTS, &ne, &est, raw, n, &ep, evwork, err);
            if (status)
                goto done;
            int ufoot[MAX_EVENTS]; /* user contacts replace the events found (contacts.c) */
            if (c.o.contacts)
                ne = sl_pipe_contact_force_events(&c.o, pl, fr, n, ev, ufoot, MAX_EVENTS);
            nshort += est.rejected_short;
            nlight += est.rejected_light;
            if (!est.baseline_ok) {
                size_t l = strlen(nobase);
                snprintf(nobase + l, sizeof nobase - l, "%s%d", l ? ", " : "", pl + 1);
            }
            memcpy(fyf, raw, n * sizeof *fyf);
            double fc = c.o.force_cutoff_hz;
            if (fc > 0 && fc < 0.5 * fr && n > SL_FILTER_PADLEN + 1)
                sl_filter_lowpass(fyf, 1, fyf, 1, n, fr, fc, c.work, c.nwork, NULL);
            for (int k = 0; k < ne && ns < MAX_EVENTS; k++) {
                sl_strike *s = append_strike(&strikes, &ns, &cap);
                if (!s) {
                    status = sl_error_set(err, SL_ENOMEM, NULL, "out of memory");
                    goto done;
                }
                s->plate = pl;
                s->event_source = SL_EV_FORCE;
                s->foot = -1;
                /* onset refined back to where the force leaves the baseline
                 * (a quarter of the threshold, at most 20 ms back) */
                size_t on = ev[k].on, lim = (size_t)ceil(0.02 * fr);
                while (!c.o.contacts && on > 0 && ev[k].on - on < lim && raw[on - 1] > 0.25 * c.o.force_threshold_n)
                    on--;
                s->onset = (double)ev[k].on / fr;
                double onset_refined = (double)on / fr;
                s->toe_off = ev[k].complete ? (double)ev[k].off / fr : NAN;
                if (ev[k].complete) {
                    sl_force_indices(s, fyf + ev[k].on, ev[k].off - ev[k].on, fr, m->body_mass,
                                     NULL);
                } else {
                    s->stance_time = NAN;
                    s->F_imp = s->t_imp = s->loading_rate = s->avg_loading_rate = NAN;
                    s->active_peak = s->t_active = s->impulse_y = NAN;
                }
                /* COP at onset: the first loaded samples, back to the
                 * refined onset (si_onset.c, c.o.si_method) */
                double cx[SL_SI_MAX_SAMPLES], ct[SL_SI_MAX_SAMPLES], cf[SL_SI_MAX_SAMPLES];
                double cy = NAN, cl = NAN;
                double cop_sd = NAN;
                int ncx = 0;
                size_t k1 = ev[k].on + (size_t)ceil(SL_SI_FIT_WINDOW_S * fr);
                if (k1 < ev[k].on + SL_SI_MIN_SAMPLES - 1)
                    k1 = ev[k].on + SL_SI_MIN_SAMPLES - 1;
                for (size_t q = ev[k].on; q <= k1 && q < n && ncx < SL_SI_MAX_SAMPLES; q++) {
                    const double *cp = P->cop ? P->cop + 3 * q : NULL;
                    if (cp && isfinite(cp[c.paxis]) && isfinite(cp[c.vaxis])) {
                        /* in the belt frame: on a treadmill the COP travels
                         * backward with the belt */
                        ct[ncx] = ((double)q - (double)on) / fr;
                        cx[ncx] = c.psign * cp[c.paxis] + c.belt * ct[ncx];
                        cf[ncx] = raw[q];
                        ncx++;
                        cy = cp[c.vaxis];
                        cl = cp[c.laxis];
                    }
                }
                s->cop_onset = NAN;
                if (ncx > 0)
                    sl_cop_onset_fit(&s->cop_onset, &cop_sd, ct, cx, cf, ncx, c.o.si_method, NULL);
                if (c.o.contacts)
                    s->foot = ufoot[k];
                if (!has_kin) {
                    s->status = SL_STRIKE_NO_KINEMATICS;
                    snprintf(s->reason, sizeof s->reason,
                             "force-only trial: no pre-impact state, no foot, no SI");
                    continue;
                }
                /* which foot: the lower foot nearest the COP at onset */
                size_t fo = (size_t)floor(s->onset * c.rate + 0.5);
                if (fo >= c.nf)
                    fo = c.nf - 1;
                double best = INFINITY, bestd = INFINITY;
                for (int f = 0; f < 2; f++) {
                    int pa = f ? SL_P_ANKLE_R : SL_P_ANKLE_L, pf = f ? SL_P_FOOT_R : SL_P_FOOT_L;
                    const double *A = P3 + (fo * SL_NPOINT + (size_t)pa) * 3;
                    const double *F = P3 + (fo * SL_NPOINT + (size_t)pf) * 3;
                    if (isnan(s->cop_onset))
                        continue;
                    if (isnan(A[0]))
                        A = F; /* one of the two is enough to tell the feet apart */
                    if (isnan(F[0]))
                        F = A;
                    if (isnan(A[0]))
                        continue;
                    double mx = c.psign * 0.5 * (A[c.paxis] + F[c.paxis]);
                    double ml = 0.5 * (A[c.laxis] + F[c.laxis]);
                    double mh = 0.5 * (A[c.vaxis] + F[c.vaxis]) - (isnan(cy) ? 0 : cy);
                    double d = fabs(mx - s->cop_onset) + (isnan(cl) ? 0 : fabs(ml - cl));
                    double score = d + 2.0 * fabs(mh);
                    if (score < best)
                        best = score, bestd = d, s->foot = f;
                }
                if (c.o.contacts && ufoot[k] >= 0) /* the user's foot */
                    s->foot = ufoot[k], bestd = 0;
                if (s->foot < 0 || bestd > 0.4) {
                    s->foot = -1;
                    s->status = SL_STRIKE_FOOT_UNKNOWN;
                    snprintf(s->reason, sizeof s->reason,
                             "no foot within 0.4 m of the centre of pressure at onset (plate %d)",
                             pl + 1);
                    continue;
                }
                fmatched_on[nfm] = s->onset;
                fmatched_foot[nfm++] = s->foot;
                double keep = s->onset;
                s->onset = onset_refined; /* the pre-impact frame precedes the true contact */
                analyse_strike(&c, s, s->cop_onset, cop_sd, isnan(cy) ? 0.0 : cy, win);
                s->onset = keep;
                int fr_foot = s->foot == SL_FOOT_RIGHT;
                const double *A =
                    P3 + (fo * SL_NPOINT + (size_t)(fr_foot ? SL_P_ANKLE_R : SL_P_ANKLE_L)) * 3;
                const double *F =
                    P3 + (fo * SL_NPOINT + (size_t)(fr_foot ? SL_P_FOOT_R : SL_P_FOOT_L)) * 3;
                if (s->status == SL_STRIKE_OK && !foot_on_plate(P, A, F, c.vaxis)) {
                    s->status = SL_STRIKE_OFF_PLATE;
                    snprintf(
                        s->reason, sizeof s->reason,
                        "the foot is partly off plate %d (its ankle or forefoot lies more than "
                        "3 cm outside the plate's edges): force indices and SI may be wrong",
                        pl + 1);
                }
            }
        }
        sl_pipe_event_notes(out->warnings, sizeof out->warnings, nshort, nlight, nobase);
    }
    /* kinematic events not on a plate */
    if (has_kin) {
        for (int f = 0; f < 2; f++) {
            double on[MAX_EVENTS], off[MAX_EVENTS];
            int ne = c.o.contacts ? sl_pipe_contact_kin_events(&c.o, f, on, off, MAX_EVENTS)
                                  : kinematic_events(&c, f, on, off, MAX_EVENTS);
            for (int k = 0; k < ne && ns < MAX_EVENTS; k++) {
                int dup = 0;
                for (int q = 0; !c.o.contacts && q < nfm && !dup; q++)
                    dup = fmatched_foot[q] == f && fabs(fmatched_on[q] - on[k]) < 0.12;
                if (dup)
                    continue;
                sl_strike *s = append_strike(&strikes, &ns, &cap);
                if (!s) {
                    status = sl_error_set(err, SL_ENOMEM, NULL, "out of memory");
                    goto done;
                }
                s->foot = f;
                s->plate = -1;
                s->event_source = SL_EV_KINEMATIC;
                s->onset = on[k];
                s->toe_off = off[k];
                s->stance_time = off[k] - on[k];
                s->F_imp = s->t_imp = s->loading_rate = s->avg_loading_rate = NAN;
                s->active_peak = s->t_active = s->impulse_y = NAN;
                s->body_weight_n = m->body_mass * 9.81;
                if (has_force) {
                    s->status = SL_STRIKE_OFF_PLATE;
                    snprintf(s->reason, sizeof s->reason,
                             "not on a force plate (kinematic event): SI from a stated SI or "
                             "pattern, else from the foot strike angle");
                }
                analyse_strike(&c, s, NAN, NAN, 0.0, win);
            }
        }
    }
    if (ns >= MAX_EVENTS)
        note(out->warnings, sizeof out->warnings,
             "more than 512 strikes: only the first 512 found are analysed (split the trial)");
    qsort(strikes, (size_t)ns, sizeof *strikes, cmp_strike);
    status = sl_pipe_gait(out, strikes, ns, &c.o, err); /* gait.c: running, walking, unknown */
    if (status)
        goto done;
    /* the trial's fit quality: about 100 frames spread evenly over it */
    /* the trial's fit quality: about 100 frames spread evenly over it, with
     * the model used and (for the record) with the caller's lengths */
    if (has_kin && c.o.kinematic_fit) {
        fit_quality(&c, m, c.res_sum, c.res_n);
        double gs[SL_NPOINT] = {0}, gt = 0;
        long gn[SL_NPOINT] = {0}, gtn = 0;
        int same = 1;
        for (int sg = 0; sg < SL_NSEG; sg++)
            same = same && m->seg[sg].length == given_model->seg[sg].length;
        if (same) {
            memcpy(gs, c.res_sum, sizeof gs);
            memcpy(gn, c.res_n, sizeof gn);
        } else {
            fit_quality(&c, given_model, gs, gn);
        }
        for (int p = 0; p < SL_NPOINT; p++)
            gt += gs[p], gtn += gn[p];
        out->fit_rms_given_mm = gtn ? 1000.0 * sqrt(gt / gtn) : NAN;
    }
    double tot = 0;
    long totn = 0;
    for (int p = 0; p < SL_NPOINT; p++)
        if (c.res_n[p]) {
            out->rms_residual_mm[p] = 1000.0 * sqrt(c.res_sum[p] / c.res_n[p]);
            tot += c.res_sum[p];
            totn += c.res_n[p];
        }
    out->rms_residual_total_mm = totn ? 1000.0 * sqrt(tot / totn) : NAN;
    if (out->rms_residual_total_mm > SL_FIT_WARN_MM) {
        char w[200];
        snprintf(w, sizeof w,
                 "the kinematic fit leaves %.0f mm RMS (above %.0f mm): the mapped points do "
                 "not match the model's segment lengths (check the marker map and the subject's "
                 "anthropometrics); SI and indicators are rough",
                 out->rms_residual_total_mm, SL_FIT_WARN_MM);
        note(out->warnings, sizeof out->warnings, w);
    }
    if (ns == 0)
        note(out->warnings, sizeof out->warnings, "no foot strike found in the trial");
    out->options = c.o;
    if (ns > 0) {
        sl_strike *shrunk = realloc(strikes, (size_t)ns * sizeof *strikes);
        if (shrunk)
            strikes = shrunk;
        out->strikes = strikes;
        out->nstrikes = ns;
        strikes = NULL;
    }
done:
    free(strikes);
    free(fyf);
    free(win);
    free(P3);
    free(c.S);
    free(c.naive);
    free(c.work);
    if (status)
        sl_analysis_free(out);
    return status;
}
