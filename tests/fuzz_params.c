/* fuzz_params.c -- libFuzzer target for the scene parser (src/io/params.c only).
 *
 *   make fuzz FUZZ_SECONDS=600     (clang -fsanitize=fuzzer,address,undefined)
 *
 * Each input is parsed as a scene file by lce_params_read_buffer, then validated and
 * printed with lce_params_write.  Beyond "no crash, no sanitizer report" the target
 * checks the parser's contract and aborts when it is broken:
 *   - a failure is LCE_EPARSE with one non-empty line (no '\n') that starts with the file
 *     name (or "--set: " for the command line);
 *   - accepted input printed by lce_params_write parses back to bit-identical values
 *     (the `lcebeam params` round trip), and validates the same way.
 * The input's first line is also fed to lce_params_set as a --set argument.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "params.h"

#define NAME "fuzz.scene"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void check_msg(int rc, const char *err, const char *prefix)
{
    if (rc == LCE_OK) return;
    if (rc != LCE_EPARSE) {
        fprintf(stderr, "unexpected code %d: %s\n", rc, err);
        abort();
    }
    size_t n = strlen(err);
    if (n == 0 || strchr(err, '\n') || strncmp(err, prefix, strlen(prefix)) != 0) {
        fprintf(stderr, "bad message shape: [%s]\n", err);
        abort();
    }
}

/* The physical part of the struct: everything before the bookkeeping fields. */
static int same_values(const lce_params *a, const lce_params *b)
{
    return memcmp(a, b, offsetof(lce_params, name)) == 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static char out[16384];
    char err[512];
    lce_params p, q;

    lce_params_defaults(&p);
    err[0] = '\0';
    int rc = lce_params_read_buffer(&p, NAME, (const char *)data, size, err, sizeof err);
    check_msg(rc, err, NAME);
    if (rc == LCE_OK) {
        err[0] = '\0';
        int vrc = lce_params_validate(&p, err, sizeof err);
        check_msg(vrc, err, NAME);

        int n = lce_params_write(&p, out, sizeof out);
        if (n <= 0 || (size_t)n >= sizeof out) abort();
        lce_params_defaults(&q);
        err[0] = '\0';
        int rc2 = lce_params_read_buffer(&q, "rt.scene", out, (size_t)n, err, sizeof err);
        if (rc2 != LCE_OK) {
            fprintf(stderr, "round trip does not parse: %s\n%s", err, out);
            abort();
        }
        if (!same_values(&p, &q)) {
            fprintf(stderr, "round trip changed a value:\n%s", out);
            abort();
        }
        int vrc2 = lce_params_validate(&q, err, sizeof err);
        if ((vrc == LCE_OK) != (vrc2 == LCE_OK)) abort();
    }

    /* First line as a --set argument on top of the defaults. */
    char kv[300];
    size_t l = 0;
    while (l < size && l < sizeof kv - 1 && data[l] != '\n' && data[l] != '\0') l++;
    memcpy(kv, data, l);
    kv[l] = '\0';
    lce_params_defaults(&p);
    lce_params r = p;
    err[0] = '\0';
    rc = lce_params_set(&p, kv, err, sizeof err);
    check_msg(rc, err, "--set: ");
    if (rc != LCE_OK && !same_values(&p, &r)) {
        /* a refused --set must not have changed anything */
        fprintf(stderr, "refused --set changed the struct: %s\n", kv);
        abort();
    }
    return 0;
}
