/* smooth: one series column -> value, rate and acceleration with their
 * standard deviations (kip-smooth; Ghosh 1974 Ch. 2.6).
 *
 * The thesis found that 1-3 degrees of digitizing error made its rates
 * wrong by more than 30 % and its accelerations by more than 100 %.  Every
 * method here is linear in the data once its smoothing parameter is fixed,
 * so the measurement error is carried through exactly: the variance of any
 * output L y is sigma^2 times the squared norm of its row of the linear
 * operator, computed at every sample, ends and gaps included (the
 * "operator" sd).  When sigma is not known it is estimated from the
 * method's own residuals,
 *
 *     sigma^2 = RSS / (n - 2 tr S + tr S^T S),
 *
 * the denominator being E[RSS] / sigma^2 for pure noise through the value
 * operator S (Buja, Hastie & Tibshirani 1989, sec. 2.7; for the spline
 * tr S^T S = tr A^2).
 *
 * Which sd is reported.  The operator sd is the spread of the estimate, not
 * its distance from the truth: a smoother chosen to minimise the mean
 * squared error has a bias of the order of that spread, and on the
 * simulated kip-up +-1 operator sd covers the true rate at only 0.49-0.55
 * of the samples (spline, GCV) instead of 0.68.  But the spline and the
 * zero-lag Butterworth filter are also posterior means under a Gaussian
 * prior on the signal: the spline under Wahba's (1978) integrated white
 * noise, the Butterworth filter as the Wiener filter of a signal of
 * spectrum sigma^2 (fc'/f)^2N (prewarped frequency, fc' the one-pass
 * cutoff; butterworth.c), the same N-fold integrated white noise.  For a
 * posterior mean S y with prior covariance K at the samples and P picking
 * the valid ones, S = K P^T (P K P^T + sigma^2 I)^-1, and the posterior
 * covariance C = K - S P K satisfies C P^T = sigma^2 S: the smoother
 * itself is the posterior covariance at the data (Wahba 1983, JRSS B
 * 45:133; Silverman 1985, JRSS B 47:1).  Its diagonal, and L C L^T for a
 * derivative operator L, is the "bayes" sd: measurement error plus the
 * smoothing bias it implies, which covers the truth at about the nominal
 * rate on average over the curve when the parameter is near the MSE
 * optimum, as GCV makes it (Nychka 1988, JASA 83:1134).  It is never below
 * the operator sd (S - S S^T >= 0 for a symmetric S with eigenvalues in
 * [0, 1]) and is the default where it exists.  Savitzky-Golay is no
 * posterior mean and reports the operator sd (savgol.c says why that is
 * honest enough for its default window).
 *
 * Samples whose value is NaN are left out of the fit (never filled with
 * zeros); every method still reports all three quantities at their times.
 *
 * A claimed sd per sample (kip-digitize's X_sd columns, or the rods'
 * calibration as a floor: smooth_column_claimed).  Every method weights
 * its propagated error by it, sample by sample, and then checks the claim
 * against its own residuals:
 *
 *   - spline (Woltring's weighted form, spline.h): the errors are modelled
 *     as sigma^2 D R(rho) D, D the claimed sd, R an AR(1) correlation (the
 *     digitizing errors of consecutive frames are correlated: the same
 *     blur, the same merged tape), and p, rho and sigma are estimated
 *     together by REML.  sigma is the factor by which the residuals exceed
 *     the claim; the sd is widened by it when it is above 1 (never
 *     narrowed: the claim stands where the residuals show less).  Then, in
 *     windows of SMOOTH_WIDEN_DOF effective samples (more samples for a
 *     larger rho), the residuals' energy is compared with what the fitted
 *     model expects there, sigma^2 (d_i^2 - posterior variance at i); where
 *     it is above SMOOTH_WIDEN_RATIO times that (1 in 200 windows by chance
 *     for a true claim), the claimed sd there is widened by the square
 *     root of the ratio and the fit is made again, at most
 *     SMOOTH_WIDEN_PASSES times.  The posterior sd then carries the
 *     correlation: it is sigma^2 e^T G^-1 e with G built from the
 *     correlated, widened errors.
 *   - Butterworth and Savitzky-Golay: the operator (and Butterworth's
 *     posterior) variance sums each sample's weight squared times its
 *     claimed sd squared; sigma is the weighted residual estimate
 *     sum (r_i / d_i)^2 / (n - 2 tr S + tr S^T S), applied when above 1.
 *     They model no correlation (their cutoff or window is not chosen for
 *     it); the spline is the method for correlated errors. */
#ifndef SMOOTH_SMOOTH_H
#define SMOOTH_SMOOTH_H

#include <stddef.h>

typedef enum {
  SMOOTH_SPLINE,
  SMOOTH_BUTTERWORTH,
  SMOOTH_SAVGOL,
} smooth_method;

/* How the smoothing parameter is chosen. */
typedef enum {
  SMOOTH_SELECT_GCV,      /* spline, Butterworth: robust generalized
                          cross-validation (the default) */
  SMOOTH_SELECT_SIGMA,    /* spline, Butterworth: predicted MSE for the known
                          sigma */
  SMOOTH_SELECT_EDF,      /* spline: given effective degrees of freedom */
  SMOOTH_SELECT_GIVEN,    /* spline p, Butterworth cutoff, Savitzky-Golay */
  SMOOTH_SELECT_RESIDUAL, /* Butterworth: Winter's residual analysis */
  SMOOTH_SELECT_REML,     /* spline with a claimed sd: restricted maximum
                          likelihood over p and rho (spline.h) */
} smooth_select;

/* The local check of a claimed sd (see the top). */
#define SMOOTH_WIDEN_DOF 20.0
#define SMOOTH_WIDEN_RATIO 2.0
#define SMOOTH_WIDEN_PASSES 1

/* Which standard deviation the sd columns hold (see the top of the file). */
typedef enum {
  SMOOTH_SD_DEFAULT,  /* bayes for spline and Butterworth, operator else */
  SMOOTH_SD_OPERATOR, /* sigma * norm of the operator's row */
  SMOOTH_SD_BAYES,    /* sigma * sqrt(L S L^T): posterior sd */
} smooth_sd;

typedef struct smooth_opts {
  smooth_method method;
  smooth_select select;
  int m;            /* spline half order: 2 cubic, 3 quintic */
  double p;         /* spline p (physical units) when select is GIVEN */
  double edf;       /* target when select is EDF */
  double gcv_gamma; /* robust GCV factor (spline.h, also for the
                       Butterworth); 1 = plain GCV */
  double sigma;     /* known noise sd in data units, or NaN */
  double cutoff_hz; /* Butterworth cutoff when select is GIVEN */
  int filter_order; /* Butterworth order of one pass (even) */
  int window;       /* Savitzky-Golay window, samples (odd) */
  int degree;       /* Savitzky-Golay polynomial degree */
  smooth_sd sd;     /* which sd to report */
  double sd_floor;  /* a claimed sd is never taken below this (the rods'
                       calibration); > 0 with no sd per sample claims it
                       for every sample; 0: none */
  double rho;       /* spline, claimed sd: the errors' lag-one correlation,
                       or NaN to estimate it by REML (the default) */
  int widen_local;  /* claimed sd: widen it where the residuals show more
                       (default 1) */
} smooth_opts;

/* Defaults: quintic robust-GCV spline, Butterworth 2nd order (4th-order
 * zero-lag) with robust GCV (butterworth.c says why not Winter's residual
 * analysis), Savitzky-Golay 7 samples (0.11 s at 62.1 Hz), degree 3; the
 * bayes sd where the method has one. */
void smooth_opts_default(smooth_opts *o);

typedef struct smooth_fit {
  size_t n;             /* samples, NaN ones included */
  double *val[3];       /* value, rate, acceleration at every sample */
  double *sd[3];        /* their standard deviations */
  double *var[3];       /* the same per unit data variance (sd^2 / sigma^2) */
  double *var_op[3];    /* operator variance per unit data variance */
  double *var_bayes[3]; /* posterior variance per unit data variance
                           (spline, Butterworth; zero for Savitzky-Golay) */
  smooth_sd sd_kind;    /* what var and sd hold: OPERATOR or BAYES */
  size_t nvalid;        /* samples that entered the fit */
  smooth_select chosen_by;
  double param;     /* spline p (physical), cutoff Hz, or window */
  double cutoff_hz; /* spline: equivalent Butterworth cutoff */
  int at_bound;     /* -1/+1: optimum at the end of the search range */
  double edf;       /* tr S: effective number of parameters */
  double edf2;      /* tr S^T S over the fitted samples */
  double rss;       /* residual sum of squares over the fitted samples */
  double residual_rms;
  double sigma;    /* used for the sd columns; with a claimed sd the
                      factor it is widened by (sd_scale), >= 1 */
  int sigma_given; /* 1: given, 0: residual estimate */
  double score;    /* criterion at the optimum ((R)GCV, MSE, REML) or NaN */
  /* With a claimed sd (smooth_column_claimed): */
  int claimed;         /* 1: the sd columns rest on a claimed sd */
  double *claimed_sd;  /* n: the claim after the floor, NaN where no
                          sample; widened locally where widen[i] > 1 */
  double *widen;       /* n: the local widening factor (1: none) */
  double sigma_hat;    /* residuals / claim, estimated (may be < 1) */
  double rho;          /* the errors' lag-one correlation used */
  int rho_estimated;   /* 1: by REML; 0: given or not modelled */
  int rho_at_bound;    /* -1/+1: at the end of its range */
  double sigma0;       /* the residuals' excess over the claim for
                          uncorrelated errors (spline.c) */
  int check_by_gcv;    /* 1: sigma0 from robust GCV's fit (spline.c) */
  double claim_scale;  /* the claim's widening by the check (>= 1) */
  size_t widened;      /* samples widened locally */
  size_t rate_floored; /* bayes sd: rates raised to the sampling floor */
  double widen_max;    /* the largest local factor */
  int floored;         /* samples whose claim the floor raised */
} smooth_fit;

int smooth_fit_alloc(smooth_fit *f, size_t n);
void smooth_fit_free(smooth_fit *f);

/* The rate's sampling floor (bayes sd only, smooth_column_claimed applies
 * it).  A smoother that nearly interpolates takes its rate from the
 * neighbouring samples, and that rate is not known better than a central
 * difference's truncation error h^2/6 |x'''| (x''' here the fitted
 * acceleration's slope, h the spacing to the nearer measured sample; in a
 * bridged gap, half its span); one that smooths over more samples
 * estimates it to higher order.  So the floor is that error times
 * f_c / f_N, the smoothing's cutoff over the Nyquist frequency 1 / (2 h),
 * at most 1.  The posterior sd covers the smoothing bias a signal drawn
 * from the spline's prior would have, but a kip-up's joint reversals and
 * stops are rougher than one global p allows: on 32 frames/s takes
 * (f_c / f_N 0.6-1) the rates' +-1 sd covered 0.47-0.61 of the truth, the
 * misses at those reversals, where no smoother follows the motion between
 * the frames.  Without the f_c / f_N factor the floor overstated the
 * error where the motion is resolved: at 90-100 frames/s the rates'
 * errors at the reversals were a third of h^2/6 |x'''|, and coverage rose
 * to 0.80-0.83. */
#define SMOOTH_RATE_FLOOR_COEF (1.0 / 6.0)

/* At the edge of a run of measured samples (beside a gap, bridged or
 * left, or at the series' ends) the rate rests on one side's samples,
 * and is not known better than a one-sided difference's truncation error
 * h/2 |x''| (x'' the fitted acceleration there), times the same f_c / f_N.
 * On the 32 frames/s takes whose digitizer leaves frames out
 * (tests/bench_digitize.sh's t_blur32 and h_dim32, tests/bench_coverage.sh's
 * k32b), the rates' +-1 sd at those edges covered 0.36-0.58 of the truth
 * (z-scores' sd 1.8-2.2) with the central difference's floor alone, and
 * 0.58-0.69 with this one; at 62 and 100 frames/s (f_c / f_N 0.4-0.6)
 * 0.83 and 0.90 before, 0.83 and 1.00 after. */
#define SMOOTH_RATE_EDGE_COEF 0.5

/* Minimum number of valid samples the method needs with these options. */
size_t smooth_min_samples(const smooth_opts *o);

/* Smooth one column: t strictly increasing, y with NaN where missing.
 * Errors (KIP_EINPUT) say what is wrong without naming file or column; the
 * caller adds those. */
int smooth_column(const smooth_opts *o, const double *t, const double *y,
                  size_t n, smooth_fit *f);
/* The same with a claimed sd per sample (ysd, NaN where y is NaN; NULL:
 * o->sd_floor for every sample, which must then be > 0); see the top. */
int smooth_column_claimed(const smooth_opts *o, const double *t,
                          const double *y, const double *ysd, size_t n,
                          smooth_fit *f);

/* The sd a method reports when opts ask for SMOOTH_SD_DEFAULT, and whether
 * it has a posterior (bayes) sd at all. */
smooth_sd smooth_sd_resolve(const smooth_opts *o);
int smooth_has_bayes(smooth_method m);

/* Monte Carlo check: nrep replicates of the fitted values plus Gaussian
 * noise of the fit's sigma at the valid samples, each smoothed again with
 * the same options (so the smoothing parameter is chosen again).  Gives
 * the replicate standard deviation of value, rate and acceleration at
 * every sample (mc_sd[d], n each; may be NULL) and, in ratio[d], the RMS
 * over samples of the replicate sd divided by the RMS of the operator sd
 * (sigma^2 var_op): the replicates spread by measurement error alone, so
 * that is the sd they check, whichever sd is reported. */
int smooth_monte_carlo(const smooth_opts *o, const double *t, const double *y,
                       size_t n, const smooth_fit *f, int nrep,
                       unsigned long seed, double *const mc_sd[3],
                       double ratio[3]);
/* The same for a fit with a claimed sd: the replicates' noise is the
 * fit's, sigma * claimed_sd[i] with the fit's AR(1) correlation, and each
 * is smoothed with the same claim. */
int smooth_monte_carlo_claimed(const smooth_opts *o, const double *t,
                               const double *y, const double *ysd, size_t n,
                               const smooth_fit *f, int nrep,
                               unsigned long seed, double *const mc_sd[3],
                               double ratio[3]);

/* Names for headers. */
const char *smooth_method_name(smooth_method m);
const char *smooth_select_name(smooth_select s);

/* The methods (spline in smooth.c, butterworth.c, savgol.c).  Each fills
 * val[], var_op[] and, where it has one, var_bayes[] (per unit variance),
 * rss, edf, edf2, param and chosen_by; smooth_column does the rest. */
int smooth_by_spline(const smooth_opts *o, const double *t, const double *y,
                     size_t n, smooth_fit *f);
/* With f->claimed, f->claimed_sd holds each sample's claim (the floor
 * applied); the spline weights by it and checks it (see the top), the
 * others weight their var_op (and var_bayes) by it. */
int smooth_by_butterworth(const smooth_opts *o, const double *t,
                          const double *y, size_t n, smooth_fit *f);
int smooth_by_savgol(const smooth_opts *o, const double *t, const double *y,
                     size_t n, smooth_fit *f);

#endif
