/* runner_model.c: the runner's own model (issue 10, item 3): segment lengths
 * from the joint-centre trajectories of any trial (the running trial, or a
 * static one), and masses, centres of mass and inertias from the body mass
 * by de Leva (1996) proportions. docs/model.md maps de Leva's segments on
 * the model's 12 and says why the lengths are sagittal-plane ones. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "pipeline_internal.h"
#include "strikelab/runner.h"

/* de Leva P. (1996) Adjustments to Zatsiorsky-Seluyanov's segment inertia
 * parameters. J Biomech 29(9):1223-1230, Table 4, for the segments the
 * model uses, male and female: mean length (mm), mass (% body mass), centre
 * of mass (% of the length from the first endpoint named) and the radii of
 * gyration (% of the length) about the sagittal (anteroposterior),
 * transverse (mediolateral) and longitudinal axes. Endpoints: head
 * VERT-CERV (vertex to C7), trunk CERV-MIDH (C7 to the mid hip joint
 * centre; only its length is used, below) and MIDS-MIDH (the shoulder joint
 * centres' midpoint to the hips'), upper arm SJC-EJC, forearm EJC-WJC, hand
 * WJC-MET3, thigh HJC-KJC, shank KJC-LMAL, foot HEEL-TTIP. Checked digit by
 * digit (all 18 rows, 6 columns) against a public transcription of the
 * table, gurchiek/nms-dyn general_library/biomx/MusculoskeletalModel/
 * SegmentInertia/deleva.m (commit 700099c); docs/model.md. */
typedef struct deleva_seg {
    double length_mm, mass_pct, com_pct, rsag_pct, rtrans_pct, rlong_pct;
} deleva_seg;

enum {
    DL_HEAD,
    DL_TRUNK_CERV,
    DL_TRUNK,
    DL_UPPERARM,
    DL_FOREARM,
    DL_HAND,
    DL_THIGH,
    DL_SHANK,
    DL_FOOT,
    DL_N
};

static const deleva_seg deleva[2][DL_N] = {
    /* male */
    {{242.9, 6.94, 50.02, 30.3, 31.5, 26.1},
     {603.3, 43.46, 51.38, 32.8, 30.6, 16.9},
     {515.5, 43.46, 43.10, 38.4, 35.8, 19.7},
     {281.7, 2.71, 57.72, 28.5, 26.9, 15.8},
     {268.9, 1.62, 45.74, 27.6, 26.5, 12.1},
     {86.2, 0.61, 79.00, 62.8, 51.3, 40.1},
     {422.2, 14.16, 40.95, 32.9, 32.9, 14.9},
     {434.0, 4.33, 44.59, 25.5, 24.9, 10.3},
     {258.1, 1.37, 44.15, 25.7, 24.5, 12.4}},
    /* female */
    {{243.7, 6.68, 48.41, 27.1, 29.5, 26.1},
     {614.8, 42.57, 49.64, 30.7, 29.2, 14.7},
     {497.9, 42.57, 37.82, 37.9, 36.1, 18.2},
     {275.1, 2.55, 57.54, 27.8, 26.0, 14.8},
     {264.3, 1.38, 45.59, 26.1, 25.7, 9.4},
     {78.0, 0.56, 74.74, 53.1, 45.4, 33.5},
     {368.5, 14.78, 36.12, 36.9, 36.4, 16.2},
     {432.3, 4.81, 44.16, 27.1, 26.7, 9.3},
     {228.3, 1.29, 40.14, 29.9, 27.9, 13.9}},
};

#define PCT 0.01

/* the k-th smallest of v[0..n-1] (0-based), reordering v so that v[k] is
 * in place, smaller ones before and larger ones after (Hoare's selection:
 * linear on average, where a full sort of every segment's frames was the
 * trial's largest cost) */
double sl_pipe_select_kth(double *v, size_t n, size_t k) {
    size_t lo = 0, hi = n - 1;
    while (lo < hi) {
        double pivot = v[lo + (hi - lo) / 2];
        size_t i = lo, j = hi;
        while (i <= j) {
            while (v[i] < pivot)
                i++;
            while (v[j] > pivot)
                j--;
            if (i <= j) {
                double tmp = v[i];
                v[i] = v[j];
                v[j] = tmp;
                i++;
                if (j == 0)
                    break;
                j--;
            }
        }
        if (k <= j)
            hi = j;
        else if (k >= i)
            lo = i;
        else
            break;
    }
    return v[k];
}

double sl_pipe_quantile(double *v, size_t n, double q) {
    double pos = q * (double)(n - 1);
    size_t i = (size_t)floor(pos);
    double a = sl_pipe_select_kth(v, n, i);
    if (i + 1 >= n || pos == (double)i)
        return a;
    /* the next order statistic is the smallest of the upper part */
    double b = v[i + 1];
    for (size_t k = i + 2; k < n; k++)
        if (v[k] < b)
            b = v[k];
    return a + (pos - (double)i) * (b - a);
}

/* the standard model's segment endpoints, without building a model */
static void seg_points(int s, int *pr, int *di) {
    static const int prox[SL_NSEG] = {SL_P_HIP,      SL_P_SHOULDER, SL_P_SHOULDER, SL_P_ELBOW_R,
                                      SL_P_SHOULDER, SL_P_ELBOW_L,  SL_P_HIP,      SL_P_KNEE_R,
                                      SL_P_ANKLE_R,  SL_P_HIP,      SL_P_KNEE_L,   SL_P_ANKLE_L};
    static const int dist[SL_NSEG] = {SL_P_SHOULDER, SL_P_HEAD,   SL_P_ELBOW_R, SL_P_HAND_R,
                                      SL_P_ELBOW_L,  SL_P_HAND_L, SL_P_KNEE_R,  SL_P_ANKLE_R,
                                      SL_P_FOOT_R,   SL_P_KNEE_L, SL_P_ANKLE_L, SL_P_FOOT_L};
    *pr = prox[s];
    *di = dist[s];
}

int sl_pipe_segment_lengths(sl_seg_lengths *out, const double *P, size_t nframes, int vaxis,
                            int paxis, double *work, sl_error *err) {
    memset(out, 0, sizeof *out);
    for (int s = 0; s < SL_NSEG; s++)
        out->length[s] = out->length_3d[s] = out->spread[s] = NAN;
    if (vaxis < 0 || vaxis > 2 || paxis < 0 || paxis > 2 || vaxis == paxis)
        return sl_error_set(err, SL_EINVAL, "axes",
                            "vertical (%d) and progression (%d) axes must be two of 0, 1, 2", vaxis,
                            paxis);
    if (nframes == 0)
        return SL_OK;
    double *d2 = work, *d3 = d2 + nframes;
    for (int s = 0; s < SL_NSEG; s++) {
        int pr, di;
        seg_points(s, &pr, &di);
        long n = 0;
        for (size_t f = 0; f < nframes; f++) {
            const double *a = P + (f * SL_NPOINT + (size_t)pr) * 3;
            const double *b = P + (f * SL_NPOINT + (size_t)di) * 3;
            double dx[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
            if (!isfinite(dx[0]) || !isfinite(dx[1]) || !isfinite(dx[2]))
                continue;
            d2[n] = hypot(dx[paxis], dx[vaxis]);
            d3[n] = sqrt(dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2]);
            n++;
        }
        out->nframes[s] = n;
        if (n == 0)
            continue;
        out->length[s] = sl_pipe_quantile(d2, (size_t)n, 0.5);
        out->length_3d[s] = sl_pipe_quantile(d3, (size_t)n, 0.5);
        double q1 = sl_pipe_quantile(d2, (size_t)n, 0.25),
               q3 = sl_pipe_quantile(d2, (size_t)n, 0.75);
        out->spread[s] = out->length[s] > 0 ? (q3 - q1) / out->length[s] : INFINITY;
        if (n >= SL_RM_MIN_FRAMES && out->length[s] > 0 && out->spread[s] < SL_RM_MAX_SPREAD)
            out->robust |= 1u << s;
    }
    return SL_OK;
}

int sl_runner_segment_lengths(sl_seg_lengths *out, const double *P, size_t nframes, int vaxis,
                              int paxis, sl_error *err) {
    if (nframes == 0)
        return sl_pipe_segment_lengths(out, P, nframes, vaxis, paxis, NULL, err);
    if (nframes > SIZE_MAX / (2 * sizeof(double)))
        return sl_error_set(err, SL_ERANGE, "frames", "too many frames (%zu)", nframes);
    double *d2 = malloc(nframes * 2 * sizeof *d2);
    int rc = d2 ? sl_pipe_segment_lengths(out, P, nframes, vaxis, paxis, d2, err)
                : sl_error_set(err, SL_ENOMEM, NULL, "out of memory for %zu frames", nframes);
    free(d2);
    return rc;
}

/* one model segment from de Leva's proportions: com_frac of the length from
 * the model's proximal point, radius of gyration rg_frac of the length */
static void set_seg(sl_segment_params *p, double L, double mass, double com_frac, double rg_frac) {
    p->length = L;
    p->com[0] = com_frac * L;
    p->com[1] = 0.0;
    p->mass = mass;
    p->inertia = mass * (rg_frac * L) * (rg_frac * L);
}

int sl_model_de_leva(sl_model *m, const double length[SL_NSEG], double body_mass, int sex,
                     sl_error *err) {
    if (!(body_mass > 0) || !isfinite(body_mass))
        return sl_error_set(err, SL_EINVAL, "body_mass", "body mass %g kg must be positive",
                            body_mass);
    if (sex != SL_SEX_MALE && sex != SL_SEX_FEMALE)
        return sl_error_set(err, SL_EINVAL, "sex", "sex is 0 (male) or 1 (female), not %d", sex);
    sl_model_default(m);
    for (int s = 0; s < SL_NSEG; s++)
        if (!(length[s] > 0) || !isfinite(length[s]))
            return sl_error_set(err, SL_EINVAL, m->seg_name[s],
                                "segment %s: length %g m must be positive", m->seg_name[s],
                                length[s]);
    const deleva_seg *d = deleva[sex];
    double M = body_mass;
    /* The planar model turns about the mediolateral axis, de Leva's
     * transverse one, so every radius of gyration is r_trans (docs/model.md).
     * Trunk: hip (MIDH) to shoulder, the shoulder joint centres' midpoint
     * (MIDS): de Leva's MIDS-MIDH row, whose CM is measured from MIDS. */
    set_seg(&m->seg[SL_S_TRUNK], length[SL_S_TRUNK], d[DL_TRUNK].mass_pct * PCT * M,
            1.0 - d[DL_TRUNK].com_pct * PCT, d[DL_TRUNK].rtrans_pct * PCT);
    /* Head: shoulder (MIDS) to the head's tip (vertex). De Leva's head (with
     * the neck, VERT-CERV) sits above C7, which lies CERV-MIDH minus MIDS-MIDH
     * above MIDS along the trunk; in the MIDS-VERT segment of his mean
     * lengths that puts the CM at (neck + (1 - CM%) head) / (neck + head)
     * from MIDS, and the radius at r_trans head / (neck + head). */
    double neck = d[DL_TRUNK_CERV].length_mm - d[DL_TRUNK].length_mm, hl = d[DL_HEAD].length_mm;
    set_seg(&m->seg[SL_S_HEAD], length[SL_S_HEAD], d[DL_HEAD].mass_pct * PCT * M,
            (neck + (1.0 - d[DL_HEAD].com_pct * PCT) * hl) / (neck + hl),
            d[DL_HEAD].rtrans_pct * PCT * hl / (neck + hl));
    for (int side = 0; side < 2; side++) {
        int arm = side ? SL_S_ARM_R : SL_S_ARM_L, fa = side ? SL_S_FOREARM_R : SL_S_FOREARM_L;
        int th = side ? SL_S_THIGH_R : SL_S_THIGH_L, sh = side ? SL_S_SHANK_R : SL_S_SHANK_L;
        int hf = side ? SL_S_HINDFOOT_R : SL_S_HINDFOOT_L;
        set_seg(&m->seg[arm], length[arm], d[DL_UPPERARM].mass_pct * PCT * M,
                d[DL_UPPERARM].com_pct * PCT, d[DL_UPPERARM].rtrans_pct * PCT);
        set_seg(&m->seg[th], length[th], d[DL_THIGH].mass_pct * PCT * M, d[DL_THIGH].com_pct * PCT,
                d[DL_THIGH].rtrans_pct * PCT);
        set_seg(&m->seg[sh], length[sh], d[DL_SHANK].mass_pct * PCT * M, d[DL_SHANK].com_pct * PCT,
                d[DL_SHANK].rtrans_pct * PCT);
        /* forearm + hand as one rigid body from the elbow to the wrist (the
         * model's hand point): the hand hangs beyond the wrist along the
         * forearm's axis; parallel-axis theorem about the composite CM */
        double L = length[fa], Lh = L * d[DL_HAND].length_mm / d[DL_FOREARM].length_mm;
        double mf = d[DL_FOREARM].mass_pct * PCT * M, mh = d[DL_HAND].mass_pct * PCT * M;
        double cf = d[DL_FOREARM].com_pct * PCT * L, ch = L + d[DL_HAND].com_pct * PCT * Lh;
        double mt = mf + mh, c = (mf * cf + mh * ch) / mt;
        double rf = d[DL_FOREARM].rtrans_pct * PCT * L, rh = d[DL_HAND].rtrans_pct * PCT * Lh;
        m->seg[fa].length = L;
        m->seg[fa].mass = mt;
        m->seg[fa].com[0] = c;
        m->seg[fa].com[1] = 0.0;
        m->seg[fa].inertia =
            mf * (rf * rf + (cf - c) * (cf - c)) + mh * (rh * rh + (ch - c) * (ch - c));
        /* hindfoot: ankle to P1; de Leva's foot (heel to toe tip) lies along
         * the model's sole line, so its CM and radius of gyration are placed
         * on the sole of the hindfoot's length */
        int foot = side ? SL_FOOT_RIGHT : SL_FOOT_LEFT;
        sl_sole_default(&m->sole[foot], length[hf]);
        const sl_sole *so = &m->sole[foot];
        double fl = hypot(so->toe[0] - so->heel[0], so->toe[1] - so->heel[1]);
        double fc = d[DL_FOOT].com_pct * PCT, mfoot = d[DL_FOOT].mass_pct * PCT * M;
        double rg = d[DL_FOOT].rtrans_pct * PCT * fl;
        m->seg[hf].length = length[hf];
        m->seg[hf].mass = mfoot;
        m->seg[hf].com[0] = so->heel[0] + fc * (so->toe[0] - so->heel[0]);
        m->seg[hf].com[1] = so->heel[1] + fc * (so->toe[1] - so->heel[1]);
        m->seg[hf].inertia = mfoot * rg * rg;
    }
    m->body_mass = body_mass;
    return sl_model_validate(m, err);
}
