"""test_upload_held.py: an upload above one 256 KiB part is held whole in
memory where the server's budgets have room (--hold-max, a quarter of
--body-max by default), and staged in the database in parts as it arrives
only under memory pressure (docs/server.md "Held in memory, or streamed into
the database"). Checked: a held body stages nothing while it arrives and is
stored byte for byte; under pressure the next body is staged while the first
is held, both give the same stored file and the same analysis, and a held
body's memory is given back when it ends (dropped or stored); the
RBDS001runT35 trial (../shared/data/real, with the demo's static trial of
RBDS001) gives the same answer, strike for strike, held or staged."""
import hashlib
import json
import os
import socket
import time

from slserver import SHARED, Server, Skip, check, connect, run

PART = 256 << 10  # SL_HTTP_UPLOAD_PART
TIME_KEYS = {"created", "analysed", "updated", "uploaded"}


def staged(db):
    """(staging rows, bytes in their parts)"""
    con = connect(db)
    try:
        return con.execute("SELECT (SELECT count(*) FROM uploads),"
                           " (SELECT coalesce(sum(length(data)), 0) FROM upload_parts)").fetchone()
    finally:
        con.close()


def never(what, cond, seconds=1.5):
    """cond() stays false for seconds (a staged part would show within
    milliseconds of its bytes arriving)."""
    t0 = time.time()
    while time.time() - t0 < seconds:
        v = cond()
        check(not v, "%s: %r" % (what, v))
        time.sleep(0.05)


def wait_for(what, cond, seconds=10):
    t0 = time.time()
    while time.time() - t0 < seconds:
        v = cond()
        if v:
            return v
        time.sleep(0.05)
    raise AssertionError("timed out waiting for %s (last value %r)" % (what, cond()))


def new_trial(S, subject_id, condition="overground", belt_speed=None):
    body = {"subject_id": subject_id, "condition": condition}
    if belt_speed is not None:
        body["belt_speed"] = belt_speed
    return S.json("POST", "/api/v1/trials", body, expect=201)[1]["id"]


def half_upload(S, tid, name, payload, nbytes):
    sock = socket.create_connection(("127.0.0.1", S.port), timeout=30)
    sock.sendall(("POST /api/v1/trials/%d/files?name=%s HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                  "Content-Type: application/octet-stream\r\nContent-Length: %d\r\n"
                  "Connection: close\r\n\r\n" % (tid, name, len(payload))).encode())
    sock.sendall(payload[:nbytes])
    return sock


def finish(sock, payload, nbytes):
    sock.sendall(payload[nbytes:])
    data = b""
    while True:
        c = sock.recv(65536)
        if not c:
            break
        data += c
    sock.close()
    head, _, body = data.partition(b"\r\n\r\n")
    check(head.startswith(b"HTTP/1.1 201"), data[:300])
    return json.loads(body)


def stored_bytes(S, tid):
    st, t = S.json("GET", "/api/v1/trials/%d" % tid, expect=200)
    check(len(t["files"]) == 1, t["files"])
    f = t["files"][0]
    st, h, body = S.request("GET", "/api/v1/trials/%d/files/%d" % (tid, f["id"]))
    check(st == 200 and len(body) == f["size"] and hashlib.sha256(body).hexdigest() == f["sha256"],
          "download of trial %d" % tid)
    return body


def strip(v):
    """An answer without its times (and ids, which differ between trials)."""
    if isinstance(v, dict):
        return {k: strip(x) for k, x in v.items()
                if k not in TIME_KEYS and k not in ("id", "trial_id", "file_id", "strike_id")}
    if isinstance(v, list):
        return [strip(x) for x in v]
    return v


def analysis_of(S, tid):
    st, t = S.json("GET", "/api/v1/trials/%d" % tid, expect=200)
    st, k = S.json("GET", "/api/v1/strikes?trial_id=%d&limit=1000&excluded=all" % tid, expect=200)
    t = dict(t)
    t.pop("name", None)
    return strip({"trial": t, "strikes": k["items"]})


def demo_payload(S):
    payload = S.request("GET", "/api/v1/trials/1/files/1")[2]
    check(len(payload) > 2 * PART, "demo file smaller than two parts: %d" % len(payload))
    return payload


def test_held_stages_nothing():
    """A body with room is held: no staging row while it arrives, stored
    byte for byte, and --timings says so."""
    S = Server(["--timings"], demo=True).start()
    try:
        payload = demo_payload(S)
        sid = S.json("POST", "/api/v1/subjects", {"code": "HELD"}, expect=201)[1]["id"]
        tid = new_trial(S, sid)
        sent = 2 * PART + 1000
        sock = half_upload(S, tid, "held.c3d", payload, sent)
        never("a held body was staged", lambda: staged(S.db) != (0, 0))
        finish(sock, payload, sent)
        check(stored_bytes(S, tid) == payload, "stored bytes differ")
        check(staged(S.db) == (0, 0), "staging rows left")
        log = S.read_log()
        check("held.c3d" in log and "held in memory" in log, log[-600:])
    finally:
        S.cleanup()


def test_pressure_stages_and_gives_back():
    """--hold-max with room for one body: a second one arriving meanwhile is
    staged; both store the same bytes and the same analysis; once they end,
    the next body is held again (the memory was given back, also that of a
    held body whose client hung up)."""
    S = Server(["--hold-max", "1"], demo=True).start()
    try:
        payload = demo_payload(S)
        check(len(payload) + 1 <= (1 << 20) < 2 * (len(payload) + 1),
              "the demo file does not fit --hold-max 1 once: %d" % len(payload))
        sid = S.json("POST", "/api/v1/subjects", {"code": "PRESSURE"}, expect=201)[1]["id"]
        ta, tb, tc, td = (new_trial(S, sid) for _ in range(4))
        sent = 2 * PART + 1000
        a = half_upload(S, ta, "run.c3d", payload, sent)  # one name: the same record
        never("the first body was staged", lambda: staged(S.db) != (0, 0), 1.0)
        b = half_upload(S, tb, "run.c3d", payload, sent)
        n, nbytes = wait_for("the second body staged", lambda: staged(S.db)[1] and staged(S.db))
        check(n == 1 and nbytes >= PART, (n, nbytes))
        finish(a, payload, sent)
        finish(b, payload, sent)
        wait_for("the staged parts removed", lambda: staged(S.db) == (0, 0))
        check(stored_bytes(S, ta) == payload and stored_bytes(S, tb) == payload,
              "stored bytes differ")
        check(analysis_of(S, ta) == analysis_of(S, tb), "held and staged analyses differ")
        # a held body dropped by its client gives its memory back ...
        c = half_upload(S, tc, "c.c3d", payload, sent)
        never("a body was staged with the budget free", lambda: staged(S.db) != (0, 0), 1.0)
        c.close()
        time.sleep(1.5)  # the server notices the hang-up within about 1 s
        # ... so the next one is held, not staged
        d = half_upload(S, td, "d.c3d", payload, sent)
        never("held memory not given back: the next body was staged",
              lambda: staged(S.db) != (0, 0), 1.0)
        finish(d, payload, sent)
        check(stored_bytes(S, td) == payload, "stored bytes differ")
        st, t = S.json("GET", "/api/v1/trials/%d" % tc, expect=200)
        check(t["files"] == [] and t["status"] == "pending", t)
    finally:
        S.cleanup()


def test_rbds_held_equals_staged():
    """RBDS001runT35 (2.5 MB, 85 strikes) with the demo's static trial of
    RBDS001: the same stored file and the same analysis held or staged."""
    path = os.path.join(SHARED, "data", "real", "fukuchi-bmc-ric", "RBDS001runT35.c3d") \
        if SHARED else ""
    if not path or not os.path.exists(path):
        raise Skip("no ../shared/data/real/fukuchi-bmc-ric/RBDS001runT35.c3d")
    payload = open(path, "rb").read()
    out = []
    for args in (["--timings"], ["--timings", "--hold-max", "0"]):
        S = Server(args, demo=True).start()
        try:
            subjects = S.json("GET", "/api/v1/subjects?limit=100", expect=200)[1]["items"]
            sid = next(s["id"] for s in subjects if s.get("code") == "RBDS001")
            tid = new_trial(S, sid, "treadmill", 3.5)
            st, doc = S.json("POST", "/api/v1/trials/%d/files?name=RBDS001runT35.c3d" % tid,
                             payload, ctype="application/octet-stream")
            check(st == 201 and len(doc["strikes"]) > 50, (st, str(doc)[:300]))
            check(stored_bytes(S, tid) == payload, "stored bytes differ")
            log = S.read_log()
            check(("staged" if "0" in args else "held in memory") in log, log[-600:])
            out.append(analysis_of(S, tid))
        finally:
            S.cleanup()
    check(out[0] == out[1], "RBDS001runT35: held and staged analyses differ")


if __name__ == "__main__":
    run([test_held_stages_nothing, test_pressure_stages_and_gives_back,
         test_rbds_held_equals_staged])
