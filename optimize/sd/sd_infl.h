/* sd_infl: the influence-function matrix R(t) of thesis 3.8.1 (eq.
 * 3.8.9-3.8.11): column i is the adjoint lam^i with lam^i(t_f) = e_i, so
 * that to first order
 *   dx(t_f) = R^T(0) dx(0) + int_0^tf R^T f_u du dt
 * (plus f(t_f) dt_f when the trajectory is extended, Formulation 1, or
 * g da when it is stretched, Formulations 2 and 3), and the step that
 * changes the terminal errors by a chosen amount at the least
 * int du^T W du dt (the Bryson-Ho multiplier nu, eq. 3.8.14-3.8.19). */
#ifndef SD_INFL_H
#define SD_INFL_H

#include "sd_core.h"

typedef struct sd_infl {
  int n, nx, nu;
  double *R;          /* (n+1) * nx*nx: node k, column c at R[k*nx*nx + c*nx] */
  double *c;          /* (n+1) * nu*nx: R^T f_ui at node k, control i */
  double g[OCP_MAXX]; /* dx(t_f)/da with tau held: (1/a) int R^T f dt */
  double ff[OCP_MAXX]; /* f(t_f): dx(t_f)/dt_f when extending */
} sd_infl;

int sd_infl_alloc(sd_infl *I, int n, int nx, int nu);
void sd_infl_free(sd_infl *I);
/* Backward CVODES pass for R and the derived quantities (see
 * sd_backward for the constraint term and tolerances). */
int sd_infl_compute(const sd_traj *T, int with_constraint, double rtol,
                    sd_infl *I);
/* lam = R m at node k (m an nx vector): the adjoint for the terminal
 * weights m. */
void sd_infl_lambda(const sd_infl *I, int k, const double *m, double *lam);
/* IM = int over the improvable nodes (mask, (n+1)*nu, may be NULL for
 * all) of c c^T / W dt, trapezoidal in the node times of T. */
void sd_infl_gram(const sd_traj *T, const sd_infl *I, const unsigned char *mask,
                  double W, double *IM);
/* A node on a limit that the step du = -W^-1 c^T nu would push further out
 * is clipped back by the forward pass and changes nothing, so it must not
 * count in IM either (else nu expects changes that never happen and the
 * step fails).  From the candidate set base, keep in mask the free nodes
 * and the limit nodes whose step points inside; returns 1 if mask changed.
 * Callers alternate this with solving for nu until the set is stable. */
int sd_infl_refine_mask(const sd_traj *T, const sd_infl *I,
                        const unsigned char *base, const double *nu,
                        unsigned char *mask);

/* Solve the symmetric positive definite A y = r (nx x nx, A destroyed);
 * KIP_ENUMERIC with the condition estimate when A is not positive definite
 * or its condition number exceeds 1e14.  *cond receives an estimate. */
int sd_spd_solve(int nx, double *A, const double *r, double *y, double *cond);

#endif
