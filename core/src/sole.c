/* sole.c: the strike index. The sole is a straight segment in the hindfoot
 * frame from the heel (SI = 0) to the toe tip (SI = 1); a contact point at
 * p (hindfoot frame, origin at the ankle P2) has l1 = |p| and beta the
 * clockwise angle from P2->P1 to P2->Q, so p = l1 (cos beta, -sin beta). */
#include "strikelab/model.h"

#include <math.h>

int sl_sole_contact(sl_contact *c, const sl_sole *sole, double si, sl_error *err) {
    if (!isfinite(si) || si < 0.0 || si > 1.0)
        return sl_error_set(err, SL_EINVAL, "strike_index",
                            "strike index must be a number in [0, 1] (got %g)", si);
    double p[2] = {sole->heel[0] + si * (sole->toe[0] - sole->heel[0]),
                   sole->heel[1] + si * (sole->toe[1] - sole->heel[1])};
    c->l1 = hypot(p[0], p[1]);
    c->beta = (c->l1 > 0.0) ? -atan2(p[1], p[0]) : 0.0;
    return SL_OK;
}

double sl_sole_strike_index(const sl_sole *sole, const double p_local[2]) {
    double d[2] = {sole->toe[0] - sole->heel[0], sole->toe[1] - sole->heel[1]};
    double len2 = d[0] * d[0] + d[1] * d[1];
    if (!(len2 > 0.0))
        return 0.0;
    double s = ((p_local[0] - sole->heel[0]) * d[0] + (p_local[1] - sole->heel[1]) * d[1]) / len2;
    return s < 0.0 ? 0.0 : (s > 1.0 ? 1.0 : s);
}

const char *sl_sole_pattern(double si) {
    /* model.md: RFS 0-0.33, MFS 0.34-0.67, FFS 0.68-1; the gaps are split */
    if (si < SL_SI_RFS_BELOW)
        return "RFS";
    if (si < SL_SI_MFS_BELOW)
        return "MFS";
    return "FFS";
}
