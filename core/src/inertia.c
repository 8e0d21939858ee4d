/* inertia.c: the joint-space mass matrix of the planar tree.
 *
 * Composite rigid bodies in absolute angles. For tree segment i with near
 * point N, let c_i be N -> COM, e_i be N -> far point, m_out(i) the mass of
 * everything hanging beyond i, and h_i = m_i c_i + m_out(i) e_i. Then
 *   M[xy][xy]     = m_total I2
 *   M[xy][th_i]   = perp(h_i)                 (perp(a) = (-a_y, a_x))
 *   M[th_i][th_i] = I_i + m_i |c_i|^2 + m_out(i) |e_i|^2
 *   M[th_j][th_i] = e_j . h_i                 (j a strict ancestor of i)
 * and zero between segments on different branches. O(n * depth). The
 * masses, I_i + m_i |c_i|^2 + m_out(i) L_i^2 and h_i in the segment's frame
 * depend on the model only: sl_tree_build computes them once. */
#include "strikelab/model.h"

#include <math.h>
#include <string.h>

#include "internal.h"

void sl_inertia_mass_matrix(double M[SL_MAX_DOF][SL_MAX_DOF], const sl_tree *t, const sl_model *m,
                            const sl_state *st) {
    (void)m; /* its constants are the tree's (sl_tree_build) */
    int n = t->nq;
    double e[SL_MAX_SEG][2], h[SL_MAX_SEG][2];
    /* the n rows in use, whole: one memset instead of a call per row */
    memset(M, 0, sizeof M[0] * (size_t)n);
    for (int i = 0; i < t->nseg; i++) {
        double cs = st->cs[i], sn = st->sn[i];
        e[i][0] = t->seg_len[i] * cs;
        e[i][1] = t->seg_len[i] * sn;
        sl_rot(h[i], cs, sn, t->seg_h[i][0], t->seg_h[i][1]);
        int a = 2 + i;
        M[a][a] = t->seg_jj[i];
        M[0][a] = M[a][0] = -h[i][1];
        M[1][a] = M[a][1] = h[i][0];
    }
    M[0][0] = M[1][1] = t->total_mass;

    /* coupling with every ancestor */
    for (int i = 0; i < t->nseg; i++)
        for (int j = t->parent[i]; j >= 0; j = t->parent[j]) {
            double v = e[j][0] * h[i][0] + e[j][1] * h[i][1];
            M[2 + j][2 + i] = M[2 + i][2 + j] = v;
        }
}

void sl_inertia_packed(double *D, double *P, const sl_tree *t, const sl_state *st) {
    const sl_dof_tree *d = &t->dof;
    double e[SL_MAX_SEG][2];
    D[0] = D[1] = t->total_mass;
    P[d->off[1]] = 0.0; /* M[y][x] */
    for (int i = 0; i < t->nseg; i++) {
        double cs = st->cs[i], sn = st->sn[i], h[2];
        e[i][0] = t->seg_len[i] * cs;
        e[i][1] = t->seg_len[i] * sn;
        sl_rot(h, cs, sn, t->seg_h[i][0], t->seg_h[i][1]);
        D[2 + i] = t->seg_jj[i];
        /* row 2 + i: its ancestor angles nearest first, then y, x */
        double *r = P + d->off[2 + i];
        int a = 0;
        for (int j = t->parent[i]; j >= 0; j = t->parent[j])
            r[a++] = e[j][0] * h[0] + e[j][1] * h[1];
        r[a] = h[0];
        r[a + 1] = -h[1];
    }
}

void sl_inertia_reduce(double Mr[SL_MAX_DOF][SL_MAX_DOF], const double M[SL_MAX_DOF][SL_MAX_DOF],
                       const sl_tree *t) {
    const int *col = t->red_col;
    for (int r = 0; r < t->ndof; r++)
        for (int c = 0; c < t->ndof; c++)
            Mr[r][c] = 0.0;
    for (int r = 0; r < t->nq; r++)
        for (int c = 0; c < t->nq; c++)
            Mr[col[r]][col[c]] += M[r][c];
}
