/* kip-digitize's smear per frame (digitize/smear.c), which the review
 * window gives as the reason a link may be missing: an arm turning about
 * the bar at a known rate, its line placed in most frames.
 *
 *   - a frame between two placed ones smears by the tape middle's motion
 *     per frame times the shutter's open fraction: r w s (r its distance
 *     from the bar, w the turn per frame, s the shutter), to the chord's
 *     2 sin(w / 2) / w;
 *   - a frame the link was lost in takes the chord across the gap, per
 *     frame; a gap longer than MAX_GAP frames is not bridged (NaN), nor is
 *     the first frame (nothing before it), nor one kip-ingest flagged;
 *   - the take's 90th percentile is the per-frame values'. */
#include "../digitize/quantile.c"
#include "../digitize/smear.c"

#include "kip_test.h"

#include <string.h>

enum { N = 40 };
static const double BX = 160, BY = 120, TURN = 0.04, SHUTTER = 0.6;

/* Frame j's arm line, pointing at angle TURN j from the bar. */
static void place_arm(dig_frame *f, int j) {
  dig_link_fit *g = &f->fit[DIG_ARM];
  g->reason = DIG_OK;
  g->ax = BX, g->ay = BY;
  g->line.ux = cos(TURN * j), g->line.uy = sin(TURN * j);
  g->line.cx = BX + 30 * g->line.ux, g->line.cy = BY + 30 * g->line.uy;
}

static void test_smear_per_frame(void) {
  static dig_frame fr[N];
  memset(fr, 0, sizeof fr);
  dig_geom G;
  memset(&G, 0, sizeof G);
  G.bx = BX, G.by = BY;
  G.e0[DIG_ARM] = 20, G.e1[DIG_ARM] = 80; /* the middle 50 px out */
  for (int j = 0; j < N; j++) {
    place_arm(&fr[j], j);
    for (int k = DIG_TORSO; k < DIG_NLINKS; k++)
      fr[j].fit[k].reason = DIG_HIDDEN;
  }
  fr[10].fit[DIG_ARM].reason = fr[11].fit[DIG_ARM].reason = DIG_HIDDEN;
  for (int j = 20; j < 28; j++) /* 8 frames lost: past MAX_GAP */
    fr[j].fit[DIG_ARM].reason = DIG_HIDDEN;
  fr[33].flagged = 1;
  dig_smear s;
  CHECK(dig_smear_summary(fr, N, &G, SHUTTER, &s) == KIP_OK, "summary");
  double one = 50 * 2 * sin(TURN / 2) * SHUTTER;         /* one frame's */
  double gap = 50 * 2 * sin(3 * TURN / 2) / 3 * SHUTTER; /* 9 to 12 */
  CHECK(isnan(fr[0].smear_px[DIG_ARM]), "frame 0: %g", fr[0].smear_px[0]);
  CHECK_CLOSE(fr[5].smear_px[DIG_ARM], one, 1e-9);
  for (int j = 10; j <= 12; j++)
    CHECK_CLOSE(fr[j].smear_px[DIG_ARM], gap, 1e-9);
  CHECK(gap < one, "a chord is shorter than the arc");
  for (int j = 20; j <= 28; j++)
    CHECK(isnan(fr[j].smear_px[DIG_ARM]), "frame %d, beyond a long gap: %g", j,
          fr[j].smear_px[DIG_ARM]);
  CHECK_CLOSE(fr[29].smear_px[DIG_ARM], one, 1e-9);
  CHECK(isnan(fr[33].smear_px[DIG_ARM]), "flagged frame: %g",
        fr[33].smear_px[DIG_ARM]);
  /* 32 to 34, past the flagged frame: the chord over two, per frame */
  CHECK_CLOSE(fr[34].smear_px[DIG_ARM], 50 * sin(TURN) * SHUTTER, 1e-9);
  CHECK(isnan(fr[5].smear_px[DIG_TORSO]), "a link never placed: %g",
        fr[5].smear_px[DIG_TORSO]);
  CHECK_CLOSE(s.p90_px[DIG_ARM], one, 1e-9);
  CHECK(s.lost[DIG_ARM] == 10 && s.frames[DIG_ARM] == N - 1,
        "lost %d of %d frames", s.lost[DIG_ARM], s.frames[DIG_ARM]);
}

int main(void) {
  KIP_RUN(test_smear_per_frame);
  KIP_TEST_EXIT();
}
