#!/usr/bin/env python3
"""soak.py: mixed hostile and ordinary traffic against one `strikelab serve`
for a while (a program, not a timed test; figures in docs/server.md).

    scripts/soak.py [--seconds 300] [--bin build-release/server/strikelab]

Starts a server on a free port with a fresh database (accounts mode), then
runs side by side: small reads, evaluate calls, uploads of the real running
files of ../shared/data/real (synthetic trials where that folder is absent),
downloads read slowly, uploads aborted half-way, pipelined requests never
read, and a backup every 30 s. At the end it prints the requests served,
errors by kind, the server's peak resident memory and open descriptors, and
checks that every acknowledged upload is stored with the SHA-256 of the bytes
sent. Exit status 1 if any acknowledged upload differs or the server died."""
import argparse
import collections
import hashlib
import http.client
import json
import os
import random
import re
import socket
import sqlite3
import subprocess
import sys
import tempfile
import threading
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
ap = argparse.ArgumentParser()
ap.add_argument("--seconds", type=float, default=300)
ap.add_argument("--bin", default=os.path.join(ROOT, "build-release", "server", "strikelab"))
args = ap.parse_args()

tmp = tempfile.mkdtemp(prefix="sl-soak-")
db = os.path.join(tmp, "lab.db")
pw = os.path.join(tmp, "pw")
with open(pw, "w") as f:
    f.write("soak-pass-123\n")
subprocess.run([args.bin, "user", "add", "sam", "--role", "member", "--password-file", pw,
                "--db", db], check=True, capture_output=True)
log = open(os.path.join(tmp, "server.log"), "wb")
proc = subprocess.Popen([args.bin, "serve", "--db", db, "--port", "0", "--no-demo"],
                        stdout=subprocess.PIPE, stderr=log)
port = None
while port is None:
    line = proc.stdout.readline()
    if not line:
        sys.exit("server did not start; see %s" % log.name)
    m = re.search(rb":(\d+)/ \(database", line)
    port = int(m.group(1)) if m else None


def request(method, path, body=None, headers=None, timeout=30):
    c = http.client.HTTPConnection("127.0.0.1", port, timeout=timeout)
    c.request(method, path, body=body, headers=headers or {})
    r = c.getresponse()
    data = r.read()
    c.close()
    return r.status, r.getheaders(), data


st, h, body = request("POST", "/api/v1/auth/login",
                      json.dumps({"name": "sam", "password": "soak-pass-123"}),
                      {"Content-Type": "application/json"})
cookie = dict(h)["Set-Cookie"].split(";")[0]
csrf = json.loads(body)["csrf_token"]
st, h, body = request("POST", "/api/v1/tokens", json.dumps({"name": "soak"}),
                      {"Content-Type": "application/json", "Cookie": cookie,
                       "X-CSRF-Token": csrf})
TOKEN = json.loads(body)["token"]
AUTH = {"Authorization": "Bearer " + TOKEN}
JSON = dict(AUTH, **{"Content-Type": "application/json"})

shared = os.path.join(ROOT, "..", "shared", "data", "real")
files = []
for rel in ("fukuchi-bmc-ric/RBDS001runT35.c3d", "nimblephysics/JA1Gait35.c3d",
            "zmp-opensim-hamner2013/Run_3.trc", "opensim-models/subject02_running.trc",
            "btk-data/Eb015pi.c3d"):
    p = os.path.join(shared, rel)
    if os.path.exists(p):
        files.append((os.path.basename(p), open(p, "rb").read()))
if not files:
    out = os.path.join(tmp, "synth.c3d")
    subprocess.run([args.bin, "synth", "--format", "c3d", "-o", out], check=True)
    files.append(("synth.c3d", open(out, "rb").read()))
with open(os.path.join(ROOT, "docs", "examples", "rfs_state.json"), "rb") as f:
    STATE = f.read()

stats = collections.Counter()
acked = []  # (file id, sha256)
lock = threading.Lock()
stop = threading.Event()


def count(kind):
    with lock:
        stats[kind] += 1


def new_trial():
    st, h, b = request("POST", "/api/v1/subjects",
                       json.dumps({"code": "S%d" % random.randrange(10**9)}), JSON)
    sid = json.loads(b)["id"]
    st, h, b = request("POST", "/api/v1/trials", json.dumps({"subject_id": sid,
                                                            "condition": "treadmill",
                                                            "belt_speed": 3.5}), JSON)
    return json.loads(b)["id"]


def loop(fn):
    def run():
        while not stop.is_set():
            try:
                fn()
            except (OSError, http.client.HTTPException) as e:
                count("client error: %s" % type(e).__name__)
    return run


def reads():
    st, h, b = request("GET", "/api/v1/subjects?limit=20", headers=AUTH)
    count("read %d" % st)
    st, h, b = request("GET", "/api/v1/strikes?limit=50", headers=AUTH)
    count("read %d" % st)


def evaluate():
    st, h, b = request("POST", "/api/v1/evaluate", STATE, JSON)
    count("evaluate %d" % st)


def uploads():
    name, data = random.choice(files)
    tid = new_trial()
    st, h, b = request("POST", "/api/v1/trials/%d/files?name=%s" % (tid, name), data,
                       dict(AUTH, **{"Content-Type": "application/octet-stream"}), timeout=120)
    count("upload %d" % st)
    if st == 201:
        f = json.loads(b)["file"]
        with lock:
            acked.append((f["id"], hashlib.sha256(data).hexdigest(), len(data)))
        # read it back, slowly
        s = socket.create_connection(("127.0.0.1", port), timeout=30)
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8192)
        s.sendall(("GET /api/v1/trials/%d/files/%d HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                   "Authorization: Bearer %s\r\nConnection: close\r\n\r\n"
                   % (tid, f["id"], TOKEN)).encode())
        got = 0
        t0 = time.time()
        while time.time() - t0 < 5:
            chunk = s.recv(4096)
            if not chunk:
                break
            got += len(chunk)
            time.sleep(0.01)
        s.close()
        count("slow download")


def aborted():
    tid = new_trial()
    name, data = random.choice(files)
    s = socket.create_connection(("127.0.0.1", port), timeout=10)
    s.sendall(("POST /api/v1/trials/%d/files?name=cut.c3d HTTP/1.1\r\nHost: 127.0.0.1\r\n"
               "Authorization: Bearer %s\r\nContent-Length: %d\r\n\r\n"
               % (tid, TOKEN, len(data))).encode())
    s.sendall(data[:len(data) // 2])
    time.sleep(0.2)
    s.close()
    count("aborted upload")


def unread():
    s = socket.create_connection(("127.0.0.1", port), timeout=10)
    s.setblocking(False)
    try:
        s.send(b"GET /api/v1/subjects HTTP/1.1\r\nHost: 127.0.0.1\r\n"
               b"Authorization: Bearer slt_bogus\r\n\r\n" * 500)
    except BlockingIOError:
        pass
    time.sleep(2)
    s.close()
    count("unread pipeline")


def backup():
    for _ in range(30):
        if stop.is_set():
            return
        time.sleep(1)
    r = subprocess.run([args.bin, "backup", os.path.join(tmp, "backup.db"), "--db", db],
                       capture_output=True, timeout=120)
    count("backup %s" % ("ok" if r.returncode == 0 else "failed"))


def proc_status():
    rss = 0
    with open("/proc/%d/status" % proc.pid) as f:
        for line in f:
            if line.startswith("VmHWM:"):
                rss = int(line.split()[1])
    return rss, len(os.listdir("/proc/%d/fd" % proc.pid))


kinds = [reads] * 4 + [evaluate] * 2 + [uploads] * 2 + [aborted, unread, backup]
threads = [threading.Thread(target=loop(k)) for k in kinds]
t0 = time.time()
for t in threads:
    t.start()
try:
    while time.time() - t0 < args.seconds and proc.poll() is None:
        time.sleep(1)
finally:
    stop.set()
    for t in threads:
        t.join()
time.sleep(1)
alive = proc.poll() is None
peak, fds = proc_status() if alive else (0, 0)
proc.terminate()
t_stop = time.time()
proc.wait(30)
t_stop = time.time() - t_stop

con = sqlite3.connect(db)
bad = 0
for fid, sha, n in acked:
    row = con.execute("SELECT sha256, size, data FROM trial_files WHERE id = ?", (fid,)).fetchone()
    if not row or row[0] != sha or row[1] != n or hashlib.sha256(row[2]).hexdigest() != sha:
        bad += 1
con.close()
served = sum(v for k, v in stats.items() if not k.startswith("client"))
print("soak: %.0f s against strikelab serve (port %d), files: %s" % (
    time.time() - t0 - t_stop, port, ", ".join(n for n, _ in files)))
print("  requests and scenarios done: %d" % served)
for k, v in sorted(stats.items()):
    print("    %-32s %d" % (k, v))
print("  server alive at the end: %s; peak RSS %.1f MiB; open descriptors %d; "
      "stopped in %.2f s after SIGTERM" % (alive, peak / 1024, fds, t_stop))
print("  acknowledged uploads: %d, stored with another SHA-256 or size: %d" % (len(acked), bad))
sys.exit(1 if bad or not alive else 0)
