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
    int static_used;            /* points calibrated from the static trial (0: it was
                                   not used, e.g. of another marker set) */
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

/* Quantile q (0..1, linear between order statistics) of v[0..n-1], n > 0;
 * reorders v. Linear time on average (runner_model.c). */
double sl_pipe_quantile(double *v, size_t n, double q);

/* The runner stage (runner_stage.c, docs/pipeline.md): the body mass and
 * its source (out->body_mass_source, out->body_mass_grf ...; warnings
 * appended to out->warnings). vaxis: the lab's vertical axis. */
int sl_pipe_body_mass(sl_analysis *out, double *mass, const sl_trial *t, const sl_model *given,
                      const sl_pipeline_options *o, int vaxis);

/* The belt speed and its source; S[nf][SL_NPOINT][2] the sagittal lab-frame
 * points (NULL without kinematics); stationary: the hip hardly travels. Sets
 * out->belt_speed, out->treadmill. */
int sl_pipe_belt_speed(sl_analysis *out, double *belt, const sl_trial *t,
                       const sl_pipeline_options *o, int stationary, const double *S, size_t nf,
                       double rate);

/* The model the analysis uses: the caller's (given) or the runner's own from
 * the trajectories P3[nf][SL_NPOINT][3] (NULL without kinematics), with
 * body mass mass. Sets out->model_source, segment_length, measured_length*,
 * lengths_robust, body_mass. */
/* Segment lengths of a static trial (its joint centres by the same map)
 * into o->static_length / static_robust, unless the caller gave them: a
 * standing runner's centres are the best measured (OpenSim's scaling uses
 * the static trial). A note says how many were taken. */
int sl_pipe_static_lengths(sl_pipeline_options *o, const sl_marker_map *map, const sl_trial *st,
                           const sl_model *m, int vaxis, int paxis, char *notes, size_t nnotes,
                           sl_error *err);
int sl_pipe_runner_model(sl_analysis *out, sl_model *rm, const sl_model *given, double mass,
                         const sl_trial *t, const sl_pipeline_options *o, const double *P3,
                         size_t nf, int vaxis, int paxis, sl_error *err);

#endif
