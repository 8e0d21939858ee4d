/* contacts.h: user-given contacts (sl_pipeline_options.contacts) as the
 * pipeline's events (contacts.c). Not public API. */
#ifndef SL_PIPELINE_CONTACTS_H
#define SL_PIPELINE_CONTACTS_H

#include "pipeline_internal.h"

#define SL_PIPE_MAX_CONTACTS 512

/* SL_EINVAL naming the field if a contact is outside the recording (0..
 * duration s), on a plate the trial lacks, or off plates without a foot. */
int sl_pipe_contacts_check(const sl_pipeline_options *o, int nplates, double duration,
                           sl_error *err);
/* The contacts on plate (0-based) as force events at rate Hz in a signal of
 * n samples; foot[k] the user's foot (-1: from the COP). Returns how many. */
int sl_pipe_contact_force_events(const sl_pipeline_options *o, int plate, double rate, size_t n,
                                 sl_force_event *ev, int *foot, int max);
/* The contacts of foot not on a plate: onsets and toe-offs (s, NaN unknown). */
int sl_pipe_contact_kin_events(const sl_pipeline_options *o, int foot, double *on, double *off,
                               int max);

#endif
