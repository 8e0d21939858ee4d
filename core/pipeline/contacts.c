/* contacts.c: contacts given by the user instead of detected events
 * (sl_pipeline_options.contacts): checked against the trial, and turned
 * into the force events of each plate and the kinematic events of each
 * foot that the pipeline analyses as if it had found them. */
#include <math.h>
#include <stddef.h>

#include "contacts.h"

int sl_pipe_contacts_check(const sl_pipeline_options *o, int nplates, double duration,
                           sl_error *err) {
    if (!o->contacts)
        return SL_OK;
    if (o->ncontacts < 1 || o->ncontacts > SL_PIPE_MAX_CONTACTS)
        return sl_error_set(err, SL_EINVAL, "contacts", "give 1 to %d contacts, not %d",
                            SL_PIPE_MAX_CONTACTS, o->ncontacts);
    for (int i = 0; i < o->ncontacts; i++) {
        const sl_user_contact *c = &o->contacts[i];
        if (!isfinite(c->onset) || c->onset < 0 || c->onset > duration)
            return sl_error_set(err, SL_EINVAL, "onset",
                                "contact %d: onset %g s is outside the recording (0..%g s)", i + 1,
                                c->onset, duration);
        if (!isnan(c->toe_off) && !(c->toe_off > c->onset && c->toe_off <= duration + 1e-9))
            return sl_error_set(err, SL_EINVAL, "toe_off",
                                "contact %d: toe-off %g s must follow the onset (%g s) within the "
                                "recording",
                                i + 1, c->toe_off, c->onset);
        if (c->plate < -1 || c->plate >= nplates)
            return sl_error_set(err, SL_EINVAL, "plate",
                                "contact %d: plate %d does not exist (the trial has %d)", i + 1,
                                c->plate, nplates);
        if (c->foot < -1 || c->foot > 1 || (c->plate < 0 && c->foot < 0))
            return sl_error_set(err, SL_EINVAL, "foot",
                                "contact %d: give the foot (left or right) of a contact not on "
                                "a plate",
                                i + 1);
    }
    return SL_OK;
}

int sl_pipe_contact_force_events(const sl_pipeline_options *o, int plate, double rate, size_t n,
                                 sl_force_event *ev, int *foot, int max) {
    int k = 0;
    for (int i = 0; o->contacts && i < o->ncontacts && k < max; i++) {
        const sl_user_contact *c = &o->contacts[i];
        if (c->plate != plate || n == 0)
            continue;
        double on = floor(c->onset * rate + 0.5);
        ev[k].on = on < 0 ? 0 : on > (double)(n - 1) ? n - 1 : (size_t)on;
        ev[k].off = n;
        ev[k].complete = 0;
        if (isfinite(c->toe_off)) {
            double off = floor(c->toe_off * rate + 0.5);
            if (off > (double)ev[k].on + 1 && off < (double)n) {
                ev[k].off = (size_t)off;
                ev[k].complete = 1;
            }
        }
        foot[k] = c->foot;
        k++;
    }
    return k;
}

int sl_pipe_contact_kin_events(const sl_pipeline_options *o, int foot, double *on, double *off,
                               int max) {
    int k = 0;
    for (int i = 0; o->contacts && i < o->ncontacts && k < max; i++) {
        const sl_user_contact *c = &o->contacts[i];
        if (c->plate >= 0 || c->foot != foot)
            continue;
        on[k] = c->onset;
        off[k] = c->toe_off;
        k++;
    }
    return k;
}
