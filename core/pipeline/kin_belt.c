/* kin_belt.c: foot contacts from the kinematics on a treadmill: a foot is
 * on the belt while it moves backward with the belt. The default kinematic
 * detector (the sole line's height, kin_events.c) needs the model's sole to
 * sit where the shoe's does and a ground level estimated from the trial; on
 * RBDS001runT25 (markers only, checked against the same trial's plate) it
 * found stances of 0.105-0.138 s where the plate says 0.27-0.30 s (onset 43
 * ms late, toe-off 119 ms early), and on the RIC cluster-only trials 0.08-0.14
 * s. On a treadmill the contact has a direct kinematic sign instead: no slip,
 * so the foot's horizontal velocity equals the belt's. A frame is in contact
 * when the ankle or the foot point (P1) moves backward at the belt speed
 * within SL_PIPE_BELT_TOL of it, and the foot is low (its lower point within
 * SL_PIPE_BELT_LOW_M of its 10th percentile height); a run of such frames
 * longer than min_stance_s is a stance, its ends interpolated where the
 * speed crosses the band. On RBDS001runT25 this gives onsets 10 ms after
 * the plate's (0-17 ms) and toe-offs within -10..+17 ms, stance 0.273 s
 * median against the plate's 0.277 s (docs/pipeline.md, "Treadmill
 * contacts from the belt speed"). Uses the arena's kin[2 nf] region. */
#include <math.h>
#include <stdlib.h>

#include "events.h"
#include "pipeline_internal.h"

/* in contact: |v + belt| below this fraction of the belt speed */
#define SL_PIPE_BELT_TOL 0.3
/* ... and the lower of the ankle and the foot point within this (m) of its
 * low level (the foot moves with the belt only when down; the model's sole
 * is not used: it need not sit where the shoe's does, the cause of the sole
 * detector's short stances; requiring the sole down at touchdown made the
 * RBDS toe-offs 27 ms early and the onsets 13 ms late) */
#define SL_PIPE_BELT_LOW_M 0.05
/* the low level: the 1/SL_PIPE_BELT_LOW_DIV quantile of that point's height */
#define SL_PIPE_BELT_LOW_DIV 10

/* the speed the stance foot moves at is measured (the median backward
 * speed of the foot point over the low frames); when it differs from the
 * belt speed by more than this fraction, it is the band's centre */
#define SL_PIPE_BELT_MISMATCH 0.1

/* horizontal velocity (m/s) of point p at frame i (central difference), NaN
 * at the ends or in a gap */
static double vx(const sl_pipe_ctx *c, const sl_pipe_ws *w, size_t i, int p) {
    if (i == 0 || i + 1 >= c->nf)
        return NAN;
    return (sl_pipe_S(c, w, i + 1, p)[0] - sl_pipe_S(c, w, i - 1, p)[0]) * 0.5 * c->rate;
}

/* how far inside the band frame i is (> 0 in contact speed), NaN unknown:
 * the better of the ankle and the foot point */
static double margin(const sl_pipe_ctx *c, const sl_pipe_ws *w, size_t i, int pa, int pf,
                     double belt) {
    double tol = SL_PIPE_BELT_TOL * belt;
    double a = tol - fabs(vx(c, w, i, pa) + belt), f = tol - fabs(vx(c, w, i, pf) + belt);
    return isnan(a) ? f : isnan(f) ? a : fmax(a, f);
}

int sl_pipe_belt_events(const sl_pipe_ctx *c, const sl_pipe_ws *w, int foot, double *on,
                        double *off, int max, double *stance_speed) {
    *stance_speed = NAN;
    int pa = foot == SL_FOOT_RIGHT ? SL_P_ANKLE_R : SL_P_ANKLE_L;
    int pf = foot == SL_FOOT_RIGHT ? SL_P_FOOT_R : SL_P_FOOT_L;
    if (!(c->present & (1u << pa)) || !(c->present & (1u << pf)) || !(c->belt > 0) || c->nf < 8)
        return 0;
    size_t nf = c->nf, nv = 0;
    double *low = w->kin, *sorted = w->kin + nf;
    for (size_t i = 0; i < nf; i++) {
        low[i] = fmin(sl_pipe_S(c, w, i, pa)[1], sl_pipe_S(c, w, i, pf)[1]);
        if (isnan(sl_pipe_S(c, w, i, pa)[1]) || isnan(sl_pipe_S(c, w, i, pf)[1]))
            low[i] = NAN;
        if (!isnan(low[i]))
            sorted[nv++] = low[i];
    }
    if (nv < 8)
        return 0;
    /* order statistics by selection, not a sort: the same values */
    double lev = sl_pipe_select_kth(sorted, nv, nv / SL_PIPE_BELT_LOW_DIV) + SL_PIPE_BELT_LOW_M;
    size_t ns = 0;
    for (size_t i = 1; i + 1 < nf; i++) {
        double v = vx(c, w, i, pf);
        if (low[i] <= lev && v < 0)
            sorted[ns++] = -v;
    }
    double belt = c->belt;
    if (ns >= 8) {
        *stance_speed = sl_pipe_select_kth(sorted, ns, ns / 2);
        if (fabs(*stance_speed - belt) > SL_PIPE_BELT_MISMATCH * belt)
            belt = *stance_speed;
    }
    int n = 0;
    size_t i = 1;
    while (i + 1 < nf && n < max) {
        double m = margin(c, w, i, pa, pf, belt);
        if (!(m > 0) || !(low[i] <= lev)) {
            i++;
            continue;
        }
        size_t j = i;
        while (j + 1 < nf && margin(c, w, j, pa, pf, belt) > 0 && low[j] <= lev)
            j++;
        /* [i, j): in contact; the ends where the margin crosses 0 */
        double m0 = margin(c, w, i - 1, pa, pf, belt), m1 = margin(c, w, j, pa, pf, belt);
        double t0 = (double)i, t1 = (double)(j - 1);
        if (isfinite(m0) && m0 <= 0 && m > m0)
            t0 = (double)i - m / (m - m0);
        double mj = margin(c, w, j - 1, pa, pf, belt);
        if (isfinite(m1) && m1 <= 0 && mj > m1 && low[j] <= lev)
            t1 = (double)(j - 1) + mj / (mj - m1);
        int partial =
            i <= 1 || j + 1 >= nf || isnan(m0) || isnan(m1) || isnan(low[i - 1]) || isnan(low[j]);
        if (!partial && (t1 - t0) / c->rate >= c->o.min_stance_s &&
            (t1 - t0) / c->rate <= c->o.max_stance_s) {
            on[n] = t0 / c->rate;
            off[n] = t1 / c->rate;
            n++;
        }
        i = j + 1;
    }
    return n;
}
