/* lce_alloc.c -- the library's allocator and its fault-injection hook (lce_alloc.h).
 * The counters are atomic: runs in several threads at once allocate through here, and
 * the counts (and the leak check) stay exact; the hook itself is for single-threaded
 * tests only. */
#include "lce_alloc.h"

#include <stdatomic.h>
#include <stdlib.h>

static atomic_long g_fail_at;   /* the call that fails (0: none), counted from the last arming */
static atomic_long g_calls;     /* calls since the last lce_alloc_fail_at */
static atomic_long g_live;      /* blocks taken, not yet released */

void *lce_calloc(size_t n, size_t size)
{
    long k = atomic_fetch_add_explicit(&g_calls, 1, memory_order_relaxed) + 1;
    if (k == atomic_load_explicit(&g_fail_at, memory_order_relaxed)) return NULL;
    void *p = calloc(n ? n : 1, size ? size : 1);
    if (p) atomic_fetch_add_explicit(&g_live, 1, memory_order_relaxed);
    return p;
}

void lce_free(void *ptr)
{
    if (!ptr) return;
    atomic_fetch_sub_explicit(&g_live, 1, memory_order_relaxed);
    free(ptr);
}

void lce_alloc_fail_at(long k)
{
    atomic_store(&g_fail_at, k > 0 ? k : 0);
    atomic_store(&g_calls, 0);
}

long lce_alloc_calls(void) { return atomic_load(&g_calls); }

long lce_alloc_live(void) { return atomic_load(&g_live); }
