#include "verification.h"

#include "kip_error.h"

#include <math.h>

typedef struct {
  double a1, a2, a3, th, thd, ps, psd;
} configuration;

static configuration at(verification *v, double t) {
  configuration q;
  q.th = kip_hermite_eval(&v->theta, t, &q.thd);
  q.ps = kip_hermite_eval(&v->psi, t, &q.psd);
  double Mq[3][3];
  kip_mass_matrix(v->c, q.th, q.ps, Mq);
  q.a1 = Mq[0][0];
  q.a2 = Mq[0][1];
  q.a3 = Mq[0][2];
  return q;
}

double verification_phi_rate(verification *v, double t, double phi, double p) {
  configuration q = at(v, t);
  return (p - q.a2 * q.thd - q.a3 * q.psd) / q.a1;
}

double verification_momentum(verification *v, double t, double phi,
                             double phi_dot) {
  configuration q = at(v, t);
  return q.a1 * phi_dot + q.a2 * q.thd + q.a3 * q.psd;
}

/* Coulomb friction C sgn(phi') with the sign smoothed over a band of
 * friction_rate_eps: a true sign makes the right side discontinuous, which
 * an error-controlled integrator can only cross by collapsing its step. */
static double friction(const verification *v, double phi_rate,
                       double *dfdrate) {
  if (v->coulomb == 0) {
    *dfdrate = 0;
    return 0;
  }
  double x = phi_rate / v->friction_rate_eps, th = tanh(x);
  *dfdrate = v->coulomb * (1 - th * th) / v->friction_rate_eps;
  return v->coulomb * th;
}

static int rhs(double t, const double *y, double *ydot, void *user) {
  verification *v = user;
  configuration q = at(v, t);
  const kip_consts *c = v->c;
  double phi = y[0], p = y[1], dF;
  double rate = (p - q.a2 * q.thd - q.a3 * q.psd) / q.a1;
  ydot[0] = rate;
  ydot[1] = -((c->M + c->N) * sin(phi) + (c->V + c->W) * sin(phi + q.th) +
              c->R * sin(phi + q.th + q.ps)) -
            friction(v, rate, &dF);
  return 0;
}

static int jac(double t, const double *y, double *J, void *user) {
  verification *v = user;
  configuration q = at(v, t);
  const kip_consts *c = v->c;
  double phi = y[0], dF;
  double rate = (y[1] - q.a2 * q.thd - q.a3 * q.psd) / q.a1;
  friction(v, rate, &dF);
  J[0] = 0; /* a1 depends on theta and psi only */
  J[1] = 1 / q.a1;
  J[2] = -((c->M + c->N) * cos(phi) + (c->V + c->W) * cos(phi + q.th) +
           c->R * cos(phi + q.th + q.ps));
  J[3] = -dF / q.a1;
  return 0;
}

int verification_segment(verification *v, const kip_ode_opts *opts,
                         const double *t, size_t i0, size_t i1, double phi0,
                         double p0, double *phi_out, long *steps) {
  kip_ode *ode = NULL;
  int st = kip_ode_create(&ode, 2, rhs, jac, v, opts);
  double y[2] = {phi0, p0};
  if (!st)
    st = kip_ode_start(ode, t[i0], y);
  if (!st)
    st = kip_ode_set_stop(ode, t[i1]);
  phi_out[i0] = phi0;
  /* Dense output: CVODES steps freely and interpolates at each sample. */
  for (size_t i = i0 + 1; !st && i <= i1; i++) {
    st = kip_ode_advance(ode, t[i], y);
    phi_out[i] = y[0];
  }
  if (steps && ode)
    kip_ode_stats(ode, steps, NULL);
  kip_ode_free(ode);
  return st;
}
