/* fit_data.c -- the measured table of a fit (fit.h): read, checked against the scene.
 *
 * "# t COL ... [sigma_COL ...]" then rows of numbers separated by tabs or spaces; lines
 * starting with '#' after the header and blank lines are skipped (so history.tsv's own
 * run_id line is).  Every refusal names the file, the line and the column. */
#include "fit.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lce_alloc.h"
#include "split.h"

#define MAX_BYTES (64L << 20)
#define MAX_FIELDS (2 * LCE_FIT_MAXCOL + 1)

void lce_fit_data_free(lce_fit_data *d)
{
    lce_free(d->t);
    lce_free(d->y);
    lce_free(d->sig);
    memset(d, 0, sizeof *d);
}

/* A history column a measurement can be compared with: its index, or -1 (why says). */
static int measurable(const char *name, size_t len, const lce_params *p, const char **why)
{
    *why = "not a history.tsv column";
    for (int i = 0; i < lce_split_history_ncol(); i++) {
        const char *c = lce_split_history_col(i);
        if (strlen(c) != len || strncmp(c, name, len)) continue;
        if (!strcmp(c, "t")) { *why = "t twice"; return -1; }
        if (!strcmp(c, "dt") || !strcmp(c, "split_iters")) { *why = "a solver statistic, not a measurement"; return -1; }
        if ((!strcmp(c, "T_max") || !strcmp(c, "T_probe")) && p->effects == LCE_FX_CHEMICAL) {
            *why = "the scene's model has no temperature (effects = chemical)";
            return -1;
        }
        return i;
    }
    return -1;
}

/* The fields of line [a, b): pointers and lengths, at most MAX_FIELDS (more: -1). */
static int fields(const char *a, const char *b, const char **f, size_t *fl)
{
    int n = 0;
    while (a < b) {
        while (a < b && (*a == ' ' || *a == '\t' || *a == '\r')) a++;
        if (a >= b) break;
        const char *e = a;
        while (e < b && *e != ' ' && *e != '\t' && *e != '\r') e++;
        if (n >= MAX_FIELDS) return -1;
        f[n] = a;
        fl[n++] = (size_t)(e - a);
        a = e;
    }
    return n;
}

static int fail(lce_fit_data *d, char *err, size_t errlen, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static int fail(lce_fit_data *d, char *err, size_t errlen, const char *fmt, ...)
{
    char buf[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    lce_errmsg(err, errlen, "%s", buf);
    lce_fit_data_free(d);
    return LCE_EPARSE;
}

/* The header's columns: role[k] = data column c (>= 0), sigma of column c (-2 - c), or
 * t (-1). */
static int header(lce_fit_data *d, const char *name, const char **f, const size_t *fl, int nf,
                  const lce_params *p, int *role, int hl, char *err, size_t errlen)
{
    char q[64];
    if (nf < 2 || fl[0] != 1 || f[0][0] != 't') {
        lce_params_quote(q, sizeof q, nf ? f[0] : "", nf ? fl[0] : 0);
        return fail(d, err, errlen, "%s:%d: the header must be '# t COL ...' (history.tsv's names), not '# %s ...'",
                    name, hl, q);
    }
    role[0] = -1;
    for (int k = 1; k < nf; k++) {
        if (fl[k] > 6 && !strncmp(f[k], "sigma_", 6)) { role[k] = INT_MIN; continue; }   /* after the data columns */
        const char *why;
        int h = measurable(f[k], fl[k], p, &why);
        lce_params_quote(q, sizeof q, f[k], fl[k]);
        if (h < 0) return fail(d, err, errlen, "%s:%d: column '%s': %s", name, hl, q, why);
        for (int c = 0; c < d->ncol; c++)
            if (d->col[c] == h) return fail(d, err, errlen, "%s:%d: column '%s': twice", name, hl, q);
        if (d->ncol >= LCE_FIT_MAXCOL) return fail(d, err, errlen, "%s:%d: column '%s': more than %d columns", name, hl, q,
                                                   LCE_FIT_MAXCOL);
        role[k] = d->ncol;
        d->col[d->ncol++] = h;
    }
    for (int k = 1; k < nf; k++) {
        if (!(fl[k] > 6 && !strncmp(f[k], "sigma_", 6))) continue;
        lce_params_quote(q, sizeof q, f[k], fl[k]);
        int c = -1;
        for (int j = 1; j < nf; j++)
            if (role[j] >= 0 && fl[j] == fl[k] - 6 && !strncmp(f[j], f[k] + 6, fl[j])) c = role[j];
        if (c < 0) return fail(d, err, errlen, "%s:%d: column '%s': no data column '%s' in the header", name, hl, q, q + 6);
        if (d->has_sig[c]) return fail(d, err, errlen, "%s:%d: column '%s': twice", name, hl, q);
        d->has_sig[c] = 1;
        role[k] = -2 - c;
    }
    if (d->ncol == 0) return fail(d, err, errlen, "%s:%d: no data column after t", name, hl);
    return LCE_OK;
}

int lce_fit_data_parse(lce_fit_data *d, const char *name, const char *buf, size_t len, const lce_params *p,
                       char *err, size_t errlen)
{
    memset(d, 0, sizeof *d);
    snprintf(d->path, sizeof d->path, "%s", name);
    const char *f[MAX_FIELDS];
    size_t fl[MAX_FIELDS];
    int role[MAX_FIELDS], nf0 = 0, rows = 0;
    /* pass 1: the header (first non-blank line) and the number of rows */
    const char *a = buf, *end = buf + len;
    int line = 0, have_header = 0;
    while (a < end) {
        const char *b = memchr(a, '\n', (size_t)(end - a));
        if (!b) b = end;
        line++;
        int nf = fields(a, b, f, fl);
        if (nf < 0) return fail(d, err, errlen, "%s:%d: more than %d columns", name, line, MAX_FIELDS);
        if (!have_header && nf > 0) {
            if (f[0][0] != '#') return fail(d, err, errlen, "%s:%d: the first line must be the header '# t COL ...'", name, line);
            if (fl[0] == 1) { memmove(f, f + 1, (size_t)--nf * sizeof *f); memmove(fl, fl + 1, (size_t)nf * sizeof *fl); }
            else { f[0]++; fl[0]--; }
            int rc = header(d, name, f, fl, nf, p, role, line, err, errlen);
            if (rc != LCE_OK) return rc;
            nf0 = nf;
            have_header = line;
        } else if (nf > 0 && f[0][0] != '#') rows++;
        a = b + 1;
    }
    if (!have_header) return fail(d, err, errlen, "%s:1: no header: expected the header '# t COL ...'", name);
    if (rows == 0) return fail(d, err, errlen, "%s: no rows of data after the header", name);
    d->t = lce_calloc((size_t)rows, sizeof(double));
    d->y = lce_calloc((size_t)rows * (size_t)d->ncol, sizeof(double));
    d->sig = lce_calloc((size_t)rows * (size_t)d->ncol, sizeof(double));
    if (!d->t || !d->y || !d->sig) {
        lce_fit_data_free(d);
        lce_errmsg(err, errlen, "%s: no memory for %d rows", name, rows);
        return LCE_ENOMEM;
    }
    /* pass 2: the rows */
    const double eps_t = 1e-9 * fmin(p->dt_out, p->dt);
    char q[64], hq[64];
    a = buf;
    line = 0;
    int r = 0;
    while (a < end) {
        const char *b = memchr(a, '\n', (size_t)(end - a));
        if (!b) b = end;
        line++;
        int nf = fields(a, b, f, fl);
        a = b + 1;
        if (line == have_header || nf == 0 || f[0][0] == '#') continue;
        if (nf != nf0)
            return fail(d, err, errlen, "%s:%d: %d values in the row, the header has %d columns", name, line, nf, nf0);
        double *y = d->y + (size_t)r * d->ncol, *sg = d->sig + (size_t)r * d->ncol;
        for (int c = 0; c < d->ncol; c++) y[c] = sg[c] = NAN;
        for (int k = 0; k < nf; k++) {
            char num[80], *e = NULL;
            lce_params_quote(q, sizeof q, f[k], fl[k]);
            const char *cn = k == 0 ? "t" : role[k] >= 0 ? lce_split_history_col(d->col[role[k]]) : NULL;
            if (!cn) snprintf(hq, sizeof hq, "sigma_%s", lce_split_history_col(d->col[-2 - role[k]]));
            else snprintf(hq, sizeof hq, "%s", cn);
            double v = NAN;
            if (fl[k] < sizeof num) {
                memcpy(num, f[k], fl[k]);
                num[fl[k]] = '\0';
                errno = 0;
                v = strtod(num, &e);
            }
            if (fl[k] >= sizeof num || e == num || *e || isinf(v) || (errno == ERANGE && fabs(v) > 1.0))
                return fail(d, err, errlen, "%s:%d: column '%s': '%s' is not a number", name, line, hq, q);
            if (k == 0) {
                if (isnan(v)) return fail(d, err, errlen, "%s:%d: column 't': a time cannot be missing", name, line);
                if (v < 0) return fail(d, err, errlen, "%s:%d: column 't': %g s is before the start t = 0", name, line, v);
                if (v > p->t_end + eps_t)
                    return fail(d, err, errlen, "%s:%d: column 't': %.9g s is beyond the scene's t_end = %g s (set t_end)",
                                name, line, v, p->t_end);
                if (r > 0 && !(v > d->t[r - 1] + eps_t))
                    return fail(d, err, errlen, "%s:%d: column 't': %.9g s does not increase (the row before: %.9g s)",
                                name, line, v, d->t[r - 1]);
                d->t[r] = v;
            } else if (role[k] >= 0) {
                y[role[k]] = v;
            } else {
                if (!isnan(v) && !(v > 0))
                    return fail(d, err, errlen, "%s:%d: column '%s': %g is not a standard deviation > 0", name, line, hq, v);
                sg[-2 - role[k]] = v;
            }
        }
        for (int c = 0; c < d->ncol; c++) {
            if (d->has_sig[c] && !isnan(y[c]) && isnan(sg[c]))
                return fail(d, err, errlen, "%s:%d: column 'sigma_%s': missing for a value", name, line,
                            lce_split_history_col(d->col[c]));
            if (!isnan(y[c])) d->nobs++;
        }
        r++;
    }
    d->nrow = r;
    if (d->nobs == 0) return fail(d, err, errlen, "%s: every value is nan: nothing to fit", name);
    return LCE_OK;
}

int lce_fit_data_read(lce_fit_data *d, const char *path, const lce_params *p, char *err, size_t errlen)
{
    memset(d, 0, sizeof *d);
    FILE *fp = fopen(path, "rb");
    if (!fp) {
        lce_errmsg(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return LCE_EIO;
    }
    char *buf = NULL;
    long n = -1;
    if (fseek(fp, 0, SEEK_END) == 0 && (n = ftell(fp)) >= 0 && n <= MAX_BYTES && fseek(fp, 0, SEEK_SET) == 0)
        buf = lce_calloc((size_t)n + 1, 1);
    size_t got = buf ? fread(buf, 1, (size_t)n, fp) : 0;
    int bad = ferror(fp);
    fclose(fp);
    if (!buf || bad || got != (size_t)n) {
        lce_free(buf);
        lce_errmsg(err, errlen, "%s: cannot read%s", path, n > MAX_BYTES ? " (over 64 MB)" : "");
        return n > MAX_BYTES ? LCE_EPARSE : LCE_EIO;
    }
    if (memchr(buf, '\0', (size_t)n)) {
        lce_free(buf);
        lce_errmsg(err, errlen, "%s: a NUL byte: not a text table", path);
        return LCE_EPARSE;
    }
    int rc = lce_fit_data_parse(d, path, buf, (size_t)n, p, err, errlen);
    lce_free(buf);
    return rc;
}
