/* trial.c: life cycle of the in-memory trial that readers fill. */
#include "strikelab/trial.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void sl_trial_init(sl_trial *t) {
    memset(t, 0, sizeof *t);
    t->first_frame = 1;
    t->vertical_axis = 2;
    t->belt_speed = NAN;
    t->body_mass = NAN;
    t->height = NAN;
}

void sl_trial_free(sl_trial *t) {
    if (!t)
        return;
    free(t->labels);
    free(t->xyz);
    free(t->analog_labels);
    free(t->analog);
    for (int p = 0; p < t->nplates && t->plates; p++) {
        free(t->plates[p].force);
        free(t->plates[p].moment);
        free(t->plates[p].cop);
        free(t->plates[p].free_moment);
    }
    free(t->plates);
    sl_trial_init(t);
}

int sl_trial_point_index(const sl_trial *t, const char *label) {
    for (int i = 0; i < t->npoints; i++)
        if (strcmp(t->labels[i], label) == 0)
            return i;
    return -1;
}

void sl_trial_warn(sl_trial *t, const char *fmt, ...) {
    size_t l = strnlen(t->warnings, sizeof t->warnings);
    if (l + 3 >= sizeof t->warnings)
        return;
    if (l) {
        memcpy(t->warnings + l, "; ", 3);
        l += 2;
    }
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(t->warnings + l, sizeof t->warnings - l, fmt, ap);
    va_end(ap);
}
