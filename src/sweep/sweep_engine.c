/* sweep_engine.c -- the engines that run a sweep's points: serial (children of this
 * process), GNU parallel (a pool of workers, one per slot, that take points from one
 * queue: `lcebeam sweep-task DIR --queue Q`) and Slurm (a job array, `lcebeam
 * sweep-task DIR --list L --batch B --index K`).  Every engine ends in
 * lce_sweep_run_point, so a point is the same process whoever starts it. */
#include "sweep.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "lce_alloc.h"
#include "output.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void nap(double s)
{
    struct timespec ts = {(time_t)s, (long)((s - floor(s)) * 1e9)};
    nanosleep(&ts, NULL);
}

int lce_sweep_run_serial(const lce_sweep *w, const long *idx, long n, volatile sig_atomic_t *stop,
                         lce_sweep_progress_fn progress, void *ctx)
{
    double t0 = now();
    long failed = 0;
    for (long k = 0; k < n; k++) {
        if (stop && *stop) return LCE_EINTR;
        int rc = lce_sweep_run_point(w, idx[k], stop);
        if (rc < 0) return rc;
        if (rc == 2) return LCE_EINTR;
        failed += rc != 0;
        if (progress) progress(ctx, k + 1, n, failed, now() - t0);
    }
    return LCE_OK;
}

int lce_sweep_which(const char *name, char *path, size_t len)
{
    const char *p = getenv("PATH");
    if (!p || !*p) p = "/usr/local/bin:/usr/bin:/bin";
    while (*p) {
        size_t n = strcspn(p, ":");
        if (n && (size_t)snprintf(path, len, "%.*s/%s", (int)n, p, name) < len && access(path, X_OK) == 0) {
            struct stat st;
            if (stat(path, &st) == 0 && S_ISREG(st.st_mode)) return LCE_OK;
        }
        p += n + (p[n] == ':');
    }
    return LCE_EARG;
}

/* The indices, one a line, into path. */
static int write_list(const char *path, const long *idx, long n)
{
    char tmp[PATH_MAX + 528];
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    FILE *f = fopen(tmp, "w");
    if (!f) return LCE_EIO;
    for (long k = 0; k < n; k++) fprintf(f, "%ld\n", idx[k]);
    int bad = ferror(f) | (fclose(f) != 0);
    if (bad || rename(tmp, path) != 0) { unlink(tmp); return LCE_EIO; }
    return LCE_OK;
}

/* Start the program words[0] with arguments words[1..] (NULL-terminated; stdout into
 * out_path when given); pid or -1. */
static pid_t start(const char *const *words, const char *out_path)
{
    static const int MAXW = 32;
    char store[4 * PATH_MAX + 1024], *argv[32];
    size_t o = 0;
    int a = 0;
    for (; words[a] && a < MAXW - 1; a++) {
        size_t n = strlen(words[a]) + 1;
        if (o + n > sizeof store) return -1;
        memcpy(store + o, words[a], n);
        argv[a] = store + o;
        o += n;
    }
    argv[a] = NULL;
    pid_t pid = fork();
    if (pid != 0) return pid;
    int in = open("/dev/null", O_RDONLY);
    if (in >= 0) dup2(in, 0);
    if (out_path) {
        int fd = open(out_path, O_WRONLY | O_CREAT | O_TRUNC, 0666);
        if (fd >= 0) dup2(fd, 1);
    }
    execv(argv[0], argv);
    _exit(127);
}

/* Wait for child pid, reporting progress.log every 50 ms; *stop closes the queue (when
 * given) and forwards SIGTERM once.  The child's exit status (128 + signal when killed). */
static int watch(const lce_sweep *w, pid_t pid, long total, const char *queue, volatile sig_atomic_t *stop,
                 lce_sweep_progress_fn progress, void *ctx, int *stopped)
{
    long long off = 0;
    long done = 0, failed = 0, first;
    char path[PATH_MAX + 512];
    struct stat st;
    snprintf(path, sizeof path, "%s/progress.log", w->dir);
    if (stat(path, &st) == 0) off = (long long)st.st_size; /* count this launch only */
    double t0 = now();
    int status = 0, sent = 0;
    for (;;) {
        pid_t r = waitpid(pid, &status, WNOHANG);
        if (stop && *stop && !sent) {
            if (queue) lce_sweep_claim(queue, 0, 1, &first);
            kill(pid, SIGTERM);
            sent = 1;
        }
        long d = lce_sweep_progress(w, &off, &failed);
        if (d && progress) progress(ctx, done += d, total, failed, now() - t0);
        if (r == pid || (r < 0 && errno != EINTR)) break;
        nap(0.05);
    }
    *stopped = sent;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

/* ---- the queue of a worker pool ----------------------------------------------------- */

#define QUEUE_CLOSED (LCE_SWEEP_MAX_POINTS * 4L)   /* a counter past every queue */

int lce_sweep_claim(const char *queue, long claim, int do_close, long *first)
{
    char path[PATH_MAX + 16], buf[32];
    *first = QUEUE_CLOSED;
    if (snprintf(path, sizeof path, "%s.next", queue) >= (int)sizeof path) return LCE_EIO;
    int fd = open(path, O_RDWR | O_CLOEXEC);   /* never created here: a stale worker finds no queue */
    if (fd < 0) return errno == ENOENT ? LCE_OK : LCE_EIO;
    struct flock fl = {.l_type = F_WRLCK, .l_whence = SEEK_SET};
    if (fcntl(fd, F_SETLKW, &fl) != 0) {
        int e = errno;
        close(fd);
        return e == EINTR ? LCE_EINTR : LCE_EIO;
    }
    ssize_t got = pread(fd, buf, sizeof buf - 1, 0);
    int rc = LCE_EIO;
    if (got > 0) {
        buf[got] = '\0';
        char *end;
        long k = strtol(buf, &end, 10);
        if (end != buf && k >= 0) {
            long next = do_close ? QUEUE_CLOSED : k >= QUEUE_CLOSED - claim ? QUEUE_CLOSED : k + claim;
            int n = snprintf(buf, sizeof buf, "%020ld\n", next);   /* fixed width: no stale tail */
            if (pwrite(fd, buf, (size_t)n, 0) == n) {
                *first = k;
                rc = LCE_OK;
            }
        }
    }
    close(fd); /* releases the lock */
    return rc;
}

/* The list file: indices, one a line, into a new array (*n of them). */
static long *read_list(const char *path, long *n, char *err, size_t errlen)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return NULL;
    }
    long cap = 1024, m = 0, v, *a = lce_calloc((size_t)cap, sizeof *a);
    while (a && fscanf(f, "%ld", &v) == 1) {
        if (m == cap) {
            long *b = lce_calloc((size_t)cap * 2, sizeof *b);
            if (b) memcpy(b, a, (size_t)m * sizeof *a);
            lce_free(a);
            a = b;
            cap *= 2;
            if (!a) break;
        }
        a[m++] = v;
    }
    int bad = !a || !feof(f);
    fclose(f);
    if (bad) {
        snprintf(err, errlen, "%s: %s", path, a ? "not a list of point indices" : "out of memory");
        lce_free(a);
        return NULL;
    }
    *n = m;
    return a;
}

int lce_sweep_run_queue(const lce_sweep *w, const char *queue, long claim, volatile sig_atomic_t *stop,
                        char *err, size_t errlen)
{
    long n = 0, *list = read_list(queue, &n, err, errlen);
    if (!list) return LCE_EARG;
    for (long k = 0; k < n; k++)
        if (list[k] < 0 || list[k] >= w->n) {
            snprintf(err, errlen, "%s: point %ld is not in the sweep (0..%ld)", queue, list[k], w->n - 1);
            lce_free(list);
            return LCE_EARG;
        }
    if (claim < 1) claim = 1;
    int worst = 0;
    while (worst < 2) {
        long first;
        if (stop && *stop) { worst = 2; break; }
        int rc = lce_sweep_claim(queue, claim, 0, &first);
        if (rc == LCE_EINTR) continue;   /* stop is looked at above */
        if (rc != LCE_OK) {
            snprintf(err, errlen, "%s.next: cannot take the next point: %s", queue, strerror(errno));
            worst = LCE_EIO;
            break;
        }
        if (first >= n) break;           /* empty or closed */
        for (long k = first; k < first + claim && k < n && worst < 2; k++) {
            if (stop && *stop) { worst = 2; break; }
            if (lce_sweep_point_complete(w, list[k])) continue;
            int r = lce_sweep_run_point(w, list[k], stop);
            if (r < 0) {
                snprintf(err, errlen, "point %ld: %s", list[k], lce_strerror(r));
                worst = r;
                break;
            }
            if (r > worst) worst = r;
        }
        if (worst < 0) break;
    }
    lce_free(list);
    return worst;
}

typedef struct { double est; long pos, idx; } ranked;

static int by_cost(const void *a, const void *b)
{
    const ranked *x = a, *y = b;
    if (x->est != y->est) return x->est > y->est ? -1 : 1;
    return (x->pos > y->pos) - (x->pos < y->pos);
}

int lce_sweep_longest_first(const lce_sweep *w, long *idx, long n)
{
    static lce_params base, p;   /* large: not on the stack (main's one-shot command) */
    char err[1024];
    lce_params_defaults(&base);
    if (lce_params_read_file(&base, w->scene, err, sizeof err) != LCE_OK) return LCE_EPARSE;
    ranked *r = lce_calloc((size_t)(n > 0 ? n : 1), sizeof *r);
    if (!r) return LCE_ENOMEM;
    for (long k = 0; k < n; k++) {
        r[k].pos = k;
        r[k].idx = idx[k];
        r[k].est = lce_sweep_point_params(w->spec, &base, idx[k], &p, err, sizeof err) == LCE_OK
                       ? lce_sweep_cost_estimate(&p) : 0.0;
    }
    qsort(r, (size_t)n, sizeof *r, by_cost);
    for (long k = 0; k < n; k++) idx[k] = r[k].idx;
    lce_free(r);
    return LCE_OK;
}

/* Slots of the pool: --jobs per host of the sshloginfile (a line "N/host" has N). */
static long pool_slots(int jobs, const char *sshloginfile)
{
    if (!sshloginfile) return jobs;
    FILE *f = fopen(sshloginfile, "r");
    if (!f) return jobs;
    char line[4096];
    long slots = 0;
    while (fgets(line, sizeof line, f)) {
        char *c = line + strspn(line, " \t");
        if (*c == '#' || *c == '\n' || *c == '\0') continue;
        char *end;
        long k = strtol(c, &end, 10);
        slots += end != c && *end == '/' && k > 0 ? k : jobs;
    }
    fclose(f);
    return slots > 0 ? slots : jobs;
}

int lce_sweep_run_parallel(const lce_sweep *w, const char *parallel, const long *idx, long n,
                           const lce_sweep_parallel_opts *o, volatile sig_atomic_t *stop,
                           lce_sweep_progress_fn progress, void *ctx, long *workers, char *err,
                           size_t errlen)
{
    char queue[PATH_MAX + 512], next[PATH_MAX + 544], pool[PATH_MAX + 512], joblog[PATH_MAX + 512];
    char jobs_s[32], claim_s[32];
    long b = o->batch > 0 ? o->batch : 1, claims = (n + b - 1) / b, slots = pool_slots(o->jobs, o->sshloginfile);
    long m = slots < claims ? slots : claims, *k = lce_calloc((size_t)(m > 0 ? m : 1), sizeof *k);
    *workers = m;
    for (int v = 1;; v++) { /* a new queue each launch: a worker of an old one finds its own */
        snprintf(queue, sizeof queue, "%s/queue-%d.txt", w->dir, v);
        if (access(queue, F_OK) != 0) break;
    }
    snprintf(next, sizeof next, "%s.next", queue);
    snprintf(pool, sizeof pool, "%s/workers.txt", w->dir);
    snprintf(joblog, sizeof joblog, "%s/parallel.joblog", w->dir);
    snprintf(jobs_s, sizeof jobs_s, "%d", o->jobs);
    snprintf(claim_s, sizeof claim_s, "%ld", b);
    for (long j = 0; k && j < m; j++) k[j] = j;
    static const long zero = 0;
    int wrote = k && write_list(queue, idx, n) == LCE_OK && write_list(next, &zero, 1) == LCE_OK &&
                write_list(pool, k, m) == LCE_OK;
    lce_free(k);
    if (!wrote) {
        snprintf(err, errlen, "%s: cannot write the queue of points: %s", w->dir, strerror(errno));
        return LCE_EIO;
    }
    /* -q: each word of the command stays one word on the (possibly remote) shell; -u:
     * the workers print nothing, no need to buffer their output in temporary files;
     * --termseq: one SIGTERM to the workers and their points, then 10 s to record them */
    const char *argv[40] = {parallel, "--will-cite", "-q", "-u", "--jobs", jobs_s, "--joblog", joblog,
                            "--termseq", "TERM,10000,KILL,25"};
    int a = 10;
    if (o->sshloginfile) { argv[a++] = "--sshloginfile"; argv[a++] = o->sshloginfile; }
    const char *rest[] = {"--arg-file", pool, w->bin, "sweep-task", w->dir, "--queue", queue, "--claim", claim_s,
                          "--worker", "{}", NULL};
    for (int r = 0; rest[r]; r++) argv[a++] = rest[r];
    argv[a] = NULL;
    pid_t pid = start(argv, NULL);
    if (pid < 0) {
        snprintf(err, errlen, "cannot start %s: %s", parallel, strerror(errno));
        return LCE_EIO;
    }
    int stopped = 0;
    int code = watch(w, pid, n, queue, stop, progress, ctx, &stopped);
    unlink(next); /* the queue is spent: a worker still alive somewhere finds it empty */
    unlink(queue);
    unlink(pool);
    if (stopped) return LCE_EINTR;
    /* parallel exits with the number of failed jobs (capped at 101); those are rows with
     * their status, not an engine failure.  Beyond: parallel itself failed. */
    if (code > 101) {
        snprintf(err, errlen, "%s exited with status %d (joblog: %s)", parallel, code, joblog);
        return LCE_EIO;
    }
    return LCE_OK;
}

/* A path in single quotes for sh. */
static void sq(char *buf, size_t len, const char *s)
{
    size_t o = 0;
    if (len < 3) return;
    buf[o++] = '\'';
    for (; *s && o + 6 < len; s++) {
        if (*s == '\'') { memcpy(buf + o, "'\\''", 4); o += 4; }
        else buf[o++] = *s;
    }
    buf[o++] = '\'';
    buf[o] = '\0';
}

static int slurm_script(const lce_sweep *w, const char *list, long n, long batch, long tasks,
                        int throttle, char *err, size_t errlen)
{
    char path[PATH_MAX + 512], qbin[PATH_MAX * 2 + 512], qdir[PATH_MAX * 2 + 512], qlist[PATH_MAX * 2 + 512];
    snprintf(path, sizeof path, "%s/sweep.sbatch", w->dir);
    sq(qbin, sizeof qbin, w->bin);
    sq(qdir, sizeof qdir, w->dir);
    sq(qlist, sizeof qlist, list);
    FILE *f = fopen(path, "w");
    if (!f) {
        snprintf(err, errlen, "%s: cannot write: %s", path, strerror(errno));
        return LCE_EIO;
    }
    fprintf(f, "#!/bin/sh\n"
               "# lcebeam sweep: %ld points in %ld array tasks of up to %ld (list %s).\n"
               "# Partition, account and time limit: sbatch's own options or SBATCH_PARTITION,\n"
               "# SBATCH_ACCOUNT, SBATCH_TIMELIMIT.  A task ended by SIGTERM (time limit,\n"
               "# scancel) records its running point as interrupted; the next\n"
               "# `lcebeam sweep` over the folder reruns it.  `lcebeam collect` gathers.\n"
               "#SBATCH --job-name=lcebeam-sweep\n"
               "#SBATCH --array=0-%ld%%%d\n"
               "#SBATCH --ntasks=1\n"
               "#SBATCH --cpus-per-task=1\n"
               "#SBATCH --chdir=%s\n"
               "#SBATCH --output=%s/slurm/task-%%A_%%a.log\n"
               "export OPENBLAS_NUM_THREADS=1\n"
               "exec %s sweep-task %s --list %s --batch %ld --index \"$SLURM_ARRAY_TASK_ID\"\n",
            n, tasks, batch, list, tasks - 1, throttle, w->dir, w->dir, qbin, qdir, qlist, batch);
    if (ferror(f) | (fclose(f) != 0)) {
        snprintf(err, errlen, "%s: cannot write: %s", path, strerror(errno));
        return LCE_EIO;
    }
    return LCE_OK;
}

/* Slurm's MaxArraySize defaults to 1001: at most 1000 array tasks. */
#define SLURM_MAX_TASKS 1000

int lce_sweep_run_slurm(const lce_sweep *w, const char *sbatch, const long *idx, long n,
                        const lce_sweep_slurm_opts *o, volatile sig_atomic_t *stop,
                        lce_sweep_progress_fn progress, void *ctx, long *batch_used, long *tasks,
                        char *jobid, size_t jidlen, char *err, size_t errlen)
{
    char dir[PATH_MAX + 512], list[PATH_MAX + 512], out[PATH_MAX + 512], script[PATH_MAX + 512];
    snprintf(dir, sizeof dir, "%s/slurm", w->dir);
    if (lce_mkdir_p(dir) != LCE_OK) {
        snprintf(err, errlen, "%s: cannot make it: %s", dir, strerror(errno));
        return LCE_EIO;
    }
    long b = o->batch;
    if (b <= 0) {
        double per = o->est_point_s > 0 ? o->est_point_s : 1.0, want = o->task_s > 0 ? o->task_s : 60.0;
        b = (long)ceil(want / per);
    }
    if (b < 1) b = 1;
    if (b > n) b = n;
    if ((n + b - 1) / b > SLURM_MAX_TASKS) b = (n + SLURM_MAX_TASKS - 1) / SLURM_MAX_TASKS;
    long m = (n + b - 1) / b;
    int k = o->throttle > 0 && o->throttle < m ? o->throttle : (int)m;
    *batch_used = b;
    *tasks = m;
    for (int v = 1;; v++) { /* a new list each launch: a queued job keeps its own */
        snprintf(list, sizeof list, "%s/slurm/list-%d.txt", w->dir, v);
        if (access(list, F_OK) != 0) break;
    }
    if (write_list(list, idx, n) != LCE_OK) {
        snprintf(err, errlen, "%s: cannot write: %s", list, strerror(errno));
        return LCE_EIO;
    }
    if (slurm_script(w, list, n, b, m, k, err, errlen) != LCE_OK) return LCE_EIO;
    jobid[0] = '\0';
    if (!o->submit) return LCE_OK;
    snprintf(script, sizeof script, "%s/sweep.sbatch", w->dir);
    snprintf(out, sizeof out, "%s/slurm/submit.out", w->dir);
    const char *argv[] = {sbatch, "--parsable", o->wait ? "--wait" : script, o->wait ? script : NULL, NULL};
    pid_t pid = start(argv, out);
    if (pid < 0) {
        snprintf(err, errlen, "cannot start %s: %s", sbatch, strerror(errno));
        return LCE_EIO;
    }
    int stopped = 0, code = 0;
    if (o->wait) code = watch(w, pid, n, NULL, stop, progress, ctx, &stopped);
    else while (waitpid(pid, &code, 0) < 0 && errno == EINTR) {}
    if (!o->wait) code = WIFEXITED(code) ? WEXITSTATUS(code) : 128 + WTERMSIG(code);
    FILE *f = fopen(out, "r");
    if (f) {
        if (fgets(jobid, (int)jidlen, f)) jobid[strcspn(jobid, ";\n")] = '\0';
        fclose(f);
    }
    if (jobid[0]) {
        char ids[PATH_MAX + 512];
        snprintf(ids, sizeof ids, "%s/slurm/jobids", w->dir);
        FILE *j = fopen(ids, "a");
        if (j) { fprintf(j, "%s\t%s\n", jobid, list); fclose(j); }
    }
    if (stopped) return LCE_EINTR;
    if (!jobid[0] || (!o->wait && code != 0)) {
        snprintf(err, errlen, "%s %s failed (exit %d; its output: %s)", sbatch, script, code, out);
        return LCE_EIO;
    }
    return LCE_OK;
}

int lce_sweep_run_task(const lce_sweep *w, const char *list, long batch, long index,
                       volatile sig_atomic_t *stop, char *err, size_t errlen)
{
    FILE *f = fopen(list, "r");
    if (!f) {
        snprintf(err, errlen, "%s: cannot open: %s", list, strerror(errno));
        return LCE_EARG;
    }
    long first = index * batch, k = 0, i;
    int worst = 0;
    while (worst < 2 && fscanf(f, "%ld", &i) == 1) {
        if (k++ < first) continue;
        if (k > first + batch) break;
        if (i < 0 || i >= w->n) {
            snprintf(err, errlen, "%s: point %ld is not in the sweep (0..%ld)", list, i, w->n - 1);
            fclose(f);
            return LCE_EARG;
        }
        if (stop && *stop) { worst = 2; break; }
        if (lce_sweep_point_complete(w, i)) continue;
        int rc = lce_sweep_run_point(w, i, stop);
        if (rc < 0) { fclose(f); snprintf(err, errlen, "point %ld: %s", i, lce_strerror(rc)); return rc; }
        if (rc > worst) worst = rc;
    }
    fclose(f);
    return worst;
}

double lce_sweep_cost_estimate(const lce_params *p)
{
    /* seconds per step and unit, fitted on this machine (docs/sweep.md): the stages cost
     * ~ sections x layers, the rod ~ elements (more with Newton in dynamics) */
    double steps = p->t_end / p->dt;
    double sections = (double)p->n_s * p->quad_s + 1;
    double per_step = 4e-8 * sections * p->n_z * (p->effects == LCE_FX_CHEMICAL ? 1.0 : 2.0) +
                      (p->inertia ? 1.6e-6 : 4e-7) * (p->n_s + 1);
    return 2e-3 + steps * per_step; /* + start-up and output */
}
