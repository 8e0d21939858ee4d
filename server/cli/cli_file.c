/* cli_file.c: a whole file into memory for the command line's commands
 * (analyze, info, bench-read, bench-trial): one reader, one cap, one set of
 * messages. */
#include "cli_file.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_FILE_BYTES ((size_t)1 << 30)

int sl_cli_read_file(const char *path, uint8_t **out, size_t *n, sl_error *err) {
    FILE *f = fopen(path, "rb");
    if (!f)
        return sl_error_set(err, SL_EIO, path, "%s: cannot open: %s", path, strerror(errno));
    size_t cap = 1 << 16, len = 0;
    uint8_t *b = malloc(cap);
    int rc = b ? SL_OK : SL_ENOMEM;
    while (rc == SL_OK) {
        if (len == cap) {
            uint8_t *q = cap < MAX_FILE_BYTES ? realloc(b, cap * 2) : NULL;
            if (!q) {
                rc = cap < MAX_FILE_BYTES ? SL_ENOMEM : SL_ERANGE;
                break;
            }
            b = q;
            cap *= 2;
        }
        size_t k = fread(b + len, 1, cap - len, f);
        len += k;
        if (k == 0)
            break;
    }
    if (rc == SL_OK && ferror(f))
        rc = SL_EIO;
    fclose(f);
    if (rc) {
        free(b);
        return sl_error_set(err, rc, path, "%s: %s", path,
                            rc == SL_ERANGE   ? "larger than 1 GiB"
                            : rc == SL_ENOMEM ? "out of memory reading the file"
                                              : "read failed");
    }
    *out = b;
    *n = len;
    return SL_OK;
}
