/* lce_alloc.c -- the library's allocator and its fault-injection hook (lce_alloc.h). */
#include "lce_alloc.h"

#include <stdatomic.h>
#include <stdlib.h>

/* Atomic: the fit runs one solver per thread (fit.c), each allocating through here. */
static _Atomic long g_fail_at;   /* the call that fails (0: none), counted from the last arming */
static _Atomic long g_calls;     /* calls since the last lce_alloc_fail_at */
static _Atomic long g_live;      /* blocks taken, not yet released */

void *lce_calloc(size_t n, size_t size)
{
    if (++g_calls == g_fail_at) return NULL;
    void *p = calloc(n ? n : 1, size ? size : 1);
    if (p) g_live++;
    return p;
}

void lce_free(void *ptr)
{
    if (!ptr) return;
    g_live--;
    free(ptr);
}

void lce_alloc_fail_at(long k)
{
    g_fail_at = k > 0 ? k : 0;
    g_calls = 0;
}

long lce_alloc_calls(void) { return g_calls; }

long lce_alloc_live(void) { return g_live; }
