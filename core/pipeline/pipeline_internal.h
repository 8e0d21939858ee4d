/* pipeline_internal.h: helpers shared by the pipeline's source files (not
 * public API). */
#ifndef SL_PIPELINE_INTERNAL_H
#define SL_PIPELINE_INTERNAL_H

#include "strikelab/pipeline.h"

/* Index of a trial label equal to want (case-insensitive, after any
 * "subject:" prefix), -1 if none. */
int sl_pipe_find_label(const sl_trial *t, const char *want);

/* Apply a map: P[nframes][SL_NPOINT][3] lab coordinates (NaN where a label is
 * absent or invalid); status[SL_NPOINT] SL_PT_OK or SL_PT_UNMAPPED; the
 * needed labels absent from the file appended to missing (comma-separated). */
int sl_pipe_map_apply(double *P, const sl_marker_map *map, const sl_trial *t, int vaxis,
                      int *status, char *missing, size_t nmissing);

/* One contact found in a vertical force signal. */
typedef struct sl_force_event {
    size_t on, off;   /* sample of onset (first above threshold), of toe-off (first
                         below after it); off = n when the signal ends loaded
                         (found by sl_plate_events, events.h) */
    int complete;     /* 0 if the contact runs past the end */
} sl_force_event;

/* SHA-256 implementation choice (tests): 1 forces the portable C code even
 * where the CPU has the SHA extensions; accelerated() says which runs. */
void sl_pipe_sha256_force_portable(int on);
int sl_pipe_sha256_accelerated(void);

#endif
