/* cmd_analyze.c: `strikelab analyze FILE... [--static STATIC] [--subject subject.json]
 * [--map map.json] [--belt-speed V] [--si X | --pattern P] [--velocity M] [--csv]`
 * (the options: one table, `options`, that the parser and the usage read):
 * read the files as one trial, run the pipeline, print one JSON document:
 * the API's document of the analysis (body mass and its source, processing
 * record, quality report, strikes with their state), written by the same
 * codec (analysis_doc.c, docs/server.md "One analysis document"); --csv:
 * its strikes as the server's CSV export. */
#include <cjson/cJSON.h>
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis_doc.h"
#include "cli_file.h"
#include "commands.h"
#include "map_json.h"
#include "strikelab/constants.h"
#include "strikelab/pipeline.h"
#include "strikelab/readers.h"
#include "strikelab/runner.h"

/* A validation run (--hide-upper-body, scripts/validate_upper_body.py): per
 * strike, each estimated variant's posture-prior spread alone, before the
 * model error widens it into the stated range. The server stores no prior
 * range, so the strikes stay the API's document and this stands apart. */
static cJSON *prior_ranges_json(const sl_analysis *a) {
    static const char *const q[3] = {"Tc", "m_eff", "mu_c"};
    cJSON *arr = cJSON_CreateArray();
    for (int i = 0; i < a->nstrikes; i++) {
        const sl_strike *s = &a->strikes[i];
        cJSON *o = cJSON_CreateObject();
        for (int v = 0; v < SL_NVARIANT; v++) {
            if (!s->upper_body_estimated[v])
                continue;
            cJSON *rv = cJSON_AddObjectToObject(o, sl_pipeline_variant_name(v));
            for (int k = 0; k < 3; k++) {
                cJSON *pair = cJSON_AddArrayToObject(rv, q[k]);
                cJSON_AddItemToArray(pair, sl_http_number(s->ind_range_prior[v][k][0]));
                cJSON_AddItemToArray(pair, sl_http_number(s->ind_range_prior[v][k][1]));
            }
        }
        cJSON_AddItemToArray(arr, o);
    }
    return arr;
}

/* The document of one analysis (analysis_doc.h): the body mass used and its
 * source, the processing record, the quality report and the strikes, each
 * written by the codec the API writes with, from the same records. */
static cJSON *analysis_json(const sl_analysis *a, const sl_doc_context *c) {
    cJSON *root = cJSON_CreateObject();
    cJSON_AddItemToObject(root, "body_mass", sl_doc_body_mass(a->body_mass, a->body_mass_source));
    cJSON *proc = cJSON_AddObjectToObject(root, "processing");
    cJSON_AddStringToObject(proc, "core_version", a->core_version);
    cJSON_AddStringToObject(proc, "pipeline_version", sl_core_version());
    cJSON_AddItemToObject(proc, "params", sl_doc_params(a, c));
    cJSON_AddItemToObject(root, "quality", sl_doc_quality(a, c->static_id != 0));
    cJSON *ss = cJSON_AddArrayToObject(root, "strikes");
    for (int i = 0; i < a->nstrikes; i++) {
        sl_db_strike d;
        sl_doc_strike_from(&d, &a->strikes[i]);
        cJSON *j = sl_doc_strike_json(&d, 1);
        if (!j) {
            cJSON_Delete(root);
            return NULL;
        }
        cJSON_AddItemToArray(ss, j);
    }
    if (a->options.hide_upper_body) {
        cJSON *val = cJSON_AddObjectToObject(root, "validation");
        cJSON_AddItemToObject(val, "prior_ranges", prior_ranges_json(a));
    }
    return root;
}

/* subject JSON: {"mass": kg, "height": m, "body_mass": kg,
 * "anthropometrics": {"thigh_l": {"length", "com": [x, y], "mass", "inertia"}}} */
static int parse_subject(sl_model *m, sl_pipeline_options *o, const char *text, size_t len,
                         const char *name, sl_error *err) {
    cJSON *j = cJSON_ParseWithLength(text, len);
    if (!j || !cJSON_IsObject(j)) {
        cJSON_Delete(j);
        return sl_error_set(err, SL_EFORMAT, name, "%s: not a JSON object", name);
    }
    int rc = SL_OK;
    const cJSON *ms = cJSON_GetObjectItemCaseSensitive(j, "mass");
    const cJSON *hs = cJSON_GetObjectItemCaseSensitive(j, "height");
    if (cJSON_IsNumber(ms) || cJSON_IsNumber(hs)) {
        double mass = cJSON_IsNumber(ms) ? ms->valuedouble : SL_TABLE4_MASS_KG;
        double h = cJSON_IsNumber(hs) ? hs->valuedouble : SL_TABLE4_HEIGHT_M;
        rc = sl_model_scale(m, mass, h, err);
        o->model_origin = SL_MO_SCALED;
        o->body_mass_given = cJSON_IsNumber(ms);
    }
    const cJSON *sx = cJSON_GetObjectItemCaseSensitive(j, "sex");
    if (cJSON_IsString(sx))
        o->sex =
            (sx->valuestring[0] == 'f' || sx->valuestring[0] == 'F') ? SL_SEX_FEMALE : SL_SEX_MALE;
    const cJSON *an = cJSON_GetObjectItemCaseSensitive(j, "anthropometrics");
    if (!rc && an) {
        if (!cJSON_IsObject(an))
            rc = sl_error_set(err, SL_EINVAL, "anthropometrics",
                              "%s: anthropometrics must be an object keyed by segment", name);
        o->model_origin = SL_MO_ENTERED;
        for (const cJSON *it = an ? an->child : NULL; !rc && it; it = it->next) {
            int s = it->string ? sl_model_segment_index(m, it->string) : -1;
            if (s < 0) {
                rc = sl_error_set(err, SL_EINVAL, "anthropometrics", "%s: unknown segment %s", name,
                                  it->string ? it->string : "?");
                break;
            }
            const cJSON *f;
            if ((f = cJSON_GetObjectItemCaseSensitive(it, "length")) && cJSON_IsNumber(f))
                m->seg[s].length = f->valuedouble;
            if ((f = cJSON_GetObjectItemCaseSensitive(it, "mass")) && cJSON_IsNumber(f))
                m->seg[s].mass = f->valuedouble;
            if ((f = cJSON_GetObjectItemCaseSensitive(it, "inertia")) && cJSON_IsNumber(f))
                m->seg[s].inertia = f->valuedouble;
            if ((f = cJSON_GetObjectItemCaseSensitive(it, "com")) && cJSON_IsArray(f) &&
                cJSON_GetArraySize(f) == 2) {
                m->seg[s].com[0] = cJSON_GetArrayItem(f, 0)->valuedouble;
                m->seg[s].com[1] = cJSON_GetArrayItem(f, 1)->valuedouble;
            }
        }
    }
    const cJSON *bm = cJSON_GetObjectItemCaseSensitive(j, "body_mass");
    if (!rc && cJSON_IsNumber(bm)) {
        m->body_mass = bm->valuedouble;
        o->body_mass_given = 1;
    }
    cJSON_Delete(j);
    if (!rc)
        rc = sl_model_validate(m, err);
    return rc;
}

/* ---- the options: one table (name, value, the field set, parser, help) ---- */

/* What the options set: the files, the output, the pipeline's options and
 * the reading budget. */
typedef struct analyze_args {
    const char *files[SL_MAX_INPUTS];
    int nfiles, compact, csv, help;
    const char *subject, *map, *static_file;
    sl_pipeline_options o;
    sl_read_limits lim;
} analyze_args;

typedef struct analyze_opt analyze_opt;
/* Set the option's field from its value v (NULL for a flag): 0, or 2 with
 * the error printed (a usage error). */
typedef int (*analyze_parse)(const analyze_opt *op, const char *v, analyze_args *a);

struct analyze_opt {
    const char *name;  /* --cutoff */
    const char *arg;   /* the value's name in the usage; NULL: a flag or a choice */
    const char *field; /* the field it sets: params.X is the document's name */
    analyze_parse parse;
    size_t off;               /* the field in analyze_args */
    const char *const *names; /* a choice: its names, by value */
    int nnames;
    const char *alias; /* a choice: one more name, for value alias_value */
    int alias_value;
    const char *help; /* words (the usage wraps them) */
};

#define AT(op, a, type) ((type *)(void *)((char *)(a) + (op)->off))

static int set_flag(const analyze_opt *op, const char *v, analyze_args *a) {
    (void)v;
    *AT(op, a, int) = 1;
    return 0;
}

static int set_no_limits(const analyze_opt *op, const char *v, analyze_args *a) {
    (void)op, (void)v;
    a->lim.max_frames = a->lim.max_point_values = a->lim.max_analog_samples = 0;
    a->lim.max_analog_values = a->lim.max_bytes = 0;
    return 0;
}

static int set_text(const analyze_opt *op, const char *v, analyze_args *a) {
    *AT(op, a, const char *) = v;
    return 0;
}

/* a whole number, 0: none; --max-mb in MiB */
static int set_count(const analyze_opt *op, const char *v, analyze_args *a) {
    char *end;
    errno = 0;
    unsigned long long k = strtoull(v, &end, 10);
    if (end == v || *end || errno || v[0] == '-' || k > SIZE_MAX / (1u << 20)) {
        fprintf(stderr, "strikelab analyze: %s needs a whole number (0: none): '%s'\n", op->name,
                v);
        return 2;
    }
    *AT(op, a, size_t) =
        op->off == offsetof(analyze_args, lim.max_bytes) ? (size_t)k << 20 : (size_t)k;
    return 0;
}

static int set_number(const analyze_opt *op, const char *v, analyze_args *a) {
    char *end;
    errno = 0;
    double d = strtod(v, &end);
    if (end == v || *end || errno || !isfinite(d)) {
        fprintf(stderr, "strikelab analyze: %s needs a number, not '%s'\n", op->name, v);
        return 2;
    }
    *AT(op, a, double) = d;
    return 0;
}

/* "a, b or c" */
static void print_choices(FILE *f, const analyze_opt *op, const char *sep, const char *last) {
    for (int k = 0; k < op->nnames; k++)
        fprintf(f, "%s%s", k == 0 ? "" : k + 1 == op->nnames ? last : sep, op->names[k]);
}

static int choice_of(const analyze_opt *op, const char *v) {
    for (int k = 0; k < op->nnames; k++)
        if (!strcmp(v, op->names[k]))
            return k;
    return op->alias && !strcmp(v, op->alias) ? op->alias_value : -1;
}

static int bad_choice(const analyze_opt *op) {
    fprintf(stderr, "strikelab analyze: %s is ", op->name);
    print_choices(stderr, op, ", ", " or ");
    fprintf(stderr, "\n");
    return 2;
}

/* a choice stored as its value (the enum) */
static int set_choice(const analyze_opt *op, const char *v, analyze_args *a) {
    int k = choice_of(op, v);
    if (k < 0)
        return bad_choice(op);
    *AT(op, a, int) = k;
    return 0;
}

/* a choice stored as its name (the stated pattern) */
static int set_choice_name(const analyze_opt *op, const char *v, analyze_args *a) {
    if (choice_of(op, v) < 0)
        return bad_choice(op);
    snprintf(a->o.stated_pattern, sizeof a->o.stated_pattern, "%s", v);
    return 0;
}

static const char *const patterns[] = {"RFS", "MFS", "FFS"};

#define ARGS(m) offsetof(analyze_args, m)
#define OPT(m) offsetof(analyze_args, o.m)
#define LIM(m) offsetof(analyze_args, lim.m)
#define CHOICE(list) list, (int)(sizeof list / sizeof list[0])

static const analyze_opt options[] = {
    {"--help", NULL, "", set_flag, ARGS(help), NULL, 0, NULL, 0, "this text (also -h)"},
    {"--static", "STATIC", "params.static_trial", set_text, ARGS(static_file), NULL, 0, NULL, 0,
     "the subject's static calibration trial (anatomical landmarks rebuilt from "
     "the segment clusters, and the segment lengths; docs/pipeline.md \"Joint centres\")"},
    {"--subject", "subject.json", "body_mass, quality.model", set_text, ARGS(subject), NULL, 0,
     NULL, 0,
     "the subject: {\"mass\": kg, \"height\": m, \"body_mass\": kg, \"sex\", "
     "\"anthropometrics\": {segment: {\"length\", \"com\", \"mass\", \"inertia\"}}}"},
    {"--map", "map.json", "params.marker_map_used", set_text, ARGS(map), NULL, 0, NULL, 0,
     "the marker map (which markers make each point; docs/server.md)"},
    {"--belt-speed", "V", "params.belt_speed", set_number, OPT(belt_speed), NULL, 0, NULL, 0,
     "the treadmill's belt speed, m/s (0: overground)"},
    {"--si", "X", "params.stated_si", set_number, OPT(stated_si), NULL, 0, NULL, 0,
     "a stated strike index for every strike (0 heel .. 1 toe; not a measurement)"},
    {"--pattern", NULL, "params.stated_pattern", set_choice_name, 0, CHOICE(patterns), NULL, 0,
     "a stated foot strike pattern (its SI; not a measurement)"},
    {"--velocity", NULL, "params.velocity_method", set_choice, OPT(velocity_method),
     CHOICE(sl_doc_velocity_method), NULL, 0, "how the pre-impact velocities are taken"},
    {"--cutoff", "HZ", "params.kin_cutoff_hz", set_number, OPT(kin_cutoff_hz), NULL, 0, NULL, 0,
     "the kinematics' low-pass cutoff, Hz"},
    {"--force-cutoff", "HZ", "params.force_cutoff_hz", set_number, OPT(force_cutoff_hz), NULL, 0,
     NULL, 0,
     "the forces' low-pass cutoff, Hz (-1: 50 Hz where the plates' rate allows, else none; 0: "
     "none)"},
    {"--threshold", "N", "params.force_threshold_n", set_number, OPT(force_threshold_n), NULL, 0,
     NULL, 0, "the vertical force that starts a contact, N"},
    {"--ssa", NULL, "params.use_ssa", set_flag, OPT(use_ssa), NULL, 0, NULL, 0,
     "singular spectrum analysis of the marker trajectories before the filter"},
    {"--walking", NULL, "params.analyse_walking", set_flag, OPT(analyse_walking), NULL, 0, NULL, 0,
     "analyse a trial classified as walking as if it were running "
     "(by default its strikes are flagged 'walking', without running indicators)"},
    {"--kinematic-si", NULL, "params.kinematic_si", set_choice, OPT(kinematic_si),
     CHOICE(sl_doc_kinematic_si), NULL, 0,
     "SI from the foot strike angle for strikes without a plate and plate strikes "
     "whose centre of pressure is too uncertain (si_sd above 0.085): never, auto "
     "(default: when no --si / --pattern is given) or prefer (also over a stated SI "
     "or pattern). The angle gives an SI only with a reference: calibrated on the "
     "trial's reliable plate strikes (si_source fsa_trial) or referenced to the "
     "standing feet of --static (fsa_static); never keeps the uncertain COP SIs, "
     "flagged. si_source: cop, fsa_trial, fsa_static, stated (--si / --pattern, not "
     "a measurement) or none."},
    {"--hide-upper-body", NULL, "params.hide_upper_body", set_flag, OPT(hide_upper_body), NULL, 0,
     NULL, 0,
     "leave out the shoulder, head, elbow and hand points, as if the markers "
     "stopped at the pelvis (hat and 4seg then get the estimated upper body; "
     "scripts/validate_upper_body.py compares the two runs)"},
    {"--model", NULL, "params.runner_model", set_choice, OPT(runner_model),
     CHOICE(sl_doc_runner_model), "given", SL_RM_GIVEN,
     "auto (default) uses the runner's own segment lengths with de Leva (1996) "
     "masses when the kinematics measure them and the table does not fit; table4 "
     "keeps the --subject file's table (else the paper's Table 4); measured the "
     "runner's own whenever measured"},
    {"--si-method", NULL, "params.si_method", set_choice, OPT(si_method), CHOICE(sl_doc_si_method),
     NULL, 0, "how the centre of pressure gives the SI at onset"},
    {"--compact", NULL, "", set_flag, ARGS(compact), NULL, 0, NULL, 0,
     "the JSON on one line (default: indented)"},
    {"--csv", NULL, "", set_flag, ARGS(csv), NULL, 0, NULL, 0,
     "the strikes as CSV instead of the JSON document: the columns of GET "
     "/export/strikes.csv (docs/server.md \"The strikes' CSV\"; id .. condition empty)"},
    {"--max-frames", "N", "limits.max_frames", set_count, LIM(max_frames), NULL, 0, NULL, 0,
     "the frames of a trial the files are read within (0: no limit; the server's defaults too)"},
    {"--max-point-values", "N", "limits.max_point_values", set_count, LIM(max_point_values), NULL,
     0, NULL, 0, "point values of a trial, frames x points (0: no limit)"},
    {"--max-analog-samples", "N", "limits.max_analog_samples", set_count, LIM(max_analog_samples),
     NULL, 0, NULL, 0, "analog samples per channel (0: no limit)"},
    {"--max-analog-values", "N", "limits.max_analog_values", set_count, LIM(max_analog_values),
     NULL, 0, NULL, 0, "analog values, samples x channels (0: no limit)"},
    {"--max-mb", "N", "limits.max_bytes", set_count, LIM(max_bytes), NULL, 0, NULL, 0,
     "the size of a file, MiB (0: no limit)"},
    {"--no-limits", NULL, "limits", set_no_limits, 0, NULL, 0, NULL, 0,
     "read any size the memory allows (docs/formats.md \"Limits\")"},
};
#define NOPTIONS (sizeof options / sizeof options[0])

/* an option's name and value as the usage shows them ("--velocity a|b|c") */
static int print_left(FILE *f, const analyze_opt *op) {
    int n = fprintf(f, "  %s", op->name);
    if (op->arg) {
        n += fprintf(f, " %s", op->arg);
    } else if (op->names) {
        n += fprintf(f, " ");
        for (int k = 0; k < op->nnames; k++)
            n += fprintf(f, "%s%s", k ? "|" : "", op->names[k]);
    }
    return n;
}

/* its default, as the value is written ("" none: a flag, a text, unknown) */
static void default_text(char *out, size_t cap, const analyze_opt *op, const analyze_args *d) {
    out[0] = '\0';
    if (op->parse == set_number && isfinite(*AT(op, d, const double)))
        snprintf(out, cap, "%g", *AT(op, d, const double));
    else if (op->parse == set_count)
        snprintf(out, cap, "%zu",
                 *AT(op, d, const size_t) >>
                     (op->off == offsetof(analyze_args, lim.max_bytes) ? 20 : 0));
    else if (op->parse == set_choice && *AT(op, d, const int) >= 0 &&
             *AT(op, d, const int) < op->nnames)
        snprintf(out, cap, "%s", op->names[*AT(op, d, const int)]);
}

/* The usage, made from the table: each option, its value, its help, its
 * default and the field it sets (params.X: the document's processing.params),
 * the help wrapped at 80 columns. */
static void usage(void) {
    enum { COL = 28, WIDTH = 80 };
    analyze_args d;
    memset(&d, 0, sizeof d);
    sl_pipeline_options_default(&d.o);
    sl_read_limits_default(&d.lim);
    fprintf(stderr, "usage: strikelab analyze FILE... [OPTION...]\n"
                    "  Read the files as one trial (a kinematics file and a force file given\n"
                    "  together are one trial), run the pipeline and print the analysis as JSON\n"
                    "  (docs/server.md \"One analysis document\"), or its strikes as CSV (--csv).\n"
                    "options:\n");
    for (size_t i = 0; i < NOPTIONS; i++) {
        const analyze_opt *op = &options[i];
        char def[64], text[1024];
        default_text(def, sizeof def, op, &d);
        snprintf(text, sizeof text, "%s%s%s%s%s%s", op->help, def[0] ? " (default " : "", def,
                 def[0] ? ")" : "", op->field[0] ? " -> " : "", op->field);
        int col = print_left(stderr, op);
        if (col >= COL - 1) {
            fprintf(stderr, "\n");
            col = 0;
        }
        /* words, wrapped */
        for (const char *w = text; *w;) {
            while (*w == ' ')
                w++;
            int len = (int)strcspn(w, " ");
            if (!len)
                break;
            if (col > COL && col + 1 + len > WIDTH) {
                fprintf(stderr, "\n");
                col = 0;
            }
            if (col < COL)
                col += fprintf(stderr, "%*s", COL - col, "");
            else
                col += fprintf(stderr, " ");
            col += fprintf(stderr, "%.*s", len, w);
            w += len;
        }
        fputc('\n', stderr);
    }
}

/* The command-line option that sets a pipeline option (its field in an
 * error, params.X in the table), NULL if none does. */
static const char *option_of(const char *field) {
    for (size_t i = 0; field && field[0] && i < NOPTIONS; i++)
        if (!strncmp(options[i].field, "params.", 7) && !strcmp(options[i].field + 7, field))
            return options[i].name;
    return NULL;
}

static const analyze_opt *option_named(const char *name) {
    if (!strcmp(name, "-h"))
        name = "--help";
    for (size_t i = 0; i < NOPTIONS; i++)
        if (!strcmp(name, options[i].name))
            return &options[i];
    return NULL;
}

/* argv into a: 0, 2 a usage error (printed), 1 help asked for */
static int parse_args(int argc, char **argv, analyze_args *a) {
    for (int i = 0; i < argc; i++) {
        const char *arg = argv[i];
        if (arg[0] != '-' || !arg[1]) {
            if (a->nfiles >= SL_MAX_INPUTS) {
                fprintf(stderr, "strikelab analyze: at most %d files make one trial\n",
                        SL_MAX_INPUTS);
                return 2;
            }
            a->files[a->nfiles++] = arg;
            continue;
        }
        const analyze_opt *op = option_named(arg);
        if (!op) {
            fprintf(stderr, "strikelab analyze: unknown option %s\n", arg);
            usage();
            return 2;
        }
        int takes = op->arg || op->names;
        if (takes && i + 1 >= argc) {
            fprintf(stderr, "strikelab analyze: %s needs a value\n", arg);
            return 2;
        }
        int rc = op->parse(op, takes ? argv[++i] : NULL, a);
        if (rc)
            return rc;
        if (a->help)
            return 1;
    }
    return 0;
}

static int fail(const sl_error *e) {
    cJSON *o = cJSON_CreateObject(), *er = cJSON_AddObjectToObject(o, "error");
    cJSON_AddStringToObject(er, "code", sl_status_name(e->code));
    const char *opt = option_of(e->field);
    char msg[SL_ERROR_MESSAGE_LEN + 32];
    snprintf(msg, sizeof msg, "%s%s%s", opt ? opt : "", opt ? ": " : "", e->message);
    cJSON_AddStringToObject(er, "message", msg);
    cJSON_AddStringToObject(er, "field", e->field);
    if (opt)
        cJSON_AddStringToObject(er, "option", opt);
    char *s = cJSON_Print(o);
    if (s)
        fprintf(stderr, "%s\n", s);
    free(s);
    cJSON_Delete(o);
    return 1;
}

int sl_cmd_analyze(int argc, char **argv) {
    analyze_args A;
    memset(&A, 0, sizeof A);
    sl_pipeline_options_default(&A.o);
    sl_read_limits_default(&A.lim);
    A.lim.hint = "to read it anyway, raise that limit (strikelab analyze --max-frames N, "
                 "--max-point-values N, ... ; 0: none) or give --no-limits";
    int prc = parse_args(argc, argv, &A);
    if (prc == 1) {
        usage();
        return 0;
    }
    if (prc)
        return prc;
    if (A.nfiles == 0) {
        usage();
        return 2;
    }
    const char *const *files = A.files;
    const int nfiles = A.nfiles, compact = A.compact;
    const char *subject = A.subject, *mapf = A.map, *staticf = A.static_file;
    sl_pipeline_options o = A.o;
    const sl_read_limits lim = A.lim;
    sl_error e;
    sl_error_clear(&e);
    sl_model m;
    sl_model_default(&m);
    uint8_t *buf;
    size_t n;
    if (subject) {
        if (sl_cli_read_file(subject, &buf, &n, &e))
            return fail(&e);
        int rc = parse_subject(&m, &o, (const char *)buf, n, subject, &e);
        free(buf);
        if (rc)
            return fail(&e);
    }
    if (mapf) {
        if (sl_cli_read_file(mapf, &buf, &n, &e))
            return fail(&e);
        int rc = sl_map_json_parse_text(&o.map, (const char *)buf, n, mapf, &e);
        free(buf);
        if (rc)
            return fail(&e);
        o.have_map = 1;
    }
    sl_analysis an;
    sl_analysis_init(&an);
    sl_trial trial;
    sl_trial_init(&trial);
    for (int k = 0; k < nfiles; k++) {
        if (sl_cli_read_file(files[k], &buf, &n, &e)) {
            sl_trial_free(&trial);
            return fail(&e);
        }
        if (sl_analysis_add_input(&an, files[k], buf, n, &e)) {
            free(buf);
            sl_trial_free(&trial);
            return fail(&e);
        }
        sl_trial t;
        sl_trial_init(&t);
        int rc = sl_read_any_limited(k == 0 ? &trial : &t, buf, n, files[k], &lim, &e);
        free(buf);
        if (!rc && k > 0) {
            /* the file with points is the base of the merge */
            if (t.npoints > 0 && trial.npoints == 0) {
                sl_trial tmp = trial;
                trial = t;
                t = tmp;
            }
            rc = sl_trial_merge(&trial, &t, &e);
        }
        sl_trial_free(&t);
        if (rc) {
            sl_trial_free(&trial);
            return fail(&e);
        }
    }
    sl_trial stat;
    sl_trial_init(&stat);
    char static_sha[65] = "";
    if (staticf) {
        if (sl_cli_read_file(staticf, &buf, &n, &e)) {
            sl_trial_free(&trial);
            return fail(&e);
        }
        sl_sha256_hex(static_sha, buf, n);
        int rs = sl_read_any_limited(&stat, buf, n, staticf, &lim, &e);
        free(buf);
        if (rs) {
            sl_trial_free(&trial);
            return fail(&e);
        }
    }
    int rc = sl_pipeline_analyze_with_static(&an, &trial, staticf ? &stat : NULL, &m, &o, &e);
    sl_trial_free(&trial);
    sl_trial_free(&stat);
    if (rc)
        return fail(&e);
    /* the static trial and the map as the server records them (not stored: no id) */
    sl_doc_context dc = {0};
    if (staticf) {
        dc.static_id = -1;
        dc.nstatic = 1;
        dc.static_name[0] = staticf;
        dc.static_sha256[0] = static_sha;
    }
    if (mapf) {
        dc.map_source = "file";
        dc.map_name = mapf;
    }
    if (A.csv) {
        /* the strikes as the server's CSV export writes them (analysis_doc.c) */
        sl_http_text t = {0};
        sl_doc_csv_header(&t);
        for (int i = 0; i < an.nstrikes; i++) {
            sl_db_strike d;
            sl_doc_strike_from(&d, &an.strikes[i]);
            sl_doc_csv_strike(&t, &d);
        }
        sl_analysis_free(&an);
        if (t.oom) {
            free(t.buf);
            fprintf(stderr, "strikelab analyze: out of memory\n");
            return 1;
        }
        fwrite(t.buf, 1, t.len, stdout);
        free(t.buf);
        return 0;
    }
    cJSON *root = analysis_json(&an, &dc);
    sl_analysis_free(&an);
    char *s = root ? cJSON_PrintUnformatted(root) : NULL;
    cJSON_Delete(root);
    if (s && !compact) {
        /* indented: the strikes' text parsed again, so every level is; a
         * number of 12 significant digits prints back the same (%.15g) */
        cJSON *t = cJSON_Parse(s);
        free(s);
        s = t ? cJSON_Print(t) : NULL;
        cJSON_Delete(t);
    }
    if (!s) {
        fprintf(stderr, "strikelab analyze: out of memory\n");
        return 1;
    }
    fputs(s, stdout);
    fputc('\n', stdout);
    free(s);
    return 0;
}
