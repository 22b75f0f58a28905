/* direct_sens: how the minimum time depends on every input of the model,
 * at the optimum, without solving again -- and so an error bar on t_f.
 *
 * For a parameter p of the dynamics, the limits or the boundary values,
 * the first-order change of the optimal t_f is the derivative of the NLP's
 * Lagrangian (the envelope theorem), taken here term by term from the
 * optimum's own multipliers:
 *
 *   dt_f/dp = int lambda^T df/dp dt                (the defects; lambda the
 *                                                  costates, controls held)
 *           + sum_k mlo_k (-dS_lo/dp) + mhi_k dS_hi/dp   (the limits)
 *           + sum_k z_L dxL/dp - z_U dxU/dp        (the stop-torque bound)
 *   dt_f/dx0 = lambda(0),   dt_f/dxf = -lambda(t_f)
 *
 * (H = 1 + lambda^T f vanishes along a minimum-time path; the double
 * integrator of the example checks the signs: t_f = 2 / sqrt(u_max) gives
 * dt_f/du_max = -1 at u_max = 1, which the integral gives too.)  df/dp and
 * dS/dp are central differences of the model at the nodes.  Combined with
 * stated input uncertainties (an INI file, docs/formats.md §6.9), taken as
 * independent, they give tf_sd. */
#ifndef DIRECT_SENS_H
#define DIRECT_SENS_H

#include "direct_nlp.h"

typedef ocp_sens direct_sens;
typedef ocp_sens_item direct_sens_item;
enum { DIRECT_SENS_MAX = OCP_SENS_MAX };

/* The stated uncertainties: relative sd of the inertias, masses, lengths,
 * centres of mass, limit coefficients and caps, stop stiffness, and the
 * absolute sd of the boundary values (rad, rad/s).  Defaults: 5 %, 3 %,
 * 1 %, 2 %, 10 %, 10 %, and the boundary values' sd of the sample film. */
typedef struct direct_uncertainty {
  double inertia, mass, length, cg, limits, K;
  double x0[OCP_MAXX], xf[OCP_MAXX];
  const char *source; /* the file, or NULL for the defaults */
} direct_uncertainty;

void direct_uncertainty_default(direct_uncertainty *u);
/* Read path ([relative] and [boundary] sections); errors name the file and
 * line. */
int direct_uncertainty_read(const char *path, direct_uncertainty *u);

/* The sensitivities of the kip-up's t_f at the optimum d (nodes with
 * their multipliers), and tf_sd. */
int direct_sensitivities(const ocp *p, const direct_point *d,
                         const direct_uncertainty *u, direct_sens *out);

/* The header lines: tf_sd= and tf_sensitivities= (the five largest
 * contributions). */
void direct_sens_notes(const direct_sens *s, double tf, ocp_notes *notes);

#endif
