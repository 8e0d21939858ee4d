"""test_read_memo.py: the answers the server keeps per database connection
(GET /strikes and GET /strikes/{id}, SL_R_MEMO, docs/server.md "Kept
answers") are never stale: after a change committed by the same server, by a
second server on the same database, by another process writing the file
through SQLite alone, or `strikelab user add` (which ends open mode), the
very next read of every connection shows it. Each GET is repeated so that
every connection of the pool has kept the old answer first; the answers of
different queries never stand in for each other. On the demo data (open
mode), then in accounts mode with a token. On PostgreSQL too (label pg: the
data version of migration 18), where psql's UPDATE, DELETE and TRUNCATE are
the other process, and the answers are shown to be kept: served while
another session holds every table they read locked."""
import json
import os
import subprocess

from slserver import BIN, ON_PG, SOURCE, Server, Skip, check, connect, db_target, run

S = Server(demo=True).start()
B = None
ROUNDS = 24  # more than the server's pool has connections (threads + workers + queue)
PW = "reader-pass-16"
TOKEN = {}


def strike_ids():
    st, doc = S.json("GET", "/api/v1/strikes?limit=3&sort=onset", headers=TOKEN, expect=200)
    check(len(doc["items"]) == 3, doc)
    return [s["id"] for s in doc["items"]]


def all_say(srv, path, pred, what):
    for i in range(ROUNDS):
        st, doc = srv.json("GET", path, headers=TOKEN, expect=200)
        check(pred(doc), "%s: round %d of %s: %s" % (what, i, path, json.dumps(doc)[:300]))


def warm(ids):
    for path in ("/api/v1/strikes/%d" % ids[0], "/api/v1/strikes?limit=1&sort=onset",
                 "/api/v1/strikes?excluded=all&limit=2&sort=onset"):
        for _ in range(ROUNDS):
            S.json("GET", path, headers=TOKEN, expect=200)


def test_queries_are_kept_apart():
    ids = strike_ids()
    warm(ids)
    for _ in range(3):
        st, one = S.json("GET", "/api/v1/strikes?limit=1&sort=onset", expect=200)
        st, two = S.json("GET", "/api/v1/strikes?limit=2&sort=onset", expect=200)
        st, off = S.json("GET", "/api/v1/strikes?limit=1&offset=1&sort=onset", expect=200)
        st, lim = S.json("GET", "/api/v1/strikes?limit=1&sort=onset&offset=0", expect=200)
        check(one["items"] == two["items"][:1] and off["items"] == two["items"][1:], (one, two))
        check(one["limit"] == 1 and two["limit"] == 2 and off["offset"] == 1, (one, two, off))
        check(lim == one, (lim, one))
        for k, i in enumerate(ids):
            st, doc = S.json("GET", "/api/v1/strikes/%d" % i, expect=200)
            check(doc["id"] == i, (k, doc))
    st, h, body = S.request("HEAD", "/api/v1/strikes/%d" % ids[0])
    check(st == 200 and body == b"", (st, body))
    st, h, body = S.request("GET", "/api/v1/strikes/%d" % ids[0])
    check(st == 200 and int(h["content-length"]) == len(body) and json.loads(body)["id"] == ids[0],
          (st, h))


def test_own_write_seen():
    ids = strike_ids()
    warm(ids)
    S.json("PATCH", "/api/v1/strikes/%d" % ids[0], {"label": "FFS"}, expect=200)
    all_say(S, "/api/v1/strikes/%d" % ids[0], lambda d: d["label"] == "FFS", "own PATCH")
    all_say(S, "/api/v1/strikes?limit=1&sort=onset",
            lambda d: d["items"][0]["id"] != ids[0] or d["items"][0]["label"] == "FFS", "own PATCH")


def test_second_server_write_seen():
    global B
    ids = strike_ids()
    warm(ids)
    B = Server(db=S.db, tmp=S.tmp).start()
    B.json("PATCH", "/api/v1/strikes/%d" % ids[0], {"excluded": True}, expect=200)
    all_say(S, "/api/v1/strikes/%d" % ids[0], lambda d: d["excluded"] is True, "B's PATCH")
    all_say(S, "/api/v1/strikes?limit=1&sort=onset", lambda d: d["items"][0]["id"] != ids[0],
            "B's PATCH: excluded strikes leave the default listing")
    st, total = S.json("GET", "/api/v1/strikes?excluded=all&limit=2&sort=onset", expect=200)
    all_say(S, "/api/v1/strikes?excluded=all&limit=2&sort=onset",
            lambda d: d["items"][0]["excluded"] is True and d["total"] == total["total"],
            "B's PATCH in the listing of all")


def test_other_process_write_seen():
    ids = strike_ids()
    warm(ids)
    c = connect(S.path)
    c.execute("UPDATE strikes SET excluded = 0, label = 'MFS' WHERE id = %d" % ids[0])
    c.commit()
    c.close()
    all_say(S, "/api/v1/strikes/%d" % ids[0],
            lambda d: d["excluded"] is False and d["label"] == "MFS", "a direct SQL write")
    st, before = S.json("GET", "/api/v1/strikes?limit=1&sort=onset", expect=200)
    c = connect(S.path)
    c.execute("UPDATE strikes SET excluded = 1 WHERE id = %d" % ids[1])
    c.commit()
    c.close()
    all_say(S, "/api/v1/strikes?limit=1&sort=onset", lambda d: d["total"] == before["total"] - 1,
            "a direct SQL write: the listing's total")


def test_kept_on_postgresql():
    """The kept listing, strike and open-mode user count answer without
    reading a table: served while psql holds the tables they read locked
    (the old code, reading them on every request, waited for the lock)."""
    if not ON_PG:
        raise Skip("PostgreSQL only (SQLite's readers are never held back by a lock)")
    ids = strike_ids()
    warm(ids)
    paths = ("/api/v1/strikes/%d" % ids[0], "/api/v1/strikes?limit=1&sort=onset",
             "/api/v1/strikes?excluded=all&limit=2&sort=onset")
    before = {p: S.request("GET", p)[2] for p in paths}
    locker = subprocess.Popen(["psql", "-X", "-q", "-A", "-t", "-d", db_target(S.path)],
                              stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        locker.stdin.write("BEGIN; LOCK TABLE strikes, indicators, trials, subjects, trial_tags,"
                           " users IN ACCESS EXCLUSIVE MODE; SELECT 'locked';\n")
        locker.stdin.flush()
        check(locker.stdout.readline().strip() == "locked", "psql did not take the locks")
        for p in paths:
            for i in range(3):
                try:
                    st, h, body = S.request("GET", p, timeout=5)
                except OSError as e:  # socket.timeout: the request waited for the lock
                    raise AssertionError("%s (round %d) waited for the tables' lock: not kept "
                                         "(%s)" % (p, i, e))
                check(st == 200 and body == before[p], (p, i, st, body[:200]))
    finally:
        try:
            locker.stdin.write("ROLLBACK;\n")
            locker.stdin.close()
        except OSError:
            pass
        locker.wait(timeout=60)
    # and a write after the lock is seen at once
    c = connect(S.path)
    c.execute("UPDATE strikes SET label = 'MFS' WHERE id = %d" % ids[0])
    all_say(S, "/api/v1/strikes/%d" % ids[0], lambda d: d["label"] == "MFS", "after the lock")


def test_user_add_ends_open_mode_at_once():
    global TOKEN
    ids = strike_ids()
    warm(ids)
    # a request with a body keeps the open-mode count too (then lets the
    # snapshot go before its body): every connection has it kept
    body = json.load(open(os.path.join(SOURCE, "docs", "examples", "rfs_state.json")))
    for _ in range(ROUNDS):
        S.json("POST", "/api/v1/evaluate", body, expect=200)
    pf = os.path.join(S.tmp, "pw")
    with open(pf, "w") as f:
        f.write(PW + "\n")
    r = subprocess.run([BIN, "user", "add", "reader", "--role", "viewer", "--password-file", pf,
                        "--db", db_target(S.path)], capture_output=True, timeout=60)
    check(r.returncode == 0, r.stderr)
    for path in ("/api/v1/strikes/%d" % ids[0], "/api/v1/strikes?limit=1&sort=onset"):
        for i in range(ROUNDS):  # not within 5 s: the next request
            st, doc = S.json("GET", path)
            check(st == 401, "round %d of %s after user add: %d %s" % (i, path, st, doc))
    for i in range(ROUNDS):
        st, doc = S.json("POST", "/api/v1/evaluate", body)
        check(st == 401, "round %d of POST /evaluate after user add: %d %s" % (i, st, doc))
    st, h, body = S.request("POST", "/api/v1/auth/login", {"name": "reader", "password": PW})
    check(st == 200, (st, body))
    cookie = h["set-cookie"].split(";")[0]
    csrf = json.loads(body)["csrf_token"]
    st, doc = S.json("POST", "/api/v1/tokens", {"name": "memo"},
                     headers={"Cookie": cookie, "X-CSRF-Token": csrf}, expect=201)
    TOKEN = {"Authorization": "Bearer " + doc["token"]}
    # accounts mode: kept answers too (per caller), and a write still seen
    ids = strike_ids()
    warm(ids)
    c = connect(S.path)
    c.execute("UPDATE strikes SET label = 'RFS' WHERE id = %d" % ids[0])
    c.commit()
    c.close()
    all_say(S, "/api/v1/strikes/%d" % ids[0], lambda d: d["label"] == "RFS",
            "a direct SQL write in accounts mode")
    st, doc = S.json("GET", "/api/v1/strikes/%d" % ids[0])
    check(st == 401, "no credential, after kept answers for a token: %d" % st)


def test_delete_truncate_seen():
    """Rows deleted behind the server (psql's DELETE, then TRUNCATE on
    PostgreSQL; a DELETE of every row on SQLite), in accounts mode."""
    ids = strike_ids()
    warm(ids)
    has = lambda d: "T" in d["indicators"]["full"]  # noqa: E731 (an empty variant: Tc and reason)
    all_say(S, "/api/v1/strikes/%d" % ids[0], has, "before")
    c = connect(S.path)
    c.execute("DELETE FROM indicators WHERE strike_id = %d" % ids[0])
    c.commit()
    all_say(S, "/api/v1/strikes/%d" % ids[0], lambda d: not has(d),
            "a direct DELETE")
    all_say(S, "/api/v1/strikes/%d" % ids[1], has, "the other")
    c.execute("TRUNCATE indicators" if ON_PG else "DELETE FROM indicators")
    c.commit()
    c.close()
    all_say(S, "/api/v1/strikes/%d" % ids[1], lambda d: not has(d),
            "a direct TRUNCATE")


if __name__ == "__main__":
    try:
        run([test_queries_are_kept_apart, test_own_write_seen, test_second_server_write_seen,
             test_other_process_write_seen, test_kept_on_postgresql,
             test_user_add_ends_open_mode_at_once, test_delete_truncate_seen])
    finally:
        if B:
            B.cleanup()
        S.cleanup()
