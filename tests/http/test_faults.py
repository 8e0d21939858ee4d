"""test_faults.py: the server killed with SIGKILL mid-upload (body half sent)
and during a burst of uploads restarts on the same database, which passes
PRAGMA integrity_check and foreign_key_check and holds no half-stored
trial; concurrent uploads from several clients lose nothing. Large bodies
are staged in the database in parts while they arrive: a staged part is
visible mid-upload, a dropped client's parts are removed, a restart removes
a killed run's, errors found at the first part (no trial, name taken) are
answered with the rest of the body dropped, and chunked bodies work. The
server here runs with --hold-max 0, so every body above one part is staged
(a default server holds a body whole in memory where its budgets have room:
tests/http/test_upload_held.py)."""
import json
import os
import random
import socket
import threading
import time

from slserver import Server, check, connect, run

random.seed(4)
S = Server(["--hold-max", "0"], demo=True).start()
PAYLOAD = S.request("GET", "/api/v1/trials/1/files/1")[2]  # a synthetic C3D with strikes
check(len(PAYLOAD) > 10000, "demo file missing")
SUBJECT = S.json("POST", "/api/v1/subjects", {"code": "FAULTS"}, expect=201)[1]["id"]


def new_trial():
    return S.json("POST", "/api/v1/trials", {"subject_id": SUBJECT, "condition": "overground"},
                  expect=201)[1]["id"]


def consistent(db):
    """integrity, foreign keys, and every trial whole: no files and no strikes
    (pending), or files with a recorded analysis."""
    con = connect(db)
    try:
        check(con.execute("PRAGMA integrity_check").fetchone()[0] == "ok", "integrity_check")
        check(con.execute("PRAGMA foreign_key_check").fetchall() == [], "foreign keys")
        bad = con.execute(
            "SELECT t.id, t.status, (SELECT count(*) FROM trial_files f WHERE f.trial_id = t.id),"
            " (SELECT count(*) FROM strikes k WHERE k.trial_id = t.id), t.analysed FROM trials t"
            " WHERE ((SELECT count(*) FROM trial_files f WHERE f.trial_id = t.id) = 0"
            "        AND ((SELECT count(*) FROM strikes k WHERE k.trial_id = t.id) > 0"
            "             OR t.status <> 'pending'))"
            "    OR ((SELECT count(*) FROM trial_files f WHERE f.trial_id = t.id) > 0"
            "        AND (t.analysed IS NULL OR t.status = 'pending'))").fetchall()
        check(bad == [], "half-stored trials: %s" % bad)
        orphans = con.execute("SELECT count(*) FROM indicators i WHERE NOT EXISTS"
                              " (SELECT 1 FROM strikes k WHERE k.id = i.strike_id)").fetchone()[0]
        check(orphans == 0, "orphan indicators")
        return con.execute("SELECT count(*) FROM trial_files").fetchone()[0]
    finally:
        con.close()


PART = 256 << 10  # SL_HTTP_UPLOAD_PART


def staged(db):
    """(staging rows, bytes in their parts)"""
    con = connect(db)
    try:
        return con.execute("SELECT (SELECT count(*) FROM uploads),"
                           " (SELECT coalesce(sum(length(data)), 0) FROM upload_parts)").fetchone()
    finally:
        con.close()


def wait_for(what, cond, seconds=10):
    t0 = time.time()
    while time.time() - t0 < seconds:
        v = cond()
        if v:
            return v
        time.sleep(0.05)
    raise AssertionError("timed out waiting for %s (last value %r); server log: %s"
                         % (what, cond(), S.read_log()[-1500:] if S else ""))


def half_upload(tid, name, nbytes, total=None):
    """A socket that sent the headers of an upload of total bytes and the first nbytes."""
    sock = socket.create_connection(("127.0.0.1", S.port), timeout=10)
    sock.sendall(("POST /api/v1/trials/%d/files?name=%s HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                  "Content-Type: application/octet-stream\r\nContent-Length: %d\r\n\r\n"
                  % (tid, name, total or len(PAYLOAD))).encode())
    sock.sendall(PAYLOAD[:nbytes])
    return sock


def test_sigkill_mid_upload():
    check(len(PAYLOAD) > 2 * PART, "demo file smaller than two parts")
    tid = new_trial()
    sock = half_upload(tid, "half.c3d", len(PAYLOAD) // 2)
    n, nbytes = wait_for("a staged part", lambda: staged(S.db)[1] and staged(S.db))
    # a part is what had arrived when PART bytes were reached: PART plus the
    # rest of the chunk that crossed it
    check(n == 1 and PART <= nbytes < len(PAYLOAD) // 2,
          "staged mid-upload: %d rows, %d bytes" % (n, nbytes))
    S.kill()
    sock.close()
    consistent(S.db)
    S.start()
    check(staged(S.db) == (0, 0), "a killed run's parts survive the restart")
    st, t = S.json("GET", "/api/v1/trials/%d" % tid, expect=200)
    check(t["files"] == [] and t["status"] == "pending" and t["strikes"] == 0, t)


def test_dropped_client_leaves_nothing():
    tid = new_trial()
    sock = half_upload(tid, "dropped.c3d", 2 * PART + 1000)
    wait_for("a staged part", lambda: staged(S.db)[1] >= PART)
    sock.close()
    wait_for("the parts removed", lambda: staged(S.db) == (0, 0))
    st, t = S.json("GET", "/api/v1/trials/%d" % tid, expect=200)
    check(t["files"] == [] and t["status"] == "pending", t)


def test_streamed_errors_at_the_first_part():
    tid = new_trial()
    st, doc = S.json("POST", "/api/v1/trials/999999/files?name=x.c3d", PAYLOAD,
                     ctype="application/octet-stream")
    check(st == 404 and doc["error"]["field"] == "id", (st, doc))
    st, h, body = S.request("POST", "/api/v1/trials/%d/files?name=a.c3d" % tid, PAYLOAD,
                            ctype="application/octet-stream")
    check(st == 201, (st, body[:300]))
    st, h, body = S.request("POST", "/api/v1/trials/%d/files?name=a.c3d" % tid, PAYLOAD,
                            ctype="application/octet-stream")
    doc = json.loads(body)
    check(st == 409 and doc["error"]["field"] == "name", (st, doc))
    st, h, body = S.request("POST", "/api/v1/trials/%d/files?name=..%%2Fa.c3d" % tid, PAYLOAD,
                            ctype="application/octet-stream")
    check(st == 400 and json.loads(body)["error"]["field"] == "name", (st, body))
    check(staged(S.db) == (0, 0), "an answered error left parts")


def test_staging_budget():
    """--staging-max caps the bytes all uploads in progress stage: past it an
    upload is answered 503 busy and leaves nothing; the others go on."""
    T = Server(["--staging-max", "1", "--hold-max", "0"])
    T.start()
    try:
        sid = T.json("POST", "/api/v1/subjects", {"code": "BUDGET"}, expect=201)[1]["id"]
        tids = [T.json("POST", "/api/v1/trials", {"subject_id": sid, "condition": "overground"},
                       expect=201)[1]["id"] for _ in range(2)]
        # A stages two parts (of its 2.5) and waits; B's second part passes 1 MiB
        a = socket.create_connection(("127.0.0.1", T.port), timeout=30)
        a.sendall(("POST /api/v1/trials/%d/files?name=a.c3d HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                   "Content-Length: %d\r\n\r\n" % (tids[0], len(PAYLOAD))).encode())
        a.sendall(PAYLOAD[:2 * PART + 100000])
        wait_for("A's two parts", lambda: staged(T.db)[1] >= 2 * PART)
        st, h, body = T.request("POST", "/api/v1/trials/%d/files?name=b.c3d" % tids[1], PAYLOAD,
                                ctype="application/octet-stream")
        doc = json.loads(body)
        check(st == 503 and doc["error"]["code"] == "busy" and "uploads" in doc["error"]["message"],
              (st, doc))
        a.sendall(PAYLOAD[2 * PART + 100000:])
        data = b""
        while b"\r\n\r\n" not in data:
            data += a.recv(65536)
        check(data.startswith(b"HTTP/1.1 201"), data[:200])
        a.close()
        wait_for("B's parts removed", lambda: staged(T.db) == (0, 0))
        st, t = T.json("GET", "/api/v1/trials/%d" % tids[1], expect=200)
        check(t["files"] == [], t)
    finally:
        T.cleanup()


def test_chunked_upload():
    """Transfer-Encoding: chunked (no Content-Length): staged the same way."""
    tid = new_trial()
    sock = socket.create_connection(("127.0.0.1", S.port), timeout=60)
    sock.sendall(("POST /api/v1/trials/%d/files?name=chunked.c3d HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                  "Content-Type: application/octet-stream\r\nTransfer-Encoding: chunked\r\n"
                  "Connection: close\r\n\r\n" % tid).encode())
    for i in range(0, len(PAYLOAD), 50000):
        c = PAYLOAD[i:i + 50000]
        sock.sendall(b"%x\r\n" % len(c) + c + b"\r\n")
    sock.sendall(b"0\r\n\r\n")
    data = b""
    while True:
        c = sock.recv(65536)
        if not c:
            break
        data += c
    sock.close()
    check(data.startswith(b"HTTP/1.1 201"), data[:300])
    import hashlib
    st, t = S.json("GET", "/api/v1/trials/%d" % tid, expect=200)
    check(len(t["files"]) == 1 and t["files"][0]["size"] == len(PAYLOAD) and
          t["files"][0]["sha256"] == hashlib.sha256(PAYLOAD).hexdigest(), t["files"])
    st, h, body = S.request("GET", "/api/v1/trials/%d/files/%d" % (tid, t["files"][0]["id"]))
    check(st == 200 and body == PAYLOAD, "downloaded bytes differ")


def upload(tid, out, i):
    try:
        st, h, body = S.request("POST", "/api/v1/trials/%d/files?name=run%d.c3d" % (tid, i),
                                PAYLOAD, ctype="application/octet-stream", timeout=60)
        out[i] = st
    except OSError as e:
        out[i] = repr(e)


def test_sigkill_during_uploads():
    for round_ in range(3):
        tids = [new_trial() for _ in range(8)]
        out = {}
        threads = [threading.Thread(target=upload, args=(tids[i], out, i)) for i in range(8)]
        for th in threads:
            th.start()
        time.sleep(random.uniform(0.05, 0.6))
        S.kill()
        for th in threads:
            th.join(60)
        stored = consistent(S.db)
        print("     round %d: %d of 8 answered 201 before the kill, %d files stored" % (
            round_, sum(1 for v in out.values() if v == 201), stored))
        S.start()
        for i, tid in enumerate(tids):
            st, t = S.json("GET", "/api/v1/trials/%d" % tid, expect=200)
            if out.get(i) == 201:  # an answered upload survived the kill
                check(len(t["files"]) == 1 and t["status"] == "analysed", (round_, i, t))
            check(t["strikes"] == 0 or len(t["files"]) == 1, t)


def test_concurrent_uploads_lose_nothing():
    n_clients, per_client = 6, 4
    tids = [[new_trial() for _ in range(per_client)] for _ in range(n_clients)]
    results = [[None] * per_client for _ in range(n_clients)]

    def client(c):
        for k in range(per_client):
            st, h, body = S.request("POST", "/api/v1/trials/%d/files?name=c%d.c3d" % (tids[c][k], c),
                                    PAYLOAD, ctype="application/octet-stream", timeout=120)
            results[c][k] = (st, json.loads(body))

    threads = [threading.Thread(target=client, args=(c,)) for c in range(n_clients)]
    for th in threads:
        th.start()
    for th in threads:
        th.join(300)
    expect_strikes = None
    for c in range(n_clients):
        for k in range(per_client):
            st, doc = results[c][k]
            check(st == 201, (c, k, st, doc))
            n = len(doc["strikes"])
            expect_strikes = n if expect_strikes is None else expect_strikes
            check(n == expect_strikes and n > 0, "same file, different strikes: %d vs %d" % (
                n, expect_strikes))
            st, t = S.json("GET", "/api/v1/trials/%d" % tids[c][k], expect=200)
            check(len(t["files"]) == 1 and t["strikes"] == n, t)
    st, doc = S.json("GET", "/api/v1/strikes?subject_id=%d&limit=1&excluded=all" % SUBJECT,
                     expect=200)
    check(doc["total"] >= n_clients * per_client * expect_strikes, doc["total"])


def test_stop_and_check():
    check(S.stop() == 0, S.read_log())
    consistent(S.db)
    check(staged(S.db) == (0, 0), "parts left after a clean stop")


if __name__ == "__main__":
    try:
        run([test_sigkill_mid_upload, test_dropped_client_leaves_nothing,
             test_streamed_errors_at_the_first_part, test_staging_budget, test_chunked_upload,
             test_sigkill_during_uploads,
             test_concurrent_uploads_lose_nothing, test_stop_and_check])
    finally:
        S.cleanup()
