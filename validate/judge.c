#include "judge.h"

#include "kip_error.h"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_eigen.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_matrix.h>

#include <math.h>
#include <stdlib.h>

/* r^T C^-1 r on C's leading principal components (judge.h). */
static int judge_chi2(const double *err, const double *draws, int D, size_t L,
                      judgement *j) {
  size_t np = L - 1 < JUDGE_POINTS ? L - 1 : JUDGE_POINTS, idx[JUDGE_POINTS];
  for (size_t q = 0; q < np; q++) /* spread over samples 1..L-1 */
    idx[q] = 1 + (q * (L - 2)) / (np > 1 ? np - 1 : 1);
  gsl_matrix *C = gsl_matrix_calloc(np, np), *V = gsl_matrix_alloc(np, np);
  gsl_vector *ev = gsl_vector_alloc(np);
  gsl_eigen_symmv_workspace *w = gsl_eigen_symmv_alloc(np);
  double *mean = calloc(np, sizeof *mean);
  int st = KIP_OK;
  if (!C || !V || !ev || !w || !mean) {
    st = kip_error(KIP_ESYSTEM, "out of memory");
    goto done;
  }
  for (int d = 0; d < D; d++)
    for (size_t a = 0; a < np; a++)
      mean[a] += draws[(size_t)d * L + idx[a]] / D;
  for (int d = 0; d < D; d++)
    for (size_t a = 0; a < np; a++) {
      double xa = draws[(size_t)d * L + idx[a]] - mean[a];
      for (size_t b = 0; b <= a; b++)
        *gsl_matrix_ptr(C, a, b) +=
            xa * (draws[(size_t)d * L + idx[b]] - mean[b]) / (D - 1);
    }
  for (size_t a = 0; a < np; a++)
    for (size_t b = 0; b < a; b++)
      gsl_matrix_set(C, b, a, gsl_matrix_get(C, a, b));
  gsl_set_error_handler_off();
  if (gsl_eigen_symmv(C, ev, V, w)) {
    st = kip_error(KIP_ENUMERIC, "chi-square: eigenvalues failed");
    goto done;
  }
  gsl_eigen_symmv_sort(ev, V, GSL_EIGEN_SORT_VAL_DESC);
  double top = gsl_vector_get(ev, 0), chi2 = 0.0;
  int dof = 0, cap = D / JUDGE_DRAWS_PER_DOF;
  for (size_t k = 0; k < np && dof < cap; k++) {
    double lam = gsl_vector_get(ev, k);
    if (!(lam > JUDGE_EIG_REL * top))
      break;
    double proj = 0.0;
    for (size_t a = 0; a < np; a++)
      proj += gsl_matrix_get(V, a, k) * err[idx[a]];
    chi2 += proj * proj / lam;
    dof++;
  }
  j->chi2 = chi2;
  j->dof = dof;
  /* C is estimated from D draws (nu = D - 1 degrees of freedom), so r^T
   * C^-1 r is Hotelling's T^2, nu dof / (nu - dof + 1) F(dof, nu - dof + 1),
   * not a chi-square: a chi-square's tail would reject a true model more
   * often than it says (the smallest eigenvalues of a sample covariance
   * come out too small) */
  double nu = D - 1.0;
  j->p = dof > 0 ? gsl_cdf_fdist_Q(chi2 * (nu - dof + 1) / (dof * nu), dof,
                                   nu - dof + 1)
                 : NAN;
done:
  gsl_matrix_free(C);
  gsl_matrix_free(V);
  gsl_vector_free(ev);
  gsl_eigen_symmv_free(w);
  free(mean);
  return st;
}

/* The share of the draws (with the measured difference among them, so
 * that p is never 0) whose fraction within 2 sd is at most the measured
 * one's. */
static double judge_within2_p(const double *err_sd, const double *draws, int D,
                              size_t L, double within2) {
  int below = 1;
  for (int d = 0; d < D; d++) {
    size_t n = 0, in = 0;
    for (size_t i = 1; i < L; i++) {
      if (!(err_sd[i] > 0.0))
        continue;
      n++;
      in += fabs(draws[(size_t)d * L + i]) <= 2.0 * err_sd[i];
    }
    below += n && (double)in / (double)n <= within2;
  }
  return (double)below / (D + 1.0);
}

int judge_segment(const double *err, const double *err_sd, const double *draws,
                  int D, size_t L, judgement *j) {
  j->n = 0;
  j->within2 = NAN;
  j->chi2 = j->p = j->p_within2 = NAN;
  j->dof = 0;
  size_t in = 0;
  for (size_t i = 1; i < L; i++) {
    if (!(err_sd[i] > 0.0))
      continue;
    j->n++;
    in += fabs(err[i]) <= 2.0 * err_sd[i];
  }
  if (j->n)
    j->within2 = (double)in / (double)j->n;
  if (draws && D >= 2 * JUDGE_DRAWS_PER_DOF && L >= 3) {
    if (j->n)
      j->p_within2 = judge_within2_p(err_sd, draws, D, L, j->within2);
    return judge_chi2(err, draws, D, L, j);
  }
  return KIP_OK;
}
