/* kip_subject: a subject's anthropometry, Hanavan's 15-segment model, and
 * the three links of the kip-up model built from it (docs/model.md §9,
 * Hanavan AMRL-TR-64-102, Barter's segment weights). */
#ifndef KIP_SUBJECT_H
#define KIP_SUBJECT_H

#include "kip_model.h"

/* The 25 Hanavan dimensions, in the order of docs/model.md §9.1. */
enum {
  KIP_DIM_STATURE,
  KIP_DIM_WEIGHT,
  KIP_DIM_SHOULDER_HEIGHT,
  KIP_DIM_SITTING_HEIGHT,
  KIP_DIM_SUBSTERNALE_HEIGHT,
  KIP_DIM_TROCHANTERIC_HEIGHT,
  KIP_DIM_TIBIALE_HEIGHT,
  KIP_DIM_SPHYRION_HEIGHT,
  KIP_DIM_UPPER_ARM_LENGTH,
  KIP_DIM_FOREARM_LENGTH,
  KIP_DIM_FOOT_LENGTH,
  KIP_DIM_HEAD_CIRCUMFERENCE,
  KIP_DIM_CHEST_BREADTH,
  KIP_DIM_CHEST_DEPTH,
  KIP_DIM_WAIST_BREADTH,
  KIP_DIM_WAIST_DEPTH,
  KIP_DIM_HIP_BREADTH,
  KIP_DIM_BUTTOCK_DEPTH,
  KIP_DIM_AXILLARY_ARM_CIRCUMFERENCE,
  KIP_DIM_ELBOW_CIRCUMFERENCE,
  KIP_DIM_WRIST_CIRCUMFERENCE,
  KIP_DIM_FIST_CIRCUMFERENCE,
  KIP_DIM_THIGH_CIRCUMFERENCE,
  KIP_DIM_KNEE_CIRCUMFERENCE,
  KIP_DIM_ANKLE_CIRCUMFERENCE,
  KIP_NDIM
};

/* Names as they appear in subject files. */
extern const char *const kip_dim_names[KIP_NDIM];

typedef struct kip_subject {
  double dim[KIP_NDIM]; /* SI: lengths in m, weight as mass in kg */
  double arm_spread;    /* rad, angle between the two arms */
  double bar_diameter;  /* m */
  double bar_length;    /* m */
  double bar_density;   /* kg/m^3 */
  double g;             /* m/s^2 */
} kip_subject;

/* One of Hanavan's 15 solids; left and right limbs are separate segments. */
typedef struct kip_segment {
  const char *name;
  double mass;    /* kg */
  double volume;  /* m^3 */
  double length;  /* m, along the segment axis */
  double cg;      /* m, CG distance from the proximal end along the axis */
  double I_trans; /* kg m^2, about a transverse axis through the CG; for
                     the torso cylinders the lateral (left-right) one, the
                     axis of sagittal-plane rotation */
  double I_long;  /* kg m^2, about the long axis */
  double density; /* kg/m^3, mass / volume (each solid is homogeneous) */
} kip_segment;

enum { KIP_NSEG = 15 };

/* Segment order in kip_hanavan.seg.  The "proximal end" of each solid is
 * the one nearer the trunk (the neck end of the head, the top of each torso
 * cylinder, the shoulder, elbow, hip, knee and ankle ends of the limbs). */
enum {
  KIP_SEG_HEAD,
  KIP_SEG_UPPER_TORSO,
  KIP_SEG_LOWER_TORSO,
  KIP_SEG_HAND_L,
  KIP_SEG_HAND_R,
  KIP_SEG_UPPER_ARM_L,
  KIP_SEG_UPPER_ARM_R,
  KIP_SEG_FOREARM_L,
  KIP_SEG_FOREARM_R,
  KIP_SEG_THIGH_L,
  KIP_SEG_THIGH_R,
  KIP_SEG_SHANK_L,
  KIP_SEG_SHANK_R,
  KIP_SEG_FOOT_L,
  KIP_SEG_FOOT_R
};

typedef struct kip_hanavan {
  kip_segment seg[KIP_NSEG];
  int nseg;
} kip_hanavan;

/* Read a subject file ([subject] dims in inches/pounds unless
 * units = SI; arm_spread_angle_deg; optional [bar]).  Errors name
 * file:line. */
int kip_subject_read(const char *path, kip_subject *s);

int kip_hanavan_compute(const kip_subject *s, kip_hanavan *h);

/* Combine the segments into the three links (arms, head-neck-torso, legs)
 * and the bar. */
int kip_links_from_hanavan(const kip_subject *s, const kip_hanavan *h,
                           kip_links *L);

/* The three above in a row, every error naming path (a subject whose
 * numbers read fine can still fail in Hanavan's solids). */
int kip_subject_load(const char *path, kip_subject *s, kip_hanavan *h,
                     kip_links *L);

/* Height above the floor of the whole-body CG, standing upright with the
 * arms hanging at the sides (m).  Also each segment's CG height when
 * z_seg is not NULL. */
int kip_hanavan_standing_cg(const kip_subject *s, const kip_hanavan *h,
                            double *z_cg, double z_seg[KIP_NSEG]);

/* ---- homogeneous solids --------------------------------------------------
 * Closed forms for a solid of the given mass: its volume, the distance of
 * its CG from the proximal end along the axis, and its moments of inertia
 * about the CG (transverse: an axis through the CG perpendicular to the
 * long axis; long: the long axis).  Errors: non-positive sizes or mass. */
typedef struct kip_solid {
  double volume;  /* m^3 */
  double cg;      /* m from the proximal end */
  double I_trans; /* kg m^2 */
  double I_long;  /* kg m^2 */
} kip_solid;

/* Frustum of a right circular cone, radii R_prox and R_dist at the ends
 * (either may be 0, not both), length L. */
int kip_frustum(double R_prox, double R_dist, double L, double mass,
                kip_solid *out);
/* Elliptical cylinder, semi-axes a and b, length L; I_trans is about the
 * axis along the semi-axis a, m (3 b^2 + L^2) / 12. */
int kip_elliptical_cylinder(double a, double b, double L, double mass,
                            kip_solid *out);
/* Ellipsoid of revolution: equatorial semi-axis a, polar semi-axis c along
 * the long axis; the proximal end is a pole, so cg = c. */
int kip_ellipsoid(double a, double c, double mass, kip_solid *out);
/* Sphere of radius R; cg = R from the surface point taken as proximal. */
int kip_sphere(double R, double mass, kip_solid *out);

#endif
