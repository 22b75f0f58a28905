/* Finding the strobe lamp and the frames that saw a flash.
 *
 * A lamp is a small compact region whose grey level jumps between two
 * levels, high in isolated frames spread over the whole clip; a tape
 * sweeping past a pixel is high for a stretch of frames once or twice, and
 * the wall never jumps.  The flash threshold lies halfway between the
 * lamp's dark and flash levels, measured on this take, so a frame counts
 * as "seen" exactly when the middle of a flash fell in its open shutter. */
#include "ingest.h"

#include "kip_error.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { MAX_CANDIDATES = 64 };
static const double MIN_JUMP = 25; /* grey levels a flash must add */

void ingest_lamp_free(ingest_lamp *l) {
  free(l->level);
  free(l->seen);
  l->level = NULL;
  l->seen = NULL;
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static double median(double *v, int n) {
  qsort(v, (size_t)n, sizeof *v, cmp_double);
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* Robust two-level description of a series: Otsu split, then medians and
 * MAD-based spreads of each class. */
typedef struct levels {
  double lo, hi, sd_lo, sd_hi;
  int nhigh, consecutive, first, last;
} levels;

static int two_levels(const double *s, int n, levels *L) {
  double *v = malloc(sizeof *v * (size_t)n);
  memset(L, 0, sizeof *L);
  if (!v)
    return kip_error(KIP_ESYSTEM, "out of memory");
  memcpy(v, s, sizeof *v * (size_t)n);
  qsort(v, (size_t)n, sizeof *v, cmp_double);
  double total = 0, best = -1, split = v[0];
  for (int i = 0; i < n; i++)
    total += v[i];
  double left = 0;
  for (int i = 0; i + 1 < n; i++) {
    left += v[i];
    double w0 = (i + 1.0) / n, w1 = 1 - w0;
    double m0 = left / (i + 1), m1 = (total - left) / (n - i - 1);
    double between = w0 * w1 * (m0 - m1) * (m0 - m1);
    if (between > best && v[i + 1] > v[i]) {
      best = between;
      split = 0.5 * (v[i] + v[i + 1]);
    }
  }
  int nl = 0, nh = 0;
  for (int i = 0; i < n; i++)
    if (v[i] <= split)
      nl++;
  nh = n - nl;
  if (nl == 0 || nh == 0) {
    free(v);
    return KIP_OK;
  }
  /* The flash level is a whole flash's: the high class's upper quartile,
   * not its median.  An exposure not much longer than the flash catches
   * many flashes in part (at 200 frames/s with the shutter open 0.2,
   * five of a take's eight between a fifth and nine tenths of a flash),
   * and their median put the level, and the threshold halfway to it,
   * too low for "seen" to mean that the middle of a flash fell in the
   * exposure; their spread about it rejected the lamp.  The spread is
   * the frames' above the threshold, about the whole flash's level. */
  L->lo = median(v, nl);
  L->hi = v[nl + (3 * (nh - 1)) / 4]; /* v is sorted */
  double mid = 0.5 * (L->lo + L->hi);
  int nw = 0;
  for (int i = nl; i < n; i++)
    if (v[i] > mid)
      v[nl + nw++] = fabs(v[i] - L->hi);
  for (int i = 0; i < nl; i++)
    v[i] = fabs(v[i] - L->lo);
  L->sd_lo = 1.4826 * median(v, nl);
  L->sd_hi = nw ? 1.4826 * median(v + nl, nw) : 0;
  L->first = -1;
  for (int j = 0; j < n; j++)
    if (s[j] > mid) {
      L->nhigh++;
      if (L->first < 0)
        L->first = j;
      L->last = j;
      if (j && s[j - 1] > mid)
        L->consecutive++;
    }
  free(v);
  return KIP_OK;
}

/* How much a series of n frames with levels L (two_levels) looks like a
 * strobe lamp; 0 when it does not.  A region the user named only has to
 * jump by a flash now and then: how many flashes are enough is the
 * frame-rate fit's to say. */
static double lamp_score(int n, int given, const levels *L) {
  double gap = L->hi - L->lo;
  if (given)
    return gap >= MIN_JUMP && L->nhigh >= 1 && L->nhigh <= 0.7 * n &&
                   L->sd_lo <= 0.15 * gap
               ? 1
               : 0;
  if (gap < MIN_JUMP || L->nhigh < 3 || L->nhigh > 0.7 * n)
    return 0;
  if (L->consecutive > 0.25 * L->nhigh)
    return 0; /* flashes are shorter than the closed shutter */
  if (L->last - L->first < 0.4 * n)
    return 0; /* the strobe runs through the whole take */
  if (L->sd_hi > 0.25 * gap || L->sd_lo > 0.15 * gap)
    return 0;
  return gap / (L->sd_lo + L->sd_hi + 1);
}

static int classify(const ingest_clip *c, ingest_lamp *l, const levels *L) {
  l->lo = L->lo;
  l->hi = L->hi;
  l->threshold = 0.5 * (L->lo + L->hi);
  l->seen = calloc((size_t)c->frames, sizeof *l->seen);
  if (!l->seen)
    return kip_error(KIP_ESYSTEM, "out of memory");
  l->nseen = 0;
  for (int j = 0; j < c->frames; j++)
    if (l->level[j] > l->threshold) {
      l->seen[j] = 1;
      l->nseen++;
    }
  return KIP_OK;
}

static int from_roi(const ingest_clip *c, const int *roi, ingest_lamp *l) {
  if (roi[0] < 0 || roi[1] < 0 || roi[2] < 1 || roi[3] < 1 ||
      roi[0] + roi[2] > c->width || roi[1] + roi[3] > c->height)
    return kip_error(KIP_EUSAGE,
                     "--strobe-roi %d,%d,%d,%d is not inside the %dx%d frame",
                     roi[0], roi[1], roi[2], roi[3], c->width, c->height);
  size_t n = (size_t)c->width * (size_t)c->height;
  int *lab = calloc(n, sizeof *lab);
  l->level = malloc(sizeof *l->level * (size_t)c->frames);
  if (!lab || !l->level) {
    free(lab);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  for (int y = roi[1]; y < roi[1] + roi[3]; y++)
    for (int x = roi[0]; x < roi[0] + roi[2]; x++)
      lab[(size_t)y * c->width + x] = 1;
  int st = ingest_region_series(c, lab, 1, l->level);
  free(lab);
  if (st)
    return st;
  memcpy(l->roi, roi, sizeof l->roi);
  levels L;
  if ((st = two_levels(l->level, c->frames, &L)))
    return st;
  if (lamp_score(c->frames, 1, &L) <= 0)
    return kip_error(KIP_EINPUT,
                     "%s: no strobe flashes in --strobe-roi %d,%d,%d,%d (the "
                     "region never jumps by a flash)",
                     c->path, roi[0], roi[1], roi[2], roi[3]);
  return classify(c, l, &L);
}

/* The rise (max - mean) most pixels' noise reaches over the clip, and its
 * spread: median + 8 MADs, sampled on every fourth pixel. */
static double noise_rise(const ingest_clip *c) {
  size_t n = (size_t)c->width * (size_t)c->height, m = 0;
  double *v = malloc(sizeof *v * (n / 4 + 1));
  if (!v)
    return MIN_JUMP;
  for (size_t i = 0; i < n; i += 4)
    v[m++] = c->max[i] - c->mean[i];
  double med = median(v, (int)m);
  for (size_t i = 0; i < m; i++)
    v[i] = fabs(v[i] - med);
  double mad = median(v, (int)m);
  free(v);
  double bar = med + 8 * 1.4826 * mad;
  return bar > MIN_JUMP ? bar : MIN_JUMP;
}

/* Compact regions of large (max - mean): where something bright came and
 * went.  Returns the labels of up to MAX_CANDIDATES lamp-sized ones. */
static int candidates(const ingest_clip *c, int *lab, int *nlab,
                      kip_blob *boxes) {
  size_t n = (size_t)c->width * (size_t)c->height;
  unsigned char *mask = malloc(n);
  int *all = malloc(sizeof *all * n);
  if (!mask || !all) {
    free(mask);
    free(all);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  /* A pixel's largest rise above its mean over the clip: a flash's, or
   * only its own noise's (the noise's largest excursion over the clip,
   * which a noisy film makes larger than a dim lamp's flash in some
   * frames: every pixel of the frame would be a candidate, in one blob).
   * So the bar is the frame's usual rise, well clear of its spread, and
   * never below MIN_JUMP. */
  double bar = noise_rise(c);
  for (size_t i = 0; i < n; i++)
    mask[i] = c->max[i] - c->mean[i] > bar;
  kip_blob *b = NULL;
  int nb = 0;
  int st = kip_video_components(mask, c->width, c->height, all, &b, &nb);
  int *map = st ? NULL : calloc((size_t)nb + 1, sizeof *map);
  if (!st && !map)
    st = kip_error(KIP_ESYSTEM, "out of memory");
  *nlab = 0;
  for (int k = 0; !st && k < nb && *nlab < MAX_CANDIDATES; k++) {
    int side = b[k].w > b[k].h ? b[k].w : b[k].h;
    int small = b[k].w < b[k].h ? b[k].w : b[k].h;
    if (b[k].area < 3 || (double)b[k].area > 0.02 * (double)n ||
        side > 2 * small + 1 || b[k].area < 0.45 * b[k].w * b[k].h)
      continue;
    boxes[*nlab] = b[k];
    map[k + 1] = ++*nlab;
  }
  for (size_t i = 0; !st && i < n; i++)
    lab[i] = map[all[i]];
  free(map);
  free(b);
  free(mask);
  free(all);
  return st;
}

int ingest_lamp_find(const ingest_clip *c, const int *roi, ingest_lamp *l) {
  memset(l, 0, sizeof *l);
  if (roi)
    return from_roi(c, roi, l);
  size_t n = (size_t)c->width * (size_t)c->height;
  int *lab = malloc(sizeof *lab * n), nlab = 0;
  kip_blob boxes[MAX_CANDIDATES];
  if (!lab)
    return kip_error(KIP_ESYSTEM, "out of memory");
  int st = candidates(c, lab, &nlab, boxes);
  double *series = NULL;
  if (!st && nlab > 0) {
    series = malloc(sizeof *series * (size_t)nlab * (size_t)c->frames);
    if (!series)
      st = kip_error(KIP_ESYSTEM, "out of memory");
    else
      st = ingest_region_series(c, lab, nlab, series);
  }
  free(lab);
  int best = -1;
  double best_score = 0;
  levels L, bestL;
  memset(&bestL, 0, sizeof bestL);
  for (int k = 0; !st && k < nlab; k++) {
    st = two_levels(series + (size_t)k * c->frames, c->frames, &L);
    double s = st ? 0 : lamp_score(c->frames, 0, &L);
    if (s > best_score) {
      best_score = s;
      best = k;
      bestL = L;
    }
  }
  if (!st && best < 0)
    st = kip_error(KIP_EINPUT,
                   "%s: no strobe lamp found (nothing flashes in isolated "
                   "frames through the clip); give --strobe-roi x,y,w,h or a "
                   "calibration clip",
                   c->path);
  if (!st) {
    l->level = malloc(sizeof *l->level * (size_t)c->frames);
    if (!l->level)
      st = kip_error(KIP_ESYSTEM, "out of memory");
  }
  if (!st) {
    memcpy(l->level, series + (size_t)best * c->frames,
           sizeof *l->level * (size_t)c->frames);
    l->roi[0] = boxes[best].x;
    l->roi[1] = boxes[best].y;
    l->roi[2] = boxes[best].w;
    l->roi[3] = boxes[best].h;
    st = classify(c, l, &bestL);
  }
  free(series);
  if (st)
    ingest_lamp_free(l);
  return st;
}
