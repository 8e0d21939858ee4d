/* test_indicators.c: the indicator core against closed forms, against the
 * dense reference formulation, under changes of coordinates and of side,
 * and on realistic touchdown postures (paper tables 2 and 3).
 *
 * Tolerances: 1e-12 relative for quantities computed two ways from the same
 * formulas (mass matrix), 1e-9 for indicators through different algorithms
 * or parametrizations (conditioning of W is ~1e3 at worst here). */
#include "support.h"

#include <stdio.h>
#include <string.h>

#include "strikelab/lists.h"
#include "strikelab/stats.h"

/* the five built-in variants, from the one list (strikelab/lists.h) */
#define VARIANT_NAME(id, name) name,
static const char *const names5[] = {SL_LIST_VARIANT(VARIANT_NAME)};

/* ---- closed forms ------------------------------------------------------ */

/* A model of nseg segments in a chain 0-1-2-..., as data. */
static void chain_model(sl_model *m, int nseg, const sl_segment_params *segs) {
    memset(m, 0, sizeof *m);
    m->nseg = nseg;
    m->npoint = nseg + 1;
    double total = 0.0;
    for (int i = 0; i <= nseg; i++)
        snprintf(m->point_name[i], SL_NAME_LEN, "p%d", i);
    for (int s = 0; s < nseg; s++) {
        snprintf(m->seg_name[s], SL_NAME_LEN, "link%d", s);
        m->proximal[s] = s;
        m->distal[s] = s + 1;
        m->seg[s] = segs[s];
        total += segs[s].mass;
    }
    m->body_mass = total;
    m->foot_segment[0] = m->foot_segment[1] = 0;
    sl_sole_default(&m->sole[0], segs[0].length);
    m->sole[1] = m->sole[0];
}

static void test_free_rigid_body(void **state) {
    (void)state;
    rng_t r = {42};
    for (int trial = 0; trial < 200; trial++) {
        sl_segment_params sp = {rng_range(&r, 0.1, 1.0),
                                {rng_range(&r, -0.2, 0.6), rng_range(&r, -0.1, 0.1)},
                                rng_range(&r, 0.5, 40.0),
                                rng_range(&r, 0.001, 0.5)};
        sl_model m;
        chain_model(&m, 1, &sp);
        sl_variant v;
        sl_variant_all(&v, &m);
        sl_tree t;
        assert_int_equal(sl_tree_build(&t, &m, &v, 0, NULL), 0);
        double q[3] = {rng_range(&r, -1, 1), rng_range(&r, 0, 1), rng_range(&r, -PI, PI)};
        double qd[3] = {rng_range(&r, -3, 3), rng_range(&r, -3, 3), rng_range(&r, -10, 10)};
        sl_state s;
        assert_int_equal(sl_kin_state_from_q(&s, &t, q, qd, NULL), 0);
        sl_strike_prep p;
        assert_int_equal(sl_ind_prepare(&p, &t, &m, &s, 0, NULL), 0);
        sl_contact c = {rng_range(&r, 0.01, 0.3), rng_range(&r, -PI, PI)};
        sl_indicators out;
        assert_int_equal(sl_ind_at_contact(&out, &p, &c, 1, NULL), 0);

        /* W = (1/m) I2 + (1/I_G) r_perp r_perp^T, r = Q - G */
        double th = q[2], ct = cos(th), st = sin(th);
        double ql[2] = {c.l1 * cos(c.beta), -c.l1 * sin(c.beta)};
        double rl[2] = {ql[0] - sp.com[0], ql[1] - sp.com[1]};
        double rx = ct * rl[0] - st * rl[1], ry = st * rl[0] + ct * rl[1];
        double perp[2] = {-ry, rx};
        for (int i = 0; i < 2; i++)
            for (int j = 0; j < 2; j++)
                assert_close(out.W[i][j], (i == j) / sp.mass + perp[i] * perp[j] / sp.inertia,
                             1e-12, 1.0 / sp.mass);
        /* v_Q of a rigid body: v_P2 + w x (Q - P2) */
        double qx = ct * ql[0] - st * ql[1], qy = st * ql[0] + ct * ql[1];
        assert_close(out.v_Q[0], qd[0] - qd[2] * qy, 1e-12, 1.0);
        assert_close(out.v_Q[1], qd[1] + qd[2] * qx, 1e-12, 1.0);
        /* Tc = 1/2 v^T W^-1 v and T = 1/2 (m v_G^2 + I w^2) */
        double gx = ct * sp.com[0] - st * sp.com[1], gy = st * sp.com[0] + ct * sp.com[1];
        double vg[2] = {qd[0] - qd[2] * gy, qd[1] + qd[2] * gx};
        assert_close(out.T,
                     0.5 * (sp.mass * (vg[0] * vg[0] + vg[1] * vg[1]) + sp.inertia * qd[2] * qd[2]),
                     1e-12, 1e-9);
        double det = out.W[0][0] * out.W[1][1] - out.W[0][1] * out.W[1][0];
        double tc = 0.5 *
                    (out.v_Q[0] * (out.W[1][1] * out.v_Q[0] - out.W[0][1] * out.v_Q[1]) +
                     out.v_Q[1] * (-out.W[1][0] * out.v_Q[0] + out.W[0][0] * out.v_Q[1])) /
                    det;
        assert_close(out.Tc, tc, 1e-10, 1e-9);
    }
}

/* Two identical uniform rods pinned end to end, free, collinear along X; hit
 * at the free end of the first. By hand (impulse-momentum with the pin
 * reaction R = P/4): v_A = 3.5 P/m normal, so m_eff = 2m/7; along the rods
 * the chain is rigid: W_tt = 1/(2m), W_tn = 0, mu_c = 0. */
static void test_two_link_chain_by_hand(void **state) {
    (void)state;
    double mass = 3.0, L = 0.5;
    sl_segment_params rod = {L, {L / 2, 0.0}, mass, mass * L * L / 12.0};
    sl_segment_params segs[2] = {rod, rod};
    sl_model m;
    chain_model(&m, 2, segs);
    sl_variant v;
    sl_variant_all(&v, &m);
    sl_tree t;
    assert_int_equal(sl_tree_build(&t, &m, &v, 0, NULL), 0);
    double q[4] = {0.3, 0.2, 0.0, 0.0}, qd[4] = {0.0, -1.0, 0.0, 0.0};
    sl_state s;
    assert_int_equal(sl_kin_state_from_q(&s, &t, q, qd, NULL), 0);
    sl_strike_prep p;
    assert_int_equal(sl_ind_prepare(&p, &t, &m, &s, 0, NULL), 0);
    sl_contact c = {0.0, 0.0}; /* Q at the free end (the root point) */
    sl_indicators out;
    assert_int_equal(sl_ind_at_contact(&out, &p, &c, 1, NULL), 0);
    assert_close(out.m_eff, 2.0 * mass / 7.0, 1e-12, 1e-9);
    assert_close(out.W[0][0], 1.0 / (2.0 * mass), 1e-12, 1e-9);
    assert_true(fabs(out.W[0][1]) < 1e-14);
    assert_true(out.mu_c < 1e-12);
    /* pure vertical drop at 1 m/s: T = m (both rods translate), Tc = 1/2 m_eff 1^2 */
    assert_close(out.T, mass, 1e-12, 1e-9);
    assert_close(out.Tc, mass / 7.0, 1e-12, 1e-9);
    assert_close(out.T - out.T_plus, out.Tc, 1e-12, 1e-9);

    /* the same hit with the tree rooted at the far end: same physics */
    sl_tree t2;
    assert_int_equal(sl_tree_build(&t2, &m, &v, 2, NULL), 0);
    double q2[4] = {0.3 + 2 * L, 0.2, 0.0, 0.0}, qd2[4] = {0.0, -1.0, 0.0, 0.0};
    sl_state s2;
    assert_int_equal(sl_kin_state_from_q(&s2, &t2, q2, qd2, NULL), 0);
    assert_int_equal(sl_ind_prepare(&p, &t2, &m, &s2, 0, NULL), 0);
    sl_indicators out2;
    assert_int_equal(sl_ind_at_contact(&out2, &p, &c, 1, NULL), 0);
    assert_same_indicators(&out, &out2, 1e-12);
}

/* ---- the mass matrix ---------------------------------------------------- */

/* The state's angles (an octant fold, a table and a series, no atan2)
 * against atan2 of the same point differences: every octant edge, either
 * side of it, signed zeros (atan2(-0, -1) = -pi), and 20000 angles all
 * round, at three segment lengths. */
static void test_state_angles_match_atan2(void **state) {
    (void)state;
    sl_segment_params rod = {0.4, {0.2, 0.0}, 2.0, 0.03};
    sl_model m;
    chain_model(&m, 1, &rod);
    sl_variant v;
    sl_variant_all(&v, &m);
    sl_tree t;
    assert_int_equal(sl_tree_build(&t, &m, &v, 0, NULL), 0);
    double vel[2][2] = {{0.0, 0.0}, {0.0, 0.0}};
    double worst = 0.0;
    static const double lengths[3] = {1e-5, 0.4, 30.0};
    for (int n = 0; n < 3; n++)
        for (int k = 0; k < 20000 + 8 * 5; k++) {
            double th;
            if (k < 20000) {
                th = -SL_PI + 2.0 * SL_PI * (k + 0.5) / 20000.0;
            } else {
                int e = (k - 20000) / 5, side = (k - 20000) % 5;
                static const double off[5] = {0.0, 1e-15, -1e-15, 1e-9, -1e-9};
                th = -SL_PI + e * (SL_PI / 4.0) + off[side];
            }
            double pts[2][2] = {{0.1, -0.2},
                                {0.1 + lengths[n] * cos(th), -0.2 + lengths[n] * sin(th)}};
            sl_state s;
            assert_int_equal(sl_kin_state_from_points(&s, &t, &m, pts, vel, NULL), 0);
            double rx = pts[1][0] - pts[0][0], ry = pts[1][1] - pts[0][1];
            double d = fabs(s.q[2] - atan2(ry, rx));
            worst = d > worst ? d : worst;
        }
    assert_true(worst <= 1e-15);
    /* exact axes and signed zeros */
    static const double axes[6][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {-1, -0.0}, {1, -0.0}};
    for (int a = 0; a < 6; a++) {
        double pts[2][2] = {{0.0, 0.0}, {axes[a][0], axes[a][1]}};
        sl_state s;
        assert_int_equal(sl_kin_state_from_points(&s, &t, &m, pts, vel, NULL), 0);
        double want = atan2(axes[a][1], axes[a][0]);
        assert_true(s.q[2] == want);
        assert_true(signbit(s.q[2]) == signbit(want));
    }
}

/* The same in a chain of three links, so that the state's two-lane code
 * (links 0 and 1) and its one-lane code (link 2) both meet every angle,
 * edge and signed zero, the rates (r x v)/|r|^2 too; a zero-length second
 * link is refused naming its distal point. */
static void test_state_angles_both_lanes(void **state) {
    (void)state;
    sl_segment_params rod[3] = {
        {0.4, {0.2, 0.0}, 2.0, 0.03}, {0.3, {0.1, 0.0}, 1.0, 0.02}, {0.5, {0.2, 0.0}, 3.0, 0.04}};
    sl_model m;
    chain_model(&m, 3, rod);
    sl_variant v;
    sl_variant_all(&v, &m);
    sl_tree t;
    assert_int_equal(sl_tree_build(&t, &m, &v, 0, NULL), 0);
    enum { N = 4000 + 8 * 5 + 6 };
    static double ang[N][2];
    for (int k = 0; k < N; k++) {
        if (k < 4000) {
            double th = -SL_PI + 2.0 * SL_PI * (k + 0.5) / 4000.0;
            ang[k][0] = cos(th), ang[k][1] = sin(th);
        } else if (k < 4040) {
            int e = (k - 4000) / 5, side = (k - 4000) % 5;
            static const double off[5] = {0.0, 1e-15, -1e-15, 1e-9, -1e-9};
            double th = -SL_PI + e * (SL_PI / 4.0) + off[side];
            ang[k][0] = cos(th), ang[k][1] = sin(th);
        } else {
            static const double axes[6][2] = {{1, 0},  {-1, 0},    {0, 1},
                                              {0, -1}, {-1, -0.0}, {1, -0.0}};
            ang[k][0] = axes[k - 4040][0], ang[k][1] = axes[k - 4040][1];
        }
    }
    double worst = 0.0, worst_rate = 0.0;
    for (int k = 0; k < N; k++) {
        double pts[4][2] = {{0.1, -0.2}}, vel[4][2] = {{0.3, -0.1}};
        for (int j = 0; j < 3; j++) {
            const double *a = ang[(k + 1009 * j) % N];
            double len = j == 1 ? 30.0 : 0.4;
            pts[j + 1][0] = pts[j][0] + len * a[0];
            pts[j + 1][1] = pts[j][1] + len * a[1];
            vel[j + 1][0] = vel[j][0] + 0.7 * (j + 1) - 0.01 * k;
            vel[j + 1][1] = vel[j][1] - 0.3 * (j + 1) + 0.02 * k;
        }
        sl_state s;
        assert_int_equal(sl_kin_state_from_points(&s, &t, &m, pts, vel, NULL), 0);
        for (int j = 0; j < 3; j++) {
            double rx = pts[j + 1][0] - pts[j][0], ry = pts[j + 1][1] - pts[j][1];
            double vx = vel[j + 1][0] - vel[j][0], vy = vel[j + 1][1] - vel[j][1];
            double want = atan2(ry, rx);
            worst = fmax(worst, fabs(s.q[2 + j] - want));
            if ((k + 1009 * j) % N >= 4040) /* exact axes: exact angles, signed zeros */
                if (!(s.q[2 + j] == want && signbit(s.q[2 + j]) == signbit(want)))
                    fail_msg("k %d j %d rx %a ry %a q %a want %a", k, j, rx, ry, s.q[2 + j], want);
            double r2 = rx * rx + ry * ry;
            worst_rate = fmax(worst_rate, fabs(s.qdot[2 + j] - (rx * vy - ry * vx) / r2));
            assert_true(s.cs[j] == rx / sqrt(r2) || fabs(s.cs[j] - rx / sqrt(r2)) <= 2e-16);
        }
    }
    assert_true(worst <= 1e-15);
    assert_true(worst_rate == 0.0);
    double pts[4][2] = {{0, 0}, {0.4, 0}, {0.4, 0}, {0.9, 0}}, vel[4][2] = {{0}};
    sl_state s;
    sl_error err = {0};
    assert_int_equal(sl_kin_state_from_points(&s, &t, &m, pts, vel, &err), SL_EINVAL);
    assert_string_equal(err.field, "points.p2");
}

static void test_mass_matrix_against_body_sum(void **state) {
    (void)state;
    rng_t r = {7};
    sl_model m;
    sl_model_default(&m);
    const char *const *names = names5;
    for (int k = 0; k < 300; k++) {
        int foot = k % 2;
        sl_posture po;
        random_posture(&po, &r, foot);
        double pts[SL_NPOINT][2], vel[SL_NPOINT][2];
        assert_int_equal(sl_posture_points(pts, vel, &m, &po, NULL), 0);
        sl_variant v;
        assert_int_equal(sl_variant_builtin(&v, &m, names[k % 5], foot, NULL), 0);
        /* any root, not only the contact ankle */
        int root = (k / 5) % SL_NPOINT;
        sl_tree t;
        if (sl_tree_build(&t, &m, &v, root, NULL) != 0)
            continue; /* partial variants do not reach every point */
        sl_state s;
        assert_int_equal(sl_kin_state_from_points(&s, &t, &m, pts, vel, NULL), 0);
        double M[SL_MAX_DOF][SL_MAX_DOF], R[SL_MAX_DOF][SL_MAX_DOF];
        sl_inertia_mass_matrix(M, &t, &m, &s);
        sl_ref_mass_matrix(R, &t, &m, &s);
        double scale = M[0][0];
        for (int i = 0; i < t.nq; i++)
            for (int j = 0; j < t.nq; j++) {
                assert_true(fabs(M[i][j] - R[i][j]) <= 1e-12 * scale);
                assert_true(M[i][j] == M[j][i]); /* exactly symmetric */
            }
        /* positive definite: Cholesky succeeds with positive pivots */
        double L[SL_MAX_DOF][SL_MAX_DOF];
        memcpy(L, M, sizeof L);
        assert_int_equal(sl_linalg_cholesky(L, t.nq), 0);
    }
}

/* The point Jacobian is the derivative of the point's position. */
static void test_jacobian_finite_differences(void **state) {
    (void)state;
    rng_t r = {99};
    sl_model m;
    sl_model_default(&m);
    sl_variant v;
    sl_variant_all(&v, &m);
    for (int k = 0; k < 50; k++) {
        sl_tree t;
        assert_int_equal(sl_tree_build(&t, &m, &v, k % SL_NPOINT, NULL), 0);
        double q[SL_MAX_DOF], zero[SL_MAX_DOF] = {0};
        for (int i = 0; i < t.nq; i++)
            q[i] = rng_range(&r, -PI, PI);
        sl_state s;
        assert_int_equal(sl_kin_state_from_q(&s, &t, q, zero, NULL), SL_OK);
        int seg = k % SL_NSEG;
        double pl[2] = {rng_range(&r, -0.1, 0.5), rng_range(&r, -0.1, 0.1)};
        double J[2][SL_MAX_DOF];
        sl_kin_jacobian(J, &t, &m, &s, seg, pl);
        for (int c = 0; c < t.nq; c++) {
            double h = 1e-6, qp[SL_MAX_DOF], qm[SL_MAX_DOF], a[2], b[2];
            memcpy(qp, q, sizeof qp);
            memcpy(qm, q, sizeof qm);
            qp[c] += h, qm[c] -= h;
            sl_state sp, sm;
            assert_int_equal(sl_kin_state_from_q(&sp, &t, qp, zero, NULL), SL_OK);
            assert_int_equal(sl_kin_state_from_q(&sm, &t, qm, zero, NULL), SL_OK);
            sl_kin_point_position(a, &t, &m, &sp, seg, pl);
            sl_kin_point_position(b, &t, &m, &sm, seg, pl);
            for (int d = 0; d < 2; d++)
                assert_true(fabs((a[d] - b[d]) / (2 * h) - J[d][c]) < 1e-8);
        }
    }
}

/* ---- invariants on many random states ----------------------------------- */

static void test_invariants_random_states(void **state) {
    (void)state;
    rng_t r = {2026};
    sl_model m;
    sl_model_default(&m);
    const char *const *names = names5;
    int checked = 0;
    for (int k = 0; k < 1000; k++) {
        int foot = k % 2;
        sl_posture po;
        random_posture(&po, &r, foot);
        double pts[SL_NPOINT][2], vel[SL_NPOINT][2];
        assert_int_equal(sl_posture_points(pts, vel, &m, &po, NULL), SL_OK);
        sl_variant v;
        assert_int_equal(sl_variant_builtin(&v, &m, names[k % 5], foot, NULL), SL_OK);
        if (k % 7 == 0) /* also random welds at the ankle, knee or hip */
            assert_int_equal(sl_variant_weld(&v, &m, m.foot_segment[foot],
                                             foot ? SL_S_SHANK_R : SL_S_SHANK_L, NULL),
                             SL_OK);
        sl_tree t;
        sl_state s;
        sl_strike_prep p;
        int hf = m.foot_segment[foot];
        assert_int_equal(chain(&p, &t, &s, &m, &v, foot, m.proximal[hf], pts, vel), 0);
        sl_contact c;
        assert_int_equal(sl_sole_contact(&c, &m.sole[foot], rng_uniform(&r), NULL), SL_OK);
        sl_indicators fast, ref;
        double Pc[SL_MAX_DOF][SL_MAX_DOF], Meq[SL_MAX_DOF][SL_MAX_DOF];
        assert_int_equal(sl_ind_at_contact(&fast, &p, &c, 1, NULL), 0);
        assert_int_equal(sl_ref_indicators(&ref, Pc, Meq, &t, &m, &s, hf, &c, NULL), 0);
        assert_same_indicators(&fast, &ref, 1e-9);
        int n = t.ndof;
        /* Pc Pc = Pc */
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++) {
                double v2 = 0.0;
                for (int l = 0; l < n; l++)
                    v2 += Pc[i][l] * Pc[l][j];
                assert_true(fabs(v2 - Pc[i][j]) < 1e-9 * (1.0 + fabs(Pc[i][j])));
            }
        /* A qdot+ = 0: the contact point is at rest after the impact */
        double ql[2] = {c.l1 * cos(c.beta), -c.l1 * sin(c.beta)}, J[2][SL_MAX_DOF];
        sl_kin_jacobian(J, &t, &m, &s, hf, ql);
        double vq[2] = {0, 0};
        for (int i = 0; i < t.nq; i++) {
            int col = i < 2 ? i : 2 + t.group_of[i - 2];
            vq[0] += J[0][i] * fast.qdot_plus[col];
            vq[1] += J[1][i] * fast.qdot_plus[col];
        }
        assert_true(fabs(vq[0]) < 1e-10 && fabs(vq[1]) < 1e-10);
        /* energy: T - T+ = Tc, 0 <= xi <= 1 */
        assert_close(fast.T - fast.T_plus, fast.Tc, 1e-9, 1e-6 * fast.T);
        assert_true(fast.xi >= 0.0 && fast.xi <= 1.0 + 1e-12);
        assert_true(fast.Tc >= 0.0 && fast.m_eff > 0.0 && fast.mu_c >= 0.0);
        /* M_eff_v(n, n) = M_eff_q(2, 2): the paper's identity (sec. 3.2) */
        assert_close(Meq[1][1], fast.m_eff, 1e-9, 1e-9);
        /* Tc_tilde: Tc with only the ankle's vertical velocity */
        assert_close(fast.Tc_tilde, 0.5 * fast.m_eff * s.qdot[1] * s.qdot[1], 1e-12, 1e-12);
        checked++;
    }
    assert_int_equal(checked, 1000);
}

/* ---- the fast path pinned to the dense reference ------------------------ */

#define assert_within(a, b, scale, tol)                                                            \
    do {                                                                                           \
        double a_ = (a), b_ = (b), s_ = (scale);                                                   \
        if (!(fabs(a_ - b_) <= (tol)*s_))                                                          \
            fail_msg("%s = %.17g vs %s = %.17g: %.3g of its scale %.3g (> %.3g)", #a, a_, #b, b_,  \
                     fabs(a_ - b_) / s_, s_, (double)(tol));                                       \
    } while (0)

/* What sl_tree_build and sl_ind_prepare keep (the tree's model constants,
 * the packed factor D, 1/D, L, B's unit rows) and every indicator, against
 * the dense reference (body-sum M, explicit inverses) to 1e-12 of each
 * quantity's scale: 3000 perturbed states, every variant, both feet,
 * welds, other roots, scaled subjects. */
static void test_packed_factor_against_dense(void **state) {
    (void)state;
    rng_t r = {2121};
    const char *const *names = names5;
    int unit_rows = 0, other_rows = 0;
    for (int k = 0; k < 3000; k++) {
        sl_model m;
        sl_model_default(&m);
        if (k % 3 == 1)
            assert_int_equal(
                sl_model_scale(&m, rng_range(&r, 45.0, 110.0), rng_range(&r, 1.5, 2.0), NULL),
                SL_OK);
        int foot = k % 2, hf = m.foot_segment[foot];
        sl_posture po;
        random_posture(&po, &r, foot);
        double pts[SL_NPOINT][2], vel[SL_NPOINT][2];
        assert_int_equal(sl_posture_points(pts, vel, &m, &po, NULL), SL_OK);
        sl_variant v;
        assert_int_equal(sl_variant_builtin(&v, &m, names[k % 5], foot, NULL), SL_OK);
        if (k % 7 == 0)
            assert_int_equal(sl_variant_weld(&v, &m, hf, foot ? SL_S_SHANK_R : SL_S_SHANK_L, NULL),
                             SL_OK);
        int root = k % 4 == 3 ? (k / 4) % SL_NPOINT : m.proximal[hf];
        sl_tree t;
        if (sl_tree_build(&t, &m, &v, root, NULL) != SL_OK)
            root = m.proximal[hf]; /* partial variants do not reach every point */
        sl_state s;
        sl_strike_prep p;
        assert_int_equal(chain(&p, &t, &s, &m, &v, foot, root, pts, vel), SL_OK);

        /* the tree's constants */
        double mass = 0.0;
        for (int i = 0; i < t.nseg; i++)
            mass += m.seg[t.seg[i]].mass;
        assert_within(t.total_mass, mass, mass, 1e-15);

        /* L^T D L (unit L from the packed rows) is the reduced dense M */
        double Mf[SL_MAX_DOF][SL_MAX_DOF], Mr[SL_MAX_DOF][SL_MAX_DOF];
        double L[SL_MAX_DOF][SL_MAX_DOF] = {{0}};
        sl_ref_mass_matrix(Mf, &t, &m, &s);
        sl_inertia_reduce(Mr, Mf, &t);
        int n = t.ndof;
        assert_int_equal(p.ndof, n);
        for (int i = 0; i < n; i++) {
            L[i][i] = 1.0;
            for (int a = 0; a < p.dof.nanc[i]; a++)
                L[i][p.dof.anc[i][a]] = p.Lp[p.dof.off[i] + a];
            assert_true(p.Dinv[i] == 1.0 / p.D[i]);
        }
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++) {
                double v2 = 0.0;
                for (int l = 0; l < n; l++)
                    v2 += L[l][i] * p.D[l] * L[l][j];
                assert_within(v2, Mr[i][j], Mr[0][0], 1e-12);
            }
        /* B marked as unit rows only where it is */
        int chain3[3] = {0, 1, p.angle_col}, unit = 1;
        for (int a = 0; a < 3; a++)
            for (int c = 0; c < n; c++)
                unit = unit && p.B[a][c] == (c == chain3[a] ? 1.0 : 0.0);
        assert_int_equal(p.b_unit, unit);
        unit_rows += unit;
        other_rows += !unit;

        /* every indicator */
        sl_contact c;
        assert_int_equal(sl_sole_contact(&c, &m.sole[foot], rng_uniform(&r), NULL), SL_OK);
        sl_indicators f, ref;
        assert_int_equal(sl_ind_at_contact(&f, &p, &c, 1, NULL), SL_OK);
        assert_int_equal(sl_ref_indicators(&ref, NULL, NULL, &t, &m, &s, hf, &c, NULL), SL_OK);
        double vs = 1.0; /* velocity scale of the state: m/s, rad/s (segments near 1 m) */
        for (int i = 0; i < n; i++)
            vs = fmax(vs, fmax(fabs(p.u[i]), fabs(ref.qdot_plus[i])));
        double ws = fmax(fabs(ref.W[0][0]), fabs(ref.W[1][1]));
        double es = fmax(fabs(ref.M_eff_v[0][0]), fabs(ref.M_eff_v[1][1]));
        double ts = fmax(ref.T, 1e-9);
        assert_within(f.T, ref.T, ts, 1e-12);
        assert_within(f.Tc, ref.Tc, ts, 1e-12);
        assert_within(f.T_plus, ref.T_plus, ts, 1e-12);
        assert_within(f.Tc_tilde, ref.Tc_tilde, fmax(ts, ref.Tc_tilde), 1e-12);
        assert_within(f.xi, ref.xi, 1.0, 1e-12);
        assert_within(f.chi, ref.chi, 1.0, 1e-12);
        assert_within(f.mu_c, ref.mu_c, 1.0, 1e-12);
        assert_within(f.m_eff, ref.m_eff, es, 1e-12);
        for (int i = 0; i < 2; i++) {
            assert_within(f.v_Q[i], ref.v_Q[i], vs, 1e-12);
            assert_within(f.impulse[i], ref.impulse[i], es * vs, 1e-12);
            for (int j = 0; j < 2; j++) {
                assert_within(f.W[i][j], ref.W[i][j], ws, 1e-12);
                assert_within(f.M_eff_v[i][j], ref.M_eff_v[i][j], es, 1e-12);
            }
        }
        for (int i = 0; i < n; i++)
            assert_within(f.qdot_plus[i], ref.qdot_plus[i], vs, 1e-12);
    }
    /* both kinds of B were met */
    assert_true(unit_rows > 1000 && other_rows > 100);
}

/* ---- two parametrizations ------------------------------------------------ */

/* Relative joint angles (the paper's choice): th_abs = T a, so
 * M_rel = T^T M T, A_rel = A T, adot = T^-1 thdot. */
static void test_relative_angles_same_indicators(void **state) {
    (void)state;
    rng_t r = {5};
    sl_model m;
    sl_model_default(&m);
    sl_variant v;
    sl_variant_all(&v, &m);
    for (int k = 0; k < 200; k++) {
        int foot = k % 2, hf = m.foot_segment[foot];
        sl_posture po;
        random_posture(&po, &r, foot);
        double pts[SL_NPOINT][2], vel[SL_NPOINT][2];
        assert_int_equal(sl_posture_points(pts, vel, &m, &po, NULL), SL_OK);
        sl_tree t;
        sl_state s;
        sl_strike_prep p;
        assert_int_equal(chain(&p, &t, &s, &m, &v, foot, m.proximal[hf], pts, vel), 0);
        sl_contact c;
        assert_int_equal(sl_sole_contact(&c, &m.sole[foot], rng_uniform(&r), NULL), SL_OK);
        sl_indicators fast;
        assert_int_equal(sl_ind_at_contact(&fast, &p, &c, 1, NULL), 0);

        int n = t.nq;
        double T[SL_MAX_DOF][SL_MAX_DOF] = {{0}}, M[SL_MAX_DOF][SL_MAX_DOF];
        T[0][0] = T[1][1] = 1.0;
        for (int i = 0; i < t.nseg; i++)
            for (int j = i; j >= 0; j = t.parent[j])
                T[2 + i][2 + j] = 1.0; /* th_i = sum of relative angles down to the root */
        sl_inertia_mass_matrix(M, &t, &m, &s);
        double Mr[SL_MAX_DOF][SL_MAX_DOF] = {{0}}, Mri[SL_MAX_DOF][SL_MAX_DOF];
        for (int a = 0; a < n; a++)
            for (int b = 0; b < n; b++)
                for (int i = 0; i < n; i++)
                    for (int j = 0; j < n; j++)
                        Mr[a][b] += T[i][a] * M[i][j] * T[j][b];
        assert_int_equal(sl_ref_invert(Mri, Mr, n), 0);
        /* relative velocities: adot_i = thdot_i - thdot_parent */
        double ad[SL_MAX_DOF];
        ad[0] = s.qdot[0], ad[1] = s.qdot[1];
        for (int i = 0; i < t.nseg; i++)
            ad[2 + i] = s.qdot[2 + i] - (t.parent[i] >= 0 ? s.qdot[2 + t.parent[i]] : 0.0);
        double ql[2] = {c.l1 * cos(c.beta), -c.l1 * sin(c.beta)}, J[2][SL_MAX_DOF];
        sl_kin_jacobian(J, &t, &m, &s, hf, ql);
        double A[2][SL_MAX_DOF] = {{0}};
        for (int d = 0; d < 2; d++)
            for (int b = 0; b < n; b++)
                for (int i = 0; i < n; i++)
                    A[d][b] += J[d][i] * T[i][b];
        double W[2][2] = {{0}}, vq[2] = {0}, Tk = 0.0;
        for (int d = 0; d < 2; d++) {
            for (int b = 0; b < n; b++)
                vq[d] += A[d][b] * ad[b];
            for (int e = 0; e < 2; e++)
                for (int a = 0; a < n; a++)
                    for (int b = 0; b < n; b++)
                        W[d][e] += A[d][a] * Mri[a][b] * A[e][b];
        }
        for (int a = 0; a < n; a++)
            for (int b = 0; b < n; b++)
                Tk += 0.5 * ad[a] * Mr[a][b] * ad[b];
        double det = W[0][0] * W[1][1] - W[0][1] * W[1][0];
        double meff = W[0][0] / det;
        double tc = 0.5 *
                    (vq[0] * (W[1][1] * vq[0] - W[0][1] * vq[1]) +
                     vq[1] * (-W[1][0] * vq[0] + W[0][0] * vq[1])) /
                    det;
        assert_close(Tk, fast.T, 1e-9, 1e-9);
        assert_close(tc, fast.Tc, 1e-9, 1e-9);
        assert_close(meff, fast.m_eff, 1e-9, 1e-9);
        assert_close(fabs(W[0][1] / W[0][0]), fast.mu_c, 1e-9, 1e-9);
        assert_close(vq[0], fast.v_Q[0], 1e-9, 1e-9);
        assert_close(vq[1], fast.v_Q[1], 1e-9, 1e-9);
    }
}

/* The tree rooted at the hip (or any point): a different M, a dense contact
 * Jacobian, the general path of sl_ind_prepare; the same physics. */
static void test_other_roots_same_indicators(void **state) {
    (void)state;
    rng_t r = {11};
    sl_model m;
    sl_model_default(&m);
    const char *const *names = names5;
    for (int k = 0; k < 300; k++) {
        int foot = k % 2, hf = m.foot_segment[foot];
        sl_posture po;
        random_posture(&po, &r, foot);
        double pts[SL_NPOINT][2], vel[SL_NPOINT][2];
        assert_int_equal(sl_posture_points(pts, vel, &m, &po, NULL), SL_OK);
        sl_variant v;
        assert_int_equal(sl_variant_builtin(&v, &m, names[k % 5], foot, NULL), SL_OK);
        sl_tree t1, t2;
        sl_state s1, s2;
        sl_strike_prep p1, p2;
        assert_int_equal(chain(&p1, &t1, &s1, &m, &v, foot, m.proximal[hf], pts, vel), 0);
        int roots[] = {SL_P_HIP, m.distal[hf], foot ? SL_P_KNEE_R : SL_P_KNEE_L, SL_P_HEAD};
        int root = roots[(k / 5) % 4];
        if (chain(&p2, &t2, &s2, &m, &v, foot, root, pts, vel) != 0)
            continue; /* the root is not in this partial model */
        sl_contact c;
        assert_int_equal(sl_sole_contact(&c, &m.sole[foot], rng_uniform(&r), NULL), SL_OK);
        sl_indicators a, b;
        assert_int_equal(sl_ind_at_contact(&a, &p1, &c, 1, NULL), 0);
        assert_int_equal(sl_ind_at_contact(&b, &p2, &c, 1, NULL), 0);
        assert_same_indicators(&a, &b, 1e-9);
    }
}

/* ---- left / right ---------------------------------------------------------- */

static const int mirror_point[SL_NPOINT] = {
    SL_P_HIP,    SL_P_SHOULDER, SL_P_HEAD,   SL_P_ELBOW_L, SL_P_HAND_L,  SL_P_ELBOW_R, SL_P_HAND_R,
    SL_P_KNEE_L, SL_P_ANKLE_L,  SL_P_FOOT_L, SL_P_KNEE_R,  SL_P_ANKLE_R, SL_P_FOOT_R};
static const int mirror_seg[SL_NSEG] = {
    SL_S_TRUNK,   SL_S_HEAD,    SL_S_ARM_L,      SL_S_FOREARM_L, SL_S_ARM_R,   SL_S_FOREARM_R,
    SL_S_THIGH_L, SL_S_SHANK_L, SL_S_HINDFOOT_L, SL_S_THIGH_R,   SL_S_SHANK_R, SL_S_HINDFOOT_R};

static void test_left_right_mirror(void **state) {
    (void)state;
    rng_t r = {3};
    sl_model m, mm;
    sl_model_default(&m);
    mm = m;
    for (int s = 0; s < SL_NSEG; s++)
        mm.seg[mirror_seg[s]] = m.seg[s];
    mm.sole[0] = m.sole[1];
    mm.sole[1] = m.sole[0];
    const char *const *names = names5;
    for (int k = 0; k < 100; k++) {
        sl_posture po;
        random_posture(&po, &r, SL_FOOT_LEFT);
        double pts[SL_NPOINT][2], vel[SL_NPOINT][2], mp[SL_NPOINT][2], mv[SL_NPOINT][2];
        assert_int_equal(sl_posture_points(pts, vel, &m, &po, NULL), SL_OK);
        for (int p = 0; p < SL_NPOINT; p++)
            for (int d = 0; d < 2; d++)
                mp[mirror_point[p]][d] = pts[p][d], mv[mirror_point[p]][d] = vel[p][d];
        double si = rng_uniform(&r);
        sl_contact cl, cr;
        assert_int_equal(sl_sole_contact(&cl, &m.sole[SL_FOOT_LEFT], si, NULL), SL_OK);
        assert_int_equal(sl_sole_contact(&cr, &mm.sole[SL_FOOT_RIGHT], si, NULL), SL_OK);
        sl_variant vl, vr;
        assert_int_equal(sl_variant_builtin(&vl, &m, names[k % 5], SL_FOOT_LEFT, NULL), SL_OK);
        assert_int_equal(sl_variant_builtin(&vr, &mm, names[k % 5], SL_FOOT_RIGHT, NULL), SL_OK);
        sl_indicators a, b;
        assert_int_equal(sl_evaluate_points(&a, &m, &vl, SL_FOOT_LEFT, pts, vel, &cl, NULL), 0);
        assert_int_equal(sl_evaluate_points(&b, &mm, &vr, SL_FOOT_RIGHT, mp, mv, &cr, NULL), 0);
        assert_same_indicators(&a, &b, 1e-12);
    }
}

/* ---- sole and sweep ------------------------------------------------------- */

static void test_default_sole_paper_points(void **state) {
    (void)state;
    sl_model m;
    sl_model_default(&m);
    sl_contact c;
    /* model.md: RFS SI 0.15 at l1 = 0.096 m, beta = 78 deg; FFS SI 0.73 at P1 */
    assert_int_equal(sl_sole_contact(&c, &m.sole[SL_FOOT_LEFT], 0.15, NULL), 0);
    assert_close(c.l1, 0.096, 1e-12, 1e-3);
    assert_close(c.beta * 180.0 / PI, 78.0, 1e-12, 1.0);
    assert_int_equal(sl_sole_contact(&c, &m.sole[SL_FOOT_LEFT], 0.73, NULL), 0);
    assert_close(c.l1, 0.132, 1e-12, 1e-3);
    assert_true(fabs(c.beta) < 1e-12);
    /* foot length about 0.25 m */
    const sl_sole *s = &m.sole[SL_FOOT_LEFT];
    double len = hypot(s->toe[0] - s->heel[0], s->toe[1] - s->heel[1]);
    assert_true(len > 0.24 && len < 0.26);
    /* SI from a sole point round-trips */
    for (double si = 0.0; si <= 1.0; si += 0.05) {
        double p[2] = {s->heel[0] + si * (s->toe[0] - s->heel[0]),
                       s->heel[1] + si * (s->toe[1] - s->heel[1])};
        assert_close(sl_sole_strike_index(s, p), si, 1e-12, 1e-12);
    }
    assert_string_equal(sl_sole_pattern(0.14), "RFS");
    assert_string_equal(sl_sole_pattern(0.33), "RFS");
    assert_string_equal(sl_sole_pattern(0.5), "MFS");
    assert_string_equal(sl_sole_pattern(0.68), "FFS");
    /* out of range */
    assert_int_equal(sl_sole_contact(&c, s, 1.01, NULL), SL_EINVAL);
    assert_int_equal(sl_sole_contact(&c, s, NAN, NULL), SL_EINVAL);
}

static void test_sweep_equals_pointwise(void **state) {
    (void)state;
    sl_model m;
    sl_model_default(&m);
    double pts[SL_NPOINT][2], vel[SL_NPOINT][2];
    example_points(pts, vel, &m, "RFS", SL_FOOT_LEFT);
    sl_variant v;
    assert_int_equal(sl_variant_builtin(&v, &m, "full", SL_FOOT_LEFT, NULL), SL_OK);
    sl_tree t;
    sl_state s;
    sl_strike_prep p;
    assert_int_equal(chain(&p, &t, &s, &m, &v, 0, SL_P_ANKLE_L, pts, vel), 0);
    double si[101];
    sl_indicators rows[101];
    for (int i = 0; i < 101; i++)
        si[i] = 0.01 * i;
    assert_int_equal(sl_sweep_run(rows, &p, &m.sole[0], si, 101, NULL), 0);
    for (int i = 0; i < 101; i++) {
        sl_contact c;
        sl_indicators one;
        assert_int_equal(sl_sole_contact(&c, &m.sole[0], si[i], NULL), SL_OK);
        assert_int_equal(sl_ind_at_contact(&one, &p, &c, 1, NULL), 0);
        assert_same_indicators(&rows[i], &one, 1e-12);
    }
    double bad[2] = {0.5, 1.5};
    assert_int_equal(sl_sweep_run(rows, &p, &m.sole[0], bad, 2, NULL), SL_EINVAL);
}

/* ---- realistic postures: the paper's contrasts ----------------------------- */

static void eval_example(sl_indicators out[5], const sl_model *m, const char *pattern, double si,
                         const sl_posture *po) {
    const char *const *names = names5;
    double pts[SL_NPOINT][2], vel[SL_NPOINT][2];
    assert_int_equal(sl_posture_points(pts, vel, m, po, NULL), SL_OK);
    sl_contact c;
    assert_int_equal(sl_sole_contact(&c, &m->sole[po->foot], si, NULL), SL_OK);
    for (int k = 0; k < 5; k++) {
        sl_variant v;
        assert_int_equal(sl_variant_builtin(&v, m, names[k], po->foot, NULL), SL_OK);
        assert_int_equal(sl_evaluate_points(&out[k], m, &v, po->foot, pts, vel, &c, NULL), 0);
    }
    (void)pattern;
}

static void test_paper_contrasts_rfs_ffs(void **state) {
    (void)state;
    sl_model m;
    sl_model_default(&m);
    sl_posture rp, fp;
    assert_int_equal(sl_posture_example(&rp, "RFS", SL_FOOT_LEFT, NULL), SL_OK);
    assert_int_equal(sl_posture_example(&fp, "FFS", SL_FOOT_LEFT, NULL), SL_OK);
    sl_indicators rfs[5], ffs[5];
    eval_example(rfs, &m, "RFS", 0.15, &rp);
    eval_example(ffs, &m, "FFS", 0.73, &fp);
    /* table 2 (treadmill): m_eff 13.8 +- 1.1 vs 1.52 +- 0.12 kg, mu_c 0.109 +-
     * 0.026 vs 0.797 +- 0.028, Tc 1.8 +- 0.4 vs 0.6 +- 0.2 J: within 2 SD */
    assert_true(fabs(rfs[0].m_eff - 13.83) < 2 * 1.12);
    assert_true(fabs(ffs[0].m_eff - 1.52) < 0.3);
    assert_true(fabs(rfs[0].mu_c - 0.109) < 2 * 0.026);
    assert_true(fabs(ffs[0].mu_c - 0.797) < 2 * 0.028);
    assert_true(fabs(rfs[0].Tc - 1.8) < 2 * 0.4);
    assert_true(fabs(ffs[0].Tc - 0.6) < 2 * 0.2);
    assert_true(fabs(rfs[0].chi - 0.1921) < 2 * 0.0155);
    assert_true(fabs(ffs[0].chi - 0.0211) < 0.005);
    /* RFS several times heavier, far less slip-prone */
    assert_true(rfs[0].m_eff > 5 * ffs[0].m_eff);
    assert_true(ffs[0].mu_c > 5 * rfs[0].mu_c);
    /* table 3: mu_c barely changes with the model; Tc and m_eff fall as
     * segments are removed (full -> 4seg -> 3seg -> 2seg) */
    sl_indicators *sets[2] = {rfs, ffs};
    for (int g = 0; g < 2; g++) {
        sl_indicators *x = sets[g];
        for (int k = 2; k < 5; k++)
            assert_true(fabs(x[k].mu_c - x[0].mu_c) < 0.35 * x[0].mu_c);
        assert_true(x[0].Tc > x[2].Tc && x[2].Tc > x[3].Tc && x[3].Tc > x[4].Tc);
        assert_true(x[0].m_eff > x[2].m_eff && x[2].m_eff > x[3].m_eff && x[3].m_eff > x[4].m_eff);
    }
    /* and the paper's direction of mu_c in the partial models: RFS rises */
    assert_true(rfs[4].mu_c > rfs[0].mu_c);
}

/* 15 + 15 jittered strikes (+-3 deg, +-0.2 rad/s): the groups differ as in
 * the paper with p < 1e-8 (Student's t). */
static void test_paper_contrasts_groups(void **state) {
    (void)state;
    rng_t r = {15};
    sl_model m;
    sl_model_default(&m);
    double meff[2][15], mu[2][15];
    for (int g = 0; g < 2; g++)
        for (int k = 0; k < 15; k++) {
            sl_posture po;
            assert_int_equal(sl_posture_example(&po, g ? "FFS" : "RFS", SL_FOOT_LEFT, NULL), SL_OK);
            for (int s = 0; s < SL_NSEG; s++) {
                po.angle_deg[s] += rng_range(&r, -3, 3);
                po.rate[s] += rng_range(&r, -0.2, 0.2);
            }
            sl_indicators out[5];
            eval_example(out, &m, g ? "FFS" : "RFS", g ? 0.73 : 0.15, &po);
            meff[g][k] = out[0].m_eff;
            mu[g][k] = out[0].mu_c;
        }
    sl_stats_ttest tt;
    assert_int_equal(sl_stats_ttest_student(&tt, meff[0], 15, meff[1], 15, NULL), 0);
    assert_true(tt.p < 1e-8 && tt.t > 0);
    assert_int_equal(sl_stats_ttest_student(&tt, mu[0], 15, mu[1], 15, NULL), 0);
    assert_true(tt.p < 1e-8 && tt.t < 0);
}

/* ---- bad input ---------------------------------------------------------------- */

static void test_bad_input_errors(void **state) {
    (void)state;
    sl_model m;
    sl_model_default(&m);
    double pts[SL_NPOINT][2], vel[SL_NPOINT][2];
    example_points(pts, vel, &m, "RFS", SL_FOOT_LEFT);
    sl_variant v;
    assert_int_equal(sl_variant_builtin(&v, &m, "full", SL_FOOT_LEFT, NULL), SL_OK);
    sl_contact c = {0.096, 78 * PI / 180};
    sl_indicators out;
    sl_error err;

    double bad[SL_NPOINT][2];
    memcpy(bad, pts, sizeof bad);
    bad[SL_P_KNEE_R][1] = NAN;
    assert_int_equal(sl_evaluate_points(&out, &m, &v, 0, bad, vel, &c, &err), SL_EINVAL);
    assert_string_equal(err.field, "points.knee_r");
    memcpy(bad, pts, sizeof bad);
    bad[SL_P_FOOT_L][0] = bad[SL_P_ANKLE_L][0], bad[SL_P_FOOT_L][1] = bad[SL_P_ANKLE_L][1];
    assert_int_equal(sl_evaluate_points(&out, &m, &v, 0, bad, vel, &c, &err), SL_EINVAL);
    assert_string_equal(err.field, "points.foot_l");
    assert_non_null(strstr(err.message, "zero length"));
    memcpy(bad, vel, sizeof bad);
    bad[SL_P_HEAD][0] = INFINITY;
    assert_int_equal(sl_evaluate_points(&out, &m, &v, 0, pts, bad, &c, &err), SL_EINVAL);
    assert_string_equal(err.field, "velocities.head");

    sl_model mb = m;
    mb.seg[SL_S_SHANK_L].mass = -1.0;
    assert_int_equal(sl_evaluate_points(&out, &mb, &v, 0, pts, vel, &c, &err), SL_EINVAL);
    assert_string_equal(err.field, "anthropometrics.shank_l.mass");
    mb = m;
    mb.seg[SL_S_HEAD].inertia = 0.0;
    assert_int_equal(sl_evaluate_points(&out, &mb, &v, 0, pts, vel, &c, &err), SL_EINVAL);
    assert_string_equal(err.field, "anthropometrics.head.inertia");
    mb = m;
    mb.seg[SL_S_TRUNK].length = NAN;
    assert_int_equal(sl_evaluate_points(&out, &mb, &v, 0, pts, vel, &c, &err), SL_EINVAL);

    assert_int_equal(sl_variant_builtin(&v, &m, "3-seg", 0, &err), SL_EINVAL);
    assert_string_equal(err.field, "model");
    assert_int_equal(sl_variant_builtin(&v, &m, "full", 2, &err), SL_EINVAL);
    assert_string_equal(err.field, "contact_foot");
    /* welds must share a joint */
    sl_variant_all(&v, &m);
    assert_int_equal(sl_variant_weld(&v, &m, SL_S_HEAD, SL_S_SHANK_L, &err), SL_EINVAL);
    /* a partial model not connected to the contact foot */
    v.kept = (1u << SL_S_HINDFOOT_L) | (1u << SL_S_TRUNK);
    sl_tree t;
    assert_int_equal(sl_tree_build(&t, &m, &v, SL_P_ANKLE_L, &err), SL_EINVAL);
    assert_non_null(strstr(err.message, "trunk"));
}

/* Variants: DOF counts of model.md and welds expressed as data. */
static void test_variant_dofs(void **state) {
    (void)state;
    sl_model m;
    sl_model_default(&m);
    const char *const *names = names5;
    int dofs[] = {14, 9, 6, 5, 4};
    for (int f = 0; f < 2; f++)
        for (int k = 0; k < 5; k++) {
            sl_variant v;
            sl_tree t;
            assert_int_equal(sl_variant_builtin(&v, &m, names[k], f, NULL), 0);
            assert_int_equal(sl_tree_build(&t, &m, &v, m.proximal[m.foot_segment[f]], NULL), 0);
            assert_int_equal(t.ndof, dofs[k]);
        }
    /* locking everything above the contact ankle leaves 4 DOF */
    sl_variant v;
    sl_variant_all(&v, &m);
    for (int s = 0; s < SL_NSEG; s++)
        if (s != SL_S_HINDFOOT_L && s != SL_S_TRUNK)
            for (int o = 0; o < SL_NSEG; o++)
                if (o != s && o != SL_S_HINDFOOT_L) {
                    /* a pair without a shared joint is refused (SL_EINVAL), the others weld */
                    int shares = m.proximal[s] == m.proximal[o] || m.proximal[s] == m.distal[o] ||
                                 m.distal[s] == m.proximal[o] || m.distal[s] == m.distal[o];
                    assert_int_equal(sl_variant_weld(&v, &m, s, o, NULL),
                                     shares ? SL_OK : SL_EINVAL);
                }
    sl_tree t;
    assert_int_equal(sl_tree_build(&t, &m, &v, SL_P_ANKLE_L, NULL), 0);
    assert_int_equal(t.ndof, 4);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_free_rigid_body),
        cmocka_unit_test(test_two_link_chain_by_hand),
        cmocka_unit_test(test_state_angles_match_atan2),
        cmocka_unit_test(test_state_angles_both_lanes),
        cmocka_unit_test(test_mass_matrix_against_body_sum),
        cmocka_unit_test(test_jacobian_finite_differences),
        cmocka_unit_test(test_invariants_random_states),
        cmocka_unit_test(test_packed_factor_against_dense),
        cmocka_unit_test(test_relative_angles_same_indicators),
        cmocka_unit_test(test_other_roots_same_indicators),
        cmocka_unit_test(test_left_right_mirror),
        cmocka_unit_test(test_default_sole_paper_points),
        cmocka_unit_test(test_sweep_equals_pointwise),
        cmocka_unit_test(test_paper_contrasts_rfs_ffs),
        cmocka_unit_test(test_paper_contrasts_groups),
        cmocka_unit_test(test_bad_input_errors),
        cmocka_unit_test(test_variant_dofs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
