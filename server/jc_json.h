/* jc_json.h: the joint-centre part of an analysis as JSON (the command's
 * output and the server's stored quality object print the same fields). */
#ifndef SL_JC_JSON_H
#define SL_JC_JSON_H

#include <cjson/cJSON.h>

#include "strikelab/pipeline.h"

/* Adds "joint_centres": {marker_set, labels_used, set_size, hip_regression,
 * static_trial, points: {name: {method, residual_mm}}, estimated_points,
 * variants_with_estimated_points, warnings} to q. */
void sl_jc_json_add(cJSON *q, const sl_analysis *a);

#endif
