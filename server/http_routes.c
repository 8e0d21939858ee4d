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
    {"GET", "/api/v1/health", V, P, sl_http_health},
    {"GET", "/api/v1/openapi.json", V, P, sl_http_openapi},
    {"POST", "/api/v1/auth/login", V, P | J | W, sl_http_login},
    {"POST", "/api/v1/auth/logout", V, 0, sl_http_logout},
    {"GET", "/api/v1/auth/me", V, P, sl_http_me},
    {"GET", "/api/v1/tokens", V, 0, sl_http_tokens_list},
    {"POST", "/api/v1/tokens", V, J, sl_http_tokens_create},
    {"DELETE", "/api/v1/tokens/{id}", V, 0, sl_http_tokens_delete},
    {"GET", "/api/v1/users", A, 0, sl_http_users_list},
    {"POST", "/api/v1/users", A, J | W, sl_http_users_create},
    {"PATCH", "/api/v1/users/{id}", A, J | W, sl_http_users_patch},
    {"DELETE", "/api/v1/users/{id}", A, 0, sl_http_users_delete},
    {"GET", "/api/v1/audit", A, 0, sl_http_audit_list},
    {"GET", "/api/v1/subjects", V, 0, sl_http_subjects_list},
    {"POST", "/api/v1/subjects", M, J, sl_http_subjects_create},
    {"GET", "/api/v1/subjects/{id}", V, 0, sl_http_subjects_get},
    {"PATCH", "/api/v1/subjects/{id}", M, J, sl_http_subjects_patch},
    {"DELETE", "/api/v1/subjects/{id}", M, 0, sl_http_subjects_delete},
    {"GET", "/api/v1/subjects/{id}/anthropometrics", V, 0, sl_http_anthro_get},
    {"PUT", "/api/v1/subjects/{id}/anthropometrics", M, J, sl_http_anthro_put},
    {"GET", "/api/v1/trials", V, 0, sl_http_trials_list},
    {"POST", "/api/v1/trials", M, J, sl_http_trials_create},
    {"GET", "/api/v1/trials/{id}", V, 0, sl_http_trials_get},
    {"PATCH", "/api/v1/trials/{id}", M, J, sl_http_trials_patch},
    {"DELETE", "/api/v1/trials/{id}", M, 0, sl_http_trials_delete},
    {"GET", "/api/v1/trials/{id}/files", V, 0, sl_http_files_list},
    {"POST", "/api/v1/trials/{id}/files", M, SL_R_RAW | W, sl_http_files_upload},
    {"GET", "/api/v1/trials/{id}/files/{file_id}", V, 0, sl_http_files_download},
    {"GET", "/api/v1/trials/{id}/forces", V, W, sl_http_trials_forces},
    {"POST", "/api/v1/trials/{id}/reanalyse", M, W, sl_http_trials_reanalyse},
    {"POST", "/api/v1/reanalyse", A, W, sl_http_reanalyse_all},
    {"GET", "/api/v1/strikes", V, 0, sl_http_strikes_list},
    {"GET", "/api/v1/strikes/{id}", V, 0, sl_http_strikes_get},
    {"PATCH", "/api/v1/strikes/{id}", M, J, sl_http_strikes_patch},
    {"GET", "/api/v1/export/strikes.csv", V, 0, sl_http_export_strikes},
    {"POST", "/api/v1/analyses/sweep", V, J | W, sl_http_analysis_sweep},
    {"POST", "/api/v1/analyses/models", V, J | W, sl_http_analysis_models},
    {"POST", "/api/v1/analyses/groups", V, J | W, sl_http_analysis_groups},
    {"POST", "/api/v1/analyses/correlation", V, J | W, sl_http_analysis_correlation},
    {"POST", "/api/v1/evaluate", V, J, sl_http_evaluate},
    {"POST", "/api/v1/evaluate/sweep", V, J | W, sl_http_evaluate_sweep},
};

const size_t sl_http_nroutes = sizeof sl_http_routes / sizeof sl_http_routes[0];
