/* linalg.c: small dense kernels for the per-strike path (n <= SL_MAX_DOF).
 * Fixed-size row-major arrays, no allocation, loops the compiler can unroll. */
#include "strikelab/model.h"

#include <math.h>

int sl_linalg_cholesky(double L[SL_MAX_DOF][SL_MAX_DOF], int n) {
    for (int j = 0; j < n; j++) {
        double d = L[j][j];
        for (int k = 0; k < j; k++)
            d -= L[j][k] * L[j][k];
        if (!(d > 0.0))
            return SL_ESINGULAR;
        d = sqrt(d);
        L[j][j] = d;
        double inv = 1.0 / d;
        for (int i = j + 1; i < n; i++) {
            double s = L[i][j];
            for (int k = 0; k < j; k++)
                s -= L[i][k] * L[j][k];
            L[i][j] = s * inv;
        }
        for (int i = 0; i < j; i++)
            L[i][j] = 0.0; /* keep the upper triangle clean */
    }
    return SL_OK;
}

void sl_linalg_cholesky_solve(const double L[SL_MAX_DOF][SL_MAX_DOF], int n, double *b) {
    /* forward: L y = b */
    for (int i = 0; i < n; i++) {
        double s = b[i];
        for (int k = 0; k < i; k++)
            s -= L[i][k] * b[k];
        b[i] = s / L[i][i];
    }
    /* backward: L^T x = y */
    for (int i = n - 1; i >= 0; i--) {
        double s = b[i];
        for (int k = i + 1; k < n; k++)
            s -= L[k][i] * b[k];
        b[i] = s / L[i][i];
    }
}

int sl_linalg_ltdl(double H[SL_MAX_DOF][SL_MAX_DOF], const int *parent, int n) {
    for (int k = n - 1; k >= 0; k--) {
        double d = H[k][k];
        if (!(d > 0.0))
            return SL_ESINGULAR;
        for (int i = parent[k]; i >= 0; i = parent[i]) {
            double a = H[k][i] / d;
            for (int j = i; j >= 0; j = parent[j])
                H[i][j] -= H[k][j] * a;
            H[k][i] = a;
        }
    }
    return SL_OK;
}

void sl_linalg_ltdl_solve(const double H[SL_MAX_DOF][SL_MAX_DOF], const int *parent, int n,
                          double *b) {
    /* L^T y = b, leaves to root */
    for (int k = n - 1; k >= 0; k--)
        for (int i = parent[k]; i >= 0; i = parent[i])
            b[i] -= H[k][i] * b[k];
    /* D z = y */
    for (int k = 0; k < n; k++)
        b[k] /= H[k][k];
    /* L x = z, root to leaves */
    for (int k = 0; k < n; k++)
        for (int i = parent[k]; i >= 0; i = parent[i])
            b[k] -= H[k][i] * b[i];
}
