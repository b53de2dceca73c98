/* lce_alloc.h -- the one allocator of the library.
 *
 * Every allocation in src/ goes through lce_calloc() and is released with lce_free(), so
 * that a test can make any one of them fail (fault injection: every constructor must then
 * unwind and return a clean error).  lce_calloc(n, size) returns zeroed memory for n
 * elements of `size` bytes, or NULL on overflow of n*size or when the system has none.
 * lce_free(NULL) does nothing.
 *
 * Test hook (Lua's ltests.c does the same; the library's one piece of global mutable
 * state, for tests only; its counters are atomic, so solvers on several threads (the
 * fit's Jacobian) count right, though which thread's call is the k-th is then a matter
 * of timing): lce_alloc_fail_at(k) makes the k-th call of
 * lce_calloc from now on return NULL (k >= 1; the calls after it succeed again),
 * lce_alloc_fail_at(0) disarms it.  lce_alloc_calls() counts the calls since the last
 * lce_alloc_fail_at, lce_alloc_live() the blocks taken and not yet released (a leak
 * check without valgrind).
 */
#ifndef LCE_ALLOC_H
#define LCE_ALLOC_H

#include <stddef.h>

void *lce_calloc(size_t n, size_t size);
void lce_free(void *ptr);

void lce_alloc_fail_at(long k);
long lce_alloc_calls(void);
long lce_alloc_live(void);

#endif
