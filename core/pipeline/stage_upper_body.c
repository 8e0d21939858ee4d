/* stage_upper_body.c: an estimated upper body for trials whose markers stop at the
 * pelvis (issue 19). The trunk is placed on the measured hip by a posture
 * prior (its lean from the vertical at touchdown and its pitch rate), the
 * head along the trunk, the arms hanging from the shoulder (the arm opposite
 * the contact foot forward) and bent at the elbow; the whole upper body
 * moves with the hip and the trunk's pitch rate, as one rigid body. With it
 * the `hat` (upper body locked, seed 000) and `4seg` variants get indicators
 * where the data have none. The prior's spread is carried to every indicator
 * by evaluating the variant on SL_UB_SAMPLES deterministic draws of the
 * prior (a fixed-seed Latin hypercube, so an analysis is repeatable):
 * the value reported is the one at the prior's central posture, the range
 * the 5th and 95th percentiles of the draws, widened by the estimate's own
 * model error measured on the real full-body files (sl_ub_model_error).
 * The `full` variant is not estimated: its arms are free segments whose
 * swing velocity at touchdown no published prior gives, and Tc depends on
 * it directly.
 *
 * The prior's values and their sources: docs/model.md "Estimated upper
 * body". The prior is not fitted to any file we test on; the model error
 * is measured on them (held out file by file). No allocation. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pipeline_internal.h"

/* The posture prior (docs/model.md, "Estimated upper body"). */
const sl_ub_prior sl_ub_prior_running = {
    /* trunk lean from the vertical, forward positive: Teng and Powers 2015
     * (40 runners, 3.4 m/s: groups 10.8 +- 2.2 and 3.6 +- 2.8 deg, pooled
     * 7.2 +- 4.4) and AminiAghdam et al. 2021 (12 runners, 3.5 m/s: 17.7 +-
     * 4.2 deg self-selected): the two studies' spread taken as the prior's */
    .trunk_lean_deg = {10.0, 6.0},
    /* trunk pitch rate at touchdown: an assumption, a pitch oscillation of
     * up to 5 deg peak to peak at a step frequency of 2.8 Hz, any phase */
    .trunk_rate_rad_s = {0.0, 0.5},
    /* the upper arm against the trunk at touchdown (forward positive): an
     * assumption, uniform; the arm opposite the contact foot forward */
    .arm_forward_deg = {0.0, 40.0},
    .arm_back_deg = {-50.0, -10.0},
    /* elbow flexion: runners bend the forearm close to perpendicular to the
     * upper arm (Mayer et al. 2019, J Exp Biol 222:jeb197228); 90 +- 15 */
    .elbow_flexion_deg = {90.0, 15.0},
};

/* A deterministic generator (splitmix64): the same draws on every run. */
static uint64_t ub_next(uint64_t *s) {
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static double ub_uniform(uint64_t *s) {
    return ((double)(ub_next(s) >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

/* Inverse of the standard normal distribution (Acklam's rational
 * approximation, relative error below 1.2e-9: far below the prior's own). */
static double ub_probit(double p) {
    static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
                               -2.759285104469687e+02, 1.383577518672690e+02,
                               -3.066479806614716e+01, 2.506628277459239e+00};
    static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
                               -1.556989798598866e+02, 6.680131188771972e+01,
                               -1.328068155288572e+01};
    static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
                               -2.400758277161838e+00, -2.549671010366155e+00,
                               4.374664141464968e+00,  2.938163982698783e+00};
    static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                               3.754408661907416e+00};
    if (p < 0.02425) {
        double q = sqrt(-2 * log(p));
        return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
               ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
    }
    if (p > 1 - 0.02425) {
        double q = sqrt(-2 * log(1 - p));
        return -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
               ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
    }
    double q = p - 0.5, r = q * q;
    return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
           (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
}

/* The smallest a' >= a coprime to n: k -> (a' k + b) mod n permutes 0..n-1. */
static uint64_t ub_coprime(uint64_t a, uint64_t n) {
    for (;; a++) {
        uint64_t x = a, y = n;
        while (y) {
            uint64_t t = x % y;
            x = y;
            y = t;
        }
        if (x == 1)
            return a;
    }
}

/* Draw k of n: each of the five prior quantities stratified into n equal
 * probability bins, visited in an order of its own (a Latin hypercube), so
 * a few hundred draws cover the prior evenly. k < 0: the central posture. */
void sl_ub_draw(sl_ub_posture *out, const sl_ub_prior *pr, int k, int n, uint64_t seed) {
    if (k < 0 || n < 1) {
        out->trunk_lean = pr->trunk_lean_deg[0] * SL_RAD_PER_DEG;
        out->trunk_rate = pr->trunk_rate_rad_s[0];
        out->arm_forward = 0.5 * (pr->arm_forward_deg[0] + pr->arm_forward_deg[1]) * SL_RAD_PER_DEG;
        out->arm_back = 0.5 * (pr->arm_back_deg[0] + pr->arm_back_deg[1]) * SL_RAD_PER_DEG;
        out->elbow_flexion = pr->elbow_flexion_deg[0] * SL_RAD_PER_DEG;
        return;
    }
    double u[5];
    for (int q = 0; q < 5; q++) {
        uint64_t s = seed ^ ((uint64_t)(q + 1) * 0x9E3779B97F4A7C15ull);
        uint64_t a = ub_coprime(1 + ub_next(&s) % (uint64_t)n, (uint64_t)n);
        uint64_t b = ub_next(&s) % (uint64_t)n;
        uint64_t bin = (a * (uint64_t)k + b) % (uint64_t)n;
        uint64_t s2 = s ^ ((uint64_t)(k + 1) * 0xD6E8FEB86659FD93ull);
        u[q] = ((double)bin + ub_uniform(&s2)) / (double)n;
    }
    out->trunk_lean =
        (pr->trunk_lean_deg[0] + pr->trunk_lean_deg[1] * ub_probit(u[0])) * SL_RAD_PER_DEG;
    out->trunk_rate = pr->trunk_rate_rad_s[0] + pr->trunk_rate_rad_s[1] * ub_probit(u[1]);
    out->arm_forward =
        (pr->arm_forward_deg[0] + (pr->arm_forward_deg[1] - pr->arm_forward_deg[0]) * u[2]) *
        SL_RAD_PER_DEG;
    out->arm_back =
        (pr->arm_back_deg[0] + (pr->arm_back_deg[1] - pr->arm_back_deg[0]) * u[3]) * SL_RAD_PER_DEG;
    out->elbow_flexion =
        (pr->elbow_flexion_deg[0] + pr->elbow_flexion_deg[1] * ub_probit(u[4])) * SL_RAD_PER_DEG;
}

/* Point p at distance len from the point o along the direction of angle a
 * from the downward vertical (forward positive), moving with the body: the
 * velocity of o plus omega x r. */
static void ub_hang(double (*pts)[2], double (*vel)[2], int p, int o, double a, double len,
                    double omega) {
    double r[2] = {len * sin(a), -len * cos(a)};
    pts[p][0] = pts[o][0] + r[0];
    pts[p][1] = pts[o][1] + r[1];
    /* planar omega x r with omega about +z (counter-clockwise, X forward, Y up) */
    vel[p][0] = vel[o][0] - omega * r[1];
    vel[p][1] = vel[o][1] + omega * r[0];
}

void sl_ub_place(double (*pts)[2], double (*vel)[2], unsigned *present, const sl_model *m,
                 int contact_foot, const sl_ub_posture *po) {
    /* the runner's forward lean tilts the trunk toward +X: the shoulder at
     * the angle pi - lean from the downward vertical, the head beyond it */
    double up = SL_PI - po->trunk_lean;
    /* a forward (counter-clockwise seen with X forward, Y up) lean rotates
     * the trunk clockwise: the pitch rate is its angular velocity, positive
     * leaning further forward, i.e. omega_z = -rate */
    double w = -po->trunk_rate;
    ub_hang(pts, vel, SL_P_SHOULDER, SL_P_HIP, up, m->seg[SL_S_TRUNK].length, w);
    ub_hang(pts, vel, SL_P_HEAD, SL_P_SHOULDER, up, m->seg[SL_S_HEAD].length, w);
    /* the arm opposite the contact foot swings forward at touchdown */
    int fwd_right = contact_foot == SL_FOOT_LEFT;
    double arm_r = fwd_right ? po->arm_forward : po->arm_back;
    double arm_l = fwd_right ? po->arm_back : po->arm_forward;
    /* the upper arm's angle from the downward vertical: the trunk's line
     * from the shoulder down to the hip lies at -lean, the arm at its angle
     * to that line */
    double ar = arm_r - po->trunk_lean, al = arm_l - po->trunk_lean;
    ub_hang(pts, vel, SL_P_ELBOW_R, SL_P_SHOULDER, ar, m->seg[SL_S_ARM_R].length, w);
    ub_hang(pts, vel, SL_P_ELBOW_L, SL_P_SHOULDER, al, m->seg[SL_S_ARM_L].length, w);
    /* the forearm turned forward (toward +X, upward) by the elbow's flexion */
    ub_hang(pts, vel, SL_P_HAND_R, SL_P_ELBOW_R, ar + po->elbow_flexion,
            m->seg[SL_S_FOREARM_R].length, w);
    ub_hang(pts, vel, SL_P_HAND_L, SL_P_ELBOW_L, al + po->elbow_flexion,
            m->seg[SL_S_FOREARM_L].length, w);
    *present |= SL_UB_POINTS;
}

/* The model error (docs/model.md "Estimated upper body", the validation):
 * what the prior does not hold. With the upper body hidden, a lower-body
 * marker set also changes the trunk and arm lengths (the table's instead of
 * the runner's), and the real upper body is not one rigid body; since the
 * two-stage fit (legs first, stage_fit.c) the legs are the same with or
 * without the upper-body markers, so this is the upper-body estimate's own
 * error. The 90th percentile of the relative error of hat and 4seg on the
 * three real full-body trials (Run_3, subject02_running, JA1Gait35), as
 * scripts/validate_upper_body.py prints it (Tc 0.089, m_eff 0.060, mu_c
 * 0.030), rounded to two decimals; the held-out check (each file's range
 * from the other two files' errors) is in docs/model.md. */
const double sl_ub_model_error[3] = {SL_UB_MODEL_ERROR_TC, SL_UB_MODEL_ERROR_MEFF,
                                     SL_UB_MODEL_ERROR_MUC};

void sl_ub_widen(double out[3][2], const double prior[3][2], const sl_indicators *central) {
    const double c[3] = {central->Tc, central->m_eff, central->mu_c};
    for (int q = 0; q < 3; q++) {
        double e = sl_ub_model_error[q] * fabs(c[q]);
        double dlo = c[q] - prior[q][0], dhi = prior[q][1] - c[q];
        /* the central value outside the prior's percentiles (a skewed
         * spread): that side's prior part is zero */
        dlo = dlo > 0 ? dlo : 0;
        dhi = dhi > 0 ? dhi : 0;
        out[q][0] = fmin(prior[q][0], c[q] - sqrt(dlo * dlo + e * e));
        out[q][1] = fmax(prior[q][1], c[q] + sqrt(dhi * dhi + e * e));
    }
}

/* The p-quantile (0..1) of v[0..n-1] sorted, linear between order statistics. */
static double quantile_sorted(const double *v, int n, double p) {
    if (n <= 0)
        return NAN;
    double h = p * (n - 1);
    int i = (int)floor(h);
    if (i >= n - 1)
        return v[n - 1];
    return v[i] + (h - i) * (v[i + 1] - v[i]);
}

int sl_ub_estimate(sl_ub_result *out, const sl_model *m, const sl_variant *var, int foot,
                   const double (*points)[2], const double (*vels)[2], unsigned present,
                   const sl_contact *con, const sl_ub_prior *pr, int nsamples, sl_error *err) {
    memset(out, 0, sizeof *out);
    if (nsamples < 2 || nsamples > SL_UB_SAMPLES)
        return sl_error_set(err, SL_EINVAL, "samples", "upper-body samples must be 2 to %d",
                            SL_UB_SAMPLES);
    double pts[SL_NPOINT][2], vel[SL_NPOINT][2];
    double tc[SL_UB_SAMPLES], me[SL_UB_SAMPLES], mu[SL_UB_SAMPLES];
    int ok = 0;
    for (int k = -1; k < nsamples; k++) {
        memcpy(pts, points, sizeof pts);
        memcpy(vel, vels, sizeof vel);
        unsigned have = present;
        sl_ub_posture po;
        sl_ub_draw(&po, pr, k, nsamples, 0x5157A7EDull);
        sl_ub_place(pts, vel, &have, m, foot, &po);
        sl_indicators ind;
        sl_error e;
        int rc = sl_evaluate_points(&ind, m, var, foot, (const double(*)[2])pts,
                                    (const double(*)[2])vel, con, &e);
        if (k < 0) {
            if (rc != SL_OK)
                return sl_error_set(err, rc, e.field, "%s", e.message);
            out->central = ind;
            continue;
        }
        if (rc != SL_OK || !isfinite(ind.Tc) || !isfinite(ind.m_eff))
            continue;
        tc[ok] = ind.Tc;
        me[ok] = ind.m_eff;
        mu[ok] = ind.mu_c;
        ok++;
    }
    out->nsamples = ok;
    if (ok < nsamples / 2)
        return sl_error_set(err, SL_ESINGULAR, "upper_body",
                            "the estimated upper body gave indicators for only %d of %d "
                            "postures of the prior",
                            ok, nsamples);
    qsort(tc, (size_t)ok, sizeof tc[0], sl_pipe_cmp_double);
    qsort(me, (size_t)ok, sizeof me[0], sl_pipe_cmp_double);
    qsort(mu, (size_t)ok, sizeof mu[0], sl_pipe_cmp_double);
    const double *v[3] = {tc, me, mu};
    for (int q = 0; q < 3; q++) {
        out->range[q][0] = quantile_sorted(v[q], ok, 0.05);
        out->range[q][1] = quantile_sorted(v[q], ok, 0.95);
    }
    return SL_OK;
}

/* ---- the stage --------------------------------------------------------------- */

int sl_pipe_upper_body(sl_pipe_ctx *c, sl_pipe_ws *w, sl_error *err) {
    (void)err;
    static const int est[] = {SL_PV_HAT, SL_PV_4SEG};
    const unsigned lower = (1u << SL_P_HIP) | (1u << SL_P_KNEE_R) | (1u << SL_P_ANKLE_R) |
                           (1u << SL_P_FOOT_R) | (1u << SL_P_KNEE_L) | (1u << SL_P_ANKLE_L) |
                           (1u << SL_P_FOOT_L);
    for (int k = 0; k < c->ns; k++) {
        sl_strike *s = &c->strikes[k];
        const sl_pipe_strike_aux *a = &w->aux[k];
        if (!a->analyse || !a->state_ok || s->si_source == SL_SI_NONE ||
            (s->points_present & lower) != lower || (s->points_present & SL_UB_POINTS))
            continue; /* no state, or an upper body measured (even in part): nothing made up */
        sl_contact con;
        if (sl_sole_contact(&con, &c->m->sole[s->foot], s->strike_index, NULL) != SL_OK)
            continue;
        for (size_t i = 0; i < sizeof est / sizeof est[0]; i++) {
            int v = est[i];
            if (s->variant_ok[v])
                continue;
            sl_variant var;
            if (sl_variant_builtin(&var, c->m, sl_pipeline_variant_name(v), s->foot, NULL))
                continue;
            sl_ub_result r;
            sl_error e;
            if (sl_ub_estimate(&r, c->m, &var, s->foot, (const double(*)[2])s->points,
                               (const double(*)[2])s->velocities, s->points_present, &con,
                               &sl_ub_prior_running, SL_UB_SAMPLES, &e) != SL_OK) {
                snprintf(s->variant_reason[v], SL_REASON_LEN,
                         "the upper body is not measured, and its estimate failed: %.100s",
                         e.message);
                continue;
            }
            s->ind[v] = r.central;
            s->variant_ok[v] = 1;
            s->variant_reason[v][0] = '\0';
            s->upper_body_estimated[v] = 1;
            memcpy(s->ind_range_prior[v], r.range, sizeof r.range);
            sl_ub_widen(s->ind_range[v], (const double(*)[2])r.range, &r.central);
        }
    }
    return SL_OK;
}

void sl_pipe_upper_body_summary(sl_analysis *out) {
    char est[48] = "";
    for (int v = 0; v < SL_NVARIANT; v++) {
        out->upper_body_estimated[v] = 0;
        for (int k = 0; k < out->nstrikes; k++)
            if (out->strikes[k].upper_body_estimated[v])
                out->upper_body_estimated[v] = 1;
        if (!out->upper_body_estimated[v])
            continue;
        /* the variant is given, with its upper body estimated (not skipped) */
        out->variant_available[v] = 1;
        out->variant_estimated[v] = 1;
        snprintf(out->variant_skipped[v], SL_REASON_LEN,
                 "upper body estimated from a running posture prior (no shoulder, head or "
                 "arm markers)");
        size_t l = strlen(est);
        snprintf(est + l, sizeof est - l, "%s%s", l ? ", " : "", sl_pipeline_variant_name(v));
    }
    /* the model stage's warning said these variants were not computed from
     * the markers: say what is given instead, so no reader takes it as measured */
    if (est[0]) {
        char msg[200];
        snprintf(msg, sizeof msg,
                 "%s given with the upper body estimated from a running posture prior, not "
                 "measured (upper_body: estimated, with a 5-95 %% range)",
                 est);
        sl_pipe_append(out->warnings, sizeof out->warnings, msg);
    }
}

int sl_pipeline_upper_body_central(double (*points)[2], double (*vels)[2], unsigned *present,
                                   const sl_model *m, int contact_foot) {
    if ((*present & SL_UB_POINTS) || !(*present & (1u << SL_P_HIP)) ||
        (contact_foot != SL_FOOT_LEFT && contact_foot != SL_FOOT_RIGHT))
        return 0;
    sl_ub_posture po;
    sl_ub_draw(&po, &sl_ub_prior_running, -1, SL_UB_SAMPLES, 0);
    sl_ub_place(points, vels, present, m, contact_foot, &po);
    return 1;
}
