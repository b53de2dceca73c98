/* params.h -- the scene: every parameter of a run, parsed once, read-only after.
 *
 * Keys and defaults: the paper's Table 2, SI units (docs/keys.md, `lcebeam keys`).
 * One table in params.c lists every key with its type, default, valid range, unit and
 * meaning; the parser, the printer (`lcebeam params`), the validation and the key
 * reference all read it.  Adding a key is one line there (and a field here), then
 * `make docs` regenerates docs/keys.md.
 */
#ifndef LCE_PARAMS_H
#define LCE_PARAMS_H

#include <stddef.h>

#include "lce_error.h"
#include "lce_warn.h"

typedef enum { LCE_BC_CLAMPED_CLAMPED = 0, LCE_BC_CLAMPED_FREE = 1 } lce_bc;
typedef enum { LCE_FX_BOTH = 0, LCE_FX_CHEMICAL = 1, LCE_FX_THERMAL = 2 } lce_effects;
typedef enum { LCE_HEAT_AUTO = 0, LCE_HEAT_CN = 1, LCE_HEAT_LUMPED = 2 } lce_heat_model;
typedef enum { LCE_RODSOLVE_AUTO = 0, LCE_RODSOLVE_NEWTON = 1 } lce_rod_solver;

#define LCE_PARAMS_MAXKEYS 96

typedef struct {
    /* geometry and material [SI] (Table 2) */
    double L, w, h;          /* length, width, thickness [m] */
    double E, rho;           /* Young's modulus [Pa], density [kg/m^3] */
    double tau, Gamma, d;    /* cis lifetime [s], absorption const [m^2/J], penetration depth [m] */
    double zeta;             /* heating constant [1/m], eq. (4) */
    double C_th, C_ch;       /* thermal [1/K] and chemical [-] contraction, eq. (1) */
    double c_s, k_a, h_c;    /* specific heat [J/(kg K)], conductivity [W/(m K)], convection [W/(m^2 K)] */
    double T_env, T_0;       /* environment and initial temperature [K] */
    double U_minus_Delta;    /* indirect heating energy [J/m^3], eq. (4) */
    /* light */
    double J;                /* incident intensity Jbar [W/m^2] */
    double alpha;            /* light direction from vertical [rad] */
    double lit_from, lit_to; /* lit part of the beam [fraction of L] */
    double pulse_on, pulse_off; /* pulse train [s]; pulse_off = 0: steady light */
    int shadow;              /* 1: self-shadowing on (light_shade.c); 0: the paper */
    /* model switches */
    lce_bc bc;
    lce_effects effects;
    int decay;               /* 1: n_c/tau term of eq. (2) on */
    int inertia;             /* 1: dynamics (eqs. 8-9), 0: quasi-static */
    double tip_angle0;       /* initial uniform-curvature arc, end angle [rad] */
    double gravity;          /* along -e2 [m/s^2] */
    double damping;          /* viscous damping rate [1/s]: force -damping*rho*A*v per length */
    double eta;              /* Kelvin-Voigt viscosity [Pa s]: N += eta A deps/dt, M += eta I dkappa/dt */
    double rho_inf;          /* generalized-alpha spectral radius at infinite frequency [-], 1 = none */
    double tip_mass;         /* point mass at S = L [kg] (inertia and gravity) */
    double tip_force_x, tip_force_y; /* dead load at S = L [N] */
    /* run and output */
    double t_end, dt_out;    /* [s] */
    double dt_shape;         /* interval between shape/profile snapshots [s]; 0 = none */
    double probe_S;          /* probe cross-section for history columns [fraction of L] */
    double metrics_window;   /* oscillation metrics over the last metrics_window t_end [-] */
    /* discretization and solver */
    int n_s, n_z;            /* elements along S, layers through the thickness */
    int quad_s;              /* cross-sections per element: 1 midpoint, 2 Gauss points */
    double mesh_grade;       /* element size ratio last/first (>= 1: finer at the clamp) */
    double dt;               /* fixed step, or largest step when adapt = on [s] */
    double dt_min;           /* smallest step before giving up [s] */
    int adapt;               /* 1: adaptive step with rtol/atol */
    double rtol, atol;       /* local error tolerances of the adaptive step */
    double split_tol;        /* relative change of curvature/stretch ending the split iteration */
    int split_max;           /* split iterations before the step is retried smaller */
    lce_heat_model heat_model;
    lce_rod_solver rod_solver; /* auto: the closed form where it fits (rod.h); newton: never */
    double tol;              /* accuracy target: n_s, n_z raised to meet it (split_tol.c); 0 = off */
    /* where each key was last set, for error messages: line_of[k] > 0 a line of `file`,
     * -1 the command line (--set), 0 the default.  Not a physical parameter. */
    char name[64];           /* scene name: the file's base name without ".scene" */
    char file[256];
    int line_of[LCE_PARAMS_MAXKEYS];
} lce_params;


/* Fill p with the defaults of the key table (no scene-specific values). */
void lce_params_defaults(lce_params *p);

/* Parse a scene file into p (on top of the defaults already in p).
 * On failure returns LCE_EPARSE and writes one line "FILE:LINE: key 'x': reason"
 * (no newline) into err (errlen bytes).  Validation of ranges happens here for each key;
 * cross-key checks happen in lce_params_validate(). */
int lce_params_read_file(lce_params *p, const char *path, char *err, size_t errlen);

/* Parse an in-memory buffer as if it were the file `name` (used by tests and the fuzzer). */
int lce_params_read_buffer(lce_params *p, const char *name, const char *buf, size_t len,
                           char *err, size_t errlen);

/* Apply one "key=value" from the command line: "--set: key 'x': reason" on failure. */
int lce_params_set(lce_params *p, const char *kv, char *err, size_t errlen);

/* Cross-key checks (lit_from < lit_to, sizes, ...).  Errors name the file/line where the
 * offending key was last set, so call it after all files and --set were applied. */
int lce_params_validate(const lce_params *p, char *err, size_t errlen);

/* A located error for key `key` (where it was last set: "FILE:LINE: key 'x': reason",
 * "--set: key 'x': reason" or "FILE: key 'x': reason" for a default).  Returns
 * LCE_EPARSE.  For checks made outside this module (the mesh). */
int lce_params_key_error(const lce_params *p, const char *key, char *err, size_t errlen,
                         const char *reason);

/* Write every parameter as a valid scene file ("key = value" lines, %.17g). */
int lce_params_write(const lce_params *p, char *buf, size_t len);

/* Number of keys and their names, for the summary and for tests. */
int lce_params_nkeys(void);
const char *lce_params_key(int i);
/* What the key table says of key i (for `lcebeam keys` and docs/keys.md): name, SI unit
 * ("-": none), one-line meaning, kind (LCE_KEY_REAL, _INT or _WORD; words: the allowed
 * words, NULL-terminated, the default is words[(int)def]), default and valid range
 * (lo < v when lo_open, else lo <= v; v <= hi).  LCE_OK, or LCE_EARG for a bad i. */
enum { LCE_KEY_REAL = 0, LCE_KEY_INT = 1, LCE_KEY_WORD = 2 };
typedef struct {
    const char *name, *unit, *doc;
    const char *group;      /* heading of the key's group ("Light", ...) */
    int kind;
    const char *const *words;
    double def, lo, hi;
    int lo_open;
} lce_key_info;
int lce_params_key_info(int i, lce_key_info *info);
/* The key nearest to name[0..len) by edit distance (case ignored), if it is a likely slip
 * (1 edit for names under 4 characters, else 2); NULL otherwise. */
const char *lce_params_suggest(const char *name, size_t len);
/* At most 40 bytes of s[0..len) into out (outlen bytes, NUL-terminated), non-printables
 * escaped as \xNN and a longer text cut with "...": a key or value quoted in a one-line
 * message (the scene and sweep parsers). */
void lce_params_quote(char *out, size_t outlen, const char *s, size_t len);

/* Warnings on settings that are legal but have no effect or look wrong (lce_warn.h),
 * appended to w. */
void lce_params_warnings(const lce_params *p, lce_warnings *w);

/* Format the value of key i into buf (same text as lce_params_write uses). */
int lce_params_format(const lce_params *p, int i, char *buf, size_t len);

/* Derived quantities used by every stage. */
static inline double lce_area(const lce_params *p) { return p->w * p->h; }
static inline double lce_inertia(const lce_params *p) { return p->w * p->h * p->h * p->h / 12.0; }

#endif
