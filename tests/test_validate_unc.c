/* kip-validate's uncertainty (docs/model.md §4.5):
 *
 *   - the error process (validate/uncertainty.c): draws have unit sd in
 *     value and rate and the autocovariance unc_process_cov_rows says;
 *   - Monte Carlo against CVODES forward sensitivities: on a film of the
 *     model's own kip-up (kip-optimize simulate --exact-model, 62.1
 *     frames/s, 0.3 degrees of noise, smoothed by kip-smooth with that sd
 *     claimed) the computed phi's sd and the combined sd by 2000 draws
 *     and by the linearized propagation agree to a few per cent;
 *   - the Monte Carlo's output does not depend on the threads;
 *   - the verdict: the model's own motion, measured with 0.1 degrees of
 *     noise (about the digitizer's error on kip-synth takes), agrees with
 *     the model within the uncertainty (most replicates; under the null
 *     hypothesis the p-value is uniform), and the same film against a
 *     model whose inertias are off by 25 % does not (one integration over
 *     the take: restarts every 0.6 s let little of the drift show). */
#include "../validate/uncertainty.c"

#include "kip_error.h"
#include "kip_hermite.h"
#include "kip_sto.h"
#include "kip_test.h"
#include "kip_testutil.h"

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include <string.h>

/* ---- the error process ----------------------------------------------------
 */

static void test_process(void) {
  enum { N = 400, DRAWS = 4000 };
  double t[N], g[N], gd[N];
  for (size_t i = 0; i < N; i++)
    t[i] = i / 62.1 + (i > 200 ? 0.01 : 0.0); /* one uneven step */
  for (int m = 2; m <= 3; m++) {
    unc_process u;
    CHECK(unc_process_init(&u, m, 2 * M_PI * 5.0, t, N) == KIP_OK, "%s",
          kip_error_message());
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, 5);
    double s00 = 0, s11 = 0, c5 = 0, c5d = 0;
    for (int d = 0; d < DRAWS; d++) {
      unc_process_draw(&u, rng, g, gd);
      s00 += g[100] * g[100];
      s11 += gd[300] * gd[300];
      c5 += g[205] * g[199];
      c5d += gd[205] * g[199];
    }
    double c[8][2][2];
    unc_process_cov_rows(&u, 199, 205, c);
    printf("  m = %d: var g %.3f, var g' %.3f (1); cov(g(t205), g(t199)) "
           "%.3f (model %.3f); cov(g'(t205), g(t199)) %.3f (model %.3f)\n",
           m, s00 / DRAWS, s11 / DRAWS, c5 / DRAWS, c[6][0][0], c5d / DRAWS,
           c[6][1][0]);
    /* sampling sd of these at 4000 draws: about 0.02-0.03 */
    CHECK(fabs(s00 / DRAWS - 1) < 0.08 && fabs(s11 / DRAWS - 1) < 0.08,
          "m=%d variances %g %g", m, s00 / DRAWS, s11 / DRAWS);
    CHECK(fabs(c5 / DRAWS - c[6][0][0]) < 0.06 &&
              fabs(c5d / DRAWS - c[6][1][0]) < 0.06,
          "m=%d covariances", m);
    gsl_rng_free(rng);
    unc_process_free(&u);
  }
}

/* ---- a film of the model's own kip-up --------------------------------------
 */

/* The exact model's kip-up resampled at 62.1 frames/s with noise of sd
 * (rad) claimed in X_sd columns, smoothed into out. */
static int make_film(double sd, unsigned long seed, const char *out) {
  const char *motion = kip_test_path("unc_motion.sto");
  const char *take = kip_test_path("unc_take.sto");
  if (kip_test_run("kip-optimize simulate --exact-model --program "
                   "data/kipup.program.ini -o %s",
                   motion) != 0)
    return -1;
  kip_sto m;
  if (kip_sto_read(motion, &m))
    return -1;
  static const char *const ang[3] = {"phi", "theta", "psi"};
  size_t N = m.nrows;
  double *T = malloc(N * sizeof *T), *v[3], *r[3];
  for (size_t i = 0; i < N; i++)
    T[i] = kip_sto_at(&m, i, 0);
  for (int a = 0; a < 3; a++) {
    char nm[32];
    snprintf(nm, sizeof nm, "%s_dot", ang[a]);
    int cv = kip_sto_col(&m, ang[a]), cr = kip_sto_col(&m, nm);
    v[a] = malloc(N * sizeof(double));
    r[a] = malloc(N * sizeof(double));
    for (size_t i = 0; i < N; i++) {
      v[a][i] = kip_sto_at(&m, i, (size_t)cv);
      r[a][i] = kip_sto_at(&m, i, (size_t)cr);
    }
  }
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, seed);
  const char *names[] = {"time",   "phi",      "theta", "psi",
                         "phi_sd", "theta_sd", "psi_sd"};
  kip_sto s;
  kip_sto_init(&s, "angles", 7, names);
  kip_hermite h[3];
  for (int a = 0; a < 3; a++)
    kip_hermite_init(&h[a], T, v[a], r[a], N);
  for (size_t i = 0; i / 62.1 <= T[N - 1]; i++) {
    double row[7] = {i / 62.1, 0, 0, 0, sd, sd, sd};
    for (int a = 0; a < 3; a++)
      row[1 + a] =
          kip_hermite_eval(&h[a], i / 62.1, NULL) + gsl_ran_gaussian(rng, sd);
    kip_sto_append_row(&s, row);
  }
  int st = kip_sto_write(take, &s);
  kip_sto_free(&s);
  kip_sto_free(&m);
  gsl_rng_free(rng);
  free(T);
  for (int a = 0; a < 3; a++) {
    free(v[a]);
    free(r[a]);
  }
  if (st)
    return -1;
  return kip_test_run("kip-smooth %s -o %s", take, out) == 0 ? 0 : -1;
}

/* RMS of column name in a over the same in b (both finite), and the range
 * of the per-sample ratio. */
static int ratio(const kip_sto *a, const kip_sto *b, const char *name,
                 double *rms, double *lo, double *hi) {
  int ca = kip_sto_col(a, name), cb = kip_sto_col(b, name);
  if (ca < 0 || cb < 0)
    return -1;
  double sa = 0, sb = 0;
  *rms = NAN;
  *lo = INFINITY;
  *hi = 0;
  for (size_t i = 0; i < a->nrows; i++) {
    double x = kip_sto_at(a, i, (size_t)ca), y = kip_sto_at(b, i, (size_t)cb);
    if (isnan(x) || isnan(y) || !(y > 1e-6))
      continue;
    sa += x * x;
    sb += y * y;
    *lo = fmin(*lo, x / y);
    *hi = fmax(*hi, x / y);
  }
  *rms = sqrt(sa / sb);
  return 0;
}

static void test_mc_against_sensitivities(void) {
  char film[512], mc[512], sens[512];
  snprintf(film, sizeof film, "%s", kip_test_path("unc_smoothed.sto"));
  snprintf(mc, sizeof mc, "%s", kip_test_path("unc_mc.sto"));
  snprintf(sens, sizeof sens, "%s", kip_test_path("unc_sens.sto"));
  CHECK(make_film(0.3 * M_PI / 180, 3, film) == 0, "making the film");
  CHECK(kip_test_run("kip-validate %s --restart 0.6,1.2,1.8 --draws 2000 "
                     "--seed 9 -o %s",
                     film, mc) == 0,
        "monte carlo");
  CHECK(kip_test_run("kip-validate %s --restart 0.6,1.2,1.8 --propagate "
                     "sensitivity -o %s",
                     film, sens) == 0,
        "sensitivities");
  kip_sto a, b;
  if (kip_sto_read(sens, &a) || kip_sto_read(mc, &b)) {
    CHECK(0, "%s", kip_error_message());
    return;
  }
  const char *cols[] = {"phi_computed_sd1", "phi_computed_sd2",
                        "phi_computed_sd3", "phi_computed_sd4", "phi_err_sd"};
  for (int k = 0; k < 5; k++) {
    double rms = NAN, lo = NAN, hi = NAN;
    CHECK(ratio(&a, &b, cols[k], &rms, &lo, &hi) == 0, "column %s", cols[k]);
    printf("  %-17s sensitivities / 2000 draws: RMS %.4f, per sample "
           "%.3f..%.3f\n",
           cols[k], rms, lo, hi);
    /* 2000 draws: 1.6 % sampling sd of an sd; the rest is nonlinearity */
    CHECK(fabs(rms - 1) < 0.06 && lo > 0.85 && hi < 1.15,
          "%s: sensitivities and Monte Carlo disagree (RMS ratio %.3f, "
          "%.3f..%.3f)",
          cols[k], rms, lo, hi);
  }
  kip_sto_free(&a);
  kip_sto_free(&b);
}

static void test_threads_do_not_matter(void) {
  const char *film = kip_test_path("unc_smoothed.sto");
  const char *one = kip_test_path("unc_t1.sto");
  const char *two = kip_test_path("unc_t2.sto");
  CHECK(kip_test_run("kip-validate %s --restart 0.6,1.2,1.8 --threads 1 -o %s",
                     film, one) == 0 &&
            kip_test_run("kip-validate %s --restart 0.6,1.2,1.8 --threads 3 "
                         "-o %s",
                         film, two) == 0,
        "runs");
  kip_sto a, b;
  int same = kip_sto_read(one, &a) == 0 && kip_sto_read(two, &b) == 0 &&
             a.nrows == b.nrows && a.ncols == b.ncols &&
             memcmp(a.data, b.data, a.nrows * a.ncols * sizeof(double)) == 0;
  CHECK(same, "1 and 3 threads give different rows");
  if (same) {
    const char *va = kip_sto_meta(&a, "verdict"),
               *vb = kip_sto_meta(&b, "verdict");
    CHECK(va && vb && strcmp(va, vb) == 0, "verdicts differ");
    kip_sto_free(&a);
    kip_sto_free(&b);
  }
}

/* The verdict of the validation on a film of the model's own motion, and
 * of the same film against a model whose inertias are off. */
static void test_verdict(void) {
  /* copies: kip_test_path's buffers are reused by make_film */
  char film[512], out[512], bad[512];
  snprintf(film, sizeof film, "%s", kip_test_path("unc_verdict_film.sto"));
  snprintf(out, sizeof out, "%s", kip_test_path("unc_verdict.sto"));
  snprintf(bad, sizeof bad, "%s", kip_test_path("unc_bad_model.ini"));
  int agree = 0, disagree = 0;
  enum { REPS = 5 };
  for (int rep = 0; rep < REPS; rep++) {
    CHECK(make_film(0.1 * M_PI / 180, 20 + rep, film) == 0, "film");
    CHECK(kip_test_run("kip-validate %s --restart 0.6,1.2,1.8 -o %s", film,
                       out) == 0,
          "validate");
    kip_sto s;
    if (kip_sto_read(out, &s))
      break;
    const char *v = kip_sto_meta(&s, "verdict"),
               *w = kip_sto_meta(&s, "within_2sd");
    printf("  own motion, replicate %d: within_2sd %s; %s\n", rep + 1,
           w ? w : "?", v ? v : "?");
    agree += v && strncmp(v, "the model agrees", 16) == 0;
    kip_sto_free(&s);
  }
  CHECK(agree >= REPS - 1, "the model's own motion agreed in %d of %d", agree,
        REPS);
  /* the subject's links with I1..I3 off by 25 %: kip-ingest subject -o */
  CHECK(kip_test_run("kip-ingest subject data/subject.ini -o %s >/dev/null",
                     bad) == 0,
        "model file");
  {
    FILE *fp = fopen(bad, "r");
    char text[4096] = "", line[256];
    while (fp && fgets(line, sizeof line, fp)) {
      double v;
      char key[8];
      if (sscanf(line, " %7[I123] = %lf", key, &v) == 2 && key[0] == 'I' &&
          key[1] >= '1' && key[1] <= '3' && key[2] == 0)
        snprintf(line, sizeof line, "%s = %.10g\n", key, 1.25 * v);
      strncat(text, line, sizeof text - strlen(text) - 1);
    }
    if (fp)
      fclose(fp);
    kip_test_write_file(bad, text);
  }
  /* one integration: restarts every 0.6 s let little of the drift show */
  CHECK(kip_test_run("kip-validate %s --model %s -o %s", film, bad, out) == 0,
        "validate, wrong model");
  kip_sto s;
  if (kip_sto_read(out, &s) == 0) {
    const char *v = kip_sto_meta(&s, "verdict");
    printf("  inertias off by 25 %%: %s\n", v ? v : "?");
    disagree = v && strncmp(v, "the model does not agree", 24) == 0;
    kip_sto_free(&s);
  }
  CHECK(disagree, "a model off by 25 %% in its inertias was not rejected");
}

int main(void) {
  KIP_RUN(test_process);
  KIP_RUN(test_mc_against_sensitivities);
  KIP_RUN(test_threads_do_not_matter);
  KIP_RUN(test_verdict);
  KIP_TEST_EXIT();
}
