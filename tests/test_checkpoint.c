/* test_checkpoint.c -- the checkpoint file (checkpoint.h, docs/checkpoint.md): the state
 * lists of the scenes (unique names, no overflow, every array listed once), a written
 * checkpoint read back and restored into a fresh solver reproduces the state bit for
 * bit and the next steps too (the scenes, and variants with more state: Newton, shading,
 * damping, decay, CN heat, generalized-alpha, Kelvin-Voigt, tip mass and load); every
 * damaged file is refused (each byte of the header,
 * bytes of the payload, truncation, another format version), as is a checkpoint of
 * another discretization. */
#include <check.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "checkpoint.h"
#include "split_impl.h"
#include "util_check.h"
#include "util_scene.h"

static const char *const SCENES[] = {"photostress", "bend", "oscill"};

/* The whole state as bytes, in list order (to compare two solvers). */
static size_t state_bytes(lce_split *s, unsigned char *buf, size_t cap)
{
    lce_state st;
    lce_split_state(s, &st);
    size_t o = 0;
    for (int i = 0; i < st.n; i++) {
        size_t n = st.v[i].n * lce_state_size(st.v[i].type);
        ck_assert_uint_le(o + n, cap);
        if (n) memcpy(buf + o, st.v[i].ptr, n);
        o += n;
    }
    return o;
}

START_TEST(state_lists)
{
    for (int k = 0; k < 3; k++) {
        lce_params p;
        load(&p, SCENES[k]);
        lce_split *s = lce_split_alloc(&p, NULL);
        ck_assert_ptr_nonnull(s);
        lce_state st;
        lce_split_state(s, &st);
        ck_assert(!st.overflow);
        size_t bytes = 0;
        for (int i = 0; i < st.n; i++) {
            ck_assert_msg(lce_state_size(st.v[i].type) > 0, "%s: bad type", st.v[i].name);
            ck_assert_msg(st.v[i].n == 0 || st.v[i].ptr, "%s: no data", st.v[i].name);
            bytes += st.v[i].n * lce_state_size(st.v[i].type);
            for (int j = 0; j < i; j++) ck_assert_msg(strcmp(st.v[i].name, st.v[j].name), "%s twice", st.v[i].name);
        }
        fprintf(stderr, "%s: %d arrays, %zu bytes of state\n", SCENES[k], st.n, bytes);
        lce_split_free(s);
    }
}
END_TEST

/* Write the state of s after a few steps into dir/checkpoint.partial.bin. */
static void write_one(lce_split *s, const char *dir)
{
    char err[1024];
    lce_out *o = NULL;
    lce_out_opts oo = {1, NULL, NULL};
    ck_assert_msg(lce_out_open(&o, dir, &oo, err, sizeof err) == LCE_OK, "%s", err);
    lce_state st;
    lce_split_state(s, &st);
    lce_ckpt_meta m;
    memset(&m, 0, sizeof m);
    m.t = lce_split_time(s);
    m.ntab = 1;
    snprintf(m.tab[0], sizeof m.tab[0], "history");
    m.tab_bytes[0] = 1234;
    ck_assert_int_eq(lce_ckpt_write(o, s->p, &st, &m), LCE_OK);
    lce_out_close(o);
}

/* the scenes and variants that carry more state: Newton with gravity (the LU reuse),
 * shading (and a beam curled into its own shadow by the checkpoint: the shade history
 * then enters the next steps), decay = off's bound (its largest value before the checkpoint), damping, decay with CN heat */
static const struct { const char *scene, *kv; } RT[] = {
    {"bend", "shadow=on C_ch=1e-1"}, {"photostress", "decay=off effects=thermal"},
    {"photostress", NULL}, {"bend", NULL}, {"oscill", NULL}, {"bend", "gravity=9.81"},
    {"bend", "shadow=on"}, {"oscill", "damping=0.5"}, {"photostress", "decay=on"}, {"bend", "heat_model=cn"},
    {"oscill", "rho_inf=0.8"}, {"oscill", "eta=2e3"}, {"oscill", "tip_mass=2e-7"}, {"bend", "tip_force_y=1e-7"}};

START_TEST(round_trip_and_next_steps)
{
    for (size_t k = 0; k < sizeof RT / sizeof *RT; k++) {
        lce_params p;
        load(&p, RT[k].scene);
        if (RT[k].kv) {   /* one setting, or several separated by spaces */
            char kv[128], *save = NULL;
            snprintf(kv, sizeof kv, "%s", RT[k].kv);
            for (char *w = strtok_r(kv, " ", &save); w; w = strtok_r(NULL, " ", &save)) set(&p, w);
        }
        lce_split *a = lce_split_alloc(&p, NULL), *b = lce_split_alloc(&p, NULL);
        ck_assert(a && b);
        ck_assert_int_eq(run_to(a, 20 * p.dt, NULL, NULL), LCE_OK);
        mk_tmp();
        write_one(a, tmpdir);
        char path[512], err[1024];
        snprintf(path, sizeof path, "%s/checkpoint.partial.bin", tmpdir);
        lce_ckpt *c = NULL;
        ck_assert_msg(lce_ckpt_read(&c, path, err, sizeof err) == LCE_OK, "%s", err);
        const lce_ckpt_meta *m = lce_ckpt_get_meta(c);
        ck_assert(m->t == lce_split_time(a));
        ck_assert_int_eq(m->ntab, 1);
        ck_assert_int_eq(m->tab_bytes[0], 1234);
        ck_assert_str_eq(m->scene, RT[k].scene);
        /* the parameters come back as they were in force (the discretization chosen
         * from tol: bend with gravity runs on more elements than the scene file says) */
        lce_params q;
        lce_params_defaults(&q);
        ck_assert_msg(lce_params_read_buffer(&q, "ckpt", lce_ckpt_params(c), strlen(lce_ckpt_params(c)), err,
                                             sizeof err) == LCE_OK, "%s", err);
        ck_assert(memcmp(lce_split_params(a), &q, offsetof(lce_params, name)) == 0);
        lce_state st;
        lce_split_state(b, &st);
        ck_assert_msg(lce_ckpt_restore(c, &st, err, sizeof err) == LCE_OK, "%s", err);
        lce_ckpt_free(c);
        static unsigned char x[1 << 22], y[1 << 22];   /* tol may choose many elements (a curled, shaded beam) */
        size_t nx = state_bytes(a, x, sizeof x), ny = state_bytes(b, y, sizeof y);
        ck_assert(nx == ny && !memcmp(x, y, nx));
        /* and the same next steps, bit for bit (fixed steps, no switch in between) */
        for (int i = 0; i < 5; i++) {
            ck_assert_int_eq(lce_split_step(a, p.dt, 0), LCE_OK);
            ck_assert_int_eq(lce_split_step(b, p.dt, 0), LCE_OK);
            lce_split_accept(a, p.dt);
            lce_split_accept(b, p.dt);
            /* decay = off's bound is the largest over every step taken, also before the
             * checkpoint (photostress, thermal: at 1.05 s, in the dark after the first
             * pulse, the largest was at 0.25 s; the next pulse starts at 1.2 s) */
            if (i == 0)
                ck_assert(lce_split_decay_bound(a, NULL, NULL, NULL) == lce_split_decay_bound(b, NULL, NULL, NULL));
        }
        nx = state_bytes(a, x, sizeof x);
        ny = state_bytes(b, y, sizeof y);
        ck_assert_msg(nx == ny && !memcmp(x, y, nx), "%s %s: the restored solver's next steps differ", RT[k].scene,
                      RT[k].kv ? RT[k].kv : "");
        lce_split_stats sa;
        lce_split_get_stats(a, &sa);
        fprintf(stderr, "%s %s: restored state and 5 further steps bit-identical (%zu bytes; %ld shaded steps)\n",
                RT[k].scene, RT[k].kv ? RT[k].kv : "", nx, sa.shaded_steps);
        if (RT[k].kv && strstr(RT[k].kv, "C_ch")) ck_assert_int_gt(sa.shaded_steps, 5);
        rm_tmp();
        lce_split_free(a);
        lce_split_free(b);
    }
}
END_TEST

/* Every damage is refused with a reason, never a crash or a wrong state. */
START_TEST(damaged_files_refused)
{
    lce_params p;
    load(&p, "bend");
    lce_split *s = lce_split_alloc(&p, NULL);
    ck_assert_ptr_nonnull(s);
    ck_assert_int_eq(run_to(s, 5 * p.dt, NULL, NULL), LCE_OK);
    mk_tmp();
    write_one(s, tmpdir);
    char path[512], bad[512], err[1024];
    snprintf(path, sizeof path, "%s/checkpoint.partial.bin", tmpdir);
    snprintf(bad, sizeof bad, "%s/bad.bin", tmpdir);
    size_t n;
    unsigned char *good = (unsigned char *)read_all(path, &n);
    ck_assert_ptr_nonnull(good);
    unsigned char *copy = malloc(n);
    int refused = 0, tried = 0;
    for (size_t at = 0; at < n; at += (at < 48 ? 1 : 997)) {
        memcpy(copy, good, n);
        copy[at] ^= 0x5a;
        FILE *f = fopen(bad, "wb");
        fwrite(copy, 1, n, f);
        fclose(f);
        lce_ckpt *c = NULL;
        int rc = lce_ckpt_read(&c, bad, err, sizeof err);
        tried++;
        if (rc != LCE_OK) refused++;
        ck_assert_msg(rc != LCE_OK, "byte %zu flipped: accepted", at);
        ck_assert_ptr_null(c);
    }
    for (size_t cut = 0; cut < n; cut += n / 7 + 1) {   /* truncated */
        FILE *f = fopen(bad, "wb");
        fwrite(good, 1, cut, f);
        fclose(f);
        lce_ckpt *c = NULL;
        ck_assert_int_ne(lce_ckpt_read(&c, bad, err, sizeof err), LCE_OK);
    }
    fprintf(stderr, "damaged checkpoints: %d of %d refused (%zu bytes); last: %s\n", refused, tried, n, err);
    /* another discretization: the arrays do not fit */
    lce_ckpt *c = NULL;
    ck_assert_int_eq(lce_ckpt_read(&c, path, err, sizeof err), LCE_OK);
    set(&p, "n_s=8");
    lce_split *o = lce_split_alloc(&p, NULL);
    lce_state st;
    lce_split_state(o, &st);
    ck_assert_int_eq(lce_ckpt_restore(c, &st, err, sizeof err), LCE_EPARSE);
    fprintf(stderr, "n_s = 8 against a checkpoint of n_s = 6: %s\n", err);
    ck_assert_ptr_nonnull(strstr(err, "values"));
    lce_ckpt_free(c);
    ck_assert_int_eq(lce_ckpt_read(&c, "/nonexistent/ckpt", err, sizeof err), LCE_EIO);
    lce_split_free(o);
    free(copy);
    free(good);
    rm_tmp();
    lce_split_free(s);
}
END_TEST

int main(void)
{
    Suite *su = suite_create("checkpoint");
    TCase *tc = tcase_create("checkpoint");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, state_lists);
    tcase_add_test(tc, round_trip_and_next_steps);
    tcase_add_test(tc, damaged_files_refused);
    suite_add_tcase(su, tc);
    return check_run(su);
}
