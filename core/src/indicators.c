/* indicators.c: the impact indicators of model.md for one strike.
 *
 * Only A depends on the contact point, and A = C B with
 *   B = [ J_P2 ; e_thetaHF ]  (3 x n: contact ankle velocity and the
 *                              contact hindfoot's angular rate)
 *   C = [ 1 0 -l1 sin(th - beta) ; 0 1 l1 cos(th - beta) ]   (eq. 3)
 * so sl_ind_prepare factors M once and keeps H = B M^-1 B^T (3x3) and
 * K = M^-1 B^T; every contact point then costs a few dozen flops:
 *   W = C H C^T,  v_Q = C B u,  qdot+ = u - K C^T W^-1 v_Q.
 * With the tree rooted at the contact ankle B is three unit rows and eq. 3
 * holds literally; any other root gives the same W (tests show it). */
#include "strikelab/model.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#include "internal.h"

/* 1/2 v^T M v from the factor: M = L^T D L, so 1/2 sum_k D_k (L v)_k^2. */
static double factor_energy(const sl_strike_prep *p, const double *v) {
    const sl_dof_tree *d = &p->dof;
    double e = 0.0;
    for (int k = 0; k < d->n; k++) {
        const double *r = p->Lp + d->off[k];
        double w = v[k];
        for (int a = 0; a < d->nanc[k]; a++)
            w += r[a] * v[d->anc[k][a]];
        e += p->D[k] * w * w;
    }
    return 0.5 * e;
}

int sl_ind_prepare(sl_strike_prep *p, const sl_tree *t, const sl_model *m, const sl_state *s,
                   int contact_segment, sl_error *err) {
    if (contact_segment < 0 || contact_segment >= m->nseg || t->tree_of_seg[contact_segment] < 0)
        return sl_error_set(err, SL_EINVAL, "contact_foot",
                            "the contact hindfoot is not part of this model variant");
    int n = t->ndof, nq = t->nq;
    const int *col = t->red_col;
    p->ndof = n;
    p->body_mass = m->body_mass;

    /* the reduced coordinates form a tree too: x -> y -> weld groups; copy
     * the rows in use (anc is the struct's last member), not all of it */
    memcpy(&p->dof, &t->dof, offsetof(sl_dof_tree, anc) + sizeof t->dof.anc[0] * (size_t)n);
    const sl_dof_tree *d = &p->dof;

    /* M packed (the diagonal in D, the rest in Lp), then factored in place:
     * LTDL reads and writes only the diagonal and the ancestor entries */
    int locked = t->ngroup != t->nseg;
    double Mfull[SL_MAX_DOF][SL_MAX_DOF];
    if (locked) {
        double Mr[SL_MAX_DOF][SL_MAX_DOF];
        sl_inertia_mass_matrix(Mfull, t, m, s);
        sl_inertia_reduce(Mr, Mfull, t);
        for (int k = 0; k < n; k++) {
            p->D[k] = Mr[k][k];
            for (int a = 0; a < d->nanc[k]; a++)
                p->Lp[d->off[k] + a] = Mr[k][d->anc[k][a]];
        }
    } else {
        sl_inertia_packed(p->D, p->Lp, t, s);
    }
    if (sl_ltdl_packed_xy(p->Lp, p->D, p->Dinv, d) != SL_OK)
        return sl_error_set(err, SL_ESINGULAR, "anthropometrics",
                            "the mass matrix is not positive definite: check the segment "
                            "masses and inertias");

    /* u = Mr^-1 S^T M qdot (equals qdot when nothing is locked) */
    if (!locked) {
        for (int r = 0; r < n; r++)
            p->u[r] = s->qdot[r];
    } else {
        double rhs[SL_MAX_DOF] = {0};
        for (int r = 0; r < nq; r++) {
            double v = 0.0;
            for (int c = 0; c < nq; c++)
                v += Mfull[r][c] * s->qdot[c];
            rhs[col[r]] += v;
        }
        sl_ltdl_solve_packed(p->Lp, p->Dinv, d, rhs);
        memcpy(p->u, rhs, sizeof(double) * (size_t)n);
    }
    p->T = factor_energy(p, p->u);

    /* B: the contact ankle P2 (origin of the hindfoot frame) and th_HF */
    int ihf = t->tree_of_seg[contact_segment];
    int ac = col[2 + ihf], chain[3] = {0, 1, ac};
    p->angle_col = ac;
    p->cos_hf = s->cs[ihf];
    p->sin_hf = s->sn[ihf];
    double(*B)[SL_MAX_DOF] = p->B; /* built in place */
    for (int c = 0; c < n; c++)
        B[0][c] = B[1][c] = B[2][c] = 0.0;
    B[2][ac] = 1.0;
    /* Rooted at the contact ankle, B is the unit rows of the coordinates 0,
     * 1, ac, the root chain of the coordinate tree. The usual case, read off
     * the tree: the hindfoot hangs from the root point, walked proximal ->
     * distal, so J_P2 = [I2 0] and B u, ydot_ankle are entries of u, qdot.
     * Otherwise J from the kinematics and B's entries compared. */
    int unit = d->parent[ac] == 1;
    int known = unit && t->parent[ihf] < 0 && !t->reversed[ihf] &&
                t->root_point == m->proximal[contact_segment];
    if (known) {
        B[0][0] = 1.0;
        B[1][1] = 1.0;
        p->ydot_ankle = s->qdot[1];
        p->Bu[0] = p->u[0];
        p->Bu[1] = p->u[1];
        p->Bu[2] = p->u[ac];
    } else {
        static const double origin[2] = {0.0, 0.0};
        double J[2][SL_MAX_DOF];
        sl_kin_jacobian(J, t, m, s, contact_segment, origin);
        for (int c = 0; c < nq; c++) {
            B[0][col[c]] += J[0][c];
            B[1][col[c]] += J[1][c];
        }
        double yd = 0.0;
        for (int c = 0; c < nq; c++)
            yd += J[1][c] * s->qdot[c];
        p->ydot_ankle = yd;
        for (int a = 0; a < 3; a++) {
            double bu = 0.0;
            for (int c = 0; c < n; c++)
                bu += B[a][c] * p->u[c];
            p->Bu[a] = bu;
        }
        for (int a = 0; unit && a < 3; a++)
            for (int c = 0; c < n; c++)
                unit = unit && B[a][c] == (c == chain[a] ? 1.0 : 0.0);
    }
    p->b_unit = unit;
    /* H = B M^-1 B^T. With B unit rows: since L is lower triangular, the
     * top 3x3 block of M^-1 = L^-1 D^-1 L^-T is L3^-1 D3^-1 L3^-T of the top
     * 3x3 blocks alone. Otherwise solve. */
    if (unit) {
        /* (x, y, th_HF) is ancestor-closed, so that block of M^-1 is
         * L3^-1 D3^-1 L3^-T of the block alone; Ui = L3^-1 is unit lower */
        const double *Lac = p->Lp + d->off[ac]; /* ac's ancestors: y, x */
        double l10 = p->Lp[d->off[1]], l20 = Lac[1], l21 = Lac[0];
        double Ui[3][3] = {{1.0, 0.0, 0.0}, {-l10, 1.0, 0.0}, {l10 * l21 - l20, -l21, 1.0}};
        double di[3] = {p->Dinv[0], p->Dinv[1], p->Dinv[ac]};
        /* H = Ui D^-1 Ui^T: M = L^T D L, so M^-1 = L^-1 D^-1 L^-T */
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) {
                double v = 0.0;
                for (int k = 0; k < 3; k++)
                    v += Ui[a][k] * di[k] * Ui[b][k];
                p->H[a][b] = v;
            }
    } else {
        for (int k = 0; k < 3; k++) {
            double x[SL_MAX_DOF];
            memcpy(x, B[k], sizeof(double) * (size_t)n);
            sl_ltdl_solve_packed(p->Lp, p->Dinv, d, x);
            for (int a = 0; a < 3; a++) {
                double v = 0.0;
                for (int c = 0; c < n; c++)
                    v += B[a][c] * x[c];
                p->H[a][k] = v;
            }
        }
    }
    /* symmetrize against rounding */
    for (int a = 0; a < 3; a++)
        for (int b = a + 1; b < 3; b++)
            p->H[a][b] = p->H[b][a] = 0.5 * (p->H[a][b] + p->H[b][a]);
    return SL_OK;
}

static int at_point(sl_indicators *o, const sl_strike_prep *p, const double local[2],
                    int want_qdot_plus, sl_error *err);

int sl_ind_at_contact(sl_indicators *o, const sl_strike_prep *p, const sl_contact *c,
                      int want_qdot_plus, sl_error *err) {
    if (!isfinite(c->l1) || c->l1 < 0.0 || c->l1 > 1.0 || !isfinite(c->beta))
        return sl_error_set(err, SL_EINVAL, "contact",
                            "contact point needs l1 in [0, 1] m and a finite beta");
    double local[2] = {c->l1 * cos(c->beta), -c->l1 * sin(c->beta)};
    /* the contact is known in (l1, beta): no hypot/atan2 back from local */
    o->l1 = c->l1;
    o->beta = c->beta;
    return at_point(o, p, local, want_qdot_plus, err);
}

int sl_ind_at_point(sl_indicators *o, const sl_strike_prep *p, const double local[2],
                    int want_qdot_plus, sl_error *err) {
    o->l1 = hypot(local[0], local[1]);
    o->beta = -atan2(local[1], local[0]);
    return at_point(o, p, local, want_qdot_plus, err);
}

/* The indicators at local point `local` of the hindfoot; o->l1, o->beta are
 * the caller's. */
static int at_point(sl_indicators *o, const sl_strike_prep *p, const double local[2],
                    int want_qdot_plus, sl_error *err) {
    /* Q - P2 in the world is R(th_HF) local; eq. 3's column is its perp */
    double rx = p->cos_hf * local[0] - p->sin_hf * local[1];
    double ry = p->sin_hf * local[0] + p->cos_hf * local[1];
    double a = -ry, b = rx;
    const double(*H)[3] = p->H;
    /* rows of C H: C = [1 0 a; 0 1 b] */
    double CH0[3], CH1[3];
    for (int k = 0; k < 3; k++) {
        CH0[k] = H[0][k] + a * H[2][k];
        CH1[k] = H[1][k] + b * H[2][k];
    }
    double W00 = CH0[0] + a * CH0[2];
    double W01 = CH0[1] + b * CH0[2];
    double W11 = CH1[1] + b * CH1[2];
    double det = W00 * W11 - W01 * W01;
    if (!(det > 0.0) || !(W00 > 0.0))
        return sl_error_set(err, SL_ESINGULAR, "contact",
                            "the contact point's inverse inertia is singular");
    double vt = p->Bu[0] + a * p->Bu[2], vn = p->Bu[1] + b * p->Bu[2];
    double E00 = W11 / det, E01 = -W01 / det, E11 = W00 / det; /* W^-1 */

    o->ndof = p->ndof;
    o->W[0][0] = W00, o->W[0][1] = o->W[1][0] = W01, o->W[1][1] = W11;
    o->M_eff_v[0][0] = E00, o->M_eff_v[0][1] = o->M_eff_v[1][0] = E01, o->M_eff_v[1][1] = E11;
    o->v_Q[0] = vt;
    o->v_Q[1] = vn;
    o->impulse[0] = -(E00 * vt + E01 * vn);
    o->impulse[1] = -(E01 * vt + E11 * vn);
    o->T = p->T;
    o->Tc = 0.5 * (vt * (E00 * vt + E01 * vn) + vn * (E01 * vt + E11 * vn));
    o->xi = p->T > 0.0 ? o->Tc / p->T : 0.0;
    o->m_eff = E11;
    o->chi = E11 / p->body_mass;
    o->mu_c = fabs(W01 / W00);
    o->Tc_tilde = 0.5 * E11 * p->ydot_ankle * p->ydot_ankle;

    if (!want_qdot_plus) {
        o->T_plus = p->T - o->Tc;
        return SL_OK;
    }
    /* qdot+ = u + M^-1 B^T C^T lambda, lambda = impulse */
    double g[3] = {o->impulse[0], o->impulse[1], a * o->impulse[0] + b * o->impulse[1]};
    int n = p->ndof;
    double dq[SL_MAX_DOF];
    if (p->b_unit) {
        for (int r = 0; r < n; r++)
            dq[r] = 0.0;
        dq[0] = g[0];
        dq[1] = g[1];
        dq[p->angle_col] = g[2];
    } else {
        for (int r = 0; r < n; r++)
            dq[r] = p->B[0][r] * g[0] + p->B[1][r] * g[1] + p->B[2][r] * g[2];
    }
    sl_ltdl_solve_packed(p->Lp, p->Dinv, &p->dof, dq);
    for (int r = 0; r < n; r++)
        o->qdot_plus[r] = p->u[r] + dq[r];
    o->T_plus = factor_energy(p, o->qdot_plus);
    return SL_OK;
}
