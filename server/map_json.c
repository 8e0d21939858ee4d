/* map_json.c: the marker map as JSON (map_json.h): the parser of user maps
 * shared by `strikelab analyze --map` and the server, and its writer. Moved
 * here from cmd_analyze.c so that a map stored by the lab server is checked
 * by exactly the parser the command line uses. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "map_json.h"

#include "input_limits.h"
#include "strikelab/lists.h"

/* the methods of a point (strikelab/lists.h, SL_LIST_MAP_METHOD): the name
 * a map writes, under which key, and the points it applies to */
typedef struct map_method {
    int kind; /* enum sl_map_kind */
    const char *name, *key, *only;
} map_method;
#define METHOD_ROW(kind, name, key, only, slots, offset, title) {kind, name, key, only},
static const map_method methods[] = {SL_LIST_MAP_METHOD(METHOD_ROW)};
#undef METHOD_ROW
#define NMETHOD ((int)(sizeof methods / sizeof methods[0]))

/* the method named name under key ("method", "regression"), or NULL */
static const map_method *method_named(const char *key, const char *name) {
    for (int i = 0; i < NMETHOD; i++)
        if (!strcmp(methods[i].key, key) && !strcmp(methods[i].name, name))
            return &methods[i];
    return NULL;
}

static const map_method *method_of(int kind) {
    for (int i = 0; i < NMETHOD; i++)
        if (methods[i].kind == kind)
            return &methods[i];
    return NULL;
}

/* 1 if method m applies to model point pt (its only list names it, or is empty) */
static int method_applies(const map_method *m, const char *pt) {
    size_t n = strlen(pt);
    if (!m->only[0])
        return 1;
    for (const char *w = m->only; *w;) {
        size_t k = strcspn(w, " ");
        if (k == n && !strncmp(w, pt, n))
            return 1;
        w += k;
        w += strspn(w, " ");
    }
    return 0;
}

/* the names under key as "a, b or c" (for messages) */
static void method_names(char *out, size_t cap, const char *key) {
    out[0] = 0;
    for (int i = 0; i < NMETHOD; i++)
        if (!strcmp(methods[i].key, key))
            snprintf(out + strlen(out), cap - strlen(out), "%s%s", out[0] ? ", " : "",
                     methods[i].name);
}

/* one label of a point: a non-empty string shorter than SL_LABEL_LEN */
static int map_label(const cJSON *l, int i, const char **labels, int *n, const char *point,
                     const char *name, sl_error *err) {
    if (*n >= SL_MAP_MAX_LABELS)
        return sl_error_set(err, SL_EINVAL, point, "%s: %s has more than %d labels", name, point,
                            SL_MAP_MAX_LABELS);
    if (!cJSON_IsString(l))
        return sl_error_set(err, SL_EINVAL, point, "%s: %s: label %d is not a string", name, point,
                            i + 1);
    if (!l->valuestring[0])
        return sl_error_set(err, SL_EINVAL, point, "%s: %s: label %d is empty", name, point, i + 1);
    if (strlen(l->valuestring) >= SL_LABEL_LEN)
        return sl_error_set(err, SL_ERANGE, point,
                            "%s: %s: label \"%.24s...\" is longer than %d characters", name, point,
                            l->valuestring, SL_LABEL_LEN - 1);
    labels[(*n)++] = l->valuestring;
    return SL_OK;
}

/* append the label strings of arr (a string or a list) to labels[*n] */
static int map_labels(const cJSON *arr, const char **labels, int *n, const char *point,
                      const char *name, sl_error *err) {
    if (cJSON_IsString(arr))
        return map_label(arr, 0, labels, n, point, name, err);
    if (!cJSON_IsArray(arr))
        return sl_error_set(err, SL_EINVAL, point, "%s: %s must be a label or a list of labels",
                            name, point);
    int i = 0;
    for (const cJSON *l = arr->child; l; l = l->next, i++) {
        int rc = map_label(l, i, labels, n, point, name, err);
        if (rc)
            return rc;
    }
    return SL_OK;
}

/* one point of a user map: "RKNE" | [labels] | {"regression": "bell1990" |
 * "harrington2007" | "rab2002", "labels": [...]} | {"method": "static",
 * "landmarks": [...], "cluster": [...]} | {"method": "functional",
 * "proximal": [...], "distal": [...]} (the shoulder: proximal the two
 * acromia, distal the left then the right elbow) | {"method": "landmarks", "labels":
 * [lateral, medial]} | {"method": "lateral_offset", "labels": [lateral,
 * toward], "offset_mm": mm} | {"method": "estimated"} (head, hands) */
static int parse_map_point(sl_marker_map *map, const cJSON *it, const char *name, sl_error *err) {
    const char *pt = it->string, *labels[SL_MAP_MAX_LABELS];
    int n = 0, kind = SL_MAP_MEAN, nsplit = 0, rc;
    double offset_m = 0;
    if (!cJSON_IsObject(it)) {
        rc = map_labels(it, labels, &n, pt, name, err);
    } else {
        const cJSON *r = cJSON_GetObjectItemCaseSensitive(it, "regression");
        const cJSON *me = cJSON_GetObjectItemCaseSensitive(it, "method");
        const char *method = cJSON_IsString(me) ? me->valuestring : "";
        rc = SL_OK;
        const map_method *mm = cJSON_IsString(r) ? method_named("regression", r->valuestring)
                               : method[0]       ? method_named("method", method)
                                                 : NULL;
        if (cJSON_IsString(r)) {
            if (!mm || !method_applies(mm, pt)) {
                char all[160] = "";
                for (int i = 0; i < NMETHOD; i++)
                    if (!strcmp(methods[i].key, "regression"))
                        snprintf(all + strlen(all), sizeof all - strlen(all), "%s%s (%s)",
                                 all[0] ? ", " : "", methods[i].name, methods[i].only);
                return sl_error_set(err, SL_EINVAL, pt, "%s: %s: the regressions are %s", name, pt,
                                    all);
            }
            kind = mm->kind;
        } else if (method[0] && !mm) {
            char all[160];
            method_names(all, sizeof all, "method");
            return sl_error_set(err, SL_EINVAL, pt, "%s: %s: unknown method \"%.20s\" (%s)", name,
                                pt, method, all);
        } else if (mm && (mm->kind == SL_MAP_STATIC || mm->kind == SL_MAP_FUNCTIONAL)) {
            int st = mm->kind == SL_MAP_STATIC;
            const char *k1 = st ? "landmarks" : "proximal", *k2 = st ? "cluster" : "distal";
            const cJSON *a1 = cJSON_GetObjectItemCaseSensitive(it, k1);
            const cJSON *a2 = cJSON_GetObjectItemCaseSensitive(it, k2);
            if (!a1 || !a2)
                return sl_error_set(err, SL_EINVAL, pt, "%s: %s: method %s needs \"%s\" and \"%s\"",
                                    name, pt, method, k1, k2);
            rc = map_labels(a1, labels, &n, pt, name, err);
            nsplit = n;
            if (!rc)
                rc = map_labels(a2, labels, &n, pt, name, err);
            kind = st ? SL_MAP_STATIC : SL_MAP_FUNCTIONAL;
            /* the functional shoulder: proximal the two acromia, distal the
             * left then the right elbow's labels (docs/pipeline.md 2a) */
            int shoulder = !st && !strcmp(pt, "shoulder");
            if (!rc && shoulder && (nsplit != 2 || n - nsplit < 2 || (n - nsplit) % 2))
                return sl_error_set(err, SL_EINVAL, pt,
                                    "%s: shoulder: method functional needs \"proximal\": "
                                    "[left, right acromion] and \"distal\": the left then the "
                                    "right elbow's labels, as many for each",
                                    name);
            if (!rc && !shoulder && (n - nsplit < 3 || (!st && nsplit < 3)))
                return sl_error_set(err, SL_EINVAL, pt,
                                    "%s: %s: a cluster needs 3 or more markers (%s)", name, pt,
                                    st ? "cluster" : "proximal and distal");
        } else if (mm && mm->kind == SL_MAP_ESTIMATED) {
            kind = SL_MAP_ESTIMATED;
            if (!method_applies(mm, pt))
                return sl_error_set(err, SL_EINVAL, pt, "%s: %s: only %s can be estimated", name,
                                    pt, mm->only);
        } else {
            /* landmarks, lateral_offset, or no method: the mean of the labels */
            kind = mm ? mm->kind : SL_MAP_MEAN;
            const cJSON *off = cJSON_GetObjectItemCaseSensitive(it, "offset_mm");
            if (kind == SL_MAP_LATERAL_OFFSET) {
                if (!cJSON_IsNumber(off) || !(fabs(off->valuedouble) < SL_LIM_MAP_OFFSET_MM))
                    return sl_error_set(err, SL_EINVAL, pt,
                                        "%s: %s: lateral_offset needs offset_mm (|mm| < %d)", name,
                                        pt, SL_LIM_MAP_OFFSET_MM);
                offset_m = 1e-3 * off->valuedouble;
            }
        }
        if (!rc && kind != SL_MAP_STATIC && kind != SL_MAP_FUNCTIONAL && kind != SL_MAP_ESTIMATED)
            rc = map_labels(cJSON_GetObjectItemCaseSensitive(it, "labels"), labels, &n, pt, name,
                            err);
        if (!rc && kind == SL_MAP_LANDMARKS && n != 2)
            return sl_error_set(err, SL_EINVAL, pt,
                                "%s: %s: landmarks takes 2 labels (lateral, medial), not %d", name,
                                pt, n);
        if (!rc && (kind == SL_MAP_HIP_BELL || kind == SL_MAP_HIP_HARRINGTON) && (n < 3 || n > 4))
            return sl_error_set(err, SL_EINVAL, pt,
                                "%s: the hip regressions need LASI, RASI and 1-2 posterior "
                                "markers",
                                name);
        if (!rc && (kind == SL_MAP_SHOULDER_RAB || kind == SL_MAP_LATERAL_OFFSET) && n != 2)
            return sl_error_set(err, SL_EINVAL, pt, "%s: %s needs exactly 2 labels", name, pt);
    }
    if (!rc)
        rc = sl_map_set(map, pt, labels, n, err);
    if (!rc) {
        int p = -1;
        for (int i = 0; i < SL_NPOINT; i++)
            if (!strcmp(pt, sl_pipeline_point_name(i)))
                p = i;
        if (p >= 0) {
            map->point[p].kind = kind;
            map->point[p].nsplit = nsplit;
            map->point[p].offset_m = offset_m;
        }
    }
    return rc;
}

/* map JSON: {"hip": "RHJC" | ["LASI", ...], "knee_r": "RKNE", ...} or
 * {"preset": "plug-in-gait", "points": {...}} (points override the preset);
 * "hip": {"regression": "bell1990", "labels": [LASI, RASI, LPSI, RPSI]} */
int sl_map_json_parse(sl_marker_map *map, const cJSON *doc, const char *name, sl_error *err) {
    memset(map, 0, sizeof *map);
    if (!cJSON_IsObject(doc))
        return sl_error_set(err, SL_EFORMAT, "", "%s: a marker map is a JSON object", name);
    int rc = SL_OK;
    snprintf(map->name, sizeof map->name, "user");
    const cJSON *pre = cJSON_GetObjectItemCaseSensitive(doc, "preset");
    const cJSON *pts = doc;
    if (pre && !cJSON_IsString(pre))
        return sl_error_set(err, SL_EINVAL, "preset", "%s: preset must be a preset's name", name);
    if (cJSON_IsString(pre)) {
        rc = sl_map_preset(map, pre->valuestring, err);
        snprintf(map->name, sizeof map->name, "user+%.16s", pre->valuestring);
        pts = cJSON_GetObjectItemCaseSensitive(doc, "points");
        if (pts && !cJSON_IsObject(pts))
            return sl_error_set(err, SL_EINVAL, "points",
                                "%s: points must be an object of model points", name);
    }
    for (const cJSON *it = pts ? pts->child : NULL; !rc && it; it = it->next) {
        if (!it->string || (pts == doc && (!strcmp(it->string, "preset"))))
            continue;
        rc = parse_map_point(map, it, name, err);
    }
    return rc;
}

int sl_map_json_parse_text(sl_marker_map *map, const char *text, size_t len, const char *name,
                           sl_error *err) {
    cJSON *j = cJSON_ParseWithLength(text, len);
    if (!j || !cJSON_IsObject(j)) {
        cJSON_Delete(j);
        memset(map, 0, sizeof *map);
        return sl_error_set(err, SL_EFORMAT, "", "%s: not a JSON object", name);
    }
    int rc = sl_map_json_parse(map, j, name, err);
    cJSON_Delete(j);
    return rc;
}

cJSON *sl_map_json_write(const sl_marker_map *map) {
    cJSON *mp = cJSON_CreateObject();
    for (int p = 0; p < SL_NPOINT; p++) {
        const sl_map_point *e = &map->point[p];
        const map_method *m = method_of(e->kind);
        if (e->kind == SL_MAP_UNSET || !m)
            continue;
        cJSON *arr = cJSON_CreateArray();
        for (int i = 0; i < e->nlabels; i++)
            cJSON_AddItemToArray(arr, cJSON_CreateString(e->labels[i]));
        if (!m->key[0]) {
            cJSON_AddItemToObject(mp, sl_pipeline_point_name(p), arr);
            continue;
        }
        cJSON *h = cJSON_CreateObject();
        cJSON_AddStringToObject(h, m->key, m->name);
        if (e->kind == SL_MAP_STATIC || e->kind == SL_MAP_FUNCTIONAL) {
            int cal = e->kind == SL_MAP_STATIC;
            cJSON *a1 = cJSON_CreateArray(), *a2 = cJSON_CreateArray();
            for (int i = 0; i < e->nlabels; i++)
                cJSON_AddItemToArray(i < e->nsplit ? a1 : a2, cJSON_CreateString(e->labels[i]));
            cJSON_AddItemToObject(h, cal ? "landmarks" : "proximal", a1);
            cJSON_AddItemToObject(h, cal ? "cluster" : "distal", a2);
            cJSON_Delete(arr);
        } else {
            if (e->kind == SL_MAP_LATERAL_OFFSET)
                cJSON_AddNumberToObject(h, "offset_mm", 1e3 * e->offset_m);
            cJSON_AddItemToObject(h, "labels", arr);
        }
        cJSON_AddItemToObject(mp, sl_pipeline_point_name(p), h);
    }
    return mp;
}
