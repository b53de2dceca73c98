/* lce_error.c -- text for the status codes of lce_error.h, and a failure's message. */
#include "lce_error.h"

#include <stdarg.h>
#include <stdio.h>

const char *lce_strerror(int code)
{
    switch (code) {
    case LCE_OK: return "success";
    case LCE_ENOMEM: return "out of memory";
    case LCE_EPARSE: return "bad input";
    case LCE_ENEWTON: return "Newton iteration did not converge";
    case LCE_ENAN: return "NaN or Inf in the solution";
    case LCE_ELAPACK: return "matrix factorization failed";
    case LCE_ESPLIT: return "staggered iteration did not converge";
    case LCE_EIO: return "cannot write output";
    case LCE_EINTR: return "interrupted";
    case LCE_EDTMIN: return "step size fell below dt_min";
    case LCE_EARG: return "invalid argument";
    case LCE_EBUSY: return "output folder in use by another run";
    case LCE_EEXIST: return "output folder holds a complete run";
    default: return "unknown error";
    }
}

void lce_errmsg(char *err, size_t errlen, const char *fmt, ...)
{
    if (!err || !errlen) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
}
