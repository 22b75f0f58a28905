#include "direct_smooth.h"

#include <math.h>
#include <string.h>

int direct_smooth_applies(const ocp *p) {
  return !strcmp(p->name, "kipup") && p->model.use_stops &&
         p->model.stops.K > 0;
}

/* log(1 + e^y) without overflow, and its derivative, the logistic. */
static double softplus(double y, double *dy) {
  double e = exp(-fabs(y));
  *dy = y >= 0 ? 1 / (1 + e) : e / (1 + e);
  return fmax(y, 0) + log1p(e);
}

/* Smoothed stop torque at angle a between stops lo < hi, and d tau / d a.
 * An infinite stop contributes nothing. */
static double stop_torque(double K, double eps, double a, double lo, double hi,
                          double *dtau) {
  double tau = 0, d;
  *dtau = 0;
  if (isfinite(lo)) {
    tau += K * eps * softplus((lo - a) / eps, &d);
    *dtau -= K * d;
  }
  if (isfinite(hi)) {
    tau -= K * eps * softplus((a - hi) / eps, &d);
    *dtau -= K * d;
  }
  return tau;
}

/* The stop torques enter the equations of motion exactly as the controls
 * do (added to d2, d3: docs/model.md §3.4), so f = f_free(x, u + tau(x)). */
static void smooth_dynamics(const ocp *p, const double *x, const double *u,
                            double *xdot, double *fx, double *fu) {
  const direct_smooth *s = (const direct_smooth *)p;
  const kip_stops *st = &p->model.stops;
  double dt[KIP_NU], v[KIP_NU];
  v[0] = u[0] + stop_torque(st->K, s->eps, x[KIP_THETA], st->theta_lo,
                            st->theta_hi, &dt[0]);
  v[1] = u[1] +
         stop_torque(st->K, s->eps, x[KIP_PSI], st->psi_lo, st->psi_hi, &dt[1]);
  double FU[KIP_NX * KIP_NU];
  s->base.dynamics(&s->base, x, v, xdot, fx, (fx || fu) ? FU : NULL);
  if (fx)
    for (int i = 0; i < KIP_NX; i++) {
      fx[i * KIP_NX + KIP_THETA] += FU[i * KIP_NU + 0] * dt[0];
      fx[i * KIP_NX + KIP_PSI] += FU[i * KIP_NU + 1] * dt[1];
    }
  if (fu)
    memcpy(fu, FU, sizeof FU);
}

void direct_smooth_init(direct_smooth *s, const ocp *p, double eps) {
  s->q = *p;
  s->base = *p;
  s->base.model.use_stops = 0;
  s->q.dynamics = smooth_dynamics;
  s->eps = eps;
}
