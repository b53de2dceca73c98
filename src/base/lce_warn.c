/* lce_warn.c -- the warning list of a run (lce_warn.h). */
#include "lce_warn.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

void lce_warn_init(lce_warnings *w)
{
    memset(w, 0, sizeof *w);
}

void lce_warn_add(lce_warnings *w, const char *fmt, ...)
{
    char buf[LCE_WARN_LEN];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    if (n < 0) snprintf(buf, sizeof buf, "(a warning that could not be formatted)");
    else if ((size_t)n >= sizeof buf) memcpy(buf + sizeof buf - 4, "...", 4);   /* cut: said */
    for (char *c = buf; *c; c++)
        if (*c == '\n' || *c == '\t' || *c == '\r') *c = ' ';
    for (int i = 0; i < w->n; i++)
        if (!strcmp(w->msg[i], buf)) return;
    if (w->n >= LCE_WARN_MAX) {
        w->dropped++;
        return;
    }
    memcpy(w->msg[w->n++], buf, sizeof buf);
}
