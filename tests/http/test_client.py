"""test_client.py: examples/client.py (standard library only) against the
live server: it uploads a trial, lists its strikes and fetches a sweep."""
import json
import os
import subprocess
import sys
import tempfile

from slserver import SOURCE, Server, check, run

S = Server(demo=True).start()


def test_example_client():
    data = S.request("GET", "/api/v1/trials/1/files/1")[2]
    path = os.path.join(tempfile.mkdtemp(prefix="sl-client-"), "demo_run.c3d")
    with open(path, "wb") as f:
        f.write(data)
    client = os.path.join(SOURCE, "examples", "client.py")
    r = subprocess.run([sys.executable, client, "--url", "http://127.0.0.1:%d" % S.port, "--json",
                        path], capture_output=True, timeout=300)
    check(r.returncode == 0, r.stderr.decode())
    doc = json.loads(r.stdout)
    check(doc["trial"]["status"] == "analysed" and len(doc["strikes"]) > 0, doc["trial"])
    check(doc["sweep"]["groups"] and len(doc["sweep"]["si"]) == 11, doc["sweep"])
    r = subprocess.run([sys.executable, client, "--url", "http://127.0.0.1:%d" % S.port, path],
                       capture_output=True, timeout=300)
    check(r.returncode == 0 and b"strikes" in r.stdout and b"sweep" in r.stdout, r.stdout)
    print(r.stdout.decode())
    r = subprocess.run([sys.executable, client, "--url", "http://127.0.0.1:%d" % S.port,
                        "--subject", "", path], capture_output=True, timeout=60)
    check(r.returncode != 0 and b"400" in r.stderr, r.stderr)


def test_stop():
    check(S.stop() == 0, S.read_log())


if __name__ == "__main__":
    try:
        run([test_example_client, test_stop])
    finally:
        S.cleanup()
