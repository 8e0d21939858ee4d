/* kin_events.c: foot contacts from the kinematics alone, for strikes not on
 * a plate (the events stage, stage_events.c, calls them). Two detectors
 * (options.kin_event_method, docs/pipeline.md compares them): the height of
 * the model's sole line above the ground (default), and O'Connor et al.
 * (2007)'s foot-velocity algorithm. Both read the sagittal points of the
 * arena and use its kin[2 nf] region; no allocation. */
#include <math.h>
#include <stdlib.h>

#include "events.h"
#include "pipeline_internal.h"
#include "strikelab/filter.h"

/* Both detectors smooth the foot's signal at this multiple of the
 * kinematic cut-off, at most this fraction of the point rate. */
#define SL_PIPE_KEV_CUTOFF_FACTOR 2.0
#define SL_PIPE_KEV_MAX_CUTOFF_RATE 0.4

/* sole detector: fewer frames (or valid heights) than this find nothing */
#define SL_PIPE_SOLE_MIN_FRAMES 8
/* the ground level is the 1/SL_PIPE_SOLE_GROUND_DIV quantile of the sole's
 * lowest point over the trial (the 10th percentile) */
#define SL_PIPE_SOLE_GROUND_DIV 10
/* onset: the sole comes down to this height above the ground (m) ... */
#define SL_PIPE_SOLE_ON_M 0.002
/* ... after at least SL_PIPE_SOLE_AIR_S with it above SL_PIPE_SOLE_AIR_M */
#define SL_PIPE_SOLE_AIR_M 0.03
#define SL_PIPE_SOLE_AIR_S 0.05
/* toe-off: the sole rises above this height again (m) */
#define SL_PIPE_SOLE_OFF_M 0.01

/* FVA: a trial shorter than this many filter paddings finds nothing */
#define SL_PIPE_FVA_MIN_PADLENS 3
/* the velocity minimum counts while the foot is in the lower this fraction
 * of its height range */
#define SL_PIPE_FVA_LOW_FRACTION 0.5
/* the impact's acceleration peak is searched this long after the velocity
 * minimum (s) ... */
#define SL_PIPE_FVA_IMPACT_WINDOW_S 0.15
/* ... as the first local maximum above this fraction of the largest */
#define SL_PIPE_FVA_PEAK_FRACTION 0.3
/* two onsets of one foot at least this far apart (s) */
#define SL_PIPE_FVA_MIN_SEPARATION_S 0.2

int sl_pipe_cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* Ankle and foot points of foot (SL_FOOT_RIGHT / LEFT). */
static void foot_points(int foot, int *pa, int *pf) {
    int r = foot == SL_FOOT_RIGHT;
    *pa = r ? SL_P_ANKLE_R : SL_P_ANKLE_L;
    *pf = r ? SL_P_FOOT_R : SL_P_FOOT_L;
}

/* One impact of the foot centre's filtered height y and vertical velocity
 * vy[0..len-1] from a velocity minimum at k: the first local maximum of the
 * upward acceleration above SL_PIPE_FVA_PEAK_FRACTION of the largest in the
 * window after k (the impact, not the foot flat after a heel strike); k if
 * none. */
static size_t fva_impact(const double *vy, size_t len, size_t k, double rate) {
    size_t best = k;
    double bacc = -INFINITY;
    size_t kend = k + (size_t)ceil(SL_PIPE_FVA_IMPACT_WINDOW_S * rate);
    for (size_t q = k + 1; q + 1 < len && q <= kend; q++) {
        double av = (vy[q + 1] - vy[q - 1]) * 0.5 * rate;
        if (av > bacc)
            bacc = av;
    }
    for (size_t q = k + 1; q + 2 < len && q <= kend; q++) {
        double a0 = (vy[q] - vy[q - 1]) * rate, a1 = (vy[q + 1] - vy[q]) * rate,
               a2 = (vy[q + 2] - vy[q + 1]) * rate;
        if (a1 >= a0 && a1 >= a2 && a1 > SL_PIPE_FVA_PEAK_FRACTION * bacc) {
            best = q;
            break;
        }
    }
    return best;
}

/* Toe-off after the impact at best: the next local maximum of vy above the
 * threshold, within max_stance_s; NaN if none. i: the run's first frame. */
static double fva_toe_off(const sl_pipe_ctx *c, const double *vy, size_t len, size_t best,
                          size_t i) {
    for (size_t q = best + 1; q + 1 < len; q++) {
        if ((double)(q - best) / c->rate > c->o.max_stance_s)
            break;
        if (vy[q] >= vy[q - 1] && vy[q] > vy[q + 1] && vy[q] > c->o.foot_vel_threshold)
            return (double)(i + q) / c->rate;
    }
    return NAN;
}

int sl_pipe_fva_events(const sl_pipe_ctx *c, const sl_pipe_ws *w, int foot, double *on, double *off,
                       int max) {
    int pa, pf;
    foot_points(foot, &pa, &pf);
    if (!(c->present & (1u << pa)) || !(c->present & (1u << pf)) ||
        c->nf < SL_PIPE_FVA_MIN_PADLENS * SL_FILTER_PADLEN)
        return 0;
    size_t nf = c->nf;
    double *y = w->kin, *vy = y + nf;
    int n = 0;
    /* contiguous runs without NaN are processed separately */
    size_t i = 0;
    while (i < nf && n < max) {
        while (i < nf && (isnan(sl_pipe_S(c, w, i, pa)[1]) || isnan(sl_pipe_S(c, w, i, pf)[1])))
            i++;
        size_t j = i;
        while (j < nf && !isnan(sl_pipe_S(c, w, j, pa)[1]) && !isnan(sl_pipe_S(c, w, j, pf)[1]))
            j++;
        size_t len = j - i;
        if (len > SL_FILTER_PADLEN + 2 && len * 1 <= w->nwork) {
            double ymin = INFINITY, ymax = -INFINITY;
            for (size_t k = 0; k < len; k++) {
                y[k] = 0.5 * (sl_pipe_S(c, w, i + k, pa)[1] + sl_pipe_S(c, w, i + k, pf)[1]);
                ymin = fmin(ymin, y[k]), ymax = fmax(ymax, y[k]);
            }
            double fc = SL_PIPE_KEV_CUTOFF_FACTOR * c->o.kin_cutoff_hz;
            if (fc > SL_PIPE_KEV_MAX_CUTOFF_RATE * c->rate)
                fc = SL_PIPE_KEV_MAX_CUTOFF_RATE * c->rate;
            /* a run the filter cannot take (too short for its padding,
             * scratch too small) gives no event: never an unfiltered one */
            if ((fc > 0 && sl_filter_lowpass(y, 1, y, 1, len, c->rate, fc, w->work, w->nwork,
                                             NULL) != SL_OK) ||
                sl_filter_diff(vy, 1, y, 1, len, c->rate, NULL) != SL_OK) {
                i = j;
                continue;
            }
            /* O'Connor's velocity minimum brackets the impact; the peak
             * upward acceleration after it is the onset */
            double last = -INFINITY;
            for (size_t k = 1; k + 1 < len && n < max; k++) {
                if (vy[k] <= vy[k - 1] && vy[k] < vy[k + 1] && vy[k] < -c->o.foot_vel_threshold &&
                    y[k] < ymin + SL_PIPE_FVA_LOW_FRACTION * (ymax - ymin)) {
                    size_t best = fva_impact(vy, len, k, c->rate);
                    double t = (double)(i + best) / c->rate;
                    if (t - last < SL_PIPE_FVA_MIN_SEPARATION_S)
                        continue;
                    last = t;
                    on[n] = t;
                    off[n] = fva_toe_off(c, vy, len, best, i);
                    n++;
                }
            }
        }
        i = j;
    }
    return n;
}

/* The lowest of the sole's two contact points (SI 0.15, the heel strike,
 * and 0.73, P1: the straight sole's ends stand for a rounded heel and
 * flexible toes) in frame i, world height; NaN without the foot. */
static double sole_height(const sl_pipe_ctx *c, const sl_pipe_ws *w, const sl_sole *so, size_t i,
                          int pa, int pf) {
    const double *A = sl_pipe_S(c, w, i, pa), *F = sl_pipe_S(c, w, i, pf);
    double ux = F[0] - A[0], uy = F[1] - A[1], L = hypot(ux, uy);
    if (isnan(L) || L < SL_PIPE_MIN_FOOT_LEN_M)
        return NAN;
    ux /= L, uy /= L;
    /* world y of a local point (x', y'): A_y + x' uy + y' ux */
    double hy[2];
    for (int q = 0; q < 2; q++) {
        double si = q ? SL_SI_TYPICAL_FFS : SL_SI_TYPICAL_RFS;
        double lx = so->heel[0] + si * (so->toe[0] - so->heel[0]);
        double ly = so->heel[1] + si * (so->toe[1] - so->heel[1]);
        hy[q] = A[1] + lx * uy + ly * ux;
    }
    return fmin(hy[0], hy[1]);
}

/* Light smoothing of h[0..nf-1] (each run without NaN) against marker
 * noise. */
static void smooth_runs(const sl_pipe_ctx *c, const sl_pipe_ws *w, double *h, size_t nf) {
    size_t i0 = 0;
    while (i0 < nf) {
        while (i0 < nf && isnan(h[i0]))
            i0++;
        size_t i1 = i0;
        while (i1 < nf && !isnan(h[i1]))
            i1++;
        double fc = fmin(SL_PIPE_KEV_CUTOFF_FACTOR * c->o.kin_cutoff_hz,
                         SL_PIPE_KEV_MAX_CUTOFF_RATE * c->rate);
        /* a run the filter cannot take gives no heights (no event), never
         * unfiltered ones */
        if (i1 - i0 > SL_FILTER_PADLEN + 1 && fc > 0 &&
            sl_filter_lowpass(h + i0, 1, h + i0, 1, i1 - i0, c->rate, fc, w->work, w->nwork,
                              NULL) != SL_OK)
            for (size_t k = i0; k < i1; k++)
                h[k] = NAN;
        i0 = i1;
    }
}

int sl_pipe_sole_events(const sl_pipe_ctx *c, const sl_pipe_ws *w, int foot, double *on,
                        double *off, int max) {
    int pa, pf;
    foot_points(foot, &pa, &pf);
    if (!(c->present & (1u << pa)) || !(c->present & (1u << pf)) || c->nf < SL_PIPE_SOLE_MIN_FRAMES)
        return 0;
    size_t nf = c->nf;
    double *h = w->kin, *sorted = h + nf;
    const sl_sole *so = &c->m->sole[foot];
    for (size_t i = 0; i < nf; i++)
        h[i] = sole_height(c, w, so, i, pa, pf);
    smooth_runs(c, w, h, nf);
    size_t nv = 0;
    for (size_t i = 0; i < nf; i++)
        if (!isnan(h[i]))
            sorted[nv++] = h[i];
    if (nv < SL_PIPE_SOLE_MIN_FRAMES)
        return 0;
    /* an order statistic by selection, not a sort: the same value */
    double ground = sl_pipe_select_kth(sorted, nv, nv / SL_PIPE_SOLE_GROUND_DIV);
    const double lev_on = ground + SL_PIPE_SOLE_ON_M, lev_air = ground + SL_PIPE_SOLE_AIR_M,
                 lev_off = ground + SL_PIPE_SOLE_OFF_M;
    size_t air_need = (size_t)ceil(SL_PIPE_SOLE_AIR_S * c->rate);
    size_t air = 0;
    int n = 0;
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
                if (off[n - 1] - on[n - 1] < c->o.min_stance_s)
                    n--; /* a touch, not a stance */
            }
            in_contact = 0;
            air = 0;
        }
    }
    return n;
}
