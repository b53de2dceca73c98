/* keyref.h -- the shipped scenes data/NAME.scene, which the build embeds (lce_scenes,
 * generated into the build folder): the API's lcebeam_scene_load_builtin, and through
 * it the key reference of `lcebeam keys` and docs/keys.md (src/cli/main_keys.c).
 */
#ifndef LCE_KEYREF_H
#define LCE_KEYREF_H

#include <stdio.h>

/* The shipped scenes, embedded at build time: name ("bend"), path ("data/bend.scene")
 * and the file's text.  Sorted by name. */
typedef struct {
    const char *name, *path, *text;
} lce_scene_src;
extern const lce_scene_src lce_scenes[];
extern const int lce_nscenes;

#endif
