/* stage_quality.c: the last stage. The strikes in onset order, the trial's gait
 * (gait.c: running, walking or unknown, and what a walking trial's strikes
 * become), the trial-level warnings a user acts on (a kinematic fit that
 * leaves more than SL_PIPE_FIT_WARN_MM, no strike at all), the options used,
 * and the strikes handed to the analysis (which owns them from here). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "events.h"
#include "pipeline_internal.h"

/* A trial whose kinematic fit leaves more than this RMS residual (mm) is
 * flagged: its points do not fit the model's lengths (docs/pipeline.md). */
#define SL_PIPE_FIT_WARN_MM 20.0

static int cmp_strike(const void *a, const void *b) {
    double x = ((const sl_strike *)a)->onset, y = ((const sl_strike *)b)->onset;
    return x < y ? -1 : x > y;
}

int sl_pipe_quality(sl_pipe_ctx *c, sl_pipe_ws *w, sl_analysis *out, sl_error *err) {
    qsort(c->strikes, (size_t)c->ns, sizeof *c->strikes, cmp_strike);
    int rc = sl_pipe_gait(out, c->strikes, c->ns, &c->o, err);
    if (!rc)
        rc = sl_pipe_gates(c, w, out, err);
    if (rc)
        return rc;
    /* the fit is in two stages (stage_fit.c): the legs decide SI and every
     * indicator, the upper body only 4seg, hat and full, so each is judged
     * on its own residual (the total where the split is not known) */
    double legs =
        isnan(out->rms_residual_legs_mm) ? out->rms_residual_total_mm : out->rms_residual_legs_mm;
    if (legs > SL_PIPE_FIT_WARN_MM) {
        char msg[220];
        snprintf(msg, sizeof msg,
                 "the kinematic fit leaves %.0f mm RMS on the legs (above %.0f mm): the mapped "
                 "points do not match the model's segment lengths (check the marker map and the "
                 "subject's anthropometrics); SI and indicators are rough",
                 legs, SL_PIPE_FIT_WARN_MM);
        sl_pipe_append(out->warnings, sizeof out->warnings, msg);
    }
    if (out->rms_residual_upper_mm > SL_PIPE_FIT_WARN_MM) {
        char msg[240];
        snprintf(msg, sizeof msg,
                 "the kinematic fit of the upper body leaves %.0f mm RMS (above %.0f mm): the "
                 "trunk, head and arm points do not match the model's lengths (check the marker "
                 "map); the 4seg, hat and full indicators are rough, SI and 2seg / 3seg are not "
                 "affected",
                 out->rms_residual_upper_mm, SL_PIPE_FIT_WARN_MM);
        sl_pipe_append(out->warnings, sizeof out->warnings, msg);
    }
    if (c->si_unreliable) {
        char msg[360];
        snprintf(msg, sizeof msg,
                 "%d strike%s: the centre of pressure at onset is too uncertain for an SI "
                 "(its standard error above %.3f); %d take the SI of their foot strike angle, "
                 "calibrated on the trial's reliable plate strikes or referenced to the static "
                 "trial's standing feet%s",
                 c->si_unreliable, c->si_unreliable == 1 ? "" : "s", SL_SI_SD_MAX, c->si_from_fsa,
                 c->si_from_fsa < c->si_unreliable
                     ? ", the others keep the COP's SI with its wide range, flagged in their reason"
                     : "");
        sl_pipe_append(out->warnings, sizeof out->warnings, msg);
    }
    if (c->ns == 0)
        sl_pipe_append(out->warnings, sizeof out->warnings, "no foot strike found in the trial");
    out->options = c->o;
    if (c->ns > 0) {
        sl_strike *shrunk = realloc(c->strikes, (size_t)c->ns * sizeof *c->strikes);
        out->strikes = shrunk ? shrunk : c->strikes;
        out->nstrikes = c->ns;
        c->strikes = NULL;
        c->ns = 0;
    }
    return SL_OK;
}
