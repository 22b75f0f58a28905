/* kip-validate torques (inverse dynamics) against motions whose torques
 * are known: kip-optimize simulate --exact-model under the sample swing's
 * and kip-up's torque programs writes the voluntary torques u1, u2 it
 * applied beside the motion, so the torques computed from that motion's
 * angles, rates and accelerations must give them back, the bar torque
 * must vanish and the share of the limit must stay within [-1, 1] (the
 * programs are fractions of the range between the limits).  Then the sd:
 * the swing filmed at 62.1 frames/s with 0.2 degrees of noise, smoothed by
 * kip-smooth with that sd claimed, and the torques' +-1 sd against the
 * program's. */
#include "kip_error.h"
#include "kip_hermite.h"
#include "kip_sto.h"
#include "kip_test.h"
#include "kip_testutil.h"

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include <string.h>

typedef struct {
  double max_du[2], max_u[2], max_frac, bar_rms;
} tq_compare;

static int compare(const char *motion, const char *torques, tq_compare *c) {
  kip_sto m, t;
  memset(c, 0, sizeof *c);
  if (kip_sto_read(motion, &m) || kip_sto_read(torques, &t)) {
    printf("  %s\n", kip_error_message());
    return -1;
  }
  int mu[2] = {kip_sto_col(&m, "u1"), kip_sto_col(&m, "u2")};
  int tu[2] = {kip_sto_col(&t, "u1"), kip_sto_col(&t, "u2")};
  int tf[2] = {kip_sto_col(&t, "u1_frac"), kip_sto_col(&t, "u2_frac")};
  int tb = kip_sto_col(&t, "u_bar");
  if (mu[0] < 0 || tu[0] < 0 || tf[1] < 0 || tb < 0 || m.nrows != t.nrows)
    return -1;
  double b2 = 0;
  for (size_t i = 0; i < m.nrows; i++) {
    for (int k = 0; k < 2; k++) {
      double a = kip_sto_at(&m, i, (size_t)mu[k]);
      double e = fabs(kip_sto_at(&t, i, (size_t)tu[k]) - a);
      c->max_du[k] = fmax(c->max_du[k], e);
      c->max_u[k] = fmax(c->max_u[k], fabs(a));
      double f = kip_sto_at(&t, i, (size_t)tf[k]);
      if (!isnan(f))
        c->max_frac = fmax(c->max_frac, fabs(f));
    }
    double b = kip_sto_at(&t, i, (size_t)tb);
    b2 += b * b;
  }
  c->bar_rms = sqrt(b2 / (double)m.nrows);
  kip_sto_free(&m);
  kip_sto_free(&t);
  return 0;
}

static void check_program(const char *program, const char *name) {
  const char *motion = kip_test_path("tq_motion.sto");
  const char *out = kip_test_path("tq_torques.sto");
  CHECK(kip_test_run("kip-optimize simulate --exact-model --program %s -o %s",
                     program, motion) == 0,
        "simulate %s", program);
  CHECK(kip_test_run("kip-validate torques %s -o %s", motion, out) == 0,
        "torques of %s", program);
  tq_compare c;
  CHECK(compare(motion, out, &c) == 0, "reading the outputs");
  printf("  %s: max |u1 - program| %.3g N m (max |u1| %.4g), |u2 - program| "
         "%.3g (max |u2| %.4g); bar torque RMS %.3g N m; max |frac| %.9f\n",
         name, c.max_du[0], c.max_u[0], c.max_du[1], c.max_u[1], c.bar_rms,
         c.max_frac);
  /* the motion file's 10 digits and the integrator's 1e-9 */
  for (int k = 0; k < 2; k++)
    CHECK(c.max_du[k] <= 1e-6 * fmax(1.0, c.max_u[k]),
          "%s: u%d off by %g of %g", name, k + 1, c.max_du[k], c.max_u[k]);
  CHECK(c.bar_rms < 1e-5, "%s: bar torque RMS %g", name, c.bar_rms);
  CHECK(c.max_frac <= 1.0 + 1e-6, "%s: |frac| %g above 1", name, c.max_frac);
}

/* Both programs: the kip-up rides its limits (bang-bang, |frac| = 1) and
 * engages the joint stops, whose springs must come off the joints'
 * torques. */
static void test_program_torques(void) {
  check_program("data/swing.program.ini", "swing");
  check_program("data/kipup.program.ini", "kip-up");
}

/* A program's motion at 62.1 frames/s (Hermite from the 500 Hz motion)
 * with 0.2 degrees of Gaussian noise and that sd in phi_sd, theta_sd,
 * psi_sd, smoothed with the claim, 20 replicates: the torques' error
 * against the program's within +-1 sd at the interior samples.  The
 * torques' sd is mostly the accelerations' (M q''), and kip-smooth's
 * posterior sd of an acceleration is conservative on a motion smoother
 * than its prior (the swing: accelerations covered at 0.93-0.98), so only
 * bars too narrow fail here; the figures are printed. */
static void torque_sd(const char *program, const char *what) {
  const char *motion = kip_test_path("tq_swing.sto");
  CHECK(kip_test_run("kip-optimize simulate --exact-model --program "
                     "%s -o %s",
                     program, motion) == 0,
        "simulate");
  kip_sto m;
  if (kip_sto_read(motion, &m)) {
    CHECK(0, "%s", kip_error_message());
    return;
  }
  static const char *const ang[3] = {"phi", "theta", "psi"};
  size_t N = m.nrows, n = 0;
  double *T = malloc(N * sizeof *T), *v[3], *r[3];
  for (size_t i = 0; i < N; i++)
    T[i] = kip_sto_at(&m, i, 0);
  for (int a = 0; a < 3; a++) {
    char nm[32];
    v[a] = malloc(N * sizeof(double));
    r[a] = malloc(N * sizeof(double));
    int cv = kip_sto_col(&m, ang[a]);
    snprintf(nm, sizeof nm, "%s_dot", ang[a]);
    int cr = kip_sto_col(&m, nm);
    for (size_t i = 0; i < N; i++) {
      v[a][i] = kip_sto_at(&m, i, (size_t)cv);
      r[a][i] = kip_sto_at(&m, i, (size_t)cr);
    }
  }
  int cu[2] = {kip_sto_col(&m, "u1"), kip_sto_col(&m, "u2")};
  double *uu[2] = {malloc(N * sizeof(double)), malloc(N * sizeof(double))};
  for (int k = 0; k < 2; k++)
    for (size_t i = 0; i < N; i++)
      uu[k][i] = kip_sto_at(&m, i, (size_t)cu[k]);
  const double fs = 62.1, sd = 0.2 * M_PI / 180;
  static double tt[400], yy[3][400], ut[2][400];
  while (n < 400 && n / fs <= T[N - 1])
    n++;
  kip_hermite h;
  for (int a = 0; a < 3; a++) {
    kip_hermite_init(&h, T, v[a], r[a], N);
    for (size_t i = 0; i < n; i++)
      yy[a][i] = kip_hermite_eval(&h, i / fs, NULL);
  }
  for (size_t i = 0; i < n; i++) {
    tt[i] = i / fs;
    size_t j = (size_t)floor(tt[i] * 500 + 0.5); /* the 500 Hz row */
    for (int k = 0; k < 2; k++)
      ut[k][i] = uu[k][j < N ? j : N - 1];
  }
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(rng, 77);
  const char *names[] = {"time",   "phi",      "theta", "psi",
                         "phi_sd", "theta_sd", "psi_sd"};
  const char *take = kip_test_path("tq_take.sto");
  const char *sm = kip_test_path("tq_smoothed.sto");
  const char *out = kip_test_path("tq_take_torques.sto");
  double in[2] = {0, 0}, cnt = 0, z2[2] = {0, 0};
  for (int rep = 0; rep < 20; rep++) {
    kip_sto s;
    kip_sto_init(&s, "angles", 7, names);
    for (size_t i = 0; i < n; i++) {
      double row[7] = {tt[i], 0, 0, 0, sd, sd, sd};
      for (int a = 0; a < 3; a++)
        row[1 + a] = yy[a][i] + gsl_ran_gaussian(rng, sd);
      kip_sto_append_row(&s, row);
    }
    kip_sto_write(take, &s);
    kip_sto_free(&s);
    if (kip_test_run("kip-smooth %s -o %s", take, sm) != 0 ||
        kip_test_run("kip-validate torques %s -o %s", sm, out) != 0) {
      CHECK(0, "replicate %d: smooth or torques failed", rep);
      break;
    }
    kip_sto t;
    if (kip_sto_read(out, &t))
      break;
    int c[4] = {kip_sto_col(&t, "u1"), kip_sto_col(&t, "u1_sd"),
                kip_sto_col(&t, "u2"), kip_sto_col(&t, "u2_sd")};
    for (size_t i = 10; i + 10 < n; i++) {
      for (int k = 0; k < 2; k++) {
        double e = kip_sto_at(&t, i, (size_t)c[2 * k]) - ut[k][i];
        double s2 = kip_sto_at(&t, i, (size_t)c[2 * k + 1]);
        in[k] += fabs(e) <= s2;
        z2[k] += e * e / (s2 * s2);
      }
      cnt++;
    }
    kip_sto_free(&t);
  }
  printf("  %s, 62.1 frames/s, 0.2 deg claimed: +-1 sd covers u1 at "
         "%.3f, u2 at %.3f (z-score sd %.2f, %.2f)\n",
         what, in[0] / cnt, in[1] / cnt, sqrt(z2[0] / cnt), sqrt(z2[1] / cnt));
  for (int k = 0; k < 2; k++)
    CHECK(in[k] / cnt >= 0.55, "%s: u%d coverage %.3f: bars too narrow", what,
          k + 1, in[k] / cnt);
  gsl_rng_free(rng);
  kip_sto_free(&m);
  free(T);
  for (int a = 0; a < 3; a++) {
    free(v[a]);
    free(r[a]);
  }
  free(uu[0]);
  free(uu[1]);
}

static void test_torque_sd(void) {
  torque_sd("data/swing.program.ini", "swing");
  torque_sd("data/kipup.program.ini", "kip-up");
}

int main(void) {
  KIP_RUN(test_program_torques);
  KIP_RUN(test_torque_sd);
  KIP_TEST_EXIT();
}
