/* main_keys.c -- the key reference of `lcebeam keys` and docs/keys.md (main_cli.h):
 * every scene key with its unit, meaning, allowed range, default and the values the
 * shipped scenes give it, and the conventions (angles, faces, signs).  Plain text for a
 * terminal, Markdown for docs/keys.md (`make docs`; a test fails when the committed file
 * differs).  All of it from the public API (lcebeam.h): the key table (lcebeam_key_info)
 * and the shipped scenes the library embeds (lcebeam_scene_load_builtin), so the
 * reference is the same wherever the program runs and cannot drift from the table.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lcebeam.h"
#include "main_cli.h"

/* The conventions: what every key's sign and direction refers to (the paper's
 * Sec. 2 and Fig. 1, with the choices the paper leaves open). */
static const char *const CONVENTIONS[] = {
    "Units: SI everywhere, in scene files, on the command line and in the output: m, s, kg, "
    "K, Pa, W/m^2.  Temperatures are in kelvin, angles in radians.",
    "The beam: the arc length S runs from 0 at the clamp to L.  The clamp holds r(0) = (0, 0) "
    "with the tangent along +x (theta(0) = 0); bc = clamped-clamped also holds r(L) = (L, 0), "
    "theta(L) = 0.  x is along the clamped tangent, y upward; gravity acts along -y.",
    "theta is the angle of the tangent (cos theta, sin theta) from +x, counter-clockwise "
    "positive; the curvature kappa = dtheta/dS is positive when the beam bends toward +y.  "
    "tip_angle0 < 0 starts the beam bent downward.",
    "Through the thickness z runs from -h/2 (bottom face) to +h/2 (top face); the top face's "
    "outward normal is (-sin theta, cos theta), i.e. +y on the straight beam.",
    "Light: u = (sin alpha, cos alpha) points from the beam toward the source: alpha = 0 is "
    "light from above, alpha = pi/2 light from the right (+x), alpha = -pi/2 from the left.  "
    "c = cos(theta + alpha) is the cosine of incidence on the top face: c >= 0 lights the top "
    "face with J c, c < 0 the bottom face with J |c|.  Only lit_from L <= S <= lit_to L is "
    "lit; the beam casts no shadow on itself (the paper's model).  Pulses start on at t = 0.",
    "Strains and stress: eps_p = -C_ch n_c - C_th (T - T_0) (negative = contraction, eq. 1).  "
    "stress = f_x / A at the clamp S = 0 (A = w h), positive in tension.  deps_probe is eps_p "
    "of the top layer minus that of the bottom layer at S = probe_S L.",
    "Initial state: n_c = 0 and T = T_0 everywhere, at rest; straight, or the arc of "
    "tip_angle0.",
};
#define NCONV ((int)(sizeof CONVENTIONS / sizeof *CONVENTIONS))

static int out(FILE *f, const char *s) { return fputs(s, f) == EOF ? -1 : 0; }

/* Text wrapped at `width` columns, each line indented by `ind` spaces (the first by
 * `first` spaces, after whatever is already on the line). */
static int wrapped(FILE *f, const char *s, int first, int ind, int width)
{
    int col = first, bad = 0;
    bad |= fprintf(f, "%*s", first, "") < 0;
    while (*s) {
        while (*s == ' ') s++;
        size_t w = strcspn(s, " ");
        if (!w) break;
        if (col > ind && col + 1 + (int)w > width) {
            bad |= fprintf(f, "\n%*s", ind, "") < 0;
            col = ind;
        } else if (col > ind || (col > first && col == ind)) {
            bad |= out(f, " ");
            col++;
        }
        bad |= fprintf(f, "%.*s", (int)w, s) < 0;
        col += (int)w;
        s += w;
    }
    bad |= out(f, "\n");
    return bad ? -1 : 0;
}

/* Markdown table cell: '|' escaped. */
static int md(FILE *f, const char *s)
{
    int bad = 0;
    for (; *s; s++) bad |= (*s == '|' ? fputs("\\|", f) : fputc(*s, f)) == EOF;
    return bad ? -1 : 0;
}

/* The shortest text that reads back as v: whole numbers below 1e6 as integers, else the
 * shortest %g, its exponent without '+' and leading zeros ("1e8", "1.25e-5"). */
static void num(char *buf, size_t len, double v)
{
    if (v == (double)(long)v && fabs(v) < 1e6) {
        snprintf(buf, len, "%ld", (long)v);
        return;
    }
    char t[40];
    for (int prec = 1; prec <= 17; prec++) {
        snprintf(t, sizeof t, "%.*g", prec, v);
        if (strtod(t, NULL) == v) break;
    }
    char *e = strchr(t, 'e');
    if (e) {
        char *q = e + 1, *d = e + 1;
        if (*q == '+') q++;
        else if (*q == '-') *d++ = *q++;
        while (*q == '0' && q[1]) q++;
        memmove(d, q, strlen(q) + 1);
    }
    snprintf(buf, len, "%s", t);
}

/* "0 < L <= 10", "1 <= n_s <= 100000" or "on, off" */
static void allowed(const lcebeam_key *k, char *buf, size_t len)
{
    char lo[32], hi[32];
    if (k->kind == LCEBEAM_KEY_WORD) {
        size_t o = 0;
        buf[0] = '\0';
        for (int i = 0; k->words[i] && o < len; i++)
            o += (size_t)snprintf(buf + o, len - o, "%s%s", i ? ", " : "", k->words[i]);
        return;
    }
    num(lo, sizeof lo, k->lo);
    num(hi, sizeof hi, k->hi);
    snprintf(buf, len, "%s %s %s <= %s", lo, k->lo_open ? "<" : "<=", k->name, hi);
}

static void value_of(const lcebeam_key *k, double v, char *buf, size_t len)
{
    if (k->kind == LCEBEAM_KEY_WORD) snprintf(buf, len, "%s", k->words[(int)v]);
    else if (k->kind == LCEBEAM_KEY_INT) snprintf(buf, len, "%d", (int)v);
    else num(buf, len, v);
}

/* The value scene sp gives key k, into buf; 0 when the scene leaves it at the default. */
static int scene_value(const lcebeam_scene *sp, const lcebeam_key *k, char *buf, size_t len)
{
    if (lcebeam_scene_key_line(sp, k->name) <= 0) return 0;
    char v[64] = "";
    lcebeam_scene_get(sp, k->name, v, sizeof v);
    if (k->kind == LCEBEAM_KEY_REAL) {
        num(buf, len, strtod(v, NULL));
    } else {
        snprintf(buf, len, "%s", v);
    }
    return 1;
}

static int wanted(const char *name, const char *const *only, int n)
{
    if (n == 0) return 1;
    for (int i = 0; i < n; i++)
        if (!strcmp(only[i], name)) return 1;
    return 0;
}

static int conventions(FILE *f, int markdown)
{
    int bad = 0;
    if (markdown) bad |= out(f, "## Conventions\n\n");
    else bad |= out(f, "Conventions\n");
    for (int c = 0; c < NCONV; c++) {
        if (markdown) bad |= fprintf(f, "- %s\n", CONVENTIONS[c]) < 0;
        else bad |= wrapped(f, CONVENTIONS[c], 2, 4, 88);
    }
    bad |= out(f, "\n");
    return bad;
}

static int key_text(FILE *f, const lcebeam_key *k, lcebeam_scene *const *sc)
{
    char def[64], rng[160], v[64];
    int bad = 0;
    value_of(k, k->def, def, sizeof def);
    allowed(k, rng, sizeof rng);
    bad |= fprintf(f, "  %-14s [%s]  default %s;  allowed: %s\n", k->name, k->unit, def, rng) < 0;
    bad |= wrapped(f, k->doc, 6, 6, 88);
    bad |= out(f, "      scenes:");
    int any = 0;
    for (int s = 0; s < lcebeam_nscenes(); s++)
        if (scene_value(sc[s], k, v, sizeof v)) {
            bad |= fprintf(f, "%s %s %s", any ? "," : "", lcebeam_scene_builtin_name(s), v) < 0;
            any = 1;
        }
    bad |= out(f, any ? "\n" : " none (the default applies)\n");
    return bad;
}

static int key_markdown(FILE *f, const lcebeam_key *k, lcebeam_scene *const *sc)
{
    char def[64], rng[160], v[64];
    int bad = 0;
    value_of(k, k->def, def, sizeof def);
    allowed(k, rng, sizeof rng);
    bad |= fprintf(f, "| `%s` | %s | ", k->name, k->unit) < 0;
    bad |= md(f, k->doc);
    bad |= fprintf(f, " | %s | %s |", def, rng) < 0;
    for (int s = 0; s < lcebeam_nscenes(); s++)
        bad |= fprintf(f, " %s |", scene_value(sc[s], k, v, sizeof v) ? v : "") < 0;
    bad |= out(f, "\n");
    return bad;
}

static int header(FILE *f, int markdown)
{
    int bad = 0;
    if (markdown) {
        bad |= out(f, "# Scene keys\n\n"
                      "<!-- generated by `bin/lcebeam keys --markdown` (make docs) from the key table in "
                      "src/io/params.c and the scenes in data/; do not edit by hand -->\n\n"
                      "A scene file holds `key = value` lines (`#` starts a comment); "
                      "`--set key=value` overrides one key on the command line; "
                      "`bin/lcebeam params SCENE` prints every key in force as a scene file.  "
                      "A key a scene does not give keeps its default.  "
                      "The scene columns give the values of the shipped scenes (`data/NAME.scene`); "
                      "empty: the scene leaves the default.\n\n");
    } else {
        bad |= out(f, "lcebeam scene keys.  A scene file holds \"key = value\" lines ('#' starts a\n"
                      "comment); --set key=value overrides one; `lcebeam params SCENE` prints all in\n"
                      "force.  A key a scene does not give keeps its default.\n\n");
    }
    return bad;
}

static int group_header(FILE *f, int markdown, const char *title)
{
    int bad = 0;
    if (!markdown) return fprintf(f, "%s\n", title) < 0;
    bad |= fprintf(f, "## %s\n\n| key | unit | meaning | default | allowed |", title) < 0;
    for (int s = 0; s < lcebeam_nscenes(); s++) bad |= fprintf(f, " %s |", lcebeam_scene_builtin_name(s)) < 0;
    bad |= out(f, "\n|---|---|---|---|---|");
    for (int s = 0; s < lcebeam_nscenes(); s++) bad |= out(f, "---|");
    bad |= out(f, "\n");
    return bad;
}

static void free_scenes(lcebeam_scene **sc, int n)
{
    for (int s = 0; s < n; s++) lcebeam_scene_free(sc[s]);
    free(sc);
}

int keyref_write(FILE *f, int markdown, const char *const *only, int n, const char **bad_name)
{
    for (int j = 0; j < n; j++) {
        if (lcebeam_key_find(only[j]) < 0) {
            if (bad_name) *bad_name = only[j];
            return LCEBEAM_EARG;
        }
    }
    const int ns = lcebeam_nscenes();
    lcebeam_scene **sc = calloc(ns > 0 ? (size_t)ns : 1, sizeof *sc);
    if (!sc) return LCEBEAM_ENOMEM;
    for (int s = 0; s < ns; s++) {
        char err[256];
        int rc = lcebeam_scene_load_builtin(lcebeam_scene_builtin_name(s), &sc[s], err, sizeof err);
        if (rc != LCEBEAM_OK) {
            free_scenes(sc, s);
            return rc == LCEBEAM_ENOMEM ? LCEBEAM_ENOMEM : LCEBEAM_EARG;
        }
    }
    int bad = 0;
    if (n == 0) bad |= header(f, markdown) | conventions(f, markdown);
    const char *group = NULL;
    for (int i = 0; i < lcebeam_nkeys(); i++) {
        lcebeam_key k;
        lcebeam_key_info(i, &k);
        if (!wanted(k.name, only, n)) continue;
        if (!group || strcmp(group, k.group)) {
            if (group) bad |= out(f, "\n");
            bad |= group_header(f, markdown, k.group);
            group = k.group;
        }
        bad |= markdown ? key_markdown(f, &k, sc) : key_text(f, &k, sc);
    }
    free_scenes(sc, ns);
    return bad ? LCEBEAM_EIO : LCEBEAM_OK;
}
