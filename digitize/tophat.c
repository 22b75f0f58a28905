/* The white top-hat of a frame (tapes.c's first step), in plain C.
 *
 * The frame minus its opening by a k x k square (erosion, then dilation,
 * the pixels outside the frame left out of both): the same bytes as
 * kip_video_tophat (OpenCV's morphologyEx with MORPH_TOPHAT), for about
 * half its instructions on the sample take: OpenCV's filter engine
 * spends as much on its rows' borders and buffers as on the minima.
 *
 * Erosion and dilation by a square are separable: the minimum (maximum)
 * over k bytes along each row, then over k rows.  Both run on a padded
 * copy of the frame, r = k / 2 neutral bytes beside each row and r
 * neutral rows above and below (255 for the minimum, 0 for the maximum),
 * so that the frame's outside drops out as OpenCV's default border does;
 * the image is then one long array in which a window along a row takes
 * bytes i, i + 1, ... and along a column bytes i, i + S, ... (S the
 * padded row).  A window of 5, the sample take's element, takes its five
 * bytes at once; any other doubles (the minimum over 2, 4, 8 ... bytes),
 * and two overlapping windows of the largest cover k.  Each loop runs
 * over blocks of 32 bytes of two distinct arrays, which the compiler turns
 * into vector instructions; on x86-64 it is compiled twice, for AVX2 and
 * for the baseline, and the processor picks one when the program starts.
 * Blocks run past what is needed into slack at the end of each buffer:
 * nothing needed depends on what they compute. */
#include "digitize.h"

#include "kip_error.h"

#include <stdlib.h>
#include <string.h>

enum { BLOCK = 32 };

static inline unsigned char min_u8(unsigned char x, unsigned char y) {
  return x < y ? x : y;
}
static inline unsigned char max_u8(unsigned char x, unsigned char y) {
  return x > y ? x : y;
}

/* d[i] = the minimum (maximum) of a[i] and a[i + s], i < n (blocks). */
DIG_VECTOR_CLONES static void min2(unsigned char *restrict d,
                                   const unsigned char *restrict a, size_t n,
                                   size_t s) {
  for (size_t i0 = 0; i0 < n; i0 += BLOCK)
    for (int i = 0; i < BLOCK; i++)
      d[i0 + i] = min_u8(a[i0 + i], a[i0 + i + s]);
}

DIG_VECTOR_CLONES static void max2(unsigned char *restrict d,
                                   const unsigned char *restrict a, size_t n,
                                   size_t s) {
  for (size_t i0 = 0; i0 < n; i0 += BLOCK)
    for (int i = 0; i < BLOCK; i++)
      d[i0 + i] = max_u8(a[i0 + i], a[i0 + i + s]);
}

/* The same over a[i], a[i + s], ... a[i + 4 s]. */
DIG_VECTOR_CLONES static void min5(unsigned char *restrict d,
                                   const unsigned char *restrict a, size_t n,
                                   size_t s) {
  for (size_t i0 = 0; i0 < n; i0 += BLOCK)
    for (int i = 0; i < BLOCK; i++) {
      const unsigned char *p = a + i0 + i;
      d[i0 + i] = min_u8(min_u8(min_u8(p[0], p[s]), min_u8(p[2 * s], p[3 * s])),
                         p[4 * s]);
    }
}

DIG_VECTOR_CLONES static void max5(unsigned char *restrict d,
                                   const unsigned char *restrict a, size_t n,
                                   size_t s) {
  for (size_t i0 = 0; i0 < n; i0 += BLOCK)
    for (int i = 0; i < BLOCK; i++) {
      const unsigned char *p = a + i0 + i;
      d[i0 + i] = max_u8(max_u8(max_u8(p[0], p[s]), max_u8(p[2 * s], p[3 * s])),
                         p[4 * s]);
    }
}

static void pair(unsigned char *d, const unsigned char *a, size_t n, size_t s,
                 int max) {
  if (max)
    max2(d, a, n, s);
  else
    min2(d, a, n, s);
}

/* d[i] = the minimum (maximum) of in[i + j s], j = 0 .. k - 1, i < n;
 * tmp is scratch; the three buffers are distinct. */
static void window(unsigned char *d, const unsigned char *in,
                   unsigned char *tmp, size_t n, size_t s, int k, int max) {
  if (k == 1) {
    memcpy(d, in, n);
    return;
  }
  if (k == 5) {
    if (max)
      max5(d, in, n, s);
    else
      min5(d, in, n, s);
    return;
  }
  int steps = 0, span = 1;
  while (2 * span <= k)
    span *= 2, steps++;
  int total = steps + (span < k); /* and the two overlapping windows */
  const unsigned char *cur = in;
  span = 1;
  for (int t = 0; t < total; t++) {
    unsigned char *next = (total - 1 - t) % 2 == 0 ? d : tmp; /* ends in d */
    pair(next, cur, n, (size_t)(t < steps ? span : k - span) * s, max);
    cur = next;
    span *= t < steps ? 2 : 1;
  }
}

/* The w x h image img (rows stride bytes apart) into p, with r neutral
 * bytes beside each row and r neutral rows above and below: a row's right
 * pad and the next one's left are 2 r bytes in a row. */
static void pad(unsigned char *p, const unsigned char *img, size_t stride,
                int w, int h, int r, unsigned char neutral) {
  size_t S = (size_t)w + 2 * (size_t)r;
  memset(p, neutral, S * (size_t)r + (size_t)r);
  for (int y = 0; y < h; y++) {
    unsigned char *row = p + S * (size_t)(y + r) + r;
    memcpy(row, img + stride * (size_t)y, (size_t)w);
    if (y + 1 < h)
      for (int i = 0; i < 2 * r; i++)
        row[w + i] = neutral;
  }
  memset(p + S * (size_t)(h + r) - r, neutral, S * (size_t)r + (size_t)r);
}

DIG_VECTOR_CLONES static void subtract(unsigned char *restrict out,
                                       const unsigned char *restrict src,
                                       const unsigned char *restrict open,
                                       int w) {
  int x = 0;
  for (; x + BLOCK <= w; x += BLOCK)
    for (int i = 0; i < BLOCK; i++)
      out[x + i] = (unsigned char)(src[x + i] - open[x + i]);
  for (; x < w; x++)
    out[x] = (unsigned char)(src[x] - open[x]);
}

/* Buffers of at least need bytes, zeroed when new, so that even the
 * slack a block reads is always the same. */
static int work_grow(dig_tophat_work *wk, size_t need) {
  if (need <= wk->cap)
    return KIP_OK;
  dig_tophat_free(wk);
  for (int i = 0; i < 4; i++)
    if (!(wk->buf[i] = calloc(need, 1))) {
      dig_tophat_free(wk);
      return kip_error(KIP_ESYSTEM, "out of memory for the top-hat");
    }
  wk->cap = need;
  return KIP_OK;
}

int dig_tophat(const kip_frame *f, int k, unsigned char *out,
               dig_tophat_work *wk) {
  int w = f->w, h = f->h, r = k / 2;
  size_t S = (size_t)w + 2 * (size_t)r, T = S * ((size_t)h + 2 * (size_t)r);
  /* slack: a column window reads k - 1 rows and a block past T */
  int st = work_grow(wk, T + S * (size_t)k + 2 * BLOCK);
  if (st)
    return st;
  unsigned char *p = wk->buf[0], *x = wk->buf[1], *y = wk->buf[2],
                *tmp = wk->buf[3];
  /* the erosion: each pixel's minimum lands where its window starts, at
   * its own place in the frame */
  pad(p, f->px, (size_t)w, w, h, r, 255);
  window(x, p, tmp, T, 1, k, 0);
  window(y, x, tmp, T, S, k, 0);
  /* its dilation: the opening */
  pad(p, y, S, w, h, r, 0);
  window(x, p, tmp, T, 1, k, 1);
  window(y, x, tmp, T, S, k, 1);
  for (int row = 0; row < h; row++)
    subtract(out + (size_t)w * row, f->px + (size_t)w * row, y + S * row, w);
  return KIP_OK;
}

void dig_tophat_free(dig_tophat_work *wk) {
  for (int i = 0; i < 4; i++) {
    free(wk->buf[i]);
    wk->buf[i] = NULL;
  }
  wk->cap = 0;
}
