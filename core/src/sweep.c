/* sweep.c: indicators along the sole for one prepared strike. Only the
 * contact Jacobian changes with SI, so the factored M of the prep is reused
 * and each row costs a few dozen flops. */
#include "strikelab/model.h"

#include <math.h>

int sl_sweep_run(sl_indicators *rows, const sl_strike_prep *p, const sl_sole *sole,
                 const double *si, int n, sl_error *err) {
    double d[2] = {sole->toe[0] - sole->heel[0], sole->toe[1] - sole->heel[1]};
    for (int k = 0; k < n; k++) {
        if (!isfinite(si[k]) || si[k] < 0.0 || si[k] > 1.0)
            return sl_error_set(err, SL_EINVAL, "si",
                                "strike index must be a number in [0, 1] (got %g)", si[k]);
        double local[2] = {sole->heel[0] + si[k] * d[0], sole->heel[1] + si[k] * d[1]};
        int rc = sl_ind_at_point(&rows[k], p, local, 0, err);
        if (rc)
            return rc;
    }
    return SL_OK;
}
