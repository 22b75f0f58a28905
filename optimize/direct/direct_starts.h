/* direct_starts: the direct method from one start, and from several
 * (method_direct in methods.h runs the --guess starts, direct_starts.c). */
#ifndef DIRECT_STARTS_H
#define DIRECT_STARTS_H

#include "problem/methods.h"

/* The --guess name of collocation's own starting guess. */
#define DIRECT_START_COLLOCATION "collocation"
enum { DIRECT_MAX_STARTS = 32 };

/* One start (o->guess, or collocation's guess when NULL): solved on the
 * meshes of method_direct.c and certified. */
int direct_from_start(const ocp *p, const method_opts *o, ocp_solution *sol,
                      ocp_history *hist, ocp_notes *notes);

#endif
