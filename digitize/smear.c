/* How far each tape smears while the shutter is open, from the fitted
 * tapes' own motion, so that a take losing frames to motion blur says so
 * (and what to film differently) instead of only leaving gaps.
 *
 * A tape lost to blur is not measured in the frame it is lost in, so its
 * smear there comes from the frames on either side that placed its line:
 * the middle of the tape (the learned extent along the line from its
 * joint) moves from one to the other, and the part of that motion one
 * exposure covers is its smear.  Over a gap the chord underestimates the
 * motion of a turning tape; gaps longer than MAX_GAP frames are not
 * bridged at all (the tape may have turned back).  Where the fastest
 * frames are the ones lost, the percentile is a lower bound.  Against
 * kip-synth's truth (--visibility's smear_*, tests/cli/film_smear.sh):
 * on the sample scene, which loses next to no frame, within 4 % of the
 * truth's 90th percentile per link; on the 32 frames/s one with the
 * shutter open 0.9, 78-100 % of it. */
#include "digitize.h"

#include "kip_error.h"

#include <math.h>
#include <stdlib.h>

enum { MAX_GAP = 6 };

/* A line was placed for the link (its sd may have dropped it since). */
static int placed(const dig_link_fit *f) {
  return f->reason == DIG_OK || (f->reason == DIG_HIDDEN && f->sd_dropped);
}

/* The middle of link k's tape in a frame that placed its line, px. */
static void tape_middle(const dig_geom *G, int k, const dig_link_fit *f,
                        double *x, double *y) {
  const dig_line *L = &f->line;
  double t = L->ux * (f->ax - L->cx) + L->uy * (f->ay - L->cy);
  double s = t + 0.5 * (G->e0[k] + G->e1[k]);
  *x = L->cx + s * L->ux;
  *y = L->cy + s * L->uy;
}

int dig_smear_summary(dig_frame *fr, int n, const dig_geom *G, double shutter,
                      dig_smear *s) {
  double *v = malloc(sizeof *v * (size_t)(n > 0 ? n : 1));
  if (!v)
    return KIP_ESYSTEM;
  for (int k = 0; k < DIG_NLINKS; k++) {
    int m = 0, last = -1;
    double lx = 0, ly = 0;
    s->lost[k] = s->frames[k] = 0;
    for (int j = 0; j < n; j++)
      fr[j].smear_px[k] = NAN;
    for (int j = 0; j < n; j++) {
      if (fr[j].flagged)
        continue;
      s->frames[k]++;
      const dig_link_fit *f = &fr[j].fit[k];
      s->lost[k] += !dig_usable(f);
      if (!placed(f))
        continue;
      double x, y;
      tape_middle(G, k, f, &x, &y);
      int gap = j - last;
      if (last >= 0 && gap <= MAX_GAP) {
        /* the chord's motion per frame, for every frame it spans */
        double per_frame = hypot(x - lx, y - ly) / gap;
        for (int i = 1; i <= gap; i++) {
          v[m++] = per_frame * shutter;
          if (!fr[last + i].flagged)
            fr[last + i].smear_px[k] = per_frame * shutter;
        }
      }
      last = j, lx = x, ly = y;
    }
    s->p90_px[k] = m >= 5 ? dig_quantile(v, m, 0.9) : NAN; /* else too few */
  }
  free(v);
  return KIP_OK;
}
