#include "spline.h"

#include "kip_error.h"
#include "numeric.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_roots.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Search range for log10 of the scaled p.  At 10^-6 the equivalent cutoff
 * p^(-1/2m) is far above the Nyquist frequency (the spline interpolates);
 * the upper end is a decade of p beyond the cutoff pi/n rad per sample,
 * where only the least-squares polynomial of degree m-1 is left, capped so
 * that the band system, whose condition number grows like 1000 p, still
 * gives the trace to 1e-4 (measured: at 10^12 it is off by 0.04). */
#define SPLINE_LOG_P_MIN (-6.0)
#define SPLINE_LOG_P_CAP 11.0
#define SPLINE_GRID_STEP 0.25
#define SPLINE_BRENT_TOL 1e-5 /* Brent's final bracket in log10 p */

void smooth_spline_free(smooth_spline *s) {
  free(s->tau);
  free(s->bval);
  free(s->bstart);
  free(s->coef);
  free(s->r);
  smooth_band_free(&s->H);
  smooth_band_free(&s->Om);
  smooth_band_free(&s->L);
  smooth_band_free(&s->dL);
  smooth_band_free(&s->S);
  smooth_band_free(&s->C);
  memset(s, 0, sizeof *s);
}

/* ---- B-splines --------------------------------------------------------------
 * GSL's gsl_bspline finds the knot interval of every point by a linear
 * scan (GSL 2.7), which makes n evaluations O(n^2), slow on long series
 * (tests/bench_smooth.sh times kip-smooth's growth with n).  The interval
 * is known here (or found by bisection), so the basis
 * comes from de Boor's recurrence for the non-zero B-splines and their
 * derivatives directly (de Boor 1978, BSPLVD; in the form of Piegl &
 * Tiller 1997, The NURBS Book, algorithm A2.3).  The knot vector is the
 * data's scaled times with the two ends repeated k times. */

static double spline_knot(const smooth_spline *s, long j) {
  long p = s->k - 1, q = j - p;
  if (q < 0)
    q = 0;
  if (q > (long)s->n - 1)
    q = (long)s->n - 1;
  return s->tau[q];
}

size_t smooth_spline_interval(const smooth_spline *s, double x) {
  size_t lo = 0, hi = s->n - 1; /* tau[lo] <= x < tau[hi] */
  if (x <= s->tau[0])
    return 0;
  if (x >= s->tau[hi])
    return hi - 1;
  while (hi - lo > 1) {
    size_t mid = lo + (hi - lo) / 2;
    if (s->tau[mid] <= x)
      lo = mid;
    else
      hi = mid;
  }
  return lo;
}

void smooth_spline_basis(const smooth_spline *s, size_t i, double x, int nd,
                         double ders[][SMOOTH_SPLINE_KMAX]) {
  enum { K = SMOOTH_SPLINE_KMAX };
  const int p = s->k - 1;        /* degree */
  const long span = (long)i + p; /* knot span index: knots[span] = tau_i */
  double ndu[K][K], a[2][K], left[K], right[K];
  ndu[0][0] = 1.0;
  for (int j = 1; j <= p; j++) { /* basis values, and knot differences */
    left[j] = x - spline_knot(s, span + 1 - j);
    right[j] = spline_knot(s, span + j) - x;
    double saved = 0.0;
    for (int r = 0; r < j; r++) {
      ndu[j][r] = right[r + 1] + left[j - r];
      double temp = ndu[r][j - 1] / ndu[j][r];
      ndu[r][j] = saved + right[r + 1] * temp;
      saved = left[j - r] * temp;
    }
    ndu[j][j] = saved;
  }
  for (int j = 0; j <= p; j++)
    ders[0][j] = ndu[j][p];
  for (int r = 0; r <= p; r++) { /* derivatives of basis function r */
    int s1 = 0, s2 = 1;
    a[0][0] = 1.0;
    for (int q = 1; q <= nd; q++) {
      double d = 0.0;
      int rk = r - q, pk = p - q;
      if (r >= q) {
        a[s2][0] = a[s1][0] / ndu[pk + 1][rk];
        d = a[s2][0] * ndu[rk][pk];
      }
      int j1 = rk >= -1 ? 1 : -rk, j2 = r - 1 <= pk ? q - 1 : p - r;
      for (int j = j1; j <= j2; j++) {
        a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][rk + j];
        d += a[s2][j] * ndu[rk + j][pk];
      }
      if (r <= pk) {
        a[s2][q] = -a[s1][q - 1] / ndu[pk + 1][r];
        d += a[s2][q] * ndu[r][pk];
      }
      ders[q][r] = d;
      int tmp = s1;
      s1 = s2;
      s2 = tmp;
    }
  }
  double f = p;
  for (int q = 1; q <= nd; q++) {
    for (int j = 0; j <= p; j++)
      ders[q][j] *= f;
    f *= p - q;
  }
}

/* H = B^T B from the basis values at the knots. */
static void spline_gram(smooth_spline *s) {
  smooth_band_zero(&s->H);
  for (size_t i = 0; i < s->n; i++) {
    const double *v = &s->bval[i * s->k];
    size_t j0 = s->bstart[i];
    for (int a = 0; a < s->k; a++)
      for (int c = 0; c <= a; c++)
        *smooth_band_ref(&s->H, j0 + a, j0 + c) += v[a] * v[c];
  }
}

/* Omega_jl = int B_j^(m) B_l^(m) d tau.  On each knot interval the
 * integrand is a polynomial of degree 2(m-1), so m-point Gauss-Legendre is
 * exact. */
static int spline_penalty(smooth_spline *s) {
  gsl_integration_glfixed_table *gl =
      gsl_integration_glfixed_table_alloc((size_t)s->m);
  if (!gl)
    return kip_error(KIP_ESYSTEM, "out of memory");
  double ders[SMOOTH_SPLINE_KMAX][SMOOTH_SPLINE_KMAX];
  smooth_band_zero(&s->Om);
  for (size_t i = 0; i + 1 < s->n; i++) {
    for (size_t q = 0; q < (size_t)s->m; q++) {
      double x, w;
      gsl_integration_glfixed_point(s->tau[i], s->tau[i + 1], q, &x, &w, gl);
      smooth_spline_basis(s, i, x, s->m, ders);
      const double *v = ders[s->m];
      for (int a = 0; a < s->k; a++)
        for (int c = 0; c <= a; c++)
          *smooth_band_ref(&s->Om, i + (size_t)a, i + (size_t)c) +=
              w * v[a] * v[c];
    }
  }
  gsl_integration_glfixed_table_free(gl);
  return KIP_OK;
}

/* Scaled knots tau_i = (t_i - t_0) / h; B-splines of order 2m on them with
 * end knots of multiplicity 2m span every spline on the data's range, the
 * natural spline among them: n + 2m - 2 coefficients. */
static int spline_knots(smooth_spline *s, const double *t) {
  if (!(s->tau = malloc(s->n * sizeof *s->tau)))
    return kip_error(KIP_ESYSTEM, "out of memory");
  for (size_t i = 0; i < s->n; i++) {
    s->tau[i] = (t[i] - s->t0) / s->h;
    if (i > 0 && !(s->tau[i] > s->tau[i - 1]))
      return kip_error(KIP_EINPUT, "time does not increase at sample %zu", i);
  }
  s->nc = s->n + (size_t)s->k - 2;
  return KIP_OK;
}

static int spline_alloc(smooth_spline *s) {
  const size_t b = (size_t)s->k - 1;
  s->bval = malloc(s->n * (size_t)s->k * sizeof *s->bval);
  s->bstart = malloc(s->n * sizeof *s->bstart);
  s->coef = calloc(s->nc, sizeof *s->coef);
  s->r = calloc(s->n, sizeof *s->r);
  if (!s->bval || !s->bstart || !s->coef || !s->r)
    return kip_error(KIP_ESYSTEM, "out of memory");
  smooth_band *bands[] = {&s->H, &s->Om, &s->L, &s->dL, &s->S, &s->C};
  for (size_t q = 0; q < sizeof bands / sizeof bands[0]; q++) {
    int st = smooth_band_alloc(bands[q], s->nc, b);
    if (st)
      return st;
  }
  return KIP_OK;
}

/* The k non-zero B-splines at every knot (the last knot closes the last
 * interval). */
static void spline_basis_at_knots(smooth_spline *s) {
  double ders[SMOOTH_SPLINE_KMAX][SMOOTH_SPLINE_KMAX];
  for (size_t i = 0; i < s->n; i++) {
    size_t iv = i + 1 < s->n ? i : i - 1;
    smooth_spline_basis(s, iv, s->tau[i], 0, ders);
    s->bstart[i] = iv;
    memcpy(&s->bval[i * (size_t)s->k], ders[0], (size_t)s->k * sizeof(double));
  }
}

int smooth_spline_init(smooth_spline *s, int m, const double *t, size_t n) {
  memset(s, 0, sizeof *s);
  if (m < 2 || m > 3)
    return kip_error(KIP_EUSAGE,
                     "spline half order m=%d: only 2 (cubic) and "
                     "3 (quintic) are built",
                     m);
  if (n < (size_t)(2 * m))
    return kip_error(KIP_EINPUT, "%zu samples; the %s spline needs at least %d",
                     n, m == 2 ? "cubic" : "quintic", 2 * m);
  s->m = m;
  s->k = 2 * m;
  s->n = n;
  s->t0 = t[0];
  s->h = (t[n - 1] - t[0]) / (double)(n - 1);
  if (!(s->h > 0.0))
    return kip_error(KIP_EINPUT, "time does not increase");
  int st = spline_knots(s, t);
  if (!st)
    st = spline_alloc(s);
  if (!st) {
    spline_basis_at_knots(s);
    spline_gram(s);
    st = spline_penalty(s);
  }
  if (st)
    smooth_spline_free(s);
  return st;
}

/* ---- data: the polynomial part first ------------------------------------
 * Polynomials of degree < m are in the null space of the penalty and pass
 * through the smoother unchanged, A P = P.  Removing their least-squares
 * part before the band solve (y = P y + r, s = P y + A r) changes nothing in
 * exact arithmetic, but keeps the null-space component out of a system
 * whose condition number grows like p: the polynomial is then reproduced
 * to rounding for every p, not to 1e-16 p. */

static double spline_u(const smooth_spline *s, double tau) {
  return (tau - s->uc) / s->us;
}

/* Least squares on 1, u, .., u^(m-1) by GSL's Householder QR (numeric.h;
 * u in [-1, 1], so the monomials are well conditioned for m <= 3); the
 * residual, r = Q (0; (Q^T y)_m..), comes with the solve. */
static int spline_fit_poly(smooth_spline *s, const double *y) {
  const size_t n = s->n, m = (size_t)s->m;
  double *q = malloc(n * m * sizeof *q), tau[4];
  if (!q)
    return kip_error(KIP_ESYSTEM, "out of memory");
  gsl_matrix_view V = gsl_matrix_view_array(q, n, m);
  gsl_vector_view tauv = gsl_vector_view_array(tau, m);
  int st = smooth_poly_qr(s->tau, s->uc, s->us, &V.matrix, &tauv.vector);
  if (!st) {
    gsl_vector_const_view b = gsl_vector_const_view_array(y, n);
    gsl_vector_view x = gsl_vector_view_array(s->poly, m);
    gsl_vector_view r = gsl_vector_view_array(s->r, n);
    int gs = gsl_linalg_QR_lssolve(&V.matrix, &tauv.vector, &b.vector,
                                   &x.vector, &r.vector);
    if (gs != GSL_SUCCESS)
      st = kip_error(KIP_ENUMERIC, "least-squares polynomial: %s",
                     gsl_strerror(gs));
  }
  free(q);
  return st;
}

int smooth_spline_set_data(smooth_spline *s, const double *y) {
  s->uc = 0.5 * (s->tau[0] + s->tau[s->n - 1]);
  s->us = 0.5 * (s->tau[s->n - 1] - s->tau[0]);
  for (size_t i = 0; i < s->n; i++)
    if (!isfinite(y[i]))
      return kip_error(KIP_EINPUT, "sample %zu is not finite", i);
  memset(s->poly, 0, sizeof s->poly);
  return spline_fit_poly(s, y);
}

/* ---- fit for one p ------------------------------------------------------- */

static double spline_knot_value(const smooth_spline *s, size_t i) {
  const double *v = &s->bval[i * s->k];
  double f = 0.0;
  for (int a = 0; a < s->k; a++)
    f += v[a] * s->coef[s->bstart[i] + (size_t)a];
  return f;
}

/* tr(M H) for symmetric band matrices of the same band. */
static double spline_trace_with_h(const smooth_spline *s,
                                  const smooth_band *M) {
  double tr = 0.0;
  const size_t b = s->H.b;
  for (size_t i = 0; i < s->nc; i++) {
    size_t lo = i > b ? i - b : 0;
    for (size_t j = lo; j <= i; j++) {
      double x = *smooth_band_ref(M, i, j) * *smooth_band_ref(&s->H, i, j);
      tr += j == i ? x : 2.0 * x;
    }
  }
  return tr;
}

int smooth_spline_fit(smooth_spline *s, double p, int want_cov) {
  const size_t nc = s->nc, w = s->H.b + 1;
  for (size_t i = 0; i < nc * w; i++)
    s->L.a[i] = s->H.a[i] + p * s->Om.a[i];
  if (want_cov)
    smooth_band_copy(&s->dL, &s->Om);
  int st = smooth_band_ldlt(&s->L, want_cov ? &s->dL : NULL);
  if (st)
    return st;
  memset(s->coef, 0, nc * sizeof *s->coef);
  for (size_t i = 0; i < s->n; i++)
    for (int a = 0; a < s->k; a++)
      s->coef[s->bstart[i] + (size_t)a] += s->bval[i * s->k + a] * s->r[i];
  smooth_band_solve(&s->L, s->coef);
  s->rss = 0.0;
  for (size_t i = 0; i < s->n; i++) {
    double e = s->r[i] - spline_knot_value(s, i);
    s->rss += e * e;
  }
  smooth_band_inverse(&s->L, want_cov ? &s->dL : NULL, &s->S,
                      want_cov ? &s->C : NULL);
  s->p = p;
  s->trace = spline_trace_with_h(s, &s->S);
  s->have_cov = want_cov;
  if (want_cov) {
    /* C <- S + p dS/dp = d(p G^-1)/dp = G^-1 H G^-1. */
    for (size_t i = 0; i < nc * w; i++)
      s->C.a[i] = s->S.a[i] + p * s->C.a[i];
    s->trace2 = spline_trace_with_h(s, &s->C);
  }
  return KIP_OK;
}

double smooth_spline_gcv(const smooth_spline *s) {
  double n = (double)s->n, dof = n - s->trace;
  return n * s->rss / (dof * dof);
}

double smooth_spline_rgcv(const smooth_spline *s, double gamma) {
  double mu2 = s->trace2 / (double)s->n;
  return smooth_spline_gcv(s) * (gamma + (1.0 - gamma) * mu2);
}

double smooth_spline_mse(const smooth_spline *s, double sigma) {
  double n = (double)s->n, v = sigma * sigma;
  return s->rss / n + 2.0 * v * s->trace / n - v;
}

/* ---- choosing p ---------------------------------------------------------- */

typedef struct {
  smooth_spline *s;
  smooth_spline_rule rule;
  double arg;
  int failed;
} spline_crit;

/* The criterion as a function of log10 p (the natural scale: GCV and the
 * trace vary smoothly in it over many decades). */
static double spline_criterion(double logp, void *vp) {
  spline_crit *c = vp;
  int robust = c->rule == SMOOTH_SPLINE_GCV && c->arg < 1.0;
  if (smooth_spline_fit(c->s, pow(10.0, logp), robust)) {
    c->failed = 1;
    return HUGE_VAL;
  }
  switch (c->rule) {
  case SMOOTH_SPLINE_GCV:
    return robust ? smooth_spline_rgcv(c->s, c->arg) : smooth_spline_gcv(c->s);
  case SMOOTH_SPLINE_SIGMA: return smooth_spline_mse(c->s, c->arg);
  case SMOOTH_SPLINE_EDF: return c->s->trace - c->arg;
  }
  return HUGE_VAL;
}

static double spline_log_p_max(const smooth_spline *s) {
  double hi = 2.0 * s->m * log10((double)s->n / M_PI) + 1.0;
  return hi < SPLINE_LOG_P_CAP ? hi : SPLINE_LOG_P_CAP;
}

/* GCV and the MSE criterion can have several local minima (the quintic
 * GCV curve is often flat, with a spurious dip near interpolation), so the
 * whole range is scanned first and Brent only polishes the best grid
 * point: a local search from a guess is what gives GCV its reputation for
 * occasional wild undersmoothing. */
static int spline_minimize(spline_crit *c, double *logp, int *at_bound) {
  double lo = SPLINE_LOG_P_MIN, hi = spline_log_p_max(c->s);
  size_t ng = (size_t)ceil((hi - lo) / SPLINE_GRID_STEP) + 1;
  double step = (hi - lo) / (double)(ng - 1);
  size_t ibest = 0;
  double fbest = HUGE_VAL;
  for (size_t i = 0; i < ng; i++) {
    double f = spline_criterion(lo + step * (double)i, c);
    if (f < fbest) {
      fbest = f;
      ibest = i;
    }
  }
  if (c->failed || !isfinite(fbest))
    return kip_error(KIP_ENUMERIC, "smoothing spline: criterion failed");
  *at_bound = ibest == 0 ? -1 : ibest == ng - 1 ? 1 : 0;
  double x = lo + step * (double)ibest;
  if (!*at_bound)
    x = smooth_brent(spline_criterion, c, x - step, x, x + step, fbest,
                     SPLINE_BRENT_TOL);
  *logp = x;
  return KIP_OK;
}

/* The trace falls monotonically from n to m as p grows. */
static int spline_match_edf(spline_crit *c, double *logp) {
  double lo = SPLINE_LOG_P_MIN, hi = spline_log_p_max(c->s);
  double flo = spline_criterion(lo, c), fhi = spline_criterion(hi, c);
  if (c->failed)
    return kip_error(KIP_ENUMERIC, "smoothing spline: fit failed");
  if (flo < 0.0 || fhi > 0.0)
    return kip_error(KIP_EINPUT,
                     "edf=%g is out of reach: between %.3f and %.3f for "
                     "these %zu samples",
                     c->arg, fhi + c->arg, flo + c->arg, c->s->n);
  gsl_function F = {spline_criterion, c};
  gsl_root_fsolver *rs = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
  if (!rs)
    return kip_error(KIP_ESYSTEM, "out of memory");
  gsl_root_fsolver_set(rs, &F, lo, hi);
  for (int it = 0; it < 200; it++) {
    if (gsl_root_fsolver_iterate(rs) != GSL_SUCCESS)
      break;
    if (gsl_root_test_interval(gsl_root_fsolver_x_lower(rs),
                               gsl_root_fsolver_x_upper(rs), 1e-10,
                               0.0) == GSL_SUCCESS)
      break;
  }
  *logp = gsl_root_fsolver_root(rs);
  gsl_root_fsolver_free(rs);
  return KIP_OK;
}

int smooth_spline_choose(smooth_spline *s, smooth_spline_rule rule, double arg,
                         int *at_bound) {
  spline_crit c = {s, rule, arg, 0};
  double logp = 0.0;
  *at_bound = 0;
  int st = rule == SMOOTH_SPLINE_EDF ? spline_match_edf(&c, &logp)
                                     : spline_minimize(&c, &logp, at_bound);
  if (st)
    return st;
  return smooth_spline_fit(s, pow(10.0, logp), 1);
}

/* ---- units --------------------------------------------------------------- */

/* sum (y - s)^2 + P int (s^(m)(t))^2 dt with t = h tau gives
 * P h^(1-2m) int (s^(m)(tau))^2 d tau, so p_scaled = P h^(1-2m). */
double smooth_spline_p_physical(const smooth_spline *s, double p_scaled) {
  return p_scaled * pow(s->h, 2 * s->m - 1);
}

double smooth_spline_p_scaled(const smooth_spline *s, double p_physical) {
  return p_physical / pow(s->h, 2 * s->m - 1);
}

/* For evenly spaced data the sum is (1/h) times the integral, so in the
 * frequency domain S = Y / (1 + p omega^(2m)) with omega in rad/sample and p
 * scaled (Woltring 1986, sec. 2): the squared magnitude response of an
 * order-m Butterworth filter with cutoff omega_c = p^(-1/(2m)). */
double smooth_spline_cutoff_hz(const smooth_spline *s, double p_scaled) {
  return pow(p_scaled, -1.0 / (2.0 * s->m)) / (2.0 * M_PI * s->h);
}

/* ---- evaluation ---------------------------------------------------------- */

static double spline_factorial(int j) {
  double f = 1.0;
  for (int i = 2; i <= j; i++)
    f *= i;
  return f;
}

/* Row of the d-th tau-derivative.  Outside the knots the natural spline is
 * the polynomial of degree m-1 matching the derivatives 0..m-1 at the end
 * (all higher ones vanish there), so its row is a Taylor combination of the
 * rows at the end. */
static int spline_tau_row(smooth_spline *s, double tau, int d, double *row,
                          size_t *start) {
  double ders[SMOOTH_SPLINE_KMAX][SMOOTH_SPLINE_KMAX];
  double a = s->tau[0], b = s->tau[s->n - 1];
  double te = tau < a ? a : tau > b ? b : tau, delta = tau - te;
  int top = delta == 0.0 ? d : (d > s->m - 1 ? d : s->m - 1);
  if (d < 0 || top >= s->k)
    return kip_error(KIP_EUSAGE, "derivative %d of a spline of order %d", d,
                     s->k);
  size_t iv = smooth_spline_interval(s, te);
  smooth_spline_basis(s, iv, te, top, ders);
  *start = iv;
  for (int c = 0; c < s->k; c++)
    row[c] = delta == 0.0 ? ders[d][c] : 0.0;
  for (int j = d; delta != 0.0 && j < s->m; j++) {
    double f = pow(delta, j - d) / spline_factorial(j - d);
    for (int c = 0; c < s->k; c++)
      row[c] += f * ders[j][c];
  }
  return KIP_OK;
}

int smooth_spline_row(smooth_spline *s, double t, int d, double *row,
                      size_t *start) {
  int st = spline_tau_row(s, (t - s->t0) / s->h, d, row, start);
  double scale = pow(s->h, -d);
  for (int c = 0; c < s->k; c++)
    row[c] *= scale;
  return st;
}

/* d-th derivative in t of the deflated polynomial. */
static double spline_poly_deriv(const smooth_spline *s, double t, int d) {
  double u = spline_u(s, (t - s->t0) / s->h), du = 1.0 / (s->h * s->us);
  double v = 0.0;
  for (int j = s->m - 1; j >= d; j--) {
    double c = s->poly[j];
    for (int q = 0; q < d; q++)
      c *= (double)(j - q);
    v = v * u + c; /* Horner: v = sum_j c_j j!/(j-d)! u^(j-d) */
  }
  return v * pow(du, d);
}

/* x^T M x for the row, clipped at zero (rounding in the band inverse). */
static double spline_row_var(const smooth_spline *s, const smooth_band *M,
                             size_t start, const double *row) {
  if (!s->have_cov)
    return NAN;
  double q = smooth_band_quad(M, start, row, (size_t)s->k);
  return q > 0.0 ? q : 0.0;
}

int smooth_spline_eval(smooth_spline *s, double t, int d, double *val,
                       double *var_op, double *var_bayes) {
  double row[8];
  size_t start;
  int st = smooth_spline_row(s, t, d, row, &start);
  if (st)
    return st;
  double f = spline_poly_deriv(s, t, d);
  for (int c = 0; c < s->k; c++)
    f += row[c] * s->coef[start + (size_t)c];
  *val = f;
  if (var_op)
    *var_op = spline_row_var(s, &s->C, start, row);
  if (var_bayes)
    *var_bayes = spline_row_var(s, &s->S, start, row);
  return KIP_OK;
}
