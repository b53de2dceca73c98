/* main.c -- the command line: the only place that prints to the user or exits.
 *
 *   lcebeam run SCENE [--set key=value]... [--out DIR] [--force]
 *   lcebeam run --continue DIR [--set t_end=T]...   (main_continue.c)
 *   lcebeam params SCENE [--set key=value]...
 *   lcebeam keys [--markdown] [KEY]...
 *   lcebeam sweep SPEC [--out DIR] [--jobs N] [--engine serial|parallel|slurm] ...
 *   lcebeam collect DIR                      (both in main_sweep.c)
 *   lcebeam stability SCENE [--set key=value]... [--find KEY=LO:HI] [--find-all]
 *                 [--points N] [--out DIR] [--force]      (main_stability.c)
 *   lcebeam fit SCENE --data FILE --fit KEY[,KEY...] [--set key=value]... [--out DIR]
 *                 [--jobs N] [--max-runs N] [--force]      (main_fit.c)
 *   lcebeam --help | --version
 *
 * Every message is one line starting "lcebeam: ".  Exit status: 0 success, 1 output
 * could not be written (or the folder holds a complete run and no --force), 2 bad
 * input, 3 the solver failed (partial output kept), 75 the output folder is in use by
 * another run (nothing touched), 128 + signal when SIGINT (130), SIGHUP (129) or SIGTERM
 * (143) ended the run (partial output kept).
 */
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "api_impl.h"
#include "lce_version.h"
#include "lcebeam.h"
#include "main_cli.h"
#include "mesh.h"
#include "output.h"
#include "params.h"
#include "split.h"

static volatile sig_atomic_t g_stop = 0; /* the signal that asked the run to end */

static void on_signal(int sig) { g_stop = sig; }

/* One line "lcebeam: ..." on stderr; control characters (a newline in a path) escaped. */
void msg(const char *fmt, ...)
{
    char buf[8192];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    fputs("lcebeam: ", stderr);
    for (const unsigned char *c = (const unsigned char *)buf; *c; c++) {
        if (*c < 32 || *c == 127) fprintf(stderr, "\\x%02x", *c);
        else fputc(*c, stderr);
    }
    fputc('\n', stderr);
}

static void usage(FILE *f)
{
    fputs("usage: lcebeam run SCENE [--set key=value]... [--out DIR] [--force] [--checkpoint-every S]\n"
          "       lcebeam run --continue DIR [--set t_end=T]... [--checkpoint-every S]\n"
          "       lcebeam params SCENE [--set key=value]...\n"
          "       lcebeam keys [--markdown] [KEY]...\n"
          "       lcebeam sweep SPEC [--out DIR] [--jobs N] [--engine serial|parallel|slurm]\n"
          "                     [--yes] [--no-submit] [--wait] [--attach] [--batch N]\n"
          "                     [--sshloginfile F] [--slurm-opt OPT]...  (docs/sweep.md)\n"
          "       lcebeam collect DIR\n"
          "       lcebeam stability SCENE [--set key=value]... [--find KEY=LO:HI] [--find-all]\n"
          "                     [--points N] [--out DIR] [--force]\n"
          "       lcebeam fit SCENE --data FILE --fit KEY[,KEY...] [--set key=value]...\n"
          "                     [--out DIR] [--jobs N] [--max-runs N] [--force]\n"
          "       lcebeam --help | --version\n"
          "\n"
          "run      simulate the scene; writes history.tsv, summary.tsv (and shapes.tsv,\n"
          "         profiles.tsv when dt_shape > 0) into DIR; default out/NAME, or\n"
          "         out/NAME-HASH when --set changes the scene (HASH names the settings)\n"
          "params   print every parameter in force as a valid scene file\n"
          "keys     every scene key: meaning, unit, default, allowed values, the shipped\n"
          "         scenes' values, and the conventions (angles, faces, signs)\n"
          "--set    override one scene key (SI units), repeatable\n"
          "sweep    run every point of the grid SPEC describes, each a normal run in\n"
          "         DIR/points/ID (default DIR out/SPECNAME); DIR/sweep.tsv has a row per\n"
          "         point; the same command again resumes (complete points are kept)\n"
          "collect  rewrite DIR/sweep.tsv from the points (e.g. while a Slurm job runs)\n"
          "stability  the steady lit equilibrium, the eigenvalues of the system linearized\n"
          "         about it (DIR/stability.tsv: sigma [1/s], freq [Hz], mode); with --find\n"
          "         the value of KEY in [LO, HI] where the leading pair crosses sigma = 0\n"
          "         (summary.tsv critical_KEY, critical_freq_Hz, each with its _err;\n"
          "         --find-all: every one); the discretization from tol; default DIR\n"
          "         out/NAME-stability, or out/NAME-HASH-stability when --set changes the\n"
          "         scene; an earlier analysis there is redone without --force\n"
          "fit      the values of the keys that fit the measured history FILE ('# t COL ...',\n"
          "         history.tsv's columns, optional sigma_COL), with standard errors, 95 %\n"
          "         intervals, correlations and a warning where the data cannot separate\n"
          "         keys (DIR/fit.tsv, fit_corr.tsv, fit_history.tsv; docs/fit.md); default\n"
          "         DIR out/NAME[-HASH]-fit\n"
          "cycle    lcebeam cycle SCENE [--set key=value]... [--warm S] [--steps N] [--out DIR]:\n"
          "         the periodic orbit under steady light by shooting, its Floquet multipliers\n"
          "         (DIR/cycle.tsv, cycle_history.tsv; docs/cycle.md); default DIR\n"
          "         out/NAME-cycle[-HASH]\n"
          "--force  replace a complete run in DIR; the old files stay until the new run\n"
          "         completes\n"
          "--continue DIR  extend the run in DIR from its checkpoint (only t_end, dt_out and\n"
          "         dt_shape may change); the history goes on as if never stopped\n"
          "--checkpoint-every S  wall seconds between checkpoints at output times\n"
          "         (default 1; 0: every output time); one is always written at the end\n"
          "\n"
          "Exit: 0 ok, 1 output not written, 2 bad input, 3 solver failure, 75 DIR in use\n"
          "by another run, 128+signal when interrupted (partial output kept).\n",
          f);
}

static void progress(void *ctx, double t, double t_end, long steps, double wall)
{
    (void)ctx;
    double frac = t / t_end;
    double eta = frac > 0 ? wall * (1.0 - frac) / frac : 0.0;
    fprintf(stderr, "\r  t = %-10.4g s  %5.1f%%  %8ld steps  ETA %6.1f s ", t, 100.0 * frac,
            steps, eta);
    fflush(stderr);
}

/* ---- the scene and its options ----------------------------------------------------- */

int parse_seconds(const char *opt, const char *arg, double *v)
{
    char *end = NULL;
    double x = arg ? strtod(arg, &end) : -1;
    if (!arg || end == arg || *end || !(x >= 0) || x > 1e9) {
        msg("%s: expected a number of seconds >= 0, got '%s'", opt, arg ? arg : "");
        return EXIT_INPUT;
    }
    *v = x;
    return 0;
}

/* Read argv[2] and the options after it into p (base: the scene as read, before --set);
 * main_cli.h.  The scene, --set and the checks go through the public API's scene
 * (lcebeam.h); p and base are copies of its parameters for the modules it does not cover.
 * Returns 0, or the exit status after saying why. */
static int load_scene_h(int argc, char **argv, int is_run, lcebeam_scene **out, lce_params *base, run_opts *o,
                        scene_opt_fn extra, void *ctx)
{
    char err[1024];
    memset(o, 0, sizeof *o);
    o->ckpt_every = -1;
    int used, st = 0;
    lcebeam_scene *sc = NULL;
    int rc = lcebeam_scene_load(argv[2], &sc, err, sizeof err);
    if (rc != LCEBEAM_OK) { msg("%s", err); return rc == LCEBEAM_ENOMEM ? EXIT_IO : EXIT_INPUT; }
    if (base) *base = *lce_api_scene_params(sc);
    for (int i = 3; i < argc && !st; i++) {
        const char *kv = NULL;
        if (!strcmp(argv[i], "--set")) {
            if (i + 1 >= argc) { msg("--set: missing key=value"); st = EXIT_INPUT; break; }
            kv = argv[++i];
        } else if (!strncmp(argv[i], "--set=", 6)) {
            kv = argv[i] + 6;
        } else if (is_run && !strcmp(argv[i], "--out")) {
            if (i + 1 >= argc || !argv[i + 1][0]) { msg("--out: missing directory"); st = EXIT_INPUT; break; }
            o->out = argv[++i];
        } else if (is_run && !strcmp(argv[i], "--force")) {
            o->force = 1;
        } else if (is_run == 1 && !strcmp(argv[i], "--checkpoint-every")) {
            if (parse_seconds(argv[i], i + 1 < argc ? argv[i + 1] : NULL, &o->ckpt_every)) { st = EXIT_INPUT; break; }
            i++;
        } else if (extra && (used = extra(argc, argv, i, ctx)) != 0) {
            if (used < 0) { st = -used; break; }
            i += used - 1;
        } else {
            msg("unknown argument '%s' (try --help)", argv[i]);
            st = EXIT_INPUT;
            break;
        }
        if (kv) {
            /* the message as the parser's own err[1024] held it */
            if ((rc = lcebeam_scene_set_arg(sc, kv)) != LCEBEAM_OK) {
                snprintf(err, sizeof err, "%s", lcebeam_scene_errmsg(sc));
                msg("%s", err);
                st = rc == LCEBEAM_ENOMEM ? EXIT_IO : EXIT_INPUT;
                break;
            }
            o->nset++;
        }
    }
    if (!st && (rc = lcebeam_scene_validate(sc)) != LCEBEAM_OK) {
        snprintf(err, sizeof err, "%s", lcebeam_scene_errmsg(sc));
        msg("%s", err);
        st = EXIT_INPUT;
    }
    if (st) lcebeam_scene_free(sc);
    else *out = sc;
    return st;
}

int load_scene(int argc, char **argv, int is_run, lce_params *p, lce_params *base, run_opts *o,
               scene_opt_fn extra, void *ctx)
{
    lcebeam_scene *sc = NULL;
    int st = load_scene_h(argc, argv, is_run, &sc, base, o, extra, ctx);
    if (st) return st;
    *p = *lce_api_scene_params(sc);
    lcebeam_scene_free(sc);
    return 0;
}

/* out/NAME for the scene as it is; out/NAME-HASH when the settings differ from it, HASH
 * the FNV-1a hash of the "key=value" lines that differ (in key-table order), so that
 * the same settings find the same folder and any other ones another. */
void default_dir(const lce_params *p, const lce_params *base, char *dir, size_t len)
{
    unsigned h = 2166136261u;
    int differ = 0;
    for (int k = 0; k < lce_params_nkeys(); k++) {
        char a[64], b[64], line[160];
        lce_params_format(p, k, a, sizeof a);
        lce_params_format(base, k, b, sizeof b);
        if (!strcmp(a, b)) continue;
        differ = 1;
        snprintf(line, sizeof line, "%s=%s\n", lce_params_key(k), a);
        for (const unsigned char *c = (const unsigned char *)line; *c; c++) h = (h ^ *c) * 16777619u;
    }
    if (differ) snprintf(dir, len, "out/%s-%08x", p->name, h);
    else snprintf(dir, len, "out/%s", p->name);
}

/* ---- provenance ------------------------------------------------------------------- */

/* The command line as a shell would take it back: arguments with anything but
 * [A-Za-z0-9_./=:,+-] in single quotes; control characters as \xNN. */
static void command_line(int argc, char **argv, char *buf, size_t len)
{
    size_t o = 0;
    for (int i = 0; i < argc && o + 8 < len; i++) {
        const char *a = argv[i];
        int plain = *a != '\0';
        for (const char *c = a; *c; c++)
            plain &= (*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') || (*c >= '0' && *c <= '9') ||
                     strchr("_./=:,+-", *c) != NULL;
        if (i) buf[o++] = ' ';
        if (!plain) buf[o++] = '\'';
        for (const unsigned char *c = (const unsigned char *)a; *c && o + 8 < len; c++) {
            if (*c < 32 || *c == 127) o += (size_t)snprintf(buf + o, len - o, "\\x%02x", *c);
            else if (*c == '\'') o += (size_t)snprintf(buf + o, len - o, "'\\''");
            else buf[o++] = (char)*c;
        }
        if (!plain) buf[o++] = '\'';
    }
    buf[o] = '\0';
}

/* summary.tsv's first lines: what ran, where, when, which build, which scene. */
int provenance(char *buf, size_t len, int argc, char **argv, const lce_params *p, const char *run_id,
               time_t start)
{
    char cmd[4096], host[256] = "unknown", when[32], cwd[4096] = "unknown";
    command_line(argc, argv, cmd, sizeof cmd);
    if (gethostname(host, sizeof host) != 0) snprintf(host, sizeof host, "unknown");
    host[sizeof host - 1] = '\0';
    if (!getcwd(cwd, sizeof cwd)) snprintf(cwd, sizeof cwd, "unknown");
    struct tm tm;
    gmtime_r(&start, &tm);
    strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", &tm);
    for (char *c = cwd; *c; c++)
        if ((unsigned char)*c < 32) *c = '?';
    return snprintf(buf, len, "run_id\t%s\nprogram\tlcebeam\nversion\t%s\nbuild\t%s\ncommand\t%s\n"
                              "cwd\t%s\nhost\t%s\nstart_utc\t%s\nscene\t%s\n",
                    run_id, lce_version, lce_build, cmd, cwd, host, when, p->name);
}

/* ---- commands ------------------------------------------------------------------------ */

/* lcebeam params: all through the public API's scene (lcebeam.h). */
static int cmd_params(lcebeam_scene *sc)
{
    char text[16384];
    char chosen[512];
    const char *w;
    for (int i = 0, n = lcebeam_scene_nwarnings(sc); i < n; i++) msg("warning: %s", lcebeam_scene_warning(sc, i));
    /* what a run would take from tol (split_tol.c), as a comment: the keys stay as read */
    lcebeam_scene_discretization(sc, chosen, sizeof chosen);
    for (int i = 0; (w = lcebeam_scene_warning(sc, i)) != NULL; i++) msg("warning: %s", w);
    int n = lcebeam_scene_write(sc, text, sizeof text);
    if (n < 0 || (size_t)n >= sizeof text) { msg("params: buffer too small"); return EXIT_IO; }
    fputs(text, stdout);
    printf("# discretization a run takes (tol = %g): %s\n", lcebeam_scene_get_real(sc, "tol"), chosen);
    return ferror(stdout) || fflush(stdout) ? EXIT_IO : 0;
}

static int cmd_keys(int argc, char **argv)
{
    int markdown = 0, n = 0;
    const char *only[128];
    for (int i = 2; i < argc; i++) {
        if (!strcmp(argv[i], "--markdown")) markdown = 1;
        else if (argv[i][0] == '-') { msg("keys: unknown option '%s' (try --help)", argv[i]); return EXIT_INPUT; }
        else if (n < 128) only[n++] = argv[i];
    }
    const char *bad = NULL;
    int rc = keyref_write(stdout, markdown, only, n, &bad);
    if (rc == LCEBEAM_EARG && bad) {
        const char *sug = lcebeam_key_suggest(bad);
        if (sug) msg("keys: unknown key '%s' (did you mean '%s'?)", bad, sug);
        else msg("keys: unknown key '%s'", bad);
        return EXIT_INPUT;
    }
    if (rc != LCEBEAM_OK || fflush(stdout) != 0) { msg("keys: cannot write the reference"); return EXIT_IO; }
    return 0;
}

/* SIGINT, SIGHUP, SIGTERM end the run at the next step; a second one of them kills.
 * Installed first thing, then unblocked: a parent that blocks them before exec (a sweep
 * engine stopping a point that is just starting) has them delivered here, handled. */
static void catch_signals(void)
{
    static const int SIGS[] = {SIGINT, SIGHUP, SIGTERM};
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sa.sa_flags = SA_RESETHAND;
    sigemptyset(&sa.sa_mask);
    for (size_t i = 0; i < sizeof SIGS / sizeof *SIGS; i++) sigaddset(&sa.sa_mask, SIGS[i]);
    for (size_t i = 0; i < sizeof SIGS / sizeof *SIGS; i++) sigaction(SIGS[i], &sa, NULL);
    sigprocmask(SIG_UNBLOCK, &sa.sa_mask, NULL);
}

/* The last line of a run, and its exit status. */
static int report(const lce_split *s, const lce_params *p, int rc, const char *scene, const char *dir,
                  const char *why)
{
    const char *stage;
    double fail_t, fail_res;
    lce_split_failure(s, &stage, &fail_t, &fail_res);
    lce_split_stats st;
    lce_split_get_stats(s, &st);
    if (rc == LCE_EINTR) {
        int sig = g_stop ? (int)g_stop : SIGINT;
        msg("interrupted (%s) at t = %.6g s; partial output in %s/history.partial.tsv", sig == SIGTERM ? "SIGTERM"
            : sig == SIGHUP ? "SIGHUP" : "SIGINT", lce_split_time(s), dir);
        return 128 + sig;
    }
    if (rc == LCE_EIO) {
        if (why) msg("%s", why);
        else msg("cannot write output in %s", dir);
        return EXIT_IO;
    }
    if (rc != LCE_OK) {
        char adv[320];
        lce_split_advice(s, adv, sizeof adv);
        msg("%s: step rejected down to dt_min at t = %.9g s: stage '%s' failed (%s, residual %.3g)%s%s; "
            "partial output in %s/history.partial.tsv",
            scene, fail_t, stage ? stage : "?", lce_strerror(rc), fail_res, adv[0] ? ": " : "", adv, dir);
        return EXIT_SOLVER;
    }
    msg("%s: t_end = %g s in %ld steps (%ld rejected), %.3f s; output in %s", p->name, p->t_end,
        st.steps, st.rejected_steps, st.wall_s, dir);
    return 0;
}

int run_split(int argc, char **argv, lce_split *s, const lce_params *p, const char *dir,
              const lce_out_opts *oo, const char *label, const char *extra)
{
    char err[8192];
    time_t start = time(NULL);
    lce_out *out = NULL;
    int rc = lce_out_open(&out, dir, oo, err, sizeof err);
    if (rc != LCE_OK) {
        msg("%s", err);
        lce_split_free(s);
        return rc == LCE_EBUSY ? EXIT_BUSY : EXIT_IO;
    }
    const lce_warnings *w = lce_split_warnings(s);
    for (int i = 0; i < w->n; i++) msg("warning: %s", w->msg[i]);
    const int n_warned = w->n;
    int tty = isatty(STDERR_FILENO);
    rc = lce_split_run(s, out, &g_stop, tty ? progress : NULL, NULL);
    if (tty) fputs("\r\033[K", stderr);
    for (int i = n_warned; i < w->n; i++) msg("warning: %s", w->msg[i]);   /* from the steps taken */

    char summary[65536];
    int n = provenance(summary, sizeof summary, argc, argv, p, lce_out_run_id(out), start);
    if (n >= 0 && extra) n += snprintf(summary + n, sizeof summary - (size_t)n, "%s", extra);
    int ok = rc == LCE_OK;
    if (n < 0 || (size_t)n >= sizeof summary || lce_split_summary(s, rc, summary + n, sizeof summary - (size_t)n) < 0 ||
        lce_out_finish(out, summary, ok, err, sizeof err) != LCE_OK) {
        msg("%s", n >= 0 && err[0] ? err : "cannot write summary.tsv");
        if (ok) rc = LCE_EIO;
    }
    int status = report(s, p, rc, label, dir, lce_out_error(out));
    lce_out_close(out);
    lce_split_free(s);
    return status;
}

static int cmd_run(int argc, char **argv, const lce_params *p, const lce_params *base, const run_opts *o)
{
    char dir[4096];
    if (o->out) snprintf(dir, sizeof dir, "%s", o->out);
    else default_dir(p, base, dir, sizeof dir);
    int rc = LCE_OK;
    lce_split *s = lce_split_alloc(p, &rc);
    if (!s) {
        msg("cannot set up the solver for %s (%s)", argv[2], lce_strerror(rc));
        return rc == LCE_ENOMEM ? EXIT_IO : EXIT_INPUT;
    }
    if (o->ckpt_every >= 0) lce_split_set_checkpoint_every(s, o->ckpt_every);
    lce_out_opts oo = {o->force, NULL, NULL};
    return run_split(argc, argv, s, p, dir, &oo, argv[2], NULL);
}

int main(int argc, char **argv)
{
    if (argc < 2) { usage(stderr); return EXIT_INPUT; }
    const char *cmd = argv[1];
    if (!strcmp(cmd, "--help") || !strcmp(cmd, "-h") || !strcmp(cmd, "help")) {
        usage(stdout);
        return 0;
    }
    if (!strcmp(cmd, "--version")) {
        printf("lcebeam %s (build %s)\n", lce_version, lce_build);
        return 0;
    }
    if (!strcmp(cmd, "keys")) return cmd_keys(argc, argv);
    if (!strcmp(cmd, "sweep")) return cmd_sweep(argc, argv);
    if (!strcmp(cmd, "collect")) return cmd_collect(argc, argv);
    if (!strcmp(cmd, "sweep-task")) return cmd_sweep_task(argc, argv);
    if (!strcmp(cmd, "stability")) return cmd_stability(argc, argv);
    if (!strcmp(cmd, "fit")) return cmd_fit(argc, argv);
    if (!strcmp(cmd, "cycle")) return cmd_cycle(argc, argv);   /* main_cycle.c */
    int is_run = !strcmp(cmd, "run"), is_params = !strcmp(cmd, "params");
    /* from the start: a signal before the time loop ends the run at its first step, with
     * the partial files of a run interrupted there, instead of killing it unannounced */
    if (is_run) catch_signals();
    if (is_run && argc >= 3 && !strcmp(argv[2], "--continue")) return cmd_continue(argc, argv);
    if (!is_run && !is_params) {
        msg("unknown command '%s' (try --help)", cmd);
        return EXIT_INPUT;
    }
    if (argc < 3 || argv[2][0] == '-') {
        msg("%s needs a scene file (try --help)", cmd);
        return EXIT_INPUT;
    }
    lce_params p, base;
    run_opts o;
    if (is_params) {
        lcebeam_scene *sc = NULL;
        int st = load_scene_h(argc, argv, 0, &sc, NULL, &o, NULL, NULL);
        if (st) return st;
        st = cmd_params(sc);
        lcebeam_scene_free(sc);
        return st;
    }
    int st = load_scene(argc, argv, is_run, &p, &base, &o, NULL, NULL);
    if (st) return st;
    return cmd_run(argc, argv, &p, &base, &o);
}
