/* real_files.h: reading the shared real files (SL_SHARED_DIR/data/real)
 * into a trial for the pipeline tests; include after cmocka.h. */
#ifndef SL_TESTS_REAL_FILES_H
#define SL_TESTS_REAL_FILES_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "strikelab/readers.h"

/* Read rel (a path under data/real) into t, merged into t when t already
 * holds data (a TRC then its MOT). 0, or -1 when the file is absent or
 * unreadable, else the reader's code (the message printed). */
static inline int sl_test_load_real(sl_trial *t, const char *rel) {
    char path[512];
    snprintf(path, sizeof path, "%s/data/real/%s", SL_SHARED_DIR, rel);
    FILE *f = fopen(path, "rb");
    if (!f)
        return -1;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    rewind(f);
    uint8_t *b = n > 0 ? malloc((size_t)n) : NULL;
    int ok = b && fread(b, 1, (size_t)n, f) == (size_t)n;
    fclose(f);
    sl_error e;
    sl_trial tmp;
    sl_trial_init(&tmp);
    int first = t->npoints == 0 && t->nplates == 0;
    int rc = ok ? sl_read_any(first ? t : &tmp, b, (size_t)n, path, &e) : -1;
    free(b);
    if (rc == 0 && !first) {
        rc = sl_trial_merge(t, &tmp, &e);
        sl_trial_free(&tmp);
    }
    if (rc && ok)
        print_error("%s: %s\n", rel, e.message);
    return rc;
}

#endif
