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
  }
  return "?";
}

int smooth_fit_alloc(smooth_fit *f, size_t n) {
  memset(f, 0, sizeof *f);
  f->n = n;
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
  case SMOOTH_SELECT_RESIDUAL: break;
  }
  return kip_error(KIP_EUSAGE, "the spline chooses p by gcv, sigma, edf or "
                               "a given p");
}

int smooth_by_spline(const smooth_opts *o, const double *t, const double *y,
                     size_t n, smooth_fit *f) {
  double *tv = malloc(n * sizeof *tv), *yv = malloc(n * sizeof *yv);
  if (!tv || !yv) {
    free(tv);
    free(yv);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  size_t nv = 0;
  for (size_t i = 0; i < n; i++)
    if (!isnan(y[i])) {
      tv[nv] = t[i];
      yv[nv++] = y[i];
    }
  smooth_spline s;
  int st = smooth_spline_init(&s, o->m, tv, nv);
  free(tv);
  if (st) {
    free(yv);
    return st;
  }
  st = smooth_spline_set_data(&s, yv);
  free(yv);
  if (!st)
    st = smooth_spline_select(o, &s, f);
  for (size_t i = 0; !st && i < n; i++)
    for (int d = 0; !st && d < 3; d++)
      st = smooth_spline_eval(&s, t[i], d, &f->val[d][i], &f->var_op[d][i],
                              &f->var_bayes[d][i]);
  if (!st) {
    f->nvalid = nv;
    f->rss = s.rss;
    f->edf = s.trace;
    f->edf2 = s.trace2;
    f->param = smooth_spline_p_physical(&s, s.p);
    f->cutoff_hz = smooth_spline_cutoff_hz(&s, s.p);
    f->chosen_by = o->select;
    f->score =
        o->select == SMOOTH_SELECT_GCV ? smooth_spline_rgcv(&s, o->gcv_gamma)
        : o->select == SMOOTH_SELECT_SIGMA ? smooth_spline_mse(&s, o->sigma)
                                           : NAN;
  }
  smooth_spline_free(&s);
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

int smooth_column(const smooth_opts *o, const double *t, const double *y,
                  size_t n, smooth_fit *f) {
  /* GSL's default handler aborts; every GSL status is checked here. */
  gsl_set_error_handler_off();
  size_t nv;
  int st = smooth_check_input(o, t, y, n, &nv);
  if (st)
    return st;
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
  f->residual_rms = sqrt(f->rss / (double)f->nvalid);
  f->sigma_given = o->sigma > 0.0;
  if (f->sigma_given) {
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
  return KIP_OK;
}

/* ---- Monte Carlo --------------------------------------------------------- */

int smooth_monte_carlo(const smooth_opts *o, const double *t, const double *y,
                       size_t n, const smooth_fit *f, int nrep,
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
    for (size_t i = 0; i < n; i++)
      yr[i] =
          isnan(y[i]) ? NAN : f->val[0][i] + gsl_ran_gaussian(rng, f->sigma);
    if ((st = smooth_column(o, t, yr, n, &g)))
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
