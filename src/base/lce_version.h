/* lce_version.h -- what this build of lcebeam is.  The version lives in one place, the
 * file VERSION at the top of the repository; the Makefile bakes it and `git describe`
 * of the checkout (or .tarball-version in a tarball made by `make dist`, else "unknown")
 * into a generated file of the build folder. */
#ifndef LCE_VERSION_H
#define LCE_VERSION_H

extern const char lce_version[];   /* "0.3.0" */
extern const char lce_build[];     /* "6a549c4-dirty", a tag description, or "unknown" */

#endif
