#include "kip_body.h"

#include <math.h>

void kip_body_points(const kip_links *L, const double X[KIP_NX],
                     double x[KIP_BODY_NPOINTS], double y[KIP_BODY_NPOINTS]) {
  /* Each link's absolute angle from the downward vertical, counterclockwise
   * positive with y up: its direction is (sin a, -cos a). */
  double a1 = X[KIP_PHI], a2 = a1 + X[KIP_THETA], a3 = a2 + X[KIP_PSI];
  const double len[3] = {L->l1, L->l2, 2 * L->r3}, a[3] = {a1, a2, a3};
  x[KIP_BODY_BAR] = y[KIP_BODY_BAR] = 0;
  for (int k = 0; k < 3; k++) {
    x[k + 1] = x[k] + len[k] * sin(a[k]);
    y[k + 1] = y[k] - len[k] * cos(a[k]);
  }
}

void kip_body_com(const kip_links *L, const double X[KIP_NX], double com[2]) {
  double x[KIP_BODY_NPOINTS], y[KIP_BODY_NPOINTS];
  kip_body_points(L, X, x, y);
  /* Each link's CG lies r_i from its proximal joint toward the next point
   * (link 3: r3 is half the drawn legs). */
  const double r[3] = {L->r1 / L->l1, L->r2 / L->l2, 0.5};
  const double m[3] = {L->m1, L->m2, L->m3};
  double mx = 0, my = 0;
  for (int k = 0; k < 3; k++) {
    mx += m[k] * (x[k] + r[k] * (x[k + 1] - x[k]));
    my += m[k] * (y[k] + r[k] * (y[k + 1] - y[k]));
  }
  double mass = L->m1 + L->m2 + L->m3;
  com[0] = mx / mass;
  com[1] = my / mass;
}

double kip_stop_energy(const kip_model *m, const double X[KIP_NX]) {
  if (!m->use_stops)
    return 0;
  double pen[KIP_NSTOPS], e = 0;
  kip_stop_penetration(&m->stops, X, pen);
  for (int k = 0; k < KIP_NSTOPS; k++)
    e += 0.5 * m->stops.K * pen[k] * pen[k];
  return e;
}

double kip_mechanical_energy(const kip_model *m, const double X[KIP_NX]) {
  return kip_kinetic_energy(&m->c, X) + kip_potential_energy(&m->c, X) +
         kip_stop_energy(m, X);
}

void kip_joint_power(const double X[KIP_NX], const double u[KIP_NU],
                     double power[KIP_NU]) {
  power[0] = u[0] * X[KIP_THETA_DOT];
  power[1] = u[1] * X[KIP_PSI_DOT];
}
