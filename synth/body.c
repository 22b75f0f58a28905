/* The performer on film: filled shapes with the subject's own sizes
 * (Hanavan's frusta: radii are the measured circumferences / 2 pi, torso
 * half-depths from the chest, waist and buttock depths) and the four white
 * tapes along the link lines (the torso's may be set off the shoulder-hip
 * line across the torso, scene key body.torso_tape_offset; it stays
 * parallel to it).  Seen along the bar, the near arm and leg hide
 * the far ones exactly, and the near arm is the outermost part of the body,
 * so it is drawn last: where it crosses the torso or the legs it hides
 * their tapes, as on the study's film. */
#include "synth.h"

#include "kip_error.h"
#include "kip_links_io.h"
#include "kip_subject.h"

#include <math.h>

const char *const synth_tape_names[SYNTH_NTAPES] = {"lower_arm", "upper_arm",
                                                    "torso", "legs"};

int synth_body_from_subject(const char *path, synth_body *b) {
  kip_subject s;
  kip_links L;
  int st = kip_subject_read(path, &s);
  if (!st)
    st = kip_links_load(path, &L);
  if (st)
    return st;
  const double *d = s.dim;
  double c = 1 / (2 * M_PI);
  b->l1 = L.l1;
  b->l2 = L.l2;
  b->r_fist = d[KIP_DIM_FIST_CIRCUMFERENCE] * c;
  b->r_wrist = d[KIP_DIM_WRIST_CIRCUMFERENCE] * c;
  b->r_elbow = d[KIP_DIM_ELBOW_CIRCUMFERENCE] * c;
  b->r_shoulder = d[KIP_DIM_AXILLARY_ARM_CIRCUMFERENCE] * c;
  b->forearm = d[KIP_DIM_FOREARM_LENGTH];
  b->upper_arm = d[KIP_DIM_UPPER_ARM_LENGTH];
  b->r_chest = d[KIP_DIM_CHEST_DEPTH] / 2;
  b->r_waist = d[KIP_DIM_WAIST_DEPTH] / 2;
  b->r_hip = d[KIP_DIM_BUTTOCK_DEPTH] / 2;
  b->r_head = d[KIP_DIM_HEAD_CIRCUMFERENCE] * c;
  b->thigh = d[KIP_DIM_TROCHANTERIC_HEIGHT] - d[KIP_DIM_TIBIALE_HEIGHT];
  b->shank = d[KIP_DIM_TIBIALE_HEIGHT] - d[KIP_DIM_SPHYRION_HEIGHT];
  b->r_thigh = d[KIP_DIM_THIGH_CIRCUMFERENCE] * c;
  b->r_knee = d[KIP_DIM_KNEE_CIRCUMFERENCE] * c;
  b->r_ankle = d[KIP_DIM_ANKLE_CIRCUMFERENCE] * c;
  /* Pointed toes: the leg line runs on through half the foot. */
  b->leg = b->thigh + b->shank + d[KIP_DIM_FOOT_LENGTH] / 2;
  b->bar_r = s.bar_diameter / 2;
  if (!(b->l1 > 0 && b->l2 > 0 && b->leg > 0))
    return kip_error(KIP_EINPUT, "%s: link lengths must be positive", path);
  return KIP_OK;
}

typedef struct vec {
  double x, y;
} vec;

static vec dir_of(double a) { /* from the downward vertical, ccw */
  return (vec){sin(a), -cos(a)};
}
static vec at(vec o, vec u, double s) {
  return (vec){o.x + s * u.x, o.y + s * u.y};
}

/* A frustum's outline from p (radius r0) to q (radius r1), with round
 * ends: the silhouette of a limb segment. */
static void limb(cairo_t *cr, vec p, double r0, vec q, double r1) {
  double dx = q.x - p.x, dy = q.y - p.y, L = hypot(dx, dy);
  double a = atan2(dy, dx);
  cairo_new_sub_path(cr);
  if (L < 1e-9) {
    cairo_arc(cr, p.x, p.y, fmax(r0, r1), 0, 2 * M_PI);
  } else {
    cairo_arc(cr, q.x, q.y, r1, a - M_PI / 2, a + M_PI / 2);
    cairo_arc(cr, p.x, p.y, r0, a + M_PI / 2, a + 3 * M_PI / 2);
  }
  cairo_close_path(cr);
  cairo_fill(cr);
}

/* The span of tape k along its link (m from the proximal joint); with one
 * arm tape the lower arm's holds it all, from the lower's start to the
 * upper's end, and the upper arm's is empty. */
static void tape_ends(const synth_scene *sc, double len, int k, double *a,
                      double *e) {
  double lo = sc->span[k][0], hi = sc->span[k][1];
  if (sc->arm_tapes == 1 && k == SYNTH_TAPE_LOWER_ARM)
    hi = sc->span[SYNTH_TAPE_UPPER_ARM][1];
  if (sc->arm_tapes == 1 && k == SYNTH_TAPE_UPPER_ARM)
    hi = lo;
  *a = lo * len;
  *e = hi * len;
}

static void tape(cairo_t *cr, const synth_scene *sc, vec o, vec u, double len,
                 int k) {
  double s0, s1;
  tape_ends(sc, len, k, &s0, &s1);
  if (s1 <= s0)
    return;
  vec a = at(o, u, s0), b = at(o, u, s1);
  cairo_set_line_width(cr, sc->tape_w[k]);
  cairo_set_line_cap(cr, sc->round_caps ? CAIRO_LINE_CAP_ROUND
                                        : CAIRO_LINE_CAP_BUTT);
  cairo_move_to(cr, a.x, a.y);
  cairo_line_to(cr, b.x, b.y);
  cairo_stroke(cr);
}

static void grey(cairo_t *cr, double g) {
  cairo_set_source_rgb(cr, g / 255, g / 255, g / 255);
}

/* The greys a drawing uses: the scene's, or for a visibility mask
 * everything black but the one tape measured. */
typedef struct paint {
  double body, arm, bar, tape[SYNTH_NTAPES];
} paint;

/* The link lines of a pose. */
typedef struct chain {
  vec O, S, H;         /* bar, shoulder, hip */
  vec u1, u2, u2t, u3; /* arm, shoulder-hip line, torso tape, legs */
} chain;

static chain chain_of(const synth_body *b, const synth_pose *p) {
  chain c;
  c.O = (vec){0, 0};
  c.u1 = dir_of(p->phi);
  c.S = at(c.O, c.u1, b->l1);
  c.u2 = dir_of(p->phi + p->theta_l);
  c.u2t = dir_of(p->phi + p->theta);
  c.H = at(c.S, c.u2, b->l2);
  c.u3 = dir_of(p->phi + p->theta_l + p->psi_l);
  return c;
}

/* Tape k's line: its origin and direction, and the link length its span
 * is a fraction of. */
static void tape_line(const synth_body *b, const synth_scene *sc,
                      const chain *c, int k, vec *o, vec *u, double *len) {
  if (k == SYNTH_TAPE_TORSO) {
    /* Parallel to the link (the same angle), but it may sit across the
     * torso from the shoulder-hip line, toward the back (offset > 0) or
     * the front, where the arm folded along the torso does not cover it. */
    vec back = {c->u2t.y, -c->u2t.x}; /* the front faces +x when hanging */
    *o = at(c->S, back, sc->torso_tape_offset);
    *u = c->u2t;
    *len = b->l2;
  } else if (k == SYNTH_TAPE_LEGS) {
    *o = c->H, *u = c->u3, *len = b->leg;
  } else {
    *o = c->O, *u = c->u1, *len = b->l1;
  }
}

static void draw_tape(cairo_t *cr, const synth_body *b, const synth_scene *sc,
                      const chain *c, int k, double g) {
  vec o, u;
  double len;
  tape_line(b, sc, c, k, &o, &u, &len);
  grey(cr, g);
  tape(cr, sc, o, u, len, k);
}

void synth_tape_draw(cairo_t *cr, const synth_body *b, const synth_scene *sc,
                     const synth_pose *p, int k) {
  chain c = chain_of(b, p);
  draw_tape(cr, b, sc, &c, k, 255);
}

double synth_tape_smear(const synth_body *b, const synth_scene *sc,
                        const synth_pose *p0, const synth_pose *p1, int k) {
  if (sc->arm_tapes == 1 && k == SYNTH_TAPE_UPPER_ARM)
    k = SYNTH_TAPE_LOWER_ARM; /* one tape: the lower's holds it all */
  vec m[2];
  for (int i = 0; i < 2; i++) {
    chain c = chain_of(b, i ? p1 : p0);
    vec o, u;
    double len, s0, s1;
    tape_line(b, sc, &c, k, &o, &u, &len);
    tape_ends(sc, len, k, &s0, &s1);
    m[i] = at(o, u, 0.5 * (s0 + s1));
  }
  return hypot(m[1].x - m[0].x, m[1].y - m[0].y) / sc->tape_w[k];
}

double synth_tape_area(const synth_body *b, const synth_scene *sc, int k) {
  double len = k == SYNTH_TAPE_TORSO  ? b->l2
               : k == SYNTH_TAPE_LEGS ? b->leg
                                      : b->l1;
  double s0, s1, w = sc->tape_w[k];
  tape_ends(sc, len, k, &s0, &s1);
  if (s1 <= s0)
    return 0;
  double a = (s1 - s0) * w + (sc->round_caps ? M_PI * w * w / 4 : 0);
  return a * sc->ppm * sc->ppm;
}

static void draw_body(cairo_t *cr, const synth_body *b, const synth_scene *sc,
                      const synth_pose *p, const int hidden[SYNTH_NTAPES],
                      const paint *pt) {
  chain c = chain_of(b, p);
  vec S = c.S, H = c.H, u2 = c.u2, u3 = c.u3, u1 = c.u1, O = c.O;
  double ws = sc->width_scale;

  /* Head and torso: the head beyond the shoulder line, the trunk to the
   * hip, widths from the subject's depths. */
  grey(cr, pt->body);
  vec head = at(S, u2, -(ws * b->r_head + 0.06));
  cairo_save(cr);
  cairo_translate(cr, head.x, head.y);
  cairo_rotate(cr, atan2(u2.y, u2.x));
  cairo_scale(cr, 1.2, 1.0);
  cairo_arc(cr, 0, 0, ws * b->r_head, 0, 2 * M_PI);
  cairo_fill(cr);
  cairo_restore(cr);
  vec waist = at(S, u2, 0.6 * b->l2);
  limb(cr, S, ws * b->r_chest * 0.8, waist, ws * b->r_waist);
  limb(cr, waist, ws * b->r_waist, H, ws * b->r_hip);
  if (!hidden[SYNTH_TAPE_TORSO])
    draw_tape(cr, b, sc, &c, SYNTH_TAPE_TORSO, pt->tape[SYNTH_TAPE_TORSO]);

  /* Legs, in front of the trunk. */
  grey(cr, pt->body);
  vec knee = at(H, u3, b->thigh), ankle = at(H, u3, b->thigh + b->shank);
  limb(cr, H, ws * b->r_thigh, knee, ws * b->r_knee);
  limb(cr, knee, ws * b->r_knee, ankle, ws * b->r_ankle);
  limb(cr, ankle, ws * b->r_ankle, at(H, u3, b->leg), ws * b->r_ankle * 0.6);
  if (!hidden[SYNTH_TAPE_LEGS])
    draw_tape(cr, b, sc, &c, SYNTH_TAPE_LEGS, pt->tape[SYNTH_TAPE_LEGS]);

  /* The near arm, outermost: fist round the bar, forearm, upper arm. */
  grey(cr, pt->arm);
  vec wrist = at(O, u1, b->r_fist);
  vec elbow = at(O, u1, fmin(b->r_fist + b->forearm, 0.9 * b->l1));
  limb(cr, O, ws * b->r_fist, O, ws * b->r_fist);
  limb(cr, wrist, ws * b->r_wrist, elbow, ws * b->r_elbow);
  limb(cr, elbow, ws * b->r_elbow, S, ws * b->r_shoulder);
  for (int k = SYNTH_TAPE_LOWER_ARM; k <= SYNTH_TAPE_UPPER_ARM; k++)
    if (!hidden[k])
      draw_tape(cr, b, sc, &c, k, pt->tape[k]);

  /* The bar, end-on, nearest the camera. */
  grey(cr, pt->bar);
  cairo_arc(cr, 0, 0, b->bar_r, 0, 2 * M_PI);
  cairo_fill(cr);
}

void synth_body_draw(cairo_t *cr, const synth_body *b, const synth_scene *sc,
                     const synth_pose *p, const int hidden[SYNTH_NTAPES]) {
  paint pt = {sc->body_grey, sc->arm_grey, sc->body_grey * 0.5, {0}};
  for (int k = 0; k < SYNTH_NTAPES; k++)
    pt.tape[k] = sc->tape_grey;
  draw_body(cr, b, sc, p, hidden, &pt);
}

void synth_body_mask(cairo_t *cr, const synth_body *b, const synth_scene *sc,
                     const synth_pose *p, const int hidden[SYNTH_NTAPES],
                     int k) {
  paint pt = {0, 0, 0, {0}};
  pt.tape[k] = 255;
  draw_body(cr, b, sc, p, hidden, &pt);
}

void synth_rods_draw(cairo_t *cr, const synth_body *b, const synth_scene *sc,
                     const double *angles, int n) {
  vec O = {0, 0};
  for (int i = 0; i < n; i++) {
    vec u = dir_of(angles[i]);
    vec a = at(O, u, 0.15), e = at(O, u, 0.15 + 0.55);
    grey(cr, sc->tape_grey);
    cairo_set_line_width(cr, sc->tape_w[SYNTH_TAPE_LOWER_ARM]);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
    cairo_move_to(cr, a.x, a.y);
    cairo_line_to(cr, e.x, e.y);
    cairo_stroke(cr);
  }
  grey(cr, sc->body_grey * 0.5);
  cairo_arc(cr, 0, 0, 2 * b->bar_r, 0, 2 * M_PI);
  cairo_fill(cr);
}
