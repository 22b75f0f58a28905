/* The vertical reference: the window edge behind the performer (Ghosh
 * 1974, Ch. 2.4), found once per take.
 *
 * The per-pixel median of frames spread over the take removes the moving
 * body and the noise and leaves the still background.  In each row the
 * strongest horizontal steps are candidate edge points; the edge is the
 * near-vertical line through the most rows (a deterministic RANSAC), and
 * each of its points is then placed to a fraction of a pixel by a
 * parabola through the gradient peak before a least-squares line. */
#include "digitize.h"

#include "kip_error.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { CANDS = 4 }; /* gradient peaks kept per row */

/* Per-pixel median of n frames (n <= 64), LANES pixels at a time: an
 * odd-even transposition sort of the n values, each compare-exchange done
 * for all the lanes at once (min and max of byte arrays, which the
 * compiler turns into vector instructions). */
enum { LANES = 64 };
static void compare_exchange(unsigned char *restrict a,
                             unsigned char *restrict b) {
  for (int l = 0; l < LANES; l++) {
    unsigned char x = a[l], y = b[l];
    a[l] = x < y ? x : y;
    b[l] = x < y ? y : x;
  }
}

/* Sort each lane of v[0..n) (odd-even transposition). */
DIG_VECTOR_CLONES static void sort_lanes(unsigned char (*v)[LANES], int n) {
  for (int r = 0; r < n; r++)
    for (int k = r & 1; k + 1 < n; k += 2)
      compare_exchange(v[k], v[k + 1]);
}

/* The frames' pixels i0 .. i0 + m into v (LANES of them, zeros after m). */
static void load_lanes(unsigned char (*v)[LANES], kip_frame *const *frames,
                       int n, size_t i0, size_t m) {
  for (int k = 0; k < n; k++) {
    memcpy(v[k], frames[k]->px + i0, m);
    memset(v[k] + m, 0, LANES - m);
  }
}

static void median_image(kip_frame *const *frames, int n, float *med, int w,
                         int h) {
  unsigned char v[64][LANES];
  if (n > 64)
    n = 64;
  size_t total = (size_t)w * h;
  for (size_t i0 = 0; i0 < total; i0 += LANES) {
    size_t m = total - i0 < LANES ? total - i0 : LANES;
    load_lanes(v, frames, n, i0, m);
    sort_lanes(v, n);
    for (size_t l = 0; l < m; l++)
      med[i0 + l] =
          n % 2 ? v[n / 2][l] : 0.5f * (v[n / 2 - 1][l] + v[n / 2][l]);
  }
}

void dig_median_pair(kip_frame *const *frames, int m, unsigned char *lo,
                     unsigned char *hi) {
  unsigned char v[64][LANES];
  size_t total = (size_t)frames[0]->w * frames[0]->h;
  for (size_t i0 = 0; i0 < total; i0 += LANES) {
    size_t c = total - i0 < LANES ? total - i0 : LANES;
    load_lanes(v, frames, m, i0, c);
    sort_lanes(v, m);
    memcpy(lo + i0, v[m / 2 - 1], c);
    memcpy(hi + i0, v[m / 2], c);
  }
}

void dig_median_last(const unsigned char *lo, const unsigned char *hi,
                     const unsigned char *last, float *med, size_t n) {
  for (size_t i = 0; i < n; i++) {
    unsigned char x = last[i];
    med[i] = x < lo[i] ? lo[i] : x > hi[i] ? hi[i] : x;
  }
}

/* Gradient peaks of one row, sub-pixel, strongest first. */
static int row_peaks(const float *row, int w, double *xs, double *gs) {
  int n = 0;
  for (int k = 0; k < CANDS; k++)
    gs[k] = 0;
  for (int x = 2; x < w - 2; x++) {
    double g0 = fabs(row[x] - row[x - 2]) / 2,
           g1 = fabs(row[x + 1] - row[x - 1]) / 2;
    double g2 = fabs(row[x + 2] - row[x]) / 2;
    if (!(g1 > g0 && g1 >= g2) || g1 < 8)
      continue;
    double den = g0 - 2 * g1 + g2;
    double off = den != 0 ? 0.5 * (g0 - g2) / den : 0;
    /* insert by strength */
    int pos = n < CANDS ? n : CANDS;
    while (pos > 0 && gs[pos - 1] < g1)
      pos--;
    if (pos >= CANDS)
      continue;
    for (int k = (n < CANDS ? n : CANDS - 1); k > pos; k--) {
      xs[k] = xs[k - 1];
      gs[k] = gs[k - 1];
    }
    xs[pos] = x + 0.5 + off;
    gs[pos] = g1;
    if (n < CANDS)
      n++;
  }
  return n;
}

int dig_vertical(const char *path, kip_frame *const *frames, int n, double *ux,
                 double *uy, double *x_at_mid, double *resid) {
  int w = frames[0]->w, h = frames[0]->h;
  float *med = malloc(sizeof *med * (size_t)w * h);
  if (!med)
    return kip_error(KIP_ESYSTEM, "out of memory");
  median_image(frames, n, med, w, h);
  int st = dig_vertical_median(path, med, w, h, ux, uy, x_at_mid, resid);
  free(med);
  return st;
}

/* The background's rows: from the median image, or (med NULL) each row
 * from the middle pair and the last still (dig_median_last), so that the
 * whole median image is never written. */
typedef struct background {
  const float *med;
  const unsigned char *lo, *hi, *last;
  float *row;
} background;

static const float *background_row(const background *b, int y, int w) {
  size_t at = (size_t)y * w;
  if (b->med)
    return b->med + at;
  dig_median_last(b->lo + at, b->hi + at, b->last + at, b->row, (size_t)w);
  return b->row;
}

static int vertical(const char *path, const background *b, int w, int h,
                    double *ux, double *uy, double *x_at_mid, double *resid);

int dig_vertical_median(const char *path, const float *med, int w, int h,
                        double *ux, double *uy, double *x_at_mid,
                        double *resid) {
  background b = {med, NULL, NULL, NULL, NULL};
  return vertical(path, &b, w, h, ux, uy, x_at_mid, resid);
}

int dig_vertical_pair(const char *path, const unsigned char *lo,
                      const unsigned char *hi, const kip_frame *last,
                      double *ux, double *uy, double *x_at_mid, double *resid) {
  background b = {NULL, lo, hi, last->px,
                  malloc(sizeof(float) * (size_t)last->w)};
  if (!b.row)
    return kip_error(KIP_ESYSTEM, "out of memory");
  int st = vertical(path, &b, last->w, last->h, ux, uy, x_at_mid, resid);
  free(b.row);
  return st;
}

static int vertical(const char *path, const background *b, int w, int h,
                    double *ux, double *uy, double *x_at_mid, double *resid) {
  double *xs = malloc(sizeof *xs * (size_t)h * CANDS);
  double *gs = malloc(sizeof *gs * (size_t)h * CANDS);
  int *nc = malloc(sizeof *nc * (size_t)h);
  if (!xs || !gs || !nc) {
    free(xs), free(gs), free(nc);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  for (int y = 0; y < h; y++)
    nc[y] = row_peaks(background_row(b, y, w), w, xs + (size_t)y * CANDS,
                      gs + (size_t)y * CANDS);
  /* RANSAC over pairs of candidate points in distant rows: x = x0 + s y. */
  unsigned long long rng = 88172645463325252ULL;
  int best = 0;
  double bx0 = 0, bs = 0;
  for (int it = 0; it < 1000; it++) {
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
    int y1 = (int)(rng % (unsigned)h), y2 = (int)((rng >> 20) % (unsigned)h);
    if (abs(y1 - y2) < h / 4 || !nc[y1] || !nc[y2])
      continue;
    double x1 = xs[y1 * CANDS + (int)((rng >> 40) % (unsigned)nc[y1])];
    double x2 = xs[y2 * CANDS + (int)((rng >> 50) % (unsigned)nc[y2])];
    double s = (x2 - x1) / (y2 - y1);
    if (fabs(s) > 0.35)
      continue; /* a vertical seen by a camera rolled less than ~20 deg */
    double x0 = x1 - s * y1;
    int cnt = 0;
    for (int y = 0; y < h; y++)
      for (int k = 0; k < nc[y]; k++)
        if (fabs(xs[y * CANDS + k] - (x0 + s * y)) < 1.0) {
          cnt++;
          break;
        }
    if (cnt > best) {
      best = cnt;
      bx0 = x0;
      bs = s;
    }
  }
  int st = KIP_OK;
  if (best < h / 3)
    st = kip_error(KIP_EINPUT,
                   "%s: no vertical reference: no straight edge runs through "
                   "a third of the frame height (the window edge)",
                   path);
  for (int pass = 0; pass < 2 && !st; pass++) {
    double tol = pass ? 0.5 : 1.0, S = 0, Sy = 0, Sx = 0, Syy = 0, Sxy = 0;
    for (int y = 0; y < h; y++)
      for (int k = 0; k < nc[y]; k++) {
        double x = xs[y * CANDS + k];
        if (fabs(x - (bx0 + bs * (y + 0.5))) < tol) {
          S++, Sy += y + 0.5, Sx += x, Syy += (y + 0.5) * (y + 0.5);
          Sxy += x * (y + 0.5);
          break;
        }
      }
    double den = S * Syy - Sy * Sy;
    if (S < h / 3.0 || den <= 0) {
      st = kip_error(KIP_EINPUT, "%s: the window edge is too short", path);
      break;
    }
    bs = (S * Sxy - Sy * Sx) / den;
    bx0 = (Sx - bs * Sy) / S;
    double ss = 0;
    int m = 0;
    for (int y = 0; y < h; y++)
      for (int k = 0; k < nc[y]; k++) {
        double d = xs[y * CANDS + k] - (bx0 + bs * (y + 0.5));
        if (fabs(d) < tol) {
          ss += d * d, m++;
          break;
        }
      }
    *resid = m ? sqrt(ss / m) : 0;
  }
  if (!st) {
    double L = hypot(bs, 1);
    *ux = -bs / L; /* going up the image: y decreases */
    *uy = -1 / L;
    *x_at_mid = bx0 + bs * 0.5 * h;
  }
  free(xs), free(gs), free(nc);
  return st;
}
