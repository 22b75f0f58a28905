/* coverage: how honest a smoothed take's error bars are, against the truth
 * it was rendered from (make bench, tests/bench_coverage.sh).
 *
 *   coverage SMOOTHED TRUTH MOTION [ANGLES] [--edge N]
 *
 * SMOOTHED is kip-smooth's output for a take, TRUTH the take's truth file
 * (kip-synth: the true angles at each frame's mid-exposure, frame by
 * frame), MOTION the motion the take was rendered from (values, rates and
 * accelerations of phi, theta, psi at a fine rate).  Row j of SMOOTHED is
 * frame j.  The true value is the truth file's; the true rate is the
 * motion's, cubic Hermite from (rate, acceleration) at the frame's
 * mid-exposure time.  ANGLES (kip-digitize's output), when given, adds the
 * raw digitizing error per link: its RMS, its lag-1 autocorrelation over
 * the valid interior frames, and, where the file has X_sd columns, the sd
 * of the z-score (error / claimed sd).
 *
 * Interior frames: all but N at either end (default 10, as
 * tests/test_smooth_truth.c).  One line per angle:
 *
 *   ANGLE n=.. cov_val=.. cov_rate=.. rate_err_pct=.. z_val_sd=..
 *   z_rate_sd=.. sd_val_mean=.. err_val_rms=.. sd_rate_mean=..
 *   err_rate_rms=.. [raw_rms=.. raw_lag1=.. raw_z_sd=..]
 *   sums n in_val in_rate e2_rate t2_rate z2_val z2_rate
 *
 * the last a "sums" line for pooling (bench_coverage.sh adds them up). */
#include "kip_error.h"
#include "kip_hermite.h"
#include "kip_sto.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const angle[3] = {"phi", "theta", "psi"};

static int need_col(const kip_sto *s, const char *path, const char *name) {
  int c = kip_sto_col(s, name);
  if (c < 0)
    fprintf(stderr, "coverage: %s: no column '%s'\n", path, name);
  return c;
}

static double *column(const kip_sto *s, int c) {
  double *v = malloc(s->nrows * sizeof *v);
  for (size_t i = 0; v && i < s->nrows; i++)
    v[i] = kip_sto_at(s, i, (size_t)c);
  return v;
}

typedef struct {
  double n, in_val, in_rate, e2_rate, t2_rate, z2_val, z2_rate;
  double left; /* interior frames the smoother left as a gap (nan) */
  double sd_val, e2_val, sd_rate;
  double raw_n, raw_e2, raw_lag, raw_z2, raw_zn, raw_mean;
} stats;

/* Raw digitizing error of one angle over the interior frames: RMS, mean,
 * lag-1 autocorrelation of the error less its mean (pairs of consecutive
 * valid frames), z-score sd against the claimed X_sd. */
static void raw_stats(const kip_sto *ang, const char *name, const double *tv,
                      size_t n0, size_t n1, stats *s) {
  char sdname[64];
  snprintf(sdname, sizeof sdname, "%s_sd", name);
  int c = kip_sto_col(ang, name), csd = kip_sto_col(ang, sdname);
  if (c < 0)
    return;
  double sum = 0;
  for (size_t i = n0; i < n1 && i < ang->nrows; i++) {
    double e = kip_sto_at(ang, i, (size_t)c) - tv[i];
    if (isnan(e))
      continue;
    s->raw_n++;
    sum += e;
    s->raw_e2 += e * e;
    if (csd >= 0) {
      double sd = kip_sto_at(ang, i, (size_t)csd);
      if (sd > 0) {
        s->raw_z2 += e * e / (sd * sd);
        s->raw_zn++;
      }
    }
  }
  s->raw_mean = s->raw_n > 0 ? sum / s->raw_n : NAN;
  double prev = NAN, c0 = 0, c1 = 0;
  for (size_t i = n0; i < n1 && i < ang->nrows; i++) {
    double e = kip_sto_at(ang, i, (size_t)c) - tv[i] - s->raw_mean;
    if (isnan(e)) {
      prev = NAN;
      continue;
    }
    c0 += e * e;
    if (!isnan(prev))
      c1 += e * prev;
    prev = e;
  }
  s->raw_lag = c0 > 0 ? c1 / c0 : NAN;
}

int main(int argc, char **argv) {
  const char *path[4] = {NULL, NULL, NULL, NULL};
  int np = 0;
  size_t edge = 10;
  for (int i = 1; i < argc; i++) {
    if (strcmp(argv[i], "--edge") == 0 && i + 1 < argc)
      edge = (size_t)atoi(argv[++i]);
    else if (np < 4)
      path[np++] = argv[i];
  }
  if (np < 3) {
    fputs("usage: coverage SMOOTHED TRUTH MOTION [ANGLES] [--edge N]\n",
          stderr);
    return 2;
  }
  kip_sto sm, tr, mo, ang = {0};
  if (kip_sto_read(path[0], &sm) || kip_sto_read(path[1], &tr) ||
      kip_sto_read(path[2], &mo) || (np > 3 && kip_sto_read(path[3], &ang))) {
    fprintf(stderr, "coverage: %s\n", kip_error_message());
    return 1;
  }
  size_t n = sm.nrows < tr.nrows ? sm.nrows : tr.nrows;
  if (n <= 2 * edge) {
    fprintf(stderr, "coverage: %zu frames, edge %zu\n", n, edge);
    return 1;
  }
  double *tt = column(&tr, need_col(&tr, path[1], "time"));
  double *mt = column(&mo, 0);
  for (int a = 0; a < 3; a++) {
    char nm[6][64];
    static const char *const suf[6] = {"", "_sd", "_dot", "_dot_sd"};
    for (int q = 0; q < 4; q++)
      snprintf(nm[q], 64, "%s%s", angle[a], suf[q]);
    snprintf(nm[4], 64, "%s_dot", angle[a]);
    snprintf(nm[5], 64, "%s_ddot", angle[a]);
    int cs[4], ct = need_col(&tr, path[1], angle[a]);
    int cm1 = need_col(&mo, path[2], nm[4]),
        cm2 = need_col(&mo, path[2], nm[5]);
    for (int q = 0; q < 4; q++)
      if ((cs[q] = need_col(&sm, path[0], nm[q])) < 0)
        return 1;
    if (ct < 0 || cm1 < 0 || cm2 < 0)
      return 1;
    double *tv = column(&tr, ct), *md = column(&mo, cm1),
           *mdd = column(&mo, cm2);
    kip_hermite h;
    kip_hermite_init(&h, mt, md, mdd, mo.nrows);
    stats s = {0};
    for (size_t i = edge; i + edge < n; i++) {
      double v = kip_sto_at(&sm, i, cs[0]), vsd = kip_sto_at(&sm, i, cs[1]);
      double r = kip_sto_at(&sm, i, cs[2]), rsd = kip_sto_at(&sm, i, cs[3]);
      double rt = kip_hermite_eval(&h, tt[i], NULL);
      double ev = v - tv[i], er = r - rt;
      if (isnan(v) || isnan(r) || isnan(vsd) || isnan(rsd)) {
        s.left++; /* no estimate there: neither covered nor missed */
        continue;
      }
      s.n++;
      s.in_val += fabs(ev) <= vsd;
      s.in_rate += fabs(er) <= rsd;
      s.e2_rate += er * er;
      s.t2_rate += rt * rt;
      s.z2_val += ev * ev / (vsd * vsd);
      s.z2_rate += er * er / (rsd * rsd);
      s.sd_val += vsd;
      s.e2_val += ev * ev;
      s.sd_rate += rsd;
    }
    printf("%-5s n=%.0f cov_val=%.3f cov_rate=%.3f rate_err_pct=%.2f "
           "z_val_sd=%.2f z_rate_sd=%.2f sd_val_mean=%.4g err_val_rms=%.4g "
           "sd_rate_mean=%.4g err_rate_rms=%.4g left=%.0f",
           angle[a], s.n, s.in_val / s.n, s.in_rate / s.n,
           100 * sqrt(s.e2_rate / s.t2_rate), sqrt(s.z2_val / s.n),
           sqrt(s.z2_rate / s.n), s.sd_val / s.n, sqrt(s.e2_val / s.n),
           s.sd_rate / s.n, sqrt(s.e2_rate / s.n), s.left);
    if (np > 3) {
      raw_stats(&ang, angle[a], tv, edge, n - edge, &s);
      printf(" raw_n=%.0f raw_rms=%.4g raw_mean=%.3g raw_lag1=%.2f", s.raw_n,
             sqrt(s.raw_e2 / s.raw_n), s.raw_mean, s.raw_lag);
      if (s.raw_zn > 0)
        printf(" raw_z_sd=%.2f", sqrt(s.raw_z2 / s.raw_zn));
    }
    printf("\nsums %.0f %.0f %.0f %.10g %.10g %.10g %.10g\n", s.n, s.in_val,
           s.in_rate, s.e2_rate, s.t2_rate, s.z2_val, s.z2_rate);
    free(tv);
    free(md);
    free(mdd);
  }
  free(tt);
  free(mt);
  kip_sto_free(&sm);
  kip_sto_free(&tr);
  kip_sto_free(&mo);
  if (np > 3)
    kip_sto_free(&ang);
  return 0;
}
