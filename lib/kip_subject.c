/* kip_subject: anthropometry -> Hanavan's 15 solids -> the three links.
 *
 * Sources: Hanavan, AMRL-TR-64-102 (1964), for the solids and the 25
 * dimensions; Barter's regressions (as used by Hanavan) for the segment
 * weights; docs/model.md §3 and §9 for how the solids form the kip-up
 * links.  Everything inside is SI; the subject file may be in inches and
 * pounds because that is how the dimensions are measured and published. */
#include "kip_subject.h"

#include "kip_error.h"
#include "kip_ini.h"
#include "kip_units.h"

#include <ctype.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

const char *const kip_dim_names[KIP_NDIM] = {
    "stature",
    "weight",
    "shoulder_height",
    "sitting_height",
    "substernale_height",
    "trochanteric_height",
    "tibiale_height",
    "sphyrion_height",
    "upper_arm_length",
    "forearm_length",
    "foot_length",
    "head_circumference",
    "chest_breadth",
    "chest_depth",
    "waist_breadth",
    "waist_depth",
    "hip_breadth",
    "buttock_depth",
    "axillary_arm_circumference",
    "elbow_circumference",
    "wrist_circumference",
    "fist_circumference",
    "thigh_circumference",
    "knee_circumference",
    "ankle_circumference",
};

/* The bar of the experiment (docs/model.md §2.1): solid steel, 1-3/16 in
 * diameter, 58 in long. */
#define BAR_DIAMETER_IN 1.1875
#define BAR_LENGTH_IN 58.0
#define BAR_DENSITY_SI 7850.0

/* ---- reading a subject file --------------------------------------------- */

static int same_word(const char *a, const char *b) {
  for (; *a && *b; a++, b++)
    if (tolower((unsigned char)*a) != tolower((unsigned char)*b))
      return 0;
  return *a == *b;
}

/* units = in-lb | SI; absent means in-lb, the way Hanavan's dimensions are
 * tabulated.  Gives the factors that turn file values into m and kg. */
static int read_units(kip_ini *ini, double *m_per_len, double *kg_per_mass) {
  const kip_ini_entry *e = kip_ini_find(ini, "subject.units");
  if (!e || same_word(e->value, "in-lb")) {
    *m_per_len = KIP_INCH;
    *kg_per_mass = KIP_LBM;
  } else if (same_word(e->value, "SI")) {
    *m_per_len = 1.0;
    *kg_per_mass = 1.0;
  } else {
    return kip_error(KIP_EINPUT,
                     "%s:%d: %s: expected 'in-lb' or 'SI', got '%s'", ini->path,
                     e->line, e->key, e->value);
  }
  return KIP_OK;
}

static int line_of(kip_ini *ini, const char *key) {
  const kip_ini_entry *e = kip_ini_find(ini, key);
  return e ? e->line : 0;
}

/* A value that must be > 0, scaled to SI.  When optional, an absent key
 * leaves *out alone (it already holds the SI default). */
static int read_positive(kip_ini *ini, const char *key, double scale,
                         int optional, double *out) {
  double v;
  int st;
  if (optional) {
    if (!kip_ini_find(ini, key))
      return KIP_OK;
  }
  if ((st = kip_ini_double(ini, key, &v)))
    return st;
  if (!(v > 0))
    return kip_error(KIP_EINPUT, "%s:%d: %s: must be positive", ini->path,
                     line_of(ini, key), key);
  *out = v * scale;
  return KIP_OK;
}

static int read_dims(kip_ini *ini, double m_per_len, double kg_per_mass,
                     kip_subject *s) {
  char key[64];
  for (int k = 0; k < KIP_NDIM; k++) {
    snprintf(key, sizeof key, "subject.%s", kip_dim_names[k]);
    double scale = k == KIP_DIM_WEIGHT ? kg_per_mass : m_per_len;
    int st = read_positive(ini, key, scale, 0, &s->dim[k]);
    if (st)
      return st;
  }
  return KIP_OK;
}

/* The heights are landmarks down one body, so each must lie below the one
 * above it; otherwise a segment length would come out negative. */
static int check_height_order(kip_ini *ini, const kip_subject *s) {
  static const int chain[] = {KIP_DIM_STATURE,
                              KIP_DIM_SHOULDER_HEIGHT,
                              KIP_DIM_SUBSTERNALE_HEIGHT,
                              KIP_DIM_TROCHANTERIC_HEIGHT,
                              KIP_DIM_TIBIALE_HEIGHT,
                              KIP_DIM_SPHYRION_HEIGHT};
  enum { NCHAIN = sizeof chain / sizeof chain[0] };
  char key[64], above[64];
  for (int i = 1; i < NCHAIN; i++) {
    if (s->dim[chain[i]] < s->dim[chain[i - 1]])
      continue;
    snprintf(key, sizeof key, "subject.%s", kip_dim_names[chain[i]]);
    snprintf(above, sizeof above, "subject.%s", kip_dim_names[chain[i - 1]]);
    return kip_error(KIP_EINPUT, "%s:%d: %s: must be less than %s", ini->path,
                     line_of(ini, key), key, above);
  }
  if (s->dim[KIP_DIM_SITTING_HEIGHT] >= s->dim[KIP_DIM_STATURE])
    return kip_error(KIP_EINPUT,
                     "%s:%d: subject.sitting_height: must be less "
                     "than subject.stature",
                     ini->path, line_of(ini, "subject.sitting_height"));
  return KIP_OK;
}

/* The angle between the two arms seen from the front camera; 0 is arms
 * parallel, and at 180 degrees the arms would lie along the bar. */
static int read_spread(kip_ini *ini, kip_subject *s) {
  const char *key = "subject.arm_spread_angle_deg";
  double deg;
  int st = kip_ini_double(ini, key, &deg);
  if (st)
    return st;
  if (deg < 0 || deg >= 180)
    return kip_error(KIP_EINPUT, "%s:%d: %s: must be in [0, 180)", ini->path,
                     line_of(ini, key), key);
  s->arm_spread = deg * M_PI / 180.0;
  return KIP_OK;
}

static int read_bar(kip_ini *ini, double m_per_len, kip_subject *s) {
  s->bar_diameter = BAR_DIAMETER_IN * KIP_INCH;
  s->bar_length = BAR_LENGTH_IN * KIP_INCH;
  s->bar_density = BAR_DENSITY_SI;
  int st;
  if ((st = read_positive(ini, "bar.diameter", m_per_len, 1,
                          &s->bar_diameter)) ||
      (st = read_positive(ini, "bar.length", m_per_len, 1, &s->bar_length)) ||
      (st = read_positive(ini, "bar.density_kg_m3", 1.0, 1, &s->bar_density)))
    return st;
  return KIP_OK;
}

static int read_subject(kip_ini *ini, kip_subject *s) {
  double m_per_len = KIP_INCH, kg_per_mass = KIP_LBM;
  int st;
  if ((st = read_units(ini, &m_per_len, &kg_per_mass)) ||
      (st = read_dims(ini, m_per_len, kg_per_mass, s)) ||
      (st = check_height_order(ini, s)) || (st = read_spread(ini, s)) ||
      (st = read_bar(ini, m_per_len, s)))
    return st;
  s->g = KIP_G;
  return kip_ini_check_unused(ini);
}

int kip_subject_read(const char *path, kip_subject *s) {
  kip_ini ini;
  memset(s, 0, sizeof *s);
  int st = kip_ini_read(path, &ini);
  if (st)
    return st;
  st = read_subject(&ini, s);
  kip_ini_free(&ini);
  return st;
}

/* ---- homogeneous solids -------------------------------------------------- */

static int bad_solid(const char *what) {
  return kip_error(KIP_EINPUT, "%s: sizes and mass must be positive", what);
}

int kip_frustum(double R_prox, double R_dist, double L, double mass,
                kip_solid *out) {
  if (!(R_prox >= 0 && R_dist >= 0 && R_prox + R_dist > 0 && L > 0 && mass > 0))
    return bad_solid("frustum");
  double a = R_prox, b = R_dist;
  /* S2, S4: the sums that appear when r(z)^2 and r(z)^4 are integrated
   * along a linear taper; written as polynomials so that equal radii (a
   * cylinder) need no special case. */
  double S2 = a * a + a * b + b * b;
  double S4 = a * a * a * a + a * a * a * b + a * a * b * b + a * b * b * b +
              b * b * b * b;
  out->volume = M_PI * L * S2 / 3.0;
  out->cg = L * (a * a + 2 * a * b + 3 * b * b) / (4.0 * S2);
  /* A disc of radius r at z contributes m'(r^2/4 + z^2) about a transverse
   * axis through the proximal end; integrate, then move to the CG. */
  double I_end = 3.0 * mass / S2 *
                 (S4 / 20.0 + L * L * (a * a + 3 * a * b + 6 * b * b) / 30.0);
  out->I_trans = I_end - mass * out->cg * out->cg;
  out->I_long = 0.3 * mass * S4 / S2;
  return KIP_OK;
}

int kip_elliptical_cylinder(double a, double b, double L, double mass,
                            kip_solid *out) {
  if (!(a > 0 && b > 0 && L > 0 && mass > 0))
    return bad_solid("elliptical cylinder");
  out->volume = M_PI * a * b * L;
  out->cg = L / 2.0;
  out->I_trans = mass * (3 * b * b + L * L) / 12.0;
  out->I_long = mass * (a * a + b * b) / 4.0;
  return KIP_OK;
}

int kip_ellipsoid(double a, double c, double mass, kip_solid *out) {
  if (!(a > 0 && c > 0 && mass > 0))
    return bad_solid("ellipsoid");
  out->volume = 4.0 / 3.0 * M_PI * a * a * c;
  out->cg = c;
  out->I_trans = mass * (a * a + c * c) / 5.0;
  out->I_long = 0.4 * mass * a * a;
  return KIP_OK;
}

int kip_sphere(double R, double mass, kip_solid *out) {
  if (!(R > 0 && mass > 0))
    return bad_solid("sphere");
  out->volume = 4.0 / 3.0 * M_PI * R * R * R;
  out->cg = R;
  out->I_trans = out->I_long = 0.4 * mass * R * R;
  return KIP_OK;
}

/* ---- Hanavan's segments -------------------------------------------------- */

typedef enum {
  SHAPE_FRUSTUM,
  SHAPE_ELL_CYLINDER,
  SHAPE_ELLIPSOID,
  SHAPE_SPHERE
} shape_kind;

/* One solid's shape: p[] are the arguments of its kip_* helper before the
 * mass, and length is its extent along the segment axis. */
typedef struct shape {
  shape_kind kind;
  double p[3];
  double length;
} shape;

/* Barter's groups (docs/model.md §9.2): weight in lb = slope W + offset,
 * both sides together. */
enum {
  G_HNT,
  G_UPPER_ARMS,
  G_FOREARMS,
  G_HANDS,
  G_UPPER_LEGS,
  G_LOWER_LEGS,
  G_FEET,
  NGROUP
};
static const double barter[NGROUP][2] = {
    {0.47, 12.0}, {0.08, -2.9}, {0.04, -0.5}, {0.01, 0.7},
    {0.18, 3.2},  {0.11, -1.9}, {0.02, 1.5},
};

static const struct {
  const char *name;
  int group;
} seg_info[KIP_NSEG] = {
    [KIP_SEG_HEAD] = {"head", G_HNT},
    [KIP_SEG_UPPER_TORSO] = {"upper_torso", G_HNT},
    [KIP_SEG_LOWER_TORSO] = {"lower_torso", G_HNT},
    [KIP_SEG_HAND_L] = {"hand_l", G_HANDS},
    [KIP_SEG_HAND_R] = {"hand_r", G_HANDS},
    [KIP_SEG_UPPER_ARM_L] = {"upper_arm_l", G_UPPER_ARMS},
    [KIP_SEG_UPPER_ARM_R] = {"upper_arm_r", G_UPPER_ARMS},
    [KIP_SEG_FOREARM_L] = {"forearm_l", G_FOREARMS},
    [KIP_SEG_FOREARM_R] = {"forearm_r", G_FOREARMS},
    [KIP_SEG_THIGH_L] = {"thigh_l", G_UPPER_LEGS},
    [KIP_SEG_THIGH_R] = {"thigh_r", G_UPPER_LEGS},
    [KIP_SEG_SHANK_L] = {"shank_l", G_LOWER_LEGS},
    [KIP_SEG_SHANK_R] = {"shank_r", G_LOWER_LEGS},
    [KIP_SEG_FOOT_L] = {"foot_l", G_FEET},
    [KIP_SEG_FOOT_R] = {"foot_r", G_FEET},
};

static double radius_of(double circumference) {
  return circumference / (2.0 * M_PI);
}

static shape frustum_shape(double c_prox, double c_dist, double L) {
  return (shape){SHAPE_FRUSTUM, {radius_of(c_prox), radius_of(c_dist), L}, L};
}

/* Each solid's size from the dimensions, after Hanavan:
 * - head: ellipsoid of revolution, equatorial radius from the head
 *   circumference, polar axis = stature - shoulder height (head and neck
 *   together, the whole body above the shoulder line);
 * - upper torso: elliptical cylinder from shoulder height down to
 *   substernale height, semi-axes chest breadth/2 and chest depth/2;
 * - lower torso: elliptical cylinder from substernale height down to
 *   trochanteric height; it spans waist and hips, so its semi-axes are the
 *   means of waist and hip breadth and of waist and buttock depth, halved;
 * - hand: sphere, radius from the fist circumference;
 * - upper arm (axillary -> elbow circumference, upper arm length), forearm
 *   (elbow -> wrist, forearm length), thigh (thigh -> knee, trochanteric -
 *   tibiale height), shank (knee -> ankle, tibiale - sphyrion height):
 *   frusta, radii from the circumferences at their ends;
 * - foot: frustum of foot length from the ankle radius (continuing the
 *   shank) to a toe radius of half the sphyrion height, because no forefoot
 *   girth is among the 25 dimensions and the ankle landmark's height is
 *   the one measure of the foot's thickness. */
static void hanavan_shapes(const kip_subject *s, shape sh[KIP_NSEG]) {
  const double *d = s->dim;
  double head_len = d[KIP_DIM_STATURE] - d[KIP_DIM_SHOULDER_HEIGHT];
  double ut_len = d[KIP_DIM_SHOULDER_HEIGHT] - d[KIP_DIM_SUBSTERNALE_HEIGHT];
  double lt_len =
      d[KIP_DIM_SUBSTERNALE_HEIGHT] - d[KIP_DIM_TROCHANTERIC_HEIGHT];
  double thigh_len = d[KIP_DIM_TROCHANTERIC_HEIGHT] - d[KIP_DIM_TIBIALE_HEIGHT];
  double shank_len = d[KIP_DIM_TIBIALE_HEIGHT] - d[KIP_DIM_SPHYRION_HEIGHT];
  double r_fist = radius_of(d[KIP_DIM_FIST_CIRCUMFERENCE]);

  sh[KIP_SEG_HEAD] =
      (shape){SHAPE_ELLIPSOID,
              {radius_of(d[KIP_DIM_HEAD_CIRCUMFERENCE]), head_len / 2.0, 0},
              head_len};
  sh[KIP_SEG_UPPER_TORSO] = (shape){
      SHAPE_ELL_CYLINDER,
      {d[KIP_DIM_CHEST_BREADTH] / 2.0, d[KIP_DIM_CHEST_DEPTH] / 2.0, ut_len},
      ut_len};
  sh[KIP_SEG_LOWER_TORSO] = (shape){
      SHAPE_ELL_CYLINDER,
      {(d[KIP_DIM_WAIST_BREADTH] + d[KIP_DIM_HIP_BREADTH]) / 4.0,
       (d[KIP_DIM_WAIST_DEPTH] + d[KIP_DIM_BUTTOCK_DEPTH]) / 4.0, lt_len},
      lt_len};
  shape hand = {SHAPE_SPHERE, {r_fist, 0, 0}, 2.0 * r_fist};
  shape upper_arm = frustum_shape(d[KIP_DIM_AXILLARY_ARM_CIRCUMFERENCE],
                                  d[KIP_DIM_ELBOW_CIRCUMFERENCE],
                                  d[KIP_DIM_UPPER_ARM_LENGTH]);
  shape forearm =
      frustum_shape(d[KIP_DIM_ELBOW_CIRCUMFERENCE],
                    d[KIP_DIM_WRIST_CIRCUMFERENCE], d[KIP_DIM_FOREARM_LENGTH]);
  shape thigh = frustum_shape(d[KIP_DIM_THIGH_CIRCUMFERENCE],
                              d[KIP_DIM_KNEE_CIRCUMFERENCE], thigh_len);
  shape shank = frustum_shape(d[KIP_DIM_KNEE_CIRCUMFERENCE],
                              d[KIP_DIM_ANKLE_CIRCUMFERENCE], shank_len);
  shape foot = {SHAPE_FRUSTUM,
                {radius_of(d[KIP_DIM_ANKLE_CIRCUMFERENCE]),
                 d[KIP_DIM_SPHYRION_HEIGHT] / 2.0, d[KIP_DIM_FOOT_LENGTH]},
                d[KIP_DIM_FOOT_LENGTH]};
  /* Left and right are the same solids: the subject is measured on one
   * side and the motion is symmetric. */
  for (int side = 0; side < 2; side++) {
    sh[KIP_SEG_HAND_L + side] = hand;
    sh[KIP_SEG_UPPER_ARM_L + side] = upper_arm;
    sh[KIP_SEG_FOREARM_L + side] = forearm;
    sh[KIP_SEG_THIGH_L + side] = thigh;
    sh[KIP_SEG_SHANK_L + side] = shank;
    sh[KIP_SEG_FOOT_L + side] = foot;
  }
}

static int shape_solid(const shape *sh, double mass, kip_solid *out) {
  switch (sh->kind) {
  case SHAPE_FRUSTUM:
    return kip_frustum(sh->p[0], sh->p[1], sh->p[2], mass, out);
  case SHAPE_ELL_CYLINDER:
    return kip_elliptical_cylinder(sh->p[0], sh->p[1], sh->p[2], mass, out);
  case SHAPE_ELLIPSOID: return kip_ellipsoid(sh->p[0], sh->p[1], mass, out);
  case SHAPE_SPHERE: return kip_sphere(sh->p[0], mass, out);
  }
  return kip_error(KIP_EINPUT, "unknown solid kind %d", (int)sh->kind);
}

/* Barter's group masses in kg, scaled so that they add up to the body
 * weight exactly (Hanavan spreads the regression's residual over the
 * segments in proportion to their weights). */
static int barter_masses(double weight_kg, double group_kg[NGROUP]) {
  double W = weight_kg / KIP_LBM, sum = 0;
  for (int g = 0; g < NGROUP; g++) {
    group_kg[g] = barter[g][0] * W + barter[g][1];
    if (!(group_kg[g] > 0))
      return kip_error(KIP_EINPUT,
                       "subject: weight %.1f lb is outside the range of "
                       "Barter's regressions (a segment weight would be %.2f "
                       "lb)",
                       W, group_kg[g]);
    sum += group_kg[g];
  }
  for (int g = 0; g < NGROUP; g++)
    group_kg[g] *= weight_kg / sum;
  return KIP_OK;
}

static int check_subject(const kip_subject *s) {
  for (int k = 0; k < KIP_NDIM; k++)
    if (!(s->dim[k] > 0))
      return kip_error(KIP_EINPUT, "subject: %s = %g: must be positive",
                       kip_dim_names[k], s->dim[k]);
  return KIP_OK;
}

int kip_hanavan_compute(const kip_subject *s, kip_hanavan *h) {
  shape sh[KIP_NSEG];
  kip_solid unit[KIP_NSEG];
  double group_kg[NGROUP], group_vol[NGROUP] = {0};
  int st;
  memset(h, 0, sizeof *h);
  if ((st = check_subject(s)) ||
      (st = barter_masses(s->dim[KIP_DIM_WEIGHT], group_kg)))
    return st;
  hanavan_shapes(s, sh);
  /* Volumes first (they do not depend on mass): a Barter group's mass is
   * shared by its solids in proportion to volume, so the head and the two
   * torso cylinders get one common density, and a left/right pair gets
   * equal halves. */
  for (int i = 0; i < KIP_NSEG; i++) {
    if ((st = shape_solid(&sh[i], 1.0, &unit[i]))) {
      char why[256]; /* the message is rewritten below, so copy it first */
      snprintf(why, sizeof why, "%s", kip_error_message());
      return kip_error(st, "subject: %s: %s", seg_info[i].name, why);
    }
    group_vol[seg_info[i].group] += unit[i].volume;
  }
  for (int i = 0; i < KIP_NSEG; i++) {
    int g = seg_info[i].group;
    double m = group_kg[g] * unit[i].volume / group_vol[g];
    /* The inertias of a homogeneous solid are proportional to its mass. */
    h->seg[i] = (kip_segment){seg_info[i].name,   m,
                              unit[i].volume,     sh[i].length,
                              unit[i].cg,         m * unit[i].I_trans,
                              m * unit[i].I_long, m / unit[i].volume};
  }
  h->nseg = KIP_NSEG;
  return KIP_OK;
}

/* ---- the three links ----------------------------------------------------- */

/* Accumulates point masses with their own inertia along one link axis
 * (sagittal distance s from the proximal hinge) into m, r and I about the
 * CG by the parallel-axis theorem. */
typedef struct link_sum {
  double m, ms, mss, I;
} link_sum;

static void link_add(link_sum *ls, double m, double s, double I_own) {
  ls->m += m;
  ls->ms += m * s;
  ls->mss += m * s * s;
  ls->I += I_own;
}

static void link_result(const link_sum *ls, double *m, double *r, double *I) {
  *m = ls->m;
  *r = ls->ms / ls->m;
  *I = ls->I + ls->mss - ls->m * (*r) * (*r);
}

/* Link 1, bar O to shoulder A.  The fist grips the bar, so the hinge is the
 * hand sphere's centre; forearm and upper arm follow with their distal ends
 * toward the bar.  Each arm leaves the sagittal plane by a = spread/2, so
 * distances along it shrink by cos a and its inertia about the lateral axis
 * mixes the transverse and long-axis moments. */
static void arms_link(const kip_subject *s, const kip_hanavan *h,
                      kip_links *L) {
  double a = s->arm_spread / 2.0, ca = cos(a), sa = sin(a);
  link_sum ls = {0};
  for (int side = 0; side < 2; side++) {
    const kip_segment *hand = &h->seg[KIP_SEG_HAND_L + side];
    const kip_segment *fa = &h->seg[KIP_SEG_FOREARM_L + side];
    const kip_segment *ua = &h->seg[KIP_SEG_UPPER_ARM_L + side];
    double wrist = hand->cg, elbow = wrist + fa->length;
    double shoulder = elbow + ua->length;
    const kip_segment *segs[3] = {hand, fa, ua};
    double along[3] = {0.0, elbow - fa->cg, shoulder - ua->cg};
    for (int k = 0; k < 3; k++)
      link_add(&ls, segs[k]->mass, along[k] * ca,
               segs[k]->I_trans * ca * ca + segs[k]->I_long * sa * sa);
    L->l1 = shoulder * ca;
  }
  link_result(&ls, &L->m1, &L->r1, &L->I1);
}

/* Link 2, shoulder A to hip B: the shoulder joint is at the top of the
 * upper torso (shoulder height) and the hip joint at the bottom of the
 * lower torso (trochanteric height), both on the torso axis; the head sits
 * on top, its CG above A (negative distance). */
static void torso_link(const kip_hanavan *h, kip_links *L) {
  const kip_segment *head = &h->seg[KIP_SEG_HEAD];
  const kip_segment *ut = &h->seg[KIP_SEG_UPPER_TORSO];
  const kip_segment *lt = &h->seg[KIP_SEG_LOWER_TORSO];
  link_sum ls = {0};
  link_add(&ls, head->mass, -head->cg, head->I_trans);
  link_add(&ls, ut->mass, ut->cg, ut->I_trans);
  link_add(&ls, lt->mass, ut->length + lt->cg, lt->I_trans);
  L->l2 = ut->length + lt->length;
  link_result(&ls, &L->m2, &L->r2, &L->I2);
}

/* Link 3, from the hip: thigh, shank, and the foot pointed along the shank
 * axis as a gymnast points the toes, its ankle end at the end of the
 * shank. */
static void legs_link(const kip_hanavan *h, kip_links *L) {
  link_sum ls = {0};
  for (int side = 0; side < 2; side++) {
    const kip_segment *th = &h->seg[KIP_SEG_THIGH_L + side];
    const kip_segment *sh = &h->seg[KIP_SEG_SHANK_L + side];
    const kip_segment *ft = &h->seg[KIP_SEG_FOOT_L + side];
    link_add(&ls, th->mass, th->cg, th->I_trans);
    link_add(&ls, sh->mass, th->length + sh->cg, sh->I_trans);
    link_add(&ls, ft->mass, th->length + sh->length + ft->cg, ft->I_trans);
  }
  link_result(&ls, &L->m3, &L->r3, &L->I3);
}

/* The bar turns with the performer on its bearings: a solid steel
 * cylinder about its own axis, m R^2 / 2. */
static double bar_inertia(const kip_subject *s) {
  double R = s->bar_diameter / 2.0;
  double m = s->bar_density * M_PI * R * R * s->bar_length;
  return 0.5 * m * R * R;
}

int kip_links_from_hanavan(const kip_subject *s, const kip_hanavan *h,
                           kip_links *L) {
  memset(L, 0, sizeof *L);
  if (h->nseg != KIP_NSEG)
    return kip_error(KIP_EINPUT,
                     "subject: Hanavan model has %d segments, "
                     "expected %d",
                     h->nseg, KIP_NSEG);
  if (!(s->bar_diameter > 0 && s->bar_length > 0 && s->bar_density >= 0))
    return kip_error(KIP_EINPUT, "subject: bar dimensions must be positive");
  if (!(s->arm_spread >= 0 && s->arm_spread < M_PI))
    return kip_error(KIP_EINPUT, "subject: arm spread %g rad not in [0, pi)",
                     s->arm_spread);
  arms_link(s, h, L);
  torso_link(h, L);
  legs_link(h, L);
  L->IB = bar_inertia(s);
  L->g = s->g;
  return KIP_OK;
}

int kip_subject_load(const char *path, kip_subject *s, kip_hanavan *h,
                     kip_links *L) {
  int st = kip_subject_read(path, s);
  if (st)
    return st;
  if ((st = kip_hanavan_compute(s, h)) ||
      (st = kip_links_from_hanavan(s, h, L))) {
    /* Those two know the numbers, not the file: name it in their place. */
    char why[1024];
    const char *m = kip_error_message();
    snprintf(why, sizeof why, "%s",
             strncmp(m, "subject: ", 9) == 0 ? m + 9 : m);
    return kip_error(st, "%s: %s", path, why);
  }
  return KIP_OK;
}

/* ---- standing --------------------------------------------------------------
 */

/* Standing upright: the segments stack from the shoulder line (at shoulder
 * height) up through the head and down through the torso and legs, using
 * the solids' own lengths so the stack is the one the links are built
 * from; the arms hang from the shoulder line; each foot lies flat with its
 * axis at half the sphyrion (ankle) height. */
int kip_hanavan_standing_cg(const kip_subject *s, const kip_hanavan *h,
                            double *z_cg, double z_seg[KIP_NSEG]) {
  if (h->nseg != KIP_NSEG)
    return kip_error(KIP_EINPUT,
                     "subject: Hanavan model has %d segments, "
                     "expected %d",
                     h->nseg, KIP_NSEG);
  const kip_segment *g = h->seg;
  double z[KIP_NSEG];
  double shoulder = s->dim[KIP_DIM_SHOULDER_HEIGHT];
  double hip =
      shoulder - g[KIP_SEG_UPPER_TORSO].length - g[KIP_SEG_LOWER_TORSO].length;
  z[KIP_SEG_HEAD] = shoulder + g[KIP_SEG_HEAD].cg;
  z[KIP_SEG_UPPER_TORSO] = shoulder - g[KIP_SEG_UPPER_TORSO].cg;
  z[KIP_SEG_LOWER_TORSO] =
      shoulder - g[KIP_SEG_UPPER_TORSO].length - g[KIP_SEG_LOWER_TORSO].cg;
  for (int side = 0; side < 2; side++) {
    double ua = g[KIP_SEG_UPPER_ARM_L + side].length;
    double fa = g[KIP_SEG_FOREARM_L + side].length;
    double th = g[KIP_SEG_THIGH_L + side].length;
    double sh = g[KIP_SEG_SHANK_L + side].length;
    z[KIP_SEG_UPPER_ARM_L + side] = shoulder - g[KIP_SEG_UPPER_ARM_L + side].cg;
    z[KIP_SEG_FOREARM_L + side] =
        shoulder - ua - g[KIP_SEG_FOREARM_L + side].cg;
    z[KIP_SEG_HAND_L + side] = shoulder - ua - fa - g[KIP_SEG_HAND_L + side].cg;
    z[KIP_SEG_THIGH_L + side] = hip - g[KIP_SEG_THIGH_L + side].cg;
    z[KIP_SEG_SHANK_L + side] = hip - th - g[KIP_SEG_SHANK_L + side].cg;
    z[KIP_SEG_FOOT_L + side] = (hip - th - sh) / 2.0;
  }
  double m = 0, mz = 0;
  for (int i = 0; i < KIP_NSEG; i++) {
    m += g[i].mass;
    mz += g[i].mass * z[i];
    if (z_seg)
      z_seg[i] = z[i];
  }
  *z_cg = mz / m;
  return KIP_OK;
}
