#include "numeric.h"

#include "kip_error.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_min.h>

double smooth_brent(double (*f)(double x, void *params), void *params, double a,
                    double x, double b, double fx, double tol) {
  double fa = f(a, params), fb = f(b, params), fmin;
  return smooth_brent_fx(f, params, a, fa, x, fx, b, fb, tol, &fmin);
}

double smooth_brent_fx(double (*f)(double x, void *params), void *params,
                       double a, double fa, double x, double fx, double b,
                       double fb, double tol, double *fmin) {
  gsl_function F = {f, params};
  *fmin = fx;
  gsl_min_fminimizer *mz = gsl_min_fminimizer_alloc(gsl_min_fminimizer_brent);
  if (!mz)
    return x;
  if (gsl_min_fminimizer_set_with_values(mz, &F, x, fx, a, fa, b, fb) !=
      GSL_SUCCESS) {
    gsl_min_fminimizer_free(mz);
    return x;
  }
  for (int it = 0; it < 100; it++) {
    if (gsl_min_fminimizer_iterate(mz) != GSL_SUCCESS)
      break;
    if (gsl_min_test_interval(gsl_min_fminimizer_x_lower(mz),
                              gsl_min_fminimizer_x_upper(mz), tol,
                              0.0) == GSL_SUCCESS)
      break;
  }
  double best = gsl_min_fminimizer_x_minimum(mz);
  *fmin = gsl_min_fminimizer_f_minimum(mz);
  gsl_min_fminimizer_free(mz);
  return best;
}

int smooth_poly_qr(const double *x, double c, double s, gsl_matrix *qr,
                   gsl_vector *tau) {
  const size_t n = qr->size1, np = qr->size2;
  for (size_t j = 0; j < n; j++) {
    double u = (x[j] - c) / s, pw = 1.0;
    for (size_t a = 0; a < np; a++, pw *= u)
      gsl_matrix_set(qr, j, a, pw);
  }
  int st = gsl_linalg_QR_decomp(qr, tau);
  if (st != GSL_SUCCESS)
    return kip_error(KIP_ENUMERIC,
                     "least-squares polynomial: QR of %zu x %zu: %s", n, np,
                     gsl_strerror(st));
  return KIP_OK;
}
