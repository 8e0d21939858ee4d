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
                         below after it); off = n when the signal ends loaded */
    int complete;     /* 0 if the contact runs past the end */
} sl_force_event;

/* Contacts in fy[0..n-1] (stride in doubles): runs above threshold lasting
 * min_len..max_len samples, not loaded at sample 0. Returns the count
 * (at most max). */
int sl_force_events(sl_force_event *ev, int max, const double *fy, size_t stride, size_t n,
                    double threshold, size_t min_len, size_t max_len);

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
int sl_pipe_runner_model(sl_analysis *out, sl_model *rm, const sl_model *given, double mass,
                         const sl_trial *t, const sl_pipeline_options *o, const double *P3,
                         size_t nf, int vaxis, int paxis, sl_error *err);

#endif
