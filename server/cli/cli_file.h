/* cli_file.h: reading a whole file for the command line. */
#ifndef SL_CLI_FILE_H
#define SL_CLI_FILE_H

#include <stddef.h>
#include <stdint.h>

#include "strikelab/error.h"

/* The whole of path into *out (malloc'ed, the caller frees) and its size
 * into *n; at most 1 GiB. SL_OK, or an error with err naming the file and
 * why (cannot open, larger than 1 GiB, out of memory, read failed). */
int sl_cli_read_file(const char *path, uint8_t **out, size_t *n, sl_error *err);

#endif
