/* model_json.c: the core's runner model as JSON (GET /api/v1/model and
 * `strikelab model`), so the front end and scripts keep no copy of it: the
 * point and segment names, Table 4 (the default anthropometrics) and the
 * subject it describes, the default soles, the model variants, the
 * strike-index pattern boundaries, the built-in touchdown postures with
 * their points and velocities, the closed lists (strikelab/lists.h), the
 * constants (strikelab/constants.h) and the input limits (input_limits.h). Numbers at full
 * precision (cJSON's shortest round trip), so a client computes with exactly the core's values. */
#include "model_json.h"

#include <stdio.h>
#include <string.h>

#include "input_limits.h"
#include "strikelab/constants.h"
#include "strikelab/gates.h"
#include "strikelab/jc.h"
#include "strikelab/lists.h"
#include "strikelab/model.h"
#include "strikelab/pipeline.h"

static cJSON *pair(const double v[2]) {
    cJSON *a = cJSON_CreateArray();
    cJSON_AddItemToArray(a, cJSON_CreateNumber(v[0]));
    cJSON_AddItemToArray(a, cJSON_CreateNumber(v[1]));
    return a;
}

/* the words of text separated by sep, as an array of strings */
static cJSON *words(const char *text, const char *sep) {
    cJSON *a = cJSON_CreateArray();
    for (const char *w = text + strspn(text, sep); *w; w += strspn(w, sep)) {
        size_t k = strcspn(w, sep);
        char buf[64];
        snprintf(buf, sizeof buf, "%.*s", (int)k, w);
        cJSON_AddItemToArray(a, cJSON_CreateString(buf));
        w += k;
    }
    return a;
}

/* one row of SL_LIST_MAP_METHOD; slots "field:slot:min:max,..." as objects */
static cJSON *map_method(const char *name, const char *key, const char *only, const char *slots,
                         int offset, const char *title) {
    cJSON *m = cJSON_CreateObject();
    cJSON_AddStringToObject(m, "name", name);
    cJSON_AddStringToObject(m, "key", key);
    cJSON_AddItemToObject(m, "only", words(only, " "));
    cJSON *sl = cJSON_AddArrayToObject(m, "slots");
    cJSON *parts = words(slots, ",");
    for (const cJSON *p = parts->child; p; p = p->next) {
        char field[32], slot[32];
        int lo = 0, hi = 0;
        if (sscanf(p->valuestring, "%31[^:]:%31[^:]:%d:%d", field, slot, &lo, &hi) != 4)
            continue; /* lists.h's rows are all of this form (test_model checks them) */
        cJSON *x = cJSON_CreateObject();
        cJSON_AddStringToObject(x, "field", field);
        cJSON_AddStringToObject(x, "slot", slot);
        cJSON_AddNumberToObject(x, "min", lo);
        cJSON_AddNumberToObject(x, "max", hi);
        cJSON_AddItemToArray(sl, x);
    }
    cJSON_Delete(parts);
    cJSON_AddBoolToObject(m, "offset", offset);
    cJSON_AddStringToObject(m, "title", title);
    return m;
}

/* the closed lists of strikelab/lists.h, each as an array of names, and
 * the quantities with what they depend on */
static void add_lists(cJSON *o) {
    cJSON *l = cJSON_AddObjectToObject(o, "lists"), *a;
#define ITEM(id, name) cJSON_AddItemToArray(a, cJSON_CreateString(name));
    a = cJSON_AddArrayToObject(l, "variants");
    SL_LIST_VARIANT(ITEM)
    a = cJSON_AddArrayToObject(l, "strike_statuses");
    SL_LIST_STRIKE_STATUS(ITEM)
    a = cJSON_AddArrayToObject(l, "si_sources");
    SL_LIST_SI_SOURCE(ITEM)
    a = cJSON_AddArrayToObject(l, "gaits");
    SL_LIST_GAIT(ITEM)
    a = cJSON_AddArrayToObject(l, "event_sources");
    SL_LIST_EVENT_SOURCE(ITEM)
    a = cJSON_AddArrayToObject(l, "gates");
    SL_LIST_GATE(ITEM)
    a = cJSON_AddArrayToObject(l, "jc_methods");
    SL_LIST_JC_METHOD(ITEM)
#undef ITEM
    /* the marker map's methods: {name, key, only: [points], slots: [{field,
     * slot, min, max}], offset, title} */
    a = cJSON_AddArrayToObject(l, "map_methods");
#define MAP_METHOD(kind, name, key, only, slots, offset, title)                                    \
    cJSON_AddItemToArray(a, map_method(name, key, only, slots, offset, title));
    SL_LIST_MAP_METHOD(MAP_METHOD)
#undef MAP_METHOD
    a = cJSON_AddArrayToObject(l, "si_measured");
#define MEASURED(id, name)                                                                         \
    if (sl_si_source_measured(id))                                                                 \
        cJSON_AddItemToArray(a, cJSON_CreateString(name));
    SL_LIST_SI_SOURCE(MEASURED)
#undef MEASURED
    a = cJSON_AddArrayToObject(l, "quantities");
#define QUANTITY(name, uses_si, uses_velocity, force)                                              \
    do {                                                                                           \
        cJSON *q = cJSON_CreateObject();                                                           \
        cJSON_AddStringToObject(q, "name", name);                                                  \
        cJSON_AddBoolToObject(q, "uses_si", uses_si);                                              \
        cJSON_AddBoolToObject(q, "uses_velocity", uses_velocity);                                  \
        cJSON_AddBoolToObject(q, "force", force);                                                  \
        cJSON_AddItemToArray(a, q);                                                                \
    } while (0);
    SL_LIST_QUANTITY(QUANTITY)
#undef QUANTITY
    /* the analyses' rule for a strike fit for figures and tests
     * (server/http/http_analyses.c, unfit), checked in this order: its status
     * (ok, or implausible and accepted), the velocity when the quantity
     * uses it, the foot, an SI measured (a source in si_measured, else the
     * reason "si_" + the source's name) when the quantity uses the SI, a
     * pattern */
    cJSON *r = cJSON_AddObjectToObject(o, "complete_strike");
    cJSON_AddStringToObject(r, "ok_status", sl_strike_status_name(SL_STRIKE_OK));
    cJSON_AddStringToObject(r, "accepted_status", sl_strike_status_name(SL_STRIKE_IMPLAUSIBLE));
    a = cJSON_AddArrayToObject(r, "order");
    static const char *const order[] = {"status", "velocity_unresolved", "foot_unknown",
                                        "si_unmeasured", "no_pattern"};
    for (size_t k = 0; k < sizeof order / sizeof order[0]; k++)
        cJSON_AddItemToArray(a, cJSON_CreateString(order[k]));
}

static void num(cJSON *o, const char *key, double v) {
    cJSON_AddItemToObject(o, key, cJSON_CreateNumber(v));
}

/* strikelab/constants.h: physics, the force indices' thresholds and the
 * joint-centre regressions */
static void add_constants(cJSON *o) {
    cJSON *c = cJSON_AddObjectToObject(o, "constants");
    num(c, "gravity", SL_GRAVITY);
    num(c, "pi", SL_PI);
    /* a file's own Foot Strike is a strike's when within this of its onset (s) */
    num(c, "file_event_match_s", SL_FILE_EVENT_MATCH_S);
    /* the estimated upper body's own error, added to its prior's range */
    cJSON *u = cJSON_AddObjectToObject(c, "upper_body_model_error");
    num(u, "Tc", SL_UB_MODEL_ERROR_TC);
    num(u, "m_eff", SL_UB_MODEL_ERROR_MEFF);
    num(u, "mu_c", SL_UB_MODEL_ERROR_MUC);
    cJSON *f = cJSON_AddObjectToObject(c, "force_indices");
    num(f, "lr_from_n", SL_FI_LR_FROM_N);
    num(f, "lr_to_fimp", SL_FI_LR_TO_FIMP);
    num(f, "timp_stance", SL_FI_TIMP_STANCE);
    num(f, "lr_to_stance", SL_FI_LR_TO_STANCE);
    cJSON *j = cJSON_AddObjectToObject(c, "joint_centres");
    cJSON *h = cJSON_AddObjectToObject(j, "harrington2007");
    num(h, "x_pd", SL_HARRINGTON_X_PD);
    num(h, "x_mm", SL_HARRINGTON_X_MM);
    num(h, "y_pw", SL_HARRINGTON_Y_PW);
    num(h, "y_mm", SL_HARRINGTON_Y_MM);
    cJSON *b = cJSON_AddObjectToObject(j, "bell1990");
    num(b, "x_pw", SL_BELL_X_PW);
    num(b, "y_pw", SL_BELL_Y_PW);
    cJSON *r = cJSON_AddObjectToObject(j, "rab2002");
    num(r, "fraction", SL_RAB_FRACTION);
}

static void range(cJSON *o, const char *key, double lo, double hi) {
    cJSON *x = cJSON_AddObjectToObject(o, key);
    num(x, "min", lo);
    num(x, "max", hi);
}

static void length(cJSON *o, const char *key, int n) {
    cJSON *x = cJSON_AddObjectToObject(o, key);
    num(x, "max_length", n);
}

/* input_limits.h: what the server accepts, for the web's form fields */
static void add_limits(cJSON *o) {
    cJSON *l = cJSON_AddObjectToObject(o, "limits");
    cJSON *s = cJSON_AddObjectToObject(l, "subject");
    length(s, "code", SL_LIM_SUBJECT_CODE_LEN);
    length(s, "name", SL_LIM_SUBJECT_NAME_LEN);
    length(s, "notes", SL_LIM_NOTES_LEN);
    range(s, "birth_year", SL_LIM_BIRTH_YEAR_MIN, SL_LIM_BIRTH_YEAR_MAX);
    range(s, "mass", SL_LIM_MASS_MIN, SL_LIM_MASS_MAX);
    range(s, "height", SL_LIM_HEIGHT_MIN, SL_LIM_HEIGHT_MAX);
    cJSON *t = cJSON_AddObjectToObject(l, "trial");
    length(t, "condition", SL_LIM_CONDITION_LEN);
    length(t, "footwear", SL_LIM_FOOTWEAR_LEN);
    length(t, "notes", SL_LIM_NOTES_LEN);
    range(t, "belt_speed", SL_LIM_BELT_SPEED_MIN, SL_LIM_BELT_SPEED_MAX);
    /* frames: a file of at most max frames looks like a static trial */
    cJSON *fr = cJSON_AddObjectToObject(t, "static_frames");
    num(fr, "max", SL_LIM_STATIC_FRAMES);
    cJSON *g = cJSON_AddObjectToObject(l, "settings");
    range(g, "kin_cutoff_hz", SL_LIM_KIN_CUTOFF_MIN, SL_LIM_KIN_CUTOFF_MAX);
    range(g, "force_cutoff_hz", SL_LIM_FORCE_CUTOFF_MIN, SL_LIM_FORCE_CUTOFF_MAX);
    range(g, "force_threshold_n", SL_LIM_FORCE_THRESHOLD_MIN, SL_LIM_FORCE_THRESHOLD_MAX);
    /* |offset_mm| < the bound: max_abs */
    cJSON *mp = cJSON_AddObjectToObject(l, "map");
    cJSON *off = cJSON_AddObjectToObject(mp, "offset_mm");
    num(off, "max_abs_below", SL_LIM_MAP_OFFSET_MM);
}

/* each built-in variant's kept segments and degrees of freedom (a left
 * contact, the tree rooted at the contact ankle as the pipeline roots it),
 * so the web labels a variant from the core's structure, not a copy */
static int add_variant_dofs(cJSON *o, const sl_model *m, sl_error *err) {
    cJSON *vd = cJSON_AddObjectToObject(o, "variant_structure");
    static const char *const names[] = {SL_LIST_VARIANT(SL_LIST_AT)};
    for (size_t k = 0; k < sizeof names / sizeof names[0]; k++) {
        sl_variant v;
        sl_tree t;
        int hf = m->foot_segment[SL_FOOT_LEFT], rc;
        if ((rc = sl_variant_builtin(&v, m, names[k], SL_FOOT_LEFT, err)) ||
            (rc = sl_tree_build(&t, m, &v, m->proximal[hf], err)))
            return rc;
        cJSON *x = cJSON_AddObjectToObject(vd, names[k]);
        num(x, "segments", t.nseg);
        num(x, "dof", t.ndof);
    }
    return SL_OK;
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
    cJSON_AddItemToObject(t4, "subject_mass", cJSON_CreateNumber(SL_TABLE4_MASS_KG));
    cJSON_AddItemToObject(t4, "subject_height", cJSON_CreateNumber(SL_TABLE4_HEIGHT_M));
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
    cJSON *vs = cJSON_AddArrayToObject(o, "variants");
#define VARIANT_ITEM(id, name) cJSON_AddItemToArray(vs, cJSON_CreateString(name));
    SL_LIST_VARIANT(VARIANT_ITEM)
#undef VARIANT_ITEM
    if (add_variant_dofs(o, &m, err) != SL_OK) {
        cJSON_Delete(o);
        return NULL;
    }
    add_lists(o);
    add_constants(o);
    add_limits(o);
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
