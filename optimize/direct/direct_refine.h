/* direct_refine: where the next mesh needs nodes.
 *
 * Three reasons:
 *  - a control switch (a control's class -- lower limit, upper, inside --
 *    changes between two nodes): the interval split in four while it is
 *    longer than 2 switch_dt, so the linear ramp of the replayed control
 *    gets that short;
 *  - a joint-stop crossing of the kip-up (the stop torque's slope jumps by
 *    K there, so the collocation rule loses its order across it): the
 *    same, down to 2 stop_dt (stop_dt = 0: not looked for);
 *  - a local error (direct_local_errors) above local_tol per unit
 *    normalized time: the interval split evenly, the number of parts from
 *    the h^5 law of the Simpson rule (2 to 8); intervals shorter than
 *    stop_dt are left alone (what is left there does not shrink with h). */
#ifndef DIRECT_REFINE_H
#define DIRECT_REFINE_H

#include "direct_nlp.h"

#include <stddef.h>

typedef struct direct_refine_cfg {
  double local_tol; /* local error per unit tau (state units) */
  double switch_dt; /* s */
  double stop_dt;   /* s */
} direct_refine_cfg;

typedef struct direct_refine_count {
  int switches, stops, errors; /* intervals refined for each reason */
} direct_refine_count;

/* The normalized times to add (*pts, malloc'ed, *npts of them) for d with
 * its local errors err (n-1), control classes cls and switching functions
 * sw (n * nu; unused for now: the switch's place comes from the classes). */
int direct_refine_points(const ocp *p, const direct_point *d, const double *err,
                         const int *cls, const double *sw,
                         const direct_refine_cfg *c, double **pts, size_t *npts,
                         direct_refine_count *count);

#endif
