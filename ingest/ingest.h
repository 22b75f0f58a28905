/* kip-ingest internals for video takes: reading and checking a clip,
 * finding the strobe lamp and its flashes, and timing the frames. */
#ifndef KIP_INGEST_H
#define KIP_INGEST_H

#include "kip_cli.h"
#include "video/kip_video.h"

/* ---- the two modes, each parsing the rest of the command line from c ---- */
int kip_ingest_subject(kip_cli *c); /* subject_cmd.c */
int kip_ingest_take(kip_cli *c);    /* take_cmd.c */

/* ---- clip_scan.c: one pass over a clip --------------------------------- */
typedef struct ingest_clip {
  const char *path;
  int frames, width, height;
  double nominal_fps;
  int *dups; /* frames identical to the one before */
  int ndups;
  float *mean, *max; /* per pixel over the clip (w*h) */
} ingest_clip;

/* Read every frame: no frames, undecodable frames, a size change are
 * errors naming the path and frame; identical neighbours are listed. */
int ingest_clip_scan(const char *path, ingest_clip *c);
void ingest_clip_free(ingest_clip *c);

/* Mean grey level of each labelled region in every frame: a second pass.
 * labels (w*h) hold 0 (none) or 1..nlab; series[(l-1)*frames + j]. */
int ingest_region_series(const ingest_clip *c, const int *labels, int nlab,
                         double *series);

/* ---- strobe_lamp.c ------------------------------------------------------ */
typedef struct ingest_lamp {
  int roi[4];       /* x, y, w, h */
  double *level;    /* mean grey of the lamp per frame (frames) */
  double lo, hi;    /* dark and flash levels */
  double threshold; /* half a flash: seen iff its midpoint is exposed */
  int *seen;        /* 1 where a flash was seen (frames) */
  int nseen;
} ingest_lamp;

/* Find the lamp by its temporal statistics (a compact region that jumps
 * between two levels in isolated frames), or measure it in roi when
 * roi != NULL; then classify the frames.  Errors: no lamp, no flash. */
int ingest_lamp_find(const ingest_clip *c, const int *roi, ingest_lamp *l);
void ingest_lamp_free(ingest_lamp *l);

/* ---- frame_rate.c ------------------------------------------------------- */
typedef struct ingest_rate {
  double rate, rate_sd;       /* frames/s */
  double shutter, shutter_sd; /* open fraction of the frame period */
  int flashes;                /* flashes the fit puts inside the clip */
  double rate_lo, rate_hi;    /* the rates the film allows at all */
} ingest_rate;

/* The frame rate from which frames saw a flash (seen, n frames) and the
 * strobe frequency.  Every frame constrains it: a flash lies in the open
 * shutter of the frame that saw it and in the closed part of the cycle
 * where none was seen.  The estimate is the mean of the posterior over the
 * region of (rate, phase, shutter) allowed by all of them, and the sd that
 * region's spread.  Errors name path: too few flashes, inconsistent. */
int ingest_frame_rate(const char *path, const int *seen, int n,
                      double strobe_hz, ingest_rate *r);

#endif
