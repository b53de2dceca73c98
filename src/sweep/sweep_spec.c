/* sweep_spec.c -- the sweep specification: parser, grid, canonical text, the scene it
 * names, and the parameters of each point (syntax and rules in sweep.h). */
#include "sweep.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "lce_alloc.h"
#include "mesh.h"

#define MAX_SPEC_BYTES (16L << 20)
#define MAX_ITEM 200          /* bytes of one value (the scene table takes 127) */

/* "SPEC:LINE: key 'k': reason" (or "SPEC:LINE: reason" without a key). */
static int fail(const lce_sweep_spec *s, int line, const char *key, size_t klen, char *err,
                size_t errlen, const char *fmt, ...)
{
    char q[200], reason[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(reason, sizeof reason, fmt, ap);
    va_end(ap);
    if (!err || !errlen) return LCE_EPARSE;
    if (key) {
        lce_params_quote(q, sizeof q, key, klen);
        snprintf(err, errlen, "%s:%d: key '%s': %s", s->file, line, q, reason);
    } else {
        snprintf(err, errlen, "%s:%d: %s", s->file, line, reason);
    }
    return LCE_EPARSE;
}

static int is_space(char c) { return c == ' ' || c == '\t'; }

static void trim(const char **a, const char **b)
{
    while (*a < *b && is_space(**a)) (*a)++;
    while (*b > *a && is_space((*b)[-1])) (*b)--;
}

/* A decimal, finite double filling [a, b) exactly. */
static int parse_real(const char *a, const char *b, double *v)
{
    char buf[MAX_ITEM + 1];
    trim(&a, &b);
    size_t n = (size_t)(b - a);
    if (n == 0 || n > MAX_ITEM) return 0;
    memcpy(buf, a, n);
    buf[n] = '\0';
    const char *d = buf + (buf[0] == '+' || buf[0] == '-');
    if (d[0] == '0' && (d[1] == 'x' || d[1] == 'X')) return 0;
    char *end;
    errno = 0;
    *v = strtod(buf, &end);
    return end != buf && !*end && errno != ERANGE && isfinite(*v);
}

/* lin(a, b, n) / log(a, b, n): text [p, e) after the word.  LCE_OK or an error. */
static int parse_range(lce_sweep_spec *s, lce_sweep_line *l, const char *p, const char *e,
                       char *err, size_t errlen)
{
    const char *kind = l->kind == LCE_AX_LIN ? "lin" : "log";
    while (p < e && is_space(*p)) p++;
    if (p == e || *p != '(' || e[-1] != ')')
        return fail(s, l->line, l->key, strlen(l->key), err, errlen, "expected %s(a, b, n)", kind);
    const char *c1 = memchr(p + 1, ',', (size_t)(e - p - 1));
    const char *c2 = c1 ? memchr(c1 + 1, ',', (size_t)(e - c1 - 1)) : NULL;
    if (!c1 || !c2 || memchr(c2 + 1, ',', (size_t)(e - c2 - 1)) || memchr(p + 1, '(', (size_t)(e - p - 1)))
        return fail(s, l->line, l->key, strlen(l->key), err, errlen,
                    "expected %s(a, b, n): three numbers separated by commas", kind);
    double cnt;
    if (!parse_real(p + 1, c1, &l->a) || !parse_real(c1 + 1, c2, &l->b))
        return fail(s, l->line, l->key, strlen(l->key), err, errlen, "%s(a, b, n): a and b must be finite decimal numbers", kind);
    if (!parse_real(c2 + 1, e - 1, &cnt) || cnt != floor(cnt) || memchr(c2 + 1, '.', (size_t)(e - c2 - 2)) ||
        memchr(c2 + 1, 'e', (size_t)(e - c2 - 2)) || memchr(c2 + 1, 'E', (size_t)(e - c2 - 2)))
        return fail(s, l->line, l->key, strlen(l->key), err, errlen, "%s(a, b, n): the count n must be a whole number", kind);
    if (cnt < 1)
        return fail(s, l->line, l->key, strlen(l->key), err, errlen, "%s(a, b, n): count %.0f gives an empty axis", kind, cnt);
    if (cnt > (double)LCE_SWEEP_MAX_POINTS)
        return fail(s, l->line, l->key, strlen(l->key), err, errlen, "%s(a, b, n): count %.0f is more than %ld", kind, cnt,
                    LCE_SWEEP_MAX_POINTS);
    if (l->kind == LCE_AX_LOG && !(l->a > 0 && l->b > 0))
        return fail(s, l->line, l->key, strlen(l->key), err, errlen, "log(a, b, n) needs a > 0 and b > 0");
    l->n = (long)cnt;
    return LCE_OK;
}

/* A list "v1, v2, ..." (one item = a fixed value) in [p, e). */
static int parse_list(lce_sweep_spec *s, lce_sweep_line *l, const char *p, const char *e,
                      char *err, size_t errlen)
{
    long n = 1;
    for (const char *c = p; c < e; c++) n += *c == ',';
    l->items = lce_calloc((size_t)(e - p) + 1, 1);
    l->off = lce_calloc((size_t)n, sizeof *l->off);
    if (!l->items || !l->off) {
        snprintf(err, errlen, "%s:%d: out of memory", s->file, l->line);
        return LCE_ENOMEM;
    }
    size_t o = 0;
    const char *a = p;
    for (long j = 0; j < n; j++) {
        const char *b = memchr(a, ',', (size_t)(e - a));
        if (!b) b = e;
        const char *ia = a, *ib = b;
        trim(&ia, &ib);
        size_t len = (size_t)(ib - ia);
        if (len == 0 && n == 1) return fail(s, l->line, l->key, strlen(l->key), err, errlen, "missing value");
        if (len == 0) return fail(s, l->line, l->key, strlen(l->key), err, errlen, "empty list item %ld", j + 1);
        if (len > MAX_ITEM)
            return fail(s, l->line, l->key, strlen(l->key), err, errlen, "value %ld longer than %d bytes", j + 1, MAX_ITEM);
        for (const char *c = ia; c < ib; c++) {
            if (is_space(*c))
                return fail(s, l->line, l->key, strlen(l->key), err, errlen,
                            "space inside value %ld (list items are separated by commas)", j + 1);
            if (*c == '(' || *c == ')' || *c == '=')
                return fail(s, l->line, l->key, strlen(l->key), err, errlen,
                            "'%c' in value %ld (ranges are lin(a, b, n) and log(a, b, n))", *c, j + 1);
        }
        l->off[j] = o;
        memcpy(l->items + o, ia, len);
        o += len + 1;
        a = b + 1;
    }
    l->n = n;
    l->kind = n > 1 ? LCE_AX_LIST : LCE_AX_FIXED;
    return LCE_OK;
}

static int known_key(const char *k, size_t len)
{
    for (int i = 0; i < lce_params_nkeys(); i++)
        if (strlen(lce_params_key(i)) == len && !memcmp(lce_params_key(i), k, len)) return 1;
    return 0;
}

/* The scene table's own "unknown key" message (with its suggestions, if any). */
static int unknown_key(const lce_sweep_spec *s, int line, const char *k, size_t len, char *err,
                       size_t errlen)
{
    static const char pre[] = "--set: ";
    char kv[128], e2[400];
    lce_params tmp;
    lce_params_defaults(&tmp);
    snprintf(kv, sizeof kv, "%.*s=0", (int)(len < 100 ? len : 100), k);
    if (lce_params_set(&tmp, kv, e2, sizeof e2) == LCE_OK || strncmp(e2, pre, sizeof pre - 1))
        return fail(s, line, k, len, err, errlen, "unknown key");
    snprintf(err, errlen, "%s:%d: %s", s->file, line, e2 + sizeof pre - 1);
    return LCE_EPARSE;
}

/* The sweep's own key `keep = WORD, ...`: the files of a complete point kept beside its
 * summary (sweep.h).  Not an axis: the words are one setting for every point. */
static const char *const KEEP_WORDS[] = {"history", "shapes", "checkpoint"};

static int parse_keep(lce_sweep_spec *s, int line, const char *va, const char *vb, char *err, size_t errlen)
{
    if (s->keep_line) return fail(s, line, "keep", 4, err, errlen, "duplicate key (first set on line %d)", s->keep_line);
    int keep = 0;
    while (va < vb) {
        const char *e = memchr(va, ',', (size_t)(vb - va)), *a = va, *b = e ? e : vb;
        trim(&a, &b);
        size_t n = (size_t)(b - a);
        int bit = -1;
        for (int k = 0; k < 3; k++)
            if (n == strlen(KEEP_WORDS[k]) && !memcmp(a, KEEP_WORDS[k], n)) bit = 1 << k;
        if (n == 3 && !memcmp(a, "all", 3)) bit = LCE_KEEP_ALL;
        if (n == 7 && !memcmp(a, "summary", 7)) bit = 0;
        if (bit < 0)
            return fail(s, line, "keep", 4, err, errlen, "'%.*s' is not one of summary, history, shapes, checkpoint, all",
                        (int)(n < 60 ? n : 60), a);
        keep |= bit;
        va = e ? e + 1 : vb;
    }
    s->keep = keep;
    s->keep_line = line;
    return LCE_OK;
}

/* One line "key = value" (comment removed). 1 blank, LCE_OK, or an error. */
static int parse_line(lce_sweep_spec *s, const char *p, size_t len, int line, char *err,
                      size_t errlen)
{
    const char *a = p, *b = p + len;
    trim(&a, &b);
    if (a == b) return 1;
    const char *eq = memchr(a, '=', (size_t)(b - a));
    if (!eq) return fail(s, line, NULL, 0, err, errlen, "missing '=' (expected 'key = value')");
    const char *ka = a, *kb = eq, *va = eq + 1, *vb = b;
    trim(&ka, &kb);
    trim(&va, &vb);
    size_t kl = (size_t)(kb - ka);
    if (kl == 0) return fail(s, line, NULL, 0, err, errlen, "missing key name before '='");
    for (const char *c = ka; c < kb; c++)
        if (!((*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') || (*c >= '0' && *c <= '9') || *c == '_'))
            return fail(s, line, ka, kl, err, errlen, "unknown key (bad character in key name)");
    if (memchr(va, '=', (size_t)(vb - va))) return fail(s, line, ka, kl, err, errlen, "more than one '=' on the line");
    if (va == vb) return fail(s, line, ka, kl, err, errlen, "missing value");
    if (kl == 5 && !memcmp(ka, "scene", 5)) {
        if (s->scene_line) return fail(s, line, ka, kl, err, errlen, "duplicate key (first set on line %d)", s->scene_line);
        if (memchr(va, ',', (size_t)(vb - va))) return fail(s, line, ka, kl, err, errlen, "one scene per sweep (a list is not allowed)");
        if ((size_t)(vb - va) >= sizeof s->scene) return fail(s, line, ka, kl, err, errlen, "longer than %zu bytes", sizeof s->scene - 1);
        memcpy(s->scene, va, (size_t)(vb - va));
        s->scene[vb - va] = '\0';
        s->scene_line = line;
        return LCE_OK;
    }
    if (kl == 4 && !memcmp(ka, "keep", 4)) return parse_keep(s, line, va, vb, err, errlen);
    if (!known_key(ka, kl)) return unknown_key(s, line, ka, kl, err, errlen);
    for (int k = 0; k < s->n_lines; k++)
        if (strlen(s->line[k].key) == kl && !memcmp(s->line[k].key, ka, kl))
            return fail(s, line, ka, kl, err, errlen, "duplicate key (first set on line %d)", s->line[k].line);
    lce_sweep_line *l = &s->line[s->n_lines++];
    memcpy(l->key, ka, kl);
    l->key[kl] = '\0';
    l->line = line;
    size_t vl = (size_t)(vb - va);
    if (vl >= 3 && (!memcmp(va, "lin", 3) || !memcmp(va, "log", 3))) {
        const char *q = va + 3;
        while (q < vb && is_space(*q)) q++;
        if (q < vb && *q == '(') {
            l->kind = va[1] == 'i' ? LCE_AX_LIN : LCE_AX_LOG;
            return parse_range(s, l, va + 3, vb, err, errlen);
        }
    }
    return parse_list(s, l, va, vb, err, errlen);
}

void lce_sweep_spec_free(lce_sweep_spec *s)
{
    if (!s) return;
    for (int k = 0; k < s->n_lines; k++) {
        lce_free(s->line[k].items);
        lce_free(s->line[k].off);
    }
    lce_free(s);
}

int lce_sweep_spec_parse(const char *name, const char *buf, size_t len, lce_sweep_spec **out,
                         char *err, size_t errlen)
{
    *out = NULL;
    lce_sweep_spec *s = lce_calloc(1, sizeof *s);
    if (!s) {
        snprintf(err, errlen, "%s: out of memory", name);
        return LCE_ENOMEM;
    }
    if (strlen(name) >= sizeof s->file) {
        snprintf(err, errlen, "%.200s...: cannot open: path longer than %zu bytes", name, sizeof s->file - 1);
        lce_free(s);
        return LCE_EPARSE;
    }
    snprintf(s->file, sizeof s->file, "%s", name);
    size_t pos = len >= 3 && !memcmp(buf, "\xEF\xBB\xBF", 3) ? 3 : 0;
    int line = 0, rc = LCE_OK;
    while (pos < len && rc >= 0) {
        line++;
        const char *nl = memchr(buf + pos, '\n', len - pos);
        size_t end = nl ? (size_t)(nl - buf) : len, l = end - pos;
        const char *p = buf + pos;
        if (l > 0 && p[l - 1] == '\r') l--;
        for (size_t i = 0; i < l && rc >= 0; i++)
            if ((unsigned char)p[i] < 32 && p[i] != '\t')
                rc = fail(s, line, NULL, 0, err, errlen, "control character 0x%02x in the line", (unsigned char)p[i]);
        const char *hash = memchr(p, '#', l);
        if (hash) l = (size_t)(hash - p);
        if (rc >= 0 && s->n_lines == LCE_PARAMS_MAXKEYS && memchr(p, '=', l))
            rc = fail(s, line, NULL, 0, err, errlen, "more than %d keys", LCE_PARAMS_MAXKEYS);
        if (rc >= 0) rc = parse_line(s, p, l, line, err, errlen);
        pos = end + 1;
    }
    if (rc >= 0 && !s->scene_line) {
        snprintf(err, errlen, "%s: no 'scene = NAME' line (the scene the sweep varies)", name);
        rc = LCE_EPARSE;
    }
    if (rc < 0) {
        lce_sweep_spec_free(s);
        return rc;
    }
    s->n_points = 1;
    for (int k = 0; k < s->n_lines; k++) s->n_points *= (double)s->line[k].n;
    *out = s;
    return LCE_OK;
}

int lce_sweep_spec_read(const char *path, lce_sweep_spec **out, char *err, size_t errlen)
{
    *out = NULL;
    struct stat st;
    if (stat(path, &st) != 0 || S_ISDIR(st.st_mode)) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(S_ISDIR(st.st_mode) ? EISDIR : errno));
        return LCE_EPARSE;
    }
    if (st.st_size > MAX_SPEC_BYTES) {
        snprintf(err, errlen, "%s: cannot read: larger than %ld bytes", path, MAX_SPEC_BYTES);
        return LCE_EPARSE;
    }
    FILE *f = fopen(path, "rb");
    if (!f) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return LCE_EPARSE;
    }
    char *buf = lce_calloc((size_t)st.st_size + 1, 1);
    if (!buf) {
        fclose(f);
        snprintf(err, errlen, "%s: cannot read: out of memory", path);
        return LCE_ENOMEM;
    }
    size_t n = fread(buf, 1, (size_t)st.st_size, f);
    int bad = ferror(f);
    fclose(f);
    int rc = bad ? LCE_EPARSE : lce_sweep_spec_parse(path, buf, n, out, err, errlen);
    if (bad) snprintf(err, errlen, "%s: cannot read: %s", path, strerror(EIO));
    lce_free(buf);
    return rc;
}

long lce_sweep_line_count(const lce_sweep_line *l) { return l->n; }

int lce_sweep_line_is_axis(const lce_sweep_line *l) { return l->kind != LCE_AX_FIXED; }

/* The shortest %.Ng (N <= 17) that reads back to v; whole numbers below 1e15 as such. */
static int shortest(double v, char *buf, size_t len)
{
    if (v == floor(v) && fabs(v) < 1e15) return snprintf(buf, len, "%.0f", v);
    int n = 0;
    for (int prec = 1; prec <= 17; prec++) {
        n = snprintf(buf, len, "%.*g", prec, v);
        if (n < 0 || (size_t)n >= len) return -1;
        if (strtod(buf, NULL) == v) break;
    }
    return n;
}

int lce_sweep_line_value(const lce_sweep_line *l, long j, char *buf, size_t len)
{
    if (j < 0 || j >= l->n) return -1;
    if (l->kind == LCE_AX_FIXED || l->kind == LCE_AX_LIST) return snprintf(buf, len, "%s", l->items + l->off[j]);
    double v;
    if (l->n == 1 || j == 0) v = l->a;
    else if (j == l->n - 1) v = l->b;
    else if (l->kind == LCE_AX_LIN) v = l->a + (l->b - l->a) * (double)j / (double)(l->n - 1);
    else v = exp(log(l->a) + (log(l->b) - log(l->a)) * (double)j / (double)(l->n - 1));
    return shortest(v, buf, len);
}

long lce_sweep_coord(const lce_sweep_spec *s, long i, int k)
{
    long stride = 1;
    for (int m = s->n_lines - 1; m > k; m--) stride *= s->line[m].n;
    return (i / stride) % s->line[k].n;
}

int lce_sweep_spec_write(const lce_sweep_spec *s, const char *scene, char *buf, size_t len)
{
    size_t o = 0;
    char a[40], b[40];
#define PUT(...) do { int n_ = snprintf(o < len ? buf + o : NULL, o < len ? len - o : 0, __VA_ARGS__); \
                      o += n_ > 0 ? (size_t)n_ : 0; } while (0)
    PUT("scene = %s\n", scene);
    if (s->keep) { /* only when asked: a folder made before the key reads back the same */
        PUT("keep = ");
        for (int k = 0, first = 1; k < 3; k++)
            if (s->keep & (1 << k)) { PUT("%s%s", first ? "" : ", ", KEEP_WORDS[k]); first = 0; }
        PUT("\n");
    }
    for (int k = 0; k < s->n_lines; k++) {
        const lce_sweep_line *l = &s->line[k];
        PUT("%s = ", l->key);
        if (l->kind == LCE_AX_LIN || l->kind == LCE_AX_LOG) {
            shortest(l->a, a, sizeof a);
            shortest(l->b, b, sizeof b);
            PUT("%s(%s, %s, %ld)\n", l->kind == LCE_AX_LIN ? "lin" : "log", a, b, l->n);
        } else {
            for (long j = 0; j < l->n; j++) PUT("%s%s", j ? ", " : "", l->items + l->off[j]);
            PUT("\n");
        }
    }
#undef PUT
    return o > (size_t)INT_MAX ? -1 : (int)o;
}

static int is_file(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0 && S_ISREG(st.st_mode);
}

int lce_sweep_scene_path(const lce_sweep_spec *s, char *path, size_t len, char *err, size_t errlen)
{
    char dir[256];
    const char *slash = strrchr(s->file, '/');
    if (slash) snprintf(dir, sizeof dir, "%.*s", (int)(slash - s->file), s->file);
    else snprintf(dir, sizeof dir, ".");
    if (slash == s->file) snprintf(dir, sizeof dir, "/");
    size_t n = strlen(s->scene);
    int is_path = strchr(s->scene, '/') || (n > 6 && !strcmp(s->scene + n - 6, ".scene"));
    char a[600], b[600];
    if (is_path) {
        if (s->scene[0] == '/') snprintf(a, sizeof a, "%s", s->scene);
        else snprintf(a, sizeof a, "%s/%s", dir, s->scene);
        if (is_file(a) && strlen(a) < len) { snprintf(path, len, "%s", a); return LCE_OK; }
        return fail(s, s->scene_line, "scene", 5, err, errlen, "cannot open '%s': %s", a,
                    strlen(a) >= len ? "path too long" : "no such file");
    }
    snprintf(a, sizeof a, "%s/%s.scene", dir, s->scene);
    snprintf(b, sizeof b, "data/%s.scene", s->scene);
    if (is_file(a) && strlen(a) < len) { snprintf(path, len, "%s", a); return LCE_OK; }
    if (is_file(b) && strlen(b) < len) { snprintf(path, len, "%s", b); return LCE_OK; }
    return fail(s, s->scene_line, "scene", 5, err, errlen, "no scene '%s' (tried %s and %s)", s->scene, a, b);
}

/* " (point I: k=v, ...)" naming the axis values of point i. */
static void point_text(const lce_sweep_spec *s, long i, char *buf, size_t len)
{
    size_t o = (size_t)snprintf(buf, len, " (point %ld", i);
    int first = 1;
    for (int k = 0; k < s->n_lines && o < len; k++) {
        if (!lce_sweep_line_is_axis(&s->line[k])) continue;
        char v[64];
        lce_sweep_line_value(&s->line[k], lce_sweep_coord(s, i, k), v, sizeof v);
        o += (size_t)snprintf(buf + o, len - o, "%s%s=%s", first ? ": " : ", ", s->line[k].key, v);
        first = 0;
    }
    if (o < len) snprintf(buf + o, len - o, ")");
}

/* An error of the scene module for point i, as a spec error: "--set: key 'k': why"
 * becomes "SPEC:LINE: key 'k': why"; others (naming the scene file) are kept; the
 * point's values are appended. */
static int point_fail(const lce_sweep_spec *s, long i, const char *e2, char *err, size_t errlen)
{
    static const char pre[] = "--set: key '";
    char where[300] = "", pt[300];
    point_text(s, i, pt, sizeof pt);
    if (!strncmp(e2, pre, sizeof pre - 1)) {
        const char *k = e2 + sizeof pre - 1, *q = strchr(k, '\'');
        for (int m = 0; q && m < s->n_lines; m++)
            if (strlen(s->line[m].key) == (size_t)(q - k) && !memcmp(s->line[m].key, k, (size_t)(q - k))) {
                snprintf(where, sizeof where, "%s:%d: ", s->file, s->line[m].line);
                e2 += sizeof "--set: " - 1;
                break;
            }
    }
    snprintf(err, errlen, "%s%s%s", where, e2, pt);
    return LCE_EPARSE;
}

int lce_sweep_point_params(const lce_sweep_spec *s, const lce_params *base, long i,
                           lce_params *p, char *err, size_t errlen)
{
    char kv[MAX_ITEM + 100], v[MAX_ITEM + 40], e2[600];
    *p = *base;
    for (int k = 0; k < s->n_lines; k++) {
        const lce_sweep_line *l = &s->line[k];
        lce_sweep_line_value(l, lce_sweep_coord(s, i, k), v, sizeof v);
        snprintf(kv, sizeof kv, "%s=%s", l->key, v);
        if (lce_params_set(p, kv, e2, sizeof e2) != LCE_OK) return point_fail(s, i, e2, err, errlen);
    }
    if (lce_params_validate(p, e2, sizeof e2) != LCE_OK || lce_mesh_validate(p, e2, sizeof e2) != LCE_OK)
        return point_fail(s, i, e2, err, errlen);
    return LCE_OK;
}

/* "J (3) x alpha (7)": the axes and their counts. */
static void axes_text(const lce_sweep_spec *s, char *buf, size_t len)
{
    size_t o = 0;
    buf[0] = '\0';
    for (int k = 0; k < s->n_lines && o < len; k++)
        if (lce_sweep_line_is_axis(&s->line[k]))
            o += (size_t)snprintf(buf + o, len - o, "%s%s (%ld, line %d)", o ? " x " : "", s->line[k].key,
                                  s->line[k].n, s->line[k].line);
}

int lce_sweep_validate(const lce_sweep_spec *s, const lce_params *base, int yes, char *err,
                       size_t errlen)
{
    char ax[400];
    axes_text(s, ax, sizeof ax);
    if (s->n_points > (double)LCE_SWEEP_MAX_POINTS) {
        snprintf(err, errlen, "%s: %.4g points (%s) is more than %ld", s->file, s->n_points, ax, LCE_SWEEP_MAX_POINTS);
        return LCE_EPARSE;
    }
    if (s->n_points > (double)LCE_SWEEP_ASK_POINTS && !yes) {
        snprintf(err, errlen, "%s: %.0f points (%s): more than %ld needs --yes", s->file, s->n_points, ax,
                 LCE_SWEEP_ASK_POINTS);
        return LCE_EPARSE;
    }
    lce_params p;
    for (long i = 0; i < (long)s->n_points; i++)
        if (lce_sweep_point_params(s, base, i, &p, err, errlen) != LCE_OK) return LCE_EPARSE;
    return LCE_OK;
}
