/* other_take: a take drawn by a second renderer, for testing kip-digitize
 * on film kip-synth did not make (tests/bench_other.sh,
 * tests/cli/film_other.sh).
 *
 *   other_take MOTION.sto -o VIDEO [KEY=VALUE ...]
 *
 * It shares no drawing code with kip-synth (synth/) and was written without
 * looking at how kip-digitize finds its tapes.  Where kip-synth's film is
 * flat, this one has what a lens and a lit body give real film:
 *   - limbs and torso drawn as curved outlines (a chest, a waist, tapering
 *     thighs and shanks, pointed feet, a head on a neck), every part shaded
 *     as a cylinder lit from one side (brighter toward the lamp), the tapes
 *     too, since they wrap the limb;
 *   - a far arm a little apart from the near one;
 *   - defocus: a Gaussian point spread of sd PSF px after the exposure;
 *   - shot noise: sd sqrt(NOISE^2 + GAIN * level) grey levels;
 *   - a light field falling off from the image's upper left and a gamma.
 * The truth file (VIDEO with .truth.sto) has the columns kip-synth
 * --visibility writes (tests/take_rows.sh reads them): the true angles at
 * mid-exposure, each tape's visible fraction there and its smear over the
 * exposure in tape widths.
 *
 * Keys (defaults in brackets): size=WxH [320x240], ppm [74], bar=X,Y
 * [160,70], fps [62.1], shutter [0.5], roll (deg) [-2], seed [1], noise
 * (grey levels) [2.5], gain [0.02], psf (px) [0.6], jpeg [80], tape_px
 * (tape width in px, all tapes) [0: 0.03 m], arm_tapes [2], body [58],
 * arm [66], wall [112], window [150], window_x (m right of the bar) [1.5],
 * tape [225], light (the sine of the lamp's slant from the camera's axis,
 * shade_fill) [0.25], tape_light (the same for the tapes alone) [light],
 * flicker [0.03], lamp=X,Y,R [W-18,H-18,6], strobe_hz [13.44], flash (s)
 * [0.0005], torso_offset (m toward the back) [0.05], arm_len [0.60],
 * torso_len [0.52], legs_len [0.92]. */
#include "kip_error.h"
#include "kip_hermite.h"
#include "kip_sto.h"
#include "video/kip_video.h"

#include <cairo.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
  int w, h;
  double ppm, bar_x, bar_y, fps, shutter, roll, noise, gain, psf;
  int seed, jpeg, arm_tapes;
  double tape_px, body, arm, wall, window, window_x, tape, light, tape_light;
  double flicker;
  double lamp_x, lamp_y, lamp_r, strobe_hz, flash, torso_offset;
  double l_arm, l_torso, l_legs;
} scene;

typedef struct {
  double x, y;
} vec;

/* The pose at one instant: bar (origin), shoulder, hip, ankle, and each
 * link's direction (unit, world metres, y up). */
typedef struct {
  vec sh, hip, ank, ua, ut, ul;
} pose;

enum { LOWER_ARM, UPPER_ARM, TORSO, LEGS, NTAPE };

static vec add(vec a, vec b, double s) {
  return (vec){a.x + s * b.x, a.y + s * b.y};
}
static vec front(vec u) {
  return (vec){-u.y, u.x};
} /* facing +x at rest */

static pose pose_at(const scene *sc, double phi, double theta, double psi) {
  pose p;
  double a1 = phi, a2 = phi + theta, a3 = a2 + psi;
  p.ua = (vec){sin(a1), -cos(a1)};
  p.ut = (vec){sin(a2), -cos(a2)};
  p.ul = (vec){sin(a3), -cos(a3)};
  p.sh = add((vec){0, 0}, p.ua, sc->l_arm);
  p.hip = add(p.sh, p.ut, sc->l_torso);
  p.ank = add(p.hip, p.ul, sc->l_legs);
  return p;
}

/* ---- the motion ------------------------------------------------------ */
/* Its times, and each angle's values and rates as columns, interpolated by
 * lib's cubic Hermite from them. */
typedef struct {
  double *col; /* 7 columns of n: time, then value and rate per angle */
  size_t n;
  kip_hermite h[3];
} motion;

static int motion_read(const char *path, motion *m) {
  static const char *nm[3] = {"phi", "theta", "psi"};
  kip_sto s;
  if (kip_sto_read(path, &s))
    return 1;
  int c[6], st = s.nrows < 2;
  for (int k = 0; k < 3 && !st; k++) {
    char d[16];
    snprintf(d, sizeof d, "%s_dot", nm[k]);
    c[2 * k] = kip_sto_col(&s, nm[k]);
    c[2 * k + 1] = kip_sto_col(&s, d);
    if (c[2 * k] < 0 || c[2 * k + 1] < 0) {
      fprintf(stderr, "other_take: %s: needs %s and %s\n", path, nm[k], d);
      st = 1;
    }
  }
  m->n = s.nrows;
  m->col = st ? NULL : malloc(sizeof *m->col * 7 * m->n);
  for (size_t i = 0; m->col && i < m->n; i++) {
    m->col[i] = kip_sto_at(&s, i, 0);
    for (int j = 0; j < 6; j++)
      m->col[(1 + (size_t)j) * m->n + i] = kip_sto_at(&s, i, (size_t)c[j]);
  }
  for (int k = 0; m->col && k < 3; k++)
    kip_hermite_init(&m->h[k], m->col, m->col + (1 + 2 * (size_t)k) * m->n,
                     m->col + (2 + 2 * (size_t)k) * m->n, m->n);
  kip_sto_free(&s);
  return st || !m->col;
}

static void motion_at(motion *m, double t, double ang[3]) {
  for (int k = 0; k < 3; k++)
    ang[k] = kip_hermite_eval(&m->h[k], t, NULL);
}

/* ---- drawing (world metres, bar at the origin, y up) ------------------ */
static void world(cairo_t *cr, const scene *sc) {
  cairo_identity_matrix(cr);
  cairo_translate(cr, sc->bar_x, sc->bar_y);
  cairo_rotate(cr, -sc->roll); /* the camera rolled: the world turns back */
  cairo_scale(cr, sc->ppm, -sc->ppm);
}

/* A limb's outline: from a to b, half-widths wa and wb, bulging by bulge
 * (fraction of the half-width) at its middle on the front side. */
static void limb_path(cairo_t *cr, vec a, vec b, double wa, double wb,
                      double bulge_front, double bulge_back) {
  vec u = {b.x - a.x, b.y - a.y};
  double len = hypot(u.x, u.y);
  u.x /= len, u.y /= len;
  vec n = front(u);
  vec m = add(a, u, len / 2);
  double wm = (wa + wb) / 2;
  vec af = add(a, n, wa), bf = add(b, n, wb), ab = add(a, n, -wa),
      bb = add(b, n, -wb);
  vec mf = add(m, n, wm * (1 + bulge_front)),
      mb = add(m, n, -wm * (1 + bulge_back));
  cairo_move_to(cr, af.x, af.y);
  cairo_curve_to(cr, af.x + (mf.x - af.x) * 0.7 + u.x * len * 0.05,
                 af.y + (mf.y - af.y) * 0.7 + u.y * len * 0.05, mf.x, mf.y,
                 mf.x, mf.y);
  cairo_curve_to(cr, mf.x, mf.y, bf.x + (mf.x - bf.x) * 0.7,
                 bf.y + (mf.y - bf.y) * 0.7, bf.x, bf.y);
  cairo_arc_negative(cr, b.x, b.y, wb, atan2(n.y, n.x), atan2(-n.y, -n.x));
  cairo_line_to(cr, bb.x, bb.y);
  cairo_curve_to(cr, bb.x + (mb.x - bb.x) * 0.7, bb.y + (mb.y - bb.y) * 0.7,
                 mb.x, mb.y, mb.x, mb.y);
  cairo_curve_to(cr, mb.x, mb.y, ab.x + (mb.x - ab.x) * 0.7,
                 ab.y + (mb.y - ab.y) * 0.7, ab.x, ab.y);
  cairo_arc_negative(cr, a.x, a.y, wa, atan2(-n.y, -n.x), atan2(n.y, n.x));
  cairo_close_path(cr);
}

/* Fill the current path shaded as a cylinder of axis u and radius w about
 * c, lit by a lamp in front of the performer and up to the left
 * (Lambert's law: a visible face's brightness is the cosine of its normal
 * with the light, and the normal turns across the cylinder's width), so
 * the lit side follows the lamp as the limb turns; sc->light is the sine
 * of the light's slant from the camera's axis (0: lit from the camera,
 * each side alike). */
static void shade_fill(cairo_t *cr, double light, vec c, vec u, double w,
                       double grey) {
  vec n = front(u);
  vec p0 = add(c, n, -w), p1 = add(c, n, w);
  /* the light's direction: toward the camera and up to the image's left
   * (world y up, x right) */
  double lx = -0.6 * light, ly = 0.8 * light;
  double lz = sqrt(1 - lx * lx - ly * ly), ln = lx * n.x + ly * n.y;
  cairo_pattern_t *g = cairo_pattern_create_linear(p0.x, p0.y, p1.x, p1.y);
  for (int i = 0; i <= 16; i++) {
    double s = -1 + i / 8.0; /* across, -1 (back) to 1 (front) */
    double lam = lz * sqrt(1 - s * s) + ln * s;
    double v = grey * (0.35 + 0.75 * (lam > 0 ? lam : 0));
    v = v > 255 ? 255 : v;
    cairo_pattern_add_color_stop_rgb(g, i / 16.0, v / 255, v / 255, v / 255);
  }
  cairo_set_source(cr, g);
  cairo_fill(cr);
  cairo_pattern_destroy(g);
}

static void limb(cairo_t *cr, const scene *sc, vec a, vec b, double wa,
                 double wb, double bf, double bb, double grey) {
  vec u = {b.x - a.x, b.y - a.y};
  double len = hypot(u.x, u.y);
  u.x /= len, u.y /= len;
  limb_path(cr, a, b, wa, wb, bf, bb);
  shade_fill(cr, sc->light, add(a, u, len / 2), u, (wa + wb) / 2, grey);
}

static double tape_w(const scene *sc) {
  return sc->tape_px > 0 ? sc->tape_px / sc->ppm : 0.03;
}

/* Tape k's centre line at pose p: from s0 to s1 along its link. */
static void tape_line(const scene *sc, const pose *p, int k, vec *a, vec *b) {
  static const double span[NTAPE][2] = {
      {0.14, 0.44}, {0.54, 0.86}, {0.14, 0.86}, {0.10, 0.76}};
  static const double single[2] = {0.16, 0.84};
  vec o = {0, 0}, u = p->ua;
  double len = sc->l_arm;
  const double *s = span[k];
  if (k == TORSO)
    o = add(p->sh, front(p->ut), -sc->torso_offset), u = p->ut,
    len = sc->l_torso;
  else if (k == LEGS)
    o = p->hip, u = p->ul, len = sc->l_legs;
  else if (sc->arm_tapes == 1)
    s = single;
  *a = add(o, u, s[0] * len);
  *b = add(o, u, s[1] * len);
}

static void tape(cairo_t *cr, const scene *sc, const pose *p, int k,
                 double grey) {
  vec a, b;
  tape_line(sc, p, k, &a, &b);
  vec u = {b.x - a.x, b.y - a.y};
  double len = hypot(u.x, u.y);
  u.x /= len, u.y /= len;
  /* a round-capped strip, shaded across as the limb it wraps: off is the
   * tape's offset from the limb's axis, limb_r the limb's radius */
  vec n = front(u);
  double off = k == TORSO ? -sc->torso_offset : 0;
  double limb_r = k == TORSO ? 0.12 : k == LEGS ? 0.08 : 0.045;
  double hw = tape_w(sc) / 2;
  vec c0 = add(a, n, hw), c1 = add(b, n, hw), c3 = add(a, n, -hw);
  cairo_move_to(cr, c0.x, c0.y);
  cairo_line_to(cr, c1.x, c1.y);
  cairo_arc_negative(cr, b.x, b.y, hw, atan2(n.y, n.x), atan2(-n.y, -n.x));
  cairo_line_to(cr, c3.x, c3.y);
  cairo_arc_negative(cr, a.x, a.y, hw, atan2(-n.y, -n.x), atan2(n.y, n.x));
  cairo_close_path(cr);
  shade_fill(cr, sc->tape_light, add(add(a, u, len / 2), n, -off), u, limb_r,
             grey);
}

static void near_arm(cairo_t *cr, const scene *sc, const pose *p, double g) {
  limb(cr, sc, add((vec){0, 0}, p->ua, 0.02), p->sh, 0.034, 0.05, 0.15, 0.05,
       g);
  cairo_arc(cr, 0, 0, 0.045, 0, 2 * M_PI); /* the fist round the bar */
  cairo_set_source_rgb(cr, g / 255, g / 255, g / 255);
  cairo_fill(cr);
}

/* The legs: thigh and shank, a foot pointed along the shank. */
static void legs(cairo_t *cr, const scene *sc, const pose *p, double g) {
  vec kn = add(p->hip, p->ul, 0.48 * sc->l_legs);
  limb(cr, sc, p->hip, kn, 0.095, 0.06, 0.2, 0.1, g);
  limb(cr, sc, kn, p->ank, 0.06, 0.038, 0.15, 0.2, g);
  limb(cr, sc, p->ank, add(p->ank, p->ul, 0.17), 0.038, 0.022, 0.3, 0, g);
}

static void draw_body(cairo_t *cr, const scene *sc, const pose *p) {
  double g = sc->body;
  /* far arm: turned a little toward the back, behind everything */
  double ca = cos(-0.06), sa = sin(-0.06);
  pose far = *p;
  far.sh = (vec){ca * p->sh.x - sa * p->sh.y, sa * p->sh.x + ca * p->sh.y};
  limb(cr, sc, (vec){0, 0}, far.sh, 0.032, 0.048, 0.1, 0.05, 0.85 * g);
  /* head and neck beyond the shoulder, toward the front */
  vec nk = add(add(p->sh, p->ut, -0.08), front(p->ut), 0.03);
  vec hd = add(add(p->sh, p->ut, -0.2), front(p->ut), 0.05);
  limb(cr, sc, nk, p->sh, 0.05, 0.06, 0, 0, g);
  cairo_arc(cr, hd.x, hd.y, 0.105, 0, 2 * M_PI);
  shade_fill(cr, sc->light, hd, p->ut, 0.105, g);
  /* torso: a chest in front near the shoulders, a waist, the hips */
  limb(cr, sc, add(p->sh, p->ut, -0.02), p->hip, 0.125, 0.11, 0.25, 0.05, g);
  tape(cr, sc, p, TORSO, sc->tape);
  legs(cr, sc, p, g);
  tape(cr, sc, p, LEGS, sc->tape);
  near_arm(cr, sc, p, sc->arm);
  for (int k = LOWER_ARM; k <= (sc->arm_tapes == 1 ? LOWER_ARM : UPPER_ARM);
       k++)
    tape(cr, sc, p, k, sc->tape);
  cairo_arc(cr, 0, 0, 0.016, 0, 2 * M_PI); /* the bar end-on */
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  cairo_fill(cr);
}

static void draw_scene(cairo_t *cr, const scene *sc, const pose *p) {
  cairo_identity_matrix(cr);
  cairo_set_source_rgb(cr, sc->wall / 255, sc->wall / 255, sc->wall / 255);
  cairo_paint(cr);
  world(cr, sc);
  cairo_rectangle(cr, sc->window_x, -20, 20, 40); /* the window, its edge */
  cairo_set_source_rgb(cr, sc->window / 255, sc->window / 255,
                       sc->window / 255);
  cairo_fill(cr);
  draw_body(cr, sc, p);
}

/* ---- truth: visibility and smear -------------------------------------- */
/* Tape k's visible share at pose p: the tape alone, then what lies in
 * front of it cleared, against its whole area. */
static double tape_visible(cairo_surface_t *m, const scene *sc, const pose *p,
                           int k) {
  if (sc->arm_tapes == 1 && k == UPPER_ARM)
    k = LOWER_ARM;
  cairo_t *cr = cairo_create(m);
  cairo_set_operator(cr, CAIRO_OPERATOR_CLEAR);
  cairo_paint(cr);
  cairo_set_operator(cr, CAIRO_OPERATOR_OVER);
  world(cr, sc);
  tape(cr, sc, p, k, 255);
  if (k == TORSO || k == LEGS) {
    cairo_set_operator(cr, CAIRO_OPERATOR_CLEAR);
    if (k == TORSO) /* the legs' foot can cross the torso late on */
      legs(cr, sc, p, 0);
    near_arm(cr, sc, p, 0);
  }
  cairo_destroy(cr);
  cairo_surface_flush(m);
  const unsigned char *px = cairo_image_surface_get_data(m);
  int stride = cairo_image_surface_get_stride(m);
  double sum = 0;
  for (int y = 0; y < sc->h; y++)
    for (int x = 0; x < sc->w; x++)
      sum += px[y * stride + x] / 255.0;
  vec a, b;
  tape_line(sc, p, k, &a, &b);
  double w = tape_w(sc);
  double area =
      (hypot(b.x - a.x, b.y - a.y) * w + M_PI * w * w / 4) * sc->ppm * sc->ppm;
  double v = sum / area;
  return v > 1 ? 1 : v;
}

static double tape_smear(const scene *sc, const pose *p0, const pose *p1,
                         int k) {
  if (sc->arm_tapes == 1 && k == UPPER_ARM)
    k = LOWER_ARM;
  vec a0, b0, a1, b1;
  tape_line(sc, p0, k, &a0, &b0);
  tape_line(sc, p1, k, &a1, &b1);
  double da = hypot(a1.x - a0.x, a1.y - a0.y),
         db = hypot(b1.x - b0.x, b1.y - b0.y);
  return (da > db ? da : db) / tape_w(sc);
}

/* ---- the camera ------------------------------------------------------ */
/* Separable Gaussian blur of sd s px, in place (edges clamped). */
static void defocus(float *img, float *tmp, int w, int h, double s) {
  if (s <= 0)
    return;
  int r = (int)ceil(3 * s);
  double k[64], ks = 0;
  if (r > 31)
    r = 31;
  for (int i = -r; i <= r; i++)
    ks += k[i + r] = exp(-0.5 * i * i / (s * s));
  for (int pass = 0; pass < 2; pass++) {
    for (int y = 0; y < h; y++)
      for (int x = 0; x < w; x++) {
        double acc = 0;
        for (int i = -r; i <= r; i++) {
          int xx = pass ? x : x + i, yy = pass ? y + i : y;
          xx = xx < 0 ? 0 : xx >= w ? w - 1 : xx;
          yy = yy < 0 ? 0 : yy >= h ? h - 1 : yy;
          acc += k[i + r] * img[yy * w + xx];
        }
        tmp[y * w + x] = (float)(acc / ks);
      }
    memcpy(img, tmp, sizeof *img * (size_t)w * (size_t)h);
  }
}

/* The flash light the exposure [t0, t1] caught, as a share of one flash. */
static double flash_caught(const scene *sc, double phase, double t0,
                           double t1) {
  double per = 1 / sc->strobe_hz, c = 0;
  for (double f = phase + floor((t0 - phase) / per) * per; f < t1; f += per) {
    double a = f > t0 ? f : t0, b = f + sc->flash < t1 ? f + sc->flash : t1;
    if (b > a)
      c += (b - a) / sc->flash;
  }
  return c > 1 ? 1 : c;
}

static int parse_key(scene *sc, const char *kv) {
  const char *eq = strchr(kv, '=');
  if (!eq)
    return 1;
  size_t n = (size_t)(eq - kv);
  const char *v = eq + 1;
  struct {
    const char *k;
    double *d;
  } dk[] = {{"ppm", &sc->ppm},           {"fps", &sc->fps},
            {"shutter", &sc->shutter},   {"roll", &sc->roll},
            {"noise", &sc->noise},       {"gain", &sc->gain},
            {"psf", &sc->psf},           {"tape_px", &sc->tape_px},
            {"body", &sc->body},         {"arm", &sc->arm},
            {"wall", &sc->wall},         {"window", &sc->window},
            {"window_x", &sc->window_x}, {"tape", &sc->tape},
            {"light", &sc->light},       {"tape_light", &sc->tape_light},
            {"flicker", &sc->flicker},   {"strobe_hz", &sc->strobe_hz},
            {"flash", &sc->flash},       {"torso_offset", &sc->torso_offset},
            {"arm_len", &sc->l_arm},     {"torso_len", &sc->l_torso},
            {"legs_len", &sc->l_legs}};
  for (size_t i = 0; i < sizeof dk / sizeof dk[0]; i++)
    if (strlen(dk[i].k) == n && !strncmp(kv, dk[i].k, n))
      return sscanf(v, "%lf", dk[i].d) != 1;
  if (n == 4 && !strncmp(kv, "size", 4))
    return sscanf(v, "%dx%d", &sc->w, &sc->h) != 2;
  if (n == 3 && !strncmp(kv, "bar", 3))
    return sscanf(v, "%lf,%lf", &sc->bar_x, &sc->bar_y) != 2;
  if (n == 4 && !strncmp(kv, "lamp", 4))
    return sscanf(v, "%lf,%lf,%lf", &sc->lamp_x, &sc->lamp_y, &sc->lamp_r) != 3;
  if (n == 4 && !strncmp(kv, "seed", 4))
    return sscanf(v, "%d", &sc->seed) != 1;
  if (n == 4 && !strncmp(kv, "jpeg", 4))
    return sscanf(v, "%d", &sc->jpeg) != 1;
  if (n == 9 && !strncmp(kv, "arm_tapes", 9))
    return sscanf(v, "%d", &sc->arm_tapes) != 1 || sc->arm_tapes < 1 ||
           sc->arm_tapes > 2;
  return 1;
}

static scene defaults(void) {
  return (scene){.w = 320,
                 .h = 240,
                 .ppm = 74,
                 .bar_x = 160,
                 .bar_y = 70,
                 .fps = 62.1,
                 .shutter = 0.5,
                 .roll = -2,
                 .noise = 2.5,
                 .gain = 0.02,
                 .psf = 0.6,
                 .seed = 1,
                 .jpeg = 80,
                 .arm_tapes = 2,
                 .body = 58,
                 .arm = 66,
                 .wall = 112,
                 .window = 150,
                 .window_x = 1.5,
                 .tape = 225,
                 .light = 0.25,
                 .tape_light = -1,
                 .flicker = 0.03,
                 .lamp_x = -1,
                 .strobe_hz = 13.44,
                 .flash = 0.0005,
                 .torso_offset = 0.05,
                 .l_arm = 0.60,
                 .l_torso = 0.52,
                 .l_legs = 0.92};
}

typedef struct {
  scene sc;
  motion mo;
  cairo_surface_t *surf, *mask;
  float *acc, *tmp;
  gsl_rng *rng;
  kip_frame fr;
  kip_sto truth;
} film;

/* One frame opening at t0: the exposure averaged over 12 instants, the
 * light field and flicker, defocus, the lamp, shot noise, gamma. */
static void render_frame(film *f, double t0, double phase, double *caught) {
  const scene *sc = &f->sc;
  int w = sc->w, h = sc->h, stride = cairo_image_surface_get_stride(f->surf);
  const int nsub = 12;
  double exp_s = sc->shutter / sc->fps;
  memset(f->acc, 0, sizeof *f->acc * (size_t)w * (size_t)h);
  for (int i = 0; i < nsub; i++) {
    double ang[3];
    motion_at(&f->mo, t0 + exp_s * (i + 0.5) / nsub, ang);
    pose p = pose_at(sc, ang[0], ang[1], ang[2]);
    cairo_t *cr = cairo_create(f->surf);
    draw_scene(cr, sc, &p);
    cairo_destroy(cr);
    cairo_surface_flush(f->surf);
    const unsigned char *px = cairo_image_surface_get_data(f->surf);
    for (int y = 0; y < h; y++)
      for (int x = 0; x < w; x++)
        f->acc[y * w + x] += px[y * stride + 4 * x + 1] / (float)nsub;
  }
  double level = 1 + sc->flicker * gsl_ran_gaussian(f->rng, 1);
  for (int y = 0; y < h; y++)
    for (int x = 0; x < w; x++) {
      double r2 =
          ((double)x * x + (double)y * y) / ((double)w * w + (double)h * h);
      f->acc[y * w + x] *= (float)(level * (1.08 - 0.3 * r2));
    }
  *caught = flash_caught(sc, phase, t0, t0 + exp_s);
  double lx = sc->lamp_x, ly = sc->lamp_y, lr = sc->lamp_r;
  for (int y = 0; y < h; y++)
    for (int x = 0; x < w; x++)
      if (hypot(x + 0.5 - lx, y + 0.5 - ly) < lr)
        f->acc[y * w + x] = (float)(60 + 190 * *caught);
  defocus(f->acc, f->tmp, w, h, sc->psf);
  for (int i = 0; i < w * h; i++) {
    double v = f->acc[i];
    v += gsl_ran_gaussian(
        f->rng, sqrt(sc->noise * sc->noise + sc->gain * (v > 0 ? v : 0)));
    v = v < 0 ? 0 : v > 255 ? 255 : v;
    v = 255 * pow(v / 255, 0.9); /* the sensor's response */
    f->fr.px[i] = (unsigned char)lround(v);
  }
}

static int truth_row(film *f, int i, double t0, double caught) {
  const scene *sc = &f->sc;
  double exp_s = sc->shutter / sc->fps, ang[3], a0[3], a1[3];
  motion_at(&f->mo, t0 + exp_s / 2, ang);
  motion_at(&f->mo, t0, a0);
  motion_at(&f->mo, t0 + exp_s, a1);
  pose p = pose_at(sc, ang[0], ang[1], ang[2]);
  pose p0 = pose_at(sc, a0[0], a0[1], a0[2]),
       p1 = pose_at(sc, a1[0], a1[1], a1[2]);
  double row[15] = {t0 + exp_s / 2, ang[0], ang[1], ang[2], i, t0, caught};
  for (int k = 0; k < NTAPE; k++) {
    row[7 + k] = tape_visible(f->mask, sc, &p, k);
    row[11 + k] = tape_smear(sc, &p0, &p1, k);
  }
  return kip_sto_append_row(&f->truth, row);
}

static int film_open(film *f) {
  const scene *sc = &f->sc;
  static const char *cols[15] = {"time",
                                 "phi",
                                 "theta",
                                 "psi",
                                 "frame",
                                 "t_open",
                                 "flash",
                                 "vis_lower_arm",
                                 "vis_upper_arm",
                                 "vis_torso",
                                 "vis_legs",
                                 "smear_lower_arm",
                                 "smear_upper_arm",
                                 "smear_torso",
                                 "smear_legs"};
  f->surf = cairo_image_surface_create(CAIRO_FORMAT_RGB24, sc->w, sc->h);
  f->mask = cairo_image_surface_create(CAIRO_FORMAT_A8, sc->w, sc->h);
  f->acc = malloc(sizeof *f->acc * (size_t)sc->w * (size_t)sc->h);
  f->tmp = malloc(sizeof *f->tmp * (size_t)sc->w * (size_t)sc->h);
  f->rng = gsl_rng_alloc(gsl_rng_mt19937);
  if (!f->acc || !f->tmp || !f->rng || kip_frame_alloc(&f->fr, sc->w, sc->h) ||
      kip_sto_init(&f->truth, "truth", 15, cols))
    return 1;
  gsl_rng_set(f->rng, (unsigned long)sc->seed);
  return 0;
}

static void film_free(film *f) {
  if (f->surf)
    cairo_surface_destroy(f->surf);
  if (f->mask)
    cairo_surface_destroy(f->mask);
  free(f->acc);
  free(f->tmp);
  if (f->rng)
    gsl_rng_free(f->rng);
  kip_frame_free(&f->fr);
  kip_sto_free(&f->truth);
  free(f->mo.col);
}

static int shoot(film *f, const char *out) {
  const scene *sc = &f->sc;
  double t_end = f->mo.col[f->mo.n - 1];
  double phase = gsl_rng_uniform(f->rng) / sc->strobe_hz;
  kip_vwriter *wr = NULL;
  if (kip_vwriter_open(out, sc->w, sc->h, sc->fps, sc->jpeg, &wr))
    return 1;
  for (int i = 0;; i++) {
    double t0 = i / sc->fps, caught;
    if (t0 + sc->shutter / sc->fps > t_end)
      break;
    render_frame(f, t0, phase, &caught);
    if (kip_video_jpeg_roundtrip(&f->fr, sc->jpeg) ||
        kip_vwriter_write(wr, &f->fr) || truth_row(f, i, t0, caught)) {
      kip_vwriter_abort(wr);
      return 1;
    }
  }
  if (kip_vwriter_commit(wr))
    return 1;
  /* VIDEO less its extension, or a PNG pattern's directory, .truth.sto */
  char path[4096];
  const char *cut = strchr(out, '%') ? strrchr(out, '/') : strrchr(out, '.');
  int n = cut && (cut == strrchr(out, '/') || !strchr(cut, '/'))
              ? (int)(cut - out)
              : (int)strlen(out);
  snprintf(path, sizeof path, "%.*s.truth.sto", n, out);
  kip_sto_set_meta(&f->truth, "renderer", "tests/other_take.c");
  kip_sto_set_meta(&f->truth, "frame_rate", "%.10g", sc->fps);
  kip_sto_set_meta(&f->truth, "exposure", "%.10g", sc->shutter / sc->fps);
  kip_sto_set_meta(&f->truth, "strobe_phase", "%.10g", phase);
  return kip_sto_write(path, &f->truth);
}

int main(int argc, char **argv) {
  film f;
  memset(&f, 0, sizeof f);
  f.sc = defaults();
  const char *in = NULL, *out = NULL;
  for (int i = 1; i < argc; i++) {
    if (!strcmp(argv[i], "-o") && i + 1 < argc)
      out = argv[++i];
    else if (strchr(argv[i], '='))
      if (parse_key(&f.sc, argv[i])) {
        fprintf(stderr, "other_take: bad key '%s'\n", argv[i]);
        return 2;
      } else
        continue;
    else
      in = argv[i];
  }
  if (!in || !out) {
    fprintf(stderr, "usage: other_take MOTION.sto -o VIDEO [KEY=VALUE ...]\n");
    return 2;
  }
  f.sc.roll *= M_PI / 180;
  if (f.sc.tape_light < 0)
    f.sc.tape_light = f.sc.light;
  if (f.sc.lamp_x < 0)
    f.sc.lamp_x = f.sc.w - 18, f.sc.lamp_y = f.sc.h - 18, f.sc.lamp_r = 6;
  int st = motion_read(in, &f.mo) || film_open(&f) || shoot(&f, out);
  if (st)
    fprintf(stderr, "other_take: %s\n", kip_error_message());
  film_free(&f);
  return st;
}
