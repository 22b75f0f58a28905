/* direct_hs: the Hermite-Simpson defect of one mesh interval with the
 * control linear across it, and its exact Jacobian.
 *
 * On [t_k, t_k + h] with the states' cubic Hermite interpolant (values and
 * rates f at both ends) and u linear between the node values:
 *
 *   x_m = (x_0 + x_1)/2 + h/8 (f_0 - f_1),   u_m = (u_0 + u_1)/2,
 *   defect = x_1 - x_0 - h/6 (f_0 + 4 f(x_m, u_m) + f_1).
 *
 * Why this form: the midpoint control is the average of the node controls,
 * so the control is exactly the piecewise linear one ocp_replay integrates
 * (classic Hermite-Simpson has a free midpoint control, which a linear
 * replay does not reproduce), while the states keep Simpson's fourth order:
 * along the interval f(x(t), u(t)) is smooth because u is linear there. */
#ifndef DIRECT_HS_H
#define DIRECT_HS_H

#include "problem/ocp.h"

typedef struct direct_eval {
  double f[OCP_MAXX];
  double fx[OCP_MAXX * OCP_MAXX]; /* nx * nx row-major */
  double fu[OCP_MAXX * OCP_MAXU]; /* nx * nu */
} direct_eval;

void direct_eval_at(const ocp *p, const double *x, const double *u,
                    direct_eval *e);

/* The defect (nx) of the interval from (x0, u0) to (x1, u1) of normalized
 * length D at final time tf (h = tf D), with e0, e1 the node evaluations.
 * J, when not NULL, receives the nx x (2 (nx + nu) + 1) row-major Jacobian
 * with columns x0, u0, x1, u1, tf.  xm, when not NULL, the midpoint state. */
void direct_hs_defect(const ocp *p, const double *x0, const double *u0,
                      const direct_eval *e0, const double *x1, const double *u1,
                      const direct_eval *e1, double tf, double D,
                      double *defect, double *J, double *xm);

/* The Hessian of mu^T defect over the interval's w = (x0, u0, x1, u1, tf)
 * (nw = 2 (nx + nu) + 1; H nw x nw, row-major, symmetric), from the
 * problem's second derivatives (p->hessian, which must be there): with
 * P = f_0 + 4 f_m + f_1 weighed by mu, and nu = f_x(x_m)^T mu,
 *   node 0:   the Hessian of (mu + h/2 nu)^T f at (x0, u0),
 *   node 1:   that of (mu - h/2 nu)^T f at (x1, u1),
 *   midpoint: 4 J_m^T H_m J_m (J_m = d(x_m, u_m)/dw, H_m mu^T f's),
 * their t_f cross terms, and defect = x1 - x0 - tf D/6 P's product rule
 * in t_f.  Three evaluations of the problem's Hessian, against some
 * twenty-five of its Jacobians for forward differences. */
void direct_hs_hessian(const ocp *p, const double *w, const direct_eval *e0,
                       const direct_eval *e1, double D, const double *mu,
                       double *H);

#endif
