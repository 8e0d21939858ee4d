#!/usr/bin/env python3
"""compare_listings.py: the same read requests sent to two strikelab servers
on the same database (say an old and a new build), their answers compared
byte for byte: strike listings with every filter, sort, order and several
pages, one strike, the CSV export, the subject and trial listings and the
analyses that read the strike listing. Prints how many answers were equal
and the first differences; exits 1 if any answer differs.

Usage: scripts/compare_listings.py http://127.0.0.1:PORT_A http://127.0.0.1:PORT_B
(both servers in open mode, or STRIKELAB_TOKEN set to an API token valid on
both). The values of the filters (subjects, trials, tags, conditions,
dates) are taken from the first server's own listings.
"""
import json
import os
import sys
import urllib.error
import urllib.parse
import urllib.request


def fetch(base, path, body=None):
    req = urllib.request.Request(base + path, data=body, method="POST" if body else "GET")
    tok = os.environ.get("STRIKELAB_TOKEN")
    if tok:
        req.add_header("Authorization", "Bearer " + tok)
    if body:
        req.add_header("Content-Type", "application/json")
    try:
        with urllib.request.urlopen(req, timeout=60) as r:
            return r.status, r.read()
    except urllib.error.HTTPError as e:
        return e.code, e.read()


def listings(a):
    subjects = json.loads(fetch(a, "/api/v1/subjects?limit=1000")[1])["items"]
    trials = json.loads(fetch(a, "/api/v1/trials?limit=1000")[1])["items"]
    total = json.loads(fetch(a, "/api/v1/strikes?limit=1&excluded=all")[1])["total"]
    tags = sorted({t for tr in trials for t in tr.get("tags") or []})
    conditions = sorted({tr["condition"] for tr in trials if tr.get("condition")})
    days = sorted({tr["created"][:10] for tr in trials})
    filters = [{}, {"excluded": "true"}, {"excluded": "all"}, {"foot": "left"},
               {"foot": "right", "excluded": "all"}]
    filters += [{"pattern": p} for p in ("RFS", "MFS", "FFS")]
    filters += [{"subject_id": s["id"]} for s in subjects[:4]]
    filters += [{"trial_id": t["id"]} for t in trials[:4]]
    filters += [{"tag": t} for t in tags[:4]] + [{"tag": "no-such-tag"}]
    filters += [{"condition": c} for c in conditions[:3]]
    if days:
        filters += [{"from": days[0]}, {"to": days[-1]}, {"from": days[0], "to": days[0]},
                    {"from": "2999-01-01"}]
    if subjects and tags:
        filters.append({"subject_id": subjects[0]["id"], "tag": tags[0], "excluded": "all",
                        "foot": "left"})
    paths = []
    pages = [{"limit": 1}, {"limit": 2}, {"limit": 1, "offset": 3}, {"limit": 7, "offset": 5},
             {"limit": 100}, {"limit": 101}, {"limit": 1000}, {},
             {"limit": 1, "offset": total + 5}]
    for f in filters:
        for pg in pages:
            paths.append("/api/v1/strikes?" + urllib.parse.urlencode({**f, **pg}))
    for sort in ("id", "onset", "si", "created", "subject", "pattern", "foot"):
        for order in ("asc", "desc"):
            for pg in ({"limit": 1}, {"limit": 3, "offset": 2}, {"limit": 50}, {"limit": 500}):
                for f in ({}, {"excluded": "all"}, {"foot": "right"}):
                    paths.append("/api/v1/strikes?" + urllib.parse.urlencode(
                        {**f, "sort": sort, "order": order, **pg}))
    first = json.loads(fetch(a, "/api/v1/strikes?limit=20&excluded=all")[1])["items"]
    paths += ["/api/v1/strikes/%d" % s["id"] for s in first]
    paths += ["/api/v1/export/strikes.csv", "/api/v1/export/strikes.csv?limit=3&offset=1&sort=si",
              "/api/v1/subjects?limit=2", "/api/v1/subjects", "/api/v1/trials?limit=3&offset=1",
              "/api/v1/trials"]
    posts = [("/api/v1/analyses/" + kind, json.dumps(body).encode())
             for kind in ("sweep", "models", "correlation")
             for body in ({}, {"excluded": "all"}, {"foot": "left"})]
    return paths, posts


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    a, b = sys.argv[1].rstrip("/"), sys.argv[2].rstrip("/")
    paths, posts = listings(a)
    same, diff, statuses = 0, [], {}
    for path, body in [(p, None) for p in paths] + posts:
        ra, rb = fetch(a, path, body), fetch(b, path, body)
        statuses[ra[0]] = statuses.get(ra[0], 0) + 1
        if ra == rb:
            same += 1
        else:
            diff.append((path, ra, rb))
    print("%d of %d answers equal byte for byte (statuses %s)" % (
        same, same + len(diff), ", ".join("%d: %d" % kv for kv in sorted(statuses.items()))))
    for path, ra, rb in diff[:5]:
        print("differs: %s\n  A %d %s\n  B %d %s" % (path, ra[0], ra[1][:300], rb[0], rb[1][:300]))
    sys.exit(1 if diff else 0)


if __name__ == "__main__":
    main()
