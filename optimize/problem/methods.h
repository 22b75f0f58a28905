/* The minimum-time methods of kip-optimize.  Each takes the problem and its
 * options, and fills the solution (its best iterate, also when it fails),
 * the convergence history and notes for the output header.  Returns KIP_OK
 * when converged; otherwise an error whose message says why (the caller
 * then keeps the best iterate in a separately named file). */
#ifndef METHODS_H
#define METHODS_H

#include "ocp.h"

typedef struct method_opts {
  int max_iter;       /* iteration limit (0: the method's default) */
  int shoot_max_iter; /* direct: the limit on a shooting mesh (0: max_iter) */
  int shoot_first_max_iter; /* ... on the first one (0: shoot_max_iter) */
  int intervals;            /* time intervals / nodes (0: default) */
  double tf;                /* fixed final time for one fixed-t_f solve (quasi),
                               or a starting guess; 0: default */
  double tol;               /* convergence tolerance (0: default) */
  int verbose;
  /* sd2/sd3 fill these when not NULL (the report's Figures 13 and 14):
   * the starting guess, and the first iterate that meets the boundary
   * conditions within the tolerance (a non-optimal control). */
  ocp_solution *initial, *feasible;
  const char *sd_params; /* steepest descent: "key=value,..." (--sd) */
  const char *guess;     /* direct: start from this solution file */
  /* direct: the --guess starts in order, each a solution file or
   * "collocation"; several are solved one after another and the best kept
   * (direct_starts.c) */
  const char *const *starts;
  int nstarts;
  /* direct, --starts N: as many starts in all, the --guess ones first and
   * then generated ones (direct_starts.c); 0: the --guess list only */
  int nauto;
  int threads; /* direct: threads for the shooting intervals (0: one per
                  online CPU, at most DIRECT_PAR_MAX_THREADS) */
  /* direct, kip-up: the stated input uncertainties for tf_sd (an INI file;
   * NULL: the defaults of direct_sens.h) */
  const char *uncertainty;
  /* direct, kip-up: filled with t_f's sensitivities when not NULL (the
   * caller writes them beside the solution) */
  ocp_sens *sens;
} method_opts;

typedef int (*method_fn)(const ocp *p, const method_opts *o, ocp_solution *sol,
                         ocp_history *hist, ocp_notes *notes);

int method_sd1(const ocp *p, const method_opts *o, ocp_solution *sol,
               ocp_history *hist, ocp_notes *notes);
int method_sd2(const ocp *p, const method_opts *o, ocp_solution *sol,
               ocp_history *hist, ocp_notes *notes);
int method_sd3(const ocp *p, const method_opts *o, ocp_solution *sol,
               ocp_history *hist, ocp_notes *notes);
int method_quasi(const ocp *p, const method_opts *o, ocp_solution *sol,
                 ocp_history *hist, ocp_notes *notes);
int method_direct(const ocp *p, const method_opts *o, ocp_solution *sol,
                  ocp_history *hist, ocp_notes *notes);

#endif
