/* output.h -- the files of a run (SCENES.md): history.tsv, summary.tsv, shapes.tsv,
 * profiles.tsv.  Tables are written while the run goes under NAME.partial.tsv and
 * renamed to NAME.tsv only when the run completes, so a file under its complete name is
 * always complete.  First line "# " + tab-separated column names; values %.17g.
 * The writer never prints to the terminal. */
#ifndef LCE_OUTPUT_H
#define LCE_OUTPUT_H

#include <stdio.h>

typedef struct {
    FILE *f;
    char partial[4096];   /* path while writing */
    char final[4096];     /* path once complete */
    int ncol;
    int failed;           /* a write failed (reported at close) */
    char *buf;            /* stdio buffer, owned */
} lce_table;

/* Create DIR/NAME.partial.tsv with the given columns (removing a stale DIR/NAME.tsv).
 * LCE_OK or LCE_EIO. */
int lce_table_open(lce_table *t, const char *dir, const char *name, int ncol,
                   const char *const *cols);
/* One row of ncol values. */
void lce_table_row(lce_table *t, const double *v);
/* complete = 1: flush, close, rename to NAME.tsv.  complete = 0: keep NAME.partial.tsv.
 * LCE_OK or LCE_EIO (then the partial name is kept). */
int lce_table_close(lce_table *t, int complete);

/* A key/value file written at once: DIR/NAME.tsv via a temporary name and rename
 * (or DIR/NAME.partial.tsv when complete = 0).  lines is "key\tvalue\n" text. */
int lce_write_kv(const char *dir, const char *name, const char *text, int complete);

/* mkdir -p.  LCE_OK or LCE_EIO (errno kept). */
int lce_mkdir_p(const char *dir);

#endif
