/* The verification model of the thesis (Section 2.3, docs/model.md §4):
 * theta(t), psi(t) and their rates are prescribed from the measured series
 * and only phi is computed, from Hamilton's canonical equations
 *
 *   phi' = (p - a2 theta' - a3 psi') / a1
 *   p'   = -[(M+N) sin phi + (V+W) sin(phi+theta) + R sin(phi+theta+psi)]
 *          - F_h(phi')
 *
 * so that no second derivative of noisy data is ever needed. */
#ifndef VERIFICATION_H
#define VERIFICATION_H

#include "kip_hermite.h"
#include "kip_model.h"
#include "kip_ode.h"

typedef struct verification {
  const kip_consts *c;
  kip_hermite theta, psi;   /* prescribed angles with their rates */
  double coulomb;           /* N m; 0 for a frictionless bar */
  double friction_rate_eps; /* rad/s: width of the smoothed sign */
} verification;

/* phi' and the prescribed angles at t, given phi and p. */
double verification_phi_rate(verification *v, double t, double phi, double p);

/* Integrate one segment from (t[i0], phi0, p0) and store computed phi at
 * t[i0..i1] (inclusive) in phi_out[i0..i1]. */
int verification_segment(verification *v, const kip_ode_opts *opts,
                         const double *t, size_t i0, size_t i1, double phi0,
                         double p0, double *phi_out, long *steps);

/* p from its definition at sample time t with measured phi and phi'. */
double verification_momentum(verification *v, double t, double phi,
                             double phi_dot);

#endif
