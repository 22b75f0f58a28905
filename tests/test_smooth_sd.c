/* kip-smooth with a claimed sd per sample (smooth.h, spline.h): the
 * simulated kip-up (data/kipup.sto, or the analytic stand-in of
 * tests/kip_testkipup.h) with heteroscedastic, serially correlated (AR(1))
 * noise whose sd per sample is claimed, as kip-digitize's X_sd columns
 * claim it.  The truth is the motion's own values and rates.  Coverage of
 * +-1 reported sd over the interior samples (all but EDGE at either end),
 * pooled over phi, theta and psi and over the replicates, must lie in
 * 0.60..0.76 for values and rates, and the rate error within 10 % of the
 * RMS rate, where the claim is the truth or too small by a factor the
 * residuals can show.  Every figure is printed; where the method is known
 * to fall short (a claim too small and correlated noise together; rates of
 * a motion the smoother cannot separate from the noise, at 0.05-0.1
 * degrees; Butterworth's rates, one cutoff for the whole take) the figure is
 * bounded loosely so that a change for the worse is caught, and the shortfall
 * is named.
 *
 * Noise: true sd per sample base (1 + bump exp(-((t - 1.1) / 0.25)^2))
 * degrees, largest mid-take where the motion is fastest (blur), times an
 * AR(1) sequence of unit variance and lag-one correlation rho. */
#include "../smooth/band.c"
#include "../smooth/butterworth.c"
#include "../smooth/numeric.c"
#include "../smooth/savgol.c"
#include "../smooth/smooth.c"
#include "../smooth/spline.c"

#include "kip_test.h"
#include "kip_testkipup.h"

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <gsl/gsl_sort.h>
#include <gsl/gsl_statistics_double.h>

typedef struct {
  double base_deg, bump;
  double rho;
  double claim_factor;                     /* claim = factor x true sd */
  double under_t0, under_t1, under_factor; /* truth = factor x claim there */
} noise_model;

typedef struct {
  double n, in_val, in_rate, e2_rate, t2_rate;
  double sigma_hat, rho, widened, nfit;
} pooled_stats;

static double true_sd(const noise_model *nm, double t) {
  double z = (t - 1.1) / 0.25;
  return nm->base_deg * M_PI / 180.0 * (1.0 + nm->bump * exp(-z * z));
}

/* nrep replicates of the three angles of tr under nm, smoothed with o and
 * the claim; pooled over the angles. */
static int study(const truth_series *tr, const smooth_opts *o,
                 const noise_model *nm, int nrep, unsigned long seed,
                 pooled_stats *ps) {
  const size_t n = tr->n;
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, seed);
  smooth_fit f;
  smooth_fit_alloc(&f, n);
  double y[MAXN], claim[MAXN];
  memset(ps, 0, sizeof *ps);
  int st = KIP_OK;
  for (int r = 0; r < nrep && !st; r++)
    for (int a = 0; a < NANG && !st; a++) {
      double u = gsl_ran_gaussian(rng, 1.0);
      for (size_t i = 0; i < n; i++) {
        if (i > 0)
          u = nm->rho * u +
              sqrt(1 - nm->rho * nm->rho) * gsl_ran_gaussian(rng, 1.0);
        double sd = true_sd(nm, tr->t[i]);
        claim[i] = sd * nm->claim_factor;
        if (tr->t[i] >= nm->under_t0 && tr->t[i] <= nm->under_t1)
          claim[i] = sd / nm->under_factor;
        y[i] = tr->y[a][i] + sd * u;
      }
      if ((st = smooth_column_claimed(o, tr->t, y, claim, n, &f))) {
        printf("  %s\n", kip_error_message());
        break;
      }
      ps->sigma_hat += f.sigma;
      ps->rho += f.rho;
      ps->widened += (double)f.widened;
      ps->nfit++;
      for (size_t i = EDGE; i + EDGE < n; i++) {
        double e0 = f.val[0][i] - tr->y[a][i];
        double e1 = f.val[1][i] - tr->yd[a][i];
        ps->n++;
        ps->in_val += fabs(e0) <= f.sd[0][i];
        ps->in_rate += fabs(e1) <= f.sd[1][i];
        ps->e2_rate += e1 * e1;
        ps->t2_rate += tr->yd[a][i] * tr->yd[a][i];
      }
    }
  smooth_fit_free(&f);
  gsl_rng_free(rng);
  return st;
}

static double cov_val(const pooled_stats *ps) {
  return ps->in_val / ps->n;
}
static double cov_rate(const pooled_stats *ps) {
  return ps->in_rate / ps->n;
}
static double rate_err(const pooled_stats *ps) {
  return sqrt(ps->e2_rate / ps->t2_rate);
}

static void report(const char *what, const pooled_stats *ps) {
  printf("  %-46s coverage value %.3f rate %.3f, rate error %.1f %%; "
         "sd_scale %.2f, rho %.2f, widened %.1f samples per fit\n",
         what, cov_val(ps), cov_rate(ps), 100 * rate_err(ps),
         ps->sigma_hat / ps->nfit, ps->rho / ps->nfit, ps->widened / ps->nfit);
}

static void check_band(const char *what, const pooled_stats *ps) {
  CHECK(cov_val(ps) >= 0.60 && cov_val(ps) <= 0.76, "%s: value coverage %.3f",
        what, cov_val(ps));
  CHECK(cov_rate(ps) >= 0.60 && cov_rate(ps) <= 0.76, "%s: rate coverage %.3f",
        what, cov_rate(ps));
  CHECK(rate_err(ps) < 0.10, "%s: rate error %.3f", what, rate_err(ps));
}

static void reml_opts(smooth_opts *o) {
  smooth_opts_default(o);
  o->select = SMOOTH_SELECT_REML;
}

/* 0.4 degrees, three times that mid-take: about the thesis's static-rod
 * error, and a stretch of blur. */
static const noise_model base_noise = {0.4, 2.0, 0.5, 1.0, -1, -1, 1};

static void run_case(const truth_series *tr, const smooth_opts *o,
                     const noise_model *nm, unsigned long seed,
                     const char *what, int band, pooled_stats *ps) {
  CHECK(study(tr, o, nm, 30, seed, ps) == KIP_OK, "%s", what);
  report(what, ps);
  if (band)
    check_band(what, ps);
}

/* The claim is the truth: the AR(1) correlation from none to 0.7. */
static void test_true_claim_correlated(void) {
  smooth_opts o;
  reml_opts(&o);
  pooled_stats ps;
  const double rhos[] = {0.0, 0.3, 0.5, 0.7};
  for (size_t k = 0; k < 4; k++) {
    noise_model nm = base_noise;
    nm.rho = rhos[k];
    char what[80];
    snprintf(what, sizeof what, "true claim, rho %.1f", rhos[k]);
    run_case(&kipup, &o, &nm, 10 + k, what, 1, &ps);
  }
}

/* Correlation matters: the same noise with the errors taken as
 * independent (--rho 0) leaves the values' bars too narrow, since the
 * smoother passes the slow part of correlated noise; estimating rho puts
 * them back in the band. */
static void test_correlation_needed(void) {
  smooth_opts o, white;
  reml_opts(&o);
  reml_opts(&white);
  white.rho = 0.0;
  pooled_stats est, wh;
  for (double rho = 0.5; rho < 0.71; rho += 0.2) {
    noise_model nm = base_noise;
    nm.rho = rho;
    char what[80];
    snprintf(what, sizeof what, "rho %.1f, rho estimated", rho);
    run_case(&kipup, &o, &nm, 20, what, 1, &est);
    snprintf(what, sizeof what, "rho %.1f, errors taken as independent", rho);
    run_case(&kipup, &white, &nm, 20, what, 0, &wh);
    CHECK(cov_val(&wh) < 0.60 && cov_val(&wh) < cov_val(&est) - 0.05,
          "rho %.1f: independent errors cover the values at %.3f (estimated "
          "rho: %.3f): the test no longer shows the correlation is needed",
          rho, cov_val(&wh), cov_val(&est));
  }
}

/* The claim too small, everywhere (by 2) or on 0.5-0.9 s (by 5): the
 * residuals show it, and the bars are widened back into the band.  With
 * correlated noise a claim too small cannot be told from white noise at
 * the residuals' level (spline.c): the values' bars stay narrow there
 * (SHORTFALL, bounded loosely). */
static void test_claim_too_small(void) {
  smooth_opts o;
  reml_opts(&o);
  pooled_stats ps;
  noise_model nm = base_noise;
  nm.rho = 0.0;
  nm.claim_factor = 0.5;
  run_case(&kipup, &o, &nm, 30, "claim half the truth, rho 0", 1, &ps);
  nm.claim_factor = 1.0;
  nm.under_t0 = 0.5, nm.under_t1 = 0.9, nm.under_factor = 5.0;
  run_case(&kipup, &o, &nm, 31, "claim a fifth on 0.5-0.9 s, rho 0", 1, &ps);
  CHECK(ps.widened / ps.nfit > 10,
        "the stretch was not widened: %.1f "
        "samples per fit",
        ps.widened / ps.nfit);
  nm.rho = 0.3;
  run_case(&kipup, &o, &nm, 32, "claim a fifth on 0.5-0.9 s, rho 0.3", 1, &ps);
  nm.rho = 0.5;
  run_case(&kipup, &o, &nm, 33, "claim a fifth on 0.5-0.9 s, rho 0.5", 0, &ps);
  CHECK(cov_val(&ps) > 0.55 && cov_rate(&ps) > 0.55, "regression: %.3f %.3f",
        cov_val(&ps), cov_rate(&ps));
  printf("  SHORTFALL: a stretch claimed a fifth of a correlated (rho 0.5) "
         "error covers at %.3f/%.3f\n",
         cov_val(&ps), cov_rate(&ps));
  nm = base_noise;
  nm.claim_factor = 0.5;
  run_case(&kipup, &o, &nm, 34, "claim half the truth, rho 0.5", 0, &ps);
  CHECK(cov_val(&ps) > 0.35 && cov_rate(&ps) > 0.48, "regression: %.3f %.3f",
        cov_val(&ps), cov_rate(&ps));
  printf("  SHORTFALL: half the sd claimed, rho 0.5: coverage %.3f/%.3f "
         "(a claim too small and correlation are not told apart)\n",
         cov_val(&ps), cov_rate(&ps));
}

/* From 0.05 degrees (the digitizer's error on kip-synth takes is
 * 0.06-0.17 degrees) to 0.4.  Where the noise is small against the
 * motion's roughness the fit nearly interpolates, rho is not estimated
 * (spline.c) and strongly correlated noise gets the wider bars of
 * independent noise for its rates (SHORTFALL: over-covered, bounded). */
static void test_noise_levels(void) {
  smooth_opts o;
  reml_opts(&o);
  pooled_stats ps;
  const double lv[] = {0.05, 0.1, 0.2};
  for (int l = 0; l < 3; l++)
    for (int k = 0; k < 3; k++) {
      noise_model nm = base_noise;
      nm.base_deg = lv[l];
      nm.rho = 0.35 * k;
      char what[80];
      snprintf(what, sizeof what, "base %.2f deg, rho %.2f", lv[l], nm.rho);
      run_case(&kipup, &o, &nm, 40 + 3 * l + k, what, k < 2, &ps);
      if (k == 2) {
        CHECK(cov_val(&ps) >= 0.60 && cov_rate(&ps) >= 0.60 &&
                  cov_rate(&ps) < 0.90,
              "%s: %.3f %.3f", what, cov_val(&ps), cov_rate(&ps));
        if (cov_rate(&ps) > 0.76)
          printf("  SHORTFALL: %s: rates over-covered, %.3f\n", what,
                 cov_rate(&ps));
      }
    }
}

/* The film's other frame rates: 32 and 100 frames/s, the same correlation
 * time (0.5 at 62.1 frames/s is 0.26 at 32 and 0.65 at 100), at 0.4
 * degrees and at the film's 0.1.  At 32 frames/s and 0.1 degrees the
 * spline nearly interpolates, and its rates miss the joint reversals by
 * more than its posterior sd allows: without the rate's sampling floor
 * (smooth.h) they were covered at 0.58, and at 0.60 with 0.4 degrees.
 * There the values' bars are too wide (0.83), a shortfall bounded
 * loosely: what the spline cannot follow between the frames is taken for
 * noise, and no test on the residuals alone tells the two apart when the
 * frames are too sparse to resolve the motion. */
static void test_frame_rates(void) {
  smooth_opts o;
  reml_opts(&o);
  pooled_stats ps;
  const double fps[] = {32.0, 100.0, 32.0, 100.0};
  const double base[] = {0.4, 0.4, 0.1, 0.1};
  static truth_series tr;
  for (int k = 0; k < 4; k++) {
    if (kipup.real) {
      CHECK(kipup_from_file_at("data/kipup.sto", fps[k], &tr) == 0,
            "resampling at %g", fps[k]);
    } else {
      tr = kipup;
    }
    noise_model nm = base_noise;
    nm.base_deg = base[k];
    nm.rho = pow(0.5, FS / fps[k]);
    char what[80];
    snprintf(what, sizeof what, "%.0f frames/s, %.1f deg, rho %.2f", fps[k],
             base[k], nm.rho);
    run_case(&tr, &o, &nm, 60 + k, what, k != 2, &ps);
    if (k != 2)
      continue;
    CHECK(cov_rate(&ps) >= 0.60 && cov_rate(&ps) <= 0.76 &&
              rate_err(&ps) < 0.10,
          "%s: rate coverage %.3f, error %.3f", what, cov_rate(&ps),
          rate_err(&ps));
    CHECK(cov_val(&ps) >= 0.60 && cov_val(&ps) <= 0.90, "%s: values %.3f", what,
          cov_val(&ps));
    if (cov_val(&ps) > 0.76)
      printf("  SHORTFALL: %s: values over-covered, %.3f (the residuals "
             "the spline cannot follow between the frames are taken for "
             "noise: sd_scale > 1 on a true claim)\n",
             what, cov_val(&ps));
  }
}

/* Butterworth and Savitzky-Golay weight their sd by the claim (white
 * noise: they model no correlation). */
static void test_other_methods(void) {
  pooled_stats ps;
  noise_model nm = base_noise;
  nm.rho = 0.0;
  smooth_opts o;
  smooth_opts_default(&o);
  o.method = SMOOTH_BUTTERWORTH;
  run_case(&kipup, &o, &nm, 70, "butterworth, true claim, rho 0", 0, &ps);
  /* One cutoff for the whole take leaves a rate bias at the control
   * switches of the sample kip-up that the posterior sd does not allow for
   * (butterworth.c): 0.58-0.60 over seeds, 0.576 with no blur bump. */
  CHECK(cov_val(&ps) >= 0.60 && cov_val(&ps) <= 0.76 && rate_err(&ps) < 0.10,
        "butterworth: value coverage %.3f, rate error %.3f", cov_val(&ps),
        rate_err(&ps));
  CHECK(cov_rate(&ps) >= 0.55 && cov_rate(&ps) <= 0.76,
        "butterworth: rate coverage %.3f", cov_rate(&ps));
  if (cov_rate(&ps) < 0.60)
    printf("  SHORTFALL: butterworth's rates covered at %.3f (one cutoff "
           "for the whole take)\n",
           cov_rate(&ps));
  smooth_opts_default(&o);
  o.method = SMOOTH_SAVGOL;
  o.select = SMOOTH_SELECT_GIVEN;
  run_case(&kipup, &o, &nm, 71, "savgol 7/3, true claim, rho 0", 1, &ps);
}

/* The rate floor beside a gap: a measured sample's rate rests on its
 * nearer measured neighbour, not on the gap's span.  At 32 frames/s with
 * 11 samples missing (a third of a second), the floor at the gap's edges
 * once came to 16-87 rad/s, 150-280 times the typical rate sd (68 rad/s on
 * a digitized take); with the spacing to the measured side, the edges'
 * rate sd was about twice the typical one, and with the one-sided
 * difference's floor there (smooth.h's SMOOTH_RATE_EDGE_COEF) 4-7 times
 * (where the acceleration is 90-150 rad/s^2), the errors there 0.24-1.06
 * rad/s, 2-4 times the typical sd.  So: under ten times the typical, and
 * every edge's error within 2 of its sd. */
static void test_gap_edges(void) {
  static truth_series tr;
  if (kipup.real) {
    CHECK(kipup_from_file_at("data/kipup.sto", 32.0, &tr) == 0,
          "resampling at 32");
  } else {
    tr = kipup;
  }
  smooth_opts o;
  reml_opts(&o);
  const size_t n = tr.n, g0 = n / 2 - 5, g1 = g0 + 11;
  double y[MAXN], claim[MAXN], sd[MAXN];
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 70);
  smooth_fit f;
  smooth_fit_alloc(&f, n);
  for (int a = 0; a < NANG; a++) {
    for (size_t i = 0; i < n; i++) {
      claim[i] = 0.1 * M_PI / 180.0;
      y[i] = tr.y[a][i] + gsl_ran_gaussian(rng, claim[i]);
      if (i >= g0 && i < g1)
        y[i] = claim[i] = NAN;
    }
    CHECK(smooth_column_claimed(&o, tr.t, y, claim, n, &f) == KIP_OK, "%s",
          angle_name[a]);
    size_t m = 0;
    for (size_t i = EDGE; i + EDGE < n; i++)
      if (!isnan(y[i]))
        sd[m++] = f.sd[1][i];
    gsl_sort(sd, 1, m);
    double med = gsl_stats_median_from_sorted_data(sd, 1, m);
    double edge = fmax(f.sd[1][g0 - 1], f.sd[1][g1]);
    double z0 = (f.val[1][g0 - 1] - tr.yd[a][g0 - 1]) / f.sd[1][g0 - 1];
    double z1 = (f.val[1][g1] - tr.yd[a][g1]) / f.sd[1][g1];
    printf("  %s: rate sd beside the gap %.3f rad/s, typical %.3f; the "
           "errors there %.2f and %.2f sd\n",
           angle_name[a], edge, med, z0, z1);
    CHECK(edge < 10.0 * med, "%s: rate sd beside the gap %.3g, typical %.3g",
          angle_name[a], edge, med);
    CHECK(fabs(z0) <= 2.0 && fabs(z1) <= 2.0,
          "%s: rate errors beside the gap %.2f and %.2f sd", angle_name[a], z0,
          z1);
  }
  smooth_fit_free(&f);
  gsl_rng_free(rng);
}

int main(void) {
  load_kipup();
  KIP_RUN(test_true_claim_correlated);
  KIP_RUN(test_correlation_needed);
  KIP_RUN(test_claim_too_small);
  KIP_RUN(test_noise_levels);
  KIP_RUN(test_frame_rates);
  KIP_RUN(test_other_methods);
  KIP_RUN(test_gap_edges);
  KIP_TEST_EXIT();
}
