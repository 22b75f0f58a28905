/* Whether the model agrees with the film within the measurement's
 * uncertainty (docs/model.md §4.5), per segment:
 *
 *   - within_2sd: the fraction of the segment's samples (its restart
 *     sample left out: there computed and measured phi are one number)
 *     where |computed - measured| <= 2 sd of their difference;
 *   - a chi-square of the differences against their covariance over the
 *     Monte Carlo draws.  The differences are smooth and strongly
 *     correlated from sample to sample, so the sum of squared z-scores is
 *     no chi-square; r^T C^-1 r is, with C estimated from the draws at up
 *     to JUDGE_POINTS samples spread over the segment, on its principal
 *     components above JUDGE_EIG_REL of the largest and at most one per
 *     JUDGE_DRAWS_PER_DOF draws (a covariance from D draws resolves no
 *     more), their number the degrees of freedom; p from Hotelling's T^2
 *     distribution (the covariance is estimated from the draws), which a
 *     chi-square approaches for many draws.
 *
 *   - the within-2-sd fraction's own p: the share of the Monte Carlo
 *     draws (each a difference the model's own motion could give) whose
 *     fraction within 2 sd is no larger than the measured one's.  The
 *     chi-square has little power where the covariance is estimated from
 *     few draws (its dof are capped at one per JUDGE_DRAWS_PER_DOF
 *     draws, and Hotelling's tail is wide): the sample swing, 200 draws,
 *     chi-square 65.3 on 40 dof, p 0.12, with 11 % of the samples within
 *     2 sd, as few as in one of the 200 draws (p 0.0100).
 *
 * The verdict: the model agrees within the uncertainty when every
 * segment's two p are at least JUDGE_ALPHA / (2 K) (K segments, two tests
 * each, Bonferroni). */
#ifndef VALIDATE_JUDGE_H
#define VALIDATE_JUDGE_H

#include <stddef.h>

#define JUDGE_POINTS 60
#define JUDGE_EIG_REL 1e-6
#define JUDGE_DRAWS_PER_DOF 5
#define JUDGE_ALPHA 0.05

typedef struct judgement {
  size_t n;       /* samples judged (the restart's left out) */
  double within2; /* fraction within 2 sd */
  double chi2, p; /* NaN without draws */
  int dof;
  double p_within2; /* the draws' share at most as far within; NaN without */
} judgement;

/* err[0..L-1]: computed minus measured over the segment's L samples,
 * err_sd their sd, draws (D x L, row-major: each draw's difference less
 * the nominal one) or NULL. */
int judge_segment(const double *err, const double *err_sd, const double *draws,
                  int D, size_t L, judgement *j);

#endif
