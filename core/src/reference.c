/* reference.c: the paper's equations transcribed densely (see
 * strikelab/reference.h). Independent of inertia.c and indicators.c: it
 * shares only the point Jacobian of kinematics.c, which tests check against
 * finite differences of the forward kinematics. */
#include "strikelab/reference.h"

#include <math.h>
#include <string.h>

typedef double mat[SL_MAX_DOF][SL_MAX_DOF];

void sl_ref_mass_matrix(double M[SL_MAX_DOF][SL_MAX_DOF], const sl_tree *t, const sl_model *m,
                        const sl_state *st) {
    int n = t->nq;
    memset(M, 0, sizeof(mat));
    for (int i = 0; i < t->nseg; i++) {
        int s = t->seg[i];
        double J[2][SL_MAX_DOF];
        sl_kin_jacobian(J, t, m, st, s, m->seg[s].com);
        for (int r = 0; r < n; r++)
            for (int c = 0; c < n; c++)
                M[r][c] += m->seg[s].mass * (J[0][r] * J[0][c] + J[1][r] * J[1][c]);
        /* Jw is the unit row of the segment's own absolute angle */
        M[2 + i][2 + i] += m->seg[s].inertia;
    }
}

int sl_ref_invert(double inv[SL_MAX_DOF][SL_MAX_DOF], const double a[SL_MAX_DOF][SL_MAX_DOF],
                  int n) {
    mat w;
    memcpy(w, a, sizeof w);
    for (int r = 0; r < n; r++)
        for (int c = 0; c < n; c++)
            inv[r][c] = (r == c);
    for (int col = 0; col < n; col++) {
        int piv = col;
        for (int r = col + 1; r < n; r++)
            if (fabs(w[r][col]) > fabs(w[piv][col]))
                piv = r;
        if (!(fabs(w[piv][col]) > 1e-300))
            return SL_ESINGULAR;
        for (int c = 0; c < n; c++) {
            double t1 = w[col][c], t2 = inv[col][c];
            w[col][c] = w[piv][c], inv[col][c] = inv[piv][c];
            w[piv][c] = t1, inv[piv][c] = t2;
        }
        double d = w[col][col];
        for (int c = 0; c < n; c++)
            w[col][c] /= d, inv[col][c] /= d;
        for (int r = 0; r < n; r++) {
            if (r == col)
                continue;
            double f = w[r][col];
            for (int c = 0; c < n; c++)
                w[r][c] -= f * w[col][c], inv[r][c] -= f * inv[col][c];
        }
    }
    return SL_OK;
}

/* C = A B for dense blocks: A (r x k), B (k x c). */
static void mul(mat C, const mat A, const mat B, int r, int k, int c) {
    for (int i = 0; i < r; i++)
        for (int j = 0; j < c; j++) {
            double s = 0.0;
            for (int l = 0; l < k; l++)
                s += A[i][l] * B[l][j];
            C[i][j] = s;
        }
}

static void transpose(mat T, const mat A, int r, int c) {
    for (int i = 0; i < r; i++)
        for (int j = 0; j < c; j++)
            T[j][i] = A[i][j];
}

static double quad(const mat A, const double *x, int n) {
    double s = 0.0;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            s += x[i] * A[i][j] * x[j];
    return s;
}

int sl_ref_indicators(sl_indicators *o, double Pc_out[SL_MAX_DOF][SL_MAX_DOF],
                      double Meffq_out[SL_MAX_DOF][SL_MAX_DOF], const sl_tree *t,
                      const sl_model *m, const sl_state *s, int contact_segment,
                      const sl_contact *c, sl_error *err) {
    int nq = t->nq, n = t->ndof;
    static mat zero;
    mat M, S, St, Mr, tmp, Minv, A, At, W, Winv, Pc, tmp2;
    memcpy(S, zero, sizeof S);
    S[0][0] = S[1][1] = 1.0;
    for (int i = 0; i < t->nseg; i++)
        S[2 + i][2 + t->group_of[i]] = 1.0;
    sl_ref_mass_matrix(M, t, m, s);
    transpose(St, S, nq, n);
    mul(tmp, St, M, n, nq, nq);
    mul(Mr, tmp, S, n, nq, n);
    if (sl_ref_invert(Minv, Mr, n))
        return sl_error_set(err, SL_ESINGULAR, "anthropometrics", "mass matrix is singular");

    /* u = Mr^-1 S^T M qdot */
    double b[SL_MAX_DOF] = {0}, u[SL_MAX_DOF] = {0};
    for (int r = 0; r < n; r++)
        for (int k = 0; k < nq; k++)
            b[r] += tmp[r][k] * s->qdot[k];
    for (int r = 0; r < n; r++)
        for (int k = 0; k < n; k++)
            u[r] += Minv[r][k] * b[k];

    /* A = J_Q S, Q on the contact hindfoot at l1, beta from P1's direction */
    double ql[2] = {c->l1 * cos(c->beta), -c->l1 * sin(c->beta)}, J[2][SL_MAX_DOF];
    sl_kin_jacobian(J, t, m, s, contact_segment, ql);
    memcpy(A, zero, sizeof A);
    for (int r = 0; r < 2; r++)
        for (int k = 0; k < nq; k++)
            for (int j = 0; j < n; j++)
                A[r][j] += J[r][k] * S[k][j];
    transpose(At, A, 2, n);
    mul(tmp, A, Minv, 2, n, n);
    mul(W, tmp, At, 2, n, 2);
    if (sl_ref_invert(Winv, W, 2))
        return sl_error_set(err, SL_ESINGULAR, "contact", "W is singular");
    /* Pc = Minv A^T Winv A */
    mul(tmp, Minv, At, n, n, 2);
    mul(tmp2, tmp, Winv, n, 2, 2);
    mul(Pc, tmp2, A, n, 2, n);

    double vq[2] = {0, 0};
    for (int r = 0; r < 2; r++)
        for (int k = 0; k < n; k++)
            vq[r] += A[r][k] * u[k];
    /* Tc = 1/2 u^T Pc^T Mr Pc u */
    double pu[SL_MAX_DOF] = {0}, qp[SL_MAX_DOF];
    for (int r = 0; r < n; r++)
        for (int k = 0; k < n; k++)
            pu[r] += Pc[r][k] * u[k];
    o->ndof = n;
    o->T = 0.5 * quad(Mr, u, n);
    o->Tc = 0.5 * quad(Mr, pu, n);
    o->xi = o->T > 0.0 ? o->Tc / o->T : 0.0;
    memcpy(o->W, W, sizeof o->W[0]);
    for (int r = 0; r < 2; r++)
        for (int k = 0; k < 2; k++)
            o->W[r][k] = W[r][k], o->M_eff_v[r][k] = Winv[r][k];
    o->m_eff = Winv[1][1];
    o->chi = o->m_eff / m->body_mass;
    o->mu_c = fabs(W[0][1] / W[0][0]);
    double yd = 0.0;
    static const double origin[2] = {0.0, 0.0};
    double Ja[2][SL_MAX_DOF];
    sl_kin_jacobian(Ja, t, m, s, contact_segment, origin);
    for (int k = 0; k < nq; k++)
        yd += Ja[1][k] * s->qdot[k];
    o->Tc_tilde = 0.5 * o->m_eff * yd * yd;
    o->v_Q[0] = vq[0], o->v_Q[1] = vq[1];
    o->impulse[0] = -(Winv[0][0] * vq[0] + Winv[0][1] * vq[1]);
    o->impulse[1] = -(Winv[1][0] * vq[0] + Winv[1][1] * vq[1]);
    for (int r = 0; r < n; r++)
        qp[r] = u[r] - pu[r];
    memcpy(o->qdot_plus, qp, sizeof(double) * (size_t)n);
    o->T_plus = 0.5 * quad(Mr, qp, n);
    o->l1 = c->l1;
    o->beta = c->beta;
    if (Pc_out)
        memcpy(Pc_out, Pc, sizeof(mat));
    if (Meffq_out) {
        /* A^T Winv A */
        mul(tmp, At, Winv, n, 2, 2);
        mul(tmp2, tmp, A, n, 2, n);
        memcpy(Meffq_out, tmp2, sizeof(mat));
    }
    return SL_OK;
}
