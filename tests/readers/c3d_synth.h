/* c3d_synth.h: a small C3D writer for the reader's tests: builds, in
 * memory, files whose every decoded value is known (points, residuals,
 * analog channels, two force plates of known load), in each processor
 * format and storage. Header-only (static functions) so test_c3d*.c can
 * share it; not a library.
 *
 * The two plates (when .plates is set) carry hand-computed loads:
 * plate 1, TYPE 2, plate frame x = +X, y = -Y, z = -Z (down), 500 x 300 mm
 * centred at (1000, 500, 0) mm, ORIGIN (0, 0, -40) mm; its channels carry
 * the action of the foot on the plate: F = (-100, -50, 800) N,
 * M = (38000, -76000, 5000) N mm (plate frame, about the plate origin).
 * That is the ground pushing the foot with (100, -50, 800) N at
 * (1100, 450, 0) mm with a free moment of +5 N m about +Z:
 *   A = (-100, 50, -800) lab; Q - O = (100, -50, 40) mm;
 *   (Q - O) x A = (38000, 76000, 0); minus 5000 about Z;
 *   in the plate frame (y, z negated) M = (38000, -76000, 5000).
 * plate 2, TYPE 4, plate frame = lab, 600 x 400 mm centred at (2000, 500, 0),
 * ORIGIN (0, 0, -40) (to be turned up by the reader: O = (2000, 500, -40));
 * its channels are volts and carry the reaction: the ground pushes with
 * (-60, 30, 1200) N at (1900, 600, 0) mm, free moment -3 N m:
 *   Q - O = (-100, 100, 40); (Q - O) x G = (118800, 117600, 3000), plus
 *   -3000 about Z -> W = (-60, 30, 1200, 118800, 117600, 0) N, N mm.
 *   CAL_MATRIX = diag(500, 500, 1000, 800000, 250000, 400000) plus 10 in
 *   row 0, column 2 (stored column by column), so the volts are
 *   v = (-0.144, 0.06, 1.2, 0.1485, 0.4704, 0).
 * Sample 0 of both plates is unloaded (all channels 0: COP NaN). */
#ifndef SL_TEST_C3D_SYNTH_H
#define SL_TEST_C3D_SYNTH_H

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct synth {
    int proc;          /* 84, 85, 86 */
    int is_float;
    int npoints;
    size_t nframes;
    int nanalog;       /* >= 14 when plates */
    int ratio;
    double rate;
    int plates;
    int frames_mode;   /* 0 header, 1 POINT:FRAMES float (header saturated), 2 TRIAL fields */
    int first;         /* first frame number */
    int units_m;       /* POINT:UNITS "m" */
} synth;

typedef struct wbuf {
    uint8_t *d;
    size_t n, cap;
} wbuf;

static void wb_put(wbuf *b, const void *p, size_t k) {
    if (b->n + k > b->cap) {
        size_t nc = b->cap ? b->cap : 4096;
        while (nc < b->n + k)
            nc *= 2;
        b->d = realloc(b->d, nc);
        if (!b->d)
            abort();
        b->cap = nc;
    }
    memcpy(b->d + b->n, p, k);
    b->n += k;
}
static void wb_u8(wbuf *b, int v) {
    uint8_t c = (uint8_t)v;
    wb_put(b, &c, 1);
}
static void enc_i16(uint8_t *o, int proc, int v) {
    uint16_t u = (uint16_t)v;
    if (proc == 86) {
        o[0] = (uint8_t)(u >> 8);
        o[1] = (uint8_t)u;
    } else {
        o[0] = (uint8_t)u;
        o[1] = (uint8_t)(u >> 8);
    }
}
static void enc_f32(uint8_t *o, int proc, double v) {
    float f = (float)v;
    uint32_t u;
    memcpy(&u, &f, 4);
    if (proc == 85) {
        uint32_t w0 = 0, w1 = 0;
        if (f != 0) {
            uint32_t s = u >> 31, e = ((u >> 23) & 0xff) + 2, m = u & 0x7fffff;
            w0 = (s << 15) | (e << 7) | (m >> 16);
            w1 = m & 0xffff;
        }
        o[0] = (uint8_t)w0;
        o[1] = (uint8_t)(w0 >> 8);
        o[2] = (uint8_t)w1;
        o[3] = (uint8_t)(w1 >> 8);
    } else if (proc == 86) {
        o[0] = (uint8_t)(u >> 24);
        o[1] = (uint8_t)(u >> 16);
        o[2] = (uint8_t)(u >> 8);
        o[3] = (uint8_t)u;
    } else {
        o[0] = (uint8_t)u;
        o[1] = (uint8_t)(u >> 8);
        o[2] = (uint8_t)(u >> 16);
        o[3] = (uint8_t)(u >> 24);
    }
}
static void wb_i16(wbuf *b, int proc, int v) {
    uint8_t o[2];
    enc_i16(o, proc, v);
    wb_put(b, o, 2);
}
static void wb_f32(wbuf *b, int proc, double v) {
    uint8_t o[4];
    enc_f32(o, proc, v);
    wb_put(b, o, 4);
}

static void w_group(wbuf *b, int proc, int id, const char *name) {
    wb_u8(b, (int)strlen(name));
    wb_u8(b, -id);
    wb_put(b, name, strlen(name));
    wb_i16(b, proc, 3);
    wb_u8(b, 0);
}
/* a parameter record; data already encoded (bytes = product(dims) * |type|) */
static void w_param(wbuf *b, int proc, int gid, const char *name, int type, int ndims, const int *dims,
                    const uint8_t *data) {
    size_t count = 1;
    for (int k = 0; k < ndims; k++)
        count *= (size_t)dims[k];
    size_t bytes = count * (size_t)abs(type);
    wb_u8(b, (int)strlen(name));
    wb_u8(b, gid);
    wb_put(b, name, strlen(name));
    wb_i16(b, proc, (int)(2 + 2 + ndims + bytes + 1));
    wb_u8(b, type);
    wb_u8(b, ndims);
    for (int k = 0; k < ndims; k++)
        wb_u8(b, dims[k]);
    if (bytes)
        wb_put(b, data, bytes);
    wb_u8(b, 0);
}
static void w_i16s(wbuf *b, int proc, int gid, const char *name, int ndims, const int *dims, const int *v) {
    size_t count = 1;
    for (int k = 0; k < ndims; k++)
        count *= (size_t)dims[k];
    uint8_t *d = malloc(2 * count + 1);
    for (size_t i = 0; i < count; i++)
        enc_i16(d + 2 * i, proc, v[i]);
    w_param(b, proc, gid, name, 2, ndims, dims, d);
    free(d);
}
static void w_i16(wbuf *b, int proc, int gid, const char *name, int v) {
    w_i16s(b, proc, gid, name, 0, NULL, &v);
}
static void w_f32s(wbuf *b, int proc, int gid, const char *name, int ndims, const int *dims, const double *v) {
    size_t count = 1;
    for (int k = 0; k < ndims; k++)
        count *= (size_t)dims[k];
    uint8_t *d = malloc(4 * count + 1);
    for (size_t i = 0; i < count; i++)
        enc_f32(d + 4 * i, proc, v[i]);
    w_param(b, proc, gid, name, 4, ndims, dims, d);
    free(d);
}
static void w_f32(wbuf *b, int proc, int gid, const char *name, double v) {
    w_f32s(b, proc, gid, name, 0, NULL, &v);
}
/* count strings of width w (blank padded) */
static void w_strs(wbuf *b, int proc, int gid, const char *name, int w, int count, char **s) {
    uint8_t *d = malloc((size_t)w * (size_t)count + 1);
    memset(d, ' ', (size_t)w * (size_t)count);
    for (int i = 0; i < count; i++)
        memcpy(d + (size_t)i * w, s[i], strlen(s[i]) < (size_t)w ? strlen(s[i]) : (size_t)w);
    int dims[2] = {w, count};
    w_param(b, proc, gid, name, -1, 2, dims, d);
    free(d);
}
static void w_str(wbuf *b, int proc, int gid, const char *name, const char *s) {
    int dims[1] = {(int)strlen(s)};
    w_param(b, proc, gid, name, -1, 1, dims, (const uint8_t *)s);
}

/* ---- the values the synthetic files hold ---- */
static double synth_x(int i, size_t f) { return 0.5 * (double)((i * 37 + (long)f) % 20000) - 1000.0; }
static double synth_y(int i, size_t f) { return 0.5 * (double)((i * 11 + 3 * (long)f) % 16000); }
static double synth_z(int i, size_t f) { return 0.5 * (double)(i % 100) + 250.0 + (double)(f % 4); }
static int synth_invalid(int i, size_t f) { return (i + (long)f) % 17 == 5; }

static const double SYNTH_CH[12] = {-100, -50, 800, 38000, -76000, 5000, -0.144, 0.06, 1.2, 0.1485, 0.4704, 0};
static const double SYNTH_CAL_DIAG[6] = {500, 500, 1000, 800000, 250000, 400000};

static double synth_scale(const synth *s, int c) {
    if (s->plates && c < 12)
        return c < 3 ? 1.0 : c < 6 ? 4.0 : 1e-4;
    return 0.25 * (1 + c % 3);
}
static double synth_offset(const synth *s, int c) {
    return s->plates && c < 12 ? 0.0 : (double)(c - 5);
}
static double synth_gen(const synth *s) { return s->plates ? 1.0 : 0.5; }
/* raw stored value of channel c, analog sample k */
static double synth_raw(const synth *s, int c, size_t k) {
    if (s->plates && c < 12) {
        if (k == 0)
            return 0;
        double v = SYNTH_CH[c] / synth_scale(s, c);
        return s->is_float ? v : floor(v + 0.5);
    }
    return (double)((c * 131 + (long)k * 17) % 2000) - 1000.0;
}
static double synth_analog(const synth *s, int c, size_t k) {
    /* what the reader must give: (raw - offset) x scale x gen_scale; for
     * float storage the raw is a float32 */
    double raw = synth_raw(s, c, k);
    if (s->is_float)
        raw = (double)(float)raw;
    return (raw - synth_offset(s, c)) * (double)(float)synth_scale(s, c) * synth_gen(s);
}

static char **synth_names(const char *fmt, int n) {
    char **v = malloc(sizeof *v * (size_t)(n ? n : 1));
    for (int i = 0; i < n; i++) {
        v[i] = malloc(16);
        snprintf(v[i], 16, fmt, i + 1);
    }
    return v;
}
static void synth_free_names(char **v, int n) {
    for (int i = 0; i < n; i++)
        free(v[i]);
    free(v);
}

/* Build the file; *n receives its size. Caller frees. */
static uint8_t *synth_build(const synth *s, size_t *n) {
    const int P = s->proc;
    const double scale = s->is_float ? -0.5 : 0.5;
    const int first = s->first ? s->first : 1;
    const size_t last = (size_t)first + s->nframes - 1;
    wbuf par = {0};
    uint8_t ph[4] = {1, 0x50, 0, (uint8_t)P};
    wb_put(&par, ph, 4);
    w_group(&par, P, 1, "POINT");
    w_i16(&par, P, 1, "USED", s->npoints);
    w_f32(&par, P, 1, "SCALE", scale);
    w_f32(&par, P, 1, "RATE", s->rate);
    w_str(&par, P, 1, "UNITS", s->units_m ? "m " : "mm");
    if (s->frames_mode == 1)
        w_f32(&par, P, 1, "FRAMES", (double)s->nframes);
    else
        w_i16(&par, P, 1, "FRAMES", (int)(s->nframes > 65535 ? 65535 : s->nframes));
    {
        char **lab = synth_names("M%03d", s->npoints);
        int done = 0, part = 1;
        while (done < s->npoints) {
            int k = s->npoints - done > 255 ? 255 : s->npoints - done;
            char nm[16];
            if (part == 1)
                snprintf(nm, sizeof nm, "LABELS");
            else
                snprintf(nm, sizeof nm, "LABELS%d", part);
            w_strs(&par, P, 1, nm, 8, k, lab + done);
            done += k;
            part++;
        }
        synth_free_names(lab, s->npoints);
    }
    if (s->nanalog) {
        w_group(&par, P, 2, "ANALOG");
        w_i16(&par, P, 2, "USED", s->nanalog);
        w_f32(&par, P, 2, "RATE", s->rate * s->ratio);
        w_f32(&par, P, 2, "GEN_SCALE", synth_gen(s));
        double *sc = malloc(sizeof *sc * (size_t)s->nanalog);
        int *of = malloc(sizeof *of * (size_t)s->nanalog);
        for (int c = 0; c < s->nanalog; c++) {
            sc[c] = synth_scale(s, c);
            of[c] = (int)synth_offset(s, c);
        }
        int d1[1] = {s->nanalog};
        w_f32s(&par, P, 2, "SCALE", 1, d1, sc);
        w_i16s(&par, P, 2, "OFFSET", 1, d1, of);
        free(sc);
        free(of);
        char **lab = synth_names("A%02d", s->nanalog);
        w_strs(&par, P, 2, "LABELS", 4, s->nanalog, lab);
        synth_free_names(lab, s->nanalog);
        char **un = synth_names("V", s->nanalog);
        if (s->plates)
            for (int c = 3; c < 6; c++)
                snprintf(un[c], 16, "Nmm");
        w_strs(&par, P, 2, "UNITS", 4, s->nanalog, un);
        synth_free_names(un, s->nanalog);
    }
    if (s->plates) {
        w_group(&par, P, 3, "FORCE_PLATFORM");
        w_i16(&par, P, 3, "USED", 2);
        int d2[1] = {2}, ty[2] = {2, 4};
        w_i16s(&par, P, 3, "TYPE", 1, d2, ty);
        double corners[24] = {1250, 350, 0, 750, 350, 0, 750, 650, 0, 1250, 650, 0,
                              2300, 700, 0, 1700, 700, 0, 1700, 300, 0, 2300, 300, 0};
        int dc[3] = {3, 4, 2};
        w_f32s(&par, P, 3, "CORNERS", 3, dc, corners);
        double origin[6] = {0, 0, -40, 0, 0, -40};
        int dor[2] = {3, 2};
        w_f32s(&par, P, 3, "ORIGIN", 2, dor, origin);
        int ch[12];
        for (int c = 0; c < 12; c++)
            ch[c] = c + 1;
        int dch[2] = {6, 2};
        w_i16s(&par, P, 3, "CHANNEL", 2, dch, ch);
        double cal[72] = {0};
        for (int i = 0; i < 6; i++) {
            cal[i + 6 * i] = SYNTH_CAL_DIAG[i];      /* plate 1: unused (type 2) */
            cal[36 + i + 6 * i] = SYNTH_CAL_DIAG[i]; /* plate 2 */
        }
        cal[36 + 0 + 6 * 2] = 10; /* row 0, column 2 */
        int dm[3] = {6, 6, 2};
        w_f32s(&par, P, 3, "CAL_MATRIX", 3, dm, cal);
    }
    if (s->frames_mode == 2) {
        w_group(&par, P, 4, "TRIAL");
        int st[2] = {first & 0xffff, first >> 16};
        int en[2] = {(int)(last & 0xffff), (int)(last >> 16)};
        int d2[1] = {2};
        w_i16s(&par, P, 4, "ACTUAL_START_FIELD", 1, d2, st);
        w_i16s(&par, P, 4, "ACTUAL_END_FIELD", 1, d2, en);
    }
    wb_u8(&par, 0);
    wb_u8(&par, 0);
    size_t nblocks = (par.n + 511) / 512;
    par.d[2] = (uint8_t)nblocks;

    wbuf b = {0};
    uint8_t hdr[512] = {0};
    hdr[0] = 2;
    hdr[1] = 0x50;
    enc_i16(hdr + 2, P, s->npoints);
    enc_i16(hdr + 4, P, s->nanalog * s->ratio);
    enc_i16(hdr + 6, P, first > 65535 ? 65535 : first);
    enc_i16(hdr + 8, P, s->frames_mode == 1 || last > 65535 ? 65535 : (int)last);
    enc_f32(hdr + 12, P, scale);
    enc_i16(hdr + 16, P, (int)(2 + nblocks));
    enc_i16(hdr + 18, P, s->nanalog ? s->ratio : 0);
    enc_f32(hdr + 20, P, s->rate);
    wb_put(&b, hdr, 512);
    wb_put(&b, par.d, par.n);
    while (b.n % 512)
        wb_u8(&b, 0);
    free(par.d);
    for (size_t f = 0; f < s->nframes; f++) {
        for (int i = 0; i < s->npoints; i++) {
            double v[4] = {synth_x(i, f), synth_y(i, f), synth_z(i, f), synth_invalid(i, f) ? -1.0 : 515.0};
            for (int k = 0; k < 4; k++) {
                if (s->is_float)
                    wb_f32(&b, P, v[k]);
                else
                    wb_i16(&b, P, k < 3 ? (int)(v[k] / scale) : (int)v[k]);
            }
        }
        for (int r = 0; r < s->ratio; r++)
            for (int c = 0; c < s->nanalog; c++) {
                double raw = synth_raw(s, c, f * (size_t)s->ratio + (size_t)r);
                if (s->is_float)
                    wb_f32(&b, P, raw);
                else
                    wb_i16(&b, P, (int)raw);
            }
    }
    *n = b.n;
    return b.d;
}

#endif
