/* lce_state.h -- the solver's state as a list of named arrays, for checkpoints.
 *
 * Each stage lists what it carries from one step to the next (its accepted state, the
 * histories its predictors and error estimates use, cached factorizations whose reuse
 * changes the iterates, counters) with one line per array:
 *     LCE_STATE_D(st, "rod.u_acc", P->u_acc, N);
 * The list holds pointers into the live objects: the checkpoint writer (checkpoint.c)
 * serializes it, the reader copies a checkpoint back into the arrays by name.  A stage
 * never reads or writes files.  Names are "stage.field", unique; counts are the array
 * lengths of the live object (a checkpoint whose count differs is refused).  Adding a
 * field to a stage's state is one line in its lce_*_state function.
 * No allocation: the list is a fixed array of LCE_STATE_MAX entries.
 */
#ifndef LCE_STATE_H
#define LCE_STATE_H

#include <stddef.h>

#define LCE_STATE_MAX 192

typedef enum { LCE_STATE_DOUBLE = 'd', LCE_STATE_INT = 'i', LCE_STATE_LONG = 'l', LCE_STATE_CHAR = 'c' } lce_state_type;

typedef struct {
    const char *name;
    char type;            /* lce_state_type */
    void *ptr;
    size_t n;             /* elements */
} lce_state_var;

typedef struct {
    int n;
    int overflow;         /* more than LCE_STATE_MAX entries were added (an error) */
    lce_state_var v[LCE_STATE_MAX];
} lce_state;

void lce_state_init(lce_state *st);
void lce_state_add(lce_state *st, const char *name, char type, void *ptr, size_t n);
/* bytes of one element of the type (0: unknown) */
size_t lce_state_size(char type);
/* the entry of that name, or NULL */
lce_state_var *lce_state_find(lce_state *st, const char *name);

#define LCE_STATE_D(st, name, p, n) lce_state_add(st, name, LCE_STATE_DOUBLE, (p), (size_t)(n))
#define LCE_STATE_I(st, name, p, n) lce_state_add(st, name, LCE_STATE_INT, (p), (size_t)(n))
#define LCE_STATE_L(st, name, p, n) lce_state_add(st, name, LCE_STATE_LONG, (p), (size_t)(n))
#define LCE_STATE_C(st, name, p, n) lce_state_add(st, name, LCE_STATE_CHAR, (p), (size_t)(n))

#endif
