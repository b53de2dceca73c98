/* api.c -- the public C API (include/lcebeam.h) over the modules: params (the scene),
 * split (the run; lce_split_run_ex without files, the history kept in memory), output
 * (the optional run folder), stability (the analysis and --find), fit (lcebeam fit, in
 * memory).  Nothing here prints or exits; every handle owns all it uses (no global
 * state), so handles in different threads are independent.  Messages are the command
 * line's (src/cli/main.c, main_stability.c, main_fit.c): the same calls with the same
 * texts.
 */
#include "lcebeam.h"

#include <math.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "api_impl.h"
#include "fit.h"
#include "keyref.h"
#include "lce_alloc.h"
#include "lce_error.h"
#include "lce_version.h"
#include "mesh.h"
#include "output.h"
#include "params.h"
#include "split.h"
#include "stability.h"

#define ERRLEN 2048
#define SUMLEN 65536
#define PI 3.14159265358979323846

/* lcebeam.h's codes are lce_error.h's */
_Static_assert((int)LCEBEAM_ENOMEM == (int)LCE_ENOMEM, "LCEBEAM_ENOMEM");
_Static_assert((int)LCEBEAM_EPARSE == (int)LCE_EPARSE, "LCEBEAM_EPARSE");
_Static_assert((int)LCEBEAM_ENEWTON == (int)LCE_ENEWTON, "LCEBEAM_ENEWTON");
_Static_assert((int)LCEBEAM_ENAN == (int)LCE_ENAN, "LCEBEAM_ENAN");
_Static_assert((int)LCEBEAM_ELAPACK == (int)LCE_ELAPACK, "LCEBEAM_ELAPACK");
_Static_assert((int)LCEBEAM_ESPLIT == (int)LCE_ESPLIT, "LCEBEAM_ESPLIT");
_Static_assert((int)LCEBEAM_EIO == (int)LCE_EIO, "LCEBEAM_EIO");
_Static_assert((int)LCEBEAM_EINTR == (int)LCE_EINTR, "LCEBEAM_EINTR");
_Static_assert((int)LCEBEAM_EDTMIN == (int)LCE_EDTMIN, "LCEBEAM_EDTMIN");
_Static_assert((int)LCEBEAM_EARG == (int)LCE_EARG, "LCEBEAM_EARG");
_Static_assert((int)LCEBEAM_EBUSY == (int)LCE_EBUSY, "LCEBEAM_EBUSY");
_Static_assert((int)LCEBEAM_EEXIST == (int)LCE_EEXIST, "LCEBEAM_EEXIST");

static void put_err(char *err, size_t errlen, const char *msg)
{
    if (err && errlen) snprintf(err, errlen, "%s", msg);
}

/* ---- version, codes, keys --------------------------------------------------------- */

const char *lcebeam_version(void) { return lce_version; }
const char *lcebeam_build(void) { return lce_build; }

int lcebeam_version_number(void)
{
    int a = 0, b = 0, c = 0;
    sscanf(lce_version, "%d.%d.%d", &a, &b, &c);
    return a * 10000 + b * 100 + c;
}

const char *lcebeam_strerror(int code)
{
    if (code == LCEBEAM_ESTATE) return "not in this state (the run has ended, or has started)";
    return lce_strerror(code);
}

long lcebeam_live_blocks(void) { return lce_alloc_live(); }

int lcebeam_nkeys(void) { return lce_params_nkeys(); }

int lcebeam_key_info(int i, lcebeam_key *info)
{
    lce_key_info k;
    if (!info || lce_params_key_info(i, &k) != LCE_OK) return LCEBEAM_EARG;
    info->name = k.name;
    info->unit = k.unit;
    info->doc = k.doc;
    info->group = k.group;
    info->kind = k.kind;
    info->words = k.kind == LCE_KEY_WORD ? k.words : NULL;
    info->def = k.def;
    info->def_word = k.kind == LCE_KEY_WORD ? k.words[(int)k.def] : NULL;
    info->lo = k.lo;
    info->hi = k.hi;
    info->lo_open = k.lo_open;
    return LCEBEAM_OK;
}

int lcebeam_key_find(const char *name)
{
    if (!name) return -1;
    for (int i = 0; i < lce_params_nkeys(); i++)
        if (!strcmp(lce_params_key(i), name)) return i;
    return -1;
}

const char *lcebeam_key_suggest(const char *name) { return name ? lce_params_suggest(name, strlen(name)) : NULL; }

int lcebeam_nscenes(void) { return lce_nscenes; }

const char *lcebeam_scene_builtin_name(int i) { return i >= 0 && i < lce_nscenes ? lce_scenes[i].name : NULL; }

/* ---- the scene -------------------------------------------------------------------- */

struct lcebeam_scene {
    lce_params p;
    lce_warnings w;
    char err[ERRLEN];
};

static lcebeam_scene *scene_alloc(void)
{
    lcebeam_scene *sc = lce_calloc(1, sizeof *sc);
    if (sc) lce_params_defaults(&sc->p);
    return sc;
}

int lcebeam_scene_new(lcebeam_scene **out, char *err, size_t errlen)
{
    if (!out) return LCEBEAM_EARG;
    *out = scene_alloc();
    if (!*out) { put_err(err, errlen, "out of memory"); return LCEBEAM_ENOMEM; }
    snprintf((*out)->p.name, sizeof (*out)->p.name, "scene");
    return LCEBEAM_OK;
}

static int scene_finish(lcebeam_scene *sc, int rc, const char *msg, lcebeam_scene **out, char *err, size_t errlen)
{
    if (rc != LCE_OK) {
        put_err(err, errlen, msg);
        lce_free(sc);
        return rc == LCE_ENOMEM ? LCEBEAM_ENOMEM : LCEBEAM_EPARSE;
    }
    *out = sc;
    return LCEBEAM_OK;
}

int lcebeam_scene_load(const char *path, lcebeam_scene **out, char *err, size_t errlen)
{
    if (!out) return LCEBEAM_EARG;
    *out = NULL;
    if (!path) { put_err(err, errlen, "scene: NULL path"); return LCEBEAM_EARG; }
    lcebeam_scene *sc = scene_alloc();
    if (!sc) { put_err(err, errlen, "out of memory"); return LCEBEAM_ENOMEM; }
    char msg[ERRLEN] = "";
    int rc = lce_params_read_file(&sc->p, path, msg, sizeof msg);
    return scene_finish(sc, rc, msg, out, err, errlen);
}

int lcebeam_scene_load_string(const char *name, const char *text, size_t len, lcebeam_scene **out, char *err,
                              size_t errlen)
{
    if (!out) return LCEBEAM_EARG;
    *out = NULL;
    if (!name || !text) { put_err(err, errlen, "scene: NULL name or text"); return LCEBEAM_EARG; }
    lcebeam_scene *sc = scene_alloc();
    if (!sc) { put_err(err, errlen, "out of memory"); return LCEBEAM_ENOMEM; }
    char msg[ERRLEN] = "";
    int rc = lce_params_read_buffer(&sc->p, name, text, len, msg, sizeof msg);
    return scene_finish(sc, rc, msg, out, err, errlen);
}

int lcebeam_scene_load_builtin(const char *name, lcebeam_scene **out, char *err, size_t errlen)
{
    if (!out) return LCEBEAM_EARG;
    *out = NULL;
    for (int i = 0; name && i < lce_nscenes; i++)
        if (!strcmp(lce_scenes[i].name, name))
            return lcebeam_scene_load_string(lce_scenes[i].path, lce_scenes[i].text, strlen(lce_scenes[i].text), out,
                                             err, errlen);
    if (err && errlen) {
        size_t o = (size_t)snprintf(err, errlen, "no shipped scene '%s' (shipped:", name ? name : "(null)");
        for (int i = 0; i < lce_nscenes && o < errlen; i++)
            o += (size_t)snprintf(err + o, errlen - o, " %s", lce_scenes[i].name);
        if (o < errlen) snprintf(err + o, errlen - o, ")");
    }
    return LCEBEAM_EPARSE;
}

int lcebeam_scene_copy(const lcebeam_scene *src, lcebeam_scene **out)
{
    if (!out) return LCEBEAM_EARG;
    *out = NULL;
    if (!src) return LCEBEAM_EARG;
    lcebeam_scene *sc = lce_calloc(1, sizeof *sc);
    if (!sc) return LCEBEAM_ENOMEM;
    sc->p = src->p;
    *out = sc;
    return LCEBEAM_OK;
}

void lcebeam_scene_free(lcebeam_scene *sc) { lce_free(sc); }

int lcebeam_scene_set(lcebeam_scene *sc, const char *key, const char *value)
{
    if (!sc) return LCEBEAM_EARG;
    sc->err[0] = '\0';
    if (!key || !value) { snprintf(sc->err, sizeof sc->err, "--set: NULL key or value"); return LCEBEAM_EARG; }
    char kv[4096];
    if ((size_t)snprintf(kv, sizeof kv, "%s=%s", key, value) >= sizeof kv) {
        snprintf(sc->err, sizeof sc->err, "--set: key=value longer than %zu bytes", sizeof kv - 1);
        return LCEBEAM_EPARSE;
    }
    lce_params q = sc->p;   /* the scene unchanged on failure */
    int rc = lce_params_set(&q, kv, sc->err, sizeof sc->err);
    if (rc != LCE_OK) return rc == LCE_ENOMEM ? LCEBEAM_ENOMEM : LCEBEAM_EPARSE;
    sc->p = q;
    return LCEBEAM_OK;
}

int lcebeam_scene_set_arg(lcebeam_scene *sc, const char *kv)
{
    if (!sc) return LCEBEAM_EARG;
    sc->err[0] = '\0';
    if (!kv) { snprintf(sc->err, sizeof sc->err, "--set: NULL key=value"); return LCEBEAM_EARG; }
    lce_params q = sc->p;   /* the scene unchanged on failure */
    int rc = lce_params_set(&q, kv, sc->err, sizeof sc->err);
    if (rc != LCE_OK) return rc == LCE_ENOMEM ? LCEBEAM_ENOMEM : LCEBEAM_EPARSE;
    sc->p = q;
    return LCEBEAM_OK;
}

int lcebeam_scene_key_line(const lcebeam_scene *sc, const char *key)
{
    int k = lcebeam_key_find(key);
    if (!sc || k < 0) return LCEBEAM_EARG;
    return sc->p.line_of[k] > 0 ? sc->p.line_of[k] : sc->p.line_of[k] < 0 ? -1 : 0;
}

int lcebeam_scene_set_real(lcebeam_scene *sc, const char *key, double value)
{
    if (!sc) return LCEBEAM_EARG;
    char v[64];
    int k = lcebeam_key_find(key);
    lce_key_info in;
    if (k >= 0 && lce_params_key_info(k, &in) == LCE_OK && in.kind == LCE_KEY_WORD) {
        int nw = 0;
        while (in.words[nw]) nw++;
        if (value == floor(value) && value >= 0 && value < nw) return lcebeam_scene_set(sc, key, in.words[(int)value]);
    }
    snprintf(v, sizeof v, "%.17g", value);
    return lcebeam_scene_set(sc, key, v);
}

int lcebeam_scene_get(const lcebeam_scene *sc, const char *key, char *buf, size_t len)
{
    if (!sc || !buf || !len) return LCEBEAM_EARG;
    int k = lcebeam_key_find(key);
    if (k < 0) return LCEBEAM_EARG;
    char v[64];
    lce_params_format(&sc->p, k, v, sizeof v);
    if (strlen(v) >= len) return LCEBEAM_EARG;
    memcpy(buf, v, strlen(v) + 1);
    return LCEBEAM_OK;
}

double lcebeam_scene_get_real(const lcebeam_scene *sc, const char *key)
{
    char v[64];
    if (lcebeam_scene_get(sc, key, v, sizeof v) != LCEBEAM_OK) return NAN;
    lce_key_info in;
    lce_params_key_info(lcebeam_key_find(key), &in);
    if (in.kind == LCE_KEY_WORD) {
        for (int i = 0; in.words[i]; i++)
            if (!strcmp(in.words[i], v)) return i;
        return NAN;
    }
    return strtod(v, NULL);
}

const char *lcebeam_scene_name(const lcebeam_scene *sc) { return sc ? sc->p.name : NULL; }

/* The checks load_scene (main.c) makes after the last --set. */
static int validate(const lce_params *p, char *err, size_t errlen)
{
    if (lce_params_validate(p, err, errlen) != LCE_OK) return LCEBEAM_EPARSE;
    int rc = lce_mesh_validate(p, err, errlen);   /* LCE_ENOMEM: no memory for its trial mesh */
    return rc == LCE_OK ? LCEBEAM_OK : rc == LCE_ENOMEM ? LCEBEAM_ENOMEM : LCEBEAM_EPARSE;
}

int lcebeam_scene_validate(lcebeam_scene *sc)
{
    if (!sc) return LCEBEAM_EARG;
    sc->err[0] = '\0';
    return validate(&sc->p, sc->err, sizeof sc->err);
}

int lcebeam_scene_nwarnings(lcebeam_scene *sc)
{
    if (!sc) return 0;
    lce_warn_init(&sc->w);
    lce_params_warnings(&sc->p, &sc->w);
    return sc->w.n;
}

const char *lcebeam_scene_warning(const lcebeam_scene *sc, int i)
{
    return sc && i >= 0 && i < sc->w.n ? sc->w.msg[i] : NULL;
}

/* As `lcebeam params` (main.c) says it: lce_split_choose on a scratch copy. */
int lcebeam_scene_discretization(lcebeam_scene *sc, char *buf, size_t len)
{
    if (!sc) return LCEBEAM_EARG;
    lce_params q;
    char chosen[512];
    lce_warn_init(&sc->w);
    int rc = lce_split_choose(&sc->p, &q, &sc->w, chosen, sizeof chosen);
    if (rc != LCE_OK) snprintf(chosen, sizeof chosen, "?");
    if (buf && len) snprintf(buf, len, "%s", chosen);
    return rc != LCE_OK ? (rc == LCE_ENOMEM ? LCEBEAM_ENOMEM : LCEBEAM_EPARSE) : sc->w.n;
}

const lce_params *lce_api_scene_params(const lcebeam_scene *sc) { return sc ? &sc->p : NULL; }

int lcebeam_scene_write(const lcebeam_scene *sc, char *buf, size_t len)
{
    if (!sc) return LCEBEAM_EARG;
    char tmp[16384];
    int n = lce_params_write(&sc->p, tmp, sizeof tmp);
    if (n < 0) return LCEBEAM_ENOMEM;
    if (buf && len) snprintf(buf, len, "%s", tmp);
    return n;
}

const char *lcebeam_scene_errmsg(const lcebeam_scene *sc) { return sc ? sc->err : "NULL scene"; }

/* ---- the run ------------------------------------------------------------------------ */

struct lcebeam_run {
    lce_params p;             /* the scene's copy: the solver keeps a pointer to it */
    lce_split *s;
    lce_out *out;             /* the run folder (lcebeam_run_set_output), or NULL */
    double *hist;             /* column-major: column j at hist + j cap */
    long cap, nrows, dropped;
    int ncols;
    char *sum;                /* SUMLEN bytes: the summary text */
    atomic_int cancel;
    lcebeam_row_fn row;
    void *row_ctx;
    lcebeam_progress_fn progress;
    void *progress_ctx;
    int started, done, status;
    time_t start;
    char err[ERRLEN];
};

void lcebeam_run_free(lcebeam_run *run)
{
    if (!run) return;
    lce_split_free(run->s);     /* first: it closes the tables of the folder it may hold open */
    lce_out_close(run->out);
    lce_free(run->hist);
    lce_free(run->sum);
    lce_free(run);
}

int lcebeam_run_new(const lcebeam_scene *sc, lcebeam_run **out, char *err, size_t errlen)
{
    if (!out) return LCEBEAM_EARG;
    *out = NULL;
    if (!sc) { put_err(err, errlen, "NULL scene"); return LCEBEAM_EARG; }
    lcebeam_run *run = lce_calloc(1, sizeof *run);
    if (!run) { put_err(err, errlen, "out of memory"); return LCEBEAM_ENOMEM; }
    run->p = sc->p;
    atomic_init(&run->cancel, 0);
    int rc = validate(&run->p, run->err, sizeof run->err);
    if (rc != LCEBEAM_OK) {
        put_err(err, errlen, run->err);
        lcebeam_run_free(run);
        return rc;
    }
    run->ncols = lce_split_history_ncol();
    run->s = lce_split_alloc(&run->p, &rc);
    if (run->s) {
        run->cap = lce_split_history_rows_max(lce_split_params(run->s));
        run->hist = lce_calloc((size_t)run->cap * (size_t)run->ncols, sizeof(double));
        run->sum = lce_calloc(SUMLEN, 1);
        if (!run->hist || !run->sum) rc = LCE_ENOMEM;
    }
    if (rc != LCE_OK) {
        if (err && errlen)
            snprintf(err, errlen, "cannot set up the solver for %s (%s)", run->p.file[0] ? run->p.file : run->p.name,
                     lce_strerror(rc));
        lcebeam_run_free(run);
        return rc == LCE_ENOMEM ? LCEBEAM_ENOMEM : LCEBEAM_EPARSE;
    }
    *out = run;
    return LCEBEAM_OK;
}

int lcebeam_run_set_row_fn(lcebeam_run *run, lcebeam_row_fn fn, void *ctx)
{
    if (!run) return LCEBEAM_EARG;
    run->row = fn;
    run->row_ctx = ctx;
    return LCEBEAM_OK;
}

int lcebeam_run_set_progress_fn(lcebeam_run *run, lcebeam_progress_fn fn, void *ctx)
{
    if (!run) return LCEBEAM_EARG;
    run->progress = fn;
    run->progress_ctx = ctx;
    return LCEBEAM_OK;
}

void lcebeam_run_cancel(lcebeam_run *run)
{
    if (run) atomic_store(&run->cancel, 1);
}

int lcebeam_run_set_output(lcebeam_run *run, const char *dir, int force)
{
    if (!run) return LCEBEAM_EARG;
    run->err[0] = '\0';
    if (run->started || run->out) {
        snprintf(run->err, sizeof run->err, "the output folder is set before the first step, once");
        return LCEBEAM_ESTATE;
    }
    if (!dir || !dir[0]) { snprintf(run->err, sizeof run->err, "--out: missing directory"); return LCEBEAM_EARG; }
    lce_out_opts oo = {force, NULL, NULL};
    return lce_out_open(&run->out, dir, &oo, run->err, sizeof run->err);
}

/* Each history row: into the columns, then to the caller's callback. */
static void on_row(void *ctx, const double *v, int n)
{
    lcebeam_run *run = ctx;
    if (run->nrows < run->cap) {
        for (int j = 0; j < n && j < run->ncols; j++) run->hist[(size_t)j * (size_t)run->cap + (size_t)run->nrows] = v[j];
        run->nrows++;
    } else {
        run->dropped++;   /* cannot happen: cap is lce_split_history_rows_max */
    }
    if (run->row && run->row(run->row_ctx, v, n) != 0) atomic_store(&run->cancel, 1);
}

/* The failure's message, as main.c's report() says it. */
static void run_message(lcebeam_run *run, int rc)
{
    const char *stage;
    double fail_t, fail_res;
    lce_split_failure(run->s, &stage, &fail_t, &fail_res);
    const char *label = run->p.file[0] ? run->p.file : run->p.name;
    if (rc == LCE_EINTR) {
        snprintf(run->err, sizeof run->err, "interrupted at t = %.6g s", lce_split_time(run->s));
    } else if (rc == LCE_EIO) {
        const char *why = run->out ? lce_out_error(run->out) : NULL;
        if (why) snprintf(run->err, sizeof run->err, "%s", why);
        else snprintf(run->err, sizeof run->err, "cannot write output in %s", run->out ? lce_out_dir(run->out) : "?");
    } else if (rc != LCE_OK) {
        char adv[320];
        lce_split_advice(run->s, adv, sizeof adv);
        snprintf(run->err, sizeof run->err,
                 "%s: step rejected down to dt_min at t = %.9g s: stage '%s' failed (%s, residual %.3g)%s%s", label,
                 fail_t, stage ? stage : "?", lce_strerror(rc), fail_res, adv[0] ? ": " : "", adv);
    }
}

/* The run folder's summary.tsv (the lines main.c's provenance writes that a library
 * call knows, then the solver's), and its commit. */
static int finish_output(lcebeam_run *run, int rc)
{
    char *buf = run->sum;
    struct tm tm;
    char when[32];
    gmtime_r(&run->start, &tm);
    strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", &tm);
    int n = snprintf(buf, SUMLEN, "run_id\t%s\nprogram\tlcebeam (library, lcebeam_run)\nversion\t%s\nbuild\t%s\n"
                     "start_utc\t%s\nscene\t%s\n", lce_out_run_id(run->out), lce_version, lce_build, when, run->p.name);
    int ok = rc == LCE_OK;
    char err[ERRLEN] = "";
    if (n < 0 || n >= SUMLEN || lce_split_summary(run->s, rc, buf + n, SUMLEN - (size_t)n) < 0 ||
        lce_out_finish(run->out, buf, ok, err, sizeof err) != LCE_OK) {
        if (ok) {
            snprintf(run->err, sizeof run->err, "%s", err[0] ? err : "cannot write summary.tsv");
            rc = LCE_EIO;
        }
    }
    lce_out_close(run->out);
    run->out = NULL;
    return rc;
}

int lcebeam_run_advance(lcebeam_run *run, double t)
{
    if (!run) return LCEBEAM_EARG;
    if (run->done) {
        snprintf(run->err, sizeof run->err, "the run has ended (at t = %.9g s, %s): make a new one",
                 lce_split_time(run->s), run->status == LCE_OK ? "complete" : lce_strerror(run->status));
        return LCEBEAM_ESTATE;
    }
    if (isnan(t)) { snprintf(run->err, sizeof run->err, "advance: t is NaN"); return LCEBEAM_EARG; }
    run->err[0] = '\0';
    if (!run->started) run->start = time(NULL);
    run->started = 1;
    lce_split_run_opts ro;
    memset(&ro, 0, sizeof ro);
    ro.out = run->out;
    ro.cancel = &run->cancel;
    ro.progress = run->progress;
    ro.ctx = run->progress_ctx;
    ro.row = on_row;
    ro.row_ctx = run;
    ro.t_until = t;
    int rc = lce_split_run_ex(run->s, &ro);
    const lce_params *p = lce_split_params(run->s);
    const double eps_t = 1e-9 * fmin(p->dt_out, p->dt);
    if (rc == LCE_OK && lce_split_time(run->s) < p->t_end - eps_t) return LCEBEAM_OK;
    run->done = 1;
    if (rc != LCE_OK) run_message(run, rc);
    if (run->out) rc = finish_output(run, rc);
    run->status = rc;
    return rc;
}

int lcebeam_run_solve(lcebeam_run *run) { return lcebeam_run_advance(run, INFINITY); }

double lcebeam_run_time(const lcebeam_run *run) { return run ? lce_split_time(run->s) : NAN; }
double lcebeam_run_t_end(const lcebeam_run *run) { return run ? lce_split_params(run->s)->t_end : NAN; }
int lcebeam_run_done(const lcebeam_run *run) { return run ? run->done : 0; }
int lcebeam_run_status(const lcebeam_run *run) { return run ? run->status : LCEBEAM_EARG; }

int lcebeam_run_ncols(const lcebeam_run *run) { return run ? run->ncols : 0; }

const char *lcebeam_run_column_name(const lcebeam_run *run, int j) { return run ? lce_split_history_col(j) : NULL; }

int lcebeam_run_column_index(const lcebeam_run *run, const char *name)
{
    if (!run || !name) return -1;
    for (int j = 0; j < run->ncols; j++)
        if (!strcmp(lce_split_history_col(j), name)) return j;
    return -1;
}

long lcebeam_run_nrows(const lcebeam_run *run) { return run ? run->nrows : 0; }

const double *lcebeam_run_column(lcebeam_run *run, const char *name, long *nrows)
{
    if (nrows) *nrows = 0;
    if (!run) return NULL;
    int j = lcebeam_run_column_index(run, name);
    if (j < 0) {
        snprintf(run->err, sizeof run->err, "no history column '%s'", name ? name : "(null)");
        return NULL;
    }
    if (nrows) *nrows = run->nrows;
    return run->hist + (size_t)j * (size_t)run->cap;
}

int lcebeam_run_copy_column(lcebeam_run *run, const char *name, double *buf, long cap, long *nrows)
{
    if (nrows) *nrows = 0;
    if (!run) return LCEBEAM_EARG;
    long n;
    const double *c = lcebeam_run_column(run, name, &n);
    if (!c) return LCEBEAM_EARG;
    if (!buf || cap < 0) { snprintf(run->err, sizeof run->err, "copy_column: NULL buffer"); return LCEBEAM_EARG; }
    if (n > cap) n = cap;
    memcpy(buf, c, (size_t)n * sizeof *buf);
    if (nrows) *nrows = n;
    return LCEBEAM_OK;
}

int lcebeam_run_summary(lcebeam_run *run, char *buf, size_t len)
{
    if (!run) return LCEBEAM_EARG;
    int n = lce_split_summary(run->s, run->status, run->sum, SUMLEN);
    if (n < 0 || n >= SUMLEN) return LCEBEAM_ENOMEM;
    if (buf && len) snprintf(buf, len, "%s", run->sum);
    return n;
}

int lcebeam_run_summary_get(lcebeam_run *run, const char *name, char *buf, size_t len)
{
    if (!run || !name || !buf || !len) return LCEBEAM_EARG;
    if (lcebeam_run_summary(run, NULL, 0) < 0) return LCEBEAM_ENOMEM;
    size_t nl = strlen(name);
    for (const char *line = run->sum; *line;) {
        const char *end = strchr(line, '\n');
        if (!end) end = line + strlen(line);
        if ((size_t)(end - line) > nl && !strncmp(line, name, nl) && line[nl] == '\t') {
            size_t vl = (size_t)(end - line) - nl - 1;
            if (vl >= len) return LCEBEAM_EARG;
            memcpy(buf, line + nl + 1, vl);
            buf[vl] = '\0';
            return LCEBEAM_OK;
        }
        line = *end ? end + 1 : end;
    }
    snprintf(run->err, sizeof run->err, "no summary value '%s'", name);
    return LCEBEAM_EARG;
}

double lcebeam_run_summary_real(lcebeam_run *run, const char *name)
{
    char v[1024], *end;
    if (lcebeam_run_summary_get(run, name, v, sizeof v) != LCEBEAM_OK) return NAN;
    double x = strtod(v, &end);
    return end == v || *end ? NAN : x;
}

int lcebeam_run_get_stats(const lcebeam_run *run, lcebeam_stats *st)
{
    if (!run || !st) return LCEBEAM_EARG;
    lce_split_stats s;
    lce_split_get_stats(run->s, &s);
    st->steps = s.steps;
    st->rejected_steps = s.rejected_steps;
    st->rejected_error = s.rejected_error;
    st->rejected_solver = s.rejected_solver;
    st->split_iters = s.split_iters;
    st->newton_iters = s.newton_iters;
    st->rod_calls = s.rod_calls;
    st->split_iters_max = s.split_iters_max;
    st->dt_min_used = s.dt_min_used;
    st->dt_max_used = s.dt_max_used;
    st->wall_s = s.wall_s;
    st->wall_photo_s = s.t_photo;
    st->wall_heat_s = s.t_heat;
    st->wall_rod_s = s.t_rod;
    st->wall_output_s = s.t_out;
    return LCEBEAM_OK;
}

int lcebeam_run_nwarnings(const lcebeam_run *run) { return run ? lce_split_warnings(run->s)->n : 0; }

const char *lcebeam_run_warning(const lcebeam_run *run, int i)
{
    if (!run) return NULL;
    const lce_warnings *w = lce_split_warnings(run->s);
    return i >= 0 && i < w->n ? w->msg[i] : NULL;
}

const char *lcebeam_run_errmsg(const lcebeam_run *run) { return run ? run->err : "NULL run"; }

/* ---- stability ---------------------------------------------------------------------- */

struct lcebeam_stability {
    lce_params p;             /* kept by pointer by st */
    lce_stab *st;
};

static const char *steady_name(int m)
{
    return m == LCE_STEADY_NEWTON ? "newton" : m == LCE_STEADY_CONTINUATION ? "newton with continuation in J"
         : m == LCE_STEADY_MARCH ? "time march of the split, then newton" : "none";
}

void lcebeam_stability_free(lcebeam_stability *a)
{
    if (!a) return;
    lce_stab_free(a->st);
    lce_free(a);
}

/* As main_stability.c's analyse(): the same calls, the same messages. */
int lcebeam_stability_new(const lcebeam_scene *sc, lcebeam_stability **out, char *err, size_t errlen)
{
    if (!out) return LCEBEAM_EARG;
    *out = NULL;
    if (!sc) { put_err(err, errlen, "NULL scene"); return LCEBEAM_EARG; }
    lcebeam_stability *a = lce_calloc(1, sizeof *a);
    if (!a) { put_err(err, errlen, "out of memory"); return LCEBEAM_ENOMEM; }
    char msg[ERRLEN] = "", chosen[1024] = "";
    int rc = validate(&sc->p, msg, sizeof msg), grow = 0;
    if (rc == LCE_OK && lce_stab_applies(&sc->p, msg, sizeof msg) != LCE_OK) rc = LCE_EPARSE;
    if (rc != LCE_OK) goto fail;
    /* the analysis' discretization from tol, as main_stability.c */
    rc = lce_stab_choose(&sc->p, &a->p, &grow, chosen, sizeof chosen);
    if (rc != LCE_OK) {
        snprintf(msg, sizeof msg, "%s: the analysis' discretization (%s): %s", sc->p.file, chosen, lce_strerror(rc));
        goto fail;
    }
    a->st = lce_stab_alloc(&a->p, &rc);
    if (!a->st) {
        snprintf(msg, sizeof msg, "cannot set up the analysis for %s (%s)", a->p.file, lce_strerror(rc));
        goto fail;
    }
    char m2[ERRLEN] = "";
    rc = lce_stab_steady(a->st, NULL, m2, sizeof m2);
    if (rc != LCE_OK) {
        if (rc == LCE_EPARSE) snprintf(msg, sizeof msg, "%s", m2);
        else snprintf(msg, sizeof msg, "%s: %s", a->p.file, m2);
        goto fail;
    }
    rc = lce_stab_linearize(a->st, m2, sizeof m2);
    if (rc == LCE_OK) rc = lce_stab_eigen(a->st, 1 << 30, 8);
    if (rc != LCE_OK) {
        snprintf(msg, sizeof msg, "%s", rc == LCE_EPARSE ? m2 : lce_strerror(rc));
        goto fail;
    }
    *out = a;
    return LCEBEAM_OK;
fail:
    put_err(err, errlen, msg);
    lcebeam_stability_free(a);
    return rc;
}

int lcebeam_stability_nmodes(const lcebeam_stability *a) { return a ? lce_stab_get_info(a->st)->n_modes : 0; }

int lcebeam_stability_mode(const lcebeam_stability *a, int i, lcebeam_mode *m)
{
    if (!a || !m || i < 0 || i >= lcebeam_stability_nmodes(a)) return LCEBEAM_EARG;
    const lce_stab_mode *md = lce_stab_modes(a->st) + i;
    m->sigma = md->re;
    m->omega = md->im;
    m->freq_Hz = md->im / (2.0 * PI);
    m->rod_mode = md->rod_mode;
    m->share_rod = md->share_rod;
    m->share_photo = md->share_photo;
    m->share_heat = md->share_heat;
    return LCEBEAM_OK;
}

int lcebeam_stability_steady(const lcebeam_stability *a, lcebeam_steady *s)
{
    if (!a || !s) return LCEBEAM_EARG;
    const lce_stab_info *in = lce_stab_get_info(a->st);
    s->steady_method = steady_name(in->steady_method);
    s->steady_iters = in->steady_iters;
    s->steady_residual = in->steady_residual;
    s->tip_x = in->tip_x;
    s->tip_y = in->tip_y;
    s->tip_theta = in->tip_theta;
    s->n_full = in->n_full;
    s->n_reduced = in->n_reduced;
    return LCEBEAM_OK;
}

const double *lcebeam_stability_rod_omega(const lcebeam_stability *a, int *n)
{
    if (n) *n = 0;
    if (!a) return NULL;
    int k;
    const double *w = lce_stab_rod_omega(a->st, &k);
    if (n) *n = k;
    return w;
}

struct lcebeam_find {
    lce_params pa;            /* the scene with the analysis' discretization */
    lce_stab_find_opts fo;
    lce_stab_find_result res;
};

void lcebeam_find_free(lcebeam_find *f) { lce_free(f); }

/* As main_stability.c's --find: the same checks, the same messages. */
int lcebeam_find_new(const lcebeam_scene *sc, const char *key, double lo, double hi, int all, int points,
                     lcebeam_find **out, char *err, size_t errlen)
{
    if (!out) return LCEBEAM_EARG;
    *out = NULL;
    if (!sc || !key) { put_err(err, errlen, "NULL scene or key"); return LCEBEAM_EARG; }
    char msg[ERRLEN] = "";
    if (strlen(key) >= sizeof ((lce_stab_find_opts *)0)->key || !key[0]) {
        snprintf(msg, sizeof msg, "--find: '%.64s=%g:%g' is not KEY=LO:HI", key, lo, hi);
        put_err(err, errlen, msg);
        return LCEBEAM_EPARSE;
    }
    if (!(lo < hi) || !isfinite(lo) || !isfinite(hi)) {
        snprintf(msg, sizeof msg, "--find: '%s=%g:%g': needs LO < HI", key, lo, hi);
        put_err(err, errlen, msg);
        return LCEBEAM_EPARSE;
    }
    if (points && (points < 3 || points > 128)) {
        snprintf(msg, sizeof msg, "--points: '%d' is not a count in 3..128", points);
        put_err(err, errlen, msg);
        return LCEBEAM_EPARSE;
    }
    int rc = validate(&sc->p, msg, sizeof msg);
    if (rc == LCE_OK && lce_stab_applies(&sc->p, msg, sizeof msg) != LCE_OK) rc = LCEBEAM_EPARSE;
    if (rc != LCE_OK) {
        put_err(err, errlen, msg);
        return rc;
    }
    lcebeam_find *f = lce_calloc(1, sizeof *f);
    if (!f) { put_err(err, errlen, "out of memory"); return LCEBEAM_ENOMEM; }
    char chosen[1024] = "";
    int grow = 0;
    rc = lce_stab_choose(&sc->p, &f->pa, &grow, chosen, sizeof chosen);
    if (rc != LCE_OK) {
        snprintf(msg, sizeof msg, "%s: the analysis' discretization (%s): %s", sc->p.file, chosen, lce_strerror(rc));
        put_err(err, errlen, msg);
        lce_free(f);
        return rc;
    }
    lce_stab_find_defaults(&f->fo);
    snprintf(f->fo.key, sizeof f->fo.key, "%s", key);
    f->fo.lo = lo;
    f->fo.hi = hi;
    f->fo.all = all != 0;
    if (points) f->fo.points = points;
    rc = lce_stab_find_err(&f->pa, &f->fo, grow, LCE_STAB_TOL_FACTOR * f->pa.tol, &f->res, msg, sizeof msg);
    if (rc != LCE_OK) {
        put_err(err, errlen, rc == LCE_EPARSE ? msg : lce_strerror(rc));
        lce_free(f);
        return rc;
    }
    *out = f;
    return LCEBEAM_OK;
}

int lcebeam_find_ncrossings(const lcebeam_find *f) { return f ? f->res.n_cross : 0; }

int lcebeam_find_crossing(const lcebeam_find *f, int i, lcebeam_crossing *c)
{
    if (!f || !c || i < 0 || i >= f->res.n_cross) return LCEBEAM_EARG;
    c->value = f->res.crit[i];
    c->freq_Hz = f->res.crit_freq[i];
    c->width = f->res.crit_width[i];
    c->refined = f->res.crit_refined[i];
    c->direction = f->res.crit_dir[i];
    c->err = f->res.crit_err[i];
    c->freq_err = f->res.crit_freq_err[i];
    c->fine = f->res.crit_fine[i];
    c->coarse = f->res.crit_coarse[i];
    c->freq_fine = f->res.freq_fine[i];
    c->freq_coarse = f->res.freq_coarse[i];
    c->n_s = f->res.crit_n_s[i];
    c->n_s_coarse = f->res.crit_n_s_coarse[i];
    return LCEBEAM_OK;
}

int lcebeam_find_npath(const lcebeam_find *f) { return f ? f->res.n_path : 0; }

int lcebeam_find_path(const lcebeam_find *f, int i, lcebeam_path_point *pt)
{
    if (!f || !pt || i < 0 || i >= f->res.n_path) return LCEBEAM_EARG;
    const lce_stab_point *p = &f->res.path[i];
    pt->value = p->key;
    pt->ok = p->ok;
    pt->sigma = p->ok ? p->lead.re : NAN;
    pt->freq_Hz = p->ok ? p->lead.im / (2.0 * PI) : NAN;
    pt->tip_x = p->ok ? p->tip_x : NAN;
    pt->tip_y = p->ok ? p->tip_y : NAN;
    return LCEBEAM_OK;
}

int lcebeam_find_nskipped(const lcebeam_find *f) { return f ? f->res.n_skipped : 0; }

const char *lcebeam_find_note(const lcebeam_find *f) { return f ? f->res.note : NULL; }

/* ---- fit (docs/fit.md) ---------------------------------------------------------------- */

struct lcebeam_fit {
    lce_fit_result r;         /* r.model freed at construction: its rows are in hist */
    int ncol, nrow;           /* the history's columns: t, then COL, _model, _resid, _sigma */
    double *hist;             /* column-major: column j at hist + j nrow */
    char name[1 + 4 * LCE_FIT_MAXCOL][48];
};

void lcebeam_fit_free(lcebeam_fit *f)
{
    if (!f) return;
    lce_free(f->hist);
    lce_free(f);
}

/* As main_fit.c's cmd_fit: the scene's checks, the keys, the data, the fit, in that order,
 * with the same messages; then fit_history.tsv's rows, in memory. */
int lcebeam_fit_new(const lcebeam_scene *sc, const char *data, int is_path, const char *keys, int jobs, int max_runs,
                    lcebeam_fit **out, char *err, size_t errlen)
{
    if (!out) return LCEBEAM_EARG;
    *out = NULL;
    if (!sc || !data || !keys) { put_err(err, errlen, "NULL scene, data or keys"); return LCEBEAM_EARG; }
    char msg[ERRLEN] = "";
    int rc = validate(&sc->p, msg, sizeof msg);
    if (rc != LCE_OK) { put_err(err, errlen, msg); return rc; }
    int key[LCE_FIT_MAXKEY], nkey = 0;
    if (lce_fit_keys(&sc->p, keys, key, &nkey, msg, sizeof msg) != LCE_OK) {
        put_err(err, errlen, msg);
        return LCEBEAM_EPARSE;
    }
    lce_fit_data d;
    rc = is_path ? lce_fit_data_read(&d, data, &sc->p, msg, sizeof msg)
                 : lce_fit_data_parse(&d, "data", data, strlen(data), &sc->p, msg, sizeof msg);
    if (rc != LCE_OK) { put_err(err, errlen, msg); return rc; }
    if (d.nobs <= nkey) {
        snprintf(msg, sizeof msg, "%s: %d values cannot determine %d keys", is_path ? data : "data", d.nobs, nkey);
        put_err(err, errlen, msg);
        lce_fit_data_free(&d);
        return LCEBEAM_EPARSE;
    }
    lcebeam_fit *f = lce_calloc(1, sizeof *f);
    if (f) {
        f->ncol = 1 + 4 * d.ncol;
        f->nrow = d.nrow;
        f->hist = lce_calloc((size_t)f->ncol * (size_t)d.nrow, sizeof *f->hist);
    }
    if (!f || !f->hist) {
        lcebeam_fit_free(f);
        lce_fit_data_free(&d);
        put_err(err, errlen, "out of memory");
        return LCEBEAM_ENOMEM;
    }
    lce_fit_opts fo = {jobs, max_runs, NULL};
    rc = lce_fit_run(&sc->p, &d, key, nkey, &fo, &f->r, msg, sizeof msg);
    if (rc != LCE_OK) {
        char m2[ERRLEN + 300];
        snprintf(m2, sizeof m2, "%s: %s", sc->p.file, msg);
        put_err(err, errlen, m2);
        lcebeam_fit_free(f);
        lce_fit_data_free(&d);
        return rc;
    }
    /* fit_history.tsv: t, then per column data, model, residual (data - model), sigma */
    static const char *const SUF[] = {"", "_model", "_resid", "_sigma"};
    snprintf(f->name[0], sizeof f->name[0], "t");
    for (int c = 0; c < d.ncol; c++)
        for (int j = 0; j < 4; j++)
            snprintf(f->name[1 + 4 * c + j], sizeof f->name[0], "%s%s", lce_split_history_col(d.col[c]), SUF[j]);
    const size_t n = (size_t)d.nrow;
    for (size_t i = 0; i < n; i++) {
        f->hist[i] = d.t[i];
        for (int c = 0; c < d.ncol; c++) {
            size_t ic = i * (size_t)d.ncol + (size_t)c;
            double y = d.y[ic], m = f->r.model[ic];
            f->hist[(size_t)(1 + 4 * c) * n + i] = y;
            f->hist[(size_t)(2 + 4 * c) * n + i] = m;
            f->hist[(size_t)(3 + 4 * c) * n + i] = y - m;
            f->hist[(size_t)(4 + 4 * c) * n + i] = d.has_sig[c] ? d.sig[ic] : f->r.sigma_col[c];
        }
    }
    lce_fit_result_free(&f->r);
    lce_fit_data_free(&d);
    *out = f;
    return LCEBEAM_OK;
}

int lcebeam_fit_nkeys(const lcebeam_fit *f) { return f ? f->r.nkey : 0; }

int lcebeam_fit_param(const lcebeam_fit *f, int k, lcebeam_fit_key *kr)
{
    if (!f || !kr || k < 0 || k >= f->r.nkey) return LCEBEAM_EARG;
    lce_key_info in;
    lce_params_key_info(f->r.key[k], &in);
    kr->name = in.name;
    kr->unit = in.unit;
    kr->log_scale = f->r.logs[k];
    kr->start = f->r.start[k];
    kr->value = f->r.value[k];
    kr->se = f->r.se[k];
    kr->lo95 = f->r.lo95[k];
    kr->hi95 = f->r.hi95[k];
    kr->at_bound = f->r.at_bound[k];
    return LCEBEAM_OK;
}

const double *lcebeam_fit_corr(const lcebeam_fit *f, int *nkey)
{
    if (nkey) *nkey = f ? f->r.nkey : 0;
    return f ? f->r.corr : NULL;
}

double lcebeam_fit_chi2(const lcebeam_fit *f) { return f ? f->r.chi2 : NAN; }
int lcebeam_fit_dof(const lcebeam_fit *f) { return f ? f->r.dof : 0; }
int lcebeam_fit_nobs(const lcebeam_fit *f) { return f ? f->r.nobs : 0; }
int lcebeam_fit_runs(const lcebeam_fit *f) { return f ? f->r.runs : 0; }
int lcebeam_fit_iters(const lcebeam_fit *f) { return f ? f->r.iters : 0; }
const char *lcebeam_fit_status(const lcebeam_fit *f) { return f ? lce_fit_status_word(f->r.status) : NULL; }
int lcebeam_fit_nwarnings(const lcebeam_fit *f) { return f ? f->r.warn.n : 0; }

const char *lcebeam_fit_warning(const lcebeam_fit *f, int i)
{
    return f && i >= 0 && i < f->r.warn.n ? f->r.warn.msg[i] : NULL;
}

int lcebeam_fit_ncols(const lcebeam_fit *f) { return f ? f->ncol : 0; }
long lcebeam_fit_nrows(const lcebeam_fit *f) { return f ? f->nrow : 0; }
const char *lcebeam_fit_column_name(const lcebeam_fit *f, int j) { return f && j >= 0 && j < f->ncol ? f->name[j] : NULL; }

const double *lcebeam_fit_column(const lcebeam_fit *f, const char *name, long *nrows)
{
    if (nrows) *nrows = 0;
    if (!f || !name) return NULL;
    for (int j = 0; j < f->ncol; j++)
        if (!strcmp(f->name[j], name)) {
            if (nrows) *nrows = f->nrow;
            return f->hist + (size_t)j * (size_t)f->nrow;
        }
    return NULL;
}
