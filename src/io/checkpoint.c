/* checkpoint.c -- writing, reading and restoring a run's checkpoint (checkpoint.h). */
#include "checkpoint.h"

#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "lce_alloc.h"
#include "lce_error.h"
#include "lce_version.h"

#define MAGIC "LCEBCKPT"
#define FORMAT 1u
#define BOM 0x01020304u
#define HEADER 40
#define PARAMS_MAX 16384
#define META_MAX 2048

/* ---- writing: the same byte stream twice, to count and hash it, then to write it ---- */

typedef struct {
    int fd;               /* -1: count and hash only */
    uint64_t len, hash;
    uint32_t nrec;
    int bad;
} sink;

static void emit(sink *k, const void *data, size_t n)
{
    const unsigned char *b = data;
    for (size_t i = 0; i < n; i++) k->hash = (k->hash ^ b[i]) * 1099511628211ull;
    k->len += n;
    while (k->fd >= 0 && n > 0 && !k->bad) {
        ssize_t w = write(k->fd, b, n);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) { k->bad = 1; break; }
        b += w;
        n -= (size_t)w;
    }
}

static void record(sink *k, const char *name, char type, const void *data, size_t count)
{
    uint16_t nl = (uint16_t)strlen(name);
    uint8_t ty = (uint8_t)type;
    uint64_t c = count;
    emit(k, &nl, sizeof nl);
    emit(k, name, nl);
    emit(k, &ty, 1);
    emit(k, &c, sizeof c);
    if (count) emit(k, data, count * lce_state_size(type));
    k->nrec++;
}

static void payload(sink *k, const char *params, const char *meta, const lce_state *st)
{
    record(k, "ckpt.params", LCE_STATE_CHAR, params, strlen(params));
    record(k, "ckpt.meta", LCE_STATE_CHAR, meta, strlen(meta));
    for (int i = 0; i < st->n; i++) record(k, st->v[i].name, st->v[i].type, st->v[i].ptr, st->v[i].n);
}

int lce_ckpt_write(lce_out *o, const lce_params *p, const lce_state *st, const lce_ckpt_meta *m)
{
    char params[PARAMS_MAX], meta[META_MAX];
    if (st->overflow || lce_params_write(p, params, sizeof params) < 0) return LCE_EIO;
    size_t k = (size_t)snprintf(meta, sizeof meta, "t\t%.17g\nrun_id\t%s\nscene\t%s\nversion\t%s\n", m->t,
                                lce_out_run_id(o), p->name, lce_version);
    for (int i = 0; i < m->ntab && k < sizeof meta; i++)
        k += (size_t)snprintf(meta + k, sizeof meta - k, "table\t%s %lld\n", m->tab[i], m->tab_bytes[i]);
    if (k >= sizeof meta) return LCE_EIO;
    sink count = {-1, 0, 14695981039346656037ull, 0, 0};
    payload(&count, params, meta, st);
    int fd = lce_out_tmp_open(o);
    if (fd < 0) return LCE_EIO;
    unsigned char h[HEADER] = {0};
    uint32_t ver = FORMAT, bom = BOM;
    memcpy(h, MAGIC, 8);
    memcpy(h + 8, &ver, 4);
    memcpy(h + 12, &bom, 4);
    h[16] = (unsigned char)sizeof(int);
    h[17] = (unsigned char)sizeof(long);
    h[18] = (unsigned char)sizeof(double);
    memcpy(h + 20, &count.nrec, 4);
    memcpy(h + 24, &count.len, 8);
    memcpy(h + 32, &count.hash, 8);
    sink out = {fd, 0, 14695981039346656037ull, 0, 0};
    emit(&out, h, HEADER);
    out.len = 0;
    out.hash = 14695981039346656037ull;
    payload(&out, params, meta, st);
    if (out.bad || out.len != count.len || out.hash != count.hash) {
        lce_out_tmp_discard(o, fd);
        return LCE_EIO;
    }
    return lce_out_tmp_commit(o, fd, "checkpoint.bin");
}

/* ---- reading ----------------------------------------------------------------------- */

typedef struct {
    char name[128];
    char type;
    uint64_t count;
    const unsigned char *data;
    int used;
} rec;

struct lce_ckpt {
    unsigned char *buf;
    size_t len;
    int nrec;
    rec *r;
    char *params;         /* NUL-terminated copies */
    lce_ckpt_meta meta;
};

void lce_ckpt_free(lce_ckpt *c)
{
    if (!c) return;
    lce_free(c->buf);
    lce_free(c->r);
    lce_free(c->params);
    lce_free(c);
}

const char *lce_ckpt_params(const lce_ckpt *c) { return c->params; }
const lce_ckpt_meta *lce_ckpt_get_meta(const lce_ckpt *c) { return &c->meta; }

static const rec *find(const lce_ckpt *c, const char *name)
{
    for (int i = 0; i < c->nrec; i++)
        if (!strcmp(c->r[i].name, name)) return &c->r[i];
    return NULL;
}

/* The header, then the records into c->r.  0, or -1 with err set. */
static int parse(lce_ckpt *c, const char *path, char *err, size_t errlen)
{
    const unsigned char *b = c->buf;
    uint32_t ver, bom, nrec;
    uint64_t plen, hash, hh = 14695981039346656037ull;
    if (c->len < HEADER || memcmp(b, MAGIC, 8)) { lce_errmsg(err, errlen, "%s: not an lcebeam checkpoint", path); return -1; }
    memcpy(&ver, b + 8, 4);
    memcpy(&bom, b + 12, 4);
    memcpy(&nrec, b + 20, 4);
    memcpy(&plen, b + 24, 8);
    memcpy(&hash, b + 32, 8);
    if (ver != FORMAT) { lce_errmsg(err, errlen, "%s: checkpoint format %u, this program reads %u", path, ver, FORMAT); return -1; }
    if (bom != BOM || b[16] != sizeof(int) || b[17] != sizeof(long) || b[18] != sizeof(double) || b[19]) {
        lce_errmsg(err, errlen, "%s: checkpoint of another machine type (byte order or sizes)", path);
        return -1;
    }
    if (plen != c->len - HEADER) {
        lce_errmsg(err, errlen, "%s: checkpoint truncated or padded (%zu payload bytes, header says %llu)", path,
            c->len - HEADER, (unsigned long long)plen);
        return -1;
    }
    if (nrec > plen / 11) {   /* a record is at least 11 bytes */
        lce_errmsg(err, errlen, "%s: checkpoint header damaged (%u records in %llu bytes)", path, nrec, (unsigned long long)plen);
        return -1;
    }
    for (size_t i = HEADER; i < c->len; i++) hh = (hh ^ b[i]) * 1099511628211ull;
    if (hh != hash) { lce_errmsg(err, errlen, "%s: checkpoint checksum mismatch (the file is corrupt)", path); return -1; }
    c->r = lce_calloc(nrec ? nrec : 1, sizeof *c->r);
    if (!c->r) { lce_errmsg(err, errlen, "%s: out of memory", path); return -1; }
    size_t o = HEADER;
    for (uint32_t i = 0; i < nrec; i++) {
        rec *r = &c->r[i];
        uint16_t nl;
        if (o + 2 > c->len) goto bad;
        memcpy(&nl, b + o, 2);
        o += 2;
        if (nl >= sizeof r->name || o + nl + 9 > c->len) goto bad;
        memcpy(r->name, b + o, nl);
        r->name[nl] = '\0';
        o += nl;
        r->type = (char)b[o++];
        memcpy(&r->count, b + o, 8);
        o += 8;
        size_t sz = lce_state_size(r->type);
        if (!sz || r->count > (c->len - o) / sz) goto bad;
        r->data = b + o;
        o += (size_t)r->count * sz;
        c->nrec++;
    }
    if (o != c->len) goto bad;
    return 0;
bad:
    lce_errmsg(err, errlen, "%s: checkpoint records malformed", path);
    return -1;
}

/* The meta text's lines into c->meta. */
static int parse_meta(lce_ckpt *c, const char *path, char *err, size_t errlen)
{
    const rec *m = find(c, "ckpt.meta"), *p = find(c, "ckpt.params");
    if (!m || !p || m->type != 'c' || p->type != 'c' || m->count >= META_MAX) {
        lce_errmsg(err, errlen, "%s: checkpoint lacks its parameters or meta data", path);
        return -1;
    }
    c->params = lce_calloc((size_t)p->count + 1, 1);
    if (!c->params) { lce_errmsg(err, errlen, "%s: out of memory", path); return -1; }
    memcpy(c->params, p->data, (size_t)p->count);
    char text[META_MAX];
    memcpy(text, m->data, (size_t)m->count);
    text[m->count] = '\0';
    lce_ckpt_meta *mt = &c->meta;
    int have_t = 0;
    for (char *save = NULL, *l = strtok_r(text, "\n", &save); l; l = strtok_r(NULL, "\n", &save)) {
        char *v = strchr(l, '\t');
        if (!v) continue;
        *v++ = '\0';
        if (!strcmp(l, "t")) { mt->t = strtod(v, NULL); have_t = 1; }
        else if (!strcmp(l, "run_id")) snprintf(mt->run_id, sizeof mt->run_id, "%.39s", v);
        else if (!strcmp(l, "scene")) snprintf(mt->scene, sizeof mt->scene, "%.63s", v);
        else if (!strcmp(l, "version")) snprintf(mt->version, sizeof mt->version, "%.31s", v);
        else if (!strcmp(l, "table") && mt->ntab < LCE_CKPT_TABLES &&
                 sscanf(v, "%31s %lld", mt->tab[mt->ntab], &mt->tab_bytes[mt->ntab]) == 2)
            mt->ntab++;
    }
    if (!have_t) { lce_errmsg(err, errlen, "%s: checkpoint meta data without its time", path); return -1; }
    return 0;
}

int lce_ckpt_read(lce_ckpt **out, const char *path, char *err, size_t errlen)
{
    *out = NULL;
    FILE *f = fopen(path, "rb");
    if (!f) { lce_errmsg(err, errlen, "%s: cannot open: %s", path, strerror(errno)); return LCE_EIO; }
    struct stat sb;
    if (fstat(fileno(f), &sb) != 0 || !S_ISREG(sb.st_mode) || sb.st_size > (off_t)1 << 34) {
        fclose(f);
        lce_errmsg(err, errlen, "%s: not a regular file of a sane size", path);
        return LCE_EPARSE;
    }
    lce_ckpt *c = lce_calloc(1, sizeof *c);
    if (c) c->buf = lce_calloc((size_t)sb.st_size + 1, 1);
    if (!c || !c->buf) {
        fclose(f);
        lce_ckpt_free(c);
        lce_errmsg(err, errlen, "%s: out of memory", path);
        return LCE_ENOMEM;
    }
    c->len = fread(c->buf, 1, (size_t)sb.st_size, f);
    int rerr = ferror(f) || c->len != (size_t)sb.st_size;
    fclose(f);
    if (rerr) { lce_ckpt_free(c); lce_errmsg(err, errlen, "%s: cannot read", path); return LCE_EIO; }
    if (parse(c, path, err, errlen) != 0 || parse_meta(c, path, err, errlen) != 0) {
        lce_ckpt_free(c);
        return LCE_EPARSE;
    }
    *out = c;
    return LCE_OK;
}

int lce_ckpt_restore(const lce_ckpt *c, lce_state *st, char *err, size_t errlen)
{
    for (int i = 0; i < c->nrec; i++) c->r[i].used = !strncmp(c->r[i].name, "ckpt.", 5);
    for (int i = 0; i < st->n; i++) {
        lce_state_var *v = &st->v[i];
        rec *r = NULL;
        for (int j = 0; j < c->nrec && !r; j++)
            if (!strcmp(c->r[j].name, v->name)) r = &c->r[j];
        if (!r) { lce_errmsg(err, errlen, "the checkpoint has no '%s' (written by another version?)", v->name); return LCE_EPARSE; }
        if (r->type != v->type || r->count != v->n) {
            lce_errmsg(err, errlen, "'%s' in the checkpoint has %llu values of type %c, the run %zu of type %c", v->name,
                (unsigned long long)r->count, r->type, v->n, v->type);
            return LCE_EPARSE;
        }
        if (v->n) memcpy(v->ptr, r->data, v->n * lce_state_size(v->type));
        r->used = 1;
    }
    for (int i = 0; i < c->nrec; i++)
        if (!c->r[i].used) {
            lce_errmsg(err, errlen, "the checkpoint holds '%s', which this run does not have", c->r[i].name);
            return LCE_EPARSE;
        }
    return LCE_OK;
}
