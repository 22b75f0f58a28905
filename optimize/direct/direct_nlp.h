/* direct_nlp: the minimum-time problem transcribed by Hermite-Simpson
 * collocation with piecewise linear controls (direct_hs.h) on a fixed
 * normalized mesh, solved by IPOPT.
 *
 * Nodes t_k = tf tau_k (0 = tau_0 < ... < tau_{n-1} = 1); variables
 * z = (x_0, u_0, x_1, u_1, ..., x_{n-1}, u_{n-1}, tf); constraints
 *
 *   defect_k(z_k, z_{k+1}, tf) = 0         (direct_hs.h), k < n-1,
 *   u_k - lo(x_k) >= 0,  hi(x_k) - u_k >= 0   at every node,
 *
 * with x_0 = x0 and x_{n-1} = xf fixed variables, so the boundary
 * conditions hold exactly in this discretization.
 *
 * Why collocation with linear controls: the control the NLP optimizes is
 * the node values joined linearly, exactly how ocp_solution_write and
 * ocp_replay interpret a solution, so what is optimized is what the replay
 * integrates; the remaining difference is the fourth-order state error of
 * the Simpson rule, which direct_check measures against CVODES and the mesh
 * refinement drives down.  (The trapezoid rule, tried first, needed some
 * 8000 nodes for a 1e-2 replay error on the kip-up's fast joint dynamics.)
 *
 * Why IPOPT (Debian coinor-libipopt-dev, with MUMPS): a sparse
 * interior-point solver with Newton steps handles the (n-1) nx defects and
 * 2 n nu state-dependent inequalities directly; an SQP of our own on GSL
 * would have to factor KKT matrices of order 10^4 without sparsity
 * support.  The Hessian of the Lagrangian is exact: the defects' from the
 * problem's analytic second derivatives (direct_hs_hessian; every problem
 * here has them), the limits' by differences of their analytic slopes
 * (polynomials in one angle, clipped). */
#ifndef DIRECT_NLP_H
#define DIRECT_NLP_H

#include "problem/ocp.h"

#include <stddef.h>

/* An iterate on its mesh, with the NLP multipliers (IPOPT's
 * sign convention: Lagrangian = tf + mu^T g). */
typedef struct direct_point {
  size_t n;    /* nodes */
  double *tau; /* n normalized node times, tau[0] = 0, tau[n-1] = 1 */
  double *x;   /* n * nx */
  double *u;   /* n * nu */
  double tf;   /* s */
  double *mu;  /* (n-1) * nx: multipliers of the defects */
  double *mlo; /* n * nu: multipliers of u - lo(x) >= 0 (<= 0 when active) */
  double *mhi; /* n * nu: multipliers of hi(x) - u >= 0 */
  /* n * nx: multipliers of the state bounds (the stop-torque constraint,
   * ocp_state_bounds): IPOPT's z_L - z_U, > 0 where a lower bound holds
   * the state, < 0 an upper one, 0 off the bounds. */
  double *mx;
  int has_mult; /* the multipliers are meaningful (a warm start may use them) */
  /* mu_k approximates -lambda at the end of interval k (shooting: the
   * multiplier of x_{k+1} - X(t_{k+1}; x_k, ...)), not at its midpoint
   * (collocation) */
  int mu_at_end;
} direct_point;

int direct_point_alloc(direct_point *d, const ocp *p, size_t n);
void direct_point_free(direct_point *d);
int direct_point_copy(direct_point *dst, const ocp *p, const direct_point *src);

typedef struct direct_solve_opts {
  int max_iter;      /* IPOPT iteration limit for this solve */
  double tol;        /* IPOPT (scaled) KKT tolerance */
  double constr_tol; /* unscaled defect and limit violation tolerance */
  int exact_hessian; /* 1: the exact Hessian (direct_nlp.h, p->hessian
                        needed); 0: IPOPT's limited-memory BFGS */
  int warm;          /* start from d's multipliers too */
  ocp_history *hist; /* one row per IPOPT iteration (may be NULL) */
  int *iter_total;   /* running iteration count across solves */
  double wall0;      /* ocp_wall_time() origin of the history's times */
  /* Not NULL: multiple-shooting defects (direct_ms.h) instead of
   * Hermite-Simpson. */
  struct direct_ms *ms;
  /* With ms and exact_hessian: the problem whose Hermite-Simpson Hessian
   * on the same nodes is IPOPT's Newton model of the shooting defects
   * (method_direct.c says why). */
  const ocp *hess_p;
  /* > 0: also stop (and count it a success) at a feasible iterate (within
   * constr_tol) once t_f has changed by at most stall_rel relative for
   * stall_iters iterations in a row.  For shooting, whose defects carry
   * integration noise: there IPOPT's limited-memory steps can keep
   * trading feasibility against the last digits of the dual residual for
   * hundreds of iterations with t_f fixed to ten digits. */
  int stall_iters;
  double stall_rel;
  /* The intervals' work (shooting integrations, collocation Hessians) is
   * shared among this many threads (<= 1: the caller's only); nothing
   * computed depends on it. */
  int threads;
  /* Shooting on a refinement of a solved mesh, started from its optimum
   * (set_options tunes IPOPT's linear algebra for that). */
  int refined;
} direct_solve_opts;

typedef struct direct_solve_info {
  int status; /* IPOPT's ApplicationReturnStatus */
  const char *status_text;
  int iterations;
  int infeasible;         /* IPOPT found the constraints locally infeasible
                             (or its restoration phase failed) */
  int iteration_limit;    /* IPOPT stopped at max_iter */
  double max_defect;      /* max |defect|, state units */
  double bound_violation; /* max(lo - u, u - hi, 0) at the nodes, N m */
  double dual_inf;        /* IPOPT's scaled dual infeasibility at the end */
  int stalled;            /* stopped by the stall rule, not IPOPT's tol */
  double seconds;
} direct_solve_info;

/* Solve on d's mesh from d's values (and multipliers when warm); d holds
 * IPOPT's final iterate and multipliers afterwards, whatever the outcome.
 * KIP_OK when IPOPT reports success (or an acceptable point) and the
 * defects and limits hold to constr_tol; otherwise KIP_ENUMERIC with a
 * message saying what IPOPT reported. */
int direct_solve(const ocp *p, direct_point *d, const direct_solve_opts *o,
                 direct_solve_info *info);

/* max |defect| and limit violation of d (see direct_solve_info). */
void direct_residuals(const ocp *p, const direct_point *d, double *max_defect,
                      double *bound_violation);

#endif
