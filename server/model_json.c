/* model_json.c: the core's runner model as JSON (GET /api/v1/model and
 * `strikelab model`), so the front end and scripts keep no copy of it: the
 * point and segment names, Table 4 (the default anthropometrics) and the
 * subject it describes, the default soles, the model variants, the
 * strike-index pattern boundaries and the built-in touchdown postures with
 * their points and velocities. Numbers at full precision (cJSON's shortest
 * round trip), so a client computes with exactly the core's values. */
#include "model_json.h"

#include "strikelab/model.h"

static cJSON *pair(const double v[2]) {
    cJSON *a = cJSON_CreateArray();
    cJSON_AddItemToArray(a, cJSON_CreateNumber(v[0]));
    cJSON_AddItemToArray(a, cJSON_CreateNumber(v[1]));
    return a;
}

cJSON *sl_model_json(sl_error *err) {
    sl_model m;
    sl_model_default(&m);
    cJSON *o = cJSON_CreateObject();
    cJSON *pts = cJSON_AddArrayToObject(o, "points");
    for (int i = 0; i < m.npoint; i++)
        cJSON_AddItemToArray(pts, cJSON_CreateString(m.point_name[i]));
    cJSON *segs = cJSON_AddObjectToObject(o, "segments");
    for (int s = 0; s < m.nseg; s++) {
        cJSON *x = cJSON_AddObjectToObject(segs, m.seg_name[s]);
        cJSON_AddStringToObject(x, "proximal", m.point_name[m.proximal[s]]);
        cJSON_AddStringToObject(x, "distal", m.point_name[m.distal[s]]);
    }
    cJSON *t4 = cJSON_AddObjectToObject(o, "table4");
    cJSON_AddItemToObject(t4, "subject_mass", cJSON_CreateNumber(SL_TABLE4_MASS));
    cJSON_AddItemToObject(t4, "subject_height", cJSON_CreateNumber(SL_TABLE4_HEIGHT));
    cJSON_AddItemToObject(t4, "body_mass", cJSON_CreateNumber(m.body_mass));
    cJSON *ts = cJSON_AddObjectToObject(t4, "segments");
    for (int s = 0; s < m.nseg; s++) {
        cJSON *x = cJSON_AddObjectToObject(ts, m.seg_name[s]);
        cJSON_AddItemToObject(x, "length", cJSON_CreateNumber(m.seg[s].length));
        cJSON_AddItemToObject(x, "com", pair(m.seg[s].com));
        cJSON_AddItemToObject(x, "mass", cJSON_CreateNumber(m.seg[s].mass));
        cJSON_AddItemToObject(x, "inertia", cJSON_CreateNumber(m.seg[s].inertia));
    }
    cJSON *sole = cJSON_AddObjectToObject(o, "sole");
    for (int f = 0; f < 2; f++) {
        cJSON *x = cJSON_AddObjectToObject(sole, f == SL_FOOT_LEFT ? "left" : "right");
        cJSON_AddItemToObject(x, "heel", pair(m.sole[f].heel));
        cJSON_AddItemToObject(x, "toe", pair(m.sole[f].toe));
    }
    static const char *const variants[] = {"full", "hat", "4seg", "3seg", "2seg"};
    cJSON *vs = cJSON_AddArrayToObject(o, "variants");
    for (size_t k = 0; k < sizeof variants / sizeof variants[0]; k++)
        cJSON_AddItemToArray(vs, cJSON_CreateString(variants[k]));
    /* classification bounds (the core's) and model.md's nominal ranges */
    static const struct {
        const char *name;
        double from, below, range[2];
    } pats[] = {{"RFS", 0.0, SL_SI_RFS_BELOW, {0.0, 0.33}},
                {"MFS", SL_SI_RFS_BELOW, SL_SI_MFS_BELOW, {0.34, 0.67}},
                {"FFS", SL_SI_MFS_BELOW, 1.0, {0.68, 1.0}}};
    cJSON *ps = cJSON_AddArrayToObject(o, "patterns");
    for (size_t k = 0; k < sizeof pats / sizeof pats[0]; k++) {
        cJSON *x = cJSON_CreateObject();
        cJSON_AddStringToObject(x, "pattern", pats[k].name);
        cJSON_AddItemToObject(x, "si_from", cJSON_CreateNumber(pats[k].from));
        cJSON_AddItemToObject(x, "si_below", cJSON_CreateNumber(pats[k].below));
        cJSON_AddItemToObject(x, "range", pair(pats[k].range));
        cJSON_AddItemToArray(ps, x);
    }
    cJSON *post = cJSON_AddArrayToObject(o, "postures");
    double si = 0.0;
    const char *name;
    for (int k = 0; (name = sl_posture_example_name(k, &si)) != NULL; k++) {
        sl_posture p;
        double points[SL_MAX_POINT][2], vels[SL_MAX_POINT][2];
        if (sl_posture_example(&p, name, SL_FOOT_LEFT, err) != SL_OK ||
            sl_posture_points(points, vels, &m, &p, err) != SL_OK) {
            cJSON_Delete(o);
            return NULL;
        }
        cJSON *x = cJSON_CreateObject();
        cJSON_AddStringToObject(x, "name", name);
        cJSON_AddStringToObject(x, "contact_foot", "left");
        cJSON_AddItemToObject(x, "strike_index", cJSON_CreateNumber(si));
        cJSON *xp = cJSON_AddObjectToObject(x, "points");
        cJSON *xv = cJSON_AddObjectToObject(x, "velocities");
        for (int i = 0; i < m.npoint; i++) {
            cJSON_AddItemToObject(xp, m.point_name[i], pair(points[i]));
            cJSON_AddItemToObject(xv, m.point_name[i], pair(vels[i]));
        }
        cJSON_AddItemToArray(post, x);
    }
    return o;
}
