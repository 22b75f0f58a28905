/* kip-digitize's still background (digitize/vertical.c) in two steps: the
 * middle pair of the first m frames (dig_median_pair), then the last frame
 * clamped between them (dig_median_last), must be the median of all m + 1
 * as the one-step sort gives it (median_image), pixel for pixel: on
 * seeded random frames of sizes around the sort's 64-pixel lanes, with
 * few grey levels (ties) and many, for m = 2, 4, 10 (the take's eleven
 * stills). */
#include "../digitize/vertical.c"

#include "kip_test.h"

static unsigned long long rng = 0x9E3779B97F4A7C15ULL;
static unsigned next(void) {
  rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
  return (unsigned)(rng >> 32);
}

static void test_two_steps_as_one(void) {
  static const int sizes[][2] = {{1, 1}, {7, 9}, {64, 1}, {65, 3}, {320, 24}};
  static const int ms[] = {2, 4, 10};
  int cases = 0, bad = 0, differ = 0;
  for (size_t s = 0; s < sizeof sizes / sizeof *sizes; s++)
    for (size_t q = 0; q < sizeof ms / sizeof *ms; q++)
      for (int levels = 3; levels <= 256; levels += 253) {
        int w = sizes[s][0], h = sizes[s][1], m = ms[q];
        size_t n = (size_t)w * h;
        kip_frame f[11], *fp[11];
        for (int k = 0; k <= m; k++) {
          kip_frame_alloc(&f[k], w, h);
          for (size_t i = 0; i < n; i++)
            f[k].px[i] = (unsigned char)(next() % (unsigned)levels);
          fp[k] = &f[k];
        }
        float *one = malloc(sizeof *one * n), *two = malloc(sizeof *two * n);
        unsigned char *lo = malloc(n), *hi = malloc(n);
        median_image(fp, m + 1, one, w, h);
        dig_median_pair(fp, m, lo, hi);
        dig_median_last(lo, hi, fp[m]->px, two, n);
        bad += memcmp(one, two, sizeof *one * n) != 0;
        for (size_t i = 0; i < n; i++)
          differ += one[i] != f[m].px[i]; /* not just the last frame */
        cases++;
        free(one), free(two), free(lo), free(hi);
        for (int k = 0; k <= m; k++)
          kip_frame_free(&f[k]);
      }
  CHECK(bad == 0, "%d of %d cases: not the median of all the frames", bad,
        cases);
  CHECK(differ > 0, "the median differs from the last frame somewhere");
}

int main(void) {
  KIP_RUN(test_two_steps_as_one);
  KIP_TEST_EXIT();
}
