/* Zero-lag Butterworth low-pass and central differences, the standard of
 * biomechanics since Winter, Sidwall & Hobson 1974 (J. Biomech. 7:157):
 *
 *   - gaps (NaN) are bridged by linear interpolation in time and the ends
 *     extended by odd reflection (2 y_0 - y_k), which keeps the slope and
 *     so the rate at the ends (Smith 1989, J. Biomech. 22:967);
 *   - the filter (a cascade of bilinear-transform biquads) runs forward and
 *     then backward, each pass started in its steady state for the first
 *     sample, so the phase cancels; the cutoff of one pass is raised by
 *     Winter's factor 1 / (2^(1/2) - 1)^(1/(2N)) so that the *combined*
 *     filter is -3 dB at the stated cutoff (Winter 2009, sec. 3.4.4.4);
 *   - rates and accelerations by second-order central differences,
 *     one-sided second-order formulas at the two ends;
 *   - the cutoff, unless given, by robust generalized cross-validation, the
 *     criterion of the spline (Craven & Wahba 1979; Lukas 2006, factor
 *     gamma + (1 - gamma) tr(S^T S) / n), which needs nothing but the
 *     linear operator's traces and so applies to any linear smoother
 *     (Hastie & Tibshirani 1990, Generalized Additive Models, ch. 3);
 *     with a known sigma by the predicted mean squared error (Mallows'
 *     C_L), as for the spline; on request by Winter's residual analysis
 *     (Winter 2009, sec. 3.4.4.3): the RMS residual R(fc) is linear in fc
 *     where only noise is being removed; that line, extrapolated to
 *     fc = 0, estimates the noise RMS a, and the cutoff is where
 *     R(fc) = a.
 *
 * Why GCV and not Winter's cutoff by default.  Winter's crossing puts the
 * residual at the full noise level, while at the mean-squared-error optimum
 * it is below it (E RSS = sigma^2 (n - 2 tr S + tr S^T S) + |bias|^2), so
 * it oversmooths.  On the simulated kip-up (62.1 frames/s, 1 degree of
 * noise, 200 replicates; tests/test_smooth_truth.c) Winter's cutoff gives
 * rate errors of 7.6/10.0/8.7 % (phi/theta/psi) where robust GCV's gives
 * 6.4/8.4/7.3 % (accelerations 48.1/39.5/38.2 % against 45.1/37.4/35.5 %);
 * and the rate bias it leaves is larger than the posterior sd allows for:
 * +-1 sd covers the rate at 0.54-0.56 with Winter's cutoff, 0.61-0.68 with
 * GCV's (and 0.58-0.60 under 0.4 degrees of noise tripled mid-take,
 * tests/test_smooth_sd.c: one cutoff for the whole take leaves a rate bias
 * at the control switches that the sd does not allow for; the weighted
 * spline covers 0.68 there).  The posterior sd is calibrated for a
 * smoothing parameter near the MSE optimum, which is what GCV estimates
 * (Nychka 1988).
 *
 * Each step is linear in the data, so the whole operator is: its columns
 * are obtained by passing a unit impulse at every valid sample through the
 * same steps.  An impulse's response dies out geometrically (at the rate
 * of the largest pole modulus r), so each column is computed on a window
 * around its sample that reaches until r^k < 1e-15 (and past the pad, so
 * that reflection at a window edge sees only zeros): O(n w) instead of
 * O(n^2), exact to rounding. */
#include "smooth.h"

#include "kip_error.h"
#include "numeric.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define BUTTER_MAX_SECTIONS 4
#define BUTTER_SPACING_TOL 0.01 /* relative spread of the sampling interval */
#define BUTTER_GRID 400         /* residual analysis: cutoffs tried */
#define BUTTER_FC_MAX 0.4       /* highest cutoff tried, x sampling rate */
#define BUTTER_LOG_STEP 0.04    /* GCV scan: step in log10 fc (10 %) */
#define BUTTER_BRENT_TOL 1e-4   /* Brent's final bracket in log10 fc */
#define BUTTER_TAIL 1e-15       /* impulse response cut below this */

typedef struct {
  int ns; /* biquad sections */
  double b[BUTTER_MAX_SECTIONS][3], a[BUTTER_MAX_SECTIONS][3];
} butter_filter;

typedef struct {
  size_t n, pad;
  size_t pad_want; /* pad before clipping to the series length */
  size_t reach;    /* half-width of an impulse's window (see the top) */
  double dt;
  butter_filter flt;
  double *ext; /* 3 n: extended series */
  double *sm;  /* n: smoothed values */
} butter_work;

/* Scratch of n each: impulse, its bridged series and differences of both. */
typedef struct {
  double *imp, *x, *d1, *d2, *d1x, *d2x;
} butter_scratch;

/* Digital Butterworth low-pass of even order N (one pass) with -3 dB of
 * the forward-backward pair at fc: analog prototype poles on the circle,
 * bilinear transform with prewarping (K = tan(pi fc' / fs)). */
static void butter_design(butter_filter *f, int order, double fc, double fs) {
  const double correction = pow(sqrt(2.0) - 1.0, 1.0 / (2.0 * order));
  double K = tan(M_PI * fc / fs) / correction;
  f->ns = order / 2;
  for (int k = 0; k < f->ns; k++) {
    double theta = M_PI * (2.0 * k + 1.0) / (2.0 * order);
    double Q = 1.0 / (2.0 * sin(theta));
    double norm = 1.0 / (1.0 + K / Q + K * K);
    f->b[k][0] = K * K * norm;
    f->b[k][1] = 2.0 * f->b[k][0];
    f->b[k][2] = f->b[k][0];
    f->a[k][0] = 1.0;
    f->a[k][1] = 2.0 * (K * K - 1.0) * norm;
    f->a[k][2] = (1.0 - K / Q + K * K) * norm;
  }
}

/* Largest pole modulus of the cascade: roots of z^2 + a1 z + a2. */
static double butter_pole_radius(const butter_filter *f) {
  double r = 0.0;
  for (int k = 0; k < f->ns; k++) {
    double a1 = f->a[k][1], a2 = f->a[k][2], disc = a1 * a1 - 4.0 * a2;
    double rk = disc < 0.0 ? sqrt(a2) : 0.5 * (fabs(a1) + sqrt(disc));
    r = fmax(r, rk);
  }
  return r;
}

/* One pass of the cascade over x[0..len-1] in place, forward (dir = +1) or
 * backward (-1), transposed direct form II.  Each section starts in the
 * steady state of a constant input equal to its first input (unit DC gain:
 * z2 = (b2 - a2) x0, z1 = (b1 + b2 - a1 - a2) x0). */
static void butter_pass(const butter_filter *f, double *x, size_t len,
                        int dir) {
  for (int k = 0; k < f->ns; k++) {
    const double *b = f->b[k], *a = f->a[k];
    double x0 = dir > 0 ? x[0] : x[len - 1];
    double z2 = (b[2] - a[2]) * x0;
    double z1 = (b[1] - a[1]) * x0 + z2;
    for (size_t c = 0; c < len; c++) {
      size_t i = dir > 0 ? c : len - 1 - c;
      double in = x[i], out = b[0] * in + z1;
      z1 = b[1] * in - a[1] * out + z2;
      z2 = b[2] * in - a[2] * out;
      x[i] = out;
    }
  }
}

/* Linear interpolation over NaN runs; constant beyond the first and last
 * valid sample.  x gets the filled series. */
static void butter_fill(const double *t, const double *y, size_t n, double *x) {
  size_t prev = n; /* last valid index seen */
  for (size_t i = 0; i < n; i++) {
    if (isnan(y[i]))
      continue;
    if (prev == n)
      for (size_t j = 0; j < i; j++)
        x[j] = y[i];
    else
      for (size_t j = prev + 1; j < i; j++) {
        double w = (t[j] - t[prev]) / (t[i] - t[prev]);
        x[j] = (1.0 - w) * y[prev] + w * y[i];
      }
    x[i] = y[i];
    prev = i;
  }
  for (size_t j = prev + 1; j < n; j++)
    x[j] = y[prev];
}

/* Filled series x -> smoothed series w->sm (odd reflection, filtfilt). */
static void butter_filtfilt(butter_work *w, const double *x) {
  const size_t n = w->n, pad = w->pad;
  double *e = w->ext;
  for (size_t k = 1; k <= pad; k++) {
    e[pad - k] = 2.0 * x[0] - x[k];
    e[pad + n - 1 + k] = 2.0 * x[n - 1] - x[n - 1 - k];
  }
  memcpy(e + pad, x, n * sizeof *x);
  butter_pass(&w->flt, e, n + 2 * pad, +1);
  butter_pass(&w->flt, e, n + 2 * pad, -1);
  memcpy(w->sm, e + pad, n * sizeof *x);
}

/* Second-order differences of an evenly spaced series. */
static void butter_diff(const double *x, size_t n, double dt, double *d1,
                        double *d2) {
  for (size_t i = 1; i + 1 < n; i++) {
    d1[i] = (x[i + 1] - x[i - 1]) / (2.0 * dt);
    d2[i] = (x[i + 1] - 2.0 * x[i] + x[i - 1]) / (dt * dt);
  }
  d1[0] = (-3.0 * x[0] + 4.0 * x[1] - x[2]) / (2.0 * dt);
  d1[n - 1] = (3.0 * x[n - 1] - 4.0 * x[n - 2] + x[n - 3]) / (2.0 * dt);
  d2[0] = (2.0 * x[0] - 5.0 * x[1] + 4.0 * x[2] - x[3]) / (dt * dt);
  d2[n - 1] =
      (2.0 * x[n - 1] - 5.0 * x[n - 2] + 4.0 * x[n - 3] - x[n - 4]) / (dt * dt);
}

/* Long enough for the filter's transient to die out (about two periods of
 * the cutoff), never longer than the reflection allows; and the window an
 * impulse needs, from the pole radius. */
static void butter_setup(butter_work *w, int order, double fc) {
  size_t pad = (size_t)ceil(2.0 / (fc * w->dt));
  if (pad < 3 * (size_t)order + 3)
    pad = 3 * (size_t)order + 3;
  w->pad_want = pad;
  w->pad = pad < w->n - 1 ? pad : w->n - 1;
  butter_design(&w->flt, order, fc, 1.0 / w->dt);
  double r = butter_pole_radius(&w->flt);
  double k =
      r > 0.0 && r < 1.0 ? ceil(log(BUTTER_TAIL) / log(r)) : (double)w->n;
  size_t reach = k < (double)w->n ? (size_t)k : w->n;
  w->reach = reach > pad + 1 ? reach : pad + 1;
}

static double butter_rss(butter_work *w, int order, double fc, const double *x,
                         const double *y) {
  butter_setup(w, order, fc);
  butter_filtfilt(w, x);
  double rss = 0.0;
  for (size_t i = 0; i < w->n; i++)
    if (!isnan(y[i]))
      rss += (y[i] - w->sm[i]) * (y[i] - w->sm[i]);
  return rss;
}

/* ---- the operator, column by column ------------------------------------- */

/* Window [*lo, *hi] of the response to an impulse at valid sample j: the
 * bridged impulse is non-zero from the previous to the next valid sample
 * (to the ends if there is none), and the response reaches w->reach
 * beyond. */
static void butter_window(const butter_work *w, const double *y, size_t j,
                          size_t *lo, size_t *hi) {
  size_t a = j, b = j;
  while (a > 0 && isnan(y[a - 1]))
    a--;
  if (a > 0)
    a--; /* the previous valid sample, or 0 */
  while (b + 1 < w->n && isnan(y[b + 1]))
    b++;
  if (b + 1 < w->n)
    b++;
  *lo = a > w->reach ? a - w->reach : 0;
  *hi = b + w->reach < w->n - 1 ? b + w->reach : w->n - 1;
}

/* The column of S for valid sample j on its window: b->x[lo..hi] gets the
 * bridged impulse, w->sm[lo..hi] its smoothed series.  On the window the
 * series is filtered as a series of its own: outside it the impulse and
 * its response are zero to BUTTER_TAIL, and a window edge that is not an
 * end of the data is more than the pad away from any non-zero input, so
 * its reflection and steady-state start see zeros. */
static void butter_column(butter_work *w, const double *t, const double *y,
                          size_t j, size_t lo, size_t hi, butter_scratch *b) {
  for (size_t i = lo; i <= hi; i++)
    b->imp[i] = isnan(y[i]) ? NAN : (i == j ? 1.0 : 0.0);
  size_t len = hi - lo + 1;
  butter_fill(t + lo, b->imp + lo, len, b->x + lo);
  butter_work sub = *w;
  sub.n = len;
  sub.pad = w->pad_want < len - 1 ? w->pad_want : len - 1;
  sub.sm = w->sm + lo;
  butter_filtfilt(&sub, b->x + lo);
}

/* tr S and tr S^T S over the valid samples, for the current setup (the
 * GCV criterion; butter_propagate gets the same from its columns). */
static void butter_traces(butter_work *w, const double *t, const double *y,
                          butter_scratch *b, double *tr, double *tr2) {
  *tr = *tr2 = 0.0;
  for (size_t j = 0; j < w->n; j++) {
    if (isnan(y[j]))
      continue;
    size_t lo, hi;
    butter_window(w, y, j, &lo, &hi);
    butter_column(w, t, y, j, lo, hi, b);
    *tr += w->sm[j];
    for (size_t i = lo; i <= hi; i++)
      if (!isnan(y[i]))
        *tr2 += w->sm[i] * w->sm[i];
  }
}

/* Propagation.  With F the gap-bridging interpolation (x = F y), S =
 * S_filt F the value operator and L_d the difference operator of order d
 * (L_0 = I), from the columns S e_j:
 *
 *   operator   var_op[d][i]    = sum_j (L_d S e_j)_i^2 = (L_d S S^T L_d^T)_ii
 *   posterior  var_bayes[d][i] = sum_j (L_d S e_j)_i (L_d F e_j)_i
 *                              = (L_d S F^T L_d^T)_ii
 *
 * The second is L_d C L_d^T / sigma^2 for the posterior covariance C of
 * the samples: C's columns at the valid samples are sigma^2 S exactly
 * (C P^T = sigma^2 S, smooth.h), and a gap sample's column is taken as the
 * same interpolation of its neighbours' columns that bridges the gap
 * (C e_g ~ sigma^2 S F^T e_g), which leaves out the interpolation's own
 * error inside a gap.  Without gaps F = I and it is diag(L_d S L_d^T).  In
 * the interior the filter is Toeplitz with the response of the two passes,
 * H(f) = |H_1(f)|^2 = 1 / (1 + (v/K)^2N), v = tan(pi f / fs) (the bilinear
 * image of the analog 1 / (1 + (f/fc')^2N), fc' the single-pass cutoff):
 * in [0, 1], and the Wiener filter P / (P + sigma^2) for a signal of
 * spectrum P = sigma^2 (K/v)^2N, an N-fold integrated white noise as for
 * the spline of half order N (Wahba 1978).  The posterior variance is then
 * sigma^2 int |L_d(f)|^2 H(f) df, the Wiener filter's error spectrum
 * sigma^2 H(f) seen through L_d, against sigma^2 int |L_d(f)|^2 H(f)^2 df
 * for the noise alone.  Near the ends
 * the reflection makes S unsymmetric and only its symmetric part enters;
 * the posterior variance is floored at the operator's there, so it never
 * claims less than the measurement error alone.
 *
 * The differences of a column are taken on its window: at a window edge
 * that is not an end the values are zero to BUTTER_TAIL, so the one-sided
 * formulas there change nothing.  tr S and tr S^T S are summed over
 * valid samples for the sigma estimate. */
static void butter_propagate(butter_work *w, const double *t, const double *y,
                             smooth_fit *f, butter_scratch *b) {
  const size_t n = w->n;
  for (int d = 0; d < 3; d++) {
    memset(f->var_op[d], 0, n * sizeof(double));
    memset(f->var_bayes[d], 0, n * sizeof(double));
  }
  f->edf = f->edf2 = 0.0;
  for (size_t j = 0; j < n; j++) {
    if (isnan(y[j]))
      continue;
    size_t lo, hi;
    butter_window(w, y, j, &lo, &hi);
    butter_column(w, t, y, j, lo, hi, b);
    size_t len = hi - lo + 1;
    butter_diff(b->x + lo, len, w->dt, b->d1x + lo, b->d2x + lo);
    butter_diff(w->sm + lo, len, w->dt, b->d1 + lo, b->d2 + lo);
    /* a claimed sd weights sample j's column by its variance (smooth.h) */
    double vj = f->claimed ? f->claimed_sd[j] * f->claimed_sd[j] : 1.0;
    for (size_t i = lo; i <= hi; i++) {
      f->var_op[0][i] += vj * w->sm[i] * w->sm[i];
      f->var_op[1][i] += vj * b->d1[i] * b->d1[i];
      f->var_op[2][i] += vj * b->d2[i] * b->d2[i];
      f->var_bayes[0][i] += vj * w->sm[i] * b->x[i];
      f->var_bayes[1][i] += vj * b->d1[i] * b->d1x[i];
      f->var_bayes[2][i] += vj * b->d2[i] * b->d2x[i];
      if (!isnan(y[i]))
        f->edf2 += w->sm[i] * w->sm[i];
    }
    f->edf += w->sm[j];
  }
  for (int d = 0; d < 3; d++)
    for (size_t i = 0; i < n; i++)
      if (!(f->var_bayes[d][i] >= f->var_op[d][i]))
        f->var_bayes[d][i] = f->var_op[d][i];
}

/* ---- choosing the cutoff ------------------------------------------------- */

/* Winter's residual analysis.  The straight line is fitted over cutoffs
 * from 20 % to 40 % of the sampling rate (40 % to 80 % of the Nyquist
 * frequency), where a signal sampled fast enough for film analysis has no
 * power left. */
static double butter_residual_cutoff(butter_work *w, int order, const double *x,
                                     const double *y, size_t nv) {
  const double fs = 1.0 / w->dt, fmax = BUTTER_FC_MAX * fs;
  double fc[BUTTER_GRID], R[BUTTER_GRID];
  for (int g = 0; g < BUTTER_GRID; g++) {
    fc[g] = fmax * (g + 1) / BUTTER_GRID;
    R[g] = sqrt(butter_rss(w, order, fc[g], x, y) / (double)nv);
  }
  double sx = 0, sy = 0, sxx = 0, sxy = 0, cnt = 0;
  for (int g = 0; g < BUTTER_GRID; g++)
    if (fc[g] >= 0.2 * fs) {
      sx += fc[g];
      sy += R[g];
      sxx += fc[g] * fc[g];
      sxy += fc[g] * R[g];
      cnt++;
    }
  double slope = (cnt * sxy - sx * sy) / (cnt * sxx - sx * sx);
  double a = (sy - slope * sx) / cnt; /* intercept: noise RMS */
  for (int g = 1; g < BUTTER_GRID; g++)
    if (R[g] <= a && R[g - 1] > a) /* first crossing, interpolated */
      return fc[g - 1] +
             (fc[g] - fc[g - 1]) * (R[g - 1] - a) / (R[g - 1] - R[g]);
  int best = 0; /* no crossing: closest approach */
  for (int g = 1; g < BUTTER_GRID; g++)
    if (fabs(R[g] - a) < fabs(R[best] - a))
      best = g;
  return fc[best];
}

typedef struct {
  butter_work *w;
  butter_scratch *b;
  const double *t, *y, *x; /* times, data (NaN = missing), bridged data */
  double nv;               /* valid samples */
  int order;
  smooth_select rule; /* GCV or SIGMA */
  double arg;         /* gamma, or sigma */
  double best;        /* smallest criterion so far (for pruning) */
} butter_crit;

/* (Robust) GCV V = n RSS / (n - tr S)^2 * (gamma + (1 - gamma) tr(S^T S)
 * / n), or the predicted MSE RSS / n + 2 sigma^2 tr S / n - sigma^2, at
 * cutoff 10^lf.  RSS costs O(n), the traces O(n w); since V >= gamma RSS /
 * n and MSE >= RSS / n - sigma^2 for any cutoff, a cutoff whose RSS alone
 * rules it out while scanning is not traced (prune = 1). */
static double butter_criterion_at(butter_crit *c, double lf, int prune) {
  double rss = butter_rss(c->w, c->order, pow(10.0, lf), c->x, c->y);
  int gcv = c->rule == SMOOTH_SELECT_GCV;
  double bound = gcv ? c->arg * rss / c->nv : rss / c->nv - c->arg * c->arg;
  if (prune && bound > c->best)
    return HUGE_VAL;
  double tr, tr2;
  butter_traces(c->w, c->t, c->y, c->b, &tr, &tr2);
  double v;
  if (gcv) {
    double dof = c->nv - tr;
    v = dof > 0.0 ? c->nv * rss / (dof * dof) *
                        (c->arg + (1.0 - c->arg) * tr2 / c->nv)
                  : HUGE_VAL;
  } else {
    v = rss / c->nv + 2.0 * c->arg * c->arg * tr / c->nv - c->arg * c->arg;
  }
  if (v < c->best)
    c->best = v;
  return v;
}

static double butter_criterion(double lf, void *vp) {
  return butter_criterion_at(vp, lf, 0);
}

/* The criterion over log10 fc from half a cycle over the record, fs / 2n,
 * to BUTTER_FC_MAX fs, from the top down (the cheap, short windows first,
 * so that the pruning bound bites on the expensive low cutoffs); Brent
 * polishes the best grid point.  As for the spline, the whole range is
 * scanned: GCV can dip spuriously near interpolation.  *at_bound as for
 * the spline: -1 at the highest cutoff (nearly interpolating), +1 at the
 * lowest. */
static int butter_gcv_cutoff(butter_crit *c, double *fc, int *at_bound) {
  const double fs = 1.0 / c->w->dt;
  double lo = log10(fs / (2.0 * (double)c->w->n));
  double hi = log10(BUTTER_FC_MAX * fs);
  size_t ng = (size_t)ceil((hi - lo) / BUTTER_LOG_STEP) + 1;
  double step = (hi - lo) / (double)(ng - 1);
  size_t ibest = ng;
  double fbest = HUGE_VAL;
  c->best = HUGE_VAL;
  for (size_t g = ng; g-- > 0;) {
    double v = butter_criterion_at(c, lo + step * (double)g, 1);
    if (v < fbest) {
      fbest = v;
      ibest = g;
    }
  }
  if (ibest == ng)
    return kip_error(KIP_ENUMERIC, "butterworth: no cutoff has a finite "
                                   "criterion");
  *at_bound = ibest == ng - 1 ? -1 : ibest == 0 ? 1 : 0;
  double x = lo + step * (double)ibest;
  if (!*at_bound)
    x = smooth_brent(butter_criterion, c, x - step, x, x + step, fbest,
                     BUTTER_BRENT_TOL);
  *fc = pow(10.0, x);
  return KIP_OK;
}

static int butter_check_spacing(const double *t, size_t n, double *dt) {
  *dt = (t[n - 1] - t[0]) / (double)(n - 1);
  for (size_t i = 1; i < n; i++) {
    double step = t[i] - t[i - 1];
    if (fabs(step - *dt) > BUTTER_SPACING_TOL * *dt)
      return kip_error(KIP_EINPUT,
                       "time is not evenly spaced (step %.6g s at row %zu, "
                       "mean %.6g s); butterworth needs even sampling: use "
                       "--method spline",
                       step, i, *dt);
  }
  return KIP_OK;
}

static int butter_check_opts(const smooth_opts *o, double fs) {
  if (o->filter_order < 2 || o->filter_order % 2 ||
      o->filter_order > 2 * BUTTER_MAX_SECTIONS)
    return kip_error(KIP_EUSAGE,
                     "--filter-order %d: must be even, 2..%d (one pass)",
                     o->filter_order, 2 * BUTTER_MAX_SECTIONS);
  switch (o->select) {
  case SMOOTH_SELECT_GIVEN:
    if (!(o->cutoff_hz > 0.0 && o->cutoff_hz < 0.5 * fs))
      return kip_error(KIP_EINPUT,
                       "cutoff %g Hz must lie between 0 and the Nyquist "
                       "frequency %g Hz",
                       o->cutoff_hz, 0.5 * fs);
    return KIP_OK;
  case SMOOTH_SELECT_GCV:
    if (!(o->gcv_gamma > 0.0 && o->gcv_gamma <= 1.0))
      return kip_error(KIP_EUSAGE, "GCV gamma must be in (0, 1]");
    return KIP_OK;
  case SMOOTH_SELECT_SIGMA:
    if (!(o->sigma > 0.0))
      return kip_error(KIP_EUSAGE, "choosing the cutoff by sigma needs a "
                                   "sigma > 0");
    return KIP_OK;
  case SMOOTH_SELECT_RESIDUAL: return KIP_OK;
  case SMOOTH_SELECT_EDF:
  case SMOOTH_SELECT_REML: break;
  }
  return kip_error(KIP_EUSAGE, "butterworth chooses its cutoff by gcv, "
                               "sigma, residual or a given cutoff");
}

/* The cutoff by the rule of the options; x is the bridged data. */
static int butter_choose(const smooth_opts *o, butter_work *w,
                         butter_scratch *b, const double *t, const double *y,
                         const double *x, size_t nv, double *fc,
                         smooth_fit *f) {
  switch (o->select) {
  case SMOOTH_SELECT_GIVEN: *fc = o->cutoff_hz; return KIP_OK;
  case SMOOTH_SELECT_RESIDUAL:
    *fc = butter_residual_cutoff(w, o->filter_order, x, y, nv);
    return KIP_OK;
  default: {
    butter_crit c = {
        .w = w,
        .b = b,
        .t = t,
        .y = y,
        .x = x,
        .nv = (double)nv,
        .order = o->filter_order,
        .rule = o->select,
        .arg = o->select == SMOOTH_SELECT_GCV ? o->gcv_gamma : o->sigma,
        .best = HUGE_VAL,
    };
    int st = butter_gcv_cutoff(&c, fc, &f->at_bound);
    if (!st)
      f->score = butter_criterion(log10(*fc), &c);
    return st;
  }
  }
}

/* Cutoff, smoothed series, differences, propagated variances. */
static int butter_run(const smooth_opts *o, butter_work *w, butter_scratch *b,
                      const double *t, const double *y, double *x,
                      smooth_fit *f) {
  const size_t n = w->n;
  size_t nv = 0;
  for (size_t i = 0; i < n; i++)
    nv += !isnan(y[i]);
  butter_fill(t, y, n, x);
  double fc = NAN;
  int st = butter_choose(o, w, b, t, y, x, nv, &fc, f);
  if (st)
    return st;
  f->rss = butter_rss(w, o->filter_order, fc, x, y);
  memcpy(f->val[0], w->sm, n * sizeof *w->sm);
  butter_diff(f->val[0], n, w->dt, f->val[1], f->val[2]);
  butter_propagate(w, t, y, f, b);
  f->nvalid = nv;
  f->param = fc;
  f->cutoff_hz = fc;
  f->chosen_by = o->select;
  return KIP_OK;
}

int smooth_by_butterworth(const smooth_opts *o, const double *t,
                          const double *y, size_t n, smooth_fit *f) {
  butter_work w = {.n = n};
  int st = butter_check_spacing(t, n, &w.dt);
  if (!st)
    st = butter_check_opts(o, 1.0 / w.dt);
  if (st)
    return st;
  /* ext: 3 n; sm, the bridged data and six scratch series: n each */
  double *mem = malloc(11 * n * sizeof *mem);
  if (!mem)
    return kip_error(KIP_ESYSTEM, "out of memory");
  w.ext = mem;
  w.sm = mem + 3 * n;
  double *s = mem + 5 * n;
  butter_scratch b = {s, s + n, s + 2 * n, s + 3 * n, s + 4 * n, s + 5 * n};
  st = butter_run(o, &w, &b, t, y, mem + 4 * n, f);
  free(mem);
  return st;
}
