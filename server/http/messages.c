/* messages.c: the one table of what the server tells a person about a
 * trial's analysis. The core writes its notes for the command line and the
 * logs (they name options and thresholds: analyse_walking, --walking, the
 * COP's standard error); this table recognises each by a fragment of its
 * text and gives it a code, a plain sentence and, where something can be
 * done about it, a fix: a code the web maps to the control that applies it
 * (docs/server.md, "Messages"). The core's text stays in the processing
 * record (quality.warnings) as the detail. */
#include <stdio.h>
#include <string.h>

#include "http.h"
#include "input_limits.h" /* SL_LIM_STATIC_FRAMES */

typedef struct {
    const char *code;  /* stable, for the web and the tests */
    const char *match; /* a fragment of the core's text */
    const char *text;  /* the sentence a person reads */
    const char *fix;   /* the control that applies the fix, or NULL */
} msg_row;

/* Fixes: analyse_walking, vertical_axis, force_threshold_n, force_cutoff_hz,
 * kin_cutoff_hz (the trial's analysis settings), belt_speed (the trial's
 * metadata), kind_static (make this trial the subject's static trial),
 * static_trial (upload a static trial for the subject), marker_map (the
 * marker-map editor), subject (the subject's height and mass), accept (the
 * strike table's Accept buttons). */
static const msg_row rows[] = {
    {"walking", "walking trial (",
     "This trial looks like walking, not running (long ground contacts, both feet down at "
     "once), so its strikes get no running figures. If the person was running, set 'analyse "
     "as running' in the trial's settings.",
     "analyse_walking"},
    {"cop_uncertain_static", "too uncertain for an SI",
     "On some strikes the force plate cannot say precisely where the foot touched down, so "
     "their strike index comes from the angle of the foot at touchdown instead, compared with "
     "the foot standing flat.",
     NULL},
    {"fit_poor_upper", "the kinematic fit of the upper body leaves",
     "The trunk, head and arm markers do not fit the body model well. The strike index and "
     "the 2- and 3-segment figures do not depend on them; the 4-segment, HAT and full-body "
     "figures are rough until the marker map is checked.",
     "marker_map"},
    {"fit_poor", "the kinematic fit leaves",
     "The markers do not fit the body model well: the distances between them disagree with "
     "the subject's height and segment lengths. Check the marker map and the subject's height "
     "and mass; until then the strike index and the figures are rough.",
     "marker_map"},
    {"no_strike", "no foot strike found",
     "No foot strike was found. If the feet do touch the ground in this recording, the "
     "contact threshold may be too high or the vertical axis wrong: both are in the trial's "
     "settings.",
     "force_threshold_n"},
    {"segments_missing", "the markers give no",
     "Some body models could not be computed: the markers do not cover every body segment "
     "they need, and the missing segments are left out rather than guessed.",
     "marker_map"},
    {"no_kinematics", "no kinematics:",
     "This recording has forces but no marker data, so only the force figures are given: no "
     "posture before impact and no energy figures.",
     NULL},
    {"not_running", "not clearly running",
     "This recording does not look clearly like running (long ground contacts, low forces), "
     "so its strikes are left out of the statistics. If the person was running, set 'analyse "
     "as running' in the trial's settings.",
     "analyse_walking"},
    {"implausible", "implausible (",
     "Some strikes do not look like running strikes (see the reason beside each): they are "
     "left out of the statistics unless you accept them in the strike table.",
     "accept"},
    {"velocity_unresolved", "the pre-impact velocity is not resolved",
     "The markers were recorded too slowly to measure how fast the foot moves just before "
     "impact, so the energy, friction and impulse figures are marked as unreliable.",
     NULL},
    {"vertical_guessed", "the hip lies above the ankles",
     "The file's own idea of which way is up disagrees with the markers (the hip must be above "
     "the ankles), so the markers' direction was used. If that is wrong, choose the vertical "
     "axis in the trial's settings.",
     "vertical_axis"},
    {"vertical_guessed", "vertical axis:",
     "Which way is up was decided from the data, not from what the file says. If that is "
     "wrong, choose the vertical axis in the trial's settings.",
     "vertical_axis"},
    {"belt_mismatch", "check the belt speed",
     "The foot on the ground moves at another speed than the belt speed entered for this "
     "treadmill trial: check the belt speed.",
     "belt_speed"},
    {"light_contacts", "not taken as stance",
     "Some short, light loads on a plate (a foot brushing it, noise) were not counted as "
     "ground contacts.",
     "force_threshold_n"},
    {"short_spikes", "too short to be a stance",
     "Some force spikes were too short to be a ground contact and were ignored.", NULL},
    {"plate_offset", "no unloaded level found",
     "A force plate is loaded for most of the recording (or carries an offset), so its zero "
     "level could not be checked: its force is used as recorded.",
     NULL},
    {"force_nan", "non-finite force samples",
     "Some force samples in the file are not numbers; they were read as zero.", NULL},
    {"too_many_strikes", "only the first",
     "This recording holds more strikes than one analysis takes: only the first ones are "
     "analysed. Split the recording into shorter trials.",
     NULL},
    {"forces_unfiltered", "Nyquist frequency",
     "The forces were sampled too slowly for the usual filter, so they are used unfiltered. A "
     "lower force filter cut-off can be set in the trial's settings.",
     "force_cutoff_hz"},
    {"body_mass_unknown", "body mass unknown",
     "The subject's body mass is not known, so a typical adult's mass is used for the figures "
     "in body weights and energy. Enter the subject's mass.",
     "subject"},
    {"belt_estimated", "treadmill with no belt speed given",
     "No belt speed was entered for this treadmill trial: it was estimated from the speed of "
     "the foot on the ground. Enter the belt speed if you know it.",
     "belt_speed"},
    {"segments_spread", "segment lengths measured with a wide spread",
     "Some distances between markers on the same body segment change a lot during the "
     "recording (markers moving on the skin, or labels swapped): check the marker map.",
     "marker_map"},
    {"static_unreadable", "could not be read (",
     "The subject's static trial could not be read, so this trial was analysed without it. "
     "Upload the static trial again.",
     "static_trial"},
};

static void add(cJSON *arr, const char *code, const char *text, const char *fix) {
    for (cJSON *x = arr->child; x; x = x->next) /* one message per code */
        if (!strcmp(cJSON_GetStringValue(cJSON_GetObjectItem(x, "code")), code))
            return;
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "code", code);
    cJSON_AddStringToObject(o, "text", text);
    if (fix)
        cJSON_AddStringToObject(o, "fix", fix);
    else
        cJSON_AddNullToObject(o, "fix");
    cJSON_AddItemToArray(arr, o);
}

cJSON *sl_http_messages(const char *warnings, const sl_http_msg_facts *f) {
    cJSON *arr = cJSON_CreateArray();
    if (!arr)
        return NULL;
    if (f && !f->is_static && f->nframes > 0 && f->nframes <= SL_LIM_STATIC_FRAMES) {
        char t[320];
        snprintf(t, sizeof t,
                 "This file holds only %zu frame%s: it looks like a static (standing) trial, not "
                 "a running one. Make it the subject's static trial and the subject's running "
                 "trials are analysed with it.",
                 f->nframes, f->nframes == 1 ? "" : "s");
        add(arr, "looks_static", t, "kind_static");
    }
    if (!warnings || !warnings[0])
        return arr;
    for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++) {
        if (!strstr(warnings, rows[i].match))
            continue;
        if (!strcmp(rows[i].code, "cop_uncertain_static") && f && !f->has_static) {
            add(arr, "cop_uncertain",
                "On some strikes the force plate cannot say precisely where the foot touched "
                "down. Their strike index comes from the angle of the foot at touchdown where "
                "the other strikes of this trial calibrate it; a static trial of the subject "
                "(standing still) would make that angle more exact.",
                "static_trial");
            continue;
        }
        add(arr, rows[i].code, rows[i].text, rows[i].fix);
    }
    return arr;
}
