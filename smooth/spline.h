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
 * respect to p (band.c): O(n) for every sample, ends and gaps included.
 *
 * Weighted and correlated errors (smooth_spline_set_errors).  When each
 * sample has its own sd d_i and consecutive errors are correlated, the
 * criterion becomes Woltring's weighted form in generalized least squares,
 *
 *     (y - s)^T Sigma^-1 (y - s)  +  p * integral (s^(m))^2 dt,
 *
 * with Sigma = D R D, D = diag(d_i) and R the correlation of an AR(1)
 * (Ornstein-Uhlenbeck) error: corr(e_i, e_j) = rho^|tau_i - tau_j|, rho
 * the correlation one mean spacing apart, so gaps and uneven time are
 * handled.  Its precision is tridiagonal: Sigma^-1 = W^T W with W lower
 * bidiagonal (the whitening z_i = alpha_i e_i + beta_i e_(i-1)), so
 * H = B^T Sigma^-1 B = (W B)^T (W B) has one more band than B^T B, and
 * everything above -- the O(n) band solves, the trace, the covariance
 * d(p G^-1)/dp -- holds with this H: the coefficients' covariance for
 * errors of covariance sigma^2 Sigma is sigma^2 G^-1 H G^-1 (operator) and
 * their posterior covariance sigma^2 G^-1 (bayes).  With d_i = 1 and
 * rho = 0 it is the unweighted spline.
 *
 * Choosing p and rho: generalized cross-validation assumes independent
 * errors and undersmooths when they are positively correlated (it fits the
 * slow part of the noise; Opsomer, Wang & Yang 2001, Stat. Sci. 16:134),
 * so with a claimed sd the parameters are chosen by restricted maximum
 * likelihood (REML, Wahba's GML), the likelihood of the data under the
 * spline's own Bayesian model with the polynomials of degree < m as fixed
 * effects (Wahba 1985, Ann. Stat. 13:1378; with correlated errors Wang
 * 1998, JASA 93:341; Krivobokova & Kauermann 2007, JASA 102:1328: REML
 * keeps its p under a misspecified correlation where GCV fails):
 *
 *     -2 log L_R = (n - m) log sigma^2 + log det Sigma + log det G
 *                  - (nc - m) log p + Q / sigma^2 + const,
 *     Q = (y - s)^T Sigma^-1 (y - s) + p a^T Omega a,
 *
 * profiled over sigma^2 (sigma^2 = Q / (n - m): the factor by which the
 * errors exceed the claimed sd, squared).  log det G is the sum of the
 * logarithms of the LDL^T pivots, log det Sigma = -2 sum log alpha_i. */
#ifndef SMOOTH_SPLINE_H
#define SMOOTH_SPLINE_H

#include "band.h"

#include <stddef.h>

/* Largest B-spline order handled (quintic: 6). */
#define SMOOTH_SPLINE_KMAX 6

typedef struct smooth_spline {
  int m;        /* half order: 2 cubic, 3 quintic */
  int k;        /* B-spline order 2m */
  size_t n;     /* data points (knots) */
  double t0, h; /* tau = (t - t0) / h, h = mean spacing */
  double *tau;  /* n knots, scaled time */
  size_t nc;    /* number of B-spline coefficients, n + 2m - 2 */
  /* The knots' tables, shared read-only by the splines on the same knots
   * (spline.c): bval, drows, bstart and Om's storage are tables's. */
  struct spline_tables *tables;
  double *bval;      /* n x k basis values at the knots */
  double *drows;     /* n x 2 x k: their first and second tau-derivatives */
  size_t *bstart;    /* first non-zero basis function at each knot */
  size_t iv_hint;    /* the knot interval last evaluated in */
  int h_stale;       /* H not yet built for the errors' model */
  smooth_band H, Om; /* B^T B and the penalty */
  smooth_band L, dL; /* factors of G and their p-derivatives */
  /* Band of G^-1 and band of G^-1 H G^-1, in the storage of L and dL: the
   * band inverse runs in place (band.h), and the next fit starts afresh */
  smooth_band S, C;
  double *coef;   /* nc coefficients of the spline of the residual r */
  double *r;      /* data minus its least-squares polynomial (see .c) */
  double poly[4]; /* that polynomial, degree m-1 in u = (tau - uc) / us */
  double uc, us;
  double p;      /* scaled smoothing parameter of the current fit */
  double rss;    /* residual sum of squares of the current fit */
  double trace;  /* tr A: effective number of parameters */
  double trace2; /* tr A^2 (only after a fit with covariance) */
  int have_cov;
  /* The errors' model: whitening z_i = alpha_i e_i + beta_i e_(i-1) of the
   * knots' errors (alpha_i = 1, beta_i = 0 unweighted; see the top). */
  double *alpha, *beta; /* n each; beta[0] = 0 */
  double rho;           /* lag-one correlation (one mean spacing) */
  int correlated;       /* bands have room for rho != 0 (half-band k) */
  double logdet_sigma;  /* log det Sigma, per unit variance */
  double logdet_g;      /* log det G of the current fit */
  double penalty;       /* a^T Omega a of the current fit */
  double *rhs;          /* nc: B^T Sigma^-1 r (see spline.c) */
  double log_p_shift;   /* log10 of the mean weight 1 / d_i^2: where the
                           search range of p lies (spline.c) */
} smooth_spline;

/* Knots at the n increasing times t; m = 2 or 3; n >= 2m.  With
 * correlated the bands have room for correlated errors
 * (smooth_spline_set_errors with rho != 0).  The errors start independent
 * with unit sd. */
int smooth_spline_init(smooth_spline *s, int m, const double *t, size_t n);
int smooth_spline_init_errors(smooth_spline *s, int m, const double *t,
                              size_t n, int correlated);

/* The errors' model: sd[i] > 0 per knot (NULL: all 1) relative to the
 * common sigma, and the correlation rho (|rho| < 1; 0 unless the spline
 * was made with correlated) of errors one mean spacing apart.  Rebuilds
 * H; a fit must follow. */
int smooth_spline_set_errors(smooth_spline *s, const double *sd, double rho);
void smooth_spline_free(smooth_spline *s);

/* Data for the knots (finite values). */
int smooth_spline_set_data(smooth_spline *s, const double *y);

/* Fit with scaled parameter p >= 0; with want_cov the coefficient
 * covariance band (per unit variance) is formed too. */
int smooth_spline_fit(smooth_spline *s, double p, int want_cov);
/* The same without the band of G^-1, so without traces: all that REML
 * needs (coefficients, RSS, log det G, penalty). */
int smooth_spline_fit_reml(smooth_spline *s, double p);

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
/* -2 log L_R profiled over sigma^2, less its constant (see the top), and
 * the sigma^2 that maximizes it, Q / (n - m). */
double smooth_spline_reml(const smooth_spline *s);
double smooth_spline_reml_sigma2(const smooth_spline *s);
double smooth_spline_reml_fixed(const smooth_spline *s, double sigma2);

/* Choose p (scaled) by (robust) GCV with arg = gamma, by the known sigma
 * arg, or to reach arg effective degrees of freedom, then fit with
 * covariance.  *at_bound is set to -1/+1 when the optimum lies at the end
 * of the search range. */
typedef enum {
  SMOOTH_SPLINE_GCV,
  SMOOTH_SPLINE_SIGMA,
  SMOOTH_SPLINE_EDF,
  SMOOTH_SPLINE_REML
} smooth_spline_rule;
int smooth_spline_choose(smooth_spline *s, smooth_spline_rule rule, double arg,
                         int *at_bound);

/* REML over p for the errors' sd (NULL: 1), the claim checked against
 * the residuals and, unless rho_given is a number, rho over
 * [0, SMOOTH_RHO_MAX] when the spline was made with correlated, 0
 * otherwise (spline.c says how); then fit with covariance. */
#define SMOOTH_RHO_MAX 0.95
typedef struct {
  double sigma0;      /* the residuals over a white claim */
  int checked_by_gcv; /* 1: sigma0 from robust GCV's fit, 0: REML's */
  double scale;       /* the claim's widening: sigma0, or 1 */
  int at_bound;       /* p: -1/+1 at an end of the search */
  int rho_at_bound;   /* rho: -1 at 0, +1 at SMOOTH_RHO_MAX */
} smooth_reml_info;
int smooth_spline_choose_reml(smooth_spline *s, const double *sd,
                              double rho_given, smooth_reml_info *info);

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
/* Value, rate and acceleration at once, after a fit with covariance. */
int smooth_spline_eval3(smooth_spline *s, double t, double val[3],
                        double var_op[3], double var_bayes[3]);

/* s(t_i) and its posterior variance per unit data variance (as
 * smooth_spline_eval with d = 0, var_bayes, to the bit) at knot i, from
 * the basis kept for the knots: the residuals' check at every knot. */
int smooth_spline_eval_knot(const smooth_spline *s, size_t i, double *val,
                            double *var_bayes);

/* The B-spline row of s^(d)(t): *start and k values; exposed for tests. */
int smooth_spline_row(smooth_spline *s, double t, int d, double *row,
                      size_t *start);

/* The k B-splines that are non-zero on knot interval i (tau_i <= x <=
 * tau_{i+1}; they are numbers i .. i+k-1) and their x-derivatives up to
 * order nd < k: ders[q][c] = d^q B_{i+c}(x) / dx^q, x in scaled time. */
void smooth_spline_basis(const smooth_spline *s, size_t i, double x, int nd,
                         double ders[][SMOOTH_SPLINE_KMAX]);
/* The same for the m-th derivative alone (the penalty's integrand):
 * out[c] = d^m B_{i+c}(x) / dx^m. */
void smooth_spline_basis_deriv_m(const smooth_spline *s, size_t i, double x,
                                 double out[SMOOTH_SPLINE_KMAX]);
/* The knot interval holding scaled time x (clamped to the ends). */
size_t smooth_spline_interval(const smooth_spline *s, double x);

/* Frees the memo of the last penalty matrix (spline.c keeps one for the
 * process, shared by the threads): a program calls it when its splines
 * are done, so that nothing is left allocated at exit. */
void smooth_spline_memo_release(void);

#endif
