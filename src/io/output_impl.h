/* output_impl.h -- private state of the run folder (output.c, output_table.c; tests may
 * include it).  Other modules and main.c use output.h.
 *
 * struct lce_out: the folder, its lock, the names of this run's files and of the complete
 * run found at open, the first table error, a continued run's tables.  The helpers below
 * are output.c's; none allocates or prints. */
#ifndef LCE_OUTPUT_IMPL_H
#define LCE_OUTPUT_IMPL_H

#include <stddef.h>

#include "output.h"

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

/* DIR/NAME into buf; 0 if it does not fit. */
int out_join(char *buf, size_t len, const char *dir, const char *name);
/* write(2) all of buf, retrying after signals and short writes: 0, or -1 (errno set). */
int out_write_all(int fd, const char *buf, size_t n);
/* A plain file name: no '/', not "." or "..", printable, shorter than MAXNAME. */
int out_plain_name(const char *s);
/* NAME added to list (of *n) unless there, not plain, or the list is full. */
void out_add_name(char (*list)[MAXNAME], int *n, const char *name);

#endif
