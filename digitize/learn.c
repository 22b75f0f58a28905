/* The take's chain and the passes of the chain fit over the take.
 *
 * Where the shoulder and the hip lie, how far beside its link line each
 * tape runs, where along it each tape starts and ends and how wide it is
 * are the take's own: nothing is assumed of the renderer, the body or the
 * scale of the image.  A first guess comes from the strokes assigned to
 * the links (assign.c); every frame is then fitted with it (chain.c),
 * tracking each link from frame to frame, and the chain is learned again
 * from those fits, each figure a robust statistic over the frames
 * (medians and quantiles), before the final pass. */
#include "digitize.h"

#include "kip_error.h"

#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

static double take_level(const dig_frame *fr, int n, double *tmp) {
  int m = 0;
  for (int j = 0; j < n; j++)
    if (fr[j].ev.level > 0)
      tmp[m++] = fr[j].ev.level;
  return m ? dig_quantile(tmp, m, 0.5) : 0;
}

/* Tolerances that follow the take's scale: a line may lie from its joint
 * by a few tape widths, and by a fraction of the arm's length for where
 * the joint itself is uncertain (the torso flexes, the shoulder moves). */
static void tolerances(dig_geom *G, const dig_refs *R) {
  double arm = G->e1[DIG_ARM];
  G->tol_joint[DIG_ARM] = fmax(1.5, 0.5 * G->width[DIG_ARM]) + 1.0;
  G->tol_joint[DIG_TORSO] = fmax(3 * R->unit, 0.1 * arm);
  G->tol_joint[DIG_LEGS] = fmax(3 * R->unit, 0.15 * arm);
  G->max_jump = R->max_jump;
}

int dig_geom_from_strokes(const dig_frame *fr, int n, const dig_refs *R,
                          const dig_scales *C, dig_geom *G) {
  memset(G, 0, sizeof *G);
  double *v0 = malloc(sizeof *v0 * (size_t)(n + 1)),
         *v1 = malloc(sizeof *v1 * (size_t)(n + 1));
  if (!v0 || !v1) {
    free(v0), free(v1);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  G->bx = R->bx;
  G->by = R->by;
  G->rs = C->r_shoulder;
  G->off = C->t_off; /* side_dist(t, bar) = rs x + off, as here */
  G->rh = C->r_hip;
  for (int k = 0; k < DIG_NLINKS; k++)
    G->width[k] = R->width;
  /* the arm tapes' ends from the bar */
  int m = 0;
  for (int j = 0; j < n; j++) {
    const dig_seg *a = &fr[j].link[DIG_ARM];
    if (fr[j].reason[DIG_ARM] != DIG_OK)
      continue;
    double t = a->ux * (R->bx - a->cx) + a->uy * (R->by - a->cy);
    v0[m] = a->s0 - t;
    v1[m++] = a->s1 - t;
  }
  G->e0[DIG_ARM] = m ? fmax(0, dig_quantile(v0, m, 0.1)) : 0;
  G->e1[DIG_ARM] = m ? dig_quantile(v1, m, 0.9) : C->r_arm;
  G->e0[DIG_TORSO] = C->t_near;
  G->e1[DIG_TORSO] = C->t_near + C->t_len;
  /* the legs tape's ends from the hip: generous, learned from the fits */
  G->e0[DIG_LEGS] = 0;
  G->e1[DIG_LEGS] = 2.2 * C->t_len;
  G->level = take_level(fr, n, v0);
  tolerances(G, R);
  /* the strokes' chain is rough: its joints are trusted to a quarter of
   * the arm (the fits learn them better) */
  for (int k = DIG_TORSO; k < DIG_NLINKS; k++)
    G->tol_joint[k] = fmax(G->tol_joint[k], 0.25 * G->e1[DIG_ARM]);
  free(v0), free(v1);
  if (!(G->e1[DIG_ARM] > G->e0[DIG_ARM] + 3) ||
      !(G->e1[DIG_TORSO] > G->e0[DIG_TORSO] + 3))
    return kip_error(KIP_EINPUT, "the tapes' extents could not be learned");
  return KIP_OK;
}

/* ---- tracking -------------------------------------------------------------
 */
typedef struct track {
  double a[2];         /* last two image angles, unwrapped */
  double ax[2], ay[2]; /* the link's joint then */
  int j[2];
  int n;
} track;

/* Where the link should point in frame j; NaN when the track is too old
 * to say (then the scan alone finds it again). */
static double predict(const track *t, int j, int stride) {
  int gap = 3 * stride;
  if (t->n == 0 || j - t->j[1] > gap)
    return NAN;
  if (t->n == 1 || t->j[1] - t->j[0] > gap)
    return t->a[1];
  double rate = (t->a[1] - t->a[0]) / (t->j[1] - t->j[0]);
  return t->a[1] + rate * (j - t->j[1]);
}

/* The smear of a link that went from angle a0, joint (x0, y0) to a1,
 * (x1, y1) in dj frames: its joint's motion across it and its turn, over
 * the open share of a frame.  (Not from the tape's far ends: where along
 * it the last whole cross-section lies jumps by pixels from frame to
 * frame.) */
static dig_blur blur_between(double a0, double x0, double y0, double a1,
                             double x1, double y1, int dj, double shutter) {
  double nx = -sin(a1), ny = cos(a1);
  dig_blur b = {shutter * (nx * (x1 - x0) + ny * (y1 - y0)) / dj,
                shutter * remainder(a1 - a0, 2 * M_PI) / dj};
  return b;
}

/* The smear from the last two frames of the track (none if too old). */
static dig_blur smear(const track *t, int j, double shutter, int stride) {
  dig_blur none = {0, 0};
  if (t->n < 2 || j - t->j[1] > 2 * stride || t->j[1] - t->j[0] > 2 * stride)
    return none;
  return blur_between(t->a[0], t->ax[0], t->ay[0], t->a[1], t->ax[1], t->ay[1],
                      t->j[1] - t->j[0], shutter);
}

static void track_add(track *t, const dig_link_fit *g, int j) {
  double a = g->angle;
  if (t->n) {
    a = t->a[1] + remainder(a - t->a[1], 2 * M_PI);
    t->a[0] = t->a[1], t->j[0] = t->j[1];
    t->ax[0] = t->ax[1], t->ay[0] = t->ay[1];
  }
  t->a[1] = a, t->j[1] = j, t->ax[1] = g->ax, t->ay[1] = g->ay;
  if (t->n < 2)
    t->n++;
  if (t->n == 1)
    t->a[0] = a, t->j[0] = j, t->ax[0] = g->ax, t->ay[0] = g->ay;
}

/* One stretch of the take, frames [j0, j1), tracked from its start. */
typedef struct stretch {
  dig_frame *fr;
  int j0, j1, stride;
  const dig_px *pool;
  const dig_geom *G;
  const dig_refs *R;
  const dig_corrections *C;
  double click_sd;
  int st;
} stretch;

/* Where the torso points in a frame that did not find it: its track's
 * prediction, or the arm's line turned by the last angle seen between the
 * two (NaN when neither is known). */
static double torso_dir(const double *pred, const dig_link_fit *fits,
                        double theta_last) {
  if (!isnan(pred[DIG_TORSO]))
    return pred[DIG_TORSO];
  return fits[DIG_ARM].angle + theta_last;
}

static int fit_stretch(dig_frame *fr, int j0, int j1, const dig_px *pool,
                       const dig_geom *G, const dig_refs *R, int stride,
                       const dig_corrections *C, double click_sd) {
  dig_chain *c;
  int st = dig_chain_new(&c);
  if (st)
    return st;
  track tr[DIG_NLINKS];
  memset(tr, 0, sizeof tr);
  double theta_last = NAN; /* the last angle seen between arm and torso */
  for (int j = j0; j < j1 && !st; j++) {
    dig_frame *f = &fr[j];
    if (j % stride) {
      /* not fitted in this pass (a learning pass fits every stride-th) */
      for (int k = 0; k < DIG_NLINKS; k++) {
        memset(&f->fit[k], 0, sizeof f->fit[k]);
        f->fit[k].reason = DIG_DEPENDS;
      }
      continue;
    }
    if (f->flagged) {
      for (int k = 0; k < DIG_NLINKS; k++) {
        memset(&f->fit[k], 0, sizeof f->fit[k]);
        f->fit[k].reason = DIG_FLAGGED;
      }
      continue;
    }
    double pred[DIG_NLINKS];
    dig_blur sm[DIG_NLINKS];
    for (int k = 0; k < DIG_NLINKS; k++) {
      pred[k] = predict(&tr[k], j, stride);
      sm[k] = smear(&tr[k], j, R->shutter, stride);
    }
    const dig_correction *man[DIG_NLINKS] = {NULL, NULL, NULL};
    for (int k = 0; C && k < DIG_NLINKS; k++) {
      int i = dig_corrections_find(C, j, k);
      man[k] = i >= 0 ? &C->c[i] : NULL;
    }
    st = dig_chain_frame(c, pool + f->ev.px, &f->ev, G, pred, sm, man, click_sd,
                         f->fit);
    if (!st)
      dig_chain_folded(f->fit, torso_dir(pred, f->fit, theta_last));
    if (!st && dig_usable(&f->fit[DIG_ARM]) && dig_usable(&f->fit[DIG_TORSO]))
      theta_last = f->fit[DIG_TORSO].angle - f->fit[DIG_ARM].angle;
    for (int k = 0; k < DIG_NLINKS && !st; k++) {
      const dig_link_fit *g = &f->fit[k];
      if (!dig_usable(g))
        continue;
      track_add(&tr[k], g, j);
    }
  }
  dig_chain_free(c);
  return st;
}

static void *stretch_thread(void *arg) {
  stretch *s = arg;
  s->st = fit_stretch(s->fr, s->j0, s->j1, s->pool, s->G, s->R, s->stride, s->C,
                      s->click_sd);
  return NULL;
}

/* The take in two stretches, each tracked from its own start, the second
 * in a thread of its own: always two (a take long enough), so that the
 * result does not depend on how many cores there are. */
int dig_chain_pass(dig_frame *fr, int n, const dig_px *pool, const dig_geom *G,
                   const dig_refs *R, int stride, const dig_corrections *C,
                   double click_sd) {
  int h = n >= 40 ? (n / 2) / stride * stride : n;
  stretch b = {fr, h, n, stride, pool, G, R, C, click_sd, KIP_OK};
  pthread_t th;
  int threaded = h < n && pthread_create(&th, NULL, stretch_thread, &b) == 0;
  int st = fit_stretch(fr, 0, h, pool, G, R, stride, C, click_sd);
  if (h < n) {
    if (threaded)
      pthread_join(th, NULL);
    else
      stretch_thread(&b);
    if (!st)
      st = b.st;
  }
  return st;
}

int dig_refit_frame(dig_frame *fr, int n, int j, const dig_px *pool,
                    const dig_geom *G, const dig_refs *R,
                    const dig_corrections *C, double click_sd) {
  dig_chain *c;
  int st = dig_chain_new(&c);
  if (st)
    return st;
  track tr[DIG_NLINKS];
  memset(tr, 0, sizeof tr);
  double theta_last = NAN;
  for (int i = 0; i < j; i++)
    if (dig_usable(&fr[i].fit[DIG_ARM]) && dig_usable(&fr[i].fit[DIG_TORSO]))
      theta_last = fr[i].fit[DIG_TORSO].angle - fr[i].fit[DIG_ARM].angle;
  for (int i = j - 3 > 0 ? j - 3 : 0; i < j; i++)
    for (int k = 0; k < DIG_NLINKS; k++)
      if (dig_usable(&fr[i].fit[k]))
        track_add(&tr[k], &fr[i].fit[k], i);
  double pred[DIG_NLINKS];
  dig_blur sm[DIG_NLINKS];
  const dig_correction *man[DIG_NLINKS];
  for (int k = 0; k < DIG_NLINKS; k++) {
    pred[k] = predict(&tr[k], j, 1);
    sm[k] = smear(&tr[k], j, R->shutter, 1);
    int i = C ? dig_corrections_find(C, j, k) : -1;
    man[k] = i >= 0 ? &C->c[i] : NULL;
  }
  dig_frame *f = &fr[j];
  if (!f->flagged)
    st = dig_chain_frame(c, pool + f->ev.px, &f->ev, G, pred, sm, man, click_sd,
                         f->fit);
  if (!st && !f->flagged)
    dig_chain_folded(f->fit, torso_dir(pred, f->fit, theta_last));
  dig_chain_free(c);
  (void)n;
  return st;
}

/* ---- the chain again, from the fits ---------------------------------------
 */
/* The torso tape's line against the arm's: its signed distance from the
 * bar is -rs x - off, x the sine of the angle between the links (the
 * shoulder rs along the arm, the tape off beside the shoulder), fitted
 * over the frames where the links meet at a clear angle, robustly. */
static void fit_shoulder(const double *x, const double *y, int m, double *tmp,
                         double unit, dig_geom *G) {
  double r = G->rs, b = G->off, cut = INFINITY;
  for (int it = 0; it < 4; it++) {
    double s1 = 0, s2 = 0, s3 = 0, s4 = 0, s5 = 0;
    for (int i = 0; i < m; i++) {
      if (fabs(y[i] + r * x[i] + b) > cut)
        continue;
      s1 += 1, s2 += x[i], s3 += y[i], s4 += x[i] * x[i], s5 += x[i] * y[i];
    }
    double det = s1 * s4 - s2 * s2;
    if (s1 < 5 || !(fabs(det) > 0.02 * s1 * s1)) {
      /* The angles do not vary enough to tell rs from off (a swing, the
       * torso always near the arm's line): keep rs, and the offset is the
       * tape line's own distance, which then hardly depends on rs. */
      if (it == 0 && m >= 3) {
        for (int i = 0; i < m; i++)
          tmp[i] = -(y[i] + r * x[i]);
        G->off = dig_quantile(tmp, m, 0.5);
      }
      return;
    }
    double slope = (s1 * s5 - s2 * s3) / det;
    double icpt = (s3 - slope * s2) / s1;
    r = -slope, b = -icpt;
    for (int i = 0; i < m; i++)
      tmp[i] = fabs(y[i] + r * x[i] + b);
    cut = fmax(unit, 3 * 1.4826 * dig_quantile(tmp, m, 0.5));
  }
  if (r > 0) {
    G->rs = r;
    G->off = b;
  }
}

/* The lateral sd of link k's whole cross-sections where it was sharp:
 * the median over the frames whose fit allowed for less smear than the
 * tape's width (NaN when fewer than five). */
static double sharp_lat(const dig_frame *fr, int n, int k, double width,
                        double *tmp) {
  int m = 0;
  for (int j = 0; j < n; j++) {
    const dig_link_fit *f = &fr[j].fit[k];
    if (f->reason == DIG_OK && f->nfull >= 3 && f->smear <= width)
      tmp[m++] = f->lat;
  }
  return m >= 5 ? dig_quantile(tmp, m, 0.5) : NAN;
}

int dig_geom_from_fits(const dig_frame *fr, int n, const dig_refs *R,
                       dig_geom *G) {
  size_t sz = sizeof(double) * (size_t)(n + 1);
  double *a = malloc(sz), *b = malloc(sz), *c = malloc(sz), *d = malloc(sz);
  if (!a || !b || !c || !d) {
    free(a), free(b), free(c), free(d);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  G->level = take_level(fr, n, a);
  for (int k = 0; k < DIG_NLINKS; k++) {
    int m = 0;
    for (int j = 0; j < n; j++) {
      const dig_link_fit *f = &fr[j].fit[k];
      if (f->reason != DIG_OK || f->nfull < 3 || !(fr[j].ev.level > 0))
        continue;
      a[m] = f->s_lo;
      b[m] = f->s_hi;
      c[m] = f->lat;
      d[m++] = f->weight / f->nfull * G->level / fr[j].ev.level;
    }
    if (m < 5)
      continue;
    G->e0[k] = dig_quantile(a, m, 0.1) - 1;
    G->e1[k] = dig_quantile(b, m, 0.9) + 1;
    G->lat0[k] = sharp_lat(fr, n, k, G->width[k], a);
    G->lat[k] = dig_quantile(c, m, 0.5);
    if (!(G->lat0[k] > 0) || G->lat0[k] > G->lat[k])
      G->lat0[k] = G->lat[k];
    G->wfull[k] = dig_quantile(d, m, 0.5);
    /* the window: sharp-edged tape of the same spread, clear of the
     * take's blur by its own margin */
    G->width[k] = fmax(1.5, sqrt(12.0) * G->lat[k]);
    m = 0;
    for (int j = 0; j < n; j++) {
      const dig_link_fit *f = &fr[j].fit[k];
      if (f->reason != DIG_OK || f->nfull < 3)
        continue;
      a[m] = f->nfull;
      b[m] = f->resid;
      c[m++] = f->joint_dev;
    }
    G->nfull[k] = dig_quantile(a, m, 0.5);
    G->resid[k] = dig_quantile(b, m, 0.5);
  }
  /* the shoulder and the torso tape's offset */
  int m = 0;
  for (int j = 0; j < n; j++) {
    const dig_link_fit *A = &fr[j].fit[DIG_ARM], *T = &fr[j].fit[DIG_TORSO];
    if (A->reason != DIG_OK || T->reason != DIG_OK)
      continue;
    /* signed distance of the bar from the torso line, along its normal */
    double nx = -T->line.uy, ny = T->line.ux;
    a[m] = nx * A->line.ux + ny * A->line.uy;
    b[m++] = nx * (R->bx - T->line.cx) + ny * (R->by - T->line.cy);
  }
  fit_shoulder(a, b, m, c, R->unit, G);
  /* the hip: where the legs' line crosses the shoulder-hip line */
  m = 0;
  for (int j = 0; j < n; j++) {
    const dig_link_fit *A = &fr[j].fit[DIG_ARM], *T = &fr[j].fit[DIG_TORSO],
                       *L = &fr[j].fit[DIG_LEGS];
    if (A->reason != DIG_OK || T->reason != DIG_OK || L->reason != DIG_OK)
      continue;
    double cr = T->line.ux * L->line.uy - T->line.uy * L->line.ux;
    if (fabs(cr) < sin(25 * M_PI / 180))
      continue;
    double t =
        A->line.ux * (R->bx - A->line.cx) + A->line.uy * (R->by - A->line.cy);
    double sx = A->line.cx + (t + G->rs) * A->line.ux,
           sy = A->line.cy + (t + G->rs) * A->line.uy;
    /* the shoulder-hip line: through the shoulder along the torso tape */
    double ux = T->line.ux, uy = T->line.uy;
    double s =
        ((L->line.cx - sx) * L->line.uy - (L->line.cy - sy) * L->line.ux) /
        (ux * L->line.uy - uy * L->line.ux);
    a[m++] = s;
  }
  if (m >= 5)
    G->rh = dig_quantile(a, m, 0.5);
  tolerances(G, R);
  /* The joints as far as the fits put them: a few times their spread,
   * but not closer than a tape's width.  The joint is placed from the
   * other links' lines and the offsets learned from them, each known to
   * a share of the width, and the spread comes from a learning pass over
   * some forty frames, which may not show what the rest of the take
   * does.  On the bench's 800x600 scene filmed from the other side with
   * dark tapes, the legs' tolerance learned at 1.85 px (its floor was
   * half of R->unit, 1.05 px), and the take's second half, tracked from
   * its own start, finds the legs' line 2.0-2.4 px from the hip: the
   * legs were never picked up there (psi valid in 124 of 172 frames; 171
   * at the width, 4.75 px).  Over the bench scenes, those filmed from
   * the other side and 24 random ones, no valid angle came a degree off
   * either way, and the others moved by a frame or two each way. */
  for (int k = DIG_TORSO; k < DIG_NLINKS; k++) {
    m = 0;
    for (int j = 0; j < n; j++)
      if (fr[j].fit[k].reason == DIG_OK)
        a[m++] = fr[j].fit[k].joint_dev;
    if (m >= 5)
      G->tol_joint[k] =
          fmin(G->tol_joint[k], fmax(R->width, 3 * dig_quantile(a, m, 0.9)));
  }
  free(a), free(b), free(c), free(d);
  return KIP_OK;
}

/* ---- angles ----------------------------------------------------------------
 */
/* Counterclockwise angle from a to b with image y pointing up. */
static double angle_between(double ax, double ay, double bx, double by) {
  double cr = ax * (-by) - (-ay) * bx, dt = ax * bx + ay * by;
  return atan2(cr, dt);
}

void dig_angles(dig_frame *fr, int n, const dig_refs *R) {
  for (int j = 0; j < n; j++) {
    dig_frame *f = &fr[j];
    const dig_link_fit *a = &f->fit[DIG_ARM], *t = &f->fit[DIG_TORSO],
                       *l = &f->fit[DIG_LEGS];
    int ra = a->reason, rt = t->reason, rl = l->reason;
    int dep = f->flagged ? DIG_FLAGGED : DIG_DEPENDS;
    int ua = dig_usable(a), ut = dig_usable(t), ul = dig_usable(l);
    /* psi is the legs' line against the torso's, the arm's direction no
     * part of it.  An arm left out for its sd (uncert.c's drop_links)
     * placed the shoulder the torso was found and turned toward, and the
     * torso's share of that turn was weighed with the arm's sd
     * (turn_toward_joints); one left out for too little of its tape
     * placed it too, and the torso was not turned toward it: either way
     * the torso and the legs stand on their own pixels.  An arm merged,
     * ambiguous or off its joint may have put the shoulder wrong, and psi
     * goes with it. */
    int shoulder = ua || ra == DIG_HIDDEN;
    f->angle_reason[0] = ra;
    f->angle_reason[1] = ua ? rt : dep;
    f->angle_reason[2] = shoulder && ut ? rl : dep;
    f->angle[0] =
        ua ? angle_between(-R->vx, -R->vy, a->line.ux, a->line.uy) : NAN;
    f->angle[1] =
        ua && ut ? angle_between(a->line.ux, a->line.uy, t->line.ux, t->line.uy)
                 : NAN;
    f->angle[2] = shoulder && ut && ul ? angle_between(t->line.ux, t->line.uy,
                                                       l->line.ux, l->line.uy)
                                       : NAN;
    /* film from the performer's other side: the mirror image, whose
     * counterclockwise is the conventions' clockwise */
    for (int k = 0; k < 3 && R->facing < 0; k++)
      if (!isnan(f->angle[k]))
        f->angle[k] = -f->angle[k]; /* NaN keeps its sign: "nan" */
  }
  /* continuous through the take: each on the 2 pi branch nearest the
   * previous measured value (the first in (-pi, pi]) */
  for (int k = 0; k < 3; k++) {
    double prev = NAN;
    for (int j = 0; j < n; j++) {
      double v = fr[j].angle[k];
      if (isnan(v))
        continue;
      if (!isnan(prev))
        v = prev + remainder(v - prev, 2 * M_PI);
      fr[j].angle[k] = prev = v;
    }
  }
}
