/* pipeline_internal.h: helpers shared by the pipeline's source files (not
 * public API). */
#ifndef SL_PIPELINE_INTERNAL_H
#define SL_PIPELINE_INTERNAL_H

#include <stddef.h>

#include "strikelab/pipeline.h"

/* Index of a trial label equal to want (case-insensitive, after any
 * "subject:" prefix), -1 if none. */
int sl_pipe_find_label(const sl_trial *t, const char *want);

/* Apply a map: P[nframes][SL_NPOINT][3] lab coordinates (NaN where a label is
 * absent or invalid); status[SL_NPOINT] SL_PT_OK or SL_PT_UNMAPPED; the
 * needed labels absent from the file appended to missing (comma-separated). */
int sl_pipe_map_apply(double *P, const sl_marker_map *map, const sl_trial *t, int vaxis,
                      int *status, char *missing, size_t nmissing);

/* Name of model point p ("hip", ...), "?" out of range. */
const char *sl_pipe_point_name(int p);

/* Append a "; "-separated note to buf (printf style, truncated to fit). */
void sl_pipe_note(char *buf, size_t n, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Joint-centre stage (jc.c): what it reports. */
typedef struct sl_jc_report {
    int method[SL_NPOINT];      /* enum sl_jc_method */
    double residual_mm[SL_NPOINT]; /* SCoRE residual, NaN if not functional */
    unsigned estimated;         /* bit p: point p is estimated */
} sl_jc_report;

/* Apply a map with joint-centre methods: P[nframes][SL_NPOINT][3] as
 * sl_pipe_map_apply (which it calls for the marker kinds), then the
 * regression, static, functional and estimated points, in that order.
 * st: the static trial (NULL none); m: the model (estimated segment
 * lengths). Problems a user can act on go to notes, naming the file, the
 * label and the point. SL_ENOMEM only; a point that cannot be made is
 * missing. */
int sl_pipe_jc_apply(double *P, const sl_marker_map *map, const sl_trial *t, const sl_trial *st,
                     int vaxis, const sl_model *m, int *status, char *missing, size_t nmissing,
                     sl_jc_report *rep, char *notes, size_t nnotes);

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
