#!/usr/bin/env python3
"""client.py: an example client of the strikelab lab server for other tools,
using only Python's standard library.

It creates a subject and a trial, uploads a recording as the raw request
body (what `curl --data-binary @run.c3d` does), lists the strikes the
pipeline found, and fetches an SI sweep of them grouped by pattern.

    python3 examples/client.py --url http://127.0.0.1:8080 run.c3d [more files of the trial]
    STRIKELAB_TOKEN=slt_... python3 examples/client.py --url https://lab.example.org run.c3d

On a server with accounts, create a token in the web front end (or
POST /api/v1/tokens) and pass it in STRIKELAB_TOKEN or --token.
"""
import argparse
import json
import os
import sys
import urllib.error
import urllib.parse
import urllib.request


class Client:
    def __init__(self, url, token=None):
        self.url = url.rstrip("/")
        self.token = token

    def call(self, method, path, body=None, raw=None):
        headers = {"Accept": "application/json"}
        data = None
        if raw is not None:
            data = raw
            headers["Content-Type"] = "application/octet-stream"
        elif body is not None:
            data = json.dumps(body).encode()
            headers["Content-Type"] = "application/json"
        if self.token:
            headers["Authorization"] = "Bearer " + self.token
        req = urllib.request.Request(self.url + path, data=data, method=method, headers=headers)
        try:
            with urllib.request.urlopen(req, timeout=120) as r:
                text = r.read()
                return json.loads(text) if text else None
        except urllib.error.HTTPError as e:
            try:
                err = json.loads(e.read())["error"]
            except (ValueError, KeyError):
                err = {"code": str(e.code), "message": e.reason, "field": ""}
            raise SystemExit("%s %s: %d %s: %s (field %r)" % (method, path, e.code, err["code"],
                                                              err["message"], err["field"]))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("files", nargs="+", help="the trial's files (.c3d, .trc + .mot, .csv)")
    ap.add_argument("--url", default=os.environ.get("STRIKELAB_URL", "http://127.0.0.1:8080"))
    ap.add_argument("--token", default=os.environ.get("STRIKELAB_TOKEN"))
    ap.add_argument("--subject", default="CLIENT-01", help="subject code (created if new)")
    ap.add_argument("--condition", default="overground", choices=["overground", "treadmill"])
    ap.add_argument("--json", action="store_true", help="print the results as one JSON object")
    a = ap.parse_args(argv)
    c = Client(a.url, a.token)

    found = c.call("GET", "/api/v1/subjects?q=" + urllib.parse.quote(a.subject))["items"]
    subject = next((s for s in found if s["code"] == a.subject), None)
    if subject is None:
        subject = c.call("POST", "/api/v1/subjects", {"code": a.subject})
    trial = c.call("POST", "/api/v1/trials", {"subject_id": subject["id"],
                                              "condition": a.condition, "tags": ["client.py"]})
    for path in a.files:
        with open(path, "rb") as f:
            data = f.read()
        name = urllib.parse.quote(os.path.basename(path))
        up = c.call("POST", "/api/v1/trials/%d/files?name=%s" % (trial["id"], name), raw=data)
    strikes = c.call("GET", "/api/v1/strikes?trial_id=%d&excluded=all&sort=onset&limit=1000"
                     % trial["id"])["items"]
    sweep = c.call("POST", "/api/v1/analyses/sweep",
                   {"filter": {"trial_id": trial["id"]}, "group_by": "pattern", "model": "full",
                    "si": {"from": 0, "to": 1, "step": 0.1}})
    if a.json:
        json.dump({"trial": up["trial"], "strikes": strikes, "sweep": sweep}, sys.stdout)
        print()
        return 0
    t = up["trial"]
    print("trial %d: %s, %d strikes %s" % (t["id"], t["status"], len(strikes), t["reason"] or ""))
    for s in strikes:
        full = s["indicators"]["full"]
        print("  %-5s onset %6.3f s  SI %-6s %-3s  F_imp %-6s BW  Tc %s J" % (
            s["foot"], s["onset"], "%.3f" % s["si"] if s["si"] is not None else "-",
            s["pattern"] or "-",
            "%.2f" % s["force"]["F_imp"] if s["force"]["F_imp"] is not None else "-",
            "%.3f" % full["Tc"] if full.get("Tc") is not None else "-"))
    for g in sweep["groups"]:
        print("  sweep %s (n=%d): Tc from %.3f J at SI 0 to %.3f J at SI 1" % (
            g["key"], g["n"], g["Tc_mean"][0], g["Tc_mean"][-1]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
