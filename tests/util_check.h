/* util_check.h -- the main() every Check suite shares. */
#ifndef LCE_TEST_UTIL_CHECK_H
#define LCE_TEST_UTIL_CHECK_H

#include <check.h>

/* Run su with CK_NORMAL output (Check's environment -- CK_FORK, CK_RUN_SUITE, CK_RUN_CASE,
 * CK_DEFAULT_TIMEOUT, CK_TIMEOUT_MULTIPLIER -- applies as ever), free the runner, and give
 * main's exit status: EXIT_SUCCESS iff no test failed. */
int check_run(Suite *su);

#endif
