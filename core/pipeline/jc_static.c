/* jc_static.c: calibrated anatomical systems (Cappozzo, Catani, Della Croce &
 * Leardini 1995, Clin Biomech 10:171). In the static trial each anatomical
 * landmark (epicondyles, malleoli ...) is expressed in the technical frame of
 * its segment's marker cluster; in every frame of the running trial it is
 * rebuilt from that cluster by a least-squares rigid fit (jc_rigid.c). The
 * static pose of the cluster is the technical frame's reference, so the
 * landmark's calibrated coordinate is simply its static position. */
#include <math.h>
#include <string.h>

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
    return sl_jc_rigid_fit(cluster_static, cluster_static, n, R, t, NULL, err);
}

int sl_jc_static_rebuild(const sl_jc_cal *cal, const double *cluster_now, double out[3],
                         sl_error *err) {
    double R[9], t[3];
    int rc = sl_jc_rigid_fit(&cal->cluster[0][0], cluster_now, cal->n, R, t, NULL, err);
    if (rc) {
        out[0] = out[1] = out[2] = NAN;
        return rc;
    }
    sl_jc_pose_apply(R, t, cal->landmark, out);
    return SL_OK;
}
