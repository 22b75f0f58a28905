/* Each angle's own standard deviation, from the measurement itself.
 *
 * A link's direction is uncertain by what its fit says (the scatter of
 * its cross-sections' centres about the line over the length they span,
 * with neighbouring cross-sections' errors correlated through the blur
 * and the codec's blocks), by the smear of a tape turning while the
 * shutter is open (the exposure from the take's manifest, the turning
 * from the neighbouring frames), by how little of it is visible, and by a
 * floor (the static calibration's, when one is given; never the whole of
 * it).  The terms add in quadrature; their weights are calibrated on
 * kip-synth takes, which know the truth (tests/calibrate_sd.sh, on the
 * tuning scenes only; the held-out scenes check them).  An angle is the
 * difference of two link directions (phi: the arm's from the window
 * edge's), so its variance is the sum of theirs. */
#include "digitize.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

/* The error model's weights, fitted by maximum likelihood to the link
 * direction errors of the tuning scenes (tests/scenes/t_*, two seeds
 * each) and of twelve scenes drawn at random (tests/sweep_scenes.sh, seed
 * 7; tests/calibrate_sd.sh, its last fit): the weight on the noise's
 * share of the fit's variance (what the pixels' noise alone would scatter
 * the line by; it fits at 0.92, about 1 as it should); per link, the weight on
 * the rest of the fit's residual scatter (what the noise does not explain: the
 * tape's edges, a partial cover, the codec; it counts for more than its
 * share, neighbouring cross-sections erring together) and a floor (the
 * arm's tapes are never covered, the torso's often in part by the arm in
 * front, the legs' is the longest); shared again, the weights on the
 * angle turned while the shutter is open, on the share of the tape not
 * seen, on the line's distance from its joint per cross-section, and on
 * the exposure's averaging (K_ACC, below; fitted with it, the blur's and
 * the joint's weights come out at a third and a ninth of what they were
 * without it).
 *
 * Weighting the whole scatter, the noise's share in it, and the noise's
 * share again (as until this model) fits the noise's weight at 0: the
 * likelihood is lower by 58 and the noisiest held-out scene's torso
 * z-scores' sd is 0.71 (0.79 here), its sd too large where the scatter
 * is mostly noise and too small where it is not.
 *
 * The floor is a lateral offset of the line in pixels, FLOOR_PX, over the
 * length of tape seen (in whole cross-sections, about one per pixel), not
 * an angle: the same sub-pixel offset turns a short tape more than a long
 * one.  As a fixed angle it was too large on the 1280x720 held-out scene
 * (the legs' z-scores' sd 0.48, a floor of 0.011 degrees against errors
 * of 0.008) and too small at 320x240.  As an offset the tuning scenes'
 * likelihood is higher by 22, and the held-out scenes' z-scores' sd is
 * 0.92 for the torso and 0.95 for the legs (0.89 and 0.91 as an angle).
 * An offset over the square root of the length fits the tuning scenes
 * better still (by 16 more; 0.90 and 0.93 held out), and has no such
 * reason.
 *
 * With the random scenes in the fit, and the tapes' ends out of the
 * line fit (chain.c, END_TRIM), the z-scores' sd of the angles phi /
 * theta / psi on scenes the fit did not see (tests/bench_digitize.sh,
 * tests/bench_sweep.sh) are 0.87 / 0.93 / 0.92 on the held-out bench
 * scenes (h_*), 1.19 / 1.06 / 1.00 on seed 8's random scenes and 0.99 /
 * 1.00 / 0.95 on seed 9's; the tuning scenes' 0.91 / 0.94 / 0.96 (with
 * K_TURN_TORSO, below; 0.96 / 0.95, 1.07 / 1.01, 1.08 / 1.04 and 0.96 /
 * 0.98 for theta and psi without it).  With the arm and torso lines
 * turned toward their joints (turn_toward_joints, below), whose variance
 * is then their share of the fitted line's, 0.78 / 0.93 / 0.94 (h_*),
 * 1.02 / 1.01 / 0.99 (seed 8), 0.84 / 1.03 / 1.01 (seed 9) and 0.85 /
 * 0.92 / 0.94 (tuning); with the arm's as turned_var (below) has it,
 * 0.82 / 0.94 / 0.94, 0.98 / 1.01 / 0.99, 0.89 / 1.04 / 1.01 and 0.93 /
 * 0.95 / 0.94.  The weights here model the line as fitted, and
 * tests/calibrate_sd.sh fits them to the fitted lines' errors.  Fitted
 * on the tuning scenes alone the hand-made scenes come to 1.0 and the
 * random ones' arm to 1.3-1.4 (their wider tapes, one arm tape, round
 * caps: a tape reaching a slim limb's edge has the wall's brighter
 * blurred edge on one side, which pulls its cross-sections' centres by up
 * to a tenth of a pixel, a bias no term here measures).  Before the trim
 * the random scenes' arm was at 1.36-1.51 with the hand-made fit, and
 * refitting with them cost the bench scenes validity; now their valid
 * shares stay within a point of the hand-made fit's (t_blur32's psi 32.0
 * to 30.3 % the one larger change).  K_LEGS_OUT is not refitted (below).
 *
 * Refitted since a cross-section's pixels weigh by the share of each the
 * tape covers (chain.c, bin_pixels), which takes out much of that bias:
 * fitted on the tuning scenes alone the random ones' arm now comes to
 * 1.11 (seed 7) and 1.26 (seed 8), and with seed 7 in the fit the link
 * directions' z-scores' sd (arm / torso / legs) is 0.97 / 0.97 / 0.96 on
 * the tuning scenes, 0.96 / 0.98 / 0.96 held out (h_*), 1.04 / 1.07 /
 * 1.07 on seed 7's and 1.15 / 1.06 / 1.06 on seed 8's, in no fit.  The
 * noise's weight fell from 1.05 to 0.92, the scatter's by 2-7 %.
 *
 * A known spread left (tests/bench_sweep.sh, seed 9): per scene the
 * z-scores' sd runs from 0.46 to 2.9.  Too wide on textured walls: the
 * frame's noise (ev.noise, the top-hat's spread, mostly over the wall)
 * stands for the tapes' pixel noise, though they lie on the untextured
 * body, and there a tape's fit scatters less than that noise alone would
 * scatter it (the take's median of the two's ratio 0.15-0.3 where the
 * z-scores' sd was 0.5).  Scaling the noise's share by that median where
 * below 1 brought two such scenes from 0.55-0.70 to 0.88-1.17 (the third
 * from 0.46 to 0.49-0.70), but seed 9's pooled z-scores' sd from 0.99 /
 * 1.08 / 1.04 to 1.10 / 1.21 / 1.21: a scene whose line is biased while
 * its fit scatters little (seed 9's third: 1.51 / 0.98 / 0.78 to 1.69 /
 * 1.32 / 1.14; seed 8's seventh has the ratio 0.5 at 1.3) then claims
 * less still.  So it is not done.  Nor is the wall's texture what makes
 * the clean scenes' sd too wide: on seed 9's twelfth (200 frames/s at
 * 1280x720 on a textured wall, the z-scores' sd 0.54 / 0.58 / 0.58, the
 * noise's share 3.7-6.7 times the fitted line's whole scatter, medians
 * per link) the top-hat's spread over a ring two to twelve pixels beside
 * the tapes is 1.15-2.2 times the frame's (the codec's ringing and the
 * smear's tails about the tapes' edges), which took the sd wider still
 * (0.38-0.50).  The noise within the tapes (neighbouring pixels'
 * differences where five in a row are over the strong threshold) is a
 * quarter of the frame's there (0.74 / 0.85 / 0.92), but refitted with it
 * the weights do worse on the scenes no fit sees (seed 8's link
 * directions 1.21 / 1.16 / 1.14 against 1.15 / 1.06 / 1.06, the held-out
 * bench scenes' 1.03 / 0.94 / 0.93 against 0.96 / 0.98 / 0.96; the floors
 * then double): the codec smooths a flat tape's interior, so its noise
 * there understates what its edges carry.
 *
 * Short on film from another renderer.  tests/other_take draws the kip-up
 * as kip-synth does not: limbs shaded as cylinders lit from one side,
 * tapering and bulging outlines, a lens's blur, shot noise
 * (tests/bench_other.sh: 19 scenes, two seeds each, none in any fit).
 * There the angles are as good as on kip-synth's film (RMS 0.090 / 0.154
 * / 0.147 degrees pooled, 90-100 % of the visible frames valid but in
 * o_dimbody, which fails in another way), but the z-scores' sd is 1.70 /
 * 1.29 / 1.29, and kip-smooth's values cover the truth in 0.47 of the
 * frames, not 0.60-0.76: each take's arm lines err by a constant turn
 * (-0.01 to -0.16 degrees, the same sign in 17 of the 18 scenes before
 * o_dimbody) that no fit's scatter shows and no smoother can see.  Its
 * cause is the body's shading beside the tape, not the tape's own: with
 * the light on the tapes only (other_take's light=0 tape_light=0.25) phi's
 * z-scores' sd is 1.02, on the body only (tape_light=0) 1.49, on both
 * 1.41, on neither 1.08; the opening under the tape then differs from
 * side to side (bin_pixels, chain.c, says why that tilts a tape).  Two
 * remedies were tried on the link directions (tests/calibrate_sd.sh, one
 * seed per scene, arm / torso / legs).  Refitting these weights with nine
 * of the other renderer's scenes in the fit: its held-out nine 1.42 /
 * 1.27 / 1.56 to 1.23 / 1.15 / 1.45, kip-synth's tuning scenes 0.97 to
 * 0.89-0.92 and its held-out ones to 0.89-0.93.  A term for the line's
 * slope less the slope of its cross-sections' unweighted midpoints (a
 * tilt the weights alone make), fitted with the rest: on kip-synth's film
 * alone it leaves the other renderer's at 1.47 / 1.36 / 1.59 held out;
 * with both renderers in the fit it takes them to 1.08 / 1.06 / 1.36 but
 * kip-synth's to 0.79-0.87.  Neither is used: both trade one renderer's
 * honesty for the other's. */
static const double K_NOISE = 0.922;
static const double K_RESID[DIG_NLINKS] = {0.8703, 1.232, 1.334};
static const double FLOOR_PX[DIG_NLINKS] = {0.01044, 0.008099, 0.00464};
static const double K_BLUR = 0.001687;
static const double K_VIS = 3.562e-07;
static const double K_JOINT = 2.274e-06;

/* The torso's variance is multiplied by 1 + K_LEGS_OUT^2 in a frame whose
 * legs tape was not found apart from the others.  The torso tape ends
 * where the legs' begins: when the legs cannot be told apart (hidden,
 * merged, ambiguous), the pixels at the hip may be either's, and the torso
 * line leans (a held-out 32 frames/s scene with dim tapes: theta 1.27 and
 * 1.73 degrees off at reported sds of 0.51 and 0.48 degrees, valid).  The arm's
 * z-scores are the same whether the torso was found or not: no tape runs on
 * from its shoulder end.  Over the tuning scenes' 52 such torso links
 * (tests/calibrate_sd.sh) the z-scores' sd was 1.44 without it and 1.00
 * with it at 1.03; over the held-out scenes' 44 (most of them the dim 32
 * frames/s scene's), 1.31.  Fitted again with the other weights and
 * K_ACC, the tuning scenes' 52 links put it at 0.56 (z-scores' sd 1.00
 * there, 1.53 held out), and the held-out dim scene then has 2 valid
 * frames of 136 a degree off (theta); at 1.03 none, and 0.81 and 1.28.
 * So it stays at 1.03: the one weight chosen with the held-out scenes in
 * view, on too few tuning links to fix it (that scene's 44 links would
 * want it larger still).  With K_TURN_TORSO (below), the frames whose
 * legs were lost being often those where the body turns fast, the tuning
 * scenes' 52 links come to 0.71 and would want 0.17 alone, the held-out
 * 44 to 1.23; it stays, for those. */
static const double K_LEGS_OUT = 1.03;

/* The weight on the exposure's averaging.  A smear is every position the
 * tape took while the shutter was open, and its line the average over
 * the exposure, which misses the middle by X'' (s dt)^2 / 24 for an
 * exposure of s frame periods: the link's turn changing over it.  The
 * second difference of the link's direction over the neighbouring frames
 * stands for X'' dt^2 (turn_accel).  On the 32 frames/s, 0.9-open tuning
 * scene the angles' errors follow the truth's X'' (s dt)^2 / 24 with a
 * slope of 0.6-1.0 and a correlation of 0.3-0.6 (three seeds), but
 * corrected by the second difference they were not better (at 32 frames/s
 * the frames do not resolve X''); as an uncertainty the term raises the
 * tuning scenes' log-likelihood by 138 and the held-out scenes' by 34
 * (the others refitted with it; by 43 with K_LEGS_OUT at 1.03), and its
 * weight fitted at 0.85 (0.89 with the random scenes in the fit), near
 * the 1 it would have if the second difference were X'' itself.  At 62.1
 * frames/s and 0.5 open it is 0.02 degrees at most. */
static const double K_ACC = 0.8938;

/* The torso's turn over the exposure, squared: a torso turning while the
 * shutter is open errs by more than its fit says, in proportion to the
 * square of the turn (0.11 blur^2 rad: 0.07 degrees at a turn of 6
 * degrees, 0.6 at 18).  Over the links of every scene (tuning, held out
 * and drawn at random), the torso's z-scores' sd at a turn of 0.06 rad
 * or more was 1.2-1.5 against 0.8-1.0 below it, whether or not its tape
 * was partly covered or beside another; the arm's and the legs' were
 * not (a weight of 0 fits them best).  Fitted alone, the other weights
 * as shipped, on the tuning scenes and seed 7's random ones, it was
 * 0.112 (0.110 fitted with them since a cross-section's pixels weigh by
 * the tape's cover, chain.c's bin_pixels, and 0.112 alone again); fitted on
 * each set alone, 0.13 (tuning), 0.15 (held out), 0.13 (random): the same. Held
 * out, the likelihood rises by 29 (h_*) and 9 (seed 8), and those turning
 * torsos' z-scores' sd falls from 1.48 to 1.17 and from 1.19 to 1.03
 * (tests/calibrate_sd.sh).  The blur term above, linear in the turn, cannot
 * stand for it: it would claim too much of the many slowly turning frames to
 * claim enough of the few fast ones.  Why the torso's alone is not known.  Its
 * cost: a torso turning fast at 32 frames/s with the shutter open 0.9 is now
 * more often beyond
 * --max-sd (t_blur32's theta valid in 50.8 % of its visible frames, not
 * 60.7, its RMS over them 0.223 degrees, not 0.262); seed 9's random
 * scenes, in no fit, keep every valid frame, their theta and psi
 * z-scores' sd 1.08 and 1.04 before, 1.00 and 0.95 with it (before the
 * lines were turned toward their joints, below). */
static const double K_TURN_TORSO = 0.1103;

/* The weights above, in the order tests/calibrate_sd.sh fits them, and
 * the three of the arm's line as turned toward the bar (turned_var). */
typedef struct sd_weights {
  double noise, resid[DIG_NLINKS], floor_px[DIG_NLINKS], blur, vis, joint,
      legs_out, acc, turn_torso;
  double arm_turned, joint_disagree, arm_turned_blur;
} sd_weights;

/* Film from a codec that predicts each frame from others (H.264 and its
 * kin: what phones and camcorders write) errs otherwise than MJPG's,
 * which codes each frame alone, and the weights above are MJPG's.  At a
 * low bit rate a block of the frame is the last frame's block moved,
 * with what changed coded coarsely: a tape's cross-sections in one block
 * err together, a lateral offset of the tape that its scatter about the
 * line does not show.  Fitted as those are (tests/calibrate_sd.sh with
 * KIP_CALIB_VIDEO=mp4: kip-synth's H.264 at libx264's default quality;
 * the tuning scenes, two seeds each, and seed 7's random scenes), the
 * floor comes out at three to eight times MJPG's and the scatter's weight
 * lower.  With MJPG's weights the H.264 takes' link directions had
 * z-scores' sd of 1.16 / 0.94 / 0.88 (arm / torso / legs; tuning scenes,
 * one seed) and 1.13 / 0.89 / 0.79 (held out); with these (refitted since
 * a cross-section's pixels weigh by the tape's cover, chain.c) 0.98 /
 * 1.02 / 1.00 (tuning), 0.92 / 0.96 / 0.88 (held out), 1.03 / 0.98 /
 * 1.00 (seed 7) and 1.12 / 1.07 / 1.07 (seed 8's random scenes, held
 * out).  On MJPG takes the weights before would claim half as much again
 * (0.66 / 0.68 / 0.55).  The arm's turn's three fitted as turned_var says, on
 * the same links, the others as here (0.64, 0.70 and 0.10 rad; the
 * log-likelihood 11 higher held out than at 0.64, 0.65 and 0.06).  A codec at a
 * higher bit rate errs less than these claim: three takes re-encoded by
 * OpenCV's MPEG-4 Part 2 ("mp4v", some 0.15 bits per pixel on the sample scene,
 * seven times the H.264's) had z-scores' sd of 0.56-0.77 per angle with these
 * and 0.86-1.15 with MJPG's.  The bits per pixel do not tell the two apart
 * (H.264 at the same quality spends 0.007-0.36 on the bench scenes, as noisy as
 * they are), so every such codec gets these: a sd too wide rather than too
 * narrow. */
static const sd_weights INTER_FRAME = {.noise = 1.544,
                                       .resid = {0.7443, 0.7989, 0.6599},
                                       .floor_px = {0.03013, 0.04404, 0.03838},
                                       .blur = 0.004067,
                                       .vis = 7.548e-08,
                                       .joint = 3.834e-07,
                                       .legs_out = 1.074,
                                       .acc = 1.806,
                                       .turn_torso = 0.1536,
                                       .arm_turned = 0.64,
                                       .joint_disagree = 0.70,
                                       .arm_turned_blur = 0.10};

/* The joint's lateral sd, px, and its motion blur's weight, as
 * turn_toward_joints (below, which says why) weighs a line against its
 * joint. */
static const double JOINT_LATERAL_PX[DIG_NLINKS] = {DIG_BAR_LATERAL_PX, 0.060,
                                                    0};
static const double JOINT_BLUR[DIG_NLINKS] = {0.011, 0.051, 0};
/* the median of a chi-square of one degree of freedom */
static const double CHI2_1_MEDIAN = 0.4549364;

/* The take's usual miss of each link's joint and its spread, as
 * typical_miss finds them; and how fast each link turns, rad per frame
 * (take_turn: what turn_rate says of a frame whose own turn is not
 * measured). */
typedef struct {
  double med[DIG_NLINKS], spread[DIG_NLINKS], turn[DIG_NLINKS];
} joint_run;

/* The nearest frames within two of j on either side where link k is
 * usable (-1 where none). */
static void usable_neighbours(const dig_frame *fr, int n, int j, int k, int *a,
                              int *b) {
  *a = *b = -1;
  for (int d = 1; d <= 2 && *a < 0; d++)
    if (j - d >= 0 && dig_usable(&fr[j - d].fit[k]))
      *a = j - d;
  for (int d = 1; d <= 2 && *b < 0; d++)
    if (j + d < n && dig_usable(&fr[j + d].fit[k]))
      *b = j + d;
}

/* The link's direction turned per frame, from its neighbours' fits; NaN
 * where it has none within two frames. */
static double measured_turn(const dig_frame *fr, int n, int j, int k) {
  int a, b;
  usable_neighbours(fr, n, j, k, &a, &b);
  if (a < 0 && b < 0)
    return NAN;
  if (a < 0)
    a = j;
  if (b < 0)
    b = j;
  if (a == b)
    return 0;
  double da = remainder(fr[b].fit[k].angle - fr[a].fit[k].angle, 2 * M_PI);
  return fabs(da) / (b - a);
}

/* As measured, or where it is not (a frame alone between frames the link
 * was lost in), the take's turn (take_turn): a turn not measured is not
 * none.  Taken as none, such frames claimed no smear at all.  With the
 * shutter open 0.9 (tests/bench_sweep.sh with KIP_SWEEP_SET=shutter=0.90,
 * seeds 8, 9 and 10: 36 scenes) 50 valid angles had a link whose turn
 * was not measured; their z-scores' sd was 2.61 so, 2.03 now (a theta
 * 0.42 degrees off at a claimed 0.18, now 0.23; a phi 0.31 off at 0.07,
 * now 0.12), the pooled ones within a hundredth of before. */
static double turn_rate(const dig_frame *fr, int n, int j, int k,
                        const joint_run *J) {
  double t = measured_turn(fr, n, j, k);
  return isnan(t) ? J->turn[k] : t;
}

/* Link k's turn over the take where measured: its 90th percentile (the
 * fast frames are the ones most often lost, so this is no more than the
 * take's fastest); 0 where it is never measured. */
static double take_turn(const dig_frame *fr, int n, int k) {
  double *a = malloc((size_t)(n > 0 ? n : 1) * sizeof *a);
  int m = 0;
  for (int j = 0; a && j < n; j++) {
    double t = dig_usable(&fr[j].fit[k]) ? measured_turn(fr, n, j, k) : NAN;
    if (!isnan(t))
      a[m++] = t;
  }
  double q = m ? dig_quantile(a, m, 0.9) : 0;
  free(a);
  return q;
}

/* The link's direction's second difference about frame j (rad per frame
 * squared), from the nearest usable frames within two on either side
 * (as turn_rate), or from three usable frames in a row beside it; 0 where
 * there are none. */
static double turn_accel(const dig_frame *fr, int n, int j, int k) {
  int a, b;
  usable_neighbours(fr, n, j, k, &a, &b);
  if (a < 0 || b < 0) { /* one side: j and the two beyond it */
    int s = a < 0 ? 1 : -1;
    a = j + s, b = j + 2 * s;
    if (b < 0 || b >= n || !dig_usable(&fr[a].fit[k]) ||
        !dig_usable(&fr[b].fit[k]))
      return 0;
    double x0 = fr[j].fit[k].angle, x1 = fr[a].fit[k].angle,
           x2 = fr[b].fit[k].angle;
    return fabs(remainder(x2 - x1, 2 * M_PI) - remainder(x1 - x0, 2 * M_PI));
  }
  double xa = fr[a].fit[k].angle, xj = fr[j].fit[k].angle,
         xb = fr[b].fit[k].angle;
  double right = remainder(xb - xj, 2 * M_PI) / (b - j),
         left = remainder(xj - xa, 2 * M_PI) / (j - a);
  return fabs(2 * (right - left) / (b - a));
}

/* How far the exposure's average lies from its middle, rad (K_ACC). */
static double exposure_bias(const dig_frame *fr, int n, int j, int k,
                            double shutter) {
  return shutter * shutter / 24 * turn_accel(fr, n, j, k);
}

/* The direction error a line's miss of its joint implies, rad: a line
 * turned by d about the middle of the tape seen passes the joint d times
 * that lever off; the miss is taken from the take's usual one
 * (typical_miss).  Not a term of the sd: mostly the miss is the joint's
 * own position error (from the link before), and maximum likelihood over
 * the tuning scenes gives such a term a weight of 0.001.  But where the
 * arm's body covers the torso tape at a slant, the cross-sections left
 * all lean one way and the fit turns by a degree with little scatter
 * about itself; only the joint it misses shows it (the 1280x720, 200
 * frames/s bench scene: torso lines 1.4-1.7 px off their shoulder where
 * the take's spread is 0.1 px, 1.1-1.3 degrees off the truth, at a fitted
 * sd of 0.07 degrees; above 0.6 degrees implied, implied and true errors
 * agreed within a third on the textured, blurred and 1280x720 scenes).
 * So dig_uncertainty leaves out an arm or torso line whose miss implies
 * more than twice --max-sd (an error two sd wide at the largest sd it
 * reports; at --max-sd itself the sample take's last torso lines went
 * too, 0.5-0.7 degrees implied, 0.25-0.45 true) and is out of the take's
 * run (the swing's torso misses by up to 1.4 degrees' worth, smoothly in
 * step with the swing, at errors under 0.2).  Not the legs': the hip the
 * chain learns is where the legs turn only roughly, and their lines miss
 * it by 1-3.5 degrees' worth in a third of the frames at errors under 0.2
 * degrees (the sample scene, the textured and the 1280x720 ones alike).
 *
 * Below the gate such a line is refitted through its joint
 * (pivot_links).  As fitted, its error is 0.6-0.9 of the angle its miss
 * implies, at its fit's sd, which is too small: over the tuning scenes'
 * 35 such lines the z-scores' sd was 6.6 (the held-out scenes' 5: 3.6);
 * refitted, 2.0 (held out 0.83), and the sample take's last torso lines
 * are 0.02-0.26 degrees off in theta, not 0.22-0.52.  A term for the miss
 * instead (fitted at 0.83 of the implied angle) left out, at --max-sd
 * 0.4, those lines and with them 0.13 s of the take's end, more than
 * kip-smooth bridges.  tests/calibrate_sd.sh fits the weights without
 * the refitted lines and counts them apart. */
/* The distance from the joint to the middle of the tape seen, px. */
static double lever_of(const dig_link_fit *f) {
  return 0.5 * (f->s_lo + f->s_hi);
}

static double joint_angle(const dig_link_fit *f, double typical_miss) {
  double lever = lever_of(f);
  return lever > 1 ? fabs(f->joint_miss - typical_miss) / lever : 0;
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* The take's usual signed miss of link k's joint and its spread, px: the
 * median over its fitted frames and 1.4826 times their median absolute
 * deviation.  A tape's offset from its joint line learned a little off is
 * the same miss in every frame, and a chain whose joint the fits place
 * only roughly misses it smoothly with the pose (the swing's torso at 32
 * frames/s: up to 1.4 degrees' worth over its short lever, in step with
 * the swing, at errors under 0.2 degrees); neither says anything of one
 * frame.  A miss out of the take's own run does (the 1280x720 scene's
 * torso: 1.7 px where the take's spread is 0.1). */
#define JOINT_OUTLIER 5.0 /* spreads: a miss out of the take's run */

static void typical_miss(const dig_frame *fr, int n, int k, double *med,
                         double *spread) {
  double *a = malloc((size_t)(n > 0 ? n : 1) * sizeof *a);
  int m = 0;
  for (int j = 0; a && j < n; j++)
    if (fr[j].fit[k].reason == DIG_OK)
      a[m++] = fr[j].fit[k].joint_miss;
  *med = 0;
  *spread = INFINITY; /* too few frames to tell an outlier */
  if (m >= 5) {
    qsort(a, (size_t)m, sizeof *a, cmp_double);
    *med = m % 2 ? a[m / 2] : 0.5 * (a[m / 2 - 1] + a[m / 2]);
    for (int i = 0; i < m; i++)
      a[i] = fabs(a[i] - *med);
    qsort(a, (size_t)m, sizeof *a, cmp_double);
    *spread = 1.4826 * (m % 2 ? a[m / 2] : 0.5 * (a[m / 2 - 1] + a[m / 2]));
  }
  free(a);
}

/* The line misses its joint by more than the take's other frames do. */
static int joint_outlier(const dig_link_fit *f, double typ, double spread) {
  return fabs(f->joint_miss - typ) > JOINT_OUTLIER * spread;
}

/* The frame's legs tape not found apart from the others (by hand counts
 * as found: the clicks say where it is; fitted but too imprecise to
 * report, as found too: its pixels were told apart). */
static int legs_out(const dig_frame *f) {
  const dig_link_fit *g = &f->fit[DIG_LEGS];
  return !dig_usable(g) && !g->sd_dropped;
}

/* The arm's turned line (turn_toward_joints, below): its variance is not
 * simply its share of the fitted line's.  That share is the posterior of
 * two estimates, the tape's line and its joint, and holds where the two
 * agree within their sds; where they disagree by more, one of them is
 * biased (a tape at a slim limb's edge beside a brighter wall, one arm
 * tape in part covered) and the turn removes only its share of the bias.
 * So the disagreement left after the turn, (1 - share) D with D the
 * angle the fitted line's miss of its joint implies, is a term of its
 * own, K_JOINT_DISAGREE; and where the two agree the fitted line's model,
 * whose weights are raised to cover the biased lines (the random scenes'
 * arm z-scores' sd 1.17-1.20 as fitted, the hand-made scenes' 0.88-0.91),
 * claims too much: K_ARM_TURNED of its sd, the blur's and the exposure's
 * terms excepted (the joint's agreement says nothing of a smear both
 * share), and less so the more the arm turned while the shutter was open:
 * the factor rises to 1 at a turn of ARM_TURNED_BLUR (rad).  Fitted by
 * maximum likelihood on the tuning scenes and seed 7's random ones
 * (tests/calibrate_sd.sh): 0.60, 0.60 and 0.15 rad; on each set alone
 * 0.56, 0.50 and 0.2 (tuning) and 0.64, 0.60 and 0.06 (random).  The
 * arm's z-scores' sd as turned goes from 0.83 to 0.92 (tuning), 0.79 to
 * 0.83 (held out, h_*), 1.06 to 1.07 (seed 7) and 1.02 to 0.99 (seed 8),
 * and the log-likelihood rises by 307 on the held-out scenes and 437 on
 * seed 8's: it tells the arm's bad lines from its good ones.  Where the
 * arm turned 0.06 rad or more over the exposure the z-scores' sd is
 * 1.07, 1.03, 1.29 and 1.31 (1.28, 1.24, 1.46 and 1.56 with the factor
 * fixed at 0.64, the best fixed one).  The torso's is not so (the same
 * form fitted there lowers the held-out scenes' likelihood): its joint,
 * the shoulder, is the arm's line's, and errs with it. */
static const double K_ARM_TURNED = 0.60;
static const double K_JOINT_DISAGREE = 0.60;
static const double ARM_TURNED_BLUR = 0.15;

/* Link k's variance as turned toward its joint, from its fitted v (of
 * which v_smear is the blur's and the exposure's part; blur the turn
 * over the exposure, rad). */
static sd_weights weights_for(const dig_refs *R) {
  if (R->inter_frame)
    return INTER_FRAME;
  sd_weights w = {K_NOISE,
                  {K_RESID[0], K_RESID[1], K_RESID[2]},
                  {FLOOR_PX[0], FLOOR_PX[1], FLOOR_PX[2]},
                  K_BLUR,
                  K_VIS,
                  K_JOINT,
                  K_LEGS_OUT,
                  K_ACC,
                  K_TURN_TORSO,
                  K_ARM_TURNED,
                  K_JOINT_DISAGREE,
                  ARM_TURNED_BLUR};
  return w;
}

static double turned_var(const dig_link_fit *f, int k, double v, double v_smear,
                         double blur, const sd_weights *w) {
  double share = f->joint_share, lever = lever_of(f);
  if (!(share > 0) || !(lever > 1))
    return v;
  if (k != DIG_ARM)
    return v * (1 - share);
  double left = (1 - share) * (f->joint_miss - f->joint_expected) / lever;
  double a = w->arm_turned +
             (1 - w->arm_turned) * fmin(1, fabs(blur) / w->arm_turned_blur);
  return (1 - share) * (a * a * (v - v_smear) + v_smear) +
         w->joint_disagree * w->joint_disagree * left * left;
}

/* Link k's variance as reported; as fitted in *fitted. */
static double link_var(const dig_frame *fr, int n, int j, int k,
                       const dig_geom *G, const dig_refs *R, const joint_run *J,
                       double floor_sd, double *fitted) {
  const dig_link_fit *f = &fr[j].fit[k];
  const sd_weights w = weights_for(R);
  double rho = f->ac1 > 0 ? (f->ac1 < 0.8 ? f->ac1 : 0.8) : 0;
  double v_fit = f->var * (1 + rho) / (1 - rho);
  double noise = fr[j].ev.noise;
  double v_noise = f->var_noise * noise * noise;
  double v_rest = fmax(0, v_fit - v_noise); /* the scatter noise leaves */
  double blur = turn_rate(fr, n, j, k, J) * R->shutter;
  double acc = exposure_bias(fr, n, j, k, R->shutter);
  double vis = G->nfull[k] > 0 ? fmax(0, 1 - f->nfull / G->nfull[k]) : 0;
  double joint = f->joint_dev / (f->nfull > 1 ? f->nfull : 1);
  double fl = fmax(w.floor_px[k] / (f->nfull > 1 ? f->nfull : 1), floor_sd);
  double v_smear = w.blur * w.blur * blur * blur + w.acc * w.acc * acc * acc;
  double v = w.noise * w.noise * v_noise + w.resid[k] * w.resid[k] * v_rest +
             w.vis * w.vis * vis * vis + w.joint * w.joint * joint * joint +
             fl * fl + v_smear;
  if (k == DIG_TORSO)
    v += w.turn_torso * w.turn_torso * blur * blur * blur * blur;
  /* (v_smear is left as it is: turned_var uses it for the arm alone) */
  if (k == DIG_TORSO && legs_out(&fr[j]))
    v *= 1 + w.legs_out * w.legs_out;
  *fitted = v;
  return turned_var(f, k, v, v_smear, blur, &w);
}

static void angle_sds(dig_frame *fr, int n, const dig_geom *G,
                      const dig_refs *R, const joint_run *J, double floor_sd) {
  for (int j = 0; j < n; j++) {
    dig_frame *f = &fr[j];
    double v[DIG_NLINKS];
    for (int k = 0; k < DIG_NLINKS; k++) {
      dig_link_fit *g = &f->fit[k];
      if (g->reason == DIG_OK)
        v[k] = link_var(fr, n, j, k, G, R, J, floor_sd, &g->fitted_var);
      else if (dig_usable(g)) /* by hand: the clicks' precision */
        v[k] = fmax(g->manual_sd * g->manual_sd, floor_sd * floor_sd);
      else
        v[k] = NAN;
      f->link_sd[k] = sqrt(v[k]);
    }
    double vv = R->vsd * R->vsd;
    f->sd[0] = isnan(f->angle[0]) ? NAN : sqrt(v[DIG_ARM] + vv);
    f->sd[1] = isnan(f->angle[1]) ? NAN : sqrt(v[DIG_ARM] + v[DIG_TORSO]);
    f->sd[2] = isnan(f->angle[2]) ? NAN : sqrt(v[DIG_TORSO] + v[DIG_LEGS]);
  }
}

/* The image angle turn_toward_joints turned f by, rad (its miss, as
 * fitted, is where the turn is computed from). */
static double turned_by(const dig_link_fit *f) {
  double lever = lever_of(f);
  return f->joint_share > 0 && lever > 1
             ? -f->joint_share * (f->joint_miss - f->joint_expected) / lever
             : 0;
}

/* KIP_DIGITIZE_TRACE=FILE: every frame's links, what the fit found and the
 * error model's terms, one line each (tests/calibrate_sd.sh fits the
 * model's weights to them; a person debugging reads them). */
static void trace(const dig_frame *fr, int n, const dig_geom *G,
                  const dig_refs *R, const joint_run *J) {
  const char *path = getenv("KIP_DIGITIZE_TRACE");
  FILE *fp = path ? fopen(path, "w") : NULL;
  if (!fp)
    return;
  fprintf(fp, "frame link reason nfull ncont npart nrej nbins resid_px lat_px "
              "weight joint_px var_fit var_noise blur vis angle sd joint_rad "
              "joint_out pivoted exposure_bias joint_share turned\n");
  for (int j = 0; j < n; j++)
    for (int k = 0; k < DIG_NLINKS; k++) {
      const dig_link_fit *f = &fr[j].fit[k];
      double rho = f->ac1 > 0 ? (f->ac1 < 0.8 ? f->ac1 : 0.8) : 0;
      double noise = fr[j].ev.noise;
      double vis = G->nfull[k] > 0 ? fmax(0, 1 - f->nfull / G->nfull[k]) : 0;
      fprintf(fp,
              "%d %d %d %d %d %d %d %d %.4g %.4g %.6g %.4g %.6g %.6g %.6g "
              "%.4g %.8g %.6g %.6g %d %d %.6g %.6g %.6g\n",
              j, k, f->reason, f->nfull, f->ncont, f->npart, f->nrej, f->nbins,
              f->resid, f->lat, f->weight, f->joint_dev,
              f->var * (1 + rho) / (1 - rho), f->var_noise * noise * noise,
              turn_rate(fr, n, j, k, J) * R->shutter, vis, f->angle,
              fr[j].link_sd[k],
              f->pivoted ? f->pivot_angle : joint_angle(f, J->med[k]),
              f->pivoted || joint_outlier(f, J->med[k], J->spread[k]),
              f->pivoted, exposure_bias(fr, n, j, k, R->shutter),
              f->joint_share, turned_by(f));
    }
  fclose(fp);
}

/* Refit link k's line through the point where the take's usual miss
 * (med, px) puts its joint: the principal axis of its cross-sections'
 * centres about that point.  Twice, since the point lies along the new
 * line's normal.  The direction's variance is the scatter about the new
 * line over the centres' spread about the pivot, and the pivot's own
 * (the take's spread of misses) over the lever; the noise's share shrinks
 * with the longer lever. */
static void pivot_to_joint(const dig_geom *G, int k, dig_link_fit *f,
                           double med, double spread) {
  const double W = f->mw, off = k == DIG_TORSO ? G->off : 0;
  const int m = f->nfull;
  if (!(W > 0) || m < 3)
    return;
  double cx = f->mx / W, cy = f->my / W;
  double Mcxx = f->mxx / W - cx * cx, Mcxy = f->mxy / W - cx * cy,
         Mcyy = f->myy / W - cy * cy;
  double lam_c = 0.5 * (Mcxx + Mcyy) +
                 sqrt(0.25 * (Mcxx - Mcyy) * (Mcxx - Mcyy) + Mcxy * Mcxy);
  double ux = f->line.ux, uy = f->line.uy, px = 0, py = 0, lmax = 0, lmin = 0;
  for (int it = 0; it < 2; it++) {
    px = f->ax + (med - off) * uy; /* A - (med - off) n, n = (-uy, ux) */
    py = f->ay - (med - off) * ux;
    double dx = cx - px, dy = cy - py;
    double Mxx = Mcxx + dx * dx, Mxy = Mcxy + dx * dy, Myy = Mcyy + dy * dy;
    double h = sqrt(0.25 * (Mxx - Myy) * (Mxx - Myy) + Mxy * Mxy);
    lmax = 0.5 * (Mxx + Myy) + h, lmin = fmax(0, 0.5 * (Mxx + Myy) - h);
    double th = 0.5 * atan2(2 * Mxy, Mxx - Myy), nx = cos(th), ny = sin(th);
    if (nx * ux + ny * uy < 0)
      nx = -nx, ny = -ny;
    ux = nx, uy = ny;
  }
  double lever = fabs((cx - px) * ux + (cy - py) * uy);
  if (!(lmax > 0) || !(lever > 1))
    return;
  f->pivot_angle = joint_angle(f, med);
  f->pivoted = 1;
  double var_fit = lmin / (lmax * (m - 1));
  double sp = isfinite(spread) ? spread : 0;
  f->var = var_fit + (sp / lever) * (sp / lever);
  f->var_noise *= lam_c / lmax;
  for (int e = 0; e < 2; e++) { /* the ends onto the new line */
    double t = (f->end[2 * e] - px) * ux + (f->end[2 * e + 1] - py) * uy;
    f->end[2 * e] = px + t * ux, f->end[2 * e + 1] = py + t * uy;
  }
  f->line.cx = px, f->line.cy = py, f->line.ux = ux, f->line.uy = uy;
  f->angle = atan2(uy, ux);
  f->joint_miss = -uy * (f->ax - px) + ux * (f->ay - py) + off;
  f->joint_dev = fabs(f->joint_miss);
}

/* Every other arm and torso line is turned toward its joint, about the
 * middle of the tape seen, by the share of the way that weighs the two
 * against each other.  The line says where the joint is, within its own
 * direction's sd (as fitted) times the lever L; the joint says where the
 * line passes, within its own lateral sd: JOINT_LATERAL_PX, the joint's
 * motion while the shutter was open (JOINT_BLUR times the link's turn
 * over the exposure times L) and, for the shoulder, placed rs along the
 * arm's line, the arm's sd times rs.  The line turns by v / (v + b^2),
 * v = sd^2 L^2 and b^2 the joint's variance, of the turn that would bring
 * its miss to the one expected (the arm's: where the take's fitted arm
 * lines put the bar, bar_misses; the torso's: the take's median miss),
 * and its direction's variance is the rest, 1 minus that share, of the
 * fitted line's.
 *
 * Why: a line whose tape is biased to one side (at a limb's edge beside a
 * brighter wall, partly covered, smeared) tilts about the tape and misses
 * its joint for it, and the joint knows nothing of that tape.  Over the
 * tuning scenes and seed 7's random ones (tests/calibrate_sd.sh's takes,
 * every link kept) the link direction's error is correlated with the turn
 * its miss implies (-0.62 and -0.69 for the arm, -0.56 and -0.50 for the
 * torso), on the held-out ones too (h_*: -0.76 and -0.62; seed 8's: -0.76
 * and -0.56); the legs' is not (under 0.06: the hip is placed only
 * roughly, drop_links says why).  JOINT_LATERAL_PX was fitted by least
 * squares on those tuning takes' phi, theta and psi, JOINT_BLUR by
 * maximum likelihood of the turned lines' errors at their variance, both
 * with the take's median miss expected of the arm too; the shoulder's
 * placement and the bar's were added after, by reason (the dim 32
 * frames/s held-out scene's theta z-scores' sd 1.82 without the first,
 * 1.42 with; bar_misses says what the second mended).  The
 * whole turn (a refit through the joint, as for the lines out of the
 * take's run below) is too much; one share for every line (0.45 for the
 * arm, 0.35 for the torso) is worse where the lines are long and precise
 * (the 1280x720 held-out scene's theta 0.077 degrees RMS, not 0.034).
 *
 * What it did (tests/bench_digitize.sh, tests/bench_sweep.sh; every
 * frame as valid as before, none a degree off): RMS over the valid frames
 * phi / theta / psi on the held-out bench scenes 0.055 / 0.103 / 0.089
 * degrees before, 0.030 / 0.077 / 0.072 now; seed 8's random scenes
 * 0.059 / 0.099 / 0.088 before, 0.038 / 0.080 / 0.079 now; seed 9's
 * (in no fit) 0.065 / 0.119 / 0.105 before, 0.037 / 0.093 / 0.090 now;
 * the tuning scenes 0.043 / 0.075 / 0.067 before, 0.032 / 0.064 / 0.060
 * now.  The miss (joint_miss) stays the fitted one, and --max-sd judges
 * the line as fitted (fitted_var): the gates judge what was measured. */

/* Turn f's line by da about its point at anchor coordinate lever. */
static void turn_link(dig_link_fit *f, double lever, double da) {
  double ux = f->line.ux, uy = f->line.uy;
  double t0 = ux * (f->line.cx - f->ax) + uy * (f->line.cy - f->ay);
  double px = f->line.cx + (lever - t0) * ux,
         py = f->line.cy + (lever - t0) * uy;
  double c = cos(da), s = sin(da);
  double vx = c * ux - s * uy, vy = s * ux + c * uy;
  for (int e = 0; e < 2; e++) { /* the ends onto the turned line */
    double t = (f->end[2 * e] - px) * ux + (f->end[2 * e + 1] - py) * uy;
    f->end[2 * e] = px + t * vx, f->end[2 * e + 1] = py + t * vy;
  }
  f->line.cx = px, f->line.cy = py, f->line.ux = vx, f->line.uy = vy;
  f->angle = atan2(vy, vx);
}

/* Where the take's arm lines put the bar, as a miss: the least-squares
 * fit over the fitted arm lines of miss = m0 + n . d (n the line's
 * normal), which is what the lines say of the bar's position.  The bar
 * found once for the take (the common point of its tapes' strokes, before
 * any chain was fitted) may lie a fraction of a pixel from where the
 * fitted lines put it, and
 * a line's miss of it then changes with the arm's direction: on a
 * 320x240 random scene (seed 9's sixth) arm lines pointing 30-80 degrees
 * were turned by -0.3 degrees for it, and phi's RMS rose from 0.15 to
 * 0.26 degrees against the take's median miss (0.08 against this).
 * 0 (and m zeros) when too few lines tell. */
static int bar_misses(const dig_frame *fr, int n, double *m) {
  /* GSL's default handler aborts; every GSL status is checked here */
  gsl_set_error_handler_off();
  m[0] = m[1] = m[2] = 0;
  int used = 0;
  for (int j = 0; j < n; j++)
    used += fr[j].fit[DIG_ARM].reason == DIG_OK && !fr[j].fit[DIG_ARM].pivoted;
  if (used < 10)
    return 0;
  gsl_matrix *X = gsl_matrix_alloc((size_t)used, 3);
  gsl_vector *y = gsl_vector_alloc((size_t)used);
  gsl_vector *c = gsl_vector_alloc(3);
  gsl_matrix *cov = gsl_matrix_alloc(3, 3);
  gsl_multifit_linear_workspace *w = gsl_multifit_linear_alloc((size_t)used, 3);
  int ok = X && y && c && cov && w;
  for (int j = 0, i = 0; ok && j < n; j++) {
    const dig_link_fit *f = &fr[j].fit[DIG_ARM];
    if (f->reason != DIG_OK || f->pivoted)
      continue;
    gsl_matrix_set(X, (size_t)i, 0, 1);
    gsl_matrix_set(X, (size_t)i, 1, -f->line.uy); /* the normal */
    gsl_matrix_set(X, (size_t)i, 2, f->line.ux);
    gsl_vector_set(y, (size_t)i++, f->joint_miss);
  }
  double chisq;
  /* a take whose arm hardly turns says nothing of the bar's offset */
  size_t rank = 0;
  ok = ok && !gsl_multifit_linear_tsvd(X, y, 1e-6, c, cov, &chisq, &rank, w) &&
       rank == 3;
  for (int i = 0; ok && i < 3; i++)
    m[i] = gsl_vector_get(c, (size_t)i);
  gsl_multifit_linear_free(w);
  gsl_matrix_free(cov);
  gsl_vector_free(c);
  gsl_vector_free(y);
  gsl_matrix_free(X);
  return ok;
}

/* Is the median of miss2[i] / (rest[i] + b^2), i < m, above the
 * chi-square median of one degree of freedom?  (q: m doubles of room.) */
static int chi2_median_above(const double *miss2, const double *rest, double *q,
                             int m, double b) {
  for (int i = 0; i < m; i++)
    q[i] = miss2[i] / (rest[i] + b * b);
  qsort(q, (size_t)m, sizeof *q, cmp_double);
  return q[m / 2] > CHI2_1_MEDIAN;
}

/* The miss of its joint expected of link k's line f: the arm's where the
 * take's fitted arm lines put the bar (bar, when bar_misses fitted it),
 * the torso's the take's median. */
static double expected_miss(const dig_link_fit *f, int k, const double *bar,
                            int bar_fitted, const joint_run *J) {
  return k == DIG_ARM && bar_fitted
             ? bar[0] - f->line.uy * bar[1] + f->line.ux * bar[2]
             : J->med[k];
}

/* What weighs frame j's fitted line of link k against its joint, px^2 at
 * the joint, but for the joint's own lateral variance: the line's (its
 * direction's variance times the lever squared) in *line_var, the joint's
 * motion in the exposure and, for the shoulder, its placement along the
 * arm's line in *joint_var.  0 where the line is not turned. */
static int turn_terms(const dig_frame *fr, int n, int j, int k,
                      const dig_geom *G, const dig_refs *R, const joint_run *J,
                      double *line_var, double *joint_var) {
  const dig_link_fit *f = &fr[j].fit[k];
  double lever = lever_of(f), sd = fr[j].link_sd[k];
  if (!(JOINT_LATERAL_PX[k] > 0) || f->reason != DIG_OK || f->pivoted ||
      !(lever > 1) || !(sd > 0))
    return 0;
  double smear = JOINT_BLUR[k] * turn_rate(fr, n, j, k, J) * R->shutter * lever;
  /* the shoulder is where the arm's line puts it, rs along it; an arm the
   * chain's last judgement left out (too little of its tape, merged,
   * ambiguous) has no sd to say how well, and the torso is not turned
   * toward it */
  double placed = k == DIG_TORSO ? fr[j].link_sd[DIG_ARM] * G->rs : 0;
  if (!(placed >= 0))
    return 0;
  *line_var = sd * sd * lever * lever;
  *joint_var = smear * smear + placed * placed;
  return 1;
}

/* The bar's lateral sd as the take's arm lines show it, px: JOINT_LATERAL_PX
 * or, where their misses of it (about what bar_misses expects) scatter
 * more than the lines' own sds and that say, the sd b at which the median
 * of miss^2 / (line's + b^2 + the joint's motion) is the chi-square median
 * of one degree of freedom, 0.455.
 *
 * Why: the misses then hold a lateral bias of the lines that no line's sd
 * counts, and the turn would make it an angle.  A tape nearly as wide as
 * a slim limb leaves a body strip of a pixel or two beside it; the
 * top-hat's opening under the tape then takes the nearer strip's level on
 * each side (66-74 grey levels across one tape), the tape's weight tilts,
 * and its cross-sections' centres move sideways by 0.1-0.3 px, by amounts
 * that change with the limb's direction.  (That is part of it only: a
 * constant baseline under each cross-section took phi's RMS on the scene
 * below from 0.18 to 0.15 degrees.)  On tests/bench_sweep.sh's seed-9
 * second scene at three quarters of its body width (width_scale=0.75,
 * 1280x720, a 13 px tape on one arm tape) the arm's fitted lines missed
 * the true bar by 0.2-0.6 px, the sign and size by direction, where
 * JOINT_LATERAL_PX trusts the bar to 0.041 px: in frame 150 the fitted
 * line was 0.03 degrees off and the turn made it 0.25.  b is 0.47 px
 * there, and phi's z-scores' sd fell from 8.4 to 1.4 (theta's from 3.8 to
 * 1.2).  Over the random scenes of seeds 8, 9 and 10 as drawn, phi's fell
 * from 0.97 / 0.88 / 1.28 to 0.97 / 0.87 / 1.04, and at three quarters of
 * their body widths from 2.05 / 3.53 / 2.11 to 1.23 / 1.14 / 1.54.  The
 * price is RMS where the turn took out more error than the sd said: seed
 * 10's phi rose from 0.064 to 0.088 degrees (its sixth scene's from 0.057
 * to 0.083, the fitted lines' being 0.185).  The bench scenes
 * (tests/bench_digitize.sh, the takes the error model was fitted on and
 * the held-out ones) and the sample takes keep 0.041, and their figures.
 * Since a cross-section's pixels weigh by the share of each the tape
 * covers (chain.c, bin_pixels) the lines lean far less: seed 10's phi is
 * 0.061 degrees, its sixth scene's 0.041 at a b of 0.045 px, and on
 * bodies three quarters as wide phi's z-scores' sd is 1.11 / 0.94 / 1.24
 * (seeds 8, 9, 10).  The torso's, measured the same way, changed theta's
 * z-scores by a hundredth and put more frames a degree off: it is left as
 * fitted. */
static double take_bar_lateral(const dig_frame *fr, int n, const dig_geom *G,
                               const dig_refs *R, const joint_run *J,
                               const double *bar, int bar_fitted) {
  const int k = DIG_ARM;
  const double b0 = JOINT_LATERAL_PX[k];
  double *miss2 = malloc(sizeof *miss2 * 3 * (size_t)(n > 0 ? n : 1));
  if (!miss2)
    return b0; /* out of memory: the error model's fitted value */
  double *rest = miss2 + n, *q = rest + n;
  int m = 0;
  for (int j = 0; j < n; j++) {
    double lv, jv;
    if (!turn_terms(fr, n, j, k, G, R, J, &lv, &jv))
      continue;
    const dig_link_fit *f = &fr[j].fit[k];
    double e = f->joint_miss - expected_miss(f, k, bar, bar_fitted, J);
    miss2[m] = e * e, rest[m++] = lv + jv;
  }
  double b = b0; /* (a median of fewer than 20 lines says little) */
  if (m >= 20 && chi2_median_above(miss2, rest, q, m, b0)) {
    double lo = b0, hi = 20 * (1 + b0);
    for (int it = 0; it < 50; it++) {
      b = 0.5 * (lo + hi);
      if (chi2_median_above(miss2, rest, q, m, b))
        lo = b;
      else
        hi = b;
    }
  }
  free(miss2);
  return b;
}

/* From the fitted lines' sds (angle_sds before): how many it turned;
 * *bar_px the bar's lateral sd it weighed the arm's lines against. */
static int turn_toward_joints(dig_frame *fr, int n, const dig_geom *G,
                              const dig_refs *R, const joint_run *J,
                              double *bar_px) {
  int turned = 0;
  double bar[3];
  int bar_fitted = bar_misses(fr, n, bar);
  double lateral[DIG_NLINKS];
  for (int k = 0; k < DIG_NLINKS; k++)
    lateral[k] = JOINT_LATERAL_PX[k];
  lateral[DIG_ARM] = take_bar_lateral(fr, n, G, R, J, bar, bar_fitted);
  *bar_px = lateral[DIG_ARM];
  for (int j = 0; j < n; j++)
    for (int k = 0; k < DIG_NLINKS; k++) {
      double lv, jv, B = lateral[k];
      if (!turn_terms(fr, n, j, k, G, R, J, &lv, &jv))
        continue;
      dig_link_fit *f = &fr[j].fit[k];
      f->joint_share = lv / (lv + B * B + jv);
      /* the miss grows by the turn times the lever (the joint lies a
       * lever behind the turn's centre) */
      f->joint_expected = expected_miss(f, k, bar, bar_fitted, J);
      turn_link(f, lever_of(f), turned_by(f));
      turned++;
    }
  return turned;
}

/* An arm or torso line off its joint as the take's other frames are not,
 * within the gate of drop_links, is refitted through it (pivot_to_joint):
 * where the arm in front covers the torso tape at a slant, what is left
 * of the tape leans, and the fit turns with it at a small scatter (the
 * 1280x720 tuning scene: torso lines 1.4-1.7 px off their shoulder where
 * the take's spread is 0.1 px, a degree off the truth, at a fitted sd of
 * 0.07 degrees); the joint, placed by the link before, is where the line
 * must pass.  How many it refitted. */
static int pivot_links(dig_frame *fr, int n, const dig_geom *G,
                       const joint_run *J, double max_sd) {
  int pivoted = 0;
  for (int j = 0; j < n; j++)
    for (int k = 0; k < DIG_LEGS; k++) {
      dig_link_fit *f = &fr[j].fit[k];
      if (f->reason != DIG_OK || !joint_outlier(f, J->med[k], J->spread[k]) ||
          joint_angle(f, J->med[k]) > 2 * max_sd)
        continue;
      pivot_to_joint(G, k, f, J->med[k], J->spread[k]);
      pivoted += f->pivoted;
    }
  return pivoted;
}

/* Link k's variance as fitted: before turn_toward_joints took its share
 * of it.  --max-sd judges the fitted line (a turned line rests on its
 * joint as much as on its tape, and on the 32 frames/s scenes, where the
 * joint itself is blurred, lines too imprecise to report as fitted were a
 * degree off as turned, at reported sds of 0.2-0.3 degrees). */
static double fitted_var(const dig_frame *f, int k) {
  return f->fit[k].fitted_var;
}

/* One pass of the gates below over every fitted link; how many it left
 * out. */
static int drop_links(dig_frame *fr, int n, const joint_run *J, double max_sd) {
  int dropped = 0;
  for (int j = 0; j < n; j++)
    for (int k = 0; k < DIG_NLINKS; k++) {
      dig_link_fit *f = &fr[j].fit[k];
      if (f->reason != DIG_OK)
        continue;
      if (k != DIG_LEGS && joint_angle(f, J->med[k]) > 2 * max_sd &&
          joint_outlier(f, J->med[k], J->spread[k])) {
        /* off its joint, as the take's other frames are not */
        f->reason = DIG_AMBIGUOUS;
        dropped++;
      } else if (fitted_var(&fr[j], k) > max_sd * max_sd) {
        f->reason = DIG_HIDDEN;
        f->sd_dropped = 1;
        dropped++;
      }
    }
  return dropped;
}

/* An angle is the difference of two link directions, each within max_sd:
 * its own sd may still be up to sqrt(2) max_sd, at which an error of a
 * degree is a 1.4-sd event (one in six).  Such an angle is not reported
 * either (reason 1: too blurred or faint to measure within max_sd), its
 * links are (an angle from a link given by hand is kept: the user
 * measured it so); nor is one whose reported sd exceeds max_sd (the
 * arm's, where its line disagrees with a bar weighed loosely,
 * take_bar_lateral: phi 1.3 degrees off at a reported 0.65 on the slim
 * seed-9 scene there, valid before).  On the bench scenes
 * (tests/bench_digitize.sh, five seeds, at --max-sd 0.5 and the error model of
 * then) this left out none of the angles of nine scenes, 0.1-0.3 % of the
 * visible frames' on the noisy one, 1.3 % on the 32 frames/s, 0.9-exposure one
 * (with its one frame of 335 valid a degree off: theta 1.07 degrees at a
 * reported sd of 0.58) and 0.9-4.7 % on the dim 32 frames/s one. */
static void drop_angles(dig_frame *fr, int n, double max_sd) {
  for (int j = 0; j < n; j++)
    for (int a = 0; a < 3; a++) {
      dig_frame *f = &fr[j];
      int l0 = dig_angle_link(a, 0), l1 = dig_angle_link(a, 1);
      if (isnan(f->angle[a]) || f->fit[l0].reason != DIG_OK ||
          f->fit[l1].reason != DIG_OK)
        continue;
      /* as fitted (fitted_var) */
      double v = f->sd[a] * f->sd[a] + fitted_var(f, l0) -
                 f->link_sd[l0] * f->link_sd[l0];
      if (l1 != l0)
        v += fitted_var(f, l1) - f->link_sd[l1] * f->link_sd[l1];
      if (!(v > max_sd * max_sd) && !(f->sd[a] > max_sd))
        continue;
      f->angle[a] = f->sd[a] = NAN;
      f->angle_reason[a] = DIG_HIDDEN;
    }
}

int dig_uncertainty(dig_frame *fr, int n, const dig_geom *G, const dig_refs *R,
                    double floor_sd, double max_sd, double *bar_px) {
  joint_run J;
  for (int k = 0; k < DIG_NLINKS; k++)
    typical_miss(fr, n, k, &J.med[k], &J.spread[k]);
  for (int k = 0; k < DIG_NLINKS; k++)
    J.turn[k] = take_turn(fr, n, k);
  if (pivot_links(fr, n, G, &J, max_sd))
    dig_angles(fr, n, R);
  angle_sds(fr, n, G, R, &J, floor_sd);
  *bar_px = JOINT_LATERAL_PX[DIG_ARM];
  if (turn_toward_joints(fr, n, G, R, &J, bar_px)) {
    dig_angles(fr, n, R);
    angle_sds(fr, n, G, R, &J, floor_sd);
  }
  /* A link measured no better than max_sd is not reported: a gap that
   * says why, not a value that poisons the later stages.  One pass: the
   * legs' being found (legs_out) is the fit's, which no gate changes, and
   * the take's run of joint misses is its fitted frames' before any gate. */
  int dropped = drop_links(fr, n, &J, max_sd);
  if (dropped) {
    dig_angles(fr, n, R);
    angle_sds(fr, n, G, R, &J, floor_sd);
  }
  drop_angles(fr, n, max_sd);
  trace(fr, n, G, R, &J);
  return dropped;
}
