/* main_continue.c -- lcebeam run --continue DIR [--set key=value]...
 *
 * Extends the run in DIR from its checkpoint: the interrupted (or failed) run's
 * DIR/checkpoint.partial.bin when there is one, else the complete run's
 * DIR/checkpoint.bin.  The parameters are the checkpoint's; --set may change only
 * t_end, dt_out and dt_shape (the keys that decide when to stop and what to write, not
 * the solution), any other changed key is refused naming it.  The new run copies the
 * earlier run's rows up to the checkpoint, goes on from the restored state (the history
 * it writes is the one an uninterrupted run writes: bit-identical where the step
 * sequence is the same, as it is unless dt_out or dt_shape change where steps land),
 * and replaces the earlier files when it completes, like `run --force`.  The earlier
 * rows in the oscillation metrics' window (which the new t_end decides) are read back
 * from the history and fed to the solver's window before it runs.
 */
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "checkpoint.h"
#include "main_cli.h"
#include "mesh.h"
#include "params.h"
#include "split.h"

/* The keys a continued run may change. */
static int may_change(const char *key)
{
    return !strcmp(key, "t_end") || !strcmp(key, "dt_out") || !strcmp(key, "dt_shape");
}

static int is_file(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

/* --set on top of the checkpoint's parameters in p; every other key as it was.  0 or the
 * exit status after saying why. */
static int settings(int argc, char **argv, const char *dir, const lce_params *was, lce_params *p, double *every)
{
    char err[1024];
    for (int i = 4; i < argc; i++) {
        const char *kv = NULL;
        if (!strcmp(argv[i], "--set") && i + 1 < argc) kv = argv[++i];
        else if (!strncmp(argv[i], "--set=", 6)) kv = argv[i] + 6;
        else if (!strcmp(argv[i], "--checkpoint-every")) {
            if (parse_seconds(argv[i], i + 1 < argc ? argv[i + 1] : NULL, every)) return EXIT_INPUT;
            i++;
            continue;
        } else {
            msg("--continue: unknown or incomplete argument '%s' (--set key=value, --checkpoint-every S)", argv[i]);
            return EXIT_INPUT;
        }
        if (lce_params_set(p, kv, err, sizeof err) != LCE_OK) { msg("%s", err); return EXIT_INPUT; }
    }
    for (int k = 0; k < lce_params_nkeys(); k++) {
        char a[64], b[64];
        lce_params_format(was, k, a, sizeof a);
        lce_params_format(p, k, b, sizeof b);
        if (strcmp(a, b) && !may_change(lce_params_key(k))) {
            msg("--continue: key '%s' is %s in the run in %s and %s here: only t_end, dt_out and dt_shape may "
                "change when a run is continued", lce_params_key(k), a, dir, b);
            return EXIT_INPUT;
        }
    }
    if (lce_params_validate(p, err, sizeof err) != LCE_OK || lce_mesh_validate(p, err, sizeof err) != LCE_OK) {
        msg("%s", err);
        return EXIT_INPUT;
    }
    return 0;
}

/* The earlier run's history rows in the oscillation metrics' window (split_window.c):
 * from lce_split_window_from up to the checkpoint's time, exactly as they were written. */
typedef struct {
    lce_split *s;
    double from, to;
} window_feed;

static void feed_row(void *ctx, const double *v)
{
    const window_feed *w = ctx;
    if (v[0] >= w->from && v[0] <= w->to) lce_split_window_row(w->s, v[0], v[1], v[2], v[3], v[4], v[5]);
}

static int feed_window(lce_split *s, const char *dir, int from_partial, double t, char *err, size_t errlen)
{
    static const char *const COLS[] = {"t", "tip_y", "E_kin", "W_light", "W_diss", "W_num"};
    window_feed w = {s, lce_split_window_from(s), t};
    if (!(w.from <= t)) return LCE_OK;   /* quasi-static, or the window starts later */
    char path[4200];
    snprintf(path, sizeof path, "%s/history%s", dir, from_partial ? ".partial.tsv" : ".tsv");
    int rc = lce_table_read(path, 6, COLS, feed_row, &w);
    if (rc != LCE_OK) snprintf(err, errlen, "%s: cannot read its rows back for the oscillation metrics (%s)", path,
                               lce_strerror(rc));
    return rc;
}

int cmd_continue(int argc, char **argv)
{
    if (argc < 4 || !argv[3][0] || argv[3][0] == '-') { msg("run --continue: missing the run folder"); return EXIT_INPUT; }
    const char *dir = argv[3];
    char path[4200], err[4400];
    int from_partial = 1;
    snprintf(path, sizeof path, "%s/checkpoint.partial.bin", dir);
    if (!is_file(path)) {
        from_partial = 0;
        snprintf(path, sizeof path, "%s/checkpoint.bin", dir);
    }
    if (!is_file(path)) {
        msg("--continue: %s holds no checkpoint (checkpoint.bin or checkpoint.partial.bin)", dir);
        return EXIT_INPUT;
    }
    lce_ckpt *ck = NULL;
    int rc = lce_ckpt_read(&ck, path, err, sizeof err);
    if (rc != LCE_OK) { msg("%s", err); return rc == LCE_EIO ? EXIT_IO : EXIT_INPUT; }
    const lce_ckpt_meta *m = lce_ckpt_get_meta(ck);
    lce_params was, p;
    lce_params_defaults(&was);
    if (lce_params_read_buffer(&was, path, lce_ckpt_params(ck), strlen(lce_ckpt_params(ck)), err, sizeof err) != LCE_OK) {
        msg("%s", err);
        lce_ckpt_free(ck);
        return EXIT_INPUT;
    }
    snprintf(was.name, sizeof was.name, "%s", m->scene);
    p = was;
    double every = -1;
    int st = settings(argc, argv, dir, &was, &p, &every);
    if (!st && !(p.t_end > m->t)) {
        msg("--continue: t_end = %g s is not beyond t = %.9g s, where the run in %s stopped (--set t_end=T)", p.t_end,
            m->t, dir);
        st = EXIT_INPUT;
    }
    lce_split *s = NULL;
    if (!st && !(s = lce_split_alloc(&p, &rc))) {
        msg("cannot set up the solver for %s (%s)", path, lce_strerror(rc));
        st = rc == LCE_ENOMEM ? EXIT_IO : EXIT_INPUT;
    }
    lce_state state;
    err[0] = '\0';
    if (s) {
        lce_split_state(s, &state);
        if (lce_ckpt_restore(ck, &state, err, sizeof err) != LCE_OK || lce_split_resume(s, &was) != LCE_OK ||
            feed_window(s, dir, from_partial, m->t, err, sizeof err) != LCE_OK) {
            msg("%s: %s", path, err[0] ? err : "the checkpoint does not fit the run");
            lce_split_free(s);
            s = NULL;
            st = EXIT_INPUT;
        }
    }
    if (st) { lce_ckpt_free(ck); return st; }
    if (every >= 0) lce_split_set_checkpoint_every(s, every);
    lce_out_resume res = {from_partial, m->run_id, m->ntab, {0}, {0}};
    for (int i = 0; i < m->ntab; i++) {
        res.tab[i] = m->tab[i];
        res.bytes[i] = m->tab_bytes[i];
    }
    char extra[256];
    snprintf(extra, sizeof extra, "continued_from\t%s\ncontinued_at_t\t%.17g\n", m->run_id, m->t);
    lce_out_opts oo = {1, NULL, &res};
    st = run_split(argc, argv, s, &p, dir, &oo, path, extra);
    lce_ckpt_free(ck);
    return st;
}
