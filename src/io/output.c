/* output.c -- the run folder: lock, what it holds, summary and the commit of a run (output.h);
 * its tables are output_table.c. */
#define _DEFAULT_SOURCE   /* flock(2) */
#include "output_impl.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "lce_alloc.h"
#include "lce_error.h"

const char *lce_out_error(const lce_out *o) { return o->why[0] ? o->why : NULL; }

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
int out_join(char *buf, size_t len, const char *dir, const char *name)
{
    int n = snprintf(buf, len, "%s/%s", dir, name);
    return n >= 0 && (size_t)n < len;
}

static int is_file(const char *dir, const char *name)
{
    char p[4200];
    struct stat st;
    return out_join(p, sizeof p, dir, name) && stat(p, &st) == 0 && S_ISREG(st.st_mode);
}

/* write(2) all of buf, retrying after signals and short writes. */
int out_write_all(int fd, const char *buf, size_t n)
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
    if (!out_join(tmp, sizeof tmp, dir, TMP_NAME) || !out_join(dst, sizeof dst, dir, name)) return -1;
    int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) return -1;
    int bad = out_write_all(fd, text, strlen(text)) != 0;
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
    if (!out_join(p, sizeof p, o->dir, LOCK_NAME)) { lce_errmsg(err, errlen, "%s: path too long", o->dir); return LCE_EIO; }
    o->lock_fd = open(p, O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (o->lock_fd < 0) {
        lce_errmsg(err, errlen, "%s: cannot create the lock file %s: %s", o->dir, LOCK_NAME, strerror(errno));
        return LCE_EIO;
    }
    while (flock(o->lock_fd, LOCK_EX | LOCK_NB) != 0) {
        if (errno == EINTR) continue;
        if (errno == EWOULDBLOCK) {
            char who[160];
            lock_holder(o->lock_fd, who, sizeof who);
            lce_errmsg(err, errlen, "%s: in use by another lcebeam run (%s); nothing was changed", o->dir, who);
            return LCE_EBUSY;
        }
        lce_errmsg(err, errlen, "%s: cannot lock %s: %s", o->dir, LOCK_NAME, strerror(errno));
        return LCE_EIO;
    }
    return LCE_OK;
}

/* ---- the commit journal ---------------------------------------------------------------- */

/* A plain file name: no '/', not "." or "..", printable. */
int out_plain_name(const char *s)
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
        lce_errmsg(err, errlen, "%s: %s is not a complete commit journal; remove it by hand", dir, JOURNAL_NAME);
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
        if (n == 2 && !strcmp(op, "remove") && out_plain_name(a)) {
            if (!out_join(pa, sizeof pa, dir, a) || (unlink(pa) != 0 && errno != ENOENT)) {
                lce_errmsg(err, errlen, "%s: cannot remove %s: %s", dir, a, strerror(errno));
                return LCE_EIO;
            }
        } else if (n == 3 && !strcmp(op, "rename") && out_plain_name(a) && out_plain_name(b)) {
            if (!out_join(pa, sizeof pa, dir, a) || !out_join(pb, sizeof pb, dir, b)) return LCE_EIO;
            if (rename(pa, pb) != 0 && !(errno == ENOENT && is_file(dir, b))) {
                lce_errmsg(err, errlen, "%s: cannot rename %s to %s: %s", dir, a, b, strerror(errno));
                return LCE_EIO;
            }
        } else {
            lce_errmsg(err, errlen, "%s: bad line in %s; remove it by hand", dir, JOURNAL_NAME);
            return LCE_EIO;
        }
    }
    char jp[4200];
    out_join(jp, sizeof jp, dir, JOURNAL_NAME);
    fsync_path(dir, 1);
    if (unlink(jp) != 0) {
        lce_errmsg(err, errlen, "%s: cannot remove %s: %s", dir, JOURNAL_NAME, strerror(errno));
        return LCE_EIO;
    }
    fsync_path(dir, 1);
    return LCE_OK;
}

/* A journal left by a run that crashed while committing: finish its commit. */
static int journal_recover(const lce_out *o, char *err, size_t errlen)
{
    char jp[4200];
    if (!out_join(jp, sizeof jp, o->dir, JOURNAL_NAME)) return LCE_EIO;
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

void out_add_name(char (*list)[MAXNAME], int *n, const char *name)
{
    if (*n < LCE_OUT_MAXFILES && !has_file((const char (*)[MAXNAME])list, *n, name) && out_plain_name(name))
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
    FILE *f = out_join(p, sizeof p, o->dir, SUMMARY ".tsv") ? fopen(p, "r") : NULL;
    int listed = 0;
    while (f && fgets(line, sizeof line, f)) {
        line[strcspn(line, "\n")] = '\0';
        if (!strncmp(line, "run_id\t", 7)) snprintf(old_id, idlen, "%.*s", LCE_RUN_ID_LEN, line + 7);
        if (strncmp(line, "files\t", 6)) continue;
        listed = 1;
        char *save = NULL;   /* strtok_r: strtok keeps hidden state, two runs in two threads would share it */
        for (char *tok = strtok_r(line + 6, " ", &save); tok; tok = strtok_r(NULL, " ", &save)) out_add_name(o->old, &o->nold, tok);
    }
    if (f) fclose(f);
    if (!listed)
        for (size_t i = 0; i < sizeof LEGACY / sizeof *LEGACY; i++) out_add_name(o->old, &o->nold, LEGACY[i]);
    out_add_name(o->old, &o->nold, SUMMARY ".tsv");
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
    if (!d) { lce_errmsg(err, errlen, "%s: cannot read the folder: %s", o->dir, strerror(errno)); return LCE_EIO; }
    struct dirent *e;
    int rc = LCE_OK;
    while ((e = readdir(d))) {
        char p[4200];
        if (!stale_name(e->d_name) || kept_for_resume(o, e->d_name) || !out_join(p, sizeof p, o->dir, e->d_name))
            continue;
        struct stat st;
        if (lstat(p, &st) != 0 || !S_ISREG(st.st_mode)) continue; /* the run's open fails */
        if (unlink(p) != 0) {
            lce_errmsg(err, errlen, "%s: cannot remove the stale %s: %s", o->dir, e->d_name, strerror(errno));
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
        lce_errmsg(err, errlen, "%s: output folder name empty or too long", dir ? dir : "(null)");
        return LCE_EIO;
    }
    if (lce_mkdir_p(dir) != LCE_OK) {
        lce_errmsg(err, errlen, "%s: cannot create the output folder: %s", dir, strerror(errno));
        return LCE_EIO;
    }
    lce_out *o = lce_calloc(1, sizeof *o);
    if (!o) { lce_errmsg(err, errlen, "%s: out of memory", dir); return LCE_ENOMEM; }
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
            lce_errmsg(err, errlen, "%s: holds a complete run (%s); --force replaces it once the new run "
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
    if (!out_join(p, sizeof p, o->dir, TMP_NAME)) return -1;
    return open(p, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
}

void lce_out_tmp_discard(lce_out *o, int fd)
{
    char tmp[4200];
    if (fd >= 0) close(fd);
    if (out_join(tmp, sizeof tmp, o->dir, TMP_NAME)) unlink(tmp);
}

int lce_out_tmp_commit(lce_out *o, int fd, const char *name)
{
    char tmp[4200], dst[4200], part[MAXNAME + 16];
    const char *dot = strrchr(name, '.');
    int bad = close(fd) != 0;
    if (!dot || !out_plain_name(name) || o->nfiles >= LCE_OUT_MAXFILES) bad = 1;
    else snprintf(part, sizeof part, "%.*s.partial%s", (int)(dot - name), name, dot);
    if (bad || !out_join(tmp, sizeof tmp, o->dir, TMP_NAME) || !out_join(dst, sizeof dst, o->dir, part) ||
        rename(tmp, dst) != 0) {
        if (out_join(tmp, sizeof tmp, o->dir, TMP_NAME)) unlink(tmp);
        return LCE_EIO;
    }
    out_add_name(o->files, &o->nfiles, name);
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
    out_add_name(o->files, &o->nfiles, SUMMARY ".tsv");
    size_t n = strlen(summary);
    char *text = lce_calloc(n + 32 + (size_t)LCE_OUT_MAXFILES * MAXNAME, 1);
    if (!text) { lce_errmsg(err, errlen, "%s: out of memory", o->dir); return LCE_EIO; }
    memcpy(text, summary, n);
    memcpy(text + n, "files\t", 6);
    n += 6;
    for (int i = 0; i < o->nfiles; i++) n += (size_t)sprintf(text + n, "%s%s", i ? " " : "", o->files[i]);
    text[n++] = '\n';
    int rc = put_file(o->dir, SUMMARY ".partial.tsv", text, complete);
    lce_free(text);
    if (rc != 0) {
        lce_errmsg(err, errlen, "%s: cannot write " SUMMARY ".partial.tsv: %s", o->dir, strerror(errno));
        return LCE_EIO;
    }
    if (!complete) return LCE_OK;
    /* every file of the run on disk under its partial name before the journal names it */
    for (int i = 0; i < o->nfiles; i++) {
        char p[4200];
        const char *f = o->files[i], *dot = strrchr(f, '.');
        snprintf(p, sizeof p, "%s/%.*s.partial%s", o->dir, (int)(dot - f), f, dot);
        if (fsync_path(p, 0) != 0) {
            lce_errmsg(err, errlen, "%s: cannot sync %s: %s", o->dir, p, strerror(errno));
            return LCE_EIO;
        }
    }
    char j[8192];
    if (journal_text(o, j, sizeof j) != 0 || put_file(o->dir, JOURNAL_NAME, j, 1) != 0 ||
        fsync_path(o->dir, 1) != 0) {
        lce_errmsg(err, errlen, "%s: cannot write the commit journal %s: %s", o->dir, JOURNAL_NAME, strerror(errno));
        return LCE_EIO;
    }
    return journal_run(o->dir, j, err, errlen);
}

