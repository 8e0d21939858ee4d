/* jc_rigid.c: least-squares rigid motion of a marker cluster (Soderkvist &
 * Wedin 1993, J Biomech 26:1473): the rotation that best maps the centred
 * reference onto the centred current positions. It is found as Horn's
 * (1987, J Opt Soc Am A 4:629) unit quaternion: the eigenvector of the
 * largest eigenvalue of the symmetric 4x4 matrix built from the 3x3
 * cross-covariance, by cyclic Jacobi rotations. This is the same optimum
 * as the SVD solution with the determinant sign fix (always a rotation,
 * never a reflection), in closed form for the 3x3 case and without the
 * general SVD's allocations: the joint-centre stage fits a cluster in every
 * frame. Used by the static calibration (jc_static.c) and SCoRE (jc.c). No
 * allocation. */
#include <math.h>
#include <string.h>

#include "pipeline_internal.h"
#include "strikelab/jc.h"
#include "strikelab/lists.h"

/* Jacobi sweeps at most; off-diagonal entries whose squares sum to less
 * than SL_JC_JACOBI_TOL squared times the matrix's squared norm have
 * converged (a 4x4 converges in 3-5 sweeps) */
#define SL_JC_JACOBI_SWEEPS 30
#define SL_JC_JACOBI_TOL 1e-17
/* Newton on the characteristic polynomial: at most this many steps, done
 * when a step is below SL_JC_NEWTON_TOL of the root (from above it
 * converges monotonically, quadratically near the root) */
#define SL_JC_NEWTON_ITERATIONS 50
#define SL_JC_NEWTON_TOL 1e-15
/* inverse iteration steps (each gains about -log10 of the eigenvalue gap
 * ratio, which is tiny at the computed root) and the pivot floor, relative
 * to N's largest entry */
#define SL_JC_INVERSE_ITERATIONS 3
#define SL_JC_INVERSE_TINY 1e-300

/* markers closer than this to the line through the others are collinear */
#define SL_JC_COLLINEAR_M 1e-3

static const char *const method_names[SL_JC_NMETHOD] = {SL_LIST_JC_METHOD(SL_LIST_AT)};

const char *sl_jc_method_name(int m) {
    return m >= 0 && m < SL_JC_NMETHOD ? method_names[m] : "?";
}

void sl_jc_pose_apply(const double R[9], const double t[3], const double x[3], double out[3]) {
    double y[3];
    for (int i = 0; i < 3; i++)
        y[i] = R[3 * i] * x[0] + R[3 * i + 1] * x[1] + R[3 * i + 2] * x[2] + t[i];
    memcpy(out, y, sizeof y);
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
    double phi = r <= -1 ? SL_PI / 3 : r >= 1 ? 0 : acos(r) / 3;
    double e1 = q + 2 * p * cos(phi), e3 = q + 2 * p * cos(phi + 2 * SL_PI / 3);
    return 3 * q - e1 - e3;
}

/* The eigenvector of the largest eigenvalue of the symmetric 4x4 matrix N
 * (row-major, destroyed) into q, by cyclic Jacobi rotations (Golub and Van
 * Loan, Matrix Computations, 8.5). */
static void largest_eigenvector4(double N[16], double q[4]) {
    double V[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    double norm2 = 0;
    for (int i = 0; i < 16; i++)
        norm2 += N[i] * N[i];
    double tol = SL_JC_JACOBI_TOL * SL_JC_JACOBI_TOL * norm2;
    for (int sweep = 0; sweep < SL_JC_JACOBI_SWEEPS; sweep++) {
        double off = 0;
        for (int i = 0; i < 4; i++)
            for (int j = i + 1; j < 4; j++)
                off += N[4 * i + j] * N[4 * i + j];
        if (!(off > tol))
            break;
        for (int p = 0; p < 3; p++)
            for (int r = p + 1; r < 4; r++) {
                double apr = N[4 * p + r];
                if (apr == 0)
                    continue;
                /* the rotation that zeroes N[p][r] */
                double theta = (N[4 * r + r] - N[4 * p + p]) / (2 * apr);
                double tt = (theta >= 0 ? 1 : -1) / (fabs(theta) + sqrt(theta * theta + 1));
                double c = 1 / sqrt(tt * tt + 1), sn = tt * c;
                for (int k = 0; k < 4; k++) { /* N <- N J */
                    double akp = N[4 * k + p], akr = N[4 * k + r];
                    N[4 * k + p] = c * akp - sn * akr;
                    N[4 * k + r] = sn * akp + c * akr;
                }
                for (int k = 0; k < 4; k++) { /* N <- J^T N */
                    double apk = N[4 * p + k], ark = N[4 * r + k];
                    N[4 * p + k] = c * apk - sn * ark;
                    N[4 * r + k] = sn * apk + c * ark;
                }
                for (int k = 0; k < 4; k++) { /* V <- V J */
                    double vkp = V[4 * k + p], vkr = V[4 * k + r];
                    V[4 * k + p] = c * vkp - sn * vkr;
                    V[4 * k + r] = sn * vkp + c * vkr;
                }
            }
    }
    int best = 0;
    for (int i = 1; i < 4; i++)
        if (N[4 * i + i] > N[4 * best + best])
            best = i;
    double n = 0;
    for (int k = 0; k < 4; k++)
        n += V[4 * k + best] * V[4 * k + best];
    n = sqrt(n);
    for (int k = 0; k < 4; k++)
        q[k] = V[4 * k + best] / n;
}

/* The largest eigenvalue of Horn's symmetric traceless 4x4 N: the largest
 * root of its characteristic polynomial l^4 + c2 l^2 + c1 l + c0, by Newton
 * from above (e0 >= the root: the mean of the two clusters' squared norms,
 * Theobald 2005, Acta Cryst A61:478). */
static double largest_eigenvalue4(const double N[16], double e0) {
    /* c2 = -tr(N^2)/2, c1 = -tr(N^3)/3, c0 = det(N) (N traceless) */
    double N2[16];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double s = 0;
            for (int k = 0; k < 4; k++)
                s += N[4 * i + k] * N[4 * k + j];
            N2[4 * i + j] = s;
        }
    double t2 = 0, t3 = 0;
    for (int i = 0; i < 4; i++) {
        t2 += N2[5 * i];
        for (int k = 0; k < 4; k++)
            t3 += N2[4 * i + k] * N[4 * k + i];
    }
    double t4 = 0; /* tr(N^4) = sum of N2's squares (N2 symmetric) */
    for (int i = 0; i < 16; i++)
        t4 += N2[i] * N2[i];
    /* Newton's identities: c2 = -t2/2, c1 = -t3/3, c0 = (t2^2/2 - t4)/4 */
    double c2 = -t2 / 2, c1 = -t3 / 3, c0 = (t2 * t2 / 2 - t4) / 4;
    double l = e0;
    for (int it = 0; it < SL_JC_NEWTON_ITERATIONS; it++) {
        double l2 = l * l;
        double p = (l2 + c2) * l2 + c1 * l + c0, dp = (4 * l2 + 2 * c2) * l + c1;
        if (!(fabs(dp) > 0))
            break;
        double step = p / dp;
        l -= step;
        if (!(fabs(step) > SL_JC_NEWTON_TOL * fabs(l)))
            break;
    }
    return l;
}

/* x = A^-1 b for the 4x4 A (row-major, destroyed), Gaussian elimination with
 * partial pivoting; a zero pivot is replaced by tiny (inverse iteration
 * wants the near-singular solve). */
static void solve4(double A[16], double b[4], double tiny) {
    for (int k = 0; k < 4; k++) {
        int piv = k;
        for (int i = k + 1; i < 4; i++)
            if (fabs(A[4 * i + k]) > fabs(A[4 * piv + k]))
                piv = i;
        if (piv != k) {
            for (int j = 0; j < 4; j++) {
                double tmp = A[4 * k + j];
                A[4 * k + j] = A[4 * piv + j];
                A[4 * piv + j] = tmp;
            }
            double tmp = b[k];
            b[k] = b[piv];
            b[piv] = tmp;
        }
        if (fabs(A[5 * k]) < tiny)
            A[5 * k] = A[5 * k] < 0 ? -tiny : tiny;
        for (int i = k + 1; i < 4; i++) {
            double f = A[4 * i + k] / A[5 * k];
            for (int j = k; j < 4; j++)
                A[4 * i + j] -= f * A[4 * k + j];
            b[i] -= f * b[k];
        }
    }
    for (int k = 3; k >= 0; k--) {
        double s = b[k];
        for (int j = k + 1; j < 4; j++)
            s -= A[4 * k + j] * b[j];
        b[k] = s / A[5 * k];
    }
}

/* The unit eigenvector q of N's largest eigenvalue: the eigenvalue by
 * Newton on the characteristic polynomial, the vector by inverse iteration
 * (Golub and Van Loan, 8.2.2) from the column of N - l I that best spans it;
 * Jacobi rotations if that fails. */
static void top_eigenvector4(const double N[16], double e0, double q[4]) {
    double l = largest_eigenvalue4(N, e0);
    double norm = 0;
    for (int i = 0; i < 16; i++)
        norm = fmax(norm, fabs(N[i]));
    double tiny = SL_JC_INVERSE_TINY * (norm > 0 ? norm : 1);
    double x[4] = {1, 1, 1, 1};
    int ok = isfinite(l);
    for (int it = 0; it < SL_JC_INVERSE_ITERATIONS && ok; it++) {
        double A[16];
        memcpy(A, N, sizeof A);
        for (int i = 0; i < 4; i++)
            A[5 * i] -= l;
        solve4(A, x, tiny);
        double n = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3]);
        ok = isfinite(n) && n > 0;
        for (int k = 0; k < 4 && ok; k++)
            x[k] /= n;
    }
    if (ok) {
        memcpy(q, x, sizeof x);
        return;
    }
    double W[16];
    memcpy(W, N, sizeof W);
    largest_eigenvector4(W, q);
}

/* The rotation R (row-major) that best maps the centred reference onto the
 * centred current positions, from their cross-covariance H = sum a b^T
 * (Horn 1987: R is the unit quaternion maximising q^T N q). */
static void quaternion_rotation(const double H[9], double e0, double R[9]) {
    double Sxx = H[0], Sxy = H[1], Sxz = H[2], Syx = H[3], Syy = H[4], Syz = H[5], Szx = H[6],
           Szy = H[7], Szz = H[8];
    double N[16] = {Sxx + Syy + Szz, Syz - Szy,       Szx - Sxz,        Sxy - Syx,
                    Syz - Szy,       Sxx - Syy - Szz, Sxy + Syx,        Szx + Sxz,
                    Szx - Sxz,       Sxy + Syx,       -Sxx + Syy - Szz, Syz + Szy,
                    Sxy - Syx,       Szx + Sxz,       Syz + Szy,        -Sxx - Syy + Szz};
    double q[4];
    top_eigenvector4(N, e0, q);
    double w = q[0], x = q[1], y = q[2], z = q[3];
    R[0] = w * w + x * x - y * y - z * z;
    R[1] = 2 * (x * y - w * z);
    R[2] = 2 * (x * z + w * y);
    R[3] = 2 * (y * x + w * z);
    R[4] = w * w - x * x + y * y - z * z;
    R[5] = 2 * (y * z - w * x);
    R[6] = 2 * (z * x - w * y);
    R[7] = 2 * (z * y + w * x);
    R[8] = w * w - x * x - y * y + z * z;
}

int sl_jc_rigid_fit(const double *ref, const double *cur, int n, double R[9], double t[3],
                    double *rms, sl_error *err) {
    return sl_jc_rigid_fit_spread(ref, cur, n, 0, R, t, rms, err);
}

int sl_jc_rigid_fit_spread(const double *ref, const double *cur, int n, unsigned spread_ok,
                           double R[9], double t[3], double *rms, sl_error *err) {
    double ca[3] = {0, 0, 0}, cb[3] = {0, 0, 0};
    int m = 0;
    unsigned used = 0;
    for (int i = 0; i < n; i++)
        if (sl_v3_finite(ref + 3 * i) && sl_v3_finite(cur + 3 * i)) {
            for (int k = 0; k < 3; k++)
                ca[k] += ref[3 * i + k], cb[k] += cur[3 * i + k];
            m++;
            used |= i < 32 ? 1u << i : 0;
        }
    /* the collinearity test is the reference's alone: known for spread_ok */
    int test_spread = n > 32 || used != spread_ok;
    if (m < 3)
        return sl_error_set(err, SL_ENODATA, "cluster",
                            "a rigid fit needs 3 or more markers visible in both poses, not %d", m);
    for (int k = 0; k < 3; k++)
        ca[k] /= m, cb[k] /= m;
    /* H = sum (ref_i - ca)(cur_i - cb)^T, and the reference's own scatter to
     * test collinearity */
    double H[9] = {0}, S[9] = {0};
    for (int i = 0; i < n; i++) {
        if (!(sl_v3_finite(ref + 3 * i) && sl_v3_finite(cur + 3 * i)))
            continue;
        double a[3], b[3];
        for (int k = 0; k < 3; k++)
            a[k] = ref[3 * i + k] - ca[k], b[k] = cur[3 * i + k] - cb[k];
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++)
                H[3 * r + c] += a[r] * b[c];
        if (test_spread)
            for (int r = 0; r < 3; r++)
                for (int c = 0; c < 3; c++)
                    S[3 * r + c] += a[r] * a[c];
    }
    /* the second principal spread of the reference: RMS distance from its
     * principal line */
    double l2 = test_spread ? middle_eigenvalue(S) : 0;
    if (test_spread && !(sqrt(fmax(l2, 0) / m) > SL_JC_COLLINEAR_M))
        return sl_error_set(err, SL_EINVAL, "cluster",
                            "the cluster's markers are collinear (spread %.2g mm off their line): "
                            "no rotation can be fitted",
                            1e3 * sqrt(fmax(l2, 0) / m));
    /* e0: half the two clusters' summed squared norms, >= the largest
     * eigenvalue */
    double e0 = 0;
    for (int i = 0; i < n; i++) {
        if (!(sl_v3_finite(ref + 3 * i) && sl_v3_finite(cur + 3 * i)))
            continue;
        for (int k = 0; k < 3; k++) {
            double a = ref[3 * i + k] - ca[k], b = cur[3 * i + k] - cb[k];
            e0 += 0.5 * (a * a + b * b);
        }
    }
    quaternion_rotation(H, e0, R);
    for (int r = 0; r < 3; r++)
        t[r] = cb[r] - (R[3 * r] * ca[0] + R[3 * r + 1] * ca[1] + R[3 * r + 2] * ca[2]);
    if (rms) {
        double ss = 0;
        for (int i = 0; i < n; i++) {
            if (!(sl_v3_finite(ref + 3 * i) && sl_v3_finite(cur + 3 * i)))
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
