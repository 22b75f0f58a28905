/* kip-digitize internals: tapes found in a frame, the take's references
 * (vertical, bar), the assignment of tapes to links, and the outputs. */
#ifndef KIP_DIGITIZE_H
#define KIP_DIGITIZE_H

#include "video/kip_video.h"

#include <stddef.h>
#include <stdint.h>

/* fmax and fmin as glibc has them on x86-64 (a NaN is passed by; of two
 * equal values, zeros of either sign among them, the first), inline:
 * libm's are calls, and the chain fit makes a few hundred thousand. */
static inline double dig_max(double a, double b) {
  return a >= b || b != b ? a : b;
}
static inline double dig_min(double a, double b) {
  return a <= b || b != b ? a : b;
}

/* The pixel loops, compiled twice on x86-64, for AVX2 and for the
 * baseline (the processor picks one as the program starts): their
 * fixed-length loops become vector instructions twice as wide. */
#if defined(__x86_64__) && defined(__ELF__) &&                                 \
    (defined(__GNUC__) || defined(__clang__))
#define DIG_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define DIG_VECTOR_CLONES
#endif

/* ---- tophat.c: the white top-hat ---------------------------------------- */
/* Work space, reused from frame to frame (zeroed before the first). */
typedef struct dig_tophat_work {
  unsigned char *buf[4];
  size_t cap;
} dig_tophat_work;

/* out (w * h) = f minus its opening by a k x k square (k odd): the bytes
 * of kip_video_tophat.  Errors: out of memory. */
int dig_tophat(const kip_frame *f, int k, unsigned char *out,
               dig_tophat_work *work);
void dig_tophat_free(dig_tophat_work *work);

/* ---- tapes.c: bright strokes in one frame ------------------------------ */
/* Weighted moments of a stroke's pixels (image coordinates, y down), so
 * that strokes can be fused into one line (the two arm tapes). */
typedef struct dig_moments {
  double w, x, y, xx, xy, yy;
} dig_moments;

typedef struct dig_seg {
  dig_moments m;
  double cx, cy; /* centroid */
  double ux, uy; /* unit direction of the line (principal axis) */
  double s0, s1; /* extent along u from the centroid (s0 < 0 < s1) */
  double resid;  /* weighted RMS distance of the pixels from the line, px */
  int npx;       /* pixels above the threshold */
} dig_seg;

typedef struct dig_tapes_cfg {
  int tophat;       /* element size, px (odd) */
  double frac;      /* strong threshold as a fraction of the tapes' level */
  double floor;     /* lowest strong threshold, grey levels */
  int min_px;       /* smallest stroke (strong pixels) */
  double min_elong; /* length / width of a stroke */
  double trim;      /* px cut off a stroke's ends for its line */
  int mask_roi[4];  /* region to ignore (the lamp); w = 0: none */
} dig_tapes_cfg;

/* A pixel of a frame's tape evidence: position, top-hat value, and the
 * opening under it (raw grey minus top-hat: the level the top-hat took
 * away, the body's or the wall's beneath the tape). */
typedef struct dig_px {
  uint16_t x, y;
  uint8_t v;
  uint8_t o;
} dig_px;

/* One frame's evidence: pixels [px, px + n) of the take's pool, and the
 * frame's thresholds and tape level (top-hat grey levels). */
typedef struct dig_evidence {
  size_t px;
  int n;
  float weak, strong, level;
  float noise; /* the top-hat's spread over the wall: 90th percentile minus
                  median (grey levels) */
} dig_evidence;

typedef struct dig_tapes {
  int w, h;
  unsigned char *th, *mask;
  int *labels;
  unsigned char *flag; /* one row's pixels above the weak threshold (w + 32) */
  dig_px *cand;        /* pixels above the weak threshold */
  float *pts;          /* strokes' pixels: x, y, weight */
  int cap;
  int *run_y, *run_x0, *run_x1, *run_first, *parent, *comp;
  int run_cap, nruns;
  dig_tophat_work tophat;
} dig_tapes;

int dig_tapes_init(dig_tapes *t, int w, int h);
void dig_tapes_free(dig_tapes *t);
/* The strokes of frame f, at most cap (0: none sought), into segs (*nseg
 * their number), and its evidence, appended to the pool (*pool, *pool_n
 * of *pool_cap, grown as needed). */
int dig_tapes_find(dig_tapes *t, const dig_tapes_cfg *cfg, const kip_frame *f,
                   dig_seg *segs, int cap, int *nseg, dig_evidence *ev,
                   dig_px **pool, size_t *pool_n, size_t *pool_cap);
/* The top-hat element for the take's tapes (odd, px) and their width
 * (px; NaN when frame f shows no long stroke). */
int dig_tape_scale(dig_tapes *t, const dig_tapes_cfg *cfg, const kip_frame *f,
                   int *k, double *width);
/* Line of a set of moments (fills centroid, direction, resid). */
void dig_seg_fit(dig_seg *s);
/* The line through several strokes; extents from theirs. */
void dig_seg_fuse(const dig_seg *parts, const int *which, int n, dig_seg *out);

/* ---- vertical.c: the window edge --------------------------------------- */
/* The direction of the long straight edge in a still background (the
 * per-pixel median of frames spread over the take): a unit vector pointing
 * up the image (y down coordinates, so uy < 0), and the edge's RMS
 * departure from a line.  Errors: no edge. */
int dig_vertical(const char *path, kip_frame *const *frames, int n, double *ux,
                 double *uy, double *x_at_mid, double *resid);
/* The same from the still background med (w x h), or from the middle
 * pair of all stills but the last and the last (dig_median_pair). */
int dig_vertical_median(const char *path, const float *med, int w, int h,
                        double *ux, double *uy, double *x_at_mid,
                        double *resid);
int dig_vertical_pair(const char *path, const unsigned char *lo,
                      const unsigned char *hi, const kip_frame *last,
                      double *ux, double *uy, double *x_at_mid, double *resid);
/* The per-pixel median of an odd number of frames in two steps, so that
 * the first can be done while the last frame is still being decoded: of
 * the first m (even, at most 64), the two middle values (lo, hi: the m/2-th
 * and the next smallest); then, pixel by pixel (n of them), the last
 * frame's value clamped between them, which is the median of all m + 1. */
void dig_median_pair(kip_frame *const *frames, int m, unsigned char *lo,
                     unsigned char *hi);
void dig_median_last(const unsigned char *lo, const unsigned char *hi,
                     const unsigned char *last, float *med, size_t n);

/* ---- bar.c: the pivot --------------------------------------------------- */
/* The point most lines pass through (RANSAC on pairs, then least squares
 * on the inliers); lines are (point, unit direction). */
int dig_common_point(const double *px, const double *py, const double *ux,
                     const double *uy, int n, double tol, double *bx,
                     double *by, int *inliers);

/* ---- the links and why a value is missing -------------------------------- */
enum { DIG_ARM, DIG_TORSO, DIG_LEGS, DIG_NLINKS };

/* Why a value is missing (angles.sto's reason columns). */
enum {
  DIG_OK = 0,
  DIG_HIDDEN = 1,    /* the link's tape is not seen (or too little of it) */
  DIG_MERGED = 2,    /* its tape runs into another: not one straight tape */
  DIG_AMBIGUOUS = 3, /* two lines could be it, or it left its track */
  DIG_FLAGGED = 4,   /* kip-ingest flagged the frame */
  DIG_DEPENDS = 5,   /* a link it is measured from is missing */
  DIG_MANUAL = 6     /* digitized by hand (a corrections file) */
};
#define DIG_REASONS                                                            \
  "0 ok; 1 tape hidden (or too little of it); 2 merged with another tape, "    \
  "or its cross-sections not on a line; 3 ambiguous (two lines could be "      \
  "it, or off its track or its joint); 4 frame flagged by kip-ingest; 5 a "    \
  "link it is measured from is missing; 6 manual, from a corrections file"

/* ---- chain.c: the chain fit -----------------------------------------------
 */
typedef struct dig_line {
  double cx, cy; /* a point of the line */
  double ux, uy; /* unit direction, along the chain away from its joint */
} dig_line;

/* The take's chain in the image, learned from the take (learn.c). */
typedef struct dig_geom {
  double bx, by;       /* the bar */
  double rs;           /* the shoulder: px from the bar along the arm line */
  double off;          /* the torso tape's line: px beside the shoulder, along
                          the torso line's normal (-uy, ux) */
  double rh;           /* the hip: px from the shoulder down the torso */
  double off3;         /* the legs tape's line beside the hip */
  double e0[3], e1[3]; /* each tape's ends along its line, px from its
                          anchor (bar, shoulder, hip) */
  double width[3];     /* px: each tape's width (its window) */
  double lat[3];       /* px: lateral sd of a whole cross-section */
  double lat0[3];      /* px: the same, sharp (a blurred take's usual one is
                          a smear): over the frames it turned little in */
  double wfull[3];     /* weight of a whole cross-section at level */
  double nfull[3];     /* typical number of whole cross-sections */
  double resid[3];     /* typical scatter of their centres, px */
  double level;        /* the take's median tape level */
  double tol_joint[3]; /* px: how far a line may lie from its joint */
  double max_jump;     /* rad: largest change from the track */
} dig_geom;

/* One link's line in one frame. */
typedef struct dig_link_fit {
  dig_line line;
  double angle;      /* image angle atan2(uy, ux), rad */
  double var;        /* rad^2: the direction's variance from the fit's
                        residuals */
  double var_noise;  /* rad^2: the same from the pixels' noise alone, per
                        unit noise (grey level^2) */
  double resid;      /* px: RMS of the cross-sections' centres about it */
  double lat;        /* px: their mean lateral sd */
  double weight;     /* their total weight */
  double s_lo, s_hi; /* anchor coordinates of the first and last */
  double end[4];     /* x0, y0, x1, y1: the line from the first to the last
                        (image px) */
  double ac1;        /* lag-1 autocorrelation of the centres' residuals */
  int ntrim;         /* whole cross-sections left out at the ends (chain.c) */
  double joint_dev;  /* px: the line's distance from where its joint is */
  double joint_miss; /* px: the same, signed (left of the line positive);
                        as fitted, whatever dig_uncertainty turns */
  double smear;      /* px: the blur across its far end the fit allowed for */
  double ax, ay;     /* its joint (bar, shoulder, hip) in the image, px */
  /* the used cross-sections' centres in the image (px, in the line's
   * frame): their weights' sum and weighted first and second moments, for
   * a refit through the joint (uncert.c, pivot_to_joint) */
  double mw, mx, my, mxx, mxy, myy;
  int pivoted;           /* refitted through its joint by dig_uncertainty */
  double joint_share;    /* or turned toward it by this share of the way */
  double joint_expected; /* px: to the miss expected there (uncert.c) */
  double fitted_var;     /* rad^2: the error model's, of the line as fitted
                            (before that turn; uncert.c) */
  double pivot_angle;    /* rad: the turn its miss implied before that */
  int npx;               /* pixels in the cross-sections used */
  int nfull, ncont, npart, nrej, nbins; /* cross-sections: used, contested
                                           by another tape, partial,
                                           rejected, all */
  int reason;
  int sd_dropped;   /* fitted, but left out by dig_uncertainty for its sd */
  int manual;       /* DIG_MANUAL_*: from the corrections file */
  double manual_sd; /* rad: a hand-digitized line's, from the clicks */
} dig_link_fit;

enum { DIG_MANUAL_NONE, DIG_MANUAL_VALUE, DIG_MANUAL_REJECTED };

/* The i-th (0, 1) link angle a (0 phi, 1 theta, 2 psi) is measured from,
 * as its sd counts them (phi: the arm, against the window edge). */
static inline int dig_angle_link(int a, int i) {
  static const int from[3][2] = {
      {DIG_ARM, DIG_ARM}, {DIG_ARM, DIG_TORSO}, {DIG_TORSO, DIG_LEGS}};
  return from[a][i];
}

/* A link usable as measured: fitted, or given by hand. */
static inline int dig_usable(const dig_link_fit *f) {
  return f->reason == DIG_OK ||
         (f->reason == DIG_MANUAL && f->manual == DIG_MANUAL_VALUE);
}

/* ---- corrections.c: tapes digitized by hand --------------------------------
 */
typedef struct dig_correction {
  int frame, link;
  double x1, y1, x2, y2; /* the tape's ends, px; nan: the fit rejected */
} dig_correction;

typedef struct dig_corrections {
  dig_correction *c;
  int n, cap;
} dig_corrections;

const char *dig_link_name(int k); /* arm, torso, legs */
int dig_corrections_read(const char *path, int frames, dig_corrections *C);
/* The whole file anew, atomically (sorted by frame and link). */
int dig_corrections_write(const char *path, dig_corrections *C,
                          const char *take);
void dig_corrections_free(dig_corrections *C);
/* Index of frame's link correction, or -1. */
int dig_corrections_find(const dig_corrections *C, int frame, int link);
int dig_corrections_set(dig_corrections *C, const dig_correction *c);
void dig_corrections_remove(dig_corrections *C, int frame, int link);
/* The link's line from a correction, oriented away from its joint at
 * (ax, ay); returns 1 with a value, 0 for a rejected fit. */
int dig_manual_fit(const dig_correction *c, double ax, double ay,
                   double click_sd, dig_link_fit *f);

/* How far a tape moves across itself while the shutter is open, px, at
 * anchor coordinate s (px from its joint): d0 + d1 s, the joint's own
 * motion across the link and the link's turn (signed, along the line's
 * normal (-uy, ux)).  A sharp take's is near zero. */
typedef struct dig_blur {
  double d0, d1;
} dig_blur;

typedef struct dig_chain dig_chain;
int dig_chain_new(dig_chain **c);
/* The arm of a frame whose torso tape was not told apart, where the torso
 * lies folded along the arm (torso_dir, its image angle as the track
 * predicts it or the last angle between the links carries it over; NaN:
 * not known): reason DIG_MERGED (chain.c says why). */
void dig_chain_folded(dig_link_fit *fits, double torso_dir);
void dig_chain_free(dig_chain *c);
/* Fit the chain of one frame to its evidence (px: the frame's pixels).
 * pred: each link's predicted image angle (NaN: none); blur: each tape's
 * smear; manual[k] (NULL: none) a link digitized by
 * hand, taken as it is.  fits[k].reason says what was found. */
int dig_chain_frame(dig_chain *c, const dig_px *px, const dig_evidence *ev,
                    const dig_geom *G, const double *pred, const dig_blur *blur,
                    const dig_correction *const *manual, double click_sd,
                    dig_link_fit *fits);

/* ---- the frames ------------------------------------------------------------
 */
typedef struct dig_frame {
  dig_seg *segs;
  int nseg;
  int flagged;
  dig_evidence ev;
  /* the strokes assigned to the links (assign.c: the first guess) */
  dig_seg link[DIG_NLINKS]; /* oriented along the chain */
  int reason[DIG_NLINKS];   /* per link tape */
  /* the chain fit (chain.c), and the angles measured from it */
  dig_link_fit fit[DIG_NLINKS];
  double link_sd[DIG_NLINKS]; /* rad, of each link's direction */
  double angle[3];            /* phi theta psi (NaN where missing) */
  double sd[3];               /* their sd, rad (NaN where missing) */
  int angle_reason[3];
  double smear_px[DIG_NLINKS]; /* each tape's smear over this exposure
                                  (smear.c; NaN: not bridged) */
} dig_frame;

typedef struct dig_refs {
  double bx, by;    /* bar (image coordinates) */
  double vx, vy;    /* unit vector up the window edge (image coords) */
  double vsd;       /* rad: sd of the edge's direction */
  double max_resid; /* a stroke wider than this is merged */
  double max_jump;  /* rad: largest change from the prediction */
  double frame_rate;
  double shutter;  /* open fraction of the frame period */
  double width;    /* px: the tapes' width */
  double unit;     /* px tolerances of a 2 px tape, scaled to the take's */
  double size;     /* distances of a 320x240 frame, scaled to the take's */
  int facing;      /* 1: the performer faces image-right (the conventions');
                      -1: image-left, every angle mirrored */
  int inter_frame; /* the codec predicts frames from others (H.264, ...):
                      the error model's weights for such film (uncert.c) */
} dig_refs;

/* ---- assign.c: strokes to links (the first guess) -------------------------
 */
/* The chain's scales as the strokes show them. */
typedef struct dig_scales {
  double r_lower, r_arm; /* far ends of the lower and upper arm tapes */
  double r_shoulder;     /* shoulder's distance from the bar */
  double t_off;          /* torso tape's line from the shoulder, across the
                            torso (side_dist; 0: on the shoulder-hip line) */
  double t_near;         /* torso tape's near end from the shoulder */
  double r_hip;          /* hip's distance from the shoulder */
  double t_len;          /* torso tape length */
  double arm_resid;      /* widest fused arm line that is only the arm */
} dig_scales;

/* Assign every frame's strokes to the links (fr[j].link, .reason) and
 * measure the angles from them; *C the scales learned. */
int dig_assign(dig_frame *fr, int n, const dig_refs *refs, dig_scales *C);

/* ---- learn.c: the take's chain, and the passes of the fit -----------------
 */
/* The q-quantile of v[0..n) (sorted in place; interpolated between
 * neighbours); NaN when n == 0. */
double dig_quantile(double *v, int n, double q);
/* The chain from the strokes' assignment. */
int dig_geom_from_strokes(const dig_frame *fr, int n, const dig_refs *R,
                          const dig_scales *C, dig_geom *G);
/* Fit every stride-th frame (tracking each link from frame to frame);
 * pool holds the frames' evidence; the links of C (may be NULL) are taken
 * as corrected by hand.  Then the chain again, from the fits. */
int dig_chain_pass(dig_frame *fr, int n, const dig_px *pool, const dig_geom *G,
                   const dig_refs *R, int stride, const dig_corrections *C,
                   double click_sd);
int dig_geom_from_fits(const dig_frame *fr, int n, const dig_refs *R,
                       dig_geom *G);
/* Frame j fitted again (after a correction), its track from the frames
 * before it; then every angle and sd again. */
int dig_refit_frame(dig_frame *fr, int n, int j, const dig_px *pool,
                    const dig_geom *G, const dig_refs *R,
                    const dig_corrections *C, double click_sd);
/* The angles of every frame from its fits, continuous through the take,
 * with their reasons. */
void dig_angles(dig_frame *fr, int n, const dig_refs *R);

/* ---- uncert.c: each angle's own sd -----------------------------------------
 */
/* Each valid link's sd from its fit, its blur and its visibility (no
 * less than floor_sd), and the angles' sd from the links'; a link whose
 * sd exceeds max_sd (rad) is dropped (reason 1) and the angles measured
 * again; *bar_px the bar's lateral sd the arm's lines were weighed
 * against (px, the take's).  Returns the number dropped. */
int dig_uncertainty(dig_frame *fr, int n, const dig_geom *G, const dig_refs *R,
                    double floor_sd, double max_sd, double *bar_px);
/* The bar's lateral sd, px, that the arm's lines are weighed against where
 * the take's misses of it show no more (uncert.c, JOINT_LATERAL_PX). */
#define DIG_BAR_LATERAL_PX 0.041

/* ---- smear.c: how far the tapes smear in the exposure ------------------- */
typedef struct dig_smear {
  double p90_px[DIG_NLINKS]; /* the 90th percentile over the frames its
                                line was placed in (or bridged between
                                them), px; NaN: too few */
  int frames[DIG_NLINKS];    /* frames not flagged by kip-ingest */
  int lost[DIG_NLINKS];      /* of those, the link not measured in */
} dig_smear;
/* Tape widths of smear past which links are lost (kip_digitize.c says
 * why): the note on stderr, and the review window's caption. */
#define DIG_SMEAR_NOTE 1.5
/* The take's smear per link, and each frame's (dig_frame.smear_px). */
int dig_smear_summary(dig_frame *fr, int n, const dig_geom *G, double shutter,
                      dig_smear *s);

/* ---- overlay.c: the tracking, drawn for a person to check --------------- */
typedef struct dig_overlay_page {
  int frame;
  kip_frame img;
} dig_overlay_page;

int dig_overlay_write(const char *path, const dig_overlay_page *pages, int n,
                      const dig_frame *fr, const dig_refs *R, const dig_geom *G,
                      double edge_x, int height);
/* The grey frame painted at the origin of cr (pixel for pixel, no
 * smoothing: the reader judges the tapes' edges), for the overlay and the
 * review window alike. */
struct _cairo;
void dig_draw_frame(struct _cairo *cr, const kip_frame *img);

/* ---- review.c: the window for what the digitizer could not measure ----- */
typedef struct dig_review_ctx {
  const char *take_path, *corrections_path;
  dig_frame *fr;
  int n;
  const dig_px *pool;
  const dig_geom *G;
  const dig_refs *R;
  dig_corrections *C; /* the corrections so far, saved at every change */
  double click_sd;
  const int *flagged; /* the frames to show */
  int nflagged;
  const dig_overlay_page *pages; /* their images */
  int npages;
  int zoom;               /* 0: to fit */
  int saved;              /* corrections written */
  const dig_smear *smear; /* the take's (its caption's fallback) */
} dig_review_ctx;

int dig_review(dig_review_ctx *x);

/* ---- calibrate.c: static rods at known angles ---------------------------- */
typedef struct dig_calib {
  int rods, frames, samples;
  double rms, sd, bias; /* rad: about the known angles, about each rod's
                           mean, mean error */
  double rod_mean[32], rod_sd[32];
  int rod_n[32];
} dig_calib;

int dig_calibrate(dig_frame *fr, int n, const dig_refs *R, const double *known,
                  int nknown, dig_calib *c);

#endif
