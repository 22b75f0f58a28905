/* kip-digitize's top-hat (digitize/tophat.c) against OpenCV's
 * (kip_video_tophat: morphologyEx, MORPH_TOPHAT, a rectangular element),
 * byte for byte:
 *
 *   - seeded random frames (dark speckle, bright strokes, the full range
 *     of grey) of sizes from 1 x 1 to 320 x 240 and odd widths, with
 *     elements from 1 to larger than the frame (the 5 of the sample take,
 *     the doubling windows, both at once), one work space reused across
 *     sizes as kip-digitize reuses it;
 *   - the first frames of the sample take, data/kipup.take.avi, with the
 *     element its tapes' width gives (5) and twice that. */
#include "../digitize/tophat.c"

#include "kip_test.h"

static unsigned long long rng = 0x9E3779B97F4A7C15ULL;
static unsigned next(void) {
  rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
  return (unsigned)(rng >> 32);
}

static void random_frame(kip_frame *f) {
  int n = f->w * f->h;
  for (int i = 0; i < n; i++) {
    unsigned r = next();
    f->px[i] = r % 5 == 0 ? (unsigned char)(r >> 8)
                          : (unsigned char)(60 + (r >> 8) % 9);
  }
  for (int s = 0; s < 4; s++) { /* strokes a few pixels wide */
    int y0 = (int)(next() % (unsigned)f->h),
        x0 = (int)(next() % (unsigned)f->w);
    for (int y = y0; y < f->h && y < y0 + 3; y++)
      for (int x = x0; x < f->w && x < x0 + 30; x++)
        f->px[y * f->w + x] = (unsigned char)(200 + next() % 56);
  }
}

/* Are ours and OpenCV's the same for f and k? */
static int same_as_opencv(const kip_frame *f, int k, dig_tophat_work *wk) {
  size_t n = (size_t)f->w * f->h;
  unsigned char *a = malloc(n), *b = malloc(n);
  int same = a && b && dig_tophat(f, k, a, wk) == KIP_OK &&
             kip_video_tophat(f, k, b) == KIP_OK && memcmp(a, b, n) == 0;
  free(a), free(b);
  return same;
}

static void test_random_frames(void) {
  static const int sizes[][2] = {{1, 1},   {2, 7},     {7, 2},
                                 {17, 9},  {31, 33},   {64, 64},
                                 {100, 3}, {333, 101}, {320, 240}};
  static const int ks[] = {1, 3, 5, 7, 9, 11, 15, 17, 31, 99};
  dig_tophat_work wk = {{NULL}, 0};
  int bad = 0, cases = 0, nonzero = 0;
  for (size_t s = 0; s < sizeof sizes / sizeof *sizes; s++)
    for (size_t q = 0; q < sizeof ks / sizeof *ks; q++) {
      kip_frame f;
      kip_frame_alloc(&f, sizes[s][0], sizes[s][1]);
      random_frame(&f);
      bad += !same_as_opencv(&f, ks[q], &wk);
      cases++;
      unsigned char *th = malloc((size_t)f.w * f.h);
      dig_tophat(&f, ks[q], th, &wk);
      for (int i = 0; i < f.w * f.h; i++)
        nonzero += th[i] != 0;
      free(th);
      kip_frame_free(&f);
    }
  dig_tophat_free(&wk);
  CHECK(bad == 0, "%d of %d frames and elements differ from OpenCV's", bad,
        cases);
  CHECK(nonzero > 1000, "top-hats not all zero (%d pixels)", nonzero);
}

static void test_sample_take(void) {
  kip_vreader *r;
  CHECK(kip_vreader_open("data/kipup.take.avi", &r) == KIP_OK, "open: %s",
        kip_error_message());
  kip_frame f = {0, 0, NULL};
  dig_tophat_work wk = {{NULL}, 0};
  int got = 1, frames = 0, bad = 0;
  for (int j = 0; j < 6 && got; j++) {
    if (kip_vreader_next(r, &f, &got) != KIP_OK || !got)
      break;
    bad += !same_as_opencv(&f, 5, &wk) + !same_as_opencv(&f, 11, &wk);
    frames++;
  }
  kip_vreader_close(r);
  kip_frame_free(&f);
  dig_tophat_free(&wk);
  CHECK(frames == 6, "six frames read (%d)", frames);
  CHECK(bad == 0, "%d of %d top-hats differ from OpenCV's", bad, 2 * frames);
}

int main(void) {
  KIP_RUN(test_random_frames);
  KIP_RUN(test_sample_take);
  KIP_TEST_EXIT();
}
