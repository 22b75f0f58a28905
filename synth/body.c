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

/* Where the tapes sit, as fractions of their link from its proximal joint
 * (the bar for the arm): between the joint centres, clear of the joints. */
static const double tape_span[SYNTH_NTAPES][2] = {
    {0.12, 0.42}, {0.52, 0.86}, {0.10, 0.90}, {0.08, 0.80}};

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

static void tape(cairo_t *cr, const synth_scene *sc, vec o, vec u, double len,
                 int k) {
  vec a = at(o, u, tape_span[k][0] * len), b = at(o, u, tape_span[k][1] * len);
  cairo_set_line_width(cr, sc->tape_width);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
  cairo_move_to(cr, a.x, a.y);
  cairo_line_to(cr, b.x, b.y);
  cairo_stroke(cr);
}

static void grey(cairo_t *cr, double g) {
  cairo_set_source_rgb(cr, g / 255, g / 255, g / 255);
}

void synth_body_draw(cairo_t *cr, const synth_body *b, const synth_scene *sc,
                     const synth_pose *p, const int hidden[SYNTH_NTAPES]) {
  vec O = {0, 0};
  vec u1 = dir_of(p->phi);
  vec S = at(O, u1, b->l1);
  vec u2 = dir_of(p->phi + p->theta_l), u2t = dir_of(p->phi + p->theta);
  vec H = at(S, u2, b->l2);
  vec u3 = dir_of(p->phi + p->theta_l + p->psi_l);
  double g = sc->body_grey, t = sc->tape_grey;

  /* Head and torso: the head beyond the shoulder line, the trunk to the
   * hip, widths from the subject's depths. */
  grey(cr, g);
  vec head = at(S, u2, -(b->r_head + 0.06));
  cairo_save(cr);
  cairo_translate(cr, head.x, head.y);
  cairo_rotate(cr, atan2(u2.y, u2.x));
  cairo_scale(cr, 1.2, 1.0);
  cairo_arc(cr, 0, 0, b->r_head, 0, 2 * M_PI);
  cairo_fill(cr);
  cairo_restore(cr);
  vec waist = at(S, u2, 0.6 * b->l2);
  limb(cr, S, b->r_chest * 0.8, waist, b->r_waist);
  limb(cr, waist, b->r_waist, H, b->r_hip);
  if (!hidden[SYNTH_TAPE_TORSO]) {
    /* Parallel to the link (the same angle), but it may sit across the
     * torso from the shoulder-hip line, toward the back (offset > 0) or
     * the front, where the arm folded along the torso does not cover it. */
    vec back = {u2t.y, -u2t.x}; /* the front faces +x when hanging */
    grey(cr, t);
    tape(cr, sc, at(S, back, sc->torso_tape_offset), u2t, b->l2,
         SYNTH_TAPE_TORSO);
  }

  /* Legs, in front of the trunk. */
  grey(cr, g);
  vec knee = at(H, u3, b->thigh), ankle = at(H, u3, b->thigh + b->shank);
  limb(cr, H, b->r_thigh, knee, b->r_knee);
  limb(cr, knee, b->r_knee, ankle, b->r_ankle);
  limb(cr, ankle, b->r_ankle, at(H, u3, b->leg), b->r_ankle * 0.6);
  if (!hidden[SYNTH_TAPE_LEGS]) {
    grey(cr, t);
    tape(cr, sc, H, u3, b->leg, SYNTH_TAPE_LEGS);
  }

  /* The near arm, outermost: fist round the bar, forearm, upper arm. */
  grey(cr, g * 0.9);
  vec wrist = at(O, u1, b->r_fist);
  vec elbow = at(O, u1, fmin(b->r_fist + b->forearm, 0.9 * b->l1));
  limb(cr, O, b->r_fist, O, b->r_fist);
  limb(cr, wrist, b->r_wrist, elbow, b->r_elbow);
  limb(cr, elbow, b->r_elbow, S, b->r_shoulder);
  grey(cr, t);
  for (int k = SYNTH_TAPE_LOWER_ARM; k <= SYNTH_TAPE_UPPER_ARM; k++)
    if (!hidden[k])
      tape(cr, sc, O, u1, b->l1, k);

  /* The bar, end-on, nearest the camera. */
  grey(cr, g * 0.5);
  cairo_arc(cr, 0, 0, b->bar_r, 0, 2 * M_PI);
  cairo_fill(cr);
}

void synth_rods_draw(cairo_t *cr, const synth_body *b, const synth_scene *sc,
                     const double *angles, int n) {
  vec O = {0, 0};
  for (int i = 0; i < n; i++) {
    vec u = dir_of(angles[i]);
    vec a = at(O, u, 0.15), e = at(O, u, 0.15 + 0.55);
    grey(cr, sc->tape_grey);
    cairo_set_line_width(cr, sc->tape_width);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
    cairo_move_to(cr, a.x, a.y);
    cairo_line_to(cr, e.x, e.y);
    cairo_stroke(cr);
  }
  grey(cr, sc->body_grey * 0.5);
  cairo_arc(cr, 0, 0, 2 * b->bar_r, 0, 2 * M_PI);
  cairo_fill(cr);
}
