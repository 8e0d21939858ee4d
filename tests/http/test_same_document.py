"""test_same_document.py: `strikelab analyze FILE` and the API give one
document for one analysis (issue 18, server/analysis_doc.c): the same files
analysed by the command line and uploaded for a subject of the same body
mass give, field by field, the same body mass and source, processing record,
quality report and strikes (every strike, every field, every indicator of
every variant, the pre-impact state of GET /strikes/{id}); the two differ
only in the fields one side cannot have (the stored strike's id, trial,
subject and condition; the API's analysis time). The foot strike angle and
the file event's onset are compared like every other field (stored since
migration 17; the command line alone had them before). The
command line's document validates against server/openapi.json's schema of it
(x-command-line). The strikes' CSV (GET /export/strikes.csv, `strikelab
analyze --csv`) is the same codec's: every column is a JSON row's field by its
path, with the JSON's value, and every field of a row has its column. On a synthetic trial (always), RBDS001runT35.c3d with its static
trial and Run_3.trc + Run_3_grf.mot (../shared/data/real, skipped without);
and an unreadable file gives the same error code on both sides."""
import csv
import io
import json
import os
import shutil
import subprocess

from slserver import BIN, SHARED, SOURCE, Server, Skip, check, run

S = Server().start()
REAL = os.path.join(SHARED, "data", "real") if SHARED else ""
RECORD_ONLY = {"id", "trial_id", "subject_id", "subject_code", "condition"}  # a stored strike's
BOTH = {"foot_strike_angle_deg", "file_event_onset"}  # stored since migration 17: compared
MASS = 62.0
LISTED = []  # the last api_document's GET /strikes rows


def diffs(a, b, path="", out=None):
    """every path where a and b differ (values compared exactly: both sides
    print the same doubles with the same 12 significant digits)"""
    out = [] if out is None else out
    if isinstance(a, dict) and isinstance(b, dict):
        for k in list(a) + [k for k in b if k not in a]:
            if k not in a or k not in b:
                out.append("%s.%s: %s" % (path, k, "API only" if k not in a else "CLI only"))
            else:
                diffs(a[k], b[k], "%s.%s" % (path, k), out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append("%s: %d vs %d items" % (path, len(a), len(b)))
        for i, (x, y) in enumerate(zip(a, b)):
            diffs(x, y, "%s[%d]" % (path, i), out)
    elif a != b or type(a) is not type(b):
        out.append("%s: CLI %r, API %r" % (path, a, b))
    return out


def validate(doc):
    """doc against openapi.json's schema of strikelab analyze's document (jsonschema, else ajv from web/node_modules)"""
    with open(os.path.join(SOURCE, "server", "openapi.json")) as f:
        api = json.load(f)
    schema = dict(api["x-command-line"]["strikelab analyze"]["schema"], components=api["components"])
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    try:
        import jsonschema
    except ImportError:
        jsonschema = None
    if jsonschema:
        v = jsonschema.Draft202012Validator(schema)
        errs = sorted(v.iter_errors(doc), key=lambda e: list(e.absolute_path))
        check(not errs, "the CLI's document is not an Analysis: %s" % "; ".join(
            "%s: %s" % ("/".join(map(str, e.absolute_path)), e.message[:200]) for e in errs[:5]))
        return
    node, ajv = shutil.which("node"), os.path.join(SOURCE, "web", "node_modules", "ajv")
    if not node or not os.path.isdir(ajv):
        raise Skip("neither python3-jsonschema nor node with web/node_modules/ajv: the CLI's "
                   "document not validated against openapi.json")
    js = ("const A=require(%r+'/dist/2020').default;const fs=require('fs');"
          "const a=new A({strict:false,allErrors:true});const v=a.compile(JSON.parse(fs.readFileSync(process.argv[1])));"
          "if(!v(JSON.parse(fs.readFileSync(process.argv[2])))){console.log(JSON.stringify(v.errors.slice(0,5)));process.exit(1)}" % ajv)
    sp, dp = os.path.join(S.tmp, "schema.json"), os.path.join(S.tmp, "doc.json")
    json.dump(schema, open(sp, "w"))
    json.dump(doc, open(dp, "w"))
    r = subprocess.run([node, "-e", js, sp, dp], capture_output=True, timeout=60)
    check(r.returncode == 0, "the CLI's document is not an Analysis: %s" % r.stdout.decode()[:600])


def cli(folder, files, extra=()):
    """strikelab analyze run in the files' folder (the names the upload gives them)"""
    r = subprocess.run([BIN, "analyze", *files, *extra, "--compact"], cwd=folder,
                       capture_output=True, timeout=300)
    check(r.returncode == 0, r.stderr[-400:])
    return json.loads(r.stdout)


def upload(tid, folder, name):
    with open(os.path.join(folder, name), "rb") as f:
        S.json("POST", "/api/v1/trials/%d/files?name=%s" % (tid, name), f.read(),
               ctype="application/octet-stream", expect=201)


def api_document(code, condition, folder, files, static=None, belt=None):
    """the same files through the API, for a subject of MASS kg: the trial's
    body_mass, processing and quality, and its strikes with their state"""
    st, subj = S.json("POST", "/api/v1/subjects", {"code": code, "mass": MASS}, expect=201)
    if static:
        st, stat = S.json("POST", "/api/v1/trials", {"subject_id": subj["id"], "condition": condition,
                                                     "kind": "static"}, expect=201)
        upload(stat["id"], folder, static)
    st, t = S.json("POST", "/api/v1/trials", {"subject_id": subj["id"], "condition": condition,
                                              "belt_speed": belt}, expect=201)
    for name in files:
        upload(t["id"], folder, name)
    st, trial = S.json("GET", "/api/v1/trials/%d" % t["id"], expect=200)
    check(next(iter(trial)) == "body_mass", "the body mass is not the trial's first field: %s"
          % list(trial)[:3])
    st, page = S.json("GET", "/api/v1/strikes?trial_id=%d&sort=onset&limit=1000&excluded=all"
                      % t["id"], expect=200)
    check_csv(t["id"], page["items"])
    LISTED[:] = page["items"]
    rows = []
    for row in page["items"]:
        st, full = S.json("GET", "/api/v1/strikes/%d" % row["id"], expect=200)
        # the listing is the strike without its state (fields GET /strikes/{id} adds)
        bad = [d for d in diffs(row, full) if not d.endswith("API only")]
        check(not bad, "GET /strikes and GET /strikes/{id} disagree: %s" % bad[:3])
        rows.append(full)
    return trial, rows


def csv_field(row, model, col):
    """the JSON row's field at a CSV column's path: `model` the variant's key,
    `indicators.X` indicators[model].X, a pair's numbers .0 and .1; None if absent"""
    if col == "model":
        return model
    parts = col.split(".")
    if parts[0] == "indicators":
        parts[1:1] = [model]
    node = row
    for p in parts:
        if isinstance(node, dict) and p in node:
            node = node[p]
        elif isinstance(node, list) and p.isdigit() and int(p) < len(node):
            node = node[int(p)]
        else:
            return None
    return node


def leaf_paths(node, path=""):
    """every field of a JSON row by its CSV path (a list of names is one field)"""
    if isinstance(node, dict):
        for k, v in node.items():
            yield from leaf_paths(v, path + "." + k if path else k)
    elif isinstance(node, list) and node and all(isinstance(x, (int, float)) for x in node):
        for i, v in enumerate(node):
            yield from leaf_paths(v, "%s.%d" % (path, i))
    else:
        yield path


def same_cell(cell, v):
    """a CSV cell says the JSON value v: empty for null, true / false, names
    joined by |, a number of the same digits, text (a formula-like start guarded by ')"""
    if v is None:
        return cell == ""
    if isinstance(v, bool):
        return cell == ("true" if v else "false")
    if isinstance(v, int):
        return cell == str(v)
    if isinstance(v, float):
        return cell != "" and float(cell) == v and len(cell.lstrip("-").replace(".", "")
                                                          .split("e")[0].strip("0")) <= 12
    if isinstance(v, list):
        return cell == "|".join(v)
    return cell == ("'" + v if v[:1] in ("=", "+", "-", "@") else v)


def csv_rows(text):
    """the header and the rows of a CSV text, each row {column: cell}"""
    rd = csv.reader(io.StringIO(text))
    head = next(rd)
    check(len(set(head)) == len(head), "a CSV column twice: %s" % head)
    return head, [dict(zip(head, r)) for r in rd]


def check_csv(tid, items, text=None, record=True):
    """the CSV of trial tid's strikes (the export's, else text) against their
    JSON rows: one row per strike and variant, every column the JSON's field
    at that path with its value, every field of a row a column"""
    if text is None:
        st, h, body = S.request("GET", "/api/v1/export/strikes.csv?trial_id=%d&sort=onset&excluded=all" % tid)
        check(st == 200 and h["content-type"].startswith("text/csv"), (st, body[:200]))
        text = body.decode()
    head, rows = csv_rows(text)
    variants = list(items[0]["indicators"]) if items else []
    check(len(rows) == len(items) * len(variants) and len(variants) == 5,
          "%d CSV rows for %d strikes" % (len(rows), len(items)))
    if not record:  # the command line's strikes: in the API's order (onset)
        blocks = [rows[i:i + len(variants)] for i in range(0, len(rows), len(variants))]
        rows = [r for b in sorted(blocks, key=lambda b: float(b[0]["onset"])) for r in b]
    cells = 0
    for i, k in enumerate(items):
        for j, model in enumerate(variants):
            r = rows[i * len(variants) + j]
            check(r["model"] == model, (i, j, r["model"], model))
            missing = {p.replace("indicators.%s." % model, "indicators.", 1)
                       for p in leaf_paths(k) if not p.startswith("indicators.") or
                       p.startswith("indicators.%s." % model)}
            missing = {p for p in missing if p not in head and p + ".0" not in head}  # a null pair
            check(not missing, "fields of the JSON row without a CSV column: %s" % sorted(missing))
            for col in head:
                v = csv_field(k, model, col)
                if not record and col in RECORD_ONLY:
                    v = None
                check(same_cell(r[col], v), "strike %d %s, CSV %s %r, JSON %r"
                      % (i, model, col, r[col], v))
                cells += 1
    print("     CSV: %d rows x %d columns, every cell the JSON's" % (len(rows), len(head)))
    return text


def compare_csv(folder, files, extra):
    """`strikelab analyze --csv`: the server's columns, each cell the API's JSON
    (the stored record's columns empty)"""
    r = subprocess.run([BIN, "analyze", *files, *extra, "--csv"], cwd=folder,
                       capture_output=True, timeout=300)
    check(r.returncode == 0, r.stderr[-400:])
    st, h, body = S.request("GET", "/api/v1/export/strikes.csv?limit=1")
    check(r.stdout.decode().split("\n")[0] == body.decode().split("\n")[0],
          "the CLI's CSV header is not the export's")
    check_csv(0, LISTED, r.stdout.decode(), record=False)


def compare(name, doc, trial, rows):
    validate(doc)
    check(next(iter(doc)) == "body_mass", "the CLI's first field is %s" % next(iter(doc)))
    check(doc["body_mass"] == {"value": MASS, "source": "subject"}, doc["body_mass"])
    proc = {k: v for k, v in trial["processing"].items() if k != "analysed"}
    found = diffs(doc["body_mass"], trial["body_mass"], "body_mass")
    found += diffs(doc["processing"], proc, "processing")
    found += diffs(doc["quality"], trial["quality"], "quality")
    cs = sorted(doc["strikes"], key=lambda s: s["onset"])
    check(len(cs) == len(rows) and len(cs) > 0, "%s: %d strikes by the CLI, %d by the API"
          % (name, len(cs), len(rows)))
    fields = 0
    for i, (c, a) in enumerate(zip(cs, rows)):
        check(RECORD_ONLY <= set(a) and BOTH <= set(c) and BOTH <= set(a), (sorted(a), sorted(c)))
        a = {k: v for k, v in a.items() if k not in RECORD_ONLY}
        found += diffs(c, a, "strikes[%d]" % i)
        fields += len(json.dumps(c).split(":"))
    check(not found, "%s: %d differences, the first: %s" % (name, len(found), found[:8]))
    # the angle is there to compare: some strike has one on both sides
    check(any(isinstance(a.get("foot_strike_angle_deg"), float) for a in rows),
          "%s: no strike with a foot strike angle in the API" % name)
    print("     %s: %d strikes, about %d fields each side, the same" % (name, len(cs), fields))


def test_synthetic():
    folder = os.path.join(S.tmp, "synth")
    os.makedirs(folder)
    r = subprocess.run([BIN, "synth", "--pattern", "MFS", "--plates", "4", "--strikes", "8", "--seed", "3",
                        "-o", os.path.join(folder, "syn.c3d")], capture_output=True, timeout=60)
    check(r.returncode == 0, r.stderr[-300:])
    with open(os.path.join(folder, "subject.json"), "w") as f:
        json.dump({"mass": MASS}, f)
    # an overground trial: the server analyses it with belt speed 0
    doc = cli(folder, ["syn.c3d"], ["--subject", "subject.json", "--belt-speed", "0"])
    check(any(s["plate"] == 1 for s in doc["strikes"]) and all(
        s["plate"] is None or s["plate"] >= 1 for s in doc["strikes"]),
        "plates 1-based, null for none: %s" % [s["plate"] for s in doc["strikes"]])
    trial, rows = api_document("SYN", "overground", folder, ["syn.c3d"])
    compare("synthetic MFS", doc, trial, rows)
    compare_csv(folder, ["syn.c3d"], ["--subject", "subject.json", "--belt-speed", "0"])


def test_rbds001_with_static():
    folder = os.path.join(REAL, "fukuchi-bmc-ric")
    if not os.path.exists(os.path.join(folder, "RBDS001runT35.c3d")):
        raise Skip("../shared/data/real/fukuchi-bmc-ric is absent (SL_SHARED_DIR): RBDS001 not compared")
    sub = os.path.join(S.tmp, "rbds-subject.json")
    with open(sub, "w") as f:
        json.dump({"mass": MASS}, f)
    doc = cli(folder, ["RBDS001runT35.c3d"], ["--static", "RBDS001static.c3d", "--subject", sub])
    trial, rows = api_document("RBDS001", "treadmill", folder, ["RBDS001runT35.c3d"],
                               static="RBDS001static.c3d")
    check(trial["processing"]["params"]["static_trial"]["id"] > 0, trial["processing"]["params"])
    doc["processing"]["params"]["static_trial"]["id"] = trial["processing"]["params"]["static_trial"]["id"]
    compare("RBDS001runT35 + static", doc, trial, rows)
    compare_csv(folder, ["RBDS001runT35.c3d"], ["--static", "RBDS001static.c3d", "--subject", sub])


def test_hamner_trc_mot():
    folder = os.path.join(REAL, "zmp-opensim-hamner2013")
    if not os.path.exists(os.path.join(folder, "Run_3.trc")):
        raise Skip("../shared/data/real/zmp-opensim-hamner2013 is absent (SL_SHARED_DIR): Run_3 not compared")
    sub = os.path.join(S.tmp, "hamner-subject.json")
    with open(sub, "w") as f:
        json.dump({"mass": MASS}, f)
    doc = cli(folder, ["Run_3.trc", "Run_3_grf.mot"], ["--subject", sub])
    trial, rows = api_document("HAMNER", "treadmill", folder, ["Run_3.trc", "Run_3_grf.mot"])
    compare("Run_3.trc + Run_3_grf.mot", doc, trial, rows)
    compare_csv(folder, ["Run_3.trc", "Run_3_grf.mot"], ["--subject", sub])


def test_same_error():
    """a file that cannot be read: one code (strikelab/error.h's table) on
    the command line and in the API, and the code's one HTTP status"""
    folder = os.path.join(S.tmp, "junk")
    os.makedirs(folder)
    with open(os.path.join(folder, "junk.c3d"), "wb") as f:
        f.write(b"not a c3d file at all" * 20)
    r = subprocess.run([BIN, "analyze", "junk.c3d"], cwd=folder, capture_output=True, timeout=60)
    check(r.returncode == 1, (r.returncode, r.stderr[-300:]))
    cli_code = json.loads(r.stderr)["error"]["code"]
    st, subj = S.json("POST", "/api/v1/subjects", {"code": "JUNK"}, expect=201)
    st, t = S.json("POST", "/api/v1/trials", {"subject_id": subj["id"], "condition": "overground"},
                   expect=201)
    with open(os.path.join(folder, "junk.c3d"), "rb") as f:
        st, doc = S.json("POST", "/api/v1/trials/%d/files?name=junk.c3d" % t["id"], f.read(),
                         ctype="application/octet-stream")
    check(st == 422 and doc["error"]["code"] == cli_code == "unprocessable",
          "CLI %r, API %s %r" % (cli_code, st, doc))


if __name__ == "__main__":
    try:
        run([test_synthetic, test_rbds001_with_static, test_hamner_trc_mot, test_same_error])
    finally:
        S.cleanup()
