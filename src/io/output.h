/* output.h -- the run folder: its lock, its files, and how a run's files replace another's.
 *
 * A run folder DIR holds at most one complete run and at most one partial run:
 *   DIR/history.tsv ... summary.tsv      the complete run (summary.tsv is written last:
 *                                        a folder holds a complete run iff it exists)
 *   DIR/history.partial.tsv ...          the run in progress, or one that was interrupted
 *                                        or failed (summary.partial.tsv then says why)
 *   DIR/.lcebeam.lock                    flock(2)ed by the run writing the folder; holds
 *                                        "pid RUN_ID" while it does (never removed)
 *   DIR/.lcebeam.commit                  the commit journal, present only while a
 *                                        completed run's files replace the old ones
 * Every file names its run: summary.tsv has `run_id`; a table's first line is "# " +
 * tab-separated column names, its second line "# run_id\t<id>", then rows of
 * %.17g values.  A row is one '\n'-terminated line, written with one write(2) of whole
 * rows: a reader that ignores an unterminated last line never sees half a row.
 *
 * Life of a run (lce_out_open ... lce_out_finish, lce_out_close):
 *   open    mkdir -p DIR; take the lock without waiting (held: LCE_EBUSY naming the
 *           holder's pid, nothing touched); finish a commit a crashed run left; refuse a
 *           folder with a complete run unless force (LCE_EEXIST); remove the partial
 *           files of an earlier, dead run; choose the run id.
 *   write   lce_table_open/row/close: DIR/NAME.partial.tsv.  The complete files of an
 *           earlier run stay untouched meanwhile.
 *   finish  not complete: summary.partial.tsv.  Complete: every file is synced under its
 *           partial name, then the journal lists the steps (remove the old summary.tsv,
 *           remove old files this run does not write, rename each partial file to its
 *           complete name, summary.tsv last), is synced, executed and removed.  A crash
 *           at any moment leaves either the old complete run or a journal that the next
 *           open of DIR completes; while summary.tsv exists, it and every complete table
 *           belong to one run.
 * The writer never prints; messages go into the caller's err buffer.
 */
#ifndef LCE_OUTPUT_H
#define LCE_OUTPUT_H

#include <stddef.h>

#define LCE_OUT_MAXFILES 16     /* tables (and other files) one run writes */
#define LCE_RUN_ID_LEN 40

typedef struct lce_out lce_out;

/* A run that continues another from its checkpoint (--continue): its tables start as
 * copies of the earlier run's first bytes[i] bytes of tab[i] (whole rows up to the
 * checkpoint; from the partial files when from_partial, else the complete ones), with
 * the new run id in line 2; then rows are appended.  The earlier partial tables and
 * checkpoint stay until the new run's replace them. */
#define LCE_OUT_RESUME_TABLES 8
typedef struct {
    int from_partial;
    const char *run_id;         /* the earlier run: its tables must name it in line 2 */
    int ntab;
    const char *tab[LCE_OUT_RESUME_TABLES];
    long long bytes[LCE_OUT_RESUME_TABLES];
} lce_out_resume;

typedef struct {
    int force;                  /* replace a complete run (kept until this one completes) */
    const char *run_id;         /* NULL: a new one, "YYYYMMDDTHHMMSSZ-xxxxxx" (UTC, random) */
    const lce_out_resume *resume; /* NULL: a new run */
} lce_out_opts;

/* Open DIR for a run (see above).  opts may be NULL (no force, new id).  On failure *out
 * is NULL, err holds one line naming DIR, and the code is LCE_EBUSY (another run holds
 * it), LCE_EEXIST (a complete run and no force), LCE_EIO (cannot create or lock it) or
 * LCE_ENOMEM. */
int lce_out_open(lce_out **out, const char *dir, const lce_out_opts *opts, char *err, size_t errlen);
const char *lce_out_dir(const lce_out *o);
const char *lce_out_run_id(const lce_out *o);

/* Record the run's summary text ("key\tvalue\n" lines) and, if complete, commit every
 * file of the run (see above); not complete: write summary.partial.tsv only.  The text
 * gets a last line "files\t<the run's files>".  LCE_OK or LCE_EIO (err says which file;
 * after a failed commit the old complete run, or the journal that completes the new one
 * at the next open, is what DIR holds). */
int lce_out_finish(lce_out *o, const char *summary, int complete, char *err, size_t errlen);
/* The first error of a table of this run ("cannot create PATH: reason"), or NULL. */
const char *lce_out_error(const lce_out *o);
/* Another file of the run, written whole and replaced atomically (the checkpoint):
 * lce_out_tmp_open gives a descriptor on a temporary file in the folder (-1 on failure);
 * lce_out_tmp_commit closes it and renames it to DIR/STEM.partial.EXT for name
 * "STEM.EXT", which then is one of the run's files.  LCE_OK or LCE_EIO. */
int lce_out_tmp_open(lce_out *o);
int lce_out_tmp_commit(lce_out *o, int fd, const char *name);
void lce_out_tmp_discard(lce_out *o, int fd);   /* close and remove the temporary */
/* Release the lock and free.  NULL does nothing. */
void lce_out_close(lce_out *o);

/* ---- tables ------------------------------------------------------------------------ */

#define LCE_TABLE_BUF 65536

typedef struct {
    int open;             /* 0: never opened or closed (close is then a no-op) */
    int fd;
    int ncol;
    int failed;           /* a write failed (reported at close) */
    long long flushed;    /* bytes of whole rows in the file */
    size_t used;          /* bytes of whole rows in buf */
    char *buf;            /* LCE_TABLE_BUF bytes, owned */
    lce_out *out;         /* the folder (its first error is kept there) */
    char name[64];
    char path[4096];
} lce_table;

/* Create DIR/NAME.partial.tsv (replacing one left there) with the header lines, or, in
 * a continuing run (lce_out_resume), start it from the earlier run's rows.  A
 * zero-initialized table may be closed without having been opened.  LCE_OK, LCE_EIO or
 * LCE_ENOMEM (the table is then closed). */
int lce_table_open(lce_table *t, lce_out *o, const char *name, int ncol, const char *const *cols);
/* v as snprintf(buf, 25, "%.17g", v) writes it (byte for byte, computed without printf
 * for 1e-16 <= |v| < 1e16: output_fmt.c); buf holds >= 25 bytes.  Returns the length. */
int lce_fmt_g17(char *buf, double v);
/* Append printf(fmt, ...) to buf at *o (len bytes in all) and advance *o by the length
 * it wanted, so *o >= len says the text did not fit (it is then cut, NUL-terminated while
 * *o < len).  For the summary lines of the library's and main's writers: output_fmt.c. */
void lce_fmt_put(char *buf, size_t len, size_t *o, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
/* One row of ncol values (%.17g), buffered; the buffer goes out in whole rows. */
void lce_table_row(lce_table *t, const double *v);
/* Write what is buffered (whole rows).  LCE_OK or LCE_EIO. */
int lce_table_flush(lce_table *t);
/* Flush and close; the file keeps its partial name until lce_out_finish commits it.
 * LCE_OK or LCE_EIO (a write failed: the file holds the whole rows written before). */
int lce_table_close(lce_table *t);

/* Read back a table written as above (any path): for each row, the values of the
 * columns named in cols[0..ncol) (a name the header lacks reads as NaN) go to fn, in
 * order.  Comment lines after the header and an unterminated last line (a row being
 * written) are skipped.  Allocates nothing.  LCE_OK; LCE_EIO (cannot open or read);
 * LCE_EPARSE (no header, a line over 16 kB, a row with a missing field or a
 * non-number); LCE_EARG (ncol outside 1..64). */
typedef void (*lce_row_fn)(void *ctx, const double *v);
int lce_table_read(const char *path, int ncol, const char *const *cols, lce_row_fn fn, void *ctx);

/* mkdir -p.  LCE_OK or LCE_EIO (errno kept). */
int lce_mkdir_p(const char *dir);

#endif
