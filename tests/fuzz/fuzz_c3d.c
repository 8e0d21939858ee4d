/* fuzz_c3d.c: libFuzzer target for the C3D reader (sl_c3d_read): any bytes
 * must give SL_OK or an error naming the file and byte, never a crash, a
 * leak, a read past the buffer or an allocation beyond a bounded multiple
 * of the input; the trial is freed either way. Seeds: tests/fuzz/corpus/c3d/
 * (synthetic files written by tests/readers/c3d_synth.h). */
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "strikelab/c3d.h"
#include "strikelab/readers.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    sl_trial t;
    sl_error e;
    sl_trial_init(&t);
    sl_error_clear(&e);
    int rc = sl_c3d_read(&t, data, size, "fuzz.c3d", &e);
    if (rc != SL_OK && !strstr(e.message, "fuzz.c3d"))
        __builtin_trap(); /* every failure names the file */
    if (rc != SL_OK && (t.xyz || t.analog || t.plates))
        __builtin_trap(); /* and leaves the trial empty */
    if (rc == SL_OK && t.nframes * (size_t)t.npoints * 8 > size)
        __builtin_trap(); /* frames are only what the bytes hold */
    sl_trial_free(&t);
    return 0;
}
