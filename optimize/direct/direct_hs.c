#include "direct_hs.h"

#include <string.h>

enum { HS_MAXZ = OCP_MAXX + OCP_MAXU, HS_MAXW = 2 * HS_MAXZ + 1 };

void direct_eval_at(const ocp *p, const double *x, const double *u,
                    direct_eval *e) {
  p->dynamics(p, x, u, e->f, e->fx, e->fu);
}

/* J_m = d(x_m, u_m)/dw (nz x nw): the x_m rows as direct_hs_defect's M,
 * the u_m rows one half at u0 and at u1. */
static void midpoint_jacobian(const ocp *p, const direct_eval *e0,
                              const direct_eval *e1, double tf, double D,
                              double *Jm) {
  int nx = p->nx, nu = p->nu, nz = nx + nu, nw = 2 * nz + 1;
  double h = tf * D;
  memset(Jm, 0, sizeof(double) * nz * nw);
  for (int i = 0; i < nx; i++) {
    double *r = Jm + i * nw;
    for (int q = 0; q < nx; q++) {
      r[q] = 0.5 * (i == q) + 0.125 * h * e0->fx[i * nx + q];
      r[nz + q] = 0.5 * (i == q) - 0.125 * h * e1->fx[i * nx + q];
    }
    for (int j = 0; j < nu; j++) {
      r[nx + j] = 0.125 * h * e0->fu[i * nu + j];
      r[nz + nx + j] = -0.125 * h * e1->fu[i * nu + j];
    }
    r[nw - 1] = 0.125 * D * (e0->f[i] - e1->f[i]);
  }
  for (int j = 0; j < nu; j++) {
    Jm[(nx + j) * nw + nx + j] = 0.5;
    Jm[(nx + j) * nw + nz + nx + j] = 0.5;
  }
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
  /* d x_m / d(x0, u0, x1, u1, tf), nx x nc: the chain rule through x_m
   * (the first nx rows of midpoint_jacobian's). */
  double M[HS_MAXZ * HS_MAXW];
  int cu0 = nx, cx1 = nx + nu, cu1 = 2 * nx + nu, ctf = nc - 1;
  midpoint_jacobian(p, e0, e1, tf, D, M);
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

/* g = [f_x f_u]^T v at a node's evaluation (nz). */
static void node_gradient(const ocp *p, const direct_eval *e, const double *v,
                          double *g) {
  int nx = p->nx, nu = p->nu;
  for (int q = 0; q < nx + nu; q++) {
    double s = 0;
    for (int i = 0; i < nx; i++)
      s += v[i] * (q < nx ? e->fx[i * nx + q] : e->fu[i * nu + q - nx]);
    g[q] = s;
  }
}

void direct_hs_hessian(const ocp *p, const double *w, const direct_eval *e0,
                       const direct_eval *e1, double D, const double *mu,
                       double *H) {
  int nx = p->nx, nu = p->nu, nz = nx + nu, nw = 2 * nz + 1;
  double tf = w[nw - 1], h = tf * D;
  const double *z0 = w, *z1 = w + nz;
  double zm[HS_MAXZ];
  for (int i = 0; i < nx; i++)
    zm[i] = 0.5 * (z0[i] + z1[i]) + 0.125 * h * (e0->f[i] - e1->f[i]);
  for (int j = 0; j < nu; j++)
    zm[nx + j] = 0.5 * (z0[nx + j] + z1[nx + j]);
  direct_eval em;
  p->dynamics(p, zm, zm + nx, em.f, em.fx, em.fu);
  double gm[HS_MAXZ], Jm[HS_MAXZ * HS_MAXW], Hm[HS_MAXZ * HS_MAXZ];
  node_gradient(p, &em, mu, gm); /* its first nx entries are nu */
  midpoint_jacobian(p, e0, e1, tf, D, Jm);
  p->hessian(p, zm, zm + nx, mu, Hm);

  /* P's Hessian: 4 J_m^T H_m J_m ... */
  double P2[HS_MAXW * HS_MAXW], HJ[HS_MAXZ * HS_MAXW];
  for (int a = 0; a < nz; a++)
    for (int q = 0; q < nw; q++) {
      double s = 0;
      for (int b = 0; b < nz; b++)
        s += Hm[a * nz + b] * Jm[b * nw + q];
      HJ[a * nw + q] = s;
    }
  for (int r = 0; r < nw; r++)
    for (int q = 0; q <= r; q++) {
      double s = 0;
      for (int a = 0; a < nz; a++)
        s += Jm[a * nw + r] * HJ[a * nw + q];
      P2[r * nw + q] = P2[q * nw + r] = 4 * s;
    }
  /* ... the nodes' own, with x_m's second derivatives through f_0, f_1 */
  double v0[OCP_MAXX], v1[OCP_MAXX], H0[HS_MAXZ * HS_MAXZ],
      H1[HS_MAXZ * HS_MAXZ];
  for (int i = 0; i < nx; i++) {
    v0[i] = mu[i] + 0.5 * h * gm[i];
    v1[i] = mu[i] - 0.5 * h * gm[i];
  }
  p->hessian(p, z0, z0 + nx, v0, H0);
  p->hessian(p, z1, z1 + nx, v1, H1);
  for (int r = 0; r < nz; r++)
    for (int q = 0; q < nz; q++) {
      P2[r * nw + q] += H0[r * nz + q];
      P2[(nz + r) * nw + nz + q] += H1[r * nz + q];
    }
  /* ... and x_m's t_f cross terms: d2 x_m / dtf dz = D/8 (J_0, -J_1). */
  double c0[HS_MAXZ], c1[HS_MAXZ];
  node_gradient(p, e0, gm, c0);
  node_gradient(p, e1, gm, c1);
  for (int q = 0; q < nz; q++) {
    P2[(nw - 1) * nw + q] += 0.5 * D * c0[q];
    P2[q * nw + nw - 1] += 0.5 * D * c0[q];
    P2[(nw - 1) * nw + nz + q] -= 0.5 * D * c1[q];
    P2[(nz + q) * nw + nw - 1] -= 0.5 * D * c1[q];
  }
  /* P's gradient: the nodes' f's and 4 J_m^T g_m */
  double gP[HS_MAXW], g0[HS_MAXZ], g1[HS_MAXZ];
  node_gradient(p, e0, mu, g0);
  node_gradient(p, e1, mu, g1);
  for (int q = 0; q < nw; q++) {
    double s = 0;
    for (int a = 0; a < nz; a++)
      s += Jm[a * nw + q] * gm[a];
    gP[q] = 4 * s + (q < nz ? g0[q] : q < 2 * nz ? g1[q - nz] : 0);
  }
  /* mu^T defect = mu^T (x1 - x0) - tf D/6 mu^T P */
  for (int r = 0; r < nw; r++)
    for (int q = 0; q < nw; q++) {
      double s = tf * P2[r * nw + q];
      if (r == nw - 1)
        s += gP[q];
      if (q == nw - 1)
        s += gP[r];
      H[r * nw + q] = -D / 6 * s;
    }
}
