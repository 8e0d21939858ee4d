/* kinematics.c: the state of the tree from measured points, forward
 * kinematics from q, and point Jacobians.
 *
 * q = (x, y of the root point, absolute angle of each tree segment). The
 * vector from a segment's near point to its far point is e = +-L (cos th,
 * sin th), minus when the tree walks the segment distal -> proximal. */
#include "strikelab/model.h"

#include <math.h>
#include <stdio.h>
#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include "internal.h"

static int check_point(const sl_model *m, int p, const double (*pts)[2], const char *what,
                       sl_error *err) {
    if (isfinite(pts[p][0]) && isfinite(pts[p][1]))
        return SL_OK;
    char field[SL_ERROR_FIELD_LEN];
    snprintf(field, sizeof field, "%s.%s", what, m->point_name[p]);
    return sl_error_set(err, SL_EINVAL, field, "%s of point %s must be two finite numbers", what,
                        m->point_name[p]);
}

/* Every point the tree uses finite, in points and in velocities: one pass
 * over the values, the message only on failure. */
static int check_points(const sl_tree *t, const sl_model *m, const double (*points)[2],
                        const double (*vels)[2], sl_error *err) {
    /* x - x is 0 for finite x, NaN for inf or NaN: the sums are 0 iff all
     * are finite; four independent sums, not one chain of 52 additions */
    int r = t->root_point;
    double ap = (points[r][0] - points[r][0]) + (points[r][1] - points[r][1]);
    double av = (vels[r][0] - vels[r][0]) + (vels[r][1] - vels[r][1]);
    double bp = 0.0, bv = 0.0;
    for (int i = 0; i < t->nseg; i++) {
        int p = t->far_point[i];
        ap += points[p][0] - points[p][0];
        bp += points[p][1] - points[p][1];
        av += vels[p][0] - vels[p][0];
        bv += vels[p][1] - vels[p][1];
    }
    double acc = (ap + bp) + (av + bv);
    if (acc == 0.0)
        return SL_OK;
    int rc;
    if ((rc = check_point(m, t->root_point, points, "points", err)) ||
        (rc = check_point(m, t->root_point, vels, "velocities", err)))
        return rc;
    for (int i = 0; i < t->nseg; i++)
        if ((rc = check_point(m, t->far_point[i], points, "points", err)) ||
            (rc = check_point(m, t->far_point[i], vels, "velocities", err)))
            return rc;
    return SL_OK;
}

/* atan2(sn, cs) of a unit vector without a library call or a division:
 * fold into the first octant, rotate back by the nearest of 12 tabulated
 * angles (a_k = asin((k + 1/2)/16), with its cosine and sine), and take the
 * asin series of the residual sine (|x| < 0.045, so terms to x^13 leave
 * < 1e-21). Agrees with atan2 to a few 1e-16 absolute; the 12 angles of a
 * state were a fifth of an evaluation through libm. */
static const double octant_table[12][3] = {
    {0.031255088499495154, 0.99951159948246726, 0.03125},
    {0.093887875107516477, 0.99559577012962441, 0.09375},
    {0.15689287102046121, 0.98771753932994422, 0.15625},
    {0.22053326092083333, 0.97578093724974968, 0.21875},
    {0.28509644025274622, 0.9596345332990055, 0.28125},
    {0.35090734359108111, 0.93906120008229499, 0.34375},
    {0.41834638644346811, 0.91376196982584035, 0.40625},
    {0.48787514754029293, 0.88333087656891063, 0.46875},
    {0.56007530622658197, 0.8472151069828725, 0.53125},
    {0.63571128540130217, 0.80464957434898332, 0.59375},
    {0.71583806022511121, 0.75454352922810231, 0.65625},
    {0.80200277780361851, 0.6952686081652184, 0.71875},
};

static double unit_angle(double cs, double sn) {
    double ax = fabs(cs), ay = fabs(sn);
    int swap = ay > ax;
    double c = swap ? ay : ax, s = swap ? ax : ay; /* 0 <= s <= c */
    int k = (int)(s * 16.0);
    k = k > 11 ? 11 : k;
    const double *a = octant_table[k];
    double x = s * a[1] - c * a[2]; /* sin(theta - a_k) */
    /* asin(x) - x = x z (c1 + c2 z + ... + c6 z^5), z = x^2, in Estrin's
     * form (short dependency chains); the next term is < 1e-22 */
    double z = x * x, z2 = z * z;
    double p01 = 1.0 / 6.0 + z * (3.0 / 40.0), p23 = 5.0 / 112.0 + z * (35.0 / 1152.0);
    double p45 = 63.0 / 2816.0 + z * (231.0 / 13312.0);
    double p = p01 + z2 * (p23 + z2 * p45);
    double th = a[0] + (x + x * z * p);
    if (swap)
        th = 0.5 * SL_PI - th;
    if (signbit(cs))
        th = SL_PI - th;
    return copysign(th, sn);
}

#ifdef __SSE2__
/* unit_angle on two lanes: the same operations, so bit-identical; the
 * branches as masks (the swap, the sign of cs, copysign's sign bit) */
static __m128d unit_angle2(__m128d cs, __m128d sn) {
    const __m128d sign = _mm_set1_pd(-0.0);
    __m128d ax = _mm_andnot_pd(sign, cs), ay = _mm_andnot_pd(sign, sn);
    __m128d swap = _mm_cmpgt_pd(ay, ax);
    __m128d c = _mm_or_pd(_mm_and_pd(swap, ay), _mm_andnot_pd(swap, ax));
    __m128d s = _mm_or_pd(_mm_and_pd(swap, ax), _mm_andnot_pd(swap, ay));
    __m128i ki = _mm_cvttpd_epi32(_mm_mul_pd(s, _mm_set1_pd(16.0)));
    int k0 = _mm_cvtsi128_si32(ki), k1 = _mm_cvtsi128_si32(_mm_shuffle_epi32(ki, 1));
    const double *a = octant_table[k0 > 11 ? 11 : k0], *b = octant_table[k1 > 11 ? 11 : k1];
    __m128d t0 = _mm_set_pd(b[0], a[0]), t1 = _mm_set_pd(b[1], a[1]);
    __m128d t2 = _mm_set_pd(b[2], a[2]);
    __m128d x = _mm_sub_pd(_mm_mul_pd(s, t1), _mm_mul_pd(c, t2));
    __m128d z = _mm_mul_pd(x, x), z2 = _mm_mul_pd(z, z);
    __m128d p01 = _mm_add_pd(_mm_set1_pd(1.0 / 6.0), _mm_mul_pd(z, _mm_set1_pd(3.0 / 40.0)));
    __m128d p23 = _mm_add_pd(_mm_set1_pd(5.0 / 112.0), _mm_mul_pd(z, _mm_set1_pd(35.0 / 1152.0)));
    __m128d p45 =
        _mm_add_pd(_mm_set1_pd(63.0 / 2816.0), _mm_mul_pd(z, _mm_set1_pd(231.0 / 13312.0)));
    __m128d p = _mm_add_pd(p01, _mm_mul_pd(z2, _mm_add_pd(p23, _mm_mul_pd(z2, p45))));
    __m128d th = _mm_add_pd(t0, _mm_add_pd(x, _mm_mul_pd(_mm_mul_pd(x, z), p)));
    __m128d th_sw = _mm_sub_pd(_mm_set1_pd(0.5 * SL_PI), th);
    th = _mm_or_pd(_mm_and_pd(swap, th_sw), _mm_andnot_pd(swap, th));
    /* signbit(cs): the sign of each lane's high word, spread over the lane */
    __m128d neg = _mm_castsi128_pd(
        _mm_shuffle_epi32(_mm_srai_epi32(_mm_castpd_si128(cs), 31), _MM_SHUFFLE(3, 3, 1, 1)));
    __m128d th_neg = _mm_sub_pd(_mm_set1_pd(SL_PI), th);
    th = _mm_or_pd(_mm_and_pd(neg, th_neg), _mm_andnot_pd(neg, th));
    return _mm_or_pd(_mm_andnot_pd(sign, th), _mm_and_pd(sign, sn));
}
#endif

/* The error of the first segment of zero length. */
static int zero_length(const sl_tree *t, const sl_model *m, const double (*points)[2],
                       sl_error *err) {
    for (int i = 0; i < t->nseg; i++) {
        int seg = t->seg[i], pp = m->proximal[seg], pd = m->distal[seg];
        double rx = points[pd][0] - points[pp][0], ry = points[pd][1] - points[pp][1];
        if (!(rx * rx + ry * ry > 1e-12)) {
            char field[SL_ERROR_FIELD_LEN];
            snprintf(field, sizeof field, "points.%s", m->point_name[pd]);
            return sl_error_set(err, SL_EINVAL, field,
                                "segment %s has zero length: points %s and %s coincide",
                                m->seg_name[seg], m->point_name[pp], m->point_name[pd]);
        }
    }
    return SL_OK;
}

int sl_kin_state_from_points(sl_state *s, const sl_tree *t, const sl_model *m,
                             const double (*points)[2], const double (*vels)[2], sl_error *err) {
    int rc = check_points(t, m, points, vels, err);
    if (rc)
        return rc;
    int r = t->root_point, n = t->nseg;
    s->nq = t->nq;
    s->q[0] = points[r][0];
    s->q[1] = points[r][1];
    s->qdot[0] = vels[r][0];
    s->qdot[1] = vels[r][1];
    /* each segment's distal - proximal point and velocity */
    double rx[SL_MAX_SEG], ry[SL_MAX_SEG], vx[SL_MAX_SEG], vy[SL_MAX_SEG];
    for (int i = 0; i < n; i++) {
        int seg = t->seg[i], pp = m->proximal[seg], pd = m->distal[seg];
        rx[i] = points[pd][0] - points[pp][0];
        ry[i] = points[pd][1] - points[pp][1];
        vx[i] = vels[pd][0] - vels[pp][0];
        vy[i] = vels[pd][1] - vels[pp][1];
    }
    /* cos, sin, rate (r x v)/|r|^2 and angle: two segments at a time where
     * the machine has two-lane doubles (the square roots and divisions were
     * most of the state), the same operations either way */
    int i = 0;
#ifdef __SSE2__
    for (; i + 1 < n; i += 2) {
        __m128d x = _mm_loadu_pd(rx + i), y = _mm_loadu_pd(ry + i);
        __m128d r2 = _mm_add_pd(_mm_mul_pd(x, x), _mm_mul_pd(y, y));
        if (_mm_movemask_pd(_mm_cmpngt_pd(r2, _mm_set1_pd(1e-12))))
            return zero_length(t, m, points, err);
        __m128d inv = _mm_div_pd(_mm_set1_pd(1.0), _mm_sqrt_pd(r2));
        __m128d cs = _mm_mul_pd(x, inv), sn = _mm_mul_pd(y, inv);
        __m128d w =
            _mm_sub_pd(_mm_mul_pd(x, _mm_loadu_pd(vy + i)), _mm_mul_pd(y, _mm_loadu_pd(vx + i)));
        _mm_storeu_pd(s->cs + i, cs);
        _mm_storeu_pd(s->sn + i, sn);
        _mm_storeu_pd(s->qdot + 2 + i, _mm_div_pd(w, r2));
    }
#endif
    for (; i < n; i++) {
        double r2 = rx[i] * rx[i] + ry[i] * ry[i];
        if (!(r2 > 1e-12))
            return zero_length(t, m, points, err);
        double inv = 1.0 / sqrt(r2);
        s->cs[i] = rx[i] * inv;
        s->sn[i] = ry[i] * inv;
        s->qdot[2 + i] = (rx[i] * vy[i] - ry[i] * vx[i]) / r2;
    }
    i = 0;
#ifdef __SSE2__
    for (; i + 1 < n; i += 2)
        _mm_storeu_pd(s->q + 2 + i, unit_angle2(_mm_loadu_pd(s->cs + i), _mm_loadu_pd(s->sn + i)));
#endif
    for (; i < n; i++)
        s->q[2 + i] = unit_angle(s->cs[i], s->sn[i]);
    return SL_OK;
}

int sl_kin_state_from_q(sl_state *s, const sl_tree *t, const double *q, const double *qdot,
                        sl_error *err) {
    for (int c = 0; c < t->nq; c++)
        if (!isfinite(q[c]) || !isfinite(qdot[c]))
            return sl_error_set(err, SL_EINVAL, c < 2 ? "q" : "angles",
                                "generalized coordinate %d is not a finite number", c);
    s->nq = t->nq;
    for (int c = 0; c < t->nq; c++) {
        s->q[c] = q[c];
        s->qdot[c] = qdot[c];
    }
    for (int i = 0; i < t->nseg; i++) {
        s->cs[i] = cos(q[2 + i]);
        s->sn[i] = sin(q[2 + i]);
    }
    return SL_OK;
}

/* Vector from the near point to the far point of tree segment i. */
static void far_vector(double e[2], const sl_tree *t, const sl_model *m, const sl_state *st,
                       int i) {
    double L = m->seg[t->seg[i]].length * (t->reversed[i] ? -1.0 : 1.0);
    e[0] = L * st->cs[i];
    e[1] = L * st->sn[i];
}

void sl_kin_points(double (*out)[2], const sl_tree *t, const sl_model *m, const sl_state *st) {
    const double *q = st->q;
    for (int p = 0; p < m->npoint; p++)
        out[p][0] = out[p][1] = NAN;
    out[t->root_point][0] = q[0];
    out[t->root_point][1] = q[1];
    for (int i = 0; i < t->nseg; i++) {
        double e[2];
        far_vector(e, t, m, st, i);
        out[t->far_point[i]][0] = out[t->near_point[i]][0] + e[0];
        out[t->far_point[i]][1] = out[t->near_point[i]][1] + e[1];
    }
}

/* Vector from tree segment i's near point to its local point p_local. */
static void local_from_near(double r[2], const sl_tree *t, const sl_model *m, const sl_state *st,
                            int i, const double p_local[2]) {
    double x = p_local[0] - (t->reversed[i] ? m->seg[t->seg[i]].length : 0.0);
    sl_rot(r, st->cs[i], st->sn[i], x, p_local[1]);
}

void sl_kin_point_position(double out[2], const sl_tree *t, const sl_model *m, const sl_state *st,
                           int s, const double p_local[2]) {
    int i = t->tree_of_seg[s];
    double r[2];
    local_from_near(r, t, m, st, i, p_local);
    out[0] = st->q[0] + r[0];
    out[1] = st->q[1] + r[1];
    for (int j = t->parent[i]; j >= 0; j = t->parent[j]) {
        double e[2];
        far_vector(e, t, m, st, j);
        out[0] += e[0];
        out[1] += e[1];
    }
}

void sl_kin_jacobian(double J[2][SL_MAX_DOF], const sl_tree *t, const sl_model *m,
                     const sl_state *st, int s, const double p_local[2]) {
    for (int c = 0; c < t->nq; c++)
        J[0][c] = J[1][c] = 0.0;
    J[0][0] = 1.0;
    J[1][1] = 1.0;
    int i = t->tree_of_seg[s];
    double r[2];
    local_from_near(r, t, m, st, i, p_local);
    /* d/dth of R(th) r is r rotated +90 deg */
    J[0][2 + i] = -r[1];
    J[1][2 + i] = r[0];
    for (int j = t->parent[i]; j >= 0; j = t->parent[j]) {
        double e[2];
        far_vector(e, t, m, st, j);
        J[0][2 + j] = -e[1];
        J[1][2 + j] = e[0];
    }
}
