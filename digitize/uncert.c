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

/* The error model's weights (tests/calibrate_sd.sh). */
static const double K_FIT = 1.0;   /* on the fit's own sd */
static const double K_BLUR = 0.05; /* on the angle turned while open */
static const double K_VIS = 0.0;   /* rad per unit of tape not seen */
static const double FLOOR = 2e-4;  /* rad */

/* The link's direction turned per frame, from its neighbours' fits. */
static double turn_rate(const dig_frame *fr, int n, int j, int k) {
  int a = -1, b = -1;
  for (int d = 1; d <= 2 && a < 0; d++)
    if (j - d >= 0 && fr[j - d].fit[k].reason == DIG_OK)
      a = j - d;
  for (int d = 1; d <= 2 && b < 0; d++)
    if (j + d < n && fr[j + d].fit[k].reason == DIG_OK)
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
  double blur = turn_rate(fr, n, j, k) * R->shutter;
  double vis = G->nfull[k] > 0 ? fmax(0, 1 - f->nfull / G->nfull[k]) : 0;
  double fl = fmax(FLOOR, floor_sd);
  return K_FIT * K_FIT * v_fit + K_BLUR * K_BLUR * blur * blur +
         K_VIS * K_VIS * vis * vis + fl * fl;
}

void dig_uncertainty(dig_frame *fr, int n, const dig_geom *G, const dig_refs *R,
                     double floor_sd) {
  for (int j = 0; j < n; j++) {
    dig_frame *f = &fr[j];
    double v[DIG_NLINKS];
    for (int k = 0; k < DIG_NLINKS; k++) {
      int ok = f->fit[k].reason == DIG_OK;
      v[k] = ok ? link_var(fr, n, j, k, G, R, floor_sd) : NAN;
      if (f->fit[k].reason == DIG_MANUAL)
        v[k] = f->link_sd[k] * f->link_sd[k];
      f->link_sd[k] = sqrt(v[k]);
    }
    double vv = R->vsd * R->vsd;
    f->sd[0] = isnan(f->angle[0]) ? NAN : sqrt(v[DIG_ARM] + vv);
    f->sd[1] = isnan(f->angle[1]) ? NAN : sqrt(v[DIG_ARM] + v[DIG_TORSO]);
    f->sd[2] = isnan(f->angle[2]) ? NAN : sqrt(v[DIG_TORSO] + v[DIG_LEGS]);
  }
}
