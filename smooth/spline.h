/* spline: the generalized cross-validatory smoothing spline (Woltring 1986,
 * GCVSPL, Adv. Eng. Software 8:104-113) with propagated error.
 *
 * Given samples (t_i, y_i), i = 1..n, with distinct increasing t, the
 * smoothing spline of half order m minimizes
 *
 *     sum_i (y_i - s(t_i))^2  +  p * integral_{t_1}^{t_n} (s^(m)(t))^2 dt
 *
 * over all functions with square-integrable m-th derivative.  The minimizer
 * is the natural spline of order 2m (degree 2m-1) with knots at the t_i
 * (Schoenberg 1964; Reinsch 1967 for m = 2): m = 2 is the cubic, m = 3 the
 * quintic spline.  Polynomials of degree < m pass through unchanged for any
 * p; outside [t_1, t_n] the natural spline continues as such a polynomial.
 *
 * Method here: the minimizer lies in the span of the B-splines of order 2m
 * on the knots t_i, so it is the penalized regression
 *
 *     (B^T B + p Omega) a = B^T y,   Omega_jl = int B_j^(m) B_l^(m),
 *
 * a band system of half-bandwidth 2m-1 solved in O(n) (band.c).  The trace
 * of the hat matrix A = B (B^T B + p Omega)^-1 B^T, which GCV needs, is
 * tr(G^-1 H) with H = B^T B and G = H + p Omega; only the band of G^-1
 * enters it (Hutchinson & de Hoog 1985).  Time is scaled to unit mean
 * spacing internally so that p spans a well-conditioned range; p reported
 * outside is in physical units, s^(2m-1) times the squared data unit.
 *
 * Error propagation.  For fixed p the coefficients are linear in the data,
 * a = G^-1 B^T y, so with independent errors of variance sigma^2
 *
 *     Cov(a) = sigma^2 G^-1 H G^-1 = sigma^2 d(p G^-1)/dp,
 *
 * because H = G - p Omega and d(G^-1)/dp = -G^-1 Omega G^-1.  The band of
 * that matrix is all that the variance of s(t), s'(t) or s''(t) at any t
 * needs (each is a B-spline row with 2m non-zeros), and it comes from
 * differentiating the factorization and the band-inverse recursion with
 * respect to p (band.c): O(n) for every sample, ends and gaps included. */
#ifndef SMOOTH_SPLINE_H
#define SMOOTH_SPLINE_H

#include "band.h"

#include <stddef.h>

/* Largest B-spline order handled (quintic: 6). */
#define SMOOTH_SPLINE_KMAX 6

typedef struct smooth_spline {
  int m;             /* half order: 2 cubic, 3 quintic */
  int k;             /* B-spline order 2m */
  size_t n;          /* data points (knots) */
  double t0, h;      /* tau = (t - t0) / h, h = mean spacing */
  double *tau;       /* n knots, scaled time */
  size_t nc;         /* number of B-spline coefficients, n + 2m - 2 */
  double *bval;      /* n x k basis values at the knots */
  size_t *bstart;    /* first non-zero basis function at each knot */
  smooth_band H, Om; /* B^T B and the penalty */
  smooth_band L, dL; /* factors of G and their p-derivatives */
  smooth_band S, C;  /* band of G^-1, band of G^-1 H G^-1 */
  double *coef;      /* nc coefficients of the spline of the residual r */
  double *r;         /* data minus its least-squares polynomial (see .c) */
  double poly[4];    /* that polynomial, degree m-1 in u = (tau - uc) / us */
  double uc, us;
  double p;      /* scaled smoothing parameter of the current fit */
  double rss;    /* residual sum of squares of the current fit */
  double trace;  /* tr A: effective number of parameters */
  double trace2; /* tr A^2 (only after a fit with covariance) */
  int have_cov;
} smooth_spline;

/* Knots at the n increasing times t; m = 2 or 3; n >= 2m. */
int smooth_spline_init(smooth_spline *s, int m, const double *t, size_t n);
void smooth_spline_free(smooth_spline *s);

/* Data for the knots (finite values). */
int smooth_spline_set_data(smooth_spline *s, const double *y);

/* Fit with scaled parameter p >= 0; with want_cov the coefficient
 * covariance band (per unit variance) is formed too. */
int smooth_spline_fit(smooth_spline *s, double p, int want_cov);

/* The criteria of Woltring's GCVSPL modes, for the current fit:
 * generalized cross-validation V = n RSS / (n - tr A)^2 (Craven & Wahba
 * 1979) and the predicted mean squared error for a known variance
 * (Mallows' C_L; GCVSPL mode 3).
 *
 * Robust GCV (Lukas 2006, Inverse Problems 22:1883) multiplies V by
 * gamma + (1 - gamma) tr(A^2) / n.  The quintic spline's GCV curve is
 * flat, and now and then its minimum falls near interpolation: in 200
 * noisy replicates of the kip-up plain GCV chose up to 139 of 139 degrees
 * of freedom (accelerations ten times too noisy).  The factor, near 1 at
 * interpolation and near gamma for heavy smoothing, removes those picks;
 * gamma = 1 is plain GCV.  The robust form needs tr A^2, so the fit must
 * have been made with covariance. */
double smooth_spline_gcv(const smooth_spline *s);
double smooth_spline_rgcv(const smooth_spline *s, double gamma);
double smooth_spline_mse(const smooth_spline *s, double sigma);

/* Choose p (scaled) by (robust) GCV with arg = gamma, by the known sigma
 * arg, or to reach arg effective degrees of freedom, then fit with
 * covariance.  *at_bound is set to -1/+1 when the optimum lies at the end
 * of the search range. */
typedef enum {
  SMOOTH_SPLINE_GCV,
  SMOOTH_SPLINE_SIGMA,
  SMOOTH_SPLINE_EDF
} smooth_spline_rule;
int smooth_spline_choose(smooth_spline *s, smooth_spline_rule rule, double arg,
                         int *at_bound);

/* Physical <-> scaled smoothing parameter, and the equivalent cutoff (Hz)
 * of the spline seen as a zero-lag Butterworth filter of order m for
 * evenly spaced data: |H(f)| = 1 / (1 + (f / fc)^(2m)). */
double smooth_spline_p_physical(const smooth_spline *s, double p_scaled);
double smooth_spline_p_scaled(const smooth_spline *s, double p_physical);
double smooth_spline_cutoff_hz(const smooth_spline *s, double p_scaled);

/* s^(d)(t), d = 0, 1, 2, at any t (natural continuation outside the knots)
 * and, after a fit with covariance, two variances per unit data variance
 * (either pointer may be NULL):
 *   var_op     e^T G^-1 H G^-1 e, the squared norm of the operator's row:
 *              measurement error only;
 *   var_bayes  e^T G^-1 e, the posterior variance when p Omega / sigma^2 is
 *              read as a prior precision (Wahba 1983, JRSS B 45:133):
 *              larger by e^T G^-1 (p Omega) G^-1 e >= 0, the smoothing bias
 *              the prior implies, so on average over the curve it covers
 *              the truth at the nominal rate (Nychka 1988, JASA 83:1134).
 * Here e is the B-spline row of s^(d)(t). */
int smooth_spline_eval(smooth_spline *s, double t, int d, double *val,
                       double *var_op, double *var_bayes);

/* The B-spline row of s^(d)(t): *start and k values; exposed for tests. */
int smooth_spline_row(smooth_spline *s, double t, int d, double *row,
                      size_t *start);

/* The k B-splines that are non-zero on knot interval i (tau_i <= x <=
 * tau_{i+1}; they are numbers i .. i+k-1) and their x-derivatives up to
 * order nd < k: ders[q][c] = d^q B_{i+c}(x) / dx^q, x in scaled time. */
void smooth_spline_basis(const smooth_spline *s, size_t i, double x, int nd,
                         double ders[][SMOOTH_SPLINE_KMAX]);
/* The knot interval holding scaled time x (clamped to the ends). */
size_t smooth_spline_interval(const smooth_spline *s, double x);

#endif
