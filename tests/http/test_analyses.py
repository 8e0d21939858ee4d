"""test_analyses.py: the demo data: its real public trial (RBDS001 of
Fukuchi et al. 2017, server/demo/: analysed with its static trial, the
subject's body mass, its credit in the notes; checked against
`strikelab analyze` on the same files, then deleted with its subject), then
strikes and analyses on the four synthetic runners (RFS and FFS trials with
stride-to-stride variability): filters,
sorting, pages, exclusion and relabelling, the CSV export, SI sweeps per
group, model comparison, group t-tests on per-subject means or strikes,
one-way ANOVA and Kruskal-Wallis, grouping by footwear, tags and free-text
conditions, incomplete strikes left out, and the Tc vs F_imp correlation,
checked against an independent computation here."""
import csv
import hashlib
import io
import json
import math
import os
import re
import subprocess

from slserver import BIN, SHARED, SLOWDOWN, SOURCE, Server, assert_error, check, run

S = Server(demo=True).start()


def strikes(q=""):
    st, doc = S.json("GET", "/api/v1/strikes?limit=1000" + q, expect=200)
    return doc["items"]


def complete(s):
    """what the analyses use unless asked: status ok, known foot, a pattern"""
    return s["status"] == "ok" and s["foot"] in ("left", "right") and bool(s["pattern"])


CREDIT = ("Fukuchi RK, Fukuchi CA, Duarte M (2017)", "PeerJ 5:e3298", "https://doi.org/10.7717/peerj.3298",
          "CC BY 4.0", "https://creativecommons.org/licenses/by/4.0/")


def credits_md5():
    """file name -> md5 from the table of server/demo/CREDITS.md"""
    with open(os.path.join(SOURCE, "server", "demo", "CREDITS.md"), encoding="utf-8") as f:
        return dict(re.findall(r"^\| `([^`]+\.c3d)` \| \d+ \| `([0-9a-f]{32})`", f.read(), re.M))


def test_demo_real_trial():
    """the demo's real public runner: RBDS001 with the dataset's mass and
    height, its static trial and its 30 s treadmill trial, tagged demo and
    real, analysed with strikes, the credit in the notes, the bytes those
    of server/demo/ (md5 of CREDITS.md; and of ../shared's copy when present)"""
    st, subj = S.json("GET", "/api/v1/subjects?q=RBDS001", expect=200)
    check(len(subj["items"]) == 1, subj)
    sub = subj["items"][0]
    check(sub["code"] == "RBDS001" and sub["mass"] == 62 and sub["height"] == 1.81 and sub["sex"] == "m", sub)
    check(all(c in sub["notes"] for c in CREDIT), sub["notes"])
    st, real = S.json("GET", "/api/v1/trials?tag=real", expect=200)
    check(real["total"] == 2 and all(t["subject_id"] == sub["id"] and "demo" in t["tags"] for t in real["items"]), real)
    static = [t for t in real["items"] if t["kind"] == "static"]
    run_ = [t for t in real["items"] if t["kind"] == "running"]
    check(len(static) == 1 and len(run_) == 1, real)
    static, run_ = static[0], run_[0]
    for t in (static, run_):
        check(all(c in t["notes"] for c in CREDIT), t["notes"])
        check(t["status"] == "analysed", t)
    check(static["strikes"] == 0 and run_["strikes"] >= 80, (static["strikes"], run_["strikes"]))
    check(run_["condition"] == "treadmill" and run_["belt_speed"] == 3.5, run_)
    # a lower-body marker set: hat and 4seg with the upper body estimated and
    # its range, in the API and the CSV (issue 19); full not computed
    ks = strikes("&trial_id=%d" % run_["id"])
    ok = [k for k in ks if k["status"] == "ok"]
    check(len(ok) >= 80, len(ok))
    for k in ok:
        hat = k["indicators"]["hat"]
        check(hat["upper_body"] == "estimated" and hat["range"]["m_eff"][0] <= hat["m_eff"]
              <= hat["range"]["m_eff"][1], hat)
        check(k["indicators"]["full"]["Tc"] is None and k["indicators"]["3seg"]["upper_body"] == "none", k)
    st, h, data = S.request("GET", "/api/v1/export/strikes.csv?trial_id=%d" % run_["id"])
    rows = list(csv.DictReader(io.StringIO(data.decode())))
    hats = [r for r in rows if r["model"] == "hat" and r["status"] == "ok"]
    check(hats and all(r["indicators.upper_body"] == "estimated" and
                       float(r["indicators.range.Tc.0"]) <= float(r["indicators.Tc"])
                       <= float(r["indicators.range.Tc.1"]) for r in hats), hats[:2])
    st, synth = S.json("GET", "/api/v1/trials?tag=synthetic", expect=200)
    check(synth["total"] == 9 and not any("real" in t["tags"] for t in synth["items"]), synth["total"])
    # the stored bytes: unmodified, as CREDITS.md lists them
    md5 = credits_md5()
    check(set(md5) == {"RBDS001runT35.c3d", "RBDS001static.c3d"}, md5)
    for t in (static, run_):
        st, one = S.json("GET", "/api/v1/trials/%d" % t["id"], expect=200)
        check(len(one["files"]) == 1, one["files"])
        f = one["files"][0]
        st, h, data = S.request("GET", "/api/v1/trials/%d/files/%d" % (t["id"], f["id"]))
        check(st == 200 and hashlib.md5(data).hexdigest() == md5[f["name"]], (f["name"], st, len(data)))
        check(hashlib.sha256(data).hexdigest() == f["sha256"], f)
        src = os.path.join(SOURCE, "server", "demo", f["name"])
        with open(src, "rb") as fh:
            check(fh.read() == data, "%s differs from %s" % (f["name"], src))
        shared = os.path.join(SHARED, "data", "real", "fukuchi-bmc-ric", f["name"]) if SHARED else ""
        if shared and os.path.exists(shared):
            with open(shared, "rb") as fh:
                check(fh.read() == data, "%s differs from %s" % (f["name"], shared))
        else:
            print("     (no ../shared: the copy in /work/shared/data/real is not compared)")
    st, one = S.json("GET", "/api/v1/trials/%d" % run_["id"], expect=200)
    q, p = one["quality"], one["processing"]["params"]
    # analysed like an upload: the subject's mass, the static trial's joint centres
    check(q["body_mass_source"] == "subject" and q["body_mass"] == 62, (q["body_mass_source"], q["body_mass"]))
    check(abs(q["body_mass_grf"] - 62) < 5, q["body_mass_grf"])  # the force plate agrees within 5 kg
    check(p["static_trial"]["id"] == static["id"] and q["joint_centres"]["static_trial"] == "RBDS001static.c3d",
          (p["static_trial"], q["joint_centres"]["static_trial"]))
    check(q["joint_centres"]["points"]["knee_r"]["method"] == "static", q["joint_centres"]["points"])
    st, ks = S.json("GET", "/api/v1/strikes?limit=1000&excluded=all&sort=onset&trial_id=%d" % run_["id"], expect=200)
    ks = ks["items"]
    check(len(ks) == run_["strikes"], (len(ks), run_["strikes"]))
    ok = [k for k in ks if k["status"] == "ok"]
    check(len(ok) >= 0.9 * len(ks) and {k["foot"] for k in ok} == {"left", "right"}, len(ok))
    # no upper-body markers: 3seg and 2seg only (docs/pipeline.md)
    check(all(k["indicators"]["full"]["Tc"] is None and "shoulder" in k["indicators"]["full"]["reason"]
              and k["indicators"]["3seg"]["Tc"] > 0 and k["indicators"]["2seg"]["Tc"] > 0 for k in ok),
          ok[0]["indicators"])
    check(all(0.15 < k["force"]["stance_time"] < 0.35 and k["force"]["F_imp"] > 0 for k in ok if k["force"]["F_imp"]),
          "stance times")
    # where each SI comes from (issue 17): the closed list, a measured SI with a
    # spread above 0 and a range holding its raw value, never a clamp with zero
    # spread; the COP SIs near the independent measurement (SI about 0.6)
    SOURCES = {"cop", "fsa_static", "fsa_trial", "stated", "none"}
    check(all(k["si_source"] in SOURCES for k in ks), {k["si_source"] for k in ks})
    check(all(k["si_measured"] and k["si_sd"] > 0 and k["si_range"][0] <= k["si_raw"] <= k["si_range"][1]
              for k in ok), [(k["si_source"], k["si_sd"], k["si_range"]) for k in ok][:3])
    check(not any(k["si"] in (0, 1) and k["si_raw"] == k["si"] for k in ok), "an SI at the sole's end")
    cop = sorted(k["si_raw"] for k in ok if k["si_source"] == "cop" and k["si_sd"] <= 0.085)
    check(len(cop) >= 20 and 0.45 < cop[len(cop) // 2] < 0.7, cop)
    # the same files through the command line: the same strikes
    out = subprocess.run([BIN, "analyze", os.path.join(SOURCE, "server", "demo", "RBDS001runT35.c3d"),
                          "--static", os.path.join(SOURCE, "server", "demo", "RBDS001static.c3d"),
                          "--belt-speed", "3.5", "--compact"], capture_output=True, timeout=120)
    check(out.returncode == 0, out.stderr[-300:])
    cli = sorted(json.loads(out.stdout)["strikes"], key=lambda k: k["onset"])
    check(len(cli) == len(ks), (len(cli), len(ks)))
    check(all(abs(a["onset"] - b["onset"]) < 1e-9 and a["foot"] == b["foot"] for a, b in zip(cli, ks)),
          [(a["onset"], b["onset"]) for a, b in zip(cli, ks)][:3])


def test_upper_body_filter():
    """filter.upper_body (issue 19): any (the default) keeps the demo's
    RBDS001, whose hat has its upper body estimated, with the synthetic
    runners' measured hat and counts the estimated ones; measured leaves them
    out (counted in left_out.upper_body), estimated keeps only them; the force
    indices are not filtered; another value is refused naming the field"""
    def groups(ub, indicator="m_eff"):
        body = {"indicator": indicator, "model": "hat", "group_by": "none"}
        if ub:
            body["filter"] = {"upper_body": ub}
        st, doc = S.json("POST", "/api/v1/analyses/groups", body, expect=200)
        return doc, sum(g["n_strikes"] for g in doc["groups"]), sum(g["n_estimated"] for g in doc["groups"])
    every = [s for s in strikes() if complete(s) and s["si_measured"] and s["indicators"]["hat"].get("m_eff") is not None]
    n_est = sum(1 for s in every if s["indicators"]["hat"]["upper_body"] == "estimated")
    n_meas = sum(1 for s in every if s["indicators"]["hat"]["upper_body"] == "measured")
    check(n_est >= 80 and n_meas > 0, (n_est, n_meas))
    doc, n, e = groups(None)
    check(doc["upper_body"] == "any" and n == n_est + n_meas and e == n_est and doc["left_out"]["upper_body"] == 0,
          (n, e, n_est, n_meas, doc["left_out"]))
    doc, n, e = groups("measured")
    check(n == n_meas and e == 0 and doc["left_out"]["upper_body"] == n_est, (n, e, doc["left_out"]))
    doc, n, e = groups("estimated")
    check(n == n_est and e == n_est and doc["left_out"]["upper_body"] == n_meas, (n, e, doc["left_out"]))
    # a force index has no upper body: nothing left out by the filter
    doc, n, e = groups("measured", "F_imp")
    check(doc["left_out"]["upper_body"] == 0 and e == 0 and n >= n_est, (n, doc["left_out"]))
    st, doc = S.json("POST", "/api/v1/analyses/correlation", {"model": "hat", "x": "F_imp", "y": "m_eff"}, expect=200)
    check(doc["n_estimated"] == n_est and doc["upper_body"] == "any", (doc["n_estimated"], n_est))
    st, doc = S.json("POST", "/api/v1/analyses/correlation",
                     {"model": "hat", "x": "F_imp", "y": "m_eff", "filter": {"upper_body": "measured"}}, expect=200)
    check(doc["n_estimated"] == 0 and doc["n"] == n_meas and doc["left_out"]["upper_body"] == n_est, doc["left_out"])
    # the sweep: the same strikes, counted per group
    sw = lambda ub: S.json("POST", "/api/v1/analyses/sweep", {"model": "hat", "group_by": "none", "si": {"from": 0, "to": 1, "step": 0.5},
                                                             "filter": {"upper_body": ub}}, expect=200)[1]
    doc = sw("any")
    check(doc["upper_body"] == "any" and sum(g["n_estimated"] for g in doc["groups"]) >= 80, doc["groups"])
    doc = sw("measured")
    check(sum(g["n_estimated"] for g in doc["groups"]) == 0 and doc["left_out"]["upper_body"] >= 80, doc["left_out"])
    st, doc = S.json("POST", "/api/v1/analyses/groups", {"model": "hat", "filter": {"upper_body": "guessed"}})
    assert_error(st, doc, 400, "invalid", "filter.upper_body", "unknown upper_body")


def test_delete_real_subject():
    """the real runner goes with its trials (DELETE ?cascade=true); the
    tests below are on the four synthetic runners"""
    st, subj = S.json("GET", "/api/v1/subjects?q=RBDS001", expect=200)
    S.json("DELETE", "/api/v1/subjects/%d?cascade=true" % subj["items"][0]["id"], expect=204)
    st, real = S.json("GET", "/api/v1/trials?tag=real", expect=200)
    check(real["total"] == 0, real)


def test_demo_loaded():
    st, doc = S.json("GET", "/api/v1/trials", expect=200)
    check(doc["total"] == 9 and all(t["status"] == "analysed" for t in doc["items"]), doc)
    st, subj = S.json("GET", "/api/v1/subjects", expect=200)
    check([x["code"] for x in subj["items"]] == ["DEMO-01", "DEMO-02", "DEMO-03", "DEMO-04"], subj)
    rfs, ffs = strikes("&pattern=RFS"), strikes("&pattern=FFS")
    check(len(rfs) >= 4 and len(ffs) >= 4, (len(rfs), len(ffs)))
    check(all(s["si"] < 0.335 for s in rfs) and all(s["si"] >= 0.675 for s in ffs), "SI vs pattern")
    check(all(s["indicators"]["full"]["Tc"] > 0 for s in rfs + ffs), "Tc")


def test_trial_record_and_forces():
    st, t = S.json("GET", "/api/v1/trials/1", expect=200)
    p = t["processing"]
    check(p["pipeline_version"] and p["params"]["inputs"][0]["name"] == "demo_rfs.c3d", p)
    check(len(p["params"]["inputs"][0]["sha256"]) == 64 and "kin_cutoff_hz" in p["params"], p)
    check(set(t["quality"]["points"]) >= {"hip", "ankle_l"} and t["quality"]["nplates"] == 8,
          t["quality"])
    st, f = S.json("GET", "/api/v1/trials/1/forces", expect=200)
    check(len(f["t"]) == len(f["fy"]) > 1000 and f["rate"] > 0, (len(f["t"]), f["rate"]))
    bw = strikes("&trial_id=1")[1]["force"]["body_weight_n"]
    # active peak ~2.4 BW, up to 2 SD (3% each) higher with stride-to-stride variability
    check(2.7 * bw > max(f["fy"]) > 1.5 * bw, (max(f["fy"]), bw))
    st, d = S.json("GET", "/api/v1/trials/999999/forces")
    assert_error(st, d, 404, "not_found", "id", "forces of no trial")
    # a trial recorded without plates: "no force data", not a missing resource
    kin = os.path.join(S.tmp, "kinematics_only.csv")
    r = subprocess.run([BIN, "synth", "--format", "csv", "--strikes", "2", "-o", kin],
                       capture_output=True, timeout=60)
    check(r.returncode == 0, r.stderr)
    st, subj = S.json("GET", "/api/v1/subjects", expect=200)
    st, tr = S.json("POST", "/api/v1/trials", {"subject_id": subj["items"][0]["id"],
                                                 "condition": "overground"}, expect=201)
    with open(kin, "rb") as fh:
        S.json("POST", "/api/v1/trials/%d/files?name=kin.csv" % tr["id"], fh.read(),
               ctype="text/csv", expect=201)
    st, f = S.json("GET", "/api/v1/trials/%d/forces" % tr["id"], expect=200)
    check(f["nplates"] == 0 and f["t"] == [] and f["rate"] is None and
          f["no_force_data"].startswith("no force data"), f)
    S.json("DELETE", "/api/v1/trials/%d" % tr["id"], expect=204)


def test_forces_csv():
    """GET /trials/{id}/forces?format=csv: the JSON series as CSV, with fy_BW
    from the body mass the analysis used (quality.body_mass)."""
    st, f = S.json("GET", "/api/v1/trials/3/forces", expect=200)
    st, t = S.json("GET", "/api/v1/trials/3", expect=200)
    mass = t["quality"]["body_mass"]
    g = S.json("GET", "/api/v1/model", expect=200)[1]["constants"]["gravity"]
    st, h, data = S.request("GET", "/api/v1/trials/3/forces?format=csv")
    check(st == 200 and h.get("content-type", "").startswith("text/csv"), (st, h))
    check("trial-3-forces.csv" in h.get("content-disposition", ""), h)
    rows = list(csv.reader(io.StringIO(data.decode())))
    check(rows[0] == ["t_s", "fy_N", "fx_N", "fy_BW"], rows[0])
    body = rows[1:]
    check(len(body) == len(f["t"]) == len(f["fy"]), (len(body), len(f["t"])))
    bad = [r for r in body if len(r) != 4 or not all(math.isfinite(float(c)) for c in r)]
    check(not bad, bad[:3])
    for k in (0, len(body) // 2, len(body) - 1):
        r = [float(c) for c in body[k]]
        check(abs(r[0] - f["t"][k]) < 1e-9 and abs(r[1] - f["fy"][k]) <= 1e-9 * max(1, abs(r[1])), (r, k))
        check(abs(r[2] - f["fx"][k]) <= 1e-9 * max(1, abs(r[2])), (r, k))
        check(abs(r[3] - r[1] / (mass * g)) < 1e-9, (r, mass))
    st, d = S.json("GET", "/api/v1/trials/3/forces?format=xml")
    assert_error(st, d, 400, "invalid", "format", "an unknown format")
    st, d = S.json("GET", "/api/v1/trials/999999/forces?format=csv")
    assert_error(st, d, 404, "not_found", "id", "CSV forces of no trial")


def test_filters_sort_pages():
    all_ = strikes("&excluded=all")
    left = strikes("&foot=left")
    check(left and all(s["foot"] == "left" for s in left), left)
    by_si = strikes("&sort=si&order=desc&pattern=RFS")
    sis = [s["si"] for s in by_si]
    check(sis == sorted(sis, reverse=True), sis)
    st, p1 = S.json("GET", "/api/v1/strikes?limit=3&offset=0&sort=id", expect=200)
    st, p2 = S.json("GET", "/api/v1/strikes?limit=3&offset=3&sort=id", expect=200)
    ids = [s["id"] for s in p1["items"] + p2["items"]]
    check(ids == sorted(ids) and len(set(ids)) == 6 and p1["total"] == p2["total"], ids)
    tagged = strikes("&tag=FFS")  # the demo's FFS trials are tagged FFS
    st, tr = S.json("GET", "/api/v1/trials?tag=FFS", expect=200)
    want = sorted(s["id"] for t in tr["items"] for s in strikes("&trial_id=%d" % t["id"]))
    check(tagged and len(tr["items"]) == 4 and sorted(s["id"] for s in tagged) == want,
          "tag filter")
    check(strikes("&tag=nosuchtag") == [], "unknown tag")
    check(strikes("&from=2999-01-01") == [] and len(strikes("&to=2999-01-01&excluded=all")) == len(all_),
          "dates")
    st, one = S.json("GET", "/api/v1/strikes/%d" % by_si[0]["id"], expect=200)
    check(set(one["state"]["points"]) >= {"hip", "ankle_l", "foot_r"}, one["state"])
    check(len(one["indicators"]["full"]["M_eff_v"]) == 2, one["indicators"]["full"])


def test_exclude_and_relabel():
    s = strikes("&pattern=RFS")[0]
    st, doc = S.json("PATCH", "/api/v1/strikes/%d" % s["id"], {"excluded": True}, expect=200)
    check(doc["excluded"] is True, doc)
    check(all(x["id"] != s["id"] for x in strikes()), "excluded strike listed by default")
    check(any(x["id"] == s["id"] for x in strikes("&excluded=true")), "not in excluded=true")
    st, doc = S.json("PATCH", "/api/v1/strikes/%d" % s["id"], {"excluded": False, "label": "MFS"},
                     expect=200)
    check(doc["pattern"] == "MFS" and doc["measured_pattern"] == "RFS" and doc["label"] == "MFS", doc)
    check(any(x["id"] == s["id"] for x in strikes("&pattern=MFS")), "relabelled not found")
    st, doc = S.json("PATCH", "/api/v1/strikes/%d" % s["id"], {"label": None}, expect=200)
    check(doc["pattern"] == "RFS" and doc["label"] is None, doc)


def test_export_csv():
    n = len(strikes())
    st, h, body = S.request("GET", "/api/v1/export/strikes.csv")
    rows = list(csv.DictReader(io.StringIO(body.decode())))
    check(st == 200 and len(rows) == 5 * n, (st, len(rows), n))
    check({r["model"] for r in rows} == {"full", "hat", "4seg", "3seg", "2seg"}, "models")
    check("attachment" in h["content-disposition"], h)
    # the JSON rows' names and numbers: a CSV column is the JSON field at that
    # path (every column: test_same_document.py)
    st, page = S.json("GET", "/api/v1/strikes?limit=1000&sort=id", expect=200)
    by_id = {k["id"]: k for k in page["items"]}
    for r in rows:
        k = by_id[int(r["id"])]
        for name in ("trial_id", "subject_code", "condition", "foot", "onset", "si", "pattern"):
            want = "" if k[name] is None else str(k[name])
            check(r[name] == want or (isinstance(k[name], float) and float(r[name]) == k[name]),
                  "CSV %s %r, JSON %r" % (name, r[name], k[name]))
        check(r["excluded"] == ("true" if k["excluded"] else "false"), r["excluded"])
        check(r["si_source"] == k["si_source"] and
              r["si_measured"] == ("true" if k["si_measured"] else "false"), (r["si_source"], k))
        for name, v in (("si_sd", k["si_sd"]), ("si_raw", k["si_raw"]),
                        ("si_range.0", k["si_range"] and k["si_range"][0]),
                        ("si_range.1", k["si_range"] and k["si_range"][1])):
            check((r[name] == "" and v is None) or float(r[name]) == v, "CSV %s %r, JSON %r" % (name, r[name], v))
        for name in ("F_imp", "stance_time"):
            v = k["force"][name]
            c = r["force." + name]
            check((c == "" and v is None) or float(c) == v, "CSV force.%s %r, JSON %r" % (name, c, v))
        ind = k["indicators"][r["model"]]
        for name in ("T", "Tc", "xi", "m_eff", "chi"):
            v, c = ind.get(name), r["indicators." + name]
            check((c == "" and v is None) or float(c) == v, "CSV indicators.%s %r, JSON %r" % (name, c, v))
        if ind.get("impulse"):
            check(float(r["indicators.impulse.n"]) == ind["impulse"]["n"], "impulse.n")
    st, h, body = S.request("GET", "/api/v1/export/strikes.csv?limit=2&offset=1&sort=id")
    check(len(body.decode().strip().split("\n")) == 1 + 2 * 5, body[:200])
    st, d = S.json("GET", "/api/v1/export/strikes.csv?limit=20001")
    assert_error(st, d, 400, "invalid", "limit", "export limit")


def pearson(x, y):
    n = len(x)
    mx, my = sum(x) / n, sum(y) / n
    sxy = sum((a - mx) * (b - my) for a, b in zip(x, y))
    sxx = sum((a - mx) ** 2 for a in x)
    syy = sum((b - my) ** 2 for b in y)
    return sxy / math.sqrt(sxx * syy), sxy / sxx


def test_correlation_matches_independent_computation():
    st, doc = S.json("POST", "/api/v1/analyses/correlation", {"x": "Tc", "y": "F_imp"}, expect=200)
    ss = [s for s in strikes() if s["indicators"]["full"].get("Tc") is not None
          and s["force"]["F_imp"] is not None]
    x = [s["indicators"]["full"]["Tc"] for s in ss]
    y = [s["force"]["F_imp"] for s in ss]
    r, slope = pearson(x, y)
    check(doc["n"] == len(ss), (doc["n"], len(ss)))
    check(abs(doc["r"] - r) < 1e-8 and abs(doc["slope"] - slope) < 1e-8 * abs(slope), (doc["r"], r))  # listed values have 12 digits
    check(0 <= doc["p"] <= 1, doc["p"])
    st, h, body = S.request("POST", "/api/v1/analyses/correlation?format=csv", {})
    check(st == 200 and body.startswith(b"Tc,F_imp\n") and body.count(b"\n") == len(ss) + 1, body[:80])


def test_groups_ttest():
    st, doc = S.json("POST", "/api/v1/analyses/groups", {"indicator": "Tc", "group_by": "pattern"},
                     expect=200)
    keys = {g["key"]: g["summary"] for g in doc["groups"]}
    check({"RFS", "FFS"} <= set(keys), keys)
    rfs = [s["indicators"]["full"]["Tc"] for s in strikes("&pattern=RFS") if complete(s)]
    check(keys["RFS"]["n"] == len(rfs) and abs(keys["RFS"]["mean"] - sum(rfs) / len(rfs)) < 1e-10,
          keys["RFS"])
    st, doc = S.json("POST", "/api/v1/analyses/groups",
                     {"indicator": "Tc", "a": "RFS", "b": "FFS", "unit": "strikes"}, expect=200)
    t = doc["ttest"]
    check(t["a"] == "RFS" and t["b"] == "FFS" and t["welch"]["p"] < 0.05 and t["student"]["df"] > 0, t)
    check(t["unit"] == "strikes" and t["n_a"] == len(rfs), t)
    # Welch's t from the two groups, computed here
    ffs = [s["indicators"]["full"]["Tc"] for s in strikes("&pattern=FFS") if complete(s)]
    ma, mb = sum(rfs) / len(rfs), sum(ffs) / len(ffs)
    va = sum((v - ma) ** 2 for v in rfs) / (len(rfs) - 1)
    vb = sum((v - mb) ** 2 for v in ffs) / (len(ffs) - 1)
    tw = (ma - mb) / math.sqrt(va / len(rfs) + vb / len(ffs))
    check(abs(t["welch"]["t"] - tw) < 1e-8 * abs(tw), (t["welch"]["t"], tw))
    st, doc = S.json("POST", "/api/v1/analyses/groups", {"a": "nope"})
    assert_error(st, doc, 422, "no_data", "a", "unknown group")
    st, h, body = S.request("POST", "/api/v1/analyses/groups?format=csv", {})
    check(body.startswith(b"group,n,mean,sd"), body[:60])


def mean(v):
    return sum(v) / len(v)


def welch_t(a, b):
    ma, mb = mean(a), mean(b)
    va = sum((x - ma) ** 2 for x in a) / (len(a) - 1)
    vb = sum((x - mb) ** 2 for x in b) / (len(b) - 1)
    return (ma - mb) / math.sqrt(va / len(a) + vb / len(b))


def anova_f(groups):
    allv = [x for g in groups for x in g]
    gm = mean(allv)
    ssb = sum(len(g) * (mean(g) - gm) ** 2 for g in groups)
    ssw = sum((x - mean(g)) ** 2 for g in groups for x in g)
    return (ssb / (len(groups) - 1)) / (ssw / (len(allv) - len(groups)))


def kruskal_h(groups):
    pooled = sorted(x for g in groups for x in g)
    n = len(pooled)
    rank, ties, i = {}, 0.0, 0
    while i < n:
        j = i
        while j < n and pooled[j] == pooled[i]:
            j += 1
        rank[pooled[i]] = (i + 1 + j) / 2.0
        ties += (j - i) ** 3 - (j - i)
        i = j
    h = 12.0 / (n * (n + 1)) * sum(sum(rank[x] for x in g) ** 2 / len(g) for g in groups) - 3 * (n + 1)
    return h / (1 - ties / (n ** 3 - n))


def test_incomplete_strikes_left_out():
    """strikes off the plates (status not ok), of unknown foot or without a
    pattern stay out of every analysis unless filter.include_incomplete"""
    every = strikes()
    good = [s for s in every if complete(s)]
    check(len(good) < len(every), "the demo has off-plate strikes")
    st, doc = S.json("POST", "/api/v1/analyses/groups", {"indicator": "Tc", "group_by": "pattern"},
                     expect=200)
    n = sum(g["n_strikes"] for g in doc["groups"])
    check(n == len(good) and doc["left_out"]["incomplete"] == len(every) - len(good),
          (n, len(good), doc["left_out"]))
    check("none" not in [g["key"] for g in doc["groups"]], doc["groups"])
    st, doc = S.json("POST", "/api/v1/analyses/groups",
                     {"indicator": "Tc", "group_by": "pattern", "filter": {"include_incomplete": True}},
                     expect=200)
    with_tc = [s for s in every if s["indicators"]["full"].get("Tc") is not None]
    check(sum(g["n_strikes"] for g in doc["groups"]) == len(with_tc), doc["left_out"])
    st, doc = S.json("POST", "/api/v1/analyses/correlation", {}, expect=200)
    check(doc["unit"] == "strikes" and doc["left_out"]["incomplete"] == len(every) - len(good), doc["left_out"])
    st, doc = S.json("POST", "/api/v1/analyses/sweep", {"si": {"from": 0, "to": 1, "step": 0.5}},
                     expect=200)
    check(sum(g["n"] for g in doc["groups"]) == len(good), doc["left_out"])
    st, doc = S.json("POST", "/api/v1/analyses/groups", {"filter": {"include_incomplete": 1}})
    assert_error(st, doc, 400, "invalid", "filter.include_incomplete", "not a boolean")


def test_per_subject_means_are_the_default_unit():
    """2+ subjects in each group: the t-test compares per-subject means
    (one value per runner and group); unit strikes on request"""
    good = [s for s in strikes() if complete(s)]
    st, doc = S.json("POST", "/api/v1/analyses/groups", {"indicator": "F_imp", "group_by": "pattern"},
                     expect=200)
    t = doc["ttest"]
    check(doc["unit"] == "auto" and t["unit"] == "subjects" and t["n_a"] == 4 and t["n_b"] == 4, t)
    per = {}
    for s in good:
        per.setdefault(s["pattern"], {}).setdefault(s["subject_id"], []).append(s["force"]["F_imp"])
    a = [mean(v) for _, v in sorted(per[t["a"]].items())]
    b = [mean(v) for _, v in sorted(per[t["b"]].items())]
    tw = welch_t(a, b)
    check(abs(t["welch"]["t"] - tw) < 1e-8 * abs(tw), (t["welch"]["t"], tw))
    check(t["student"]["df"] == 6 and 0 < t["welch"]["p"] < 1, t)
    g = {x["key"]: x for x in doc["groups"]}[t["a"]]
    check(g["n_subjects"] == 4 and abs(g["subject_summary"]["mean"] - mean(a)) < 1e-9, g)
    # the demo is not "too perfect": strike-to-strike SD of F_imp over 2% of its mean
    sd = g["summary"]["sd"] / g["summary"]["mean"]
    check(0.02 < sd < 0.6 and t["welch"]["p"] > 1e-12, (sd, t["welch"]["p"]))
    st, doc = S.json("POST", "/api/v1/analyses/groups",
                     {"indicator": "F_imp", "group_by": "pattern", "unit": "strikes"}, expect=200)
    check(doc["ttest"]["unit"] == "strikes" and doc["ttest"]["n_a"] == len(
        [s for s in good if s["pattern"] == doc["ttest"]["a"]]), doc["ttest"])
    st, doc = S.json("POST", "/api/v1/analyses/groups", {"unit": "runners"})
    assert_error(st, doc, 400, "invalid", "unit", "bad unit")
    st, h, body = S.request("POST", "/api/v1/analyses/groups?format=csv", {"indicator": "F_imp"})
    check(body.split(b"\n")[0].endswith(b",n_subjects,subject_mean,subject_sd"), body[:120])


def test_more_than_two_groups_anova_kruskal():
    """group_by subject: one subject per group, so the tests are on strikes
    (and say so); one-way ANOVA and Kruskal-Wallis over the four runners"""
    good = [s for s in strikes() if complete(s) and s["pattern"] == "RFS"]
    st, doc = S.json("POST", "/api/v1/analyses/groups",
                     {"indicator": "Tc", "group_by": "subject", "filter": {"pattern": "RFS"}}, expect=200)
    om = doc["omnibus"]
    check(om["unit"] == "strikes" and "not independent" in om["note"], om)
    groups = [[s["indicators"]["full"]["Tc"] for s in good if s["subject_code"] == k] for k in om["groups"]]
    check(om["n"] == [len(g) for g in groups] and len(groups) == 4, (om["n"], om["groups"]))
    f = anova_f(groups)
    h = kruskal_h(groups)
    check(abs(om["anova"]["F"] - f) < 1e-7 * f and om["anova"]["df1"] == 3
          and om["anova"]["df2"] == sum(map(len, groups)) - 4, (om["anova"], f))
    check(abs(om["kruskal"]["H"] - h) < 1e-7 * h and om["kruskal"]["df"] == 3, (om["kruskal"], h))
    check(0 <= om["anova"]["p"] <= 1 and 0 <= om["kruskal"]["p"] <= 1, om)
    st, doc = S.json("POST", "/api/v1/analyses/groups", {"indicator": "Tc", "group_by": "pattern"},
                     expect=200)
    check(doc["omnibus"] is None, "two groups: the t-test only")


def test_group_by_footwear_tags_condition():
    st, doc = S.json("POST", "/api/v1/analyses/groups", {"indicator": "F_imp", "group_by": "footwear"},
                     expect=200)
    check(sorted(g["key"] for g in doc["groups"]) == ["minimal shoe", "neutral trainer"], doc["groups"])
    check(doc["ttest"]["unit"] == "subjects" and doc["ttest"]["n_a"] == 2, doc["ttest"])
    st, doc = S.json("POST", "/api/v1/analyses/groups", {"indicator": "F_imp", "group_by": "tag"},
                     expect=200)
    check(sorted(g["key"] for g in doc["groups"]) == ["FFS,demo,synthetic", "RFS,demo,synthetic"], doc["groups"])
    # free-text conditions: stored, filtered, grouped
    st, t = S.json("POST", "/api/v1/trials", {"subject_id": 2, "condition": "treadmill, 5% incline",
                                              "belt_speed": 3.2}, expect=201)
    check(t["condition"] == "treadmill, 5% incline", t)
    st, lst = S.json("GET", "/api/v1/trials?condition=treadmill,%205%25%20incline", expect=200)
    check([x["id"] for x in lst["items"]] == [t["id"]], lst)
    st, doc = S.json("POST", "/api/v1/trials", {"subject_id": 2, "condition": "a\u0001b"})
    assert_error(st, doc, 400, "invalid", "condition", "control character")
    st, doc = S.json("POST", "/api/v1/trials", {"subject_id": 2, "condition": "x" * 65})
    assert_error(st, doc, 400, "invalid", "condition", "too long")
    S.json("DELETE", "/api/v1/trials/%d" % t["id"], expect=204)
    st, doc = S.json("POST", "/api/v1/analyses/groups", {"indicator": "Tc", "group_by": "condition"},
                     expect=200)
    check(sorted(g["key"] for g in doc["groups"]) == ["overground", "treadmill"], doc["groups"])


def test_models():
    st, doc = S.json("POST", "/api/v1/analyses/models", {"filter": {"pattern": "RFS"}}, expect=200)
    names = [m["model"] for m in doc["models"]]
    check(names == ["full", "hat", "4seg", "3seg", "2seg"], names)
    check(all(m["Tc"]["n"] == doc["n"] for m in doc["models"] if m["Tc"]["n"]), doc)
    st, doc = S.json("POST", "/api/v1/analyses/models", {"models": ["2seg"]}, expect=200)
    check([m["model"] for m in doc["models"]] == ["2seg"], doc)
    st, doc = S.json("POST", "/api/v1/analyses/models", {"models": ["9seg"]})
    assert_error(st, doc, 400, "invalid", "models", "bad model")
    # the CSV says the JSON's numbers in the codec's 12 significant digits
    # (sl_numfmt, %.12g), an empty cell for null
    body = {"filter": {"pattern": "RFS"}, "models": ["full", "2seg"]}
    st, doc = S.json("POST", "/api/v1/analyses/models", body, expect=200)
    st, h, text = S.request("POST", "/api/v1/analyses/models?format=csv", body)
    rows = list(csv.DictReader(io.StringIO(text.decode())))
    by = {(m["model"], q): v for m in doc["models"] for q, v in m.items() if isinstance(v, dict)}
    check(rows and all((r["model"], r["quantity"]) in by for r in rows), rows[:2])
    for r in rows:
        j = by[(r["model"], r["quantity"])]
        for k in ("mean", "sd", "median"):
            v = j.get(k)
            check((r[k] == "" and v is None) or (v is not None and same_number(r[k], v)),
                  "models CSV %s %s %s: %r, JSON %r" % (r["model"], r["quantity"], k, r[k], v))


NUMBER = re.compile(rb'(?<![\w."])-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?')


def digits(text):
    """significant digits of a number's text"""
    m = text.lstrip("-").lower().split("e")[0].replace(".", "").lstrip("0")
    return len(m.rstrip("0")) if "." in text else len(m.rstrip("0") or "0")


def same_number(cell, v):
    """a CSV cell that says the JSON number v: the same value, 12 digits at most"""
    return cell != "" and float(cell) == v and digits(cell) <= 12


def test_analyses_number_format():
    """every number of every analysis (sweep, models, groups, correlation) in
    the one number format of the analysis documents: sl_numfmt's 12
    significant digits (cJSON wrote 17), the CSV the same values"""
    calls = [("sweep", {"group_by": "pattern", "si": {"from": 0, "to": 1, "step": 0.1}}),
             ("models", {}), ("groups", {"indicator": "Tc", "group_by": "pattern"}),
             ("groups", {"indicator": "Tc", "group_by": "subject"}),
             ("correlation", {"x": "Tc", "y": "F_imp"})]
    longest = 0
    for route, body in calls:
        st, h, raw = S.request("POST", "/api/v1/analyses/" + route, body)
        check(st == 200, (route, st, raw[:200]))
        # numbers outside strings (keys and text carry none here but the group keys)
        bare = re.sub(rb'"(?:[^"\\]|\\.)*"', b'""', raw)
        nums = [n.decode() for n in NUMBER.findall(bare)]
        check(len(nums) > 10, (route, len(nums)))
        wide = [n for n in nums if digits(n) > 12]
        check(not wide, "%s: numbers with more than 12 significant digits: %s" % (route, wide[:5]))
        longest = max([longest] + [digits(n) for n in nums])
        st, h, text = S.request("POST", "/api/v1/analyses/%s?format=csv" % route, body)
        check(st == 200, (route, st))
        cells = [c for r in csv.reader(io.StringIO(text.decode())) for c in r[1:]]
        wide = [c for c in cells if re.fullmatch(r"-?[\d.]+(e[-+]?\d+)?", c) and digits(c) > 12]
        check(not wide, "%s CSV: cells with more than 12 digits: %s" % (route, wide[:5]))
    doc = json.loads(S.request("POST", "/api/v1/analyses/correlation", {})[2])
    st, h, text = S.request("POST", "/api/v1/analyses/correlation?format=csv", {})
    rows = list(csv.reader(io.StringIO(text.decode())))[1:]
    check(len(rows) == len(doc["points"]) and all(
        same_number(r[0], p[0]) and same_number(r[1], p[1]) for r, p in zip(rows, doc["points"])),
        "the correlation CSV is not its JSON's points")
    check(longest == 12, "no number used all 12 digits (%d): the check would not see 17" % longest)


def test_sweep_per_group():
    st, doc = S.json("POST", "/api/v1/analyses/sweep",
                     {"group_by": "pattern", "model": "full", "si": {"from": 0, "to": 1, "step": 0.1},
                      "filter": {"pattern": "RFS"}}, expect=200)
    check(len(doc["si"]) == 11 and doc["skipped"] == 0, doc["si"])
    g = doc["groups"][0]
    check(g["key"] == "RFS" and g["n"] == len([s for s in strikes("&pattern=RFS") if complete(s)]), g)
    check(all(v > 0 for v in g["Tc_mean"]) and all(0 < v < 1 for v in g["xi_mean"]), g)
    check(len(g["Tc_sd"]) == 11, g)
    st, doc = S.json("POST", "/api/v1/analyses/sweep", {"group_by": "subject"}, expect=200)
    check([x["key"] for x in doc["groups"]] == ["DEMO-01", "DEMO-02", "DEMO-03", "DEMO-04"],
          doc["groups"])
    st, h, body = S.request("POST", "/api/v1/analyses/sweep?format=csv", {"group_by": "foot"})
    check(st == 200 and body.startswith(b"group,n,si,Tc_mean"), body[:80])


def test_sweep_matches_per_strike_evaluation():
    """Every indicator's group mean and SD along the sole equals what the
    stored strikes give one by one through POST /evaluate/sweep (computed
    here, in Python)."""
    si = {"from": 0, "to": 1, "step": 0.1}
    st, doc = S.json("POST", "/api/v1/analyses/sweep",
                     {"group_by": "pattern", "model": "full", "si": si, "filter": {"pattern": "RFS"}},
                     expect=200)
    g = doc["groups"][0]
    names = ["Tc", "xi", "m_eff", "chi", "mu_c", "Tc_tilde"]
    rows = []
    for s in [s for s in strikes("&pattern=RFS") if complete(s)]:
        st, one = S.json("GET", "/api/v1/strikes/%d" % s["id"], expect=200)
        body = {"model": "full", "contact_foot": one["foot"], "points": one["state"]["points"],
                "velocities": one["state"]["velocities"], "si": si}
        # the subject's own anthropometrics (the demo runners' are scaled), as the sweep uses
        st, a = S.json("GET", "/api/v1/subjects/%d/anthropometrics" % one["subject_id"], expect=200)
        if a["source"] != "default":
            body["anthropometrics"] = a["segments"]
            body["body_mass"] = a["body_mass"]
        st, sw = S.json("POST", "/api/v1/evaluate/sweep", body, expect=200)
        rows.append(sw["rows"])
    check(len(rows) == g["n"] and len(rows) >= 2, (len(rows), g["n"]))
    for q in names:
        check(len(g[q + "_mean"]) == 11 and len(g[q + "_sd"]) == 11, (q, g.keys()))
        for i in range(11):
            vals = [r[i][q] for r in rows]
            mean = sum(vals) / len(vals)
            sd = math.sqrt(sum((v - mean) ** 2 for v in vals) / (len(vals) - 1))
            # stored states are printed with 12 digits; W's conditioning is ~1e3
            check(abs(g[q + "_mean"][i] - mean) <= 1e-6 * max(1e-9, abs(mean)), (q, i, g[q + "_mean"][i], mean))
            check(abs(g[q + "_sd"][i] - sd) <= 1e-6 * max(1e-9, abs(mean)), (q, i, g[q + "_sd"][i], sd))


def test_reanalyse():
    st, doc = S.json("POST", "/api/v1/trials/1/reanalyse", expect=200)
    check(doc["trial"]["status"] == "analysed" and doc["strikes"], doc["trial"])
    st, doc = S.json("POST", "/api/v1/reanalyse", expect=202)
    check(doc["total"] == 0 and doc["state"] == "finished", doc)  # all current already


def test_strike_rows_escape_text():
    code = 'D"\\<\'; DROP TABLE strikes;--\u00e9\u2028'
    S.json("PATCH", "/api/v1/subjects/1", {"code": code}, expect=200)
    rows = strikes("&limit=5&subject_id=1")  # json.loads inside: the text must be valid JSON
    check(rows and all(r["subject_code"] == code for r in rows), rows[:1])
    st, one = S.json("GET", "/api/v1/strikes/%d" % rows[0]["id"], expect=200)
    check(one["subject_code"] == code, one["subject_code"])
    S.json("PATCH", "/api/v1/subjects/1", {"code": "DEMO-01"}, expect=200)


def synth_file(name, *args):
    out = os.path.join(S.tmp, name)
    r = subprocess.run([BIN, "synth", *args, "-o", out], capture_output=True, timeout=60)
    check(r.returncode == 0, r.stderr[-300:])
    with open(out, "rb") as f:
        return f.read()


def upload_trial(subject_id, name, data, **meta):
    st, t = S.json("POST", "/api/v1/trials", {"subject_id": subject_id, "condition": "overground", **meta},
                   expect=201)
    S.json("POST", "/api/v1/trials/%d/files?name=%s" % (t["id"], name), data,
           ctype="application/octet-stream", expect=201)
    return t["id"]


def paired_t(a, b):
    d = [x - y for x, y in zip(a, b)]
    m = mean(d)
    sd = math.sqrt(sum((x - m) ** 2 for x in d) / (len(d) - 1))
    return m / (sd / math.sqrt(len(d))), m


def test_units_reasons_and_pair():
    """each test states and uses its own unit: with a pattern group of one
    runner (MFS), auto tests RFS vs FFS on per-subject means and the ANOVA
    on strikes (saying why), and unit subjects gives the ANOVA n = runners
    per group; strikes that are not ok, or whose SI is stated, are left out
    and counted per reason (only from the statistics that use the SI); the
    t-test pair is RFS vs FFS by default, or the two groups asked for"""
    st, subj = S.json("GET", "/api/v1/subjects", expect=200)
    sid = subj["items"][0]["id"]
    added = [upload_trial(sid, "mfs_plates.c3d", synth_file("mfs_plates.c3d", "--pattern", "MFS", "--seed", "5",
                                                           "--strikes", "8", "--plates", "8")),
             # no plate: every strike ok with the trial's stated pattern
             upload_trial(sid, "stated.c3d", synth_file("stated.c3d", "--pattern", "RFS", "--plates", "0",
                                                        "--seed", "6"), pattern="RFS")]
    try:
        every = strikes()
        stated = [s for s in every if s["trial_id"] == added[1]]
        check(len(stated) >= 3 and all(s["status"] == "ok" and s["si_source"] in ("pattern", "stated")
                                       for s in stated), [(s["status"], s["si_source"]) for s in stated])
        measured = lambda s: s["si_source"] not in ("none", "stated", "pattern")
        good = [s for s in every if complete(s) and measured(s)]
        mfs = [s for s in good if s["pattern"] == "MFS"]
        check(len(mfs) >= 3 and len({s["subject_id"] for s in mfs}) == 1, len(mfs))
        st, doc = S.json("POST", "/api/v1/analyses/groups", {"indicator": "Tc", "group_by": "pattern"},
                         expect=200)
        lo = doc["left_out"]
        not_ok = {}
        for s in every:
            if s["status"] != "ok":
                not_ok[s["status"]] = not_ok.get(s["status"], 0) + 1
        check(lo["reasons"].get("si_stated") == len(stated), lo)
        check(all(lo["reasons"].get(k) == v for k, v in not_ok.items()) and not_ok, (lo, not_ok))
        check(lo["incomplete"] == sum(lo["reasons"].values()) and lo["included"] == {}, lo)
        check(sum(g["n_strikes"] for g in doc["groups"]) == len(good), doc["groups"])
        t, om = doc["ttest"], doc["omnibus"]
        check(t["a"] == "RFS" and t["b"] == "FFS" and t["unit"] == "subjects", t)
        check(om["unit"] == "strikes" and "MFS" in om["note"] and "not independent" in om["note"], om)
        by = {k: n for k, n in zip(om["groups"], om["n"])}
        check(by["MFS"] == len(mfs) and by["RFS"] == len([s for s in good if s["pattern"] == "RFS"]), by)
        # per-subject means asked for: the ANOVA's n is the number of runners per group
        st, doc = S.json("POST", "/api/v1/analyses/groups",
                         {"indicator": "Tc", "group_by": "pattern", "unit": "subjects"}, expect=200)
        om = doc["omnibus"]
        per = {}
        for s in good:
            per.setdefault(s["pattern"], {}).setdefault(s["subject_id"], []).append(s["indicators"]["full"]["Tc"])
        check(om["unit"] == "subjects" and om["n"] == [len(per[k]) for k in om["groups"]], (om["n"], om["groups"]))
        gm = [[mean(v) for _, v in sorted(per[k].items())] for k in om["groups"]]
        f = anova_f(gm)
        check(abs(om["anova"]["F"] - f) < 1e-7 * f and om["anova"]["df2"] == sum(map(len, gm)) - 3, (om["anova"], f))
        h = kruskal_h(gm)
        check(abs(om["kruskal"]["H"] - h) < 1e-7 * h, (om["kruskal"], h))
        # a pair asked for; the same group twice is refused
        st, doc = S.json("POST", "/api/v1/analyses/groups",
                         {"indicator": "Tc", "group_by": "pattern", "a": "MFS", "b": "FFS"}, expect=200)
        t = doc["ttest"]
        check(t["a"] == "MFS" and t["b"] == "FFS" and t["unit"] == "strikes" and t["n_a"] == len(mfs)
              and "not independent" in t["note"], t)
        st, doc = S.json("POST", "/api/v1/analyses/groups", {"a": "RFS", "b": "RFS"})
        assert_error(st, doc, 400, "invalid", "b", "same group twice")
        # a statistic that does not use the SI keeps the stated strikes
        st, doc = S.json("POST", "/api/v1/analyses/groups", {"indicator": "stance_time", "group_by": "foot"},
                         expect=200)
        check("si_stated" not in doc["left_out"]["reasons"]
              and sum(g["n_strikes"] for g in doc["groups"])
              == len([s for s in every if complete(s) and s["force"]["stance_time"] is not None]),
              doc["left_out"])
        # the same runners on both sides (left and right feet): said so
        st, doc = S.json("POST", "/api/v1/analyses/groups",
                         {"indicator": "stance_time", "group_by": "foot", "unit": "subjects"}, expect=200)
        check("in both groups" in doc["ttest"]["note"], doc["ttest"])
        # included on request, and counted as included
        st, doc = S.json("POST", "/api/v1/analyses/groups",
                         {"indicator": "Tc", "group_by": "pattern", "filter": {"include_incomplete": True}},
                         expect=200)
        check(doc["left_out"]["incomplete"] == 0 and doc["left_out"]["included"].get("si_stated") == len(stated),
              doc["left_out"])
        # the scatter and the sweep leave out the same strikes
        st, doc = S.json("POST", "/api/v1/analyses/correlation", {"x": "F_imp", "y": "Tc"}, expect=200)
        check(doc["left_out"]["reasons"].get("si_stated") == len(stated), doc["left_out"])
        st, doc = S.json("POST", "/api/v1/analyses/sweep", {"si": {"from": 0, "to": 1, "step": 0.5}},
                         expect=200)
        check(doc["left_out"]["reasons"].get("si_stated") == len(stated), doc["left_out"])
        # models compared on the same strikes: paired
        st, doc = S.json("POST", "/api/v1/analyses/models", {}, expect=200)
        check(doc["reference"] == "full" and len(doc["comparisons"]) == 16, doc.get("comparisons"))
        for c in doc["comparisons"]:
            qk = c["quantity"]
            pairs = [(s["indicators"][c["model"]][qk], s["indicators"]["full"][qk]) for s in good
                     if s["indicators"][c["model"]].get(qk) is not None and s["indicators"]["full"].get(qk) is not None]
            check(c["n"] == len(pairs) and c["model_summary"]["n"] == c["reference_summary"]["n"] == len(pairs), (c, len(pairs)))
            tp, md = paired_t([a for a, _ in pairs], [b for _, b in pairs])
            check(abs(c["paired"]["t"] - tp) < 1e-6 * abs(tp) and c["paired"]["df"] == len(pairs) - 1
                  and abs(c["difference"]["mean"] - md) < 1e-9 * max(1, abs(md)), (c["paired"], tp))
        st, doc = S.json("POST", "/api/v1/analyses/models", {"reference": "3seg", "models": ["2seg"]}, expect=200)
        check(doc["reference"] == "3seg" and {c["model"] for c in doc["comparisons"]} == {"2seg"}, doc["comparisons"][:1])
        st, doc = S.json("POST", "/api/v1/analyses/models", {"reference": "9seg"})
        assert_error(st, doc, 400, "invalid", "reference", "bad reference")
    finally:
        for t in added:
            S.json("DELETE", "/api/v1/trials/%d" % t, expect=204)


def test_long_analyses_do_not_block_quick_reads():
    import threading
    import time
    body = {"group_by": "trial", "model": "full", "si": {"from": 0, "to": 1, "step": 0.005}}

    def attempt(n):
        done = []

        def sweep():
            st, h, _ = S.request("POST", "/api/v1/analyses/sweep", body)
            done.append((time.time(), st))

        threads = [threading.Thread(target=sweep) for _ in range(n)]
        for th in threads:
            th.start()
        time.sleep(0.005)
        quick = []
        for _ in range(5):
            t0 = time.time()
            st, h, _ = S.request("GET", "/api/v1/subjects?limit=1")
            quick.append((time.time(), st, time.time() - t0))
        for th in threads:
            th.join(120)
        check(all(st == 200 for _, st in done) and len(done) == n, done)
        check(all(st == 200 for _, st, _ in quick), quick)
        return quick, max(t for t, _ in done)

    # the analyses must still be running while the quick reads are answered:
    # on a fast, idle machine 48 sweeps may end first, so load more until they
    # overlap (the test is about overlap, not about this machine's speed)
    for n in (48, 144, 432):
        quick, last_sweep = attempt(n)
        if max(t for t, _, _ in quick) < last_sweep:
            break
    check(max(t for t, _, _ in quick) < last_sweep,
          "quick reads waited for the analyses: %s vs %s" % (quick, last_sweep))
    check(max(q[2] for q in quick) < 0.5 * SLOWDOWN, "a quick read took over %.1f s: %s" % (
        0.5 * SLOWDOWN, quick))
    print("     5 reads took %.1f-%.1f ms while %d sweeps ran (last ended %.0f ms after them)" % (
        1000 * min(q[2] for q in quick), 1000 * max(q[2] for q in quick), n,
        1000 * (last_sweep - max(t for t, _, _ in quick))))


def test_sigterm_finishes_requests_in_flight():
    import signal
    import threading
    import time
    out = []
    body = {"group_by": "trial", "si": {"from": 0, "to": 1, "step": 0.005}}

    def sweep():
        try:
            st, h, _ = S.request("POST", "/api/v1/analyses/sweep", body)
            out.append(st)
        except OSError as e:
            out.append(repr(e))

    threads = [threading.Thread(target=sweep) for _ in range(16)]
    for th in threads:
        th.start()
    time.sleep(0.05)
    S.proc.send_signal(signal.SIGTERM)
    for th in threads:
        th.join(60)
    rc = S.stop()
    check(rc == 0, "exit %s: %s" % (rc, S.read_log()))
    check(all(v in (200, 503) for v in out) and out.count(200) >= 1, out)
    print("     %d answered 200, %d refused with 503 while draining, exit 0" % (
        out.count(200), out.count(503)))


if __name__ == "__main__":
    try:
        run([test_demo_real_trial, test_upper_body_filter, test_delete_real_subject, test_demo_loaded, test_trial_record_and_forces, test_forces_csv, test_filters_sort_pages, test_exclude_and_relabel, test_export_csv,
             test_correlation_matches_independent_computation, test_groups_ttest,
             test_incomplete_strikes_left_out, test_per_subject_means_are_the_default_unit,
             test_more_than_two_groups_anova_kruskal, test_group_by_footwear_tags_condition,
             test_models, test_analyses_number_format,
             test_sweep_per_group, test_sweep_matches_per_strike_evaluation, test_reanalyse,
             test_strike_rows_escape_text, test_units_reasons_and_pair,
             test_long_analyses_do_not_block_quick_reads,
             test_sigterm_finishes_requests_in_flight])
    finally:
        S.cleanup()
