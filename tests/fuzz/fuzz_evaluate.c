/* fuzz_evaluate.c: libFuzzer target for the evaluate and sweep request
 * bodies (server/evaljson.c): any bytes must give a 200 or a JSON error,
 * never a crash, a leak or undefined behaviour. The first byte picks
 * evaluate or sweep. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "evaljson.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    if (size < 1)
        return 0;
    char *out = NULL;
    int status = sl_evaljson_handle((const char *)data + 1, size - 1, data[0] & 1, &out);
    if (!out || (status != 200 && status != 400 && status != 413 && status != 422))
        abort();
    free(out);
    return 0;
}
