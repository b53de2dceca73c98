/* output_fmt.c -- "%.17g" of a double without printf (output.h, lce_fmt_g17).
 *
 * The tables' rows are printed with %.17g (every value round-trips); glibc's printf spends
 * ~3.4k instructions on one value (multi-precision digit generation): 7 % of the oscill
 * scene's instructions went to its history rows.  Here the 17 significant digits are
 * computed exactly in 128-bit integers: |v| = m 2^e (m < 2^53), D = |v| 10^k =
 * m 5^k 2^(e+k) for the k that puts D in [1e16, 1e17), rounded to nearest, ties to even
 * (printf's rounding in the default mode), then laid out as %g does (exponent X < -4 or
 * X >= 17: d.ddde+XX, else fixed; trailing zeros and a bare point removed).  m 5^k fits
 * 128 bits for k <= 32, i.e. |v| >= ~1e-16; zero is "0" or "-0"; non-finite values,
 * |v| >= 1e16 and |v| < 1e-16 go to snprintf.  The result is byte-identical to
 * snprintf(buf, 25, "%.17g", v) (test_output checks it on random bit patterns, decimal
 * boundaries and exact ties). */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "output.h"

typedef unsigned __int128 u128;

static const uint64_t POW5[28] = {
    1ULL, 5ULL, 25ULL, 125ULL, 625ULL, 3125ULL, 15625ULL, 78125ULL, 390625ULL, 1953125ULL,
    9765625ULL, 48828125ULL, 244140625ULL, 1220703125ULL, 6103515625ULL, 30517578125ULL,
    152587890625ULL, 762939453125ULL, 3814697265625ULL, 19073486328125ULL,
    95367431640625ULL, 476837158203125ULL, 2384185791015625ULL, 11920928955078125ULL,
    59604644775390625ULL, 298023223876953125ULL, 1490116119384765625ULL,
    7450580596923828125ULL};

#define E16 10000000000000000ULL
#define E17 100000000000000000ULL

/* D = round(m 2^e 10^k) (ties to even), its floor into *fl; 0 where it does not fit */
static uint64_t scaled(uint64_t m, int e, int k, uint64_t *fl)
{
    u128 p = (u128)m * POW5[k < 27 ? k : 27];
    if (k > 27) p *= POW5[k - 27];
    const int s = -(e + k);          /* D = p 2^-s */
    if (s <= 0) return *fl = s > -4 ? (uint64_t)(p << -s) : 0;
    if (s >= 127) return *fl = 0;
    u128 q = p >> s, r = p - (q << s), half = (u128)1 << (s - 1);
    *fl = (uint64_t)q;
    if (r > half || (r == half && (q & 1))) q++;
    return (uint64_t)q;
}

int lce_fmt_g17(char *buf, double v)
{
    const double a = fabs(v);
    if (a == 0.0) {   /* "0", "-0" */
        char *b = buf;
        if (signbit(v)) *b++ = '-';
        *b++ = '0';
        *b = '\0';
        return (int)(b - buf);
    }
    if (!(a >= 1e-16 && a < 1e16)) return snprintf(buf, 25, "%.17g", v);
    int e2;
    const double f = frexp(a, &e2);
    const uint64_t m = (uint64_t)ldexp(f, 53);
    const int e = e2 - 53;
    int X = (int)floor(log10(a)), k;
    uint64_t D = 0;
    for (int tries = 0; tries < 3; tries++) {
        k = 16 - X;
        if (k < 0 || k > 32) return snprintf(buf, 25, "%.17g", v);
        uint64_t fl;
        D = scaled(m, e, k, &fl);
        if (fl == 0) return snprintf(buf, 25, "%.17g", v);
        if (fl < E16) X--;          /* the exponent is that of the value rounded */
        else if (fl >= E17) X++;
        else break;
    }
    if (D == E17) {   /* rounded up to the next power of ten */
        D = E16;
        X++;
    }
    if (D < E16 || D >= E17) return snprintf(buf, 25, "%.17g", v);
    char dg[17];
    for (int i = 16; i >= 0; i--) {
        dg[i] = (char)('0' + D % 10);
        D /= 10;
    }
    int nd = 17;
    while (nd > 1 && dg[nd - 1] == '0') nd--;
    char *b = buf;
    if (v < 0) *b++ = '-';
    if (X < -4 || X >= 17) {
        *b++ = dg[0];
        if (nd > 1) {
            *b++ = '.';
            memcpy(b, dg + 1, (size_t)(nd - 1));
            b += nd - 1;
        }
        *b++ = 'e';
        *b++ = X < 0 ? '-' : '+';
        const int ax = X < 0 ? -X : X;
        if (ax >= 100) *b++ = (char)('0' + ax / 100);
        *b++ = (char)('0' + ax / 10 % 10);
        *b++ = (char)('0' + ax % 10);
    } else if (X >= 0) {
        memcpy(b, dg, (size_t)(X + 1));
        b += X + 1;
        if (nd > X + 1) {
            *b++ = '.';
            memcpy(b, dg + X + 1, (size_t)(nd - X - 1));
            b += nd - X - 1;
        }
    } else {
        *b++ = '0';
        *b++ = '.';
        for (int i = 0; i < -X - 1; i++) *b++ = '0';
        memcpy(b, dg, (size_t)nd);
        b += nd;
    }
    *b = '\0';
    return (int)(b - buf);
}

void lce_fmt_put(char *buf, size_t len, size_t *o, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(buf + *o, *o < len ? len - *o : 0, fmt, ap);
    va_end(ap);
    if (n > 0) *o += (size_t)n;
}
