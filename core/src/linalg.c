/* linalg.c: small dense kernels for the per-strike path (n <= SL_MAX_DOF).
 * Fixed-size row-major arrays, no allocation, loops the compiler can unroll. */
#include "strikelab/model.h"

#include <math.h>

#include "internal.h"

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

void sl_dof_tree_init(sl_dof_tree *d, const int *parent, int n) {
    d->n = n;
    int off = 0;
    for (int k = 0; k < n; k++) {
        d->parent[k] = (signed char)parent[k];
        int na = 0;
        for (int i = parent[k]; i >= 0; i = parent[i])
            d->anc[k][na++] = (unsigned char)i;
        d->nanc[k] = (unsigned char)na;
        d->off[k] = (unsigned char)off;
        off += na;
    }
}

int sl_ltdl_packed(double *P, double *D, double *Dinv, const sl_dof_tree *t) {
    for (int k = t->n - 1; k >= 0; k--) {
        double d = D[k];
        if (!(d > 0.0))
            return SL_ESINGULAR;
        const unsigned char *A = t->anc[k];
        int na = t->nanc[k];
        double inv = 1.0 / d; /* one division per row, not one per ancestor */
        Dinv[k] = inv;
        double *Rk = P + t->off[k];
        for (int a = 0; a < na; a++) {
            int i = A[a];
            double f = Rk[a] * inv;
            /* the ancestors of i are the rest of k's list, so the entries of
             * i to update are the first na - a - 1 of its packed row */
            double *Ri = P + t->off[i];
            D[i] -= Rk[a] * f;
            for (int b = a + 1; b < na; b++)
                Ri[b - a - 1] -= Rk[b] * f;
            Rk[a] = f;
        }
    }
    return SL_OK;
}

int sl_ltdl_packed_xy(double *P, double *D, double *Dinv, const sl_dof_tree *t) {
    /* rows 0 and 1 (every other row's last two ancestors) in registers:
     * through memory, each of their updates waited for the one before */
    double d0 = D[0], d1 = D[1], r10 = P[t->off[1]];
    for (int k = t->n - 1; k >= 2; k--) {
        double d = D[k];
        if (!(d > 0.0))
            return SL_ESINGULAR;
        const unsigned char *A = t->anc[k];
        int na = t->nanc[k], nang = na - 2;
        double inv = 1.0 / d;
        Dinv[k] = inv;
        double *Rk = P + t->off[k];
        for (int a = 0; a < nang; a++) {
            double f = Rk[a] * inv;
            double *Ri = P + t->off[A[a]];
            D[A[a]] -= Rk[a] * f;
            for (int b = a + 1; b < na; b++)
                Ri[b - a - 1] -= Rk[b] * f;
            Rk[a] = f;
        }
        double ry = Rk[nang], rx = Rk[nang + 1];
        double fy = ry * inv;
        d1 -= ry * fy;
        r10 -= rx * fy;
        double fx = rx * inv;
        d0 -= rx * fx;
        Rk[nang] = fy;
        Rk[nang + 1] = fx;
    }
    D[1] = d1;
    if (!(d1 > 0.0))
        return SL_ESINGULAR;
    double inv1 = 1.0 / d1, f = r10 * inv1;
    Dinv[1] = inv1;
    d0 -= r10 * f;
    P[t->off[1]] = f;
    D[0] = d0;
    if (!(d0 > 0.0))
        return SL_ESINGULAR;
    Dinv[0] = 1.0 / d0;
    return SL_OK;
}

int sl_linalg_ltdl(double H[SL_MAX_DOF][SL_MAX_DOF], const sl_dof_tree *t) {
    double P[SL_DOF_PACKED], D[SL_MAX_DOF], Dinv[SL_MAX_DOF];
    for (int k = 0; k < t->n; k++) {
        D[k] = H[k][k];
        for (int a = 0; a < t->nanc[k]; a++)
            P[t->off[k] + a] = H[k][t->anc[k][a]];
    }
    int rc = sl_ltdl_packed(P, D, Dinv, t);
    for (int k = 0; k < t->n; k++) {
        H[k][k] = D[k];
        for (int a = 0; a < t->nanc[k]; a++)
            H[k][t->anc[k][a]] = P[t->off[k] + a];
    }
    return rc;
}

void sl_ltdl_solve_packed(const double *P, const double *Dinv, const sl_dof_tree *t, double *b) {
    int n = t->n;
    /* L^T y = b, leaves to root (b is often zero away from the root chain:
     * impulses act through the contact foot's coordinates) */
    for (int k = n - 1; k >= 0; k--) {
        double bk = b[k];
        if (bk == 0.0)
            continue;
        const double *Rk = P + t->off[k];
        for (int a = 0; a < t->nanc[k]; a++)
            b[t->anc[k][a]] -= Rk[a] * bk;
    }
    /* D z = y */
    for (int k = 0; k < n; k++)
        b[k] *= Dinv[k];
    /* L x = z, root to leaves */
    for (int k = 0; k < n; k++) {
        const double *Rk = P + t->off[k];
        double s = b[k];
        for (int a = 0; a < t->nanc[k]; a++)
            s -= Rk[a] * b[t->anc[k][a]];
        b[k] = s;
    }
}

void sl_linalg_ltdl_solve(const double H[SL_MAX_DOF][SL_MAX_DOF], const sl_dof_tree *t, double *b) {
    int n = t->n;
    /* L^T y = b, leaves to root (b is often zero away from the root chain:
     * impulses act through the contact foot's coordinates) */
    for (int k = n - 1; k >= 0; k--) {
        double bk = b[k];
        if (bk == 0.0)
            continue;
        for (int a = 0; a < t->nanc[k]; a++)
            b[t->anc[k][a]] -= H[k][t->anc[k][a]] * bk;
    }
    /* D z = y */
    for (int k = 0; k < n; k++)
        b[k] /= H[k][k];
    /* L x = z, root to leaves */
    for (int k = 0; k < n; k++) {
        double s = b[k];
        for (int a = 0; a < t->nanc[k]; a++)
            s -= H[k][t->anc[k][a]] * b[t->anc[k][a]];
        b[k] = s;
    }
}
