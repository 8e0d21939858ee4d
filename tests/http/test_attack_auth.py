"""test_attack_auth.py: issue 16, rows 3, 4, 5 and 11, tried as an attacker
would, with the figures printed:
 3. guesses at admin interleaved with correct logins of the attacker's own
    account (a success must not wipe the network's failures);
 4. guesses from rotating IPv6 addresses of one /64 (and IPv4 of one /24),
    reached through X-Forwarded-For from a --trusted-proxy 127.0.0.1;
 5. an API token created with an Idempotency-Key: its secret must not be
    kept at rest (database file, backup) nor come back on a replay;
 11. a full disk (a small tmpfs) answers 507 naming the cause, for writes and
    logins; a second server's start leaves the first one's staged upload."""
import json
import os
import shutil
import socket
import subprocess
import tempfile
import time

from slserver import (BIN, ON_PG, Server, Skip, assert_error, check, connect, db_target,
                      run)

TMP = tempfile.mkdtemp(prefix="sl-attack-auth-")
PW = {"admin": "admin-pass-16", "eve": "eve-pass-16", "mel": "member-pass-16"}


def user_add(db, name, role):
    pf = os.path.join(TMP, name + ".pw")
    with open(pf, "w") as f:
        f.write(PW[name] + "\n")
    r = subprocess.run([BIN, "user", "add", name, "--role", role, "--password-file", pf,
                        "--db", db_target(db)], capture_output=True, timeout=60)
    check(r.returncode == 0, r.stderr)


def accounts_server(sub, args=(), db=None, demo=False):
    tmp = os.path.join(TMP, sub)
    os.makedirs(os.path.join(tmp, "data"), exist_ok=True)
    db = db or os.path.join(tmp, "data", "lab.db")
    for name, role in (("admin", "admin"), ("eve", "viewer"), ("mel", "member")):
        user_add(db, name, role)
    return Server(list(args), db=db, tmp=tmp, demo=demo).start()


def login(S, name, password, xff=None):
    h = {"X-Forwarded-For": xff} if xff else None
    return S.json("POST", "/api/v1/auth/login", {"name": name, "password": password}, headers=h)


def test_row3_success_of_another_account():
    """9 wrong guesses at admin, then a correct login of eve, repeated."""
    S = accounts_server("row3")
    try:
        wrong, first_429, t0 = 0, None, time.time()
        for rnd in range(5):
            for i in range(9):
                st, d = login(S, "admin", "guess-%d-%d" % (rnd, i))
                if st == 429:
                    first_429 = wrong
                    break
                check(st == 401, (st, d))
                wrong += 1
            if first_429 is not None:
                break
            st, d = login(S, "eve", PW["eve"])
            check(st == 200, ("eve's own login", st, d))
        dt = time.time() - t0
        print("row 3: %d wrong guesses at admin before the first 429 (%s), %.2f s"
              % (wrong, "none in 45" if first_429 is None else "429 at guess %d" % (wrong + 1),
                 dt))
        check(first_429 is not None and wrong <= 10,
              "%d wrong guesses and no 429: a success of another account reset the count"
              % wrong)
        # the network stays refused, for the correct password too
        st, d = login(S, "eve", PW["eve"])
        assert_error(st, d, 429, "too_many_requests", None, "the refused network")
        check("network" in d["error"]["message"] and "try again" in d["error"]["message"], d)
    finally:
        S.cleanup()


def test_row3_own_typos():
    """A user's own typos are taken back by their success; nobody else's are."""
    S = accounts_server("row3b", ["--trusted-proxy", "127.0.0.1"])
    try:
        ip = "198.51.100.7"
        for rnd in range(3):
            for i in range(9):
                st, d = login(S, "mel", "typo-%d-%d" % (rnd, i), xff=ip)
                check(st == 401, ("mel's typo %d of round %d" % (i, rnd), st, d))
            st, d = login(S, "mel", PW["mel"], xff=ip)
            check(st == 200, ("mel's success after 9 typos", st, d))
        print("row 3: 27 typos of mel, each 9 followed by her success: never refused")
    finally:
        S.cleanup()


def test_row4_rotating_ipv6():
    """Guesses from rotating /128 addresses of one /64, then of one IPv4 /24."""
    S = accounts_server("row4", ["--trusted-proxy", "127.0.0.1"])
    try:
        def attack(addr_of, target_of, n):
            t0 = time.time()
            for i in range(n):
                st, d = login(S, target_of(i), "guess-%d" % i, xff=addr_of(i))
                if st == 429:
                    return i, time.time() - t0, d
                check(st == 401, (st, d))
            return None, time.time() - t0, None

        # at admin: one account, rotating addresses
        got, dt, d = attack(lambda i: "2001:db8:16:4:%x:%x::%x" % (i, i * 7, i + 1),
                            lambda i: "admin", 200)
        print("row 4: admin from rotating /128s of 2001:db8:16:4::/64: %s, %.2f s"
              % ("429 after %d guesses" % got if got is not None else "no 429 in 200", dt))
        check(got is not None and got <= 10, "no 429 after 200 guesses from one /64")
        check("2001:db8:16:4::/64" in d["error"]["message"], d)
        # spraying many accounts from one /64: the network is counted
        got, dt, d = attack(lambda i: "2001:db8:16:5::%x" % (i + 1), lambda i: "user%d" % i, 200)
        print("row 4: 200 account names from rotating /128s of 2001:db8:16:5::/64: %s, %.2f s"
              % ("429 after %d guesses" % got if got is not None else "no 429", dt))
        check(got is not None and got <= 10, "no 429 spraying accounts from one /64")
        got, dt, d = attack(lambda i: "203.0.113.%d" % (i + 1), lambda i: "v4user%d" % i, 200)
        print("row 4: 200 account names from rotating addresses of 203.0.113.0/24: %s, %.2f s"
              % ("429 after %d guesses" % got if got is not None else "no 429", dt))
        check(got is not None and got <= 10 and "203.0.113.0/24" in d["error"]["message"],
              (got, d))
        # the account is counted from every network: 20 failures at admin
        # from 20 different /64s (admin has 10 so far)
        got, dt, d = attack(lambda i: "2001:db8:%x:1::1" % (0x100 + i), lambda i: "admin", 40)
        print("row 4: admin from 40 different /64s: %s" %
              ("429 after %d more guesses" % got if got is not None else "no 429"))
        check(got is not None and got <= 10 and "account" in d["error"]["message"], (got, d))
        # another /64 and another account are not refused
        st, d = login(S, "eve", PW["eve"], xff="2001:db8:99::1")
        check(st == 200, ("eve from another /64", st, d))
    finally:
        S.cleanup()


def session(S, name):
    st, h, body = S.request("POST", "/api/v1/auth/login", {"name": name, "password": PW[name]})
    check(st == 200, (st, body))
    return {"Cookie": h["set-cookie"].split(";")[0],
            "X-CSRF-Token": json.loads(body)["csrf_token"]}


def at_rest(S, secrets):
    """Which of secrets appear at rest: in the database's bytes (SQLite: the
    file and its WAL; PostgreSQL: every text and bytea of the tables that
    could hold one) and in a backup (SQLite)."""
    found = {}
    if ON_PG:
        con = connect(S.db)
        blob = b" ".join(bytes.fromhex(r[0]) for r in
                         con.execute("SELECT encode(body, 'hex') FROM idempotency").fetchall())
        for sql in ("SELECT hash || ' ' || csrf FROM sessions",
                    "SELECT hash || ' ' || prefix FROM tokens",
                    "SELECT coalesce(detail, '') FROM audit",
                    "SELECT address FROM login_failures"):
            blob += b" " + b" ".join(str(r[0]).encode() for r in con.execute(sql).fetchall())
        places = {"database": blob}
    else:
        places = {}
        data = b""
        for suffix in ("", "-wal"):
            if os.path.exists(S.db + suffix):
                with open(S.db + suffix, "rb") as f:
                    data += f.read()
        places["database file"] = data
        dest = os.path.join(S.tmp, "backup-%d.db" % len(secrets))
        r = subprocess.run([BIN, "backup", dest, "--db", S.db], capture_output=True, timeout=60)
        check(r.returncode == 0, r.stderr)
        with open(dest, "rb") as f:
            places["backup"] = f.read()
    for what, secret in secrets.items():
        for place, data in places.items():
            if secret.encode() in data:
                found.setdefault(what, []).append(place)
    return found


def test_row5_token_secret_at_rest():
    S = accounts_server("row5")
    try:
        h = session(S, "mel")
        key = {"Idempotency-Key": "attack-16-row-5"}
        st, doc = S.json("POST", "/api/v1/tokens", {"name": "ci"}, headers=dict(h, **key),
                         expect=201)
        secret, tid = doc["token"], doc["id"]
        S.json("GET", "/api/v1/auth/me", headers={"Authorization": "Bearer " + secret},
               expect=200)
        found = at_rest(S, {"token secret": secret, "csrf token": h["X-CSRF-Token"],
                            "session cookie": h["Cookie"].split("=", 1)[1]})
        print("row 5: secrets found at rest: %s" % (found or "none"))
        check(not found, "secrets at rest: %s" % found)
        # the replay says "already created", with the id, never the secret
        st, hh, body = S.request("POST", "/api/v1/tokens", {"name": "ci"},
                                 headers=dict(h, **key))
        doc = json.loads(body)
        print("row 5: replay: %d %s" % (st, body[:160].decode()))
        check(secret.encode() not in body, "the replay hands out the secret again")
        assert_error(st, doc, 409, "already_created", "Idempotency-Key", "the replay")
        check(doc["token"]["id"] == tid and doc["token"]["name"] == "ci" and
              "DELETE /api/v1/tokens/%d" % tid in doc["error"]["message"], doc)
        # revoked: the secret no longer authenticates and no replay brings it back
        S.request("DELETE", "/api/v1/tokens/%d" % tid, headers=h)
        st, _ = S.json("GET", "/api/v1/auth/me", headers={"Authorization": "Bearer " + secret})
        st2, hh, body = S.request("POST", "/api/v1/tokens", {"name": "ci"},
                                  headers=dict(h, **key))
        print("row 5: after revocation: the secret gets %d, a replay %d" % (st, st2))
        check(st == 401 and st2 == 409 and secret.encode() not in body, (st, st2, body))
        # a new key makes a new token, shown once
        st, doc = S.json("POST", "/api/v1/tokens", {"name": "ci"},
                         headers=dict(h, **{"Idempotency-Key": "attack-16-row-5b"}), expect=201)
        check(doc["token"].startswith("slt_") and doc["token"] != secret, doc)
    finally:
        S.cleanup()


def token_of(S, name):
    st, doc = S.json("POST", "/api/v1/tokens", {"name": "t"}, headers=session(S, name),
                     expect=201)
    return {"Authorization": "Bearer " + doc["token"]}


def test_row11_disk_full():
    """A full disk under the database: writes and logins answer 507 naming
    the cause (not 500), reads go on, and all works again once space is
    freed. SQLite on a 16 MiB tmpfs (needs mount: root)."""
    if ON_PG:
        return pg_storage_errors()
    mnt = os.path.join(TMP, "full")
    os.makedirs(mnt, exist_ok=True)
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=16m", "tmpfs", mnt],
                       capture_output=True)
    if r.returncode != 0:
        raise Skip("cannot mount a small tmpfs to fill (mount: %s): run as root to test a "
                   "full disk" % r.stderr.decode().strip())
    S = None
    try:
        os.makedirs(os.path.join(mnt, "data"))
        S = accounts_server("row11", db=os.path.join(mnt, "data", "lab.db"))
        h = session(S, "mel")
        S.json("POST", "/api/v1/subjects", {"code": "BEFORE"}, headers=h, expect=201)
        import sqlite3
        con = sqlite3.connect(S.db)
        busy = con.execute("PRAGMA wal_checkpoint(TRUNCATE)").fetchone()[0]
        con.close()
        check(busy == 0, "the WAL could not be truncated (a reader?)")
        filler = os.path.join(mnt, "filler")
        with open(filler, "wb", buffering=0) as f:
            for size in (1 << 16, 4096, 512, 1):
                try:
                    while True:
                        f.write(b"\0" * size)
                except OSError:
                    pass
        st_w, d_w = S.json("POST", "/api/v1/subjects", {"code": "FULL"}, headers=h)
        st_l, d_l = login(S, "mel", PW["mel"])
        st_r, d_r = S.json("GET", "/api/v1/subjects", headers=h)
        print("row 11: disk full: create a subject -> %d %s" % (st_w, d_w))
        print("row 11: disk full: correct login -> %d %s" % (st_l, d_l))
        print("row 11: disk full: list subjects -> %d" % st_r)
        assert_error(st_w, d_w, 507, "insufficient_storage", None, "a write on a full disk")
        assert_error(st_l, d_l, 507, "insufficient_storage", None, "a login on a full disk")
        for d in (d_w, d_l):
            check("disk is full" in d["error"]["message"], d)
        check(st_r == 200 and [x["code"] for x in d_r["items"]] == ["BEFORE"], (st_r, d_r))
        os.unlink(filler)
        S.json("POST", "/api/v1/subjects", {"code": "AFTER"}, headers=h, expect=201)
        st, d = login(S, "mel", PW["mel"])
        check(st == 200, ("login once space is freed", st, d))
        print("row 11: space freed: writes and logins work again")
    finally:
        if S:
            S.cleanup()
        if subprocess.run(["umount", mnt], capture_output=True).returncode != 0:
            subprocess.run(["umount", "-l", mnt], capture_output=True)


def pg_storage_errors():
    """PostgreSQL: the disk under the test's cluster is not the test's to
    fill; triggers raise what PostgreSQL raises then (SQLSTATE 53100
    disk_full, 58030 io_error) on the server's inserts, through the real
    driver and server."""
    S = accounts_server("row11pg")
    con = connect(S.db)
    try:
        h = session(S, "mel")
        for state, status, code, text in (
                ("disk_full", 507, "insufficient_storage",
                 'could not extend file "base/1/2": No space left on device'),
                ("io_error", 503, "storage_error",
                 'could not read block 7 in file "base/1/2": Input/output error')):
            con.execute("CREATE OR REPLACE FUNCTION sl_test_fault() RETURNS trigger"
                        " LANGUAGE plpgsql AS $$ BEGIN RAISE EXCEPTION '%s' USING ERRCODE = '%s';"
                        " END $$;"
                        "CREATE TRIGGER sl_fault_s BEFORE INSERT ON subjects FOR EACH ROW"
                        " EXECUTE FUNCTION sl_test_fault();"
                        "CREATE TRIGGER sl_fault_l BEFORE INSERT OR UPDATE ON login_failures"
                        " FOR EACH ROW EXECUTE FUNCTION sl_test_fault();" % (text, state))
            st_w, d_w = S.json("POST", "/api/v1/subjects", {"code": "F" + state[:4]}, headers=h)
            st_l, d_l = login(S, "mel", PW["mel"])
            st_r, _ = S.json("GET", "/api/v1/subjects", headers=h)
            print("row 11 (PostgreSQL %s): create a subject -> %d %s; correct login -> %d; "
                  "list -> %d" % (state, st_w, d_w, st_l, st_r))
            assert_error(st_w, d_w, status, code, None, "a write on " + state)
            assert_error(st_l, d_l, status, code, None, "a login on " + state)
            check(st_r == 200, st_r)
            con.execute("DROP TRIGGER sl_fault_s ON subjects;"
                        "DROP TRIGGER sl_fault_l ON login_failures")
        S.json("POST", "/api/v1/subjects", {"code": "AFTER"}, headers=h, expect=201)
    finally:
        S.cleanup()


def http_status(sock):
    data = b""
    while b"\r\n\r\n" not in data:
        chunk = sock.recv(65536)
        if not chunk:
            break
        data += chunk
    return int(data.split(b" ")[1]) if data.startswith(b"HTTP/") else 0, data


def staged(db):
    con = connect(db)
    try:
        return con.execute("SELECT (SELECT count(*) FROM uploads),"
                           " (SELECT coalesce(sum(length(data)), 0) FROM upload_parts)"
                           ).fetchone()
    finally:
        con.close()


def test_row11_second_server_keeps_uploads():
    """A second server starting on the database, and renewing its lease,
    leaves the first one's upload in progress; the first finishes it."""
    A = accounts_server("row11a", ["--hold-max", "0"], demo=True)  # staged, not held
    B = None
    try:
        tok = token_of(A, "mel")
        payload = A.request("GET", "/api/v1/trials/1/files/1", headers=tok)[2]
        check(len(payload) > 2 * (256 << 10), "demo file smaller than two parts")
        sid = A.json("POST", "/api/v1/subjects", {"code": "TWO"}, headers=tok, expect=201)[1]["id"]
        tid = A.json("POST", "/api/v1/trials", {"subject_id": sid, "condition": "overground"},
                     headers=tok, expect=201)[1]["id"]
        sock = socket.create_connection(("127.0.0.1", A.port), timeout=30)
        sock.sendall(("POST /api/v1/trials/%d/files?name=two.c3d HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                      "Authorization: %s\r\nContent-Type: application/octet-stream\r\n"
                      "Content-Length: %d\r\n\r\n" % (tid, tok["Authorization"], len(payload))
                      ).encode())
        half = len(payload) // 2
        sock.sendall(payload[:half])
        t0 = time.time()
        while staged(A.db)[1] == 0 and time.time() - t0 < 10:
            time.sleep(0.05)
        before = staged(A.db)
        check(before[1] > 0, "no part staged")
        os.makedirs(os.path.join(TMP, "row11b"), exist_ok=True)
        B = Server([], db=A.path, tmp=os.path.join(TMP, "row11b")).start()
        time.sleep(6)  # B's start and a renewal of both leases (every 5 s)
        after = staged(A.db)
        sock.sendall(payload[half:])
        st, resp = http_status(sock)
        sock.close()
        print("row 11: A's upload staged %s (rows, bytes); after B's start and a lease "
              "renewal %s; A's answer to the rest: %d" % (before, after, st))
        check(after[0] == before[0] and after[1] >= before[1],
              "the second server removed the first one's staged parts")
        check(st == 201, ("the upload after the second server's start", st, resp[:300]))
        # a gone server's parts (lease ran out, another host) are removed
        con = connect(A.db)
        old = int(time.time()) - 3600
        con.execute("INSERT INTO servers (id, host, pid, started, seen) VALUES (?, ?, ?, ?, ?)",
                    (987654, "gone-host boot pid:[1]", 4242, old, old))
        con.execute("INSERT INTO uploads (trial_id, name, received, created, server_id)"
                    " VALUES (?, ?, ?, ?, ?)", (tid, "ghost.c3d", 0, "2026-01-01T00:00:00.000Z",
                                                987654))
        con.commit()
        con.close()
        t0 = time.time()
        while staged(A.db)[0] > 0 and time.time() - t0 < 15:
            time.sleep(0.2)
        left = staged(A.db)
        print("row 11: a gone server's upload removed after %.1f s (lease 60 s run out)"
              % (time.time() - t0))
        check(left[0] == 0, "a gone server's upload is still there: %s" % (left,))
    finally:
        if B:
            B.stop()
        A.cleanup()  # drops the database (PostgreSQL) once both have stopped
        if B:
            B.cleanup()


if __name__ == "__main__":
    try:
        run([test_row3_success_of_another_account, test_row3_own_typos,
             test_row4_rotating_ipv6, test_row5_token_secret_at_rest, test_row11_disk_full,
             test_row11_second_server_keeps_uploads])
    finally:
        shutil.rmtree(TMP, ignore_errors=True)
