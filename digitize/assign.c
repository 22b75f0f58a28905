/* Tapes to links: the chain from the bar outwards.
 *
 * The arm tapes are the strokes on a line through the bar nearest to it
 * (the lower and upper arm, one line because the elbows stay straight);
 * the torso tape is the stroke that starts nearest the shoulder end of the
 * arm and whose line passes near it (or at its own distance beside it: a
 * torso tape laid parallel to the shoulder-hip line but across the torso
 * from it, where the arm folded along the torso does not cover it); the
 * legs' tape the stroke that starts nearest the hip end of the torso.
 * Scales (how far the arm tapes reach, where the shoulder and the hip lie,
 * how far beside the shoulder-hip line the torso tape runs) are learned
 * from the take itself before the assignment, so the same rules work on
 * film we did not make.  The angles are the tapes' directions, so a tape
 * beside its link line measures the same angle as one on it.
 * Tracking from frame to frame breaks ties and refuses jumps: a link whose
 * stroke is missing, merged, or points far from where the link was heading
 * gets NaN and a reason instead of a guess. */
#include "digitize.h"

#include "kip_error.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef dig_scales chain_scales;

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static double median_of(double *v, int n) {
  if (n == 0)
    return NAN;
  qsort(v, (size_t)n, sizeof *v, cmp_double);
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

static void endpoint(const dig_seg *s, int e, double *x, double *y) {
  double t = e ? s->s1 : s->s0;
  *x = s->cx + t * s->ux;
  *y = s->cy + t * s->uy;
}

/* Signed distance of s's line from the point q, along the normal
 * (-uy, ux) of s: (c - q) . n, c any point of the line. */
static double side_dist(const dig_seg *s, double qx, double qy) {
  return (qx - s->cx) * s->uy - (qy - s->cy) * s->ux;
}

/* Distance of point q from the line of s. */
static double line_dist(const dig_seg *s, double qx, double qy) {
  return fabs(side_dist(s, qx, qy));
}

/* Distances of s's end points from q: nearer and farther. */
static void end_dists(const dig_seg *s, double qx, double qy, double *dn,
                      double *df) {
  double x0, y0, x1, y1;
  endpoint(s, 0, &x0, &y0);
  endpoint(s, 1, &x1, &y1);
  double d0 = hypot(x0 - qx, y0 - qy), d1 = hypot(x1 - qx, y1 - qy);
  *dn = fmin(d0, d1);
  *df = fmax(d0, d1);
}

/* Point s along the direction away from (qx, qy); extents follow. */
static void orient_away(dig_seg *s, double qx, double qy) {
  if ((s->cx - qx) * s->ux + (s->cy - qy) * s->uy < 0) {
    s->ux = -s->ux;
    s->uy = -s->uy;
    double t = s->s0;
    s->s0 = -s->s1;
    s->s1 = -t;
  }
}

/* ---- the arm ------------------------------------------------------------- */
/* The strokes on the line through the bar of the stroke nearest it. */
static int arm_group(const dig_frame *f, const dig_refs *R, double pred,
                     int *g) {
  int n = 0, first = -1;
  double best = INFINITY;
  for (int i = 0; i < f->nseg; i++) {
    const dig_seg *s = &f->segs[i];
    double dn, df;
    end_dists(s, R->bx, R->by, &dn, &df);
    if (line_dist(s, R->bx, R->by) > 1.5 * R->unit + 0.02 * df)
      continue;
    double score = dn;
    if (!isnan(pred)) {
      double d =
          remainder(atan2(s->cy - R->by, s->cx - R->bx) - pred, 2 * M_PI);
      score += 40 * R->size * fabs(d); /* px per radian off the track */
    }
    if (score < best) {
      best = score;
      first = i;
    }
  }
  if (first < 0)
    return 0;
  /* The other arm tape lies on the same line: a stroke beside it (the
   * torso folded back along the arm) is not part of the arm. */
  const dig_seg *a = &f->segs[first];
  double ax = a->cx - R->bx, ay = a->cy - R->by, al = hypot(ax, ay);
  for (int i = 0; i < f->nseg; i++) {
    const dig_seg *s = &f->segs[i];
    double dn, df;
    end_dists(s, R->bx, R->by, &dn, &df);
    if (line_dist(s, R->bx, R->by) > 1.5 * R->unit + 0.02 * df)
      continue;
    double sx = s->cx - R->bx, sy = s->cy - R->by;
    double c = (sx * ax + sy * ay) / (hypot(sx, sy) * al);
    double off = fabs(sx * ay - sy * ax) / al; /* from the first's ray */
    if (i == first ||
        (c > cos(6 * M_PI / 180) && off < 1.5 * R->unit + 0.02 * df))
      g[n++] = i;
  }
  /* nearest the bar first */
  for (int i = 1; i < n; i++)
    for (int j = i; j > 0; j--) {
      double d1, d2, f1, f2;
      end_dists(&f->segs[g[j]], R->bx, R->by, &d1, &f1);
      end_dists(&f->segs[g[j - 1]], R->bx, R->by, &d2, &f2);
      if (d1 < d2) {
        int t = g[j];
        g[j] = g[j - 1];
        g[j - 1] = t;
      }
    }
  return n;
}

static int find_arm(dig_frame *f, const dig_refs *R, const chain_scales *C,
                    double pred) {
  int g[64], n = arm_group(f, R, pred, g), use[64], m = 0;
  for (int i = 0; i < n && i < 64; i++) {
    double dn, df;
    end_dists(&f->segs[g[i]], R->bx, R->by, &dn, &df);
    if (dn < 1.05 * C->r_arm && df < 1.25 * C->r_arm)
      use[m++] = g[i];
  }
  if (m == 0)
    return DIG_HIDDEN;
  for (int i = 0; i < m; i++)
    if (f->segs[use[i]].resid > R->max_resid)
      return DIG_MERGED;
  dig_seg_fuse(f->segs, use, m, &f->link[DIG_ARM]);
  orient_away(&f->link[DIG_ARM], R->bx, R->by);
  if (f->link[DIG_ARM].resid > C->arm_resid)
    return DIG_MERGED; /* something lies along the arm tapes */
  /* One stroke only reaching half the arm is too short to trust. */
  if (f->link[DIG_ARM].s1 - f->link[DIG_ARM].s0 < 0.3 * C->r_arm)
    return DIG_HIDDEN;
  for (int i = 0; i < m; i++)
    f->segs[use[i]].npx = -f->segs[use[i]].npx - 1; /* mark used */
  return DIG_OK;
}

static int used(const dig_seg *s) {
  return s->npx < 0;
}
static void mark(dig_seg *s) {
  if (s->npx >= 0)
    s->npx = -s->npx - 1;
}
static void unmark_all(dig_frame *f) {
  for (int i = 0; i < f->nseg; i++)
    if (f->segs[i].npx < 0)
      f->segs[i].npx = -f->segs[i].npx - 1;
}

/* ---- the next link along the chain --------------------------------------- */
/* From joint (jx, jy): the unused stroke whose line passes near the joint
 * (at side distance off from it: a tape laid parallel to the link line
 * but beside it) and whose nearer end is nearest it, with the strokes
 * collinear with it further out fused in (a tape cut by a limb crossing in
 * front), within max_len.  pred: predicted direction angle (image), NaN if
 * none. */
static int next_link(dig_frame *f, const dig_refs *R, double jx, double jy,
                     double off, double reach, double tol, double max_len,
                     double pred, dig_seg *out) {
  int best = -1, second = -1;
  double bscore = INFINITY, sscore = INFINITY;
  for (int i = 0; i < f->nseg; i++) {
    dig_seg *s = &f->segs[i];
    if (used(s))
      continue;
    double dn, df;
    end_dists(s, jx, jy, &dn, &df);
    dig_seg o = *s;
    orient_away(&o, jx, jy);
    if (dn > reach || fabs(side_dist(&o, jx, jy) - off) > tol + 0.05 * df)
      continue;
    double score = dn;
    if (!isnan(pred)) {
      double d = remainder(atan2(o.uy, o.ux) - pred, 2 * M_PI);
      score += 20 * R->size * fabs(d); /* px per radian off the track */
    }
    if (score < bscore) {
      sscore = bscore, second = best;
      bscore = score, best = i;
    } else if (score < sscore) {
      sscore = score, second = i;
    }
  }
  if (best < 0)
    return DIG_HIDDEN;
  dig_seg *b = &f->segs[best];
  /* Two strokes that fit the chain about equally well and point different
   * ways: either could be the link. */
  if (second >= 0 && sscore < bscore + 3 * R->unit &&
      fabs(b->ux * f->segs[second].ux + b->uy * f->segs[second].uy) <
          cos(10 * M_PI / 180))
    return DIG_AMBIGUOUS;
  if (b->resid > R->max_resid) {
    mark(b);
    return DIG_MERGED;
  }
  int use[16] = {best}, m = 1;
  dig_seg o = *b;
  orient_away(&o, jx, jy);
  for (int i = 0; i < f->nseg && m < 16; i++) {
    dig_seg *s = &f->segs[i];
    if (i == best || used(s) || s->resid > R->max_resid)
      continue;
    double c = fabs(s->ux * o.ux + s->uy * o.uy);
    if (c < cos(4 * M_PI / 180) || line_dist(&o, s->cx, s->cy) > 2.0 * R->unit)
      continue;
    int trial[16];
    memcpy(trial, use, sizeof use);
    trial[m] = i;
    dig_seg fz;
    dig_seg_fuse(f->segs, trial, m + 1, &fz);
    if (fz.s1 - fz.s0 > max_len)
      continue;
    use[m++] = i;
  }
  dig_seg_fuse(f->segs, use, m, out);
  orient_away(out, jx, jy);
  for (int i = 0; i < m; i++)
    mark(&f->segs[use[i]]);
  return DIG_OK;
}

/* ---- angles ----------------------------------------------------------------
 */
/* Counterclockwise angle from a to b with image y pointing up. */
static double angle_between(double ax, double ay, double bx, double by) {
  /* image (x, y down) -> (x, -y) */
  double cr = ax * (-by) - (-ay) * bx, dt = ax * bx + ay * by;
  return atan2(cr, dt);
}

/* The angles from the link lines; an angle whose links are not all
 * measured is NaN with its own link's reason, or "depends" when it is a
 * link it is measured from that is missing (flagged frames say so). */
static void measure(dig_frame *f, const dig_refs *R) {
  const dig_seg *a = &f->link[DIG_ARM], *t = &f->link[DIG_TORSO],
                *l = &f->link[DIG_LEGS];
  int ra = f->reason[DIG_ARM], rt = f->reason[DIG_TORSO],
      rl = f->reason[DIG_LEGS];
  int dep = f->flagged ? DIG_FLAGGED : DIG_DEPENDS;
  f->angle_reason[0] = ra;
  f->angle_reason[1] = ra != DIG_OK ? dep : rt;
  f->angle_reason[2] = ra != DIG_OK || rt != DIG_OK ? dep : rl;
  f->angle[0] =
      ra == DIG_OK ? angle_between(-R->vx, -R->vy, a->ux, a->uy) : NAN;
  f->angle[1] = f->angle_reason[1] == DIG_OK
                    ? angle_between(a->ux, a->uy, t->ux, t->uy)
                    : NAN;
  f->angle[2] = f->angle_reason[2] == DIG_OK
                    ? angle_between(t->ux, t->uy, l->ux, l->uy)
                    : NAN;
}

/* ---- tracking --------------------------------------------------------------
 */
typedef struct track {
  double a[2]; /* last two direction angles (image), unwrapped */
  int j[2];    /* their frames */
  int n;
} track;

/* Where the link should point in frame j; NaN when the track is too old
 * to say (the link was lost for a while: the chain alone finds it again). */
static double predict(const track *t, int j) {
  if (t->n == 0 || j - t->j[1] > 3)
    return NAN;
  if (t->n == 1 || t->j[1] - t->j[0] > 3)
    return t->a[1];
  double rate = (t->a[1] - t->a[0]) / (t->j[1] - t->j[0]);
  return t->a[1] + rate * (j - t->j[1]);
}

static void track_add(track *t, double a, int j) {
  if (t->n) {
    a = t->a[1] + remainder(a - t->a[1], 2 * M_PI);
    t->a[0] = t->a[1];
    t->j[0] = t->j[1];
  }
  t->a[1] = a;
  t->j[1] = j;
  if (t->n < 2)
    t->n++;
  if (t->n == 1) {
    t->a[0] = a;
    t->j[0] = j;
  }
}

static int jumped(const track *t, int j, const dig_seg *s, double max_jump) {
  double p = predict(t, j);
  if (isnan(p))
    return 0;
  return fabs(remainder(atan2(s->uy, s->ux) - p, 2 * M_PI)) > max_jump;
}

/* ---- the take's scales -----------------------------------------------------
 */
static int learn_arm(dig_frame *fr, int n, const dig_refs *R, chain_scales *C) {
  double *v0 = malloc(sizeof *v0 * (size_t)n),
         *v1 = malloc(sizeof *v1 * (size_t)n);
  int n0 = 0, n1 = 0;
  if (!v0 || !v1) {
    free(v0), free(v1);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  /* A frame's arm ends where its second stroke on the line ends, or its
   * only one: the two arm tapes found apart, or as one stroke where the
   * gap at the elbow closed (a sharp take: on a 100 frames/s one at JPEG
   * quality 95, every other frame's; the rule before, the second stroke
   * where more than a quarter of the frames had one, else the first,
   * took the lower tape's end for the arm's there, and the take lost 166
   * of its 212 frames), or one tape alone.  The median over the frames
   * then stands for the arm whichever is the more common. */
  for (int j = 0; j < n; j++) {
    int g[64], m = arm_group(&fr[j], R, NAN, g);
    double dn, df;
    if (m >= 1) {
      end_dists(&fr[j].segs[g[0]], R->bx, R->by, &dn, &df);
      v0[n0++] = df;
    }
    if (m >= 2)
      end_dists(&fr[j].segs[g[1]], R->bx, R->by, &dn, &df);
    if (m >= 1)
      v1[n1++] = df;
  }
  C->r_lower = median_of(v0, n0);
  C->r_arm = median_of(v1, n1);
  free(v0), free(v1);
  if (isnan(C->r_arm))
    return kip_error(KIP_EINPUT, "no arm tapes at the bar in any frame");
  return KIP_OK;
}

/* The torso tape's line across the frames: side_dist(t, bar) = r x + off
 * with x = t's normal . a (the sine of the angle between the links), r
 * the shoulder's distance from the bar along the arm and off the tape's
 * distance from the shoulder-hip line.  Least squares, then again without
 * the frames farther off than three robust sds (at least a pixel), twice.
 * When the angles do not vary enough to tell r from off, off = 0 (the
 * tape on the link line) and r the median of the crossings. */
static void fit_shoulder(const double *x, const double *y, int n, double *tmp,
                         double unit, chain_scales *C) {
  double sx = 0, sxx = 0;
  for (int i = 0; i < n; i++)
    sx += x[i], sxx += x[i] * x[i];
  double var = sxx / n - (sx / n) * (sx / n);
  if (var < 0.15 * 0.15) {
    for (int i = 0; i < n; i++)
      tmp[i] = y[i] / x[i];
    C->r_shoulder = median_of(tmp, n);
    C->t_off = 0;
    return;
  }
  double r = 0, b = 0, cut = INFINITY;
  for (int it = 0; it < 3; it++) {
    double s1 = 0, s2 = 0, s3 = 0, s4 = 0, s5 = 0;
    for (int i = 0; i < n; i++) {
      if (fabs(y[i] - r * x[i] - b) > cut)
        continue;
      s1 += 1, s2 += x[i], s3 += y[i], s4 += x[i] * x[i], s5 += x[i] * y[i];
    }
    double det = s1 * s4 - s2 * s2;
    if (s1 < 3 || !(fabs(det) > 1e-9 * s1 * s1))
      break;
    r = (s1 * s5 - s2 * s3) / det;
    b = (s3 - r * s2) / s1;
    for (int i = 0; i < n; i++)
      tmp[i] = fabs(y[i] - r * x[i] - b);
    cut = fmax(unit, 3 * 1.4826 * median_of(tmp, n));
    C->r_shoulder = r;
    C->t_off = b;
  }
}

/* Shoulder and hip from frames where the links meet at a clear angle. */
static int learn_joints(dig_frame *fr, int n, const dig_refs *R,
                        chain_scales *C) {
  double *vs = malloc(sizeof *vs * (size_t)n),
         *vt = malloc(sizeof *vt * (size_t)n);
  double *vh = malloc(sizeof *vh * (size_t)n);
  double *vx = malloc(sizeof *vx * (size_t)n),
         *vn = malloc(sizeof *vn * (size_t)n);
  double *tmp = malloc(sizeof *tmp * (size_t)n);
  int ns = 0, nt = 0, nh = 0;
  if (!vs || !vt || !vh || !vx || !vn || !tmp) {
    free(vs), free(vt), free(vh), free(vx), free(vn), free(tmp);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  for (int j = 0; j < n; j++) {
    dig_frame *f = &fr[j];
    if (f->reason[DIG_ARM] || f->reason[DIG_TORSO])
      continue;
    const dig_seg *a = &f->link[DIG_ARM], *t = &f->link[DIG_TORSO];
    double cr = a->ux * t->uy - a->uy * t->ux;
    if (fabs(cr) > sin(25 * M_PI / 180)) {
      /* the torso tape's line against the arm line */
      vx[ns] = -cr;
      vs[ns++] = side_dist(t, R->bx, R->by);
    }
    /* the near end, along the torso from the shoulder */
    double sx = R->bx + C->r_shoulder * a->ux,
           sy = R->by + C->r_shoulder * a->uy;
    vn[nt] = (t->cx - sx) * t->ux + (t->cy - sy) * t->uy + t->s0;
    vt[nt++] = t->s1 - t->s0;
    if (f->reason[DIG_LEGS])
      continue;
    const dig_seg *l = &f->link[DIG_LEGS];
    double c2 = t->ux * l->uy - t->uy * l->ux;
    if (fabs(c2) > sin(25 * M_PI / 180)) {
      /* hip = where the legs' line crosses the shoulder-hip line */
      double s = ((l->cx - sx) * l->uy - (l->cy - sy) * l->ux) / c2;
      vh[nh++] = s;
    }
  }
  if (ns >= 3)
    fit_shoulder(vx, vs, ns, tmp, R->unit, C);
  if (nt >= 3) {
    qsort(vt, (size_t)nt, sizeof *vt, cmp_double);
    C->t_len = vt[(int)(0.9 * (nt - 1))];
    qsort(vn, (size_t)nt, sizeof *vn, cmp_double);
    C->t_near = vn[(int)(0.1 * (nt - 1))];
  }
  if (nh >= 3)
    C->r_hip = median_of(vh, nh);
  int na = 0;
  for (int j = 0; j < n; j++)
    if (fr[j].reason[DIG_ARM] == DIG_OK)
      vs[na++] = fr[j].link[DIG_ARM].resid;
  if (na >= 3)
    C->arm_resid = 1.6 * median_of(vs, na);
  free(vs), free(vt), free(vh), free(vx), free(vn), free(tmp);
  return KIP_OK;
}

/* A torso tape cut lengthwise by the arm in front of it (the arm folded
 * along the torso at the end of a kip) leaves a sliver whose line leans
 * toward the arm's edge, so it is not measured.  The sign of it: an end
 * lying alongside the arm (between the bar and the shoulder, within a
 * fifth of the arm tapes' reach of the arm line, more by the tape's own
 * offset from the shoulder-hip line) where a whole tape does not end: the
 * near end a quarter of the tape's length or more from the shoulder, or
 * the far end a quarter short of a whole tape's.  t is oriented away from
 * the shoulder. */
static int cut_by_arm(const dig_seg *t, const dig_seg *a, const dig_refs *R,
                      const chain_scales *C) {
  double sx = R->bx + C->r_shoulder * a->ux, sy = R->by + C->r_shoulder * a->uy;
  for (int e = 0; e < 2; e++) {
    double x, y;
    endpoint(t, e, &x, &y);
    double along = (x - R->bx) * a->ux + (y - R->by) * a->uy;
    double off = fabs((x - R->bx) * a->uy - (y - R->by) * a->ux);
    if (!(along > 0 && along < C->r_shoulder &&
          off < 0.2 * C->r_arm + fabs(C->t_off)))
      continue;
    double u = (x - sx) * t->ux + (y - sy) * t->uy; /* from the shoulder */
    if (e == 0 ? u > 0.25 * C->t_len : u < C->t_near + 0.75 * C->t_len)
      return 1;
  }
  return 0;
}

/* ---- one pass over the take ------------------------------------------------
 */
static void assign_frame(dig_frame *f, int j, const dig_refs *R,
                         const chain_scales *C, track tr[DIG_NLINKS]) {
  unmark_all(f);
  for (int k = 0; k < DIG_NLINKS; k++)
    f->reason[k] = DIG_DEPENDS;
  if (f->flagged) {
    for (int k = 0; k < DIG_NLINKS; k++)
      f->reason[k] = DIG_FLAGGED;
    measure(f, R);
    return;
  }
  f->reason[DIG_ARM] = find_arm(f, R, C, predict(&tr[DIG_ARM], j));
  if (f->reason[DIG_ARM] == DIG_OK &&
      jumped(&tr[DIG_ARM], j, &f->link[DIG_ARM], R->max_jump))
    f->reason[DIG_ARM] = DIG_AMBIGUOUS;
  if (f->reason[DIG_ARM] == DIG_OK) {
    const dig_seg *a = &f->link[DIG_ARM];
    double sx = R->bx + C->r_shoulder * a->ux,
           sy = R->by + C->r_shoulder * a->uy;
    double reach = 0.6 * C->r_hip, tol = 0.25 * C->r_arm;
    f->reason[DIG_TORSO] =
        next_link(f, R, sx, sy, C->t_off, reach, tol, 1.2 * C->t_len,
                  predict(&tr[DIG_TORSO], j), &f->link[DIG_TORSO]);
    if (f->reason[DIG_TORSO] == DIG_OK &&
        f->link[DIG_TORSO].s1 - f->link[DIG_TORSO].s0 < 0.25 * C->t_len)
      f->reason[DIG_TORSO] = DIG_HIDDEN; /* too little of it to trust */
    if (f->reason[DIG_TORSO] == DIG_OK &&
        cut_by_arm(&f->link[DIG_TORSO], a, R, C))
      f->reason[DIG_TORSO] = DIG_HIDDEN;
    if (f->reason[DIG_TORSO] == DIG_OK &&
        jumped(&tr[DIG_TORSO], j, &f->link[DIG_TORSO], R->max_jump))
      f->reason[DIG_TORSO] = DIG_AMBIGUOUS;
    if (f->reason[DIG_TORSO] == DIG_OK) {
      const dig_seg *t = &f->link[DIG_TORSO];
      double hx = sx + C->r_hip * t->ux, hy = sy + C->r_hip * t->uy;
      f->reason[DIG_LEGS] =
          next_link(f, R, hx, hy, 0, 0.6 * C->r_hip, tol, INFINITY,
                    predict(&tr[DIG_LEGS], j), &f->link[DIG_LEGS]);
      if (f->reason[DIG_LEGS] == DIG_OK &&
          f->link[DIG_LEGS].s1 - f->link[DIG_LEGS].s0 < 0.25 * C->t_len)
        f->reason[DIG_LEGS] = DIG_HIDDEN;
      if (f->reason[DIG_LEGS] == DIG_OK &&
          jumped(&tr[DIG_LEGS], j, &f->link[DIG_LEGS], R->max_jump))
        f->reason[DIG_LEGS] = DIG_AMBIGUOUS;
    }
  }
  for (int k = 0; k < DIG_NLINKS; k++)
    if (f->reason[k] == DIG_OK)
      track_add(&tr[k], atan2(f->link[k].uy, f->link[k].ux), j);
  measure(f, R);
}

static void pass(dig_frame *fr, int n, const dig_refs *R,
                 const chain_scales *C) {
  track tr[DIG_NLINKS];
  memset(tr, 0, sizeof tr);
  for (int j = 0; j < n; j++)
    assign_frame(&fr[j], j, R, C, tr);
}

/* Angles continuous through the take: each value on the 2 pi branch
 * nearest the previous measured one (the first in (-pi, pi]). */
static void unwrap(dig_frame *fr, int n) {
  for (int k = 0; k < 3; k++) {
    double prev = NAN;
    for (int j = 0; j < n; j++) {
      double a = fr[j].angle[k];
      if (isnan(a))
        continue;
      if (!isnan(prev))
        a = prev + remainder(a - prev, 2 * M_PI);
      fr[j].angle[k] = prev = a;
    }
  }
}

int dig_assign(dig_frame *fr, int n, const dig_refs *R, dig_scales *out) {
  chain_scales C;
  memset(&C, 0, sizeof C);
  int st = learn_arm(fr, n, R, &C);
  if (st)
    return st;
  /* First guesses from the arm alone; the real ones are learned from a
   * first pass and the take assigned again with them. */
  C.r_shoulder = 1.15 * C.r_arm;
  C.r_hip = 1.2 * C.r_arm;
  C.t_len = 1.0 * C.r_arm;
  C.t_off = 0;
  C.t_near = 0;
  C.arm_resid = R->max_resid;
  pass(fr, n, R, &C);
  if ((st = learn_joints(fr, n, R, &C)))
    return st;
  pass(fr, n, R, &C);
  if ((st = learn_joints(fr, n, R, &C)))
    return st;
  pass(fr, n, R, &C);
  unwrap(fr, n);
  *out = C;
  return KIP_OK;
}
