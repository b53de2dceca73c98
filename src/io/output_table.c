/* output_table.c -- a run's tables (output.h): open (fresh, or continued from an earlier
 * run's rows), rows, flush, close; and reading a table back. */
#include "output_impl.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "lce_alloc.h"
#include "lce_error.h"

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

/* ---- tables ---------------------------------------------------------------------------- */

#define ROW_MAX(ncol) ((size_t)(ncol) * 26 + 2)   /* "%.17g" is at most 24 bytes, + tab */
#define LCE_TABLE_WRITE 4096                        /* bytes a flush writes at most (rows
                                                     * longer than that go alone) */

int lce_table_flush(lce_table *t)
{
    if (!t->open || t->used == 0) return t->failed ? LCE_EIO : LCE_OK;
    if (!t->failed && out_write_all(t->fd, t->buf, t->used) != 0) {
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
    int bad = fd < 0 || out_write_all(fd, t->buf, t->used) != 0, e = errno;
    long long left = keep - skip, copied = (long long)t->used;
    char last = '\n';
    const char *why = NULL;
    while (!bad && left > 0) {
        size_t want = left < (long long)room ? (size_t)left : room;
        r = read_some(in, cmp, want);
        if (r <= 0) { why = "it is shorter than its checkpoint says"; break; }
        bad |= out_write_all(fd, cmp, (size_t)r) != 0;
        e = errno;
        last = cmp[r - 1];
        left -= r;
        copied += r;
    }
    close(in);
    if (!bad && !why && last != '\n') why = "the checkpoint's length ends inside a row";
    char tmp[4200];
    out_join(tmp, sizeof tmp, o->dir, TMP_NAME);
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
    if (!out_plain_name(full) || o->nfiles >= LCE_OUT_MAXFILES - 1) return LCE_EARG;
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
        if (t->fd >= 0 && (out_write_all(t->fd, t->buf, t->used) != 0 || rename(fresh, t->path) != 0)) {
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
    out_add_name(o->files, &o->nfiles, full);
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
