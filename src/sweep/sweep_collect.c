/* sweep_collect.c -- DIR/sweep.tsv: one row per point from its summary.tsv and its
 * record point.tsv, written through a temporary name (a reader never sees half a table;
 * SIGTERM during collect leaves the previous table). */
#include "sweep.h"

#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "lce_alloc.h"

/* summary.tsv lines copied into the table, in this order (nan where absent) */
static const char *const RUN_COLS[] = {"t_reached", "steps"};
/* (the columns after osc_W_diss_cycle_J came with issue 22: old readers find the
 * earlier ones where they were) */
static const char *const OSC_COLS[] = {"osc_state", "osc_freq_Hz", "osc_amp_m", "osc_mean_m",
                                       "osc_growth_per_s", "osc_cycles", "osc_W_light_cycle_J",
                                       "osc_W_diss_cycle_J", "osc_freq_err_Hz", "osc_amp_err_m",
                                       "osc_amp_limit_m", "osc_amp_limit_err_m", "osc_settle_s"};
#define NRUN ((int)(sizeof RUN_COLS / sizeof *RUN_COLS))
#define NOSC ((int)(sizeof OSC_COLS / sizeof *OSC_COLS))

enum { ST_COMPLETE, ST_FAILED, ST_INTERRUPTED, ST_PARTIAL, ST_PENDING };

static char *slurp_small(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    struct stat st;
    size_t max = fstat(fileno(f), &st) == 0 && st.st_size < (1 << 22) ? (size_t)st.st_size : (1 << 22);
    char *buf = lce_calloc(max + 1, 1);
    size_t n = buf ? fread(buf, 1, max, f) : 0;
    fclose(f);
    if (buf) buf[n] = '\0';
    return buf;
}

/* Value of key in "key\tvalue\n" text (def when absent), tabs and control characters
 * turned into spaces so that a cell stays a cell. */
static void cell(const char *text, const char *key, const char *def, char *buf, size_t len)
{
    size_t kl = strlen(key);
    snprintf(buf, len, "%s", def);
    for (const char *p = text; p && *p; p = strchr(p, '\n'), p = p ? p + 1 : NULL)
        if (!strncmp(p, key, kl) && p[kl] == '\t') {
            size_t o = 0;
            for (const char *v = p + kl + 1; *v && *v != '\n' && o + 1 < len; v++)
                buf[o++] = (unsigned char)*v < 32 ? ' ' : *v;
            buf[o] = '\0';
            if (!o) snprintf(buf, len, "%s", def);
            return;
        }
}

static int point_status(const char *summary, const char *rec, int dir_exists, char *st, size_t len)
{
    char s[64];
    cell(summary, "status", "", s, sizeof s);
    if (!strcmp(s, "complete")) { snprintf(st, len, "complete"); return ST_COMPLETE; }
    cell(rec, "status", "", s, sizeof s);
    if (!strcmp(s, "failed")) { snprintf(st, len, "failed"); return ST_FAILED; }
    if (!strcmp(s, "interrupted")) { snprintf(st, len, "interrupted"); return ST_INTERRUPTED; }
    if (dir_exists) { snprintf(st, len, "partial"); return ST_PARTIAL; }
    snprintf(st, len, "pending");
    return ST_PENDING;
}

static void header(const lce_sweep *w, FILE *f)
{
    fputs("# id", f);
    for (int k = 0; k < w->spec->n_lines; k++)
        if (lce_sweep_line_is_axis(&w->spec->line[k])) fprintf(f, "\t%s", w->spec->line[k].key);
    fputs("\tstatus\twall_s\tcpu_s\thost\trun_id", f);
    for (int c = 0; c < NRUN; c++) fprintf(f, "\t%s", RUN_COLS[c]);
    for (int c = 0; c < NOSC; c++) fprintf(f, "\t%s", OSC_COLS[c]);
    fputs("\tmessage\n", f);
}

static int row(const lce_sweep *w, long i, FILE *f)
{
    char path[PATH_MAX + 512], id[32], v[1024], st[32];
    lce_sweep_id(w, i, id, sizeof id);
    snprintf(path, sizeof path, "%s/points/%s/summary.tsv", w->dir, id);
    char *sum = slurp_small(path);
    snprintf(path, sizeof path, "%s/points/%s/point.tsv", w->dir, id);
    char *rec = slurp_small(path);
    int partial_sum = 0;
    if (!sum) { /* a failed or interrupted run leaves its summary under the partial name */
        snprintf(path, sizeof path, "%s/points/%s/summary.partial.tsv", w->dir, id);
        sum = slurp_small(path);
        partial_sum = 1;
    }
    snprintf(path, sizeof path, "%s/points/%s", w->dir, id);
    struct stat sb;
    int code = point_status(partial_sum ? NULL : sum, rec, stat(path, &sb) == 0, st, sizeof st);
    fputs(id, f);
    for (int k = 0; k < w->spec->n_lines; k++) {
        const lce_sweep_line *l = &w->spec->line[k];
        if (!lce_sweep_line_is_axis(l)) continue;
        lce_sweep_line_value(l, lce_sweep_coord(w->spec, i, k), v, sizeof v);
        fprintf(f, "\t%s", v);
    }
    fprintf(f, "\t%s", st);
    cell(rec, "wall_s", "nan", v, sizeof v);
    fprintf(f, "\t%s", v);
    cell(rec, "cpu_s", "nan", v, sizeof v);
    fprintf(f, "\t%s", v);
    cell(rec, "host", "-", v, sizeof v);
    fprintf(f, "\t%s", v);
    cell(sum, "run_id", "-", v, sizeof v);
    fprintf(f, "\t%s", v);
    for (int c = 0; c < NRUN; c++) {
        cell(sum, RUN_COLS[c], "nan", v, sizeof v);
        fprintf(f, "\t%s", v);
    }
    for (int c = 0; c < NOSC; c++) {
        cell(code == ST_COMPLETE ? sum : NULL, OSC_COLS[c], c ? "nan" : "-", v, sizeof v);
        fprintf(f, "\t%s", v);
    }
    if (code == ST_COMPLETE) snprintf(v, sizeof v, "-");
    else if (code == ST_PARTIAL) snprintf(v, sizeof v, "no record yet: running, or killed before it ended");
    else if (code == ST_PENDING) snprintf(v, sizeof v, "not run yet");
    else cell(rec, "message", "-", v, sizeof v);
    fprintf(f, "\t%s\n", v);
    lce_free(sum);
    lce_free(rec);
    return code;
}

int lce_sweep_collect(const lce_sweep *w, long counts[5], char *err, size_t errlen)
{
    char path[PATH_MAX + 512], tmp[PATH_MAX + 544];
    long c[5] = {0};
    snprintf(path, sizeof path, "%s/sweep.tsv", w->dir);
    snprintf(tmp, sizeof tmp, "%s/.sweep.tsv.tmp%ld", w->dir, (long)getpid());
    FILE *f = fopen(tmp, "w");
    if (!f) {
        snprintf(err, errlen, "%s: cannot write: %s", tmp, strerror(errno));
        return LCE_EIO;
    }
    header(w, f);
    for (long i = 0; i < w->n; i++) c[row(w, i, f)]++;
    int bad = ferror(f) | (fflush(f) != 0) | (fsync(fileno(f)) != 0);
    bad |= fclose(f) != 0;
    if (bad || rename(tmp, path) != 0) {
        snprintf(err, errlen, "%s: cannot write: %s", path, strerror(errno ? errno : EIO));
        unlink(tmp);
        return LCE_EIO;
    }
    if (counts) memcpy(counts, c, sizeof c);
    return LCE_OK;
}
