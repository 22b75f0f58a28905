/* kip-validate's two tests of agreement (validate/judge.h), on differences
 * whose distribution is known: each draw and each "measured" difference a
 * smooth Gaussian process, the sum of eight sinusoids over the segment
 * with independent normal amplitudes.
 *
 *   - Under the null hypothesis (the measured difference drawn from the
 *     same process as the draws) both p-values are uniform: at level 0.05
 *     each rejects in about 5 % of 400 replicates (binomial sd 1.1 %).
 *   - A difference outside 2 sd at every sample (2.5 sd, the sign of the
 *     process's first mode) has the smallest within-2-sd p the draws
 *     allow, 1 / (D + 1): no draw of this process is outside everywhere.
 *     The chi-square does not reject it (p 0.11 with these draws): its
 *     eight modes carry the offset as a few sd spread over eight dof,
 *     which is why the verdict asks both tests.
 *   - A difference the size of the draws, shaped like one, is not
 *     rejected by either test. */
#include "../validate/judge.c"

#include "kip_test.h"

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include <string.h>

enum { D = 200, L = 120, MODES = 8 };

/* One draw of the process at L samples. */
static void process_draw(gsl_rng *r, double *x) {
  double amp[MODES];
  for (int m = 0; m < MODES; m++)
    amp[m] = gsl_ran_gaussian(r, 1.0) / (1.0 + 0.3 * m);
  for (size_t i = 0; i < L; i++) {
    double t = (double)i / (L - 1);
    x[i] = 0.0;
    for (int m = 0; m < MODES; m++)
      x[i] += amp[m] * cos(M_PI * m * t + 0.4 * m);
  }
}

/* The process's sd at each sample, exactly. */
static void process_sd(double *sd) {
  for (size_t i = 0; i < L; i++) {
    double t = (double)i / (L - 1), v = 0.0;
    for (int m = 0; m < MODES; m++) {
      double c = cos(M_PI * m * t + 0.4 * m) / (1.0 + 0.3 * m);
      v += c * c;
    }
    sd[i] = sqrt(v);
  }
}

static double draws[D * L], sd[L], err[L];

static void fill_draws(gsl_rng *r) {
  for (int d = 0; d < D; d++)
    process_draw(r, &draws[(size_t)d * L]);
}

static void test_null_is_uniform(void) {
  gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(r, 7);
  process_sd(sd);
  enum { REPS = 400 };
  int reject_chi = 0, reject_within = 0, judged = 0;
  for (int rep = 0; rep < REPS; rep++) {
    fill_draws(r);
    process_draw(r, err);
    judgement j;
    CHECK(judge_segment(err, sd, draws, D, L, &j) == KIP_OK, "judge");
    if (isnan(j.p) || isnan(j.p_within2))
      continue;
    judged++;
    reject_chi += j.p < 0.05;
    reject_within += j.p_within2 < 0.05;
  }
  double fc = (double)reject_chi / judged, fw = (double)reject_within / judged;
  printf("  null: %d judged; chi-square rejects %.3f, within-2-sd %.3f at "
         "0.05\n",
         judged, fc, fw);
  CHECK(judged == REPS, "only %d of %d judged", judged, REPS);
  CHECK(fw > 0.02 && fw < 0.085, "within-2-sd rejects %.3f under the null", fw);
  CHECK(fc < 0.085, "chi-square rejects %.3f under the null", fc);
  gsl_rng_free(r);
}

static void test_offset_everywhere(void) {
  gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(r, 11);
  process_sd(sd);
  fill_draws(r);
  for (size_t i = 0; i < L; i++)
    err[i] = 2.5 * sd[i];
  judgement j;
  CHECK(judge_segment(err, sd, draws, D, L, &j) == KIP_OK, "judge");
  printf("  2.5 sd everywhere: within_2sd %.3f, p %.4g; chi-square %.4g on "
         "%d dof, p %.3g\n",
         j.within2, j.p_within2, j.chi2, j.dof, j.p);
  CHECK(j.within2 == 0.0, "within_2sd %.3f", j.within2);
  CHECK_CLOSE(j.p_within2, 1.0 / (D + 1), 1e-12);
  gsl_rng_free(r);
}

static void test_draw_like_difference(void) {
  gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(r, 13);
  process_sd(sd);
  fill_draws(r);
  for (size_t i = 0; i < L; i++) /* a typical draw: half an sd, one mode */
    err[i] = 0.5 * sd[i] * cos(M_PI * 2.0 * i / (L - 1));
  judgement j;
  CHECK(judge_segment(err, sd, draws, D, L, &j) == KIP_OK, "judge");
  printf("  a draw-like difference: within_2sd %.3f, p %.3g; chi-square p "
         "%.3g\n",
         j.within2, j.p_within2, j.p);
  CHECK(j.within2 == 1.0 && j.p_within2 == 1.0, "within-2-sd rejected");
  gsl_rng_free(r);
}

int main(void) {
  KIP_RUN(test_null_is_uniform);
  KIP_RUN(test_offset_everywhere);
  KIP_RUN(test_draw_like_difference);
  KIP_TEST_EXIT();
}
