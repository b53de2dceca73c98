/* params.c -- the scene table, its parser, validation and printer.
 *
 * One table (KEYS) holds every key: type, default, valid range.  The parser reads
 * "key = value" lines ('#' starts a comment, CRLF and a UTF-8 BOM accepted) and rejects
 * anything else with one line "FILE:LINE: key 'x': reason".
 */
#include "params.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "lce_alloc.h"

#define MAX_FILE_BYTES (16L << 20)
#define LCE_PI 3.14159265358979323846

typedef enum { K_DBL, K_INT, K_ENUM, K_BOOL } kind_t;

typedef struct {
    const char *name;
    kind_t kind;
    size_t off;
    double def;
    double lo, hi;       /* valid range */
    int lo_open;         /* 1: value must be > lo */
    const char *const *words; /* K_ENUM: NULL-terminated names, index = value */
    const char *unit;    /* SI unit, "-" for none */
    const char *doc;     /* meaning and conventions, one line */
} key_t_;

static const char *const BC_WORDS[] = {"clamped-clamped", "clamped-free", NULL};
static const char *const FX_WORDS[] = {"both", "chemical", "thermal", NULL};
static const char *const HEAT_WORDS[] = {"auto", "cn", "lumped", NULL};
static const char *const ROD_WORDS[] = {"auto", "newton", NULL};
static const char *const BOOL_WORDS[] = {"off", "on", NULL};

#define D(n, def, lo, hi, open, u, doc) {#n, K_DBL, offsetof(lce_params, n), def, lo, hi, open, NULL, u, doc}
#define I(n, def, lo, hi, u, doc) {#n, K_INT, offsetof(lce_params, n), def, lo, hi, 0, NULL, u, doc}
#define EN(n, def, w, doc) {#n, K_ENUM, offsetof(lce_params, n), def, 0, 0, 0, w, "-", doc}
#define B(n, def, doc) {#n, K_BOOL, offsetof(lce_params, n), def, 0, 1, 0, BOOL_WORDS, "-", doc}

/* Order = order of `lcebeam params` output. Defaults: the paper's Table 2.  Units SI;
 * the meaning strings are what `lcebeam keys` and docs/keys.md print. */
static const key_t_ KEYS[] = {
    /* geometry and material */
    D(L, 5e-3, 0, 10, 1, "m", "beam length; the arc length S runs from 0 at the clamp to L at the other end"),
    D(w, 5e-3, 0, 10, 1, "m", "beam width"),
    D(h, 10e-6, 0, 1, 1, "m", "beam thickness; z runs from -h/2 (bottom face) to +h/2 (top face)"),
    D(E, 100e6, 0, 1e13, 1, "Pa", "Young's modulus; axial stiffness E A, bending stiffness E I = E w h^3/12, eqs. (10)-(11)"),
    D(rho, 1200, 0, 1e5, 1, "kg/m^3", "mass density, eqs. (3), (8)-(9)"),
    D(tau, 1e4, 0, 1e15, 1, "s", "cis lifetime: time of the thermal cis->trans relaxation n_c/tau in eq. (2) (acts only with decay = on; the paper's Table 2 value is 10^4 s)"),
    D(Gamma, 1e-3, 0, 1e6, 0, "m^2/J", "absorption (photo-isomerization) constant of eq. (2): the trans->cis rate is Gamma J n_t, with J the local intensity"),
    D(d, 8e-6, 0, 10, 1, "m", "penetration depth of the generalized Beer-Lambert law, eq. (5): |dJ/dz| = (1 - n_c) J / d from the lit face"),
    D(zeta, 12.5e4, 0, 1e12, 0, "1/m", "heating constant of eq. (4): direct heating zeta n_t J per unit volume"),
    D(C_th, 3e-4, 0, 1, 0, "1/K", "thermal contraction coefficient of eq. (1): eps_p = -C_ch n_c - C_th (T - T_0)"),
    D(C_ch, 8e-3, 0, 1, 0, "-", "chemical contraction coefficient of eq. (1): eps_p = -C_ch n_c - C_th (T - T_0)"),
    D(c_s, 1666, 0, 1e8, 1, "J/(kg K)", "specific heat, eq. (3)"),
    D(k_a, 0.2, 0, 1e5, 1, "W/(m K)", "thermal conductivity through the thickness, eq. (3)"),
    D(h_c, 25, 0, 1e8, 0, "W/(m^2 K)", "convection coefficient of both faces, eqs. (12)-(13) (the paper: 25 in water, 5 in air)"),
    D(T_env, 296, 0, 1e4, 1, "K", "environment temperature of the convection, eqs. (12)-(13), in kelvin"),
    D(T_0, 296, 0, 1e4, 1, "K", "initial temperature everywhere and reference of the thermal strain in eq. (1), in kelvin"),
    D(U_minus_Delta, 0, -1e12, 1e12, 0, "J/m^3", "energy released per unit volume by cis->trans relaxation, indirect heating of eq. (4) (acts only with decay = on)"),
    /* light */
    D(J, 400, 0, 1e9, 0, "W/m^2", "incident light intensity Jbar (1 mW/cm^2 = 10 W/m^2; the paper's 40 mW/cm^2 = 400 W/m^2)"),
    D(alpha, 0, -100, 100, 0, "rad", "light direction from the vertical, radians: the unit vector to the source is (sin alpha, cos alpha); 0 = from above, pi/2 = from the right (+x)"),
    D(lit_from, 0, 0, 1, 0, "-", "start of the lit part of the beam, fraction of L"),
    D(lit_to, 1, 0, 1, 0, "-", "end of the lit part of the beam, fraction of L"),
    D(pulse_on, 0, 0, 1e9, 0, "s", "pulse train: the light is on for pulse_on, starting at t = 0, then off for pulse_off"),
    D(pulse_off, 0, 0, 1e9, 0, "s", "pulse train: the light is off for pulse_off after each pulse; 0 = steady light"),
    B(shadow, 0, "self-shadowing: off = the paper's model (every face point with c != 0 lit); on = a face point is lit only if its ray toward the light crosses no other part of the beam"),
    /* model switches */
    EN(bc, LCE_BC_CLAMPED_FREE, BC_WORDS, "mechanical boundary conditions (Table 1): clamped at S = 0, and clamped or free at S = L"),
    EN(effects, LCE_FX_BOTH, FX_WORDS, "which terms of eq. (1) act: both, chemical (-C_ch n_c) or thermal (-C_th (T - T_0))"),
    B(decay, 0, "thermal cis->trans relaxation n_c/tau in eq. (2) and indirect heating in eq. (4)"),
    B(inertia, 0, "on: dynamics, eqs. (8)-(9) with inertia; off: quasi-static equilibrium"),
    D(tip_angle0, 0, -6.3, 6.3, 0, "rad", "initial shape: released at rest from a uniform-curvature arc whose end angle is this (clamped-free only)"),
    D(gravity, 0, -1e4, 1e4, 0, "m/s^2", "gravitational acceleration, acting along -y (downward)"),
    D(damping, 0, 0, 1e9, 0, "1/s", "viscous damping rate c: a force -c rho A v per unit length on the translations (none on rotations)"),
    D(eta, 0, 0, 1e15, 0, "Pa s", "Kelvin-Voigt material viscosity: N = EA (eps - eps_bar) + eta A deps/dt, M = EI (kappa - kappa_s) + eta I dkappa/dt (acts only with inertia = on)"),
    D(rho_inf, 1, 0, 1, 0, "-", "generalized-alpha (Chung-Hulbert) spectral radius at infinite frequency: 1 = the energy-conserving step, < 1 damps the unresolved high modes (acts only with inertia = on)"),
    D(tip_mass, 0, 0, 1e6, 0, "kg", "point mass at the free end S = L: in the inertia and in gravity (clamped-free only)"),
    D(tip_force_x, 0, -1e9, 1e9, 0, "N", "dead load at the free end S = L, x component (clamped-free only)"),
    D(tip_force_y, 0, -1e9, 1e9, 0, "N", "dead load at the free end S = L, y component (clamped-free only)"),
    /* run and output */
    D(t_end, 1, 0, 1e9, 1, "s", "end time of the run"),
    D(dt_out, 0.05, 0, 1e9, 1, "s", "interval between rows of history.tsv (every light switch also gets a row)"),
    D(dt_shape, 0, 0, 1e9, 0, "s", "interval between shape/profile snapshots (shapes.tsv, profiles.tsv); 0 = none"),
    D(probe_S, 0.5, 0, 1, 0, "-", "probe cross-section of the *_probe history columns and of profiles.tsv, as a fraction of L"),
    D(metrics_window, 0.2, 0, 1, 1, "-", "oscillation metrics (the osc_* lines of summary.tsv, dynamic runs): taken over the last metrics_window t_end of the run, from its history rows"),
    /* discretization and solver */
    I(n_s, 40, 1, 100000, "-", "elements along S"),
    I(n_z, 16, 1, 10000, "-", "layers through the thickness"),
    I(quad_s, 1, 1, 2, "-", "cross-sections per element: 1 (midpoint) or 2 (the two Gauss points; 4th order along S with the quasi-static clamped-free closed form)"),
    D(mesh_grade, 1, 1, 1e4, 0, "-", "ratio of the last to the first element size (> 1: finer at the clamp)"),
    D(dt, 0.05, 0, 1e6, 1, "s", "time step, or the largest step when adapt = on; quasi-static with decay = on, tol may lower it to the step the cis kinetics ask for"),
    D(dt_min, 1e-9, 0, 1e3, 1, "s", "smallest step before the run fails"),
    B(adapt, 1, "on: adaptive step with rtol/atol (dt is then the largest step)"),
    D(rtol, 1e-4, 0, 1, 1, "-", "relative local error tolerance of the adaptive step"),
    D(atol, 1e-8, 0, 1, 1, "-", "absolute local error tolerance of the adaptive step (strains; lengths in units of L)"),
    D(split_tol, 1e-6, 0, 1, 1, "-", "staggered iteration: relative change of curvature and stretch that ends it"),
    I(split_max, 30, 1, 10000, "-", "staggered iterations before the step is retried smaller"),
    EN(heat_model, LCE_HEAT_AUTO, HEAT_WORDS, "heat stage: cn (Crank-Nicolson through the thickness), lumped (two-scale: exact mean, quasi-steady profile) or auto (two-scale where its lag is <= 1e-4, else CN)"),
    EN(rod_solver, LCE_RODSOLVE_AUTO, ROD_WORDS, "quasi-static rod: auto (the closed form where it is exact -- clamped-free, no gravity or tip load, so f = 0 by statics -- else Newton) or newton (Newton on the linear-theta element everywhere: the benchmark's full model; with quad_s = 2 it takes the two sections' mean)"),
    D(tol, 1e-4, 0, 1, 0, "-", "accuracy target of the discretization, a free tip's position in units of L: n_z is raised to the layers the optical thickness h/d asks for, quasi-static clamped-free n_s to what the rod method's order asks for under the variant's turning (light, gravity, tip loads), and (quasi-static, decay = on) dt lowered to the step the cis kinetics' rate Gamma J (Gamma J + 1/tau) asks for (clamped-clamped: the stress relative to its saturation), and (inertia = on, adapt = on, clamped-free, uniform mesh) n_s raised and dt lowered until the first mode's phase drift over t_end (its free vibration from the light's onset and the release, times the steps' and elements' period errors) stays within tol/2, where the scene file's value is coarser (summary.tsv: discretization_chosen), and Crank-Nicolson heat steps split into substeps where its slow mode asks; a key set on the command line is taken as it is; `lcebeam stability`: n_z as a run, a uniform mesh and n_s for a critical value within 10 tol relative, its error stated by Richardson from n_s/2; 0 = off"),
};
#define NKEYS ((int)(sizeof KEYS / sizeof KEYS[0]))

/* Headings of `lcebeam keys` and docs/keys.md: each starts at the key named. */
static const struct { const char *first, *title; } GROUPS[] = {
    {"L", "Geometry and material"},
    {"J", "Light"},
    {"bc", "Model"},
    {"t_end", "Run and output"},
    {"n_s", "Discretization and solver"},
};
_Static_assert(sizeof KEYS / sizeof KEYS[0] <= LCE_PARAMS_MAXKEYS, "raise LCE_PARAMS_MAXKEYS");

int lce_params_nkeys(void) { return NKEYS; }
const char *lce_params_key(int i) { return (i >= 0 && i < NKEYS) ? KEYS[i].name : NULL; }

int lce_params_key_info(int i, lce_key_info *info)
{
    if (i < 0 || i >= NKEYS) return LCE_EARG;
    const key_t_ *k = &KEYS[i];
    info->name = k->name;
    info->unit = k->unit;
    info->doc = k->doc;
    info->kind = k->kind == K_DBL ? LCE_KEY_REAL : k->kind == K_INT ? LCE_KEY_INT : LCE_KEY_WORD;
    info->words = k->words;
    info->def = k->def;
    info->lo = k->lo;
    info->hi = k->hi;
    info->lo_open = k->lo_open;
    info->group = GROUPS[0].title;
    for (size_t g = 0; g < sizeof GROUPS / sizeof *GROUPS; g++)
        for (int j = 0; j <= i; j++)
            if (!strcmp(KEYS[j].name, GROUPS[g].first)) info->group = GROUPS[g].title;
    return LCE_OK;
}

static double *dptr(lce_params *p, int k) { return (double *)((char *)p + KEYS[k].off); }
static int *iptr(lce_params *p, int k) { return (int *)((char *)p + KEYS[k].off); }
static double dget(const lce_params *p, int k) { return *(const double *)((const char *)p + KEYS[k].off); }
static int iget(const lce_params *p, int k) { return *(const int *)((const char *)p + KEYS[k].off); }

void lce_params_defaults(lce_params *p)
{
    memset(p, 0, sizeof *p);
    for (int k = 0; k < NKEYS; k++) {
        if (KEYS[k].kind == K_DBL) *dptr(p, k) = KEYS[k].def;
        else *iptr(p, k) = (int)KEYS[k].def;
    }
    snprintf(p->name, sizeof p->name, "scene");
}

static int find_key(const char *name, size_t len)
{
    for (int k = 0; k < NKEYS; k++)
        if (strlen(KEYS[k].name) == len && memcmp(KEYS[k].name, name, len) == 0) return k;
    return -1;
}

static char lower(char c) { return c >= 'A' && c <= 'Z' ? (char)(c - 'A' + 'a') : c; }

/* Optimal-string-alignment distance (insert, delete, substitute, swap two neighbours)
 * between a[0..na) and b, ignoring case; at most 33 characters are compared. */
static int edit_distance(const char *a, size_t na, const char *b)
{
    enum { M = 33 };
    size_t nb = strlen(b);
    if (na >= M || nb >= M) return 99;
    int d[M][M];
    for (size_t i = 0; i <= na; i++) d[i][0] = (int)i;
    for (size_t j = 0; j <= nb; j++) d[0][j] = (int)j;
    for (size_t i = 1; i <= na; i++)
        for (size_t j = 1; j <= nb; j++) {
            int cost = lower(a[i - 1]) != lower(b[j - 1]);
            int v = d[i - 1][j] + 1;
            if (d[i][j - 1] + 1 < v) v = d[i][j - 1] + 1;
            if (d[i - 1][j - 1] + cost < v) v = d[i - 1][j - 1] + cost;
            if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) && lower(a[i - 2]) == lower(b[j - 1]) &&
                d[i - 2][j - 2] + 1 < v)
                v = d[i - 2][j - 2] + 1;
            d[i][j] = v;
        }
    return d[na][nb];
}

const char *lce_params_suggest(const char *name, size_t len)
{
    int best = -1, bd = 99;
    for (int k = 0; k < NKEYS; k++) {
        int dk = edit_distance(name, len, KEYS[k].name);
        if (dk < bd) { bd = dk; best = k; }
    }
    /* a slip, not another word: 1 edit for short names, 2 from 4 characters on */
    int limit = len >= 4 ? 2 : 1;
    return best >= 0 && bd <= limit && bd < (int)len ? KEYS[best].name : NULL;
}

/* params.h: a key or value quoted for a one-line message. */
void lce_params_quote(char *out, size_t outlen, const char *s, size_t len)
{
    size_t o = 0;
    for (size_t i = 0; i < len && o + 5 < outlen; i++) {
        unsigned char c = (unsigned char)s[i];
        if (i >= 40) { o += (size_t)snprintf(out + o, outlen - o, "..."); break; }
        if (c >= 32 && c < 127) out[o++] = (char)c;
        else o += (size_t)snprintf(out + o, outlen - o, "\\x%02x", c);
    }
    out[o < outlen ? o : outlen - 1] = '\0';
}

typedef struct {
    const char *file; /* NULL: command line */
    int line;
    char *err;
    size_t errlen;
} where_t;

static int fail(const where_t *w, const char *key, size_t keylen, const char *fmt, ...)
{
    char q[200], reason[1024];   /* the stability analysis's grazing refusals reach ~420 bytes */
    va_list ap;
    lce_params_quote(q, sizeof q, key, keylen);
    va_start(ap, fmt);
    vsnprintf(reason, sizeof reason, fmt, ap);
    va_end(ap);
    if (!w->err || w->errlen == 0) return LCE_EPARSE;
    if (!w->file) snprintf(w->err, w->errlen, "--set: key '%s': %s", q, reason);
    else if (w->line > 0) snprintf(w->err, w->errlen, "%s:%d: key '%s': %s", w->file, w->line, q, reason);
    else snprintf(w->err, w->errlen, "%s: key '%s': %s", w->file, q, reason);
    return LCE_EPARSE;
}

static int unknown_key(const where_t *w, const char *key, size_t len, const char *why)
{
    const char *sug = lce_params_suggest(key, len);
    if (sug) return fail(w, key, len, "unknown key%s (did you mean '%s'?)", why, sug);
    return fail(w, key, len, "unknown key%s (`lcebeam keys` lists them)", why);
}

static int range_ok(const key_t_ *k, double v)
{
    if (k->lo_open ? !(v > k->lo) : !(v >= k->lo)) return 0;
    return v <= k->hi;
}

static void range_text(const key_t_ *k, char *buf, size_t len)
{
    snprintf(buf, len, "must be %s %.6g and <= %.6g", k->lo_open ? ">" : ">=", k->lo, k->hi);
}

/* Parse value v[0..vlen) for key k into p. */
static int set_value(lce_params *p, int k, const char *v, size_t vlen, const where_t *w)
{
    const key_t_ *key = &KEYS[k];
    size_t nlen = strlen(key->name);
    char buf[128], q[200], rng[120];
    if (vlen == 0) return fail(w, key->name, nlen, "missing value");
    lce_params_quote(q, sizeof q, v, vlen);
    if (key->kind == K_ENUM || key->kind == K_BOOL) {
        for (int i = 0; key->words[i]; i++)
            if (strlen(key->words[i]) == vlen && memcmp(key->words[i], v, vlen) == 0) {
                *iptr(p, k) = i;
                return LCE_OK;
            }
        char list[160] = "";
        for (int i = 0; key->words[i]; i++) {
            strncat(list, i ? ", " : "", sizeof list - strlen(list) - 1);
            strncat(list, key->words[i], sizeof list - strlen(list) - 1);
        }
        return fail(w, key->name, nlen, "unknown word '%s' (one of: %s)", q, list);
    }
    if (vlen >= sizeof buf)
        return fail(w, key->name, nlen, "value too long (%zu bytes, at most %zu): '%s'", vlen,
                    sizeof buf - 1, q);
    memcpy(buf, v, vlen);
    buf[vlen] = '\0';
    char *end = NULL;
    errno = 0;
    if (key->kind == K_INT) {
        long x = strtol(buf, &end, 10);
        if (end == buf) return fail(w, key->name, nlen, "not an integer: '%s'", q);
        if (*end) {
            /* "40.0" or "4e1": a number, but this key counts something. */
            char *dend = NULL;
            (void)strtod(buf, &dend);
            if (!*dend)
                return fail(w, key->name, nlen,
                            "must be a whole number written without '.' or exponent: '%s'", q);
            return fail(w, key->name, nlen, "trailing garbage after the integer: '%s'", q);
        }
        if (errno == ERANGE || x < (long)key->lo || x > (long)key->hi) {
            range_text(key, rng, sizeof rng);
            return fail(w, key->name, nlen, "%s out of range: %s", q, rng);
        }
        *iptr(p, k) = (int)x;
        return LCE_OK;
    }
    /* Decimal only: strtod would also take hexadecimal floats ("0x1p-3"). */
    const char *digits = buf + (buf[0] == '+' || buf[0] == '-');
    if (digits[0] == '0' && (digits[1] == 'x' || digits[1] == 'X'))
        return fail(w, key->name, nlen, "not a decimal number: '%s'", q);
    double x = strtod(buf, &end);
    int range_err = errno == ERANGE;
    if (end == buf) return fail(w, key->name, nlen, "not a number: '%s'", q);
    if (*end) return fail(w, key->name, nlen, "trailing garbage after the number: '%s'", q);
    /* Overflow (1e400) and underflow to zero or a subnormal (1e-400) are refused, not rounded. */
    if (range_err) return fail(w, key->name, nlen, "'%s' cannot be represented as a double", q);
    if (!isfinite(x)) return fail(w, key->name, nlen, "not a finite number: '%s'", q);
    if (!range_ok(key, x)) {
        range_text(key, rng, sizeof rng);
        return fail(w, key->name, nlen, "%s out of range: %s", q, rng);
    }
    *dptr(p, k) = x;
    return LCE_OK;
}

static int is_space(char c) { return c == ' ' || c == '\t'; }

static int is_keychar(char c)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

/* One "key = value" (comment already removed, line already trimmed of CR). */
static int parse_assignment(lce_params *p, const char *s, size_t len, const where_t *w, int *seen)
{
    size_t a = 0, b = len;
    while (a < b && is_space(s[a])) a++;
    while (b > a && is_space(s[b - 1])) b--;
    if (a == b) return 1; /* blank */
    const char *eq = memchr(s + a, '=', b - a);
    size_t kend = eq ? (size_t)(eq - s) : b;
    size_t ka = a, kb = kend;
    while (kb > ka && is_space(s[kb - 1])) kb--;
    if (!eq) {
        size_t we = ka;
        while (we < b && !is_space(s[we])) we++;
        return fail(w, s + ka, we - ka, "missing '=' (expected 'key = value')");
    }
    if (kb == ka) return fail(w, "", 0, "missing key name before '='");
    for (size_t i = ka; i < kb; i++)
        if (!is_keychar(s[i])) return unknown_key(w, s + ka, kb - ka, ", bad character in the name");
    int k = find_key(s + ka, kb - ka);
    if (k < 0) return unknown_key(w, s + ka, kb - ka, "");
    size_t va = kend + 1, vb = b;
    while (va < vb && is_space(s[va])) va++;
    if (memchr(s + va, '=', vb - va)) return fail(w, s + ka, kb - ka, "more than one '=' on the line");
    if (seen && seen[k]) {
        return fail(w, s + ka, kb - ka, "duplicate key (first set on line %d)", seen[k]);
    }
    int rc = set_value(p, k, s + va, vb - va, w);
    if (rc != LCE_OK) return rc;
    if (seen) seen[k] = w->line;
    p->line_of[k] = w->file ? w->line : -1;
    return LCE_OK;
}

/* Record the file and scene name; refuse (rather than truncate) names that do not fit. */
static int set_name(lce_params *p, const char *path, char *err, size_t errlen)
{
    const char *base = strrchr(path, '/');
    base = base ? base + 1 : path;
    size_t n = strlen(base);
    if (n > 6 && strcmp(base + n - 6, ".scene") == 0) n -= 6;
    if (strlen(path) >= sizeof p->file || n >= sizeof p->name) {
        if (err && errlen)
            snprintf(err, errlen, "%s: cannot open: path longer than %zu bytes or scene name longer than %zu",
                     path, sizeof p->file - 1, sizeof p->name - 1);
        return LCE_EPARSE;
    }
    memcpy(p->name, base, n);
    p->name[n] = '\0';
    snprintf(p->file, sizeof p->file, "%s", path);
    return LCE_OK;
}

int lce_params_read_buffer(lce_params *p, const char *name, const char *buf, size_t len,
                           char *err, size_t errlen)
{
    where_t w = {name, 0, err, errlen};
    int seen[LCE_PARAMS_MAXKEYS] = {0};
    size_t pos = 0;
    int nset = 0;
    if (set_name(p, name, err, errlen) != LCE_OK) return LCE_EPARSE;
    if (len >= 3 && memcmp(buf, "\xEF\xBB\xBF", 3) == 0) pos = 3;
    while (pos < len) {
        w.line++;
        const char *nl = memchr(buf + pos, '\n', len - pos);
        size_t end = nl ? (size_t)(nl - buf) : len;
        size_t l = end - pos;
        const char *s = buf + pos;
        if (l > 0 && s[l - 1] == '\r') l--;
        if (memchr(s, '\0', l)) return fail(&w, "", 0, "binary data (NUL byte) in the scene file");
        for (size_t i = 0; i < l; i++) {
            unsigned char c = (unsigned char)s[i];
            if (c < 32 && c != '\t') return fail(&w, "", 0, "control character 0x%02x in the line", c);
        }
        const char *hash = memchr(s, '#', l);
        if (hash) l = (size_t)(hash - s);
        int rc = parse_assignment(p, s, l, &w, seen);
        if (rc < 0) return rc;
        if (rc == LCE_OK) nset++;
        pos = end + 1;
    }
    if (nset == 0) {
        snprintf(err, errlen, "%s: empty scene (no 'key = value' line)", name);
        return LCE_EPARSE;
    }
    return LCE_OK;
}

int lce_params_read_file(lce_params *p, const char *path, char *err, size_t errlen)
{
    struct stat st;
    if (stat(path, &st) != 0) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return LCE_EPARSE;
    }
    if (S_ISDIR(st.st_mode)) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(EISDIR));
        return LCE_EPARSE;
    }
    FILE *f = fopen(path, "rb");
    if (!f) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return LCE_EPARSE;
    }
    char *buf = lce_calloc((size_t)MAX_FILE_BYTES + 1, 1);
    if (!buf) {
        fclose(f);
        snprintf(err, errlen, "%s: cannot read: out of memory", path);
        return LCE_ENOMEM;
    }
    size_t n = fread(buf, 1, (size_t)MAX_FILE_BYTES + 1, f);
    int rerr = ferror(f);
    fclose(f);
    if (rerr) {
        lce_free(buf);
        snprintf(err, errlen, "%s: cannot read: %s", path, strerror(errno ? errno : EIO));
        return LCE_EPARSE;
    }
    if (n > (size_t)MAX_FILE_BYTES) {
        lce_free(buf);
        snprintf(err, errlen, "%s: cannot read: larger than %ld bytes", path, MAX_FILE_BYTES);
        return LCE_EPARSE;
    }
    int rc = lce_params_read_buffer(p, path, buf, n, err, errlen);
    lce_free(buf);
    return rc;
}

int lce_params_set(lce_params *p, const char *kv, char *err, size_t errlen)
{
    where_t w = {NULL, 0, err, errlen};
    size_t len = strlen(kv);
    for (size_t i = 0; i < len; i++)
        if ((unsigned char)kv[i] < 32 && kv[i] != '\t') return fail(&w, kv, len, "control character in the argument");
    if (!memchr(kv, '=', len)) return fail(&w, kv, len, "missing '=' (expected key=value)");
    if (memchr(kv, '#', len)) return fail(&w, kv, (size_t)((const char *)memchr(kv, '=', len) - kv), "'#' is not allowed in --set");
    return parse_assignment(p, kv, len, &w, NULL);
}

/* Cross-key error attributed to the place where key k was last set. */
static int cross_fail(const lce_params *p, int k, char *err, size_t errlen, const char *fmt, ...)
{
    char reason[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(reason, sizeof reason, fmt, ap);
    va_end(ap);
    where_t w = {p->line_of[k] < 0 ? NULL : p->file, p->line_of[k] > 0 ? p->line_of[k] : 0, err, errlen};
    if (w.file && !w.file[0]) w.file = "(defaults)";
    return fail(&w, KEYS[k].name, strlen(KEYS[k].name), "%s", reason);
}

static int kidx(const char *name) { return find_key(name, strlen(name)); }

int lce_params_key_error(const lce_params *p, const char *key, char *err, size_t errlen,
                         const char *reason)
{
    int k = kidx(key);
    if (k < 0) {
        snprintf(err, errlen, "%s: %s", p->file[0] ? p->file : "(defaults)", reason);
        return LCE_EPARSE;
    }
    return cross_fail(p, k, err, errlen, "%s", reason);
}

/* The later-set of two keys carries a cross-key error. */
static int later(const lce_params *p, int a, int b)
{
    int la = p->line_of[a] < 0 ? 1 << 30 : p->line_of[a];
    int lb = p->line_of[b] < 0 ? 1 << 30 : p->line_of[b];
    return lb >= la ? b : a;
}

int lce_params_validate(const lce_params *p, char *err, size_t errlen)
{
    int kf = kidx("lit_from"), kt = kidx("lit_to");
    if (!(p->lit_from < p->lit_to))
        return cross_fail(p, later(p, kf, kt), err, errlen,
                          "lit_from (%.6g) must be less than lit_to (%.6g)", p->lit_from, p->lit_to);
    if (p->pulse_off > 0 && !(p->pulse_on > 0))
        return cross_fail(p, later(p, kidx("pulse_on"), kidx("pulse_off")), err, errlen,
                          "pulse_on must be > 0 when pulse_off > 0");
    if (p->pulse_off > 0 && (p->pulse_on + p->pulse_off) * 1e7 < p->t_end)
        return cross_fail(p, kidx("pulse_off"), err, errlen, "more than 1e7 light switches before t_end");
    if (!(p->h < p->L))
        return cross_fail(p, later(p, kidx("h"), kidx("L")), err, errlen, "thickness h must be less than L");
    if ((double)p->n_s * (double)p->n_z > 4e6)
        return cross_fail(p, later(p, kidx("n_s"), kidx("n_z")), err, errlen,
                          "n_s*n_z = %.0f cells is more than 4e6", (double)p->n_s * p->n_z);
    if (p->t_end / p->dt_out > 1e7)
        return cross_fail(p, later(p, kidx("t_end"), kidx("dt_out")), err, errlen,
                          "t_end/dt_out = %.3g history rows is more than 1e7", p->t_end / p->dt_out);
    if (p->dt_shape > 0 && p->t_end / p->dt_shape > 1e5)
        return cross_fail(p, kidx("dt_shape"), err, errlen, "more than 1e5 shape snapshots");
    if (p->t_end / p->dt > 1e9)
        return cross_fail(p, later(p, kidx("t_end"), kidx("dt")), err, errlen, "more than 1e9 steps");
    if (p->dt_min > p->dt)
        return cross_fail(p, later(p, kidx("dt_min"), kidx("dt")), err, errlen, "dt_min must not exceed dt");
    if (p->bc == LCE_BC_CLAMPED_CLAMPED && p->tip_angle0 != 0)
        return cross_fail(p, kidx("tip_angle0"), err, errlen, "needs bc = clamped-free");
    return LCE_OK;
}

int lce_params_format(const lce_params *p, int k, char *buf, size_t len)
{
    if (k < 0 || k >= NKEYS) return -1;
    switch (KEYS[k].kind) {
    case K_DBL: return snprintf(buf, len, "%.17g", dget(p, k));
    case K_INT: return snprintf(buf, len, "%d", iget(p, k));
    default: {
        int v = iget(p, k);
        return snprintf(buf, len, "%s", (v >= 0 && KEYS[k].words[v]) ? KEYS[k].words[v] : "?");
    }
    }
}

int lce_params_write(const lce_params *p, char *buf, size_t len)
{
    size_t o = 0;
    char v[64];
    for (int k = 0; k < NKEYS; k++) {
        lce_params_format(p, k, v, sizeof v);
        /* Once full, only count (no pointer past the end of buf). */
        int n = o < len ? snprintf(buf + o, len - o, "%s = %s\n", KEYS[k].name, v)
                        : snprintf(NULL, 0, "%s = %s\n", KEYS[k].name, v);
        if (n < 0) return -1;
        o += (size_t)n;
    }
    return o < len ? (int)o : -1;
}

/* Legal values that look like another unit (or a typo): warn outside [lo, hi] (of |v|
 * when abs).  Each message has one %g for the value and may use a second, scale * v +
 * shift, for the value in the unit that was probably meant. */
static const struct {
    const char *key;
    int abs;
    double lo, hi, scale, shift;
    const char *msg;
} SUSPECT[] = {
    /* an angle in degrees: a light direction beyond a full turn means nothing new */
    {"alpha", 1, -1, 2 * LCE_PI, LCE_PI / 180, 0,
     "alpha = %g is beyond 2 pi: radians? (alpha is in radians; %g degrees would be alpha = %.10g)"},
    /* Celsius for kelvin: no LCE experiment runs below 150 K */
    {"T_env", 0, 150, 1e9, 1, 273.15, "T_env = %g K is below 150 K: kelvin? (if Celsius was meant, T_env = %.10g)"},
    {"T_0", 0, 150, 1e9, 1, 273.15, "T_0 = %g K is below 150 K: kelvin? (if Celsius was meant, T_0 = %.10g)"},
    /* intensity: 1e6 W/m^2 is 100 W/cm^2, a focused laser, far above any of the paper's */
    {"J", 0, -1, 1e6, 0, 0, "J = %g W/m^2 is above 1e6 W/m^2 (100 W/cm^2): W/m^2? (1 mW/cm^2 = 10 W/m^2)"},
    /* lengths in micrometres or millimetres written as metres */
    {"h", 0, -1, 1e-3, 0, 0, "h = %g m is thicker than 1 mm: metres? (a 10 um film is h = 10e-6; the model is for thin films)"},
    {"L", 0, -1, 0.5, 0, 0, "L = %g m is longer than 0.5 m: metres? (5 mm is L = 5e-3)"},
    {"w", 0, -1, 0.5, 0, 0, "w = %g m is wider than 0.5 m: metres? (5 mm is w = 5e-3)"},
    {"d", 0, -1, 1e-3, 0, 0, "d = %g m is a penetration depth above 1 mm: metres? (8 um is d = 8e-6)"},
    /* moduli in MPa, densities in g/cm^3, heat capacities in J/(g K) */
    {"E", 0, 1e4, 1e300, 0, 0, "E = %g Pa is below 10 kPa: pascal? (100 MPa is E = 100e6)"},
    {"rho", 0, 50, 1e300, 1000, 0, "rho = %g kg/m^3 is below 50 kg/m^3: kg/m^3? (if g/cm^3 was meant, rho = %.10g)"},
    {"c_s", 0, 50, 1e300, 1000, 0, "c_s = %g J/(kg K) is below 50: J/(kg K)? (if J/(g K) was meant, c_s = %.10g)"},
    /* strains in percent */
    {"C_ch", 0, -1, 0.1, 0.01, 0, "C_ch = %g is above 0.1: a fraction? (if percent was meant, C_ch = %.10g)"},
    {"C_th", 0, -1, 1e-2, 0.01, 0, "C_th = %g 1/K is above 1e-2 1/K: per kelvin? (if percent per kelvin was meant, C_th = %.10g)"},
    /* cm/s^2 for m/s^2 */
    {"gravity", 1, -1, 100, 0.01, 0, "gravity = %g m/s^2 is above 100 m/s^2 (10 g): m/s^2? (if cm/s^2 was meant, gravity = %.10g)"},
};

/* Keys that act only in a model that is not in force; values that look like a unit slip. */
void lce_params_warnings(const lce_params *p, lce_warnings *w)
{
    for (size_t i = 0; i < sizeof SUSPECT / sizeof *SUSPECT; i++) {
        int k = kidx(SUSPECT[i].key);
        double v = dget(p, k), a = SUSPECT[i].abs ? fabs(v) : v;
        if (a >= SUSPECT[i].lo && a <= SUSPECT[i].hi) continue;
        double meant = SUSPECT[i].scale * v + SUSPECT[i].shift;
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wformat-nonliteral"
        if (!strcmp(SUSPECT[i].key, "alpha")) lce_warn_add(w, SUSPECT[i].msg, v, v, meant);
        else lce_warn_add(w, SUSPECT[i].msg, v, meant);
#pragma GCC diagnostic pop
    }
    if (!p->decay && p->U_minus_Delta != 0.0)
        lce_warn_add(w, "U_minus_Delta = %g has no effect with decay = off (indirect heating "
                        "needs the relaxation term of eq. (2))", p->U_minus_Delta);
    if (!p->decay && p->tau != KEYS[kidx("tau")].def)
        lce_warn_add(w, "tau = %g s has no effect with decay = off", p->tau);
    /* decay = off itself: its bound is carried along the run (split_decay.c), said there */
    if (!p->inertia && p->eta > 0)
        lce_warn_add(w, "eta = %g Pa s has no effect with inertia = off (the quasi-static rod "
                        "has no strain rate)", p->eta);
    if (!p->inertia && p->rho_inf != 1.0)
        lce_warn_add(w, "rho_inf = %g has no effect with inertia = off", p->rho_inf);
    if (p->bc == LCE_BC_CLAMPED_CLAMPED && (p->tip_mass != 0 || p->tip_force_x != 0 || p->tip_force_y != 0))
        lce_warn_add(w, "tip_mass and tip_force_x/y have no effect with bc = clamped-clamped "
                        "(the end S = L is held)");
    else if (!p->inertia && p->gravity == 0 && p->tip_mass != 0)
        lce_warn_add(w, "tip_mass = %g kg has no effect with inertia = off and gravity = 0", p->tip_mass);
}
