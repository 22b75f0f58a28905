/* The white tapes of one frame: bright strokes on a darker body.
 *
 * A white top-hat (the frame minus its morphological opening) keeps what
 * is brighter than its surroundings and narrower than the element, so the
 * tapes stand out whatever the exposure, the vignetting or the grey of the
 * wall behind, and the wall's broad areas and its window edge vanish.  The
 * element follows the tapes' width, measured on the take itself
 * (dig_tape_scale), so a take at four times the resolution is seen the
 * same way.
 *
 * Two thresholds come from this frame's own top-hat: a weak one just
 * above its noise (the top-hat of the wall, sensor noise and compression)
 * and a strong one, a fraction of the tapes' own level.  Every pixel above
 * the weak one that lies within two pixels of a strong one is kept as the
 * frame's evidence (dig_evidence), weighted by its excess over the weak
 * threshold: the soft, blurred edges of a tape carry as much of where its
 * centre line lies as its core.  The chain fit (chain.c) works on these
 * pixels.  The strokes (connected strong pixels with their weak rims) and
 * their lines are what the take's references and the first assignment of
 * tapes to links are learned from. */
#include "digitize.h"

#include "kip_error.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

int dig_tapes_init(dig_tapes *t, int w, int h) {
  size_t n = (size_t)w * (size_t)h;
  memset(t, 0, sizeof *t);
  t->w = w;
  t->h = h;
  t->th = malloc(n);
  t->mask = calloc(n, 1);
  t->labels = calloc(n, sizeof *t->labels);
  t->flag = calloc((size_t)w + 32, 1);
  t->cap = 4096;
  t->cand = malloc(sizeof *t->cand * t->cap);
  t->pts = malloc(3 * sizeof *t->pts * t->cap);
  if (!t->th || !t->mask || !t->labels || !t->flag || !t->cand || !t->pts) {
    dig_tapes_free(t);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  return KIP_OK;
}

void dig_tapes_free(dig_tapes *t) {
  free(t->th);
  free(t->mask);
  free(t->labels);
  free(t->flag);
  free(t->cand);
  free(t->pts);
  free(t->run_y);
  free(t->run_x0);
  free(t->run_x1);
  free(t->run_first);
  free(t->parent);
  free(t->comp);
  dig_tophat_free(&t->tophat);
  memset(t, 0, sizeof *t);
}

void dig_seg_fit(dig_seg *s) {
  const dig_moments *m = &s->m;
  s->cx = m->x / m->w;
  s->cy = m->y / m->w;
  double sxx = m->xx / m->w - s->cx * s->cx;
  double syy = m->yy / m->w - s->cy * s->cy;
  double sxy = m->xy / m->w - s->cx * s->cy;
  double a = 0.5 * atan2(2 * sxy, sxx - syy);
  s->ux = cos(a);
  s->uy = sin(a);
  double tr = 0.5 * (sxx + syy);
  double det = sqrt(dig_max(0, 0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy));
  s->resid = sqrt(dig_max(0, tr - det));
}

void dig_seg_fuse(const dig_seg *parts, const int *which, int n, dig_seg *out) {
  memset(out, 0, sizeof *out);
  for (int i = 0; i < n; i++) {
    const dig_moments *m = &parts[which[i]].m;
    out->m.w += m->w;
    out->m.x += m->x;
    out->m.y += m->y;
    out->m.xx += m->xx;
    out->m.xy += m->xy;
    out->m.yy += m->yy;
    out->npx += parts[which[i]].npx;
  }
  dig_seg_fit(out);
  /* The fused extent: the parts' end points on the fused line. */
  out->s0 = INFINITY;
  out->s1 = -INFINITY;
  for (int i = 0; i < n; i++) {
    const dig_seg *p = &parts[which[i]];
    for (int e = 0; e < 2; e++) {
      double s = e ? p->s1 : p->s0;
      double x = p->cx + s * p->ux, y = p->cy + s * p->uy;
      double q = (x - out->cx) * out->ux + (y - out->cy) * out->uy;
      out->s0 = dig_min(out->s0, q);
      out->s1 = dig_max(out->s1, q);
    }
  }
}

/* ---- this frame's levels ------------------------------------------------ */
/* From the histogram of the top-hat (every other row): the tapes' level,
 * the value exceeded by the brightest few hundred pixels of a 320x240
 * frame (about the area of its tapes; in proportion to the frame), and the
 * noise: the median and the 90th percentile, the top-hat of the wall. */
/* hist[] counts row[0], row[2], row[4] ... of a row of w bytes: on a
 * little-endian machine (x86, ARM) the even bytes of each 8-byte word are
 * taken by shifts, one load for four of them. */
static void hist_even(const unsigned char *row, int w, int *hist) {
  int x = 0;
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
  for (; x + 8 <= w; x += 8) {
    uint64_t v;
    memcpy(&v, row + x, sizeof v);
    hist[v & 0xff]++;
    hist[(v >> 16) & 0xff]++;
    hist[(v >> 32) & 0xff]++;
    hist[(v >> 48) & 0xff]++;
  }
#endif
  for (; x < w; x += 2)
    hist[row[x]]++;
}

static void levels(const dig_tapes *t, double *level, double *m50,
                   double *m90) {
  int hist[256] = {0}, total = 0;
  /* every fourth row, every other column: the quantiles need no more */
  for (int y = 0; y < t->h; y += 4) {
    const unsigned char *row = t->th + (size_t)y * t->w;
    hist_even(row, t->w, hist);
    total += (t->w + 1) / 2;
  }
  int want = total / 2000 + 3, sum = 0, v;
  for (v = 255; v > 0; v--) {
    sum += hist[v];
    if (sum >= want)
      break;
  }
  *level = v;
  sum = 0;
  *m50 = *m90 = 0;
  int got50 = 0;
  for (v = 0; v < 256; v++) {
    sum += hist[v];
    if (!got50 && sum >= total / 2)
      *m50 = v, got50 = 1;
    if (sum >= total - total / 10) {
      *m90 = v;
      break;
    }
  }
}

static void mask_roi(dig_tapes *t, const int *roi) {
  if (roi[2] <= 0)
    return;
  int pad = 3;
  for (int y = roi[1] - pad; y < roi[1] + roi[3] + pad; y++)
    for (int x = roi[0] - pad; x < roi[0] + roi[2] + pad; x++)
      if (x >= 0 && y >= 0 && x < t->w && y < t->h)
        t->th[(size_t)y * t->w + x] = 0;
}

static int grow(dig_tapes *t, int need) {
  if (need <= t->cap)
    return KIP_OK;
  int cap = t->cap;
  while (cap < need)
    cap *= 2;
  dig_px *c = realloc(t->cand, sizeof *c * (size_t)cap);
  if (c)
    t->cand = c;
  float *p = realloc(t->pts, 3 * sizeof *p * (size_t)cap);
  if (p)
    t->pts = p;
  if (!c || !p)
    return kip_error(KIP_ESYSTEM, "out of memory");
  t->cap = cap;
  return KIP_OK;
}

/* The largest byte of p[0..n): lane by lane over blocks of 32 bytes, then
 * across the lanes, loops of fixed length that the compiler turns into
 * vector max instructions.  Most rows of a frame, and most blocks of a row
 * that holds a tape, hold no pixel above the weak threshold: one look at
 * their largest byte passes them by. */
static inline unsigned char max_byte(const unsigned char *p, int n) {
  unsigned char lane[32] = {0}, m = 0;
  int x = 0;
  for (; x + 32 <= n; x += 32)
    for (int i = 0; i < 32; i++)
      lane[i] = p[x + i] > lane[i] ? p[x + i] : lane[i];
  for (int i = 0; i < 32; i++)
    m = lane[i] > m ? lane[i] : m;
  for (; x < n; x++)
    m = p[x] > m ? p[x] : m;
  return m;
}

/* flag[i] = 1 where p[i] >= t, 0 elsewhere, i < 32 (vector compares: the
 * two arrays do not overlap). */
static void flag32(unsigned char *restrict flag,
                   const unsigned char *restrict p, unsigned char t) {
  for (int i = 0; i < 32; i++)
    flag[i] = p[i] >= t;
}

static void candidate(dig_tapes *t, const unsigned char *row,
                      const unsigned char *raw, int x, int y,
                      unsigned char strong, int *n) {
  t->cand[(*n)++] =
      (dig_px){(uint16_t)x, (uint16_t)y, row[x], (uint8_t)(raw[x] - row[x])};
  if (row[x] >= strong)
    t->mask[(size_t)y * t->w + x] = 1;
}

/* Every pixel at or above the weak threshold, in row order; the strong
 * ones marked in t->mask (1).  A row's pixels are flagged (0 or 1) in
 * blocks of 32 (vector compares), and its blocks and 8-byte words of flags
 * without one are passed by whole. */
DIG_VECTOR_CLONES static int candidates(dig_tapes *t, const unsigned char *raw,
                                        unsigned char weak,
                                        unsigned char strong, int *n) {
  *n = 0;
  unsigned char *flag = t->flag;
  for (int y = 0; y < t->h; y++) {
    const unsigned char *row = t->th + (size_t)y * t->w;
    const unsigned char *raw_row = raw + (size_t)y * t->w;
    if (max_byte(row, t->w) < weak)
      continue;
    /* at most a row's pixels more */
    if (*n + t->w > t->cap && grow(t, *n + t->w))
      return KIP_ESYSTEM;
    int x0 = 0;
    for (; x0 + 32 <= t->w; x0 += 32)
      flag32(flag + x0, row + x0, weak);
    for (; x0 < t->w; x0++)
      flag[x0] = row[x0] >= weak;
    for (x0 = 0; x0 < t->w; x0 += 32) {
      uint64_t v[4]; /* flag has 32 bytes to spare */
      memcpy(v, flag + x0, sizeof v);
      if (!(v[0] | v[1] | v[2] | v[3]))
        continue;
      for (int q = 0; q < 4; q++) {
        if (!v[q])
          continue;
        int x1 = x0 + 8 * q + 8 < t->w ? x0 + 8 * q + 8 : t->w;
        for (int x = x0 + 8 * q; x < x1; x++)
          if (flag[x])
            candidate(t, row, raw_row, x, y, strong, n);
      }
    }
  }
  return KIP_OK;
}

/* A weak pixel is kept only within two pixels of a strong one: the rim of
 * a tape, not the speckle of the wall.  Away from the frame's left and
 * right edges each row of the 5 x 5 box is one 4-byte word and a byte. */
static int near_strong(const dig_tapes *t, int x, int y) {
  int y0 = y > 2 ? y - 2 : 0, y1 = y + 2 < t->h ? y + 2 : t->h - 1;
  if (x >= 2 && x + 2 < t->w) {
    for (int yy = y0; yy <= y1; yy++) {
      const unsigned char *m = t->mask + (size_t)yy * t->w + x - 2;
      uint32_t q;
      memcpy(&q, m, sizeof q);
      if (q || m[4])
        return 1;
    }
    return 0;
  }
  int x0 = x > 2 ? x - 2 : 0, x1 = x + 2 < t->w ? x + 2 : t->w - 1;
  for (int yy = y0; yy <= y1; yy++) {
    const unsigned char *m = t->mask + (size_t)yy * t->w;
    for (int xx = x0; xx <= x1; xx++)
      if (m[xx])
        return 1;
  }
  return 0;
}

/* ---- strokes: connected strong pixels ------------------------------------ */
/* Runs of strong pixels in a row, joined to the runs of the row above
 * that touch them (8-connected) by union-find. */
static int find_root(int *parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

static int runs_grow(dig_tapes *t, int need) {
  if (need <= t->run_cap)
    return KIP_OK;
  int cap = t->run_cap ? t->run_cap : 256;
  while (cap < need)
    cap *= 2;
  int *a = realloc(t->run_y, sizeof *a * (size_t)cap);
  if (a)
    t->run_y = a;
  int *b = realloc(t->run_x0, sizeof *b * (size_t)cap);
  if (b)
    t->run_x0 = b;
  int *c = realloc(t->run_x1, sizeof *c * (size_t)cap);
  if (c)
    t->run_x1 = c;
  int *d = realloc(t->run_first, sizeof *d * (size_t)cap);
  if (d)
    t->run_first = d;
  int *e = realloc(t->parent, sizeof *e * (size_t)cap);
  if (e)
    t->parent = e;
  int *f = realloc(t->comp, sizeof *f * (size_t)cap);
  if (f)
    t->comp = f;
  if (!a || !b || !c || !d || !e || !f)
    return kip_error(KIP_ESYSTEM, "out of memory");
  t->run_cap = cap;
  return KIP_OK;
}

/* Label the strong pixels of cand[0..n) (row order): t->labels holds
 * 1..*ncomp at each strong pixel.  Returns a status. */
static int label_strong(dig_tapes *t, int n, int *ncomp) {
  int nr = 0, prev_lo = 0, prev_hi = 0, cur_lo = 0, last_y = -2;
  for (int i = 0; i < n;) {
    const dig_px *p = &t->cand[i];
    if (!t->mask[(size_t)p->y * t->w + p->x]) {
      i++;
      continue;
    }
    int j = i + 1;
    while (j < n && t->cand[j].y == p->y &&
           t->cand[j].x == t->cand[j - 1].x + 1 &&
           t->mask[(size_t)p->y * t->w + t->cand[j].x])
      j++;
    if (runs_grow(t, nr + 1))
      return KIP_ESYSTEM;
    if (p->y != last_y) {
      /* a new row: the runs of the row above are [cur_lo, nr) if it was
       * the row just above */
      if (p->y == last_y + 1)
        prev_lo = cur_lo, prev_hi = nr;
      else
        prev_lo = prev_hi = nr;
      cur_lo = nr;
      last_y = p->y;
    }
    t->run_y[nr] = p->y;
    t->run_x0[nr] = p->x;
    t->run_x1[nr] = t->cand[j - 1].x;
    t->run_first[nr] = i;
    t->parent[nr] = nr;
    for (int r = prev_lo; r < prev_hi; r++)
      if (t->run_x1[r] >= t->run_x0[nr] - 1 &&
          t->run_x0[r] <= t->run_x1[nr] + 1) {
        int a = find_root(t->parent, r), b = find_root(t->parent, nr);
        if (a != b)
          t->parent[a > b ? a : b] = a < b ? a : b;
      }
    nr++;
    i = j;
  }
  int nc = 0;
  for (int r = 0; r < nr; r++) {
    int root = find_root(t->parent, r);
    t->comp[r] = root == r ? ++nc : t->comp[root];
    int first = t->run_first[r];
    for (int x = t->run_x0[r]; x <= t->run_x1[r]; x++)
      t->labels[(size_t)t->run_y[r] * t->w + x] = t->comp[r];
    (void)first;
  }
  t->nruns = nr;
  *ncomp = nc;
  return KIP_OK;
}

static void add_px(dig_moments *m, double x, double y, double w) {
  m->w += w;
  m->x += w * x;
  m->y += w * y;
  m->xx += w * x * x;
  m->xy += w * x * y;
  m->yy += w * y * y;
}

/* The line of the pixels, then again without the ends: a tape's ends are
 * where a limb in front cuts it, or its cut end meets the pixel grid, at
 * an angle to the tape, and would tilt the line. */
static void fit_pixels(const float *p, int m, double trim, dig_seg *s) {
  for (int pass = 0; pass < 2; pass++) {
    double lo = s->s0 + trim, hi = s->s1 - trim;
    dig_moments mm = {0, 0, 0, 0, 0, 0};
    for (int i = 0; i < m; i++) {
      double x = p[3 * i], y = p[3 * i + 1];
      if (pass) {
        double q = (x - s->cx) * s->ux + (y - s->cy) * s->uy;
        if (q < lo || q > hi)
          continue;
      }
      add_px(&mm, x, y, p[3 * i + 2]);
    }
    if (mm.w <= 0)
      return;
    double cx0 = s->cx, cy0 = s->cy, ux0 = s->ux, uy0 = s->uy;
    s->m = mm;
    dig_seg_fit(s);
    if (pass == 0) {
      s->s0 = INFINITY;
      s->s1 = -INFINITY;
      for (int i = 0; i < m; i++) {
        double q = (p[3 * i] - s->cx) * s->ux + (p[3 * i + 1] - s->cy) * s->uy;
        s->s0 = dig_min(s->s0, q);
        s->s1 = dig_max(s->s1, q);
      }
      if (s->s1 - s->s0 < 4 * trim + 2)
        return; /* too short to trim */
    } else {
      /* keep the full extent, about the new centroid */
      double ex0 = cx0 + s->s0 * ux0, ey0 = cy0 + s->s0 * uy0;
      double ex1 = cx0 + s->s1 * ux0, ey1 = cy0 + s->s1 * uy0;
      double a = (ex0 - s->cx) * s->ux + (ey0 - s->cy) * s->uy;
      double b2 = (ex1 - s->cx) * s->ux + (ey1 - s->cy) * s->uy;
      s->s0 = dig_min(a, b2);
      s->s1 = dig_max(a, b2);
    }
  }
}

/* The component a kept weak pixel belongs to: a labelled 8-neighbour's. */
static int rim_label(const dig_tapes *t, int x, int y) {
  for (int dy = -1; dy <= 1; dy++)
    for (int dx = -1; dx <= 1; dx++) {
      int xx = x + dx, yy = y + dy;
      if (xx < 0 || yy < 0 || xx >= t->w || yy >= t->h)
        continue;
      int l = t->labels[(size_t)yy * t->w + xx];
      if (l > 0)
        return l;
    }
  return 0;
}

/* Each component's pixels (strong and rim) in t->pts, grouped by label:
 * start[l] .. start[l + 1]. */
static int group_strokes(dig_tapes *t, const dig_px *ev, const int *lab, int m,
                         int nc, int *start, double weak) {
  for (int l = 0; l <= nc + 1; l++)
    start[l] = 0;
  for (int i = 0; i < m; i++)
    if (lab[i] > 0)
      start[lab[i] + 1]++;
  for (int l = 1; l <= nc + 1; l++)
    start[l] += start[l - 1];
  int *fill = malloc(sizeof *fill * (size_t)(nc + 1));
  if (!fill)
    return kip_error(KIP_ESYSTEM, "out of memory");
  memcpy(fill, start, sizeof *fill * (size_t)(nc + 1));
  for (int i = 0; i < m; i++) {
    if (lab[i] <= 0)
      continue;
    int k = fill[lab[i]]++;
    t->pts[3 * k] = (float)(ev[i].x + 0.5);
    t->pts[3 * k + 1] = (float)(ev[i].y + 0.5);
    t->pts[3 * k + 2] = (float)(ev[i].v - weak);
  }
  free(fill);
  return KIP_OK;
}

int dig_tapes_find(dig_tapes *t, const dig_tapes_cfg *cfg, const kip_frame *f,
                   dig_seg *segs, int cap, int *nseg, dig_evidence *ev,
                   dig_px **pool, size_t *pool_n, size_t *pool_cap) {
  *nseg = 0;
  int st = dig_tophat(f, cfg->tophat, t->th, &t->tophat);
  if (st)
    return st;

  mask_roi(t, cfg->mask_roi);
  double level, m50, m90;
  levels(t, &level, &m50, &m90);
  /* weak: clear of the wall's top-hat by twice its spread; strong: a
   * fraction of the tapes' level, and clear of the weak */
  double weak = dig_max(cfg->floor * 0.5, m90 + 2 * dig_max(1, m90 - m50));
  double strong = dig_max(dig_max(cfg->floor, cfg->frac * level), weak + 4);
  if (strong > 255)
    strong = 255;
  if (weak > strong - 2)
    weak = strong - 2;
  ev->level = (float)level;
  ev->noise = (float)dig_max(0.5, m90 - m50);
  ev->weak = (float)weak;
  ev->strong = (float)strong;
  int n;
  if ((st = candidates(t, f->px, (unsigned char)ceil(weak),
                       (unsigned char)ceil(strong), &n)))
    return st;
  /* the kept pixels, appended to the take's pool */
  if (*pool_n + (size_t)n > *pool_cap) {
    size_t c = *pool_cap ? *pool_cap : 65536;
    while (c < *pool_n + (size_t)n)
      c *= 2;
    dig_px *p = realloc(*pool, sizeof *p * c);
    if (!p)
      return kip_error(KIP_ESYSTEM, "out of memory");
    *pool = p;
    *pool_cap = c;
  }
  /* the strokes only when they are wanted (cap > 0) */
  int ncomp = 0;
  if (cap > 0 && (st = label_strong(t, n, &ncomp)))
    return st;
  dig_px *out = *pool + *pool_n;
  int *lab = malloc(sizeof *lab * (size_t)(n + 1));
  int *start = malloc(sizeof *start * (size_t)(ncomp + 2));
  if (!lab || !start) {
    free(lab), free(start);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  int m = 0;
  for (int i = 0; i < n; i++) {
    const dig_px *p = &t->cand[i];
    size_t at = (size_t)p->y * t->w + p->x;
    int l = t->labels[at];
    if (!t->mask[at]) {
      if (!near_strong(t, p->x, p->y))
        continue;
      l = cap > 0 ? -rim_label(t, p->x, p->y) : 0; /* a stroke's rim */
    }
    out[m] = *p;
    lab[m++] = l < 0 ? -l : l;
  }
  ev->px = *pool_n;
  ev->n = m;
  *pool_n += (size_t)m;
  /* the strokes */
  st = group_strokes(t, out, lab, m, ncomp, start, weak);
  for (int l = 1; !st && l <= ncomp && *nseg < cap; l++) {
    int k0 = start[l], k1 = start[l + 1], npx = 0;
    for (int k = k0; k < k1; k++)
      npx += t->pts[3 * k + 2] >= strong - weak;
    if (npx < cfg->min_px || k1 - k0 < 3)
      continue;
    dig_seg *s = &segs[*nseg];
    memset(s, 0, sizeof *s);
    s->npx = npx;
    fit_pixels(t->pts + 3 * k0, k1 - k0, cfg->trim, s);
    if (s->m.w <= 0)
      continue;
    double len = s->s1 - s->s0;
    if (len < cfg->min_elong * dig_max(1.0, 2 * s->resid))
      continue;
    (*nseg)++;
  }
  /* clear what this frame marked */
  for (int i = 0; i < n; i++) {
    size_t at = (size_t)t->cand[i].y * t->w + t->cand[i].x;
    t->mask[at] = 0;
    t->labels[at] = 0;
  }
  free(lab);
  free(start);
  return st;
}

/* ---- the tapes' width, from the first frames ------------------------------
 */
static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* The median width of the long, straight strokes of frame f seen with an
 * element of k: sqrt(12) times their RMS spread across the line (exact for
 * a sharp-edged tape), or NaN when there are none. */
static double stroke_width(dig_tapes *t, const dig_tapes_cfg *cfg,
                           const kip_frame *f, int k) {
  dig_tapes_cfg c = *cfg;
  c.tophat = k;
  dig_seg segs[64];
  int n;
  dig_evidence ev;
  dig_px *pool = NULL;
  size_t pn = 0, pc = 0;
  int st = dig_tapes_find(t, &c, f, segs, 64, &n, &ev, &pool, &pn, &pc);
  free(pool);
  if (st)
    return NAN;
  double w[64];
  int m = 0;
  for (int i = 0; i < n; i++) {
    double len = segs[i].s1 - segs[i].s0;
    if (len >= 8 * segs[i].resid && len >= 10)
      w[m++] = sqrt(12.0) * segs[i].resid;
  }
  if (m == 0)
    return NAN;
  qsort(w, (size_t)m, sizeof *w, cmp_double);
  return w[m / 2];
}

static int odd_at_least(double x, int lo, int hi) {
  int k = 2 * (int)floor(x / 2) + 1;
  return k < lo ? lo : k > hi ? hi : k;
}

int dig_tape_scale(dig_tapes *t, const dig_tapes_cfg *cfg, const kip_frame *f,
                   int *k, double *width) {
  /* A generous element first, so that a wide tape is seen whole; then the
   * element that just holds a tape and its blurred edges, seen again. */
  int kk = odd_at_least(dig_max(5, dig_min(f->w, f->h) / 24.0), 5, 99);
  double w = NAN;
  for (int it = 0; it < 3; it++) {
    double wi = stroke_width(t, cfg, f, kk);
    if (isnan(wi))
      break;
    w = wi;
    int next = odd_at_least(2 * w, 5, 99);
    if (next == kk)
      break;
    kk = next;
  }
  *k = kk;
  *width = w;
  return KIP_OK;
}
