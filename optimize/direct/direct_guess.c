#include "direct_guess.h"

#include "kip_error.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <math.h>
#include <string.h>

/* rate_of[i] = j when x_i' = x_j identically (row i of f_x is e_j, of f_u
 * zero, and f_i = x_j at x0), else -1. */
static void find_pairs(const ocp *p, int *rate_of) {
  int nx = p->nx, nu = p->nu;
  double f[OCP_MAXX], fx[OCP_MAXX * OCP_MAXX], fu[OCP_MAXX * OCP_MAXU];
  double u[OCP_MAXU] = {0};
  p->dynamics(p, p->x0, u, f, fx, fu);
  for (int i = 0; i < nx; i++) {
    rate_of[i] = -1;
    int j = -1, ok = 1;
    for (int q = 0; q < nx && ok; q++) {
      if (fx[i * nx + q] == 1 && j < 0)
        j = q;
      else if (fx[i * nx + q] != 0)
        ok = 0;
    }
    for (int q = 0; q < nu && ok; q++)
      ok = fu[i * nu + q] == 0;
    if (ok && j >= 0 && f[i] == p->x0[j])
      rate_of[i] = j;
  }
}

/* Cubic through (0, y0, r0) and (T, y1, r1): value, rate and second
 * derivative at t. */
static void cubic(double T, double y0, double r0, double y1, double r1,
                  double t, double *y, double *r, double *a) {
  double s = t / T, s2 = s * s, s3 = s2 * s;
  double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s;
  double h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  *y = h00 * y0 + h10 * T * r0 + h01 * y1 + h11 * T * r1;
  *r = ((6 * s2 - 6 * s) * y0 + (3 * s2 - 4 * s + 1) * T * r0 +
        (-6 * s2 + 6 * s) * y1 + (3 * s2 - 2 * s) * T * r1) /
       T;
  *a = ((12 * s - 6) * y0 + (6 * s - 4) * T * r0 + (-12 * s + 6) * y1 +
        (6 * s - 2) * T * r1) /
       (T * T);
}

/* Least squares f_u u = r (nx equations, nu unknowns) by GSL's QR. */
static int fit_controls(int nx, int nu, const double *fu, const double *r,
                        double *u) {
  double A[OCP_MAXX * OCP_MAXU], b[OCP_MAXX], tau_d[OCP_MAXU], res[OCP_MAXX];
  memcpy(A, fu, sizeof(double) * nx * nu);
  memcpy(b, r, sizeof(double) * nx);
  gsl_matrix_view Am = gsl_matrix_view_array(A, nx, nu);
  gsl_vector_view bv = gsl_vector_view_array(b, nx);
  gsl_vector_view tv = gsl_vector_view_array(tau_d, nu);
  gsl_vector_view uv = gsl_vector_view_array(u, nu);
  gsl_vector_view rv = gsl_vector_view_array(res, nx);
  if (gsl_linalg_QR_decomp(&Am.matrix, &tv.vector) ||
      gsl_linalg_QR_lssolve(&Am.matrix, &tv.vector, &bv.vector, &uv.vector,
                            &rv.vector))
    return -1;
  return 0;
}

int direct_guess(const ocp *p, double tf, direct_point *d) {
  int nx = p->nx, nu = p->nu, rate_of[OCP_MAXX], is_rate[OCP_MAXX] = {0};
  find_pairs(p, rate_of);
  for (int i = 0; i < nx; i++)
    if (rate_of[i] >= 0)
      is_rate[rate_of[i]] = 1;
  gsl_error_handler_t *old = gsl_set_error_handler_off();
  d->tf = tf;
  d->has_mult = 0;
  for (size_t k = 0; k < d->n; k++) {
    double t = tf * d->tau[k], s = d->tau[k];
    double *x = d->x + k * nx, xdot[OCP_MAXX];
    for (int i = 0; i < nx; i++) {
      x[i] = (1 - s) * p->x0[i] + s * p->xf[i];
      xdot[i] = (p->xf[i] - p->x0[i]) / tf;
    }
    for (int i = 0; i < nx; i++) {
      int j = rate_of[i];
      if (j < 0 || is_rate[i])
        continue;
      double a;
      cubic(tf, p->x0[i], p->x0[j], p->xf[i], p->xf[j], t, &x[i], &x[j], &a);
      xdot[i] = x[j];
      xdot[j] = a;
    }
    double u0[OCP_MAXU] = {0}, f0[OCP_MAXX], fx[OCP_MAXX * OCP_MAXX],
           fu[OCP_MAXX * OCP_MAXU], r[OCP_MAXX], lo[OCP_MAXU], hi[OCP_MAXU];
    double *u = d->u + k * nu;
    p->dynamics(p, x, u0, f0, fx, fu);
    for (int i = 0; i < nx; i++)
      r[i] = xdot[i] - f0[i];
    p->bounds(p, x, lo, hi, NULL, NULL);
    if (fit_controls(nx, nu, fu, r, u))
      for (int q = 0; q < nu; q++)
        u[q] = 0.5 * (lo[q] + hi[q]);
    for (int q = 0; q < nu; q++)
      u[q] = fmin(hi[q], fmax(lo[q], u[q]));
  }
  gsl_set_error_handler(old);
  memset(d->mu, 0, (d->n - 1) * nx * sizeof *d->mu);
  memset(d->mlo, 0, d->n * nu * sizeof *d->mlo);
  memset(d->mhi, 0, d->n * nu * sizeof *d->mhi);
  memset(d->mx, 0, d->n * nx * sizeof *d->mx);
  return KIP_OK;
}

int direct_guess_file(const ocp *p, const char *path, direct_point *d) {
  ocp_guess g;
  int st = ocp_guess_open(p, path, &g);
  if (st)
    return st;
  d->tf = g.tf;
  for (size_t k = 0; k < d->n; k++) {
    double *x = d->x + k * p->nx, *u = d->u + k * p->nu, lo[OCP_MAXU],
           hi[OCP_MAXU];
    ocp_guess_at(&g, p, d->tf * d->tau[k], x, u);
    p->bounds(p, x, lo, hi, NULL, NULL);
    for (int j = 0; j < p->nu; j++)
      u[j] = fmin(hi[j], fmax(lo[j], u[j]));
  }
  memcpy(d->x, p->x0, sizeof(double) * p->nx);
  memcpy(d->x + (d->n - 1) * p->nx, p->xf, sizeof(double) * p->nx);
  d->has_mult = 0;
  ocp_guess_close(&g);
  return KIP_OK;
}
