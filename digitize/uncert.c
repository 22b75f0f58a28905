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

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

/* The error model's weights, fitted by maximum likelihood to the link
 * direction errors of the tuning scenes (tests/scenes/t_*, two seeds
 * each; tests/calibrate_sd.sh): the weight on the noise's share of the
 * fit; per link, the weight on the fit's residual scatter and a floor (the
 * arm's tapes are never covered, the torso's often in part by the arm in front,
 * the legs' is the longest); shared again, the weights on the angle turned
 * while the shutter is open, on the share of the tape not seen, and on the
 * line's distance from its joint per cross-section. */
static const double K_NOISE = 0.5138;
static const double K_RESID[DIG_NLINKS] = {1.138, 1.673, 1.327};
static const double FLOOR[DIG_NLINKS] = {1.214e-4, 4.333e-4, 1.955e-4};
static const double K_BLUR = 1.983e-3;
static const double K_VIS = 2.167e-3;
static const double K_JOINT = 4.188e-3;

/* The link's direction turned per frame, from its neighbours' fits. */
static double turn_rate(const dig_frame *fr, int n, int j, int k) {
  int a = -1, b = -1;
  for (int d = 1; d <= 2 && a < 0; d++)
    if (j - d >= 0 && dig_usable(&fr[j - d].fit[k]))
      a = j - d;
  for (int d = 1; d <= 2 && b < 0; d++)
    if (j + d < n && dig_usable(&fr[j + d].fit[k]))
      b = j + d;
  if (a < 0 && b < 0)
    return 0;
  if (a < 0)
    a = j;
  if (b < 0)
    b = j;
  if (a == b)
    return 0;
  double da = remainder(fr[b].fit[k].angle - fr[a].fit[k].angle, 2 * M_PI);
  return fabs(da) / (b - a);
}

static double link_var(const dig_frame *fr, int n, int j, int k,
                       const dig_geom *G, const dig_refs *R, double floor_sd) {
  const dig_link_fit *f = &fr[j].fit[k];
  double rho = f->ac1 > 0 ? (f->ac1 < 0.8 ? f->ac1 : 0.8) : 0;
  double v_fit = f->var * (1 + rho) / (1 - rho);
  double noise = fr[j].ev.noise;
  double v_noise = f->var_noise * noise * noise;
  double blur = turn_rate(fr, n, j, k) * R->shutter;
  double vis = G->nfull[k] > 0 ? fmax(0, 1 - f->nfull / G->nfull[k]) : 0;
  double joint = f->joint_dev / (f->nfull > 1 ? f->nfull : 1);
  double fl = fmax(FLOOR[k], floor_sd);
  return K_NOISE * K_NOISE * v_noise + K_RESID[k] * K_RESID[k] * v_fit +
         K_BLUR * K_BLUR * blur * blur + K_VIS * K_VIS * vis * vis +
         K_JOINT * K_JOINT * joint * joint + fl * fl;
}

static void angle_sds(dig_frame *fr, int n, const dig_geom *G,
                      const dig_refs *R, double floor_sd) {
  for (int j = 0; j < n; j++) {
    dig_frame *f = &fr[j];
    double v[DIG_NLINKS];
    for (int k = 0; k < DIG_NLINKS; k++) {
      const dig_link_fit *g = &f->fit[k];
      double fl = fmax(FLOOR[k], floor_sd);
      if (g->reason == DIG_OK)
        v[k] = link_var(fr, n, j, k, G, R, floor_sd);
      else if (dig_usable(g)) /* by hand: the clicks' precision */
        v[k] = fmax(g->manual_sd * g->manual_sd, fl * fl);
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

/* KIP_DIGITIZE_TRACE=FILE: every frame's links, what the fit found and the
 * error model's terms, one line each (tests/calibrate_sd.sh fits the
 * model's weights to them; a person debugging reads them). */
static void trace(const dig_frame *fr, int n, const dig_geom *G,
                  const dig_refs *R) {
  const char *path = getenv("KIP_DIGITIZE_TRACE");
  FILE *fp = path ? fopen(path, "w") : NULL;
  if (!fp)
    return;
  fprintf(fp, "frame link reason nfull ncont npart nrej nbins resid_px lat_px "
              "weight joint_px var_fit var_noise blur vis angle sd\n");
  for (int j = 0; j < n; j++)
    for (int k = 0; k < DIG_NLINKS; k++) {
      const dig_link_fit *f = &fr[j].fit[k];
      double rho = f->ac1 > 0 ? (f->ac1 < 0.8 ? f->ac1 : 0.8) : 0;
      double noise = fr[j].ev.noise;
      double vis = G->nfull[k] > 0 ? fmax(0, 1 - f->nfull / G->nfull[k]) : 0;
      fprintf(fp,
              "%d %d %d %d %d %d %d %d %.4g %.4g %.6g %.4g %.6g %.6g %.6g "
              "%.4g %.8g %.6g\n",
              j, k, f->reason, f->nfull, f->ncont, f->npart, f->nrej, f->nbins,
              f->resid, f->lat, f->weight, f->joint_dev,
              f->var * (1 + rho) / (1 - rho), f->var_noise * noise * noise,
              turn_rate(fr, n, j, k) * R->shutter, vis, f->angle,
              fr[j].link_sd[k]);
    }
  fclose(fp);
}

int dig_uncertainty(dig_frame *fr, int n, const dig_geom *G, const dig_refs *R,
                    double floor_sd, double max_sd) {
  angle_sds(fr, n, G, R, floor_sd);
  /* A link measured no better than max_sd is not reported: a gap that
   * says why, not a value that poisons the later stages. */
  int dropped = 0;
  for (int j = 0; j < n; j++)
    for (int k = 0; k < DIG_NLINKS; k++)
      if (fr[j].fit[k].reason == DIG_OK && fr[j].link_sd[k] > max_sd) {
        fr[j].fit[k].reason = DIG_HIDDEN;
        dropped++;
      }
  if (dropped) {
    dig_angles(fr, n, R);
    angle_sds(fr, n, G, R, floor_sd);
  }
  trace(fr, n, G, R);
  return dropped;
}
