/* kip-digitize: white tapes -> phi, theta, psi per frame (Ghosh 1974,
 * Ch. 2.4).
 *
 *   kip-digitize TAKE.json -o angles.sto [--overlay check.pdf]
 *   kip-digitize calibrate TAKE.json --rods DEG,... [-o calib.ini]
 *
 * One decoding pass finds every frame's strokes; the take's references
 * (the window edge's vertical, the bar) come from all frames together;
 * then the strokes are assigned to the links along the chain and the
 * angles measured.  A frame or link that cannot be measured is NaN with
 * a reason code, never a guess. */
#include "digitize.h"

#include "kip_cli.h"
#include "kip_error.h"
#include "kip_ini.h"
#include "kip_outfile.h"
#include "kip_sto.h"
#include "kip_take.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#define PROG "kip-digitize"
enum { MAX_SEGS = 48, MEDIAN_FRAMES = 11 }; /* odd: still_median */

typedef struct dargs {
  const char *take, *out, *overlay, *overlay_png;
  int every, calibrate, review, decode_only, have_bar, have_vertical;
  int facing_left; /* --facing left: the film's performer faces image-left */
  int tapes_dark;  /* --tapes dark: tapes darker than the body */
  int error_model; /* --error-model: -1 by the codec, 0 intra-, 1 inter-frame */
  double bar[2];
  double vertical_deg[2]; /* --vertical: the direction and its sd, deg */
  double rods[32];
  int nrods;
  int tophat;
  double max_jump_deg;
  const char *calibration; /* rods' calibration: the sd's floor */
  double floor_sd;         /* rad, from it */
  double max_sd_deg;
  const char *corrections; /* hand-digitized tapes */
  double click_sd;         /* px */
  const char *angles;      /* review: the angles whose flagged frames */
  int zoom;                /* review: display scale (0: fit the screen) */
} dargs;

static void usage(FILE *fp) {
  fputs(
      "Usage: " PROG " TAKE.json [-o angles.sto] [options]\n"
      "       " PROG " calibrate TAKE.json --rods DEG,... [-o calib.ini]\n"
      "       " PROG " review TAKE.json ANGLES.sto [--corrections FILE]\n"
      "       " PROG " --decode-only TAKE.json\n"
      "\n"
      "Find the white tapes of every frame of the take (kip-ingest's\n"
      "manifest) and fit the chain of the three links to their pixels, from\n"
      "the bar outwards; write phi, theta, psi per frame, each with its own\n"
      "sd (from the fit, the motion blur and the tape's visibility), quality\n"
      "columns and a reason code (NaN where a link cannot be measured, never\n"
      "a guess).  Angles are counterclockwise with image y up, from the\n"
      "window edge's vertical.\n"
      "\n"
      "review opens a window on each frame ANGLES.sto flags (a link hidden,\n"
      "merged or ambiguous), with the fitted lines drawn: click the two ends\n"
      "of a tape to digitize it by hand (1, 2, 3 choose the arm, torso or\n"
      "legs), a accepts the drawn fit, r rejects it, u undoes; n or space,\n"
      "p: next, previous flagged frame; + and -: zoom; q: quit.  Each\n"
      "correction is saved at once to the corrections file (default:\n"
      "ANGLES.sto with .corrections.tsv), which --corrections applies.\n"
      "The caption says how far a missing link's tape smeared in that\n"
      "frame's exposure (where no frame near it placed the tape, the take's\n"
      "90th percentile) when that is over 1.5 tape widths.\n"
      "\n"
      "-o, --out FILE      angles.sto (default angles.sto); calibrate: an INI\n"
      "                    with angle_sd (default: print only)\n"
      "--overlay FILE.pdf  draw the fitted lines, bar and vertical on every\n"
      "                    n-th frame\n"
      "--overlay-png FILE.png  four of the overlay frames, spread over the\n"
      "                    take, on one PNG sheet (for the report)\n"
      "--every N           overlay every N-th frame (default 10)\n"
      "--bar X,Y           the bar in pixels from the top-left (default: the\n"
      "                    common point of the arm lines over the take)\n"
      "--vertical DEG[,SD] the true vertical, DEG counterclockwise from\n"
      "                    the image's columns (the camera's roll; 0 if it\n"
      "                    was level), with its sd (default 0) added to\n"
      "                    phi's; for a take with no window edge behind the\n"
      "                    performer (default: the window edge's direction)\n"
      "--facing SIDE       right (default) or left: the way the performer\n"
      "                    faces in the image; left for film taken from\n"
      "                    the other side, whose angles are then mirrored\n"
      "                    to the conventions (facing right)\n"
      "--tapes SHADE       white (default) or dark: tapes brighter, or\n"
      "                    darker, than the body under them (dark: the\n"
      "                    frames' negative is searched for white tapes)\n"
      "--error-model KIND  the sd's weights: auto (default: by the codec the\n"
      "                    video names), intra-frame (each frame coded\n"
      "                    alone: MJPG, PNG, lossless) or inter-frame\n"
      "                    (frames predicted from others at a low bit rate:\n"
      "                    H.264 as phones write it); intra-frame for a\n"
      "                    predicting codec at a high bit rate\n"
      "--tophat N          top-hat element, px, odd (default: twice the\n"
      "                    tapes' width, measured on the take)\n"
      "--max-jump DEG      refuse a link turning this far from its track in\n"
      "                    one frame (default 35)\n"
      "--max-sd DEG        leave out a link or an angle measured no better\n"
      "                    than this (its own sd; default 0.4), or an arm\n"
      "                    or torso line whose miss of its joint, out of\n"
      "                    the take's run, implies twice this\n"
      "--calibration FILE  kip-digitize calibrate's INI: its angle_sd is the\n"
      "                    floor of every sd\n"
      "--corrections FILE  tapes digitized by hand (review writes it): those\n"
      "                    links are measured from the clicks (reason 6)\n"
      "--click-sd PX       the clicks' precision (default 1 px)\n"
      "--zoom N            review: display scale 1-8 (default: to fit)\n"
      "--rods DEG,...      calibrate: the rods' known angles from the\n"
      "                    downward vertical\n"
      "--decode-only       only decode the take's frames (for make bench)\n"
      "-v, --verbose       progress on stderr\n"
      "\n"
      "exit status: 0 success, 1 bad input, 2 usage error\n",
      fp);
}

enum {
  OPT_OUT,
  OPT_OVERLAY,
  OPT_OVERLAY_PNG,
  OPT_EVERY,
  OPT_BAR,
  OPT_VERTICAL,
  OPT_TOPHAT,
  OPT_MAX_JUMP,
  OPT_MAX_SD,
  OPT_CALIBRATION,
  OPT_CORRECTIONS,
  OPT_CLICK_SD,
  OPT_ZOOM,
  OPT_RODS,
  OPT_DECODE_ONLY,
  OPT_FACING,
  OPT_TAPES,
  OPT_ERROR_MODEL
};
static const kip_cli_opt options[] = {{"--out", 'o', 1, OPT_OUT},
                                      {"--overlay", 0, 1, OPT_OVERLAY},
                                      {"--overlay-png", 0, 1, OPT_OVERLAY_PNG},
                                      {"--every", 0, 1, OPT_EVERY},
                                      {"--bar", 0, 1, OPT_BAR},
                                      {"--vertical", 0, 1, OPT_VERTICAL},
                                      {"--tophat", 0, 1, OPT_TOPHAT},
                                      {"--max-jump", 0, 1, OPT_MAX_JUMP},
                                      {"--max-sd", 0, 1, OPT_MAX_SD},
                                      {"--calibration", 0, 1, OPT_CALIBRATION},
                                      {"--corrections", 0, 1, OPT_CORRECTIONS},
                                      {"--click-sd", 0, 1, OPT_CLICK_SD},
                                      {"--zoom", 0, 1, OPT_ZOOM},
                                      {"--rods", 0, 1, OPT_RODS},
                                      {"--decode-only", 0, 0, OPT_DECODE_ONLY},
                                      {"--facing", 0, 1, OPT_FACING},
                                      {"--tapes", 0, 1, OPT_TAPES},
                                      {"--error-model", 0, 1, OPT_ERROR_MODEL},
                                      {NULL, 0, 0, 0}};

static int parse_overlay_png(const char *v, dargs *a) {
  size_t len = strlen(v);
  if (len < 5 || strcmp(v + len - 4, ".png") != 0)
    return kip_error(KIP_EUSAGE, "--overlay-png '%s': want a FILE.png", v);
  a->overlay_png = v;
  return KIP_OK;
}

static int parse_tophat(const char *o, const char *v, dargs *a) {
  int st = kip_cli_int(o, v, 3, 99, &a->tophat);
  if (!st && a->tophat % 2 == 0)
    st = kip_error(KIP_EUSAGE, "%s '%s': want an odd size 3-99", o, v);
  return st;
}

static int parse_bar(const char *o, const char *v, dargs *a) {
  int n;
  int st = kip_cli_doubles(o, v, a->bar, 2, &n);
  if (!st && n != 2)
    st = kip_error(KIP_EUSAGE, "%s '%s': want X,Y", o, v);
  a->have_bar = 1;
  return st;
}

/* DEG or DEG,SD: a roll of more than 45 degrees is a camera on its side,
 * which the angle conventions (the performer faces image-right) exclude. */
static int parse_vertical(const char *o, const char *v, dargs *a) {
  int n;
  a->vertical_deg[1] = 0;
  int st = kip_cli_doubles(o, v, a->vertical_deg, 2, &n);
  if (!st && (n < 1 || fabs(a->vertical_deg[0]) > 45 ||
              !(a->vertical_deg[1] >= 0 && a->vertical_deg[1] < 10)))
    st =
        kip_error(KIP_EUSAGE,
                  "%s '%s': want DEG (-45 to 45) or DEG,SD (SD 0 to 10)", o, v);
  a->have_vertical = 1;
  return st;
}

/* An option of two words: *on = (v is yes); anything else is a usage
 * error that says what the option means. */
static int parse_either(const char *o, const char *v, const char *no,
                        const char *yes, const char *meaning, int *on) {
  if (strcmp(v, no) && strcmp(v, yes))
    return kip_error(KIP_EUSAGE, "%s '%s': %s or %s (%s)", o, v, no, yes,
                     meaning);
  *on = strcmp(v, yes) == 0;
  return KIP_OK;
}

static int parse_error_model(const char *o, const char *v, dargs *a) {
  static const char *kind[] = {"auto", "intra-frame", "inter-frame"};
  for (int k = 0; k < 3; k++)
    if (strcmp(v, kind[k]) == 0) {
      a->error_model = k - 1;
      return KIP_OK;
    }
  return kip_error(KIP_EUSAGE,
                   "%s '%s': auto, intra-frame or inter-frame (the codec's "
                   "kind, which sets the error model's weights)",
                   o, v);
}

static int operand(const kip_cli *c, const char *v, dargs *a) {
  if (!a->take) {
    a->take = v;
    return KIP_OK;
  }
  if (a->review && !a->angles) {
    a->angles = v;
    return KIP_OK;
  }
  return kip_error(KIP_EUSAGE, "one operand too many ('%s'; try '%s --help')",
                   v, c->prog);
}

static int parse_one(const kip_cli *c, int id, dargs *a) {
  const char *o = c->opt, *v = c->value;
  switch (id) {
  case OPT_OUT: a->out = v; return KIP_OK;
  case OPT_OVERLAY: a->overlay = v; return KIP_OK;
  case OPT_OVERLAY_PNG: return parse_overlay_png(v, a);
  case OPT_EVERY: return kip_cli_int(o, v, 1, 1000000, &a->every);
  case OPT_BAR: return parse_bar(o, v, a);
  case OPT_VERTICAL: return parse_vertical(o, v, a);
  case OPT_TOPHAT: return parse_tophat(o, v, a);
  case OPT_MAX_JUMP: return kip_cli_positive(o, v, &a->max_jump_deg);
  case OPT_MAX_SD: return kip_cli_positive(o, v, &a->max_sd_deg);
  case OPT_CALIBRATION: a->calibration = v; return KIP_OK;
  case OPT_CORRECTIONS: a->corrections = v; return KIP_OK;
  case OPT_CLICK_SD: return kip_cli_positive(o, v, &a->click_sd);
  case OPT_ZOOM: return kip_cli_int(o, v, 1, 8, &a->zoom);
  case OPT_RODS: return kip_cli_doubles(o, v, a->rods, 32, &a->nrods);
  case OPT_DECODE_ONLY: a->decode_only = 1; return KIP_OK;
  case OPT_FACING:
    return parse_either(o, v, "right", "left",
                        "the way the performer faces in the image",
                        &a->facing_left);
  case OPT_TAPES:
    return parse_either(o, v, "white", "dark",
                        "the tapes brighter or darker than the body under "
                        "them",
                        &a->tapes_dark);
  case OPT_ERROR_MODEL: return parse_error_model(o, v, a);
  case KIP_CLI_OPERAND: return operand(c, v, a);
  default: return KIP_EUSAGE; /* KIP_CLI_ERROR: the message is recorded */
  }
}

/* review's default corrections file: ANGLES.sto -> ANGLES.corrections.tsv */
static char default_corrections[4096];
static const char *corrections_beside(const char *angles) {
  size_t n = strlen(angles);
  if (n > 4 && strcmp(angles + n - 4, ".sto") == 0)
    n -= 4;
  snprintf(default_corrections, sizeof default_corrections,
           "%.*s.corrections.tsv", (int)n, angles);
  return default_corrections;
}

/* The options that belong to one mode only. */
static int check_modes(const kip_cli *c, dargs *a) {
  if (a->calibrate && a->nrods == 0)
    return kip_error(KIP_EUSAGE, "calibrate needs --rods DEG,...");
  if (!a->calibrate && a->nrods)
    return kip_error(KIP_EUSAGE, "--rods is for calibrate");
  if (a->review && !a->angles)
    return kip_error(KIP_EUSAGE, "missing ANGLES.sto (try '%s --help')",
                     c->prog);
  if (!a->review && a->zoom)
    return kip_error(KIP_EUSAGE, "--zoom is for review");
  if (a->review && (a->out || a->overlay || a->overlay_png))
    return kip_error(KIP_EUSAGE, "review writes only its corrections file");
  return KIP_OK;
}

/* kip-digitize [calibrate|review] ...: c->prog names the subcommand. */
static int parse_args(int argc, char **argv, dargs *a, kip_cli *c) {
  memset(a, 0, sizeof *a);
  a->every = 10;
  a->tophat = 0;
  a->max_jump_deg = 35;
  /* A reported angle a degree off is then at least a 2.5-sd event (one in
   * eighty at the gate, rarer below it) for an honest sd.  At 0.5 it was a
   * 2-sd one, and the dim 32 frames/s bench scene had 2.2 % of its frames
   * valid a degree off (tests/bench_digitize.sh, two seeds); at 0.4 none,
   * and every scene that had 95 % of its visible frames valid still does. */
  a->max_sd_deg = 0.4;
  a->click_sd = 1.0;
  a->error_model = -1;
  a->calibrate = argc > 1 && strcmp(argv[1], "calibrate") == 0;
  a->review = argc > 1 && strcmp(argv[1], "review") == 0;
  int sub = a->calibrate || a->review;
  kip_cli_init(c,
               a->calibrate ? PROG " calibrate"
               : a->review  ? PROG " review"
                            : PROG,
               options, usage, argc, argv, 1 + sub);
  for (int id; (id = kip_cli_next(c)) != KIP_CLI_END;) {
    int st = parse_one(c, id, a);
    if (st)
      return st;
  }
  if (!a->take)
    return kip_error(KIP_EUSAGE, "missing TAKE.json (try '%s --help')",
                     c->prog);
  int st = check_modes(c, a);
  if (st)
    return st;
  if (a->review && !a->corrections)
    a->corrections = corrections_beside(a->angles);
  if (!a->calibrate && !a->review && !a->out)
    a->out = "angles.sto";
  if (a->out && !*a->out)
    return kip_error(KIP_EUSAGE, "empty output file name");
  return KIP_OK;
}

/* ---- the one decoding pass ----------------------------------------------- */
typedef struct take_data {
  kip_take t;
  char *video;
  dig_frame *fr;
  dig_seg *segs; /* MAX_SEGS per frame */
  dig_px *pool;  /* every frame's evidence (dig_evidence) */
  size_t pool_n, pool_cap;
  int tophat;            /* the element used */
  double bar_lateral_px; /* the bar's lateral sd the arm was turned by */
  double width;          /* the tapes' width, px */
  char codec[16];        /* the video's (kip_vreader_codec) */
  int inter_frame;       /* and whether it predicts frames from others */
  kip_frame *still[MEDIAN_FRAMES];
  int nstill;
  /* the middle pair of the stills but the last, found by the worker as
   * they come (still_median; NULL: not found, dig_vertical sorts them) */
  unsigned char *med_lo, *med_hi;
  dig_overlay_page *pages; /* frames kept: the overlay's, the review's */
  int npages;
  unsigned char *review; /* frames the review shows */
  dig_corrections corr;  /* the hand-digitized tapes */
  dig_smear smear;       /* how far the tapes smeared (smear.c) */
  /* the window edge, found in a thread of its own while the chain is
   * fitted (only the angles need it) */
  pthread_t vertical;
  int vertical_started, vertical_st;
  int vertical_given; /* --vertical: no edge is looked for */
  double vx, vy, edge_x, edge_resid, vertical_sd;
  char vertical_msg[900];
} take_data;

static void take_data_free(take_data *d) {
  if (d->vertical_started)
    pthread_join(d->vertical, NULL);
  for (int i = 0; i < d->nstill; i++) {
    kip_frame_free(d->still[i]);
    free(d->still[i]);
  }
  free(d->med_lo);
  free(d->med_hi);
  for (int i = 0; i < d->npages; i++)
    kip_frame_free(&d->pages[i].img);
  free(d->pages);
  free(d->review);
  dig_corrections_free(&d->corr);
  free(d->fr);
  free(d->segs);
  free(d->pool);
  free(d->video);
  kip_take_free(&d->t);
}

static int keep_copy(const kip_frame *f, kip_frame *dst) {
  int st = kip_frame_alloc(dst, f->w, f->h);
  if (!st)
    memcpy(dst->px, f->px, (size_t)f->w * f->h);
  return st;
}

/* The tapes' width w and the element k that holds them (unless --tophat
 * fixed it), as the take's first frames showed them (use_frame). */
static void set_scale(const dargs *a, dig_tapes_cfg *cfg, take_data *d,
                      double w, int k) {
  d->width = w;
  if (!a->tophat)
    cfg->tophat = k;
  d->tophat = cfg->tophat;
  /* strokes smaller than a square of the tape's width are specks */
  cfg->min_px = (int)fmax(6, 1.5 * w * w);
  cfg->trim = fmax(1.5, 0.5 * w);
}

/* ---- the one decoding pass, in two threads --------------------------------
 * The main thread decodes; a worker finds each frame's tapes as soon as it
 * is decoded, so that finding them costs no time beside the decoding (on a
 * machine with a second core).  Frames pass through a small ring of slots,
 * in order; the results do not depend on the timing. */
enum { NSLOT = 8, SCALE_FRAMES = 10 };

typedef struct frame_slot {
  kip_frame f;
  int j, full;
} frame_slot;

typedef struct frame_pipe {
  pthread_mutex_t mu;
  pthread_cond_t cv;
  frame_slot slot[NSLOT];
  int put, get; /* frames handed over, frames taken */
  int done;     /* the decoder has no more */
  int stop;     /* either side failed */
  int st;       /* the worker's status */
  const dargs *a;
  take_data *d;
  dig_tapes tp;
  dig_tapes_cfg cfg;
  int next_still;
  kip_frame negative; /* --tapes dark: the frame the tapes are found in */
  kip_frame early[SCALE_FRAMES]; /* the first frames, until the scale */
  double scale_w;                /* their narrowest tapes' width (px) */
  int scale_k;                   /* and its element */
} frame_pipe;

/* The stills' median in two steps (dig_median_pair): the middle pair of
 * all but the last, by the worker while the take's last frames are still
 * being decoded; the window edge's thread takes the last still with it
 * row by row, so that the edge is found sooner after the decoding. */
static int still_median(take_data *d) {
  if (d->nstill != MEDIAN_FRAMES - 1)
    return KIP_OK;
  size_t n = (size_t)d->still[0]->w * d->still[0]->h;
  d->med_lo = malloc(n);
  d->med_hi = malloc(n);
  if (!d->med_lo || !d->med_hi)
    return kip_error(KIP_ESYSTEM, "out of memory");
  dig_median_pair(d->still, MEDIAN_FRAMES - 1, d->med_lo, d->med_hi);
  return KIP_OK;
}

/* Dark tapes on a light body are white ones in the frame's negative,
 * where everything else (the top-hat, the thresholds, the chain, the
 * error model) holds as it is; the window edge, the stills and the
 * overlay keep the frame as filmed. */
static int negative_of(const kip_frame *f, kip_frame *neg) {
  if (!neg->px || neg->w != f->w || neg->h != f->h) {
    kip_frame_free(neg);
    if (kip_frame_alloc(neg, f->w, f->h))
      return kip_error(KIP_ESYSTEM, "out of memory");
  }
  size_t n = (size_t)f->w * f->h;
  for (size_t i = 0; i < n; i++)
    neg->px[i] = (unsigned char)(255 - f->px[i]);
  return KIP_OK;
}

/* *tf: the frame f as the tapes are white in it (its negative for
 * --tapes dark, in p's buffer). */
static int tape_frame(frame_pipe *p, const kip_frame *f, const kip_frame **tf) {
  *tf = f;
  if (!p->a->tapes_dark)
    return KIP_OK;
  *tf = &p->negative;
  return negative_of(f, &p->negative);
}

/* The tapes of frame j, and what else the take keeps of it. */
static int find_tapes(frame_pipe *p, const kip_frame *f, int j) {
  const dargs *a = p->a;
  take_data *d = p->d;
  const kip_take *t = &d->t;
  dig_frame *fr = &d->fr[j];
  fr->segs = d->segs + (size_t)j * MAX_SEGS;
  const kip_frame *tf;
  int st = tape_frame(p, f, &tf);
  /* Every frame's evidence; the strokes (the bar's lines, the first
   * assignment) from every other frame, which is plenty for them, but
   * from all the rods' */
  int cap = a->calibrate || j % 2 == 0 ? MAX_SEGS : 0;
  if (!st)
    st = dig_tapes_find(&p->tp, &p->cfg, tf, fr->segs, cap, &fr->nseg, &fr->ev,
                        &d->pool, &d->pool_n, &d->pool_cap);
  if (!st && j == p->next_still && d->nstill < MEDIAN_FRAMES) {
    d->still[d->nstill] = calloc(1, sizeof(kip_frame));
    st = d->still[d->nstill] ? keep_copy(f, d->still[d->nstill])
                             : kip_error(KIP_ESYSTEM, "out of memory");
    d->nstill++;
    p->next_still =
        (int)((long)d->nstill * (t->frames - 1) / (MEDIAN_FRAMES - 1));
    if (p->next_still <= j)
      p->next_still = j + 1;
    if (!st)
      st = still_median(d);
  }
  if (!st && (((a->overlay || a->overlay_png) && j % a->every == 0) ||
              (d->review && d->review[j]))) {
    d->pages[d->npages].frame = j;
    st = keep_copy(f, &d->pages[d->npages].img);
    if (!st)
      d->npages++;
  }
  return st;
}

/* The tape's width in frame f (NaN where it shows no long strokes), the
 * narrowest so far kept. */
static int measure_scale(frame_pipe *p, const kip_frame *f) {
  const kip_frame *tf;
  int k;
  double w;
  int st = tape_frame(p, f, &tf);
  if (!st)
    st = dig_tape_scale(&p->tp, &p->cfg, tf, &k, &w);
  if (!st && !isnan(w) && !(w >= p->scale_w))
    p->scale_w = w, p->scale_k = k;
  return st;
}

/* What the worker does with frame j.  The tapes' width (and the element
 * that holds them) is the narrowest the first SCALE_FRAMES frames show, and
 * only then are their tapes found, with it: a tape is narrowest where it
 * is sharp, and blur only widens it.  From the first frame alone (as
 * before) a 32 frames/s take with the shutter open 0.9 and a wall brighter
 * than the body measured its 2.7 px tapes 5.1 px wide (its first six
 * frames 4.5-5.5, the next four 2.7-2.8); the element twice that kept the
 * wall between the blurred limbs, the bar came out 43 px off (13 lines
 * through it, not 53), and ten frames were valid tens of degrees off. */
static int use_frame(frame_pipe *p, const kip_frame *f, int j) {
  take_data *d = p->d;
  int last = (d->t.frames < SCALE_FRAMES ? d->t.frames : SCALE_FRAMES) - 1;
  if (j > last)
    return find_tapes(p, f, j);
  int st = keep_copy(f, &p->early[j]);
  if (!st)
    st = measure_scale(p, &p->early[j]);
  if (st || j < last)
    return st;
  if (!isnan(p->scale_w))
    set_scale(p->a, &p->cfg, d, p->scale_w, p->scale_k);
  for (int i = 0; i <= last && !st; i++)
    st = find_tapes(p, &p->early[i], i);
  for (int i = 0; i <= last; i++)
    kip_frame_free(&p->early[i]);
  return st;
}

static void *worker(void *arg) {
  frame_pipe *p = arg;
  for (;;) {
    pthread_mutex_lock(&p->mu);
    frame_slot *s = &p->slot[p->get % NSLOT];
    while (!s->full && !p->done && !p->stop)
      pthread_cond_wait(&p->cv, &p->mu);
    int go = s->full && !p->stop;
    pthread_mutex_unlock(&p->mu);
    if (!go)
      break;
    int st = use_frame(p, &s->f, s->j);
    pthread_mutex_lock(&p->mu);
    s->full = 0;
    p->get++;
    if (st) {
      p->st = st;
      p->stop = 1;
    }
    pthread_cond_broadcast(&p->cv);
    pthread_mutex_unlock(&p->mu);
  }
  return NULL;
}

/* The decoder's side: the next free slot (NULL once the worker failed). */
static frame_slot *free_slot(frame_pipe *p) {
  pthread_mutex_lock(&p->mu);
  frame_slot *s = &p->slot[p->put % NSLOT];
  while (s->full && !p->stop)
    pthread_cond_wait(&p->cv, &p->mu);
  if (p->stop)
    s = NULL;
  pthread_mutex_unlock(&p->mu);
  return s;
}

static void hand_over(frame_pipe *p, frame_slot *s, int j) {
  pthread_mutex_lock(&p->mu);
  s->j = j;
  s->full = 1;
  p->put++;
  pthread_cond_broadcast(&p->cv);
  pthread_mutex_unlock(&p->mu);
}

static void finish(frame_pipe *p, int failed) {
  pthread_mutex_lock(&p->mu);
  p->done = 1;
  if (failed)
    p->stop = 1;
  pthread_cond_broadcast(&p->cv);
  pthread_mutex_unlock(&p->mu);
}

/* Decode every frame into the pipe (or, for --decode-only, nowhere). */
static int decode_frames(const dargs *a, take_data *d, kip_vreader *r,
                         frame_pipe *p) {
  const kip_take *t = &d->t;
  kip_frame scratch = {0, 0, NULL};
  int j = 0, st = KIP_OK;
  for (;; j++) {
    frame_slot *s = p ? free_slot(p) : NULL;
    if (p && !s)
      break; /* the worker failed: its status says why */
    kip_frame *f = s ? &s->f : &scratch;
    int got;
    st = kip_vreader_next(r, f, &got);
    if (st || !got)
      break;
    if (j >= t->frames) {
      st = kip_error(KIP_EINPUT, "%s: more frames than the manifest's %d",
                     d->video, t->frames);
      break;
    }
    if (f->w != t->width || f->h != t->height) {
      st = kip_error(KIP_EINPUT, "%s: frame %d is %dx%d, the manifest %dx%d",
                     d->video, j, f->w, f->h, t->width, t->height);
      break;
    }
    if (s)
      hand_over(p, s, j);
    if (j % 100 == 0)
      kip_progress(PROG ": frame %d of %d", j, t->frames);
  }
  if (!st && !(p && p->stop) && j != t->frames)
    st = kip_error(KIP_EINPUT, "%s: %d frames, the manifest says %d", d->video,
                   j, t->frames);
  kip_frame_free(&scratch);
  (void)a;
  return st;
}

static int decode_pass(const dargs *a, take_data *d) {
  kip_take *t = &d->t;
  kip_vreader *r;
  int st = kip_vreader_open(d->video, &r);
  if (st)
    return st;
  snprintf(d->codec, sizeof d->codec, "%s", kip_vreader_codec(r));
  d->inter_frame =
      a->error_model < 0 ? kip_vreader_inter_frame(r) : a->error_model;
  d->tophat = a->tophat ? a->tophat : 5;
  d->width = NAN;
  if (a->decode_only) {
    st = decode_frames(a, d, r, NULL);
    kip_vreader_close(r);
    return st;
  }
  frame_pipe p;
  memset(&p, 0, sizeof p);
  p.a = a;
  p.d = d;
  p.scale_w = NAN;
  p.cfg = (dig_tapes_cfg){d->tophat, 0.3, 12, 6, 3.0, 1.5, {0, 0, 0, 0}};
  if (t->roi_in_take)
    memcpy(p.cfg.mask_roi, t->strobe_roi, sizeof p.cfg.mask_roi);
  st = dig_tapes_init(&p.tp, t->width, t->height);
  pthread_t th;
  int started = 0;
  if (!st) {
    pthread_mutex_init(&p.mu, NULL);
    pthread_cond_init(&p.cv, NULL);
    if (pthread_create(&th, NULL, worker, &p) != 0)
      st = kip_error(KIP_ESYSTEM, "cannot start a thread");
    else
      started = 1;
  }
  if (!st)
    st = decode_frames(a, d, r, &p);
  if (started) {
    finish(&p, st != KIP_OK);
    pthread_join(th, NULL);
    pthread_mutex_destroy(&p.mu);
    pthread_cond_destroy(&p.cv);
    if (!st)
      st = p.st; /* the worker's failure, recorded by kip_error */
  }
  for (int i = 0; i < NSLOT; i++)
    kip_frame_free(&p.slot[i].f);
  kip_frame_free(&p.negative);
  for (int i = 0; i < SCALE_FRAMES; i++)
    kip_frame_free(&p.early[i]);
  dig_tapes_free(&p.tp);
  kip_vreader_close(r);
  return st;
}

/* review: the frames ANGLES.sto does not measure wholly (a link hidden,
 * merged, ambiguous, flagged, or corrected by hand already). */
static int flagged_frames(const dargs *a, take_data *d) {
  kip_sto s;
  int st = kip_sto_read(a->angles, &s);
  if (st)
    return st;
  int col[3];
  static const char *const names[3] = {"phi_reason", "theta_reason",
                                       "psi_reason"};
  for (int k = 0; k < 3 && !st; k++)
    if ((col[k] = kip_sto_col(&s, names[k])) < 0)
      st = kip_error(KIP_EINPUT,
                     "%s: no column '%s' (not kip-digitize's "
                     "angles?)",
                     a->angles, names[k]);
  if (!st && (int)s.nrows != d->t.frames)
    st = kip_error(KIP_EINPUT, "%s: %zu rows, but the take %s has %d frames",
                   a->angles, s.nrows, a->take, d->t.frames);
  if (!st && !(d->review = calloc((size_t)d->t.frames, 1)))
    st = kip_error(KIP_ESYSTEM, "out of memory");
  for (size_t j = 0; !st && j < s.nrows; j++)
    for (int k = 0; k < 3; k++) {
      double r = kip_sto_at(&s, j, (size_t)col[k]);
      if ((r >= DIG_HIDDEN && r <= DIG_FLAGGED) || r == DIG_MANUAL)
        d->review[j] = 1;
    }
  kip_sto_free(&s);
  return st;
}

static int load(const dargs *a, take_data *d) {
  memset(d, 0, sizeof *d);
  int st = kip_take_read(a->take, &d->t);
  if (st)
    return st;
  d->video = kip_take_video_path(a->take, d->t.video);
  size_t n = (size_t)d->t.frames;
  d->fr = calloc(n, sizeof *d->fr);
  d->segs = malloc(n * MAX_SEGS * sizeof *d->segs);
  d->pages = calloc(n + 2, sizeof *d->pages);
  if (!d->video || !d->fr || !d->segs || !d->pages)
    return kip_error(KIP_ESYSTEM, "out of memory");
  for (int i = 0; i < d->t.n_flagged; i++)
    d->fr[d->t.flagged_frames[i]].flagged = 1;
  if (a->review && (st = flagged_frames(a, d)))
    return st;
  if (a->corrections && (!a->review || access(a->corrections, F_OK) == 0) &&
      (st = dig_corrections_read(a->corrections, d->t.frames, &d->corr)))
    return st;
  return decode_pass(a, d);
}

/* Prefix a library message with the file it concerns (the message is
 * copied first: kip_error writes into the buffer it would read). */
static int with_file(int st, const char *file) {
  char msg[900];
  snprintf(msg, sizeof msg, "%s", kip_error_message());
  return kip_error(st, "%s: %s", file, msg);
}

/* ---- the take's references ---------------------------------------------- */
static int cmp_double(const void *x, const void *y) {
  double a = *(const double *)x, b = *(const double *)y;
  return (a > b) - (a < b);
}

static int references_bar(const dargs *a, take_data *d, dig_refs *R,
                          int *bar_lines);

static void *vertical_thread(void *arg) {
  take_data *d = arg;
  int pair = d->med_lo && d->nstill == MEDIAN_FRAMES;
  d->vertical_st = pair ? dig_vertical_pair(d->video, d->med_lo, d->med_hi,
                                            d->still[MEDIAN_FRAMES - 1], &d->vx,
                                            &d->vy, &d->edge_x, &d->edge_resid)
                        : dig_vertical(d->video, d->still, d->nstill, &d->vx,
                                       &d->vy, &d->edge_x, &d->edge_resid);
  if (d->vertical_st)
    snprintf(d->vertical_msg, sizeof d->vertical_msg, "%s",
             kip_error_message());
  return NULL;
}

/* The window edge's direction into R, once its thread is done. */
static int vertical_done(take_data *d, dig_refs *R, double *edge_x,
                         double *edge_resid) {
  if (d->vertical_given) {
    R->vx = d->vx, R->vy = d->vy;
    R->vsd = d->vertical_sd;
    *edge_x = R->bx; /* the overlay draws the given vertical through the bar */
    *edge_resid = 0;
    return KIP_OK;
  }
  if (d->vertical_started) {
    pthread_join(d->vertical, NULL);
    d->vertical_started = 0;
  } else if (!d->vertical_msg[0] && !d->vertical_st)
    vertical_thread(d); /* no thread: found here */
  if (d->vertical_st == KIP_EINPUT)
    return kip_error(d->vertical_st,
                     "%s; give --vertical DEG, the true vertical's angle "
                     "from the image's columns (the camera's roll; 0 if it "
                     "was level)",
                     d->vertical_msg);
  if (d->vertical_st)
    return kip_error(d->vertical_st, "%s", d->vertical_msg);
  R->vx = d->vx, R->vy = d->vy;
  *edge_x = d->edge_x, *edge_resid = d->edge_resid;
  /* the edge's direction from its scatter over the frame's height */
  double hgt = d->t.height;
  R->vsd = d->edge_resid * sqrt(12.0) / (hgt * sqrt(hgt));
  return KIP_OK;
}

static int references(const dargs *a, take_data *d, dig_refs *R, double *edge_x,
                      double *edge_resid, int *bar_lines) {
  memset(R, 0, sizeof *R);
  R->frame_rate = d->t.frame_rate;
  R->shutter = d->t.shutter;
  R->max_jump = a->max_jump_deg * M_PI / 180;
  R->facing = a->facing_left ? -1 : 1;
  R->inter_frame = d->inter_frame;
  R->size = fmax(1, fmin(d->t.width, d->t.height) / 240.0);
  if (a->have_vertical) {
    /* up in the image (y down), turned counterclockwise (y up) by the roll:
     * the window edge's direction as dig_vertical gives it */
    double roll = a->vertical_deg[0] * M_PI / 180;
    d->vertical_given = 1;
    d->vx = 0.0 - sin(roll), d->vy = -cos(roll); /* (0 - 0: no -0 printed) */
    d->vertical_sd = a->vertical_deg[1] * M_PI / 180;
  } else
    d->vertical_started =
        pthread_create(&d->vertical, NULL, vertical_thread, d) == 0;
  int st = references_bar(a, d, R, bar_lines);
  /* a take without its edge says so first, as it always has */
  if (st && vertical_done(d, R, edge_x, edge_resid))
    return KIP_EINPUT;
  return st;
}

/* The bar, and the tapes' width and scale, from the strokes. */
static int references_bar(const dargs *a, take_data *d, dig_refs *R,
                          int *bar_lines) {
  int st = KIP_OK;
  /* Strokes are one tape wide: a much wider one is two run together. */
  size_t total = 0;
  for (int j = 0; j < d->t.frames; j++)
    total += (size_t)d->fr[j].nseg;
  double *res = malloc(sizeof *res * (total + 1));
  double *px = malloc(sizeof *px * (total + 1)),
         *py = malloc(sizeof *py * (total + 1));
  double *ux = malloc(sizeof *ux * (total + 1)),
         *uy = malloc(sizeof *uy * (total + 1));
  if (!res || !px || !py || !ux || !uy) {
    free(res), free(px), free(py), free(ux), free(uy);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  int m = 0, nl = 0;
  for (int j = 0; j < d->t.frames; j++)
    for (int i = 0; i < d->fr[j].nseg; i++)
      res[m++] = d->fr[j].segs[i].resid;
  qsort(res, (size_t)m, sizeof *res, cmp_double);
  double med = m ? res[m / 2] : 0.65;
  R->max_resid = fmax(1.0, 2.2 * med);
  R->width = isnan(d->width) ? sqrt(12.0) * med : d->width;
  /* pixel tolerances tuned on 2 px tapes, in proportion to wider ones */
  R->unit = fmax(1, R->width / 2.25);
  for (int j = 0; j < d->t.frames; j++)
    for (int i = 0; i < d->fr[j].nseg; i++) {
      const dig_seg *s = &d->fr[j].segs[i];
      if (s->s1 - s->s0 >= 8 * R->unit && s->resid < 1.5 * R->unit) {
        px[nl] = s->cx, py[nl] = s->cy, ux[nl] = s->ux, uy[nl] = s->uy;
        nl++;
      }
    }
  if (a->have_bar) {
    R->bx = a->bar[0];
    R->by = a->bar[1];
    *bar_lines = 0;
  } else {
    st = dig_common_point(px, py, ux, uy, nl, 1.5 * R->unit, &R->bx, &R->by,
                          bar_lines);
    if (st)
      st = with_file(st, d->video);
  }
  free(res), free(px), free(py), free(ux), free(uy);
  return st;
}

/* ---- outputs ------------------------------------------------------------- */
static int write_angles(const dargs *a, const take_data *d, const dig_refs *R,
                        const dig_geom *G, double edge_resid, int bar_lines,
                        int argc, char **argv) {
  static const char *const cols[] = {
      "time",      "phi",        "theta",        "psi",
      "phi_sd",    "theta_sd",   "psi_sd",       "phi_px",
      "phi_resid", "theta_px",   "theta_resid",  "psi_px",
      "psi_resid", "phi_reason", "theta_reason", "psi_reason"};
  enum { NCOLS = 16 };
  kip_sto s;
  int st = kip_sto_init(&s, "angles", NCOLS, cols);
  if (st)
    return st;
  const kip_take *t = &d->t;
  int valid = 0;
  for (int j = 0; j < t->frames && !st; j++) {
    const dig_frame *f = &d->fr[j];
    double row[NCOLS] = {j / t->frame_rate, f->angle[0], f->angle[1],
                         f->angle[2],       f->sd[0],    f->sd[1],
                         f->sd[2]};
    for (int k = 0; k < DIG_NLINKS; k++) {
      int ok = f->fit[k].reason == DIG_OK;
      row[7 + 2 * k] = ok ? f->fit[k].npx : NAN;
      row[8 + 2 * k] = ok ? f->fit[k].resid : NAN;
      row[13 + k] = f->angle_reason[k];
    }
    valid += !isnan(f->angle[0]) && !isnan(f->angle[1]) && !isnan(f->angle[2]);
    st = kip_sto_append_row(&s, row);
  }
#define META(k, ...)                                                           \
  if (!st)                                                                     \
  st = kip_sto_set_meta(&s, k, __VA_ARGS__)
  META("command", "%s", kip_cli_command_line(argc, argv));
  META("take", "%s", a->take);
  META("video", "%s", d->video);
  META("frame_rate", "%.12g", t->frame_rate);
  META("frame_rate_sd", "%.6g", t->frame_rate_sd);
  if (a->have_vertical) {
    META("vertical",
         "given: %g deg from the image's columns, sd %g deg (--vertical); "
         "direction (%.6f, %.6f) image, y down",
         a->vertical_deg[0], a->vertical_deg[1], R->vx, R->vy);
  } else {
    META("vertical",
         "window edge direction (%.6f, %.6f) image, y down; edge "
         "line rms %.3f px",
         R->vx, R->vy, edge_resid);
  }
  META("bar", "%.3f,%.3f px%s", R->bx, R->by,
       a->have_bar ? " (given)" : " (common point of the arm lines)");
  if (bar_lines)
    META("bar_lines", "%d", bar_lines);
  META("bar_lateral_sd",
       "%.3f px (the arm's lines turned toward the bar weigh it so%s)",
       d->bar_lateral_px,
       d->bar_lateral_px > DIG_BAR_LATERAL_PX
           ? "; their misses of it show more than "
             "the lines' own sds: a lateral bias"
           : "");
  META("tapes", "%s; width %.2f px, top-hat element %d px%s",
       a->tapes_dark ? "dark (--tapes dark: found in the frames' negative)"
                     : "white",
       R->width, d->tophat, a->tophat ? " (given)" : "");
  META("chain",
       "shoulder %.2f px from the bar along the arm; torso tape %.2f px "
       "beside the shoulder; hip %.2f px down the torso; tape ends (px "
       "from bar, shoulder, hip) arm %.1f..%.1f torso %.1f..%.1f legs "
       "%.1f..%.1f",
       G->rs, G->off, G->rh, G->e0[0], G->e1[0], G->e0[1], G->e1[1], G->e0[2],
       G->e1[2]);
  META("valid_frames", "%d of %d", valid, t->frames);
  META("conventions", "counterclockwise positive, image y up, from the window "
                      "edge's downward vertical; phi arm line, theta torso "
                      "from arm, psi legs from torso");
  META("facing", "%s",
       a->facing_left ? "left (--facing left: the performer faces image-left, "
                        "filmed from the other side; the angles mirrored to "
                        "the conventions)"
                      : "right (the conventions': the performer faces "
                        "image-right)");
  if (a->error_model < 0) {
    META("codec", "%s (%s)", d->codec[0] ? d->codec : "none given",
         d->inter_frame ? "predicts frames from others, or not known to "
                          "code each frame alone: the error model's "
                          "weights for such film"
                        : "each frame coded alone");
  } else {
    META("codec",
         "%s (--error-model %s: the weights for film %s, whatever "
         "the codec)",
         d->codec[0] ? d->codec : "none given",
         d->inter_frame ? "inter-frame" : "intra-frame",
         d->inter_frame ? "whose frames are predicted from others"
                        : "whose frames are coded alone");
  }
  META("sd",
       "X_sd: the measurement's own sd (rad): each link direction's "
       "from its fit, blur and visibility (the arm's and the torso's "
       "lines turned toward their joints, and their sd with them; the "
       "arm's counting what the turn left of its miss of the bar), "
       "summed over the links the angle is measured from; the error "
       "model's weights for %s film%s",
       d->inter_frame ? "inter-frame (H.264)" : "intra-frame (MJPG)",
       a->calibration ? "; floor from the calibration" : "");
  {
    const dig_smear *m = &d->smear;
    double lost[DIG_NLINKS];
    for (int k = 0; k < DIG_NLINKS; k++)
      lost[k] = m->frames[k] ? 100.0 * m->lost[k] / m->frames[k] : 0;
    META("smear",
         "each tape's smear over the exposure, px (the 90th percentile over "
         "the frames its line was placed in, from its motion between them; "
         "a lower bound where the fastest frames are lost): arm %.3g, "
         "torso %.3g, legs %.3g, the tapes' width %.3g px; the link not "
         "measured in %.0f, %.0f, %.0f %% of the frames",
         m->p90_px[0], m->p90_px[1], m->p90_px[2], R->width, lost[0], lost[1],
         lost[2]);
  }
  if (a->calibration)
    META("calibration", "%s", a->calibration);
  if (a->corrections)
    META("corrections", "%s (%d links digitized by hand or rejected)",
         a->corrections, d->corr.n);
  META("quality", "X_px: pixels of the cross-sections of the link's tape(s) "
                  "the fit used; X_resid: rms distance of their centres from "
                  "the fitted line (px); phi = arm tapes, theta = torso tape, "
                  "psi = legs tape");
  META("reason_codes", "%s", DIG_REASONS);
#undef META
  if (!st)
    st = kip_sto_write(a->out, &s);
  kip_sto_free(&s);
  if (!st)
    kip_progress(PROG ": %d of %d frames with all three angles -> %s", valid,
                 t->frames, a->out);
  return st;
}

/* The bar, found as the common point of the take's tape lines, stands on
 * how many of them meet there: on every bench and random scene
 * (tests/bench_digitize.sh, tests/bench_sweep.sh seeds 7-9) one line every
 * other frame or more (the strokes come from every other frame; 0.50-1.02
 * lines a frame), and where it was 42-46 px off, 13 and 16 lines over 67
 * and 132 frames (a blurred take's width misread, the one arm tape hidden
 * in most frames).  Below one in four frames, say so. */
static void bar_hint(const dargs *a, const take_data *d, const dig_refs *R,
                     int bar_lines) {
  if (a->have_bar || d->t.frames < 20 || 4 * bar_lines >= d->t.frames)
    return;
  fprintf(stderr,
          PROG ": note: the bar (%.1f, %.1f) is where only %d tape lines of "
               "%d frames meet: check it on the overlay, or give --bar X,Y\n",
          R->bx, R->by, bar_lines, d->t.frames);
}

/* Two settings the frames cannot tell: which side the camera stood, and
 * whether the tapes are brighter or darker than the body.  A wrong one is
 * said once on stderr, not guessed.  Film taken from the performer's
 * other side measures every angle mirrored, and a performer turned round
 * is the same picture; but the arm behind the torso's line (theta < 0) in
 * most frames is neither a kip nor a swing (theta 0.3-3.1 rad in the one,
 * about 0.45 in the other; the shoulder's extension behind the body is
 * limited).  Dark tapes searched for as white ones (or white as dark)
 * leave next to no frame with its three angles. */
/* A tape smeared over more than DIG_SMEAR_NOTE of its widths while the
 * shutter was open is lost from the top-hat that finds it (twice its
 * width: a wider smear is background to it) and its cross-sections with
 * it: on the 32 frames/s bench scenes (tests/bench_digitize.sh's smear
 * table) the angles are valid in 87-100 % of the frames whose tapes
 * smeared over at most two widths and in 0-48 % of the rest.  So a take
 * that loses a link in a tenth of its frames or more, and smears it so,
 * is told what would film it better (DIG_SMEAR_NOTE, digitize.h: the
 * review window says it of each frame). */

static void smear_hint(const take_data *d, double width) {
  static const char *const name[DIG_NLINKS] = {"arm", "torso", "legs"};
  const dig_smear *m = &d->smear;
  char list[160] = "";
  for (int k = 0; k < DIG_NLINKS; k++) {
    double widths = m->p90_px[k] / width;
    if (!(widths > DIG_SMEAR_NOTE) || 10 * m->lost[k] < m->frames[k])
      continue;
    size_t len = strlen(list);
    snprintf(list + len, sizeof list - len,
             "%s%s %.1f of its widths (lost in %d of %d frames)",
             len ? ", " : "", name[k], widths, m->lost[k], m->frames[k]);
  }
  if (!list[0])
    return;
  fprintf(stderr,
          PROG ": note: tapes smeared in the exposure: %s; the shutter is "
               "open %.2g of each frame at %.4g frames/s: a higher frame rate "
               "or a shorter exposure smears them less (a tape smeared over "
               "two of its widths is mostly lost)\n",
          list, d->t.shutter, d->t.frame_rate);
}

static void hints(const dargs *a, const take_data *d, double width) {
  smear_hint(d, width);
  int neg = 0, valid = 0, whole = 0;
  for (int j = 0; j < d->t.frames; j++) {
    const double *ang = d->fr[j].angle;
    whole += !isnan(ang[0]) && !isnan(ang[1]) && !isnan(ang[2]);
    if (isnan(ang[1]))
      continue;
    valid++;
    neg += ang[1] < 0;
  }
  if (d->t.frames >= 10 && 10 * whole < d->t.frames)
    fprintf(stderr, PROG ": note: %d of %d frames have all three angles: %s\n",
            whole, d->t.frames,
            a->tapes_dark ? "if the tapes are brighter than the body under "
                            "them, leave out --tapes dark"
                          : "if the tapes are darker than the body under "
                            "them, digitize with --tapes dark");
  if (valid < 10 || 2 * neg <= valid)
    return;
  fprintf(stderr,
          PROG ": note: theta is negative (the arm behind the torso's line) "
               "in %d of %d frames: %s\n",
          neg, valid,
          a->facing_left ? "if the performer faces image-right, leave out "
                           "--facing left"
                         : "if the performer faces image-left (filmed from "
                           "the other side), digitize with --facing left");
}

static int write_calib(const dargs *a, const dig_calib *c, const take_data *d) {
  printf("# kip-digitize calibrate: %d rods, %d frames, %d measurements\n",
         c->rods, c->frames, c->samples);
  printf("%-10s %6s %12s %12s\n", "rod_deg", "n", "mean_err_deg", "sd_deg");
  for (int k = 0; k < c->rods; k++)
    printf("%-10.4g %6d %12.5f %12.5f\n", a->rods[k], c->rod_n[k],
           c->rod_mean[k] * 180 / M_PI, c->rod_sd[k] * 180 / M_PI);
  printf("angle_sd_deg = %.5f   (rms about the known angles)\n",
         c->rms * 180 / M_PI);
  printf("repeat_sd_deg = %.5f  (about each rod's mean)\n", c->sd * 180 / M_PI);
  printf("bias_deg = %.5f\n", c->bias * 180 / M_PI);
  if (!a->out)
    return KIP_OK;
  kip_outfile out;
  int st = kip_outfile_open(&out, a->out);
  if (st)
    return st;
  fprintf(out.fp,
          "# kip-digitize calibrate: static rods at known angles (Ghosh 1974,\n"
          "# Ch. 2.4); take %s (%s), %d rods, %d frames.\n"
          "[digitize]\n"
          "angle_sd = %.6g        # rad: rms of measured - known, the weight "
          "of a digitized angle\n"
          "angle_sd_deg = %.6g\n"
          "repeat_sd_deg = %.6g   # about each rod's own mean\n"
          "bias_deg = %.6g\n",
          a->take, d->video, c->rods, c->frames, c->rms, c->rms * 180 / M_PI,
          c->sd * 180 / M_PI, c->bias * 180 / M_PI);
  return kip_outfile_commit(&out);
}

static double seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* --calibration: kip-digitize calibrate's INI ([digitize] angle_sd, rad,
 * required, > 0 and < pi; angle_sd_deg, when there, must agree; the other
 * keys it writes are known; any other is an error).  Its angle_sd, the
 * static rods' error, is the floor of every link's sd. */
static int read_calibration(dargs *a) {
  kip_ini ini;
  int st = kip_ini_read(a->calibration, &ini);
  if (st)
    return st;
  double sd = NAN, deg = NAN, other = NAN;
  const kip_ini_entry *e = kip_ini_find(&ini, "digitize.angle_sd");
  if (!e)
    st = kip_error(KIP_EINPUT,
                   "%s: missing key 'angle_sd' in section [digitize] (the "
                   "INI kip-digitize calibrate -o writes)",
                   a->calibration);
  if (!st)
    st = kip_ini_double(&ini, "digitize.angle_sd", &sd);
  if (!st && !(sd > 0 && sd < M_PI))
    st = kip_error(KIP_EINPUT,
                   "%s:%d: digitize.angle_sd = %g: want an angle sd in "
                   "radians, > 0 and < pi",
                   a->calibration, e->line, sd);
  if (!st)
    st = kip_ini_double_opt(&ini, "digitize.angle_sd_deg", &deg);
  if (!st && !isnan(deg) && fabs(deg - sd * 180 / M_PI) > 1e-4 * deg) {
    const kip_ini_entry *g = kip_ini_find(&ini, "digitize.angle_sd_deg");
    st = kip_error(KIP_EINPUT,
                   "%s:%d: digitize.angle_sd_deg = %g disagrees with "
                   "angle_sd = %g rad",
                   a->calibration, g->line, deg, sd);
  }
  if (!st)
    st = kip_ini_double_opt(&ini, "digitize.repeat_sd_deg", &other);
  if (!st)
    st = kip_ini_double_opt(&ini, "digitize.bias_deg", &other);
  if (!st)
    st = kip_ini_check_unused(&ini);
  kip_ini_free(&ini);
  if (!st)
    a->floor_sd = sd;
  return st;
}

/* The strokes' assignment for a first chain, two passes of the chain
 * fit (the chain learned again between them), the angles and their sd. */
static int measure_take(const dargs *a, take_data *d, dig_refs *R, dig_geom *G,
                        double *edge_x, double *edge_resid) {
  dig_scales C;
  int n = d->t.frames;
  int st = dig_assign(d->fr, n, R, &C);
  if (!st)
    st = dig_geom_from_strokes(d->fr, n, R, &C, G);
  /* some 40 frames are plenty to learn the chain from (at most every
   * fourth, so the tracking still holds) */
  int stride = n / 40 < 1 ? 1 : n / 40 > 4 ? 4 : n / 40;
  if (!st)
    st = dig_chain_pass(d->fr, n, d->pool, G, R, stride, NULL, 0);
  if (!st)
    st = dig_geom_from_fits(d->fr, n, R, G);
  if (!st)
    st = dig_chain_pass(d->fr, n, d->pool, G, R, 1, &d->corr, a->click_sd);
  if (st)
    return with_file(st, d->video);
  if ((st = vertical_done(d, R, edge_x, edge_resid)))
    return st;
  dig_angles(d->fr, n, R);
  dig_uncertainty(d->fr, n, G, R, a->floor_sd, a->max_sd_deg * M_PI / 180,
                  &d->bar_lateral_px);
  if (dig_smear_summary(d->fr, n, G, R->shutter, &d->smear))
    return kip_error(KIP_ESYSTEM, "out of memory");
  return KIP_OK;
}

static int review(const dargs *a, take_data *d, const dig_refs *R,
                  const dig_geom *G) {
  int n = d->t.frames, *list = malloc(sizeof *list * (size_t)(n + 1)), m = 0;
  if (!list)
    return kip_error(KIP_ESYSTEM, "out of memory");
  for (int j = 0; j < n; j++)
    if (d->review[j])
      list[m++] = j;
  dig_review_ctx x = {
      a->take,   a->corrections, d->fr,       n,        d->pool, G,
      R,         &d->corr,       a->click_sd, list,     m,       d->pages,
      d->npages, a->zoom,        0,           &d->smear};
  int st = dig_review(&x);
  free(list);
  if (!st)
    printf(PROG " review: %d flagged frames; %d corrections in %s\n", m,
           d->corr.n, a->corrections);
  return st;
}

static int run(const dargs *a, int argc, char **argv) {
  take_data d;
  dig_geom G;
  double t0 = seconds();
  int st = load(a, &d);
  if (!st && a->decode_only) {
    double dt = seconds() - t0;
    printf("%d frames decoded in %.4f s: %.1f frames/s\n", d.t.frames, dt,
           d.t.frames / dt);
    take_data_free(&d);
    return KIP_OK;
  }
  dig_refs R;
  double edge_x = 0, edge_resid = 0;
  int bar_lines = 0;
  if (!st)
    st = references(a, &d, &R, &edge_x, &edge_resid, &bar_lines);
  if (!st)
    kip_progress(PROG ": bar %.2f,%.2f (%d lines), vertical (%.5f, %.5f)", R.bx,
                 R.by, bar_lines, R.vx, R.vy);
  if (!st && a->calibrate) {
    double known[32];
    for (int k = 0; k < a->nrods; k++)
      known[k] = a->rods[k] * M_PI / 180;
    dig_calib c;
    st = vertical_done(&d, &R, &edge_x, &edge_resid);
    if (!st)
      st = dig_calibrate(d.fr, d.t.frames, &R, known, a->nrods, &c);
    if (st)
      st = with_file(st, a->take);
    if (!st)
      st = write_calib(a, &c, &d);
  } else if (!st && a->review) {
    st = measure_take(a, &d, &R, &G, &edge_x, &edge_resid);
    if (!st)
      st = review(a, &d, &R, &G);
  } else if (!st) {
    st = measure_take(a, &d, &R, &G, &edge_x, &edge_resid);
    if (!st && a->overlay)
      st = dig_overlay_write(a->overlay, d.pages, d.npages, d.fr, &R, &G,
                             edge_x, d.t.height);
    if (!st && a->overlay_png)
      st = dig_overlay_write(a->overlay_png, d.pages, d.npages, d.fr, &R, &G,
                             edge_x, d.t.height);
    if (!st)
      st = write_angles(a, &d, &R, &G, edge_resid, bar_lines, argc, argv);
    if (!st)
      hints(a, &d, R.width);
    if (!st)
      bar_hint(a, &d, &R, bar_lines);
  }
  if (!st) {
    double dt = seconds() - t0;
    kip_progress(PROG ": %d frames digitized in %.4f s: %.1f frames/s",
                 d.t.frames, dt, d.t.frames / dt);
  }
  take_data_free(&d);
  return st;
}

int main(int argc, char **argv) {
  dargs a;
  kip_cli c;
  int st = parse_args(argc, argv, &a, &c);
  if (!st && a.calibration)
    st = read_calibration(&a);
  /* the review's window needs a display: said before anything is read */
  if (!st && a.review && !(getenv("DISPLAY") && *getenv("DISPLAY")))
    st = kip_error(KIP_ESYSTEM, "DISPLAY is not set: the review window needs "
                                "a display (X11)");
  if (!st)
    st = run(&a, argc, argv);
  if (st)
    kip_die(c.prog, st);
  return 0;
}
