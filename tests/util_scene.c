/* util_scene.c -- see util_scene.h. */
#include "util_scene.h"

#include <check.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "light.h"

char tmpdir[256];

void load(lce_params *p, const char *scene)
{
    char err[512], path[256];
    snprintf(path, sizeof path, "data/%s.scene", scene);
    lce_params_defaults(p);
    ck_assert_msg(lce_params_read_file(p, path, err, sizeof err) == LCE_OK, "%s", err);
}

void set(lce_params *p, const char *kv)
{
    char err[512];
    ck_assert_msg(lce_params_set(p, kv, err, sizeof err) == LCE_OK, "%s", err);
    ck_assert_msg(lce_params_validate(p, err, sizeof err) == LCE_OK, "%s", err);
}

int run_to(lce_split *s, double t_end, probe_fn probe, void *ctx)
{
    const lce_params *p = s->p;
    int restart = 1;
    double t_sw = lce_light_next_switch(p, 0.0);
    while (s->t < t_end - 1e-12) {
        double h = fmin(p->dt, fmin(t_end, t_sw) - s->t);
        int rc = lce_split_step(s, h, restart);
        if (rc != LCE_OK) return rc;
        lce_split_accept(s, h);
        restart = 0;
        if (s->t >= t_sw - 1e-12) {
            restart = 1;
            t_sw = lce_light_next_switch(p, t_sw + 1e-12);
        }
        if (probe) probe(s, ctx);
    }
    return LCE_OK;
}

int run_into(lce_split *s, const char *dir, volatile sig_atomic_t *stop)
{
    char err[4096];
    static char summary[65536];
    lce_out *o = NULL;
    lce_out_opts oo = {1, NULL, NULL};
    ck_assert_msg(lce_out_open(&o, dir, &oo, err, sizeof err) == LCE_OK, "%s", err);
    int rc = lce_split_run(s, o, stop, NULL, NULL);
    ck_assert_int_ge(lce_split_summary(s, rc, summary, sizeof summary), 0);
    int fr = lce_out_finish(o, summary, rc == LCE_OK, err, sizeof err);
    lce_out_close(o);
    ck_assert_msg(fr == LCE_OK, "%s", err);
    return rc;
}

void mk_tmp(void)
{
    snprintf(tmpdir, sizeof tmpdir, "/tmp/lce_test_XXXXXX");
    ck_assert_ptr_nonnull(mkdtemp(tmpdir));
}

void rm_tmp(void)
{
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    ck_assert_int_eq(system(cmd), 0);
}

int exists(const char *dir, const char *name)
{
    char path[512];
    struct stat st;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    return stat(path, &st) == 0;
}

char *read_all(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    if (!f) { *n = 0; return NULL; }
    size_t cap = 1 << 16, len = 0, r;
    char *buf = malloc(cap);
    ck_assert_ptr_nonnull(buf);
    while ((r = fread(buf + len, 1, cap - len - 1, f)) > 0) {
        len += r;
        if (cap - len - 1 == 0) {
            cap *= 2;
            buf = realloc(buf, cap);
            ck_assert_ptr_nonnull(buf);
        }
    }
    fclose(f);
    buf[len] = '\0';
    *n = len;
    return buf;
}

void bin_setup(char *bin, char *root, char *tmp, const char *suite)
{
    if (!getcwd(root, PATH_MAX)) ck_abort_msg("getcwd: %s", strerror(errno));
    const char *b = getenv("LCE_BIN");
    if (!b || !*b) b = "bin/lcebeam";
    if (access(b, X_OK) != 0 && strcmp(b, "bin/lcebeam") == 0) {
        if (system("make bin/lcebeam >/dev/null 2>&1") != 0) fprintf(stderr, "make bin/lcebeam failed\n");
    }
    if (b[0] == '/') snprintf(bin, PATH_MAX, "%s", b);
    else if ((size_t)snprintf(bin, PATH_MAX, "%s/%s", root, b) >= PATH_MAX) ck_abort_msg("path too long");
    snprintf(tmp, PATH_MAX, "/tmp/lce_test_%s.XXXXXX", suite);
    if (!mkdtemp(tmp)) ck_abort_msg("mkdtemp: %s", strerror(errno));
}

void bin_teardown(const char *tmp)
{
    char cmd[PATH_MAX + 32];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmp);
    if (system(cmd) != 0) fprintf(stderr, "could not remove %s\n", tmp);
}

pid_t bin_spawn(const char *bin, const char *cwd, const char *const *args, const char *out,
                const char *err)
{
    char *av[64];
    int n = 0;
    av[n++] = (char *)(uintptr_t)bin;
    for (int i = 0; args[i] && n < 63; i++) av[n++] = (char *)(uintptr_t)args[i];
    av[n] = NULL;
    fflush(NULL);
    pid_t pid = fork();
    ck_assert_int_ge(pid, 0);
    if (pid == 0) {
        int fo = open(out, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        int fe = open(err, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        int fi = open("/dev/null", O_RDONLY);
        if (fo < 0 || fe < 0 || fi < 0) _exit(126);
        dup2(fi, 0);
        dup2(fo, 1);
        dup2(fe, 2);
        if (chdir(cwd) != 0) _exit(126);
        signal(SIGINT, SIG_DFL);
        execv(bin, av);
        _exit(127);
    }
    return pid;
}

int bin_wait(pid_t pid)
{
    int ws;
    ck_assert_int_eq(waitpid(pid, &ws, 0), pid);
    return WIFEXITED(ws) ? WEXITSTATUS(ws) : 128 + WTERMSIG(ws);
}

void read_table(const char *dir, const char *name, table_t *t)
{
    char path[512], line[8192];
    snprintf(path, sizeof path, "%s/%s.tsv", dir, name);
    FILE *f = fopen(path, "r");
    ck_assert_msg(f != NULL, "cannot open %s", path);
    t->n = t->nc = 0;
    while (fgets(line, sizeof line, f)) {
        char *save = NULL, *tok;
        if (line[0] == '#') {   /* line 1: the column names; line 2: the run id */
            if (t->nc == 0)
                for (tok = strtok_r(line + 2, "\t\n", &save); tok && t->nc < TAB_COLS;
                     tok = strtok_r(NULL, "\t\n", &save))
                    snprintf(t->name[t->nc++], sizeof t->name[0], "%s", tok);
            continue;
        }
        ck_assert_int_lt(t->n, TAB_ROWS);
        int c = 0;
        for (tok = strtok_r(line, "\t\n", &save); tok && c < t->nc; tok = strtok_r(NULL, "\t\n", &save))
            t->v[t->n][c++] = strtod(tok, NULL);
        ck_assert_int_eq(c, t->nc);
        t->n++;
    }
    fclose(f);
}

int table_col(const table_t *t, const char *name)
{
    for (int c = 0; c < t->nc; c++)
        if (!strcmp(t->name[c], name)) return c;
    ck_abort_msg("no column %s", name);
    return -1;
}
