#include "spline.h"

#include "kip_error.h"
#include "numeric.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_roots.h>

#include <math.h>
#include <pthread.h>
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

static void spline_rhs(smooth_spline *s);

static void spline_release_tables(smooth_spline *s);

void smooth_spline_free(smooth_spline *s) {
  spline_release_tables(s); /* bval, drows, bstart and Om's storage */
  free(s->tau);
  free(s->coef);
  free(s->r);
  free(s->alpha);
  free(s->beta);
  free(s->rhs);
  smooth_band_free(&s->H);
  smooth_band_free(&s->L);  /* and S, kept in it */
  smooth_band_free(&s->dL); /* and C */
  memset(s, 0, sizeof *s);
}

/* ---- B-splines --------------------------------------------------------------
 * GSL's gsl_bspline finds the knot interval of every point by a linear
 * scan (GSL 2.7), which makes n evaluations O(n^2), slow on long series
 * (tests/bench_smooth.sh times kip-smooth's growth with n).  The interval
 * is known here (or found by bisection), so the basis comes from the
 * recurrences for the non-zero B-splines and their derivatives directly
 * (de Boor 1978: Cox-de Boor for the values of every degree, the
 * derivative recurrence for the derivatives).  The knot vector is the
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

/* The knots that matter on interval i: u[j] = knot (i + j), j = 0 .. 2p +
 * 1 (p = k - 1), so that knot span i + p is [u[p], u[p + 1]). */
static void spline_local_knots(const smooth_spline *s, size_t i, double *u) {
  const size_t p = (size_t)s->k - 1, nu = 2 * (size_t)s->k;
  if (i >= p && i + nu - p <= s->n) { /* no end knot repeated: tau itself */
    memcpy(u, &s->tau[i - p], nu * sizeof *u);
    return;
  }
  for (size_t j = 0; j < nu; j++)
    u[j] = spline_knot(s, (long)(i + j));
}

/* nv[c], c = 0..q0, holds the functions i + p - q0 + c of degree q0 (or
 * one of their derivatives); on return nv[c], c = 0..p, the next
 * derivative order p - q0 of the functions i + c of degree p, by the
 * derivative recurrence d/dx N_(j,q) = q (N_(j,q-1) / (u_(j+q) - u_j) -
 * N_(j+1,q-1) / (u_(j+q+1) - u_(j+1))) (de Boor 1978, X (12)), which holds
 * for the derivatives of the N too, being linear.  Every term kept lies
 * inside its function's support, so no denominator is zero.  Downwards in
 * c, so that entry c - 1 is still the old one when it is read. */
static void spline_deriv_steps(const double *u, int p, int q0, double *nv) {
  for (int q = q0 + 1; q <= p; q++) {
    /* c = q has only the first term, c = 0 only the second */
    nv[q] = q * (0.0 + nv[q - 1] / (u[p + q] - u[p]));
    for (int c = q - 1; c >= 1; c--)
      nv[c] = q * (-nv[c] / (u[p + c + 1] - u[p - q + c + 1]) +
                   nv[c - 1] / (u[p + c] - u[p - q + c]));
    nv[0] = q * (-nv[0] / (u[p + 1] - u[p - q + 1]));
  }
}

/* The B-splines of every degree q <= top at x on the span, by Cox-de Boor:
 * tri[q][c] is the function i + p - q + c of degree q, c = 0..q. */
static void spline_cox_de_boor(const double *u, int p, int top, double x,
                               double tri[][SMOOTH_SPLINE_KMAX]) {
  tri[0][0] = 1.0;
  for (int q = 1; q <= top; q++) {
    double saved = 0.0;
    for (int r = 0; r < q; r++) {
      double right = u[p + r + 1] - x, left = x - u[p + 1 - q + r];
      double temp = tri[q - 1][r] / (right + left);
      tri[q][r] = saved + right * temp;
      saved = left * temp;
    }
    tri[q][q] = saved;
  }
}

/* The basis and its derivatives: the values of every degree at once
 * (Cox-de Boor), then derivative d from the degree p - d values by d steps
 * of the derivative recurrence.  A third of the instructions of the
 * general table of de Boor's BSPLVD (Piegl & Tiller's A2.3), which the
 * evaluation at every sample spent most of its time in. */
void smooth_spline_basis(const smooth_spline *s, size_t i, double x, int nd,
                         double ders[][SMOOTH_SPLINE_KMAX]) {
  enum { K = SMOOTH_SPLINE_KMAX };
  const int p = s->k - 1;
  double u[2 * K], tri[K][K];
  spline_local_knots(s, i, u);
  spline_cox_de_boor(u, p, p, x, tri);
  memcpy(ders[0], tri[p], (size_t)s->k * sizeof(double));
  for (int d = 1; d <= nd; d++) {
    memcpy(ders[d], tri[p - d], (size_t)(p - d + 1) * sizeof(double));
    spline_deriv_steps(u, p, p - d, ders[d]);
  }
}

/* The m-th derivatives alone, which is all the penalty needs: the
 * B-splines of order k - m at x, then m steps of the derivative
 * recurrence; the penalty's Gauss sums spent most of their time in the
 * full table of derivatives. */
static void spline_deriv_m_local(const smooth_spline *s, const double *u,
                                 double x, double out[SMOOTH_SPLINE_KMAX]) {
  const int p = s->k - 1, p0 = p - s->m;
  double tri[SMOOTH_SPLINE_KMAX][SMOOTH_SPLINE_KMAX];
  spline_cox_de_boor(u, p, p0, x, tri);
  memcpy(out, tri[p0], (size_t)(p0 + 1) * sizeof(double));
  spline_deriv_steps(u, p, p0, out);
}

void smooth_spline_basis_deriv_m(const smooth_spline *s, size_t i, double x,
                                 double out[SMOOTH_SPLINE_KMAX]) {
  double u[2 * SMOOTH_SPLINE_KMAX];
  spline_local_knots(s, i, u);
  spline_deriv_m_local(s, u, x, out);
}

/* sum log x_(i stride), i < n, of positive numbers without a logarithm
 * per term: the product kept as mantissa and exponent (frexp), so that no
 * range of them over- or underflows (log det G from the pivots, log det
 * Sigma from the whitening). */
static double spline_sum_log(const double *x, size_t n, size_t stride) {
  double mant = 1.0;
  long ex = 0;
  for (size_t i = 0; i < n;) {
    /* eight at a time, normalized once, unless their product left the
     * normal range (then one by one) */
    size_t end = i + 8 < n ? i + 8 : n;
    double prod = mant;
    for (size_t j = i; j < end; j++)
      prod *= x[j * stride];
    int e;
    if (isnormal(prod)) {
      mant = frexp(prod, &e);
      ex += e;
    } else {
      for (size_t j = i; j < end; j++) {
        mant = frexp(mant * x[j * stride], &e);
        ex += e;
      }
    }
    i = end;
  }
  return log(mant) + (double)ex * M_LN2;
}

/* Row j of W B, the whitened design (spline.h): alpha_j b_j + beta_j
 * b_(j-1), into row[] from *start; its length (k, or k + 1 when it reaches
 * back to b_(j-1), which starts one coefficient earlier or at the same). */
static size_t spline_white_row(const smooth_spline *s, size_t j, double *row,
                               size_t *start) {
  const size_t k = (size_t)s->k;
  const double *v = &s->bval[j * k];
  if (j == 0 || s->beta[j] == 0.0) {
    *start = s->bstart[j];
    for (size_t a = 0; a < k; a++)
      row[a] = s->alpha[j] * v[a];
    return k;
  }
  size_t s0 = s->bstart[j - 1], off = s->bstart[j] - s0;
  const double *u = &s->bval[(j - 1) * k];
  const double al = s->alpha[j], be = s->beta[j];
  *start = s0;
  if (off == 1) { /* every knot but the last: b_j starts one later */
    row[0] = be * u[0];
    for (size_t a = 1; a < k; a++)
      row[a] = be * u[a] + al * v[a - 1];
    row[k] = al * v[k - 1];
    return k + 1;
  }
  size_t len = off + k;
  for (size_t a = 0; a < len; a++)
    row[a] = 0.0;
  for (size_t a = 0; a < k; a++) {
    row[a] += be * u[a];
    row[off + a] += al * v[a];
  }
  return len;
}

/* H += row row^T for a whitened row of len values from coefficient j0;
 * element (j0 + a, j0 + c) of the band is h[c] from the start of stored
 * row j0 + a shifted back by a (band.h's layout), so the inner loop runs
 * along memory.  Inlined with len a constant for the spline's rows (k,
 * k + 1), whose loops the compiler then unrolls: H is rebuilt for every
 * rho that REML tries. */
static inline __attribute__((always_inline)) void
spline_gram_row(double *restrict ha, size_t b, size_t j0,
                const double *restrict row, size_t len) {
  const size_t w = b + 1;
  _Pragma("GCC unroll 8") for (size_t a = 0; a < len; a++) {
    double *h = &ha[(j0 + a) * w + b - a];
    const double ra = row[a];
    _Pragma("GCC unroll 8") for (size_t c = 0; c <= a; c++) h[c] += ra * row[c];
  }
}

/* H = (W B)^T (W B) = B^T Sigma^-1 B, row by whitened row. */
static void spline_gram(smooth_spline *s) {
  double row[SMOOTH_SPLINE_KMAX + 1];
  const size_t b = s->H.b;
  s->h_stale = 0;
  smooth_band_zero(&s->H);
  for (size_t i = 0; i < s->n; i++) {
    size_t j0, len = spline_white_row(s, i, row, &j0);
    switch (len) {
    case 4: spline_gram_row(s->H.a, b, j0, row, 4); break;
    case 5: spline_gram_row(s->H.a, b, j0, row, 5); break;
    case 6: spline_gram_row(s->H.a, b, j0, row, 6); break;
    case 7: spline_gram_row(s->H.a, b, j0, row, 7); break;
    default: spline_gram_row(s->H.a, b, j0, row, len); break;
    }
  }
}

/* Omega_jl = int B_j^(m) B_l^(m) d tau.  On each knot interval the
 * integrand is a polynomial of degree 2(m-1), so m-point Gauss-Legendre is
 * exact. */
/* The penalty and the basis at the knots (values, rates, accelerations)
 * depend on the knots alone, and kip-smooth's columns share theirs unless
 * their gaps differ, so they are made once and shared: the Gauss sums of
 * the penalty are the costliest part of a fit at a known p, and a copy of
 * the tables a column (as the first memo made) touched some 100 fresh
 * pages each, at several microseconds a page fault on the machine the
 * bench runs on.  The last tables made are kept for the process under a
 * lock (the columns are smoothed on threads: the first to need them makes
 * them while the others wait); each spline holds a reference. */
typedef struct spline_tables {
  int refs;
  int m;
  size_t n, b; /* knots; the penalty's half-bandwidth as stored */
  double *tau, *om, *bval, *drows;
  size_t *bstart;
} spline_tables;

static struct {
  pthread_mutex_t lock;
  spline_tables *last;
} knot_memo = {PTHREAD_MUTEX_INITIALIZER, NULL};

/* Under the lock. */
static void spline_tables_unref(spline_tables *t) {
  if (!t || --t->refs > 0)
    return;
  free(t->tau);
  free(t->om);
  free(t->bval);
  free(t->drows);
  free(t->bstart);
  free(t);
}

static spline_tables *spline_tables_new(const smooth_spline *s, size_t b) {
  const size_t n = s->n, k = (size_t)s->k;
  spline_tables *t = calloc(1, sizeof *t);
  if (!t)
    return NULL;
  t->refs = 1;
  t->tau = malloc(n * sizeof *t->tau);
  t->om = calloc(s->nc * (b + 1), sizeof *t->om);
  t->bval = malloc(n * k * sizeof *t->bval);
  t->drows = malloc(2 * n * k * sizeof *t->drows);
  t->bstart = malloc(n * sizeof *t->bstart);
  if (!t->tau || !t->om || !t->bval || !t->drows || !t->bstart) {
    spline_tables_unref(t);
    return NULL;
  }
  memcpy(t->tau, s->tau, n * sizeof *t->tau);
  t->m = s->m;
  t->n = n;
  t->b = b;
  return t;
}

static int spline_tables_match(const spline_tables *t, const smooth_spline *s,
                               size_t b) {
  return t && t->m == s->m && t->n == s->n && t->b == b &&
         memcmp(t->tau, s->tau, s->n * sizeof *s->tau) == 0;
}

static void spline_use_tables(smooth_spline *s, spline_tables *t) {
  s->tables = t;
  s->bval = t ? t->bval : NULL;
  s->drows = t ? t->drows : NULL;
  s->bstart = t ? t->bstart : NULL;
  s->Om.n = t ? s->nc : 0;
  s->Om.b = t ? t->b : 0;
  s->Om.a = t ? t->om : NULL;
}

static void spline_release_tables(smooth_spline *s) {
  if (!s->tables)
    return;
  pthread_mutex_lock(&knot_memo.lock);
  spline_tables_unref(s->tables);
  pthread_mutex_unlock(&knot_memo.lock);
  spline_use_tables(s, NULL);
}

void smooth_spline_memo_release(void) {
  pthread_mutex_lock(&knot_memo.lock);
  spline_tables_unref(knot_memo.last);
  knot_memo.last = NULL;
  pthread_mutex_unlock(&knot_memo.lock);
}

static int spline_penalty_sums(smooth_spline *s);
static void spline_basis_at_knots(smooth_spline *s);

/* The knots' tables, the last ones made if they are for these knots, else
 * made here (and kept as the last), for a penalty of half-bandwidth b. */
static int spline_knot_tables(smooth_spline *s, size_t b) {
  pthread_mutex_lock(&knot_memo.lock);
  int st = KIP_OK;
  spline_tables *t = knot_memo.last;
  if (spline_tables_match(t, s, b)) {
    t->refs++;
    spline_use_tables(s, t);
  } else if (!(t = spline_tables_new(s, b))) {
    st = kip_error(KIP_ESYSTEM, "out of memory");
  } else {
    spline_use_tables(s, t);
    spline_basis_at_knots(s);
    if ((st = spline_penalty_sums(s))) {
      spline_tables_unref(t);
      spline_use_tables(s, NULL);
    } else {
      spline_tables_unref(knot_memo.last);
      knot_memo.last = t;
      t->refs++;
    }
  }
  pthread_mutex_unlock(&knot_memo.lock);
  return st;
}

static int spline_penalty_sums(smooth_spline *s) {
  gsl_integration_glfixed_table *gl =
      gsl_integration_glfixed_table_alloc((size_t)s->m);
  if (!gl)
    return kip_error(KIP_ESYSTEM, "out of memory");
  double v[SMOOTH_SPLINE_KMAX], u[2 * SMOOTH_SPLINE_KMAX];
  smooth_band_zero(&s->Om);
  for (size_t i = 0; i + 1 < s->n; i++) {
    spline_local_knots(s, i, u);
    for (size_t q = 0; q < (size_t)s->m; q++) {
      double x, w;
      gsl_integration_glfixed_point(s->tau[i], s->tau[i + 1], q, &x, &w, gl);
      spline_deriv_m_local(s, u, x, v);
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

/* Half-bandwidth k - 1 of B^T B, one more for correlated errors (the
 * whitened rows reach one coefficient further back). */
static size_t spline_band_width(const smooth_spline *s) {
  return (size_t)s->k - 1 + (s->correlated ? 1 : 0);
}

static int spline_alloc(smooth_spline *s) {
  const size_t b = spline_band_width(s);
  s->coef = calloc(s->nc, sizeof *s->coef);
  s->r = calloc(s->n, sizeof *s->r);
  s->alpha = malloc(s->n * sizeof *s->alpha);
  s->beta = calloc(s->n, sizeof *s->beta);
  s->rhs = calloc(s->nc, sizeof *s->rhs);
  if (!s->coef || !s->r || !s->alpha || !s->beta || !s->rhs)
    return kip_error(KIP_ESYSTEM, "out of memory");
  for (size_t i = 0; i < s->n; i++)
    s->alpha[i] = 1.0;
  smooth_band *bands[] = {&s->H, &s->L, &s->dL};
  for (size_t q = 0; q < sizeof bands / sizeof bands[0]; q++) {
    int st = smooth_band_alloc(bands[q], s->nc, b);
    if (st)
      return st;
  }
  s->S = s->L; /* the inverse in place of the factors (spline.h) */
  s->C = s->dL;
  return KIP_OK;
}

/* The k non-zero B-splines at every knot (the last knot closes the last
 * interval). */
static void spline_basis_at_knots(smooth_spline *s) {
  double ders[SMOOTH_SPLINE_KMAX][SMOOTH_SPLINE_KMAX];
  const size_t k = (size_t)s->k;
  for (size_t i = 0; i < s->n; i++) {
    size_t iv = i + 1 < s->n ? i : i - 1;
    smooth_spline_basis(s, iv, s->tau[i], 2, ders);
    s->bstart[i] = iv;
    memcpy(&s->bval[i * k], ders[0], k * sizeof(double));
    memcpy(&s->drows[2 * i * k], ders[1], k * sizeof(double));
    memcpy(&s->drows[(2 * i + 1) * k], ders[2], k * sizeof(double));
  }
}

int smooth_spline_init(smooth_spline *s, int m, const double *t, size_t n) {
  return smooth_spline_init_errors(s, m, t, n, 0);
}

int smooth_spline_init_errors(smooth_spline *s, int m, const double *t,
                              size_t n, int correlated) {
  memset(s, 0, sizeof *s);
  s->correlated = correlated;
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
    /* H waits for the first fit: a claimed sd replaces the unit one first */
    s->h_stale = 1;
    st = spline_knot_tables(s, spline_band_width(s));
  }
  if (st)
    smooth_spline_free(s);
  return st;
}

/* The whitening of AR(1) errors with sd d_i: z_0 = e_0 / d_0 and
 * z_i = (e_i / d_i - phi_i e_(i-1) / d_(i-1)) / sqrt(1 - phi_i^2), the
 * innovations of the Markov chain e_i / d_i = phi_i e_(i-1) / d_(i-1) +
 * sqrt(1 - phi_i^2) eps_i whose consecutive correlation is phi_i =
 * rho^(tau_i - tau_(i-1)) (the sign of a negative rho to the power of the
 * whole steps, so that even sampling gives the discrete AR(1)). */
int smooth_spline_set_errors(smooth_spline *s, const double *sd, double rho) {
  if (!(fabs(rho) < 1.0) || (rho != 0.0 && !s->correlated))
    return kip_error(KIP_EUSAGE,
                     "spline errors: correlation %g not available "
                     "(|rho| < 1, and the spline made for it)",
                     rho);
  /* |rho|^step as exp(step log |rho|): one logarithm for the series */
  const double log_rho = rho != 0.0 ? log(fabs(rho)) : 0.0;
  for (size_t i = 0; i < s->n; i++) {
    double d = sd ? sd[i] : 1.0;
    if (!(d > 0.0) || !isfinite(d))
      return kip_error(KIP_EINPUT, "sample %zu: sd %g is not positive", i, d);
    double phi = 0.0;
    if (i > 0 && rho != 0.0) {
      double step = s->tau[i] - s->tau[i - 1];
      phi = exp(step * log_rho);
      if (rho < 0.0 && ((long)floor(step + 0.5)) % 2 != 0)
        phi = -phi;
    }
    double c = 1.0 / sqrt(1.0 - phi * phi);
    s->alpha[i] = c / d;
    s->beta[i] = i > 0 ? -c * phi / (sd ? sd[i - 1] : 1.0) : 0.0;
  }
  s->rho = rho;
  s->logdet_sigma = -2.0 * spline_sum_log(s->alpha, s->n, 1);
  double w = 0.0;
  for (size_t i = 0; i < s->n; i++)
    w += sd ? 1.0 / (sd[i] * sd[i]) : 1.0;
  s->log_p_shift = log10(w / (double)s->n);
  spline_gram(s);
  spline_rhs(s);
  return KIP_OK;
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
  int st = spline_fit_poly(s, y);
  if (!st)
    spline_rhs(s);
  return st;
}

/* ---- fit for one p ------------------------------------------------------- */

/* The whitened residual sum of squares sum_i (alpha_i e_i + beta_i
 * e_(i-1))^2, e_i = r_i - s(tau_i) from the basis kept at the knots; with
 * k a constant for the spline's orders (unrolled), as it is computed at
 * every trial p. */
static inline __attribute__((always_inline)) double
spline_rss_k(const smooth_spline *s, size_t k) {
  double rss = 0.0, eprev = 0.0;
  for (size_t i = 0; i < s->n; i++) {
    const double *v = &s->bval[i * k], *c = &s->coef[s->bstart[i]];
    double f = 0.0;
    _Pragma("GCC unroll 8") for (size_t a = 0; a < k; a++) f += v[a] * c[a];
    double e = s->r[i] - f;
    double z = s->alpha[i] * e + s->beta[i] * eprev;
    rss += z * z;
    eprev = e;
  }
  return rss;
}

static double spline_rss(const smooth_spline *s) {
  return s->k == 6 ? spline_rss_k(s, 6) : spline_rss_k(s, 4);
}

/* x^T M x over the whole vector (M symmetric band): O(n b).  Row i's
 * stored elements (i, j), j = i - b .. i, are mi[0 .. b]; the rows from b
 * on have the full band, and for the spline's bands that loop is
 * instantiated with b a constant (unrolled): REML forms the penalty a^T
 * Omega a at every trial p.  The same sums in the same order as one loop
 * over every row would make. */
static inline __attribute__((always_inline)) double
spline_band_form_full(const double *a, size_t n, size_t b, const double *x,
                      double q) {
  for (size_t i = b; i < n; i++) {
    const double *mi = &a[i * (b + 1)], *xi = &x[i - b];
    double off = 0.0;
    _Pragma("GCC unroll 8") for (size_t c = 0; c < b; c++) off += mi[c] * xi[c];
    q += x[i] * (mi[b] * x[i] + 2.0 * off);
  }
  return q;
}

static double spline_band_form(const smooth_band *M, const double *x) {
  const size_t n = M->n, b = M->b, head = b < n ? b : n;
  double q = 0.0;
  for (size_t i = 0; i < head; i++) {
    double off = 0.0;
    for (size_t j = 0; j < i; j++)
      off += *smooth_band_ref(M, i, j) * x[j];
    q += x[i] * (*smooth_band_ref(M, i, i) * x[i] + 2.0 * off);
  }
  switch (b) {
  case 3: return spline_band_form_full(M->a, n, 3, x, q);
  case 4: return spline_band_form_full(M->a, n, 4, x, q);
  case 5: return spline_band_form_full(M->a, n, 5, x, q);
  case 6: return spline_band_form_full(M->a, n, 6, x, q);
  default: return spline_band_form_full(M->a, n, b, x, q);
  }
}

/* Component i of W x (the whitening of spline.h). */
static double spline_white(const smooth_spline *s, const double *x, size_t i) {
  return s->alpha[i] * x[i] + (i > 0 ? s->beta[i] * x[i - 1] : 0.0);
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

/* B^T Sigma^-1 r = B^T W^T (W r), the right side of every fit: it changes
 * only with the data and the errors' model. */
static void spline_rhs(smooth_spline *s) {
  const size_t k = (size_t)s->k;
  memset(s->rhs, 0, s->nc * sizeof *s->rhs);
  for (size_t i = 0; i < s->n; i++) {
    double v = s->alpha[i] * spline_white(s, s->r, i);
    if (i + 1 < s->n)
      v += s->beta[i + 1] * spline_white(s, s->r, i + 1);
    double *rhs = &s->rhs[s->bstart[i]];
    const double *bv = &s->bval[i * k];
    for (size_t a = 0; a < k; a++)
      rhs[a] += bv[a] * v;
  }
}

/* What every criterion needs: G = H + p Omega factored (with its tangent
 * for the covariance), the coefficients, the whitened RSS, log det G and
 * the penalty a^T Omega a. */
static int spline_fit_core(smooth_spline *s, double p, int tangent) {
  const size_t nc = s->nc, w = s->H.b + 1;
  if (s->h_stale)
    spline_gram(s);
  int st;
  if (tangent) {
    double *restrict L = s->L.a;
    const double *restrict H = s->H.a, *restrict Om = s->Om.a;
    for (size_t i = 0; i < nc * w; i++)
      L[i] = H[i] + p * Om[i];
    smooth_band_copy(&s->dL, &s->Om);
    st = smooth_band_ldlt(&s->L, &s->dL);
  } else { /* G = H + p Omega formed as the factorization goes */
    st = smooth_band_ldlt_sum(&s->L, &s->H, &s->Om, p);
  }
  if (st)
    return st;
  memcpy(s->coef, s->rhs, nc * sizeof *s->coef);
  smooth_band_solve(&s->L, s->coef);
  s->rss = spline_rss(s);
  s->logdet_g = spline_sum_log(&s->L.a[s->L.b], s->L.n, s->L.b + 1);
  s->penalty = spline_band_form(&s->Om, s->coef);
  s->p = p;
  s->have_cov = 0;
  s->trace = s->trace2 = NAN;
  return KIP_OK;
}

int smooth_spline_fit_reml(smooth_spline *s, double p) {
  return spline_fit_core(s, p, 0);
}

int smooth_spline_fit(smooth_spline *s, double p, int want_cov) {
  const size_t nc = s->nc, w = s->H.b + 1;
  int st = spline_fit_core(s, p, want_cov);
  if (st)
    return st;
  smooth_band_inverse(&s->L, want_cov ? &s->dL : NULL, &s->S,
                      want_cov ? &s->C : NULL);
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

double smooth_spline_reml_sigma2(const smooth_spline *s) {
  return (s->rss + s->p * s->penalty) / (double)(s->n - (size_t)s->m);
}

double smooth_spline_reml_fixed(const smooth_spline *s, double sigma2) {
  double q = s->rss + s->p * s->penalty;
  double nm = (double)(s->n - (size_t)s->m),
         ncm = (double)(s->nc - (size_t)s->m);
  return nm * log(sigma2) + s->logdet_sigma + s->logdet_g - ncm * log(s->p) +
         q / sigma2;
}

double smooth_spline_reml(const smooth_spline *s) {
  double q = s->rss + s->p * s->penalty;
  double nm = (double)(s->n - (size_t)s->m),
         ncm = (double)(s->nc - (size_t)s->m);
  return nm * log(q) + s->logdet_sigma + s->logdet_g - ncm * log(s->p);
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
  int st = c->rule == SMOOTH_SPLINE_REML
               ? smooth_spline_fit_reml(c->s, pow(10.0, logp))
               : smooth_spline_fit(c->s, pow(10.0, logp), robust);
  if (st) {
    c->failed = 1;
    return HUGE_VAL;
  }
  switch (c->rule) {
  case SMOOTH_SPLINE_GCV:
    return robust ? smooth_spline_rgcv(c->s, c->arg) : smooth_spline_gcv(c->s);
  case SMOOTH_SPLINE_SIGMA: return smooth_spline_mse(c->s, c->arg);
  case SMOOTH_SPLINE_EDF: return c->s->trace - c->arg;
  case SMOOTH_SPLINE_REML:
    return c->arg > 0.0 ? smooth_spline_reml_fixed(c->s, c->arg)
                        : smooth_spline_reml(c->s);
  }
  return HUGE_VAL;
}

/* The range of log10 p for unit weights, moved by the errors' mean
 * weight (s->log_p_shift, smooth_spline_set_errors): a weighted
 * criterion's p is the unweighted one's over the mean variance (spline.h),
 * and so are the interpolating end and the conditioning cap. */
static double spline_log_p_min(const smooth_spline *s) {
  return SPLINE_LOG_P_MIN + s->log_p_shift;
}

static double spline_log_p_max(const smooth_spline *s) {
  double hi = 2.0 * s->m * log10((double)s->n / M_PI) + 1.0;
  return (hi < SPLINE_LOG_P_CAP ? hi : SPLINE_LOG_P_CAP) + s->log_p_shift;
}

/* GCV and the MSE criterion can have several local minima (the quintic
 * GCV curve is often flat, with a spurious dip near interpolation), so the
 * whole range is scanned first and Brent only polishes the best grid
 * point: a local search from a guess is what gives GCV its reputation for
 * occasional wild undersmoothing. */
static int spline_minimize(spline_crit *c, double *logp, int *at_bound) {
  double lo = spline_log_p_min(c->s), hi = spline_log_p_max(c->s);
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
  double lo = spline_log_p_min(c->s), hi = spline_log_p_max(c->s);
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

/* ---- REML, and the errors' correlation ----------------------------------
 * The restricted likelihood is smooth in log p and, unlike GCV, has no
 * spurious dip near interpolation, so a coarse scan of log p brackets its
 * minimum, which Brent finds from the scan's three points about it
 * (smooth_brent_min) to REML_P_TOL: a hundredth of a decade, where the
 * sampling sd of log p is some 0.04 decades at 2000 samples and more on
 * fewer (from the criterion's curvature, -2 log L rising by 1), so the
 * choice is as good as the likelihood can make it.  p moved by the whole
 * tolerance moves the values by 1-3 % of their sd and the sd by up to 1 %
 * (measured on tests/bench_smooth.sh's series and the shipped kip-up);
 * Brent's last parabolas land well inside it: against a walk and GSL's
 * Brent to the same bracket the values moved by at most 0.4 % of their
 * sd on those.
 *
 * rho.  With sigma profiled out, REML over p and rho has a ridge on a
 * take: a motion with sharp events (the joint stops and torque switches of
 * the kip-up) is explained almost as well by a smoother curve plus
 * strongly correlated noise that carries the events.  Measured on the
 * kip-up at 62.1 frames/s with AR(1) noise of lag-one correlation 0.5 and
 * its true sd claimed: rho 0.9 against 0.35 at nearly equal likelihood;
 * for independent noise, rho 0.2-0.26 and sigma 1.2-1.55 times the true
 * one, and +-1 sd covering values and rates at 0.79 and 0.76
 * (tests/test_smooth_sd.c).  The claimed sd resolves it: the claim is the
 * errors' sd, and the residuals' level against it tells how much of the
 * claimed noise is slow enough to pass through the smoother.  So:
 *
 *   1. p by REML with rho = 0 and sigma profiled;
 *   2. the claim checked against the residuals (reml_check_claim): sigma0,
 *      their excess over a white claim; the claim is widened by it when it
 *      exceeds 1 by more than three standard errors of a chi-square over
 *      its degrees of freedom (3 sqrt(2 / dof)), or at all where fewer than
 *      REML_TEST_DOF are left for the test; never narrowed;
 *   3. rho and p by REML with sigma fixed at that scale (rho at 0.2, 0.5,
 *      0.8, then parabolas, each rho with its p): a residual level below
 *      the (widened) claim is correlated noise that the smoother lets
 *      through.
 *
 * A claim too small and correlated noise together cannot be told apart
 * from a claim widened to white noise of the residuals' level: the second
 * is what 2 takes, and the values' bars are then too narrow (measured in
 * tests/test_smooth_sd.c: half the true sd claimed, rho 0.5). */
#define REML_SCAN_STEP 2.0   /* decades of p: the first, coarse scan */
#define REML_P_STEP 0.25     /* decades of p: a search from a guess */
#define REML_P_TOL 0.01      /* Brent's tolerance, decades */
#define REML_P_NEAR 0.1      /* decades: a warm start's parabola */
#define REML_RHO_TOL 0.005   /* Brent's final bracket in rho */
#define REML_CHECK_DOF 0.25  /* residual dof, over n, for REML's check */
#define REML_CHECK_GAMMA 0.3 /* robust GCV's factor (spline.h) */
#define REML_RHO_DOF 0.1     /* residual dof, over n, to estimate rho */
#define REML_TEST_DOF 5.0    /* residual dof for the claim's chi-square test */

/* The minimum over log p from three points xs[0] < xs[1] < xs[2] of
 * known criterion fs: while an end is below the middle the bracket moves
 * that way, each step the golden ratio longer than the last (as Numerical
 * Recipes' mnbrak), never past the range; then Brent inside it
 * (smooth_brent_min), or the end of the range where the criterion still
 * falls towards it.  *x and *fx the minimum and its criterion. */
#define REML_GROW 1.618034
static void reml_descend(spline_crit *c, double xs[3], double fs[3], double *x,
                         double *fx) {
  const double lo = spline_log_p_min(c->s), hi = spline_log_p_max(c->s);
  for (int walk = 0; walk < 80; walk++) {
    int left = fs[0] < fs[1] && xs[0] > lo && !(fs[2] < fs[0] && xs[2] < hi);
    int right = !left && fs[2] < fs[1] && xs[2] < hi;
    if (left) {
      double nx = fmax(lo, xs[0] - REML_GROW * (xs[1] - xs[0]));
      xs[2] = xs[1], fs[2] = fs[1];
      xs[1] = xs[0], fs[1] = fs[0];
      xs[0] = nx, fs[0] = spline_criterion(nx, c);
    } else if (right) {
      double nx = fmin(hi, xs[2] + REML_GROW * (xs[2] - xs[1]));
      xs[0] = xs[1], fs[0] = fs[1];
      xs[1] = xs[2], fs[1] = fs[2];
      xs[2] = nx, fs[2] = spline_criterion(nx, c);
    } else {
      break;
    }
  }
  if (fs[0] < fs[1] || fs[2] < fs[1]) { /* at an end of the range */
    int e = fs[0] <= fs[2] ? 0 : 2;
    *x = xs[e];
    *fx = fs[e];
    return;
  }
  *x = smooth_brent_min(spline_criterion, c, xs[0], fs[0], xs[1], fs[1], xs[2],
                        fs[2], REML_P_TOL, fx);
}

/* The minimum over log p near x: the criterion at x and x +- REML_P_STEP
 * (inside the range), then reml_descend. */
static void reml_min_p(spline_crit *c, double *x, double *fx) {
  const double lo = spline_log_p_min(c->s), hi = spline_log_p_max(c->s);
  const double h = REML_P_STEP, x0 = fmin(hi - h, fmax(lo + h, *x));
  double xs[3] = {x0 - h, x0, x0 + h}, fs[3];
  for (int i = 0; i < 3; i++)
    fs[i] = spline_criterion(xs[i], c);
  reml_descend(c, xs, fs, x, fx);
}

/* Near a known minimum (a warm start from a neighbouring rho): the vertex
 * of the parabola through x and x +- REML_P_NEAR, and its value.  Where
 * the vertex lies more than 2 REML_P_NEAR away the parabola is drawn again
 * about it (at most 3 REML_P_NEAR away: an extrapolation, good for the
 * direction and roughly for the distance), up to REML_NEAR_TRIES times;
 * where it does not open upwards, or the tries run out, the last three
 * points start reml_descend. */
#define REML_NEAR_TRIES 3
static void reml_near_p(spline_crit *c, double *x, double *fx) {
  const double lo = spline_log_p_min(c->s), hi = spline_log_p_max(c->s);
  const double h = REML_P_NEAR;
  double x0 = *x;
  for (int t = 0; t < REML_NEAR_TRIES; t++) {
    if (x0 - h < lo || x0 + h > hi) {
      *x = x0;
      reml_min_p(c, x, fx);
      return;
    }
    double f0 = spline_criterion(x0, c), fm = spline_criterion(x0 - h, c);
    double fp = spline_criterion(x0 + h, c), curv = fp - 2.0 * f0 + fm;
    double v = curv > 0.0 ? x0 - 0.5 * h * (fp - fm) / curv : NAN;
    if (fabs(v - x0) <= 2.0 * h) {
      /* the vertex's value from the parabola itself: near a minimum of a
       * smooth criterion it is within rounding of the evaluated one */
      *x = v;
      *fx = f0 - 0.125 * (fp - fm) * (fp - fm) / curv;
      return;
    }
    if (isnan(v) || t + 1 == REML_NEAR_TRIES) {
      double xs[3] = {x0 - h, x0, x0 + h}, fs[3] = {fm, f0, fp};
      reml_descend(c, xs, fs, x, fx);
      return;
    }
    x0 += fmax(-3.0 * h, fmin(3.0 * h, v - x0));
  }
}

typedef struct {
  spline_crit *c;
  const double *sd;
  double logp; /* where the search in p starts; its optimum on return */
  int failed;
} reml_rho;

/* The criterion at rho, minimized over p from the last optimum. */
static double reml_profile_rho(double rho, void *vp) {
  reml_rho *r = vp;
  if (smooth_spline_set_errors(r->c->s, r->sd, rho)) {
    r->failed = 1;
    return HUGE_VAL;
  }
  double f;
  reml_near_p(r->c, &r->logp, &f);
  return f;
}

/* rho (and p, in r->logp) minimizing the criterion of r->c over
 * [0, SMOOTH_RHO_MAX]: the profile at 0.2, 0.5 and 0.8, then successive
 * parabolic interpolation through the best three (REML_RHO_STEPS steps,
 * each warm-started from the p of the nearest rho tried), or the end
 * beyond the best where the parabola does not open upwards.  The profile
 * has been smooth and unimodal wherever it was looked at (the kip-up with
 * AR(1) noise of rho 0-0.7, tests/test_smooth_sd.c), and an error of 0.01
 * in rho changes the sd by well under 1 %. */
#define REML_RHO_STEPS 3
static int reml_choose_rho(reml_rho *r, double *rho, int *at_bound) {
  enum { NP = 3 + REML_RHO_STEPS };
  double x[NP], f[NP], lp[NP];
  int np = 0;
  const double start[3] = {0.2, 0.5, 0.8};
  for (; np < 3; np++) {
    x[np] = start[np];
    f[np] = reml_profile_rho(x[np], r);
    lp[np] = r->logp;
  }
  for (int step = 0; step < REML_RHO_STEPS; step++) {
    /* the best three so far, in order of rho */
    int idx[NP];
    for (int i = 0; i < np; i++)
      idx[i] = i;
    for (int i = 0; i < np; i++) /* by criterion */
      for (int j = i + 1; j < np; j++)
        if (f[idx[j]] < f[idx[i]]) {
          int t = idx[i];
          idx[i] = idx[j];
          idx[j] = t;
        }
    int a = idx[0], b = idx[1], c = idx[2];
    double num = (x[a] - x[b]) * (x[a] - x[b]) * (f[a] - f[c]) -
                 (x[a] - x[c]) * (x[a] - x[c]) * (f[a] - f[b]);
    double den = (x[a] - x[b]) * (f[a] - f[c]) - (x[a] - x[c]) * (f[a] - f[b]);
    double v;
    if (den != 0.0 &&
        (f[b] - f[a]) * (x[c] - x[a]) - (f[c] - f[a]) * (x[b] - x[a]) != 0.0) {
      v = x[a] - 0.5 * num / den;
      /* a parabola opening downwards points away from its vertex */
      double curv =
          ((f[b] - f[a]) / (x[b] - x[a]) - (f[c] - f[a]) / (x[c] - x[a])) /
          (x[b] - x[c]);
      if (!(curv > 0.0))
        v = x[a] + (x[a] < 0.5 ? -0.3 : 0.3);
    } else {
      v = x[a];
    }
    v = fmin(SMOOTH_RHO_MAX, fmax(0.0, v));
    int near = -1; /* the rho tried nearest to v */
    for (int i = 0; i < np; i++)
      if (near < 0 || fabs(x[i] - v) < fabs(x[near] - v))
        near = i;
    if (fabs(x[near] - v) < REML_RHO_TOL)
      break;
    r->logp = lp[near];
    x[np] = v;
    f[np] = reml_profile_rho(v, r);
    lp[np] = r->logp;
    np++;
  }
  int ib = 0;
  for (int i = 1; i < np; i++)
    if (f[i] < f[ib])
      ib = i;
  *rho = x[ib];
  r->logp = lp[ib];
  *at_bound = x[ib] <= 0.0 ? -1 : x[ib] >= SMOOTH_RHO_MAX ? 1 : 0;
  if (r->failed || r->c->failed)
    return kip_error(KIP_ENUMERIC, "smoothing spline: REML criterion failed");
  return KIP_OK;
}

/* The claim's check: sigma0 = the residuals over the claim, and its
 * degrees of freedom; from REML's Q / (n - m) where its fit leaves enough
 * residual degrees of freedom (n - 2 tr A + tr A^2 >= REML_CHECK_DOF n),
 * else from robust GCV's fit, RSS / (n - 2 tr A + tr A^2).  REML follows
 * a rough motion closely, and there Q understates the noise (the shipped
 * kip-up's psi under the rods' 0.04 degrees: REML 0.05 times the claim at
 * 135 of 139 degrees of freedom, GCV 2.5, the truth 2.6). */
static int reml_check_claim(smooth_spline *s, spline_crit *c, double logp,
                            double *sigma0, double *dof, int *by_gcv,
                            double *rho_dof) {
  /* n - 2 tr A <= n - 2 tr A + tr A^2 (A's eigenvalues lie in [0, 1]): the
   * trace alone, without the covariance's tangent, settles most cases */
  int st = smooth_spline_fit(s, pow(10.0, logp), 0);
  if (st)
    return st;
  double q = smooth_spline_reml_sigma2(s);
  double rdof = (double)s->n - 2.0 * s->trace;
  if (rdof < REML_CHECK_DOF * (double)s->n) {
    if ((st = smooth_spline_fit(s, pow(10.0, logp), 1)))
      return st;
    rdof += s->trace2;
  }
  *by_gcv = rdof < REML_CHECK_DOF * (double)s->n;
  *rho_dof = rdof / (double)s->n;
  if (!*by_gcv) {
    *sigma0 = sqrt(q);
    *dof = (double)(s->n - (size_t)s->m);
    return KIP_OK;
  }
  int ab;
  if ((st = smooth_spline_choose(s, SMOOTH_SPLINE_GCV, REML_CHECK_GAMMA, &ab)))
    return st;
  rdof = (double)s->n - 2.0 * s->trace + s->trace2;
  *sigma0 = rdof > 0.0 ? sqrt(s->rss / rdof) : NAN;
  *dof = rdof;
  (void)c;
  return KIP_OK;
}

int smooth_spline_choose_reml(smooth_spline *s, const double *sd,
                              double rho_given, smooth_reml_info *info) {
  spline_crit c = {s, SMOOTH_SPLINE_REML, 0.0, 0};
  memset(info, 0, sizeof *info);
  int st = smooth_spline_set_errors(s, sd, 0.0);
  if (st)
    return st;
  /* 1. rho = 0, sigma profiled: the whole range of p, coarsely */
  const double lo = spline_log_p_min(s), hi = spline_log_p_max(s);
  double best = HUGE_VAL, logp = lo, xs[3], fs[3];
  enum { NSCAN = 16 };
  double scan_x[NSCAN], scan_f[NSCAN];
  int ns = 0, ib = 0;
  for (double x = lo; x <= hi + 1e-9 && ns < NSCAN; x += REML_SCAN_STEP) {
    scan_x[ns] = x;
    scan_f[ns] = spline_criterion(x, &c);
    if (scan_f[ns] < best) {
      best = scan_f[ns];
      ib = ns;
    }
    ns++;
  }
  if (c.failed || !isfinite(best))
    return kip_error(KIP_ENUMERIC, "smoothing spline: REML criterion failed");
  if (ib > 0 && ib + 1 < ns) { /* the scan's neighbours bracket it */
    for (int i = 0; i < 3; i++)
      xs[i] = scan_x[ib - 1 + i], fs[i] = scan_f[ib - 1 + i];
    reml_descend(&c, xs, fs, &logp, &best);
  } else {
    logp = scan_x[ib];
    reml_min_p(&c, &logp, &best);
  }
  /* 2. the claim against the residuals */
  double dof, rdof;
  if ((st = reml_check_claim(s, &c, logp, &info->sigma0, &dof,
                             &info->checked_by_gcv, &rdof)))
    return st;
  const double rthr = REML_RHO_DOF;
  /* widened when significantly above 1; with too few residual degrees of
   * freedom for a test (the fit all but interpolates), by any excess: a
   * claim the residuals cannot check is not taken on trust when what
   * they show is more */
  double s2 = info->sigma0 * info->sigma0;
  int excess =
      dof >= REML_TEST_DOF ? s2 > 1.0 + 3.0 * sqrt(2.0 / dof) : s2 > 1.0;
  info->scale = isfinite(info->sigma0) && excess ? info->sigma0 : 1.0;
  /* 3. rho and p by REML with the errors' sd the claim times scale */
  c.arg = info->scale * info->scale;
  if (!isnan(rho_given)) {
    if ((st = smooth_spline_set_errors(s, sd, rho_given)))
      return st;
    reml_min_p(&c, &logp, &best);
  } else if (s->correlated && rdof >= rthr) {
    reml_rho r = {&c, sd, logp, 0};
    double rho;
    /* the errors' model of the best rho, unless it is the last tried */
    if ((st = reml_choose_rho(&r, &rho, &info->rho_at_bound)) ||
        (s->rho != rho && (st = smooth_spline_set_errors(s, sd, rho))))
      return st;
    logp = r.logp;
  } else {
    reml_min_p(&c, &logp, &best);
  }
  info->at_bound = logp <= lo + REML_P_TOL   ? -1
                   : logp >= hi - REML_P_TOL ? 1
                                             : 0;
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

/* smooth_spline_interval, trying the last interval and the next first:
 * the samples are evaluated in order. */
static size_t spline_interval_near(smooth_spline *s, double x) {
  size_t h = s->iv_hint;
  for (size_t j = h; j < h + 2 && j + 2 < s->n; j++)
    if (s->tau[j] <= x && x < s->tau[j + 1] && (j > 0 || x > s->tau[0]))
      return s->iv_hint = j;
  return s->iv_hint = smooth_spline_interval(s, x);
}

/* Rows d0 .. d0 + nd - 1 (at most the second derivative) at a knot, from
 * the tables made with the basis at the knots: the same recurrences at the
 * same point and interval, so the same bits.  0 where tau is no knot. */
static int spline_knot_rows(const smooth_spline *s, double tau, size_t iv,
                            int d0, int nd, double rows[][SMOOTH_SPLINE_KMAX],
                            size_t *start) {
  const size_t k = (size_t)s->k;
  size_t j = tau == s->tau[iv] ? iv : tau == s->tau[iv + 1] ? iv + 1 : s->n;
  if (j == s->n || s->bstart[j] != iv || d0 + nd > 3)
    return 0;
  for (int q = 0; q < nd; q++) {
    int d = d0 + q;
    const double *src =
        d == 0 ? &s->bval[j * k] : &s->drows[(2 * j + (size_t)d - 1) * k];
    memcpy(rows[q], src, k * sizeof *src);
  }
  *start = iv;
  return 1;
}

/* Row of the d-th tau-derivative.  Outside the knots the natural spline is
 * the polynomial of degree m-1 matching the derivatives 0..m-1 at the end
 * (all higher ones vanish there), so its row is a Taylor combination of the
 * rows at the end. */
static int spline_tau_rows(smooth_spline *s, double tau, int d0, int nd,
                           double rows[][SMOOTH_SPLINE_KMAX], size_t *start) {
  double ders[SMOOTH_SPLINE_KMAX][SMOOTH_SPLINE_KMAX];
  double a = s->tau[0], b = s->tau[s->n - 1];
  double te = tau < a ? a : tau > b ? b : tau, delta = tau - te;
  int dmax = d0 + nd - 1;
  int top = delta == 0.0 ? dmax : (dmax > s->m - 1 ? dmax : s->m - 1);
  if (d0 < 0 || top >= s->k)
    return kip_error(KIP_EUSAGE, "derivative %d of a spline of order %d", dmax,
                     s->k);
  size_t iv = spline_interval_near(s, te);
  if (delta == 0.0 && spline_knot_rows(s, te, iv, d0, nd, rows, start))
    return KIP_OK;
  smooth_spline_basis(s, iv, te, top, ders);
  *start = iv;
  for (int q = 0; q < nd; q++) {
    int d = d0 + q;
    double *row = rows[q];
    for (int c = 0; c < s->k; c++)
      row[c] = delta == 0.0 ? ders[d][c] : 0.0;
    for (int j = d; delta != 0.0 && j < s->m; j++) {
      double f = pow(delta, j - d) / spline_factorial(j - d);
      for (int c = 0; c < s->k; c++)
        row[c] += f * ders[j][c];
    }
  }
  return KIP_OK;
}

static int spline_tau_row(smooth_spline *s, double tau, int d, double *row,
                          size_t *start) {
  double rows[1][SMOOTH_SPLINE_KMAX];
  int st = spline_tau_rows(s, tau, d, 1, rows, start);
  memcpy(row, rows[0], (size_t)s->k * sizeof *row);
  return st;
}

int smooth_spline_row(smooth_spline *s, double t, int d, double *row,
                      size_t *start) {
  int st = spline_tau_row(s, (t - s->t0) / s->h, d, row, start);
  double scale = pow(s->h, -d);
  for (int c = 0; c < s->k; c++)
    row[c] *= scale;
  return st;
}

/* d-th derivative in t of the deflated polynomial, at scaled time tau. */
static double spline_poly_deriv_tau(const smooth_spline *s, double tau, int d) {
  double u = spline_u(s, tau), du = 1.0 / (s->h * s->us);
  double v = 0.0;
  for (int j = s->m - 1; j >= d; j--) {
    double c = s->poly[j];
    for (int q = 0; q < d; q++)
      c *= (double)(j - q);
    v = v * u + c; /* Horner: v = sum_j c_j j!/(j-d)! u^(j-d) */
  }
  for (int q = 0; q < d; q++)
    v *= du;
  return v;
}

static double spline_poly_deriv(const smooth_spline *s, double t, int d) {
  return spline_poly_deriv_tau(s, (t - s->t0) / s->h, d);
}

/* x^T M x for the row, clipped at zero (rounding in the band inverse). */
static double spline_row_var(const smooth_spline *s, const smooth_band *M,
                             size_t start, const double *row) {
  if (!s->have_cov)
    return NAN;
  double q = smooth_band_quad(M, start, row, (size_t)s->k);
  return q > 0.0 ? q : 0.0;
}

/* The three rows' variances against M at once (smooth_band_quad3: each
 * element of the block read once), clipped at zero as spline_row_var. */
static void spline_rows_var3(const smooth_spline *s, const smooth_band *M,
                             size_t start, double rows[3][SMOOTH_SPLINE_KMAX],
                             double var[3]) {
  if (!s->have_cov) {
    var[0] = var[1] = var[2] = NAN;
    return;
  }
  smooth_band_quad3(M, start, rows[0], rows[1], rows[2], (size_t)s->k, var);
  for (int d = 0; d < 3; d++)
    var[d] = var[d] > 0.0 ? var[d] : 0.0;
}

int smooth_spline_eval3(smooth_spline *s, double t, double val[3],
                        double var_op[3], double var_bayes[3]) {
  double rows[3][SMOOTH_SPLINE_KMAX];
  size_t start = 0; /* set when st is KIP_OK; -O3 cannot tell */
  const double tau = (t - s->t0) / s->h;
  int st = spline_tau_rows(s, tau, 0, 3, rows, &start);
  if (st)
    return st;
  /* d/dt = (1/h) d/dtau */
  const double scale[3] = {1.0, 1.0 / s->h, 1.0 / (s->h * s->h)};
  for (int d = 0; d < 3; d++) {
    double f = spline_poly_deriv_tau(s, tau, d);
    for (int c = 0; c < s->k; c++) {
      rows[d][c] *= scale[d];
      f += rows[d][c] * s->coef[start + (size_t)c];
    }
    val[d] = f;
  }
  spline_rows_var3(s, &s->C, start, rows, var_op);
  spline_rows_var3(s, &s->S, start, rows, var_bayes);
  return KIP_OK;
}

int smooth_spline_eval_knot(const smooth_spline *s, size_t i, double *val,
                            double *var_bayes) {
  const size_t k = (size_t)s->k, start = s->bstart[i];
  const double *row = &s->bval[i * k];
  double f = spline_poly_deriv_tau(s, s->tau[i], 0);
  for (size_t c = 0; c < k; c++)
    f += row[c] * s->coef[start + c];
  *val = f;
  *var_bayes = spline_row_var(s, &s->S, start, row);
  return KIP_OK;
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
