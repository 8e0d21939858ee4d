/* jc_json.c: the joint-centre fields of sl_analysis (marker set, method per
 * model point, SCoRE residuals, estimated points) as JSON, shared by
 * `strikelab analyze` and the server's ingest. */
#include <math.h>

#include "jc_json.h"
#include "strikelab/jc.h"

void sl_jc_json_add(cJSON *q, const sl_analysis *a) {
    sl_model m;
    sl_model_default(&m);
    cJSON *j = cJSON_AddObjectToObject(q, "joint_centres");
    cJSON_AddStringToObject(j, "marker_set", a->marker_set[0] ? a->marker_set : a->map_name);
    cJSON_AddNumberToObject(j, "labels_used", a->marker_set_labels);
    cJSON_AddNumberToObject(j, "set_size", a->marker_set_size);
    if (a->hip_regression[0])
        cJSON_AddStringToObject(j, "hip_regression", a->hip_regression);
    else
        cJSON_AddNullToObject(j, "hip_regression");
    if (a->static_source[0])
        cJSON_AddStringToObject(j, "static_trial", a->static_source);
    else
        cJSON_AddNullToObject(j, "static_trial");
    cJSON *pts = cJSON_AddObjectToObject(j, "points");
    cJSON *est = cJSON_CreateArray();
    for (int p = 0; p < SL_NPOINT; p++) {
        cJSON *o = cJSON_AddObjectToObject(pts, m.point_name[p]);
        cJSON_AddStringToObject(o, "method", sl_jc_method_name(a->point_method[p]));
        if (isfinite(a->jc_residual_mm[p]))
            cJSON_AddNumberToObject(o, "residual_mm", a->jc_residual_mm[p]);
        if (a->estimated_points & (1u << p))
            cJSON_AddItemToArray(est, cJSON_CreateString(m.point_name[p]));
    }
    cJSON_AddItemToObject(j, "estimated_points", est);
    cJSON *ve = cJSON_AddArrayToObject(j, "variants_with_estimated_points");
    for (int v = 0; v < SL_NVARIANT; v++)
        if (a->variant_estimated[v])
            cJSON_AddItemToArray(ve, cJSON_CreateString(sl_pipeline_variant_name(v)));
    cJSON_AddStringToObject(j, "warnings", a->jc_warnings);
}
