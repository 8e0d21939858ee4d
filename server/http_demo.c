/* http_demo.c: the demo data loaded into an empty database on first start:
 * a demo subject with an RFS and an FFS overground trial and a 10 s RFS
 * treadmill trial made by the core's synthetic runner (C3D files with force
 * plates), analysed like uploads. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "http.h"
#include "strikelab/pipeline.h"

static int demo_trial(sl_db *db, int64_t subject, const char *pattern, const char *name,
                      int treadmill, sl_error *err) {
    sl_synth_params p;
    sl_synth_params_default(&p);
    snprintf(p.pattern, sizeof p.pattern, "%s", pattern);
    if (treadmill) { /* 10 s on an instrumented split-belt treadmill */
        p.treadmill = 1;
        p.duration = 10.0;
        p.nplates = 2;
    } else {
        p.nstrikes = 8;
        p.nplates = 8; /* a plate under every strike: force indices and SI for all */
    }
    p.noise_mm = 0.5;
    p.force_noise_n = 2.0;
    uint8_t *bytes = NULL;
    size_t n = 0;
    int ret = sl_synth_generate(&bytes, &n, &p, SL_SYNTH_C3D, NULL, err);
    if (ret != SL_OK)
        return ret;
    sl_db_trial t;
    memset(&t, 0, sizeof t);
    t.subject_id = subject;
    t.condition = treadmill ? "treadmill" : "overground";
    t.belt_speed = treadmill ? p.speed : NAN;
    t.footwear = "demo shoes";
    t.pattern = "";
    t.notes = "synthetic runner (core/pipeline synth): demo data";
    t.tags[0] = "demo";
    t.tags[1] = pattern;
    t.ntags = 2;
    int64_t tid = 0;
    ret = sl_db_trial_create(db, &t, &tid, err);
    if (ret == SL_OK)
        ret = sl_db_file_add(db, tid, name, bytes, n, NULL, NULL, err);
    if (ret == SL_OK)
        ret = sl_http_analyse_trial(db, tid, err);
    free(bytes);
    return ret;
}

int sl_http_demo_load(sl_db *db, sl_error *err) {
    int ret = sl_db_begin(db, err);
    if (ret != SL_OK)
        return ret;
    sl_db_subject s;
    memset(&s, 0, sizeof s);
    s.code = "DEMO-01";
    s.name = "Demo runner (synthetic)";
    s.sex = "";
    s.notes = "made by the synthetic runner; delete freely";
    s.mass = NAN;
    s.height = NAN;
    int64_t sid = 0;
    ret = sl_db_subject_create(db, &s, &sid, err);
    if (ret == SL_OK)
        ret = demo_trial(db, sid, "RFS", "demo_rfs.c3d", 0, err);
    if (ret == SL_OK)
        ret = demo_trial(db, sid, "FFS", "demo_ffs.c3d", 0, err);
    if (ret == SL_OK)
        ret = demo_trial(db, sid, "RFS", "demo_treadmill_10s.c3d", 1, err);
    if (ret == SL_OK)
        ret = sl_db_audit(db, 0, "demo", "subject", sid, NULL, err);
    if (ret == SL_OK)
        ret = sl_db_commit(db, err);
    if (ret != SL_OK)
        sl_db_rollback(db);
    return ret;
}
