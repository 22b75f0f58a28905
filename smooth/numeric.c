#include "numeric.h"

#include "kip_error.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>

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
