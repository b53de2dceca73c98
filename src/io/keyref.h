/* keyref.h -- the key reference: every scene key with its unit, meaning, allowed range,
 * default and the values the shipped scenes give it, and the conventions (angles,
 * faces, signs).  Plain text for `lcebeam keys`, Markdown for docs/keys.md (`make docs`;
 * a test fails when the committed file differs).  Everything comes from the one key
 * table (params.c, lce_params_key_info) and from the scene files data/NAME.scene, which the
 * build embeds (lce_scenes, generated into the build folder), so the reference is the
 * same wherever the program runs and cannot drift from the table.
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

/* Write the reference to f: markdown = 0 plain text (wrapped for a terminal), 1 the
 * Markdown of docs/keys.md.  only (n names, n = 0: all) restricts it to those keys,
 * without the conventions.  LCE_OK, LCE_EARG (a name in only is not a key: *bad points
 * to it), LCE_ENOMEM or LCE_EIO (a write failed). */
int lce_keyref_write(FILE *f, int markdown, const char *const *only, int n, const char **bad);

#endif
