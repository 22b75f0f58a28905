/* kip-synth internals: the scene, the performer's body, the strobe and the
 * renderer.  One header because the pieces are small and only kip-synth
 * uses them. */
#ifndef KIP_SYNTH_H
#define KIP_SYNTH_H

#include "kip_hermite.h"
#include "kip_sto.h"
#include "video/kip_video.h"

#include <cairo.h>

/* ---- scene.c: the scene file ------------------------------------------- */
typedef struct synth_scene {
  int width, height;
  double ppm;        /* pixels per metre at the plane of motion */
  double frame_rate; /* frames/s, any real number */
  double shutter;    /* open fraction of the frame period */
  int subframes;     /* samples per exposure (motion blur) */
  double roll;       /* rad, camera roll (counterclockwise, image y up) */
  double noise;      /* sd of the sensor noise, grey levels */
  double vignetting; /* fractional darkening at the corners */
  int quality;       /* JPEG quality of the compression */
  int mirror;        /* 1: each frame flipped left to right (the performer
                        faces image-left, as filmed from the other side) */
  unsigned long long seed;
  double bar_x, bar_y;      /* pivot, pixels from the top-left corner */
  double bg_left, bg_right; /* grey levels on either side of the window edge */
  double window_x;          /* edge: pixels right of the bar, along the
                               true horizontal */
  double body_grey, tape_grey, tape_width; /* tape_width in m */
  double torso_tape_offset;                /* m: the torso tape's line from the
                                              shoulder-hip line, across the torso,
                                              positive toward the back (default 0) */
  /* Variety for testing the digitizer on film unlike the sample takes
   * (each optional; the defaults draw the sample scene unchanged). */
  double flicker;                /* sd of the frame's light level, fraction */
  double texture;                /* background texture, grey levels (0: flat) */
  double texture_scale;          /* its feature size, px */
  double gradient_x;             /* grey levels added across the image width */
  double gradient_y;             /* ... and down its height */
  int arm_tapes;                 /* 2: lower and upper arm tapes; 1: one tape */
  double tape_w[4];              /* m, per tape (synth_tape order) */
  double width_scale;            /* factor on the body's widths */
  double arm_grey;               /* grey of the near arm */
  double span[4][2];             /* each tape's ends, fractions of its link */
  int round_caps;                /* tapes with round ends */
  double lamp_x, lamp_y, lamp_r; /* pixels */
  double lamp_off, lamp_on;      /* grey levels */
  double strobe_hz, flash, phase; /* Hz, s, s (first flash) */
} synth_scene;

int synth_scene_read(const char *path, synth_scene *sc);

/* ---- body.c: the performer's shapes from the subject's segments -------- */
typedef struct synth_body {
  double l1, l2, leg; /* m: bar-shoulder, shoulder-hip, hip-toe */
  double r_fist, r_wrist, r_elbow, r_shoulder; /* m, arm radii */
  double forearm, upper_arm;                   /* m */
  double r_chest, r_waist, r_hip, r_head;      /* m, half depths, head */
  double thigh, shank, r_knee, r_ankle, r_thigh;
  double bar_r; /* m */
} synth_body;

int synth_body_from_subject(const char *subject_path, synth_body *b);

/* A pose: the link lines (as the tapes show them) and the body's own lines,
 * which differ when the torso flexes. */
typedef struct synth_pose {
  double phi, theta, psi; /* tapes (the truth) */
  double theta_l, psi_l;  /* shoulder-hip line and leg line */
} synth_pose;

enum {
  SYNTH_TAPE_LOWER_ARM,
  SYNTH_TAPE_UPPER_ARM,
  SYNTH_TAPE_TORSO,
  SYNTH_TAPE_LEGS,
  SYNTH_NTAPES
};
extern const char *const synth_tape_names[SYNTH_NTAPES];
/* Where the tapes sit by default, fractions of their link (scene keys
 * body.*_span move them). */
extern const double synth_tape_span[SYNTH_NTAPES][2];

/* Draw the body in world metres (cr already maps the bar to the origin,
 * y up); hidden[k] leaves tape k covered. */
void synth_body_draw(cairo_t *cr, const synth_body *b, const synth_scene *sc,
                     const synth_pose *p, const int hidden[SYNTH_NTAPES]);
/* Static rods at angles (rad from the downward vertical), for calibration. */
/* The same drawing in black with tape k alone in white: what of it the
 * body in front leaves visible. */
void synth_body_mask(cairo_t *cr, const synth_body *b, const synth_scene *sc,
                     const synth_pose *p, const int hidden[SYNTH_NTAPES],
                     int k);
/* Tape k alone at pose p, in white on nothing (its visible area is what
 * the same tape covers once the body is drawn over it in black: see
 * synth_body_draw's paint). */
void synth_tape_draw(cairo_t *cr, const synth_body *b, const synth_scene *sc,
                     const synth_pose *p, int k);
/* How far the middle of tape k travels from pose p0 (the shutter's
 * opening) to p1 (its closing), in the tape's widths: the smear its
 * cross-sections are spread over. */
double synth_tape_smear(const synth_body *b, const synth_scene *sc,
                        const synth_pose *p0, const synth_pose *p1, int k);
/* The area of tape k in px^2 at the scene's scale (its ends included). */
double synth_tape_area(const synth_body *b, const synth_scene *sc, int k);
void synth_rods_draw(cairo_t *cr, const synth_body *b, const synth_scene *sc,
                     const double *angles, int n);

/* ---- strobe.c ---------------------------------------------------------- */
/* Fraction of one flash's light captured in [t0, t1] (may exceed 1 when
 * several flashes fall in it). */
double synth_flash_fraction(const synth_scene *sc, double t0, double t1);

/* ---- motion.c: the motion to film -------------------------------------- */
typedef struct synth_motion {
  kip_sto sto;
  double *t, *y[3], *rate[3]; /* time, phi theta psi and their rates */
  double *flex[2];            /* theta - theta_link, psi - psi_link */
  kip_hermite h[3];
  double t0, t1;
} synth_motion;

int synth_motion_read(const char *path, synth_motion *m);
void synth_motion_free(synth_motion *m);
void synth_motion_pose(synth_motion *m, double t, synth_pose *p);

/* ---- render.c ---------------------------------------------------------- */
typedef struct synth_renderer {
  const synth_scene *sc;
  const synth_body *body;
  cairo_surface_t *surf;
  cairo_surface_t *bg;   /* a textured or graded background, or NULL */
  cairo_surface_t *mask; /* A8: visibility masks (synth_visibility) */
  float *acc;            /* w*h accumulator */
} synth_renderer;

int synth_renderer_init(synth_renderer *r, const synth_scene *sc,
                        const synth_body *b);
void synth_renderer_free(synth_renderer *r);

/* What one frame shows. */
typedef struct synth_shot {
  synth_motion *motion; /* NULL: no performer */
  const double *rods;   /* rod angles, or NULL */
  int nrods;
  double t_open, exposure; /* s */
  double lamp;             /* fraction of a flash captured (0: dark) */
  int hidden[SYNTH_NTAPES];
  unsigned long long noise_seed;
  double gain; /* the frame's light level (flicker), 1: steady */
} synth_shot;

int synth_render(synth_renderer *r, const synth_shot *shot, kip_frame *out);
/* The visible fraction of each tape at pose p (the body in front and the
 * image's edges hide parts of it): vis[k] in [0, 1]. */
int synth_visibility(synth_renderer *r, const synth_pose *p,
                     const int hidden[SYNTH_NTAPES], double vis[SYNTH_NTAPES]);
/* The light level of frame j under the scene's flicker (1 without). */
double synth_flicker_gain(const synth_scene *sc, int j);

#endif
