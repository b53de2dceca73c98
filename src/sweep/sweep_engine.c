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
    lce_sweep_tally t;
    if (lce_sweep_tally_init(&t, w, idx, n) != LCE_OK) return LCE_ENOMEM;
    int rc = LCE_OK;
    for (long k = 0; k < n && rc == LCE_OK; k++) {
        if (stop && *stop) { rc = LCE_EINTR; break; }
        int r = lce_sweep_run_point(w, idx[k], stop);
        lce_sweep_tally_read(&t, w, progress, ctx, now() - t0);
        if (r < 0) rc = r;
        else if (r == 2) rc = LCE_EINTR;
    }
    lce_sweep_tally_free(&t);
    return rc;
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
static int watch(const lce_sweep *w, pid_t pid, lce_sweep_tally *t, const char *queue, volatile sig_atomic_t *stop,
                 lce_sweep_progress_fn progress, void *ctx, int *stopped)
{
    long first;
    double t0 = now();
    int status = 0, sent = 0;
    for (;;) {
        pid_t r = waitpid(pid, &status, WNOHANG);
        if (stop && *stop && !sent) {
            if (queue) lce_sweep_claim(queue, 0, 1, &first);
            kill(pid, SIGTERM);
            sent = 1;
        }
        lce_sweep_tally_read(t, w, progress, ctx, now() - t0);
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
    lce_sweep_tally t;
    if (lce_sweep_tally_init(&t, w, idx, n) != LCE_OK) {
        snprintf(err, errlen, "%s: out of memory", w->dir);
        return LCE_ENOMEM;
    }
    pid_t pid = start(argv, NULL);
    if (pid < 0) {
        snprintf(err, errlen, "cannot start %s: %s", parallel, strerror(errno));
        lce_sweep_tally_free(&t);
        return LCE_EIO;
    }
    int stopped = 0;
    int code = watch(w, pid, &t, queue, stop, progress, ctx, &stopped);
    lce_sweep_tally_free(&t);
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

static int slurm_script(const lce_sweep *w, const char *list, long n, long tasks, int throttle,
                        const lce_sweep_slurm_opts *o, char *err, size_t errlen)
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
               "# lcebeam sweep: %ld points in %ld array tasks (list %s; task K runs\n"
               "# entries K n/%ld .. (K+1) n/%ld - 1).  Partition, account and time limit:\n"
               "# `lcebeam sweep --slurm-opt` (the #SBATCH lines after the first six), or\n"
               "# SBATCH_PARTITION, SBATCH_ACCOUNT, SBATCH_TIMELIMIT.  A task ended by SIGTERM\n"
               "# (time limit, scancel) records its running point as interrupted; the next\n"
               "# `lcebeam sweep` over the folder continues it from its checkpoint.\n"
               "#SBATCH --job-name=lcebeam-sweep\n"
               "#SBATCH --array=0-%ld%%%d\n"
               "#SBATCH --ntasks=1\n"
               "#SBATCH --cpus-per-task=1\n"
               "#SBATCH --chdir=%s\n"
               "#SBATCH --output=%s/slurm/task-%%A_%%a.log\n",
            n, tasks, list, tasks, tasks, tasks - 1, throttle, w->dir, w->dir);
    for (int k = 0; k < o->n_extra; k++) fprintf(f, "#SBATCH %s\n", o->extra[k]);
    fprintf(f, "export OPENBLAS_NUM_THREADS=1\n"
               "exec %s sweep-task %s --list %s --tasks %ld --index \"$SLURM_ARRAY_TASK_ID\"\n",
            qbin, qdir, qlist, tasks);
    if (ferror(f) | (fclose(f) != 0)) {
        snprintf(err, errlen, "%s: cannot write: %s", path, strerror(errno));
        return LCE_EIO;
    }
    return LCE_OK;
}

/* Slurm's MaxArraySize defaults to 1001: at most 1000 array tasks. */
#define SLURM_MAX_TASKS 1000

/* First entry of task k of m over n (task k runs [first(k), first(k + 1))). */
static long task_first(long n, long m, long k) { return (long)((long double)k * (long double)n / (long double)m); }

int lce_sweep_slurm_layout(const lce_sweep *w, long *idx, long n, const lce_sweep_slurm_opts *o, long *tasks)
{
    long b = o->batch;
    int fixed = b > 0;
    if (!fixed) {
        double per = o->est_point_s > 0 ? o->est_point_s : 1.0, want = o->task_s > 0 ? o->task_s : 60.0;
        b = (long)ceil(want / per);
    }
    if (b < 1) b = 1;
    if (b > n) b = n;
    long m = (n + b - 1) / b;
    /* with K slots (--jobs) and the batch chosen here, a multiple of K tasks, so that no
     * slot idles in the last wave (100 points of a 69-point batch on 2 slots: 2 tasks of
     * 50, not 69 and 31) */
    if (!fixed && o->throttle > 0) m = (m + o->throttle - 1) / o->throttle * o->throttle;
    if (m > n) m = n;
    if (m > SLURM_MAX_TASKS) m = SLURM_MAX_TASKS;
    *tasks = m;
    if (m <= 1) return LCE_OK;
    /* longest first, dealt to the tasks in snake order (0..m-1, m-1..0, ...): equal
     * counts (within one) and costs within the largest point's */
    if (lce_sweep_longest_first(w, idx, n) != LCE_OK) { /* no estimate: in order, counts still equal */ }
    long *fill = lce_calloc((size_t)m, sizeof *fill), *out = lce_calloc((size_t)n, sizeof *out);
    if (!fill || !out) { lce_free(fill); lce_free(out); return LCE_ENOMEM; }
    long k = 0, dir = 1;
    for (long j = 0; j < n; j++) {
        while (fill[k] >= task_first(n, m, k + 1) - task_first(n, m, k)) {
            if (dir > 0) { if (k == m - 1) dir = -1; else k++; }
            else { if (k == 0) dir = 1; else k--; }
        }
        out[task_first(n, m, k) + fill[k]++] = idx[j];
        if (dir > 0) { if (k == m - 1) dir = -1; else k++; }
        else { if (k == 0) dir = 1; else k--; }
    }
    memcpy(idx, out, (size_t)n * sizeof *idx);
    lce_free(fill);
    lce_free(out);
    return LCE_OK;
}

/* Run words (argv, NULL-terminated) in a process group of its own (a Ctrl-C on the
 * terminal is the sweep's, not sbatch's or squeue's), stdin /dev/null, stdout and
 * stderr into buf (NUL-terminated, cut at len).  The exit status, -1 if it did not start. */
static int capture(const char *const *words, char *buf, size_t len)
{
    char store[PATH_MAX * 2 + 2048], *argv[32];
    size_t o = 0;
    int a = 0;
    for (; words[a] && a < 31; a++) {
        size_t n = strlen(words[a]) + 1;
        if (o + n > sizeof store) return -1;
        memcpy(store + o, words[a], n);
        argv[a] = store + o;
        o += n;
    }
    argv[a] = NULL;
    buf[0] = '\0';
    int p[2];
    if (pipe(p) != 0) return -1;
    pid_t pid = fork();
    if (pid < 0) { close(p[0]); close(p[1]); return -1; }
    if (pid == 0) {
        setpgid(0, 0);
        int in = open("/dev/null", O_RDONLY);
        if (in >= 0) dup2(in, 0);
        dup2(p[1], 1);
        dup2(p[1], 2);
        close(p[0]);
        close(p[1]);
        execv(argv[0], argv);
        _exit(127);
    }
    close(p[1]);
    size_t got = 0;
    char sink[512];
    for (;;) {
        ssize_t r = got + 1 < len ? read(p[0], buf + got, len - 1 - got) : read(p[0], sink, sizeof sink);
        if (r < 0 && errno == EINTR) continue;
        if (r <= 0) break;
        if (got + 1 < len) got += (size_t)r;
    }
    buf[got] = '\0';
    close(p[0]);
    int st = 0;
    while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {}
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

/* Tasks of job `job` in the queue, as "2 running, 3 pending (Resources)" into state: 1
 * in the queue, 0 gone, -1 squeue failed (its first line in state). */
static int job_state(const char *squeue, const char *job, char *state, size_t len)
{
    char out[16384];
    const char *argv[] = {squeue, "-h", "-r", "-j", job, "-o", "%T|%r", NULL};
    int rc = capture(argv, out, sizeof out);
    if (rc != 0) {
        if (strstr(out, "Invalid job id")) return 0; /* long gone: purged from the controller */
        snprintf(state, len, "%s exited %d: %.*s", squeue, rc, (int)strcspn(out, "\n"), out);
        return -1;
    }
    long run = 0, pend = 0, other = 0;
    char reason[128] = "";
    for (char *l = out; *l; l += strcspn(l, "\n"), l += *l == '\n') {
        size_t n = strcspn(l, "\n");
        if (!n) continue;
        if (!strncmp(l, "PENDING|", 8)) {
            pend++;
            if (!reason[0]) snprintf(reason, sizeof reason, "%.*s", (int)(n - 8 < 100 ? n - 8 : 100), l + 8);
        } else if (!strncmp(l, "RUNNING|", 8) || !strncmp(l, "COMPLETING|", 11) || !strncmp(l, "CONFIGURING|", 12)) run++;
        else other++;
    }
    if (run + pend + other == 0) return 0;
    size_t o = 0;
    state[0] = '\0';
    if (run) o += (size_t)snprintf(state + o, len - o, "%ld running", run);
    if (pend && o < len) o += (size_t)snprintf(state + o, len - o, "%s%ld pending (%s)", o ? ", " : "", pend, reason);
    if (other && o < len) snprintf(state + o, len - o, "%s%ld in another state", o ? ", " : "", other);
    return 1;
}

/* DIR/slurm/jobids without the line of job `job`. */
static void forget_job(const lce_sweep *w, const char *job)
{
    char path[PATH_MAX + 512], tmp[PATH_MAX + 544], line[PATH_MAX + 128];
    snprintf(path, sizeof path, "%s/slurm/jobids", w->dir);
    snprintf(tmp, sizeof tmp, "%s.tmp%ld", path, (long)getpid());
    FILE *f = fopen(path, "r");
    if (!f) return;
    FILE *g = fopen(tmp, "w");
    if (!g) { fclose(f); return; }
    size_t jl = strlen(job);
    while (fgets(line, sizeof line, f))
        if (strncmp(line, job, jl) || line[jl] != '\t') fputs(line, g);
    fclose(f);
    if (ferror(g) | (fclose(g) != 0) || rename(tmp, path) != 0) unlink(tmp);
}

int lce_sweep_live_job(const lce_sweep *w, const char *squeue, char *job, size_t jlen, char *list, size_t llen,
                       char *state, size_t slen, char *err, size_t errlen)
{
    char path[PATH_MAX + 512], line[PATH_MAX + 128], j[64];
    snprintf(path, sizeof path, "%s/slurm/jobids", w->dir);
    FILE *f = fopen(path, "r");
    if (!f) return 0;
    int live = 0, bad = 0;
    char gone[64][64];
    int ngone = 0;
    while (!live && !bad && fgets(line, sizeof line, f)) {
        size_t n = strcspn(line, "\t\n");
        if (n == 0 || n >= sizeof j || line[n] != '\t') continue;
        memcpy(j, line, n);
        j[n] = '\0';
        if (!squeue) {
            snprintf(err, errlen, "%s: Slurm job %s was submitted from this folder and squeue is not in PATH to tell "
                     "whether it still runs (Debian package slurm-client); if it has ended, remove %s",
                     w->dir, j, path);
            bad = 1;
            break;
        }
        int q = job_state(squeue, j, state, slen);
        if (q < 0) {
            snprintf(err, errlen, "%s: cannot tell whether Slurm job %s of this folder still runs (%s); if it has "
                     "ended, remove %s", w->dir, j, state, path);
            bad = 1;
        } else if (q > 0) {
            live = 1;
            snprintf(job, jlen, "%s", j);
            snprintf(list, llen, "%.*s", (int)strcspn(line + n + 1, "\n"), line + n + 1);
        } else if (ngone < 64) {
            snprintf(gone[ngone++], sizeof gone[0], "%s", j);
        }
    }
    fclose(f);
    for (int k = 0; k < ngone; k++) forget_job(w, gone[k]);
    return bad ? LCE_EIO : live;
}

int lce_sweep_follow(const lce_sweep *w, const lce_sweep_slurm_opts *o, const char *job, lce_sweep_tally *t,
                     int cancel, volatile sig_atomic_t *stop, lce_sweep_progress_fn fn, void *ctx)
{
    char st[512], prev[512] = "", note[5200];
    double t0 = now(), last_q = -1e9, t_cancel = -1.0;
    for (;;) {
        lce_sweep_tally_read(t, w, fn, ctx, now() - t0);
        if (stop && *stop && t_cancel < 0) {
            if (!cancel || !o->scancel) {
                int q = job_state(o->squeue, job, st, sizeof st);
                snprintf(note, sizeof note, q > 0 ? "left job %s running (%s); `scancel %s` cancels it"
                                                  : "job %s has left the queue", job, st, job);
                if (fn) fn(ctx, t, note, now() - t0);
                return LCE_EINTR;
            }
            const char *argv[] = {o->scancel, job, NULL};
            char out[1024];
            int rc = capture(argv, out, sizeof out);
            snprintf(note, sizeof note, rc == 0 ? "cancelling job %s (scancel): its running points end as interrupted"
                                                : "scancel %s failed: %.300s", job, out);
            if (fn) fn(ctx, t, note, now() - t0);
            t_cancel = now();
        }
        if (now() - last_q >= (t_cancel >= 0 ? 0.5 : 2.0)) {
            int q = job_state(o->squeue, job, st, sizeof st);
            last_q = now();
            if (q == 0) break;
            if (strcmp(prev, st) && fn) {
                snprintf(note, sizeof note, q < 0 ? "%s (trying again)" : "job %s: %s", q < 0 ? st : job, st);
                fn(ctx, t, note, now() - t0);
            }
            snprintf(prev, sizeof prev, "%s", st);
        }
        if (t_cancel >= 0 && now() - t_cancel > 60.0) {
            snprintf(note, sizeof note, "job %s is still in the queue 60 s after scancel (%s): see `squeue -j %s`",
                     job, prev, job);
            if (fn) fn(ctx, t, note, now() - t0);
            return LCE_EINTR;
        }
        nap(0.2);
    }
    lce_sweep_tally_read(t, w, fn, ctx, now() - t0);
    forget_job(w, job);
    if (t_cancel < 0 && t->done < t->total && fn) { /* a task that failed before its points could */
        snprintf(note, sizeof note, "job %s has left the queue with %ld of its %ld points not run; its tasks' "
                 "logs: %s/slurm/task-%s_*.log", job, t->total - t->done, t->total, w->dir, job);
        fn(ctx, t, note, now() - t0);
    }
    if (t_cancel >= 0) {
        snprintf(note, sizeof note, "job %s cancelled: nothing of this sweep is left in the queue", job);
        if (fn) fn(ctx, t, note, now() - t0);
        return LCE_EINTR;
    }
    return LCE_OK;
}

int lce_sweep_run_slurm(const lce_sweep *w, const char *sbatch, const long *idx, long n,
                        const lce_sweep_slurm_opts *o, volatile sig_atomic_t *stop,
                        lce_sweep_progress_fn progress, void *ctx, long *tasks, long *lo, long *hi,
                        char *jobid, size_t jidlen, char *err, size_t errlen)
{
    char dir[PATH_MAX + 512], list[PATH_MAX + 512], script[PATH_MAX + 512], out[4096], note[600];
    jobid[0] = '\0';
    snprintf(dir, sizeof dir, "%s/slurm", w->dir);
    if (lce_mkdir_p(dir) != LCE_OK) {
        snprintf(err, errlen, "%s: cannot make it: %s", dir, strerror(errno));
        return LCE_EIO;
    }
    long *order = lce_calloc((size_t)(n > 0 ? n : 1), sizeof *order), m = 0;
    if (!order) { snprintf(err, errlen, "%s: out of memory", w->dir); return LCE_ENOMEM; }
    memcpy(order, idx, (size_t)n * sizeof *idx);
    if (lce_sweep_slurm_layout(w, order, n, o, &m) != LCE_OK) {
        lce_free(order);
        snprintf(err, errlen, "%s: out of memory", w->dir);
        return LCE_ENOMEM;
    }
    int k = o->throttle > 0 && o->throttle < m ? o->throttle : (int)m;
    *tasks = m;
    *lo = n / m;
    *hi = (n + m - 1) / m;
    for (int v = 1;; v++) { /* a new list each launch: a queued job keeps its own */
        snprintf(list, sizeof list, "%s/slurm/list-%d.txt", w->dir, v);
        if (access(list, F_OK) != 0) break;
    }
    int wrote = write_list(list, order, n);
    lce_free(order);
    if (wrote != LCE_OK) {
        snprintf(err, errlen, "%s: cannot write: %s", list, strerror(errno));
        return LCE_EIO;
    }
    if (slurm_script(w, list, n, m, k, o, err, errlen) != LCE_OK) return LCE_EIO;
    if (!o->submit) return LCE_OK;
    snprintf(script, sizeof script, "%s/sweep.sbatch", w->dir);
    const char *argv[] = {sbatch, "--parsable", script, NULL};
    int code = capture(argv, out, sizeof out);
    size_t d = strspn(out, "0123456789");
    if (code != 0 || d == 0 || d >= jidlen) {
        snprintf(err, errlen, "%s %s failed (exit %d): %.*s", sbatch, script, code, (int)strcspn(out, "\n"), out);
        return LCE_EIO;
    }
    snprintf(jobid, jidlen, "%.*s", (int)d, out);
    /* recorded at once: the next sweep over the folder sees the job (lce_sweep_live_job) */
    char ids[PATH_MAX + 512];
    snprintf(ids, sizeof ids, "%s/slurm/jobids", w->dir);
    int fd = open(ids, O_WRONLY | O_CREAT | O_APPEND, 0666);
    if (fd >= 0) {
        char line[PATH_MAX + 600];
        int len = snprintf(line, sizeof line, "%s\t%s\n", jobid, list);
        int ok = len > 0 && write(fd, line, (size_t)len) == len;
        ok &= close(fd) == 0;
        if (!ok) fd = -1;
    }
    if (lo[0] == hi[0]) snprintf(note, sizeof note, "submitted job %s (%ld tasks of %ld points)", jobid, m, *hi);
    else snprintf(note, sizeof note, "submitted job %s (%ld tasks of %ld-%ld points)", jobid, m, *lo, *hi);
    lce_sweep_tally t;
    if (lce_sweep_tally_init(&t, w, idx, n) != LCE_OK) t.state = NULL;
    if (progress) progress(ctx, &t, note, 0.0);
    if (fd < 0) {
        snprintf(err, errlen, "%s: cannot record job %s: %s; a second sweep would not see it", ids, jobid, strerror(errno));
        lce_sweep_tally_free(&t);
        return LCE_EIO;
    }
    if (!o->wait) { lce_sweep_tally_free(&t); return LCE_OK; }
    if (!t.state) { snprintf(err, errlen, "%s: out of memory", w->dir); return LCE_ENOMEM; }
    int rc = lce_sweep_follow(w, o, jobid, &t, 1, stop, progress, ctx);
    lce_sweep_tally_free(&t);
    return rc;
}

/* Entries [from, to) of the list file. */
int lce_sweep_run_task(const lce_sweep *w, const char *list, long batch, long tasks, long index,
                       volatile sig_atomic_t *stop, char *err, size_t errlen)
{
    long n = 0, *a = read_list(list, &n, err, errlen);
    if (!a) return LCE_EARG;
    long from = tasks > 0 ? task_first(n, tasks, index) : index * batch;
    long to = tasks > 0 ? task_first(n, tasks, index + 1) : from + batch;
    if (tasks > 0 && index >= tasks) from = to = n;
    int worst = 0;
    for (long k = from; k < to && k < n && worst < 2; k++) {
        long i = a[k];
        if (i < 0 || i >= w->n) {
            snprintf(err, errlen, "%s: point %ld is not in the sweep (0..%ld)", list, i, w->n - 1);
            lce_free(a);
            return LCE_EARG;
        }
        if (stop && *stop) { worst = 2; break; }
        if (lce_sweep_point_complete(w, i)) continue;
        int rc = lce_sweep_run_point(w, i, stop);
        if (rc < 0) { lce_free(a); snprintf(err, errlen, "point %ld: %s", i, lce_strerror(rc)); return rc; }
        if (rc > worst) worst = rc;
    }
    lce_free(a);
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
