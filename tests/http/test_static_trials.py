"""test_static_trials.py: a subject's static calibration trial in the server
(issue 10, item 5): a trial of kind "static" is stored without strikes and
says what it holds; the subject's running trials analysed after it use its
anatomical landmarks (the knee and ankle centres of the RBDS runner become
`static`), and the processing record names the static trial and its files'
SHA-256. Uses ../shared/data/real/fukuchi-bmc-ric (skipped without it)."""
import hashlib
import os

from slserver import SHARED, Server, Skip, assert_error, check, run

REAL = os.path.join(SHARED, "data", "real", "fukuchi-bmc-ric") if SHARED else ""
STATIC = os.path.join(REAL, "RBDS001static.c3d")
RUN = os.path.join(REAL, "RBDS001runT35.c3d")
S = None


def need_files():
    if not (os.path.exists(STATIC) and os.path.exists(RUN)):
        raise Skip("the shared RBDS001 files are absent (%s)" % REAL)


def upload(tid, path):
    data = open(path, "rb").read()
    st, doc = S.json("POST", "/api/v1/trials/%d/files?name=%s" % (tid, os.path.basename(path)),
                     data, ctype="application/octet-stream")
    return st, doc, data


def test_start():
    global S
    S = Server().start()


def test_kind_is_checked():
    st, subj = S.json("POST", "/api/v1/subjects", {"code": "K-1"}, expect=201)
    st, doc = S.json("POST", "/api/v1/trials", {"subject_id": subj["id"],
                                                "condition": "overground", "kind": "standing"})
    assert_error(st, doc, 400, "invalid", "kind", "unknown kind")
    st, doc = S.json("POST", "/api/v1/trials", {"subject_id": subj["id"],
                                                "condition": "overground"}, expect=201)
    check(doc["kind"] == "running", doc)
    st, doc = S.json("PATCH", "/api/v1/trials/%d" % doc["id"], {"kind": "static"}, expect=200)
    check(doc["kind"] == "static", doc)
    st, doc = S.json("PATCH", "/api/v1/trials/%d" % doc["id"], {"notes": "x"}, expect=200)
    check(doc["kind"] == "static", "a patch without kind changed it: %s" % doc)


def test_static_trial_used_by_running_trials():
    need_files()
    st, subj = S.json("POST", "/api/v1/subjects", {"code": "RBDS001", "mass": 67.9}, expect=201)
    # a running trial analysed before the static trial exists
    st, before = S.json("POST", "/api/v1/trials", {"subject_id": subj["id"],
                                                   "condition": "treadmill", "belt_speed": 3.5},
                        expect=201)
    st, doc, _ = upload(before["id"], RUN)
    check(st == 201, (st, doc))
    st, doc = S.json("GET", "/api/v1/trials/%d" % before["id"], expect=200)
    check(doc["processing"]["params"]["static_trial"] is None, doc["processing"]["params"])
    pts = doc["quality"]["joint_centres"]["points"]
    check(pts["knee_r"]["method"] == "functional", pts["knee_r"])

    st, stat = S.json("POST", "/api/v1/trials", {"subject_id": subj["id"],
                                                 "condition": "overground", "kind": "static"},
                      expect=201)
    st, doc, sdata = upload(stat["id"], STATIC)
    check(st == 201, (st, doc))
    check(doc["strikes"] == [] or not doc.get("strikes"), "a static trial got strikes")
    st, doc = S.json("GET", "/api/v1/trials/%d" % stat["id"], expect=200)
    check(doc["kind"] == "static" and doc["status"] == "analysed", doc)
    check("static calibration trial" in doc["reason"], doc["reason"])
    check(doc["quality"]["marker_set"] == "rbds-cortex", doc["quality"])

    # the running trial, re-analysed, now uses the static landmarks
    S.json("POST", "/api/v1/trials/%d/reanalyse" % before["id"], expect=200)
    st, doc = S.json("GET", "/api/v1/trials/%d" % before["id"], expect=200)
    used = doc["processing"]["params"]["static_trial"]
    check(used and used["id"] == stat["id"], doc["processing"]["params"])
    check(used["inputs"][0]["sha256"] == hashlib.sha256(sdata).hexdigest(), used)
    pts = doc["quality"]["joint_centres"]["points"]
    for p in ("knee_r", "knee_l", "ankle_r", "ankle_l"):
        check(pts[p]["method"] == "static", (p, pts[p]))
    check(doc["strikes"] > 50, "only %d strikes" % doc["strikes"])


def test_stop():
    check(S.stop() == 0, S.read_log())


if __name__ == "__main__":
    try:
        run([test_start, test_kind_is_checked, test_static_trial_used_by_running_trials,
             test_stop])
    finally:
        if S:
            S.cleanup()
