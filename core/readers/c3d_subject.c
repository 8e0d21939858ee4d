/* c3d_subject.c: the subject's body mass and height, and a treadmill's
 * belt speed, from C3D parameters (issue 10, item 4: body_mass_source and
 * belt_speed_source "file"). Vicon's PROCESSING group (Bodymass kg, Height
 * mm), and SUBJECTS / SUBJECT groups some other software writes (MASS or
 * WEIGHT in kg, HEIGHT in m or mm); TRIAL:BELT_SPEED (m/s, as the project's
 * own C3D writer stores it). A value is taken only when it is plausible. */
#include <math.h>

#include "c3d_internal.h"

/* plausible ranges: a value outside is ignored (a 0 placeholder, grams) */
#define SL_C3D_MASS_MIN_KG 20.0
#define SL_C3D_MASS_MAX_KG 250.0
#define SL_C3D_HEIGHT_MIN_M 1.0
#define SL_C3D_HEIGHT_MAX_M 2.5
#define SL_MM_PER_M 1000.0
#define SL_C3D_BELT_MAX_MS 30.0

static double first_num(const c3d_file *f, const char *group, const char *name) {
    const c3d_param *p = sl_c3d_param(f, group, name);
    if (!p || p->type == -1 || p->count < 1)
        return NAN;
    return sl_c3d_num(f, p, 0);
}

void sl_c3d_subject_meta(const c3d_file *f, sl_trial *t) {
    static const char *const mass_keys[][2] = {{"PROCESSING", "Bodymass"},
                                               {"SUBJECTS", "MASS"},
                                               {"SUBJECTS", "WEIGHT"},
                                               {"SUBJECT", "MASS"},
                                               {"SUBJECT", "WEIGHT"}};
    static const char *const height_keys[][2] = {
        {"PROCESSING", "Height"}, {"SUBJECTS", "HEIGHT"}, {"SUBJECT", "HEIGHT"}};
    for (size_t k = 0; k < sizeof mass_keys / sizeof mass_keys[0] && isnan(t->body_mass); k++) {
        double v = first_num(f, mass_keys[k][0], mass_keys[k][1]);
        if (v >= SL_C3D_MASS_MIN_KG && v <= SL_C3D_MASS_MAX_KG)
            t->body_mass = v;
    }
    double belt = first_num(f, "TRIAL", "BELT_SPEED");
    if (isnan(t->belt_speed) && isfinite(belt) && fabs(belt) <= SL_C3D_BELT_MAX_MS)
        t->belt_speed = belt;
    for (size_t k = 0; k < sizeof height_keys / sizeof height_keys[0] && isnan(t->height); k++) {
        double v = first_num(f, height_keys[k][0], height_keys[k][1]);
        if (v > SL_C3D_HEIGHT_MAX_M)
            v /= SL_MM_PER_M; /* Vicon writes mm */
        if (v >= SL_C3D_HEIGHT_MIN_M && v <= SL_C3D_HEIGHT_MAX_M)
            t->height = v;
    }
}
