/* evaluate.c: the chain for one measured state (points -> tree rooted at
 * the contact ankle -> state -> prepared strike -> indicators). */
#include "strikelab/model.h"

int sl_prepare_points(sl_strike_prep *p, const sl_model *m, const sl_variant *v, int foot,
                      const double (*points)[2], const double (*vels)[2], sl_error *err) {
    if (foot != SL_FOOT_LEFT && foot != SL_FOOT_RIGHT)
        return sl_error_set(err, SL_EINVAL, "contact_foot",
                            "contact foot must be \"left\" or \"right\"");
    int rc = sl_model_validate(m, err);
    if (rc)
        return rc;
    int hf = m->foot_segment[foot];
    sl_tree t;
    if ((rc = sl_tree_build(&t, m, v, m->proximal[hf], err)))
        return rc;
    sl_state s;
    if ((rc = sl_kin_state_from_points(&s, &t, m, points, vels, err)))
        return rc;
    return sl_ind_prepare(p, &t, m, &s, hf, err);
}

int sl_evaluate_points(sl_indicators *out, const sl_model *m, const sl_variant *v, int foot,
                       const double (*points)[2], const double (*vels)[2],
                       const sl_contact *c, sl_error *err) {
    sl_strike_prep p;
    int rc = sl_prepare_points(&p, m, v, foot, points, vels, err);
    return rc ? rc : sl_ind_at_contact(out, &p, c, 1, err);
}
