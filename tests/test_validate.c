/* kip-validate against motions whose phi is known exactly: simulated by the
 * full model (kip-optimize simulate --exact-model), so the verification
 * model fed their theta, psi and rates must give their phi back. */
#include "kip_error.h"
#include "kip_sto.h"
#include "kip_test.h"
#include "kip_testmodel.h"
#include "kip_testutil.h"

#include <string.h>

#include "../validate/agreement.c"
#include "kip_hermite.h"

/* A kip-like torque program (big rates, the joint stops engaged), simulated
 * at high accuracy. */
static const char *program_text =
    "[initial]\nphi = 0.34\nphi_dot = -2.3\ntheta = 0.305\n"
    "theta_dot = -0.66\npsi = -0.087\npsi_dot = -1.2\n"
    "[shoulder]\nstart = 0, 0.6\nlevel = 0.5, 1\n"
    "[hip]\nstart = 0, 0.1, 1.2\nlevel = 1, 0.5, 0\n"
    "[simulation]\nt_end = 2.0\nrate = %s\nrtol = 1e-11\n";

static int simulate_at(const char *rate, const char *out) {
  char text[1024];
  snprintf(text, sizeof text, program_text, rate);
  const char *prog = kip_test_path("exact.program.ini");
  kip_test_write_file(prog, text);
  return kip_test_run("kip-optimize simulate --exact-model --program %s -o %s",
                      prog, out);
}

/* The same without the joint stops: a smooth motion between the program's
 * switches (a stop's spring is a kink in the acceleration every time its
 * angle is crossed, which no cubic interpolant follows at its order). */
static int simulate_smooth_at(const char *rate, const char *out) {
  char text[1024];
  snprintf(text, sizeof text, program_text, rate);
  const char *prog = kip_test_path("smooth.program.ini");
  kip_test_write_file(prog, text);
  return kip_test_run(
      "kip-optimize simulate --exact-model --no-stops --program %s -o %s", prog,
      out);
}

/* Max |computed - measured| from the output columns themselves. */
static double max_error(const char *path, int *ok) {
  kip_sto s;
  *ok = kip_sto_read(path, &s) == 0;
  if (!*ok)
    return INFINITY;
  int jm = kip_sto_col(&s, "phi"), jc = kip_sto_col(&s, "phi_c1");
  double mx = 0;
  for (size_t i = 0; i < s.nrows; i++)
    mx = fmax(mx, fabs(kip_sto_at(&s, i, jc) - kip_sto_at(&s, i, jm)));
  kip_sto_free(&s);
  return mx;
}

static double validate_error(const char *rate, int stops) {
  const char *motion = kip_test_path("exact.sto");
  const char *out = kip_test_path("exact.validate.sto");
  int ok;
  if ((stops ? simulate_at(rate, motion) : simulate_smooth_at(rate, motion)) !=
          0 ||
      kip_test_run("kip-validate %s -o %s --rtol 1e-11 --atol 1e-11", motion,
                   out) != 0)
    return INFINITY;
  return max_error(out, &ok);
}

static void test_exact_data_1khz(void) {
  double e = validate_error("1000", 1);
  printf("  1 kHz: max |phi error| over 2 s = %.3g rad\n", e);
  CHECK(e < 1e-6, "max error %g", e);
}

/* Cubic Hermite: value error O(h^4), rate error O(h^3); phi integrates
 * the rate error, so halving the sample interval must shrink the error by
 * 2^3 to 2^5 -- on a smooth motion (the stops' kinks left out, see
 * simulate_smooth_at). */
static void test_interpolation_order(void) {
  double e1 = validate_error("62.1", 0), e2 = validate_error("124.2", 0);
  double order = log2(e1 / e2);
  printf("  62.1 Hz: %.3g rad, 124.2 Hz: %.3g rad, observed order %.2f\n", e1,
         e2, order);
  CHECK(e1 < 1e-4, "62.1 Hz error %g", e1);
  CHECK(order > 3.0 && order < 5.5, "order %g", order);
}

/* A stand-in smoother for this test only (kip-smooth is its own stage):
 * local quadratic least squares over 2m+1 samples, value and rate, with the
 * window clamped at the ends. */
static void local_quadratic(const double *t, const double *y, size_t n, int m,
                            double *val, double *rate) {
  for (size_t i = 0; i < n; i++) {
    size_t lo = i >= (size_t)m ? i - m : 0, hi = i + m < n ? i + m : n - 1;
    double S[5] = {0}, T[3] = {0};
    for (size_t k = lo; k <= hi; k++) {
      double x = t[k] - t[i], p = 1;
      for (int e = 0; e < 5; e++, p *= x)
        S[e] += p;
      T[0] += y[k];
      T[1] += y[k] * x;
      T[2] += y[k] * x * x;
    }
    /* Normal equations [S0 S1 S2; S1 S2 S3; S2 S3 S4] c = T (Cramer). */
    double M[3][3] = {
        {S[0], S[1], S[2]}, {S[1], S[2], S[3]}, {S[2], S[3], S[4]}};
    double det = M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
                 M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
                 M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
    double d0 = T[0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
                M[0][1] * (T[1] * M[2][2] - M[1][2] * T[2]) +
                M[0][2] * (T[1] * M[2][1] - M[1][1] * T[2]);
    double d1 = M[0][0] * (T[1] * M[2][2] - M[1][2] * T[2]) -
                T[0] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
                M[0][2] * (M[1][0] * T[2] - T[1] * M[2][0]);
    val[i] = d0 / det;
    rate[i] = d1 / det;
  }
}

static double gauss(unsigned long *s) {
  double u1 = kip_test_rand(s, 1e-12, 1), u2 = kip_test_rand(s, 0, 1);
  return sqrt(-2 * log(u1)) * cos(2 * M_PI * u2);
}

/* Film of a motion: resample at rate_hz by Hermite interpolation, add
 * sigma of Gaussian noise to phi, theta and psi, and smooth. */
static int noisy_film(const char *motion, double rate_hz, double sigma,
                      unsigned long seed, const char *out) {
  kip_sto s, f;
  if (kip_sto_read(motion, &s))
    return -1;
  const char *cols[] = {"time",      "phi", "phi_dot", "theta",
                        "theta_dot", "psi", "psi_dot"};
  kip_sto_init(&f, "film", 7, cols);
  double T = kip_sto_at(&s, s.nrows - 1, 0);
  size_t n = (size_t)floor(T * rate_hz) + 1;
  double *t = malloc(sizeof(double) * n), *y[3], *v[3], *r[3];
  double *col_t = malloc(sizeof(double) * s.nrows);
  for (size_t i = 0; i < s.nrows; i++)
    col_t[i] = kip_sto_at(&s, i, 0);
  for (size_t i = 0; i < n; i++)
    t[i] = i / rate_hz;
  for (int a = 0; a < 3; a++) {
    int ja = kip_sto_col(&s, cols[1 + 2 * a]),
        jr = kip_sto_col(&s, cols[2 + 2 * a]);
    double *ya = malloc(sizeof(double) * s.nrows),
           *ra = malloc(sizeof(double) * s.nrows);
    for (size_t i = 0; i < s.nrows; i++) {
      ya[i] = kip_sto_at(&s, i, ja);
      ra[i] = kip_sto_at(&s, i, jr);
    }
    kip_hermite h;
    kip_hermite_init(&h, col_t, ya, ra, s.nrows);
    y[a] = malloc(sizeof(double) * n);
    v[a] = malloc(sizeof(double) * n);
    r[a] = malloc(sizeof(double) * n);
    for (size_t i = 0; i < n; i++)
      y[a][i] = kip_hermite_eval(&h, t[i], NULL) + sigma * gauss(&seed);
    local_quadratic(t, y[a], n, 5, v[a], r[a]);
    free(ya);
    free(ra);
  }
  for (size_t i = 0; i < n; i++) {
    double row[7] = {t[i],    v[0][i], r[0][i], v[1][i],
                     r[1][i], v[2][i], r[2][i]};
    kip_sto_append_row(&f, row);
  }
  int st = kip_sto_write(out, &f);
  for (int a = 0; a < 3; a++) {
    free(y[a]);
    free(v[a]);
    free(r[a]);
  }
  free(t);
  free(col_t);
  kip_sto_free(&s);
  kip_sto_free(&f);
  return st;
}

static double rms_all(const char *path) {
  kip_sto s;
  if (kip_sto_read(path, &s))
    return INFINITY;
  const char *r = kip_sto_meta(&s, "rms_all");
  double x = r ? atof(r) : INFINITY;
  kip_sto_free(&s);
  return x;
}

/* 1 degree of noise on every angle, smoothed: the RMS error is reported,
 * and restarts cut it.  Two motions: the default model's own (the error is
 * then noise alone), and the shipped sample kip-up, made by a performer
 * whose inertias and torso differ from the model, so that the error grows
 * between restarts as the thesis's did. */
static void check_restarts(const char *motion, const char *label,
                           const char *model) {
  double none = 0, with = 0;
  /* kip_test_path() recycles its buffers: keep copies. */
  char src[512], film[512], v1[512], v2[512];
  snprintf(src, sizeof src, "%s", motion);
  snprintf(film, sizeof film, "%s", kip_test_path("noisy.film.sto"));
  snprintf(v1, sizeof v1, "%s", kip_test_path("noisy.v1.sto"));
  snprintf(v2, sizeof v2, "%s", kip_test_path("noisy.v2.sto"));
  motion = src;
  for (int rep = 0; rep < 5; rep++) {
    CHECK(noisy_film(motion, 62.1, M_PI / 180, 1000 + rep, film) == 0, "film");
    CHECK(kip_test_run("kip-validate %s --model %s -o %s", film, model, v1) ==
              0,
          "no restarts");
    CHECK(kip_test_run("kip-validate %s --model %s -o %s --restart-every 0.4",
                       film, model, v2) == 0,
          "restarts");
    none += rms_all(v1) / 5;
    with += rms_all(v2) / 5;
  }
  printf("  %s, 1 deg noise at 62.1 Hz: mean RMS %.4f rad without restarts, "
         "%.4f restarting every 0.4 s\n",
         label, none, with);
  CHECK(isfinite(none) && isfinite(with), "reported");
  CHECK(with < none, "restarts %g vs %g", with, none);
}

static void test_noise_default_model(void) {
  const char *motion = kip_test_path("noisy.exact.sto");
  CHECK(simulate_at("500", motion) == 0, "simulate");
  check_restarts(motion, "default-model motion", "data/subject.ini");
}

static void test_noise_sample_kipup(void) {
  check_restarts("data/kipup.sto", "sample kip-up (perturbed performer)",
                 "data/subject.ini");
}

/* The phase shift: a computed curve that is the measured one delayed by a
 * known time is reported with that lag (agreement.c directly). */
static void test_lag_detected(void) {
  enum { N = 400 };
  double t[N], meas[N], rate[N], comp[N];
  for (int i = 0; i < N; i++) {
    t[i] = i / 62.1;
    meas[i] = sin(3 * t[i]) + 0.3 * t[i];
    rate[i] = 3 * cos(3 * t[i]) + 0.3;
    comp[i] = sin(3 * (t[i] - 0.037)) + 0.3 * (t[i] - 0.037); /* late */
  }
  agreement a;
  agreement_measure(t, meas, rate, N, comp, 20, N - 1, 0.2, &a);
  printf("  imposed lag 0.0370 s, reported %.5f s (RMS %.3g -> %.3g)\n", a.lag,
         a.rms, a.rms_at_lag);
  CHECK(fabs(a.lag - 0.037) < 1e-4, "lag %g", a.lag);
  CHECK(a.rms_at_lag < 1e-3 * a.rms, "aligned RMS %g", a.rms_at_lag);
}

/* Coulomb friction of 1 ft-lb changes phi only a little (the thesis saw no
 * significant difference), but it must change it, and slow the swing. */
static void test_friction(void) {
  const char *motion = kip_test_path("fric.sto");
  CHECK(simulate_at("200", motion) == 0, "simulate");
  const char *a = kip_test_path("fric.none.sto"),
             *b = kip_test_path("fric.c.sto");
  CHECK(kip_test_run("kip-validate %s -o %s", motion, a) == 0, "none");
  CHECK(kip_test_run("kip-validate %s -o %s --friction coulomb", motion, b) ==
            0,
        "coulomb");
  int ok1, ok2;
  double e0 = max_error(a, &ok1), e1 = max_error(b, &ok2);
  printf("  max phi change from 1 ft-lb Coulomb friction: %.4f rad\n", e1);
  CHECK(ok1 && ok2, "read");
  CHECK(e0 < 1e-5, "frictionless reproduces: %g", e0);
  CHECK(e1 > 1e-4 && e1 < 0.1, "friction effect %g", e1);
}

int main(void) {
  KIP_RUN(test_exact_data_1khz);
  KIP_RUN(test_interpolation_order);
  KIP_RUN(test_noise_default_model);
  KIP_RUN(test_noise_sample_kipup);
  KIP_RUN(test_lag_detected);
  KIP_RUN(test_friction);
  KIP_TEST_EXIT();
}
