/* http_auth.c: who is calling and may they: open mode (no users, loopback),
 * API tokens (Authorization: Bearer), session cookies with a CSRF token on
 * writes; and the login, logout and "me" endpoints. */
#include <stdio.h>
#include <string.h>
#include <strings.h>

#include <arpa/inet.h>
#include <microhttpd.h>
#include <time.h>

#include "http.h"

#define COOKIE "sl_session"

static int role_of(const char *r) {
    if (!strcmp(r, "admin"))
        return SL_ROLE_ADMIN;
    if (!strcmp(r, "member"))
        return SL_ROLE_MEMBER;
    if (!strcmp(r, "viewer"))
        return SL_ROLE_VIEWER;
    return SL_ROLE_NONE;
}

static int same(const char *a, const char *b) { /* constant time for equal lengths */
    size_t na = strlen(a), nb = strlen(b);
    if (na != nb || na == 0)
        return 0;
    unsigned char d = 0;
    for (size_t i = 0; i < na; i++)
        d |= (unsigned char)(a[i] ^ b[i]);
    return d == 0;
}

static int unsafe(const char *m) {
    return strcmp(m, "GET") && strcmp(m, "HEAD") && strcmp(m, "OPTIONS");
}

/* Identify the caller from its credentials, if any. 0 ok (maybe anonymous),
 * -1 bad credentials (response set). */
static int identify(sl_http_req *req) {
    const char *authz = sl_http_header(req, "Authorization");
    if (authz) {
        if (strncasecmp(authz, "Bearer ", 7) != 0)
            return sl_http_error(req, 401, "unauthorized", "Authorization",
                                 "use Authorization: Bearer <API token>");
        const char *tok = authz + 7;
        while (*tok == ' ')
            tok++;
        if (strlen(tok) >= SL_DB_SECRET_LEN)
            return sl_http_error(req, 401, "unauthorized", "Authorization", "unknown API token");
        sl_error err;
        int ret = sl_db_token_lookup(sl_http_db(req), tok, &req->user, &err);
        if (ret == SL_ENOTFOUND)
            return sl_http_error(req, 401, "unauthorized", "Authorization", "unknown API token");
        if (ret != SL_OK)
            return sl_http_fail(req, &err);
        req->auth = SL_AUTH_TOKEN;
        req->role = role_of(req->user.role);
        return 0;
    }
    const char *cookie = MHD_lookup_connection_value(req->conn, MHD_COOKIE_KIND, COOKIE);
    if (cookie && *cookie && strlen(cookie) < SL_DB_SECRET_LEN) {
        sl_error err;
        int ret = sl_db_session_lookup(sl_http_db(req), cookie, &req->user, req->csrf, &err);
        if (ret == SL_OK) {
            req->auth = SL_AUTH_SESSION;
            req->role = role_of(req->user.role);
            snprintf(req->session, sizeof req->session, "%s", cookie);
        } else if (ret != SL_ENOTFOUND) {
            return sl_http_fail(req, &err);
        }
    }
    return 0;
}

/* A GET or HEAD without a body: its handler only reads, right after this. */
static int reads_now(sl_http_req *req) {
    if (strcmp(req->method, "GET") != 0 && strcmp(req->method, "HEAD") != 0)
        return 0;
    const char *cl = sl_http_header(req, "Content-Length");
    return !sl_http_header(req, "Transfer-Encoding") && (!cl || !strcmp(cl, "0"));
}

int sl_http_authorize(sl_http_req *req) {
    const sl_http_route *rt = req->route;
    if (rt->fn == sl_http_static || rt->fn == sl_http_openapi || rt->fn == sl_http_health)
        return 0; /* public, and no need to know who */
    /* open mode asks the database whether a user exists on every request,
     * in a held snapshot, so the count kept from an earlier snapshot of the
     * same data serves (SQLite: while nothing was committed since, the
     * snapshot takes no lock and the count runs no statement); a read keeps
     * the snapshot for its handler (released after it, or by any write
     * first), any other request lets it go before its body is read */
    sl_db *db = sl_http_db(req);
    int hold = db && sl_http_open_mode(req->srv) && sl_db_read_hold(db, NULL) == SL_OK;
    int open = sl_http_open_mode_now(req->srv, db);
    if (hold && (!open || !reads_now(req)))
        sl_db_read_release(db);
    if (open) {
        req->auth = SL_AUTH_OPEN;
        req->role = SL_ROLE_ADMIN;
        memset(&req->user, 0, sizeof req->user);
        snprintf(req->user.name, sizeof req->user.name, "open");
        snprintf(req->user.role, sizeof req->user.role, "admin");
        return 0;
    }
    if (identify(req) != 0)
        return -1;
    if (rt->flags & SL_R_PUBLIC)
        return 0;
    if (req->auth == SL_AUTH_NONE)
        return sl_http_error(req, 401, "unauthorized", "",
                             "log in (POST /api/v1/auth/login) or send an API token");
    if (req->auth == SL_AUTH_SESSION && unsafe(req->method)) {
        const char *h = sl_http_header(req, "X-CSRF-Token");
        if (!h || !same(h, req->csrf))
            return sl_http_error(req, 403, "csrf", "X-CSRF-Token",
                                 "send the session's CSRF token (from /api/v1/auth/me) in the "
                                 "X-CSRF-Token header");
    }
    if (req->role < rt->role)
        return sl_http_error(req, 403, "forbidden", "", "your role (%s) may not do this: %s needed",
                             req->user.role,
                             rt->role == SL_ROLE_ADMIN    ? "admin"
                             : rt->role == SL_ROLE_MEMBER ? "member"
                                                          : "viewer");
    /* an answer kept per connection (SL_R_MEMO) is found only in a held
     * snapshot: here taken after the credential's check, which may write
     * (a token's last use) */
    if (db && (rt->flags & SL_R_MEMO) && reads_now(req))
        (void)sl_db_read_hold(db, NULL);
    return 0;
}

/* ---- failed-login throttle ------------------------------------------------
 * Counted per client network (IPv4 /24, IPv6 /64: one host can rotate
 * through every address of its /64) and per account name, in the database
 * (db/logins.c): 10 failures of a network or 20 of an account within 5
 * minutes refuse its logins (429) for 60 s. A success takes back only the
 * failures at that account from that network (docs/server.md). */
static const sl_db_throttle login_policy = {
    .max_fails = 10, .max_fails_account = 20, .window_s = 300, .block_s = 60};

void sl_http_login_network(const char *ip, char *out, size_t n) {
    struct in_addr a4;
    struct in6_addr a6;
    if (inet_pton(AF_INET, ip, &a4) == 1) {
        unsigned char *b = (unsigned char *)&a4;
        snprintf(out, n, "%u.%u.%u.0/24", b[0], b[1], b[2]);
        return;
    }
    if (inet_pton(AF_INET6, ip, &a6) == 1) {
        unsigned char *b = a6.s6_addr;
        static const unsigned char mapped[12] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0xff, 0xff};
        if (!memcmp(b, mapped, sizeof mapped)) { /* ::ffff:a.b.c.d is IPv4 */
            snprintf(out, n, "%u.%u.%u.0/24", b[12], b[13], b[14]);
            return;
        }
        memset(b + 8, 0, 8);
        char text[INET6_ADDRSTRLEN];
        if (inet_ntop(AF_INET6, &a6, text, sizeof text)) {
            snprintf(out, n, "%s/64", text);
            return;
        }
    }
    snprintf(out, n, "%s", ip); /* not an address (none known): itself */
}

static cJSON *me_json(sl_http_req *req, const char *csrf) {
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "mode", sl_http_open_mode(req->srv) ? "open" : "accounts");
    if (req->auth == SL_AUTH_SESSION || req->auth == SL_AUTH_TOKEN)
        cJSON_AddItemToObject(o, "user", sl_http_user_json(&req->user));
    else if (req->auth == SL_AUTH_OPEN)
        cJSON_AddItemToObject(o, "user", sl_http_user_json(&req->user));
    else
        cJSON_AddNullToObject(o, "user");
    static const char *const names[] = {"none", "open", "session", "token"};
    cJSON_AddStringToObject(o, "auth", names[req->auth]);
    if (csrf && *csrf)
        cJSON_AddStringToObject(o, "csrf_token", csrf);
    else
        cJSON_AddNullToObject(o, "csrf_token");
    return o;
}

int sl_http_me(sl_http_req *req) {
    return sl_http_json(req, 200, me_json(req, req->csrf));
}

int sl_http_login(sl_http_req *req) {
    cJSON *root;
    sl_error err;
    if (sl_http_json_parse(&root, req->body, req->len, &err) != SL_OK)
        return sl_http_fail(req, &err);
    static const char *const keys[] = {"name", "password", NULL};
    const char *name = NULL, *password = NULL;
    if (sl_http_only_keys(root, keys, &err) ||
        sl_http_get_string(root, "name", &name, 64, 0, &err) ||
        sl_http_get_string(root, "password", &password, 1024, 0, &err)) {
        cJSON_Delete(root);
        return sl_http_fail(req, &err);
    }
    if (!name || !password) {
        cJSON_Delete(root);
        return sl_http_error(req, 400, "invalid", name ? "password" : "name",
                             "name and password are required");
    }
    sl_db *db = sl_http_db(req);
    int64_t wait = 0, now = (int64_t)time(NULL);
    int by_account = 0;
    char net[96];
    sl_http_login_network(req->ip, net, sizeof net);
    if (sl_db_login_attempt(db, name, net, now, &login_policy, &wait, &by_account, &err) != SL_OK) {
        cJSON_Delete(root);
        if (err.code == SL_DB_EFULL || err.code == SL_DB_EIO) /* say why a login writes */
            return sl_http_error(req, err.code == SL_DB_EFULL ? 507 : 503,
                                 err.code == SL_DB_EFULL ? "insufficient_storage" : "storage_error",
                                 "",
                                 "cannot log in now: each attempt is recorded first (the "
                                 "failed-login throttle): %s",
                                 err.message);
        return sl_http_fail(req, &err);
    }
    if (wait > 0) {
        cJSON_Delete(root);
        if (by_account)
            return sl_http_error(req, 429, "too_many_requests", "",
                                 "too many failed logins for this account: try again in %lld s",
                                 (long long)wait);
        return sl_http_error(req, 429, "too_many_requests", "",
                             "too many failed logins from this network (%s): try again in %lld s",
                             net, (long long)wait);
    }
    sl_db_user u;
    int ret = sl_db_user_login(db, name, password, &u, &err);
    if (ret == SL_OK) { /* the attempt was counted as a failure in advance */
        sl_error nerr;
        if (sl_db_login_succeeded(db, name, net, &nerr) != SL_OK) {
            cJSON_Delete(root);
            return sl_http_fail(req, &nerr);
        }
    }
    cJSON_Delete(root);
    if (ret == SL_DB_EAUTH)
        return sl_http_error(req, 401, "unauthorized", "password", "wrong user name or password");
    if (ret != SL_OK)
        return sl_http_fail(req, &err);
    char secret[SL_DB_SECRET_LEN], csrf[SL_DB_SECRET_LEN];
    ret = sl_db_begin(db, &err);
    if (ret == SL_OK)
        ret = sl_db_session_create(db, u.id, SL_HTTP_SESSION_TTL, secret, csrf, &err);
    if (sl_db_audit_end(db, ret, u.id, "login", "user", u.id, NULL, &err) != SL_OK)
        return sl_http_fail(req, &err);
    req->user = u;
    req->auth = SL_AUTH_SESSION;
    req->role = role_of(u.role);
    snprintf(req->resp.cookie[0], sizeof req->resp.cookie[0],
             COOKIE "=%s; Path=/; HttpOnly; SameSite=Strict; Max-Age=%d%s", secret,
             SL_HTTP_SESSION_TTL, sl_http_secure_cookies(req->srv) ? "; Secure" : "");
    cJSON *o = me_json(req, csrf);
    char cookie[256];
    memcpy(cookie, req->resp.cookie[0], sizeof cookie);
    sl_http_json(req, 200, o);
    memcpy(req->resp.cookie[0], cookie, sizeof cookie);
    return 0;
}

int sl_http_logout(sl_http_req *req) {
    if (req->session[0]) {
        sl_error err;
        if (sl_db_session_delete(sl_http_db(req), req->session, &err) != SL_OK)
            return sl_http_fail(req, &err);
    }
    sl_http_no_content(req);
    snprintf(req->resp.cookie[0], sizeof req->resp.cookie[0],
             COOKIE "=; Path=/; HttpOnly; SameSite=Strict; Max-Age=0");
    return 0;
}
