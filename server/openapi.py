#!/usr/bin/env python3
"""openapi.py: writes server/openapi.json, the OpenAPI 3 document of the lab server.

The JSON is what the server embeds and serves; this script is where it is
edited: python3 server/openapi.py > server/openapi.json. tests/http/test_api.py
checks that the two agree and that every route of server/http_routes.c is in it;
tests/http/test_contract.py validates every answer of a real server against it
and lints it (@redocly/cli, zero warnings).

Rules: every object schema lists its properties and gets additionalProperties
false (an undocumented field is an error); PATCH bodies have their own schemas
(nothing required); each operation has an operationId (OPS) and the answers
any route may give (400, 401, 403, 413, 415, 431, 500, 503: components/responses);
error codes are CODES. Examples are real answers recorded by the contract test
into server/openapi_examples.json: refresh them with
  SL_BIN=build/server/strikelab python3 tests/http/test_contract.py --examples server/openapi_examples.json
then run this script again."""
import json
import os
def ref(n): return {"$ref": "#/components/schemas/" + n}
def err(desc): return {"description": desc, "content": {"application/json": {"schema": ref("Error")}}}
def js(schema, desc="OK"): return {"description": desc, "content": {"application/json": {"schema": schema}}}
def body(schema, required=True): return {"required": required, "content": {"application/json": {"schema": schema}}}
def rr(name): return {"$ref": "#/components/responses/" + name}
E = {"400": rr("BadRequest"), "401": rr("Unauthorized"), "403": rr("Forbidden")}
E404 = dict(E, **{"404": rr("NotFound")})
def idp(name="id"): return {"name": name, "in": "path", "required": True, "schema": {"type": "integer", "minimum": 1}}
def q(name, typ="string", desc="", **kw):
    s = {"type": typ}; s.update(kw)
    return {"name": name, "in": "query", "required": False, "schema": s, "description": desc}
filt = [q("subject_id", "integer", "only strikes of this subject"),
        q("trial_id", "integer", "only strikes of this trial"),
        q("pattern", "string", "effective pattern (label if relabelled)", enum=["RFS", "MFS", "FFS"]),
        q("condition", "string", "", enum=["overground", "treadmill"]),
        q("foot", "string", "", enum=["left", "right"]),
        q("tag", "string", "trial tag"),
        q("from", "string", "trials created on or after this date (YYYY-MM-DD or ISO 8601)"),
        q("to", "string", "trials created on or before this date"),
        q("excluded", "string", "include excluded strikes: false (default), true (only excluded), all", enum=["false", "true", "all"])]
page = [q("limit", "integer", "page size (default 100, max 1000)", minimum=1, maximum=1000),
        q("offset", "integer", "rows to skip", minimum=0)]
num = {"type": "number"}; nnum = {"type": ["number", "null"]}
S = {}
VARIANTS = ["full", "hat", "4seg", "3seg", "2seg"]
POINTS = ["hip", "shoulder", "head", "elbow_r", "hand_r", "elbow_l", "hand_l", "knee_r", "ankle_r", "foot_r", "knee_l", "ankle_l", "foot_l"]
XY = {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2}
CODES_WHY = {"invalid": "400: bad input, unknown field or query parameter", "out_of_range": "400: a count beyond what is supported",
             "unauthorized": "401: no or wrong credentials", "forbidden": "403: the role may not", "csrf": "403: X-CSRF-Token missing or wrong",
             "not_found": "404", "method_not_allowed": "405", "conflict": "409", "too_large": "413: body or file too large",
             "unsupported_media_type": "415", "unprocessable": "422: a file that cannot be read, a state that cannot be evaluated",
             "no_data": "422: nothing to analyse", "singular": "422: a mass matrix that is not positive definite",
             "too_many_requests": "429: too many failed logins", "internal": "500", "busy": "503: shutting down, no database connection, queue or memory full (Retry-After)"}
CODES = list(CODES_WHY)
def obj(*parts, **kw):
    """one object schema from several (properties and required merged): no allOf, so additionalProperties false holds"""
    o = {"type": "object", "properties": {}}
    for p in parts:
        p = S[p["$ref"].split("/")[-1]] if "$ref" in p else p
        o["properties"].update(p.get("properties", {}))
        o.setdefault("required", []).extend(r for r in p.get("required", []) if r not in o.get("required", []))
        if "description" in p: o["description"] = p["description"]
    if not o["required"]: del o["required"]
    o.update(kw)
    return o
def patch(name):
    """a PATCH body: the input schema's fields, none required"""
    o = {k: v for k, v in S[name].items() if k != "required"}
    o["description"] = "the fields to change (any subset of %s)" % name
    return o
S["Error"] = {"type": "object", "required": ["error"], "properties": {"error": {"type": "object", "required": ["code", "message", "field"], "properties": {
    "code": {"type": "string", "enum": CODES, "description": "stable code: " + "; ".join("%s (%s)" % (c, w) for c, w in CODES_WHY.items())},
    "message": {"type": "string"}, "field": {"type": "string", "description": "input field at fault, empty if none"}}}}}
PAGE = {"type": "object", "required": ["items", "total", "limit", "offset"], "properties": {"total": {"type": "integer", "description": "rows matching, all pages"}, "limit": {"type": "integer"}, "offset": {"type": "integer"}}}
S["User"] = {"type": "object", "properties": {"id": {"type": "integer"}, "name": {"type": "string"}, "role": {"type": "string", "enum": ["admin", "member", "viewer"]}, "created": {"type": "string"}}}
S["UserCreate"] = {"type": "object", "required": ["name", "role", "password"], "properties": {"name": {"type": "string", "maxLength": 64}, "role": {"type": "string", "enum": ["admin", "member", "viewer"]}, "password": {"type": "string", "minLength": 8, "maxLength": 1024}}}
S["UserPatch"] = {"type": "object", "properties": {"role": {"type": "string", "enum": ["admin", "member", "viewer"]}, "password": {"type": "string", "minLength": 8}}}
S["Token"] = {"type": "object", "properties": {"id": {"type": "integer"}, "name": {"type": "string"}, "user": {"type": "string", "description": "owner (in listings)"}, "prefix": {"type": "string", "description": "first characters of the token, to recognise it"}, "created": {"type": "string"}, "last_used": {"type": ["string", "null"], "description": "last request with it (to the minute)"}, "expires": {"type": ["string", "null"], "description": "when it stops working; null: never. A new password of its owner revokes it"}}}
S["TokenCreated"] = {"type": "object", "required": ["id", "name", "prefix", "token"], "properties": {"id": {"type": "integer"}, "name": {"type": "string"}, "prefix": {"type": "string", "description": "first characters of the token, to recognise it"}, "token": {"type": "string", "description": "the secret, shown only in this response; send as Authorization: Bearer <token>"}}}
S["Me"] = {"type": "object", "properties": {"mode": {"type": "string", "enum": ["open", "accounts"], "description": "open: no users defined, server on loopback, every request acts as admin"}, "user": {"oneOf": [ref("User"), {"type": "null"}]}, "auth": {"type": "string", "enum": ["open", "session", "token", "none"]}, "csrf_token": {"type": ["string", "null"], "description": "send as X-CSRF-Token on POST/PUT/PATCH/DELETE with a session cookie"}}}
S["Subject"] = {"type": "object", "properties": {"id": {"type": "integer"}, "code": {"type": "string"}, "name": {"type": "string"}, "sex": {"type": ["string", "null"], "enum": ["f", "m", "x", None], "description": "null: unknown"}, "birth_year": {"type": ["integer", "null"]}, "mass": nnum, "height": nnum, "notes": {"type": "string"}, "anthropometrics": {"type": "string", "enum": ["default", "scaled", "entered"]}, "trials": {"type": "integer", "description": "number of trials"}, "created": {"type": "string"}}}
S["SubjectInput"] = {"type": "object", "required": ["code"], "properties": {"code": {"type": "string", "minLength": 1, "maxLength": 64, "description": "lab code, unique"}, "name": {"type": "string", "maxLength": 200}, "sex": {"type": ["string", "null"], "enum": ["", "f", "m", "x", None], "description": "null (or \"\"): unknown"}, "birth_year": {"type": ["integer", "null"], "minimum": 1900, "maximum": 2100}, "mass": {"type": ["number", "null"], "description": "kg, 10..300"}, "height": {"type": ["number", "null"], "description": "m, 0.5..2.5"}, "notes": {"type": "string", "maxLength": 10000}}}
S["SubjectPatch"] = patch("SubjectInput")
S["Segment"] = {"type": "object", "properties": {"length": {"type": "number", "description": "m"}, "com": {"type": "array", "items": num, "minItems": 2, "maxItems": 2, "description": "m, segment frame"}, "mass": {"type": "number", "description": "kg"}, "inertia": {"type": "number", "description": "kg m^2 about the COM"}}}
segs = ["trunk", "head", "arm_r", "forearm_r", "arm_l", "forearm_l", "thigh_r", "shank_r", "hindfoot_r", "thigh_l", "shank_l", "hindfoot_l"]
S["Anthropometrics"] = {"type": "object", "properties": {"subject_id": {"type": "integer"}, "source": {"type": "string", "enum": ["default", "scaled", "entered"]}, "body_mass": {"type": "number", "description": "kg"}, "segments": {"type": "object", "description": "the 12 segments of model.md: " + ", ".join(segs), "additionalProperties": ref("Segment")}}}
S["AnthropometricsInput"] = {"type": "object", "required": ["source"], "properties": {"source": {"type": "string", "enum": ["default", "scaled", "entered"], "description": "default: Table 4; scaled: Table 4 scaled to the subject's mass and height; entered: the given segments over Table 4"}, "segments": {"type": "object", "additionalProperties": ref("Segment")}}}
S["File"] = {"type": "object", "properties": {"id": {"type": "integer"}, "trial_id": {"type": "integer"}, "name": {"type": "string"}, "size": {"type": "integer", "description": "bytes"}, "sha256": {"type": "string"}, "created": {"type": "string"}}}
S["Trial"] = {"type": "object", "properties": {"id": {"type": "integer"}, "subject_id": {"type": "integer"}, "subject_code": {"type": "string"}, "condition": {"type": "string", "enum": ["overground", "treadmill"]}, "belt_speed": nnum, "footwear": {"type": "string"}, "pattern": {"type": ["string", "null"], "enum": ["RFS", "MFS", "FFS", None], "description": "labelled pattern (used when there is no force plate); null: none"}, "kind": {"type": "string", "enum": ["running", "static"], "description": "static: a static calibration trial of the subject (anatomical landmarks); no strikes, its landmarks are used for the joint centres of the subject's running trials (the newest one with files)"}, "tags": {"type": "array", "items": {"type": "string"}}, "notes": {"type": "string"}, "created": {"type": "string"}, "status": {"type": "string", "enum": ["pending", "analysed", "no_strikes", "failed"]}, "reason": {"type": ["string", "null"], "description": "why there are no strikes, or what failed; null: nothing to say"}, "pipeline_version": {"type": ["string", "null"], "description": "of the last analysis; null: never analysed"}, "strikes": {"type": "integer", "description": "number of strikes"}, "nfiles": {"type": "integer"}, "files": {"type": "array", "items": ref("File"), "description": "only in single-trial answers"}, "processing": {"type": ["object", "null"], "description": "single-trial answers: the last analysis's record: core_version, pipeline_version, analysed, params (every pipeline parameter, the axes and marker map used, inputs with SHA-256, static_trial {id, inputs} or null)"}, "quality": {"type": ["object", "null"], "description": "single-trial answers: duration, point_rate, force_rate, nplates, body_mass, points {name: {status, gap_frames, rms_mm}}, rms_residual_total_mm, missing_labels, warnings, joint_centres {marker_set, labels_used, set_size, hip_regression, static_trial, points {name: {method, residual_mm}}, estimated_points, variants_with_estimated_points, warnings}"}}}
S["TrialInput"] = {"type": "object", "required": ["subject_id", "condition"], "properties": {"subject_id": {"type": "integer"}, "condition": {"type": "string", "enum": ["overground", "treadmill"]}, "belt_speed": {"type": ["number", "null"], "description": "m/s, treadmill"}, "footwear": {"type": "string", "maxLength": 200}, "pattern": {"type": ["string", "null"], "enum": ["", "RFS", "MFS", "FFS", None], "description": "label; null (or \"\"): none"}, "tags": {"type": "array", "items": {"type": "string", "maxLength": 64}, "maxItems": 32}, "notes": {"type": "string", "maxLength": 10000}, "kind": {"type": "string", "enum": ["running", "static"], "description": "static: a static calibration trial of the subject (anatomical landmarks); no strikes, its landmarks are used for the joint centres of the subject's running trials (the newest one with files)"}}}
S["TrialPatch"] = patch("TrialInput")
IND_DOC = {"T": "J, kinetic energy before impact", "Tc": "J, energy lost in the collision", "xi": "fraction, Tc / T", "m_eff": "kg, effective mass along the contact normal", "chi": "fraction, m_eff / body mass", "mu_c": "needed friction coefficient", "Tc_tilde": "J/kg, Tc per body mass", "T_plus": "J, kinetic energy after impact", "l1": "m, ankle to contact point", "beta_deg": "deg, contact point angle below the hindfoot line"}
ind = {k: dict(num, description=IND_DOC[k]) for k in IND_DOC}
ind["v_Q"] = {"type": "object", "required": ["t", "n"], "description": "m/s, contact point velocity before impact (tangential, normal)", "properties": {"t": num, "n": num}}
ind["impulse"] = {"type": "object", "required": ["t", "n"], "description": "N s, impulse at the contact (tangential, normal)", "properties": {"t": num, "n": num}}
meffv = {"type": "array", "items": {"type": "array", "items": num, "minItems": 2, "maxItems": 2}, "minItems": 2, "maxItems": 2, "description": "kg, the 2x2 effective mass matrix of the contact point"}
S["IndicatorsComputed"] = {"type": "object", "description": "model.md indicators of one variant at the strike's SI (SI units, xi and chi as fractions); M_eff_v only in GET /strikes/{id}", "required": list(ind), "properties": dict(ind, M_eff_v=meffv)}
S["IndicatorsMissing"] = {"type": "object", "description": "the variant could not be computed for this strike: why", "required": ["Tc", "reason"], "properties": {"Tc": {"type": "null", "description": "always null: tells a missing variant from a computed one"}, "reason": {"type": "string"}}}
S["Indicators"] = {"oneOf": [ref("IndicatorsComputed"), ref("IndicatorsMissing")]}
S["Strike"] = {"type": "object", "description": "numbers are printed with 12 significant digits", "properties": {"id": {"type": "integer"}, "status": {"type": "string", "enum": ["ok", "no_si", "off_plate", "gap", "edge", "no_kinematics", "foot_unknown", "model", "walking"]}, "reason": {"type": ["string", "null"], "description": "why the status is not ok; null when ok"}, "event_source": {"type": "string", "enum": ["force", "kinematic"]}, "plate": {"type": "integer", "description": "0-based plate, -1 none"}, "si_source": {"type": "string", "enum": ["none", "cop", "stated", "pattern", "kinematic"]}, "fit_rms_mm": nnum, "pre_impact_time": nnum, "toe_off": nnum, "cop_onset": nnum, "trial_id": {"type": "integer"}, "subject_id": {"type": "integer"}, "subject_code": {"type": "string"}, "condition": {"type": "string"}, "foot": {"type": "string", "enum": ["left", "right", "unknown"]}, "onset": {"type": "number", "description": "s from the start of the recording"}, "onset_frame": {"type": "integer"}, "si": nnum, "pattern": {"type": ["string", "null"], "enum": ["RFS", "MFS", "FFS", None], "description": "effective pattern: label if relabelled, else from SI; null: neither"}, "measured_pattern": {"type": ["string", "null"], "enum": ["RFS", "MFS", "FFS", None], "description": "from the SI; null without one"}, "label": {"type": ["string", "null"]}, "excluded": {"type": "boolean"}, "force": {"type": "object", "description": "force indices in body weights and s (null without a plate); t_active and impulse_y only in GET /strikes/{id}", "properties": dict({k: nnum for k in ["F_imp", "t_imp", "loading_rate", "avg_loading_rate", "stance_time", "active_peak", "t_active", "impulse_y", "body_weight_n"]}, has_transient={"type": "boolean"})}, "indicators": {"type": "object", "properties": {v: ref("Indicators") for v in VARIANTS}, "required": VARIANTS, "description": "per model variant: full, hat, 4seg, 3seg, 2seg"}, "state": {"type": "object", "required": ["points", "velocities"], "description": "pre-impact state: the points the recording has (m, lab frame) and their velocities (m/s), only in GET /strikes/{id}", "properties": {"points": {"type": "object", "propertyNames": {"enum": POINTS}, "additionalProperties": XY}, "velocities": {"type": "object", "propertyNames": {"enum": POINTS}, "additionalProperties": XY}}}}}
S["StrikePatch"] = {"type": "object", "properties": {"excluded": {"type": "boolean"}, "label": {"type": ["string", "null"], "enum": ["RFS", "MFS", "FFS", None], "description": "relabel; null removes the label"}}}
S["Filter"] = {"type": "object", "description": "which strikes: same keys as the query of GET /strikes", "properties": {"subject_id": {"type": "integer"}, "trial_id": {"type": "integer"}, "pattern": {"type": "string", "enum": ["RFS", "MFS", "FFS"]}, "condition": {"type": "string", "enum": ["overground", "treadmill"]}, "foot": {"type": "string", "enum": ["left", "right"]}, "tag": {"type": "string"}, "from": {"type": "string"}, "to": {"type": "string"}, "excluded": {"type": "string", "enum": ["false", "true", "all"]}}}
grp = {"type": "string", "enum": ["none", "pattern", "subject", "condition", "foot", "trial"], "description": "default pattern"}
models = {"type": "string", "enum": ["full", "hat", "4seg", "3seg", "2seg"]}
S["SweepAnalysisInput"] = {"type": "object", "properties": {"filter": ref("Filter"), "group_by": grp, "model": models, "si": {"type": "object", "properties": {"from": num, "to": num, "step": num}, "description": "default 0..1 step 0.05; at most 201 points"}}}
S["SweepAnalysis"] = {"type": "object", "properties": {"model": {"type": "string"}, "group_by": {"type": "string"}, "skipped": {"type": "integer", "description": "strikes without a usable pre-impact state"}, "si": {"type": "array", "items": num}, "groups": {"type": "array", "items": {"type": "object", "properties": {"key": {"type": "string"}, "n": {"type": "integer"}, "Tc_mean": {"type": "array", "items": num}, "Tc_sd": {"type": "array", "items": nnum, "description": "sample SD; null where n < 2"}, "xi_mean": {"type": "array", "items": num}, "xi_sd": {"type": "array", "items": nnum, "description": "sample SD; null where n < 2"}, "m_eff_mean": {"type": "array", "items": num}, "m_eff_sd": {"type": "array", "items": nnum, "description": "sample SD; null where n < 2"}, "chi_mean": {"type": "array", "items": num}, "chi_sd": {"type": "array", "items": nnum, "description": "sample SD; null where n < 2"}, "mu_c_mean": {"type": "array", "items": num}, "mu_c_sd": {"type": "array", "items": nnum, "description": "sample SD; null where n < 2"}, "Tc_tilde_mean": {"type": "array", "items": num}, "Tc_tilde_sd": {"type": "array", "items": nnum, "description": "sample SD; null where n < 2"}}}}}}
S["ModelsAnalysisInput"] = {"type": "object", "properties": {"filter": ref("Filter"), "models": {"type": "array", "items": models, "description": "default all five"}}}
summ = {"type": "object", "properties": {k: nnum for k in ["n", "mean", "sd", "min", "q1", "median", "q3", "max"]}}
S["Summary"] = summ
S["ModelsAnalysis"] = {"type": "object", "properties": {"n": {"type": "integer"}, "models": {"type": "array", "items": {"type": "object", "properties": {"model": {"type": "string"}, "Tc": ref("Summary"), "xi": ref("Summary"), "chi": ref("Summary"), "m_eff": ref("Summary")}}}}}
indk = {"type": "string", "enum": ["T", "Tc", "xi", "m_eff", "chi", "mu_c", "Tc_tilde", "si", "F_imp", "loading_rate", "avg_loading_rate", "stance_time", "active_peak"]}
S["GroupsAnalysisInput"] = {"type": "object", "properties": {"filter": ref("Filter"), "group_by": grp, "model": models, "indicator": indk, "a": {"type": "string", "description": "group key of the t-test's first group (default: the first two groups)"}, "b": {"type": "string"}}}
tt = {"type": "object", "properties": {"t": num, "df": num, "p": num, "mean_diff": num}}
S["GroupsAnalysis"] = {"type": "object", "properties": {"indicator": {"type": "string"}, "model": {"type": "string"}, "group_by": {"type": "string"}, "groups": {"type": "array", "items": {"type": "object", "properties": {"key": {"type": "string"}, "summary": ref("Summary")}}}, "ttest": {"type": ["object", "null"], "properties": {"a": {"type": "string"}, "b": {"type": "string"}, "welch": tt, "student": tt}}}}
S["CorrelationInput"] = {"type": "object", "properties": {"filter": ref("Filter"), "model": models, "x": indk, "y": indk}}
S["Correlation"] = {"type": "object", "properties": {"model": {"type": "string"}, "x": {"type": "string"}, "y": {"type": "string"}, "n": {"type": "integer"}, "r": num, "p": num, "slope": num, "intercept": num, "points": {"type": "array", "items": {"type": "array", "items": num}}}}
pt = {"type": "array", "items": num, "minItems": 2, "maxItems": 2}
S["EvaluateInput"] = {"type": "object", "required": ["contact_foot", "points", "velocities"], "description": "one pre-impact state (api.md); plausible ranges in server.md (422 outside them)", "properties": {"model": {"oneOf": [dict(models, description="a built-in variant (default full)"), {"type": "object", "description": "a custom variant", "properties": {"base": models, "segments": {"type": "array", "items": {"type": "string"}, "minItems": 1}, "locked": {"type": "array", "items": {"type": "array", "items": {"type": "string"}, "minItems": 2, "maxItems": 2}}}}]}, "contact_foot": {"type": "string", "enum": ["left", "right"]}, "strike_index": dict(num, minimum=0, maximum=1, description="SI of the contact point on the sole"), "contact": {"type": "object", "required": ["l1", "beta_deg"], "description": "instead of strike_index", "properties": {"l1": dict(num, description="m, ankle to contact point, (0, 0.5]"), "beta_deg": dict(num, description="deg, [-180, 180]")}}, "points": {"type": "object", "description": "m, lab coordinates of the 13 points (those of the variant's segments), |x|, |y| <= 100", "additionalProperties": pt}, "velocities": {"type": "object", "description": "m/s, at most 30 m/s each", "additionalProperties": pt}, "anthropometrics": {"type": "object", "description": "any segments over Table 4", "additionalProperties": ref("Segment")}, "body_mass": dict(num, description="kg, 10 to 500 (default the sum of the segment masses)"), "sole": {"type": "object", "description": "m, hindfoot frame: the soles' heel and toe points", "properties": {f: {"type": "object", "required": ["heel", "toe"], "properties": {"heel": pt, "toe": pt}} for f in ("left", "right")}}}}
evhead = {"model": {"type": "string", "description": "the variant's name (custom for a model object)"}, "contact_foot": {"type": "string", "enum": ["left", "right"]}, "dof": {"type": "integer", "description": "degrees of freedom of the variant"}, "body_mass": dict(num, description="kg"), "strike_index": dict(num, description="the request's strike_index (absent with contact)"), "pattern": {"type": "string", "enum": ["RFS", "MFS", "FFS"], "description": "the pattern of strike_index"}}
S["EvaluateResult"] = {"type": "object", "required": ["model", "contact_foot", "dof", "body_mass"] + list(ind) + ["M_eff_v"], "properties": dict(evhead, M_eff_v=meffv, **ind)}
S["EvaluateIndicators"] = {"type": "object", "required": list(ind) + ["M_eff_v"], "properties": dict(ind, M_eff_v=meffv)}
S["SweepInput"] = obj(ref("EvaluateInput"), {"properties": {"si": {"type": "object", "properties": {"from": dict(num, description="SI, default 0"), "to": dict(num, description="SI, default 1"), "step": dict(num, description="default 0.01")}, "description": "the SI range; at most 10001 rows"}}}, required=["model", "contact_foot", "points", "velocities"], description="an evaluate body (strike_index or contact optional) and the SI range")
S["SweepRow"] = {"type": "object", "required": ["si", "pattern"] + list(ind) + ["M_eff_v"], "properties": dict(ind, si=dict(num, description="strike index of the row"), pattern={"type": "string", "enum": ["RFS", "MFS", "FFS"]}, M_eff_v=meffv)}
S["SweepResult"] = {"type": "object", "required": ["model", "contact_foot", "dof", "body_mass", "T", "si", "rows"], "properties": dict(evhead, at_contact=dict(ref("EvaluateIndicators"), description="the indicators at the request's strike_index or contact, when it gives one"), T=dict(num, description="J, kinetic energy before impact (the same for every row)"), si={"type": "object", "required": ["from", "to", "step"], "properties": {"from": num, "to": num, "step": num}}, rows={"type": "array", "items": ref("SweepRow")})}
xy = {"type": "array", "items": num, "minItems": 2, "maxItems": 2}
S["Model"] = {"type": "object", "required": ["points", "segments", "table4", "sole", "variants", "patterns", "postures"], "properties": {
    "points": {"type": "array", "items": {"type": "string"}, "description": "the 13 point names of model.md"},
    "segments": {"type": "object", "description": "the 12 segments by name: their proximal and distal points", "additionalProperties": {"type": "object", "required": ["proximal", "distal"], "properties": {"proximal": {"type": "string"}, "distal": {"type": "string"}}}},
    "table4": {"type": "object", "required": ["subject_mass", "subject_height", "body_mass", "segments"], "description": "Table 4 of the paper: the default anthropometrics", "properties": {"subject_mass": {"type": "number", "description": "kg, the subject Table 4 describes (the scaling reference)"}, "subject_height": {"type": "number", "description": "m, ditto"}, "body_mass": {"type": "number", "description": "kg, the sum of the segment masses"}, "segments": {"type": "object", "additionalProperties": ref("Segment")}}},
    "sole": {"type": "object", "required": ["left", "right"], "description": "the default soles (m, hindfoot frame: origin at the ankle, x toward the foot point) of Table 4's hindfeet; SI runs from heel (0) to toe (1); a sole scales with its hindfoot's length", "properties": {f: {"type": "object", "required": ["heel", "toe"], "properties": {"heel": xy, "toe": xy}} for f in ("left", "right")}},
    "variants": {"type": "array", "items": {"type": "string"}, "description": "the built-in model variants"},
    "patterns": {"type": "array", "description": "a strike's pattern by its SI: si_from <= SI < si_below (the last also takes SI 1); range: model.md's nominal SI range", "items": {"type": "object", "required": ["pattern", "si_from", "si_below", "range"], "properties": {"pattern": {"type": "string", "enum": ["RFS", "MFS", "FFS"]}, "si_from": num, "si_below": num, "range": xy}}},
    "postures": {"type": "array", "description": "built-in touchdown postures of a runner at 8 km/h in the belt frame (docs/postures.md) for Table 4: points (m) and velocities (m/s)", "items": {"type": "object", "required": ["name", "contact_foot", "strike_index", "points", "velocities"], "properties": {"name": {"type": "string"}, "contact_foot": {"type": "string", "enum": ["left", "right"]}, "strike_index": num, "points": {"type": "object", "additionalProperties": xy}, "velocities": {"type": "object", "additionalProperties": xy}}}}}}
S["Health"] = {"type": "object", "properties": {"status": {"type": "string"}, "version": {"type": "string"}, "pipeline_version": {"type": "string"}, "schema_version": {"type": "integer"}, "mode": {"type": "string", "enum": ["open", "accounts"]}}}
S["Audit"] = {"type": "object", "properties": {"id": {"type": "integer"}, "at": {"type": "string"}, "user": {"type": ["string", "null"]}, "action": {"type": "string"}, "entity": {"type": "string"}, "entity_id": {"type": ["integer", "null"]}, "detail": {"type": "string"}}}
def lst(item): return obj(PAGE, {"properties": {"items": {"type": "array", "items": ref(item)}}})
csvq = q("format", "string", "csv returns text/csv instead of JSON", enum=["json", "csv"])
def an(inp, out, summary):
    return {"post": {"tags": ["analyses"], "summary": summary + " (runs on the analysis workers)", "parameters": [csvq], "requestBody": body(ref(inp), False),
            "responses": dict({"200": {"description": "OK", "content": {"application/json": {"schema": ref(out)}, "text/csv": {"schema": {"type": "string"}}}}, "422": err("too few strikes for the analysis (code no_data)"), "503": err("analysis queue full")}, **E)}}
P = {}
P["/api/v1/health"] = {"get": {"tags": ["meta"], "summary": "liveness, versions and auth mode (no auth needed)", "security": [], "responses": {"200": js(ref("Health"))}}}
P["/api/v1/openapi.json"] = {"get": {"tags": ["meta"], "summary": "this document", "security": [], "responses": {"200": js({"type": "object"})}}}
P["/api/v1/model"] = {"get": {"tags": ["meta"], "summary": "the core's runner model: point and segment names, Table 4 and its subject, the default soles, the variants, the SI pattern boundaries and the built-in touchdown postures (what the front end draws and computes with; no auth needed)", "security": [], "responses": {"200": js(ref("Model"))}}}
P["/api/v1/auth/login"] = {"post": {"tags": ["auth"], "summary": "password login; sets the session cookie sl_session (HttpOnly, SameSite=Strict)", "security": [], "requestBody": body({"type": "object", "required": ["name", "password"], "properties": {"name": {"type": "string"}, "password": {"type": "string"}}}),
    "responses": {"200": dict(js(ref("Me")), headers={"Set-Cookie": {"schema": {"type": "string"}}}), "400": err("bad input"), "401": err("wrong name or password"), "429": err("too many failed logins from this address (10 in 5 min: 60 s pause)")}}}
P["/api/v1/auth/logout"] = {"post": {"tags": ["auth"], "summary": "end the session and clear the cookie", "responses": {"204": {"description": "logged out"}, "403": err("CSRF token missing")}}}
P["/api/v1/auth/me"] = {"get": {"tags": ["auth"], "summary": "who am I, the auth mode, and the CSRF token of the session", "security": [], "responses": {"200": js(ref("Me"))}}}
P["/api/v1/tokens"] = {"get": {"tags": ["auth"], "summary": "my API tokens (admin: ?all=true for everyone's)", "parameters": [q("all", "string", "admin only: every user's tokens", enum=["true", "false"])], "responses": dict({"200": js({"type": "object", "properties": {"items": {"type": "array", "items": ref("Token")}}})}, **E)},
    "post": {"tags": ["auth"], "summary": "create an API token (the secret is shown once)", "requestBody": body({"type": "object", "properties": {"name": {"type": "string", "maxLength": 64}, "expires_in_days": {"type": "integer", "minimum": 0, "maximum": 3650, "description": "0 or absent: never expires"}}}, False), "responses": dict({"201": js(ref("TokenCreated"), "created"), "409": err("open mode: tokens belong to a user")}, **E)}}
P["/api/v1/tokens/{id}"] = {"parameters": [idp()], "delete": {"tags": ["auth"], "summary": "revoke one of my tokens (admin: any)", "responses": dict({"204": {"description": "revoked"}}, **E404)}}
P["/api/v1/users"] = {"get": {"tags": ["users"], "summary": "list users (admin)", "responses": dict({"200": js({"type": "object", "properties": {"items": {"type": "array", "items": ref("User")}}})}, **E)},
    "post": {"tags": ["users"], "summary": "create a user (admin)", "requestBody": body(ref("UserCreate")), "responses": dict({"201": js(ref("User"), "created"), "409": err("name taken")}, **E)}}
P["/api/v1/users/{id}"] = {"parameters": [idp()], "patch": {"tags": ["users"], "summary": "change role or password (admin)", "requestBody": body(ref("UserPatch")), "responses": dict({"200": js(ref("User")), "409": err("would leave no admin")}, **E404)},
    "delete": {"tags": ["users"], "summary": "delete a user and their tokens and sessions (admin)", "responses": dict({"204": {"description": "deleted"}, "409": err("would leave no admin")}, **E404)}}
P["/api/v1/audit"] = {"get": {"tags": ["users"], "summary": "audit log, newest first (admin)", "parameters": page, "responses": dict({"200": js(lst("Audit"))}, **E)}}
P["/api/v1/subjects"] = {"get": {"tags": ["subjects"], "summary": "list subjects", "parameters": [q("q", "string", "substring of code or name")] + page, "responses": dict({"200": js(lst("Subject"))}, **E)},
    "post": {"tags": ["subjects"], "summary": "create a subject (member)", "requestBody": body(ref("SubjectInput")), "responses": dict({"201": js(ref("Subject"), "created"), "409": err("code taken"), "415": err("not JSON")}, **E)}}
P["/api/v1/subjects/{id}"] = {"parameters": [idp()], "get": {"tags": ["subjects"], "summary": "one subject", "responses": dict({"200": js(ref("Subject"))}, **E404)},
    "patch": {"tags": ["subjects"], "summary": "change fields (member)", "requestBody": body(ref("SubjectPatch")), "responses": dict({"200": js(ref("Subject")), "409": err("code taken")}, **E404)},
    "delete": {"tags": ["subjects"], "summary": "delete a subject without trials (member)", "responses": dict({"204": {"description": "deleted"}, "409": err("the subject has trials")}, **E404)}}
P["/api/v1/subjects/{id}/anthropometrics"] = {"parameters": [idp()], "get": {"tags": ["subjects"], "summary": "the subject's 12-segment table", "responses": dict({"200": js(ref("Anthropometrics"))}, **E404)},
    "put": {"tags": ["subjects"], "summary": "set the table: default, scaled to mass and height, or entered (member)", "requestBody": body(ref("AnthropometricsInput")), "responses": dict({"200": js(ref("Anthropometrics")), "422": err("scaled without mass and height")}, **E404)}}
P["/api/v1/trials"] = {"get": {"tags": ["trials"], "summary": "list trials", "parameters": [q("subject_id", "integer"), q("condition", "string", enum=["overground", "treadmill"]), q("pattern", "string", enum=["RFS", "MFS", "FFS"]), q("tag"), q("status", "string", enum=["pending", "analysed", "no_strikes", "failed"]), q("from"), q("to"), q("sort", "string", "", enum=["id", "created", "subject"]), q("order", "string", "", enum=["asc", "desc"])] + page, "responses": dict({"200": js(lst("Trial"))}, **E)},
    "post": {"tags": ["trials"], "summary": "create a trial (member); upload its files next", "requestBody": body(ref("TrialInput")), "responses": dict({"201": js(ref("Trial"), "created"), "404": err("no such subject")}, **E)}}
P["/api/v1/trials/{id}"] = {"parameters": [idp()], "get": {"tags": ["trials"], "summary": "one trial with its files", "responses": dict({"200": js(ref("Trial"))}, **E404)},
    "patch": {"tags": ["trials"], "summary": "change metadata (member)", "requestBody": body(ref("TrialPatch")), "responses": dict({"200": js(ref("Trial"))}, **E404)},
    "delete": {"tags": ["trials"], "summary": "delete a trial, its files and strikes (member)", "responses": dict({"204": {"description": "deleted"}}, **E404)}}
upl = {"type": "object", "required": ["trial", "file", "strikes"], "properties": {"trial": ref("Trial"), "file": ref("File"), "strikes": {"type": "array", "items": ref("Strike")}}}
ana = {"type": "object", "required": ["trial", "strikes"], "properties": {"trial": ref("Trial"), "strikes": {"type": "array", "items": ref("Strike")}}}
P["/api/v1/trials/{id}/files"] = {"parameters": [idp()], "get": {"tags": ["trials"], "summary": "the trial's files", "responses": dict({"200": js({"type": "object", "properties": {"items": {"type": "array", "items": ref("File")}}})}, **E404)},
    "post": {"tags": ["trials"], "summary": "upload one file as the raw request body (curl --data-binary @run.c3d); the pipeline runs on all the trial's files and the file, the trial's status and its strikes are stored in one transaction (member). Bodies above 256 KiB are staged in the database in parts while they arrive (Content-Length or chunked); no such trial, a taken name or a bad name are found at the first part and answered after the rest of the body is read",
             "parameters": [{"name": "name", "in": "query", "required": True, "schema": {"type": "string", "maxLength": 200}, "description": "file name: 1-200 letters, digits, space, . _ - ( ) + , ending in .c3d .trc .mot .sto .csv or .txt (the reader is picked by content and extension)"}],
             "requestBody": {"required": True, "content": {"application/octet-stream": {"schema": {"type": "string", "format": "binary"}}}},
             "responses": dict({"201": js(upl, "stored and analysed"), "409": err("a file of that name exists"), "413": err("file too large"), "415": err("multipart bodies are not accepted"), "422": err("the file could not be read: nothing stored"), "503": err("analysis queue full")}, **E404)}}
P["/api/v1/trials/{id}/files/{file_id}"] = {"parameters": [idp(), idp("file_id")], "get": {"tags": ["trials"], "summary": "the original bytes, unchanged (ETag: the SHA-256)", "responses": dict({"200": {"description": "file", "content": {"application/octet-stream": {"schema": {"type": "string", "format": "binary"}}}}}, **E404)}}
forces = {"type": "object", "properties": {"trial_id": {"type": "integer"}, "rate": {"type": "number", "description": "Hz"}, "nplates": {"type": "integer"}, "vertical_axis": {"type": "integer", "description": "lab axis used as vertical (0 X, 1 Y, 2 Z)"}, "t": {"type": "array", "items": num, "description": "s"}, "fy": {"type": "array", "items": num, "description": "N, vertical ground reaction summed over the plates"}, "fx": {"type": "array", "items": num, "description": "N, along the progression (empty if unknown)"}}}
P["/api/v1/trials/{id}/forces"] = {"parameters": [idp()], "get": {"tags": ["trials"], "summary": "the trial's ground reaction force series from its stored files, on the axes its analysis used (runs on the analysis workers)", "responses": dict({"200": js(forces), "422": err("stored files no longer readable")}, **E404)}}
P["/api/v1/trials/{id}/reanalyse"] = {"parameters": [idp()], "post": {"tags": ["trials"], "summary": "re-run the pipeline on the stored files (member)", "responses": dict({"200": js(ana), "422": err("stored files no longer readable"), "503": err("analysis queue full")}, **E404)}}
P["/api/v1/reanalyse"] = {"post": {"tags": ["trials"], "summary": "re-run the pipeline on every trial analysed by another pipeline version (admin)", "responses": dict({"200": js({"type": "object", "properties": {"reanalysed": {"type": "integer"}, "failed": {"type": "integer"}, "pipeline_version": {"type": "string"}}})}, **E)}}
P["/api/v1/strikes"] = {"get": {"tags": ["strikes"], "summary": "list strikes with filters, pagination and sorting", "parameters": filt + [q("sort", "string", "", enum=["id", "onset", "si", "created", "subject", "pattern", "foot"]), q("order", "string", "", enum=["asc", "desc"])] + page, "responses": dict({"200": js(lst("Strike"))}, **E)}}
P["/api/v1/strikes/{id}"] = {"parameters": [idp()], "get": {"tags": ["strikes"], "summary": "one strike with its pre-impact state", "responses": dict({"200": js(ref("Strike"))}, **E404)},
    "patch": {"tags": ["strikes"], "summary": "exclude or relabel (member)", "requestBody": body(ref("StrikePatch")), "responses": dict({"200": js(ref("Strike"))}, **E404)}}
P["/api/v1/export/strikes.csv"] = {"get": {"tags": ["export"], "summary": "the filtered strikes as CSV (one row per strike and variant), at most 20,000 strikes per file", "parameters": filt + [q("sort", "string", "", enum=["id", "onset", "si", "created", "subject", "pattern", "foot"]), q("order", "string", "", enum=["asc", "desc"]), q("limit", "integer", "strikes (default and max 20000)", minimum=1, maximum=20000), q("offset", "integer", "strikes to skip", minimum=0)], "responses": dict({"200": {"description": "CSV", "content": {"text/csv": {"schema": {"type": "string"}}}}}, **E)}}
P["/api/v1/analyses/sweep"] = an("SweepAnalysisInput", "SweepAnalysis", "SI sweep of the filtered strikes, mean and sd per group")
P["/api/v1/analyses/models"] = an("ModelsAnalysisInput", "ModelsAnalysis", "the indicators of each model variant over the filtered strikes")
P["/api/v1/analyses/groups"] = an("GroupsAnalysisInput", "GroupsAnalysis", "group statistics of one indicator with Student and Welch t-tests")
P["/api/v1/analyses/correlation"] = an("CorrelationInput", "Correlation", "Pearson correlation (default Tc vs F_imp) with its least-squares line")
P["/api/v1/evaluate"] = {"post": {"tags": ["evaluate"], "summary": "indicators of one pre-impact state, nothing stored (api.md)", "requestBody": body(ref("EvaluateInput")), "responses": dict({"200": js(ref("EvaluateResult")), "413": err("body too large"), "422": err("state cannot be evaluated")}, **E)}}
P["/api/v1/evaluate/sweep"] = {"post": {"tags": ["evaluate"], "summary": "indicators along the sole, one row per SI (api.md)", "requestBody": body(ref("SweepInput")), "responses": dict({"200": js(ref("SweepResult")), "413": err("body too large"), "422": err("state cannot be evaluated")}, **E)}}

# ---- every operation: its id, the answers any route may give, examples ----
R = {"BadRequest": err("bad input: a malformed or unknown field, query parameter or value (code invalid, field names it)"),
     "Unauthorized": err("not authenticated (code unauthorized)"), "Forbidden": err("not allowed: the role may not, or the CSRF token is missing (code forbidden or csrf)"),
     "NotFound": err("no such resource (code not_found, field path or the id)"),
     "TooLarge": err("the body is larger than the route takes (JSON 1 MiB, files 64 MiB, others 64 KiB; code too_large), answered before it is read when Content-Length says so"),
     "UnsupportedMediaType": err("the body is not of the route's Content-Type (code unsupported_media_type)"),
     "HeadersTooLarge": {"description": "the request's headers are larger than the server takes (16 KiB per connection): answered by libmicrohttpd before the request reaches strikelab, so the body is its short HTML page (sent without Content-Type), not a JSON error, and the connection is closed", "content": {"text/html": {"schema": {"type": "string"}}}},
     "Internal": err("a fault of the server (code internal); nothing was stored"),
     "Busy": dict(err("shutting down, no database connection free within 1 s, the analysis queue or the memory for bodies full (code busy); nothing was stored"), headers={"Retry-After": {"required": True, "schema": {"type": "integer"}, "description": "s"}})}
def error_example(name, code, field, message):
    R[name]["content"]["application/json"]["example"] = {"error": {"code": code, "message": message, "field": field}}
error_example("BadRequest", "invalid", "patern", "unknown query parameter patern on /api/v1/strikes")
error_example("Unauthorized", "unauthorized", "Authorization", "unknown API token")
error_example("Forbidden", "csrf", "X-CSRF-Token", "send the session's CSRF token (from /api/v1/auth/me) in the X-CSRF-Token header")
error_example("NotFound", "not_found", "id", "no trial 999999")
error_example("TooLarge", "too_large", "body", "request body larger than 1048576 bytes")
error_example("UnsupportedMediaType", "unsupported_media_type", "Content-Type", "send the body as application/json")
error_example("Internal", "internal", "", "writing the audit log: disk I/O error")
error_example("Busy", "busy", "", "the analysis queue is full: try again shortly")
R["HeadersTooLarge"]["content"]["text/html"]["example"] = "<html><head><title>Request too big</title></head><body>Your HTTP header was too big for the memory constraints of this webserver.</body></html>"
OPS = {"GET /api/v1/health": "getHealth", "GET /api/v1/openapi.json": "getOpenApi", "GET /api/v1/model": "getModel",
       "POST /api/v1/auth/login": "login", "POST /api/v1/auth/logout": "logout", "GET /api/v1/auth/me": "getMe",
       "GET /api/v1/tokens": "listTokens", "POST /api/v1/tokens": "createToken", "DELETE /api/v1/tokens/{id}": "deleteToken",
       "GET /api/v1/users": "listUsers", "POST /api/v1/users": "createUser", "PATCH /api/v1/users/{id}": "updateUser", "DELETE /api/v1/users/{id}": "deleteUser",
       "GET /api/v1/audit": "listAudit", "GET /api/v1/subjects": "listSubjects", "POST /api/v1/subjects": "createSubject",
       "GET /api/v1/subjects/{id}": "getSubject", "PATCH /api/v1/subjects/{id}": "updateSubject", "DELETE /api/v1/subjects/{id}": "deleteSubject",
       "GET /api/v1/subjects/{id}/anthropometrics": "getAnthropometrics", "PUT /api/v1/subjects/{id}/anthropometrics": "setAnthropometrics",
       "GET /api/v1/trials": "listTrials", "POST /api/v1/trials": "createTrial", "GET /api/v1/trials/{id}": "getTrial", "PATCH /api/v1/trials/{id}": "updateTrial",
       "DELETE /api/v1/trials/{id}": "deleteTrial", "GET /api/v1/trials/{id}/files": "listFiles", "POST /api/v1/trials/{id}/files": "uploadFile",
       "GET /api/v1/trials/{id}/files/{file_id}": "downloadFile", "GET /api/v1/trials/{id}/forces": "getForces",
       "POST /api/v1/trials/{id}/reanalyse": "reanalyseTrial", "POST /api/v1/reanalyse": "reanalyseAll",
       "GET /api/v1/strikes": "listStrikes", "GET /api/v1/strikes/{id}": "getStrike", "PATCH /api/v1/strikes/{id}": "updateStrike",
       "GET /api/v1/export/strikes.csv": "exportStrikes", "POST /api/v1/analyses/sweep": "analyseSweep", "POST /api/v1/analyses/models": "analyseModels",
       "POST /api/v1/analyses/groups": "analyseGroups", "POST /api/v1/analyses/correlation": "analyseCorrelation",
       "POST /api/v1/evaluate": "evaluate", "POST /api/v1/evaluate/sweep": "evaluateSweep"}
def op_id(method, path):
    """the table's name, else one made from the path (a route added elsewhere gets one too)"""
    words = [w for w in path.replace("/api/v1/", "").replace(".", "/").split("/") if w and not w.startswith("{")]
    return OPS.get(method.upper() + " " + path) or method + "".join(w[:1].upper() + w[1:].replace("_", "") for w in words)
try:
    EXAMPLES = json.load(open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "openapi_examples.json")))
except OSError:
    EXAMPLES = {}
def closed(x):
    """additionalProperties false on every object schema that lists its properties: an undocumented field is an error"""
    if isinstance(x, dict):
        if "properties" in x and "additionalProperties" not in x:
            x["additionalProperties"] = False
        for v in x.values(): closed(v)
    elif isinstance(x, list):
        for v in x: closed(v)
for path, item in P.items():
    for method, o in item.items():
        if method not in ("get", "put", "post", "patch", "delete"): continue
        o["operationId"] = op_id(method, path)
        r = o["responses"]
        public = o.get("security") == []
        for code, name in (("400", "BadRequest"), ("401", None if public else "Unauthorized"), ("403", None if public else "Forbidden"),
                           ("413", "TooLarge"), ("415", "UnsupportedMediaType" if "requestBody" in o else None),
                           ("431", "HeadersTooLarge"), ("500", "Internal"), ("503", "Busy")):
            if name and code not in r: r[code] = rr(name)
        o["responses"] = dict(sorted(r.items()))
        ex = EXAMPLES.get(method.upper() + " " + path)
        if ex:
            for code, resp in o["responses"].items():
                if code == str(ex["status"]) and "content" in resp:
                    for mt, c in resp["content"].items():
                        if mt == "application/json" and ex.get("response") is not None: c["example"] = ex["response"]
                        if mt == "text/csv" and ex.get("text") is not None: c["example"] = ex["text"]
            if ex.get("request") is not None and "application/json" in o.get("requestBody", {}).get("content", {}):
                o["requestBody"]["content"]["application/json"]["example"] = ex["request"]
# response rows: every field always there but these (documented as optional where they are)
OPTIONAL = {"Subject": [], "Trial": ["files", "processing", "quality"], "File": [], "User": [], "Token": ["user"], "Me": [], "Health": [], "Audit": [],
            "Anthropometrics": [], "Strike": ["pre_impact_time", "toe_off", "cop_onset", "state"]}
for name, opt in OPTIONAL.items():
    S[name]["required"] = [k for k in S[name]["properties"] if k not in opt]
force = S["Strike"]["properties"]["force"]
force["required"] = [k for k in force["properties"] if k not in ("t_active", "impulse_y")]
closed(S)
closed(P)
doc = {"openapi": "3.1.0", "info": {"title": "strikelab lab server", "version": "1", "license": {"name": "GPL-3.0-or-later", "identifier": "GPL-3.0-or-later"},
    "description": "JSON API of strikelab serve. Every error is {\"error\": {\"code\", \"message\", \"field\"}}; a method a path does not have is answered 405 (code method_not_allowed, field method) with Allow naming the path's methods (GET with HEAD); a query parameter the operation does not list is 400 (code invalid) naming it, like an unknown field of a JSON body; any route may answer 503 (code busy, with Retry-After) while the server shuts down, when no database connection is free within 1 s, or when the memory for request bodies is taken; a 503 never stores anything. Requests are refused with 400 for two Content-Length headers, Transfer-Encoding with Content-Length or other than chunked, no Host or a Host this server does not answer for, a NUL in the path; writes with a foreign Origin get 403; JSON bodies need Content-Type application/json and valid UTF-8 strings without \\u0000. Limits: JSON bodies 1 MiB, uploaded files 64 MiB (413 before the body is read when Content-Length says so). Page sizes: limit 1..1000 (default 100). Auth: session cookie sl_session (with X-CSRF-Token on unsafe methods) or Authorization: Bearer <API token>; in open mode (no users, loopback) no auth. Roles: viewer reads, member also writes, admin also manages users."},
    "servers": [{"url": "http://127.0.0.1:8080"}],
    "security": [{"bearer": []}, {"session": []}],
    "components": {"securitySchemes": {"bearer": {"type": "http", "scheme": "bearer"}, "session": {"type": "apiKey", "in": "cookie", "name": "sl_session"}}, "schemas": S, "responses": R},
    "paths": P}
print(json.dumps(doc, indent=1))
