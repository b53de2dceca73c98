/* main_sweep.c -- the sweep commands of the program (part of main: it prints and
 * returns exit statuses; the work is in the sweep module, sweep.h).
 *
 *   lcebeam sweep SPEC [--out DIR] [--jobs N] [--engine serial|parallel|slurm] [--yes]
 *                 [--no-submit] [--wait] [--attach] [--batch N] [--sshloginfile F]
 *                 [--slurm-opt OPT]...
 *   lcebeam collect DIR
 *   lcebeam sweep-task DIR ID | DIR --list FILE --batch B --index K   (the engines')
 *
 * Exit status: 0 every point complete (or the Slurm job submitted), 1 the folder or an
 * engine could not work (busy, not writable), 2 bad input (nothing run), 3 some point
 * did not complete (its row in sweep.tsv says why), 128 + signal when interrupted.
 */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "lce_alloc.h"
#include "main_cli.h"
#include "params.h"
#include "sweep.h"


static volatile sig_atomic_t g_sweep_stop = 0;
static int g_sweep_sig = 0;

static void on_sweep_signal(int sig)
{
    g_sweep_stop = 1;
    g_sweep_sig = sig;
}

/* SIGINT, SIGTERM, SIGHUP end the sweep (or task) after the running points are
 * recorded; no SA_RESTART, so a wait returns and forwards the signal. */
static void sweep_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_sweep_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);
}

static int self_path(char *buf, size_t len)
{
    ssize_t n = readlink("/proc/self/exe", buf, len - 1);
    if (n <= 0) return -1;
    buf[n] = '\0';
    return 0;
}

typedef struct {
    int tty;
    double last;
    long last_done;
} sweep_prog;

static void sweep_progress(void *ctx, const lce_sweep_tally *t, const char *note, double el)
{
    sweep_prog *g = ctx;
    if (note) { /* a line of its own: a failure, a job's state */
        if (g->tty) fputs("\r\033[K", stderr);
        msg("%s", note);
        fflush(stderr);
        return;
    }
    long done = t->done, total = t->total;
    double eta = done > 0 ? el * (double)(total - done) / (double)done : 0.0;
    char intr[48] = "";
    if (t->interrupted) snprintf(intr, sizeof intr, ", %ld interrupted", t->interrupted);
    if (g->tty) {
        fprintf(stderr, "\r  sweep: %ld/%ld points, %ld failed%s, %.0f s, ETA %.0f s ", done, total, t->failed, intr,
                el, eta);
    } else if (done == total || el - g->last >= 30 || (done - g->last_done) * 10 >= total) {
        msg("sweep: %ld/%ld points, %ld failed%s, %.0f s, ETA %.0f s", done, total, t->failed, intr, el, eta);
        g->last = el;
        g->last_done = done;
    }
    fflush(stderr);
}

/* "N points: a complete, b failed, ..." and the exit status that goes with it. */
static int sweep_report(const lce_sweep *w, int rc_engine)
{
    char err[1024];
    long c[5];
    if (lce_sweep_collect(w, c, err, sizeof err) != LCE_OK) { msg("%s", err); return 1; }
    msg("sweep %s: %ld points: %ld complete, %ld failed, %ld interrupted, %ld partial, "
        "%ld pending; table in %s/sweep.tsv",
        w->dir, w->n, c[0], c[1], c[2], c[3], c[4], w->dir);
    if (rc_engine == LCE_EINTR) return 128 + (g_sweep_sig ? g_sweep_sig : SIGINT);
    return c[0] == w->n ? 0 : 3;
}

#define MAX_SLURM_OPTS 32

typedef struct {
    const char *spec, *out, *engine, *sshlogin;
    int jobs, yes, submit, wait, attach, n_sopt;
    long batch;
    const char *sopt[MAX_SLURM_OPTS];
    char squeue[4096], scancel[4096];   /* found in PATH ("" if not) */
} sweep_args;

/* One sbatch option for an #SBATCH line: one word starting with '-', not one that the
 * sweep's script sets itself.  0 or 2 after saying why. */
static int slurm_opt_ok(const char *o)
{
    static const char *const OWN[] = {"--array", "-a", "--output", "-o", "--chdir", "-D", "--wait", "-W",
                                      "--parsable", "--job-name", "-J", "--ntasks", "-n", "--error", "-e"};
    int bad = o[0] != '-' || o[1] == '\0';
    for (const char *c = o; *c && !bad; c++) bad = (unsigned char)*c <= ' ' || *c == 0x7f;
    if (bad) {
        msg("--slurm-opt: '%s' is not one sbatch option (one word starting with '-', e.g. --partition=short, "
            "--account=proj, --time=02:00:00)", o);
        return 2;
    }
    size_t n = strcspn(o, "=");
    for (size_t k = 0; k < sizeof OWN / sizeof *OWN; k++)
        if ((strlen(OWN[k]) == n && !strncmp(o, OWN[k], n)) || (OWN[k][1] != '-' && !strncmp(o, OWN[k], 2))) {
            msg("--slurm-opt: '%s': the sweep's script sets %s itself", o, OWN[k]);
            return 2;
        }
    return 0;
}

static int sweep_parse_args(int argc, char **argv, sweep_args *a)
{
    memset(a, 0, sizeof *a);
    a->submit = 1;
    for (int i = 2; i < argc; i++) {
        const char *o = argv[i];
        int more = i + 1 < argc;
        if (!strcmp(o, "--out") && more) a->out = argv[++i];
        else if (!strcmp(o, "--engine") && more) a->engine = argv[++i];
        else if (!strcmp(o, "--sshloginfile") && more) a->sshlogin = argv[++i];
        else if ((!strcmp(o, "--slurm-opt") && more) || !strncmp(o, "--slurm-opt=", 12)) {
            const char *v = o[11] == '=' ? o + 12 : argv[++i];
            if (slurm_opt_ok(v)) return 2;
            if (a->n_sopt == MAX_SLURM_OPTS) { msg("--slurm-opt: more than %d", MAX_SLURM_OPTS); return 2; }
            a->sopt[a->n_sopt++] = v;
        }
        else if ((!strcmp(o, "--jobs") || !strcmp(o, "--batch")) && more) {
            char *end;
            long v = strtol(argv[++i], &end, 10);
            if (*end || v < 1 || v > 1000000) {
                msg("%s: '%s' is not a whole number from 1 to 1000000", o, argv[i]);
                return 2;
            }
            if (o[2] == 'j') a->jobs = (int)v;
            else a->batch = v;
        } else if (!strcmp(o, "--yes")) a->yes = 1;
        else if (!strcmp(o, "--no-submit")) a->submit = 0;
        else if (!strcmp(o, "--wait")) a->wait = 1;
        else if (!strcmp(o, "--attach")) a->attach = 1;
        else if (o[0] != '-' && !a->spec) a->spec = o;
        else {
            msg("sweep: %s '%s' (try --help)", more || o[0] != '-' ? "unknown argument" : "missing value after", o);
            return 2;
        }
    }
    if (!a->spec) { msg("sweep needs a spec file (try --help)"); return 2; }
    if (a->n_sopt && (!a->engine || strcmp(a->engine, "slurm"))) {
        msg("--slurm-opt: only with --engine slurm");
        return 2;
    }
    if (a->engine && strcmp(a->engine, "serial") && strcmp(a->engine, "parallel") && strcmp(a->engine, "slurm")) {
        msg("--engine: '%s' is not one of serial, parallel, slurm", a->engine);
        return 2;
    }
    return 0;
}

/* The spec, its scene and every point checked; the engine's program found. */
static int sweep_check(sweep_args *a, lce_sweep_spec **spec, char *scene, size_t slen,
                       char *prog, size_t plen, double *est)
{
    char err[2048];
    static lce_params base, p;
    if (lce_sweep_spec_read(a->spec, spec, err, sizeof err) != LCE_OK ||
        lce_sweep_scene_path(*spec, scene, slen, err, sizeof err) != LCE_OK) {
        msg("%s", err);
        return 2;
    }
    lce_params_defaults(&base);
    if (lce_params_read_file(&base, scene, err, sizeof err) != LCE_OK ||
        lce_sweep_validate(*spec, &base, a->yes, err, sizeof err) != LCE_OK) {
        msg("%s", err);
        return 2;
    }
    long n = (long)(*spec)->n_points, step = n > 64 ? n / 64 : 1, k = 0;
    *est = 0;
    for (long i = 0; i < n; i += step, k++)
        if (lce_sweep_point_params(*spec, &base, i, &p, err, sizeof err) == LCE_OK) *est += lce_sweep_cost_estimate(&p);
    *est /= (double)(k ? k : 1);
    const char *eng = a->engine ? a->engine : "parallel";
    if (!strcmp(eng, "parallel")) {
        int found = lce_sweep_which("parallel", prog, plen) == LCE_OK;
        char cmd[4200];
        FILE *v = NULL;
        if (found && snprintf(cmd, sizeof cmd, "'%s' --version 2>/dev/null", prog) < (int)sizeof cmd) v = popen(cmd, "r");
        char line[200] = "";
        if (v) { if (!fgets(line, sizeof line, v)) line[0] = '\0'; pclose(v); }
        if (!strstr(line, "GNU parallel")) {
            if (a->engine) {
                msg("--engine parallel needs GNU parallel (Debian package parallel): %s",
                        found ? "the parallel in PATH is not GNU parallel" : "not found in PATH");
                return 2;
            }
            prog[0] = '\0'; /* the default falls back to serial */
        }
    } else if (!strcmp(eng, "slurm") && a->submit && lce_sweep_which("sbatch", prog, plen) != LCE_OK) {
        msg("--engine slurm needs sbatch (Debian package slurm-client): not found in PATH");
        return 2;
    }
    /* squeue tells whether a job of the folder still runs (every engine asks, when the
     * folder has submitted one), scancel cancels this sweep's own on Ctrl-C */
    if (lce_sweep_which("squeue", a->squeue, sizeof a->squeue) != LCE_OK) a->squeue[0] = '\0';
    if (lce_sweep_which("scancel", a->scancel, sizeof a->scancel) != LCE_OK) a->scancel[0] = '\0';
    if (!strcmp(eng, "slurm") && a->submit && (a->wait || a->attach) && (!a->squeue[0] || !a->scancel[0])) {
        msg("--engine slurm --%s needs squeue and scancel (Debian package slurm-client): not found in PATH",
            a->wait ? "wait" : "attach");
        return 2;
    }
    return 0;
}

static int sweep_launch(const sweep_args *a, lce_sweep *w, const char *prog, double est)
{
    char err[2048], jobid[64];
    long *idx = lce_calloc((size_t)w->n, sizeof *idx);
    if (!idx) { msg("sweep: out of memory"); return 1; }
    long n = lce_sweep_pending(w, idx, w->n);
    const char *eng = a->engine ? a->engine : prog[0] ? "parallel" : "serial";
    if (!a->engine && !prog[0]) msg("GNU parallel not found (Debian package parallel): running the points one after the other");
    sweep_prog g = {isatty(STDERR_FILENO), 0, 0};
    msg("sweep %s: %ld points, %ld to run (%s), about %.3g s each", w->dir, w->n, n, eng, est);
    int rc = LCE_OK;
    if (n == 0) rc = LCE_OK;
    else if (!strcmp(eng, "serial")) rc = lce_sweep_run_serial(w, idx, n, &g_sweep_stop, sweep_progress, &g);
    else if (!strcmp(eng, "parallel")) {
        long cores = sysconf(_SC_NPROCESSORS_ONLN), pool = 0;
        int jobs = a->jobs ? a->jobs : (int)(cores > 0 ? cores : 1);
        lce_sweep_parallel_opts o = {jobs, a->batch, a->sshlogin};
        if (lce_sweep_longest_first(w, idx, n) != LCE_OK) msg("sweep: cannot estimate the points' costs; running them in order");
        rc = lce_sweep_run_parallel(w, prog, idx, n, &o, &g_sweep_stop, sweep_progress, &g, &pool, err, sizeof err);
    } else {
        lce_sweep_slurm_opts o = {a->batch, est, 60.0, a->jobs, a->submit, a->wait, a->squeue, a->scancel,
                                  a->sopt, a->n_sopt};
        long m = 0, lo = 0, hi = 0;
        rc = lce_sweep_run_slurm(w, prog, idx, n, &o, &g_sweep_stop, sweep_progress, &g, &m, &lo, &hi, jobid,
                                 sizeof jobid, err, sizeof err);
        if (rc == LCE_OK && !a->submit)
            msg("wrote %s/sweep.sbatch (%ld tasks of %ld%s%.0ld points); submit it with: sbatch %s/sweep.sbatch",
                w->dir, m, lo, lo == hi ? "" : "-", lo == hi ? 0L : hi, w->dir);
        else if (rc == LCE_OK && !a->wait)
            msg("`lcebeam collect %s` gathers the points done so far; `lcebeam sweep %s --attach` (same options) "
                "follows the job", w->dir, a->spec);
        if (rc == LCE_OK && !a->wait) { lce_free(idx); return 0; }
    }
    lce_free(idx);
    if (g.tty) fputs("\r\033[K", stderr);
    if (rc != LCE_OK && rc != LCE_EINTR) { msg("%s", err); return 1; }
    return sweep_report(w, rc);
}

/* The lock covers a Slurm job submitted from the folder: while one is still in the queue
 * no points are run or submitted again; --attach follows it to its end (Ctrl-C leaves it
 * running).  -1 when there is none (go on), else the exit status. */
static int sweep_live_job(const sweep_args *a, const lce_sweep *w)
{
    char job[64], list[4200], state[512], err[4400];
    int live = lce_sweep_live_job(w, a->squeue[0] ? a->squeue : NULL, job, sizeof job, list, sizeof list, state,
                                  sizeof state, err, sizeof err);
    if (live < 0) { msg("%s; nothing run", err); return 1; }
    if (live == 0) return -1;
    if (!a->attach || !a->scancel[0]) {
        msg("%s: Slurm job %s of this sweep is still in the queue (%s); nothing run or submitted. "
            "`lcebeam sweep %s --attach` follows it to its end, `scancel %s` cancels it",
            w->dir, job, state, a->spec, job);
        return 1;
    }
    /* the job's points still to report: not complete, and without a record written
     * since the job was submitted (its list file's time; a point's record is removed
     * when it starts and written when it ends) */
    FILE *f = fopen(list, "r");
    long *idx = lce_calloc((size_t)w->n, sizeof *idx), n = 0, i;
    char rec[4200], id[32];
    struct stat ls, rs;
    int have_ls = f && fstat(fileno(f), &ls) == 0;
    while (f && idx && n < w->n && fscanf(f, "%ld", &i) == 1) {
        if (i < 0 || i >= w->n || lce_sweep_point_complete(w, i)) continue;
        lce_sweep_id(w, i, id, sizeof id);
        snprintf(rec, sizeof rec, "%s/points/%s/point.tsv", w->dir, id);
        int since = have_ls && stat(rec, &rs) == 0 &&
                    (rs.st_mtim.tv_sec > ls.st_mtim.tv_sec ||
                     (rs.st_mtim.tv_sec == ls.st_mtim.tv_sec && rs.st_mtim.tv_nsec >= ls.st_mtim.tv_nsec));
        if (!since) idx[n++] = i;
    }
    if (f) fclose(f);
    lce_sweep_tally t;
    if (!idx || lce_sweep_tally_init(&t, w, idx, n) != LCE_OK) { lce_free(idx); msg("sweep: out of memory"); return 1; }
    lce_free(idx);
    msg("sweep %s: attached to Slurm job %s (%s), %ld points still to report", w->dir, job, state, n);
    sweep_prog g = {isatty(STDERR_FILENO), 0, 0};
    lce_sweep_slurm_opts o = {0};
    o.squeue = a->squeue;
    o.scancel = a->scancel;
    int rc = lce_sweep_follow(w, &o, job, &t, 0, &g_sweep_stop, sweep_progress, &g);
    lce_sweep_tally_free(&t);
    if (g.tty) fputs("\r\033[K", stderr);
    return sweep_report(w, rc);
}

int cmd_sweep(int argc, char **argv)
{
    sweep_args a;
    char scene[4096], prog[4096] = "", bin[4096], err[2048], dir[4096];
    double est = 0;
    lce_sweep_spec *spec = NULL;
    int rc = sweep_parse_args(argc, argv, &a);
    if (!rc) rc = sweep_check(&a, &spec, scene, sizeof scene, prog, sizeof prog, &est);
    if (rc) { lce_sweep_spec_free(spec); return rc; }
    if (a.out) snprintf(dir, sizeof dir, "%s", a.out);
    else {
        const char *b = strrchr(a.spec, '/');
        b = b ? b + 1 : a.spec;
        snprintf(dir, sizeof dir, "out/%.*s", (int)strcspn(b, "."), b);
    }
    lce_sweep *w = NULL;
    if (self_path(bin, sizeof bin) != 0) { msg("cannot find the program's own path"); return 1; }
    rc = lce_sweep_open_new(dir, spec, scene, bin, &w, err, sizeof err);
    lce_sweep_spec_free(spec);
    if (rc != LCE_OK) { msg("%s", err); return rc == LCE_EPARSE ? 2 : 1; }
    int lock;
    long holder;
    if (lce_sweep_lock(w, &lock, &holder) != LCE_OK) {
        /* a peek at the jobs it submitted (read only: the file is the holder's) */
        char ids[4200], job[64] = "";
        snprintf(ids, sizeof ids, "%s/slurm/jobids", w->dir);
        FILE *f = fopen(ids, "r");
        if (f && fscanf(f, "%63[0-9]", job) != 1) job[0] = '\0';
        if (f) fclose(f);
        msg("%s: another sweep is running in this folder (pid %ld)%s%s%s; nothing run or submitted", w->dir, holder,
            job[0] ? ", with Slurm job " : "", job, job[0] ? " of this folder submitted" : "");
        lce_sweep_free(w);
        return 1;
    }
    sweep_signals();
    rc = sweep_live_job(&a, w);
    if (rc < 0) rc = sweep_launch(&a, w, prog, est);
    close(lock);
    lce_sweep_free(w);
    return rc;
}

int cmd_collect(int argc, char **argv)
{
    char err[2048], bin[4096] = "lcebeam";
    if (argc != 3) { msg("usage: lcebeam collect DIR"); return 2; }
    self_path(bin, sizeof bin);
    lce_sweep *w = NULL;
    if (lce_sweep_open(argv[2], bin, &w, err, sizeof err) != LCE_OK) { msg("%s", err); return 2; }
    int rc = sweep_report(w, LCE_OK);
    lce_sweep_free(w);
    return rc;
}

#define TASK_USAGE "sweep-task DIR ID | DIR --list FILE --tasks M --index K | DIR --queue FILE --claim B --worker K"

/* sweep-task DIR ID | DIR --list FILE --batch B --index K (a Slurm array task) |
 * DIR --queue FILE --claim B --worker K (a worker of the parallel pool) */
int cmd_sweep_task(int argc, char **argv)
{
    char err[2048], bin[4096];
    if (argc < 4) { msg(TASK_USAGE); return 2; }
    if (self_path(bin, sizeof bin) != 0) return 1;
    lce_sweep *w = NULL;
    if (lce_sweep_open(argv[2], bin, &w, err, sizeof err) != LCE_OK) { msg("%s", err); return 2; }
    sweep_signals();
    int rc;
    char *end;
    if (argc == 4) {
        long i = strtol(argv[3], &end, 10);
        if (*end || i < 0 || i >= w->n) { msg("sweep-task: no point '%s'", argv[3]); lce_sweep_free(w); return 2; }
        rc = lce_sweep_point_complete(w, i) ? 0 : lce_sweep_run_point(w, i, &g_sweep_stop);
    } else if (argc == 9 && !strcmp(argv[3], "--list") && !strcmp(argv[5], "--batch") && !strcmp(argv[7], "--index")) {
        long b = strtol(argv[6], &end, 10), k = *end ? -1 : strtol(argv[8], &end, 10);
        if (*end || b < 1 || k < 0) { msg("sweep-task: bad --batch or --index"); lce_sweep_free(w); return 2; }
        rc = lce_sweep_run_task(w, argv[4], b, 0, k, &g_sweep_stop, err, sizeof err);
        if (rc < 0) msg("%s", err);
    } else if (argc == 9 && !strcmp(argv[3], "--list") && !strcmp(argv[5], "--tasks") && !strcmp(argv[7], "--index")) {
        long m = strtol(argv[6], &end, 10), k = *end ? -1 : strtol(argv[8], &end, 10);
        if (*end || m < 1 || k < 0 || k >= m) { msg("sweep-task: bad --tasks or --index"); lce_sweep_free(w); return 2; }
        rc = lce_sweep_run_task(w, argv[4], 0, m, k, &g_sweep_stop, err, sizeof err);
        if (rc < 0) msg("%s", err);
    } else if (argc == 9 && !strcmp(argv[3], "--queue") && !strcmp(argv[5], "--claim") && !strcmp(argv[7], "--worker")) {
        long b = strtol(argv[6], &end, 10);
        if (*end || b < 1) { msg("sweep-task: bad --claim"); lce_sweep_free(w); return 2; }
        rc = lce_sweep_run_queue(w, argv[4], b, &g_sweep_stop, err, sizeof err);
        if (rc < 0) msg("%s", err);
    } else {
        msg(TASK_USAGE);
        lce_sweep_free(w);
        return 2;
    }
    lce_sweep_free(w);
    if (rc < 0) return 1;
    if (rc == 2) return 128 + (g_sweep_sig ? g_sweep_sig : SIGTERM);
    return rc; /* 0 complete, 1 a point failed (its row says why) */
}
