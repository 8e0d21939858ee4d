#!/usr/bin/python3
"""check_analyses_scipy.py [URL]: cross-check a running server's group analyses
(per-subject Welch and Student t-tests of F_imp by pattern, one-way ANOVA and
Kruskal-Wallis of RFS Tc by subject) against SciPy, on its stored strikes
(the demo data by default). Needs Debian's python3-scipy; not part of CI.
    /usr/bin/python3 scripts/check_analyses_scipy.py http://127.0.0.1:8080
"""
import sys
import json, urllib.request
from scipy import stats
B = (sys.argv[1] if len(sys.argv) > 1 else "http://127.0.0.1:8080").rstrip("/") + "/api/v1"
def post(p, b):
    r = urllib.request.Request(B + p, json.dumps(b).encode(), {"Content-Type": "application/json"})
    return json.load(urllib.request.urlopen(r))
items = json.load(urllib.request.urlopen(B + "/strikes?limit=1000"))["items"]
ok = [s for s in items if s["status"] == "ok" and s["foot"] in ("left", "right") and s["pattern"]]
d = post("/analyses/groups", {"indicator": "F_imp", "group_by": "pattern"})
per = {}
for s in ok:
    per.setdefault(s["pattern"], {}).setdefault(s["subject_id"], []).append(s["force"]["F_imp"])
a = [sum(v)/len(v) for _, v in sorted(per["RFS"].items())]
b = [sum(v)/len(v) for _, v in sorted(per["FFS"].items())]
w = stats.ttest_ind(a, b, equal_var=False); st = stats.ttest_ind(a, b)
print("Welch per-subject: server t=%.10g p=%.10g | scipy t=%.10g p=%.10g" % (d["ttest"]["welch"]["t"], d["ttest"]["welch"]["p"], w.statistic, w.pvalue))
print("Student per-subject: server t=%.10g p=%.10g | scipy t=%.10g p=%.10g" % (d["ttest"]["student"]["t"], d["ttest"]["student"]["p"], st.statistic, st.pvalue))
d = post("/analyses/groups", {"indicator": "Tc", "group_by": "subject", "filter": {"pattern": "RFS"}})
om = d["omnibus"]
gs = [[s["indicators"]["full"]["Tc"] for s in ok if s["pattern"] == "RFS" and s["subject_code"] == k] for k in om["groups"]]
f = stats.f_oneway(*gs); k = stats.kruskal(*gs)
print("ANOVA Tc by subject (strikes): server F=%.10g p=%.10g | scipy F=%.10g p=%.10g" % (om["anova"]["F"], om["anova"]["p"], f.statistic, f.pvalue))
print("Kruskal Tc by subject: server H=%.10g p=%.10g | scipy H=%.10g p=%.10g" % (om["kruskal"]["H"], om["kruskal"]["p"], k.statistic, k.pvalue))
