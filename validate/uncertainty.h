/* The smoothed series' error as a random process, for propagating it
 * through the verification model (docs/model.md §4.5).
 *
 * A smoothed series gives, per sample, the sd of each angle's value and of
 * its rate, not their correlation from sample to sample; but a smoother's
 * error is smooth: kip-smooth's spline is the posterior mean of a signal
 * whose error spectrum is sigma^2 H(f), H(f) = 1 / (1 + (f / fc)^2m) (the
 * Wiener filter's error, smooth.h), the same shape for the rate error
 * times (2 pi f)^2.  So each angle's error is modelled as
 *
 *     e(t) = sd(t) g(t) / sd_g,        e'(t) = sd'(t) g'(t) / sd_g',
 *
 * g a stationary Gaussian process of spectrum proportional to H: white
 * noise through the analog Butterworth filter of order m and cutoff
 * omega_c = 2 pi fc, whose state (g, g', .., g^(m-1)) is Markov, so that
 * draws and covariances at the sample times are exact and O(n): with
 * dx/dt = F x + b w, x(t + h) = Phi(h) x(t) + v, Phi = exp(F h) (GSL's
 * scaling and squaring), Cov v = P - Phi P Phi^T with P the stationary
 * covariance (F P + P F^T + b b^T = 0, solved as a linear system).
 *
 * omega_c is taken from the series itself: sd_g' / sd_g = omega_c r_m for
 * the process, so omega_c = median over the interior samples of
 * (sd'(t) / sd(t)) / r_m, which makes the model's two sds the series' own.
 * The three angles' errors are independent (kip-smooth smooths each
 * column alone). */
#ifndef VALIDATE_UNCERTAINTY_H
#define VALIDATE_UNCERTAINTY_H

#include <gsl/gsl_rng.h>
#include <stddef.h>

enum { UNC_MMAX = 3 };

typedef struct unc_process {
  int m;                         /* order: 2 or 3 (kip-smooth's half order) */
  double omega_c;                /* rad/s */
  double P[UNC_MMAX][UNC_MMAX];  /* stationary covariance of the state */
  double Lp[UNC_MMAX][UNC_MMAX]; /* its Cholesky factor */
  size_t n;                      /* sample times */
  double (*Phi)[UNC_MMAX][UNC_MMAX]; /* n-1 transitions t_i -> t_(i+1) */
  double (*Lq)[UNC_MMAX][UNC_MMAX];  /* n-1 Cholesky factors of Cov v */
  double sd_g, sd_gd;                /* sd of g and of g' */
} unc_process;

/* The process of order m with cutoff omega_c at the times t[0..n-1]. */
int unc_process_init(unc_process *u, int m, double omega_c, const double *t,
                     size_t n);
void unc_process_free(unc_process *u);

/* omega_c matching the sd ratio: the median of sd_rate / sd_value over
 * samples edge..n-1-edge (all if too few), over r_m.  NaN if no ratio. */
double unc_omega_from_sd(int m, const double *sd_val, const double *sd_rate,
                         size_t n, size_t edge);

/* One draw of g / sd_g and g' / sd_g' at the sample times. */
void unc_process_draw(const unc_process *u, gsl_rng *rng, double *g,
                      double *gd);

/* Covariances of the normalized state between sample i and the samples
 * j = i..jmax: c[j - i][a][b] = cov(x_a(t_j), x_b(t_i)) / (sd_a sd_b), a, b
 * in {0: g, 1: g'}; from cov(x(t_j), x(t_i)) = Phi(t_j - t_i) P. */
void unc_process_cov_rows(const unc_process *u, size_t i, size_t jmax,
                          double (*c)[2][2]);

#endif
