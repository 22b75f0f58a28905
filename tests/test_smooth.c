/* Unit tests of kip-smooth's core: band algebra, the smoothing spline's
 * exactness, the propagated error against brute force, parameter choice
 * and bad input.  The test binary links lib/ only, so the smoothing core
 * (every smooth/ file but the command line) is compiled in here. */
#include "../smooth/band.c"
#include "../smooth/butterworth.c"
#include "../smooth/numeric.c"
#include "../smooth/savgol.c"
#include "../smooth/smooth.c"
#include "../smooth/spline.c"

#include "kip_test.h"

#include <gsl/gsl_bspline.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_matrix.h>

/* ---- band algebra -------------------------------------------------------- */

/* A random symmetric band matrix, diagonally dominant (so SPD). */
static void random_band(smooth_band *m, gsl_rng *r, double diag) {
  for (size_t i = 0; i < m->n; i++) {
    size_t lo = i > m->b ? i - m->b : 0;
    for (size_t j = lo; j < i; j++)
      *smooth_band_ref(m, i, j) = gsl_rng_uniform(r) - 0.5;
    *smooth_band_ref(m, i, i) = diag + gsl_rng_uniform(r);
  }
}

static void band_to_dense(const smooth_band *m, gsl_matrix *d) {
  for (size_t i = 0; i < m->n; i++)
    for (size_t j = 0; j < m->n; j++)
      gsl_matrix_set(d, i, j, smooth_band_get(m, i, j));
}

/* Half-bandwidth b: the spline's are 3 (cubic), 4 (cubic, correlated), 5
 * and 6 (quintic). */
static void band_inverse_case(size_t b) {
  const size_t n = 40;
  gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
  smooth_band H, Om, G, dG, S, dS;
  smooth_band_alloc(&H, n, b);
  smooth_band_alloc(&Om, n, b);
  smooth_band_alloc(&G, n, b);
  smooth_band_alloc(&dG, n, b);
  smooth_band_alloc(&S, n, b);
  smooth_band_alloc(&dS, n, b);
  random_band(&H, r, 4.0);
  random_band(&Om, r, 3.0);
  const double p = 0.7;
  for (size_t i = 0; i < n * (b + 1); i++)
    G.a[i] = H.a[i] + p * Om.a[i];
  gsl_matrix *D = gsl_matrix_alloc(n, n);
  band_to_dense(&G, D);
  smooth_band_copy(&dG, &Om);
  CHECK(smooth_band_ldlt(&G, &dG) == KIP_OK, "factorization failed");
  smooth_band_inverse(&G, &dG, &S, &dS);
  gsl_linalg_cholesky_decomp1(D);
  gsl_linalg_cholesky_invert(D);
  double worst = 0.0;
  for (size_t i = 0; i < n; i++)
    for (size_t j = i >= b ? i - b : 0; j <= i; j++)
      worst = fmax(worst,
                   fabs(smooth_band_get(&S, i, j) - gsl_matrix_get(D, i, j)));
  CHECK(worst < 1e-13, "b=%zu: band of the inverse off by %g", b, worst);

  /* solve against the dense inverse */
  double x[40], y[40];
  for (size_t i = 0; i < n; i++)
    x[i] = y[i] = sin(1.0 + i);
  smooth_band_solve(&G, x);
  worst = 0.0;
  for (size_t i = 0; i < n; i++) {
    double v = 0.0;
    for (size_t j = 0; j < n; j++)
      v += gsl_matrix_get(D, i, j) * y[j];
    worst = fmax(worst, fabs(v - x[i]));
  }
  CHECK(worst < 1e-13, "b=%zu: band solve off by %g", b, worst);

  /* tangent against central differences of the band of the inverse */
  const double h = 1e-5;
  smooth_band Sp, Sm;
  smooth_band_alloc(&Sp, n, b);
  smooth_band_alloc(&Sm, n, b);
  for (int sgn = -1; sgn <= 1; sgn += 2) {
    for (size_t i = 0; i < n * (b + 1); i++)
      G.a[i] = H.a[i] + (p + sgn * h) * Om.a[i];
    smooth_band_ldlt(&G, NULL);
    smooth_band_inverse(&G, NULL, sgn > 0 ? &Sp : &Sm, NULL);
  }
  worst = 0.0;
  for (size_t i = 0; i < n * (b + 1); i++)
    worst = fmax(worst, fabs((Sp.a[i] - Sm.a[i]) / (2 * h) - dS.a[i]));
  CHECK(worst < 1e-8, "b=%zu: tangent of the inverse off by %g", b, worst);
  smooth_band_free(&Sp);
  smooth_band_free(&Sm);
  gsl_matrix_free(D);
  smooth_band_free(&H);
  smooth_band_free(&Om);
  smooth_band_free(&G);
  smooth_band_free(&dG);
  smooth_band_free(&S);
  smooth_band_free(&dS);
  gsl_rng_free(r);
}

static void test_band_inverse_and_tangent(void) {
  for (size_t b = 3; b <= 7; b++)
    band_inverse_case(b);
}

/* ---- B-splines against GSL ----------------------------------------------- */

/* The de Boor recurrence of spline.c against gsl_bspline (the reference,
 * too slow for long series: its interval search is linear) on uneven
 * knots, every derivative the spline uses, inside intervals and on
 * knots. */
static void test_basis_matches_gsl(void) {
  enum { N = 25 };
  double t[N];
  for (size_t i = 0; i < N; i++)
    t[i] = 0.1 * i + 0.03 * sin(2.3 * i);
  for (int m = 2; m <= 3; m++) {
    smooth_spline s;
    CHECK(smooth_spline_init(&s, m, t, N) == KIP_OK, "%s", kip_error_message());
    gsl_bspline_workspace *w = gsl_bspline_alloc((size_t)s.k, N);
    gsl_vector *bp = gsl_vector_alloc(N);
    for (size_t i = 0; i < N; i++)
      gsl_vector_set(bp, i, s.tau[i]);
    gsl_bspline_knots(bp, w);
    CHECK(gsl_bspline_ncoeffs(w) == s.nc, "coefficient count");
    gsl_matrix *dB = gsl_matrix_alloc((size_t)s.k, (size_t)m + 1);
    double worst = 0.0, ders[SMOOTH_SPLINE_KMAX][SMOOTH_SPLINE_KMAX];
    double worst_m = 0.0, dm[SMOOTH_SPLINE_KMAX];
    for (double x = 0.0; x <= s.tau[N - 1]; x += 0.0731) {
      size_t j0, j1, iv = smooth_spline_interval(&s, x);
      gsl_bspline_deriv_eval_nonzero(x, (size_t)m, dB, &j0, &j1, w);
      smooth_spline_basis(&s, iv, x, m, ders);
      smooth_spline_basis_deriv_m(&s, iv, x, dm); /* the penalty's */
      CHECK(j0 == iv, "first basis %zu vs %zu at %g", j0, iv, x);
      for (int q = 0; q <= m; q++)
        for (int c = 0; c < s.k; c++)
          worst = fmax(worst, fabs(ders[q][c] -
                                   gsl_matrix_get(dB, (size_t)c, (size_t)q)));
      for (int c = 0; c < s.k; c++)
        worst_m = fmax(worst_m,
                       fabs(dm[c] - gsl_matrix_get(dB, (size_t)c, (size_t)m)));
    }
    CHECK(worst < 1e-10, "m=%d basis differs from GSL by %g", m, worst);
    CHECK(worst_m < 1e-10,
          "m=%d: the m-th derivative alone differs from GSL "
          "by %g",
          m, worst_m);
    gsl_matrix_free(dB);
    gsl_vector_free(bp);
    gsl_bspline_free(w);
    smooth_spline_free(&s);
  }
}

/* ---- exactness ----------------------------------------------------------- */

/* Uneven times around 62.1 frames/s. */
static void uneven_times(double *t, size_t n) {
  for (size_t i = 0; i < n; i++)
    t[i] = i / 62.1 + 0.003 * sin(1.7 * i);
}

/* A polynomial of degree < m is in the null space of the penalty: it is
 * reproduced with its derivatives for any p (Woltring 1986), here from
 * interpolation (10^-6) to the least-squares limit (10^11), on uneven time
 * and through a gap. */
static void test_spline_polynomial_exact(void) {
  enum { N = 150 };
  double t[N], y[N];
  uneven_times(t, N);
  for (int m = 2; m <= 3; m++) {
    smooth_opts o;
    smooth_opts_default(&o);
    o.m = m;
    o.select = SMOOTH_SELECT_GIVEN;
    double c[3] = {0.3, -1.7, m == 3 ? 2.1 : 0.0};
    for (size_t i = 0; i < N; i++)
      y[i] =
          (i >= 40 && i < 47) ? NAN : c[0] + c[1] * t[i] + c[2] * t[i] * t[i];
    double worst[3] = {0};
    for (double lp = -6; lp <= 11; lp += 1.0) {
      smooth_fit f;
      smooth_fit_alloc(&f, N);
      o.p = pow(10.0, lp) * pow(1 / 62.1, 2 * m - 1);
      CHECK(smooth_column(&o, t, y, N, &f) == KIP_OK, "%s",
            kip_error_message());
      for (size_t i = 0; i < N; i++) {
        double truth[3] = {c[0] + c[1] * t[i] + c[2] * t[i] * t[i],
                           c[1] + 2 * c[2] * t[i], 2 * c[2]};
        for (int d = 0; d < 3; d++)
          worst[d] = fmax(worst[d], fabs(f.val[d][i] - truth[d]));
      }
      smooth_fit_free(&f);
    }
    printf("  m=%d polynomial of degree %d: max error %.1e %.1e %.1e "
           "(value, rate, acceleration) over p = 1e-6..1e11\n",
           m, m - 1, worst[0], worst[1], worst[2]);
    for (int d = 0; d < 3; d++)
      CHECK(worst[d] < 1e-9, "m=%d derivative %d off by %g", m, d, worst[d]);
  }
}

/* Savitzky-Golay reproduces a polynomial of its window's degree, with its
 * derivatives, at every sample: centred, off centre at the ends, across a
 * gap and on uneven time (the weights come from a Householder QR, whose Q
 * is orthogonal to rounding). */
static void test_savgol_polynomial_exact(void) {
  enum { N = 150 };
  double t[N], y[N];
  uneven_times(t, N);
  const struct { int window, degree; } cases[] = {{7, 3}, {15, 5}};
  for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
    const int deg = cases[c].degree;
    smooth_opts o;
    smooth_opts_default(&o);
    o.method = SMOOTH_SAVGOL;
    o.window = cases[c].window;
    o.degree = deg;
    double truth[N][3], scale[3] = {0}, worst[3] = {0};
    for (size_t i = 0; i < N; i++) {
      double x = t[i] - 1.2, v = 0, dv = 0, ddv = 0; /* sum_k x^k / (k+1) */
      for (int k = deg; k >= 0; k--) {
        ddv = ddv * x + 2 * dv;
        dv = dv * x + v;
        v = v * x + 1.0 / (k + 1);
      }
      truth[i][0] = v;
      truth[i][1] = dv;
      truth[i][2] = ddv;
      y[i] = (i >= 40 && i < 47) ? NAN : v;
      for (int d = 0; d < 3; d++)
        scale[d] = fmax(scale[d], fabs(truth[i][d]));
    }
    smooth_fit f;
    smooth_fit_alloc(&f, N);
    CHECK(smooth_column(&o, t, y, N, &f) == KIP_OK, "%s", kip_error_message());
    for (size_t i = 0; i < N; i++)
      for (int d = 0; d < 3; d++)
        worst[d] = fmax(worst[d], fabs(f.val[d][i] - truth[i][d]) / scale[d]);
    smooth_fit_free(&f);
    printf("  savgol %d/%d, polynomial of degree %d: max relative error "
           "%.1e %.1e %.1e (value, rate, acceleration)\n",
           o.window, deg, deg, worst[0], worst[1], worst[2]);
    for (int d = 0; d < 3; d++)
      CHECK(worst[d] < 1e-11, "savgol %d/%d derivative %d off by %g", o.window,
            deg, d, worst[d]);
  }
}

/* A noiseless sinusoid at 62.1 Hz: GCV goes to interpolation, and the
 * quintic spline's rate is then accurate to O(h^5) inside; the natural end
 * conditions (s''' = s'''' = 0) cost accuracy in the last few samples. */
static void test_spline_sinusoid(void) {
  enum { N = 156 };
  double t[N], y[N];
  const double f0 = 1.0, w = 2 * M_PI * f0;
  for (size_t i = 0; i < N; i++) {
    t[i] = i / 62.1;
    y[i] = sin(w * t[i] + 0.4);
  }
  smooth_opts o;
  smooth_opts_default(&o);
  smooth_fit f;
  smooth_fit_alloc(&f, N);
  CHECK(smooth_column(&o, t, y, N, &f) == KIP_OK, "%s", kip_error_message());
  double e_in = 0, r_in = 0, e_all = 0, r_all = 0, worst_end = 0;
  for (size_t i = 0; i < N; i++) {
    double truth = w * cos(w * t[i] + 0.4), e = f.val[1][i] - truth;
    e_all += e * e;
    r_all += truth * truth;
    if (i >= 8 && i + 8 < N) {
      e_in += e * e;
      r_in += truth * truth;
    } else {
      worst_end = fmax(worst_end, fabs(e) / w);
    }
  }
  double rel_in = sqrt(e_in / r_in), rel_all = sqrt(e_all / r_all);
  printf("  sinusoid 1 Hz at 62.1 Hz, no noise: relative RMS rate error "
         "%.1e inside, %.1e over all samples, worst end sample %.1e "
         "(chosen_by=gcv, at_bound=%d)\n",
         rel_in, rel_all, worst_end, f.at_bound);
  CHECK(rel_in < 1e-4, "interior rate error %g", rel_in);
  CHECK(rel_all < 1e-3, "overall rate error %g", rel_all);
  smooth_fit_free(&f);
}

/* ---- propagated error against brute force -------------------------------- */

/* The operator's rows by smoothing unit impulses at fixed parameter: the
 * squared norms must equal the propagated variances at every sample,
 * ends and gaps included. */
static void check_against_impulses(const smooth_opts *o, const char *what,
                                   int gaps) {
  enum { N = 90 };
  double t[N], y[N], imp[N];
  for (size_t i = 0; i < N; i++) {
    t[i] = o->method == SMOOTH_BUTTERWORTH ? i / 62.1
                                           : i / 62.1 + 0.002 * sin(3.1 * i);
    y[i] = sin(3 * t[i]) + 0.01 * cos(40 * t[i]);
    if (gaps && (i == 0 || i == 17 || i == 18 || i == 50 || i == N - 1))
      y[i] = NAN;
  }
  smooth_fit f, g;
  smooth_fit_alloc(&f, N);
  smooth_fit_alloc(&g, N);
  CHECK(smooth_column(o, t, y, N, &f) == KIP_OK, "%s: %s", what,
        kip_error_message());
  double brute[3][N] = {{0}};
  for (size_t j = 0; j < N; j++) {
    if (isnan(y[j]))
      continue;
    for (size_t i = 0; i < N; i++)
      imp[i] = isnan(y[i]) ? NAN : (i == j ? 1.0 : 0.0);
    CHECK(smooth_column(o, t, imp, N, &g) == KIP_OK, "%s", what);
    for (int d = 0; d < 3; d++)
      for (size_t i = 0; i < N; i++)
        brute[d][i] += g.val[d][i] * g.val[d][i];
  }
  /* relative to the largest variance of each quantity: the natural cubic
   * has s'' = 0 at its ends, where both are zero up to rounding */
  double worst = 0.0;
  for (int d = 0; d < 3; d++) {
    double scale = 0.0;
    for (size_t i = 0; i < N; i++)
      scale = fmax(scale, brute[d][i]);
    for (size_t i = 0; i < N; i++)
      worst = fmax(worst, fabs(f.var_op[d][i] - brute[d][i]) / scale);
  }
  printf("  %s%s: propagated variance vs impulse rows, worst relative "
         "difference %.1e\n",
         what, gaps ? " with gaps" : "", worst);
  CHECK(worst < 1e-7, "%s: propagated variance off by %g", what, worst);
  smooth_fit_free(&f);
  smooth_fit_free(&g);
}

static void test_propagation_matches_operator(void) {
  smooth_opts o;
  for (int gaps = 0; gaps <= 1; gaps++) {
    smooth_opts_default(&o);
    o.select = SMOOTH_SELECT_GIVEN;
    o.p = 1e-9;
    check_against_impulses(&o, "quintic spline", gaps);
    o.m = 2;
    o.p = 1e-6;
    check_against_impulses(&o, "cubic spline", gaps);
    smooth_opts_default(&o);
    o.method = SMOOTH_BUTTERWORTH;
    o.select = SMOOTH_SELECT_GIVEN;
    o.cutoff_hz = 6.0;
    check_against_impulses(&o, "butterworth", gaps);
    smooth_opts_default(&o);
    o.method = SMOOTH_SAVGOL;
    o.select = SMOOTH_SELECT_GIVEN;
    check_against_impulses(&o, "savgol", gaps);
  }
}

/* The posterior (bayes) variance is never below the operator's, for the
 * spline (e^T G^-1 e >= e^T G^-1 H G^-1 e) and the Butterworth filter; it
 * is what the sd columns hold by default for both, while Savitzky-Golay,
 * which has none, reports the operator sd and refuses --sd bayes. */
static void test_bayes_sd_wider(void) {
  enum { N = 80 };
  double t[N], y[N];
  for (size_t i = 0; i < N; i++) {
    t[i] = i / 62.1;
    y[i] = sin(5 * t[i]) + 0.02 * sin(97.0 * i);
  }
  smooth_fit f;
  smooth_fit_alloc(&f, N);
  const struct {
    const char *name;
    smooth_method method;
    int m;
  } cases[] = {{"quintic spline", SMOOTH_SPLINE, 3},
               {"cubic spline", SMOOTH_SPLINE, 2},
               {"butterworth", SMOOTH_BUTTERWORTH, 3}};
  for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
    smooth_opts o;
    smooth_opts_default(&o);
    o.method = cases[c].method;
    o.m = cases[c].m;
    CHECK(smooth_column(&o, t, y, N, &f) == KIP_OK, "%s: %s", cases[c].name,
          kip_error_message());
    CHECK(f.sd_kind == SMOOTH_SD_BAYES, "%s: default sd is not bayes",
          cases[c].name);
    int wider = 1, reported = 1;
    double ratio[3] = {0};
    for (int d = 0; d < 3; d++) {
      double so = 0, sb = 0;
      for (size_t i = 0; i < N; i++) {
        wider &= f.var_bayes[d][i] >= f.var_op[d][i] * (1 - 1e-9);
        reported &= f.var[d][i] == f.var_bayes[d][i] &&
                    f.sd[d][i] == f.sigma * sqrt(f.var_bayes[d][i]);
        so += f.var_op[d][i];
        sb += f.var_bayes[d][i];
      }
      ratio[d] = sqrt(sb / so);
    }
    printf("  %s: RMS bayes sd / operator sd %.3f %.3f %.3f\n", cases[c].name,
           ratio[0], ratio[1], ratio[2]);
    CHECK(wider, "%s: a bayes variance fell below the operator variance",
          cases[c].name);
    CHECK(reported, "%s: sd columns do not hold the bayes sd", cases[c].name);
    o.sd = SMOOTH_SD_OPERATOR;
    CHECK(smooth_column(&o, t, y, N, &f) == KIP_OK, "%s", cases[c].name);
    int op = f.sd_kind == SMOOTH_SD_OPERATOR;
    for (size_t i = 0; i < N; i++)
      op &= f.var[1][i] == f.var_op[1][i];
    CHECK(op, "%s: --sd operator not reported", cases[c].name);
  }
  smooth_opts o;
  smooth_opts_default(&o);
  o.method = SMOOTH_SAVGOL;
  o.select = SMOOTH_SELECT_GIVEN;
  CHECK(smooth_column(&o, t, y, N, &f) == KIP_OK, "savgol");
  CHECK(f.sd_kind == SMOOTH_SD_OPERATOR, "savgol default sd is not operator");
  o.sd = SMOOTH_SD_BAYES;
  CHECK(smooth_column(&o, t, y, N, &f) == KIP_EUSAGE,
        "savgol accepted --sd bayes");
  smooth_fit_free(&f);
}

/* The Butterworth columns are computed on windows around their samples
 * (butterworth.c); on a series long enough for the windows to be much
 * shorter than it, with gaps, both variances and both traces must equal
 * those from impulses through the whole series: the operator's from the
 * smoothed impulses, the posterior's as sum_j (L S e_j)_i (L F e_j)_i with
 * the bridged impulse F e_j. */
static void test_butterworth_windows(void) {
  enum { N = 500 };
  static double t[N], y[N], imp[N], x[N], dx[3][N], brute[2][3][N];
  for (size_t i = 0; i < N; i++) {
    t[i] = i / 62.1;
    y[i] = sin(3 * t[i]) + 0.01 * cos(40 * t[i]);
    if (i == 0 || i == 100 || (i >= 200 && i < 206) || i == 300 || i == N - 1)
      y[i] = NAN;
  }
  const double cutoffs[2] = {10.0, 2.5};
  for (int c = 0; c < 2; c++) {
    smooth_opts o;
    smooth_opts_default(&o);
    o.method = SMOOTH_BUTTERWORTH;
    o.select = SMOOTH_SELECT_GIVEN;
    o.cutoff_hz = cutoffs[c];
    smooth_fit f, g;
    smooth_fit_alloc(&f, N);
    smooth_fit_alloc(&g, N);
    CHECK(smooth_column(&o, t, y, N, &f) == KIP_OK, "%s", kip_error_message());
    memset(brute, 0, sizeof brute);
    double tr = 0, tr2 = 0;
    for (size_t j = 0; j < N; j++) {
      if (isnan(y[j]))
        continue;
      for (size_t i = 0; i < N; i++)
        imp[i] = isnan(y[i]) ? NAN : (i == j ? 1.0 : 0.0);
      CHECK(smooth_column(&o, t, imp, N, &g) == KIP_OK, "impulse");
      butter_fill(t, imp, N, x);
      memcpy(dx[0], x, sizeof x);
      butter_diff(x, N, 1 / 62.1, dx[1], dx[2]);
      for (size_t i = 0; i < N; i++)
        for (int d = 0; d < 3; d++) {
          brute[0][d][i] += g.val[d][i] * g.val[d][i];
          brute[1][d][i] += g.val[d][i] * dx[d][i];
        }
      tr += g.val[0][j];
      for (size_t i = 0; i < N; i++)
        if (!isnan(y[i]))
          tr2 += g.val[0][i] * g.val[0][i];
    }
    butter_work w = {.n = N, .dt = 1 / 62.1};
    butter_setup(&w, o.filter_order, o.cutoff_hz);
    double worst = 0.0;
    for (int k = 0; k < 2; k++)
      for (int d = 0; d < 3; d++) {
        double scale = 0.0;
        for (size_t i = 0; i < N; i++) {
          if (k == 1 && brute[1][d][i] < brute[0][d][i])
            brute[1][d][i] = brute[0][d][i]; /* the floor */
          scale = fmax(scale, brute[k][d][i]);
        }
        const double *v = k == 0 ? f.var_op[d] : f.var_bayes[d];
        for (size_t i = 0; i < N; i++)
          worst = fmax(worst, fabs(v[i] - brute[k][d][i]) / scale);
      }
    printf("  butterworth %.1f Hz, %d samples with gaps: windows of half-width "
           "%zu; variances off by %.1e, tr S %.6f vs %.6f, tr S^T S %.6f vs "
           "%.6f\n",
           cutoffs[c], N, w.reach, worst, f.edf, tr, f.edf2, tr2);
    CHECK(2 * w.reach + 1 < N, "%.1f Hz: the windows span the series",
          cutoffs[c]);
    CHECK(worst < 1e-9, "%.1f Hz: windowed variances off by %g", cutoffs[c],
          worst);
    CHECK(fabs(f.edf - tr) < 1e-9 * tr && fabs(f.edf2 - tr2) < 1e-9 * tr2,
          "%.1f Hz: traces off", cutoffs[c]);
    smooth_fit_free(&f);
    smooth_fit_free(&g);
  }
}

/* The zero-lag Butterworth is -3 dB (amplitude 1/sqrt 2) at its stated
 * cutoff: Winter's correction of the single-pass cutoff for the two
 * passes. */
static void test_butterworth_cutoff(void) {
  enum { N = 620 };
  double t[N], y[N];
  const double fc = 6.0;
  for (size_t i = 0; i < N; i++) {
    t[i] = i / 62.1;
    y[i] = sin(2 * M_PI * fc * t[i]);
  }
  smooth_opts o;
  smooth_opts_default(&o);
  o.method = SMOOTH_BUTTERWORTH;
  o.select = SMOOTH_SELECT_GIVEN;
  o.cutoff_hz = fc;
  smooth_fit f;
  smooth_fit_alloc(&f, N);
  CHECK(smooth_column(&o, t, y, N, &f) == KIP_OK, "%s", kip_error_message());
  double num = 0, den = 0; /* amplitude by projection, away from the ends */
  for (size_t i = 100; i < N - 100; i++) {
    num += f.val[0][i] * y[i];
    den += y[i] * y[i];
  }
  CHECK_CLOSE(num / den, 1 / sqrt(2.0), 0.01);
  smooth_fit_free(&f);
}

/* ---- choosing the parameter ---------------------------------------------- */

static void noisy_series(double *t, double *y, size_t n, double sigma,
                         unsigned long seed) {
  gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
  gsl_rng_set(r, seed);
  for (size_t i = 0; i < n; i++) {
    t[i] = i / 62.1;
    y[i] = sin(2 * M_PI * 0.8 * t[i]) + 0.3 * t[i] * t[i] +
           gsl_ran_gaussian(r, sigma);
  }
  gsl_rng_free(r);
}

static void test_select_rules(void) {
  enum { N = 150 };
  double t[N], y[N];
  const double sigma = M_PI / 180;
  noisy_series(t, y, N, sigma, 7);
  smooth_opts o;
  smooth_opts_default(&o);
  smooth_fit f;
  smooth_fit_alloc(&f, N);

  o.select = SMOOTH_SELECT_EDF;
  o.edf = 17.5;
  CHECK(smooth_column(&o, t, y, N, &f) == KIP_OK, "%s", kip_error_message());
  CHECK_CLOSE(f.edf, 17.5, 1e-6);

  o.select = SMOOTH_SELECT_GCV;
  CHECK(smooth_column(&o, t, y, N, &f) == KIP_OK, "%s", kip_error_message());
  double p_gcv = f.param, edf_gcv = f.edf, sig_est = f.sigma;
  CHECK(f.at_bound == 0, "GCV at the end of the range");
  CHECK(fabs(sig_est / sigma - 1) < 0.2, "residual sigma %g vs true %g",
        sig_est, sigma);

  o.select = SMOOTH_SELECT_SIGMA;
  o.sigma = sigma;
  CHECK(smooth_column(&o, t, y, N, &f) == KIP_OK, "%s", kip_error_message());
  printf("  GCV p=%.3g (edf %.2f, sigma estimate %.4f); known sigma p=%.3g "
         "(edf %.2f)\n",
         p_gcv, edf_gcv, sig_est, f.param, f.edf);
  CHECK(f.sigma_given && f.sigma == sigma, "sigma not used as given");
  CHECK(f.param / p_gcv < 10 && p_gcv / f.param < 10,
        "the two rules disagree wildly");

  /* The chosen p, given back, reproduces the fit (units round trip). */
  double v = f.val[1][40];
  o.select = SMOOTH_SELECT_GIVEN;
  o.p = f.param;
  CHECK(smooth_column(&o, t, y, N, &f) == KIP_OK, "%s", kip_error_message());
  CHECK_CLOSE(f.val[1][40], v, 1e-9);

  o.select = SMOOTH_SELECT_EDF;
  o.edf = 2.0; /* below m = 3: out of reach */
  CHECK(smooth_column(&o, t, y, N, &f) == KIP_EINPUT, "edf 2 accepted");
  smooth_fit_free(&f);
}

/* The Butterworth cutoff by robust GCV: an interior optimum, its score the
 * criterion recomputed from the fit's exact traces and no larger than at
 * cutoffs 5 % either side; the known-sigma rule agrees within a factor of
 * 1.5; Winter's residual analysis still runs and is labelled. */
static double butter_gcv_of(const smooth_fit *f, double gamma) {
  double nv = (double)f->nvalid, dof = nv - f->edf;
  return nv * f->rss / (dof * dof) * (gamma + (1 - gamma) * f->edf2 / nv);
}

static void test_butterworth_select(void) {
  enum { N = 150 };
  double t[N], y[N];
  const double sigma = M_PI / 180;
  noisy_series(t, y, N, sigma, 7);
  smooth_opts o;
  smooth_opts_default(&o);
  o.method = SMOOTH_BUTTERWORTH;
  smooth_fit f;
  smooth_fit_alloc(&f, N);
  CHECK(smooth_column(&o, t, y, N, &f) == KIP_OK, "%s", kip_error_message());
  double fc = f.cutoff_hz, score = f.score, sig = f.sigma;
  CHECK(f.chosen_by == SMOOTH_SELECT_GCV && f.at_bound == 0,
        "chosen_by %d at_bound %d", f.chosen_by, f.at_bound);
  CHECK_CLOSE(score, butter_gcv_of(&f, o.gcv_gamma), 1e-9);
  CHECK(fabs(sig / sigma - 1) < 0.2, "residual sigma %g vs true %g", sig,
        sigma);
  o.select = SMOOTH_SELECT_GIVEN;
  for (int s = -1; s <= 1; s += 2) {
    o.cutoff_hz = fc * (1 + 0.05 * s);
    CHECK(smooth_column(&o, t, y, N, &f) == KIP_OK, "given");
    CHECK(butter_gcv_of(&f, o.gcv_gamma) >= score * (1 - 1e-9),
          "GCV at %.3f Hz below the chosen %.3f Hz", o.cutoff_hz, fc);
  }
  o.select = SMOOTH_SELECT_SIGMA;
  o.sigma = sigma;
  CHECK(smooth_column(&o, t, y, N, &f) == KIP_OK, "%s", kip_error_message());
  double fc_sigma = f.cutoff_hz;
  o.select = SMOOTH_SELECT_RESIDUAL;
  o.sigma = NAN;
  CHECK(smooth_column(&o, t, y, N, &f) == KIP_OK, "%s", kip_error_message());
  printf("  butterworth cutoff: gcv %.3f Hz (sigma estimate %.4f), known "
         "sigma %.3f Hz, Winter's residual analysis %.3f Hz\n",
         fc, sig, fc_sigma, f.cutoff_hz);
  CHECK(f.chosen_by == SMOOTH_SELECT_RESIDUAL, "residual not labelled");
  CHECK(fc_sigma / fc < 1.5 && fc / fc_sigma < 1.5,
        "gcv and sigma rules disagree: %g vs %g Hz", fc, fc_sigma);
  o.select = SMOOTH_SELECT_EDF;
  CHECK(smooth_column(&o, t, y, N, &f) == KIP_EUSAGE,
        "butterworth accepted an edf rule");
  smooth_fit_free(&f);
}

/* ---- Monte Carlo --------------------------------------------------------- */

/* With the parameter fixed the replicate sd must match the propagated one
 * (the check --monte-carlo offers).  With GCV re-run per replicate the
 * spread is larger, the price of choosing p from the data: the quintic GCV
 * curve is flat, and a few replicates in a hundred find their minimum at a
 * much smaller p (Wahba 1990, sec. 4.9), with accelerations several times
 * noisier; the acceleration ratio is reported, not bounded tightly. */
static void test_monte_carlo(void) {
  enum { N = 120 };
  double t[N], y[N];
  noisy_series(t, y, N, 0.01, 3);
  smooth_opts o;
  smooth_opts_default(&o);
  o.select = SMOOTH_SELECT_GIVEN;
  o.p = 3e-9;
  smooth_fit f;
  smooth_fit_alloc(&f, N);
  smooth_column(&o, t, y, N, &f);
  double ratio[3];
  CHECK(smooth_monte_carlo(&o, t, y, N, &f, 400, 11, NULL, ratio) == KIP_OK,
        "%s", kip_error_message());
  printf("  fixed p: replicate/propagated sd %.3f %.3f %.3f\n", ratio[0],
         ratio[1], ratio[2]);
  for (int d = 0; d < 3; d++)
    CHECK(fabs(ratio[d] - 1) < 0.08, "d=%d ratio %g", d, ratio[d]);
  o.select = SMOOTH_SELECT_GCV;
  smooth_column(&o, t, y, N, &f);
  smooth_monte_carlo(&o, t, y, N, &f, 200, 12, NULL, ratio);
  printf("  GCV per replicate: replicate/propagated sd %.3f %.3f %.3f\n",
         ratio[0], ratio[1], ratio[2]);
  for (int d = 0; d < 2; d++)
    CHECK(ratio[d] > 0.8 && ratio[d] < 1.5, "d=%d ratio %g", d, ratio[d]);
  CHECK(ratio[2] > 0.8 && ratio[2] < 3.0, "acceleration ratio %g", ratio[2]);
  smooth_fit_free(&f);
}

/* ---- bad input ----------------------------------------------------------- */

static void test_bad_input(void) {
  enum { N = 40 };
  double t[N], y[N];
  for (size_t i = 0; i < N; i++) {
    t[i] = i * 0.02;
    y[i] = sin(t[i]);
  }
  smooth_opts o;
  smooth_fit f;
  smooth_fit_alloc(&f, N);
  smooth_opts_default(&o);
  CHECK(smooth_column(&o, t, y, 5, &f) == KIP_EINPUT,
        "5 samples accepted by the quintic spline");
  CHECK(strstr(kip_error_message(), "at least 6"), "message: %s",
        kip_error_message());
  double yn[N];
  for (size_t i = 0; i < N; i++)
    yn[i] = i < 35 ? NAN : y[i];
  CHECK(smooth_column(&o, t, yn, N, &f) == KIP_EINPUT,
        "5 valid samples accepted");
  for (size_t i = 0; i < N; i++)
    yn[i] = NAN;
  CHECK(smooth_column(&o, t, yn, N, &f) == KIP_EINPUT, "all NaN accepted");
  CHECK(strstr(kip_error_message(), "NaN"), "message: %s", kip_error_message());
  double tb[N];
  memcpy(tb, t, sizeof tb);
  tb[10] = tb[9];
  CHECK(smooth_column(&o, tb, y, N, &f) == KIP_EINPUT,
        "repeated time accepted");
  o.method = SMOOTH_SAVGOL;
  o.window = 41;
  CHECK(smooth_column(&o, t, y, N, &f) == KIP_EINPUT,
        "window longer than the series accepted");
  smooth_opts_default(&o);
  o.method = SMOOTH_BUTTERWORTH;
  o.select = SMOOTH_SELECT_RESIDUAL;
  uneven_times(tb, N);
  CHECK(smooth_column(&o, tb, y, N, &f) == KIP_EINPUT,
        "butterworth accepted uneven time");
  CHECK(smooth_column(&o, t, y, 9, &f) == KIP_EINPUT,
        "butterworth accepted 9 samples");
  smooth_fit_free(&f);
}

/* Extrapolation over leading and trailing NaN continues the natural
 * spline as a polynomial of degree m-1: a quadratic stays exact. */
static void test_spline_ends_outside(void) {
  enum { N = 60 };
  double t[N], y[N];
  for (size_t i = 0; i < N; i++) {
    t[i] = i / 62.1;
    y[i] = (i < 3 || i >= N - 4) ? NAN : 1.0 - t[i] + 0.5 * t[i] * t[i];
  }
  smooth_opts o;
  smooth_opts_default(&o);
  smooth_fit f;
  smooth_fit_alloc(&f, N);
  CHECK(smooth_column(&o, t, y, N, &f) == KIP_OK, "%s", kip_error_message());
  CHECK_CLOSE(f.val[0][0], 1.0, 1e-9);
  CHECK_CLOSE(f.val[1][N - 1], -1.0 + t[N - 1], 1e-9);
  CHECK_CLOSE(f.val[2][N - 1], 1.0, 1e-9);
  CHECK(f.sd[0][0] > f.sd[0][3], "sd does not grow outside the data");
  smooth_fit_free(&f);
}

int main(void) {
  KIP_RUN(test_band_inverse_and_tangent);
  KIP_RUN(test_basis_matches_gsl);
  KIP_RUN(test_spline_polynomial_exact);
  KIP_RUN(test_savgol_polynomial_exact);
  KIP_RUN(test_spline_sinusoid);
  KIP_RUN(test_spline_ends_outside);
  KIP_RUN(test_propagation_matches_operator);
  KIP_RUN(test_bayes_sd_wider);
  KIP_RUN(test_butterworth_windows);
  KIP_RUN(test_butterworth_cutoff);
  KIP_RUN(test_select_rules);
  KIP_RUN(test_butterworth_select);
  KIP_RUN(test_monte_carlo);
  KIP_RUN(test_bad_input);
  KIP_TEST_EXIT();
}
