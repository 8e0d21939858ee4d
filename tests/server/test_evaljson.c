/* test_evaljson.c: the evaluate request read without cJSON's parser
 * (evaljson.c's plain-JSON path) gives exactly what cJSON's parser gives:
 * the same request, or the same error (code, field, message), for the
 * example bodies, the fuzz corpus, and many thousand bodies made from them
 * (each byte deleted, replaced or duplicated, every truncation, escapes,
 * control characters, duplicate keys, odd numbers, trailing bytes, BOM,
 * deep nesting). The fuzz target tests/fuzz/fuzz_evaluate.c checks the
 * same on arbitrary bytes. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "evaljson.h"

static long compared, failures;

static void same(const char *body, size_t len, int sweep) {
    sl_eval_request *a = calloc(1, sizeof *a), *b = calloc(1, sizeof *b);
    assert_non_null(a);
    assert_non_null(b);
    sl_error ea, eb;
    memset(&ea, 0, sizeof ea);
    memset(&eb, 0, sizeof eb);
    int ra = sl_evaljson_parse(a, body, len, sweep, &ea);
    int rb = sl_evaljson_parse_cjson(b, body, len, sweep, &eb);
    int ok = ra == rb && (ra != 0 ? ea.code == eb.code && !strcmp(ea.field, eb.field) &&
                                        !strcmp(ea.message, eb.message)
                                  : !memcmp(a, b, sizeof *a));
    compared++;
    if (!ok && failures++ < 5)
        print_error("differs on %.*s\n  plain: %d %s %s\n  cJSON: %d %s %s\n", (int)len, body, ra,
                    ea.field, ea.message, rb, eb.field, eb.message);
    free(a);
    free(b);
}

static char *slurp(const char *path, size_t *n) {
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    char *b = malloc(1 << 20);
    *n = b ? fread(b, 1, (1 << 20) - 1, f) : 0;
    fclose(f);
    return b;
}

static void variants(const char *body, size_t len, int sweep) {
    char *m = malloc(len + 64);
    assert_non_null(m);
    static const char inserts[] = "\\\"{}[],:0-.eE+ \t\n\x01\x7f\xc3";
    same(body, len, sweep);
    for (size_t i = 0; i <= len; i++) {
        same(body, i, sweep); /* every truncation */
        if (i < len) {        /* the byte deleted */
            memcpy(m, body, i);
            memcpy(m + i, body + i + 1, len - i - 1);
            same(m, len - 1, sweep);
        }
        for (size_t k = 0; k < sizeof inserts - 1; k += 3) { /* a byte inserted or replacing */
            size_t j = (k + i) % (sizeof inserts - 1);
            memcpy(m, body, i);
            m[i] = inserts[j];
            memcpy(m + i + 1, body + i, len - i);
            same(m, len + 1, sweep);
            if (i < len) {
                memcpy(m, body, len);
                m[i] = inserts[j];
                same(m, len, sweep);
            }
        }
    }
    free(m);
}

#define S(lit) lit, sizeof(lit) - 1

static void test_examples_and_variants(void **state) {
    (void)state;
    static const char *const files[] = {
        SL_SOURCE_DIR "/docs/examples/rfs_state.json",
        SL_SOURCE_DIR "/docs/examples/ffs_state.json",
        SL_SOURCE_DIR "/tests/fuzz/corpus/evaluate/rfs",
        SL_SOURCE_DIR "/tests/fuzz/corpus/evaluate/ffs_sweep",
    };
    int read = 0;
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        size_t n = 0;
        char *b = slurp(files[i], &n);
        if (!b)
            continue;
        read++;
        const char *body = b;
        int sweep = 0;
        if (strstr(files[i], "corpus")) { /* the fuzz target's first byte picks sweep */
            sweep = b[0] & 1;
            body++, n--;
        }
        variants(body, n, sweep);
        variants(body, n, !sweep);
        free(b);
    }
    assert_int_equal(read, 4);
    assert_int_equal(failures, 0);
}

static void test_hand_made(void **state) {
    (void)state;
    static const struct {
        const char *s;
        size_t n;
    } bodies[] = {
        {S("")},
        {S("{}")},
        {S(" {} ")},
        {S("{} x")},
        {S("\xef\xbb\xbf{}")},
        {S("[]")},
        {S("1")},
        {S("{\"model\":\"full\",\"model\":\"hat\"}")},
        {S("{\"model\":\"fu\\u006cl\"}")},
        {S("{\"model\":\"full\",\"contact_foot\":\"left\",\"strike_index\":1e400}")},
        {S("{\"model\":\"full\",\"contact_foot\":\"left\",\"strike_index\":-0}")},
        {S("{\"model\":\"full\",\"contact_foot\":\"left\",\"strike_index\":0."
           "15000000000000000001}")},
        {S("{\"model\":\"full\",\"contact_foot\":\"left\",\"strike_index\":015}")},
        {S("{\"model\":\"full\",\"contact_foot\":\"left\",\"strike_index\":.15}")},
        {S("{\"model\":\"full\",\"contact_foot\":\"left\",\"strike_index\":1.5e-1}")},
        {S("{\"model\":\"full\",\"contact_foot\":\"left\",\"strike_index\":+1}")},
        {S("{\"model\":\"full\",\"contact_foot\":\"left\",\"strike_index\":1-2}")},
        {S("{\"model\":\"full\",\"contact_foot\":\"left\",\"strike_index\":"
           "0.1500000000000000000000000000000000000000000000000000000000000000001}")},
        {S("{\"model\":null,\"contact_foot\":true,\"strike_index\":false}")},
        {S("{\"model\":nul}")},
        {S("{\"model\":\"full\"\f}")},
        {S("{\"model\":\"fu\tll\"}")},
        {S("{\"model\":\"full\",}")},
        {S("{\"points\":{\"hip\":[1,2,],\"x\":[]}}")},
        {S("{\"points\":{\"hip\":[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]]]]]]]]]]]]]]]"
           "]]]]]]]}}")},
        {S("{\"a\":1}\0{\"b\":2}")},
    };
    for (size_t i = 0; i < sizeof bodies / sizeof bodies[0]; i++) {
        same(bodies[i].s, bodies[i].n, 0);
        same(bodies[i].s, bodies[i].n, 1);
    }
    assert_int_equal(failures, 0);
    assert_true(compared > 0);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hand_made),
        cmocka_unit_test(test_examples_and_variants),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
