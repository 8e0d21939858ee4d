/* sweep.c: indicators along the sole for one prepared strike. Only the
 * contact Jacobian changes with SI, so the factored M of the prep is reused
 * and each row costs a few dozen flops. */
#include "strikelab/model.h"

int sl_sweep_run(sl_indicators *rows, const sl_strike_prep *p, const sl_sole *sole,
                 const double *si, int n, sl_error *err) {
    for (int k = 0; k < n; k++) {
        sl_contact c;
        int rc = sl_sole_contact(&c, sole, si[k], err);
        if (rc)
            return rc;
        if ((rc = sl_ind_at_contact(&rows[k], p, &c, 0, err)))
            return rc;
    }
    return SL_OK;
}
