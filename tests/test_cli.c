/* test_cli.c -- the program's refusals of bad input, through the binary.
 *
 * The binary is $LCE_BIN (default bin/lcebeam; `make test` sets it); if it is missing it is
 * built with `make bin/lcebeam`.  Bad input must give exit status 2, exactly one line on
 * stderr ("FILE:LINE: key 'x': reason", "--set: key 'x': reason" or
 * "FILE: cannot open: reason"), nothing on stdout, and no output directory.  `params`
 * prints a scene that `params` reads back to the same text.  `run` on good input (the
 * solver) is not exercised here.
 */
#include <check.h>
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "params.h"
#include "util_check.h"
#include "util_scene.h"

static char bin[PATH_MAX];      /* absolute path of the program */
static char root[PATH_MAX];     /* repository root (cwd of the test) */
static char tmp[PATH_MAX];      /* scratch directory of this suite */

typedef struct {
    int status;  /* exit status, or 128 + signal */
    char *out, *err;
    size_t nout, nerr;
} result;


/* Run the program with args (NULL-terminated, without argv[0]) in directory cwd
 * (NULL: the repository root); stdout and stderr are captured. */
static result run_in(const char *cwd, const char *const *args)
{
    static int seq;
    char po[PATH_MAX + 32], pe[PATH_MAX + 32];
    snprintf(po, sizeof po, "%s/stdout.%d", tmp, seq);
    snprintf(pe, sizeof pe, "%s/stderr.%d", tmp, seq++);
    const int status = bin_wait(bin_spawn(bin, cwd ? cwd : root, args, po, pe));
    result r;
    r.status = status;
    r.out = read_all(po, &r.nout);
    r.err = read_all(pe, &r.nerr);
    ck_assert_msg(r.out && r.err, "cannot read the captured output of the run");
    unlink(po);
    unlink(pe);
    return r;
}

static result run(const char *const *args) { return run_in(NULL, args); }

static void result_free(result *r)
{
    free(r->out);
    free(r->err);
}

static int path_exists(const char *path)
{
    struct stat st;
    return lstat(path, &st) == 0;
}

/* Write a scene into the scratch directory; returns its absolute path (static buffer). */
static const char *scene(const char *base, const char *text, size_t len)
{
    static char path[PATH_MAX + 64];
    snprintf(path, sizeof path, "%s/%s", tmp, base);
    FILE *f = fopen(path, "wb");
    ck_assert_ptr_nonnull(f);
    ck_assert_uint_eq(fwrite(text, 1, len, f), len);
    ck_assert_int_eq(fclose(f), 0);
    return path;
}

/* Exit status 2, exactly one line on stderr starting with prefix and containing reason,
 * nothing on stdout. */
static void assert_refused(result *r, const char *what, const char *prefix, const char *reason)
{
    ck_assert_msg(r->status == 2, "%s: exit status %d, want 2 (stderr: %s)", what, r->status, r->err);
    ck_assert_msg(r->nout == 0, "%s: stdout not empty: [%s]", what, r->out);
    ck_assert_msg(r->nerr > 0 && r->err[r->nerr - 1] == '\n', "%s: stderr not one line: [%s]", what, r->err);
    ck_assert_msg(memchr(r->err, '\n', r->nerr - 1) == NULL, "%s: stderr has more than one line: [%s]",
                  what, r->err);
    ck_assert_msg(strlen(r->err) == r->nerr, "%s: NUL byte on stderr", what);
    ck_assert_msg(strncmp(r->err, prefix, strlen(prefix)) == 0, "%s: stderr [%s], want prefix [%s]", what,
                  r->err, prefix);
    if (reason)
        ck_assert_msg(strstr(r->err, reason) != NULL, "%s: stderr [%s] lacks [%s]", what, r->err, reason);
}

/* ---------------------------------------------------------------- fixture */

static void setup(void) { bin_setup(bin, root, tmp, "cli"); }
static void teardown(void) { bin_teardown(tmp); }

START_TEST(test_binary_exists)
{
    ck_assert_msg(access(bin, X_OK) == 0, "no program at %s (set LCE_BIN or run make bin/lcebeam)", bin);
}
END_TEST

/* ---------------------------------------------------------------- plain command line */

START_TEST(test_help)
{
    result r = run((const char *[]){"--help", NULL});
    ck_assert_msg(r.status == 0, "--help: exit %d", r.status);
    ck_assert_msg(strstr(r.out, "run") && strstr(r.out, "params") && strstr(r.out, "--set"),
                  "--help text lacks the commands: [%s]", r.out);
    ck_assert_msg(r.nerr == 0, "--help wrote to stderr: [%s]", r.err);
    result_free(&r);
}
END_TEST

START_TEST(test_bad_command_line)
{
    static const struct { const char *args[6]; const char *prefix; } bad[] = {
        {{"frobnicate", NULL}, "lcebeam: unknown command 'frobnicate'"},
        {{"Run", "data/bend.scene", NULL}, "lcebeam: unknown command"},
        {{"run", NULL}, "lcebeam: run needs a scene file"},
        {{"params", NULL}, "lcebeam: params needs a scene file"},
        {{"run", "--out", "x", NULL}, "lcebeam: run needs a scene file"},
        {{"run", "data/bend.scene", "--bogus", NULL}, "lcebeam: unknown argument '--bogus'"},
        {{"params", "data/bend.scene", "--out", "x", NULL}, "lcebeam: unknown argument '--out'"},
        {{"run", "data/bend.scene", "--set", NULL}, "lcebeam: --set: "},
        {{"run", "data/bend.scene", "--out", NULL}, "lcebeam: --out: "},
        {{"keys", "--bogus", NULL}, "lcebeam: keys: unknown option"},
        {{"keys", "alfa", NULL}, "lcebeam: keys: unknown key 'alfa' (did you mean 'alpha'?)"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char what[64];
        snprintf(what, sizeof what, "command line %zu", i);
        result r = run(bad[i].args);
        assert_refused(&r, what, bad[i].prefix, NULL);
        result_free(&r);
    }
    ck_assert(!path_exists("x"));
    /* no arguments at all: status 2, the usage on stderr, nothing on stdout */
    result r = run((const char *[]){NULL});
    ck_assert_int_eq(r.status, 2);
    ck_assert_uint_eq(r.nout, 0);
    ck_assert_ptr_nonnull(strstr(r.err, "usage"));
    result_free(&r);
}
END_TEST

/* ---------------------------------------------------------------- bad scene files */

typedef struct {
    const char *what, *text;
    size_t len;          /* 0: strlen */
    int line;            /* 0: no line in the message */
    const char *key;     /* NULL: no key */
    const char *reason;
} bad_case;

#define C(what, text, line, key, reason) {what, text, 0, line, key, reason}
static const bad_case BAD[] = {
    C("empty file", "", 0, NULL, "empty scene"),
    {"binary garbage", "\x7f" "ELF\x02\x01\x01\x00\x00\xff\xfe", 11, 1, "", "NUL byte"},
    C("unknown key", "L = 5e-3\nfoo = 1\n", 2, "foo", "unknown key"),
    C("duplicate key", "L = 5e-3\nw = 5e-3\nL = 6e-3\n", 3, "L", "duplicate key"),
    C("missing '='", "L 5e-3\n", 1, "L", "missing '='"),
    C("malformed number", "E = 1e8x\n", 1, "E", "trailing garbage"),
    C("NaN", "E = NaN\n", 1, "E", "not a finite number"),
    C("inf", "J = inf\n", 1, "J", "not a finite number"),
    C("1e308", "L = 1e308\n", 1, "L", "out of range"),
    C("1e-400", "Gamma = 1e-400\n", 1, "Gamma", "cannot be represented"),
    C("negative size", "h = -1e-5\n", 1, "h", "out of range"),
    C("n_z = 0", "n_z = 0\n", 1, "n_z", "out of range"),
    C("1e9 elements", "n_s = 100000\nn_z = 10000\n", 2, "n_z", "more than 4e6"),
    C("lit_from >= lit_to", "lit_from = 0.6\nlit_to = 0.6\n", 2, "lit_to", "less than"),
    C("negative pulse", "pulse_off = -1\n", 1, "pulse_off", "out of range"),
    C("unknown bc", "bc = hinged\n", 1, "bc", "unknown word 'hinged'"),
    C("unknown effects", "effects = all\n", 1, "effects", "unknown word"),
    C("CRLF, error on line 3", "L = 5e-3\r\nw = 5e-3\r\nk_a = 0\r\n", 3, "k_a", "out of range"),
    C("BOM, error on line 1", "\xEF\xBB\xBFn_s = 40.0\n", 1, "n_s", "whole number"),
    C("hex float", "L = 0x1p-8\n", 1, "L", "not a decimal number"),
};
#define NBAD ((int)(sizeof BAD / sizeof BAD[0]))

static void expected_prefix(char *buf, size_t len, const char *path, int line, const char *key)
{
    if (key && line > 0) snprintf(buf, len, "lcebeam: %s:%d: key '%s': ", path, line, key);
    else if (key) snprintf(buf, len, "lcebeam: %s: key '%s': ", path, key);
    else snprintf(buf, len, "lcebeam: %s: ", path);
}

/* `run` refuses it without creating --out, and `params` refuses it without output. */
START_TEST(test_bad_scene)
{
    const bad_case *b = &BAD[_i];
    char base[32], outdir[PATH_MAX + 32], prefix[PATH_MAX + 128];
    snprintf(base, sizeof base, "bad%d.scene", _i);
    const char *path = scene(base, b->text, b->len ? b->len : strlen(b->text));
    char p[PATH_MAX + 64];
    snprintf(p, sizeof p, "%s", path);
    snprintf(outdir, sizeof outdir, "%s/out%d/nested", tmp, _i);
    expected_prefix(prefix, sizeof prefix, p, b->line, b->key);

    result r = run((const char *[]){"run", p, "--out", outdir, NULL});
    assert_refused(&r, b->what, prefix, b->reason);
    result_free(&r);
    snprintf(outdir, sizeof outdir, "%s/out%d", tmp, _i);
    ck_assert_msg(!path_exists(outdir), "%s: %s was created", b->what, outdir);

    r = run((const char *[]){"params", p, NULL});
    assert_refused(&r, b->what, prefix, b->reason);
    result_free(&r);
}
END_TEST

/* Without --out the default out/NAME must not appear either (run in the scratch dir). */
START_TEST(test_default_out_not_created)
{
    const char *path = scene("dflt.scene", "L = 5e-3\nL = 5e-3\n", 18);
    char p[PATH_MAX + 64], outd[PATH_MAX + 8];
    snprintf(p, sizeof p, "%s", path);
    result r = run_in(tmp, (const char *[]){"run", p, NULL});
    char prefix[PATH_MAX + 128];
    expected_prefix(prefix, sizeof prefix, p, 2, "L");
    assert_refused(&r, "default out", prefix, "duplicate");
    result_free(&r);
    snprintf(outd, sizeof outd, "%s/out", tmp);
    ck_assert_msg(!path_exists(outd), "%s was created", outd);
}
END_TEST

START_TEST(test_missing_file_and_directory)
{
    char p[PATH_MAX + 64], want[PATH_MAX + 128], outdir[PATH_MAX + 16];
    snprintf(outdir, sizeof outdir, "%s/o", tmp);
    snprintf(p, sizeof p, "%s/nope.scene", tmp);
    snprintf(want, sizeof want, "lcebeam: %s: cannot open: ", p);
    result r = run((const char *[]){"run", p, "--out", outdir, NULL});
    assert_refused(&r, "missing file", want, "No such file or directory");
    result_free(&r);

    snprintf(want, sizeof want, "lcebeam: %s: cannot open: ", tmp);
    r = run((const char *[]){"run", tmp, "--out", outdir, NULL});
    assert_refused(&r, "directory", want, "Is a directory");
    result_free(&r);

    r = run((const char *[]){"params", p, NULL});
    assert_refused(&r, "params missing file", "lcebeam: ", "cannot open");
    result_free(&r);
    ck_assert(!path_exists(outdir));
}
END_TEST

START_TEST(test_megabyte_line)
{
    size_t n = (1u << 20) + 8;
    char *t = malloc(n);
    ck_assert_ptr_nonnull(t);
    memset(t, '1', n);
    memcpy(t, "E = ", 4);
    t[n - 1] = '\n';
    const char *path = scene("mb.scene", t, n);
    free(t);
    char p[PATH_MAX + 64], prefix[PATH_MAX + 128], outdir[PATH_MAX + 16];
    snprintf(p, sizeof p, "%s", path);
    snprintf(outdir, sizeof outdir, "%s/mb", tmp);
    expected_prefix(prefix, sizeof prefix, p, 1, "E");
    result r = run((const char *[]){"run", p, "--out", outdir, NULL});
    assert_refused(&r, "1 MB line", prefix, "value too long");
    ck_assert_uint_lt(r.nerr, 4096);
    result_free(&r);
    ck_assert(!path_exists(outdir));
}
END_TEST

/* ---------------------------------------------------------------- --set */

START_TEST(test_bad_set)
{
    static const struct { const char *arg, *key, *reason; } bad[] = {
        {"L=0", "L", "out of range"},
        {"n_z=0", "n_z", "out of range"},
        {"J=nan", "J", "not a finite number"},
        {"E=1e400", "E", "cannot be represented"},
        {"foo=1", "foo", "unknown key"},
        {"bc=free", "bc", "unknown word"},
        {"L", "L", "missing '='"},
        {"L=", "L", "missing value"},
        {"=1", "", "missing key"},
        {"n_s=40.0", "n_s", "whole number"},
        {"lit_from=0.9", "lit_from", "less than lit_to"},      /* cross-key, via validate */
        {"tip_angle0=0.2", "tip_angle0", "clamped-free"},      /* photostress is clamped-clamped */
    };
    char outdir[PATH_MAX + 16], prefix[128];
    snprintf(outdir, sizeof outdir, "%s/setout", tmp);
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        snprintf(prefix, sizeof prefix, "lcebeam: --set: key '%s': ", bad[i].key);
        result r = run((const char *[]){"run", "data/photostress.scene", "--set", "J=1000", "--set",
                                        bad[i].arg, "--out", outdir, NULL});
        assert_refused(&r, bad[i].arg, prefix, bad[i].reason);
        result_free(&r);
        ck_assert_msg(!path_exists(outdir), "--set %s: %s was created", bad[i].arg, outdir);
        /* the --set=key=value spelling and `params` refuse it the same way */
        char joined[128];
        snprintf(joined, sizeof joined, "--set=%s", bad[i].arg);
        r = run((const char *[]){"params", "data/photostress.scene", joined, NULL});
        assert_refused(&r, joined, prefix, bad[i].reason);
        result_free(&r);
    }
}
END_TEST

/* ---------------------------------------------------------------- params */

static void params_round_trip(const char *scene_path, const char *const *extra, const char *tag)
{
    const char *args[16] = {"params", scene_path};
    int n = 2;
    for (int i = 0; extra && extra[i]; i++) args[n++] = extra[i];
    args[n] = NULL;
    result a = run(args);
    ck_assert_msg(a.status == 0, "%s: params exit %d: %s", tag, a.status, a.err);
    /* stderr: nothing but warnings (`lcebeam: warning: ...` lines) */
    for (const char *l = a.err; *l; l = strchr(l, '\n') + 1)
        ck_assert_msg(!strncmp(l, "lcebeam: warning: ", 18) && strchr(l, '\n'), "%s: params wrote to stderr: %s",
                      tag, a.err);
    ck_assert_int_eq(a.nout > 0, 1);
    char base[64];
    snprintf(base, sizeof base, "%s.scene", tag);
    char p[PATH_MAX + 64];
    snprintf(p, sizeof p, "%s", scene(base, a.out, a.nout));
    result b = run((const char *[]){"params", p, NULL});
    ck_assert_msg(b.status == 0, "%s: params of params output: exit %d: %s", tag, b.status, b.err);
    ck_assert_msg(a.nout == b.nout && memcmp(a.out, b.out, a.nout) == 0,
                  "%s: params output changed on re-reading:\n%s\n---\n%s", tag, a.out, b.out);

    /* and it is the library's reading of the same input, bit for bit */
    lce_params x, y;
    char err[1024];
    lce_params_defaults(&x);
    ck_assert_msg(lce_params_read_file(&x, scene_path, err, sizeof err) == LCE_OK, "%s", err);
    for (int i = 0; extra && extra[i]; i++)
        if (strcmp(extra[i], "--set") == 0)
            ck_assert_msg(lce_params_set(&x, extra[++i], err, sizeof err) == LCE_OK, "%s", err);
    lce_params_defaults(&y);
    ck_assert_msg(lce_params_read_buffer(&y, "out", a.out, a.nout, err, sizeof err) == LCE_OK, "%s", err);
    ck_assert_msg(memcmp(&x, &y, offsetof(lce_params, name)) == 0, "%s: params output differs from the scene",
                  tag);
    result_free(&a);
    result_free(&b);
}

START_TEST(test_params_round_trip)
{
    params_round_trip("data/photostress.scene", NULL, "photostress");
    params_round_trip("data/bend.scene", NULL, "bend");
    params_round_trip("data/oscill.scene", NULL, "oscill");
    params_round_trip("data/photostress.scene", (const char *[]){"--set", "J=1000", "--set", "h_c=5", NULL},
                      "photostress_J1000_air");
    params_round_trip("data/bend.scene", (const char *[]){"--set", "effects=thermal", "--set", "n_s=+17",
                                                         "--set", "dt=0.1234567890123456789", NULL},
                      "bend_thermal");
}
END_TEST

START_TEST(test_params_shows_override)
{
    result r = run((const char *[]){"params", "data/photostress.scene", "--set", "J=1000", "--set", "J=2e3", NULL});
    ck_assert_int_eq(r.status, 0);
    ck_assert_msg(strstr(r.out, "\nJ = 2000\n") != NULL, "no 'J = 2000' line in:\n%s", r.out);
    ck_assert_msg(strstr(r.out, "\nbc = clamped-clamped\n") != NULL, "no bc line in:\n%s", r.out);
    /* every key is printed exactly once */
    for (int k = 0; k < lce_params_nkeys(); k++) {
        char pat[80];
        snprintf(pat, sizeof pat, "\n%s = ", lce_params_key(k));
        const char *hit = k == 0 ? (strncmp(r.out, pat + 1, strlen(pat) - 1) == 0 ? r.out : NULL)
                                 : strstr(r.out, pat);
        ck_assert_msg(hit != NULL, "key %s not printed", lce_params_key(k));
        if (k > 0) ck_assert_msg(strstr(hit + 1, pat) == NULL, "key %s printed twice", lce_params_key(k));
    }
    result_free(&r);
}
END_TEST

/* ---------------------------------------------------------------- keys, warnings, version */

/* `keys` lists every key `params` prints, each with a unit; `keys --markdown` is the
 * committed docs/keys.md, byte for byte (regenerate with `make docs`).  params' comment lines
 * (the discretization a run takes from tol) are no keys. */
START_TEST(test_keys_cover_params)
{
    result pr = run((const char *[]){"params", "data/oscill.scene", NULL});
    result kr = run((const char *[]){"keys", NULL});
    ck_assert_int_eq(pr.status, 0);
    ck_assert_msg(kr.status == 0 && kr.nerr == 0, "keys: exit %d: %s", kr.status, kr.err);
    int nkeys = 0;
    for (char *line = pr.out; *line; nkeys++) {
        if (line[0] == '#') {   /* a comment (the discretization chosen from tol) */
            line = strchr(line, '\n') + 1;
            nkeys--;
            continue;
        }
        char *eq = strstr(line, " = "), *nl = strchr(line, '\n');
        ck_assert_ptr_nonnull(eq);
        ck_assert_ptr_nonnull(nl);
        char pat[96];
        snprintf(pat, sizeof pat, "\n  %.*s ", (int)(eq - line), line);
        char *hit = strstr(kr.out, pat);
        ck_assert_msg(hit != NULL, "keys does not list '%.*s'", (int)(eq - line), line);
        char *eol = strchr(hit + 1, '\n'), *u = strchr(hit + 1, '[');
        ck_assert_msg(u && u < eol && u[1] != ']' && strchr(u, ']') < eol, "key '%.*s' without a unit",
                      (int)(eq - line), line);
        line = nl + 1;
    }
    ck_assert_int_eq(nkeys, lce_params_nkeys());
    ck_assert_ptr_nonnull(strstr(kr.out, "Conventions"));
    ck_assert_ptr_nonnull(strstr(kr.out, "(sin alpha, cos alpha)"));
    ck_assert_ptr_nonnull(strstr(kr.out, "+h/2 (top face)"));
    ck_assert_ptr_nonnull(strstr(kr.out, "positive in tension"));
    ck_assert_ptr_nonnull(strstr(kr.out, "scenes: bend 0, oscill 1.5707963267948966, oscill_sustained 1.5707963267948966, photostress 0"));
    result_free(&kr);
    result_free(&pr);

    result md = run((const char *[]){"keys", "--markdown", NULL});
    ck_assert_int_eq(md.status, 0);
    char path[PATH_MAX + 32];
    snprintf(path, sizeof path, "%s/docs/keys.md", root);
    size_t n;
    char *doc = read_all(path, &n);
    ck_assert_msg(doc != NULL, "no docs/keys.md");
    size_t at = 0;
    while (at < n && at < md.nout && doc[at] == md.out[at]) at++;
    ck_assert_msg(n == md.nout && at == n,
                  "docs/keys.md differs from `lcebeam keys --markdown` at byte %zu (run `make docs`)", at);
    free(doc);
    result_free(&md);
}
END_TEST

/* An unknown key, in a file or on the command line, gets the nearest key. */
START_TEST(test_did_you_mean)
{
    static const struct { const char *arg, *want; } cases[] = {
        {"T_emv=300", "did you mean 'T_env'?"},
        {"tend=1", "did you mean 't_end'?"},
        {"gamma=1e-3", "did you mean 'Gamma'?"},
        {"alfa=0", "did you mean 'alpha'?"},
        {"T-env=296", "did you mean 'T_env'?"},
        {"frobnication=1", "`lcebeam keys` lists them"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        result r = run((const char *[]){"params", "data/bend.scene", "--set", cases[i].arg, NULL});
        assert_refused(&r, cases[i].arg, "lcebeam: --set: key '", cases[i].want);
        result_free(&r);
    }
    const char *path = scene("typo.scene", "L = 5e-3\nGama = 1e-3\n", 22);
    char p[PATH_MAX + 64], prefix[PATH_MAX + 128];
    snprintf(p, sizeof p, "%s", path);
    expected_prefix(prefix, sizeof prefix, p, 2, "Gama");
    result r = run((const char *[]){"params", p, NULL});
    assert_refused(&r, "typo in a file", prefix, "unknown key (did you mean 'Gamma'?)");
    result_free(&r);
}
END_TEST

/* Legal values that look like another unit: one warning line each, the run goes on. */
START_TEST(test_unit_slip_warnings)
{
    static const struct { const char *arg, *want; } cases[] = {
        {"alpha=90", "lcebeam: warning: alpha = 90 is beyond 2 pi: radians?"},
        {"T_env=25", "lcebeam: warning: T_env = 25 K is below 150 K: kelvin? (if Celsius was meant, T_env = 298.15)"},
        {"T_0=20", "kelvin?"},
        {"J=4e7", "W/m^2?"},
        {"h=0.002", "metres?"},
        {"E=100", "pascal?"},
        {"rho=1.2", "(if g/cm^3 was meant, rho = 1200)"},
        {"C_ch=0.8", "percent"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        result r = run((const char *[]){"params", "data/bend.scene", "--set", cases[i].arg, NULL});
        ck_assert_msg(r.status == 0, "%s: exit %d: %s", cases[i].arg, r.status, r.err);
        ck_assert_msg(strncmp(r.err, "lcebeam: warning: ", 18) == 0 && strstr(r.err, cases[i].want),
                      "%s: stderr [%s] lacks [%s]", cases[i].arg, r.err, cases[i].want);
        ck_assert_msg(r.nerr > 0 && memchr(r.err, '\n', r.nerr - 1) == NULL, "%s: not one line: [%s]",
                      cases[i].arg, r.err);
        result_free(&r);
    }
    result r = run((const char *[]){"params", "data/bend.scene", NULL});
    ck_assert_msg(r.nerr == 0, "the scene as shipped warns: %s", r.err);
    result_free(&r);
}
END_TEST

START_TEST(test_version)
{
    char path[PATH_MAX + 32], want[64];
    snprintf(path, sizeof path, "%s/VERSION", root);
    size_t n;
    char *v = read_all(path, &n);
    ck_assert_ptr_nonnull(v);
    v[strcspn(v, "\n")] = '\0';
    snprintf(want, sizeof want, "lcebeam %s (build ", v);
    free(v);
    result r = run((const char *[]){"--version", NULL});
    ck_assert_int_eq(r.status, 0);
    ck_assert_msg(strncmp(r.out, want, strlen(want)) == 0, "--version: [%s], want [%s...]", r.out, want);
    ck_assert_uint_eq(r.nerr, 0);
    result_free(&r);
}
END_TEST

/* ---------------------------------------------------------------- suite */

static Suite *cli_suite(void)
{
    Suite *s = suite_create("cli");
    TCase *tc = tcase_create("cli");
    tcase_add_unchecked_fixture(tc, setup, teardown);
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, test_binary_exists);
    tcase_add_test(tc, test_help);
    tcase_add_test(tc, test_bad_command_line);
    tcase_add_loop_test(tc, test_bad_scene, 0, NBAD);
    tcase_add_test(tc, test_default_out_not_created);
    tcase_add_test(tc, test_missing_file_and_directory);
    tcase_add_test(tc, test_megabyte_line);
    tcase_add_test(tc, test_bad_set);
    tcase_add_test(tc, test_params_round_trip);
    tcase_add_test(tc, test_params_shows_override);
    tcase_add_test(tc, test_keys_cover_params);
    tcase_add_test(tc, test_did_you_mean);
    tcase_add_test(tc, test_unit_slip_warnings);
    tcase_add_test(tc, test_version);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    return check_run(cli_suite());
}
