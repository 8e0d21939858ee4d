/* jc_functional.c: functional joint centres by SCoRE, the symmetrical centre
 * of rotation estimation (Ehrig, Taylor, Duda & Heller 2006, J Biomech
 * 39:2798). Two adjacent segments' clusters, posed in every frame by a rigid
 * fit (jc_rigid.c): the joint centre is the point fixed in both, c_a in a's
 * reference pose and c_b in b's, with R_a c_a + t_a = R_b c_b + t_b in every
 * frame, solved by least squares over the frames (6 unknowns). The normal
 * equations are accumulated frame by frame (no storage of poses), solved by
 * SVD; directions the motion does not determine (the axis of a nearly hinged
 * joint such as the knee) are resolved toward a prior point, which does not
 * move the centre's sagittal projection when the axis is mediolateral. */
#include <math.h>
#include <string.h>

#include <gsl/gsl_linalg.h>

#include "strikelab/jc.h"

/* singular values of the normal matrix below this fraction of the largest
 * are treated as undetermined (solved toward the prior) */
#define SL_JC_SCORE_RCOND 1e-3
/* fewer frames cannot define a motion */
#define SL_JC_SCORE_MIN_FRAMES 10

void sl_jc_score_init(sl_jc_score *s, const double prior[3]) {
    memset(s, 0, sizeof *s);
    memcpy(s->prior, prior, sizeof s->prior);
}

void sl_jc_score_add(sl_jc_score *s, const double Ra[9], const double ta[3], const double Rb[9],
                     const double tb[3]) {
    /* rows M = [R_a, -R_b] (3 x 6), right-hand side r = t_b - t_a - M z0 with
     * z0 = (prior, prior): unknowns are the offsets from the prior */
    double M[3][6], r[3];
    for (int i = 0; i < 3; i++) {
        r[i] = tb[i] - ta[i];
        for (int j = 0; j < 3; j++) {
            M[i][j] = Ra[3 * i + j];
            M[i][3 + j] = -Rb[3 * i + j];
            r[i] -= (Ra[3 * i + j] - Rb[3 * i + j]) * s->prior[j];
        }
    }
    for (int a = 0; a < 6; a++) {
        for (int b = 0; b < 6; b++)
            s->ata[6 * a + b] += M[0][a] * M[0][b] + M[1][a] * M[1][b] + M[2][a] * M[2][b];
        s->atb[a] += M[0][a] * r[0] + M[1][a] * r[1] + M[2][a] * r[2];
    }
    s->nframes++;
}

int sl_jc_score_solve(const sl_jc_score *s, double ca[3], double cb[3], sl_error *err) {
    if (s->nframes < SL_JC_SCORE_MIN_FRAMES)
        return sl_error_set(err, SL_ENODATA, "functional",
                            "SCoRE needs %d or more frames with both clusters visible, not %d",
                            SL_JC_SCORE_MIN_FRAMES, s->nframes);
    /* the normal matrix of a constant relative pose has rank 3 (only the
     * difference of the two estimates is determined): the rotation must span
     * at least one more direction */
    double U[36], V[36], sv[6], wk[6];
    memcpy(U, s->ata, sizeof U);
    gsl_matrix_view Uv = gsl_matrix_view_array(U, 6, 6);
    gsl_matrix_view Vv = gsl_matrix_view_array(V, 6, 6);
    gsl_vector_view sw = gsl_vector_view_array(sv, 6);
    gsl_vector_view ww = gsl_vector_view_array(wk, 6);
    gsl_linalg_SV_decomp(&Uv.matrix, &Vv.matrix, &sw.vector, &ww.vector);
    int rank = 0;
    for (int k = 0; k < 6; k++)
        rank += sv[k] > SL_JC_SCORE_RCOND * sv[0];
    if (!(sv[0] > 0) || rank < 5)
        return sl_error_set(err, SL_EINVAL, "functional",
                            "the two segments hardly rotate relative to each other (rank %d of "
                            "6): no functional centre",
                            rank);
    double z[6] = {0};
    for (int k = 0; k < 6; k++) {
        if (!(sv[k] > SL_JC_SCORE_RCOND * sv[0]))
            continue;
        double c = 0;
        for (int i = 0; i < 6; i++)
            c += U[6 * i + k] * s->atb[i];
        c /= sv[k];
        for (int i = 0; i < 6; i++)
            z[i] += V[6 * i + k] * c;
    }
    for (int i = 0; i < 3; i++) {
        ca[i] = s->prior[i] + z[i];
        cb[i] = s->prior[i] + z[3 + i];
    }
    return SL_OK;
}
