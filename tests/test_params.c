/* test_params.c -- the scene parser (src/io/params.c): shipped scenes, the `params` round
 * trip, --set, and a table of bad inputs (issues 2 and 7), each refused with LCE_EPARSE and
 * one line "FILE:LINE: key 'x': reason".  Run from the repository root (make test).
 */
#include <check.h>
#include <glob.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "params.h"
#include "util_check.h"

#define NAME "t.scene"
#define ERRLEN 1024

/* ---------------------------------------------------------------- helpers */

static int key_index(const char *name)
{
    for (int k = 0; k < lce_params_nkeys(); k++)
        if (strcmp(lce_params_key(k), name) == 0) return k;
    return -1;
}

/* The physical values: everything before the bookkeeping fields (name, file, line_of). */
static int same_values(const lce_params *a, const lce_params *b)
{
    return memcmp(a, b, offsetof(lce_params, name)) == 0;
}

/* Name the first key whose printed value differs (for failure messages). */
static const char *first_difference(const lce_params *a, const lce_params *b)
{
    char va[64], vb[64];
    for (int k = 0; k < lce_params_nkeys(); k++) {
        lce_params_format(a, k, va, sizeof va);
        lce_params_format(b, k, vb, sizeof vb);
        if (strcmp(va, vb) != 0) return lce_params_key(k);
    }
    return "(none printed)";
}

/* Parse text as the file NAME and, if that passes, validate it. */
static int parse_validate(const char *text, size_t len, lce_params *p, char *err)
{
    lce_params_defaults(p);
    err[0] = '\0';
    int rc = lce_params_read_buffer(p, NAME, text, len, err, ERRLEN);
    if (rc == LCE_OK) rc = lce_params_validate(p, err, ERRLEN);
    return rc;
}

static void assert_one_line(const char *err)
{
    ck_assert_msg(err[0] != '\0', "empty message");
    ck_assert_msg(strchr(err, '\n') == NULL, "message is more than one line: [%s]", err);
}

/* Write len bytes to a fresh file in dir; returns the path (static buffer). */
static const char *write_file(const char *dir, const char *base, const char *text, size_t len)
{
    static char path[512];
    snprintf(path, sizeof path, "%s/%s", dir, base);
    FILE *f = fopen(path, "wb");
    ck_assert_ptr_nonnull(f);
    ck_assert_uint_eq(fwrite(text, 1, len, f), len);
    ck_assert_int_eq(fclose(f), 0);
    return path;
}

static char *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    ck_assert_msg(f != NULL, "cannot open %s", path);
    char *buf = malloc(1 << 20);
    ck_assert_ptr_nonnull(buf);
    *len = fread(buf, 1, (1 << 20) - 1, f);
    buf[*len] = '\0';
    fclose(f);
    return buf;
}

static char tmpdir[64];

static void make_tmpdir(void)
{
    snprintf(tmpdir, sizeof tmpdir, "/tmp/lce_test_params.XXXXXX");
    ck_assert_ptr_nonnull(mkdtemp(tmpdir));
}

static void remove_tmpdir(void)
{
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    if (system(cmd) != 0) fprintf(stderr, "could not remove %s\n", tmpdir);
}

/* ---------------------------------------------------------------- shipped scenes */

/* Every key of the scene contract (n_s, n_z, dt are the program's choice and may be absent). */
static const char *const SCENE_KEYS[] = {
    "L", "w", "h", "E", "rho", "tau", "Gamma", "d", "zeta", "C_th", "C_ch", "c_s", "k_a",
    "h_c", "T_env", "T_0", "U_minus_Delta", "J", "alpha", "lit_from", "lit_to", "pulse_on",
    "pulse_off", "bc", "effects", "decay", "inertia", "tip_angle0", "gravity", "damping",
    "t_end", "dt_out", NULL};

START_TEST(test_every_scene_parses)
{
    glob_t g;
    ck_assert_int_eq(glob("data/*.scene", 0, NULL, &g), 0);
    ck_assert_uint_ge(g.gl_pathc, 3);
    for (size_t i = 0; i < g.gl_pathc; i++) {
        lce_params p;
        char err[ERRLEN] = "";
        lce_params_defaults(&p);
        int rc = lce_params_read_file(&p, g.gl_pathv[i], err, sizeof err);
        ck_assert_msg(rc == LCE_OK, "%s: %s", g.gl_pathv[i], err);
        rc = lce_params_validate(&p, err, sizeof err);
        ck_assert_msg(rc == LCE_OK, "%s: %s", g.gl_pathv[i], err);
        for (int j = 0; SCENE_KEYS[j]; j++)
            ck_assert_msg(p.line_of[key_index(SCENE_KEYS[j])] > 0, "%s does not set %s",
                          g.gl_pathv[i], SCENE_KEYS[j]);
        ck_assert_str_eq(p.file, g.gl_pathv[i]);
    }
    globfree(&g);
}
END_TEST

static void load(lce_params *p, const char *path)
{
    char err[ERRLEN] = "";
    lce_params_defaults(p);
    ck_assert_msg(lce_params_read_file(p, path, err, sizeof err) == LCE_OK, "%s", err);
    ck_assert_msg(lce_params_validate(p, err, sizeof err) == LCE_OK, "%s", err);
}

/* The scene table of the scene contract (docs/keys.md). */
START_TEST(test_scene_values)
{
    lce_params p;
    load(&p, "data/photostress.scene");
    ck_assert_str_eq(p.name, "photostress");
    ck_assert_int_eq(p.bc, LCE_BC_CLAMPED_CLAMPED);
    ck_assert(p.alpha == 0 && p.J == 400 && p.h_c == 25);
    ck_assert(p.lit_from == 0.45 && p.lit_to == 0.60);
    ck_assert(p.pulse_on == 0.2 && p.pulse_off == 1.0);
    ck_assert(p.inertia == 0 && p.effects == LCE_FX_BOTH && p.t_end == 150);
    ck_assert(p.dt_out == 0.05);

    load(&p, "data/bend.scene");
    ck_assert_str_eq(p.name, "bend");
    ck_assert_int_eq(p.bc, LCE_BC_CLAMPED_FREE);
    ck_assert(p.alpha == 0 && p.J == 400 && p.h_c == 5);
    ck_assert(p.lit_from == 0 && p.lit_to == 1 && p.pulse_off == 0);
    ck_assert(p.inertia == 0 && p.effects == LCE_FX_BOTH && p.t_end == 30);
    ck_assert(p.dt_out == 0.05);

    load(&p, "data/oscill.scene");
    ck_assert_str_eq(p.name, "oscill");
    ck_assert_int_eq(p.bc, LCE_BC_CLAMPED_FREE);
    ck_assert(p.alpha == 1.5707963267948966 && p.J == 1e4 && p.h_c == 5);
    ck_assert(p.lit_from == 0 && p.lit_to == 1 && p.pulse_off == 0);
    ck_assert(p.inertia == 1 && p.effects == LCE_FX_CHEMICAL && p.t_end == 10);
    ck_assert(p.tip_angle0 == -0.05 && p.dt_out == 1e-3);

    /* Table 2 defaults shared by every scene */
    ck_assert(p.L == 5e-3 && p.w == 5e-3 && p.h == 10e-6 && p.E == 100e6 && p.rho == 1200);
    ck_assert(p.tau == 1e4 && p.Gamma == 1e-3 && p.d == 8e-6 && p.zeta == 12.5e4);
    ck_assert(p.C_th == 3e-4 && p.C_ch == 8e-3 && p.c_s == 1666 && p.k_a == 0.2);
    ck_assert(p.T_env == 296 && p.T_0 == 296 && p.U_minus_Delta == 0 && p.decay == 0);
}
END_TEST

START_TEST(test_defaults_validate)
{
    lce_params p;
    char err[ERRLEN] = "";
    lce_params_defaults(&p);
    ck_assert_msg(lce_params_validate(&p, err, sizeof err) == LCE_OK, "%s", err);
    ck_assert(p.L == 5e-3 && p.h == 10e-6 && p.E == 100e6 && p.tau == 1e4);
    ck_assert(p.lit_from == 0 && p.lit_to == 1 && p.pulse_on == 0 && p.pulse_off == 0);
    ck_assert(p.effects == LCE_FX_BOTH && p.decay == 0 && p.U_minus_Delta == 0);
    for (int k = 0; k < lce_params_nkeys(); k++) ck_assert_int_eq(p.line_of[k], 0);
}
END_TEST

START_TEST(test_key_table)
{
    int n = lce_params_nkeys();
    ck_assert_int_gt(n, 0);
    ck_assert_int_le(n, LCE_PARAMS_MAXKEYS);
    ck_assert_ptr_null(lce_params_key(-1));
    ck_assert_ptr_null(lce_params_key(n));
    for (int j = 0; SCENE_KEYS[j]; j++)
        ck_assert_msg(key_index(SCENE_KEYS[j]) >= 0, "key %s missing", SCENE_KEYS[j]);
    ck_assert_int_ge(key_index("n_s"), 0);
    ck_assert_int_ge(key_index("n_z"), 0);
    ck_assert_int_ge(key_index("dt"), 0);
    for (int a = 0; a < n; a++)
        for (int b = a + 1; b < n; b++) ck_assert_str_ne(lce_params_key(a), lce_params_key(b));
    char buf[8];
    lce_params p;
    lce_params_defaults(&p);
    ck_assert_int_eq(lce_params_format(&p, -1, buf, sizeof buf), -1);
    ck_assert_int_eq(lce_params_format(&p, n, buf, sizeof buf), -1);
}
END_TEST

/* ---------------------------------------------------------------- round trip */

static void round_trip(const lce_params *p, const char *what)
{
    static char buf[1 << 16];
    char err[ERRLEN] = "";
    int n = lce_params_write(p, buf, sizeof buf);
    ck_assert_msg(n > 0 && (size_t)n < sizeof buf, "%s: write failed", what);
    ck_assert_uint_eq(strlen(buf), (size_t)n);
    /* one "key = value" line per key, in table order */
    int lines = 0;
    for (int i = 0; i < n; i++) lines += buf[i] == '\n';
    ck_assert_int_eq(lines, lce_params_nkeys());

    lce_params q;
    lce_params_defaults(&q);
    int rc = lce_params_read_buffer(&q, "rt.scene", buf, (size_t)n, err, sizeof err);
    ck_assert_msg(rc == LCE_OK, "%s: output does not parse: %s", what, err);
    ck_assert_msg(same_values(p, &q), "%s: round trip changed %s", what, first_difference(p, &q));
    for (int k = 0; k < lce_params_nkeys(); k++) ck_assert_int_eq(q.line_of[k], k + 1);

    /* and printing again gives the same text */
    static char buf2[1 << 16];
    ck_assert_int_eq(lce_params_write(&q, buf2, sizeof buf2), n);
    ck_assert_str_eq(buf, buf2);
}

START_TEST(test_round_trip_scenes)
{
    glob_t g;
    ck_assert_int_eq(glob("data/*.scene", 0, NULL, &g), 0);
    for (size_t i = 0; i < g.gl_pathc; i++) {
        lce_params p;
        load(&p, g.gl_pathv[i]);
        round_trip(&p, g.gl_pathv[i]);
    }
    globfree(&g);
    lce_params d;
    lce_params_defaults(&d);
    round_trip(&d, "defaults");
}
END_TEST

/* Values whose shortest decimal needs all 17 digits, every enum word, both booleans. */
START_TEST(test_round_trip_every_key_bit_exact)
{
    lce_params p, q;
    char err[ERRLEN], v[64], kv[128];
    lce_params_defaults(&p);
    for (int k = 0; k < lce_params_nkeys(); k++) {
        lce_params_format(&p, k, v, sizeof v);
        /* nudge a double by one ulp, down or else up, or make a zero 1/3; integer and
         * word keys refuse such values and keep theirs */
        double d = strtod(v, NULL);
        double tries[2] = {d == 0 ? 1.0 / 3.0 : nextafter(d, 0.0), nextafter(d, 2 * d + 1)};
        for (int t = 0; t < 2; t++) {
            snprintf(kv, sizeof kv, "%s=%.17g", lce_params_key(k), tries[t]);
            q = p;
            if (lce_params_set(&q, kv, err, sizeof err) == LCE_OK) {
                p = q;
                break;
            }
        }
    }
    /* spot check that the nudges happened and are not representable in 15 digits */
    ck_assert(p.L != 5e-3 && p.E != 100e6 && p.mesh_grade != 1 && p.alpha == 1.0 / 3.0);
    ck_assert(p.n_s == 40 && p.bc == LCE_BC_CLAMPED_FREE);
    round_trip(&p, "nudged values");

    static const char *const words[][4] = {
        {"bc", "clamped-clamped", "clamped-free", NULL},
        {"effects", "both", "chemical", "thermal"},
        {"decay", "on", "off", NULL},
        {"inertia", "on", "off", NULL},
        {"adapt", "on", "off", NULL},
        {"heat_model", "auto", "cn", "lumped"},
    };
    for (size_t i = 0; i < sizeof words / sizeof words[0]; i++)
        for (int j = 1; j < 4 && words[i][j]; j++) {
            lce_params_defaults(&p);
            snprintf(kv, sizeof kv, "%s = %s", words[i][0], words[i][j]);
            ck_assert_msg(lce_params_set(&p, kv, err, sizeof err) == LCE_OK, "%s", err);
            ck_assert_int_eq(lce_params_format(&p, key_index(words[i][0]), v, sizeof v),
                             (int)strlen(words[i][j]));
            ck_assert_str_eq(v, words[i][j]);
            round_trip(&p, kv);
        }

    /* -0 is in range for keys >= 0 and keeps its sign */
    lce_params_defaults(&p);
    ck_assert(lce_params_set(&p, "gravity=-0", err, sizeof err) == LCE_OK);
    ck_assert(signbit(p.gravity));
    round_trip(&p, "-0");
    /* smallest normal double is accepted and survives */
    ck_assert(lce_params_set(&p, "U_minus_Delta=2.2250738585072014e-308", err, sizeof err) == LCE_OK);
    ck_assert(p.U_minus_Delta == 2.2250738585072014e-308);
    round_trip(&p, "DBL_MIN");
}
END_TEST

START_TEST(test_write_small_buffer)
{
    lce_params p;
    lce_params_defaults(&p);
    char big[1 << 14];
    int n = lce_params_write(&p, big, sizeof big);
    ck_assert_int_gt(n, 0);
    /* every size short of n+1 reports failure and never writes past len */
    for (size_t len = 0; len <= (size_t)n; len += (len < 64 ? 1 : 97)) {
        char buf[1 << 14];
        memset(buf, 'Z', sizeof buf);
        ck_assert_int_eq(lce_params_write(&p, buf, len), -1);
        size_t i = len;   /* one assertion per size: per byte, ASan made this 1.6M checks */
        while (i < sizeof buf && buf[i] == 'Z') i++;
        ck_assert_msg(i == sizeof buf, "wrote past %zu (at %zu)", len, i);
        if (len > 0) ck_assert_int_eq(buf[len - 1], '\0');
    }
    char exact[1 << 14];
    ck_assert_int_eq(lce_params_write(&p, exact, (size_t)n + 1), n);
    ck_assert_str_eq(exact, big);
}
END_TEST

/* ---------------------------------------------------------------- --set */

START_TEST(test_set_overrides)
{
    lce_params p;
    char err[ERRLEN] = "";
    load(&p, "data/photostress.scene");
    ck_assert(lce_params_set(&p, "J=1000", err, sizeof err) == LCE_OK);
    ck_assert(lce_params_set(&p, "h_c = 5", err, sizeof err) == LCE_OK);
    ck_assert(lce_params_set(&p, "bc=clamped-free", err, sizeof err) == LCE_OK);
    ck_assert(lce_params_set(&p, "J=2000", err, sizeof err) == LCE_OK); /* repeatable: last wins */
    ck_assert(lce_params_set(&p, "n_s=+80", err, sizeof err) == LCE_OK);
    ck_assert(lce_params_set(&p, "dt\t=\t0.01", err, sizeof err) == LCE_OK);
    ck_assert(p.J == 2000 && p.h_c == 5 && p.bc == LCE_BC_CLAMPED_FREE && p.n_s == 80 && p.dt == 0.01);
    ck_assert_int_eq(p.line_of[key_index("J")], -1);
    ck_assert_int_eq(p.line_of[key_index("L")], 4); /* untouched keys keep their file line */
    ck_assert_msg(lce_params_validate(&p, err, sizeof err) == LCE_OK, "%s", err);
    /* --set then printed and re-read: the override is in the output */
    round_trip(&p, "photostress --set");
}
END_TEST

START_TEST(test_set_range_checked)
{
    lce_params p, before;
    char err[ERRLEN];
    load(&p, "data/bend.scene");
    before = p;
    static const struct { const char *kv, *key, *reason; } bad[] = {
        {"L=0", "L", "out of range"},
        {"h=-1e-6", "h", "out of range"},
        {"n_z=0", "n_z", "out of range"},
        {"n_s=40.0", "n_s", "whole number"},
        {"J=nan", "J", "not a finite number"},
        {"E=1e400", "E", "cannot be represented"},
        {"Gamma=1e-400", "Gamma", "cannot be represented"},
        {"pulse_on=-0.2", "pulse_on", "out of range"},
        {"bc=free", "bc", "unknown word 'free'"},
        {"effects=mechanical", "effects", "one of: both, chemical, thermal"},
        {"nosuchkey=1", "nosuchkey", "unknown key"},
        {"L", "L", "missing '='"},
        {"L=", "L", "missing value"},
        {"=5", "", "missing key"},
        {"L=1=2", "L", "more than one '='"},
        {"L=1e-3#x", "L", "'#'"},
        {"L=1e-3\n", "L=1e-3\\x0a", "control character"},
        {"", "", "missing '='"},
        {"L=0x1p-8", "L", "not a decimal number"},
        {"L=5e-3 5", "L", "trailing garbage"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        err[0] = '\0';
        int rc = lce_params_set(&p, bad[i].kv, err, sizeof err);
        ck_assert_msg(rc == LCE_EPARSE, "--set %s: rc %d", bad[i].kv, rc);
        assert_one_line(err);
        char prefix[128];
        snprintf(prefix, sizeof prefix, "--set: key '%s': ", bad[i].key);
        ck_assert_msg(strncmp(err, prefix, strlen(prefix)) == 0, "--set %s: [%s], want prefix [%s]",
                      bad[i].kv, err, prefix);
        ck_assert_msg(strstr(err, bad[i].reason) != NULL, "--set %s: [%s] lacks [%s]", bad[i].kv, err,
                      bad[i].reason);
        ck_assert_msg(same_values(&p, &before), "refused --set %s changed the parameters", bad[i].kv);
    }
}
END_TEST

/* A cross-key error names where the offending key was last set. */
START_TEST(test_validate_names_origin)
{
    lce_params p;
    char err[ERRLEN] = "";
    load(&p, "data/photostress.scene");
    ck_assert(lce_params_set(&p, "lit_to=0.3", err, sizeof err) == LCE_OK);
    ck_assert_int_eq(lce_params_validate(&p, err, sizeof err), LCE_EPARSE);
    ck_assert_msg(strncmp(err, "--set: key 'lit_to': ", 21) == 0, "[%s]", err);
    ck_assert_ptr_nonnull(strstr(err, "lit_from"));

    load(&p, "data/photostress.scene");
    ck_assert(lce_params_set(&p, "tip_angle0=0.1", err, sizeof err) == LCE_OK);
    ck_assert_int_eq(lce_params_validate(&p, err, sizeof err), LCE_EPARSE);
    ck_assert_msg(strncmp(err, "--set: key 'tip_angle0': ", 25) == 0, "[%s]", err);

    /* file only: the later line carries the error */
    const char *t = "lit_to = 0.5\nL = 5e-3\nlit_from = 0.5\n";
    ck_assert_int_eq(parse_validate(t, strlen(t), &p, err), LCE_EPARSE);
    ck_assert_str_eq(err, "t.scene:3: key 'lit_from': lit_from (0.5) must be less than lit_to (0.5)");

    /* defaults only: no file to name */
    lce_params_defaults(&p);
    p.lit_from = 0.9;
    p.lit_to = 0.1;
    ck_assert_int_eq(lce_params_validate(&p, err, sizeof err), LCE_EPARSE);
    ck_assert_msg(strstr(err, "key 'lit_to'") != NULL, "[%s]", err);
    assert_one_line(err);
}
END_TEST

/* ---------------------------------------------------------------- bad input table */

typedef struct {
    const char *what;
    const char *text;
    size_t len;          /* 0: strlen(text) */
    int line;            /* expected line; 0: message "t.scene: ..." without a line */
    const char *key;     /* expected key; NULL: no key in the message */
    const char *reason;  /* substring of the reason */
} bad_case;

#define B(what, text, line, key, reason) {what, text, 0, line, key, reason}
#define BL(what, text, line, key, reason) {what, text, sizeof text - 1, line, key, reason}

static const bad_case BAD[] = {
    B("empty file", "", 0, NULL, "empty scene"),
    B("only comments and blanks", "# nothing\n\n   \t\n# more\n", 0, NULL, "empty scene"),
    BL("binary garbage (ELF)", "\x7f" "ELF\x02\x01\x01\x00\x00\x00", 1, "", "NUL byte"),
    BL("binary garbage (control bytes)", "\x01\x02\x03\xff\xfe", 1, "", "control character 0x01"),
    BL("NUL in line 3", "L = 5e-3\nw = 5e-3\nh = 1\x00" "0e-6\n", 3, "", "NUL byte"),
    B("bare CR inside a line", "L = 5e-3\rw = 1\n", 1, "", "control character 0x0d"),
    B("unknown key", "foo = 1\n", 1, "foo", "unknown key"),
    B("unknown key after good lines", "L = 5e-3\nw = 5e-3\nLength = 2\n", 3, "Length", "unknown key"),
    B("key is case sensitive", "l = 5e-3\n", 1, "l", "unknown key"),
    B("bad character in key", "L-x = 1\n", 1, "L-x", "bad character"),
    B("space inside key", "dt out = 1\n", 1, "dt out", "bad character"),
    B("duplicate key", "L = 5e-3\nw = 5e-3\nL = 6e-3\n", 3, "L", "duplicate key (first set on line 1)"),
    B("duplicate with same value", "bc = clamped-free\n\nbc = clamped-free\n", 3, "bc", "duplicate"),
    B("missing '='", "L 5e-3\n", 1, "L", "missing '='"),
    B("tab instead of '='", "L\t5e-3\n", 1, "L", "missing '='"),
    B("'=' inside comment only", "L # = 5e-3\n", 1, "L", "missing '='"),
    B("missing value", "L =\n", 1, "L", "missing value"),
    B("missing value before comment", "L =   # later\n", 1, "L", "missing value"),
    B("missing key", "= 5e-3\n", 1, "", "missing key"),
    B("two '='", "L = 5e-3 = 6e-3\n", 1, "L", "more than one '='"),
    B("malformed number", "L = abc\n", 1, "L", "not a number: 'abc'"),
    B("number with unit", "L = 5e-3m\n", 1, "L", "trailing garbage after the number: '5e-3m'"),
    B("two numbers", "L = 5e-3 5\n", 1, "L", "trailing garbage"),
    B("decimal comma", "L = 5,0e-3\n", 1, "L", "trailing garbage"),
    B("semicolon", "E = 100e6;\n", 1, "E", "trailing garbage"),
    B("incomplete exponent", "E = 1e\n", 1, "E", "trailing garbage"),
    B("hexadecimal float", "L = 0x1p-8\n", 1, "L", "not a decimal number"),
    B("signed hexadecimal", "gravity = -0X1P3\n", 1, "gravity", "not a decimal number"),
    B("letter x after a number", "E = 1e8x\n", 1, "E", "trailing garbage after the number: '1e8x'"),
    B("nan", "L = nan\n", 1, "L", "not a finite number"),
    B("NaN", "E = NaN\n", 1, "E", "not a finite number"),
    B("inf", "E = inf\n", 1, "E", "not a finite number"),
    B("-Infinity", "T_0 = -Infinity\n", 1, "T_0", "not a finite number"),
    B("overflow 1e400", "E = 1e400\n", 1, "E", "cannot be represented as a double"),
    B("underflow 1e-400", "Gamma = 1e-400\n", 1, "Gamma", "cannot be represented as a double"),
    B("subnormal 1e-310", "C_ch = 1e-310\n", 1, "C_ch", "cannot be represented as a double"),
    B("huge 1e308 length", "L = 1e308\n", 1, "L", "out of range"),
    B("huge 1e308 modulus", "E = 1e308\n", 1, "E", "out of range"),
    B("L = 0", "L = 0\n", 1, "L", "must be > 0"),
    B("negative L", "L = -5e-3\n", 1, "L", "must be > 0"),
    B("w = 0", "w = 0\n", 1, "w", "must be > 0"),
    B("negative h", "h = -10e-6\n", 1, "h", "must be > 0"),
    B("E = 0", "E = 0\n", 1, "E", "must be > 0"),
    B("negative rho", "rho = -1200\n", 1, "rho", "must be > 0"),
    B("d = 0", "d = 0\n", 1, "d", "must be > 0"),
    B("c_s = 0", "c_s = 0\n", 1, "c_s", "must be > 0"),
    B("negative k_a", "k_a = -0.2\n", 1, "k_a", "must be > 0"),
    B("negative h_c", "h_c = -1\n", 1, "h_c", "must be >= 0"),
    B("T_0 = 0 K", "T_0 = 0\n", 1, "T_0", "must be > 0"),
    B("n_s = 0", "n_s = 0\n", 1, "n_s", "out of range"),
    B("n_z = 0", "n_z = 0\n", 1, "n_z", "out of range"),
    B("negative n_s", "n_s = -40\n", 1, "n_s", "out of range"),
    B("n_s = 1e9 elements", "n_s = 1000000000\n", 1, "n_s", "out of range"),
    B("n_z written 1e9", "n_z = 1e9\n", 1, "n_z", "whole number"),
    B("n_s = 40.0", "n_s = 40.0\n", 1, "n_s", "whole number"),
    B("n_s not a number", "n_s = many\n", 1, "n_s", "not an integer"),
    B("n_s overflows long", "n_s = 99999999999999999999999\n", 1, "n_s", "out of range"),
    B("1e9 cells n_s*n_z", "n_s = 100000\nn_z = 10000\n", 2, "n_z", "more than 4e6"),
    B("lit_from > lit_to", "lit_from = 0.6\nlit_to = 0.5\n", 2, "lit_to", "must be less than lit_to"),
    B("lit_from == lit_to", "lit_to = 0.5\nlit_from = 0.5\n", 2, "lit_from", "must be less than"),
    B("lit_to > 1", "lit_to = 1.5\n", 1, "lit_to", "out of range"),
    B("negative pulse_on", "pulse_on = -0.2\n", 1, "pulse_on", "must be >= 0"),
    B("negative pulse_off", "pulse_off = -1\n", 1, "pulse_off", "must be >= 0"),
    B("pulse_off without pulse_on", "pulse_off = 1\n", 1, "pulse_off", "pulse_on must be > 0 when pulse_off > 0"),
    B("unknown bc", "bc = clamped\n", 1, "bc", "unknown word 'clamped'"),
    B("bc wrong case", "bc = Clamped-Free\n", 1, "bc", "one of: clamped-clamped, clamped-free"),
    B("bc quoted", "bc = \"clamped-free\"\n", 1, "bc", "unknown word"),
    B("unknown effects", "effects = all\n", 1, "effects", "one of: both, chemical, thermal"),
    B("decay yes", "decay = yes\n", 1, "decay", "one of: off, on"),
    B("inertia 1", "inertia = 1\n", 1, "inertia", "one of: off, on"),
    B("unknown heat_model", "heat_model = fem\n", 1, "heat_model", "unknown word"),
    B("tip_angle0 with clamped-clamped", "bc = clamped-clamped\ntip_angle0 = 0.1\n", 2, "tip_angle0", "clamped-free"),
    B("dt_min > dt", "dt = 1e-3\ndt_min = 1e-2\n", 2, "dt_min", "must not exceed dt"),
    B("h >= L", "L = 1e-5\nh = 1e-5\n", 2, "h", "less than L"),
    B("too many history rows", "t_end = 1e9\ndt_out = 1e-3\n", 2, "dt_out", "history rows"),
    B("BOM not at the start", "L = 5e-3\n\xEF\xBB\xBFw = 5e-3\n", 2, "\\xef\\xbb\\xbfw", "bad character"),
    B("error on CRLF line 2", "L = 5e-3\r\nfoo = 1\r\n", 2, "foo", "unknown key"),
    B("error after BOM on line 1", "\xEF\xBB\xBF" "foo = 1\n", 1, "foo", "unknown key"),
    B("no newline at end, bad last line", "L = 5e-3\nw = -1", 2, "w", "out of range"),
};
#define NBAD ((int)(sizeof BAD / sizeof BAD[0]))

static void check_bad(const char *what, const char *text, size_t len, int line, const char *key,
                      const char *reason)
{
    lce_params p;
    char err[ERRLEN];
    int rc = parse_validate(text, len, &p, err);
    ck_assert_msg(rc == LCE_EPARSE, "%s: rc %d, want LCE_EPARSE (%s)", what, rc, err);
    assert_one_line(err);
    char prefix[256];
    if (key && line > 0) snprintf(prefix, sizeof prefix, NAME ":%d: key '%s': ", line, key);
    else if (key) snprintf(prefix, sizeof prefix, NAME ": key '%s': ", key);
    else snprintf(prefix, sizeof prefix, NAME ": ");
    ck_assert_msg(strncmp(err, prefix, strlen(prefix)) == 0, "%s: [%s], want prefix [%s]", what, err,
                  prefix);
    ck_assert_msg(strstr(err + strlen(prefix), reason) != NULL, "%s: [%s] lacks [%s]", what, err, reason);
    ck_assert_msg(strlen(err) < 400, "%s: message of %zu bytes", what, strlen(err));
}

/* Keys with no effect in the chosen model are said, once each; the scenes as shipped say
 * nothing (photostress runs decay = on: its 150 s make decay = off cost ~1.5e-3 of the
 * saturation stress, above its target 1e-3, which the run's own bound says: split_decay.c,
 * test_decay); the list keeps
 * LCE_WARN_MAX messages and counts the rest. */
START_TEST(test_warnings)
{
    const char *scenes[] = {"data/photostress.scene", "data/bend.scene", "data/oscill.scene"};
    char err[512];
    for (int i = 0; i < 3; i++) {
        lce_params p;
        lce_params_defaults(&p);
        ck_assert_int_eq(lce_params_read_file(&p, scenes[i], err, sizeof err), LCE_OK);
        lce_warnings w;
        lce_warn_init(&w);
        lce_params_warnings(&p, &w);
        if (i == 0) {
            /* decay = off alone: no a-priori warning (its bound is carried along the run,
             * split_decay.c; test_decay) */
            ck_assert_int_eq(lce_params_set(&p, "decay=off", err, sizeof err), LCE_OK);
            lce_params_warnings(&p, &w);
            ck_assert_msg(w.n == 0, "%s with decay = off warns: %s", scenes[i], w.msg[0]);
        }
        ck_assert_msg(w.n == 0, "%s warns: %s", scenes[i], w.msg[0]);
        ck_assert_int_eq(lce_params_set(&p, "decay=off", err, sizeof err), LCE_OK);
        ck_assert_int_eq(lce_params_set(&p, "U_minus_Delta=3e5", err, sizeof err), LCE_OK);
        ck_assert_int_eq(lce_params_set(&p, "tau=1e5", err, sizeof err), LCE_OK);
        lce_params_warnings(&p, &w);
        lce_params_warnings(&p, &w);   /* the same messages again: kept once */
        ck_assert_int_eq(w.n, 2);
        ck_assert_ptr_nonnull(strstr(w.msg[0], "U_minus_Delta"));
        ck_assert_ptr_nonnull(strstr(w.msg[1], "tau"));
        lce_warn_init(&w);
        ck_assert_int_eq(lce_params_set(&p, "tau=100", err, sizeof err), LCE_OK);
        lce_params_warnings(&p, &w);
        ck_assert_int_eq(w.n, 2);   /* tau and U_minus_Delta: no effect with decay = off */
        ck_assert_int_eq(lce_params_set(&p, "decay=on", err, sizeof err), LCE_OK);
        lce_warn_init(&w);
        lce_params_warnings(&p, &w);
        ck_assert_int_eq(w.n, 0);
    }
    lce_warnings w;
    lce_warn_init(&w);
    for (int k = 0; k < LCE_WARN_MAX + 3; k++) lce_warn_add(&w, "message\t%d\n", k);
    ck_assert_int_eq(w.n, LCE_WARN_MAX);
    ck_assert_int_eq(w.dropped, 3);
    ck_assert_str_eq(w.msg[1], "message 1 ");
    /* a message longer than the buffer is cut and says so; one that fits is kept whole */
    static char big[2 * LCE_WARN_LEN];
    memset(big, 'x', sizeof big - 1);
    lce_warn_init(&w);
    lce_warn_add(&w, "%s", big);
    ck_assert_uint_eq(strlen(w.msg[0]), LCE_WARN_LEN - 1);
    ck_assert_str_eq(w.msg[0] + LCE_WARN_LEN - 4, "...");
    ck_assert_int_eq(w.msg[0][LCE_WARN_LEN - 5], 'x');
    big[LCE_WARN_LEN - 1] = '\0';
    lce_warn_add(&w, "%s", big);
    ck_assert_uint_eq(strlen(w.msg[1]), LCE_WARN_LEN - 1);
    ck_assert_int_eq(w.msg[1][LCE_WARN_LEN - 2], 'x');
}
END_TEST

/* The keys of sustained oscillation (eta, rho_inf, tip_mass, tip_force_x/y) warn where
 * they act on nothing: eta and rho_inf without inertia, tip terms on a clamped end, a tip
 * mass with neither inertia nor gravity; and stay silent where they act. */
START_TEST(test_warnings_dynamic_keys)
{
    static const struct { const char *scene, *kv, *want; } C[] = {
        {"data/bend.scene", "eta=1e3", "eta = 1000 Pa s has no effect with inertia = off"},
        {"data/bend.scene", "rho_inf=0.5", "rho_inf = 0.5 has no effect with inertia = off"},
        {"data/bend.scene", "tip_mass=1e-6", "tip_mass = 1e-06 kg has no effect with inertia = off and gravity = 0"},
        {"data/photostress.scene", "tip_force_y=1e-6", "no effect with bc = clamped-clamped"},
        {"data/oscill.scene", "eta=1e3", NULL},
        {"data/oscill.scene", "rho_inf=0.5", NULL},
        {"data/oscill.scene", "tip_mass=1e-6", NULL},
        {"data/bend.scene", "tip_force_y=1e-6", NULL},
    };
    char err[512];
    for (size_t i = 0; i < sizeof C / sizeof *C; i++) {
        lce_params p;
        lce_params_defaults(&p);
        ck_assert_int_eq(lce_params_read_file(&p, C[i].scene, err, sizeof err), LCE_OK);
        ck_assert_int_eq(lce_params_set(&p, "t_end=10", err, sizeof err), LCE_OK);
        ck_assert_int_eq(lce_params_set(&p, C[i].kv, err, sizeof err), LCE_OK);
        lce_warnings w;
        lce_warn_init(&w);
        lce_params_warnings(&p, &w);
        if (!C[i].want) {
            ck_assert_msg(w.n == 0, "%s %s warns: %s", C[i].scene, C[i].kv, w.msg[0]);
            continue;
        }
        ck_assert_msg(w.n == 1 && strstr(w.msg[0], C[i].want), "%s %s: %d warnings, first [%s]",
                      C[i].scene, C[i].kv, w.n, w.n ? w.msg[0] : "");
    }
}
END_TEST

/* Every key has a unit and a meaning (lcebeam keys, docs/keys.md). */
START_TEST(test_key_info)
{
    lce_key_info ki;
    for (int k = 0; k < lce_params_nkeys(); k++) {
        ck_assert_int_eq(lce_params_key_info(k, &ki), LCE_OK);
        ck_assert_str_eq(ki.name, lce_params_key(k));
        ck_assert_msg(ki.unit && ki.unit[0], "key %s has no unit", ki.name);
        ck_assert_msg(ki.doc && strlen(ki.doc) > 8, "key %s has no meaning", ki.name);
        ck_assert(ki.kind != LCE_KEY_WORD || ki.words != NULL);
    }
    ck_assert_int_eq(lce_params_key_info(-1, &ki), LCE_EARG);
    ck_assert_int_eq(lce_params_key_info(lce_params_nkeys(), &ki), LCE_EARG);
}
END_TEST

/* The unit-slip table: each suspicious value gives exactly one warning naming its key;
 * the values just inside each bound give none. */
START_TEST(test_unit_slips)
{
    static const struct { const char *bad, *fine, *word; } cases[] = {
        {"alpha=7", "alpha=6.28", "radians?"},     {"alpha=-90", "alpha=-1.5", "radians?"},
        {"T_env=149", "T_env=150", "kelvin?"},     {"T_0=37", "T_0=296", "kelvin?"},
        {"J=2e6", "J=1e6", "W/m^2?"},              {"h=2e-3", "h=1e-3", "metres?"},
        {"L=0.6", "L=0.5", "metres?"},             {"w=1", "w=0.5", "metres?"},
        {"d=0.01", "d=1e-3", "metres?"},           {"E=1e3", "E=1e4", "pascal?"},
        {"rho=1.2", "rho=50", "kg/m^3?"},          {"c_s=1.666", "c_s=50", "J/(kg K)?"},
        {"C_ch=0.8", "C_ch=0.1", "a fraction?"},   {"C_th=0.03", "C_th=0.01", "per kelvin?"},
        {"gravity=981", "gravity=-100", "m/s^2?"},
    };
    char err[512];
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        for (int pass = 0; pass < 2; pass++) {
            lce_params p;
            lce_params_defaults(&p);
            ck_assert_msg(lce_params_read_file(&p, "data/bend.scene", err, sizeof err) == LCE_OK, "%s", err);
            const char *kv = pass ? cases[i].fine : cases[i].bad;
            ck_assert_msg(lce_params_set(&p, kv, err, sizeof err) == LCE_OK, "%s", err);
            lce_warnings w;
            lce_warn_init(&w);
            lce_params_warnings(&p, &w);
            char key[32];
            snprintf(key, sizeof key, "%.*s = ", (int)strcspn(kv, "="), kv);
            if (pass) {
                ck_assert_msg(w.n == 0, "%s warns: %s", kv, w.msg[0]);
            } else {
                ck_assert_msg(w.n == 1, "%s: %d warnings", kv, w.n);
                ck_assert_msg(!strncmp(w.msg[0], key, strlen(key)) && strstr(w.msg[0], cases[i].word),
                              "%s: [%s]", kv, w.msg[0]);
            }
        }
    }
}
END_TEST

START_TEST(test_suggestions)
{
    static const struct { const char *typo, *want; } cases[] = {
        {"t_ned", "t_end"}, {"gamma", "Gamma"}, {"Tenv", "T_env"}, {"dtout", "dt_out"},
        {"n_x", "n_s"}, {"l", "L"}, {"alfa", "alpha"}, {"damp", NULL}, {"viscosity", NULL}, {"xyz", NULL},
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        const char *got = lce_params_suggest(cases[i].typo, strlen(cases[i].typo));
        if (cases[i].want) ck_assert_msg(got && !strcmp(got, cases[i].want), "%s: %s", cases[i].typo, got ? got : "NULL");
        else ck_assert_msg(got == NULL, "%s: suggested %s", cases[i].typo, got);
    }
}
END_TEST

START_TEST(test_bad_input)
{
    const bad_case *b = &BAD[_i];
    check_bad(b->what, b->text, b->len ? b->len : strlen(b->text), b->line, b->key, b->reason);
}
END_TEST

START_TEST(test_bad_table_size)
{
    ck_assert_int_ge(NBAD, 30);
}
END_TEST

/* A 1 MB line, in the three places it can be. */
START_TEST(test_megabyte_lines)
{
    size_t n = 1 << 20;
    char *t = malloc(n + 64);
    ck_assert_ptr_nonnull(t);

    /* a value: refused as too long, not truncated to a shorter number */
    memcpy(t, "L = 0.", 6);
    memset(t + 6, '0', n);
    memcpy(t + 6 + n, "5\n", 3);
    check_bad("1 MB number", t, strlen(t), 1, "L", "value too long");

    /* a key name: unknown, quoted in a bounded message */
    memset(t, 'L', n);
    memcpy(t + n, " = 1\n", 6);
    char q40[48];
    memset(q40, 'L', 40);
    memcpy(q40 + 40, "...", 4);
    check_bad("1 MB key", t, strlen(t), 1, q40, "unknown key");

    /* a key that is a valid key followed by a 1 MB word without '=' */
    memcpy(t, "L ", 2);
    memset(t + 2, '5', n);
    memcpy(t + 2 + n, "\n", 2);
    check_bad("1 MB line without '='", t, strlen(t), 1, "L", "missing '='");

    /* a 1 MB comment is fine */
    memcpy(t, "L = 6e-3 #", 10);
    memset(t + 10, 'c', n);
    memcpy(t + 10 + n, "\n", 2);
    lce_params p;
    char err[ERRLEN];
    ck_assert_msg(parse_validate(t, strlen(t), &p, err) == LCE_OK, "%s", err);
    ck_assert(p.L == 6e-3);

    /* a 1 MB enum word */
    memcpy(t, "bc = ", 5);
    memset(t + 5, 'x', n);
    memcpy(t + 5 + n, "\n", 2);
    check_bad("1 MB word", t, strlen(t), 1, "bc", "unknown word 'xxxxxxxx");
    free(t);
}
END_TEST

/* A bad line far down the file gets its own number. */
START_TEST(test_line_numbers)
{
    char *t = malloc(20000);
    ck_assert_ptr_nonnull(t);
    size_t o = 0;
    o += (size_t)sprintf(t + o, "\xEF\xBB\xBF# header\r\n");
    for (int i = 0; i < 1000; i++) o += (size_t)sprintf(t + o, i % 2 ? "\r\n" : "   # c %d\n", i);
    o += (size_t)sprintf(t + o, "L = 5e-3\nw = oops\n");
    check_bad("line 1003", t, o, 1003, "w", "not a number");
    free(t);
}
END_TEST

/* Small or absent error buffers are safe and truncated messages stay terminated. */
START_TEST(test_small_error_buffer)
{
    lce_params p;
    char err[8];
    lce_params_defaults(&p);
    memset(err, 'Z', sizeof err);
    ck_assert_int_eq(lce_params_read_buffer(&p, NAME, "foo = 1\n", 8, err, 5), LCE_EPARSE);
    ck_assert_str_eq(err, "t.sc");
    ck_assert_int_eq(err[5], 'Z');
    ck_assert_int_eq(lce_params_read_buffer(&p, NAME, "foo = 1\n", 8, NULL, 0), LCE_EPARSE);
    ck_assert_int_eq(lce_params_read_buffer(&p, NAME, "", 0, NULL, 0), LCE_EPARSE);
    ck_assert_int_eq(lce_params_set(&p, "L=0", NULL, 0), LCE_EPARSE);
    p.lit_from = 1;
    ck_assert_int_eq(lce_params_validate(&p, NULL, 0), LCE_EPARSE);
}
END_TEST

/* ---------------------------------------------------------------- accepted forms */

static void load_text_ok(const char *text, size_t len, lce_params *p)
{
    char err[ERRLEN];
    int rc = parse_validate(text, len, p, err);
    ck_assert_msg(rc == LCE_OK, "refused: %s", err);
}

/* bend.scene with CRLF line ends, with a BOM, with both: the same parameters. */
START_TEST(test_crlf_and_bom)
{
    size_t n;
    char *lf = slurp("data/bend.scene", &n);
    char *crlf = malloc(2 * n + 8);
    ck_assert_ptr_nonnull(crlf);
    size_t m = 3;
    memcpy(crlf, "\xEF\xBB\xBF", 3);
    for (size_t i = 0; i < n; i++) {
        if (lf[i] == '\n') crlf[m++] = '\r';
        crlf[m++] = lf[i];
    }
    lce_params a, b;
    load_text_ok(lf, n, &a);
    load_text_ok(crlf + 3, m - 3, &b); /* CRLF */
    ck_assert_msg(same_values(&a, &b), "CRLF changed %s", first_difference(&a, &b));
    load_text_ok(crlf, m, &b); /* BOM + CRLF */
    ck_assert_msg(same_values(&a, &b), "BOM+CRLF changed %s", first_difference(&a, &b));
    char *bom = malloc(n + 4);
    ck_assert_ptr_nonnull(bom);
    memcpy(bom, "\xEF\xBB\xBF", 3);
    memcpy(bom + 3, lf, n);
    load_text_ok(bom, n + 3, &b); /* BOM + LF */
    ck_assert_msg(same_values(&a, &b), "BOM changed %s", first_difference(&a, &b));
    /* last line without a newline, ending in CR */
    load_text_ok("L = 6e-3\r", 9, &b);
    ck_assert(b.L == 6e-3);
    free(lf);
    free(crlf);
    free(bom);
}
END_TEST

START_TEST(test_accepted_forms)
{
    lce_params p;
    const char *t = "\tL\t=\t6e-3\t# tabs\n"
                    "   w=+4e-3   \n"
                    "h = .5e-5\n"
                    "E = 1E8\n"
                    "rho = 1200.\n"
                    "n_s = +80\n"
                    "n_z=  8  # spaces\n"
                    "bc = clamped-free#comment right after\n"
                    "gravity = -9.81\n"
                    "# comment with '=' = and UTF-8 \xc2\xb5m\n"
                    "\n"
                    "J = 4e+2";
    load_text_ok(t, strlen(t), &p);
    ck_assert(p.L == 6e-3 && p.w == 4e-3 && p.h == 0.5e-5 && p.E == 1e8 && p.rho == 1200);
    ck_assert(p.n_s == 80 && p.n_z == 8 && p.bc == LCE_BC_CLAMPED_FREE && p.gravity == -9.81);
    ck_assert(p.J == 400);
    ck_assert_int_eq(p.line_of[key_index("J")], 12);
    ck_assert_int_eq(p.line_of[key_index("n_z")], 7);
    ck_assert_int_eq(p.line_of[key_index("T_0")], 0);
    ck_assert_str_eq(p.name, "t");
    /* a file sets only some keys: the rest keep their defaults */
    ck_assert(p.T_0 == 296 && p.tau == 1e4);
}
END_TEST

START_TEST(test_scene_name)
{
    lce_params p;
    char err[ERRLEN];
    lce_params_defaults(&p);
    ck_assert(lce_params_read_buffer(&p, "a/b/my.scene", "L=1e-3\n", 7, err, sizeof err) == LCE_OK);
    ck_assert_str_eq(p.name, "my");
    ck_assert_str_eq(p.file, "a/b/my.scene");
    ck_assert(lce_params_read_buffer(&p, "x.txt", "L=1e-3\n", 7, err, sizeof err) == LCE_OK);
    ck_assert_str_eq(p.name, "x.txt");
    /* a path that does not fit is refused, not silently truncated */
    char longp[600];
    memset(longp, 'a', sizeof longp);
    memcpy(longp + sizeof longp - 7, ".scene", 7);
    ck_assert_int_eq(lce_params_read_buffer(&p, longp, "L=1e-3\n", 7, err, sizeof err), LCE_EPARSE);
    ck_assert_ptr_nonnull(strstr(err, "cannot open"));
    assert_one_line(err);
}
END_TEST

/* ---------------------------------------------------------------- files */

START_TEST(test_files)
{
    lce_params p;
    char err[ERRLEN], path[256];
    make_tmpdir();
    lce_params_defaults(&p);

    snprintf(path, sizeof path, "%s/missing.scene", tmpdir);
    ck_assert_int_eq(lce_params_read_file(&p, path, err, sizeof err), LCE_EPARSE);
    char want[512];
    snprintf(want, sizeof want, "%s: cannot open: No such file or directory", path);
    ck_assert_str_eq(err, want);

    ck_assert_int_eq(lce_params_read_file(&p, tmpdir, err, sizeof err), LCE_EPARSE);
    snprintf(want, sizeof want, "%s: cannot open: Is a directory", tmpdir);
    ck_assert_str_eq(err, want);

    snprintf(path, sizeof path, "%s/missing.scene/x.scene", tmpdir);
    ck_assert_int_eq(lce_params_read_file(&p, path, err, sizeof err), LCE_EPARSE);
    ck_assert_ptr_nonnull(strstr(err, ": cannot open: "));

    /* a bad file names its path and line */
    const char *f = write_file(tmpdir, "bad.scene", "L = 5e-3\nn_z = 0\n", 17);
    ck_assert_int_eq(lce_params_read_file(&p, f, err, sizeof err), LCE_EPARSE);
    snprintf(want, sizeof want, "%s:2: key 'n_z': ", f);
    ck_assert_msg(strncmp(err, want, strlen(want)) == 0, "[%s]", err);

    /* empty file on disk */
    f = write_file(tmpdir, "empty.scene", "", 0);
    lce_params_defaults(&p);
    ck_assert_int_eq(lce_params_read_file(&p, f, err, sizeof err), LCE_EPARSE);
    ck_assert_ptr_nonnull(strstr(err, "empty scene"));

    /* 1 MB line on disk */
    size_t n = (1 << 20) + 16;
    char *big = malloc(n);
    ck_assert_ptr_nonnull(big);
    memset(big, '7', n);
    memcpy(big, "J = ", 4);
    big[n - 1] = '\n';
    f = write_file(tmpdir, "big.scene", big, n);
    ck_assert_int_eq(lce_params_read_file(&p, f, err, sizeof err), LCE_EPARSE);
    ck_assert_ptr_nonnull(strstr(err, ":1: key 'J': value too long"));
    free(big);

    /* larger than the parser's limit (16 MB): refused without reading it all as a scene */
    snprintf(path, sizeof path, "%s/huge.scene", tmpdir);
    FILE *h = fopen(path, "wb");
    ck_assert_ptr_nonnull(h);
    ck_assert_int_eq(fseek(h, (16L << 20) + 10, SEEK_SET), 0);
    fputc('\n', h);
    fclose(h);
    ck_assert_int_eq(lce_params_read_file(&p, path, err, sizeof err), LCE_EPARSE);
    ck_assert_ptr_nonnull(strstr(err, "cannot read: larger than"));

    /* unreadable (only meaningful when not root) */
    if (geteuid() != 0) {
        f = write_file(tmpdir, "secret.scene", "L = 5e-3\n", 9);
        chmod(f, 0);
        ck_assert_int_eq(lce_params_read_file(&p, f, err, sizeof err), LCE_EPARSE);
        ck_assert_ptr_nonnull(strstr(err, "cannot open: Permission denied"));
    }
    remove_tmpdir();
}
END_TEST

/* ---------------------------------------------------------------- suite */

static Suite *params_suite(void)
{
    Suite *s = suite_create("params");
    TCase *tc = tcase_create("scenes");
    tcase_add_test(tc, test_every_scene_parses);
    tcase_add_test(tc, test_scene_values);
    tcase_add_test(tc, test_defaults_validate);
    tcase_add_test(tc, test_key_table);
    suite_add_tcase(s, tc);

    tc = tcase_create("round_trip");
    tcase_add_test(tc, test_round_trip_scenes);
    tcase_add_test(tc, test_round_trip_every_key_bit_exact);
    tcase_add_test(tc, test_write_small_buffer);
    suite_add_tcase(s, tc);

    tc = tcase_create("set");
    tcase_add_test(tc, test_set_overrides);
    tcase_add_test(tc, test_set_range_checked);
    tcase_add_test(tc, test_validate_names_origin);
    suite_add_tcase(s, tc);

    tc = tcase_create("bad_input");
    tcase_add_loop_test(tc, test_bad_input, 0, NBAD);
    tcase_add_test(tc, test_bad_table_size);
    tcase_add_test(tc, test_megabyte_lines);
    tcase_add_test(tc, test_line_numbers);
    tcase_add_test(tc, test_small_error_buffer);
    suite_add_tcase(s, tc);

    tc = tcase_create("warnings");
    tcase_add_test(tc, test_warnings);
    tcase_add_test(tc, test_warnings_dynamic_keys);
    tcase_add_test(tc, test_unit_slips);
    tcase_add_test(tc, test_suggestions);
    tcase_add_test(tc, test_key_info);
    suite_add_tcase(s, tc);

    tc = tcase_create("accepted");
    tcase_add_test(tc, test_crlf_and_bom);
    tcase_add_test(tc, test_accepted_forms);
    tcase_add_test(tc, test_scene_name);
    suite_add_tcase(s, tc);

    tc = tcase_create("files");
    tcase_set_timeout(tc, 30);
    tcase_add_test(tc, test_files);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    return check_run(params_suite());
}
