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

/* Smoothed stop torque at angle a between stops lo < hi, d tau / d a and,
 * when d2tau is not NULL, d2 tau / d a2 (the logistic's slope s (1 - s)
 * over eps).  An infinite stop contributes nothing. */
static double stop_torque2(double K, double eps, double a, double lo, double hi,
                           double *dtau, double *d2tau) {
  double tau = 0, d, dd = 0;
  *dtau = 0;
  if (isfinite(lo)) {
    tau += K * eps * softplus((lo - a) / eps, &d);
    *dtau -= K * d;
    dd += K / eps * d * (1 - d);
  }
  if (isfinite(hi)) {
    tau -= K * eps * softplus((a - hi) / eps, &d);
    *dtau -= K * d;
    dd -= K / eps * d * (1 - d);
  }
  if (d2tau)
    *d2tau = dd;
  return tau;
}

static double stop_torque(double K, double eps, double a, double lo, double hi,
                          double *dtau) {
  return stop_torque2(K, eps, a, lo, hi, dtau, NULL);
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

/* f = F(x, v), v = u + tau(x) with F the dynamics without stops: over
 * z = (x, u), w^T f's Hessian is T^T H_F T + sum_j (w^T F_v)_j tau_j'' at
 * (a_j, a_j), T = d(x, v)/d(x, u) (v_j moves with u_j and with its angle
 * a_j, theta or psi, by tau_j'). */
static void smooth_hessian(const ocp *p, const double *x, const double *u,
                           const double *w, double *H) {
  enum { NZ = KIP_NX + KIP_NU };
  const direct_smooth *s = (const direct_smooth *)p;
  const kip_stops *st = &p->model.stops;
  const int ang[KIP_NU] = {KIP_THETA, KIP_PSI};
  const double lo[KIP_NU] = {st->theta_lo, st->psi_lo};
  const double hi[KIP_NU] = {st->theta_hi, st->psi_hi};
  double v[KIP_NU], dt[KIP_NU], d2t[KIP_NU];
  for (int j = 0; j < KIP_NU; j++)
    v[j] = u[j] + stop_torque2(st->K, s->eps, x[ang[j]], lo[j], hi[j], &dt[j],
                               &d2t[j]);
  double HF[NZ * NZ], FU[KIP_NX * KIP_NU];
  s->base.hessian(&s->base, x, v, w, HF);
  s->base.dynamics(&s->base, x, v, NULL, NULL, FU);
  /* T: identity, plus T[nx + j][ang_j] = tau_j' */
  double HT[NZ * NZ]; /* H_F T */
  for (int r = 0; r < NZ; r++)
    for (int q = 0; q < NZ; q++) {
      double val = HF[r * NZ + q];
      for (int j = 0; j < KIP_NU; j++)
        if (q == ang[j])
          val += HF[r * NZ + KIP_NX + j] * dt[j];
      HT[r * NZ + q] = val;
    }
  for (int r = 0; r < NZ; r++)
    for (int q = 0; q < NZ; q++) {
      double val = HT[r * NZ + q];
      for (int j = 0; j < KIP_NU; j++)
        if (r == ang[j])
          val += dt[j] * HT[(KIP_NX + j) * NZ + q];
      H[r * NZ + q] = val;
    }
  for (int j = 0; j < KIP_NU; j++) {
    double wFv = 0;
    for (int i = 0; i < KIP_NX; i++)
      wFv += w[i] * FU[i * KIP_NU + j];
    H[ang[j] * NZ + ang[j]] += wFv * d2t[j];
  }
  for (int r = 0; r < NZ; r++) /* symmetric to the bit, as H_F is */
    for (int q = 0; q < r; q++)
      H[q * NZ + r] = H[r * NZ + q];
}

void direct_smooth_init(direct_smooth *s, const ocp *p, double eps) {
  s->q = *p;
  s->base = *p;
  s->base.model.use_stops = 0;
  s->q.dynamics = smooth_dynamics;
  s->q.hessian = p->hessian ? smooth_hessian : NULL;
  s->eps = eps;
}
