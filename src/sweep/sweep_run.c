/* sweep_run.c -- the sweep folder: making it (or checking it is the same sweep), the
 * command of each point, running one point as a child process, its record, and the
 * collected table sweep.tsv.  Layout and rules in sweep.h. */
#define _XOPEN_SOURCE 700 /* realpath */
#include "sweep.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "lce_alloc.h"
#include "output.h"

#define MAX_SCENE_BYTES (16L << 20)

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

#define STOP_GRACE_S 2.0   /* under Slurm: a point's time to end on Slurm's own signal */

static void nap(double sec)
{
    struct timespec ts = {(time_t)sec, (long)((sec - floor(sec)) * 1e9)};
    nanosleep(&ts, NULL);
}

/* Whole file into a new NUL-terminated buffer (*n bytes), NULL if unreadable. */
static char *slurp(const char *path, size_t *n, long max)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    struct stat st;
    if (fstat(fileno(f), &st) != 0 || !S_ISREG(st.st_mode) || st.st_size > max) {
        fclose(f);
        return NULL;
    }
    char *buf = lce_calloc((size_t)st.st_size + 1, 1);
    size_t got = buf ? fread(buf, 1, (size_t)st.st_size, f) : 0;
    int bad = !buf || ferror(f);
    fclose(f);
    if (bad) { lce_free(buf); return NULL; }
    buf[got] = '\0';
    if (n) *n = got;
    return buf;
}

/* Write text to path through a temporary name and rename (never a torn file); synced
 * first when durable (the folder's spec and scene).  A point's command and point.tsv
 * are not synced: they describe, the point's own summary.tsv (committed durably by the
 * run) decides whether it is complete, and two fsyncs a point cost tens of ms here. */
static int write_atomic(const char *path, const char *text, size_t len, int durable)
{
    char tmp[PATH_MAX + 528];
    if (snprintf(tmp, sizeof tmp, "%s.tmp%ld", path, (long)getpid()) >= (int)sizeof tmp) return LCE_EIO;
    FILE *f = fopen(tmp, "wb");
    if (!f) return LCE_EIO;
    int bad = fwrite(text, 1, len, f) != len;
    bad |= fflush(f) != 0;
    if (durable) bad |= fsync(fileno(f)) != 0;
    bad |= fclose(f) != 0;
    if (bad || rename(tmp, path) != 0) { unlink(tmp); return LCE_EIO; }
    return LCE_OK;
}

/* The value of `key` in "key\tvalue\n" text into buf ("" and 0 when absent). */
static int kv_get(const char *text, const char *key, char *buf, size_t len)
{
    size_t kl = strlen(key);
    buf[0] = '\0';
    for (const char *p = text; p && *p; p = strchr(p, '\n'), p = p ? p + 1 : NULL)
        if (!strncmp(p, key, kl) && p[kl] == '\t') {
            const char *v = p + kl + 1, *e = strchr(v, '\n');
            size_t n = e ? (size_t)(e - v) : strlen(v);
            if (n >= len) n = len - 1;
            memcpy(buf, v, n);
            buf[n] = '\0';
            return 1;
        }
    return 0;
}

void lce_sweep_free(lce_sweep *w)
{
    if (!w) return;
    lce_sweep_spec_free(w->spec);
    lce_free(w);
}

int lce_sweep_open(const char *dir, const char *bin, lce_sweep **out, char *err, size_t errlen)
{
    *out = NULL;
    char abs[PATH_MAX], path[PATH_MAX + 544];
    if (!realpath(dir, abs)) {
        snprintf(err, errlen, "%s: cannot open the sweep folder: %s", dir, strerror(errno));
        return LCE_EPARSE;
    }
    snprintf(path, sizeof path, "%s/sweep.spec", abs);
    lce_sweep *w = lce_calloc(1, sizeof *w);
    if (!w) { snprintf(err, errlen, "%s: out of memory", dir); return LCE_ENOMEM; }
    int rc = lce_sweep_spec_read(path, &w->spec, err, errlen);
    if (rc == LCE_OK) rc = lce_sweep_scene_path(w->spec, w->scene, sizeof w->scene, err, errlen);
    if (rc != LCE_OK) { lce_sweep_free(w); return rc; }
    snprintf(w->dir, sizeof w->dir, "%s", abs);
    snprintf(w->bin, sizeof w->bin, "%s", bin);
    w->n = (long)w->spec->n_points;
    w->width = 4;
    for (long m = 10000; m < w->n; m *= 10) w->width++;
    *out = w;
    return LCE_OK;
}

/* The first line where two texts differ (1-based), quoted into a and b. */
static int first_diff(const char *x, const char *y, char *a, char *b, size_t len)
{
    int line = 1;
    const char *lx = x, *ly = y;
    while (*x && *x == *y) {
        if (*x == '\n') { line++; lx = x + 1; ly = y + 1; }
        x++, y++;
    }
    snprintf(a, len, "%.*s", (int)strcspn(lx, "\n"), lx);
    snprintf(b, len, "%.*s", (int)strcspn(ly, "\n"), ly);
    return line;
}

static int dir_is_empty(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d) return 0;
    struct dirent *e;
    int empty = 1;
    while (empty && (e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) empty = 0;
    closedir(d);
    return empty;
}

/* Compare DIR's stored spec and scene with the new ones. */
static int same_sweep(const char *abs, const char *canon, const char *scene_copy, const char *scene_text,
                      size_t scene_len, const char *scene_src, char *err, size_t errlen)
{
    char path[PATH_MAX + 544], a[200], b[200];
    snprintf(path, sizeof path, "%s/sweep.spec", abs);
    char *old = slurp(path, NULL, MAX_SCENE_BYTES);
    if (!old) { snprintf(err, errlen, "%s: cannot read: %s", path, strerror(errno)); return LCE_EPARSE; }
    if (strcmp(old, canon)) {
        int line = first_diff(old, canon, a, b, sizeof a);
        snprintf(err, errlen, "%s holds a different sweep (sweep.spec line %d: '%s', now '%s'); "
                 "use another --out", abs, line, a, b);
        lce_free(old);
        return LCE_EPARSE;
    }
    lce_free(old);
    size_t n = 0;
    old = slurp(scene_copy, &n, MAX_SCENE_BYTES);
    int same = old && n == scene_len && !memcmp(old, scene_text, n);
    lce_free(old);
    if (!same) {
        snprintf(err, errlen, "%s changed since the sweep in %s was made (its copy there differs); "
                 "use another --out", scene_src, abs);
        return LCE_EPARSE;
    }
    return LCE_OK;
}

int lce_sweep_open_new(const char *dir, const lce_sweep_spec *spec, const char *scene_path,
                       const char *bin, lce_sweep **out, char *err, size_t errlen)
{
    *out = NULL;
    char abs[PATH_MAX], name[300], copy[PATH_MAX + 832], path[PATH_MAX + 544];
    if (lce_mkdir_p(dir) != LCE_OK || !realpath(dir, abs)) {
        snprintf(err, errlen, "%s: cannot make the sweep folder: %s", dir, strerror(errno));
        return LCE_EIO;
    }
    const char *base = strrchr(scene_path, '/');
    base = base ? base + 1 : scene_path;
    size_t bl = strlen(base);
    if (bl > 6 && !strcmp(base + bl - 6, ".scene")) bl -= 6;
    snprintf(name, sizeof name, "%.*s.scene", (int)(bl < 200 ? bl : 200), base);
    snprintf(copy, sizeof copy, "%s/%s", abs, name);
    size_t sl = 0;
    char *scene = slurp(scene_path, &sl, MAX_SCENE_BYTES);
    int clen = lce_sweep_spec_write(spec, name, NULL, 0);
    char *canon = clen > 0 ? lce_calloc((size_t)clen + 1, 1) : NULL;
    int rc = LCE_OK;
    if (!scene) {
        snprintf(err, errlen, "%s: cannot read: %s", scene_path, strerror(errno ? errno : EIO));
        rc = LCE_EPARSE;
    } else if (!canon || lce_sweep_spec_write(spec, name, canon, (size_t)clen + 1) != clen) {
        snprintf(err, errlen, "%s: out of memory", spec->file);
        rc = LCE_ENOMEM;
    }
    snprintf(path, sizeof path, "%s/sweep.spec", abs);
    if (rc == LCE_OK && access(path, F_OK) == 0) {
        rc = same_sweep(abs, canon, copy, scene, sl, scene_path, err, errlen);
    } else if (rc == LCE_OK) {
        if (!dir_is_empty(abs)) {
            snprintf(err, errlen, "%s: not empty and not a sweep folder (no sweep.spec); use another --out", abs);
            rc = LCE_EPARSE;
        } else if (write_atomic(copy, scene, sl, 1) != LCE_OK || write_atomic(path, canon, (size_t)clen, 1) != LCE_OK) {
            snprintf(err, errlen, "%s: cannot write the sweep folder: %s", abs, strerror(errno));
            rc = LCE_EIO;
        }
    }
    lce_free(scene);
    lce_free(canon);
    if (rc != LCE_OK) return rc;
    snprintf(path, sizeof path, "%s/points", abs);
    if (lce_mkdir_p(path) != LCE_OK) {
        snprintf(err, errlen, "%s: cannot make it: %s", path, strerror(errno));
        return LCE_EIO;
    }
    return lce_sweep_open(abs, bin, out, err, errlen);
}

void lce_sweep_id(const lce_sweep *w, long i, char *buf, size_t len)
{
    snprintf(buf, len, "%0*ld", w->width, i);
}

static void point_file(const lce_sweep *w, long i, const char *file, char *buf, size_t len)
{
    char id[32];
    lce_sweep_id(w, i, id, sizeof id);
    snprintf(buf, len, "%s/points/%s%s%s", w->dir, id, file ? "/" : "", file ? file : "");
}

int lce_sweep_point_complete(const lce_sweep *w, long i)
{
    char path[PATH_MAX + 512], st[64];
    point_file(w, i, "summary.tsv", path, sizeof path);
    char *text = slurp(path, NULL, 1L << 22);
    int ok = text && kv_get(text, "status", st, sizeof st) && !strcmp(st, "complete");
    lce_free(text);
    return ok;
}

int lce_sweep_point_argv(const lce_sweep *w, long i, char *store, size_t len, char **argv, int max)
{
    size_t o = 0;
    int argc = 0;
    char v[256];
#define ARG(...) do { int n_ = snprintf(store + o, o < len ? len - o : 0, __VA_ARGS__); \
        if (n_ < 0 || o + (size_t)n_ + 1 > len || argc + 2 > max) return -1;                 \
        argv[argc++] = store + o; o += (size_t)n_ + 1; } while (0)
    ARG("%s", w->bin);
    ARG("run");
    ARG("%s", w->scene);
    for (int k = 0; k < w->spec->n_lines; k++) {
        const lce_sweep_line *l = &w->spec->line[k];
        lce_sweep_line_value(l, lce_sweep_coord(w->spec, i, k), v, sizeof v);
        ARG("--set");
        ARG("%s=%s", l->key, v);
    }
    ARG("--out");
    char dir[PATH_MAX + 512];
    point_file(w, i, NULL, dir, sizeof dir);
    ARG("%s", dir);
#undef ARG
    argv[argc] = NULL;
    return argc;
}

/* argv as one shell line, each word single-quoted where it needs it. */
static void shell_line(char *const *argv, char *buf, size_t len)
{
    size_t o = (size_t)snprintf(buf, len, "OPENBLAS_NUM_THREADS=1");
    for (int a = 0; argv[a] && o < len; a++) {
        int plain = strspn(argv[a], "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-+=.,/:") ==
                    strlen(argv[a]) && argv[a][0];
        if (plain) { o += (size_t)snprintf(buf + o, len - o, " %s", argv[a]); continue; }
        o += (size_t)snprintf(buf + o, len - o, " '");
        for (const char *c = argv[a]; *c && o + 5 < len; c++)
            o += (size_t)(*c == '\'' ? snprintf(buf + o, len - o, "'\\''") : snprintf(buf + o, len - o, "%c", *c));
        if (o < len) o += (size_t)snprintf(buf + o, len - o, "'");
    }
    if (o < len) snprintf(buf + o, len - o, "\n");
}

/* The last non-empty line of run.log, tabs as spaces, the sweep folder's path dropped
 * (so that the message is the same whatever folder or engine ran it). */
static void last_line(const lce_sweep *w, const char *log, char *msg, size_t len)
{
    snprintf(msg, len, "-");
    char *text = slurp(log, NULL, 1L << 24);
    if (!text) return;
    size_t n = strlen(text);
    while (n && (text[n - 1] == '\n' || text[n - 1] == '\r' || text[n - 1] == ' ')) text[--n] = '\0';
    char *line = text + n;
    while (line > text && line[-1] != '\n' && line[-1] != '\r') line--;
    size_t dl = strlen(w->dir), o = 0;
    for (const char *c = line; *c && o + 1 < len;) {
        if (!strncmp(c, w->dir, dl) && c[dl] == '/') { c += dl + 1; continue; }
        msg[o++] = (*c == '\t' || (unsigned char)*c < 32) ? ' ' : *c;
        c++;
    }
    if (o) msg[o] = '\0';
    lce_free(text);
}

/* point.tsv of point i and a line of progress.log. */
static int record(const lce_sweep *w, long i, const char *status, int code, double start, double wall,
                  double cpu, const char *msg, int continued)
{
    char path[PATH_MAX + 512], text[2048], host[256] = "?", id[32];
    gethostname(host, sizeof host);
    host[sizeof host - 1] = '\0';
    lce_sweep_id(w, i, id, sizeof id);
    int n = snprintf(text, sizeof text,
                     "id\t%s\nindex\t%ld\nstatus\t%s\nexit\t%d\nstart_unix_s\t%.6f\nwall_s\t%.6f\ncpu_s\t%.6f\n"
                     "host\t%s\ncontinued\t%d\nmessage\t%s\n",
                     id, i, status, code, start, wall, cpu, host, continued, msg);
    point_file(w, i, "point.tsv", path, sizeof path);
    if (n < 0 || write_atomic(path, text, (size_t)(n < (int)sizeof text ? n : (int)sizeof text - 1), 0) != LCE_OK)
        return LCE_EIO;
    snprintf(path, sizeof path, "%s/progress.log", w->dir);
    n = snprintf(text, sizeof text, "%s\t%s\t%.6f\n", id, status, wall);
    int fd = open(path, O_WRONLY | O_CREAT | O_APPEND, 0666);
    if (fd >= 0) { /* one write: lines of concurrent tasks do not mix */
        if (write(fd, text, (size_t)n) != n) { /* progress only: nothing to undo */ }
        close(fd);
    }
    return LCE_OK;
}

/* User + system seconds of the waited-for children so far (a point's: the difference
 * around its wait; the point runs no children of its own). */
static double children_cpu(void)
{
    struct rusage ru;
    if (getrusage(RUSAGE_CHILDREN, &ru) != 0) return NAN;
    return (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec + (double)ru.ru_stime.tv_sec +
           1e-6 * (double)ru.ru_stime.tv_usec;
}

/* Start argv in a process group of its own with stdin from /dev/null and stdout+stderr
 * into fd; the pid or -1. */
static pid_t spawn(char *const *argv, int fd)
{
    pid_t pid = fork();
    if (pid > 0) setpgid(pid, pid);   /* both sides: no race with a signal to the group */
    if (pid != 0) return pid;
    setpgid(0, 0);
    int in = open("/dev/null", O_RDONLY);
    if (in >= 0) dup2(in, 0);
    dup2(fd, 1);
    dup2(fd, 2);
    /* blocked across exec: a SIGTERM for a point that is still starting waits until
     * lcebeam has installed its handlers (main.c unblocks them), and then ends the run
     * with its partial files instead of killing it before it wrote any */
    sigset_t ss;
    sigemptyset(&ss);
    sigaddset(&ss, SIGTERM);
    sigaddset(&ss, SIGINT);
    sigaddset(&ss, SIGHUP);
    sigprocmask(SIG_BLOCK, &ss, NULL);
    execv(argv[0], argv);
    _exit(127);
}

/* Run argv for point i with its output into run.log (appended when `append`) and wait,
 * forwarding *stop as one SIGTERM (lce_sweep_run_point).  The wait status into *st,
 * whether a stop was seen into *stopped, whether SIGTERM was forwarded into *sent_out;
 * LCE_OK, LCE_EINTR (stopped before it started), or LCE_EIO. */
static int run_child(const lce_sweep *w, long i, char *const *argv, int append, volatile sig_atomic_t *stop,
                     int *st, int *stopped, int *sent_out)
{
    char path[PATH_MAX + 512];
    point_file(w, i, "run.log", path, sizeof path);
    int fd = open(path, O_WRONLY | O_CREAT | (append ? O_APPEND : O_TRUNC), 0666);
    if (fd < 0) return LCE_EIO;
    pid_t pid = (stop && *stop) ? -1 : spawn(argv, fd);
    close(fd);
    if (pid < 0) return stop && *stop ? LCE_EINTR : LCE_EIO;
    /* The point runs in a process group of its own (spawn), so that a signal meant for
     * the sweep -- Ctrl-C on the terminal, GNU parallel's SIGTERM to its job's group --
     * reaches it only as the one SIGTERM forwarded here: a second one would end the run
     * on the spot (the program's "a second signal kills"), before its partial summary.
     * Slurm signals every process of the job whatever its group: under Slurm the point
     * gets STOP_GRACE_S to end on Slurm's signal before SIGTERM is forwarded. */
    const double grace = getenv("SLURM_JOB_ID") ? STOP_GRACE_S : 0.0;
    int sent = 0;
    double t_stop = -1.0;
    *st = 0;
    for (;;) {
        int asked = stop && *stop;
        if (asked && t_stop < 0) t_stop = now();
        if (asked && !sent && now() - t_stop >= grace) { kill(pid, SIGTERM); sent = 1; }
        pid_t r = waitpid(pid, st, asked && !sent ? WNOHANG : 0); /* EINTR: a handler ran */
        if (r == pid) break;
        if (r < 0 && errno != EINTR) return LCE_EIO;
        if (r == 0) nap(0.01);
    }
    *stopped = t_stop >= 0;
    *sent_out = sent;
    return LCE_OK;
}

/* Whether point i stopped unfinished with a checkpoint to continue from: its record says
 * interrupted, or it has none (killed before it could write one: SIGKILL, a lost node),
 * and checkpoint.partial.bin is there.  A failed point starts again from t = 0 (its
 * checkpoint holds the state it failed at). */
static int can_continue(const lce_sweep *w, long i)
{
    char path[PATH_MAX + 512], st[64];
    struct stat sb;
    point_file(w, i, "checkpoint.partial.bin", path, sizeof path);
    if (stat(path, &sb) != 0 || !S_ISREG(sb.st_mode)) return 0;
    point_file(w, i, "point.tsv", path, sizeof path);
    char *rec = slurp(path, NULL, 1L << 20);
    int ok = !rec || (kv_get(rec, "status", st, sizeof st) && !strcmp(st, "interrupted"));
    lce_free(rec);
    return ok;
}

/* The files a complete point does not keep (sweep.h, LCE_KEEP_*). */
static void prune(const lce_sweep *w, long i)
{
    static const struct { const char *file; int bit; } F[] = {
        {"history.tsv", LCE_KEEP_HISTORY}, {"shapes.tsv", LCE_KEEP_SHAPES},
        {"profiles.tsv", LCE_KEEP_SHAPES}, {"checkpoint.bin", LCE_KEEP_CHECKPOINT}};
    char path[PATH_MAX + 512];
    for (size_t k = 0; k < sizeof F / sizeof *F; k++)
        if (!(w->spec->keep & F[k].bit)) {
            point_file(w, i, F[k].file, path, sizeof path);
            unlink(path);
        }
}

int lce_sweep_run_point(const lce_sweep *w, long i, volatile sig_atomic_t *stop)
{
    char store[16384], *argv[2 * LCE_PARAMS_MAXKEYS + 8], path[PATH_MAX + 512], line[20000], msg[1024];
    char dir[PATH_MAX + 512], *cargv[5];
    if (lce_sweep_point_argv(w, i, store, sizeof store, argv, (int)(sizeof argv / sizeof *argv)) < 0) return LCE_EARG;
    point_file(w, i, NULL, dir, sizeof dir);
    if (lce_mkdir_p(dir) != LCE_OK) return LCE_EIO;
    int cont = can_continue(w, i);
    point_file(w, i, "point.tsv", path, sizeof path);
    unlink(path); /* a stale record must not outlive the run it describes */
    shell_line(argv, line, sizeof line);
    point_file(w, i, "command", path, sizeof path);
    if (write_atomic(path, line, strlen(line), 0) != LCE_OK) return LCE_EIO;
    setenv("OPENBLAS_NUM_THREADS", "1", 1); /* what `command` says: one thread per point */
    struct timespec t_unix;
    clock_gettime(CLOCK_REALTIME, &t_unix);
    double c0 = children_cpu(), t0 = now();
    int st = 0, stopped = 0, sent = 0, rc;
    if (cont) {
        /* `run --continue`: the interrupted run goes on from its checkpoint, bit for bit
         * the history of an uninterrupted run (docs/checkpoint.md) */
        cargv[0] = argv[0];
        cargv[1] = "run";
        cargv[2] = "--continue";
        cargv[3] = dir;
        cargv[4] = NULL;
        rc = run_child(w, i, cargv, 1, stop, &st, &stopped, &sent);
        /* a checkpoint the run refuses (exit 2: unreadable, another version's): from t = 0 */
        if (rc == LCE_OK && !stopped && WIFEXITED(st) && WEXITSTATUS(st) == 2) {
            cont = 0;
            rc = run_child(w, i, argv, 1, stop, &st, &stopped, &sent);
        }
    } else {
        rc = run_child(w, i, argv, 0, stop, &st, &stopped, &sent);
    }
    if (rc == LCE_EINTR) return 2;
    if (rc != LCE_OK) return rc;
    point_file(w, i, "run.log", path, sizeof path);
    double wall = now() - t0, cpu = children_cpu() - c0;
    int code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    int complete = code == 0 && lce_sweep_point_complete(w, i);
    int intr = !complete && (sent || stopped || WIFSIGNALED(st) || code == 130 || code == 143 || code == 129);
    const char *status = complete ? "complete" : intr ? "interrupted" : "failed";
    if (complete) snprintf(msg, sizeof msg, "-");
    else last_line(w, path, msg, sizeof msg);
    if (code == 127 && !complete) snprintf(msg, sizeof msg, "cannot execute %.900s", w->bin);
    double start = (double)t_unix.tv_sec + 1e-9 * (double)t_unix.tv_nsec;
    if (complete) prune(w, i);
    if (record(w, i, status, code, start, wall, cpu, msg, cont) != LCE_OK) return LCE_EIO;
    return complete ? 0 : intr ? 2 : 1;
}

long lce_sweep_pending(const lce_sweep *w, long *idx, long max)
{
    long n = 0;
    for (long i = 0; i < w->n; i++)
        if (!lce_sweep_point_complete(w, i)) {
            if (n < max) idx[n] = i;
            n++;
        }
    return n;
}

enum { T_OUT = 0, T_TODO, T_COMPLETE, T_FAILED, T_INTERRUPTED };

int lce_sweep_tally_init(lce_sweep_tally *t, const lce_sweep *w, const long *idx, long n)
{
    char path[PATH_MAX + 512];
    struct stat st;
    memset(t, 0, sizeof *t);
    t->state = lce_calloc((size_t)(w->n > 0 ? w->n : 1), 1);
    if (!t->state) return LCE_ENOMEM;
    for (long k = 0; k < n; k++)
        if (idx[k] >= 0 && idx[k] < w->n && t->state[idx[k]] == T_OUT) {
            t->state[idx[k]] = T_TODO;
            t->total++;
        }
    snprintf(path, sizeof path, "%s/progress.log", w->dir);
    if (stat(path, &st) == 0) t->offset = (long long)st.st_size; /* this launch's lines only */
    return LCE_OK;
}

void lce_sweep_tally_free(lce_sweep_tally *t)
{
    lce_free(t->state);
    t->state = NULL;
}

/* A line "ID\tSTATUS\tWALL" of progress.log into the tally; 1 when it changed it, 2
 * when the point is newly failed. */
static int tally_line(lce_sweep_tally *t, const lce_sweep *w, const char *line, size_t len, long *pt)
{
    char *end;
    long i = strtol(line, &end, 10);
    if (end == line || *end != '\t' || i < 0 || i >= w->n || t->state[i] == T_OUT) return 0;
    const char *st = end + 1;
    size_t sl = (size_t)(line + len - st);
    int to = sl >= 8 && !strncmp(st, "complete", 8) ? T_COMPLETE : sl >= 11 && !strncmp(st, "interrupted", 11)
                                                                     ? T_INTERRUPTED : T_FAILED;
    int from = t->state[i];
    if (from == to) return 0;
    /* a point counts once, by its latest line (a rerun of the same point, by a task
     * Slurm requeued, moves it instead of adding one) */
    long *c[] = {NULL, NULL, &t->complete, &t->failed, &t->interrupted};
    if (from == T_TODO) t->done++;
    else (*c[from])--;
    (*c[to])++;
    t->state[i] = (unsigned char)to;
    *pt = i;
    return to == T_FAILED ? 2 : 1;
}

long lce_sweep_tally_read(lce_sweep_tally *t, const lce_sweep *w, lce_sweep_progress_fn fn, void *ctx, double el)
{
    char path[PATH_MAX + 512], buf[65536], id[32], rec[PATH_MAX + 512], m[600], note[800];
    snprintf(path, sizeof path, "%s/progress.log", w->dir);
    int fd = open(path, O_RDONLY);
    if (fd < 0) return 0;
    long changed = 0;
    if (lseek(fd, (off_t)t->offset, SEEK_SET) == (off_t)t->offset) {
        ssize_t got;
        while ((got = read(fd, buf, sizeof buf)) > 0) {
            /* whole lines only: a line being written is read next time */
            ssize_t last = -1;
            for (ssize_t k = 0; k < got; k++)
                if (buf[k] == '\n') {
                    long i = -1;
                    int r = tally_line(t, w, buf + last + 1, (size_t)(k - last - 1), &i);
                    changed += r != 0;
                    if (r == 2 && fn) { /* a failure as it happens, with the run's own last word */
                        lce_sweep_id(w, i, id, sizeof id);
                        point_file(w, i, "point.tsv", rec, sizeof rec);
                        char *text = slurp(rec, NULL, 1L << 20);
                        if (!text || !kv_get(text, "message", m, sizeof m)) snprintf(m, sizeof m, "-");
                        lce_free(text);
                        snprintf(note, sizeof note, "point %s failed: %s", id, m);
                        fn(ctx, t, note, el);
                    }
                    last = k;
                }
            t->offset += last + 1;
            if (last + 1 < got) break;
        }
    }
    close(fd);
    if (changed && fn) fn(ctx, t, NULL, el);
    return changed;
}

int lce_sweep_lock(const lce_sweep *w, int *fd, long *holder)
{
    char path[PATH_MAX + 512];
    snprintf(path, sizeof path, "%s/sweep.lock", w->dir);
    *holder = 0;
    *fd = open(path, O_RDWR | O_CREAT, 0666);
    if (*fd < 0) return LCE_EIO;
    struct flock fl = {.l_type = F_WRLCK, .l_whence = SEEK_SET};
    if (fcntl(*fd, F_SETLK, &fl) == 0) {
        char pid[32];
        int n = snprintf(pid, sizeof pid, "%ld\n", (long)getpid());
        if (ftruncate(*fd, 0) != 0 || write(*fd, pid, (size_t)n) != n) { /* the lock holds anyway */ }
        return LCE_OK;
    }
    if (fcntl(*fd, F_GETLK, &fl) == 0 && fl.l_type != F_UNLCK) *holder = (long)fl.l_pid;
    close(*fd);
    *fd = -1;
    return LCE_EPARSE;
}
