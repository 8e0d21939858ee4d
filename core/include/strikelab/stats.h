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
 * constant). */
int sl_stats_pearson_r(sl_stats_pearson *out, const double *x, const double *y, size_t n,
                       sl_error *err);

#ifdef __cplusplus
}
#endif
#endif
