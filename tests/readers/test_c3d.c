/* test_c3d.c: the C3D reader on synthetic files written in memory by
 * c3d_synth.h: every processor (Intel, DEC, MIPS) and storage (int, float)
 * round-trips to the same known values; LABELS2; frame counts past 65535
 * (POINT:FRAMES as float, TRIAL fields); a TYPE-2 and a TYPE-4 plate with
 * hand-computed force, moment, COP and free moment; hostile variants
 * (huge counts, pointers past the end, NaN and zero rates, negative
 * counts, truncation at every byte, byte flips) return errors naming the
 * file and byte, and never crash. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "strikelab/c3d.h"
#include "strikelab/readers.h"

#include "c3d_synth.h"

/* decoded values: points are multiples of 0.5 mm (exact in int16 x 0.5 and
 * float32), so they must match to rounding of the mm -> m product */
#define TOL_POINT 1e-12
#define TOL_ANALOG 1e-9

static void check_synth(const synth *s, const sl_trial *t, const sl_c3d_info *in) {
    const double um = s->units_m ? 1.0 : 0.001;
    assert_int_equal(t->nframes, s->nframes);
    assert_int_equal(t->npoints, s->npoints);
    assert_int_equal(t->first_frame, s->first ? s->first : 1);
    assert_true(fabs(t->point_rate - s->rate) < 1e-4);
    assert_int_equal(in->processor, s->proc);
    assert_int_equal(in->float_storage, s->is_float);
    assert_string_equal(t->format, "c3d");
    for (int i = 0; i < s->npoints; i++) {
        char want[16];
        snprintf(want, sizeof want, "M%03d", i + 1);
        assert_string_equal(t->labels[i], want);
    }
    for (size_t f = 0; f < s->nframes; f += (s->nframes > 1000 ? 997 : 1))
        for (int i = 0; i < s->npoints; i++) {
            const double *p = t->xyz + (f * (size_t)s->npoints + (size_t)i) * 3;
            if (synth_invalid(i, f)) {
                assert_true(isnan(p[0]) && isnan(p[1]) && isnan(p[2]));
                continue;
            }
            assert_true(fabs(p[0] - synth_x(i, f) * um) < TOL_POINT);
            assert_true(fabs(p[1] - synth_y(i, f) * um) < TOL_POINT);
            assert_true(fabs(p[2] - synth_z(i, f) * um) < TOL_POINT);
        }
    assert_int_equal(t->nanalog, s->nanalog);
    if (s->nanalog) {
        assert_true(fabs(t->analog_rate - s->rate * s->ratio) < 1e-3);
        assert_int_equal(t->nanalog_samples, s->nframes * (size_t)s->ratio);
        for (size_t k = 0; k < t->nanalog_samples; k++)
            for (int c = 0; c < s->nanalog; c++) {
                double want = synth_analog(s, c, k);
                double got = t->analog[k * (size_t)s->nanalog + (size_t)c];
                assert_true(fabs(got - want) <= TOL_ANALOG * (1 + fabs(want)));
            }
        assert_string_equal(t->analog_labels[0], "A01");
    }
}

static int read_synth(const synth *s, sl_trial *t, sl_c3d_info *in) {
    size_t n;
    uint8_t *d = synth_build(s, &n);
    sl_error e;
    sl_error_clear(&e);
    int rc = sl_c3d_read_info(t, in, d, n, "synth.c3d", &e);
    if (rc)
        print_error("unexpected error: %s\n", e.message);
    free(d);
    return rc;
}

static void roundtrip(int proc, int is_float) {
    synth s = {.proc = proc, .is_float = is_float, .npoints = 7, .nframes = 40, .nanalog = 5, .ratio = 3,
               .rate = 120.0};
    sl_trial t;
    sl_c3d_info in;
    sl_trial_init(&t);
    assert_int_equal(read_synth(&s, &t, &in), SL_OK);
    check_synth(&s, &t, &in);
    assert_int_equal(t.nplates, 0);
    sl_trial_free(&t);
}

static void test_intel_int(void **st) { (void)st; roundtrip(84, 0); }
static void test_intel_float(void **st) { (void)st; roundtrip(84, 1); }
static void test_dec_int(void **st) { (void)st; roundtrip(85, 0); }
static void test_dec_float(void **st) { (void)st; roundtrip(85, 1); }
static void test_mips_int(void **st) { (void)st; roundtrip(86, 0); }
static void test_mips_float(void **st) { (void)st; roundtrip(86, 1); }

/* VAX F-float decoding at the edges: exponents 1, 128, 255, the sign, zero */
static void test_dec_float_edges(void **st) {
    (void)st;
    const double vals[] = {1.0, -1.0, 0.5, 160.0, 65.0533, 1e-30, -3.25e30, 0.0, 1.5e-38, 8e37};
    for (size_t i = 0; i < sizeof vals / sizeof vals[0]; i++) {
        synth s = {.proc = 85, .is_float = 1, .npoints = 1, .nframes = 2, .rate = 100};
        size_t n;
        uint8_t *d = synth_build(&s, &n);
        /* overwrite point 0 frame 0 X with the value */
        size_t off = ((size_t)(d[16] | d[17] << 8) - 1) * 512;
        enc_f32(d + off, 85, vals[i]);
        sl_trial t;
        sl_trial_init(&t);
        assert_int_equal(sl_c3d_read(&t, d, n, "dec.c3d", NULL), SL_OK);
        double want = (double)(float)vals[i] * 0.001;
        assert_true(t.xyz[0] == want || fabs(t.xyz[0] - want) <= 1e-15 * fabs(want));
        sl_trial_free(&t);
        free(d);
    }
    /* exponent 255 (beyond IEEE single range once re-biased is fine in double) */
    uint8_t b[4] = {0xff, 0x7f, 0xff, 0xff}; /* sign 0, e 255, all fraction bits */
    synth s = {.proc = 85, .is_float = 1, .npoints = 1, .nframes = 1, .rate = 100};
    size_t n;
    uint8_t *d = synth_build(&s, &n);
    size_t off = ((size_t)(d[16] | d[17] << 8) - 1) * 512;
    memcpy(d + off, b, 4);
    sl_trial t;
    sl_trial_init(&t);
    assert_int_equal(sl_c3d_read(&t, d, n, "dec.c3d", NULL), SL_OK);
    /* 0.111...1 (24 ones) x 2^(255-128) = (1 - 2^-24) x 2^127, in mm */
    assert_true(fabs(t.xyz[0] / (ldexp(1.0 - ldexp(1.0, -24), 127) * 0.001) - 1) < 1e-12);
    sl_trial_free(&t);
    free(d);
}

static void test_labels2(void **st) {
    (void)st;
    synth s = {.proc = 84, .is_float = 0, .npoints = 300, .nframes = 3, .rate = 100};
    sl_trial t;
    sl_c3d_info in;
    sl_trial_init(&t);
    assert_int_equal(read_synth(&s, &t, &in), SL_OK);
    check_synth(&s, &t, &in);
    assert_string_equal(t.labels[255], "M256");
    assert_string_equal(t.labels[299], "M300");
    sl_trial_free(&t);
}

static void test_frames_past_65535(void **st) {
    (void)st;
    for (int mode = 1; mode <= 2; mode++) {
        synth s = {.proc = mode == 1 ? 84 : 86, .is_float = 0, .npoints = 1, .nframes = 70000, .rate = 1000,
                   .frames_mode = mode, .first = mode == 2 ? 70001 : 1};
        sl_trial t;
        sl_c3d_info in;
        sl_trial_init(&t);
        assert_int_equal(read_synth(&s, &t, &in), SL_OK);
        check_synth(&s, &t, &in);
        assert_int_equal(in.frames_declared, 70000);
        sl_trial_free(&t);
    }
}

static void test_units_m(void **st) {
    (void)st;
    synth s = {.proc = 84, .is_float = 1, .npoints = 2, .nframes = 5, .rate = 100, .units_m = 1};
    sl_trial t;
    sl_c3d_info in;
    sl_trial_init(&t);
    assert_int_equal(read_synth(&s, &t, &in), SL_OK);
    check_synth(&s, &t, &in);
    sl_trial_free(&t);
}

/* the plates of c3d_synth.h; tolerance: float32 channels (~1e-7 relative)
 * times moment arms of 0.1 m: 1e-4 N, 1e-5 N m, 1e-6 m */
static void check_plates(const sl_trial *t) {
    assert_int_equal(t->nplates, 2);
    assert_int_equal(t->plates[0].type, 2);
    assert_int_equal(t->plates[1].type, 4);
    assert_int_equal(t->vertical_axis, 2);
    assert_true(t->force_rate == t->analog_rate);
    assert_int_equal(t->nforce, t->nanalog_samples);
    static const double F[2][3] = {{100, -50, 800}, {-60, 30, 1200}};
    static const double COP[2][3] = {{1.1, 0.45, 0}, {1.9, 0.6, 0}};
    static const double TZ[2] = {5, -3};
    /* moment of the ground's push about the plate origin O, lab frame, N m:
     * plate 1: O = (1, 0.5, -0.04): (Q - O) x G + 5 Z = -(38, 76, 0) + (0, 0, 5)... */
    static const double MO[2][3] = {{-38, -76, 5}, {118.8, 117.6, 0}};
    for (int p = 0; p < 2; p++) {
        const sl_trial_plate *pl = &t->plates[p];
        assert_true(isnan(pl->cop[0]) && isnan(pl->free_moment[0]));
        assert_true(fabs(pl->force[2]) < 1e-9);
        for (size_t k = 1; k < t->nforce; k++) {
            for (int i = 0; i < 3; i++) {
                assert_true(fabs(pl->force[3 * k + i] - F[p][i]) < 1e-4);
                assert_true(fabs(pl->cop[3 * k + i] - COP[p][i]) < 1e-6);
                assert_true(fabs(pl->moment[3 * k + i] - MO[p][i]) < 1e-4);
            }
            assert_true(fabs(pl->free_moment[k] - TZ[p]) < 1e-5);
        }
    }
    assert_true(fabs(t->plates[0].corners[0][0] - 1.25) < 1e-9);
    assert_true(fabs(t->plates[1].origin[2] + 0.04) < 1e-9);
}

static void test_plates(void **st) {
    (void)st;
    const int procs[3] = {84, 85, 86};
    for (int pi = 0; pi < 3; pi++)
        for (int fl = 0; fl <= 1; fl++) {
            synth s = {.proc = procs[pi], .is_float = fl, .npoints = 2, .nframes = 6, .nanalog = 14, .ratio = 2,
                       .rate = 100, .plates = 1};
            sl_trial t;
            sl_c3d_info in;
            sl_trial_init(&t);
            assert_int_equal(read_synth(&s, &t, &in), SL_OK);
            check_synth(&s, &t, &in);
            check_plates(&t);
            assert_int_equal(in.plate_flipped[0], 1); /* plate 1 carries the action */
            assert_int_equal(in.plate_flipped[1], 0);
            sl_trial_free(&t);
        }
}

/* ---- hostile input ---- */

static int expect_error(const uint8_t *d, size_t n, const char *what) {
    sl_trial t;
    sl_error e;
    sl_trial_init(&t);
    sl_error_clear(&e);
    int rc = sl_c3d_read(&t, d, n, "bad.c3d", &e);
    if (rc == SL_OK) {
        print_error("%s: accepted\n", what);
        sl_trial_free(&t);
        return 0;
    }
    if (!strstr(e.message, "bad.c3d") || !strstr(e.message, "byte ")) {
        print_error("%s: message does not name the file and byte: %s\n", what, e.message);
        return 0;
    }
    assert_int_equal(t.nframes, 0);
    assert_null(t.xyz);
    return 1;
}

/* find a parameter's data in a synthetic Intel file: GROUP id, NAME */
static uint8_t *find_param(uint8_t *d, size_t n, int gid, const char *name) {
    size_t pos = 512 + 4;
    while (pos + 4 < n) {
        int nl = (int8_t)d[pos];
        if (nl == 0)
            return NULL;
        int id = (int8_t)d[pos + 1];
        size_t q = pos + 2 + (size_t)abs(nl);
        int next = (int16_t)(d[q] | d[q + 1] << 8);
        if (id == gid && (size_t)abs(nl) == strlen(name) && !memcmp(d + pos + 2, name, strlen(name)))
            return d + q + 4 + d[q + 3]; /* data */
        if (next == 0)
            return NULL;
        pos = q + (size_t)next;
    }
    return NULL;
}

static void test_hostile(void **st) {
    (void)st;
    synth s = {.proc = 84, .is_float = 1, .npoints = 3, .nframes = 10, .nanalog = 14, .ratio = 2, .rate = 100,
               .plates = 1};
    size_t n;
    uint8_t *base = synth_build(&s, &n);
    uint8_t *d = malloc(n);
    int ok = 1;
#define MUTATE(what, stmt)                 \
    do {                                   \
        memcpy(d, base, n);                \
        stmt;                              \
        ok &= expect_error(d, n, what);    \
    } while (0)
    MUTATE("not C3D", d[1] = 0x51);
    MUTATE("parameter block past end", d[0] = 250);
    MUTATE("parameter block 0", d[0] = 0);
    MUTATE("processor 83", d[512 + 3] = 83);
    MUTATE("data start past end", enc_i16(d + 16, 84, 30000));
    MUTATE("data start 0 and no DATA_START", enc_i16(d + 16, 84, 0));
    MUTATE("NaN rate", (enc_f32(d + 20, 84, NAN), enc_f32(find_param(d, n, 1, "RATE"), 84, NAN)));
    MUTATE("zero rate", (enc_f32(d + 20, 84, 0), enc_f32(find_param(d, n, 1, "RATE"), 84, 0)));
    MUTATE("negative rate", (enc_f32(d + 20, 84, -5), enc_f32(find_param(d, n, 1, "RATE"), 84, -100)));
    MUTATE("NaN scale", enc_f32(find_param(d, n, 1, "SCALE"), 84, NAN));
    MUTATE("negative FORCE_PLATFORM:USED", enc_i16(find_param(d, n, 3, "USED"), 84, -3));
    MUTATE("huge FORCE_PLATFORM:USED", enc_i16(find_param(d, n, 3, "USED"), 84, 32000));
    MUTATE("plate channel 0", enc_i16(find_param(d, n, 3, "CHANNEL"), 84, 0));
    MUTATE("plate channel past the analog channels", enc_i16(find_param(d, n, 3, "CHANNEL") + 4, 84, 999));
    MUTATE("plate type 7", enc_i16(find_param(d, n, 3, "TYPE"), 84, 7));
    MUTATE("no frames", (enc_i16(d + 6, 84, 10), enc_i16(d + 8, 84, 3), enc_i16(find_param(d, n, 1, "FRAMES"), 84, 0)));
    MUTATE("huge point count, data too short", enc_i16(d + 2, 84, 65535));
    MUTATE("analog words not a multiple of the ratio", (enc_i16(d + 4, 84, 27), enc_i16(find_param(d, n, 2, "USED"), 84, -1)));
    /* a parameter's data length running past the end: POINT:LABELS claims 255 x 255 */
    MUTATE("parameter past the end", {
        uint8_t *lab = find_param(d, n, 1, "LABELS");
        lab[-2] = 255;
        lab[-1] = 255;
    });
    /* a backwards next-record offset inside the declared parameter blocks */
    MUTATE("backwards pointer", {
        uint8_t *p = find_param(d, n, 1, "USED");
        p[-4] = 0xf0;
        p[-3] = 0xff;
    });
    /* name bytes that are not characters */
    MUTATE("binary name", d[512 + 4 + 2] = 0x01);
    /* huge POINT:FRAMES as float and as int with a short file: the frames
     * are clipped to the data present (accepted), not allocated */
    {
        memcpy(d, base, n);
        enc_i16(d + 8, 84, 65535);
        sl_trial t;
        sl_trial_init(&t);
        assert_int_equal(sl_c3d_read(&t, d, n, "bad.c3d", NULL), SL_OK);
        assert_int_equal(t.nframes, 10);
        sl_trial_free(&t);
    }
    assert_true(ok);
    free(d);
    free(base);
#undef MUTATE
}

/* every truncation of a synthetic file: an error before the first complete
 * frame, the complete frames present after it */
static void test_truncate_every_byte(void **st) {
    (void)st;
    synth s = {.proc = 85, .is_float = 1, .npoints = 2, .nframes = 4, .nanalog = 14, .ratio = 2, .rate = 100,
               .plates = 1};
    size_t n;
    uint8_t *d = synth_build(&s, &n);
    sl_trial t;
    sl_c3d_info in;
    sl_trial_init(&t);
    assert_int_equal(sl_c3d_read_info(&t, &in, d, n, "full.c3d", NULL), SL_OK);
    sl_trial_free(&t);
    for (size_t cut = 0; cut < n; cut++) {
        uint8_t *c = malloc(cut ? cut : 1);
        memcpy(c, d, cut);
        sl_error e;
        sl_error_clear(&e);
        int rc = sl_c3d_read(&t, c, cut, "cut.c3d", &e);
        size_t frames = cut > in.data_offset ? (cut - in.data_offset) / in.frame_bytes : 0;
        if (frames == 0) {
            assert_true(rc < 0);
            assert_non_null(strstr(e.message, "cut.c3d: byte "));
        } else {
            assert_int_equal(rc, SL_OK);
            assert_int_equal(t.nframes, frames);
            assert_int_equal(t.nplates, 2);
            /* fewer frames than declared: a warning naming both counts */
            if (frames < 4) {
                char want[96];
                snprintf(want, sizeof want, "cut.c3d: the file holds %zu complete frames but declares 4",
                         frames);
                if (!strstr(t.warnings, want))
                    print_error("cut at %zu: warnings \"%s\"\n", cut, t.warnings);
                assert_non_null(strstr(t.warnings, want));
            } else {
                assert_string_equal(t.warnings, "");
            }
        }
        sl_trial_free(&t);
        free(c);
    }
    free(d);
}

/* FORCE_PLATFORM:USED with no analog channel stored at all (as in
 * RBDS001static.c3d): the points, no plates, a warning naming the file */
static void test_plates_without_analog(void **st) {
    (void)st;
    synth s = {.proc = 84, .is_float = 1, .npoints = 3, .nframes = 10, .nanalog = 0, .ratio = 1, .rate = 100,
               .plates = 1};
    size_t n;
    uint8_t *d = synth_build(&s, &n);
    sl_trial t;
    sl_trial_init(&t);
    sl_error e;
    sl_error_clear(&e);
    int rc = sl_c3d_read(&t, d, n, "static.c3d", &e);
    if (rc)
        print_error("%s\n", e.message);
    assert_int_equal(rc, SL_OK);
    assert_int_equal(t.npoints, 3);
    assert_int_equal(t.nframes, 10);
    assert_int_equal(t.nplates, 0);
    assert_int_equal(t.nanalog, 0);
    assert_non_null(strstr(t.warnings, "static.c3d: FORCE_PLATFORM:USED declares 2 plates but the file "
                                       "stores no analog channels"));
    assert_non_null(strstr(t.warnings, "dropped"));
    sl_trial_free(&t);
    free(d);
}

/* a file with analog channels and no points keeps the header's frame rate */
static void test_no_points_rate(void **st) {
    (void)st;
    synth s = {.proc = 84, .is_float = 0, .npoints = 0, .nframes = 12, .nanalog = 6, .ratio = 4, .rate = 60};
    size_t n;
    uint8_t *d = synth_build(&s, &n);
    sl_trial t;
    sl_trial_init(&t);
    assert_int_equal(sl_c3d_read(&t, d, n, "analog.c3d", NULL), SL_OK);
    assert_int_equal(t.npoints, 0);
    assert_int_equal(t.nframes, 12);
    assert_true(fabs(t.point_rate - 60) < 1e-9);
    assert_true(fabs(t.analog_rate - 240) < 1e-9);
    assert_string_equal(t.warnings, "");
    sl_trial_free(&t);
    free(d);
}

/* random byte flips: never a crash or a leak (ASan), errors name the file */
static void test_flips(void **st) {
    (void)st;
    srand(12345);
    const int procs[3] = {84, 85, 86};
    for (int pi = 0; pi < 3; pi++) {
        synth s = {.proc = procs[pi], .is_float = pi != 1, .npoints = 3, .nframes = 5, .nanalog = 14, .ratio = 2,
                   .rate = 100, .plates = 1};
        size_t n;
        uint8_t *base = synth_build(&s, &n);
        uint8_t *d = malloc(n);
        for (int it = 0; it < 3000; it++) {
            memcpy(d, base, n);
            int k = 1 + rand() % 4;
            for (int j = 0; j < k; j++) {
                /* mostly the header and parameter blocks, where the structure is */
                size_t at = rand() % 4 ? (size_t)rand() % (n < 2048 ? n : 2048) : (size_t)rand() % n;
                d[at] = (uint8_t)rand();
            }
            sl_trial t;
            sl_error e;
            sl_trial_init(&t);
            sl_error_clear(&e);
            int rc = sl_c3d_read(&t, d, n, "flip.c3d", &e);
            if (rc)
                assert_non_null(strstr(e.message, "flip.c3d"));
            else
                assert_true(t.nframes * (size_t)t.npoints * 8 <= n);
            sl_trial_free(&t);
        }
        free(d);
        free(base);
    }
}

/* 200000 parameter records and 60000 group records (group names reused
 * across ids): lookups stay O(1), the read finishes in well under a second
 * (bound asserted: 5 s CPU, under sanitizers) */
static void test_many_records(void **st) {
    (void)st;
    const int P = 84;
    wbuf par = {0};
    uint8_t ph[4] = {1, 0x50, 255, (uint8_t)P};
    wb_put(&par, ph, 4);
    w_group(&par, P, 1, "POINT");
    w_i16(&par, P, 1, "USED", 1);
    w_f32(&par, P, 1, "SCALE", -1.0);
    w_f32(&par, P, 1, "RATE", 100.0);
    for (int k = 0; k < 200000; k++) {
        char nm[16];
        snprintf(nm, sizeof nm, "Q%d", k);
        w_i16(&par, P, 1 + k % 120, nm, k);
        if (k % 10 == 0)
            w_group(&par, P, 1 + k % 127, k % 20 ? "POINT" : "ANALOG");
    }
    wb_u8(&par, 0);
    wb_u8(&par, 0);
    size_t nblocks = (par.n + 511) / 512;
    wbuf b = {0};
    uint8_t hdr[512] = {0};
    hdr[0] = 2;
    hdr[1] = 0x50;
    enc_i16(hdr + 2, P, 1);
    enc_i16(hdr + 6, P, 1);
    enc_i16(hdr + 8, P, 2);
    enc_f32(hdr + 12, P, -1.0);
    enc_i16(hdr + 16, P, (int)(2 + nblocks));
    enc_f32(hdr + 20, P, 100.0);
    wb_put(&b, hdr, 512);
    wb_put(&b, par.d, par.n);
    while (b.n % 512)
        wb_u8(&b, 0);
    for (int k = 0; k < 8; k++)
        wb_f32(&b, P, k % 4 == 3 ? 0.0 : 10.0 * k);
    free(par.d);
    sl_trial t;
    sl_c3d_info in;
    sl_trial_init(&t);
    clock_t c0 = clock();
    assert_int_equal(sl_c3d_read_info(&t, &in, b.d, b.n, "many.c3d", NULL), SL_OK);
    double cpu = (double)(clock() - c0) / CLOCKS_PER_SEC;
    print_message("%d records read in %.3f s CPU\n", in.nparams + in.ngroups, cpu);
    assert_true(in.nparams >= 200000);
    assert_int_equal(t.nframes, 2);
    assert_true(fabs(t.xyz[3 + 0] - 0.04) < 1e-12);
    assert_true(cpu < 5.0);
    sl_trial_free(&t);
    free(b.d);
}

/* Writes the fuzz seed corpus when SL_WRITE_C3D_SEEDS names a folder. */
static void test_write_seeds(void **st) {
    (void)st;
    const char *dir = getenv("SL_WRITE_C3D_SEEDS");
    if (!dir)
        skip();
    const synth seeds[] = {
        {.proc = 84, .is_float = 0, .npoints = 2, .nframes = 3, .nanalog = 2, .ratio = 2, .rate = 100},
        {.proc = 85, .is_float = 1, .npoints = 2, .nframes = 2, .nanalog = 14, .ratio = 1, .rate = 50, .plates = 1},
        {.proc = 86, .is_float = 1, .npoints = 1, .nframes = 2, .nanalog = 14, .ratio = 1, .rate = 60, .plates = 1},
        {.proc = 86, .is_float = 0, .npoints = 3, .nframes = 2, .rate = 100, .frames_mode = 2, .first = 7},
        {.proc = 84, .is_float = 1, .npoints = 1, .nframes = 2, .rate = 100, .frames_mode = 1},
    };
    for (size_t i = 0; i < sizeof seeds / sizeof seeds[0]; i++) {
        size_t n;
        uint8_t *d = synth_build(&seeds[i], &n);
        char path[512];
        snprintf(path, sizeof path, "%s/seed%zu.c3d", dir, i + 1);
        FILE *f = fopen(path, "wb");
        assert_non_null(f);
        assert_int_equal(fwrite(d, 1, n, f), n);
        fclose(f);
        free(d);
    }
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_intel_int),
        cmocka_unit_test(test_intel_float),
        cmocka_unit_test(test_dec_int),
        cmocka_unit_test(test_dec_float),
        cmocka_unit_test(test_mips_int),
        cmocka_unit_test(test_mips_float),
        cmocka_unit_test(test_dec_float_edges),
        cmocka_unit_test(test_labels2),
        cmocka_unit_test(test_frames_past_65535),
        cmocka_unit_test(test_units_m),
        cmocka_unit_test(test_plates),
        cmocka_unit_test(test_hostile),
        cmocka_unit_test(test_truncate_every_byte),
        cmocka_unit_test(test_plates_without_analog),
        cmocka_unit_test(test_no_points_rate),
        cmocka_unit_test(test_flips),
        cmocka_unit_test(test_many_records),
        cmocka_unit_test(test_write_seeds),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
