/* kip-digitize's chain fit (digitize/chain.c) reads, of a frame's pixels,
 * only the rows a window or a scan can reach (the row index): what it
 * finds there must be what it finds reading them all, pixel for pixel
 * and in the same order, since the sums it makes of them depend on the
 * order.  On seeded random frames (pixels in row order, as the tape
 * finder gives them) and random lines through, beside and outside them:
 *
 *   - near_line() over band_rows()' rows against near_line() over all;
 *   - scan() with the index against scan() without one (the same
 *     candidate directions, to the bit), for each link's offset;
 *   - pixels not in row order: no index, every pixel read. */
#include "../digitize/chain.c"
#include "../digitize/corrections.c"

#include "kip_test.h"

static unsigned long long rng = 0x2545F4914F6CDD1DULL;
static double uniform(void) {
  rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
  return (double)(rng >> 11) / 9007199254740992.0;
}

/* n pixels of a w x h frame, in row order, most of them along a few
 * strokes (as tapes are), the rest speckle. */
static int random_frame(dig_px *px, int n, int w, int h) {
  int m = 0;
  for (int y = 0; y < h && m < n; y++)
    for (int x = 0; x < w && m < n; x++) {
      int on_stroke = abs(x - (int)(0.6 * y) - 40) < 2 ||
                      abs(x + y - 250) < 3 || abs(y - 120) < 2;
      if (on_stroke ? uniform() < 0.9 : uniform() < 0.01)
        px[m++] =
            (dig_px){(uint16_t)x, (uint16_t)y, (uint8_t)(13 + 240 * uniform())};
    }
  return m;
}

static void random_line(dig_line *L, int w, int h) {
  double a = 2 * M_PI * uniform();
  L->ux = cos(a), L->uy = sin(a);
  L->cx = -40 + (w + 80) * uniform();
  L->cy = -40 + (h + 80) * uniform();
}

static int same_px(const dig_px *a, const dig_px *b, int n) {
  for (int i = 0; i < n; i++)
    if (a[i].x != b[i].x || a[i].y != b[i].y || a[i].v != b[i].v)
      return 0;
  return 1;
}

static dig_px frame[40000], all[40000], some[40000];

static void test_near_line_rows(void) {
  fit_work fw;
  memset(&fw, 0, sizeof fw);
  int n = random_frame(frame, 40000, 320, 240);
  CHECK(index_rows(&fw, frame, n) == KIP_OK && fw.rows == frame[n - 1].y + 1,
        "indexed (%d rows)", fw.rows);
  int bad = 0, found = 0, fewer = 0;
  for (int rep = 0; rep < 2000; rep++) {
    dig_line L;
    random_line(&L, 320, 240);
    double ax = 320 * uniform(), ay = 240 * uniform();
    double lo = -10 + 60 * uniform(), hi = lo + 80 * uniform();
    double band = 12 * uniform();
    if (rep == 0)
      L.ux = L.uy = NAN; /* a line of nothing: every row */
    int m0 = near_line(frame, n, &L, ax, ay, lo, hi, band, all);
    int first, k = n;
    band_rows(&fw, &L, ax, ay, lo, hi, band, &first, &k);
    int m1 = near_line(frame + first, k, &L, ax, ay, lo, hi, band, some);
    bad += m0 != m1 || !same_px(all, some, m0);
    found += m0 > 0;
    fewer += k < n;
  }
  CHECK(bad == 0, "%d of 2000 lines: other pixels from their rows", bad);
  CHECK(found > 200 && fewer > 1000,
        "lines near pixels (%d) and rows left "
        "out (%d)",
        found, fewer);
  free(fw.row);
}

static void test_scan_rows(void) {
  fit_work fw, none;
  memset(&fw, 0, sizeof fw);
  memset(&none, 0, sizeof none); /* rows = 0: no index */
  int n = random_frame(frame, 40000, 320, 240);
  CHECK(index_rows(&fw, frame, n) == KIP_OK, "indexed");
  dig_geom G;
  memset(&G, 0, sizeof G);
  G.off = 3.5, G.off3 = -2;
  for (int k = 0; k < DIG_NLINKS; k++)
    G.width[k] = 2.3, G.e0[k] = 4, G.e1[k] = 45;
  int bad = 0, found = 0;
  for (int rep = 0; rep < 600; rep++) {
    int k = rep % DIG_NLINKS;
    double ax = 320 * uniform(), ay = 240 * uniform();
    double c0[MAX_CAND + 1], c1[MAX_CAND + 1];
    int n0 = scan(&none, frame, n, 12, 40, &G, k, ax, ay, NULL, 0, c0);
    int n1 = scan(&fw, frame, n, 12, 40, &G, k, ax, ay, NULL, 0, c1);
    bad += n0 != n1 || memcmp(c0, c1, sizeof *c0 * (size_t)n0) != 0;
    found += n0 > 0;
  }
  CHECK(bad == 0, "%d of 600 scans found other directions", bad);
  CHECK(found > 100, "scans that found ridges: %d", found);
  free(fw.row);
}

static void test_not_in_row_order(void) {
  fit_work fw;
  memset(&fw, 0, sizeof fw);
  int n = random_frame(frame, 40000, 320, 240);
  dig_px t = frame[10];
  frame[10] = frame[n - 10], frame[n - 10] = t;
  CHECK(index_rows(&fw, frame, n) == KIP_OK && fw.rows == 0, "no index");
  dig_line L = {100, 100, 0.6, 0.8};
  int first = -1, k = n;
  band_rows(&fw, &L, 100, 100, 0, 50, 5, &first, &k);
  CHECK(first == 0 && k == n, "every pixel read: %d from %d", k, first);
  free(fw.row);
}

int main(void) {
  KIP_RUN(test_near_line_rows);
  KIP_RUN(test_scan_rows);
  KIP_RUN(test_not_in_row_order);
  KIP_TEST_EXIT();
}
