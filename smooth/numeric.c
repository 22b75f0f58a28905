#include "numeric.h"

#include "kip_error.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_min.h>

#include <math.h>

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

/* The parabola's step through x, w and v (Brent's p / q), or NAN where
 * the parabola gives no step inside (a, b) shorter than half the step
 * before last, e. */
static double brent_parabola(double a, double b, double x, double fx, double w,
                             double fw, double v, double fv, double e) {
  double r = (x - w) * (fx - fv), q = (x - v) * (fx - fw);
  double p = (x - v) * q - (x - w) * r;
  q = 2.0 * (q - r);
  if (q > 0.0)
    p = -p;
  q = fabs(q);
  if (!(fabs(p) < fabs(0.5 * q * e) && p > q * (a - x) && p < q * (b - x)))
    return NAN;
  return p / q;
}

double smooth_brent_min(double (*f)(double x, void *params), void *params,
                        double a, double fa, double x, double fx, double b,
                        double fb, double tol, double *fmin) {
  const double golden = 0.3819660112501051; /* (3 - sqrt 5) / 2 */
  double w = fa <= fb ? a : b, fw = fa <= fb ? fa : fb;
  double v = fa <= fb ? b : a, fv = fa <= fb ? fb : fa;
  double d = 0.0, e = b - a; /* e: room for a first parabolic step */
  for (int it = 0; it < 100; it++) {
    const double xm = 0.5 * (a + b);
    const double tol1 = 1.4901161193847656e-08 * fabs(x) + tol / 3.0;
    const double tol2 = 2.0 * tol1;
    if (fabs(x - xm) <= tol2 - 0.5 * (b - a))
      break;
    double step =
        fabs(e) > tol1 ? brent_parabola(a, b, x, fx, w, fw, v, fv, e) : NAN;
    e = d;
    if (!isnan(step)) {
      d = step;
      if (x + d - a < tol2 || b - (x + d) < tol2) /* not too near an end */
        d = x < xm ? tol1 : -tol1;
    } else {
      e = x >= xm ? a - x : b - x;
      d = golden * e;
    }
    const double u = x + (fabs(d) >= tol1 ? d : d > 0.0 ? tol1 : -tol1);
    const double fu = f(u, params);
    if (fu <= fx) {
      if (u < x)
        b = x;
      else
        a = x;
      v = w, fv = fw;
      w = x, fw = fx;
      x = u, fx = fu;
    } else {
      if (u < x)
        a = u;
      else
        b = u;
      if (fu <= fw || w == x) {
        v = w, fv = fw;
        w = u, fw = fu;
      } else if (fu <= fv || v == x || v == w) {
        v = u, fv = fu;
      }
    }
  }
  *fmin = fx;
  return x;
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
