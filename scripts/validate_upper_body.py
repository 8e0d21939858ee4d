#!/usr/bin/env python3
"""validate_upper_body.py: how far the estimated upper body (issue 19,
core/pipeline/stage_upper_body.c) is from the measured one, on the real full-body
running trials of ../shared/data/real (SOURCES.md). The table of
docs/model.md ("Estimated upper body", "Validation").

    scripts/validate_upper_body.py [--bin build-release/server/strikelab] [--shared ../shared]

Each file set is analysed twice with `strikelab analyze`: with all markers
(the measured full, hat and 4seg variants) and with `--hide-upper-body` (the
shoulder, head, elbow and hand points dropped after the marker map, as if the
lab had lower-body markers only: hat and 4seg then carry
"upper_body": "estimated" and a 5-95 % "range"). The strikes of the two runs
are paired by foot and onset (within 5 ms; both must be "ok") and compared:

  est hat  / measured hat    the estimate's own error (same model)
  est 4seg / measured 4seg   likewise
  est hat  / measured full   what a lower-body lab gets against the paper's
                             full model (the estimate's error plus hat vs full)

  3seg     / 3seg          a diagnostic, not the estimate: the 3-segment
                             model has no upper body, so what moves it is
                             the legs' per-frame fit without the upper-body
                             markers (no trunk pulls on the hip); that part
                             of every error above is not the upper body's

per strike: the relative error |est - ref| / |ref| of Tc, m_eff and mu_c
(median and 90th percentile) and whether the stated range holds ref. Printed
per file and over all strikes (JA1Gait35.c3d and .trc+.mot are the same
sprint, processed twice: the overall row counts it once, from the c3d). A
third table gives each file's measured trunk posture at touchdown (all
markers: the hip -> shoulder line) beside the prior's.

The stated range is the posture prior's 5-95 % spread ("range"."prior")
combined in quadrature with the estimate's model error (sl_ub_model_error in
core/pipeline/stage_upper_body.c), the 90th percentile of the same-variant
relative error on these files. So that number is not judged only on the
files it came from, the second table holds each trial out: its range is
rebuilt from its prior spread with the model error of the other two trials
alone, and its coverage counted. The last lines give the model error over
all three trials, the figure the C constant is rounded from.
Targets (issue 19): median error <= 10 % for Tc and m_eff, <= 15 % for mu_c,
the range holding the all-markers value in >= 80 % of strikes. Exit status
0 whatever the numbers (a report, not a test); 2 when the data are absent."""
import argparse
import json
import math
import os
import subprocess
import sys

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
ap.add_argument("--bin", default=os.path.join(ROOT, "build-release", "server", "strikelab"))
ap.add_argument("--shared", default=os.path.join(ROOT, "..", "shared"))
ap.add_argument("--json", action="store_true", help="print the figures as JSON instead")
args = ap.parse_args()
R = os.path.join(args.shared, "data", "real")
if not os.path.isdir(R):
    print("validate_upper_body: %s is absent (the workspace's shared data folder)" % R,
          file=sys.stderr)
    sys.exit(2)

# (name, files, counted in the overall row)
SETS = [
    ("Run_3 (Hamner 2013, 3 m/s)", ["zmp-opensim-hamner2013/Run_3.trc",
                                    "zmp-opensim-hamner2013/Run_3_grf.mot"], True),
    ("subject02_running (OpenSim)", ["opensim-models/subject02_running.trc",
                                     "opensim-models/subject02_running_grf.mot"], True),
    ("JA1Gait35.c3d (sprint)", ["nimblephysics/JA1Gait35.c3d"], True),
    ("JA1Gait35.trc + _grf.mot", ["nimblephysics/JA1Gait35.trc",
                                  "nimblephysics/JA1Gait35_grf.mot"], False),
]
IND = ["Tc", "m_eff", "mu_c"]
PAIRS = [("hat", "hat"), ("4seg", "4seg"), ("hat", "full")]
DIAG = ("3seg", "3seg")  # no upper body in either run: the legs' fit alone


def analyze(files, hide):
    cmd = [args.bin, "analyze", "--compact"] + [os.path.join(R, f) for f in files]
    if hide:
        cmd.append("--hide-upper-body")
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit("validate_upper_body: %s failed:\n%s" % (" ".join(cmd), p.stderr))
    doc = json.loads(p.stdout)
    # a validation run gives each estimated variant's prior spread apart from
    # the strikes (validation.prior_ranges, one object per strike)
    for s, pr in zip(doc["strikes"], doc.get("validation", {}).get("prior_ranges", [])):
        for v, r in pr.items():
            s["indicators"][v]["range"]["prior"] = r
    return doc


def ok_strikes(doc):
    return [s for s in doc["strikes"] if s["status"] == "ok"]


def pair_strikes(full, hidden):
    out = []
    for s in ok_strikes(full):
        best = None
        for h in ok_strikes(hidden):
            if h["foot"] == s["foot"] and abs(h["onset"] - s["onset"]) <= 0.005:
                best = h
        if best is not None:
            out.append((s, best))
    return out


def quantile(v, p):
    v = sorted(v)
    if not v:
        return None
    h = p * (len(v) - 1)
    i = int(h)
    return v[-1] if i >= len(v) - 1 else v[i] + (h - i) * (v[i + 1] - v[i])


def widen(est, k, e):
    """The stated range rebuilt from the prior's spread and a model error e
    (stage_upper_body.c, sl_ub_widen)."""
    c = est[k]
    lo, hi = est["range"]["prior"][k]  # attached by analyze()
    dlo, dhi = max(c - lo, 0.0), max(hi - c, 0.0)
    return (min(lo, c - math.hypot(dlo, e * abs(c))), max(hi, c + math.hypot(dhi, e * abs(c))))


def compare(pairs, est_var, ref_var, model_error=None):
    """Per indicator: the relative errors and the coverage flags (of the
    stated range, or of the one rebuilt with model_error)."""
    err = {k: [] for k in IND}
    inside = {k: [] for k in IND}
    n = 0
    for s, h in pairs:
        ref = s["indicators"].get(ref_var)
        est = h["indicators"].get(est_var)
        want = ("none", "none") if (est_var, ref_var) == DIAG else ("measured", "estimated")
        if not ref or not est or ref.get("upper_body") != want[0] or \
                est.get("upper_body") != want[1]:
            continue
        n += 1
        for k in IND:
            r, e = ref.get(k), est.get(k)
            if r is None or e is None or r == 0:
                continue
            err[k].append(abs(e - r) / abs(r))
            if (est_var, ref_var) == DIAG:
                continue  # no range: nothing is estimated
            lo, hi = est["range"][k] if model_error is None else widen(est, k, model_error[k])
            inside[k].append(lo <= r <= hi)
    return n, err, inside


def row(name, est_var, ref_var, n, err, inside):
    cells = [name, "%s / %s" % (est_var, ref_var), str(n)]
    for k in IND:
        m, p9 = quantile(err[k], 0.5), quantile(err[k], 0.9)
        cells.append("-" if m is None else "%.1f %% (%.1f %%)" % (100 * m, 100 * p9))
    for k in IND:
        f = inside[k]
        cells.append("-" if not f else "%d %%" % round(100.0 * sum(f) / len(f)))
    return cells


def verdict(err, inside, est_var, ref_var):
    lim = {"Tc": 0.10, "m_eff": 0.10, "mu_c": 0.15}
    bad = []
    for k in IND:
        m = quantile(err[k], 0.5)
        if m is None or m > lim[k]:
            bad.append("median %s error %s > %d %%" % (k, "-" if m is None else
                                                       "%.1f %%" % (100 * m), 100 * lim[k]))
        f = inside[k]
        if not f or sum(f) < 0.8 * len(f):
            bad.append("%s range holds %s" % (k, "-" if not f else
                                              "%d %%" % round(100.0 * sum(f) / len(f))))
    return "%s / %s: %s" % (est_var, ref_var, "meets the targets" if not bad else
                            "misses: " + "; ".join(bad))


def posture(doc):
    """The measured trunk at touchdown of the ok strikes (all markers): its
    lean from the vertical (deg, forward +) and pitch rate (rad/s, leaning
    further forward +), from the hip and shoulder points of each strike's
    state, in the frame the estimate uses (X forward, Y up)."""
    lean, rate = [], []
    for s in ok_strikes(doc):
        P, V = s["state"]["points"], s["state"]["velocities"]
        if not P.get("shoulder") or not P.get("hip"):
            continue
        r = [P["shoulder"][0] - P["hip"][0], P["shoulder"][1] - P["hip"][1]]
        v = [V["shoulder"][0] - V["hip"][0], V["shoulder"][1] - V["hip"][1]]
        lean.append(math.degrees(math.atan2(r[0], r[1])))
        rate.append(-(r[0] * v[1] - r[1] * v[0]) / (r[0] ** 2 + r[1] ** 2))
    return lean, rate


rows, overall, figures = [], {p: ([], {k: [] for k in IND}, {k: [] for k in IND})
                              for p in PAIRS + [DIAG]}, []
paired, postures = {}, []
for name, files, counted in SETS:
    if not all(os.path.exists(os.path.join(R, f)) for f in files):
        print("validate_upper_body: %s absent, skipped" % name, file=sys.stderr)
        continue
    full_doc = analyze(files, False)
    pairs = pair_strikes(full_doc, analyze(files, True))
    if counted:
        paired[name] = pairs
        postures.append((name, posture(full_doc)))
    for ev, rv in PAIRS + [DIAG]:
        n, err, inside = compare(pairs, ev, rv)
        rows.append(row(name, ev, rv, n, err, inside))
        figures.append({"file": name, "estimated": ev, "reference": rv, "strikes": n,
                        "error": err, "inside": inside})
        if counted:
            o = overall[(ev, rv)]
            o[0].append(n)
            for k in IND:
                o[1][k].extend(err[k])
                o[2][k].extend(inside[k])
for ev, rv in PAIRS + [DIAG]:
    ns, err, inside = overall[(ev, rv)]
    rows.append(row("**all** (JA1 once)", ev, rv, sum(ns), err, inside))



def model_error(names):
    """The 90th percentile of the same-variant relative error (hat and 4seg
    pooled) over the named trials: what sl_ub_model_error holds."""
    err = {k: [] for k in IND}
    for n in names:
        for ev in ("hat", "4seg"):
            _, e, _ = compare(paired[n], ev, ev)
            for k in IND:
                err[k].extend(e[k])
    return {k: quantile(err[k], 0.9) for k in IND}


held, held_all = [], {p: ({k: [] for k in IND}) for p in PAIRS}
for name in paired:
    me = model_error([n for n in paired if n != name])
    for ev, rv in PAIRS:
        n, err, inside = compare(paired[name], ev, rv, me)
        held.append([name, "%s / %s" % (ev, rv), str(n),
                     " / ".join("%.2f" % me[k] for k in IND)] +
                    ["%d %%" % round(100.0 * sum(inside[k]) / len(inside[k])) if inside[k]
                     else "-" for k in IND])
        for k in IND:
            held_all[(ev, rv)][k].extend(inside[k])
for ev, rv in PAIRS:
    h = held_all[(ev, rv)]
    held.append(["**all**", "%s / %s" % (ev, rv), str(len(h["Tc"])), "(each its own)"] +
                ["%d %%" % round(100.0 * sum(h[k]) / len(h[k])) if h[k] else "-" for k in IND])
me_all = model_error(list(paired))

if args.json:
    print(json.dumps({"figures": figures, "model_error": me_all,
                      "posture": {n: {"trunk_lean_deg": l, "trunk_rate_rad_s": r}
                                  for n, (l, r) in postures}}, indent=1))
    sys.exit(0)
head = ["file", "estimate / all markers", "strikes", "Tc error median (p90)",
        "m_eff error median (p90)", "mu_c error median (p90)", "range holds: Tc", "m_eff", "mu_c"]
print("| " + " | ".join(head) + " |")
print("|" + "---|" * len(head))
for r in rows:
    print("| " + " | ".join(r) + " |")
print()
for ev, rv in PAIRS:
    ns, err, inside = overall[(ev, rv)]
    print("- " + verdict(err, inside, ev, rv))
print()
print("Held out (the trial's range rebuilt from its prior spread and the model error of the "
      "other two trials):")
print()
head = ["held-out trial", "estimate / all markers", "strikes",
        "model error used: Tc / m_eff / mu_c", "range holds: Tc", "m_eff", "mu_c"]
print("| " + " | ".join(head) + " |")
print("|" + "---|" * len(head))
for r in held:
    print("| " + " | ".join(r) + " |")
print()
print("Model error over all three trials (90th percentile, hat and 4seg): " +
      ", ".join("%s %.3f" % (k, me_all[k]) for k in IND) +
      "; core/pipeline/stage_upper_body.c sl_ub_model_error rounds it to two decimals.")
print()
print("Measured trunk at touchdown (all markers, ok strikes: median, min to max) against the "
      "prior (lean 10 +- 6 deg, rate 0 +- 0.5 rad/s):")
print()
print("| file | strikes | trunk lean, deg (forward +) | pitch rate, rad/s (leaning further forward +) |")
print("|---|---|---|---|")
for name, (lean, rate) in postures:
    if lean:
        print("| %s | %d | %.1f (%.1f to %.1f) | %.2f (%.2f to %.2f) |" % (
            name, len(lean), quantile(lean, 0.5), min(lean), max(lean), quantile(rate, 0.5),
            min(rate), max(rate)))
