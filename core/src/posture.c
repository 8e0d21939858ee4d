/* posture.c: touchdown postures by absolute segment angles, and the 13
 * points and velocities they imply (forward kinematics of the tree rooted
 * at the contact ankle, point velocities by the point Jacobians). */
#include "strikelab/model.h"

#include <math.h>
#include <string.h>

#include "internal.h"

/* Left-foot contact examples; angles from +X (forward), counter-clockwise,
 * degrees; rates in rad/s. See docs/postures.md. */
static const struct {
    const char *pattern;
    double si; /* the strike index it touches down at */
    double ankle[2], ankle_vel[2];
    double angle[SL_NSEG], rate[SL_NSEG];
} examples[] = {
    /* RFS: foot 22 deg dorsiflexed from flat (hindfoot -18 deg; flat is
     * -40 deg with the default sole), contact at SI 0.15 on the ground with
     * v_Q = (0.77, -0.58) m/s; shank 6 deg past vertical, knee flexed 20 deg,
     * hip at (2.2, -0.35) m/s; swing leg behind, arms opposite to legs. */
    {"RFS", 0.15, {0.0, 0.0955}, {0.865, -0.590},
     /* trunk head arm_r forearm_r arm_l forearm_l thigh_r shank_r hindfoot_r
        thigh_l shank_l hindfoot_l */
     {84, 88, -75, 10, -110, -60, -110, -165, -110, -64, -84, -18},
     {-0.3, -0.3, 2.0, 1.0, -2.0, -1.0, 5.0, 3.0, 2.0, -0.725, -2.401, -1.0}},
    /* FFS: foot 7 deg plantarflexed from flat (hindfoot -47 deg), contact at
     * P1 (SI 0.73) on the ground with v_Q = (0.18, -0.72) m/s; shank nearly
     * vertical, knee flexed 18 deg, hip at (2.2, -0.35) m/s. */
    {"FFS", 0.73, {0.0, 0.0965}, {0.228, -0.675},
     {82, 86, -75, 10, -110, -60, -110, -160, -105, -70, -88, -47},
     {-0.3, -0.3, 2.0, 1.0, -2.0, -1.0, 5.0, 3.0, 2.0, -2.071, -2.654, -0.5}},
};

static const int mirror_seg[SL_NSEG] = {
    SL_S_TRUNK, SL_S_HEAD, SL_S_ARM_L, SL_S_FOREARM_L, SL_S_ARM_R, SL_S_FOREARM_R,
    SL_S_THIGH_L, SL_S_SHANK_L, SL_S_HINDFOOT_L, SL_S_THIGH_R, SL_S_SHANK_R, SL_S_HINDFOOT_R};

const char *sl_posture_example_name(int k, double *strike_index) {
    if (k < 0 || (size_t)k >= sizeof examples / sizeof examples[0])
        return NULL;
    if (strike_index)
        *strike_index = examples[k].si;
    return examples[k].pattern;
}

int sl_posture_example(sl_posture *p, const char *pattern, int foot, sl_error *err) {
    memset(p, 0, sizeof *p);
    for (size_t k = 0; k < sizeof examples / sizeof examples[0]; k++) {
        if (strcmp(examples[k].pattern, pattern))
            continue;
        p->foot = foot;
        memcpy(p->ankle, examples[k].ankle, sizeof p->ankle);
        memcpy(p->ankle_vel, examples[k].ankle_vel, sizeof p->ankle_vel);
        for (int s = 0; s < SL_NSEG; s++) {
            int d = foot == SL_FOOT_RIGHT ? mirror_seg[s] : s;
            p->angle_deg[d] = examples[k].angle[s];
            p->rate[d] = examples[k].rate[s];
        }
        return SL_OK;
    }
    return sl_error_set(err, SL_EINVAL, "pattern", "no example posture for pattern \"%.8s\"",
                        pattern);
}

int sl_posture_points(double (*points)[2], double (*vels)[2], const sl_model *m,
                      const sl_posture *p, sl_error *err) {
    if (p->foot != SL_FOOT_LEFT && p->foot != SL_FOOT_RIGHT)
        return sl_error_set(err, SL_EINVAL, "contact_foot", "contact foot must be left or right");
    sl_variant v;
    sl_tree t;
    sl_variant_all(&v, m);
    int rc = sl_tree_build(&t, m, &v, m->proximal[m->foot_segment[p->foot]], err);
    if (rc)
        return rc;
    double q[SL_MAX_DOF], qd[SL_MAX_DOF];
    q[0] = p->ankle[0], q[1] = p->ankle[1];
    qd[0] = p->ankle_vel[0], qd[1] = p->ankle_vel[1];
    for (int i = 0; i < t.nseg; i++) {
        q[2 + i] = p->angle_deg[t.seg[i]] * SL_PI / 180.0;
        qd[2 + i] = p->rate[t.seg[i]];
    }
    sl_state st;
    if ((rc = sl_kin_state_from_q(&st, &t, q, qd, err)))
        return rc;
    sl_kin_points(points, &t, m, &st);
    vels[t.root_point][0] = qd[0];
    vels[t.root_point][1] = qd[1];
    for (int i = 0; i < t.nseg; i++) {
        int s = t.seg[i];
        double local[2] = {t.reversed[i] ? 0.0 : m->seg[s].length, 0.0}, J[2][SL_MAX_DOF];
        sl_kin_jacobian(J, &t, m, &st, s, local);
        double v0 = 0.0, v1 = 0.0;
        for (int c = 0; c < t.nq; c++)
            v0 += J[0][c] * qd[c], v1 += J[1][c] * qd[c];
        vels[t.far_point[i]][0] = v0;
        vels[t.far_point[i]][1] = v1;
    }
    return SL_OK;
}
