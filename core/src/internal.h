/* internal.h: helpers shared by the core's source files, not public API. */
#ifndef SL_CORE_INTERNAL_H
#define SL_CORE_INTERNAL_H

#include "strikelab/constants.h"
#include "strikelab/model.h"

/* Rotate local (x, y) by angle th with precomputed cos/sin. */
static inline void sl_rot(double out[2], double c, double s, double x, double y) {
    out[0] = c * x - s * y;
    out[1] = s * x + c * y;
}

/* A tree-sparse matrix packed (sl_dof_tree's off): D[k] the diagonal,
 * P[off[k] + a] the entry of row k at its a-th ancestor (anc[k][a]). */

/* LTDL in place on the packed rows: same operations, same order as
 * sl_linalg_ltdl; Dinv[k] = 1 / D[k] of the factor. */
int sl_ltdl_packed(double *P, double *D, double *Dinv, const sl_dof_tree *t);

/* The same for the coordinate trees of sl_tree_build: 0 the root (x), 1 its
 * only child (y), every other coordinate below 1, so n >= 2 and each row
 * k >= 2 ends with the ancestors 1, 0. Same operations, same order. */
int sl_ltdl_packed_xy(double *P, double *D, double *Dinv, const sl_dof_tree *t);

/* Solve M x = b in place with that factor (multiplying by Dinv). */
void sl_ltdl_solve_packed(const double *P, const double *Dinv, const sl_dof_tree *t, double *b);

/* The mass matrix of sl_inertia_mass_matrix packed on t->dof, for a tree
 * without locked joints (t->ngroup == t->nseg: t->dof is then the tree of
 * all nq coordinates). */
void sl_inertia_packed(double *D, double *P, const sl_tree *t, const sl_state *st);

#endif
