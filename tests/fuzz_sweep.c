/* fuzz_sweep.c -- libFuzzer target for the sweep specification parser (src/sweep/sweep_spec.c
 * over src/io/params.c and src/stages/mesh.c; no file is opened).
 *
 *   make fuzz FUZZ_SECONDS=600     (builds and runs this and fuzz_params)
 *
 * Each input is parsed as a spec by lce_sweep_spec_parse.  Beyond "no crash, no
 * sanitizer report" the target aborts when the contract breaks:
 *   - a failure is LCE_EPARSE (or LCE_ENOMEM) with one non-empty line (no '\n') that
 *     starts with the file name;
 *   - an accepted spec: n_points is the product of the line counts; every line's first,
 *     middle and last value formats, lin/log values lie between the ends and read back
 *     as numbers; the canonical text parses back to the same canonical text;
 *   - small grids (<= 64 points) are validated over the defaults: a failure message has
 *     the same shape and names the point.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sweep.h"

#define NAME "fuzz.sweep"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void check_msg(int rc, const char *err)
{
    if (rc == LCE_OK) return;
    if (rc != LCE_EPARSE && rc != LCE_ENOMEM) {
        fprintf(stderr, "unexpected code %d: %s\n", rc, err);
        abort();
    }
    if (!err[0] || strchr(err, '\n') || strncmp(err, NAME, strlen(NAME)) != 0) {
        fprintf(stderr, "bad message shape: [%s]\n", err);
        abort();
    }
}

static void check_line(const lce_sweep_line *l)
{
    char v[300];
    long js[3] = {0, l->n / 2, l->n - 1};
    for (int k = 0; k < 3; k++) {
        int n = lce_sweep_line_value(l, js[k], v, sizeof v);
        if (n <= 0 || (size_t)n >= sizeof v || strchr(v, '\n') || strchr(v, ',')) abort();
        if (l->kind == LCE_AX_LIN || l->kind == LCE_AX_LOG) {
            char *end;
            double x = strtod(v, &end);
            double lo = fmin(l->a, l->b), hi = fmax(l->a, l->b);
            if (*end || !isfinite(x)) abort();
            /* within the ends up to the rounding of the shortest form */
            if (x < lo - 1e-15 * fabs(lo) - 1e-300 || x > hi + 1e-15 * fabs(hi) + 1e-300) abort();
        }
    }
    if (lce_sweep_line_value(l, l->n, v, sizeof v) != -1) abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char err[1024] = "";
    lce_sweep_spec *s = NULL;
    int rc = lce_sweep_spec_parse(NAME, (const char *)data, size, &s, err, sizeof err);
    check_msg(rc, err);
    if (rc != LCE_OK) {
        if (s) abort();
        return 0;
    }
    double prod = 1;
    for (int k = 0; k < s->n_lines; k++) {
        if (s->line[k].n < 1) abort();
        prod *= (double)s->line[k].n;
        check_line(&s->line[k]);
    }
    if (prod != s->n_points) abort();
    int n = lce_sweep_spec_write(s, "x.scene", NULL, 0);
    if (n <= 0) abort();
    char *a = malloc((size_t)n + 1), *b = NULL;
    if (!a || lce_sweep_spec_write(s, "x.scene", a, (size_t)n + 1) != n) abort();
    lce_sweep_spec *t = NULL;
    if (lce_sweep_spec_parse(NAME, a, (size_t)n, &t, err, sizeof err) != LCE_OK) {
        fprintf(stderr, "canonical text does not parse: %s\n%s", err, a);
        abort();
    }
    int m = lce_sweep_spec_write(t, "x.scene", NULL, 0);
    b = malloc((size_t)m + 1);
    if (!b || m != n || lce_sweep_spec_write(t, "x.scene", b, (size_t)m + 1) != m || strcmp(a, b)) {
        fprintf(stderr, "canonical text changed:\n%s---\n%s", a, b ? b : "");
        abort();
    }
    if (s->n_points <= 64) {
        lce_params base;
        lce_params_defaults(&base);
        err[0] = '\0';
        int vrc = lce_sweep_validate(s, &base, 0, err, sizeof err);
        if (vrc != LCE_OK && (vrc != LCE_EPARSE || !err[0] || strchr(err, '\n') || !strstr(err, "(point "))) {
            fprintf(stderr, "bad point message: [%s]\n", err);
            abort();
        }
    }
    free(a);
    free(b);
    lce_sweep_spec_free(t);
    lce_sweep_spec_free(s);
    return 0;
}
