#include "direct_hs.h"

#include <string.h>

void direct_eval_at(const ocp *p, const double *x, const double *u,
                    direct_eval *e) {
  p->dynamics(p, x, u, e->f, e->fx, e->fu);
}

void direct_hs_defect(const ocp *p, const double *x0, const double *u0,
                      const direct_eval *e0, const double *x1, const double *u1,
                      const direct_eval *e1, double tf, double D,
                      double *defect, double *J, double *xm_out) {
  int nx = p->nx, nu = p->nu, nc = 2 * (nx + nu) + 1;
  double h = tf * D, xm[OCP_MAXX], um[OCP_MAXU];
  for (int i = 0; i < nx; i++)
    xm[i] = 0.5 * (x0[i] + x1[i]) + 0.125 * h * (e0->f[i] - e1->f[i]);
  for (int j = 0; j < nu; j++)
    um[j] = 0.5 * (u0[j] + u1[j]);
  direct_eval em;
  p->dynamics(p, xm, um, em.f, J ? em.fx : NULL, J ? em.fu : NULL);
  for (int i = 0; i < nx; i++)
    defect[i] = x1[i] - x0[i] - h / 6 * (e0->f[i] + 4 * em.f[i] + e1->f[i]);
  if (xm_out)
    memcpy(xm_out, xm, sizeof(double) * nx);
  if (!J)
    return;
  /* d x_m / d(x0, u0, x1, u1, tf), nx x nc: the chain rule through x_m. */
  double M[OCP_MAXX * (2 * (OCP_MAXX + OCP_MAXU) + 1)];
  int cu0 = nx, cx1 = nx + nu, cu1 = 2 * nx + nu, ctf = nc - 1;
  for (int i = 0; i < nx; i++) {
    double *Mi = M + i * nc;
    for (int q = 0; q < nx; q++) {
      Mi[q] = 0.5 * (i == q) + 0.125 * h * e0->fx[i * nx + q];
      Mi[cx1 + q] = 0.5 * (i == q) - 0.125 * h * e1->fx[i * nx + q];
    }
    for (int j = 0; j < nu; j++) {
      Mi[cu0 + j] = 0.125 * h * e0->fu[i * nu + j];
      Mi[cu1 + j] = -0.125 * h * e1->fu[i * nu + j];
    }
    Mi[ctf] = 0.125 * D * (e0->f[i] - e1->f[i]);
  }
  for (int i = 0; i < nx; i++) {
    double *Ji = J + i * nc;
    /* d f_m / d column = fx_m M + fu_m d u_m (u_m = (u0 + u1)/2) */
    for (int col = 0; col < nc; col++) {
      double s = 0;
      for (int q = 0; q < nx; q++)
        s += em.fx[i * nx + q] * M[q * nc + col];
      if (col >= cu0 && col < cx1)
        s += 0.5 * em.fu[i * nu + col - cu0];
      else if (col >= cu1 && col < ctf)
        s += 0.5 * em.fu[i * nu + col - cu1];
      Ji[col] = -h / 6 * 4 * s;
    }
    for (int q = 0; q < nx; q++) {
      Ji[q] += -(i == q) - h / 6 * e0->fx[i * nx + q];
      Ji[cx1 + q] += (i == q) - h / 6 * e1->fx[i * nx + q];
    }
    for (int j = 0; j < nu; j++) {
      Ji[cu0 + j] += -h / 6 * e0->fu[i * nu + j];
      Ji[cu1 + j] += -h / 6 * e1->fu[i * nu + j];
    }
    Ji[ctf] += -D / 6 * (e0->f[i] + 4 * em.f[i] + e1->f[i]);
  }
}
