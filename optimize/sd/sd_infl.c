#include "sd_infl.h"

#include "kip_error.h"

#include <gsl/gsl_eigen.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

int sd_infl_alloc(sd_infl *I, int n, int nx, int nu) {
  memset(I, 0, sizeof *I);
  I->n = n;
  I->nx = nx;
  I->nu = nu;
  I->R = malloc(sizeof(double) * (n + 1) * nx * nx);
  I->c = malloc(sizeof(double) * (n + 1) * nu * nx);
  if (!I->R || !I->c) {
    sd_infl_free(I);
    return kip_error(KIP_ESYSTEM, "out of memory (influence functions)");
  }
  return KIP_OK;
}

void sd_infl_free(sd_infl *I) {
  free(I->R);
  free(I->c);
  memset(I, 0, sizeof *I);
}

/* Trapezoidal weight of node k on the uniform grid. */
static double node_weight(const sd_traj *T, int k) {
  double H = T->tf / T->n;
  return k == 0 || k == T->n ? H / 2 : H;
}

int sd_infl_compute(const sd_traj *T, int with_constraint, double rtol,
                    sd_infl *I) {
  int nx = T->nx, nu = T->nu, n = T->n;
  if (I->n != n) {
    sd_infl_free(I);
    int st = sd_infl_alloc(I, n, nx, nu);
    if (st)
      return st;
  }
  double E[OCP_MAXX * OCP_MAXX] = {0};
  for (int j = 0; j < nx; j++)
    E[j * nx + j] = 1;
  int st = sd_backward(T, nx, E, with_constraint, rtol, I->R, NULL);
  if (st)
    return st;
  memset(I->g, 0, sizeof I->g);
  for (int k = 0; k <= n; k++) {
    const double *Rk = I->R + (size_t)k * nx * nx;
    double xd[OCP_MAXX], fu[OCP_MAXX * OCP_MAXU];
    T->p->dynamics(T->p, T->x + k * nx, T->u + k * nu, xd, NULL, fu);
    double w = node_weight(T, k) / T->tf;
    for (int c = 0; c < nx; c++) {
      double s = 0;
      for (int j = 0; j < nx; j++)
        s += Rk[c * nx + j] * xd[j];
      I->g[c] += w * s;
      for (int i = 0; i < nu; i++) {
        double q = 0;
        for (int j = 0; j < nx; j++)
          q += Rk[c * nx + j] * fu[j * nu + i];
        I->c[((size_t)k * nu + i) * nx + c] = q;
      }
    }
  }
  memcpy(I->ff, T->f + (size_t)n * nx, sizeof(double) * nx);
  return KIP_OK;
}

void sd_infl_lambda(const sd_infl *I, int k, const double *m, double *lam) {
  int nx = I->nx;
  const double *Rk = I->R + (size_t)k * nx * nx;
  for (int j = 0; j < nx; j++) {
    double s = 0;
    for (int c = 0; c < nx; c++)
      s += Rk[c * nx + j] * m[c];
    lam[j] = s;
  }
}

void sd_infl_gram(const sd_traj *T, const sd_infl *I, const unsigned char *mask,
                  double W, double *IM) {
  int nx = I->nx, nu = I->nu;
  memset(IM, 0, sizeof(double) * nx * nx);
  for (int k = 0; k <= I->n; k++)
    for (int i = 0; i < nu; i++) {
      if (mask && !mask[k * nu + i])
        continue;
      const double *c = I->c + ((size_t)k * nu + i) * nx;
      double w = node_weight(T, k) / W;
      for (int a = 0; a < nx; a++)
        for (int b = 0; b < nx; b++)
          IM[a * nx + b] += w * c[a] * c[b];
    }
}

int sd_infl_refine_mask(const sd_traj *T, const sd_infl *I,
                        const unsigned char *base, const double *nu,
                        unsigned char *mask) {
  int nx = I->nx, changed = 0;
  size_t N = ((size_t)T->n + 1) * T->nu;
  for (size_t q = 0; q < N; q++) {
    signed char a = T->arc[q];
    unsigned char in = base[q];
    if (in && a != SD_FREE) {
      const double *c = I->c + q * nx;
      double s = 0;
      for (int j = 0; j < nx; j++)
        s += c[j] * nu[j];
      /* du = -s / W */
      in = (unsigned char)(a == SD_LO ? s < 0 : s > 0);
    }
    changed |= in != mask[q];
    mask[q] = in;
  }
  return changed;
}

int sd_spd_solve(int nx, double *A, const double *r, double *y, double *cond) {
  /* The condition number from the eigenvalues: the matrices are 6 x 6 and
   * the number is what the report needs (the thesis's trouble with
   * Formulation 1 and quasilinearization was ill-conditioning). */
  double Ac[OCP_MAXX * OCP_MAXX], ev[OCP_MAXX];
  memcpy(Ac, A, sizeof(double) * nx * nx);
  gsl_matrix_view av = gsl_matrix_view_array(Ac, nx, nx);
  gsl_vector_view evv = gsl_vector_view_array(ev, nx);
  gsl_eigen_symm_workspace *ws = gsl_eigen_symm_alloc(nx);
  if (!ws)
    return kip_error(KIP_ESYSTEM, "out of memory");
  gsl_error_handler_t *old = gsl_set_error_handler_off();
  int gst = gsl_eigen_symm(&av.matrix, &evv.vector, ws);
  gsl_eigen_symm_free(ws);
  double emin = INFINITY, emax = 0;
  for (int j = 0; j < nx; j++) {
    emin = fmin(emin, ev[j]);
    emax = fmax(emax, fabs(ev[j]));
  }
  *cond = emin > 0 ? emax / emin : INFINITY;
  gsl_matrix_view m = gsl_matrix_view_array(A, nx, nx);
  gsl_vector_const_view rv = gsl_vector_const_view_array(r, nx);
  gsl_vector_view yv = gsl_vector_view_array(y, nx);
  int st = gst ? gst : gsl_linalg_cholesky_decomp1(&m.matrix);
  if (!st)
    st = gsl_linalg_cholesky_solve(&m.matrix, &rv.vector, &yv.vector);
  gsl_set_error_handler(old);
  if (st || !(*cond < 1e14))
    return kip_error(KIP_ENUMERIC,
                     "the %dx%d influence matrix is singular or not positive "
                     "definite (condition %.3g)",
                     nx, nx, *cond);
  return KIP_OK;
}
