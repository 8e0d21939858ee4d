/* strikelab statistics for the analyses of model.md: descriptive figures,
 * two-sample t-tests, Pearson correlation with its least-squares line.
 *
 * Special functions (Student's t distribution) come from GSL. Inputs are
 * plain arrays the caller owns; nothing is allocated except where stated.
 * Non-finite values in an input are an error (SL_EINVAL), never skipped.
 */
#ifndef STRIKELAB_STATS_H
#define STRIKELAB_STATS_H

#include <stddef.h>
#include "strikelab/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/* GSL's default error handler aborts the process (for instance on an
 * underflow inside the incomplete beta function of a tiny p-value).
 * sl_stats_init turns it off for the whole process, once (pthread_once, so
 * concurrent first calls are safe); every sl_stats_* function calls it
 * before touching GSL and checks every GSL status itself. The setting is
 * process-wide and permanent: strikelab never wants GSL to abort. A program
 * that also calls GSL directly from several threads should call
 * sl_stats_init at start-up, before it creates threads. */
void sl_stats_init(void);

typedef struct sl_stats_summary {
    size_t n;
    double mean;
    double sd;      /* sample standard deviation (n - 1); NaN if n < 2 */
    double min, q1, median, q3, max; /* quartiles by linear interpolation (R type 7) */
} sl_stats_summary;

/* Summary of x[0..n-1], n >= 1. scratch (n doubles, caller's) is used for
 * sorting; x is not modified. */
int sl_stats_summarize(sl_stats_summary *out, const double *x, size_t n, double *scratch,
                       sl_error *err);

typedef struct sl_stats_ttest {
    double t;       /* statistic, group a minus group b */
    double df;      /* degrees of freedom (Welch: Satterthwaite) */
    double p;       /* exact two-sided p-value */
    double mean_diff;
} sl_stats_ttest;

/* The p-value is I_x(df/2, 1/2), the regularized incomplete beta function
 * at x = df / (df + t^2) (GSL gsl_sf_beta_inc_e), evaluated as the tail
 * itself wherever p < ~0.5 (t^2 >= 0.45) and as 1 - I_{1-x}(1/2, df/2) only
 * for small |t|, so tiny p-values (1e-12 and far below) keep their relative
 * accuracy (about 1e-14 for df <= 1000 against scipy). gsl_cdf_tdist_Q is
 * not used: for df > 30 GSL switches to a Cornish-Fisher approximation whose
 * tail is off by up to 1e-7 relative (2e-8 at t = 12, df = 32).
 * A p-value below the smallest double is reported as 0. Errors (SL_EINVAL):
 * a group with fewer than 2 values, a non-finite value, both groups with
 * zero variance (t undefined), values so large that sums overflow. */

/* Student's pooled-variance two-sample t-test (na, nb >= 2). */
int sl_stats_ttest_student(sl_stats_ttest *out, const double *a, size_t na, const double *b,
                           size_t nb, sl_error *err);

/* Welch's unequal-variance two-sample t-test (na, nb >= 2). */
int sl_stats_ttest_welch(sl_stats_ttest *out, const double *a, size_t na, const double *b,
                         size_t nb, sl_error *err);

typedef struct sl_stats_pearson {
    size_t n;
    double r;          /* Pearson correlation coefficient */
    double p;          /* two-sided p-value of r = 0 (t with n - 2 df) */
    double slope;      /* least-squares line y = slope x + intercept */
    double intercept;
} sl_stats_pearson;

/* Pearson r of (x, y) and the least-squares line of y on x (n >= 3, x not
 * constant). A constant y is an error too (r undefined). |r| = 1 gives
 * p = 0; r is clamped to [-1, 1] against rounding. */
int sl_stats_pearson_r(sl_stats_pearson *out, const double *x, const double *y, size_t n,
                       sl_error *err);

#ifdef __cplusplus
}
#endif
#endif
