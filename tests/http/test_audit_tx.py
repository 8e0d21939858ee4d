"""test_audit_tx.py: every change is stored with its audit row or not at all.

The audit insert is made to fail (a trigger added to the database while the
server is stopped); then every write route answers 500 and leaves the
database as it was, and with the trigger gone the same writes succeed and
each leaves one audit row."""
import os
import sqlite3

from slserver import Server, assert_error, check, run

S = Server()


def snapshot(db):
    h = sqlite3.connect(db)
    out = {t: h.execute("SELECT * FROM %s ORDER BY 1" % t).fetchall()
           for t in ("subjects", "trials", "trial_tags", "trial_files", "strikes", "anthropometrics", "tokens", "audit")}
    h.close()
    return out


def writes(sid, tid):
    """(method, path, body, status when the audit works)"""
    return [("POST", "/api/v1/subjects", {"code": "NEW-1"}, 201),
            ("PATCH", "/api/v1/subjects/%d" % sid, {"name": "renamed"}, 200),
            ("PUT", "/api/v1/subjects/%d/anthropometrics" % sid, {"source": "default"}, 200),
            ("POST", "/api/v1/trials", {"subject_id": sid, "condition": "treadmill"}, 201),
            ("PATCH", "/api/v1/trials/%d" % tid, {"footwear": "racing flats"}, 200),
            ("DELETE", "/api/v1/trials/%d" % tid, None, 204)]


def test_failed_audit_rolls_back():
    S.start()
    st, subj = S.json("POST", "/api/v1/subjects", {"code": "AUD-1"}, expect=201)
    st, trial = S.json("POST", "/api/v1/trials", {"subject_id": subj["id"], "condition": "overground"},
                       expect=201)
    st, other = S.json("POST", "/api/v1/subjects", {"code": "AUD-2"}, expect=201)
    S.stop()
    h = sqlite3.connect(S.db)
    h.execute("CREATE TRIGGER no_audit BEFORE INSERT ON audit BEGIN SELECT RAISE(ABORT, 'audit refused'); END")
    h.commit()
    h.close()
    before = snapshot(S.db)
    S.start()
    todo = writes(subj["id"], trial["id"]) + [("DELETE", "/api/v1/subjects/%d" % other["id"], None, 204)]
    for method, path, body, _ in todo:
        st, doc = S.json(method, path, body)
        assert_error(st, doc, 500, what="%s %s with a failing audit" % (method, path))
    S.stop()
    after = snapshot(S.db)
    for t in before:
        check(before[t] == after[t], "table %s changed although its audit rows failed:\n%s\n%s"
              % (t, before[t], after[t]))
    h = sqlite3.connect(S.db)
    h.execute("DROP TRIGGER no_audit")
    h.commit()
    h.close()
    S.start()
    n0 = len(before["audit"])
    for method, path, body, status in todo:
        S.json(method, path, body, expect=status)
    S.stop()
    audit = snapshot(S.db)["audit"]
    check(len(audit) == n0 + len(todo), "one audit row per change: %d rows after %d" % (len(audit) - n0, len(todo)))


if __name__ == "__main__":
    try:
        run([test_failed_audit_rolls_back])
    finally:
        S.cleanup()
