/* cmd_info.c: `strikelab info FILE`: what a lab file holds, as JSON on
 * stdout: frames, first frame, rates, points and their labels, analog
 * channels, force plates (count, type, geometry, peak vertical force) and,
 * for C3D, the processor, storage and declared versus present frames, and
 * the reader's warnings (frames missing, plates without data).
 * Any format sl_read_any reads (C3D, TRC, MOT/STO, CSV). On an unreadable
 * file: {"error":{"code","message","field"}} on stdout, exit status 1. */
#include <cjson/cJSON.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli_file.h"
#include "commands.h"
#include "events_json.h"
#include "strikelab/c3d.h"
#include "strikelab/readers.h"

static int print_json(cJSON *root) {
    char *s = cJSON_Print(root);
    if (!s)
        return -1;
    fputs(s, stdout);
    fputc('\n', stdout);
    cJSON_free(s);
    return 0;
}

static int print_error_json(const sl_error *e) {
    cJSON *root = cJSON_CreateObject();
    cJSON *o = cJSON_AddObjectToObject(root, "error");
    cJSON_AddStringToObject(o, "code", sl_status_name(e->code));
    cJSON_AddStringToObject(o, "message", e->message);
    cJSON_AddStringToObject(o, "field", e->field);
    print_json(root);
    cJSON_Delete(root);
    return 1;
}

static cJSON *vec3(const double v[3]) {
    return cJSON_CreateDoubleArray(v, 3);
}

static cJSON *labels_json(char (*labels)[SL_LABEL_LEN], int n) {
    cJSON *a = cJSON_CreateArray();
    for (int i = 0; i < n; i++)
        cJSON_AddItemToArray(a, cJSON_CreateString(labels[i]));
    return a;
}

static void add_number_or_null(cJSON *o, const char *k, double v) {
    if (isfinite(v))
        cJSON_AddNumberToObject(o, k, v);
    else
        cJSON_AddNullToObject(o, k);
}

static const char *proc_name(int p) {
    return p == 84 ? "Intel" : p == 85 ? "DEC" : p == 86 ? "MIPS" : "unknown";
}

int sl_cmd_info(int argc, char **argv) {
    if (argc != 1 || !strcmp(argv[0], "-h") || !strcmp(argv[0], "--help")) {
        fprintf(argc == 1 ? stdout : stderr,
                "usage: strikelab info FILE\n"
                "  prints what FILE (.c3d, .trc, .mot/.sto, .csv) holds as JSON\n");
        return argc == 1 ? 0 : 2;
    }
    const char *path = argv[0];
    sl_error e;
    sl_error_clear(&e);
    size_t n = 0;
    uint8_t *d = NULL;
    if (sl_cli_read_file(path, &d, &n, &e))
        return print_error_json(&e);
    sl_trial t;
    sl_trial_init(&t);
    sl_c3d_info ci;
    int is_c3d = sl_c3d_sniff(d, n);
    /* C3D by content goes to the C3D reader directly, for its file facts;
     * everything else (including a broken .c3d) through sl_read_any */
    int rc = is_c3d ? sl_c3d_read_info(&t, &ci, d, n, path, &e) : sl_read_any(&t, d, n, path, &e);
    free(d);
    if (rc)
        return print_error_json(&e);

    cJSON *root = cJSON_CreateObject();
    cJSON_AddStringToObject(root, "file", path);
    cJSON_AddNumberToObject(root, "bytes", (double)n);
    cJSON_AddStringToObject(root, "format", t.format);
    cJSON_AddNumberToObject(root, "frames", (double)t.nframes);
    cJSON_AddNumberToObject(root, "first_frame", t.first_frame);
    cJSON_AddNumberToObject(root, "point_rate", t.point_rate);
    if (t.point_rate > 0)
        cJSON_AddNumberToObject(root, "duration_s", (double)t.nframes / t.point_rate);
    cJSON_AddNumberToObject(root, "points", t.npoints);
    cJSON_AddItemToObject(root, "labels", labels_json(t.labels, t.npoints));
    const char *axes[3] = {"X", "Y", "Z"};
    cJSON_AddStringToObject(root, "vertical_axis",
                            t.vertical_axis >= 0 && t.vertical_axis <= 2 ? axes[t.vertical_axis]
                                                                         : "?");
    cJSON_AddNumberToObject(root, "analog_rate", t.analog_rate);
    cJSON_AddNumberToObject(root, "analog_channels", t.nanalog);
    cJSON_AddNumberToObject(root, "analog_samples", (double)t.nanalog_samples);
    cJSON_AddItemToObject(root, "analog_labels", labels_json(t.analog_labels, t.nanalog));

    /* the file's own events (C3D EVENT), on the trial's time (s from its first sample) */
    cJSON_AddItemToObject(root, "events", sl_events_json(t.events, t.nevents));

    cJSON *fp = cJSON_AddObjectToObject(root, "force_plates");
    cJSON_AddNumberToObject(fp, "count", t.nplates);
    cJSON_AddNumberToObject(fp, "rate", t.force_rate);
    cJSON_AddNumberToObject(fp, "samples", (double)t.nforce);
    cJSON *plates = cJSON_AddArrayToObject(fp, "plates");
    for (int p = 0; p < t.nplates; p++) {
        const sl_trial_plate *pl = &t.plates[p];
        cJSON *o = cJSON_CreateObject();
        cJSON_AddNumberToObject(o, "type", pl->type);
        cJSON *c = cJSON_AddArrayToObject(o, "corners_m");
        for (int k = 0; k < 4; k++)
            cJSON_AddItemToArray(c, vec3(pl->corners[k]));
        cJSON_AddItemToObject(o, "origin_m", vec3(pl->origin));
        double peak = 0;
        size_t at = 0;
        int v = t.vertical_axis >= 0 && t.vertical_axis <= 2 ? t.vertical_axis : 2;
        for (size_t k = 0; pl->force && k < t.nforce; k++)
            if (pl->force[3 * k + v] > peak) {
                peak = pl->force[3 * k + v];
                at = k;
            }
        cJSON_AddNumberToObject(o, "peak_vertical_force_n", peak);
        if (t.force_rate > 0)
            cJSON_AddNumberToObject(o, "peak_time_s", (double)at / t.force_rate);
        if (is_c3d && p < 16)
            cJSON_AddBoolToObject(o, "polarity_inverted", ci.plate_flipped[p]);
        cJSON_AddItemToArray(plates, o);
    }
    if (t.subject[0])
        cJSON_AddStringToObject(root, "subject", t.subject);
    if (t.condition[0])
        cJSON_AddStringToObject(root, "condition", t.condition);
    add_number_or_null(root, "belt_speed", t.belt_speed);
    /* what the reader read differently from what the file declares */
    cJSON_AddStringToObject(root, "warnings", t.warnings);
    if (is_c3d) {
        cJSON *c = cJSON_AddObjectToObject(root, "c3d");
        cJSON_AddStringToObject(c, "processor", proc_name(ci.processor));
        cJSON_AddStringToObject(c, "storage", ci.float_storage ? "float" : "int16");
        cJSON_AddNumberToObject(c, "point_scale", ci.point_scale);
        cJSON_AddNumberToObject(c, "frame_rate", ci.frame_rate);
        cJSON_AddNumberToObject(c, "analog_ratio", ci.analog_ratio);
        cJSON_AddNumberToObject(c, "frames_declared", (double)ci.frames_declared);
        cJSON_AddNumberToObject(c, "frames_present", (double)ci.frames_present);
        cJSON_AddNumberToObject(c, "data_offset", (double)ci.data_offset);
        cJSON_AddNumberToObject(c, "frame_bytes", (double)ci.frame_bytes);
        cJSON_AddNumberToObject(c, "parameter_groups", ci.ngroups);
        cJSON_AddNumberToObject(c, "parameters", ci.nparams);
    }
    int out = print_json(root);
    cJSON_Delete(root);
    sl_trial_free(&t);
    return out ? 1 : 0;
}
