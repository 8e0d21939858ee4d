/* stage_model.c: the model stage. The runner's body mass and the belt speed,
 * each with its source, the segment lengths of the static trial, and the
 * model the analysis uses (the caller's, scaled, or the runner's own; the
 * rules are in runner_stage.c and docs/pipeline.md). Then which variants the
 * trial's points allow, for either foot, and which of them rest on an
 * estimated point. From here on c->m is the model used. */
#include <stdio.h>

#include "pipeline_internal.h"

/* Which variants the points present allow (either foot), and why not. */
static void variant_availability(const sl_pipe_ctx *c, sl_analysis *out) {
    const sl_model *m = c->m;
    for (int v = 0; v < SL_NVARIANT; v++) {
        unsigned miss_any = 0;
        int avail = 0;
        for (int f = 0; f < 2; f++) {
            sl_variant var;
            sl_variant_builtin(&var, m, sl_pipeline_variant_name(v), f, NULL);
            unsigned need = sl_pipe_variant_points(m, &var);
            if ((need & c->present) == need)
                avail = 1;
            else
                miss_any |= need & ~c->present;
        }
        out->variant_available[v] = avail;
        out->variant_estimated[v] = 0;
        for (int f = 0; f < 2; f++) { /* jc: flagged if it uses an estimated point */
            sl_variant var;
            sl_variant_builtin(&var, m, sl_pipeline_variant_name(v), f, NULL);
            if (sl_pipe_variant_points(m, &var) & c->present & out->estimated_points)
                out->variant_estimated[v] = 1;
        }
        if (!avail) {
            char b[120];
            sl_pipe_list_points(b, sizeof b, m, miss_any);
            snprintf(out->variant_skipped[v], SL_REASON_LEN, "points not in the data: %s", b);
        }
    }
}

int sl_pipe_model(sl_pipe_ctx *c, sl_pipe_ws *w, sl_analysis *out, sl_error *err) {
    double mass;
    /* the estimators run one after the other on the arena's model region */
    int rc = sl_pipe_body_mass(out, &mass, c->t, c->given, &c->o, c->vaxis, w->model, w->grf_ev,
                               err);
    if (!rc)
        rc = sl_pipe_belt_speed(out, &c->belt, c->t, &c->o, c->stationary, w->S, c->nf, c->rate,
                                w->model, err);
    if (rc)
        return rc;
    if (c->has_kin && c->st && c->static_used) { /* a static trial of this runner's set */
        rc = sl_pipe_static_lengths(&c->o, &c->o.map, c->st, c->given, c->vaxis, c->paxis,
                                    out->jc_warnings, sizeof out->jc_warnings, w->model, err);
        if (rc)
            return rc;
    }
    rc = sl_pipe_runner_model(out, &c->rm, c->given, mass, c->t, &c->o, w->P3, c->nf, c->vaxis,
                              c->paxis, w->model, err);
    if (rc)
        return rc;
    c->m = &c->rm;
    variant_availability(c, out);
    return SL_OK;
}
