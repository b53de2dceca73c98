/* test_regress.c -- the three scenes' output files are bit-identical to the recorded ones.
 *
 * A refactor ("no physics or numerics changed") must leave every output number as it
 * was.  This suite runs each scene in-process through lce_split_run (the code path of
 * `lcebeam run`, writers included) into a scratch directory and compares the SHA-256 of
 * every table it writes with tests/regress.sha256 (sha256sum format, "DIR/FILE" names),
 * without the table's "# run_id" line (the one line that differs between two runs).
 * The values are written %.17g, which round-trips every double, so equal text is equal
 * bits.  oscill runs 2 s here (entry "oscill_t2/..."); the full-length entries
 * ("oscill/...", and the others at full length) are checked against the binary by
 * `make regress-full`.
 *
 * When a commit changes outputs on purpose, it says so and updates the file with
 * `make regress-update` (both the in-process and the full entries) in its own commit.
 * Bit-identity holds for one build of the program (compiler, libm, OpenBLAS); another
 * toolchain may round differently, and this suite then reports which file differs. */
#include <check.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "util_check.h"
#include "util_scene.h"

#define REF_FILE "tests/regress.sha256"

/* ---- SHA-256 (FIPS 180-4) ------------------------------------------------------------ */

static const uint32_t K256[64] = {
    0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5,
    0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174,
    0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa, 0x5cb0a9dc, 0x76f988da,
    0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967,
    0x27b70a85, 0x2e1b2138, 0x4d2c6dfc, 0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85,
    0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070,
    0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
    0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7, 0xc67178f2};

static uint32_t ror(uint32_t x, int n) { return (x >> n) | (x << (32 - n)); }

static void sha256_block(uint32_t h[8], const unsigned char *b)
{
    uint32_t w[64], v[8];
    for (int i = 0; i < 16; i++)
        w[i] = (uint32_t)b[4 * i] << 24 | (uint32_t)b[4 * i + 1] << 16 | (uint32_t)b[4 * i + 2] << 8 | b[4 * i + 3];
    for (int i = 16; i < 64; i++) {
        uint32_t s0 = ror(w[i - 15], 7) ^ ror(w[i - 15], 18) ^ (w[i - 15] >> 3);
        uint32_t s1 = ror(w[i - 2], 17) ^ ror(w[i - 2], 19) ^ (w[i - 2] >> 10);
        w[i] = w[i - 16] + s0 + w[i - 7] + s1;
    }
    memcpy(v, h, sizeof v);
    for (int i = 0; i < 64; i++) {
        uint32_t S1 = ror(v[4], 6) ^ ror(v[4], 11) ^ ror(v[4], 25);
        uint32_t ch = (v[4] & v[5]) ^ (~v[4] & v[6]);
        uint32_t t1 = v[7] + S1 + ch + K256[i] + w[i];
        uint32_t S0 = ror(v[0], 2) ^ ror(v[0], 13) ^ ror(v[0], 22);
        uint32_t mj = (v[0] & v[1]) ^ (v[0] & v[2]) ^ (v[1] & v[2]);
        memmove(v + 1, v, 7 * sizeof *v);
        v[4] += t1;
        v[0] = t1 + S0 + mj;
    }
    for (int i = 0; i < 8; i++) h[i] += v[i];
}

/* Hex digest of buf[0..n) into hex[65]. */
static void sha256_hex(const unsigned char *buf, size_t n, char hex[65])
{
    uint32_t h[8] = {0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a,
                     0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
    size_t k = 0;
    for (; k + 64 <= n; k += 64) sha256_block(h, buf + k);
    unsigned char last[128] = {0};
    size_t r = n - k, nb = r + 9 <= 64 ? 64 : 128;
    memcpy(last, buf + k, r);
    last[r] = 0x80;
    uint64_t bits = (uint64_t)n * 8;
    for (int i = 0; i < 8; i++) last[nb - 1 - i] = (unsigned char)(bits >> (8 * i));
    sha256_block(h, last);
    if (nb == 128) sha256_block(h, last + 64);
    for (int i = 0; i < 8; i++) snprintf(hex + 8 * i, 9, "%08x", h[i]);
}

START_TEST(sha256_known_answers)
{
    /* FIPS 180-4 examples: the empty string, "abc", and a two-block message */
    char hex[65];
    sha256_hex((const unsigned char *)"", 0, hex);
    ck_assert_str_eq(hex, "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    sha256_hex((const unsigned char *)"abc", 3, hex);
    ck_assert_str_eq(hex, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    const char *m = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
    sha256_hex((const unsigned char *)m, strlen(m), hex);
    ck_assert_str_eq(hex, "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}
END_TEST

/* ---- the scenes ------------------------------------------------------------------------ */

/* The recorded digest of NAME ("DIR/FILE") into hex[65]; 0 if REF_FILE has no such line. */
static int recorded(const char *name, char hex[65])
{
    FILE *f = fopen(REF_FILE, "r");
    ck_assert_msg(f != NULL, "cannot open %s", REF_FILE);
    char line[512], h[65], nm[256];
    int found = 0;
    while (fgets(line, sizeof line, f))
        if (sscanf(line, "%64s %255s", h, nm) == 2 && strcmp(nm, name) == 0) {
            memcpy(hex, h, 65);
            found = 1;
        }
    fclose(f);
    return found;
}

/* The table without its "# run_id\t..." line (line 2, different in every run): the
 * numbers and the column names are what is recorded.  Returns the new length. */
static size_t drop_run_id(char *buf, size_t n)
{
    char *l2 = memchr(buf, '\n', n);
    if (!l2 || strncmp(l2 + 1, "# run_id\t", 9) != 0) return n;
    char *end = memchr(l2 + 1, '\n', n - (size_t)(l2 + 1 - buf));
    if (!end) return n;
    size_t cut = (size_t)(end - l2);
    memmove(l2 + 1, end + 1, n - (size_t)(end + 1 - buf));
    return n - cut;
}

/* Run data/SCENE.scene (with one optional --set) in-process into a scratch directory and
 * compare every table's digest with REF_FILE under TAG/.  Returns the number that differ. */
static int check_scene(const char *scene, const char *kv, const char *tag)
{
    static const char *const TABLES[] = {"history.tsv", "shapes.tsv", "profiles.tsv"};
    lce_params p;
    load(&p, scene);
    for (const char *a = kv; a && *a;) {   /* space-separated key=value settings */
        char one[128];
        size_t l = strcspn(a, " ");
        snprintf(one, sizeof one, "%.*s", (int)l, a);
        set(&p, one);
        a += l + (a[l] == ' ');
    }
    int rc = 0;
    lce_split *s = lce_split_alloc(&p, &rc);
    ck_assert_msg(s != NULL, "%s: lce_split_alloc: %s", scene, lce_strerror(rc));
    mk_tmp();
    rc = run_into(s, tmpdir, NULL);
    ck_assert_msg(rc == LCE_OK, "%s: run failed: %s", scene, lce_strerror(rc));
    int bad = 0, checked = 0;
    for (size_t k = 0; k < sizeof TABLES / sizeof *TABLES; k++) {
        char path[512], name[128], want[65], got[65];
        snprintf(path, sizeof path, "%s/%s", tmpdir, TABLES[k]);
        snprintf(name, sizeof name, "%s/%s", tag, TABLES[k]);
        size_t n;
        char *buf = read_all(path, &n);
        int have = recorded(name, want);
        if (!buf) {
            ck_assert_msg(!have, "%s: recorded but not written", name);
            continue;
        }
        n = drop_run_id(buf, n);
        sha256_hex((const unsigned char *)buf, n, got);
        free(buf);
        ck_assert_msg(have, "%s: written but not recorded in %s", name, REF_FILE);
        checked++;
        if (strcmp(got, want) != 0) {
            fprintf(stderr, "%s: %zu bytes, sha256 %s, recorded %s: DIFFERS\n", name, n, got, want);
            bad++;
        } else
            fprintf(stderr, "%s: %zu bytes, sha256 %.16s...: identical\n", name, n, got);
    }
    rm_tmp();
    lce_split_free(s);
    ck_assert_int_gt(checked, 0);
    return bad;
}

START_TEST(photostress_identical) { ck_assert_int_eq(check_scene("photostress", NULL, "photostress"), 0); }
END_TEST

START_TEST(bend_identical) { ck_assert_int_eq(check_scene("bend", NULL, "bend"), 0); }
END_TEST

START_TEST(oscill_2s_identical) { ck_assert_int_eq(check_scene("oscill", "t_end=2", "oscill_t2"), 0); }
END_TEST
/* oscill with the energy-conserving step (rho_inf = 1, the scene's default before issue
 * 14): generalized-alpha's coefficients at rho_inf = 1 must leave its arithmetic
 * unchanged, bit for bit. */
START_TEST(oscill_rho1_2s_identical)
{
    ck_assert_int_eq(check_scene("oscill", "rho_inf=1 t_end=2", "oscill_rho1_t2"), 0);
}
END_TEST

int main(void)
{
    Suite *su = suite_create("regress");
    TCase *tc = tcase_create("regress");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, sha256_known_answers);
    tcase_add_test(tc, photostress_identical);
    tcase_add_test(tc, bend_identical);
    tcase_add_test(tc, oscill_2s_identical);
    tcase_add_test(tc, oscill_rho1_2s_identical);
    suite_add_tcase(su, tc);
    return check_run(su);
}
