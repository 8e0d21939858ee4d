/* jc_rigid.c: least-squares rigid motion of a marker cluster (Soderkvist &
 * Wedin 1993, J Biomech 26:1473): the rotation from the SVD of the 3x3
 * cross-covariance of the centred reference and current positions, with the
 * determinant sign fix so that it is never a reflection. Used by the static
 * calibration (jc_static.c) and SCoRE (jc_functional.c). No allocation: GSL
 * works on views of stack arrays. */
#include <math.h>
#include <string.h>

#include <gsl/gsl_linalg.h>

#include "strikelab/jc.h"

/* markers closer than this to the line through the others are collinear */
#define SL_JC_COLLINEAR_M 1e-3
#define SL_JC_PI 3.14159265358979323846

static const char *const method_names[SL_JC_NMETHOD] = {
    "missing", "marker", "landmarks", "regression", "static", "functional", "estimated"};

const char *sl_jc_method_name(int m) {
    return m >= 0 && m < SL_JC_NMETHOD ? method_names[m] : "?";
}

void sl_jc_pose_apply(const double R[9], const double t[3], const double x[3], double out[3]) {
    double y[3];
    for (int i = 0; i < 3; i++)
        y[i] = R[3 * i] * x[0] + R[3 * i + 1] * x[1] + R[3 * i + 2] * x[2] + t[i];
    memcpy(out, y, sizeof y);
}

static int finite3(const double *x) {
    return isfinite(x[0]) && isfinite(x[1]) && isfinite(x[2]);
}

/* middle eigenvalue of a symmetric 3x3 matrix, closed form (the
 * trigonometric solution of the characteristic cubic) */
static double middle_eigenvalue(const double *A) {
    double p1 = A[1] * A[1] + A[2] * A[2] + A[5] * A[5];
    double q = (A[0] + A[4] + A[8]) / 3;
    double d0 = A[0] - q, d1 = A[4] - q, d2 = A[8] - q;
    double p2 = d0 * d0 + d1 * d1 + d2 * d2 + 2 * p1;
    if (!(p2 > 0))
        return q;
    double p = sqrt(p2 / 6);
    double B[9];
    for (int i = 0; i < 9; i++)
        B[i] = A[i] / p;
    B[0] = d0 / p, B[4] = d1 / p, B[8] = d2 / p;
    double r = 0.5 * (B[0] * (B[4] * B[8] - B[5] * B[7]) - B[1] * (B[3] * B[8] - B[5] * B[6]) +
                      B[2] * (B[3] * B[7] - B[4] * B[6]));
    double phi = r <= -1 ? SL_JC_PI / 3 : r >= 1 ? 0 : acos(r) / 3;
    double e1 = q + 2 * p * cos(phi), e3 = q + 2 * p * cos(phi + 2 * SL_JC_PI / 3);
    return 3 * q - e1 - e3;
}

int sl_jc_rigid_fit(const double *ref, const double *cur, int n, double R[9], double t[3],
                    double *rms, sl_error *err) {
    double ca[3] = {0, 0, 0}, cb[3] = {0, 0, 0};
    int m = 0;
    for (int i = 0; i < n; i++)
        if (finite3(ref + 3 * i) && finite3(cur + 3 * i)) {
            for (int k = 0; k < 3; k++)
                ca[k] += ref[3 * i + k], cb[k] += cur[3 * i + k];
            m++;
        }
    if (m < 3)
        return sl_error_set(err, SL_ENODATA, "cluster",
                            "a rigid fit needs 3 or more markers visible in both poses, not %d",
                            m);
    for (int k = 0; k < 3; k++)
        ca[k] /= m, cb[k] /= m;
    /* H = sum (ref_i - ca)(cur_i - cb)^T, and the reference's own scatter to
     * test collinearity */
    double H[9] = {0}, S[9] = {0};
    for (int i = 0; i < n; i++) {
        if (!(finite3(ref + 3 * i) && finite3(cur + 3 * i)))
            continue;
        double a[3], b[3];
        for (int k = 0; k < 3; k++)
            a[k] = ref[3 * i + k] - ca[k], b[k] = cur[3 * i + k] - cb[k];
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++)
                H[3 * r + c] += a[r] * b[c], S[3 * r + c] += a[r] * a[c];
    }
    /* the second principal spread of the reference: RMS distance from its
     * principal line */
    double l2 = middle_eigenvalue(S);
    if (!(sqrt(fmax(l2, 0) / m) > SL_JC_COLLINEAR_M))
        return sl_error_set(err, SL_EINVAL, "cluster",
                            "the cluster's markers are collinear (spread %.2g mm off their line): "
                            "no rotation can be fitted",
                            1e3 * sqrt(fmax(l2, 0) / m));
    double V[9], sv[3], wk[3];
    gsl_matrix_view Vv = gsl_matrix_view_array(V, 3, 3);
    gsl_vector_view sw = gsl_vector_view_array(sv, 3);
    gsl_vector_view ww = gsl_vector_view_array(wk, 3);
    /* H = U diag(s) V^T; R = V diag(1, 1, det(V U^T)) U^T */
    double U[9];
    memcpy(U, H, sizeof U);
    gsl_matrix_view Uv = gsl_matrix_view_array(U, 3, 3);
    gsl_linalg_SV_decomp(&Uv.matrix, &Vv.matrix, &sw.vector, &ww.vector);
    double d = (V[0] * (V[4] * V[8] - V[5] * V[7]) - V[1] * (V[3] * V[8] - V[5] * V[6]) +
                V[2] * (V[3] * V[7] - V[4] * V[6])) *
               (U[0] * (U[4] * U[8] - U[5] * U[7]) - U[1] * (U[3] * U[8] - U[5] * U[6]) +
                U[2] * (U[3] * U[7] - U[4] * U[6]));
    double D[3] = {1, 1, d < 0 ? -1 : 1};
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            double s = 0;
            for (int k = 0; k < 3; k++)
                s += V[3 * r + k] * D[k] * U[3 * c + k];
            R[3 * r + c] = s;
        }
    for (int r = 0; r < 3; r++)
        t[r] = cb[r] - (R[3 * r] * ca[0] + R[3 * r + 1] * ca[1] + R[3 * r + 2] * ca[2]);
    if (rms) {
        double ss = 0;
        for (int i = 0; i < n; i++) {
            if (!(finite3(ref + 3 * i) && finite3(cur + 3 * i)))
                continue;
            double y[3];
            sl_jc_pose_apply(R, t, ref + 3 * i, y);
            for (int k = 0; k < 3; k++)
                ss += (y[k] - cur[3 * i + k]) * (y[k] - cur[3 * i + k]);
        }
        *rms = sqrt(ss / m);
    }
    return SL_OK;
}
