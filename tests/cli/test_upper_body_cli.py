#!/usr/bin/env python3
"""test_upper_body_cli.py: `strikelab analyze --hide-upper-body` and
scripts/validate_upper_body.py (issue 19) as a user runs them, on the real
full-body running trial Run_3 of ../shared/data/real (skipped with exit 77
and a message when that folder is absent). With the option: the map's
upper-body points are dropped (parameters.hide_upper_body, the joint-centre
warning), hat and 4seg are "estimated" with a range that holds the prior's
spread (range.prior) and the central value, full is not computed; without
it the same strikes are "measured" with no range. The script prints the
validation table with per-file and overall rows and its verdicts, the
3seg / 3seg diagnostic (no upper body in either run: the legs' fit alone;
no range) and the measured trunk posture at touchdown beside the prior, which
its --json output gives per strike as well.
Usage: test_upper_body_cli.py STRIKELAB SOURCE_DIR SHARED_DIR."""
import json
import os
import subprocess
import sys

BIN, SOURCE, SHARED = sys.argv[1], sys.argv[2], sys.argv[3]
R = os.path.join(SHARED, "data", "real", "zmp-opensim-hamner2013")
if not os.path.exists(os.path.join(R, "Run_3.trc")):
    print("skipped: %s/Run_3.trc absent (the shared data folder)" % R)
    sys.exit(77)
fails = []


def check(cond, what):
    if not cond:
        fails.append(what)
        print("FAIL:", what)


def analyze(*extra):
    p = subprocess.run([BIN, "analyze", "--compact", os.path.join(R, "Run_3.trc"),
                        os.path.join(R, "Run_3_grf.mot"), *extra], capture_output=True, timeout=120)
    check(p.returncode == 0, "analyze %s exits 0: %s" % (extra, p.stderr.decode()[:300]))
    doc = json.loads(p.stdout)
    for s, pr in zip(doc["strikes"], doc.get("validation", {}).get("prior_ranges", [])):
        for v, r in pr.items():
            s["indicators"][v]["range"]["prior"] = r
    return doc


full, hid = analyze(), analyze("--hide-upper-body")
hp, fp = hid["processing"]["params"], full["processing"]["params"]
check(hp.get("hide_upper_body") is True and "hide_upper_body" not in fp,
      "processing.params.hide_upper_body only with the option")
check("validation" in hid and "validation" not in full, "validation.prior_ranges only with the option")
pts = hid["quality"]["points"]
check(all(pts[p]["status"] == "unmapped" for p in ("shoulder", "head", "elbow_r", "hand_l")),
      "the map used has no upper-body point: %s" % {p: pts[p]["status"] for p in pts})
check("upper-body markers hidden" in hid["quality"]["joint_centres"]["warnings"], "the warning says so")
ok_h = [s for s in hid["strikes"] if s["status"] == "ok"]
ok_f = [s for s in full["strikes"] if s["status"] == "ok"]
check(len(ok_h) >= 10 and len(ok_f) >= 10, "ok strikes: %d hidden, %d all markers" % (len(ok_h), len(ok_f)))
for s in ok_h:
    check(s["indicators"]["full"]["Tc"] is None and s["indicators"]["full"].get("reason"),
          "full is not estimated (skipped, with its reason)")
    for v in ("hat", "4seg"):
        i = s["indicators"][v]
        check(i["upper_body"] == "estimated", "%s estimated" % v)
        for k in ("Tc", "m_eff", "mu_c"):
            lo, hi = i["range"][k]
            plo, phi = i["range"]["prior"][k]
            check(lo <= plo <= phi <= hi and lo <= i[k] <= hi and hi - lo > phi - plo,
                  "%s %s: range [%g, %g] holds the prior's [%g, %g] and the value %g, wider"
                  % (v, k, lo, hi, plo, phi, i[k]))
for s in ok_f:
    for v in ("full", "hat", "4seg"):
        check(s["indicators"][v]["upper_body"] == "measured" and "range" not in s["indicators"][v],
              "all markers: %s measured, no range" % v)

p = subprocess.run([sys.executable, os.path.join(SOURCE, "scripts", "validate_upper_body.py"),
                    "--bin", BIN, "--shared", SHARED], capture_output=True, timeout=300)
out = p.stdout.decode()
check(p.returncode == 0, "validate_upper_body.py exits 0: %s" % p.stderr.decode()[:300])
for want in ("| Run_3 (Hamner 2013, 3 m/s) | hat / hat |", "| **all** (JA1 once) | hat / full |",
             "Held out", "- hat / hat: ", "Model error over all three trials"):
    check(want in out, "the script prints %r" % want)
# the diagnostic rows: an error but no coverage (nothing is estimated in 3seg)
diag = [l for l in out.splitlines() if "| 3seg / 3seg |" in l]
check(any(l.startswith("| Run_3 (Hamner 2013, 3 m/s) |") for l in diag) and
      any(l.startswith("| **all** (JA1 once) |") for l in diag),
      "the script prints the 3seg / 3seg rows per file and overall: %r" % diag)
for l in diag:
    cells = [c.strip() for c in l.strip("|").split("|")]
    check(len(cells) == 9 and cells[6:] == ["-", "-", "-"] and "%" in cells[3],
          "a 3seg / 3seg row has errors and no coverage: %r" % l)
check(not any("3seg" in l for l in out.splitlines() if l.startswith("- ")),
      "the diagnostic gets no verdict against the targets")
posture = [l for l in out.splitlines() if l.startswith("| Run_3 (Hamner 2013, 3 m/s) | ") and
           "(" in l and l.count("|") == 5]
check(len(posture) == 1, "the script prints Run_3's measured trunk posture: %r" % posture)
if posture:
    lean = float(posture[0].split("|")[3].split()[0])
    # Run_3's runner leans forward, within the prior's 5-95 % (0 to 20 deg)
    check(0.0 < lean < 20.0, "Run_3's measured trunk lean %g deg is forward and plausible" % lean)
p = subprocess.run([sys.executable, os.path.join(SOURCE, "scripts", "validate_upper_body.py"),
                    "--bin", BIN, "--shared", SHARED, "--json"], capture_output=True, timeout=300)
check(p.returncode == 0, "validate_upper_body.py --json exits 0")
fig = json.loads(p.stdout.decode()) if p.returncode == 0 else {}
pz = fig.get("posture", {}).get("Run_3 (Hamner 2013, 3 m/s)", {})
check(len(pz.get("trunk_lean_deg", [])) == len(pz.get("trunk_rate_rad_s", [])) > 0,
      "--json gives Run_3's trunk lean and rate per strike")
check(any(f["estimated"] == "3seg" and f["strikes"] > 0 for f in fig.get("figures", [])),
      "--json gives the 3seg / 3seg diagnostic")
print("\n".join(out.splitlines()[-6:]))
if fails:
    sys.exit(1)
print("ok: --hide-upper-body and validate_upper_body.py")
