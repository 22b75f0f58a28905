/* direct_check: what certifies a collocation solution beyond the NLP's own
 * residuals.
 *
 *  - local errors: each interval integrated by CVODES from the node state
 *    with the same piecewise linear control, against the next node (the
 *    discrepancy the replay accumulates; it drives the mesh refinement);
 *  - the method's own terminal error: the collocation rule stepped forward
 *    from x0 with the solution's controls (so the defects' effect on x(tf)
 *    is measured, not assumed);
 *  - the costates recovered from the defect multipliers, the switching
 *    functions lambda^T B_i, the Hamiltonian H = 1 + lambda^T f;
 *  - the arcs: which limit each control rides, where it switches, and any
 *    interior (singular or unconstrained) arcs. */
#ifndef DIRECT_CHECK_H
#define DIRECT_CHECK_H

#include "direct_nlp.h"

#include <stddef.h>

/* err[k], k < n-1: max_i |x_i(t_{k+1}) - x_{k+1,i}| with x(t) integrated by
 * CVODES (BDF, rtol = atol = 1e-11) from x_k over the interval. */
int direct_local_errors(const ocp *p, const direct_point *d, double *err);

/* The collocation rule (direct_hs.h) stepped forward from x0 with d's
 * controls, each step solved for its end state; x_end = its x(tf).  Newton
 * per step to |dx| <= 1e-14 (1 + |x|), at most 30 iterations. */
int direct_collocation_forward(const ocp *p, const direct_point *d,
                               double *x_end);

/* Costates at the nodes (n * nx), from the defect multipliers mu_k.  Of
 * collocation they approximate -lambda at the interval midpoints:
 * interpolated linearly to the interior nodes, extrapolated linearly to
 * the end nodes.  Of shooting (d->mu_at_end), -lambda at the interval's
 * end node: taken as they are.  sw (n * nu):
 * lambda^T f_u column i; H (n): 1 + lambda^T f.  Any output may be NULL except
 * lam. */
void direct_costates(const ocp *p, const direct_point *d, double *lam,
                     double *sw, double *H);

/* Node classes per control (n * nu): -1 on the lower limit, +1 on the
 * upper, 0 inside, with tolerance frac times the limit range. */
void direct_classify(const ocp *p, const direct_point *d, double frac,
                     int *cls);

/* A switch of control j between nodes k and k+1 (different classes, or a
 * ramp of interior nodes between a lower and an upper arc no longer than
 * max_ramp s). */
typedef struct direct_arc {
  int cls;       /* -1 lower limit, +1 upper, 0 interior */
  double t0, t1; /* s */
  size_t k0, k1; /* first and last node */
  int singular;  /* interior arc with |switching| small throughout */
} direct_arc;

/* The arcs of control j (at most cap); returns their number.  Interior
 * runs no longer than max_ramp between two bound arcs count as the switch
 * between them (its time where the switching function changes sign, or the
 * ramp's middle).  An interior arc is singular when max |sw| on it is below
 * sing_tol times max |sw| over the whole motion. */
int direct_arcs(const ocp *p, const direct_point *d, const int *cls,
                const double *sw, int j, double max_ramp, double sing_tol,
                direct_arc *arcs, int cap);

/* Switching sign agreement over the nodes on a limit whose |sw| exceeds
 * sw_floor: agree counts u on its lower limit with sw > 0 and on its upper
 * with sw < 0 (the bang-bang law, docs/model.md §5.5). */
void direct_sign_agreement(const ocp *p, const direct_point *d, const int *cls,
                           const double *sw, double sw_floor, int *agree,
                           int *total);

#endif
