/* runner_stage.c: the pipeline stage that decides the runner's model, body
 * mass and belt speed for one trial, each with its source (issue 10, items
 * 3 and 4), from the caller's model and options, the file's metadata, the
 * force plates and the mapped joint-centre trajectories. The rules and why:
 * docs/pipeline.md, "The runner's own model, body mass and belt speed". */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pipeline_internal.h"
#include "strikelab/runner.h"

/* A body mass outside this range is not a runner's: a GRF estimate there
 * means the plates did not see the whole body weight. */
#define SL_BM_MIN_KG 30.0
#define SL_BM_MAX_KG 200.0
/* The table's segment masses are rescaled only when the runner's mass
 * differs from their sum by more than this fraction (the GRF estimate's
 * accuracy on the synthetic runner is well inside it). */
#define SL_BM_SCALE_TOL 0.02
/* A subject's or file's mass that differs from the GRF estimate by more
 * than this fraction is worth a warning. */
#define SL_BM_DISAGREE 0.10
/* In SL_RM_AUTO the caller's table is kept when every robustly measured
 * length is within this of the table's (m): the table then describes the
 * runner to within joint-centre precision, and stays the paper's reference. */
#define SL_RM_TABLE_TOL_M 0.01
/* Table 4's reference height (m), for sl_model_scale when only the mass is known. */
/* rad -> deg */

static void note(char *buf, size_t n, const char *msg) {
    size_t l = strlen(buf);
    if (l + 3 < n)
        snprintf(buf + l, n - l, "%s%s", l ? "; " : "", msg);
}

static double seg_mass_sum(const sl_model *m) {
    double s = 0;
    for (int k = 0; k < m->nseg; k++)
        s += m->seg[k].mass;
    return s;
}

int sl_pipe_body_mass(sl_analysis *out, double *mass, const sl_trial *t, const sl_model *given,
                      const sl_pipeline_options *o, int vaxis, double *work, sl_force_event *ev,
                      sl_error *err) {
    sl_grf_mass g;
    sl_error e;
    out->body_mass_grf = out->body_mass_grf_sd = NAN;
    out->body_mass_strides = 0;
    int rc = t->nplates > 0 && t->nforce > 0
                 ? sl_pipe_grf_mass(&g, t, vaxis, o->force_threshold_n, o->min_stance_s,
                                    o->max_stance_s, work, ev, &e)
                 : SL_ENODATA;
    if (rc == SL_ENOMEM) /* an error, never a default mass */
        return sl_error_set(err, rc, "body_mass", "%s (the body mass from the force plates)",
                            e.message);
    if (rc == SL_OK && g.mass >= SL_BM_MIN_KG && g.mass <= SL_BM_MAX_KG) {
        out->body_mass_grf = g.mass;
        out->body_mass_grf_sd = g.sd;
        out->body_mass_strides = g.nstrides;
    }
    const char *src;
    if (o->body_mass_given) {
        *mass = given->body_mass;
        src = "subject";
    } else if (isfinite(t->body_mass) && t->body_mass > 0) {
        *mass = t->body_mass;
        src = "file";
    } else if (isfinite(out->body_mass_grf)) {
        *mass = out->body_mass_grf;
        src = "grf";
    } else {
        *mass = given->body_mass;
        src = "default";
        char w[200];
        snprintf(w, sizeof w,
                 "body mass unknown (no subject mass, none in the file, no whole stride on the "
                 "plates): the table's %.1f kg is used; give the subject's mass",
                 given->body_mass);
        note(out->warnings, sizeof out->warnings, w);
    }
    snprintf(out->body_mass_source, sizeof out->body_mass_source, "%s", src);
    if (strcmp(src, "grf") && isfinite(out->body_mass_grf) &&
        fabs(out->body_mass_grf - *mass) > SL_BM_DISAGREE * *mass) {
        char w[200];
        snprintf(w, sizeof w,
                 "the body mass used (%.1f kg, %s) and the force plates' (%.1f kg over %d "
                 "strides) differ by more than %.0f%%",
                 *mass, src, out->body_mass_grf, out->body_mass_strides, 100 * SL_BM_DISAGREE);
        note(out->warnings, sizeof out->warnings, w);
    }
    return SL_OK;
}

int sl_pipe_belt_speed(sl_analysis *out, double *belt, const sl_trial *t,
                       const sl_pipeline_options *o, int stationary, const double *S, size_t nf,
                       double rate, double *work, sl_error *err) {
    const char *src = "none";
    *belt = 0.0;
    out->belt_speed_estimated = NAN;
    if (isfinite(o->belt_speed)) {
        *belt = o->belt_speed;
        src = o->belt_speed != 0.0 ? "option" : "none";
    } else if (isfinite(t->belt_speed)) {
        *belt = t->belt_speed;
        src = t->belt_speed != 0.0 ? "file" : "none";
    } else if (stationary && S) {
        sl_belt_estimate b;
        sl_error e;
        sl_error_clear(&e);
        int rc = sl_pipe_belt_estimate(&b, S, nf, rate, work, &e);
        if (rc == SL_ENOMEM) /* an error, never "no belt speed" */
            return sl_error_set(err, rc, "belt_speed", "%s (the belt speed estimate)", e.message);
        if (rc == SL_OK && !(b.speed >= SL_BELT_MIN_SPEED))
            rc = sl_error_set(&e, SL_ENODATA, "points",
                              "the stance foot moves at %.2f m/s against the lab, below %.1f m/s: "
                              "no moving belt (standing, or not a treadmill)",
                              b.speed, SL_BELT_MIN_SPEED);
        if (rc == SL_OK) {
            *belt = b.speed;
            out->belt_speed_estimated = b.speed;
            src = "estimated";
            char w[160];
            snprintf(w, sizeof w,
                     "treadmill with no belt speed given: %.2f m/s estimated from the stance "
                     "foot (%ld frames)",
                     b.speed, b.nframes);
            note(out->warnings, sizeof out->warnings, w);
        } else {
            char w[300];
            snprintf(w, sizeof w,
                     "the hip travels less than 0.5 m/s: a treadmill? its belt speed could not "
                     "be estimated (%.150s): velocities are in the lab frame (give the belt "
                     "speed)",
                     e.message);
            note(out->warnings, sizeof out->warnings, w);
        }
    }
    snprintf(out->belt_speed_source, sizeof out->belt_speed_source, "%s", src);
    out->belt_speed = *belt;
    out->treadmill = *belt != 0.0;
    return SL_OK;
}

int sl_pipe_runner_model(sl_analysis *out, sl_model *rm, const sl_model *given, double mass,
                         const sl_trial *t, const sl_pipeline_options *o, const double *P3,
                         size_t nf, int vaxis, int paxis, double *work, sl_error *err) {
    *rm = *given;
    static const char *const origin_name[] = {"table4", "table4-scaled", "entered"};
    int origin = o->model_origin >= 0 && o->model_origin <= SL_MO_ENTERED ? o->model_origin : 0;
    sl_seg_lengths L;
    for (int s = 0; s < SL_NSEG; s++)
        out->measured_length[s] = out->measured_length_3d[s] = out->measured_spread[s] = NAN;
    out->lengths_robust = 0;
    if (P3 && nf > 0) {
        int rc = sl_pipe_segment_lengths(&L, P3, nf, vaxis, paxis, work, err);
        if (rc)
            return rc;
        memcpy(out->measured_length, L.length, sizeof L.length);
        memcpy(out->measured_length_3d, L.length_3d, sizeof L.length_3d);
        memcpy(out->measured_spread, L.spread, sizeof L.spread);
        out->lengths_robust = L.robust;
    }
    out->lengths_source[0] = 0;
    int have_lengths = P3 && nf > 0;
    if (have_lengths)
        snprintf(out->lengths_source, sizeof out->lengths_source, "running");
    if (o->static_robust) {
        /* a static trial's lengths (its own call of sl_runner_segment_lengths)
         * win where given: a standing runner's joint centres are the best
         * measured, as in OpenSim's scaling */
        if (!have_lengths)
            memset(&L, 0, sizeof L);
        for (int s = 0; s < SL_NSEG; s++)
            if (o->static_robust & (1u << s)) {
                if (!(o->static_length[s] > 0) || !isfinite(o->static_length[s]))
                    return sl_error_set(err, SL_EINVAL, "static_length",
                                        "static length of segment %s is %g m: must be positive",
                                        given->seg_name[s], o->static_length[s]);
                L.length[s] = o->static_length[s];
                L.robust |= 1u << s;
            } else if (!have_lengths) {
                L.length[s] = NAN;
            }
        have_lengths = 1;
        snprintf(out->lengths_source, sizeof out->lengths_source, "static");
    }
    unsigned use = 0;
    if (have_lengths && o->runner_model != SL_RM_GIVEN) {
        if (o->runner_model == SL_RM_MEASURED) {
            for (int s = 0; s < SL_NSEG; s++)
                if (isfinite(L.length[s]) && L.length[s] > 0)
                    use |= 1u << s;
        } else {
            int misfit = -1;
            for (int s = 0; s < SL_NSEG && misfit < 0; s++)
                if ((L.robust & (1u << s)) &&
                    fabs(L.length[s] - given->seg[s].length) > SL_RM_TABLE_TOL_M)
                    misfit = s;
            if (misfit >= 0 && origin != SL_MO_ENTERED) {
                /* the runner's own model: every measured segment takes its
                 * median length, a wide one too (an arm swinging out of the
                 * sagittal plane has a varying projection; its median still
                 * fits far better than a table's length, measured on the real
                 * files in docs/pipeline.md), flagged in the output */
                char wide[160] = "";
                for (int s = 0; s < SL_NSEG; s++)
                    if (isfinite(L.length[s]) && L.length[s] > 0) {
                        use |= 1u << s;
                        if (!(L.robust & (1u << s))) {
                            size_t k = strlen(wide);
                            snprintf(wide + k, sizeof wide - k, "%s%s", k ? ", " : "",
                                     given->seg_name[s]);
                        }
                    }
                if (wide[0]) {
                    char w[240];
                    snprintf(w, sizeof w,
                             "segment lengths measured with a wide spread (over %.0f%%): %s",
                             100.0 * SL_RM_MAX_SPREAD, wide);
                    note(out->warnings, sizeof out->warnings, w);
                }
            } else if (misfit >= 0) {
                char w[240];
                snprintf(w, sizeof w,
                         "the subject's entered table is kept although the joint centres measure "
                         "%s at %.3f m (table %.3f m); --model measured (options.runner_model) "
                         "uses the runner's own lengths",
                         given->seg_name[misfit], L.length[misfit], given->seg[misfit].length);
                note(out->warnings, sizeof out->warnings, w);
            }
        }
    }
    if (use) {
        double len[SL_NSEG];
        for (int s = 0; s < SL_NSEG; s++)
            len[s] = (use & (1u << s)) ? L.length[s] : given->seg[s].length;
        int rc = sl_model_de_leva(rm, len, mass, o->sex, err);
        if (rc)
            return rc;
        unsigned all = (1u << SL_NSEG) - 1;
        snprintf(out->model_source, sizeof out->model_source, "%s",
                 (use & all) == all ? "de-leva-measured" : "de-leva-partial");
    } else {
        snprintf(out->model_source, sizeof out->model_source, "%s", origin_name[origin]);
        double sum = seg_mass_sum(given);
        if (origin == SL_MO_TABLE4 && o->runner_model != SL_RM_GIVEN &&
            fabs(mass - sum) > SL_BM_SCALE_TOL * sum) {
            /* Table 4 to the runner's mass (and height when the file gives it) */
            double h = isfinite(t->height) ? t->height : SL_TABLE4_HEIGHT_M;
            int rc = sl_model_scale(rm, mass, h, err);
            if (rc)
                return rc;
            snprintf(out->model_source, sizeof out->model_source, "table4-scaled");
        }
        rm->body_mass = mass;
    }
    for (int s = 0; s < SL_NSEG; s++)
        out->segment_length[s] = rm->seg[s].length;
    out->body_mass = rm->body_mass;
    out->model = *rm;
    return SL_OK;
}

int sl_pipe_static_lengths(sl_pipeline_options *o, const sl_marker_map *map, const sl_trial *st,
                           const sl_model *m, int vaxis, int paxis, char *notes, size_t nnotes,
                           double *work, double standing_elev[2], sl_error *err) {
    standing_elev[0] = standing_elev[1] = NAN;
    if (!st || st->npoints == 0 || st->nframes == 0)
        return SL_OK; /* no static trial */
    double *P = work;
    int status[SL_NPOINT];
    char missing[256] = "", jcnotes[512] = "";
    sl_jc_report rep;
    /* the static trial holds the landmarks themselves: the map's static
     * rules rebuild them from the static trial, i.e. they stay in place */
    int rc = sl_pipe_jc_apply(P, map, st, st, vaxis, m, status, missing, sizeof missing, &rep,
                              jcnotes, sizeof jcnotes, NULL, 0);
    if (rc != SL_OK)
        return err && err->code ? err->code : rc;
    /* the standing feet: ankle -> foot above the horizontal, the horizontal
     * part taken as forward (the foot point lies in front of the ankle) */
    double *ang = P + st->nframes * SL_NPOINT * 3;
    for (int foot = 0; foot < 2; foot++) {
        int pa = foot == SL_FOOT_RIGHT ? SL_P_ANKLE_R : SL_P_ANKLE_L;
        int pf = foot == SL_FOOT_RIGHT ? SL_P_FOOT_R : SL_P_FOOT_L;
        size_t n = 0;
        for (size_t f = 0; f < st->nframes; f++) {
            const double *a = P + (f * SL_NPOINT + (size_t)pa) * 3;
            const double *b = P + (f * SL_NPOINT + (size_t)pf) * 3;
            double d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, h = 0;
            if (!isfinite(d[0]) || !isfinite(d[1]) || !isfinite(d[2]))
                continue;
            for (int k = 0; k < 3; k++)
                h += k == vaxis ? 0 : d[k] * d[k];
            ang[n++] = atan2(d[vaxis], sqrt(h)) * SL_DEG_PER_RAD;
        }
        /* a static trial exported as one averaged frame (the RIC files) is
         * a standing pose too: one frame gives the standing angle */
        if (n >= 1)
            standing_elev[foot] = sl_pipe_quantile(ang, n, 0.5);
    }
    if (o->static_robust)
        return SL_OK; /* lengths given by the caller */
    sl_seg_lengths L;
    rc = sl_pipe_segment_lengths(&L, P, st->nframes, vaxis, paxis, P + st->nframes * SL_NPOINT * 3,
                                 err);
    if (rc != SL_OK)
        return err && err->code ? err->code : rc;
    int nused = 0;
    for (int s = 0; s < SL_NSEG; s++)
        if (L.robust & (1u << s)) {
            o->static_length[s] = L.length[s];
            o->static_robust |= 1u << s;
            nused++;
        }
    char w[200];
    snprintf(w, sizeof w, "%d of %d segment lengths from the static trial %s", nused, SL_NSEG,
             st->source[0] ? st->source : "");
    note(notes, nnotes, w);
    return SL_OK;
}
