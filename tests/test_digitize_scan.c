/* kip-digitize's tape finder (digitize/tapes.c): the scans that pass by
 * blocks and words of a frame against the pixel-by-pixel definitions they
 * stand in for, on seeded random top-hat images.
 *
 *   - candidates(): every pixel at or above the weak threshold, in row
 *     order, with the opening under it (the frame less the top-hat), the
 *     strong ones marked: the same list and marks as a plain
 *     test of every pixel, for widths around the 8- and 32-byte blocks
 *     and thresholds either side of 128 (the top bit).
 *   - near_strong(): a strong pixel within two pixels, as a plain test of
 *     the 5 x 5 box clipped to the frame, at every pixel of random masks.
 *   - hist_even(): the histogram of a row's even columns, as counted one
 *     by one, for widths around the 8-byte words;
 *   - dig_max(), dig_min(): what the C library's fmax and fmin return,
 *     bit for bit, NaN, infinities and zeros of either sign among the
 *     pairs. */
#include "../digitize/tapes.c"
#include "../digitize/tophat.c"

#include "kip_test.h"

static unsigned long long rng = 0x9E3779B97F4A7C15ULL;
static unsigned next(void) {
  rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
  return (unsigned)(rng >> 32);
}

/* A top-hat-like image: mostly dark, some bright strokes and speckle. */
static void random_image(unsigned char *th, int w, int h) {
  for (int i = 0; i < w * h; i++) {
    unsigned r = next();
    th[i] = r % 9 == 0 ? (unsigned char)(r >> 8) : (unsigned char)(r % 7);
  }
  for (int s = 0; s < 3 && w > 4; s++) { /* a stroke along a row */
    int y = (int)(next() % (unsigned)h), x0 = (int)(next() % (unsigned)w);
    for (int x = x0; x < w && x < x0 + 40; x++)
      th[y * w + x] = (unsigned char)(120 + next() % 136);
  }
}

static void test_candidates_as_every_pixel(void) {
  static const int widths[] = {1, 7, 8, 9, 31, 32, 33, 63, 65, 320};
  static const unsigned char weak[] = {1, 6, 12, 127, 128, 129, 200, 255};
  int cases = 0, bad = 0;
  for (size_t wi = 0; wi < sizeof widths / sizeof *widths; wi++)
    for (size_t ti = 0; ti < sizeof weak / sizeof *weak; ti++) {
      int w = widths[wi], h = 1 + (int)(next() % 40);
      dig_tapes t;
      CHECK(dig_tapes_init(&t, w, h) == KIP_OK, "init %dx%d", w, h);
      random_image(t.th, w, h);
      /* the frame: the top-hat over an opening it does not overflow */
      unsigned char *raw = malloc((size_t)w * h);
      CHECK(raw != NULL, "out of memory");
      for (int i = 0; i < w * h; i++)
        raw[i] = (unsigned char)(t.th[i] + next() % (256u - t.th[i]));
      unsigned char lo = weak[ti];
      unsigned char hi = lo > 250 ? 255 : (unsigned char)(lo + 4);
      int n = -1;
      CHECK(candidates(&t, raw, lo, hi, &n) == KIP_OK, "candidates");
      int m = 0, same = 1;
      for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
          unsigned char v = t.th[y * w + x];
          int marked = t.mask[y * w + x];
          if (marked != (v >= hi && v >= lo))
            same = 0;
          if (v < lo)
            continue;
          if (m >= n || t.cand[m].x != x || t.cand[m].y != y ||
              t.cand[m].v != v || t.cand[m].o != raw[y * w + x] - v)
            same = 0;
          m++;
        }
      if (m != n || !same)
        bad++;
      cases++;
      free(raw);
      dig_tapes_free(&t);
    }
  CHECK(bad == 0,
        "%d of %d images: not the pixels at or above the weak "
        "threshold in row order, or the strong ones not marked",
        bad, cases);
}

static int near_strong_plain(const dig_tapes *t, int x, int y) {
  for (int yy = y - 2; yy <= y + 2; yy++)
    for (int xx = x - 2; xx <= x + 2; xx++)
      if (xx >= 0 && yy >= 0 && xx < t->w && yy < t->h &&
          t->mask[yy * t->w + xx])
        return 1;
  return 0;
}

static void test_near_strong_as_the_box(void) {
  static const int sizes[][2] = {{1, 1}, {3, 2}, {5, 5}, {9, 4}, {40, 30}};
  int wrong = 0, tested = 0, near = 0;
  for (size_t s = 0; s < sizeof sizes / sizeof *sizes; s++) {
    int w = sizes[s][0], h = sizes[s][1];
    dig_tapes t;
    CHECK(dig_tapes_init(&t, w, h) == KIP_OK, "init");
    for (int rep = 0; rep < 20; rep++) {
      for (int i = 0; i < w * h; i++)
        t.mask[i] = next() % 23 == 0;
      for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
          int want = near_strong_plain(&t, x, y);
          wrong += near_strong(&t, x, y) != want;
          near += want;
          tested++;
        }
    }
    dig_tapes_free(&t);
  }
  CHECK(wrong == 0, "%d of %d pixels", wrong, tested);
  CHECK(near > 0 && near < tested, "both answers tested (%d near)", near);
}

static void test_hist_even_as_one_by_one(void) {
  unsigned char row[80];
  int bad = 0;
  for (int w = 1; w <= 80; w++) {
    for (int x = 0; x < w; x++)
      row[x] = (unsigned char)next();
    int h[256] = {0}, want[256] = {0};
    hist_even(row, w, h);
    for (int x = 0; x < w; x += 2)
      want[row[x]]++;
    bad += memcmp(h, want, sizeof h) != 0;
  }
  CHECK(bad == 0, "%d of 80 widths", bad);
}

static void test_max_min_as_libm(void) {
  const double v[] = {0.0, -0.0, 1.0, -1.0, 2.5, INFINITY, -INFINITY, NAN};
  int n = sizeof v / sizeof *v, bad = 0;
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) {
      /* volatile: libm's functions, not the compiler's folding of them */
      volatile double x = v[i], y = v[j];
      double a = dig_max(x, y), b = fmax(x, y);
      double c = dig_min(x, y), d = fmin(x, y);
      if (isnan(a) != isnan(b) || (!isnan(a) && memcmp(&a, &b, sizeof a)))
        bad++;
      if (isnan(c) != isnan(d) || (!isnan(c) && memcmp(&c, &d, sizeof c)))
        bad++;
    }
  CHECK(bad == 0, "%d of %d pairs differ from fmax or fmin", bad, 2 * n * n);
}

int main(void) {
  KIP_RUN(test_candidates_as_every_pixel);
  KIP_RUN(test_near_strong_as_the_box);
  KIP_RUN(test_hist_even_as_one_by_one);
  KIP_RUN(test_max_min_as_libm);
  KIP_TEST_EXIT();
}
