/* direct_smooth: the kip-up with its joint stops smoothed, for the first
 * NLP solves.
 *
 * The stops (docs/model.md §5.4) are springs that switch on past an angle: the
 * torque is continuous but its derivative jumps by K there, and an
 * interior-point method fed that kink by the dynamics wanders instead of
 * converging (seen on the kip-up: from a cubic guess, orders of magnitude
 * more iterations than with the stops removed).  The smoothed spring
 *   tau_eps = K eps log(1 + exp(s / eps)),  s = penetration past the stop,
 * differs from the exact one by at most K eps log 2 (at the stop angle) and
 * tends to it as eps -> 0; the method solves with decreasing eps and then
 * with the exact model, so the answer is the exact model's. */
#ifndef DIRECT_SMOOTH_H
#define DIRECT_SMOOTH_H

#include "problem/ocp.h"

typedef struct direct_smooth {
  ocp q;      /* the problem with the smoothed dynamics (must be first) */
  ocp base;   /* the kip-up without stop torques */
  double eps; /* rad */
} direct_smooth;

/* Whether p has stops to smooth (the kip-up with stops on). */
int direct_smooth_applies(const ocp *p);

/* s->q: p with stops smoothed by eps (> 0).  s must stay in place while
 * s->q is used (the dynamics find s from &s->q). */
void direct_smooth_init(direct_smooth *s, const ocp *p, double eps);

#endif
