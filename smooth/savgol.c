/* Savitzky-Golay smoothing and differentiation (Savitzky & Golay 1964,
 * Anal. Chem. 36:1627), as the local least-squares polynomial it is: at
 * every sample a polynomial of the given degree is fitted to the `window`
 * nearest valid samples and its value and derivatives taken there.  For
 * evenly spaced data without gaps that is the classical convolution; near
 * the ends the window stops at the edge and the fit is evaluated off
 * centre (Gorry 1990, Anal. Chem. 62:570), and across gaps or uneven time
 * it stays a true least-squares fit.  Each output is an explicit weighted
 * sum of the data, so its variance is sigma^2 times the sum of the squared
 * weights.
 *
 * Only that operator sd is reported: a local polynomial fit is not the
 * posterior mean of any prior (the 7-point cubic's frequency response
 * falls to -0.29 at 2/3 of the Nyquist frequency, and a posterior mean's
 * lies in [0, 1]; off centre near the ends the operator is not even
 * symmetric), so there is no bayes sd as for the spline and the
 * Butterworth filter (smooth.h).  The operator sd leaves the bias out; a
 * short window keeps that small, and with the default 7 samples +-1 sd
 * covers the simulated kip-up's value and rate at 0.64-0.69. */
#include "smooth.h"

#include "kip_error.h"
#include "numeric.h"

#include <gsl/gsl_blas.h>
#include <gsl/gsl_linalg.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define SAVGOL_MAX_DEGREE 6

/* Index (into the valid list) of the valid sample nearest in time to t. */
static size_t savgol_nearest(const double *tv, size_t nv, double t) {
  size_t lo = 0, hi = nv - 1;
  while (hi - lo > 1) {
    size_t mid = (lo + hi) / 2;
    if (tv[mid] <= t)
      lo = mid;
    else
      hi = mid;
  }
  return fabs(tv[hi] - t) < fabs(t - tv[lo]) ? hi : lo;
}

/* Weights c[q][j], j < w, of derivative q = 0, 1, 2 at time t of the
 * least-squares polynomial through (tv[j], .).  Local variable u = (t_j -
 * t) / hs keeps the Vandermonde columns of order one; with V = Q R (GSL's
 * Householder QR, numeric.h) c_q = Q R^-T (q! / hs^q) e_q.  qr holds w x
 * (deg + 1) doubles. */
static int savgol_weights(const double *tv, size_t w, int deg, double t,
                          double *qr, double *c[3]) {
  const size_t np = (size_t)deg + 1;
  double hs = 0.5 * (tv[w - 1] - tv[0]), tau[SAVGOL_MAX_DEGREE + 1];
  gsl_matrix_view V = gsl_matrix_view_array(qr, w, np);
  gsl_vector_view tauv = gsl_vector_view_array(tau, np);
  int st = smooth_poly_qr(tv, t, hs, &V.matrix, &tauv.vector);
  if (st)
    return st;
  gsl_matrix_const_view R = gsl_matrix_const_submatrix(&V.matrix, 0, 0, np, np);
  for (int d = 0; d < 3; d++) {
    gsl_vector_view cd = gsl_vector_view_array(c[d], w);
    gsl_vector_view z = gsl_vector_subvector(&cd.vector, 0, np);
    gsl_vector_set_basis(&cd.vector, (size_t)d);
    /* R^T z = e_d, then c_d = Q (z; 0) */
    gsl_blas_dtrsv(CblasUpper, CblasTrans, CblasNonUnit, &R.matrix, &z.vector);
    gsl_linalg_QR_Qvec(&V.matrix, &tauv.vector, &cd.vector);
    gsl_vector_scale(&cd.vector, (d == 2 ? 2.0 : 1.0) / pow(hs, d));
  }
  return KIP_OK;
}

int smooth_by_savgol(const smooth_opts *o, const double *t, const double *y,
                     size_t n, smooth_fit *f) {
  const size_t w = (size_t)o->window;
  if (o->degree < 2 || o->degree > SAVGOL_MAX_DEGREE)
    return kip_error(KIP_EUSAGE,
                     "--degree %d: Savitzky-Golay degree must be 2..%d (2 or "
                     "more for accelerations)",
                     o->degree, SAVGOL_MAX_DEGREE);
  if (o->window < o->degree + 2 || o->window % 2 == 0)
    return kip_error(KIP_EUSAGE,
                     "--window %d: must be odd and at least degree + 2 = %d",
                     o->window, o->degree + 2);
  size_t nv = 0;
  double *tv = malloc(n * sizeof *tv), *yv = malloc(n * sizeof *yv);
  size_t *iv = malloc(n * sizeof *iv);
  double *q = malloc(w * (size_t)(o->degree + 1) * sizeof *q);
  double *cw = malloc(3 * w * sizeof *cw);
  int st = KIP_OK;
  if (!tv || !yv || !iv || !q || !cw) {
    st = kip_error(KIP_ESYSTEM, "out of memory");
    goto done;
  }
  for (size_t i = 0; i < n; i++)
    if (!isnan(y[i])) {
      tv[nv] = t[i];
      yv[nv] = y[i];
      iv[nv++] = i;
    }
  if (nv < w) {
    st = kip_error(KIP_EINPUT,
                   "%zu valid samples; Savitzky-Golay with a window of %zu "
                   "needs at least %zu",
                   nv, w, w);
    goto done;
  }
  double *c[3] = {cw, cw + w, cw + 2 * w};
  f->rss = f->edf = f->edf2 = 0.0;
  size_t jv = 0; /* next valid sample, to recognise sample i among them */
  for (size_t i = 0; i < n; i++) {
    size_t near = savgol_nearest(tv, nv, t[i]);
    size_t s0 = near >= w / 2 ? near - w / 2 : 0;
    if (s0 + w > nv)
      s0 = nv - w;
    if ((st = savgol_weights(tv + s0, w, o->degree, t[i], q, c)))
      goto done;
    for (int d = 0; d < 3; d++) {
      double v = 0.0, ss = 0.0;
      for (size_t j = 0; j < w; j++) {
        /* a claimed sd weights each sample's variance (smooth.h) */
        double sdj = f->claimed ? f->claimed_sd[iv[s0 + j]] : 1.0;
        v += c[d][j] * yv[s0 + j];
        ss += c[d][j] * c[d][j] * sdj * sdj;
      }
      f->val[d][i] = v;
      f->var_op[d][i] = ss;
    }
    if (jv < nv && iv[jv] == i) {
      double e = y[i] - f->val[0][i];
      f->rss += e * e;
      f->edf += c[0][jv - s0];
      for (size_t j = 0; j < w; j++)
        f->edf2 += c[0][j] * c[0][j];
      jv++;
    }
  }
  f->nvalid = nv;
  f->param = (double)w;
  f->chosen_by = SMOOTH_SELECT_GIVEN;
done:
  free(tv);
  free(yv);
  free(iv);
  free(q);
  free(cw);
  return st;
}
