/* The smoothed series' uncertainty carried into the computed phi
 * (docs/model.md §4.5): the initial phi and rate at every restart, and the
 * prescribed theta, psi and their rates, all perturbed by the error
 * processes of uncertainty.h.
 *
 *   - Monte Carlo (propagate_mc): each draw perturbs the whole series
 *     (values and rates of phi, theta, psi at every sample), restarts
 *     every segment from its perturbed phi and momentum, integrates the
 *     verification model with the perturbed prescribed angles (Hermite
 *     between samples, as the nominal run) and compares with the perturbed
 *     measured phi.  Draw d uses its own generator seeded from (seed, d),
 *     and the draws are summed in their order, so the result does not
 *     depend on the threads.
 *   - Forward sensitivities (propagate_sensitivity): CVODES integrates the
 *     sensitivities of (phi, p) to the perturbations at the segment's
 *     samples (value and rate of theta and psi at each, phi and its rate
 *     at the restart), and the variance is s^T Sigma s with Sigma the
 *     perturbations' covariance from the same processes: the linearized
 *     answer, against which tests/test_validate_unc.c checks the Monte
 *     Carlo one. */
#ifndef VALIDATE_PROPAGATE_H
#define VALIDATE_PROPAGATE_H

#include "kip_model.h"
#include "kip_ode.h"
#include "uncertainty.h"

#include <stddef.h>

enum { PROP_PHI = 0, PROP_THETA, PROP_PSI };

typedef struct propagate_input {
  size_t n;
  const double *t;
  const double *val[3], *rate[3];       /* phi, theta, psi */
  const double *sd_val[3], *sd_rate[3]; /* their sd per sample */
  const kip_consts *c;
  double coulomb, friction_rate_eps;
  const kip_ode_opts *ode;
  int nseg;
  const size_t *start, *end; /* segment k: samples start[k]..end[k] */
  const unc_process *proc;   /* one per angle */
} propagate_input;

typedef struct propagate_output {
  /* per segment k, n samples each, NaN outside the segment: */
  double **comp_sd; /* sd of the computed phi */
  double **err_sd;  /* sd of computed minus measured phi */
  /* Monte Carlo only: per segment, draws x (end - start + 1) draws of
   * computed minus measured phi minus the nominal one (for the chi-square
   * with their covariance); NULL for sensitivities */
  double **err_draws;
  int draws;
} propagate_output;

int propagate_output_alloc(propagate_output *o, int nseg, size_t n);
void propagate_output_free(propagate_output *o, int nseg);

/* draws >= 2 draws, seed, threads >= 1.  The nominal computed phi per
 * segment (nominal[k], NaN outside) is subtracted from the stored draws. */
int propagate_mc(const propagate_input *in, int draws, unsigned long seed,
                 int threads, double *const *nominal, propagate_output *out);

/* The linearized propagation by CVODES forward sensitivities. */
int propagate_sensitivity(const propagate_input *in, propagate_output *out);

#endif
