/* input_limits.h: the server's input limits, each defined here once: what
 * server/http/http_body.c accepts for a subject, a trial and its settings, and
 * what GET /api/v1/model gives the web for its form fields ("limits",
 * server/model_json.c). server/openapi.py parses the #define lines for the
 * schemas' bounds, so keep one "#define SL_LIM_NAME number" per line. */
#ifndef SL_SERVER_INPUT_LIMITS_H
#define SL_SERVER_INPUT_LIMITS_H

/* a subject */
#define SL_LIM_SUBJECT_CODE_LEN 64
#define SL_LIM_SUBJECT_NAME_LEN 200
#define SL_LIM_NOTES_LEN 10000
#define SL_LIM_BIRTH_YEAR_MIN 1900
#define SL_LIM_BIRTH_YEAR_MAX 2100
#define SL_LIM_MASS_MIN 10 /* kg, also an anthropometric table's body_mass */
#define SL_LIM_MASS_MAX 300
#define SL_LIM_HEIGHT_MIN 0.5 /* m */
#define SL_LIM_HEIGHT_MAX 2.5

/* a trial */
#define SL_LIM_CONDITION_LEN 64
#define SL_LIM_FOOTWEAR_LEN 200
#define SL_LIM_BELT_SPEED_MIN 0 /* m/s */
#define SL_LIM_BELT_SPEED_MAX 30
/* a trial of at most this many frames looks like a static (standing) trial,
 * not a running one, which holds at least a stride (server/http/messages.c;
 * the upload page guesses a file's kind by it) */
#define SL_LIM_STATIC_FRAMES 10

/* a trial's analysis settings */
#define SL_LIM_KIN_CUTOFF_MIN 0.5 /* Hz */
#define SL_LIM_KIN_CUTOFF_MAX 500
#define SL_LIM_FORCE_CUTOFF_MIN 0 /* Hz, 0: no filter */
#define SL_LIM_FORCE_CUTOFF_MAX 2000
#define SL_LIM_FORCE_THRESHOLD_MIN 1 /* N */
#define SL_LIM_FORCE_THRESHOLD_MAX 500

/* a marker map: a lateral_offset point's offset_mm, |mm| below this */
#define SL_LIM_MAP_OFFSET_MM 200

#endif
