/* lce_warn.h -- warnings of a run: settings that are legal but suspicious (a value that
 * looks like another unit, a key with no effect in the chosen model) or a discretization
 * that cannot keep the answer within its stated error.  Collected by the library, printed
 * by main.c (one line each, "lcebeam: warning: ..."), and written to summary.tsv as the
 * `warnings` entry.  A plain value type: no allocation.
 */
#ifndef LCE_WARN_H
#define LCE_WARN_H

#define LCE_WARN_MAX 16     /* kept; further ones are counted in `dropped` */
/* Bytes per message, NUL included.  The longest the program writes is the period warning
 * of split_window.c, ~320 bytes with every number at its widest (then the decay bound's
 * of split_decay.c, ~210; every format string measured with its conversions at their
 * widest); 512 holds them with room.  A longer message is cut and ends in "...", never
 * silently. */
#define LCE_WARN_LEN 512

typedef struct {
    int n;                  /* messages kept */
    int dropped;            /* messages beyond LCE_WARN_MAX */
    char msg[LCE_WARN_MAX][LCE_WARN_LEN];   /* one line each, no newline, no tab */
} lce_warnings;

void lce_warn_init(lce_warnings *w);
/* Append one message (printf format).  A message equal to one already kept is dropped
 * silently; newlines and tabs in the text become spaces (summary.tsv's `warnings` is one
 * field); one longer than LCE_WARN_LEN - 1 bytes is cut to that and ends in "...". */
void lce_warn_add(lce_warnings *w, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

#endif
