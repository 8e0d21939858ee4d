/* crypto.c: SHA-256 (OpenSSL libcrypto) and random secrets from the OS for
 * the database: file digests, hashed session and API token secrets. */
#include <openssl/rand.h>
#include <openssl/sha.h>

#include "db_internal.h"

static void to_hex(char *hex, const unsigned char *b, size_t n) {
    static const char digits[] = "0123456789abcdef";
    for (size_t i = 0; i < n; i++) {
        hex[2 * i] = digits[b[i] >> 4];
        hex[2 * i + 1] = digits[b[i] & 15];
    }
    hex[2 * n] = '\0';
}

void sl_db_sha256_hex(char hex[65], const void *data, size_t n) {
    unsigned char d[SHA256_DIGEST_LENGTH];
    SHA256(data, n, d);
    to_hex(hex, d, sizeof d);
}

int sl_db_random_hex(char *hex, size_t nbytes, sl_error *err) {
    unsigned char b[64];
    if (nbytes > sizeof b)
        return sl_error_set(err, SL_ERANGE, "", "at most 64 random bytes");
    if (RAND_bytes(b, (int)nbytes) != 1)
        return sl_error_set(err, SL_EIO, "", "the system random generator failed");
    to_hex(hex, b, nbytes);
    return SL_OK;
}
