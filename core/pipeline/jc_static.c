/* jc_static.c: calibrated anatomical systems (Cappozzo, Catani, Della Croce &
 * Leardini 1995, Clin Biomech 10:171). In the static trial each anatomical
 * landmark (epicondyles, malleoli ...) is expressed in the technical frame of
 * its segment's marker cluster; in every frame of the running trial it is
 * rebuilt from that cluster by a least-squares rigid fit (jc_rigid.c). The
 * static pose of the cluster is the technical frame's reference, so the
 * landmark's calibrated coordinate is simply its static position.
 * sl_jc_cluster_check compares a cluster's static trial with the running
 * trial (a swapped, moved or lost marker). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pipeline_internal.h"
#include "strikelab/jc.h"

int sl_jc_mean_position(const sl_trial *t, int idx, double out[3]) {
    double s[3] = {0, 0, 0};
    size_t n = 0;
    if (idx < 0 || idx >= t->npoints)
        return -1;
    for (size_t f = 0; f < t->nframes; f++) {
        const double *x = t->xyz + (f * (size_t)t->npoints + (size_t)idx) * 3;
        if (isfinite(x[0]) && isfinite(x[1]) && isfinite(x[2])) {
            s[0] += x[0], s[1] += x[1], s[2] += x[2];
            n++;
        }
    }
    if (!n) {
        out[0] = out[1] = out[2] = NAN;
        return -1;
    }
    for (int k = 0; k < 3; k++)
        out[k] = s[k] / (double)n;
    return 0;
}

int sl_jc_static_calibrate(sl_jc_cal *cal, const double *cluster_static, int n,
                           const double landmark[3], sl_error *err) {
    memset(cal, 0, sizeof *cal);
    if (n > SL_JC_MAX_CLUSTER)
        return sl_error_set(err, SL_ERANGE, "cluster", "a cluster has at most %d markers, not %d",
                            SL_JC_MAX_CLUSTER, n);
    if (!(isfinite(landmark[0]) && isfinite(landmark[1]) && isfinite(landmark[2])))
        return sl_error_set(err, SL_ENODATA, "landmark", "the landmark is not in the static trial");
    cal->n = n;
    memcpy(cal->cluster, cluster_static, (size_t)n * 3 * sizeof(double));
    memcpy(cal->landmark, landmark, sizeof cal->landmark);
    /* a fit of the static pose onto itself checks 3+ non-collinear markers */
    double R[9], t[3];
    int rc = sl_jc_rigid_fit(cluster_static, cluster_static, n, R, t, NULL, err);
    if (rc == SL_OK) /* the markers seen: not collinear, so not tested again per frame */
        for (int i = 0; i < n && i < 32; i++)
            if (isfinite(cluster_static[3 * i]) && isfinite(cluster_static[3 * i + 1]) &&
                isfinite(cluster_static[3 * i + 2]))
                cal->spread_ok |= 1u << i;
    return rc;
}

int sl_jc_static_rebuild(const sl_jc_cal *cal, const double *cluster_now, double out[3],
                         sl_error *err) {
    double R[9], t[3];
    int rc = sl_jc_rigid_fit_spread(&cal->cluster[0][0], cluster_now, cal->n, cal->spread_ok, R, t,
                                    NULL, err);
    if (rc) {
        out[0] = out[1] = out[2] = NAN;
        return rc;
    }
    sl_jc_pose_apply(R, t, cal->landmark, out);
    return SL_OK;
}

/* ---- a cluster's static trial against the running trial ------------------- */

#define CHECK_FRAMES 400

/* The median distance between markers i and j of the running trial over up
 * to CHECK_FRAMES frames spread over it; NaN when never both seen. */
static double run_distance(const sl_trial *t, int i, int j) {
    double d[CHECK_FRAMES];
    size_t step = t->nframes > CHECK_FRAMES ? t->nframes / CHECK_FRAMES : 1;
    int n = 0;
    for (size_t f = 0; f < t->nframes && n < CHECK_FRAMES; f += step) {
        const double *a = t->xyz + (f * (size_t)t->npoints + (size_t)i) * 3;
        const double *b = t->xyz + (f * (size_t)t->npoints + (size_t)j) * 3;
        double s = 0;
        for (int k = 0; k < 3; k++)
            s += (a[k] - b[k]) * (a[k] - b[k]);
        if (isfinite(s))
            d[n++] = sqrt(s);
    }
    if (!n)
        return NAN;
    /* the middle order statistics by selection, not a sort: the same values */
    double hi = sl_pipe_select_kth(d, (size_t)n, (size_t)n / 2);
    if (n % 2)
        return hi;
    double lo = d[0]; /* the lower middle: the largest of d[0..n/2-1] after selection */
    for (int k = 1; k < n / 2; k++)
        if (d[k] > lo)
            lo = d[k];
    return 0.5 * (lo + hi);
}

/* The largest |running - static| distance over the present markers, with
 * static markers sa and sb exchanged (-1: none) and marker skip left out. */
static double worst_change(const double (*ds)[SL_JC_MAX_CLUSTER],
                           const double (*dr)[SL_JC_MAX_CLUSTER], int n, unsigned lost, int sa,
                           int sb, int skip) {
    double w = 0;
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++) {
            if ((lost & (1u << i)) || (lost & (1u << j)) || i == skip || j == skip)
                continue;
            int si = i == sa ? sb : i == sb ? sa : i, sj = j == sa ? sb : j == sb ? sa : j;
            double c = fabs(dr[i][j] - ds[si][sj]);
            if (isfinite(c) && c > w)
                w = c;
        }
    return w;
}

void sl_jc_cluster_check(sl_jc_check *out, const double *ref, const sl_trial *run, const int *ridx,
                         int n, double tol_m) {
    memset(out, 0, sizeof *out);
    out->a = out->b = -1;
    if (n > SL_JC_MAX_CLUSTER)
        n = SL_JC_MAX_CLUSTER;
    double ds[SL_JC_MAX_CLUSTER][SL_JC_MAX_CLUSTER], dr[SL_JC_MAX_CLUSTER][SL_JC_MAX_CLUSTER];
    int present = 0;
    for (int i = 0; i < n; i++) {
        const double *r = ref + 3 * i;
        if (ridx[i] < 0 || ridx[i] >= run->npoints || !isfinite(r[0] + r[1] + r[2]))
            out->lost |= 1u << i;
        else
            present++;
    }
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            ds[i][j] = dr[i][j] = NAN;
            if (i == j || (out->lost & ((1u << i) | (1u << j))))
                continue;
            const double *a = ref + 3 * i, *b = ref + 3 * j;
            ds[i][j] = sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                            (a[2] - b[2]) * (a[2] - b[2]));
            dr[i][j] = j > i ? run_distance(run, ridx[i], ridx[j]) : dr[j][i];
        }
    for (int i = 0; i < n; i++) /* never seen with the others in the running trial: lost */
        if (!(out->lost & (1u << i))) {
            int seen = 0;
            for (int j = 0; j < n; j++)
                seen += j != i && isfinite(dr[i][j]);
            if (!seen) {
                out->lost |= 1u << i;
                present--;
            }
        }
    out->worst_m = out->after_m =
        worst_change((const double(*)[SL_JC_MAX_CLUSTER])ds, (const double(*)[SL_JC_MAX_CLUSTER])dr,
                     n, out->lost, -1, -1, -1);
    if (present < 3 || out->worst_m <= tol_m)
        return;
    /* one pair exchanged between the trials */
    double best = INFINITY;
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++) {
            if (out->lost & ((1u << i) | (1u << j)))
                continue;
            double w = worst_change((const double(*)[SL_JC_MAX_CLUSTER])ds,
                                    (const double(*)[SL_JC_MAX_CLUSTER])dr, n, out->lost, i, j, -1);
            if (w < best)
                best = w, out->a = i, out->b = j;
        }
    if (best <= tol_m) {
        out->fault = SL_JC_FAULT_SWAPPED;
        out->after_m = best;
        return;
    }
    /* one marker moved (3 others at least must agree) */
    best = INFINITY;
    out->a = out->b = -1;
    if (present >= 4)
        for (int i = 0; i < n; i++) {
            if (out->lost & (1u << i))
                continue;
            double w =
                worst_change((const double(*)[SL_JC_MAX_CLUSTER])ds,
                             (const double(*)[SL_JC_MAX_CLUSTER])dr, n, out->lost, -1, -1, i);
            if (w < best)
                best = w, out->a = i;
        }
    if (best <= tol_m) {
        out->fault = SL_JC_FAULT_MOVED;
        out->after_m = best;
        return;
    }
    out->a = -1;
    out->fault = SL_JC_FAULT_INCONSISTENT;
}
