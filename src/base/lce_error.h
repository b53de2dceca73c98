/* lce_error.h -- status codes shared by every module.  Negative = failure. */
#ifndef LCE_ERROR_H
#define LCE_ERROR_H

#include <stddef.h>

enum {
    LCE_OK = 0,
    LCE_ENOMEM = -1,   /* allocation failed */
    LCE_EPARSE = -2,   /* bad scene input (message in the caller's buffer) */
    LCE_ENEWTON = -3,  /* Newton did not converge */
    LCE_ENAN = -4,     /* NaN or Inf produced by a stage */
    LCE_ELAPACK = -5,  /* factorization failed (singular / not positive definite) */
    LCE_ESPLIT = -6,   /* staggered iteration did not converge */
    LCE_EIO = -7,      /* output file could not be written */
    LCE_EINTR = -8,    /* interrupted (SIGINT, SIGTERM, SIGHUP) */
    LCE_EDTMIN = -9,   /* step rejected down to dt_min */
    LCE_EARG = -10,    /* invalid argument to a constructor */
    LCE_EBUSY = -11,   /* the output folder is locked by another run */
    LCE_EEXIST = -12   /* the output folder holds a complete run (and no --force) */
};

const char *lce_strerror(int code);

/* The message of a failure, printf(fmt, ...), into the caller's buffer err (errlen bytes,
 * cut and NUL-terminated); nothing when err is NULL or errlen is 0. */
void lce_errmsg(char *err, size_t errlen, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

#endif
