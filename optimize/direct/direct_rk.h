/* direct_rk: one shooting interval integrated by an explicit Runge-Kutta
 * pair, with the sensitivities of its end state by internal
 * differentiation.
 *
 * The pair is Dormand and Prince's 5(4) (first same as last), the step
 * size set by the state's error alone (mixed error test, the weighted RMS
 * norm CVODES uses), so a state-only and a sensitivity pass take the same
 * steps.  The sensitivities are the exact derivatives of those steps: for
 * each accepted step the stages' Jacobians F_y, F_p are evaluated at the
 * stages' own states, and the sensitivity stages
 *   dK_i = F_y(Y_i) (S + h sum_j a_ij dK_j) + [0 F_p(Y_i)]
 * give S_new = S + h sum_i b_i dK_i.
 *
 * Why not CVODES here: a mesh interval of the kip-up is 2-10 ms, a few
 * steps of a fifth-order method at rtol 1e-10; CVODES restarted on each
 * interval climbs from order 1 in ~15 steps with a dozen vector operations
 * on each of its 12 length-6 vectors per step, and that overhead, not the
 * model, was most of the direct method's run time (callgrind, perf).
 *
 * The joint stops make the right side's derivative jump at the stop angles;
 * a step across one has a large error estimate and is retried shorter, as
 * with CVODES, so the error test keeps its tolerance there too.
 *
 * (Tried and left out: each interval taking again the steps its first
 * integration in a solve chose, while they pass the error test, so that
 * the defects move smoothly with the variables.  The default and stops200
 * runs took fewer IPOPT iterations, the stop study and the three starts
 * more: 104 s of CPU over the four against 92 without.) */
#ifndef DIRECT_RK_H
#define DIRECT_RK_H

enum { DIRECT_RK_MAXN = 8, DIRECT_RK_MAXP = 8 };

/* With fy NULL: F(s, y) (n) into f.  With fy not NULL: f holds F(s, y)
 * already (the state pass computed it), and F_y (n x n, row-major) and F_p
 * (n x np, row-major, the np parameters) are wanted. */
typedef void (*direct_rk_rhs)(void *ud, double s, const double *y, double *f,
                              double *fy, double *fp);

typedef struct direct_rk_stats {
  long steps, rejected, evals, jac_evals;
} direct_rk_stats;

/* y' = F(s, y) from s = 0 to s_end (> 0); y in and out (n <= DIRECT_RK_MAXN).
 * S, when not NULL: n x (n + np) row-major, in and out, the derivatives of y
 * with respect to its start and the np (<= DIRECT_RK_MAXP) parameters.
 * rtol, atol: the error test's, per step.  stats, when not NULL, is added
 * to.  KIP_ENUMERIC when max_steps do not reach s_end or the state is not
 * finite. */
int direct_rk_solve(direct_rk_rhs F, void *ud, int n, int np, double rtol,
                    double atol, long max_steps, double s_end, double *y,
                    double *S, direct_rk_stats *stats);

#endif
