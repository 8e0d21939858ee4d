"""test_uploads.py: every file kind of ../shared/data/real/ uploaded as a raw
body (C3D from several vendors, TRC + MOT pairs, the RBDS force text, a
marker CSV): each is stored byte for byte and analysed (201), or refused
with a 422 that names the file while nothing of the upload is stored; a
truncated copy of each is refused or analysed, never a 5xx."""
import hashlib
import os
from urllib.parse import quote

from slserver import SHARED, Server, Skip, assert_error, check, run

REAL = os.path.join(SHARED, "data", "real") if SHARED else ""
S = None
RESULTS = []


def files():
    out = []
    for root, _, names in os.walk(REAL):
        for n in sorted(names):
            if n.lower().endswith((".c3d", ".trc", ".mot", ".sto", ".csv", ".txt")):
                out.append(os.path.join(root, n))
    return sorted(out)


def trial(subject_id, condition="overground"):
    st, doc = S.json("POST", "/api/v1/trials", {"subject_id": subject_id, "condition": condition},
                     expect=201)
    return doc["id"]


def upload(tid, path, data=None, name=None):
    data = open(path, "rb").read() if data is None else data
    name = name or os.path.basename(path)
    st, doc = S.json("POST", "/api/v1/trials/%d/files?name=%s" % (tid, quote(name)), data,
                     ctype="application/octet-stream")
    return st, doc, data


def test_every_real_file():
    if not os.path.isdir(REAL):
        raise Skip("%s is absent: no real files to upload" % REAL)
    st, subj = S.json("POST", "/api/v1/subjects", {"code": "REAL", "mass": 70, "height": 1.75},
                      expect=201)
    for path in files():
        tid = trial(subj["id"])
        st, doc, data = upload(tid, path)
        name = os.path.basename(path)
        check(st in (201, 422), "%s: status %d %s" % (name, st, doc))
        if st == 201:
            check(doc["file"]["sha256"] == hashlib.sha256(data).hexdigest(), name)
            check(doc["trial"]["status"] in ("analysed", "no_strikes"), (name, doc["trial"]))
            st2, h, body = S.request("GET", "/api/v1/trials/%d/files/%d" % (tid, doc["file"]["id"]))
            check(st2 == 200 and body == data, "%s: download differs" % name)
            RESULTS.append((name, "stored", doc["trial"]["status"], len(doc["strikes"]),
                            (doc["trial"]["reason"] or "")[:70]))
        else:
            assert_error(st, doc, 422, "unprocessable", None, name)
            check(name in doc["error"]["message"], "%s: message does not name the file: %s" % (
                name, doc["error"]["message"]))
            st2, t = S.json("GET", "/api/v1/trials/%d" % tid, expect=200)
            check(t["files"] == [] and t["strikes"] == 0 and t["status"] == "pending",
                  "%s: something stored after 422: %s" % (name, t))
            RESULTS.append((name, "refused", "", 0, doc["error"]["message"][:70]))
    for r in RESULTS:
        print("     %-28s %-8s %-11s %3d strikes  %s" % r)


def test_trc_mot_pairs_make_one_trial():
    if not os.path.isdir(REAL):
        raise Skip("%s is absent" % REAL)
    st, subj = S.json("POST", "/api/v1/subjects", {"code": "PAIRS"}, expect=201)
    pairs = [("zmp-opensim-hamner2013/Run_3.trc", "zmp-opensim-hamner2013/Run_3_grf.mot"),
             ("opensim-models/subject02_running.trc", "opensim-models/subject02_running_grf.mot"),
             ("nimblephysics/JA1Gait35.trc", "nimblephysics/JA1Gait35_grf.mot")]
    for kin, grf in pairs:
        kp, gp = os.path.join(REAL, kin), os.path.join(REAL, grf)
        if not (os.path.exists(kp) and os.path.exists(gp)):
            continue
        tid = trial(subj["id"])
        st1, d1, _ = upload(tid, kp)
        st2, d2, _ = upload(tid, gp)
        check(st1 in (201, 422) and st2 in (201, 422), (kin, st1, st2, d2))
        st, t = S.json("GET", "/api/v1/trials/%d" % tid, expect=200)
        print("     %-40s %d files, %s, %d strikes %s" % (os.path.basename(kin), len(t["files"]),
                                                         t["status"], t["strikes"], (t["reason"] or "")[:60]))
        if st1 == 201 and st2 == 201:
            check(len(t["files"]) == 2, t)


def test_truncated_files():
    if not os.path.isdir(REAL):
        raise Skip("%s is absent" % REAL)
    st, subj = S.json("POST", "/api/v1/subjects", {"code": "CUT"}, expect=201)
    for path in files():
        data = open(path, "rb").read()
        for frac in (0.5, 0.01):
            cut = data[:max(1, int(len(data) * frac))]
            tid = trial(subj["id"])
            st, doc, _ = upload(tid, path, data=cut)
            name = os.path.basename(path)
            check(st in (201, 422), "%s cut to %d bytes: %d %s" % (name, len(cut), st, doc))
            if st == 422:
                st2, t = S.json("GET", "/api/v1/trials/%d" % tid, expect=200)
                check(t["files"] == [], "%s: stored after 422" % name)


def test_subject_mass_and_estimated_belt():
    """issue 10: the subject record's mass is the analysis's (source subject),
    a treadmill trial without a belt speed gets one from the stance foot,
    and each strike carries si_sd"""
    path = os.path.join(REAL, "fukuchi-bmc-ric", "RBDS001runT35.c3d")
    if not os.path.isfile(path):
        raise Skip("%s is absent" % path)
    st, subj = S.json("POST", "/api/v1/subjects", {"code": "RBDS-M", "mass": 63.5,
                                                   "height": 1.70}, expect=201)
    tid = trial(subj["id"], condition="treadmill")
    st, doc, _ = upload(tid, path)
    check(st == 201, (st, doc))
    st, t = S.json("GET", "/api/v1/trials/%d" % tid, expect=200)
    q = t["quality"]
    check(q["body_mass_source"] == "subject" and q["body_mass"] == 63.5, q)
    check(40 < q["body_mass_grf"] < 110, q)
    check(q["belt_speed_source"] == "estimated" and abs(q["belt_speed"] - 3.5) < 0.1, q)
    check(all("si_sd" in k for k in doc["strikes"]), doc["strikes"][:1])


def test_stop():
    check(S.stop() == 0, S.read_log())


if __name__ == "__main__":
    S = Server().start()
    try:
        run([test_every_real_file, test_trc_mot_pairs_make_one_trial, test_truncated_files,
             test_subject_mass_and_estimated_belt, test_stop])
    finally:
        S.cleanup()
