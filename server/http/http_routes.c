/* http_routes.c: the static route table of the lab API. Every route here
 * is in openapi.json (a test checks both ways). Paths outside /api/ are the
 * front end's static files (http_static.c). */
#include "http.h"

#define V SL_ROLE_VIEWER
#define M SL_ROLE_MEMBER
#define A SL_ROLE_ADMIN
#define P SL_R_PUBLIC
#define J SL_R_JSON
#define W SL_R_WORKER

const sl_http_route sl_http_routes[] = {
    {"GET", "/api/v1/health", V, P, sl_http_health, NULL},
    {"GET", "/api/v1/openapi.json", V, P, sl_http_openapi, NULL},
    {"GET", "/api/v1/model", V, P, sl_http_model, NULL},
    {"POST", "/api/v1/auth/login", V, P | J | W, sl_http_login, NULL},
    {"POST", "/api/v1/auth/logout", V, 0, sl_http_logout, NULL},
    {"GET", "/api/v1/auth/me", V, P, sl_http_me, NULL},
    {"GET", "/api/v1/tokens", V, 0, sl_http_tokens_list, NULL},
    {"POST", "/api/v1/tokens", V, J, sl_http_tokens_create, NULL},
    {"DELETE", "/api/v1/tokens/{id}", V, 0, sl_http_tokens_delete, NULL},
    {"GET", "/api/v1/users", A, 0, sl_http_users_list, NULL},
    {"POST", "/api/v1/users", A, J | W, sl_http_users_create, NULL},
    {"PATCH", "/api/v1/users/{id}", A, J | W, sl_http_users_patch, NULL},
    {"DELETE", "/api/v1/users/{id}", A, 0, sl_http_users_delete, NULL},
    {"GET", "/api/v1/audit", A, 0, sl_http_audit_list, NULL},
    {"GET", "/api/v1/subjects", V, 0, sl_http_subjects_list, NULL},
    {"POST", "/api/v1/subjects", M, J, sl_http_subjects_create, NULL},
    {"GET", "/api/v1/subjects/{id}", V, 0, sl_http_subjects_get, NULL},
    {"PATCH", "/api/v1/subjects/{id}", M, J, sl_http_subjects_patch, NULL},
    {"DELETE", "/api/v1/subjects/{id}", M, 0, sl_http_subjects_delete, NULL},
    {"GET", "/api/v1/subjects/{id}/anthropometrics", V, 0, sl_http_anthro_get, NULL},
    {"PUT", "/api/v1/subjects/{id}/anthropometrics", M, J, sl_http_anthro_put, NULL},
    {"GET", "/api/v1/trials", V, 0, sl_http_trials_list, NULL},
    {"POST", "/api/v1/trials", M, J, sl_http_trials_create, NULL},
    {"GET", "/api/v1/trials/{id}", V, 0, sl_http_trials_get, NULL},
    {"PATCH", "/api/v1/trials/{id}", M, J, sl_http_trials_patch, NULL},
    {"DELETE", "/api/v1/trials/{id}", M, 0, sl_http_trials_delete, NULL},
    {"GET", "/api/v1/trials/{id}/files", V, 0, sl_http_files_list, NULL},
    {"POST", "/api/v1/trials/{id}/files", M, SL_R_RAW | W, sl_http_files_upload,
     sl_http_files_stage},
    {"GET", "/api/v1/trials/{id}/files/{file_id}", V, 0, sl_http_files_download, NULL},
    {"GET", "/api/v1/files", V, 0, sl_http_files_find, NULL},
    {"GET", "/api/v1/trials/{id}/forces", V, W, sl_http_trials_forces, NULL},
    {"GET", "/api/v1/trials/{id}/labels", V, W, sl_http_trials_labels, NULL},
    {"POST", "/api/v1/trials/{id}/reanalyse", M, W, sl_http_trials_reanalyse, NULL},
    {"GET", "/api/v1/trials/{id}/edits", V, 0, sl_http_edits_list, NULL},
    {"POST", "/api/v1/trials/{id}/edits", M, J | W, sl_http_edits_create, NULL},
    {"DELETE", "/api/v1/trials/{id}/edits/{edit_id}", M, W, sl_http_edits_delete, NULL},
    {"POST", "/api/v1/reanalyse", A, 0, sl_http_reanalyse_all, NULL},
    {"POST", "/api/v1/subjects/{id}/reanalyse", M, 0, sl_http_subjects_reanalyse, NULL},
    {"GET", "/api/v1/batches/{id}", V, 0, sl_http_batches_get, NULL},
    {"GET", "/api/v1/marker-maps", V, 0, sl_http_maps_list, NULL},
    {"POST", "/api/v1/marker-maps", M, J, sl_http_maps_create, NULL},
    {"GET", "/api/v1/marker-maps/{id}", V, 0, sl_http_maps_get, NULL},
    {"PUT", "/api/v1/marker-maps/{id}", M, J, sl_http_maps_replace, NULL},
    {"DELETE", "/api/v1/marker-maps/{id}", M, 0, sl_http_maps_delete, NULL},
    {"GET", "/api/v1/strikes", V, SL_R_MEMO, sl_http_strikes_list, NULL},
    {"GET", "/api/v1/strikes/{id}", V, SL_R_MEMO, sl_http_strikes_get, NULL},
    {"PATCH", "/api/v1/strikes/{id}", M, J, sl_http_strikes_patch, NULL},
    {"GET", "/api/v1/export/strikes.csv", V, 0, sl_http_export_strikes, NULL},
    {"POST", "/api/v1/analyses/sweep", V, J | W, sl_http_analysis_sweep, NULL},
    {"POST", "/api/v1/analyses/models", V, J | W, sl_http_analysis_models, NULL},
    {"POST", "/api/v1/analyses/groups", V, J | W, sl_http_analysis_groups, NULL},
    {"POST", "/api/v1/analyses/correlation", V, J | W, sl_http_analysis_correlation, NULL},
    {"POST", "/api/v1/evaluate", V, J, sl_http_evaluate, NULL},
    {"POST", "/api/v1/evaluate/sweep", V, J | W, sl_http_evaluate_sweep, NULL},
};

const size_t sl_http_nroutes = sizeof sl_http_routes / sizeof sl_http_routes[0];
