/* sql_pg.c: the PostgreSQL back end of sql.h, on libpq. Each statement is
 * one PQexecParams with text results (bytea decoded with PQunescapeBytea)
 * and holds its own result; "?" and ":name" placeholders are rewritten to
 * $1, $2 ... outside literals, quoted identifiers and comments ("?NNN"
 * keeps its number, as in SQLite); parameter
 * types come from the bound values. begin_write takes a transaction-level
 * advisory lock so that writers serialize as they do on SQLite. Built only
 * with libpq (SL_HAVE_LIBPQ). */
#ifdef SL_HAVE_LIBPQ
#include <ctype.h>
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <libpq-fe.h>

#include "sql_driver.h"

/* type OIDs of pg_type.h (not installed by libpq-dev) */
#define OID_BOOL 16
#define OID_BYTEA 17
#define OID_INT8 20
#define OID_INT2 21
#define OID_INT4 23
#define OID_TEXT 25
#define OID_OID 26
#define OID_FLOAT4 700
#define OID_FLOAT8 701
#define OID_NUMERIC 1700

/* the key of the advisory lock every writer takes (per database): "strk" */
#define WRITE_LOCK_KEY "1937011307"

typedef struct pg_conn {
    struct sl_sql base;
    PGconn *pg;
    char msg[512];
    char code[8];
    int64_t changes;
    int tx; /* 1 from a successful begin_* to its commit or rollback */
    unsigned gen;      /* +1 on each reconnection (prepared statements gone) */
    unsigned next_id;  /* names of prepared statements: sl1, sl2 ... */
    /* A read transaction's BEGIN is not sent by begin_read: it goes with
     * its first statement, in one pipeline (read_pending until then); its
     * ROLLBACK is sent without waiting, its answer read before the next
     * command (end_pending). tx_read: the open transaction is a read. */
    int read_pending, end_pending, tx_read;
    /* libpq's pipeline mode: what was sent, in order, whose results are
     * not read yet (pipe_collect reads them all in one round trip) */
    struct pipe_item *pipe;
    int npipe, cap_pipe;
    char pipe_msg[512]; /* the first failure in the pipeline, for the statements it aborted */
    char pipe_code[8];
} pg_conn;

enum { PI_BEGIN, PI_PREPARE, PI_EXEC, PI_OTHER };
struct pipe_item {
    int kind;
    struct pg_stmt *st; /* PI_PREPARE, PI_EXEC */
};

typedef struct pg_param {
    Oid type;
    char *value; /* NULL: SQL NULL or not bound */
    int length;
    int format; /* 0 text, 1 binary (bytea) */
} pg_param;

typedef struct pg_stmt {
    struct sl_sql_stmt base;
    int queued; /* 1 sent in the connection's pipeline, result not read yet;
                 * 2 its result read into res by pipe_collect, not stepped yet */
    char *sql;    /* rewritten with $n */
    size_t *at;   /* [nat]: where each $n of sql starts */
    int nat, cap_at;
    int nparam;
    char **names; /* [nparam]: ":name" of each parameter, NULL for "?" */
    pg_param *params;
    PGresult *res;
    int ran, row, nrow, ncol;
    char **decoded; /* [ncol]: this row's bytea values, NUL-terminated */
    size_t *decoded_len;
    /* from its second run a statement is prepared on the server (parsed
     * and planned once): under name, for the parameter types and NULLs
     * (which are in the text; (Oid)-1) of prep_types, on connection
     * generation gen */
    int runs, prepared;
    unsigned gen;
    char name[16];
    Oid *prep_types;
} pg_stmt;

static pg_conn *conn_of(sl_sql *c) { return (pg_conn *)c; }
static pg_stmt *stmt_of(sl_sql_stmt *st) { return (pg_stmt *)st; }

/* Copy a libpq message without its trailing newline. */
static void set_msg(pg_conn *c, const char *code, const char *fmt, const char *a,
                    const char *b) {
    snprintf(c->msg, sizeof c->msg, fmt, a, b ? b : "");
    size_t n = strlen(c->msg);
    while (n && (c->msg[n - 1] == '\n' || c->msg[n - 1] == ' '))
        c->msg[--n] = '\0';
    snprintf(c->code, sizeof c->code, "%s", code ? code : "");
}

/* The sql.h code of a failed result: class 23 (integrity) -> CONSTRAINT,
 * serialization failure, deadlock and lock_not_available -> BUSY, 53200
 * out_of_memory -> NOMEM, 53100 disk_full -> FULL, class 58 (system and
 * I/O errors) -> IOERR. */
static int code_of_state(const char *state) {
    if (!state || !*state)
        return SL_SQL_ERROR;
    if (!strncmp(state, "23", 2))
        return SL_SQL_CONSTRAINT;
    if (!strcmp(state, "40001") || !strcmp(state, "40P01") || !strcmp(state, "55P03"))
        return SL_SQL_BUSY;
    if (!strcmp(state, "53200"))
        return SL_SQL_NOMEM;
    if (!strcmp(state, "53100")) /* disk_full */
        return SL_SQL_FULL;
    if (!strncmp(state, "58", 2)) /* system_error, io_error, undefined_file ... */
        return SL_SQL_IOERR;
    return SL_SQL_ERROR;
}

/* Record the error of res (or of the connection when res is NULL). */
static int fail_result(pg_conn *c, const PGresult *res) {
    const char *state = res ? PQresultErrorField(res, PG_DIAG_SQLSTATE) : NULL;
    const char *m = res ? PQresultErrorMessage(res) : "";
    if (!m || !*m)
        m = PQerrorMessage(c->pg);
    set_msg(c, state, "%s%s", m && *m ? m : "PostgreSQL failed without a message", NULL);
    return code_of_state(state);
}

static int result_ok(pg_conn *c, PGresult *res) {
    ExecStatusType s = res ? PQresultStatus(res) : PGRES_FATAL_ERROR;
    if (s == PGRES_COMMAND_OK || s == PGRES_TUPLES_OK)
        return SL_SQL_OK;
    return fail_result(c, res);
}

/* ---- connection ---------------------------------------------------------- */

/* url with the password of "user:password@" and of "password=" masked */
static void mask_url(const char *url, char *out, size_t n) {
    snprintf(out, n, "%s", url);
    char *scheme = strstr(out, "://");
    if (scheme) {
        char *auth = scheme + 3;
        char *at = strchr(auth, '@');
        char *slash = strchr(auth, '/');
        char *colon = strchr(auth, ':');
        if (at && (!slash || at < slash) && colon && colon < at) {
            char rest[512];
            snprintf(rest, sizeof rest, "%s", at);
            snprintf(colon, n - (size_t)(colon - out), ":***%s", rest);
        }
    }
    char *pw = strstr(out, "password=");
    if (pw) {
        char *end = pw + 9;
        while (*end && *end != '&' && *end != ' ')
            end++;
        char rest[512];
        snprintf(rest, sizeof rest, "%s", end);
        snprintf(pw + 9, n - (size_t)(pw + 9 - out), "***%s", rest);
    }
}

static const struct sl_sql_driver pg_driver;

/* UTF-8 text, UTC times, doubles printed so that they read back bit-exactly
 * (PostgreSQL >= 12: shortest exact form for any value > 0; older servers:
 * 17 significant digits), hex bytea; no statement timeout (a writer waits
 * for the writer lock as long as it takes). */
#define SESSION_SETUP                                                                              \
    "SET client_encoding = 'UTF8'; SET timezone = 'UTC'; SET extra_float_digits = 3;"              \
    " SET bytea_output = 'hex'; SET statement_timeout = 0"

/* A connection the server closed (a restart, pg_terminate_backend) is
 * opened again before the next statement outside a transaction: the
 * statement that met the closed connection failed, the next one works.
 * Inside a transaction it stays closed (every statement fails) until the
 * caller's commit or rollback, so no half of one is run as autocommits. */
static void drain_end(pg_conn *c);
static void reconnect_if_lost(pg_conn *c) {
    drain_end(c);
    if ((c->tx && !c->read_pending) || c->npipe || PQstatus(c->pg) != CONNECTION_BAD)
        return;
    PQreset(c->pg);
    c->gen++;
    if (PQstatus(c->pg) != CONNECTION_OK)
        return;
    PGresult *res = PQexec(c->pg, SESSION_SETUP);
    PQclear(res);
}

/* NOTICEs ("relation ... already exists, skipping") are not errors: they are
 * not printed on stderr as libpq does by default */
static void ignore_notice(void *arg, const char *message) {
    (void)arg;
    (void)message;
}

int sl_sql_pg_open(sl_sql **out, const char *url, sl_error *err) {
    *out = NULL;
    char shown[512];
    mask_url(url, shown, sizeof shown);
    pg_conn *c = calloc(1, sizeof *c);
    if (!c)
        return sl_error_set(err, SL_ENOMEM, "db", "out of memory opening %s", shown);
    c->base.drv = &pg_driver;
    c->pg = PQconnectdb(url);
    if (!c->pg || PQstatus(c->pg) != CONNECTION_OK) {
        char m[256];
        snprintf(m, sizeof m, "%s", c->pg ? PQerrorMessage(c->pg) : "out of memory");
        size_t k = strlen(m);
        while (k && (m[k - 1] == '\n' || m[k - 1] == ' '))
            m[--k] = '\0';
        PQfinish(c->pg);
        free(c);
        return sl_error_set(err, SL_EIO, "db",
                            "cannot connect to %s: %s (a password comes from PGPASSWORD or "
                            "~/.pgpass)",
                            shown, m);
    }
    PQsetNoticeProcessor(c->pg, ignore_notice, NULL);
    PGresult *res = PQexec(c->pg, SESSION_SETUP);
    if (result_ok(c, res) != SL_SQL_OK) {
        PQclear(res);
        sl_error_set(err, SL_EIO, "db", "cannot set up the session on %s: %s", shown, c->msg);
        PQfinish(c->pg);
        free(c);
        return SL_EIO;
    }
    PQclear(res);
    *out = &c->base;
    return SL_OK;
}

static void pg_close(sl_sql *s) {
    pg_conn *c = conn_of(s);
    PQfinish(c->pg);
    free(c->pipe);
    free(c);
}

static const char *pg_errmsg(sl_sql *s) { return conn_of(s)->msg; }
static const char *pg_errcode(sl_sql *s) { return conn_of(s)->code; }

static void note_changes(pg_conn *c, PGresult *res) {
    const char *status = PQcmdStatus(res);
    if (!strncmp(status, "INSERT", 6) || !strncmp(status, "UPDATE", 6) ||
        !strncmp(status, "DELETE", 6) || !strncmp(status, "MERGE", 5)) {
        const char *n = PQcmdTuples(res);
        c->changes = n && *n ? strtoll(n, NULL, 10) : 0;
    }
}

#define READ_BEGIN "BEGIN ISOLATION LEVEL REPEATABLE READ, READ ONLY"

/* ---- pipeline ------------------------------------------------------------ */

/* The answer of an asynchronous ROLLBACK, read (and dropped) before the
 * connection's next command. */
static void drain_end(pg_conn *c) {
    if (!c->end_pending)
        return;
    c->end_pending = 0;
    (void)PQconsumeInput(c->pg); /* mostly there by now: read without a poll first */
    PGresult *r;
    while ((r = PQgetResult(c->pg)))
        PQclear(r);
}

static int pipe_enter(pg_conn *c) {
    drain_end(c);
    if (PQpipelineStatus(c->pg) != PQ_PIPELINE_OFF)
        return SL_SQL_OK;
    if (!PQenterPipelineMode(c->pg)) {
        set_msg(c, "", "cannot enter libpq's pipeline mode: %s", PQerrorMessage(c->pg), NULL);
        return SL_SQL_ERROR;
    }
    c->pipe_msg[0] = c->pipe_code[0] = '\0';
    return SL_SQL_OK;
}

static int pipe_push(pg_conn *c, int kind, struct pg_stmt *st) {
    if (c->npipe == c->cap_pipe) {
        int cap = c->cap_pipe ? 2 * c->cap_pipe : 8;
        struct pipe_item *more = realloc(c->pipe, (size_t)cap * sizeof *more);
        if (!more) {
            set_msg(c, "", "%s", "out of memory sending a statement", NULL);
            return SL_SQL_NOMEM;
        }
        c->pipe = more;
        c->cap_pipe = cap;
    }
    c->pipe[c->npipe++] = (struct pipe_item){kind, st};
    return SL_SQL_OK;
}

/* The pending read transaction's BEGIN, first in the pipeline. */
static int send_begin(pg_conn *c) {
    if (!c->read_pending)
        return SL_SQL_OK;
    c->read_pending = 0;
    if (!PQsendQueryParams(c->pg, READ_BEGIN, 0, NULL, NULL, NULL, NULL, 0))
        return fail_result(c, NULL);
    return pipe_push(c, PI_BEGIN, NULL);
}

/* Send the pipeline's sync and read every result in order: a statement's
 * into its st->res (an aborted one keeps its PGRES_PIPELINE_ABORTED), the
 * first failure's message into pipe_msg. Then out of pipeline mode. */
static int pipe_collect(pg_conn *c) {
    if (PQpipelineStatus(c->pg) == PQ_PIPELINE_OFF)
        return SL_SQL_OK;
    int rc = SL_SQL_OK, lost = !PQpipelineSync(c->pg);
    if (lost)
        rc = fail_result(c, NULL);
    for (int k = 0; k < c->npipe; k++) {
        struct pipe_item *it = &c->pipe[k];
        PGresult *res = lost ? NULL : PQgetResult(c->pg);
        if (res) { /* then the NULL that ends this command's results */
            PGresult *more;
            while ((more = PQgetResult(c->pg)))
                PQclear(more);
        } else if (!lost) {
            lost = 1;
            rc = fail_result(c, NULL);
        }
        ExecStatusType s = res ? PQresultStatus(res) : PGRES_FATAL_ERROR;
        int failed = s != PGRES_COMMAND_OK && s != PGRES_TUPLES_OK;
        if (failed && s != PGRES_PIPELINE_ABORTED && !c->pipe_msg[0]) {
            char msg[sizeof c->msg], code[sizeof c->code];
            memcpy(msg, c->msg, sizeof msg); /* the connection's last message stays */
            memcpy(code, c->code, sizeof code);
            fail_result(c, res);
            memcpy(c->pipe_msg, c->msg, sizeof c->pipe_msg);
            memcpy(c->pipe_code, c->code, sizeof c->pipe_code);
            memcpy(c->msg, msg, sizeof msg);
            memcpy(c->code, code, sizeof code);
        }
        if (it->kind == PI_EXEC) {
            it->st->res = res;
            it->st->queued = 2;
            continue;
        }
        if (it->kind == PI_PREPARE && failed)
            it->st->prepared = 0;
        PQclear(res);
    }
    c->npipe = 0;
    if (!lost) {
        PGresult *r;
        while ((r = PQgetResult(c->pg))) { /* the sync's result */
            ExecStatusType s = PQresultStatus(r);
            PQclear(r);
            if (s == PGRES_PIPELINE_SYNC)
                break;
        }
    }
    for (int tries = 0; !PQexitPipelineMode(c->pg) && tries < 4; tries++) {
        PGresult *r = PQgetResult(c->pg);
        PQclear(r);
    }
    return rc;
}

/* Before a command outside the pipeline: the pipeline read, a pending
 * read transaction's BEGIN sent. */
static int quiesce(pg_conn *c) {
    drain_end(c);
    int rc = c->npipe ? pipe_collect(c) : SL_SQL_OK;
    if (rc == SL_SQL_OK && c->read_pending) {
        c->read_pending = 0;
        PGresult *res = PQexec(c->pg, READ_BEGIN);
        rc = result_ok(c, res);
        PQclear(res);
    }
    return rc;
}

static int pg_exec(sl_sql *s, const char *sql) {
    pg_conn *c = conn_of(s);
    reconnect_if_lost(c);
    int rc0 = quiesce(c);
    if (rc0 != SL_SQL_OK)
        return rc0;
    PGresult *res = PQexec(c->pg, sql);
    int rc = result_ok(c, res);
    if (rc == SL_SQL_OK)
        note_changes(c, res);
    PQclear(res);
    return rc;
}

/* a BEGIN that failed half-way (the lock's wait cancelled) leaves no
 * transaction open behind it */
static int begin(sl_sql *s, const char *sql) {
    conn_of(s)->tx_read = 0;
    int rc = pg_exec(s, sql);
    if (rc != SL_SQL_OK && PQtransactionStatus(conn_of(s)->pg) != PQTRANS_IDLE) {
        PGresult *res = PQexec(conn_of(s)->pg, "ROLLBACK");
        PQclear(res);
    }
    conn_of(s)->tx = rc == SL_SQL_OK;
    return rc;
}
static int pg_begin_write(sl_sql *s) {
    return begin(s, "BEGIN; SELECT pg_advisory_xact_lock(" WRITE_LOCK_KEY ")");
}
/* sent with the first statement of the transaction (send_begin) */
static int pg_begin_read(sl_sql *s) {
    pg_conn *c = conn_of(s);
    c->read_pending = c->tx = c->tx_read = 1;
    return SL_SQL_OK;
}
static int pg_commit(sl_sql *s) {
    pg_conn *c = conn_of(s);
    int rc0 = c->npipe ? pipe_collect(c) : SL_SQL_OK;
    if (c->read_pending) { /* nothing was sent: nothing to end */
        c->read_pending = c->tx = 0;
        return rc0;
    }
    drain_end(c);
    c->tx = 0;
    PGresult *res = PQexec(c->pg, "COMMIT");
    int rc = result_ok(c, res);
    /* COMMIT of a failed transaction answers ROLLBACK: nothing was stored */
    if (rc == SL_SQL_OK && !strcmp(PQcmdStatus(res), "ROLLBACK")) {
        set_msg(c, "25P02", "%s", "the transaction had failed and was rolled back", NULL);
        rc = SL_SQL_ERROR;
    }
    PQclear(res);
    return rc;
}
/* A read's ROLLBACK is not waited for: nothing of it can fail that the
 * caller could act on, and the next command reads its answer first. */
static int pg_rollback(sl_sql *s) {
    pg_conn *c = conn_of(s);
    if (c->npipe)
        (void)pipe_collect(c);
    if (c->read_pending) {
        c->read_pending = c->tx = 0;
        return SL_SQL_OK;
    }
    if (c->tx && c->tx_read && !c->end_pending && PQstatus(c->pg) == CONNECTION_OK &&
        PQsendQuery(c->pg, "ROLLBACK")) {
        c->end_pending = 1;
        c->tx = 0;
        return SL_SQL_OK;
    }
    int rc = pg_exec(s, "ROLLBACK");
    c->tx = 0;
    return rc;
}
static int pg_in_transaction(sl_sql *s) {
    pg_conn *c = conn_of(s);
    if (c->read_pending || c->end_pending || c->npipe)
        return c->tx; /* libpq's own status says a command is under way */
    PGTransactionStatusType t = PQtransactionStatus(conn_of(s)->pg);
    return conn_of(s)->tx || t == PQTRANS_INTRANS || t == PQTRANS_INERROR || t == PQTRANS_ACTIVE;
}

static int64_t pg_changes(sl_sql *s) { return conn_of(s)->changes; }

/* ---- statements ---------------------------------------------------------- */

static int ident_char(int ch) { return isalnum(ch) || ch == '_' || (ch & 0x80); }

/* Rewrite the placeholders of sql into st (sql, nparam, names). Text inside
 * '...' (with '' inside, and E'...' with backslash escapes), "..."
 * identifiers, -- comments and nested / * * / comments is copied as it is;
 * "::" casts are not parameters. */
static int rewrite(pg_stmt *st, const char *sql) {
    size_t len = strlen(sql);
    /* each placeholder of at least one character becomes at most "$" and 10
     * digits */
    size_t size = len * 11 + 1;
    st->sql = malloc(size);
    size_t cap = 8;
    st->names = calloc(cap, sizeof *st->names);
    if (!st->sql || !st->names)
        return SL_SQL_NOMEM;
    char *o = st->sql;
    const char *p = sql;
    while (*p) {
        if (*p == '\'' || *p == '"') {
            char q = *p;
            int backslash = q == '\'' && p > sql && (p[-1] == 'E' || p[-1] == 'e') &&
                            (p - 1 == sql || !ident_char((unsigned char)p[-2]));
            *o++ = *p++;
            while (*p) {
                if (backslash && *p == '\\' && p[1]) {
                    *o++ = *p++;
                    *o++ = *p++;
                    continue;
                }
                if (*p == q) {
                    *o++ = *p++;
                    if (*p == q) { /* doubled quote inside */
                        *o++ = *p++;
                        continue;
                    }
                    break;
                }
                *o++ = *p++;
            }
            continue;
        }
        if (p[0] == '-' && p[1] == '-') {
            while (*p && *p != '\n')
                *o++ = *p++;
            continue;
        }
        if (p[0] == '/' && p[1] == '*') {
            int depth = 0;
            while (*p) {
                if (p[0] == '/' && p[1] == '*') {
                    depth++;
                    *o++ = *p++;
                    *o++ = *p++;
                } else if (p[0] == '*' && p[1] == '/') {
                    depth--;
                    *o++ = *p++;
                    *o++ = *p++;
                    if (!depth)
                        break;
                } else {
                    *o++ = *p++;
                }
            }
            continue;
        }
        if (p[0] == ':' && p[1] == ':') { /* cast */
            *o++ = *p++;
            *o++ = *p++;
            continue;
        }
        int named = p[0] == ':' && (isalpha((unsigned char)p[1]) || p[1] == '_');
        if (p[0] == '?' || named) {
            char *name = NULL;
            int index = 0;
            if (named) { /* ":name": the index of its first use, or the next one */
                const char *e = p + 1;
                while (ident_char((unsigned char)*e))
                    e++;
                size_t n = (size_t)(e - p);
                for (int i = 0; i < st->nparam && !index; i++)
                    if (st->names[i] && strlen(st->names[i]) == n && !strncmp(st->names[i], p, n))
                        index = i + 1;
                if (!index) {
                    if (!(name = strndup(p, n)))
                        return SL_SQL_NOMEM;
                    index = st->nparam + 1;
                }
                p = e;
            } else if (isdigit((unsigned char)p[1])) { /* "?NNN": that index */
                long v = 0;
                p++;
                while (isdigit((unsigned char)*p) && v <= 32766)
                    v = v * 10 + (*p++ - '0');
                if (v < 1 || v > 32766)
                    return SL_SQL_RANGE;
                index = (int)v;
            } else { /* "?": one more than the largest so far (SQLite's rule) */
                p++;
                index = st->nparam + 1;
            }
            while ((size_t)index > cap) {
                char **more = realloc(st->names, 2 * cap * sizeof *more);
                if (!more) {
                    free(name);
                    return SL_SQL_NOMEM;
                }
                memset(more + cap, 0, cap * sizeof *more);
                st->names = more;
                cap *= 2;
            }
            if (name)
                st->names[index - 1] = name;
            if (index > st->nparam)
                st->nparam = index;
            if (st->nat == st->cap_at) {
                int more_cap = st->cap_at ? 2 * st->cap_at : 8;
                size_t *more = realloc(st->at, (size_t)more_cap * sizeof *more);
                if (!more)
                    return SL_SQL_NOMEM;
                st->at = more;
                st->cap_at = more_cap;
            }
            st->at[st->nat++] = (size_t)(o - st->sql);
            o += snprintf(o, size - (size_t)(o - st->sql), "$%d", index);
            continue;
        }
        *o++ = *p++;
    }
    *o = '\0';
    return SL_SQL_OK;
}

static void free_params(pg_stmt *st) {
    for (int i = 0; i < st->nparam; i++) {
        free(st->params[i].value);
        st->params[i] = (pg_param){0};
    }
}

static void free_row(pg_stmt *st) {
    if (!st->decoded)
        return;
    for (int i = 0; i < st->ncol; i++) {
        free(st->decoded[i]);
        st->decoded[i] = NULL;
    }
}

static void free_result(pg_stmt *st) {
    free_row(st);
    free(st->decoded);
    free(st->decoded_len);
    st->decoded = NULL;
    st->decoded_len = NULL;
    PQclear(st->res);
    st->res = NULL;
    st->ran = st->queued = 0;
    st->row = -1;
    st->nrow = st->ncol = 0;
}

static void pg_finalize(sl_sql_stmt *s) {
    pg_stmt *st = stmt_of(s);
    pg_conn *c = conn_of(s->conn);
    drain_end(c);
    if (c->npipe)
        (void)pipe_collect(c);
    if (st->prepared && st->gen == c->gen && PQstatus(c->pg) == CONNECTION_OK) {
        /* in a failed transaction this is refused: the statement then stays
         * on the server until the connection closes, which is harmless */
        char sql[32];
        snprintf(sql, sizeof sql, "DEALLOCATE %s", st->name);
        PQclear(PQexec(c->pg, sql));
    }
    free(st->prep_types);
    free_result(st);
    if (st->params)
        free_params(st);
    for (int i = 0; i < st->nparam; i++)
        free(st->names[i]);
    free(st->names);
    free(st->params);
    free(st->sql);
    free(st->at);
    free(st);
}

static int pg_prepare(sl_sql *s, const char *sql, sl_sql_stmt **out) {
    *out = NULL;
    pg_conn *c = conn_of(s);
    pg_stmt *st = calloc(1, sizeof *st);
    if (!st) {
        set_msg(c, "", "%s", "out of memory preparing a statement", NULL);
        return SL_SQL_NOMEM;
    }
    st->base.drv = &pg_driver;
    st->base.conn = s;
    st->row = -1;
    int rc = rewrite(st, sql);
    if (rc == SL_SQL_OK && st->nparam) {
        st->params = calloc((size_t)st->nparam, sizeof *st->params);
        if (!st->params)
            rc = SL_SQL_NOMEM;
    }
    if (rc != SL_SQL_OK) {
        set_msg(c, "",
                rc == SL_SQL_RANGE ? "%s: a ?NNN placeholder out of 1..32766"
                                   : "%s: out of memory preparing it",
                sql, NULL);
        pg_finalize(&st->base);
        return rc;
    }
    *out = &st->base;
    return SL_SQL_OK;
}

static void pg_reset(sl_sql_stmt *s) {
    pg_stmt *st = stmt_of(s);
    if (st->queued == 1) /* sent, never stepped: its result is read and dropped */
        (void)pipe_collect(conn_of(s->conn));
    free_result(st);
    if (st->params)
        free_params(st);
}

static int pg_param_count(sl_sql_stmt *s) { return stmt_of(s)->nparam; }

static int pg_param_index(sl_sql_stmt *s, const char *name) {
    pg_stmt *st = stmt_of(s);
    for (int i = 0; i < st->nparam; i++)
        if (st->names[i] && !strcmp(st->names[i], name))
            return i + 1;
    return 0;
}

/* Set parameter i to a copy of n bytes of p (p NULL: SQL NULL). */
static int bind(sl_sql_stmt *s, int i, Oid type, const void *p, size_t n, int format) {
    pg_stmt *st = stmt_of(s);
    pg_conn *c = conn_of(s->conn);
    if (i < 1 || i > st->nparam) {
        snprintf(c->msg, sizeof c->msg, "parameter %d out of range (the statement has %d)", i,
                 st->nparam);
        c->code[0] = '\0';
        return SL_SQL_RANGE;
    }
    if (n > (size_t)INT32_MAX) {
        set_msg(c, "", "%s", "a value over 2 GiB cannot be bound", NULL);
        return SL_SQL_RANGE;
    }
    char *copy = NULL;
    if (p) {
        if (!(copy = malloc(n + 1))) {
            set_msg(c, "", "%s", "out of memory binding a value", NULL);
            return SL_SQL_NOMEM;
        }
        memcpy(copy, p, n);
        copy[n] = '\0';
    }
    pg_param *pp = &st->params[i - 1];
    free(pp->value);
    *pp = (pg_param){.type = type, .value = copy, .length = (int)n, .format = format};
    return SL_SQL_OK;
}

static int pg_bind_int64(sl_sql_stmt *s, int i, int64_t v) {
    char buf[24];
    int n = snprintf(buf, sizeof buf, "%" PRId64, v);
    return bind(s, i, OID_INT8, buf, (size_t)n, 0);
}

static int pg_bind_double(sl_sql_stmt *s, int i, double v) {
    if (!isfinite(v)) {
        pg_conn *c = conn_of(s->conn);
        set_msg(c, "", "%s", "NaN and infinity are not stored: bind NULL instead", NULL);
        return SL_SQL_RANGE;
    }
    char buf[32];
    int n = snprintf(buf, sizeof buf, "%.17g", v);
    return bind(s, i, OID_FLOAT8, buf, (size_t)n, 0);
}

static int pg_bind_text(sl_sql_stmt *s, int i, const char *t, size_t n) {
    if (!t)
        return bind(s, i, 0, NULL, 0, 0);
    if (memchr(t, '\0', n)) {
        pg_conn *c = conn_of(s->conn);
        set_msg(c, "", "%s", "text with a NUL byte cannot be stored: bind a blob", NULL);
        return SL_SQL_RANGE;
    }
    return bind(s, i, OID_TEXT, t, n, 0);
}

static int pg_bind_blob(sl_sql_stmt *s, int i, const void *p, size_t n) {
    static const char empty[1];
    return bind(s, i, OID_BYTEA, p ? p : empty, n, 1);
}

static int pg_bind_null(sl_sql_stmt *s, int i) { return bind(s, i, 0, NULL, 0, 0); }

/* Run st: synchronously (its result in st->res, st->ran set), or, with
 * pipelined, only sent in the connection's pipeline (st->queued set; its
 * result is read by pipe_collect). Prepared on the server from the second
 * run (in the same round trip when pipelined). */
static int run(pg_conn *c, pg_stmt *st, int pipelined) {
    int np = st->nparam;
    Oid types[np ? np : 1];
    const char *values[np ? np : 1];
    int lengths[np ? np : 1], formats[np ? np : 1];
    for (int i = 0; i < np; i++) {
        types[i] = st->params[i].type;
        values[i] = st->params[i].value;
        lengths[i] = st->params[i].length;
        formats[i] = st->params[i].format;
    }
    /* A NULL is sent as the literal NULL in the text: PostgreSQL cannot
     * infer the type of a NULL parameter used only as "$1 IS NULL"
     * (42P18), while the literal takes its type from where it stands.
     * The parameter, now unused, is declared text. */
    char *text = st->sql;
    int nulls = 0;
    for (int i = 0; i < np; i++)
        if (!values[i]) {
            types[i] = OID_TEXT;
            nulls++;
        }
    if (nulls) {
        size_t len = strlen(st->sql);
        if (!(text = malloc(len + 4 * (size_t)st->nat + 1))) {
            set_msg(c, "", "%s", "out of memory running a statement", NULL);
            return SL_SQL_NOMEM;
        }
        char *o = text;
        size_t from = 0;
        for (int k = 0; k < st->nat; k++) {
            const char *d = st->sql + st->at[k];
            int index = (int)strtol(d + 1, NULL, 10);
            if (values[index - 1])
                continue;
            memcpy(o, st->sql + from, st->at[k] - from);
            o += st->at[k] - from;
            memcpy(o, "NULL", 4);
            o += 4;
            from = st->at[k] + 1 + strspn(d + 1, "0123456789");
        }
        memcpy(o, st->sql + from, len - from + 1);
    }
    if (!c->npipe)
        reconnect_if_lost(c);
    int rc = SL_SQL_OK;
    /* what the prepared text and types depend on: each parameter's
     * type, and whether it is NULL (then a literal in the text) */
    Oid sig[np ? np : 1];
    for (int i = 0; i < np; i++)
        sig[i] = values[i] ? types[i] : (Oid)-1;
    if (pipelined && (rc = pipe_enter(c)) == SL_SQL_OK)
        rc = send_begin(c);
    if (rc == SL_SQL_OK && st->prepared &&
        (st->gen != c->gen || (np && memcmp(st->prep_types, sig, (size_t)np * sizeof *sig)))) {
        if (st->gen == c->gen) { /* other types or NULLs: prepared again */
            char sql[32];
            snprintf(sql, sizeof sql, "DEALLOCATE %s", st->name);
            if (!pipelined)
                PQclear(PQexec(c->pg, sql));
            else if (!PQsendQueryParams(c->pg, sql, 0, NULL, NULL, NULL, NULL, 0))
                rc = fail_result(c, NULL);
            else
                rc = pipe_push(c, PI_OTHER, NULL);
        }
        st->prepared = 0;
    }
    if (rc == SL_SQL_OK && !st->prepared && ++st->runs >= 2 &&
        (st->prep_types || !np || (st->prep_types = malloc((size_t)np * sizeof *types)))) {
        snprintf(st->name, sizeof st->name, "sl%u", ++c->next_id);
        if (pipelined) { /* taken as prepared; pipe_collect undoes it if it failed */
            if (!PQsendPrepare(c->pg, st->name, text, np, types))
                rc = fail_result(c, NULL);
            else
                rc = pipe_push(c, PI_PREPARE, st);
        } else {
            PGresult *pr = PQprepare(c->pg, st->name, text, np, types);
            rc = result_ok(c, pr);
            PQclear(pr);
        }
        if (rc == SL_SQL_OK) {
            st->prepared = 1;
            st->gen = c->gen;
            if (np)
                memcpy(st->prep_types, sig, (size_t)np * sizeof *sig);
        }
    }
    if (pipelined && rc == SL_SQL_OK) {
        int sent = st->prepared
                       ? PQsendQueryPrepared(c->pg, st->name, np, values, lengths, formats, 0)
                       : PQsendQueryParams(c->pg, text, np, types, values, lengths, formats, 0);
        rc = sent ? pipe_push(c, PI_EXEC, st) : fail_result(c, NULL);
        if (rc == SL_SQL_OK)
            st->queued = 1;
    } else if (!pipelined) {
        if (rc != SL_SQL_OK)
            st->res = NULL;
        else if (st->prepared)
            st->res = PQexecPrepared(c->pg, st->name, np, values, lengths, formats, 0);
        else
            st->res = PQexecParams(c->pg, text, np, types, values, lengths, formats, 0);
        st->ran = 1;
    }
    if (text != st->sql)
        free(text);
    return rc;
}

static int pg_send(sl_sql_stmt *s) {
    pg_stmt *st = stmt_of(s);
    if (st->ran || st->queued)
        return SL_SQL_OK; /* sent already: its result is read by step */
    int rc = run(conn_of(s->conn), st, 1);
    if (rc != SL_SQL_OK)
        st->ran = 1; /* its step answers DONE, as after any failed run */
    return rc;
}

static int pg_step(sl_sql_stmt *s) {
    pg_stmt *st = stmt_of(s);
    pg_conn *c = conn_of(s->conn);
    if (!st->ran) {
        int rc = SL_SQL_OK;
        if (!st->queued) /* in the pipeline if something waits there (a BEGIN, statements) */
            rc = run(c, st, c->read_pending || c->npipe);
        if (rc == SL_SQL_OK && st->queued == 1)
            rc = pipe_collect(c);
        st->queued = 0;
        st->ran = 1;
        if (rc == SL_SQL_OK && st->res && PQresultStatus(st->res) == PGRES_PIPELINE_ABORTED) {
            set_msg(c, c->pipe_code, "not run, a statement sent before it failed: %s",
                    c->pipe_msg, NULL);
            rc = code_of_state(c->pipe_code);
            if (rc == SL_SQL_OK)
                rc = SL_SQL_ERROR;
        } else if (rc == SL_SQL_OK) {
            rc = result_ok(c, st->res);
        }
        if (rc != SL_SQL_OK) {
            PQclear(st->res);
            st->res = NULL;
            return rc;
        }
        note_changes(c, st->res);
        st->nrow = PQntuples(st->res);
        st->ncol = PQnfields(st->res);
        if (st->ncol) {
            st->decoded = calloc((size_t)st->ncol, sizeof *st->decoded);
            st->decoded_len = calloc((size_t)st->ncol, sizeof *st->decoded_len);
            if (!st->decoded || !st->decoded_len) {
                set_msg(c, "", "%s", "out of memory reading a result", NULL);
                return SL_SQL_NOMEM;
            }
        }
        st->row = -1;
    }
    if (!st->res)
        return SL_SQL_DONE;
    free_row(st);
    if (st->row < st->nrow)
        st->row++;
    return st->row < st->nrow ? SL_SQL_ROW : SL_SQL_DONE;
}

static int col_ok(pg_stmt *st, int i) {
    return st->res && st->row >= 0 && st->row < st->nrow && i >= 0 && i < st->ncol;
}
static int col_null(pg_stmt *st, int i) {
    return !col_ok(st, i) || PQgetisnull(st->res, st->row, i);
}

static int pg_col_count(sl_sql_stmt *s) {
    pg_stmt *st = stmt_of(s);
    return st->res ? PQnfields(st->res) : 0;
}

static int pg_col_type(sl_sql_stmt *s, int i) {
    pg_stmt *st = stmt_of(s);
    if (col_null(st, i))
        return SL_SQL_NULL;
    switch (PQftype(st->res, i)) {
    case OID_INT8:
    case OID_INT4:
    case OID_INT2:
    case OID_OID:
    case OID_BOOL:
        return SL_SQL_INTEGER;
    case OID_FLOAT8:
    case OID_FLOAT4:
    case OID_NUMERIC:
        return SL_SQL_FLOAT;
    case OID_BYTEA:
        return SL_SQL_BLOB;
    default:
        return SL_SQL_TEXT;
    }
}

static int64_t pg_col_int64(sl_sql_stmt *s, int i) {
    pg_stmt *st = stmt_of(s);
    if (col_null(st, i))
        return 0;
    const char *v = PQgetvalue(st->res, st->row, i);
    Oid t = PQftype(st->res, i);
    if (t == OID_BOOL)
        return v[0] == 't';
    if (t == OID_FLOAT8 || t == OID_FLOAT4 || t == OID_NUMERIC) { /* truncated, as SQLite */
        double d = strtod(v, NULL);
        if (!(d > -9.2233720368547758e18))
            return d != d ? 0 : INT64_MIN;
        if (d >= 9.2233720368547758e18)
            return INT64_MAX;
        return (int64_t)d;
    }
    return strtoll(v, NULL, 10);
}

static double pg_col_double(sl_sql_stmt *s, int i) {
    pg_stmt *st = stmt_of(s);
    if (col_null(st, i))
        return 0.0;
    const char *v = PQgetvalue(st->res, st->row, i);
    if (PQftype(st->res, i) == OID_BOOL)
        return v[0] == 't';
    return strtod(v, NULL);
}

/* The bytea value of column i of this row, decoded once. */
static const char *decoded(pg_stmt *st, int i, size_t *len) {
    if (!st->decoded[i]) {
        size_t n = 0;
        unsigned char *raw =
            PQunescapeBytea((const unsigned char *)PQgetvalue(st->res, st->row, i), &n);
        if (!raw)
            return NULL;
        char *copy = malloc(n + 1);
        if (copy) {
            memcpy(copy, raw, n);
            copy[n] = '\0';
        }
        PQfreemem(raw);
        if (!copy)
            return NULL;
        st->decoded[i] = copy;
        st->decoded_len[i] = n;
    }
    *len = st->decoded_len[i];
    return st->decoded[i];
}

static const char *pg_col_text(sl_sql_stmt *s, int i) {
    pg_stmt *st = stmt_of(s);
    if (col_null(st, i))
        return "";
    if (PQftype(st->res, i) == OID_BYTEA) {
        size_t n;
        const char *d = decoded(st, i, &n);
        return d ? d : "";
    }
    return PQgetvalue(st->res, st->row, i);
}

static const void *pg_col_blob(sl_sql_stmt *s, int i) {
    pg_stmt *st = stmt_of(s);
    if (col_null(st, i))
        return NULL;
    if (PQftype(st->res, i) == OID_BYTEA) {
        size_t n;
        return decoded(st, i, &n);
    }
    return PQgetvalue(st->res, st->row, i);
}

static size_t pg_col_bytes(sl_sql_stmt *s, int i) {
    pg_stmt *st = stmt_of(s);
    if (col_null(st, i))
        return 0;
    if (PQftype(st->res, i) == OID_BYTEA) {
        size_t n = 0;
        return decoded(st, i, &n) ? n : 0;
    }
    return (size_t)PQgetlength(st->res, st->row, i);
}

/* ---- blobs, backup ------------------------------------------------------- */

static int valid_ident(const char *s) {
    if (!s || !*s || isdigit((unsigned char)*s))
        return 0;
    for (; *s; s++)
        if (!isalnum((unsigned char)*s) && *s != '_')
            return 0;
    return 1;
}

static int64_t be64(const char *p) {
    uint64_t v = 0;
    for (int k = 0; k < 8; k++)
        v = v << 8 | (unsigned char)p[k];
    return (int64_t)v;
}

static int pg_blob_read(sl_sql *s, const char *table, const char *column, int64_t id,
                        int64_t off, void *buf, size_t n) {
    pg_conn *c = conn_of(s);
    if (!valid_ident(table) || !valid_ident(column)) {
        set_msg(c, "", "blob_read: %s.%s is not a plain table and column name",
                table ? table : "(null)", column ? column : "(null)");
        return SL_SQL_ERROR;
    }
    if (off < 0 || off >= INT32_MAX || n > (size_t)INT32_MAX) { /* bytea: 1 GB at most */
        set_msg(c, "", "%s", "blob_read: a negative offset, or one or a length over 2 GiB (a bytea holds 1 GB at most)", NULL);
        return SL_SQL_RANGE;
    }
    char sql[320];
    snprintf(sql, sizeof sql,
             "SELECT substr(%s, $2::int + 1, $3::int), octet_length(%s)::bigint"
             " FROM %s WHERE id = $1::bigint",
             column, column, table);
    char a[24], b[24], d[24];
    snprintf(a, sizeof a, "%" PRId64, id);
    snprintf(b, sizeof b, "%" PRId64, off);
    snprintf(d, sizeof d, "%zu", n);
    const char *vals[3] = {a, b, d};
    reconnect_if_lost(c);
    int rc0 = quiesce(c);
    if (rc0 != SL_SQL_OK)
        return rc0;
    PGresult *res = PQexecParams(c->pg, sql, 3, NULL, vals, NULL, NULL, 1);
    int rc = result_ok(c, res);
    if (rc == SL_SQL_OK && PQntuples(res) != 1) {
        snprintf(c->msg, sizeof c->msg, "blob_read: no row %" PRId64 " in %s", id, table);
        c->code[0] = '\0';
        rc = SL_SQL_ERROR;
    } else if (rc == SL_SQL_OK && PQgetisnull(res, 0, 1)) {
        snprintf(c->msg, sizeof c->msg, "blob_read: %s.%s of row %" PRId64 " is NULL", table,
                 column, id);
        c->code[0] = '\0';
        rc = SL_SQL_ERROR;
    } else if (rc == SL_SQL_OK) {
        int64_t total = PQgetlength(res, 0, 1) == 8 ? be64(PQgetvalue(res, 0, 1)) : -1;
        if (total < 0 || off > total || (int64_t)n > total - off) {
            snprintf(c->msg, sizeof c->msg,
                     "blob_read: %zu bytes at %" PRId64 " are past the end of %s.%s (%" PRId64
                     " bytes)",
                     n, off, table, column, total);
            c->code[0] = '\0';
            rc = SL_SQL_RANGE;
        } else if ((size_t)PQgetlength(res, 0, 0) != n) {
            set_msg(c, "", "%s", "blob_read: the server returned a short read", NULL);
            rc = SL_SQL_ERROR;
        } else if (n) {
            memcpy(buf, PQgetvalue(res, 0, 0), n);
        }
    }
    PQclear(res);
    return rc;
}

static int pg_backup_file(sl_sql *s, const char *dest) {
    pg_conn *c = conn_of(s);
    set_msg(c, "",
            "a PostgreSQL database is not copied to %s by strikelab: back it up with pg_dump "
            "(pg_dump -Fc -f FILE DBNAME; restore with pg_restore -d DBNAME FILE)",
            dest ? dest : "a file", NULL);
    return SL_SQL_ERROR;
}

static const struct sl_sql_driver pg_driver = {
    .engine = SL_SQL_POSTGRES,
    .name = "postgresql",
    .close = pg_close,
    .errmsg = pg_errmsg,
    .errcode = pg_errcode,
    .exec = pg_exec,
    .begin_write = pg_begin_write,
    .begin_read = pg_begin_read,
    .commit = pg_commit,
    .rollback = pg_rollback,
    .in_transaction = pg_in_transaction,
    .prepare = pg_prepare,
    .finalize = pg_finalize,
    .reset = pg_reset,
    .param_count = pg_param_count,
    .param_index = pg_param_index,
    .bind_int64 = pg_bind_int64,
    .bind_double = pg_bind_double,
    .bind_text = pg_bind_text,
    .bind_blob = pg_bind_blob,
    .bind_null = pg_bind_null,
    .send = pg_send,
    .step = pg_step,
    .changes = pg_changes,
    .col_count = pg_col_count,
    .col_type = pg_col_type,
    .col_int64 = pg_col_int64,
    .col_double = pg_col_double,
    .col_text = pg_col_text,
    .col_blob = pg_col_blob,
    .col_bytes = pg_col_bytes,
    .blob_read = pg_blob_read,
    .backup_file = pg_backup_file,
};
#else
/* built without libpq: this translation unit is empty on purpose (ISO C
 * wants at least one declaration) */
typedef int sl_sql_pg_unused;
#endif
