/* fuzz_evaluate.c: libFuzzer target for the evaluate and sweep request
 * bodies (server/evaljson.c): any bytes must give a 200 or a JSON error,
 * never a crash, a leak or undefined behaviour; and the request read
 * without cJSON's parser (plain JSON) must be the one cJSON's parser
 * gives, or the same error. The first byte picks evaluate or sweep. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "evaljson.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    if (size < 1)
        return 0;
    const char *body = (const char *)data + 1;
    int sweep = data[0] & 1;
    static sl_eval_request a, b;
    sl_error ea, eb;
    memset(&ea, 0, sizeof ea);
    memset(&eb, 0, sizeof eb);
    int ra = sl_evaljson_parse(&a, body, size - 1, sweep, &ea);
    int rb = sl_evaljson_parse_cjson(&b, body, size - 1, sweep, &eb);
    if (ra != rb ||
        (ra != 0 &&
         (ea.code != eb.code || strcmp(ea.field, eb.field) || strcmp(ea.message, eb.message))) ||
        (ra == 0 && memcmp(&a, &b, sizeof a)))
        abort();
    char *out = NULL;
    int status = sl_evaljson_handle((const char *)data + 1, size - 1, data[0] & 1, &out);
    if (!out || (status != 200 && status != 400 && status != 413 && status != 422))
        abort();
    free(out);
    return 0;
}
