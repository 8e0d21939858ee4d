/* body_mass.c: the runner's body mass from the ground reaction force and a
 * treadmill's belt speed from the stance foot (issue 10, item 4). Both run
 * once per trial; docs/pipeline.md gives their accuracy on the synthetic
 * runner and the values they find on the shared real files. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "events.h"
#include "pipeline_internal.h"
#include "strikelab/runner.h"

/* MAD to SD of a normal distribution */
#define MAD_TO_SD 1.4826
/* a contact found on the summed force is an onset of one step */
#define MIN_STEPS_PER_STRIDE 2


int sl_pipe_grf_mass(sl_grf_mass *out, const sl_trial *t, int vaxis, double threshold_n,
                     double min_stance_s, double max_stance_s, double *work, sl_force_event *ev,
                     sl_error *err) {
    memset(out, 0, sizeof *out);
    out->mass = out->sd = out->t0 = out->t1 = out->baseline_n = NAN;
    if (!t->plates || t->nplates < 1 || t->nforce < 2 || !(t->force_rate > 0))
        return sl_error_set(err, SL_ENODATA, "plates", "no force plate data");
    if (vaxis < 0 || vaxis > 2 || !(threshold_n > 0) || !(max_stance_s > min_stance_s))
        return sl_error_set(err, SL_EINVAL, "options", "bad axis, threshold or stance limits");
    size_t n = t->nforce;
    double fr = t->force_rate;
    double *F = work;
    double *sorted = F + n;
    for (size_t k = 0; k < n; k++) {
        double s = 0;
        for (int p = 0; p < t->nplates; p++) {
            const double *f = t->plates[p].force;
            double v = f ? f[3 * k + (size_t)vaxis] : 0.0;
            s += isfinite(v) ? v : 0.0;
        }
        F[k] = s;
    }
    /* the unloaded level: median of the samples below the threshold */
    size_t nb = 0;
    for (size_t k = 0; k < n; k++)
        if (fabs(F[k]) < threshold_n)
            sorted[nb++] = F[k];
    double base = 0.0;
    if (nb > 0) {
        base = sl_pipe_quantile(sorted, nb, 0.5);
    }
    for (size_t k = 0; k < n; k++)
        F[k] -= base;
    out->baseline_n = base;
    /* the plate detector of events.c on the summed, corrected force: the
     * hysteresis and minimum duration reject spikes; no minimum load (the
     * body weight is what is being estimated) */
    sl_plate_event_params ep = {.threshold_n = threshold_n,
                                .release_n = SL_EV_RELEASE_FRACTION * threshold_n,
                                .min_len = (size_t)ceil(min_stance_s * fr),
                                .max_len = (size_t)floor(max_stance_s * fr),
                                .min_peak_n = 0.0,
                                .max_baseline_n = threshold_n};
    sl_plate_event_stats est;
    int ne = 0;
    if (sl_plate_events(ev, SL_GRF_MAX_STEPS, &ne, &est, F, n, &ep, F + 2 * n, err) != SL_OK) {
        return err ? err->code : SL_EINVAL;
    }
    /* the longest run of onsets at a regular step time */
    double steps[SL_GRF_MAX_STEPS];
    int best0 = -1, bestn = 0;
    if (ne >= MIN_STEPS_PER_STRIDE + 1) {
        for (int i = 0; i + 1 < ne; i++)
            steps[i] = (double)(ev[i + 1].on - ev[i].on);
        double med[SL_GRF_MAX_STEPS];
        memcpy(med, steps, (size_t)(ne - 1) * sizeof *med);
        qsort(med, (size_t)(ne - 1), sizeof *med, sl_pipe_cmp_double);
        double m = med[(ne - 1) / 2];
        int i = 0;
        while (i < ne - 1) {
            int j = i;
            while (j < ne - 1 && fabs(steps[j] - m) <= SL_GRF_STEP_TOL * m)
                j++;
            /* onsets i..j are regular */
            if (j - i > bestn)
                best0 = i, bestn = j - i;
            i = j + 1;
        }
    }
    int nstr = bestn / MIN_STEPS_PER_STRIDE;
    if (nstr < 1) {
        return sl_error_set(err, SL_ENODATA, "plates",
                            "the plates do not record one whole stride (two regular steps in a "
                            "row): %d contacts found",
                            ne);
    }
    /* per-stride means, then the whole span */
    double sum = 0, per[SL_GRF_MAX_STEPS / 2], s1 = 0, s2 = 0;
    size_t a0 = ev[best0].on, a1 = ev[best0 + nstr * MIN_STEPS_PER_STRIDE].on;
    for (int k = 0; k < nstr; k++) {
        size_t b0 = ev[best0 + k * MIN_STEPS_PER_STRIDE].on;
        size_t b1 = ev[best0 + (k + 1) * MIN_STEPS_PER_STRIDE].on;
        double ss = 0;
        for (size_t q = b0; q < b1; q++)
            ss += F[q];
        per[k] = ss / (double)(b1 - b0) / SL_GRAVITY;
        s1 += per[k];
        s2 += per[k] * per[k];
        sum += ss;
    }
    out->mass = sum / (double)(a1 - a0) / SL_GRAVITY;
    out->nstrides = nstr;
    out->t0 = (double)a0 / fr;
    out->t1 = (double)a1 / fr;
    if (nstr > 1) {
        double var = (s2 - s1 * s1 / nstr) / (nstr - 1);
        out->sd = var > 0 ? sqrt(var) : 0.0;
    }
    return SL_OK;
}

int sl_body_mass_from_grf(sl_grf_mass *out, const sl_trial *t, int vaxis, double threshold_n,
                          double min_stance_s, double max_stance_s, sl_error *err) {
    if (!t->plates || t->nplates < 1 || t->nforce < 2 || !(t->force_rate > 0))
        return sl_pipe_grf_mass(out, t, vaxis, threshold_n, min_stance_s, max_stance_s, NULL,
                                NULL, err); /* refused before any scratch is used */
    if (t->nforce > SIZE_MAX / (3 * sizeof(double)))
        return sl_error_set(err, SL_ERANGE, "plates", "too many force samples (%zu)", t->nforce);
    double *F = malloc(t->nforce * 3 * sizeof *F);
    sl_force_event *ev = malloc(SL_GRF_MAX_STEPS * sizeof *ev);
    int rc = !F || !ev ? sl_error_set(err, SL_ENOMEM, NULL, "out of memory for %zu force samples",
                                      t->nforce)
                       : sl_pipe_grf_mass(out, t, vaxis, threshold_n, min_stance_s, max_stance_s,
                                          F, ev, err);
    free(ev);
    free(F);
    return rc;
}

int sl_pipe_belt_estimate(sl_belt_estimate *out, const double *S, size_t nf, double rate,
                          double *work, sl_error *err) {
    memset(out, 0, sizeof *out);
    out->speed = out->sd = NAN;
    if (nf < 3 || !(rate > 0))
        return sl_error_set(err, SL_ENODATA, "points", "too few frames for a belt speed");
    double *v = work;
    double *tmp = v + nf * 2;
    size_t nv = 0;
    /* The forefoot (the model's foot point) of the stance foot lies flat on
     * the belt in mid-stance and moves with it; the ankle rolls over the foot
     * and does not, so it is the fallback for marker sets without a forefoot
     * point. Each point alone: frames where it is low (within SL_BELT_LOW_M
     * of its 5th percentile) and still vertically. */
    static const int order[2][2] = {{SL_P_FOOT_L, SL_P_FOOT_R}, {SL_P_ANKLE_L, SL_P_ANKLE_R}};
    for (int kind = 0; kind < 2 && nv < SL_BELT_MIN_FRAMES; kind++) {
        nv = 0;
        for (int foot = 0; foot < 2; foot++) {
            int pt = order[kind][foot];
            size_t m = 0;
            for (size_t f = 0; f < nf; f++) {
                double y = S[(f * SL_NPOINT + (size_t)pt) * 2 + 1];
                if (isfinite(y))
                    tmp[m++] = y;
            }
            if (m < SL_BELT_MIN_FRAMES)
                continue;
            double low = sl_pipe_quantile(tmp, m, 0.05);
            for (size_t f = 1; f + 1 < nf; f++) {
                const double *a = S + ((f - 1) * SL_NPOINT + (size_t)pt) * 2;
                const double *b = S + ((f + 1) * SL_NPOINT + (size_t)pt) * 2;
                const double *c = S + (f * SL_NPOINT + (size_t)pt) * 2;
                if (!isfinite(a[0] + a[1] + b[0] + b[1] + c[1]))
                    continue;
                double vy = (b[1] - a[1]) * rate / 2;
                if (c[1] <= low + SL_BELT_LOW_M && fabs(vy) <= SL_BELT_VY_MAX)
                    v[nv++] = (b[0] - a[0]) * rate / 2;
            }
        }
    }
    if (nv < SL_BELT_MIN_FRAMES) {
        return sl_error_set(err, SL_ENODATA, "points",
                            "no foot is tracked flat on the belt (forefoot, else ankle, low and "
                            "still) in %d frames or more",
                            SL_BELT_MIN_FRAMES);
    }
    double med = sl_pipe_quantile(v, nv, 0.5);
    for (size_t i = 0; i < nv; i++)
        tmp[i] = fabs(v[i] - med);
    out->speed = -med;
    out->sd = MAD_TO_SD * sl_pipe_quantile(tmp, nv, 0.5);
    out->nframes = (long)nv;
    return SL_OK;
}

int sl_belt_speed_estimate(sl_belt_estimate *out, const double *S, size_t nf, double rate,
                           sl_error *err) {
    if (nf < 3 || !(rate > 0))
        return sl_pipe_belt_estimate(out, S, nf, rate, NULL, err);
    if (nf > SIZE_MAX / (4 * sizeof(double)))
        return sl_error_set(err, SL_ERANGE, "points", "too many frames (%zu)", nf);
    double *v = malloc(nf * 4 * sizeof *v);
    int rc = v ? sl_pipe_belt_estimate(out, S, nf, rate, v, err)
               : sl_error_set(err, SL_ENOMEM, NULL, "out of memory for %zu frames", nf);
    free(v);
    return rc;
}
