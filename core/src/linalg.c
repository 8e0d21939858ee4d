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
