/* The chain fit: phi, theta, psi of one frame from the pixels of its tapes.
 *
 * The take's chain (dig_geom: the bar, where the shoulder and the hip lie,
 * how far beside its link line each tape runs, where along it each tape
 * starts and ends, how wide it is) predicts, for any three link angles,
 * the segments the tapes must cover.  Each link's line is fitted to the
 * pixels inside its predicted segment (its window): the pixels are cut
 * into cross-sections one pixel apart along the tape, the centre of each
 * cross-section is its pixels' weighted mean distance from the line, and
 * a robust straight-line fit through the centres moves the line; the
 * window moves with it, a few times over.
 *
 * Only whole cross-sections count.  One whose window another link's
 * window crosses (a tape crossing or lying along another: the merged
 * blobs of a stroke finder) is left out whole, on both tapes, so that
 * neither is pulled toward the other; one with too little weight (a tape
 * cut lengthwise or at a slant by a limb in front, or its ends) or too
 * wide a spread (something else in it) is left out too.  What is left is
 * unbiased, and its scatter about the line says how well the line is
 * placed: the fit's variance of the direction, the first part of the
 * frame's sd (uncert.c).
 *
 * Where the link should be comes from its track (the previous frames)
 * and from a scan of the pixels around its joint by direction (every
 * strong ridge through the joint is a candidate), so a lost link is found
 * again and a second, equally good candidate is seen: the frame is then
 * ambiguous, NaN, never a choice between two answers. */
#include "digitize.h"

#include "kip_error.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { SCAN_BINS = 360, MAX_CAND = 5 };

/* The fit's thresholds, tuned on the tuning scenes (tests/scenes/t_*):
 * every one is a fraction of the tape's own measure or a pixel or two. */
/* A whole cross-section carries at least this share of the reference
 * weight ... */
static const double WHOLE = 0.6;
/* ... the reference being this frame's own upper quartile, but no less
 * than this share of the take's usual weight (at this frame's level) */
static const double OWN_SHARE = 0.5;
/* another tape's edge: more than this share of a cross-section's weight
 * within FLANK_PX beside its window */
static const double FLANK_PX = 1.5, FLANK_SHARE = 0.2;
/* cut along its length: narrower than NARROW of the take's usual spread
 * (GRID_NARROW along the pixel grid, which alone makes a tape lying along
 * it look narrower: fewer pixels share its edges) */
static const double NARROW = 0.8, GRID_NARROW = 0.6;
/* something beside it: wider than WIDE_F x the usual spread + WIDE_PX */
static const double WIDE_F = 1.5, WIDE_PX = 0.5;
/* the window: half the tape's width and this margin each side */
static const double HALF_MARGIN = 0.5;
/* too short: fewer whole cross-sections than this share of the tape */
static const double MIN_LEN = 0.35;
/* The final fit leaves out the cross-sections within END_TRIM of the
 * tape's width of its used span's ends (the caps, fit_step says why) when
 * it has more than END_TRIM_MIN whole ones.  On the random scenes of
 * tests/bench_sweep.sh (seed 8, the error model's weights as they were)
 * the RMS fell from 0.082 / 0.121 / 0.102 to 0.059 / 0.099 / 0.088
 * degrees and the z-scores' sd from 1.51 / 1.20 / 1.09 to 1.13 / 0.99 /
 * 0.93; on a scene with one round-capped arm tape phi's error sd halved.
 * On shorter tapes the two or so cross-sections taken from each end are a
 * large part of the line's leverage (its variance grows by (L / (L -
 * 2c))^3, 1.4 at L = 20): trimmed from 7 up, frames of the dim, blurred
 * and 320x240 scenes (seed 9's fifth, seed 7's tenth, h_dim32) turned
 * valid and a degree off at reported sds of 0.30-0.38 degrees, where
 * from 30 up none did. */
#define END_TRIM 0.25
#define END_TRIM_MIN 30
/* A tape moving while the shutter is open is a smear (dig_blur): a band
 * that widens with the link's turn toward its far end, and with its
 * joint's motion all along.  The centre of each cross-section still lies
 * on the line at mid-exposure, so the fit stands; what the smear beyond
 * a tape's width changes is how wide a whole cross-section is (and how
 * narrow one cut lengthwise) and how far the line may lie from its joint
 * (which moved too).  BLUR_JOINT: px of joint tolerance per px of that
 * smear at the tape's widest. */
static const double BLUR_JOINT = 0.5;

/* ---- geometry of one link's window ----------------------------------- */
typedef struct window {
  dig_line L;
  double nx, ny; /* normal (-uy, ux) */
  double ax, ay; /* anchor: bar, shoulder or hip */
  double t0;     /* anchor coordinate of the line's point: u . (c - A) */
  double lo, hi; /* anchor coordinates of the window's ends */
  double half;   /* half-width, px */
  int active;
} window;

static void window_set(window *w, const dig_line *L, double ax, double ay,
                       double lo, double hi, double half) {
  w->L = *L;
  w->nx = -L->uy;
  w->ny = L->ux;
  w->ax = ax;
  w->ay = ay;
  w->t0 = L->ux * (L->cx - ax) + L->uy * (L->cy - ay);
  w->lo = lo;
  w->hi = hi;
  w->half = half;
  w->active = 1;
}

/* Is the cross-section of window a at anchor coordinate s (its full width)
 * touched by window b? */
static inline int contested(const window *a, double s, const window *b) {
  double t = s - a->t0;
  double qx = a->L.cx + t * a->L.ux, qy = a->L.cy + t * a->L.uy;
  double d = b->nx * (qx - b->L.cx) + b->ny * (qy - b->L.cy);
  double tilt = fabs(a->nx * b->nx + a->ny * b->ny);
  if (fabs(d) - a->half * tilt > b->half)
    return 0;
  double sb = b->L.ux * (qx - b->ax) + b->L.uy * (qy - b->ay);
  double reach = a->half * sqrt(dig_max(0, 1 - tilt * tilt));
  return sb >= b->lo - reach && sb <= b->hi + reach;
}

/* ---- the fit of one link ---------------------------------------------- */
typedef struct bin {
  double w, wd, wdd, ws;
  double d1, d2; /* unweighted sums of d and d^2: the noise's lever */
  double wf;     /* weight just beside the window: another tape's edge */
  int base;      /* the highest opening under its tape pixels (grey) */
  int top;       /* the brightest of them, raw (grey) */
  int n;
  int contested;
} bin;

typedef struct fit_work {
  bin *bins;
  char *use;
  double *tmp;
  double *cache; /* 3 cap: fit_step's centres and weights */
  int *index;    /* cap: their cross-sections */
  int cap;
  dig_px *sub; /* the pixels near the window being fitted */
  int sub_cap;
  struct hit *hit; /* sub_cap: those bin_pixels finds in its window */
  /* The frame's pixels come in row order: row[y] is the first in row y or
   * after it, y = 0..rows (rows = 0: not in order, every search reads
   * them all).  A window or a scan reads only the rows it can reach. */
  int *row;
  int rows, row_cap;
} fit_work;

/* The row index of the frame's pixels px[0..n). */
static int index_rows(fit_work *fw, const dig_px *px, int n) {
  fw->rows = 0;
  int rows = n ? px[n - 1].y + 1 : 0;
  for (int i = 1; i < n; i++)
    if (px[i].y < px[i - 1].y)
      return KIP_OK; /* not in row order: no index */
  if (rows + 1 > fw->row_cap) {
    int *r = realloc(fw->row, sizeof *r * (size_t)(rows + 1));
    if (!r)
      return kip_error(KIP_ESYSTEM, "out of memory");
    fw->row = r;
    fw->row_cap = rows + 1;
  }
  int i = 0;
  for (int y = 0; y <= rows; y++) {
    while (i < n && px[i].y < y)
      i++;
    fw->row[y] = i;
  }
  fw->rows = rows;
  return KIP_OK;
}

/* The pixels of px[0..*n) whose centres can lie between image heights
 * y0 and y1: *first and *n narrowed to the rows between them (a row's
 * margin each side for rounding), all of them without an index. */
static void rows_between(const fit_work *fw, double y0, double y1, int *first,
                         int *n) {
  *first = 0;
  if (fw->rows == 0 || !(y0 <= y1))
    return;
  double lo = dig_max(0, floor(y0 - 0.5) - 1), hi = ceil(y1 - 0.5) + 1;
  if (lo >= fw->rows || hi < 0) {
    *n = 0;
    return;
  }
  int r0 = (int)lo, r1 = hi >= fw->rows ? fw->rows - 1 : (int)hi;
  *first = fw->row[r0];
  *n = fw->row[r1 + 1] - *first;
}

/* A pixel in a window (bin_pixels): where it lies across and along the
 * line, which pixel and which slice. */
typedef struct hit {
  double d, s;
  int i, k;
} hit;

static int work_sub(fit_work *fw, int n) {
  if (n <= fw->sub_cap)
    return KIP_OK;
  dig_px *p = realloc(fw->sub, sizeof *p * (size_t)n);
  if (p)
    fw->sub = p;
  hit *h = p ? realloc(fw->hit, sizeof *h * (size_t)n) : NULL;
  if (!h)
    return kip_error(KIP_ESYSTEM, "out of memory");
  fw->hit = h;
  fw->sub_cap = n;
  return KIP_OK;
}

/* The k-th smallest of v[0..n) (v is reordered): Hoare's selection, in
 * place of a sort for a median or a quartile. */
static inline double kth(double *v, int n, int k) {
  int lo = 0, hi = n - 1;
  while (lo < hi) {
    double pivot = v[(lo + hi) / 2];
    int i = lo, j = hi;
    while (i <= j) {
      while (v[i] < pivot)
        i++;
      while (v[j] > pivot)
        j--;
      if (i <= j) {
        double t = v[i];
        v[i] = v[j], v[j] = t;
        i++, j--;
      }
    }
    if (k <= j)
      hi = j;
    else if (k >= i)
      lo = i;
    else
      break;
  }
  return v[k];
}

static int work_bins(fit_work *fw, int n) {
  if (n <= fw->cap)
    return KIP_OK;
  bin *b = realloc(fw->bins, sizeof *b * (size_t)n);
  if (b)
    fw->bins = b;
  char *u = realloc(fw->use, (size_t)n);
  if (u)
    fw->use = u;
  double *t = realloc(fw->tmp, sizeof *t * (size_t)n);
  if (t)
    fw->tmp = t;
  double *c = realloc(fw->cache, 3 * sizeof *c * (size_t)n);
  if (c)
    fw->cache = c;
  int *x = realloc(fw->index, sizeof *x * (size_t)n);
  if (x)
    fw->index = x;
  if (!b || !u || !t || !c || !x)
    return kip_error(KIP_ESYSTEM, "out of memory");
  fw->cap = n;
  return KIP_OK;
}

/* The pixels of window w (every other active window in others[0..no)
 * contests cross-sections) binned along it. */
/* The cross-sections are the image's columns (a tape nearer the
 * horizontal) or rows (nearer the vertical) the window crosses: each then
 * holds exactly the pixels of one slice of the tape, whatever its angle,
 * where slices cut square to it would hold one or two diagonal rows of
 * pixels by turns.  The column or row of cross-section k is origin + k. */
static int slice_axis(const window *w, int *origin, int *nb, int cap) {
  int ax = fabs(w->L.ux) >= fabs(w->L.uy) ? 0 : 1;
  double u = ax ? w->L.uy : w->L.ux, c = ax ? w->L.cy : w->L.cx;
  double p0 = c + (w->lo - w->t0) * u, p1 = c + (w->hi - w->t0) * u;
  *origin = (int)floor(dig_min(p0, p1));
  *nb = (int)ceil(dig_max(p0, p1)) - *origin + 1;
  if (*nb > cap)
    *nb = cap;
  return ax;
}

/* The pixels of window w (every other active window in others[0..no)
 * contests cross-sections) binned into its slices; *nb their number.
 * hits has room for n (the window's pixels, found once for both passes). */
DIG_VECTOR_CLONES static void bin_pixels(const dig_px *px, int n, float weak,
                                         const window *w, double flank,
                                         const window *others, int no, bin *b,
                                         int cap, int *nbp, hit *hits) {
  int origin, nb;
  int ax = slice_axis(w, &origin, &nb, cap);
  *nbp = nb;
  memset(b, 0, sizeof *b * (size_t)nb);
  double u = ax ? w->L.uy : w->L.ux, c = ax ? w->L.cy : w->L.cx;
  for (int k = 0; k < nb; k++) {
    double s = w->t0 + (origin + k + 0.5 - c) / u; /* the slice's centre */
    for (int o = 0; o < no && !b[k].contested; o++)
      if (others[o].active && contested(w, s, &others[o]))
        b[k].contested = 1;
  }
  double ux = w->L.ux, uy = w->L.uy;
  /* A pixel's weight is the share of it the tape covers, the same scale
   * for every pixel of its cross-section: its top-hat over what the tape
   * would give it there (the slice's brightest pixel less the opening
   * under this one), at most 1, times the slice's brightest above its
   * highest opening.  The top-hat alone weighs a pixel by the tape's
   * contrast with what lies beneath, and the opening follows the level
   * beside the tape on each side: a tape nearly as wide as a slim limb,
   * or at the body's outline, has the dark body on one side and a
   * brighter strip or the wall on the other, its weight tilts across it,
   * and its centre moves toward the darker side by a tenth of a pixel or
   * more, by an amount that changes with the limb's direction
   * (tests/cli/film_slim_limb.sh).  A tape's cover is 1 across its
   * interior whatever lies beside it; its rim pixels count for the share
   * of them it covers.  Where both sides are alike this is the top-hat
   * itself.  A first pass finds the window's pixels (once, for both: a
   * tenth of the line fits' instructions on the sample take went to
   * finding them twice) and each slice's brightest and highest opening;
   * the window's flanks, only another tape's edge, keep the top-hat.
   *
   * Not yet right at the body's outline: where the wall lies within the
   * square element's reach beyond one rim, the opening under the whole
   * cross-section is the wall's level, the darker side's rim counts for
   * less of the tape than it holds, and a tape running along the outline
   * leans by up to a fifth of a degree (seed 9's seventh random scene,
   * tests/bench_sweep.sh: its torso tape 0.068 m toward the back; theta
   * 0.155 degrees RMS, its z-scores' sd 3.2; with the shutter open 0.2
   * and no texture 0.076 and 3.2, and 0.013 and 1.0 with the wall as grey
   * as the body).  Measured against the grey just past each pixel's
   * nearest edge instead (the least of three past the evidence), that
   * scene came to 0.097 degrees, but the 36 scenes of seeds 8, 9 and 10
   * were worse (RMS up 4-28 % per angle and seed): a pixel beside the
   * tape is noisier than the opening, and the least share of cover that
   * counts must then be the darker side's on both, which throws away more
   * of each rim.  The same levels averaged over each side of a
   * cross-section did not help: there the outline runs through the rim
   * pixels themselves. */
  int m = 0;
  for (int i = 0; i < n; i++) {
    double x = px[i].x + 0.5 - w->L.cx, y = px[i].y + 0.5 - w->L.cy;
    double d = w->nx * x + w->ny * y;
    if (fabs(d) > w->half + flank)
      continue;
    double s = ux * x + uy * y + w->t0;
    if (s < w->lo || s >= w->hi)
      continue;
    int k = (ax ? px[i].y : px[i].x) - origin;
    if (k < 0 || k >= nb || !(px[i].v > weak))
      continue;
    hits[m++] = (hit){d, s, i, k};
    if (fabs(d) > w->half)
      continue;
    bin *q = &b[k];
    q->base = px[i].o > q->base ? px[i].o : q->base;
    int r = px[i].v + px[i].o;
    q->top = r > q->top ? r : q->top;
  }
  for (int j = 0; j < m; j++) {
    const dig_px *p = &px[hits[j].i];
    double d = hits[j].d, s = hits[j].s;
    bin *q = &b[hits[j].k];
    if (fabs(d) > w->half) {
      q->wf += p->v - weak;
      continue;
    }
    double cov = q->top > p->o ? (double)p->v / (q->top - p->o) : 1;
    double v = dig_min(cov, 1) * (q->top - q->base) - weak;
    if (v <= 0)
      continue;
    q->w += v;
    q->wd += v * d;
    q->wdd += v * d * d;
    q->ws += v * s;
    q->d1 += d;
    q->d2 += d * d;
    q->n++;
  }
}

typedef struct fit_opts {
  double wref;   /* weight of a whole cross-section (0: from this frame) */
  double lat;    /* lateral sd of a sharp one (0: not known yet) */
  double wide;   /* the take's usual one, blur and all */
  double wfrac;  /* least weight of a whole one, fraction of wref */
  double width;  /* px: the tape's width */
  dig_blur blur; /* its smear */
} fit_opts;

/* The smear beyond the tape's width across the cross-section at anchor
 * coordinate s. */
static inline double smear_at(const fit_opts *o, double s) {
  return dig_max(0, fabs(o->blur.d0 + o->blur.d1 * s) - o->width);
}

/* The used cross-sections within cut (anchor units) of the used span's
 * ends left out of use; *lo, *hi the span before. */
static void trim_ends(const bin *b, int nb, double cut, char *use, int *m,
                      int *ntrim, double *lo, double *hi) {
  for (int k = 0; k < nb; k++)
    if (use[k]) {
      double s = b[k].ws / b[k].w;
      *lo = dig_min(*lo, s), *hi = dig_max(*hi, s);
    }
  for (int k = 0; k < nb; k++) {
    if (!use[k])
      continue;
    double s = b[k].ws / b[k].w;
    if (s < *lo + cut || s > *hi - cut)
      use[k] = 0, --*m, ++*ntrim;
  }
}

/* One step: whole cross-sections, a robust weighted line through their
 * centres; the line moved to it.  Returns the number of cross-sections
 * used, and fills f. */
DIG_VECTOR_CLONES static int fit_step(fit_work *fw, window *w, bin *b, int nb,
                                      const fit_opts *o, dig_link_fit *f,
                                      int final) {
  /* the reference weight: the take's whole cross-section at this frame's
   * level, or before that is known this frame's upper quartile */
  double wref = o->wref;
  double *tmp = fw->tmp;
  double own = OWN_SHARE;
  if (!(wref > 0) || own > 0) {
    int nt = 0;
    for (int k = 0; k < nb; k++)
      if (!b[k].contested && b[k].w > 0)
        tmp[nt++] = b[k].w;
    if (nt == 0)
      return 0;
    double q = kth(tmp, nt, (3 * nt) / 4);
    wref = own > 0 && wref > 0 ? dig_max(q, own * wref) : q;
  }
  /* within ten degrees of a pixel axis the grid narrows a tape */
  double s2 = fabs(2 * w->L.ux * w->L.uy);
  double narrow_f = s2 < sin(20 * M_PI / 180) ? GRID_NARROW : NARROW;
  f->ncont = f->npart = f->nrej = f->ntrim = 0;
  f->nbins = nb;
  char *use = fw->use;
  int m = 0;
  for (int k = 0; k < nb; k++) {
    use[k] = 0;
    if (b[k].w <= 0)
      continue;
    /* another tape's edge beside it, or a window crossing it */
    if (b[k].contested || (final && b[k].wf > FLANK_SHARE * b[k].w)) {
      f->ncont++;
      continue;
    }
    double mean = b[k].wd / b[k].w;
    double sd = sqrt(dig_max(0, b[k].wdd / b[k].w - mean * mean));
    /* a smeared cross-section: its spread a uniform band of the smear
     * beside the tape's own */
    double e = smear_at(o, b[k].ws / b[k].w), e2 = e * e / 12;
    double narrow = narrow_f * sqrt(o->lat * o->lat + e2);
    /* too little weight, or too narrow: the tape cut by a limb in front
     * (not the weight the smear spreads thin: that lets in lines a
     * degree off in the 32 frames/s scene's fastest frames) */
    if (b[k].w < o->wfrac * wref || (final && o->lat > 0 && sd < narrow)) {
      f->npart++;
      continue;
    }
    if (final && o->lat > 0 &&
        sd > WIDE_F * sqrt(o->wide * o->wide + e2) + WIDE_PX) {
      f->nrej++;
      continue; /* something beside the tape in it */
    }
    use[k] = 1;
    m++;
  }
  /* The tape's ends out of the final fit: a column or row through an end
   * cuts its butt or round cap askew, so the cut's centre lies off the
   * axis by up to the cap's size times the line's slope, and such cuts
   * heavy enough to pass as whole lean the line.  The tape's extent (and
   * nfull, for the tests of how much of it was seen) stays the untrimmed
   * one: from the trimmed extent the next fit's window shrinks, and the
   * tape with it, frame by frame. */
  double ext_lo = INFINITY, ext_hi = -INFINITY;
  if (final && m > END_TRIM_MIN)
    trim_ends(b, nb, END_TRIM * o->width, use, &m, &f->ntrim, &ext_lo, &ext_hi);
  /* the used cross-sections' centres (anchor coordinate from the line's
   * point, distance) and weights, in order, for the rounds of the fit */
  double *ct = fw->cache, *cd = ct + nb, *cw = cd + nb;
  int *ck = fw->index, nc = 0;
  for (int k = 0; k < nb; k++)
    if (use[k]) {
      ct[nc] = b[k].ws / b[k].w - w->t0, cd[nc] = b[k].wd / b[k].w;
      cw[nc] = b[k].w, ck[nc++] = k;
    }
  double beta = 0, alpha = 0, sig2 = 0, sxx = 0, tbar = 0;
  for (int round = 0; round < 3 && m >= 3; round++) {
    double W = 0, St = 0, Sd = 0;
    for (int j = 0; j < nc; j++)
      W += cw[j], St += cw[j] * ct[j], Sd += cw[j] * cd[j];
    tbar = St / W;
    double dbar = Sd / W, Stt = 0, Std = 0;
    for (int j = 0; j < nc; j++) {
      double t = ct[j] - tbar;
      Stt += cw[j] * t * t, Std += cw[j] * t * (cd[j] - dbar);
    }
    if (!(Stt > 0))
      break;
    beta = Std / Stt;
    alpha = dbar - beta * tbar;
    sxx = Stt;
    /* residuals; robust scale; the outliers out */
    double ss = 0;
    for (int j = 0; j < nc; j++) {
      double r = cd[j] - alpha - beta * ct[j];
      tmp[j] = fabs(r);
      ss += cw[j] * r * r;
    }
    sig2 = ss / W * m / dig_max(1, m - 2);
    double scale = 1.4826 * kth(tmp, nc, nc / 2);
    double cut = dig_max(3.5 * scale, 0.35);
    int dropped = 0, kept = 0;
    for (int j = 0; j < nc; j++) {
      if (fabs(cd[j] - alpha - beta * ct[j]) > cut) {
        use[ck[j]] = 0, m--, f->nrej++, dropped++;
        continue;
      }
      ct[kept] = ct[j], cd[kept] = cd[j], cw[kept] = cw[j], ck[kept++] = ck[j];
    }
    nc = kept;
    if (!dropped)
      break;
  }
  if (m < 3 || !(sxx > 0)) {
    f->nfull = m;
    return m < 0 ? 0 : m;
  }
  /* the noise's share: a pixel's weight off by one grey level moves its
   * cross-section's centre by (d - m) / W, so the centre's variance per
   * unit noise variance is sum (d - m)^2 / W^2, and the slope's the
   * weighted sum of those over the cross-sections (dig_link_fit.var_noise) */
  double vn = 0;
  /* and the statistics of what was used, in the same pass */
  double W = 0, L = 0, lo = INFINITY, hi = -INFINITY, acn = 0, acd = 0;
  double prev_r = NAN;
  int npx = 0, prev_k = -10;
  f->mw = f->mx = f->my = f->mxx = f->mxy = f->myy = 0;
  for (int j = 0; j < nc; j++) {
    const bin *q = &b[ck[j]];
    double X = w->L.cx + ct[j] * w->L.ux + cd[j] * w->nx;
    double Y = w->L.cy + ct[j] * w->L.uy + cd[j] * w->ny;
    f->mw += cw[j], f->mx += cw[j] * X, f->my += cw[j] * Y;
    f->mxx += cw[j] * X * X, f->mxy += cw[j] * X * Y, f->myy += cw[j] * Y * Y;
    double t = ct[j] - tbar, mk = cd[j];
    double lever = q->d2 - 2 * mk * q->d1 + q->n * mk * mk;
    vn += q->w * q->w * t * t * lever / (q->w * q->w);
    double r = cd[j] - alpha - beta * ct[j];
    double sd = sqrt(dig_max(0, q->wdd / q->w - mk * mk));
    W += q->w;
    L += q->w * sd;
    npx += q->n;
    double s = q->ws / q->w;
    lo = dig_min(lo, s), hi = dig_max(hi, s);
    acd += r * r;
    if (ck[j] == prev_k + 1)
      acn += r * prev_r;
    prev_r = r, prev_k = ck[j];
  }
  f->var_noise = vn / (sxx * sxx);
  f->nfull = m + f->ntrim;
  f->npx = npx;
  f->weight = W;
  f->lat = L / W;
  lo = dig_min(lo, ext_lo), hi = dig_max(hi, ext_hi);
  f->s_lo = lo;
  f->s_hi = hi;
  f->resid = sqrt(sig2 * (m - 2) / m);
  f->ac1 = acd > 0 ? acn / acd : 0;
  f->var = sig2 * (W / m) / sxx; /* per-bin weights normalised to mean 1 */
  /* move the line */
  double nx = w->nx, ny = w->ny;
  dig_line *Ln = &f->line;
  Ln->cx = w->L.cx + alpha * nx;
  Ln->cy = w->L.cy + alpha * ny;
  double ux = w->L.ux + beta * nx, uy = w->L.uy + beta * ny, un = hypot(ux, uy);
  Ln->ux = ux / un;
  Ln->uy = uy / un;
  f->angle = atan2(Ln->uy, Ln->ux);
  for (int e = 0; e < 2; e++) {
    double t = (e ? hi : lo) - w->t0;
    f->end[2 * e] = Ln->cx + t * Ln->ux;
    f->end[2 * e + 1] = Ln->cy + t * Ln->uy;
  }
  return m;
}

/* ---- the chain -------------------------------------------------------- */
/* The anchor of link k and the line the chain predicts for it at image
 * angle a, given the links before it (fits[0..k)). */
static void chain_anchor(const dig_geom *G, const dig_link_fit *fits, int k,
                         double *ax, double *ay) {
  if (k == DIG_ARM) {
    *ax = G->bx, *ay = G->by;
    return;
  }
  const dig_line *A = &fits[DIG_ARM].line;
  /* the shoulder: on the arm line, rs from the bar's foot on it */
  double t = A->ux * (G->bx - A->cx) + A->uy * (G->by - A->cy);
  double sx = A->cx + (t + G->rs) * A->ux, sy = A->cy + (t + G->rs) * A->uy;
  if (k == DIG_TORSO) {
    *ax = sx, *ay = sy;
    return;
  }
  /* the hip: rh down the shoulder-hip line, which runs beside the torso
   * tape's (fitted) line by the tape's offset */
  const dig_line *T = &fits[DIG_TORSO].line;
  double ts = T->ux * (sx - T->cx) + T->uy * (sy - T->cy);
  double nx = -T->uy, ny = T->ux;
  *ax = T->cx + (ts + G->rh) * T->ux - G->off * nx;
  *ay = T->cy + (ts + G->rh) * T->uy - G->off * ny;
}

static double link_offset(const dig_geom *G, int k) {
  return k == DIG_TORSO ? G->off : k == DIG_LEGS ? G->off3 : 0;
}

static void predicted_line(const dig_geom *G, int k, double ax, double ay,
                           double a, dig_line *L) {
  double o = link_offset(G, k);
  L->ux = cos(a);
  L->uy = sin(a);
  L->cx = ax - o * L->uy;
  L->cy = ay + o * L->ux;
}

/* How far the fitted line lies from where the chain puts it, px, signed
 * (to the left of the line's direction positive). */
static double joint_miss(const dig_geom *G, int k, double ax, double ay,
                         const dig_line *L) {
  double d = -L->uy * (ax - L->cx) + L->ux * (ay - L->cy);
  return d + link_offset(G, k);
}

/* The widest smear across link k's tape: at one of its ends. */
static double smear_max(const dig_geom *G, int k, dig_blur b) {
  return dig_max(fabs(b.d0 + b.d1 * G->e0[k]), fabs(b.d0 + b.d1 * G->e1[k]));
}

static double half_width(const dig_geom *G, int k, dig_blur b) {
  return 0.5 * G->width[k] + HALF_MARGIN + 0.5 * smear_max(G, k, b);
}

/* How far link k's line may lie from its joint, the smear beyond the
 * tape's width allowed for (zero on a sharp take). */
static double joint_tol(const dig_geom *G, int k, dig_blur b) {
  return G->tol_joint[k] +
         BLUR_JOINT * dig_max(0, smear_max(G, k, b) - G->width[k]);
}

/* Where across a wide band about the line L the tape lies: the peak of
 * its pixels' weight by distance from the line (half-pixel bins, smoothed
 * over a pixel), the one nearest the line among those at least half as
 * high as the highest.  The chain puts a line only to within its joint's
 * tolerance; the window that follows is a tape wide. */
DIG_VECTOR_CLONES static void capture(const dig_px *px, int n, float weak,
                                      dig_line *L, double ax, double ay,
                                      double lo, double hi, double band) {
  enum { NB = 256 };
  double h[NB], sm[NB];
  double step = 0.5;
  int nb = (int)ceil(2 * band / step);
  if (nb > NB)
    nb = NB, step = 2 * band / NB;
  memset(h, 0, sizeof h);
  double nx = -L->uy, ny = L->ux;
  double t0 = L->ux * (L->cx - ax) + L->uy * (L->cy - ay);
  for (int i = 0; i < n; i++) {
    double x = px[i].x + 0.5 - L->cx, y = px[i].y + 0.5 - L->cy;
    double d = nx * x + ny * y;
    if (fabs(d) >= band)
      continue;
    double s = L->ux * x + L->uy * y + t0;
    if (s < lo || s >= hi)
      continue;
    int b = (int)((d + band) / step);
    if (b >= 0 && b < nb)
      h[b] += px[i].v - weak;
  }
  double top = 0;
  for (int b = 0; b < nb; b++) {
    sm[b] = h[b] + 0.5 * ((b > 0 ? h[b - 1] : 0) + (b + 1 < nb ? h[b + 1] : 0));
    top = dig_max(top, sm[b]);
  }
  if (!(top > 0))
    return;
  int best = -1;
  double bd = INFINITY;
  for (int b = 0; b < nb; b++) {
    if (sm[b] < 0.5 * top || (b > 0 && sm[b - 1] > sm[b]) ||
        (b + 1 < nb && sm[b + 1] > sm[b]))
      continue;
    double d = (b + 0.5) * step - band;
    if (fabs(d) < fabs(bd))
      bd = d, best = b;
  }
  if (best < 0)
    return;
  L->cx += bd * nx;
  L->cy += bd * ny;
}

/* The pixels of px[0..n) within band of the line L and between anchor
 * coordinates lo and hi, into out (which may be px). */
DIG_VECTOR_CLONES static int near_line(const dig_px *px, int n,
                                       const dig_line *L, double ax, double ay,
                                       double lo, double hi, double band,
                                       dig_px *out) {
  double nx = -L->uy, ny = L->ux;
  double t0 = L->ux * (L->cx - ax) + L->uy * (L->cy - ay);
  int m = 0;
  for (int i = 0; i < n; i++) {
    double x = px[i].x + 0.5 - L->cx, y = px[i].y + 0.5 - L->cy;
    if (fabs(nx * x + ny * y) > band)
      continue;
    double s = L->ux * x + L->uy * y + t0;
    if (s < lo || s > hi)
      continue;
    out[m++] = px[i];
  }
  return m;
}

/* The rows near_line can find pixels of L in (rows_between). */
static void band_rows(const fit_work *fw, const dig_line *L, double ax,
                      double ay, double lo, double hi, double band, int *first,
                      int *n) {
  double t0 = L->ux * (L->cx - ax) + L->uy * (L->cy - ay);
  double y0 = L->cy + (lo - t0) * L->uy, y1 = L->cy + (hi - t0) * L->uy;
  double across = band * fabs(L->ux);
  rows_between(fw, dig_min(y0, y1) - across, dig_max(y0, y1) + across, first,
               n);
}

/* Distance from point p to the segment a-b. */
static double seg_dist(double px, double py, double ax, double ay, double bx,
                       double by) {
  double dx = bx - ax, dy = by - ay, l2 = dx * dx + dy * dy;
  double t = l2 > 0 ? ((px - ax) * dx + (py - ay) * dy) / l2 : 0;
  t = t < 0 ? 0 : t > 1 ? 1 : t;
  return hypot(px - ax - t * dx, py - ay - t * dy);
}

/* Can window w come within band of the segment of line L between anchor
 * coordinates lo and hi?  (Segments that do not cross are nearest at an
 * end of one of them.) */
static int may_touch(const window *w, const dig_line *L, double ax, double ay,
                     double lo, double hi, double band) {
  double t0 = L->ux * (L->cx - ax) + L->uy * (L->cy - ay);
  double p0x = L->cx + (lo - t0) * L->ux, p0y = L->cy + (lo - t0) * L->uy;
  double p1x = L->cx + (hi - t0) * L->ux, p1y = L->cy + (hi - t0) * L->uy;
  double q0x = w->L.cx + (w->lo - w->t0) * w->L.ux,
         q0y = w->L.cy + (w->lo - w->t0) * w->L.uy;
  double q1x = w->L.cx + (w->hi - w->t0) * w->L.ux,
         q1y = w->L.cy + (w->hi - w->t0) * w->L.uy;
  /* do they cross? */
  double d1 = (p1x - p0x) * (q0y - p0y) - (p1y - p0y) * (q0x - p0x);
  double d2 = (p1x - p0x) * (q1y - p0y) - (p1y - p0y) * (q1x - p0x);
  double d3 = (q1x - q0x) * (p0y - q0y) - (q1y - q0y) * (p0x - q0x);
  double d4 = (q1x - q0x) * (p1y - q0y) - (q1y - q0y) * (p1x - q0x);
  if (d1 * d2 <= 0 && d3 * d4 <= 0)
    return 1;
  double d = dig_min(dig_min(seg_dist(p0x, p0y, q0x, q0y, q1x, q1y),
                             seg_dist(p1x, p1y, q0x, q0y, q1x, q1y)),
                     dig_min(seg_dist(q0x, q0y, p0x, p0y, p1x, p1y),
                             seg_dist(q1x, q1y, p0x, p0y, p1x, p1y)));
  return d <= band + w->half + 2;
}

/* Fit link k from the line L0 (its window's ends from the geometry),
 * with the other windows contesting.  The first steps use every
 * cross-section that has weight in a doubled window (the start may be a
 * few pixels off at the far end); the last ones the whole cross-sections
 * only. */
DIG_VECTOR_CLONES static int
fit_link(fit_work *fw, const dig_px *px, int n, float weak, const dig_geom *G,
         int k, const dig_line *L0, double ax, double ay, const window *others,
         int no, double wref, dig_blur smear, int from_fit, dig_link_fit *f) {
  double margin = 0.5 * G->width[k] + 2;
  double lo = G->e0[k] - margin, hi = G->e1[k] + margin;
  int nb = (int)ceil(hi - lo) + 4; /* room for the slices */
  if (nb < 3)
    return 0;
  if (work_bins(fw, nb))
    return -1;
  dig_line L = *L0;
  /* the pixels the window can reach: a band about the start, as wide as
   * the capture needs, then about the captured line as the steps need */
  double cband =
      from_fit ? 0 : joint_tol(G, k, smear) + half_width(G, k, smear);
  double band = 1.25 * half_width(G, k, smear) + 1.5 + 2 + 0.03 * fabs(hi);
  if (work_sub(fw, n))
    return -1;
  int first;
  band_rows(fw, &L, ax, ay, lo - 2, hi + 2, cband + band, &first, &n);
  n = near_line(px + first, n, &L, ax, ay, lo - 2, hi + 2, cband + band,
                fw->sub);
  px = fw->sub;
  if (!from_fit) {
    capture(px, n, weak, &L, ax, ay, lo, hi, cband);
    n = near_line(px, n, &L, ax, ay, lo - 2, hi + 2, band, fw->sub);
  }
  /* the other windows that can reach this one at all */
  window near[DIG_NLINKS];
  int nn = 0;
  for (int o = 0; o < no; o++)
    if (others[o].active && may_touch(&others[o], &L, ax, ay, lo, hi, band))
      near[nn++] = others[o];
  others = near;
  no = nn;
  /* cut lengthwise is narrower than a sharp tape; a smear's
   * cross-sections are wider (fit_step) */
  double lat = G->lat0[k] > 0 ? G->lat0[k] : G->lat[k];
  fit_opts o = {wref, lat, G->lat[k], WHOLE, G->width[k], smear};
  int m = 0;
  memset(f, 0, sizeof *f);
  for (int it = from_fit ? 1 : 0; it < 4; it++) {
    int final = it >= 1;
    window w;
    double half = half_width(G, k, smear);
    window_set(&w, &L, ax, ay, lo, hi, final ? half : 1.25 * half);
    int nbw;
    bin_pixels(px, n, weak, &w, final ? FLANK_PX : 0, others, no, fw->bins, nb,
               &nbw, fw->hit);
    fit_opts oo = o;
    if (!final)
      oo.wfrac = 0.05, oo.lat = 0;
    dig_link_fit g = *f;
    m = fit_step(fw, &w, fw->bins, nbw, &oo, &g, final);
    if (m < 3) {
      f->nfull = m;
      f->ncont = g.ncont, f->npart = g.npart, f->nrej = g.nrej, f->nbins = nb;
      return m;
    }
    double da = fabs(remainder(g.angle - atan2(L.uy, L.ux), 2 * M_PI));
    double dd = fabs(-L.uy * (g.line.cx - L.cx) + L.ux * (g.line.cy - L.cy));
    *f = g;
    L = g.line;
    if (da < 1e-4 && dd < 0.02) {
      if (final)
        break;
      it = 0; /* settled already: the whole cross-sections next */
    }
  }
  f->line = L;
  f->smear = smear_max(G, k, smear);
  f->ax = ax, f->ay = ay;
  f->joint_miss = joint_miss(G, k, ax, ay, &L);
  f->joint_dev = fabs(f->joint_miss);
  return m;
}

/* ---- candidates by direction ------------------------------------------ */
/* Fast atan2 (max error about 1e-4 rad): the scan only bins directions. */
static inline double fast_atan2(double y, double x) {
  double ax = fabs(x), ay = fabs(y);
  double mx = ax > ay ? ax : ay, mn = ax > ay ? ay : ax;
  if (mx == 0)
    return 0;
  double a = mn / mx, s = a * a;
  double r = ((-0.0464964749 * s + 0.15931422) * s - 0.327622764) * s * a + a;
  if (ay > ax)
    r = M_PI / 2 - r;
  if (x < 0)
    r = M_PI - r;
  return y < 0 ? -r : r;
}

/* The directions from the joint (ax, ay) along which lines at the link's
 * offset carry the most tape weight within the link's reach, outside the
 * windows of the links already placed: at most MAX_CAND, strongest
 * first. */
DIG_VECTOR_CLONES static int scan(const fit_work *fw, const dig_px *px, int n,
                                  float weak, float strong, const dig_geom *G,
                                  int k, double ax, double ay,
                                  const window *placed, int np, double *cand) {
  double hist[SCAN_BINS], sm[SCAN_BINS];
  memset(hist, 0, sizeof hist);
  double o = link_offset(G, k);
  double margin = 0.5 * G->width[k] + 2;
  double lo = dig_max(0, G->e0[k] - margin), hi = G->e1[k] + margin;
  double r2lo = lo * lo + o * o, r2hi = hi * hi + o * o;
  int first;
  rows_between(fw, ay - sqrt(r2hi), ay + sqrt(r2hi), &first, &n);
  px += first;
  for (int i = 0; i < n; i++) {
    if (px[i].v < strong)
      continue; /* the ridges' cores are enough to find them */
    double x = px[i].x + 0.5, y = px[i].y + 0.5;
    double qx = x - ax, qy = y - ay, r2 = qx * qx + qy * qy;
    if (r2 < r2lo || r2 > r2hi || r2 <= o * o)
      continue;
    int mine = 1;
    for (int p = 0; p < np && mine; p++) {
      const window *w = &placed[p];
      double dx = x - w->L.cx, dy = y - w->L.cy;
      double d = w->nx * dx + w->ny * dy;
      double s = w->L.ux * dx + w->L.uy * dy + w->t0;
      if (fabs(d) <= w->half && s >= w->lo && s <= w->hi)
        mine = 0;
    }
    if (!mine)
      continue;
    double r = sqrt(r2);
    double a = fast_atan2(qy, qx) - (o != 0 ? asin(o / r) : 0);
    int b = (int)floor(a / (2 * M_PI) * SCAN_BINS);
    b %= SCAN_BINS;
    if (b < 0)
      b += SCAN_BINS;
    hist[b] += (px[i].v - weak) * r; /* far pixels point more sharply */
  }
  /* smooth over about two degrees: a running sum round the circle */
  const int hw = 2;
  double run = 0;
  for (int d = -hw; d <= hw; d++)
    run += hist[(d + SCAN_BINS) % SCAN_BINS];
  for (int b = 0; b < SCAN_BINS; b++) {
    sm[b] = run;
    int in = b + hw + 1, out = b - hw;
    run += hist[in < SCAN_BINS ? in : in - SCAN_BINS] -
           hist[out >= 0 ? out : out + SCAN_BINS];
  }
  double top = 0; /* (the sums are finite: no NaN to pass by) */
  for (int b = 0; b < SCAN_BINS; b++)
    if (sm[b] > top)
      top = sm[b];
  if (!(top > 0))
    return 0;
  int nc = 0;
  double val[MAX_CAND];
  const int nbhd = 6; /* a peak is the highest within six degrees */
  for (int b = 0; b < SCAN_BINS; b++) {
    /* a ridge much weaker than the strongest cannot carry a line as well
     * supported (place_link's second candidate): not worth a fit */
    if (sm[b] < 0.5 * top)
      continue;
    int peak = 1;
    for (int d = 1; d <= nbhd && peak; d++)
      if (sm[(b + d) % SCAN_BINS] > sm[b] ||
          sm[(b - d + SCAN_BINS) % SCAN_BINS] >= sm[b])
        peak = 0;
    if (!peak)
      continue;
    /* keep the strongest MAX_CAND, sorted */
    double a = (b + 0.5) * 2 * M_PI / SCAN_BINS;
    int pos = nc < MAX_CAND ? nc : MAX_CAND;
    while (pos > 0 && val[pos - 1] < sm[b])
      pos--;
    if (pos >= MAX_CAND)
      continue;
    for (int q = (nc < MAX_CAND ? nc : MAX_CAND - 1); q > pos; q--)
      cand[q] = cand[q - 1], val[q] = val[q - 1];
    cand[pos] = a;
    val[pos] = sm[b];
    if (nc < MAX_CAND)
      nc++;
  }
  return nc;
}

/* ---- one frame -------------------------------------------------------- */
struct dig_chain {
  fit_work fw;
};

int dig_chain_new(dig_chain **c) {
  *c = calloc(1, sizeof **c);
  return *c ? KIP_OK : kip_error(KIP_ESYSTEM, "out of memory");
}

void dig_chain_free(dig_chain *c) {
  if (!c)
    return;
  free(c->fw.bins);
  free(c->fw.use);
  free(c->fw.tmp);
  free(c->fw.cache);
  free(c->fw.index);
  free(c->fw.sub);
  free(c->fw.hit);
  free(c->fw.row);
  free(c);
}

static double wref_of(const dig_geom *G, const dig_evidence *ev, int k) {
  if (!(G->wfull[k] > 0) || !(G->level > 0))
    return 0;
  return G->wfull[k] * ev->level / G->level;
}

/* Is a candidate's fit one the chain allows: enough of the tape, and
 * where the joint puts it? */
static int plausible(const dig_geom *G, int k, const dig_link_fit *f,
                     dig_blur smear) {
  double need = G->nfull[k] > 0 ? 0.3 * G->nfull[k] : 6;
  return f->nfull >= need && f->joint_dev <= joint_tol(G, k, smear);
}

/* Choose link k's line among the candidates (the track's prediction and
 * the scan's directions): the best supported one the track allows; a
 * second about as good and clearly different makes the link ambiguous. */
static int place_link(dig_chain *c, const dig_px *px, int n,
                      const dig_evidence *ev, const dig_geom *G, int k,
                      double pred, dig_blur smear, dig_link_fit *fits,
                      window *placed, int np) {
  double ax, ay;
  chain_anchor(G, fits, k, &ax, &ay);
  double cand[MAX_CAND + 1];
  int nc =
      scan(&c->fw, px, n, ev->weak, ev->strong, G, k, ax, ay, placed, np, cand);
  if (!isnan(pred)) {
    /* the track's own direction first; a scan's ridge within a few
     * degrees of it is the same line, started less well (the scan bins
     * directions by the degree) */
    int m = 0;
    for (int i = 0; i < nc; i++)
      if (fabs(remainder(cand[i] - pred, 2 * M_PI)) >= 3 * M_PI / 180)
        cand[m++] = cand[i];
    memmove(cand + 1, cand, sizeof *cand * (size_t)m);
    cand[0] = pred;
    nc = m + 1;
  }
  dig_link_fit best, second, f;
  int nbest = 0, nsecond = 0;
  memset(&best, 0, sizeof best);
  memset(&second, 0, sizeof second);
  int any_plausible_far = 0, contested = 0;
  for (int i = 0; i < nc; i++) {
    dig_line L0;
    predicted_line(G, k, ax, ay, cand[i], &L0);
    int m = fit_link(&c->fw, px, n, ev->weak, G, k, &L0, ax, ay, placed, np,
                     wref_of(G, ev, k), smear, 0, &f);
    if (m < 0)
      return -1;
    if (f.ncont > f.nfull)
      contested = 1;
    if (m < 3 || !plausible(G, k, &f, smear))
      continue;
    if (!isnan(pred) &&
        fabs(remainder(f.angle - pred, 2 * M_PI)) > G->max_jump) {
      any_plausible_far = 1;
      continue;
    }
    /* the same line found from two starts is one candidate */
    if (nbest && fabs(remainder(f.angle - best.angle, 2 * M_PI)) < 0.02)
      continue;
    if (nsecond && fabs(remainder(f.angle - second.angle, 2 * M_PI)) < 0.02)
      continue;
    if (!nbest || f.weight > best.weight) {
      second = best, nsecond = nbest;
      best = f, nbest = 1;
    } else if (!nsecond || f.weight > second.weight) {
      second = f, nsecond = 1;
    }
  }
  if (!nbest) {
    fits[k].reason = any_plausible_far ? DIG_AMBIGUOUS
                     : contested       ? DIG_MERGED
                                       : DIG_HIDDEN;
    return 0;
  }
  fits[k] = best;
  fits[k].reason = DIG_OK;
  if (nsecond && second.weight >= 0.5 * best.weight &&
      fabs(remainder(second.angle - best.angle, 2 * M_PI)) > 4 * M_PI / 180)
    fits[k].reason = DIG_AMBIGUOUS;
  return 1;
}

/* Does window b cross any cross-section of window a (tested every pixel
 * along a)? */
static int touches(const window *a, const window *b) {
  if (!a->active || !b->active)
    return 0;
  for (double s = a->lo + 0.5; s < a->hi; s += 1)
    if (contested(a, s, b))
      return 1;
  return 0;
}

/* The three windows of a placed chain (inactive where a link is not). */
static void windows_of(const dig_geom *G, const dig_link_fit *fits,
                       const dig_blur *smear, window *w) {
  for (int k = 0; k < DIG_NLINKS; k++) {
    w[k].active = 0;
    if (fits[k].reason != DIG_OK && fits[k].reason != DIG_AMBIGUOUS &&
        !dig_usable(&fits[k]))
      continue;
    if (fits[k].nfull < 3)
      continue;
    double ax, ay;
    chain_anchor(G, fits, k, &ax, &ay);
    double margin = 0.5 * G->width[k] + 2;
    window_set(&w[k], &fits[k].line, ax, ay, G->e0[k] - margin,
               G->e1[k] + margin, half_width(G, k, smear[k]));
  }
}

/* Late in a kip-up the torso folds back along the arms (theta near pi),
 * its tape beside the arm's and meeting it at the shoulder.  Where the
 * torso's tape is then not told apart, its pixels are still there, merged
 * with the arm's near the shoulder and at a slant beside it further on,
 * and no window of the torso's contests them: the arm's line is pulled
 * off by degrees with a residual that looks like any other (scenes drawn
 * at random, tests/sweep_scenes.sh: arms 1-4.3 degrees off at a reported
 * sd of 0.1-0.4, the torso within 20-25 degrees of the arm's line, and
 * half or more of the arm's cross-sections with another tape's edge
 * beside them, ncont).  So the arm is not reported there.  The torso's
 * direction is its track's prediction, or the last angle seen between
 * the links carried over (the fold goes on while the torso is lost: 20
 * degrees missed frames 18-21 off the last angle seen).  Without the
 * second condition a fifth of the 1280x720 front-lit bench scene's
 * late arms went, clean ones (no edge beside 95 % of their
 * cross-sections); contesting the torso's predicted window instead left
 * other such frames a degree off. */
static const double FOLD_DEG = 25, FOLD_BESIDE = 0.5;

void dig_chain_folded(dig_link_fit *fits, double torso_dir) {
  dig_link_fit *a = &fits[DIG_ARM];
  if (a->reason != DIG_OK || dig_usable(&fits[DIG_TORSO]) || isnan(torso_dir))
    return;
  double rel = remainder(torso_dir - a->angle, M_PI);
  if (fabs(rel) < FOLD_DEG * M_PI / 180 && a->ncont >= FOLD_BESIDE * a->nfull)
    a->reason = DIG_MERGED;
}

/* Is this fit good enough to report?  A reason, or DIG_OK. */
static int judge(const dig_geom *G, int k, const dig_link_fit *f,
                 dig_blur smear) {
  double typ = G->nfull[k] > 0 ? G->nfull[k] : 0;
  if (f->nfull < 3)
    return f->ncont > f->npart ? DIG_MERGED : DIG_HIDDEN;
  /* too little of the tape: against the take's usual, and against the
   * tape's own length (a blurred take's usual is short itself) */
  double tlen = G->e1[k] - G->e0[k];
  if ((typ > 0 && f->nfull < 0.4 * typ) || f->nfull < MIN_LEN * tlen)
    return f->ncont + f->nrej > f->npart ? DIG_MERGED : DIG_HIDDEN;
  double span = f->s_hi - f->s_lo, tspan = G->e1[k] - G->e0[k];
  if (span < 0.35 * tspan)
    return f->ncont + f->nrej > f->npart ? DIG_MERGED : DIG_HIDDEN;
  /* structure: cross-sections that do not lie on a line */
  if (f->nrej > 0.25 * (f->nfull + f->nrej))
    return DIG_MERGED;
  if (G->resid[k] > 0 && f->resid > 3 * G->resid[k] + 0.15)
    return DIG_MERGED;
  if (f->joint_dev > joint_tol(G, k, smear))
    return DIG_AMBIGUOUS;
  return DIG_OK;
}

int dig_chain_frame(dig_chain *c, const dig_px *px, const dig_evidence *ev,
                    const dig_geom *G, const double *pred,
                    const dig_blur *smear, const dig_correction *const *manual,
                    double click_sd, dig_link_fit *fits) {
  window placed[DIG_NLINKS];
  int np = 0;
  for (int k = 0; k < DIG_NLINKS; k++) {
    memset(&fits[k], 0, sizeof fits[k]);
    fits[k].reason = DIG_DEPENDS;
  }
  if (index_rows(&c->fw, px, ev->n))
    return KIP_ESYSTEM;
  for (int k = 0; k < DIG_NLINKS; k++) {
    double ax, ay;
    if (manual && manual[k]) {
      chain_anchor(G, fits, k, &ax, &ay);
      if (!dig_manual_fit(manual[k], ax, ay, click_sd, &fits[k]))
        break; /* rejected by hand: nothing to hang the rest on */
      fits[k].ax = ax, fits[k].ay = ay;
    } else {
      int ok = place_link(c, px, ev->n, ev, G, k, pred[k], smear[k], fits,
                          placed, np);
      if (ok < 0)
        return KIP_ESYSTEM;
      if (!ok || fits[k].reason != DIG_OK)
        break;
    }
    chain_anchor(G, fits, k, &ax, &ay);
    double margin = 0.5 * G->width[k] + 2;
    window_set(&placed[np++], &fits[k].line, ax, ay, G->e0[k] - margin,
               G->e1[k] + margin, half_width(G, k, smear[k]));
  }
  /* together: every cross-section another link's window touches is out;
   * a link placed before a later one's window was known is fitted again
   * where that window crosses it */
  window w[DIG_NLINKS];
  windows_of(G, fits, smear, w);
  for (int k = 0; k < DIG_NLINKS; k++) {
    if (!w[k].active || fits[k].reason != DIG_OK)
      continue;
    window others[DIG_NLINKS - 1];
    int no = 0, crossed = 0;
    for (int j = 0; j < DIG_NLINKS; j++)
      if (j != k) {
        others[no++] = w[j];
        crossed |= j > k && touches(&w[k], &w[j]);
      }
    if (!crossed)
      continue;
    dig_link_fit f;
    int m = fit_link(&c->fw, px, ev->n, ev->weak, G, k, &fits[k].line, w[k].ax,
                     w[k].ay, others, no, wref_of(G, ev, k), smear[k], 1, &f);
    if (m < 0)
      return KIP_ESYSTEM;
    f.reason = DIG_OK;
    fits[k] = f;
  }
  for (int k = 0; k < DIG_NLINKS; k++) {
    if (fits[k].reason != DIG_OK)
      continue;
    fits[k].reason = judge(G, k, &fits[k], smear[k]);
  }
  return KIP_OK;
}
