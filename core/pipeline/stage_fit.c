/* stage_fit.c: the kinematic-consistency fit. Its kernel fits one frame in two
 * stages, with the model's segment lengths, by Gauss-Newton on the normal
 * equations (Cholesky, core/src/linalg.c): the hip's position and the legs'
 * angles to the hip and the legs' points alone, then the upper body's angles
 * to its points with the legs' hip held; the pre-impact stage fits
 * each strike's window with it. The fit stage measures how well the model is
 * the runner: the RMS residual per point over about a hundred frames spread
 * over the trial, with the model used and with the caller's lengths. No
 * allocation. */
#include <math.h>
#include <string.h>

#include "pipeline_internal.h"

/* Gauss-Newton iterations at most (the last one only refreshes the fitted
 * points and residuals) */
#define SL_PIPE_FIT_ITERATIONS 4
/* added to the normal equations' diagonal (m^2, rad^2): keeps a segment
 * the data leave free from making them singular */
#define SL_PIPE_FIT_DAMPING 1e-12
/* a step smaller than this (sum of |dq|, m and rad: 0.1 um / 0.1 urad) has
 * converged */
#define SL_PIPE_FIT_CONVERGED 1e-7
/* the trial's fit quality is measured on about this many frames */
#define SL_PIPE_FIT_QUALITY_FRAMES 100
/* passes over the segment table to reach every segment from the hip (the
 * table lists parents first; the tree is 3 deep) */
#define SL_PIPE_FIT_REACH_PASSES 3
/* m -> mm */
#define SL_PIPE_MM 1000.0

/* One stage of the fit: the segments reached from the hip whose distal point
 * is in group and present, their angles (and the hip's position when
 * hip_free, else held at hip) fitted to those points by Gauss-Newton; out and
 * res2 of the points fitted (and of the hip when hip_free) are written. The
 * number of segments fitted. */
static int fit_stage(const sl_model *m, const double meas[SL_NPOINT][2], unsigned present,
                     unsigned group, int hip_free, double hip[2], double out[SL_NPOINT][2],
                     double res2[SL_NPOINT]) {
    int fitted_seg[SL_NSEG], nfs = 0;
    unsigned reach = 1u << SL_P_HIP, used = hip_free ? 1u << SL_P_HIP : 0;
    /* segments in an order where the proximal point is already reached */
    for (int pass = 0; pass < SL_PIPE_FIT_REACH_PASSES; pass++)
        for (int s = 0; s < SL_NSEG; s++) {
            int pr = m->proximal[s], di = m->distal[s];
            if ((reach & (1u << pr)) && !(reach & (1u << di)) && (present & group & (1u << di))) {
                reach |= 1u << di;
                used |= 1u << di;
                fitted_seg[nfs++] = s;
            }
        }
    if (!hip_free && nfs == 0)
        return 0;
    double th[SL_NSEG];
    int seg_of_distal[SL_NPOINT];
    for (int p = 0; p < SL_NPOINT; p++)
        seg_of_distal[p] = -1;
    for (int k = 0; k < nfs; k++) {
        int s = fitted_seg[k];
        th[k] = atan2(meas[m->distal[s]][1] - meas[m->proximal[s]][1],
                      meas[m->distal[s]][0] - meas[m->proximal[s]][0]);
        seg_of_distal[m->distal[s]] = k;
    }
    /* unknowns: the hip's x, y when free, then the segments' angles */
    int c0 = hip_free ? 2 : 0, nq = c0 + nfs;
    double cs[SL_NSEG], sn[SL_NSEG];
    for (int it = 0; it < SL_PIPE_FIT_ITERATIONS; it++) {
        /* forward kinematics */
        double pos[SL_NPOINT][2];
        pos[SL_P_HIP][0] = hip[0];
        pos[SL_P_HIP][1] = hip[1];
        for (int k = 0; k < nfs; k++) {
            int s = fitted_seg[k];
            double L = m->seg[s].length;
            cs[k] = cos(th[k]);
            sn[k] = sin(th[k]);
            pos[m->distal[s]][0] = pos[m->proximal[s]][0] + L * cs[k];
            pos[m->distal[s]][1] = pos[m->proximal[s]][1] + L * sn[k];
        }
        /* normal equations J^T J dq = J^T r */
        double JtJ[SL_MAX_DOF][SL_MAX_DOF], g[SL_MAX_DOF];
        memset(JtJ, 0, sizeof JtJ);
        memset(g, 0, sizeof g);
        for (int p = 0; p < SL_NPOINT; p++) {
            if (!(used & (1u << p)))
                continue;
            double r[2] = {meas[p][0] - pos[p][0], meas[p][1] - pos[p][1]};
            res2[p] = r[0] * r[0] + r[1] * r[1];
            /* Jacobian columns: hip x, hip y (when free), then the segments
             * on the path to the hip */
            double J[2][SL_MAX_DOF];
            int cols[SL_MAX_DOF], nc = 0;
            if (hip_free) {
                J[0][nc] = 1, J[1][nc] = 0, cols[nc++] = 0;
                J[0][nc] = 0, J[1][nc] = 1, cols[nc++] = 1;
            }
            for (int q = p; q != SL_P_HIP && seg_of_distal[q] >= 0;) {
                int k = seg_of_distal[q], s = fitted_seg[k];
                double L = m->seg[s].length;
                J[0][nc] = -L * sn[k];
                J[1][nc] = L * cs[k];
                cols[nc++] = c0 + k;
                q = m->proximal[s];
            }
            for (int a = 0; a < nc; a++) {
                g[cols[a]] += J[0][a] * r[0] + J[1][a] * r[1];
                for (int b = 0; b < nc; b++)
                    JtJ[cols[a]][cols[b]] += J[0][a] * J[0][b] + J[1][a] * J[1][b];
            }
        }
        for (int p = 0; p < SL_NPOINT; p++)
            if (used & (1u << p)) {
                out[p][0] = pos[p][0];
                out[p][1] = pos[p][1];
            }
        if (it == SL_PIPE_FIT_ITERATIONS - 1)
            break;
        for (int a = 0; a < nq; a++)
            JtJ[a][a] += SL_PIPE_FIT_DAMPING;
        if (sl_linalg_cholesky(JtJ, nq))
            break;
        sl_linalg_cholesky_solve(JtJ, nq, g);
        double step = 0;
        if (hip_free) {
            hip[0] += g[0];
            hip[1] += g[1];
            step += fabs(g[0]) + fabs(g[1]);
        }
        for (int k = 0; k < nfs; k++) {
            th[k] += g[c0 + k];
            step += fabs(g[c0 + k]);
        }
        if (step < SL_PIPE_FIT_CONVERGED) /* one more pass refreshes out and res2 */
            it = SL_PIPE_FIT_ITERATIONS - 2;
    }
    return nfs;
}

int sl_pipe_fit_frame(const sl_model *m, const double meas[SL_NPOINT][2], unsigned present,
                      double out[SL_NPOINT][2], double res2[SL_NPOINT]) {
    for (int p = 0; p < SL_NPOINT; p++) {
        out[p][0] = out[p][1] = NAN;
        res2[p] = NAN;
    }
    if (!(present & (1u << SL_P_HIP)))
        return 0;
    /* the legs first, from the hip and the legs' points alone; then the upper
     * body on the legs' hip, held (docs/pipeline.md, section 4) */
    double hip[2] = {meas[SL_P_HIP][0], meas[SL_P_HIP][1]};
    int nlegs = fit_stage(m, meas, present, SL_PIPE_FIT_LEGS, 1, hip, out, res2);
    int nupper = fit_stage(m, meas, present, SL_UB_POINTS, 0, hip, out, res2);
    return nlegs + nupper + 1;
}

/* Squared fit residuals of about SL_PIPE_FIT_QUALITY_FRAMES frames spread
 * over the trial with model fm, summed per point into res_sum / res_n. */
static void fit_quality(const sl_pipe_ctx *c, const sl_pipe_ws *w, const sl_model *fm,
                        double res_sum[SL_NPOINT], long res_n[SL_NPOINT], sl_analysis *series) {
    size_t step = c->nf / SL_PIPE_FIT_QUALITY_FRAMES > 0 ? c->nf / SL_PIPE_FIT_QUALITY_FRAMES : 1;
    for (size_t f = 0; f < c->nf; f += step) {
        double meas[SL_NPOINT][2], fo[SL_NPOINT][2], res2[SL_NPOINT];
        unsigned okf = 0;
        for (int p = 0; p < SL_NPOINT; p++) {
            meas[p][0] = sl_pipe_S(c, w, f, p)[0];
            meas[p][1] = sl_pipe_S(c, w, f, p)[1];
            if ((c->present & (1u << p)) && !isnan(meas[p][0]) && !isnan(meas[p][1]))
                okf |= 1u << p;
        }
        double fsum = 0;
        int fn = 0;
        if (sl_pipe_fit_frame(fm, (const double(*)[2])meas, okf, fo, res2) > 1)
            for (int p = 0; p < SL_NPOINT; p++)
                if ((okf & (1u << p)) && !isnan(res2[p])) {
                    res_sum[p] += res2[p];
                    res_n[p]++;
                    fsum += res2[p];
                    fn++;
                }
        if (series && fn && series->nfit_series < SL_FIT_SERIES_MAX) {
            series->fit_series_t[series->nfit_series] = (double)f / c->rate;
            series->fit_series_mm[series->nfit_series++] = SL_PIPE_MM * sqrt(fsum / fn);
        }
    }
}

int sl_pipe_fit(sl_pipe_ctx *c, sl_pipe_ws *w, sl_analysis *out, sl_error *err) {
    (void)err;
    if (c->has_kin && c->o.kinematic_fit) {
        out->nfit_series = 0;
        fit_quality(c, w, c->m, c->res_sum, c->res_n, out);
        /* the same with the caller's lengths, for the record */
        double gs[SL_NPOINT] = {0}, gt = 0;
        long gn[SL_NPOINT] = {0}, gtn = 0;
        int same = 1;
        for (int sg = 0; sg < SL_NSEG; sg++)
            same = same && c->m->seg[sg].length == c->given->seg[sg].length;
        if (same) {
            memcpy(gs, c->res_sum, sizeof gs);
            memcpy(gn, c->res_n, sizeof gn);
        } else {
            fit_quality(c, w, c->given, gs, gn, NULL);
        }
        for (int p = 0; p < SL_NPOINT; p++)
            gt += gs[p], gtn += gn[p];
        out->fit_rms_given_mm = gtn ? SL_PIPE_MM * sqrt(gt / gtn) : NAN;
    }
    double tot = 0, grp[2] = {0, 0};
    long totn = 0, grpn[2] = {0, 0};
    for (int p = 0; p < SL_NPOINT; p++)
        if (c->res_n[p]) {
            int g = (SL_PIPE_FIT_LEGS >> p) & 1u ? 0 : 1;
            out->rms_residual_mm[p] = SL_PIPE_MM * sqrt(c->res_sum[p] / c->res_n[p]);
            tot += c->res_sum[p];
            totn += c->res_n[p];
            grp[g] += c->res_sum[p];
            grpn[g] += c->res_n[p];
        }
    out->rms_residual_total_mm = totn ? SL_PIPE_MM * sqrt(tot / totn) : NAN;
    /* each stage's residual as what it is: the legs' fit, and the upper
     * body's on the legs' hip */
    out->rms_residual_legs_mm = grpn[0] ? SL_PIPE_MM * sqrt(grp[0] / grpn[0]) : NAN;
    out->rms_residual_upper_mm = grpn[1] ? SL_PIPE_MM * sqrt(grp[1] / grpn[1]) : NAN;
    return SL_OK;
}
