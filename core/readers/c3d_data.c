/* c3d_data.c: the C3D frame decoder, the reader's hot loop.
 *
 * A frame is npoints x (X, Y, Z, residual word) then ratio x nanalog analog
 * values, each a 16-bit integer or a 32-bit float in the processor's format
 * (Intel and DEC integers are little-endian, MIPS big-endian; floats are IEEE
 * little-endian, VAX F or IEEE big-endian). One loop is instantiated per
 * (storage, processor, analog signedness), picked once per file, so the
 * inner loops carry no branch on the format; the only per-sample test is the
 * residual sign (negative: the point is invalid, stored as NaN).
 *
 * Points: integer storage is value x POINT:SCALE, float storage is already
 * in the file's units; pscale folds in the conversion to metres. Analog:
 * (raw - OFFSET[c]) x SCALE[c] x GEN_SCALE, with ascale = SCALE x GEN_SCALE.
 */
#include "c3d_internal.h"

#include <math.h>

#define LOAD_I16LE(b) ((double)c3d_s16(c3d_u16le(b)))
#define LOAD_I16BE(b) ((double)c3d_s16(c3d_u16be(b)))
#define LOAD_U16LE(b) ((double)c3d_u16le(b))
#define LOAD_U16BE(b) ((double)c3d_u16be(b))
#define LOAD_F32LE(b) c3d_f32le(b)
#define LOAD_F32BE(b) c3d_f32be(b)
#define LOAD_F32DEC(b) c3d_f32dec(b)

#define DECODER(fname, W, LOADP, LOADA)                                            \
    static void fname(const uint8_t *src, const c3d_layout *L, double *xyz, double *an) { \
        const size_t np = L->npoints, nc = L->nanalog, ratio = L->ratio;            \
        const double ps = L->pscale;                                                \
        const double *off = L->aoff, *sc = L->ascale;                               \
        for (size_t fr = 0; fr < L->nframes; fr++) {                                \
            for (size_t p = 0; p < np; p++) {                                       \
                double x = LOADP(src), y = LOADP(src + W), z = LOADP(src + 2 * W);  \
                double r = LOADP(src + 3 * W);                                      \
                double m = r < 0 ? NAN : ps;                                        \
                xyz[0] = x * m;                                                     \
                xyz[1] = y * m;                                                     \
                xyz[2] = z * m;                                                     \
                xyz += 3;                                                           \
                src += 4 * W;                                                       \
            }                                                                       \
            for (size_t s = 0; s < ratio; s++) {                                    \
                for (size_t c = 0; c < nc; c++)                                     \
                    an[c] = (LOADA(src + c * W) - off[c]) * sc[c];                  \
                an += nc;                                                           \
                src += nc * W;                                                      \
            }                                                                       \
        }                                                                           \
    }

DECODER(dec_int_le_s, 2, LOAD_I16LE, LOAD_I16LE)
DECODER(dec_int_le_u, 2, LOAD_I16LE, LOAD_U16LE)
DECODER(dec_int_be_s, 2, LOAD_I16BE, LOAD_I16BE)
DECODER(dec_int_be_u, 2, LOAD_I16BE, LOAD_U16BE)
DECODER(dec_flt_le, 4, LOAD_F32LE, LOAD_F32LE)
DECODER(dec_flt_be, 4, LOAD_F32BE, LOAD_F32BE)
DECODER(dec_flt_dec, 4, LOAD_F32DEC, LOAD_F32DEC)

void sl_c3d_decode(const uint8_t *d, const c3d_layout *L, double *xyz, double *analog) {
    const uint8_t *src = d + L->data_off;
    if (L->is_float) {
        if (L->proc == C3D_MIPS)
            dec_flt_be(src, L, xyz, analog);
        else if (L->proc == C3D_DEC)
            dec_flt_dec(src, L, xyz, analog);
        else
            dec_flt_le(src, L, xyz, analog);
    } else if (L->proc == C3D_MIPS) {
        (L->analog_unsigned ? dec_int_be_u : dec_int_be_s)(src, L, xyz, analog);
    } else {
        (L->analog_unsigned ? dec_int_le_u : dec_int_le_s)(src, L, xyz, analog);
    }
}
