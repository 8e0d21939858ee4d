/* test_eval_answers.c: the exact bytes of the evaluate and sweep answers.
 * tests/server/evaluate_answers.txt holds request bodies (the docs'
 * examples, perturbed states of 1 to 17 decimals, the built-in and custom
 * models, given contacts, sweeps, gate warnings, refusals, malformed and
 * implausible bodies) with the status and the answer the codec wrote
 * before its numbers, parser and model tree were made faster (issue 21):
 * sl_evaljson_handle must give the same status and the same bytes, so a
 * client sees no change from any of those. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "evaljson.h"

/* the next line of f without its '\n' (malloc'd), NULL at the end */
static char *next_line(FILE *f) {
    size_t cap = 256, n = 0;
    char *s = malloc(cap);
    int c;
    while (s && (c = fgetc(f)) != EOF && c != '\n') {
        if (n + 2 > cap) {
            char *t = realloc(s, cap *= 2);
            if (!t) {
                free(s);
                return NULL;
            }
            s = t;
        }
        s[n++] = (char)c;
    }
    if (!s || (c == EOF && n == 0)) {
        free(s);
        return NULL;
    }
    s[n] = '\0';
    return s;
}

/* the body of a case: the line itself, or the file it names ("@path") */
static char *case_body(const char *line, size_t *len) {
    if (line[0] != '@') {
        *len = strlen(line);
        char *b = malloc(*len + 1);
        if (b)
            memcpy(b, line, *len + 1);
        return b;
    }
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", SL_SOURCE_DIR, line + 1);
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    char *b = malloc(1 << 20);
    *len = b ? fread(b, 1, (1 << 20) - 1, f) : 0;
    fclose(f);
    if (b)
        b[*len] = '\0';
    return b;
}

static void test_answers(void **state) {
    (void)state;
    FILE *f = fopen(SL_SOURCE_DIR "/tests/server/evaluate_answers.txt", "rb");
    assert_non_null(f);
    int cases = 0, failures = 0, statuses[600] = {0};
    char *head;
    while ((head = next_line(f))) {
        if (head[0] == '#') {
            free(head);
            continue;
        }
        char *body_line = next_line(f), *want = next_line(f);
        assert_non_null(body_line);
        assert_non_null(want);
        char kind[8];
        int status = 0;
        assert_int_equal(sscanf(head, "%7s %d", kind, &status), 2);
        int sweep = !strcmp(kind, "sweep");
        assert_true(sweep || !strcmp(kind, "eval"));
        size_t len = 0;
        char *body = case_body(body_line, &len);
        assert_non_null(body);
        char *got = NULL;
        int st = sl_evaljson_handle(body, len, sweep, &got);
        assert_non_null(got);
        if ((st != status || strcmp(got, want) != 0) && failures++ < 5)
            print_error("case %d (%s %.60s): status %d, want %d\n got  %.300s\n want %.300s\n",
                        cases + 1, kind, body_line, st, status, got, want);
        if (status >= 0 && status < 600)
            statuses[status]++;
        cases++;
        free(got);
        free(body);
        free(body_line);
        free(want);
        free(head);
    }
    fclose(f);
    assert_int_equal(failures, 0);
    /* the file still holds what it says: answers, refusals and errors */
    assert_true(cases >= 100);
    assert_true(statuses[200] >= 40);
    assert_true(statuses[400] >= 10);
    assert_true(statuses[422] >= 10);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_answers),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
