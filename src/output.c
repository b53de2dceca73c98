/* output.c -- the run folder: lock, tables, summary and the commit of a run (output.h). */
#define _DEFAULT_SOURCE   /* flock(2) */
#include "output.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "lce_alloc.h"
#include "lce_error.h"

#define LOCK_NAME ".lcebeam.lock"
#define JOURNAL_NAME ".lcebeam.commit"
#define TMP_NAME ".lcebeam.tmp"
#define SUMMARY "summary"
#define MAXNAME 64

struct lce_out {
    char dir[4096];
    char run_id[LCE_RUN_ID_LEN];
    int lock_fd;
    int noted;                         /* we hold the lock and wrote our note into it */
    int nfiles;                        /* complete names of this run's files */
    char files[LCE_OUT_MAXFILES][MAXNAME];
    int nold;                          /* files of the complete run found at open */
    char old[LCE_OUT_MAXFILES][MAXNAME];
    char why[4600];                    /* the first write error of a table */
    int resuming;                      /* a continued run: resume.tab are started from */
    lce_out_resume resume;             /* the earlier run's rows (names copied below) */
    char resume_tab[LCE_OUT_RESUME_TABLES][32];
    char resume_id[LCE_RUN_ID_LEN];
};

/* A continued run's table entry for NAME, or -1. */
static int resume_index(const lce_out *o, const char *name)
{
    for (int i = 0; o->resuming && i < o->resume.ntab; i++)
        if (!strcmp(o->resume_tab[i], name)) return i;
    return -1;
}

/* Remember the first table error ("cannot write PATH: reason"). */
static void table_error_at(lce_table *t, const char *what, const char *path)
{
    if (t->out && !t->out->why[0])
        snprintf(t->out->why, sizeof t->out->why, "cannot %s %.4200s: %s", what, path, strerror(errno));
}

static void table_error(lce_table *t, const char *what) { table_error_at(t, what, t->path); }

const char *lce_out_error(const lce_out *o) { return o->why[0] ? o->why : NULL; }

static void say(char *err, size_t errlen, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static void say(char *err, size_t errlen, const char *fmt, ...)
{
    if (!err || !errlen) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
}

int lce_mkdir_p(const char *dir)
{
    char tmp[4096];
    size_t n = strlen(dir);
    if (n == 0 || n >= sizeof tmp) { errno = ENAMETOOLONG; return LCE_EIO; }
    memcpy(tmp, dir, n + 1);
    for (size_t i = 1; i <= n; i++) {
        if (tmp[i] == '/' || tmp[i] == '\0') {
            char c = tmp[i];
            tmp[i] = '\0';
            if (mkdir(tmp, 0777) != 0 && errno != EEXIST) return LCE_EIO;
            tmp[i] = c;
        }
    }
    struct stat st;
    if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode)) { errno = ENOTDIR; return LCE_EIO; }
    return LCE_OK;
}

/* DIR/NAME into buf; 0 if it does not fit. */
static int join(char *buf, size_t len, const char *dir, const char *name)
{
    int n = snprintf(buf, len, "%s/%s", dir, name);
    return n >= 0 && (size_t)n < len;
}

static int is_file(const char *dir, const char *name)
{
    char p[4200];
    struct stat st;
    return join(p, sizeof p, dir, name) && stat(p, &st) == 0 && S_ISREG(st.st_mode);
}

/* write(2) all of buf, retrying after signals and short writes. */
static int write_all(int fd, const char *buf, size_t n)
{
    while (n > 0) {
        ssize_t w = write(fd, buf, n);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) return -1;
        buf += w;
        n -= (size_t)w;
    }
    return 0;
}

static int fsync_path(const char *path, int dir)
{
    int fd = open(path, (dir ? O_RDONLY | O_DIRECTORY : O_RDONLY) | O_CLOEXEC);
    if (fd < 0) return -1;
    int rc = fsync(fd);
    close(fd);
    return rc;
}

/* DIR/NAME replaced by text, atomically (through TMP_NAME), synced when sync. */
static int put_file(const char *dir, const char *name, const char *text, int sync)
{
    char tmp[4200], dst[4200];
    if (!join(tmp, sizeof tmp, dir, TMP_NAME) || !join(dst, sizeof dst, dir, name)) return -1;
    int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) return -1;
    int bad = write_all(fd, text, strlen(text)) != 0;
    bad |= sync && fsync(fd) != 0;
    bad |= close(fd) != 0;
    if (bad || rename(tmp, dst) != 0) { unlink(tmp); return -1; }
    return 0;
}

/* ---- the lock ------------------------------------------------------------------------ */

/* What the holder wrote into the lock file ("pid RUN_ID"), waiting up to ~0.2 s for a
 * holder that has the lock but has not written yet (or whose content is stale). */
static void lock_holder(int fd, char *who, size_t len)
{
    snprintf(who, len, "pid unknown");
    for (int k = 0; k < 100; k++) {
        char b[128];
        ssize_t n = pread(fd, b, sizeof b - 1, 0);
        if (n > 0) {
            b[n] = '\0';
            b[strcspn(b, "\n")] = '\0';
            long pid = strtol(b, NULL, 10);
            if (pid > 0 && (kill((pid_t)pid, 0) == 0 || errno == EPERM)) {
                const char *id = strchr(b, ' ');
                snprintf(who, len, "pid %ld%s%s", pid, id ? ", run " : "", id ? id + 1 : "");
                return;
            }
        }
        struct timespec ts = {0, 2000000};
        nanosleep(&ts, NULL);
    }
}

static int take_lock(lce_out *o, char *err, size_t errlen)
{
    char p[4200];
    if (!join(p, sizeof p, o->dir, LOCK_NAME)) { say(err, errlen, "%s: path too long", o->dir); return LCE_EIO; }
    o->lock_fd = open(p, O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (o->lock_fd < 0) {
        say(err, errlen, "%s: cannot create the lock file %s: %s", o->dir, LOCK_NAME, strerror(errno));
        return LCE_EIO;
    }
    while (flock(o->lock_fd, LOCK_EX | LOCK_NB) != 0) {
        if (errno == EINTR) continue;
        if (errno == EWOULDBLOCK) {
            char who[160];
            lock_holder(o->lock_fd, who, sizeof who);
            say(err, errlen, "%s: in use by another lcebeam run (%s); nothing was changed", o->dir, who);
            return LCE_EBUSY;
        }
        say(err, errlen, "%s: cannot lock %s: %s", o->dir, LOCK_NAME, strerror(errno));
        return LCE_EIO;
    }
    return LCE_OK;
}

/* ---- the commit journal ---------------------------------------------------------------- */

/* A plain file name: no '/', not "." or "..", printable. */
static int plain_name(const char *s)
{
    if (!*s || !strcmp(s, ".") || !strcmp(s, "..") || strlen(s) >= MAXNAME) return 0;
    for (; *s; s++)
        if (*s == '/' || (unsigned char)*s <= ' ' || (unsigned char)*s >= 127) return 0;
    return 1;
}

/* Execute a journal text: "remove NAME" and "rename FROM TO" lines between the header
 * and "end".  Run again after a crash, every step may already have been done: the last
 * step renames summary.partial.tsv, so while that file exists the old summary.tsv is
 * still the old run's (or gone), and once it is gone the commit is complete. */
static int journal_run(const char *dir, const char *text, char *err, size_t errlen)
{
    if (strncmp(text, "lcebeam commit 1\n", 17) != 0 || !strstr(text, "\nend\n")) {
        say(err, errlen, "%s: %s is not a complete commit journal; remove it by hand", dir, JOURNAL_NAME);
        return LCE_EIO;
    }
    const char *line = text;
    int done = !is_file(dir, SUMMARY ".partial.tsv");
    while (!done && (line = strchr(line, '\n')) && *++line) {
        char op[16], a[MAXNAME], b[MAXNAME], pa[4200], pb[4200], one[256];
        snprintf(one, sizeof one, "%.*s", (int)strcspn(line, "\n"), line);   /* %s skips newlines */
        int n = sscanf(one, "%15s %63s %63s", op, a, b);
        if (n >= 1 && !strcmp(op, "end")) break;
        if (n == 2 && !strcmp(op, "run_id")) continue;
        if (n == 2 && !strcmp(op, "remove") && plain_name(a)) {
            if (!join(pa, sizeof pa, dir, a) || (unlink(pa) != 0 && errno != ENOENT)) {
                say(err, errlen, "%s: cannot remove %s: %s", dir, a, strerror(errno));
                return LCE_EIO;
            }
        } else if (n == 3 && !strcmp(op, "rename") && plain_name(a) && plain_name(b)) {
            if (!join(pa, sizeof pa, dir, a) || !join(pb, sizeof pb, dir, b)) return LCE_EIO;
            if (rename(pa, pb) != 0 && !(errno == ENOENT && is_file(dir, b))) {
                say(err, errlen, "%s: cannot rename %s to %s: %s", dir, a, b, strerror(errno));
                return LCE_EIO;
            }
        } else {
            say(err, errlen, "%s: bad line in %s; remove it by hand", dir, JOURNAL_NAME);
            return LCE_EIO;
        }
    }
    char jp[4200];
    join(jp, sizeof jp, dir, JOURNAL_NAME);
    fsync_path(dir, 1);
    if (unlink(jp) != 0) {
        say(err, errlen, "%s: cannot remove %s: %s", dir, JOURNAL_NAME, strerror(errno));
        return LCE_EIO;
    }
    fsync_path(dir, 1);
    return LCE_OK;
}

/* A journal left by a run that crashed while committing: finish its commit. */
static int journal_recover(const lce_out *o, char *err, size_t errlen)
{
    char jp[4200];
    if (!join(jp, sizeof jp, o->dir, JOURNAL_NAME)) return LCE_EIO;
    FILE *f = fopen(jp, "r");
    if (!f) return errno == ENOENT ? LCE_OK : LCE_EIO;
    char text[8192];
    size_t n = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[n] = '\0';
    return journal_run(o->dir, text, err, errlen);
}

/* ---- what the folder holds ------------------------------------------------------------ */

static int has_file(const char (*list)[MAXNAME], int n, const char *name)
{
    for (int i = 0; i < n; i++)
        if (!strcmp(list[i], name)) return 1;
    return 0;
}

static void add_name(char (*list)[MAXNAME], int *n, const char *name)
{
    if (*n < LCE_OUT_MAXFILES && !has_file((const char (*)[MAXNAME])list, *n, name) && plain_name(name))
        snprintf(list[(*n)++], MAXNAME, "%s", name);
}

/* The complete run's files: the `files` line of its summary.tsv, or (written before
 * there was one) the tables of that time.  Also its run id, if it has one. */
static void old_files(lce_out *o, char *old_id, size_t idlen)
{
    static const char *const LEGACY[] = {"history.tsv", "shapes.tsv", "profiles.tsv", "summary.tsv"};
    char p[4200], line[4096];
    snprintf(old_id, idlen, "without a run id");
    o->nold = 0;
    FILE *f = join(p, sizeof p, o->dir, SUMMARY ".tsv") ? fopen(p, "r") : NULL;
    int listed = 0;
    while (f && fgets(line, sizeof line, f)) {
        line[strcspn(line, "\n")] = '\0';
        if (!strncmp(line, "run_id\t", 7)) snprintf(old_id, idlen, "%.*s", LCE_RUN_ID_LEN, line + 7);
        if (strncmp(line, "files\t", 6)) continue;
        listed = 1;
        for (char *tok = strtok(line + 6, " "); tok; tok = strtok(NULL, " ")) add_name(o->old, &o->nold, tok);
    }
    if (f) fclose(f);
    if (!listed)
        for (size_t i = 0; i < sizeof LEGACY / sizeof *LEGACY; i++) add_name(o->old, &o->nold, LEGACY[i]);
    add_name(o->old, &o->nold, SUMMARY ".tsv");
}

/* NAME.partial.tsv / NAME.partial.bin (/ NAME.partial.tsv.new), or a temporary of ours. */
static int stale_name(const char *s)
{
    if (!strcmp(s, TMP_NAME) || !strcmp(s, ".summary.tmp")) return 1;
    size_t n = strlen(s), i = 0;
    while (i < n && ((s[i] >= 'a' && s[i] <= 'z') || (s[i] >= 'A' && s[i] <= 'Z') ||
                     (s[i] >= '0' && s[i] <= '9') || s[i] == '_'))
        i++;
    return i > 0 && (!strcmp(s + i, ".partial.tsv") || !strcmp(s + i, ".partial.bin") ||
                     !strcmp(s + i, ".partial.tsv.new"));
}

/* A continued run keeps the earlier run's partial tables it starts from and its
 * checkpoint (valid until this run writes its own). */
static int kept_for_resume(const lce_out *o, const char *file)
{
    if (!o->resuming || !o->resume.from_partial) return 0;
    if (!strcmp(file, "checkpoint.partial.bin")) return 1;
    for (int i = 0; i < o->resume.ntab; i++) {
        char n[64];
        snprintf(n, sizeof n, "%s.partial.tsv", o->resume_tab[i]);
        if (!strcmp(file, n)) return 1;
    }
    return 0;
}

/* The partial files of an earlier run (dead: we hold the lock). */
static int remove_stale(const lce_out *o, char *err, size_t errlen)
{
    DIR *d = opendir(o->dir);
    if (!d) { say(err, errlen, "%s: cannot read the folder: %s", o->dir, strerror(errno)); return LCE_EIO; }
    struct dirent *e;
    int rc = LCE_OK;
    while ((e = readdir(d))) {
        char p[4200];
        if (!stale_name(e->d_name) || kept_for_resume(o, e->d_name) || !join(p, sizeof p, o->dir, e->d_name))
            continue;
        struct stat st;
        if (lstat(p, &st) != 0 || !S_ISREG(st.st_mode)) continue; /* the run's open fails */
        if (unlink(p) != 0) {
            say(err, errlen, "%s: cannot remove the stale %s: %s", o->dir, e->d_name, strerror(errno));
            rc = LCE_EIO;
            break;
        }
    }
    closedir(d);
    return rc;
}

static void new_run_id(char *id, size_t len)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    struct tm tm;
    gmtime_r(&ts.tv_sec, &tm);
    unsigned rnd = (unsigned)ts.tv_nsec ^ ((unsigned)getpid() << 16);
    int fd = open("/dev/urandom", O_RDONLY | O_CLOEXEC);
    if (fd >= 0) {
        unsigned r;
        if (read(fd, &r, sizeof r) == (ssize_t)sizeof r) rnd ^= r;
        close(fd);
    }
    char stamp[32];
    strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &tm);
    snprintf(id, len, "%s-%06x", stamp, rnd & 0xffffffu);
}

int lce_out_open(lce_out **out, const char *dir, const lce_out_opts *opts, char *err, size_t errlen)
{
    *out = NULL;
    if (!dir || !*dir || strlen(dir) >= sizeof ((lce_out *)0)->dir - 64) {
        say(err, errlen, "%s: output folder name empty or too long", dir ? dir : "(null)");
        return LCE_EIO;
    }
    if (lce_mkdir_p(dir) != LCE_OK) {
        say(err, errlen, "%s: cannot create the output folder: %s", dir, strerror(errno));
        return LCE_EIO;
    }
    lce_out *o = lce_calloc(1, sizeof *o);
    if (!o) { say(err, errlen, "%s: out of memory", dir); return LCE_ENOMEM; }
    snprintf(o->dir, sizeof o->dir, "%s", dir);
    o->lock_fd = -1;
    if (opts && opts->resume) {
        o->resuming = 1;
        o->resume = *opts->resume;
        if (o->resume.ntab > LCE_OUT_RESUME_TABLES) o->resume.ntab = LCE_OUT_RESUME_TABLES;
        for (int i = 0; i < o->resume.ntab; i++) {
            snprintf(o->resume_tab[i], sizeof o->resume_tab[i], "%s", o->resume.tab[i]);
            o->resume.tab[i] = o->resume_tab[i];
        }
        snprintf(o->resume_id, sizeof o->resume_id, "%s", o->resume.run_id ? o->resume.run_id : "");
        o->resume.run_id = o->resume_id;
    }
    int rc = take_lock(o, err, errlen);
    if (rc == LCE_OK) rc = journal_recover(o, err, errlen);
    char old_id[LCE_RUN_ID_LEN + 32];
    if (rc == LCE_OK && (is_file(dir, SUMMARY ".tsv") || is_file(dir, "history.tsv"))) {
        old_files(o, old_id, sizeof old_id);
        if (!(opts && opts->force)) {
            say(err, errlen, "%s: holds a complete run (%s); --force replaces it once the new run "
                "completes, or choose another --out", dir, old_id);
            rc = LCE_EEXIST;
        }
    }
    if (rc == LCE_OK) rc = remove_stale(o, err, errlen);
    if (rc != LCE_OK) {
        lce_out_close(o);
        return rc;
    }
    if (opts && opts->run_id && *opts->run_id) snprintf(o->run_id, sizeof o->run_id, "%s", opts->run_id);
    else new_run_id(o->run_id, sizeof o->run_id);
    char who[128];
    int n = snprintf(who, sizeof who, "%ld %s\n", (long)getpid(), o->run_id);
    o->noted = 1;
    if (ftruncate(o->lock_fd, 0) != 0 || pwrite(o->lock_fd, who, (size_t)n, 0) != n) {
        /* the lock holds without its note; a competitor then says "pid unknown" */
    }
    *out = o;
    return LCE_OK;
}

int lce_out_tmp_open(lce_out *o)
{
    char p[4200];
    if (!join(p, sizeof p, o->dir, TMP_NAME)) return -1;
    return open(p, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
}

void lce_out_tmp_discard(lce_out *o, int fd)
{
    char tmp[4200];
    if (fd >= 0) close(fd);
    if (join(tmp, sizeof tmp, o->dir, TMP_NAME)) unlink(tmp);
}

int lce_out_tmp_commit(lce_out *o, int fd, const char *name)
{
    char tmp[4200], dst[4200], part[MAXNAME + 16];
    const char *dot = strrchr(name, '.');
    int bad = close(fd) != 0;
    if (!dot || !plain_name(name) || o->nfiles >= LCE_OUT_MAXFILES) bad = 1;
    else snprintf(part, sizeof part, "%.*s.partial%s", (int)(dot - name), name, dot);
    if (bad || !join(tmp, sizeof tmp, o->dir, TMP_NAME) || !join(dst, sizeof dst, o->dir, part) ||
        rename(tmp, dst) != 0) {
        if (join(tmp, sizeof tmp, o->dir, TMP_NAME)) unlink(tmp);
        return LCE_EIO;
    }
    add_name(o->files, &o->nfiles, name);
    return LCE_OK;
}

const char *lce_out_dir(const lce_out *o) { return o->dir; }
const char *lce_out_run_id(const lce_out *o) { return o->run_id; }

void lce_out_close(lce_out *o)
{
    if (!o) return;
    if (o->lock_fd >= 0) {
        /* a run that finishes leaves an empty note: a stale pid never names a holder */
        if (o->noted && ftruncate(o->lock_fd, 0) != 0) {}
        close(o->lock_fd);
    }
    lce_free(o);
}

/* The journal of a complete run's commit. */
static int journal_text(const lce_out *o, char *j, size_t len)
{
    size_t k = 0;
#define J(...) do { int m_ = snprintf(j + k, len - k, __VA_ARGS__); if (m_ < 0 || (size_t)m_ >= len - k) return -1; k += (size_t)m_; } while (0)
    J("lcebeam commit 1\nrun_id %s\nremove " SUMMARY ".tsv\n", o->run_id);
    for (int i = 0; i < o->nold; i++)
        if (strcmp(o->old[i], SUMMARY ".tsv") && !has_file(o->files, o->nfiles, o->old[i])) J("remove %s\n", o->old[i]);
    for (int i = 0; i < o->nfiles; i++) {
        const char *f = o->files[i], *dot = strrchr(f, '.');
        if (strcmp(f, SUMMARY ".tsv") && dot) J("rename %.*s.partial%s %s\n", (int)(dot - f), f, dot, f);
    }
    J("rename " SUMMARY ".partial.tsv " SUMMARY ".tsv\nend\n");
#undef J
    return 0;
}

int lce_out_finish(lce_out *o, const char *summary, int complete, char *err, size_t errlen)
{
    add_name(o->files, &o->nfiles, SUMMARY ".tsv");
    size_t n = strlen(summary);
    char *text = lce_calloc(n + 32 + (size_t)LCE_OUT_MAXFILES * MAXNAME, 1);
    if (!text) { say(err, errlen, "%s: out of memory", o->dir); return LCE_EIO; }
    memcpy(text, summary, n);
    memcpy(text + n, "files\t", 6);
    n += 6;
    for (int i = 0; i < o->nfiles; i++) n += (size_t)sprintf(text + n, "%s%s", i ? " " : "", o->files[i]);
    text[n++] = '\n';
    int rc = put_file(o->dir, SUMMARY ".partial.tsv", text, complete);
    lce_free(text);
    if (rc != 0) {
        say(err, errlen, "%s: cannot write " SUMMARY ".partial.tsv: %s", o->dir, strerror(errno));
        return LCE_EIO;
    }
    if (!complete) return LCE_OK;
    /* every file of the run on disk under its partial name before the journal names it */
    for (int i = 0; i < o->nfiles; i++) {
        char p[4200];
        const char *f = o->files[i], *dot = strrchr(f, '.');
        snprintf(p, sizeof p, "%s/%.*s.partial%s", o->dir, (int)(dot - f), f, dot);
        if (fsync_path(p, 0) != 0) {
            say(err, errlen, "%s: cannot sync %s: %s", o->dir, p, strerror(errno));
            return LCE_EIO;
        }
    }
    char j[8192];
    if (journal_text(o, j, sizeof j) != 0 || put_file(o->dir, JOURNAL_NAME, j, 1) != 0 ||
        fsync_path(o->dir, 1) != 0) {
        say(err, errlen, "%s: cannot write the commit journal %s: %s", o->dir, JOURNAL_NAME, strerror(errno));
        return LCE_EIO;
    }
    return journal_run(o->dir, j, err, errlen);
}

/* ---- tables ---------------------------------------------------------------------------- */

#define ROW_MAX(ncol) ((size_t)(ncol) * 26 + 2)   /* "%.17g" is at most 24 bytes, + tab */
#define LCE_TABLE_WRITE 4096                        /* bytes a flush writes at most (rows
                                                     * longer than that go alone) */

int lce_table_flush(lce_table *t)
{
    if (!t->open || t->used == 0) return t->failed ? LCE_EIO : LCE_OK;
    if (!t->failed && write_all(t->fd, t->buf, t->used) != 0) {
        table_error(t, "write");
        /* drop a half-written row: the file ends with whole rows */
        if (ftruncate(t->fd, (off_t)t->flushed) != 0) {}
        t->failed = 1;
    }
    if (!t->failed) t->flushed += (long long)t->used;
    t->used = 0;
    return t->failed ? LCE_EIO : LCE_OK;
}

int lce_table_close(lce_table *t)
{
    if (!t->open) return LCE_OK;
    int rc = lce_table_flush(t);
    if (close(t->fd) != 0) {
        table_error(t, "close");
        rc = LCE_EIO;
    }
    lce_free(t->buf);
    t->buf = NULL;
    t->open = 0;
    return rc;
}

/* Append text to the buffer (header lines); 0 if it does not fit. */
static int buf_put(lce_table *t, const char *s)
{
    size_t n = strlen(s);
    if (t->used + n > LCE_TABLE_BUF) return 0;
    memcpy(t->buf + t->used, s, n);
    t->used += n;
    return 1;
}

/* Read up to n bytes at the current offset of fd, retrying after signals. */
static ssize_t read_some(int fd, char *buf, size_t n)
{
    ssize_t r;
    do r = read(fd, buf, n); while (r < 0 && errno == EINTR);
    return r;
}

/* A continued run's table k: its header (in t->buf: the same column line as the earlier
 * run's, then this run's id) and the earlier run's rows up to the checkpoint, into a
 * temporary file that then replaces DIR/NAME.partial.tsv; rows are appended to it. */
static int table_resume(lce_table *t, lce_out *o, int k)
{
    char src[4200];
    const long long keep = o->resume.bytes[k];
    snprintf(src, sizeof src, "%s/%s%s", o->dir, t->name, o->resume.from_partial ? ".partial.tsv" : ".tsv");
    int in = open(src, O_RDONLY | O_CLOEXEC);
    if (in < 0) { table_error_at(t, "continue from", src); return LCE_EIO; }
    /* the earlier header: the same column line, then its own run id line */
    size_t head1 = (size_t)(strchr(t->buf, '\n') - t->buf) + 1;
    char *cmp = t->buf + t->used;
    size_t room = LCE_TABLE_BUF - t->used, got = 0;
    ssize_t r;
    while (got < room && (r = read_some(in, cmp + got, room - got)) > 0) got += (size_t)r;
    char *l2 = got > head1 ? memchr(cmp + head1, '\n', got - head1) : NULL;
    const char *src_id = o->resume.run_id ? o->resume.run_id : "";
    size_t wl = strlen(src_id);
    int same = got > head1 && !memcmp(cmp, t->buf, head1) && !strncmp(cmp + head1, "# run_id\t", 9) && l2 &&
               (!wl || ((size_t)(l2 - (cmp + head1 + 9)) == wl && !memcmp(cmp + head1 + 9, src_id, wl)));
    long long skip = same ? (long long)(l2 + 1 - cmp) : 0;
    if (!same || keep < skip || lseek(in, skip, SEEK_SET) != skip) {
        close(in);
        if (!o->why[0])
            snprintf(o->why, sizeof o->why, "cannot continue from %.4200s: %s", src,
                     same ? "it is shorter than its checkpoint says" : "its header names another run or other columns");
        return LCE_EIO;
    }
    int fd = lce_out_tmp_open(o);
    int bad = fd < 0 || write_all(fd, t->buf, t->used) != 0, e = errno;
    long long left = keep - skip, copied = (long long)t->used;
    char last = '\n';
    const char *why = NULL;
    while (!bad && left > 0) {
        size_t want = left < (long long)room ? (size_t)left : room;
        r = read_some(in, cmp, want);
        if (r <= 0) { why = "it is shorter than its checkpoint says"; break; }
        bad |= write_all(fd, cmp, (size_t)r) != 0;
        e = errno;
        last = cmp[r - 1];
        left -= r;
        copied += r;
    }
    close(in);
    if (!bad && !why && last != '\n') why = "the checkpoint's length ends inside a row";
    char tmp[4200];
    join(tmp, sizeof tmp, o->dir, TMP_NAME);
    if (!bad && !why && rename(tmp, t->path) != 0) { bad = 1; e = errno; }
    if (bad || why) {
        if (fd >= 0) close(fd);
        unlink(tmp);
        if (why && !o->why[0]) snprintf(o->why, sizeof o->why, "cannot continue from %.4200s: %s", src, why);
        errno = e;
        table_error(t, "continue into");
        return LCE_EIO;
    }
    t->fd = fd;
    t->used = 0;
    t->flushed = copied;
    return LCE_OK;
}

int lce_table_open(lce_table *t, lce_out *o, const char *name, int ncol, const char *const *cols)
{
    memset(t, 0, sizeof *t);
    t->fd = -1;
    if (ncol < 1 || ROW_MAX(ncol) > LCE_TABLE_BUF / 2 || strlen(name) + 16 >= sizeof t->name) return LCE_EARG;
    char full[MAXNAME];
    snprintf(t->name, sizeof t->name, "%s", name);
    snprintf(full, sizeof full, "%s.tsv", name);
    if (!plain_name(full) || o->nfiles >= LCE_OUT_MAXFILES - 1) return LCE_EARG;
    int n = snprintf(t->path, sizeof t->path, "%s/%s.partial.tsv", o->dir, name);
    if (n < 0 || (size_t)n >= sizeof t->path) return LCE_EIO;
    t->buf = lce_calloc(LCE_TABLE_BUF, 1);
    if (!t->buf) return LCE_ENOMEM;
    t->out = o;
    t->ncol = ncol;
    int ok = buf_put(t, "# ");
    for (int c = 0; c < ncol && ok; c++) ok = (!c || buf_put(t, "\t")) && buf_put(t, cols[c]);
    ok = ok && buf_put(t, "\n# run_id\t") && buf_put(t, o->run_id) && buf_put(t, "\n");
    int k = resume_index(o, name);
    if (k >= 0) {
        /* a continued run: the earlier rows, copied with this header (table_resume) */
        if (ok && table_resume(t, o, k) != LCE_OK) t->fd = -1;
        if (t->fd < 0) {
            lce_free(t->buf);
            t->buf = NULL;
            return LCE_EIO;
        }
    } else {
        /* The header is written under a temporary name that then becomes the partial name:
         * the table never appears without its header (a run killed at its very start leaves
         * the temporary, which the next open of the folder removes as stale). */
        char fresh[sizeof t->path + 8];
        snprintf(fresh, sizeof fresh, "%s.new", t->path);
        t->fd = ok ? open(fresh, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644) : -1;
        int e = 0;
        if (t->fd >= 0 && (write_all(t->fd, t->buf, t->used) != 0 || rename(fresh, t->path) != 0)) {
            e = errno;
            close(t->fd);
            unlink(fresh);
            t->fd = -1;
            errno = e;
        }
        if (t->fd < 0) {
            if (!ok) errno = ENAMETOOLONG;
            table_error(t, "create");
            lce_free(t->buf);
            t->buf = NULL;
            return LCE_EIO;
        }
        t->flushed = (long long)t->used;
        t->used = 0;
    }
    t->open = 1;
    add_name(o->files, &o->nfiles, full);
    return LCE_OK;
}

void lce_table_row(lce_table *t, const double *v)
{
    if (!t->open) return;
    /* out in writes of at most a page or so: a write the kernel cuts short when the
     * process is killed outright (SIGKILL: at a page boundary) then leaves at most the
     * start of one row unterminated (docs/output.md) */
    if (t->used + ROW_MAX(t->ncol) > LCE_TABLE_WRITE) lce_table_flush(t);
    char *b = t->buf + t->used;
    size_t k = 0;
    for (int c = 0; c < t->ncol; c++) {
        if (c) b[k++] = '\t';
        k += (size_t)lce_fmt_g17(b + k, v[c]);
    }
    b[k++] = '\n';
    t->used += k;
}

/* ---- reading a table back ---------------------------------------------------------- */

#define READ_LINE 16384   /* longest line read back */
#define READ_COLS 64      /* most columns of a header */

/* Header "# a\tb\t...": for each wanted name its field number, or -1. */
static int header_map(char *line, int ncol, const char *const *cols, int *field, int *nfields)
{
    if (strncmp(line, "# ", 2) != 0) return 0;
    char *names[READ_COLS];
    int n = 0;
    for (char *c = line + 2; n < READ_COLS;) {
        names[n++] = c;
        c += strcspn(c, "\t\n");
        if (*c != '\t') { *c = '\0'; break; }
        *c++ = '\0';
    }
    for (int k = 0; k < ncol; k++) {
        field[k] = -1;
        for (int j = 0; j < n; j++)
            if (!strcmp(names[j], cols[k])) field[k] = j;
    }
    *nfields = n;
    return 1;
}

/* The nf numbers of a row "v\tv\t...\n" into row; 0 if it is not such a row. */
static int parse_row(const char *c, int nf, double *row)
{
    for (int j = 0; j < nf; j++) {
        char *e;
        row[j] = strtod(c, &e);
        if (e == c || *e != (j == nf - 1 ? '\n' : '\t')) return 0;
        c = e + 1;
    }
    return 1;
}

int lce_table_read(const char *path, int ncol, const char *const *cols, lce_row_fn fn, void *ctx)
{
    if (ncol < 1 || ncol > READ_COLS) return LCE_EARG;
    FILE *f = fopen(path, "r");
    if (!f) return LCE_EIO;
    char line[READ_LINE];
    int field[READ_COLS], nf = 0, rc = LCE_EPARSE, have = 0;
    double row[READ_COLS], out[READ_COLS];
    while (fgets(line, sizeof line, f)) {
        size_t len = strlen(line);
        if (line[len - 1] != '\n') {   /* a line too long, or an unterminated last line */
            if (len + 1 >= sizeof line) rc = LCE_EPARSE;
            break;
        }
        if (!have) { /* the first line names the columns */
            if (!header_map(line, ncol, cols, field, &nf)) break;
            have = 1;
            rc = LCE_OK;
            continue;
        }
        if (line[0] == '#') continue;
        if (!parse_row(line, nf, row)) { rc = LCE_EPARSE; break; }
        for (int k = 0; k < ncol; k++) out[k] = field[k] >= 0 ? row[field[k]] : NAN;
        fn(ctx, out);
    }
    if (ferror(f)) rc = LCE_EIO;
    fclose(f);
    return rc;
}
