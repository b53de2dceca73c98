/* lce_state.c -- the named-array list of the solver's state (lce_state.h). */
#include "lce_state.h"

#include <string.h>

void lce_state_init(lce_state *st)
{
    st->n = 0;
    st->overflow = 0;
}

void lce_state_add(lce_state *st, const char *name, char type, void *ptr, size_t n)
{
    if (st->n >= LCE_STATE_MAX) {
        st->overflow = 1;
        return;
    }
    if (n == 0) ptr = NULL;
    st->v[st->n++] = (lce_state_var){name, type, ptr, n};
}

size_t lce_state_size(char type)
{
    switch (type) {
    case LCE_STATE_DOUBLE: return sizeof(double);
    case LCE_STATE_INT: return sizeof(int);
    case LCE_STATE_LONG: return sizeof(long);
    case LCE_STATE_CHAR: return 1;
    default: return 0;
    }
}

lce_state_var *lce_state_find(lce_state *st, const char *name)
{
    for (int i = 0; i < st->n; i++)
        if (!strcmp(st->v[i].name, name)) return &st->v[i];
    return NULL;
}
