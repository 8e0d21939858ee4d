/* model_json.h: the core's runner model as JSON (model_json.c). */
#ifndef SL_SERVER_MODEL_JSON_H
#define SL_SERVER_MODEL_JSON_H

#include <cjson/cJSON.h>

#include "strikelab/error.h"

/* A new tree (caller deletes), NULL with err set on failure. */
cJSON *sl_model_json(sl_error *err);

#endif
