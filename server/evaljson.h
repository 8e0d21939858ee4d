/* evaljson.h: the POST /api/v1/evaluate and /evaluate/sweep contract
 * (shared spec api.md) as functions on JSON text, shared by the HTTP
 * handlers and the `strikelab eval` / `sweep` commands.
 *
 * Ownership: *out_json is a malloc'd NUL-terminated string the caller frees
 * (also on error: then it holds the {"error": {...}} body).
 */
#ifndef SL_SERVER_EVALJSON_H
#define SL_SERVER_EVALJSON_H

#include <stddef.h>

#include "strikelab/model.h"

/* A parsed evaluate (or sweep) request. */
typedef struct sl_eval_request {
    sl_model model;
    sl_variant variant;
    int foot;
    double points[SL_NPOINT][2];
    double velocities[SL_NPOINT][2];
    int has_strike_index;
    double strike_index;
    sl_contact contact;             /* from strike_index via the sole, or given */
    double si_from, si_to, si_step; /* sweep only */
} sl_eval_request;

/* Parse body[0..len) (not NUL-terminated necessarily). sweep != 0 also reads
 * "si". On error, err->field names the JSON field. */
int sl_evaljson_parse(sl_eval_request *req, const char *body, size_t len, int sweep, sl_error *err);
/* The same, always through cJSON's parser (sl_evaljson_parse takes plain
 * JSON without it): for the tests and the fuzz target that compare both. */
int sl_evaljson_parse_cjson(sl_eval_request *req, const char *body, size_t len, int sweep,
                            sl_error *err);

/* Answer a request body. Returns the HTTP status (200, 400, 413, 422, 500)
 * and sets *out_json (caller frees) to the response or error body. */
int sl_evaljson_handle(const char *body, size_t len, int sweep, char **out_json);

/* The JSON error body {"error": {"code", "message", "field"}} for err;
 * caller frees. */
char *sl_evaljson_error_body(const sl_error *err);

/* The same JSON indented for people (malloc'd, NULL on failure). */
char *sl_evaljson_pretty(const char *json);

/* Maximum number of rows a sweep may ask for. */
#define SL_SWEEP_MAX_ROWS 10001

/* Plausible pre-impact states (server.md, "Evaluate"): a state outside these
 * is answered 422 (code unprocessable) naming the field, never evaluated
 * into nonsense. Points are lab coordinates of one runner. */
#define SL_EVAL_COORD_MAX 100.0      /* m, |x| and |y| of every point */
#define SL_EVAL_SPAN_MAX 2.0         /* m, distance between the two ends of a segment */
#define SL_EVAL_SPEED_MAX 30.0       /* m/s, |v| of every point */
#define SL_EVAL_BODY_MASS_MIN 10.0   /* kg */
#define SL_EVAL_BODY_MASS_MAX 500.0  /* kg */
#define SL_EVAL_SEG_LENGTH_MIN 0.01  /* m */
#define SL_EVAL_SEG_LENGTH_MAX 2.0   /* m */
#define SL_EVAL_SEG_COM_MAX 2.0      /* m, |component| of a segment's COM in its frame */
#define SL_EVAL_SEG_MASS_MIN 0.001   /* kg */
#define SL_EVAL_SEG_MASS_MAX 150.0   /* kg */
#define SL_EVAL_SEG_INERTIA_MIN 1e-6 /* kg m^2 about the COM */
#define SL_EVAL_SEG_INERTIA_MAX 20.0 /* kg m^2 */

/* The API's status and error code of a failure of the codec: 400 invalid,
 * 413 too_large (the body), 422 unprocessable (an implausible state, or one
 * that gives no finite result), 422 singular, 500 internal. */
int sl_evaljson_status(const sl_error *err, const char **code);

#endif
