/* sd_arcs: constrained and unconstrained arcs (thesis 3.8.1, Formulations
 * 1 and 3).  A control history is a sequence of arcs on a limit
 * ("constrained") and off it ("unconstrained", free); their junctions are
 * the corner points.  Improvements are made on the free arcs and at the
 * junctions only; a constrained arc goes on following its limit S(x) (so
 * the control there changes only through the state, du = dS/dx dx,
 * eq. 3.8.4); corner points are regenerated in the forward pass where the
 * free curve u + du, extrapolated into the neighbouring constrained arc if
 * necessary, meets the constraint (Figure 11).
 *
 * On the grid: node k of control i is free or on a limit (sd_traj.arc);
 * a junction node is a constrained node next to a node of another class. */
#ifndef SD_ARCS_H
#define SD_ARCS_H

#include "sd_core.h"

/* mask[k*nu+i] = 1 where control i may be improved at node k (free or
 * junction), else 0.  Returns the number of improvable nodes. */
int sd_arcs_mask(const sd_traj *T, unsigned char *mask);

/* Rules and candidate values for the next forward pass on T's grid from
 * the improvement du ((n+1)*nu, zero where not improvable):
 *   free or junction node     CLIP(u + du)  (a junction may leave its
 *                             limit, a free node may reach one)
 *   constrained node that the linear extrapolation of the neighbouring
 *   free curve's change du pushes inside the limit
 *                             S(x) + extrapolated du, clipped
 *   other constrained nodes   follow their limit (RULE_LO / RULE_HI).
 * The forward pass then puts the corner where CLIP first bites. */
void sd_arcs_candidate(const sd_traj *T, const double *du, signed char *rule,
                       double *v);

#endif
