/* checkpoint.h -- a run's complete solver state in one file, to continue the run.
 *
 * lce_split_run writes DIR/checkpoint.partial.bin at output times (at most once a second
 * of wall time) and at the end of the run, whatever ended it; the file is replaced
 * atomically (written beside it, then renamed), and committed with the run's other files
 * as DIR/checkpoint.bin.  Format (docs/checkpoint.md), native byte order:
 *   header  "LCEBCKPT", u32 format version (1), u32 0x01020304 (byte order),
 *           u8 sizeof(int), sizeof(long), sizeof(double), 0, u32 records,
 *           u64 payload bytes, u64 FNV-1a 64 of the payload
 *   payload records, each: u16 name length, name, u8 type ('d' double, 'i' int,
 *           'l' long, 'c' char), u64 count, count values
 *   records "ckpt.params" (the full parameter set as a scene file), "ckpt.meta"
 *           ("key\tvalue" lines: t, run_id, scene, version, table NAME BYTES), then
 *           every array of lce_split_state, by name.
 * Reading verifies all of it; restoring copies each array into the live state by name
 * and refuses a checkpoint whose arrays differ in name, type or count from the run's.
 * The writer allocates nothing (the time loop calls it).
 */
#ifndef LCE_CHECKPOINT_H
#define LCE_CHECKPOINT_H

#include <stddef.h>

#include "lce_state.h"
#include "output.h"
#include "params.h"

#define LCE_CKPT_TABLES 8

typedef struct {
    double t;                                 /* time of the state [s] */
    char run_id[LCE_RUN_ID_LEN];              /* the run that wrote it */
    char scene[64];
    char version[32];                         /* lcebeam version that wrote it */
    int ntab;
    char tab[LCE_CKPT_TABLES][32];            /* its tables ("history", ...) */
    long long tab_bytes[LCE_CKPT_TABLES];     /* their length in whole rows at t */
} lce_ckpt_meta;

/* Store p, m (t and tables; run id, scene, version filled in here) and the arrays of st
 * as the run's checkpoint in o's folder.  LCE_OK or LCE_EIO. */
int lce_ckpt_write(lce_out *o, const lce_params *p, const lce_state *st, const lce_ckpt_meta *m);

typedef struct lce_ckpt lce_ckpt;

/* Read and verify the checkpoint file at path.  LCE_OK; LCE_EPARSE (not a checkpoint of
 * this format, corrupt, truncated: err says which) or LCE_EIO (cannot read it), with
 * *c NULL. */
int lce_ckpt_read(lce_ckpt **c, const char *path, char *err, size_t errlen);
const char *lce_ckpt_params(const lce_ckpt *c);          /* the scene text */
const lce_ckpt_meta *lce_ckpt_get_meta(const lce_ckpt *c);
/* Copy every array of st from the checkpoint (names, types, counts must match, and the
 * checkpoint must hold no other array).  LCE_OK or LCE_EPARSE with err naming the array. */
int lce_ckpt_restore(const lce_ckpt *c, lce_state *st, char *err, size_t errlen);
void lce_ckpt_free(lce_ckpt *c);

#endif
