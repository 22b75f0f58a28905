#include "smooth.h"

#include "kip_error.h"
#include "spline.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

void smooth_opts_default(smooth_opts *o) {
  memset(o, 0, sizeof *o);
  o->method = SMOOTH_SPLINE;
  o->select = SMOOTH_SELECT_GCV;
  o->m = 3;
  o->p = NAN;
  o->edf = NAN;
  o->gcv_gamma = 0.3;
  o->sigma = NAN;
  o->cutoff_hz = NAN;
  o->filter_order = 2;
  o->window = 7;
  o->degree = 3;
  o->sd = SMOOTH_SD_DEFAULT;
  o->sd_floor = 0.0;
  o->rho = NAN;
  o->widen_local = 1;
}

int smooth_has_bayes(smooth_method m) {
  return m == SMOOTH_SPLINE || m == SMOOTH_BUTTERWORTH;
}

/* The posterior sd where the method has one: it is the honest error bar
 * (smooth.h); the operator sd only on request. */
smooth_sd smooth_sd_resolve(const smooth_opts *o) {
  if (o->sd != SMOOTH_SD_DEFAULT)
    return o->sd;
  return smooth_has_bayes(o->method) ? SMOOTH_SD_BAYES : SMOOTH_SD_OPERATOR;
}

const char *smooth_method_name(smooth_method m) {
  switch (m) {
  case SMOOTH_SPLINE: return "spline";
  case SMOOTH_BUTTERWORTH: return "butterworth";
  case SMOOTH_SAVGOL: return "savgol";
  }
  return "?";
}

const char *smooth_select_name(smooth_select s) {
  switch (s) {
  case SMOOTH_SELECT_GCV: return "gcv";
  case SMOOTH_SELECT_SIGMA: return "sigma";
  case SMOOTH_SELECT_EDF: return "dof";
  case SMOOTH_SELECT_GIVEN: return "given";
  case SMOOTH_SELECT_RESIDUAL: return "residual";
  case SMOOTH_SELECT_REML: return "reml";
  }
  return "?";
}

int smooth_fit_alloc(smooth_fit *f, size_t n) {
  memset(f, 0, sizeof *f);
  f->n = n;
  f->claimed_sd = calloc(n, sizeof(double));
  f->widen = calloc(n, sizeof(double));
  if (!f->claimed_sd || !f->widen) {
    smooth_fit_free(f);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  for (int d = 0; d < 3; d++) {
    f->val[d] = calloc(n, sizeof(double));
    f->sd[d] = calloc(n, sizeof(double));
    f->var[d] = calloc(n, sizeof(double));
    f->var_op[d] = calloc(n, sizeof(double));
    f->var_bayes[d] = calloc(n, sizeof(double));
    if (!f->val[d] || !f->sd[d] || !f->var[d] || !f->var_op[d] ||
        !f->var_bayes[d]) {
      smooth_fit_free(f);
      return kip_error(KIP_ESYSTEM, "out of memory");
    }
  }
  return KIP_OK;
}

void smooth_fit_free(smooth_fit *f) {
  free(f->claimed_sd);
  free(f->widen);
  for (int d = 0; d < 3; d++) {
    free(f->val[d]);
    free(f->sd[d]);
    free(f->var[d]);
    free(f->var_op[d]);
    free(f->var_bayes[d]);
  }
  memset(f, 0, sizeof *f);
}

size_t smooth_min_samples(const smooth_opts *o) {
  switch (o->method) {
  case SMOOTH_SPLINE: return (size_t)(2 * o->m);
  case SMOOTH_BUTTERWORTH: {
    /* differences need 4; a filter needs room for its transient */
    size_t k = 3 * (size_t)o->filter_order + 3;
    return k > 10 ? k : 10;
  }
  case SMOOTH_SAVGOL: return o->window > 0 ? (size_t)o->window : 1;
  }
  return 1;
}

/* ---- the spline method --------------------------------------------------- */

static int smooth_spline_select(const smooth_opts *o, smooth_spline *s,
                                smooth_fit *f) {
  switch (o->select) {
  case SMOOTH_SELECT_GCV:
    if (!(o->gcv_gamma > 0.0 && o->gcv_gamma <= 1.0))
      return kip_error(KIP_EUSAGE, "GCV gamma must be in (0, 1]");
    return smooth_spline_choose(s, SMOOTH_SPLINE_GCV, o->gcv_gamma,
                                &f->at_bound);
  case SMOOTH_SELECT_SIGMA:
    if (!(o->sigma > 0.0))
      return kip_error(KIP_EUSAGE, "choosing p by sigma needs a sigma > 0");
    return smooth_spline_choose(s, SMOOTH_SPLINE_SIGMA, o->sigma, &f->at_bound);
  case SMOOTH_SELECT_EDF:
    return smooth_spline_choose(s, SMOOTH_SPLINE_EDF, o->edf, &f->at_bound);
  case SMOOTH_SELECT_GIVEN:
    if (!(o->p >= 0.0))
      return kip_error(KIP_EUSAGE, "smoothing parameter p must be >= 0");
    return smooth_spline_fit(s, smooth_spline_p_scaled(s, o->p), 1);
  case SMOOTH_SELECT_REML:
    return smooth_spline_choose(s, SMOOTH_SPLINE_REML, 0.0, &f->at_bound);
  case SMOOTH_SELECT_RESIDUAL: break;
  }
  return kip_error(KIP_EUSAGE, "the spline chooses p by gcv, sigma, edf, "
                               "reml or a given p");
}

/* ---- the spline with a claimed sd (smooth.h) ------------------------------
 */

/* sigma^2 the residuals show for the claim: REML's Q / (n - m), or for the
 * other rules the residual estimate of the whitened residuals. */
static double spline_claim_sigma2(const smooth_spline *s, smooth_select sel) {
  if (sel == SMOOTH_SELECT_REML)
    return smooth_spline_reml_sigma2(s);
  double dof = (double)s->n - 2.0 * s->trace + s->trace2;
  return dof > 0.0 ? s->rss / dof : NAN;
}

/* Fit p (and rho) for the claim d (nv valid samples). */
static int spline_claim_fit(const smooth_opts *o, smooth_spline *s,
                            const double *d, smooth_fit *f) {
  f->rho_estimated = 0;
  f->rho_at_bound = 0;
  f->claim_scale = 1.0;
  f->check_by_gcv = 0;
  f->sigma0 = NAN;
  if (o->select == SMOOTH_SELECT_REML) {
    smooth_reml_info info;
    int st = smooth_spline_choose_reml(s, d, o->rho, &info);
    f->rho = s->rho;
    f->rho_estimated = isnan(o->rho);
    f->at_bound = info.at_bound;
    f->rho_at_bound = info.rho_at_bound;
    f->sigma0 = info.sigma0;
    f->check_by_gcv = info.checked_by_gcv;
    f->claim_scale = info.scale;
    return st;
  }
  f->rho = isnan(o->rho) ? 0.0 : o->rho;
  int st = smooth_spline_set_errors(s, d, f->rho);
  if (!st && o->select == SMOOTH_SELECT_SIGMA) /* the claim is the sigma */
    return smooth_spline_choose(s, SMOOTH_SPLINE_SIGMA, 1.0, &f->at_bound);
  return st ? st : smooth_spline_select(o, s, f);
}

/* Half-width of the local check's window: SMOOTH_WIDEN_DOF effective
 * samples of an AR(1) error, whose mean has the variance of (1 - rho) /
 * (1 + rho) as many independent ones. */
static size_t spline_widen_halfwidth(double rho, size_t nv) {
  double r = rho > 0.0 ? rho : 0.0;
  double w = 0.5 * SMOOTH_WIDEN_DOF * (1.0 + r) / (1.0 - r);
  size_t k = (size_t)ceil(w);
  return k < nv / 2 ? k : nv / 2;
}

/* The local check: e the residuals at the knots, v the variance the fitted
 * model expects of them per unit sigma^2 (d_i^2 minus the posterior
 * variance; e_i^2 / v_i is also the squared leave-one-out residual over
 * its expectation, since 1 - A_ii = v_i / d_i^2).  The mean of e_i^2 / v_i
 * over the window of 2k + 1 samples around each one, each sample counting
 * alike (a sample claimed too small is followed by the fit, so its
 * residual is small but its v smaller still); where it is above
 * SMOOTH_WIDEN_RATIO the claim d is widened by its square root (the factor
 * accumulated in fac).  Returns the samples newly widened. */
static size_t spline_widen(const double *e, const double *v, size_t nv,
                           size_t k, double *d, double *fac, double *ratio) {
  double sz = 0.0;
  size_t lo = 0, hi = 0; /* window [lo, hi) */
  for (size_t i = 0; i < nv; i++) {
    size_t want_lo = i > k ? i - k : 0;
    size_t want_hi = i + k + 1 < nv ? i + k + 1 : nv;
    for (; hi < want_hi; hi++)
      sz += e[hi] * e[hi] / v[hi];
    for (; lo < want_lo; lo++)
      sz -= e[lo] * e[lo] / v[lo];
    ratio[i] = sz / (double)(hi - lo);
  }
  size_t newly = 0;
  for (size_t i = 0; i < nv; i++)
    if (ratio[i] > SMOOTH_WIDEN_RATIO) {
      double w = sqrt(ratio[i]);
      d[i] *= w;
      fac[i] *= w;
      newly++;
    }
  return newly;
}

/* Residuals at the knots and their expected variance per unit sigma^2. */
static int spline_knot_residuals(smooth_spline *s, const double *yv,
                                 const double *d, double *e, double *v) {
  for (size_t i = 0; i < s->n; i++) {
    double val, vb;
    int st = smooth_spline_eval_knot(s, i, &val, &vb);
    if (st)
      return st;
    e[i] = yv[i] - val;
    /* floored: a sample the fit interpolates has e_i = v_i = 0 */
    v[i] = fmax(d[i] * d[i] - vb, 1e-6 * d[i] * d[i]);
  }
  return KIP_OK;
}

/* Fit, check the claim against the residuals, widen and fit again (at most
 * SMOOTH_WIDEN_PASSES times); d holds the claim at the nv valid samples on
 * entry and the widened claim on return, fac the local factors. */
static int spline_claimed(const smooth_opts *o, smooth_spline *s,
                          const double *yv, double *d, double *fac,
                          smooth_fit *f) {
  const size_t nv = s->n;
  double *e = malloc(3 * nv * sizeof *e);
  if (!e)
    return kip_error(KIP_ESYSTEM, "out of memory");
  double *v = e + nv, *ratio = v + nv;
  for (size_t i = 0; i < nv; i++)
    fac[i] = 1.0;
  f->widened = 0;
  int st = KIP_OK;
  for (int pass = 0; !st; pass++) {
    if ((st = spline_claim_fit(o, s, d, f)))
      break;
    f->sigma_hat = sqrt(spline_claim_sigma2(s, o->select));
    if (!o->widen_local || pass == SMOOTH_WIDEN_PASSES)
      break;
    if ((st = spline_knot_residuals(s, yv, d, e, v)))
      break;
    size_t k = spline_widen_halfwidth(f->rho, nv);
    if (spline_widen(e, v, nv, k, d, fac, ratio) == 0)
      break;
  }
  f->widen_max = 1.0;
  for (size_t i = 0; i < nv; i++) {
    f->widened += fac[i] > 1.0;
    f->widen_max = fmax(f->widen_max, fac[i]);
  }
  free(e);
  return st;
}

int smooth_by_spline(const smooth_opts *o, const double *t, const double *y,
                     size_t n, smooth_fit *f) {
  double *tv = malloc(n * sizeof *tv), *yv = malloc(n * sizeof *yv);
  double *dv = malloc(n * sizeof *dv), *fac = malloc(n * sizeof *fac);
  if (!tv || !yv || !dv || !fac) {
    free(tv);
    free(yv);
    free(dv);
    free(fac);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  size_t nv = 0;
  for (size_t i = 0; i < n; i++)
    if (!isnan(y[i])) {
      tv[nv] = t[i];
      dv[nv] = f->claimed ? f->claimed_sd[i] : 1.0;
      yv[nv++] = y[i];
    }
  /* AR(1) errors need the wider bands (spline.h) */
  int correlated = f->claimed && (isnan(o->rho) || o->rho != 0.0);
  smooth_spline s;
  int st = smooth_spline_init_errors(&s, o->m, tv, nv, correlated);
  if (st)
    goto done;
  st = smooth_spline_set_data(&s, yv);
  if (!st)
    st = f->claimed ? spline_claimed(o, &s, yv, dv, fac, f)
                    : smooth_spline_select(o, &s, f);
  for (size_t i = 0; !st && i < n; i++) {
    double v[3], vo[3], vb[3];
    st = smooth_spline_eval3(&s, t[i], v, vo, vb);
    for (int d = 0; d < 3; d++) {
      f->val[d][i] = v[d];
      f->var_op[d][i] = vo[d];
      f->var_bayes[d][i] = vb[d];
    }
  }
  if (!st) {
    f->nvalid = nv;
    f->rss = s.rss;
    f->edf = s.trace;
    f->edf2 = s.trace2;
    f->param = smooth_spline_p_physical(&s, s.p);
    /* a weighted criterion's p is the unweighted one's over the errors'
     * mean variance (1 / mean(1 / d_i^2)): its cutoff is that p's */
    double w = 0.0;
    for (size_t i = 0; i < nv; i++)
      w += 1.0 / (dv[i] * dv[i]);
    f->cutoff_hz = smooth_spline_cutoff_hz(&s, s.p * (double)nv / w);
    f->chosen_by = o->select;
    f->score =
        o->select == SMOOTH_SELECT_GCV ? smooth_spline_rgcv(&s, o->gcv_gamma)
        : o->select == SMOOTH_SELECT_SIGMA ? smooth_spline_mse(&s, o->sigma)
        : o->select == SMOOTH_SELECT_REML  ? smooth_spline_reml(&s)
                                           : NAN;
    for (size_t i = 0, j = 0; f->claimed && i < n; i++)
      if (!isnan(y[i])) {
        f->claimed_sd[i] = dv[j];
        f->widen[i] = fac[j++];
      }
  }
  smooth_spline_free(&s);
done:
  free(tv);
  free(yv);
  free(dv);
  free(fac);
  return st;
}

/* ---- the driver ---------------------------------------------------------- */

static int smooth_check_input(const smooth_opts *o, const double *t,
                              const double *y, size_t n, size_t *nv) {
  *nv = 0;
  for (size_t i = 0; i < n; i++) {
    if (!isfinite(t[i]) || (i > 0 && !(t[i] > t[i - 1])))
      return kip_error(KIP_EINPUT, "time is not increasing at row %zu", i);
    if (isinf(y[i]))
      return kip_error(KIP_EINPUT, "infinite value at row %zu", i);
    *nv += !isnan(y[i]);
  }
  if (*nv == 0)
    return kip_error(KIP_EINPUT, "every value is NaN: nothing to smooth");
  size_t need = smooth_min_samples(o);
  if (*nv < need)
    return kip_error(KIP_EINPUT, "%zu valid samples; %s%s needs at least %zu",
                     *nv, smooth_method_name(o->method),
                     o->method != SMOOTH_SPLINE ? ""
                     : o->m == 2                ? " (cubic)"
                                                : " (quintic)",
                     need);
  return KIP_OK;
}

/* The claim at each sample: its sd, never below the floor; NaN where the
 * sample is missing.  A missing, negative or zero sd where the sample is
 * measured is refused (the caller names the file and column). */
static int smooth_set_claim(const smooth_opts *o, const double *y,
                            const double *ysd, size_t n, smooth_fit *f) {
  const double floor = o->sd_floor > 0.0 ? o->sd_floor : 0.0;
  f->floored = 0;
  for (size_t i = 0; i < n; i++) {
    f->widen[i] = 1.0;
    if (isnan(y[i])) {
      f->claimed_sd[i] = NAN;
      continue;
    }
    double d = ysd ? ysd[i] : floor;
    if (ysd && !(d > 0.0 && isfinite(d)))
      return kip_error(KIP_EINPUT,
                       "row %zu: the sd is %g where the value is measured: "
                       "an sd must be positive",
                       i + 1, d);
    if (d < floor) {
      d = floor;
      f->floored++;
    }
    f->claimed_sd[i] = d;
  }
  f->claimed = 1;
  return KIP_OK;
}

int smooth_column(const smooth_opts *o, const double *t, const double *y,
                  size_t n, smooth_fit *f) {
  smooth_opts plain = *o;
  plain.sd_floor = 0.0;
  return smooth_column_claimed(&plain, t, y, NULL, n, f);
}

/* sum ((y_i - s_i) / d_i)^2 over the measured samples. */
static double smooth_claimed_rss(const double *y, size_t n,
                                 const smooth_fit *f) {
  double rss = 0.0;
  for (size_t i = 0; i < n; i++)
    if (!isnan(y[i])) {
      double z = (y[i] - f->val[0][i]) / f->claimed_sd[i];
      rss += z * z;
    }
  return rss;
}

static void smooth_rate_floor(const double *t, const double *y, size_t n,
                              smooth_fit *f);

int smooth_column_claimed(const smooth_opts *o, const double *t,
                          const double *y, const double *ysd, size_t n,
                          smooth_fit *f) {
  /* GSL's default handler aborts; every GSL status is checked here. */
  gsl_set_error_handler_off();
  size_t nv;
  int st = smooth_check_input(o, t, y, n, &nv);
  if (st)
    return st;
  f->claimed = 0;
  f->rho = 0.0;
  f->rho_estimated = 0;
  f->widened = 0;
  f->widen_max = 1.0;
  f->sigma_hat = NAN;
  if (ysd || o->sd_floor > 0.0) {
    if (o->sigma > 0.0)
      return kip_error(KIP_EUSAGE, "a claimed sd and a given sigma: give one");
    if ((st = smooth_set_claim(o, y, ysd, n, f)))
      return st;
  }
  f->sd_kind = smooth_sd_resolve(o);
  if (f->sd_kind == SMOOTH_SD_BAYES && !smooth_has_bayes(o->method))
    return kip_error(KIP_EUSAGE,
                     "%s has no posterior (bayes) sd; use the "
                     "operator sd",
                     smooth_method_name(o->method));
  f->score = NAN;
  f->cutoff_hz = NAN;
  f->at_bound = 0;
  switch (o->method) {
  case SMOOTH_SPLINE: st = smooth_by_spline(o, t, y, n, f); break;
  case SMOOTH_BUTTERWORTH: st = smooth_by_butterworth(o, t, y, n, f); break;
  case SMOOTH_SAVGOL: st = smooth_by_savgol(o, t, y, n, f); break;
  }
  if (st)
    return st;
  if (f->claimed && o->method != SMOOTH_SPLINE) {
    double dof = (double)f->nvalid - 2.0 * f->edf + f->edf2;
    f->rss = smooth_claimed_rss(y, n, f);
    f->sigma_hat = dof > 0.0 ? sqrt(f->rss / dof) : NAN;
  }
  double r2 = 0.0; /* in the data's units, whatever the fit weighted */
  for (size_t i = 0; i < n; i++)
    if (!isnan(y[i]))
      r2 += (y[i] - f->val[0][i]) * (y[i] - f->val[0][i]);
  f->residual_rms = sqrt(r2 / (double)f->nvalid);
  f->sigma_given = o->sigma > 0.0;
  if (f->claimed) {
    /* widened when the residuals show more than the claim, never narrowed:
     * the spline's REML check (spline.c), or the residual estimate */
    f->sigma = o->method == SMOOTH_SPLINE && o->select == SMOOTH_SELECT_REML
                   ? f->claim_scale
               : f->sigma_hat > 1.0 ? f->sigma_hat
                                    : 1.0;
  } else if (f->sigma_given) {
    f->sigma = o->sigma;
  } else {
    double dof = (double)f->nvalid - 2.0 * f->edf + f->edf2;
    f->sigma = dof > 0.0 ? sqrt(f->rss / dof) : 0.0;
  }
  for (int d = 0; d < 3; d++)
    for (size_t i = 0; i < n; i++) {
      f->var[d][i] =
          f->sd_kind == SMOOTH_SD_BAYES ? f->var_bayes[d][i] : f->var_op[d][i];
      f->sd[d][i] = f->sigma * sqrt(f->var[d][i]);
    }
  f->rate_floored = 0;
  if (f->sd_kind == SMOOTH_SD_BAYES)
    smooth_rate_floor(t, y, n, f);
  return KIP_OK;
}

/* The spacing around sample i that its rate rests on: a measured
 * sample's to its nearer measured neighbour (at a gap's edge its rate
 * rests on the side that was measured: with the gap's span the floor
 * came to 70 rad/s beside a third of a second left as a gap); a bridged
 * row's, half the gap's span. */
static double rate_floor_spacing(const double *t, const double *y, size_t n,
                                 size_t i) {
  size_t lo = i, hi = i;
  while (lo > 0 && (lo == i || isnan(y[lo])))
    lo--;
  while (hi + 1 < n && (hi == i || isnan(y[hi])))
    hi++;
  double before = isnan(y[lo]) || lo == i ? 0.0 : t[i] - t[lo];
  double after = isnan(y[hi]) || hi == i ? 0.0 : t[hi] - t[i];
  if (isnan(y[i]))
    return 0.5 * (before + after);
  if (before == 0.0 || after == 0.0)
    return before + after;
  return fmin(before, after);
}

/* Whether measured sample i has no measured neighbour on one side: the
 * first or last of its run (smooth.h's SMOOTH_RATE_EDGE_COEF). */
static int at_run_edge(const double *y, size_t n, size_t i) {
  return !isnan(y[i]) &&
         (i == 0 || i + 1 == n || isnan(y[i - 1]) || isnan(y[i + 1]));
}

/* smooth.h's SMOOTH_RATE_FLOOR_COEF: raise the rate sd to
 * (f_c / f_N) h^2/6 |x'''| where it is below; x''' the central difference
 * of the fitted acceleration (one-sided at the ends), f_N = 1 / (2 h); at
 * a run's edge to (f_c / f_N) h/2 |x''| if that is more
 * (SMOOTH_RATE_EDGE_COEF). */
static void smooth_rate_floor(const double *t, const double *y, size_t n,
                              smooth_fit *f) {
  if (n < 3)
    return;
  const double *acc = f->val[2];
  for (size_t i = 0; i < n; i++) {
    size_t a = i > 0 ? i - 1 : 0, b = i + 1 < n ? i + 1 : n - 1;
    double jerk = (acc[b] - acc[a]) / (t[b] - t[a]);
    double h = rate_floor_spacing(t, y, n, i);
    double near_nyquist = isfinite(f->cutoff_hz) && f->cutoff_hz > 0.0
                              ? fmin(1.0, 2.0 * h * f->cutoff_hz)
                              : 1.0;
    double least = SMOOTH_RATE_FLOOR_COEF * near_nyquist * h * h * fabs(jerk);
    if (at_run_edge(y, n, i))
      least =
          fmax(least, SMOOTH_RATE_EDGE_COEF * near_nyquist * h * fabs(acc[i]));
    if (isfinite(least) && least > f->sd[1][i]) {
      f->sd[1][i] = least;
      if (f->sigma > 0.0)
        f->var[1][i] = (least / f->sigma) * (least / f->sigma);
      f->rate_floored++;
    }
  }
}

/* ---- Monte Carlo --------------------------------------------------------- */

int smooth_monte_carlo(const smooth_opts *o, const double *t, const double *y,
                       size_t n, const smooth_fit *f, int nrep,
                       unsigned long seed, double *const mc_sd[3],
                       double ratio[3]) {
  return smooth_monte_carlo_claimed(o, t, y, NULL, n, f, nrep, seed, mc_sd,
                                    ratio);
}

int smooth_monte_carlo_claimed(const smooth_opts *o, const double *t,
                               const double *y, const double *ysd, size_t n,
                               const smooth_fit *f, int nrep,
                               unsigned long seed, double *const mc_sd[3],
                               double ratio[3]) {
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  double *yr = malloc(n * sizeof *yr);
  double *mean = calloc(3 * n, sizeof *mean), *m2 = calloc(3 * n, sizeof *m2);
  smooth_fit g;
  int st = smooth_fit_alloc(&g, n);
  if (!rng || !yr || !mean || !m2 || st) {
    st = st ? st : kip_error(KIP_ESYSTEM, "out of memory");
    goto done;
  }
  gsl_rng_set(rng, seed);
  /* The replicates keep the sigma option as given; the noise is the sigma
   * the fit used. */
  for (int r = 0; r < nrep; r++) {
    /* with a claim: sigma d_i times an AR(1) of the fit's rho, on the
     * samples' own spacing (spline.c's whitening, run forward) */
    double u = 0.0, h = (t[n - 1] - t[0]) / (double)(n - 1);
    for (size_t i = 0, prev = n; i < n; i++) {
      if (isnan(y[i])) {
        yr[i] = NAN;
        continue;
      }
      double phi =
          prev < n && f->rho != 0.0 ? pow(f->rho, (t[i] - t[prev]) / h) : 0.0;
      u = phi * u + sqrt(1.0 - phi * phi) * gsl_ran_gaussian(rng, 1.0);
      prev = i;
      yr[i] =
          f->val[0][i] + f->sigma * (f->claimed ? f->claimed_sd[i] : 1.0) * u;
    }
    if ((st = f->claimed ? smooth_column_claimed(o, t, yr, ysd, n, &g)
                         : smooth_column(o, t, yr, n, &g)))
      goto done;
    for (int d = 0; d < 3; d++)
      for (size_t i = 0; i < n; i++) { /* Welford */
        double x = g.val[d][i], *mu = &mean[d * n + i];
        double delta = x - *mu;
        *mu += delta / (r + 1);
        m2[d * n + i] += delta * (x - *mu);
      }
  }
  for (int d = 0; d < 3; d++) {
    double smc = 0.0, san = 0.0;
    for (size_t i = 0; i < n; i++) {
      double v = nrep > 1 ? m2[d * n + i] / (nrep - 1) : 0.0;
      if (mc_sd && mc_sd[d])
        mc_sd[d][i] = sqrt(v);
      smc += v;
      san += f->sigma * f->sigma * f->var_op[d][i];
    }
    ratio[d] = san > 0.0 ? sqrt(smc / san) : NAN;
  }
done:
  smooth_fit_free(&g);
  gsl_rng_free(rng);
  free(yr);
  free(mean);
  free(m2);
  return st;
}
