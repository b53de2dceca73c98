/* fit_ident.c -- what the data determine (fit.h): the singular directions of the
 * weighted Jacobian in x, the combination of keys the data fix where they cannot
 * separate them and the model columns that would; the eigen-solver behind it and the
 * Student-t quantile of the intervals. */
#include "fit_impl.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "lce_alloc.h"
#include "split.h"

void fit_eig(int K, double *a, double *ev, double *vt)
{
    double v[LCE_FIT_MAXKEY * LCE_FIT_MAXKEY];
    for (int i = 0; i < K; i++)
        for (int j = 0; j < K; j++) v[i * K + j] = i == j;
    for (int sweep = 0; sweep < 60; sweep++) {
        double off = 0.0, diag = 0.0;
        for (int i = 0; i < K; i++) {
            diag += a[i * K + i] * a[i * K + i];
            for (int j = i + 1; j < K; j++) off += a[i * K + j] * a[i * K + j];
        }
        if (off <= 1e-32 * diag || off == 0.0) break;
        for (int p = 0; p < K; p++)
            for (int q = p + 1; q < K; q++) {
                double apq = a[p * K + q];
                if (apq == 0.0) continue;
                double th = 0.5 * (a[q * K + q] - a[p * K + p]) / apq;
                double t = (th >= 0 ? 1.0 : -1.0) / (fabs(th) + sqrt(th * th + 1.0));
                double c = 1.0 / sqrt(t * t + 1.0), s = t * c;
                for (int k = 0; k < K; k++) {   /* a <- a G (columns p, q) */
                    double akp = a[k * K + p], akq = a[k * K + q];
                    a[k * K + p] = c * akp - s * akq;
                    a[k * K + q] = s * akp + c * akq;
                }
                for (int k = 0; k < K; k++) {   /* a <- G^T a (rows p, q) */
                    double apk = a[p * K + k], aqk = a[q * K + k];
                    a[p * K + k] = c * apk - s * aqk;
                    a[q * K + k] = s * apk + c * aqk;
                }
                for (int k = 0; k < K; k++) {   /* v <- v G: column j of v the j-th vector */
                    double vkp = v[k * K + p], vkq = v[k * K + q];
                    v[k * K + p] = c * vkp - s * vkq;
                    v[k * K + q] = s * vkp + c * vkq;
                }
            }
    }
    int idx[LCE_FIT_MAXKEY];
    for (int i = 0; i < K; i++) idx[i] = i;
    for (int i = 0; i < K; i++)   /* descending */
        for (int j = i + 1; j < K; j++)
            if (a[idx[j] * K + idx[j]] > a[idx[i] * K + idx[i]]) { int t = idx[i]; idx[i] = idx[j]; idx[j] = t; }
    for (int i = 0; i < K; i++) {
        ev[i] = a[idx[i] * K + idx[i]];
        double sg = 0.0;   /* sign: the largest component positive, for stable messages */
        for (int k = 0; k < K; k++)
            if (fabs(v[k * K + idx[i]]) > fabs(sg)) sg = v[k * K + idx[i]];
        for (int k = 0; k < K; k++) vt[i * K + k] = (sg < 0 ? -1.0 : 1.0) * v[k * K + idx[i]];
    }
}

/* ---- Student's t ------------------------------------------------------------------ */

/* Continued fraction of the regularized incomplete beta function (modified Lentz). */
static double betacf(double a, double b, double x)
{
    const double tiny = 1e-300;
    double qab = a + b, qap = a + 1.0, qam = a - 1.0, c = 1.0, d = 1.0 - qab * x / qap;
    if (fabs(d) < tiny) d = tiny;
    d = 1.0 / d;
    double h = d;
    for (int m = 1; m <= 300; m++) {
        double m2 = 2.0 * m, aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 + aa * d; if (fabs(d) < tiny) d = tiny;
        c = 1.0 + aa / c; if (fabs(c) < tiny) c = tiny;
        d = 1.0 / d; h *= d * c;
        aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 + aa * d; if (fabs(d) < tiny) d = tiny;
        c = 1.0 + aa / c; if (fabs(c) < tiny) c = tiny;
        d = 1.0 / d;
        double del = d * c;
        h *= del;
        if (fabs(del - 1.0) < 1e-15) break;
    }
    return h;
}

static double ibeta(double a, double b, double x)
{
    if (x <= 0.0) return 0.0;
    if (x >= 1.0) return 1.0;
    double bt = exp(lgamma(a + b) - lgamma(a) - lgamma(b) + a * log(x) + b * log1p(-x));
    if (x < (a + 1.0) / (a + b + 2.0)) return bt * betacf(a, b, x) / a;
    return 1.0 - bt * betacf(b, a, 1.0 - x) / b;
}

double lce_fit_t95(int dof)
{
    if (dof <= 0) return 1.959963984540054;
    double lo = 1.9, hi = 20.0;   /* P(|T| > q) = I_{n/(n+q^2)}(n/2, 1/2) = 0.05 */
    if (dof < 3) hi = 10000.0;
    for (int it = 0; it < 200; it++) {
        double q = 0.5 * (lo + hi), n = dof;
        if (ibeta(0.5 * n, 0.5, n / (n + q * q)) > 0.05) lo = q;
        else hi = q;
    }
    return 0.5 * (lo + hi);
}

/* ---- identifiability --------------------------------------------------------------- */

/* The history columns a measurement could give (fit_data.c accepts more). */
static const char *const MEASURABLE[] = {"tip_x", "tip_y", "tip_theta", "stress", "T_max", "T_probe", "nc_avg",
                                         "nc_probe", "deps_probe", "kappa_s_probe", "tip_vy", NULL};

/* "zeta*C_th", "C_ch/Gamma^0.5", "E + 2.1*h", or the direction that changes nothing. */
static void combination(const lce_fit_result *r, const double *v, const int *inv, int n, const double *scale,
                        char *buf, size_t len)
{
    const int K = r->nkey;
    if (n == 2 && r->logs[inv[0]] == r->logs[inv[1]]) {
        const int a = inv[0], b = inv[1];
        double e = -v[a] / v[b];
        const char *na = lce_params_key(r->key[a]), *nb = lce_params_key(r->key[b]);
        if (r->logs[a]) {
            if (fabs(e - 1.0) < 0.02) snprintf(buf, len, "%s*%s", na, nb);
            else if (fabs(e + 1.0) < 0.02) snprintf(buf, len, "%s/%s", na, nb);
            else snprintf(buf, len, "%s*%s^%.3g", na, nb, e);
        } else {
            snprintf(buf, len, "%s %s %.3g*%s", na, e * scale[a] / scale[b] < 0 ? "-" : "+",
                     fabs(e * scale[a] / scale[b]), nb);
        }
        return;
    }
    size_t o = 0;
    o += (size_t)snprintf(buf + o, len - o, "everything but the direction (");
    for (int k = 0; k < K && o < len; k++) {
        if (fabs(v[k]) < 1e-3) continue;
        o += (size_t)snprintf(buf + o, o < len ? len - o : 0, "%s%s%s %+.2f", o > 31 ? ", " : "", r->logs[k] ? "ln " : "",
                              lce_params_key(r->key[k]), v[k]);
    }
    if (o < len) snprintf(buf + o, len - o, ")");
}

void fit_identify(lce_fit_result *r, const lce_fit_data *d, const double *d_all, const double *noise,
                  const double *scale)
{
    const int K = r->nkey, NH = lce_split_history_ncol();
    for (int i = 0; i < K; i++) {
        const double *v = r->vt + (size_t)i * K;
        int inv[LCE_FIT_MAXKEY], n = 0;
        double vmax = 0.0;
        for (int k = 0; k < K; k++) vmax = fmax(vmax, fabs(v[k]));
        for (int k = 0; k < K; k++)
            if (fabs(v[k]) >= 0.2 * vmax) inv[n++] = k;
        char keys[256] = "", combo[320], sep[256] = "";
        size_t o = 0;
        for (int j = 0; j < n; j++)
            o += (size_t)snprintf(keys + o, sizeof keys - (o < sizeof keys ? o : sizeof keys), "%s%s",
                                  j == 0 ? "" : j == n - 1 ? " and " : ", ", lce_params_key(r->key[inv[j]]));
        if (!r->undetermined[i]) {
            double sx = 1.0 / r->sv[i];   /* the error along this direction, in x */
            if (n >= 2 && sx > 0.5) {
                combination(r, v, inv, n, scale, combo, sizeof combo);
                lce_warn_add(&r->warn, "%s are only weakly separated by these data: along one direction of them the "
                             "error is %.2g in %s (the determined part is %s)", keys, sx,
                             r->logs[inv[0]] ? "ln" : "scaled units", combo);
            }
            continue;
        }
        for (int j = 0; j < n; j++) {
            int k = inv[j];
            r->se[k] = INFINITY;
            r->lo95[k] = r->hi95[k] = NAN;
            for (int b = 0; b < K; b++) r->corr[k * K + b] = r->corr[b * K + k] = NAN;
        }
        /* the model columns that change along v by well over their own error */
        o = 0;
        for (int m = 0; MEASURABLE[m]; m++) {
            int h = -1, in_data = 0;
            for (int c = 0; c < NH; c++)
                if (!strcmp(lce_split_history_col(c), MEASURABLE[m])) h = c;
            for (int c = 0; c < d->ncol; c++) in_data |= d->col[c] == h;
            if (h < 0 || in_data || !(noise[h] > 0)) continue;
            double s2 = 0.0;
            for (int t = 0; t < d->nrow; t++) {
                double dv = 0.0;
                for (int k = 0; k < K; k++) dv += d_all[((size_t)t * NH + h) * K + k] * v[k];
                s2 += dv * dv;
            }
            double ratio = sqrt(s2 / d->nrow) / noise[h];
            if (isfinite(ratio) && ratio > 3.0 && o < sizeof sep)
                o += (size_t)snprintf(sep + o, sizeof sep - o, "%s%s", o ? ", " : "", MEASURABLE[m]);
        }
        if (n == 1) {
            lce_warn_add(&r->warn, "%s is not determined by these data (no value changes with it beyond the model's own "
                         "error; singular value %.3g, floor %.3g)%s%s%s", keys, r->sv[i], r->sv_floor,
                         sep[0] ? "; data in " : "", sep, sep[0] ? " would determine it" : "");
            continue;
        }
        combination(r, v, inv, n, scale, combo, sizeof combo);
        lce_warn_add(&r->warn, "%s are not separately determined by these data (singular value %.3g, below the "
                     "Jacobian's own error %.3g): only %s is; %s%s", keys, r->sv[i], r->sv_floor, combo,
                     sep[0] ? sep : "no history column at these times would separate them (another experiment: "
                                     "another light, geometry or time span)",
                     sep[0] ? " data would separate them" : "");
    }
}
