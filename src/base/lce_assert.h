/* lce_assert.h -- LCE_ASSERT(cond): the invariants the comments state (an index inside
 * the band, sizes that agree, a monotone mesh, ...), checked when the library is built
 * with -DLCE_CHECKS (`make asan` does) and compiled away otherwise, so that release
 * numerics and speed are untouched.  A failed check is a programming error, not bad
 * input: it prints the condition and its place on stderr and aborts (the one place
 * below main.c that prints or ends the process, and only in checking builds). */
#ifndef LCE_ASSERT_H
#define LCE_ASSERT_H

#ifdef LCE_CHECKS
#include <stdio.h>
#include <stdlib.h>
#define LCE_ASSERT(c)                                                                    \
    ((c) ? (void)0                                                                       \
         : (fprintf(stderr, "%s:%d: LCE_ASSERT(%s) failed\n", __FILE__, __LINE__, #c), \
            abort()))
#else
#define LCE_ASSERT(c) ((void)0)
#endif

#endif
